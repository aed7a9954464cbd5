//! Tests of the UR family's closed form, on Universal Robots' published UR5e table.

use super::*;
use crate::robot::dh::{circular_distance, DhJoint, JointRange};
use std::f64::consts::TAU;

/// Every needle pose from the family's solver; none for a chain without the UR structure.
fn solve_needle(chain: &DhChain, tool: f64, tip: &Point3<f64>, axis: &Vector3<f64>, q6: f64) -> Branches {
    Ur::of(chain).map_or([None; BRANCHES], |g| g.needle(chain, tool, tip, axis, q6).all_branches())
}

fn solve_pose(chain: &DhChain, flange: &Isometry3<f64>) -> Branches {
    Ur::of(chain).map_or([None; BRANCHES], |g| g.pose(chain, flange))
}

fn ur5e() -> &'static Ur {
    static UR: std::sync::OnceLock<Ur> = std::sync::OnceLock::new();
    UR.get_or_init(|| Ur::of(&UR5E).expect("a UR"))
}
use nalgebra::Matrix4;
use proptest::prelude::*;

const TOOL: f64 = 0.15;

const fn deg(d: f64) -> f64 {
    d * PI / 180.0
}

/// A UR5e joint: ±360°, 180 °/s (UR5e technical specification), no offset.
const fn ur_joint(d: f64, a: f64, alpha: f64) -> DhJoint {
    DhJoint {
        offset: 0.0,
        d,
        a,
        alpha,
        range: JointRange::symmetric(deg(360.0)),
        speed: deg(180.0),
        accel: 5.0,
    }
}

/// UR5e, Universal Robots' published DH parameters ("DH parameters for calculations of
/// kinematics and dynamics"), metres.
const UR5E: DhChain = DhChain {
    joints: [
        ur_joint(0.1625, 0.0, FRAC_PI_2),
        ur_joint(0.0, -0.425, 0.0),
        ur_joint(0.0, -0.3922, 0.0),
        ur_joint(0.1333, 0.0, FRAC_PI_2),
        ur_joint(0.0997, 0.0, -FRAC_PI_2),
        ur_joint(0.0996, 0.0, 0.0),
    ],
};

/// Proposed home: upper arm up, forearm back, wrist 1 down, wrist 2 turned so the needle points
/// straight down. sin q3 = sin q5 = −1 and the shoulder 75° from its singularity (see
/// `home_is_branch_zero_and_far_from_every_singularity`); ±90° leaves 270° each way.
const HOME: Joints = [0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, -FRAC_PI_2, 0.0];

fn opw_joint(offset: f64, d: f64, a: f64, alpha: f64, range: JointRange) -> DhJoint {
    DhJoint { offset, d, a, alpha, range, speed: deg(250.0), accel: deg(50.0) }
}

/// A spherical-wrist (OPW) arm's table, for the structure check only.
fn opw_arm() -> DhChain {
    let s = JointRange::symmetric;
    DhChain {
        joints: [
            opw_joint(0.0, 0.290, 0.0, -FRAC_PI_2, s(deg(165.0))),
            opw_joint(-FRAC_PI_2, 0.0, 0.270, 0.0, s(deg(110.0))),
            opw_joint(0.0, 0.0, 0.070, -FRAC_PI_2, JointRange::new(deg(-110.0), deg(70.0))),
            opw_joint(0.0, 0.302, 0.0, FRAC_PI_2, s(deg(160.0))),
            opw_joint(0.0, 0.0, 0.0, -FRAC_PI_2, s(deg(120.0))),
            opw_joint(0.0, 0.072, 0.0, 0.0, s(deg(400.0))),
        ],
    }
}

fn needle(chain: &DhChain, q: &Joints) -> (Point3<f64>, Vector3<f64>) {
    let f = chain.forward(q);
    let tool = crate::robot::Tool::new(TOOL, Default::default(), 0.0);
    (f.tool_tip(&tool), f.tool_axis(&tool))
}

fn same_angle(a: f64, b: f64) -> bool {
    circular_distance(a, b) < 1e-7
}

fn same_pose(a: &Isometry3<f64>, b: &Isometry3<f64>) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= 1e-9 && a.rotation.angle_to(&b.rotation) <= 1e-9
}

/// Splitmix64 in [0, 1): reproducible samples without another dependency.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn joints(&mut self, chain: &DhChain) -> Joints {
        std::array::from_fn(|i| {
            let r = chain.joints[i].range;
            r.min + (r.max - r.min) * self.next()
        })
    }
}

