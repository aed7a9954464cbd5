//! A wider choice never executes less: on generated objects, a tilt cone executes at least what
//! the straight needle does, a turntable what the fixed table does, a tilt-turn positioner what
//! the turntable does, and `--plane robot` what `exact` does. (`tests/wider_choice.rs` checks
//! the same on every shipped object.)

use proptest::prelude::*;

use super::{evaluate_source, EvalConfig, RobotSettings, Source};
use crate::generate::generate_family;
use crate::plane::PlaneMethod;
use crate::robot::cell::{Positioner, TILT_TURN, TURNTABLE};

/// Families whose variants a case picks from: convex, concave, with holes, several shells.
const FAMILIES: [&str; 8] =
    ["cube", "box", "cone", "torus", "u_shape", "star_prism", "two_spheres", "banana"];

/// The executed share of `mesh` under these settings: coarse targets (12 mm apart) keep a case
/// short.
fn executed(mesh: &crate::mesh::Mesh, plane: PlaneMethod, positioner: Positioner, tilt_deg: f64) -> f64 {
    let robot = RobotSettings {
        spacing: 0.012,
        positioner,
        max_tilt: tilt_deg.to_radians(),
        ..RobotSettings::default()
    };
    let config = EvalConfig { plane, robot: Some(robot), ..EvalConfig::default() };
    let row = evaluate_source(Source::Mesh(mesh.clone()), "generated", &config).row;
    assert_eq!(row.error, "", "the generated object evaluates");
    row.feasible_pct.expect("the robot stage ran")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, ..ProptestConfig::default() })]

    #[test]
    fn a_wider_choice_never_executes_less(family in 0..FAMILIES.len(), variant in 0usize..8, seed in 0u64..1_000) {
        let generated = generate_family(FAMILIES[family], seed, 24).expect("a family");
        let mesh = &generated[variant % generated.len()].mesh;
        let exact = executed(mesh, PlaneMethod::Exact, Positioner::None, 0.0);
        let tilted = executed(mesh, PlaneMethod::Exact, Positioner::None, 10.0);
        prop_assert!(tilted >= exact, "tilt 10°: {tilted} % < {exact} %");
        let turned = executed(mesh, PlaneMethod::Exact, TURNTABLE, 0.0);
        prop_assert!(turned >= exact, "turntable: {turned} % < {exact} %");
        let tilt_turned = executed(mesh, PlaneMethod::Exact, TILT_TURN, 0.0);
        prop_assert!(tilt_turned >= turned, "tilt-turn: {tilt_turned} % < turntable {turned} %");
        let chosen = executed(mesh, PlaneMethod::Robot, Positioner::None, 0.0);
        prop_assert!(chosen >= exact, "robot plane: {chosen} % < {exact} %");
    }
}