fn joint_strategy() -> impl Strategy<Value = Joints> {
    let r = |i: usize| UR5E.joints[i].range.min..UR5E.joints[i].range.max;
    (r(0), r(1), r(2), r(3), r(4), r(5)).prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
}

// Singular sets, where the original q is not recovered to 1e-7 although every branch still
// round-trips: sin q5 = 0 (straight wrist, q2 + q3 + q4 is chosen, see `straight_wrist_sum`).
// Where the two shoulders (p5 at d4 from the base axis) or the two elbows (sin q3 = 0) meet,
// the original is still found: the error there grows like 1e-16 / angle from the meeting point,
// below 1e-7 except within about 1e-9 rad of it, which random samples do not hit.
proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn needle_branches_round_trip_and_contain_the_original(q in joint_strategy()) {
        prop_assume!(q[4].sin().abs() > 1e-3);
        let (tip, axis) = needle(&UR5E, &q);
        let branches = solve_needle(&UR5E, TOOL, &tip, &axis, q[5]);
        let mut found = false;
        for b in branches.iter().flatten() {
            let (t, a) = needle(&UR5E, b);
            prop_assert!((t - tip).norm() <= 1e-9, "tip error {:e}", (t - tip).norm());
            prop_assert!((a - axis).norm() <= 1e-9, "axis error {:e}", (a - axis).norm());
            prop_assert_eq!(b[5], UR5E.joints[5].range.best_equivalent(q[5], q[5]));
            found |= (0..5).all(|i| same_angle(b[i], q[i]));
        }
        prop_assert!(found, "{q:?} not among {branches:?}");
    }

    #[test]
    fn pose_branches_round_trip_and_contain_the_original(q in joint_strategy()) {
        prop_assume!(q[4].sin().abs() > 1e-3);
        let flange = UR5E.flange(&q);
        let branches = solve_pose(&UR5E, &flange);
        let mut found = false;
        for b in branches.iter().flatten() {
            let f = UR5E.flange(b);
            prop_assert!(same_pose(&f, &flange), "{b:?}: {f:?} against {flange:?}");
            found |= (0..JOINTS).all(|i| same_angle(b[i], q[i]));
        }
        prop_assert!(found, "{q:?} not among {branches:?}");
    }
}

#[test]
fn all_eight_branches_are_distinct_and_the_bits_mean_what_they_say() {
    let q = [0.3, -1.2, 1.1, -0.8, 0.7, 0.1];
    let (tip, axis) = needle(&UR5E, &q);
    let b = solve_needle(&UR5E, TOOL, &tip, &axis, 0.0);
    let poses: Vec<Joints> = b.iter().flatten().copied().collect();
    assert_eq!(poses.len(), 8);
    for i in 0..8 {
        for j in 0..i {
            assert!((0..5).any(|k| !same_angle(poses[i][k], poses[j][k])), "{i} == {j}");
        }
    }
    for (branch, p) in b.iter().enumerate() {
        let p = p.unwrap();
        let f = UR5E.forward(&p);
        // p5 (frame 5's origin) on the −x1 side of the shoulder for bit 0, +x1 for the flip.
        let x1 = f.frames[1].rotation * Vector3::x();
        let side = (f.frames[5].translation.vector - f.frames[1].translation.vector).dot(&x1);
        assert_eq!(side > 0.0, branch & SHOULDER_FLIP != 0, "branch {branch}: {side}");
        assert_eq!(p[2] < 0.0, branch & ELBOW_DOWN != 0, "branch {branch}: {p:?}");
        assert_eq!(p[4] > 0.0, branch & WRIST_FLIP != 0, "branch {branch}: {p:?}");
    }
    // The wrist flip turns q2 + q3 + q4 by π and negates q5.
    let (p, f) = (b[0].unwrap(), b[WRIST_FLIP].unwrap());
    assert!(same_angle(f[1] + f[2] + f[3], p[1] + p[2] + p[3] + PI) && same_angle(f[4], -p[4]));
}

#[test]
fn branches_solved_one_at_a_time_in_any_order_are_the_same_poses() {
    let q = [0.3, -1.2, 1.1, -0.8, 0.7, 0.1];
    let (tip, axis) = needle(&UR5E, &q);
    let all = solve_needle(&UR5E, TOOL, &tip, &axis, 0.1);
    for order in [[5, 1, 7, 0, 4, 2, 6, 3], [3, 6, 2, 4, 0, 7, 1, 5], [0, 1, 2, 3, 4, 5, 6, 7]] {
        let mut solver = ur5e().needle(&UR5E, TOOL, &tip, &axis, 0.1);
        for branch in order.into_iter().chain([5, 0]) {
            assert_eq!(solver.branch(branch), all[branch], "branch {branch}");
        }
        assert_eq!(solver.branch(BRANCHES), None);
    }
    let mut bad = ur5e().needle(&UR5E, TOOL, &tip, &Vector3::zeros(), 0.0);
    assert!((0..BRANCHES).all(|b| bad.branch(b).is_none()));
}

#[test]
fn out_of_reach_bad_axes_and_foreign_chains_give_no_pose() {
    let none = |b: Branches| b.iter().all(Option::is_none);
    let g = Ur::of(&UR5E).unwrap();
    // Beyond the reach bound plus the needle, in every direction tried.
    for dir in [Vector3::x(), -Vector3::y(), Vector3::new(1.0, 1.0, 1.0).normalize()] {
        let tip = g.shoulder() + dir * (g.flange_reach() + TOOL + 1e-3);
        assert!(none(solve_needle(&UR5E, TOOL, &tip, &dir, 0.0)));
        assert!(none(solve_needle(&UR5E, TOOL, &tip, &-dir, 0.0)));
    }
    let tip = Point3::new(0.4, 0.1, 0.3);
    assert!(none(solve_needle(&UR5E, TOOL, &tip, &Vector3::zeros(), 0.0)));
    assert!(none(solve_needle(&UR5E, TOOL, &tip, &Vector3::new(f64::NAN, 0.0, 1.0), 0.0)));
    assert!(none(solve_needle(&UR5E, TOOL, &tip, &Vector3::new(f64::INFINITY, 0.0, 1.0), 0.0)));
    assert!(none(solve_needle(&UR5E, TOOL, &tip, &Vector3::new(1e300, 1e300, 0.0), 0.0)));
    assert!(none(solve_needle(&UR5E, f64::NAN, &tip, &Vector3::z(), 0.0)));
    assert!(none(solve_needle(&UR5E, TOOL, &Point3::new(f64::INFINITY, 0.0, 0.0), &Vector3::z(), 0.0)));
    // p5 closer to the base axis than the shoulder offset d4.
    let tip = Point3::new(0.05, 0.0, 0.3 - TOOL - 0.0996);
    assert!(none(solve_needle(&UR5E, TOOL, &tip, &-Vector3::z(), 0.0)));
    // Full poses: out of reach, not finite.
    let far = Isometry3::translation(1.2, 0.0, 0.2);
    assert!(none(solve_pose(&UR5E, &far)));
    let mut nan = UR5E.flange(&HOME);
    nan.translation.vector.x = f64::NAN;
    assert!(none(solve_pose(&UR5E, &nan)));
    // A chain that is not a UR.
    let (tip, axis) = needle(&UR5E, &HOME);
    assert!(none(solve_needle(&opw_arm(), TOOL, &tip, &axis, 0.0)));
    assert!(none(solve_pose(&opw_arm(), &UR5E.flange(&HOME))));
}

#[test]
fn p5_on_the_base_axis_is_deterministic() {
    // Needle straight down with p5 right above the base: the UR5e's shoulder offset d4 keeps
    // p5 off the axis, so there is no pose, every time.
    let tip = Point3::new(0.0, 0.0, 0.3);
    let axis = -Vector3::z();
    let b = solve_needle(&UR5E, TOOL, &tip, &axis, 0.0);
    assert!(b.iter().all(Option::is_none));
    assert_eq!(b, solve_needle(&UR5E, TOOL, &tip, &axis, 0.0));
    // Without the offset every q1 works there: q1 = 0 and π, all eight poses exact.
    let mut flat = UR5E;
    flat.joints[3].d = 0.0;
    let b = solve_needle(&flat, TOOL, &tip, &axis, 0.0);
    assert_eq!(b.iter().flatten().count(), 8);
    for (branch, q) in b.iter().enumerate() {
        let q = q.unwrap();
        assert!(q.iter().all(|v| v.is_finite()));
        assert_eq!(q[0], if branch & SHOULDER_FLIP == 0 { PI } else { 0.0 }, "{q:?}");
        let (t, a) = needle(&flat, &q);
        assert!((t - tip).norm() < 1e-9 && (a - axis).norm() < 1e-9, "{q:?}");
    }
    assert_eq!(b, solve_needle(&flat, TOOL, &tip, &axis, 0.0));
    for p in solve_pose(&flat, &flat.flange(&b[0].unwrap())).iter() {
        assert!(same_pose(&flat.flange(&p.unwrap()), &flat.flange(&b[0].unwrap())));
    }
}

#[test]
fn straight_wrist_is_deterministic_and_exact() {
    // The elbow bent, nearly straight and nearly folded: the chosen q2 + q3 + q4 keeps p4 in
    // reach wherever the original was.
    let cases = [0.0, PI, -PI, 1e-14].into_iter().flat_map(|q5| [1.4, 0.02, -3.1].map(|q3| (q3, q5)));
    for (q3, q5) in cases {
        let q = [0.2, -1.3, q3, 0.9, q5, 0.4];
        let (tip, axis) = needle(&UR5E, &q);
        let b = solve_needle(&UR5E, TOOL, &tip, &axis, 0.4);
        assert_eq!(b, solve_needle(&UR5E, TOOL, &tip, &axis, 0.4));
        // The shoulder the wrist is straight in (the original's) has both wrist branches the
        // same pose; the other shoulder sees an ordinary wrist.
        let straight: Vec<usize> =
            (0..2).filter(|&s| b[s].is_some_and(|p| p[4].sin().abs() < 1e-12)).collect();
        assert_eq!(straight.len(), 1, "{b:?}");
        let s = straight[0];
        for e in [0, ELBOW_DOWN] {
            assert!(b[s | e].is_some() && b[s | e] == b[s | e | WRIST_FLIP], "{b:?}");
        }
        for p in b.iter().flatten() {
            assert!(p.iter().all(|v| v.is_finite()));
            let (t, a) = needle(&UR5E, p);
            assert!((t - tip).norm() < 1e-9 && (a - axis).norm() < 1e-9, "{p:?}");
        }
        // The full pose keeps the roll: q6 takes what the chosen q2 + q3 + q4 leaves.
        let flange = UR5E.flange(&q);
        let poses = solve_pose(&UR5E, &flange);
        assert!([0, ELBOW_DOWN, WRIST_FLIP, ELBOW_DOWN | WRIST_FLIP].iter().all(|&e| poses[s | e].is_some()));
        assert_eq!(poses, solve_pose(&UR5E, &flange));
        for p in poses.iter().flatten() {
            assert!(same_pose(&UR5E.flange(p), &flange), "{p:?}");
        }
    }
}

/// UR's forward kinematics written out: the product of the standard-DH matrices
/// [[cθ, −sθ·cα, sθ·sα, a·cθ], [sθ, cθ·cα, −cθ·sα, a·sθ], [0, sα, cα, d], [0, 0, 0, 1]].
fn ur_forward(chain: &DhChain, q: &Joints) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    for (j, &qi) in chain.joints.iter().zip(q) {
        let (s, c) = (qi + j.offset).sin_cos();
        let (sa, ca) = j.alpha.sin_cos();
        #[rustfmt::skip]
        let link = Matrix4::new(
            c, -s * ca, s * sa, j.a * c,
            s, c * ca, -c * sa, j.a * s,
            0.0, sa, ca, j.d,
            0.0, 0.0, 0.0, 1.0,
        );
        t *= link;
    }
    t
}

#[test]
fn datasheet_zero_pose_and_an_independent_forward_kinematics() {
    let zero = ur_forward(&UR5E, &[0.0; JOINTS]);
    // (a2 + a3, −(d4 + d6), d1 − d5), flange z along −y.
    let expected = [-0.425 - 0.3922, -(0.1333 + 0.0996), 0.1625 - 0.0997];
    for (i, e) in expected.iter().enumerate() {
        assert!((zero[(i, 3)] - e).abs() < 1e-12, "{zero}");
    }
    assert!((zero[(1, 2)] + 1.0).abs() < 1e-12);
    assert!((expected[0] + 0.8172).abs() < 1e-12 && (expected[1] + 0.2329).abs() < 1e-12);
    assert!((expected[2] - 0.0628).abs() < 1e-12);
    let mut rng = Rng(7);
    for _ in 0..5000 {
        let q = rng.joints(&UR5E);
        let ours = UR5E.flange(&q).to_homogeneous();
        assert!((ours - ur_forward(&UR5E, &q)).abs().max() < 1e-12, "{q:?}");
    }
}

#[test]
fn the_structure_check_names_the_parameter() {
    let err = Ur::of(&opw_arm()).unwrap_err();
    assert_eq!(err, "joint 1: α = -1.571 rad, the UR family needs π/2");
    let with = |f: fn(&mut DhChain)| {
        let mut c = UR5E;
        f(&mut c);
        Ur::of(&c).unwrap_err()
    };
    assert_eq!(with(|c| c.joints[3].alpha = 0.0), "joint 4: α = 0.000 rad, the UR family needs π/2");
    assert_eq!(with(|c| c.joints[4].a = 0.01), "joint 5: a = 0.0100 m, the UR family needs 0");
    assert_eq!(with(|c| c.joints[2].d = 0.02), "joint 3: d = 0.0200 m, the UR family needs 0");
    assert_eq!(with(|c| c.joints[1].a = 0.0), "joint 2: a = 0.0000 m, the UR family needs a non-zero link");
    assert_eq!(with(|c| c.joints[3].d = -0.1), "joint 4: d = -0.1000 m, the UR family needs d ≥ 0");
    assert_eq!(with(|c| c.joints[5].d = f64::NAN), "joint 6: d = NaN, the UR family needs a finite value");
    assert_eq!(with(|c| c.joints[0].alpha = f64::NAN), "joint 1: α = NaN rad, the UR family needs π/2");
    assert!(Ur::of(&UR5E).is_ok());
}

#[test]
fn no_flange_is_farther_from_the_shoulder_than_the_reach_bound() {
    let g = Ur::of(&UR5E).unwrap();
    let bound = g.flange_reach();
    let mut rng = Rng(11);
    let mut max: f64 = 0.0;
    for _ in 0..200_000 {
        let q = rng.joints(&UR5E);
        max = max.max((Point3::from(UR5E.flange(&q).translation.vector) - g.shoulder()).norm());
    }
    assert!(max <= bound, "{max} > {bound}");
    assert!(bound - max < 0.02, "bound {bound}, sampled {max}");
    assert!((bound - 0.968_93).abs() < 1e-5, "{bound}");
}

#[test]
fn home_is_branch_zero_and_far_from_every_singularity() {
    let f = UR5E.forward(&HOME);
    let flange = f.flange().translation.vector;
    // x = a3 − d5, y = −d4, z = d1 − a2 − d6.
    let expected = Vector3::new(-0.3922 - 0.0997, -0.1333, 0.1625 + 0.425 - 0.0996);
    assert!((flange - expected).norm() < 1e-12, "{flange}");
    assert!((f.flange().rotation * Vector3::z() + Vector3::z()).norm() < 1e-12);
    let (tip, axis) = needle(&UR5E, &HOME);
    let b = solve_needle(&UR5E, TOOL, &tip, &axis, 0.0)[0].unwrap();
    for (x, y) in b.iter().zip(HOME) {
        assert!((x - y).abs() < 1e-12, "{b:?}");
    }
    assert!(UR5E.contains(&HOME));
    // Wrist (sin q5), elbow (sin q3) at their best; the shoulders 2·acos(d4/ρ) = 150° apart.
    assert!((HOME[4].sin().abs() - 1.0).abs() < 1e-12 && (HOME[2].sin().abs() - 1.0).abs() < 1e-12);
    let g = Ur::of(&UR5E).unwrap();
    let p5 = f.frames[5].translation.vector;
    let (_, gamma) = shoulder_of(&g, &p5.into()).unwrap();
    assert!(gamma > deg(70.0), "{}", gamma.to_degrees());
}

#[test]
fn q6_takes_the_in_range_equivalent_of_the_preference() {
    let q = [0.3, -1.2, 1.1, -0.8, 0.7, 0.1];
    let (tip, axis) = needle(&UR5E, &q);
    let limit = UR5E.joints[5].range.max;
    let b = solve_needle(&UR5E, TOOL, &tip, &axis, limit + 0.5);
    for p in b.iter().flatten() {
        assert!((p[5] - (limit + 0.5 - TAU)).abs() < 1e-12);
    }
    let b = solve_needle(&UR5E, TOOL, &tip, &axis, f64::NAN);
    assert!(b.iter().flatten().all(|p| p[5] == 0.0));
}
