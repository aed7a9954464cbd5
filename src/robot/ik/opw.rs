//! The spherical-wrist (OPW: ortho-parallel, spherical wrist) closed form: the wrist centre
//! fixes q1–q3 (shoulder front/back × elbow up/down, a planar two-link problem in the arm plane)
//! and the flange axis seen from frame 3 fixes q4, q5 (two wrist flips). A needle target leaves
//! the roll about the needle free; that roll is q6 alone, so q6 is chosen by rule, not solved for.
//!
//! Own code rather than `rs-opw-kinematics` at run time: in `benches/ik.rs` all 8 poses of a
//! target take 0.8 µs as a needle target and 1.4 µs as a full pose, against 3.1 µs for that crate's
//! `inverse` on the same poses, and it keeps one math type (that crate computes in glam).

use super::{
    in_range_equivalent, needle_roll, require, wrap, Branches, ClosedForm, NeedleBranches, WristReach,
    BRANCHES,
};
use crate::robot::dh::{DhChain, Joints, JOINTS};
use nalgebra::{Isometry3, Point3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// Branch bit 0: shoulder back, q1 = atan2(y, x) + π of the wrist centre (0 = front).
pub(crate) const SHOULDER_BACK: usize = 1;
/// Branch bit 1: elbow on the side where θ3 + β = −acos(…); 0 is the side of an upright arm with
/// the forearm forward (elbow up for a front shoulder).
pub(crate) const ELBOW_DOWN: usize = 2;
/// Branch bit 2: wrist flipped, q5 ≤ 0 (0 takes q5 ≥ 0) with q4 turned by π.
pub(crate) const WRIST_FLIP: usize = 4;

/// The wrist centre lies this close to the waist axis (m) before q1 stops being defined by it and
/// is set to 0 (front) or π (back): any q1 places the wrist centre there.
const AXIS_EPS: f64 = 1e-12;
/// sin q5 below this: the wrist is straight, q4 and q6 turn about the same axis and q4 is set to 0.
const WRIST_EPS: f64 = 1e-12;
/// A cosine of the elbow this far past ±1 still counts as in reach (rounding at full stretch).
const REACH_EPS: f64 = 1e-12;

/// The link lengths the closed form needs, read from a chain with the structure it assumes
/// (α = −π/2, 0, −π/2, π/2, −π/2, 0; d2 = d3 = d5 = 0; a4 = a5 = a6 = 0); lengths and offsets are
/// free.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opw {
    d1: f64,
    a1: f64,
    a2: f64,
    /// Length from the elbow axis to the wrist centre and its angle above the frame-3 x axis.
    forearm: f64,
    beta: f64,
    d6: f64,
    offsets: [f64; JOINTS],
}

impl ClosedForm for Opw {
    type Needle<'a> = OpwNeedle<'a>;

    fn of(chain: &DhChain) -> Result<Self, String> {
        let j = &chain.joints;
        let twists = [-FRAC_PI_2, 0.0, -FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, 0.0];
        let shown = ["−π/2", "0", "−π/2", "π/2", "−π/2", "0"];
        for (i, joint) in j.iter().enumerate() {
            require(i, "α", joint.alpha, twists[i], 1e-12, shown[i])?;
        }
        for i in [1, 2, 4] {
            require(i, "d", j[i].d, 0.0, 0.0, "0")?;
        }
        for i in [3, 4, 5] {
            require(i, "a", j[i].a, 0.0, 0.0, "0")?;
        }
        if !(j[1].a > 0.0 && j[2].a.hypot(j[3].d) > 0.0) {
            return Err(
                "joints 2–4: the upper arm (a2) and the forearm (a3, d4) need positive lengths".into()
            );
        }
        Ok(Self {
            d1: j[0].d,
            a1: j[0].a,
            a2: j[1].a,
            forearm: j[2].a.hypot(j[3].d),
            beta: j[3].d.atan2(j[2].a),
            d6: j[5].d,
            offsets: j.map(|joint| joint.offset),
        })
    }

    /// On the waist axis at the shoulder's height (d1); with a1 ≠ 0 the shoulder axis circles it.
    fn shoulder(&self) -> Point3<f64> {
        Point3::new(0.0, 0.0, self.d1)
    }

    /// The upper arm (a2) plus the elbow-to-wrist offset √(a3² + d4²) to the wrist centre, then the
    /// wrist to the flange (d6); attained with the arm stretched. A shoulder offset a1 adds to it.
    fn flange_reach(&self) -> f64 {
        self.a2 + self.forearm + self.d6 + self.a1.abs()
    }

    fn needle<'a>(
        &'a self,
        chain: &'a DhChain,
        tool_length: f64,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> OpwNeedle<'a> {
        OpwNeedle::new(chain, self, tool_length, tip, axis, q6_near)
    }

    fn pose(&self, chain: &DhChain, flange: &Isometry3<f64>) -> Branches {
        solve_pose(chain, self, flange)
    }

    /// The wrist centre is the planar two-link arm's end, a2 and the forearm from the shoulder
    /// axis, which a shoulder offset a1 moves off the waist axis.
    fn wrist_reach(&self) -> WristReach {
        let (min, max) =
            ((self.a2 - self.forearm).abs() - self.a1.abs(), self.a2 + self.forearm + self.a1.abs());
        WristReach { behind: self.d6, min: min.max(0.0), max }
    }

    fn pose_branch(&self, chain: &DhChain, flange: &Isometry3<f64>, branch: usize) -> Option<Joints> {
        if branch >= BRANCHES {
            return None;
        }
        let z = flange.rotation * Vector3::z();
        let wrist = Point3::from(flange.translation.vector - z * self.d6);
        let arm = arm_solution(chain, self, &wrist, front_angle(&wrist), branch % WRIST_FLIP)?;
        let wrist_angles = wrist_solutions(&to_frame3(&arm, &z))[branch / WRIST_FLIP];
        Some(flange_pose(chain, self, &arm, &(flange.rotation * Vector3::x()), wrist_angles))
    }
}

/// One solution of the arm joints with the axes of frame 3 in the base frame.
#[derive(Debug, Clone, Copy)]
struct Arm {
    q: [f64; 3],
    x3: Vector3<f64>,
    y3: Vector3<f64>,
    z3: Vector3<f64>,
}

/// Angle of the wrist centre about the waist axis seen from the front (0 on the axis itself).
fn front_angle(wrist: &Point3<f64>) -> f64 {
    if wrist.x.hypot(wrist.y) > AXIS_EPS {
        wrist.y.atan2(wrist.x)
    } else {
        0.0
    }
}

/// Arm solution `index` (shoulder bit + elbow bit) for `wrist` (base frame), whose
/// [`front_angle`] is `front`; `None` when the wrist centre is out of reach.
fn arm_solution(chain: &DhChain, g: &Opw, wrist: &Point3<f64>, front: f64, index: usize) -> Option<Arm> {
    let shoulder = index & SHOULDER_BACK;
    let theta1 = front + PI * shoulder as f64;
    let (s1, c1) = theta1.sin_cos();
    // In frame 1 (x1 radial, y1 down) the wrist centre, seen from the shoulder axis, is
    // a2·e^{iθ2} + forearm·e^{i(θ2+θ3+β)}: a planar two-link arm.
    let px = wrist.x * c1 + wrist.y * s1 - g.a1;
    let py = g.d1 - wrist.z;
    let cos_psi = (px * px + py * py - g.a2 * g.a2 - g.forearm * g.forearm) / (2.0 * g.a2 * g.forearm);
    if cos_psi.is_nan() || cos_psi.abs() > 1.0 + REACH_EPS {
        return None; // out of reach, or NaN input
    }
    let psi_up = cos_psi.clamp(-1.0, 1.0).acos();
    let psi = if index & ELBOW_DOWN == 0 { psi_up } else { -psi_up };
    let theta3 = psi - g.beta;
    let (sp, cp) = psi.sin_cos();
    let theta2 = py.atan2(px) - (g.forearm * sp).atan2(g.a2 + g.forearm * cp);
    let (s23, c23) = (theta2 + theta3).sin_cos();
    let radial_dir = Vector3::new(c1, s1, 0.0);
    let lateral = Vector3::new(-s1, c1, 0.0);
    let up = Vector3::z();
    let q = [theta1, theta2, theta3];
    Some(Arm {
        q: std::array::from_fn(|i| in_range_equivalent(&chain.joints[i].range, q[i] - g.offsets[i])),
        x3: radial_dir * c23 - up * s23,
        y3: -lateral,
        z3: -radial_dir * s23 - up * c23,
    })
}

/// The four arm solutions for `wrist` (base frame), indexed by shoulder bit + elbow bit.
fn arm_solutions(chain: &DhChain, g: &Opw, wrist: &Point3<f64>) -> [Option<Arm>; 4] {
    let front = front_angle(wrist);
    std::array::from_fn(|index| arm_solution(chain, g, wrist, front, index))
}

/// q4, q5 (DH angles θ4, θ5) that turn the flange z axis onto `axis3` (unit, frame 3): flange z in
/// frame 3 is (−sin θ5 cos θ4, −sin θ5 sin θ4, cos θ5). Index 0 has θ5 ≥ 0, index 1 the flip.
fn wrist_solutions(axis3: &Vector3<f64>) -> [(f64, f64); 2] {
    let s = axis3.x.hypot(axis3.y);
    let theta5 = s.atan2(axis3.z);
    let theta4 = if s > WRIST_EPS { (-axis3.y).atan2(-axis3.x) } else { 0.0 };
    let flipped = if s > WRIST_EPS { wrap(theta4 + PI) } else { 0.0 };
    [(theta4, theta5), (flipped, -theta5)]
}

fn assemble(chain: &DhChain, g: &Opw, arm: &Arm, t4: f64, t5: f64, q6: f64) -> Joints {
    let r = |i: usize, theta: f64| in_range_equivalent(&chain.joints[i].range, theta - g.offsets[i]);
    [arm.q[0], arm.q[1], arm.q[2], r(3, t4), r(4, t5), q6]
}

fn to_frame3(arm: &Arm, v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(arm.x3.dot(v), arm.y3.dot(v), arm.z3.dot(v))
}

/// An arm solution with its two wrists (q4, q5 as [`wrist_solutions`] gives them).
type SolvedArm = (Arm, [(f64, f64); 2]);

/// The poses of one needle target solved one branch at a time and only when asked: a search that
/// stops at the first feasible pose usually needs one arm solution of the four. The needle is
/// normalised here (no pose at all when it is zero or not finite).
#[derive(Debug, Clone)]
pub struct OpwNeedle<'a> {
    chain: &'a DhChain,
    g: &'a Opw,
    /// Unit needle direction, `None` when the axis given was zero or not finite.
    axis: Option<Vector3<f64>>,
    wrist: Point3<f64>,
    front: f64,
    q6: f64,
    /// Per arm solution (shoulder bit + elbow bit), once solved.
    arms: [Option<Option<SolvedArm>>; 4],
}

impl<'a> OpwNeedle<'a> {
    fn new(
        chain: &'a DhChain,
        g: &'a Opw,
        tool_length: f64,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> Self {
        let axis = axis.try_normalize(1e-12);
        let wrist = tip - axis.unwrap_or_else(Vector3::zeros) * (tool_length + g.d6);
        let q6 = needle_roll(chain, q6_near);
        Self { chain, g, axis, wrist, front: front_angle(&wrist), q6, arms: [None; 4] }
    }
}

impl NeedleBranches for OpwNeedle<'_> {
    fn branch(&mut self, branch: usize) -> Option<Joints> {
        if branch >= BRANCHES {
            return None;
        }
        let axis = self.axis?;
        let index = branch % WRIST_FLIP;
        let (chain, g, wrist, front) = (self.chain, self.g, &self.wrist, self.front);
        let (arm, wrists) = self.arms[index]
            .get_or_insert_with(|| {
                arm_solution(chain, g, wrist, front, index)
                    .map(|arm| (arm, wrist_solutions(&to_frame3(&arm, &axis))))
            })
            .as_ref()?;
        let (t4, t5) = wrists[branch / WRIST_FLIP];
        Some(assemble(chain, g, arm, t4, t5, self.q6))
    }
}

/// Every pose that puts the flange at `flange` (base frame), with the same branch numbering as
/// the needle solver; q6 is the equivalent inside its range nearest to the (−π, π] value.
fn solve_pose(chain: &DhChain, g: &Opw, flange: &Isometry3<f64>) -> Branches {
    let mut out = [None; BRANCHES];
    let z = flange.rotation * Vector3::z();
    let x = flange.rotation * Vector3::x();
    let wrist = Point3::from(flange.translation.vector - z * g.d6);
    for (i, arm) in arm_solutions(chain, g, &wrist).iter().enumerate() {
        let Some(arm) = arm else { continue };
        for (flip, wrist) in wrist_solutions(&to_frame3(arm, &z)).into_iter().enumerate() {
            out[i + flip * WRIST_FLIP] = Some(flange_pose(chain, g, arm, &x, wrist));
        }
    }
    out
}

/// The pose of arm solution `arm` and wrist angles `(θ4, θ5)` whose flange x axis is `x` (base
/// frame): q6 from `x`.
fn flange_pose(chain: &DhChain, g: &Opw, arm: &Arm, x: &Vector3<f64>, (t4, t5): (f64, f64)) -> Joints {
    let x3 = to_frame3(arm, x);
    // Frame 3 to flange is Rz(θ4)·Ry(−θ5)·Rz(θ6), so Ry(θ5)·Rz(−θ4) applied to the flange x axis
    // (in frame 3) leaves Rz(θ6)·x: valid also where the wrist is straight.
    let (s4, c4) = t4.sin_cos();
    let (s5, c5) = t5.sin_cos();
    let n00 = c5 * c4 * x3.x + c5 * s4 * x3.y + s5 * x3.z;
    let n10 = -s4 * x3.x + c4 * x3.y;
    let theta6 = wrap(n10.atan2(n00) - g.offsets[5]);
    let q6 = chain.joints[5].range.best_equivalent(theta6, theta6);
    assemble(chain, g, arm, t4, t5, q6)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::ik::first_out_of_range;
    use crate::robot::Robot;
    use proptest::prelude::*;
    use std::f64::consts::TAU;
    use std::sync::OnceLock;

    const TOOL: f64 = 0.15;

    /// The chain of the spherical-wrist arm this family was written for.
    fn irb120() -> &'static DhChain {
        static CHAIN: OnceLock<DhChain> = OnceLock::new();
        CHAIN.get_or_init(|| Robot::builtin("irb120", TOOL).expect("built in").chain)
    }

    fn opw() -> &'static Opw {
        static OPW: OnceLock<Opw> = OnceLock::new();
        OPW.get_or_init(|| Opw::of(irb120()).expect("an OPW arm"))
    }

    fn solve_needle(chain: &DhChain, tool: f64, tip: &Point3<f64>, axis: &Vector3<f64>, q6: f64) -> Branches {
        Opw::of(chain).expect("an OPW arm").needle(chain, tool, tip, axis, q6).all_branches()
    }

    fn solve_pose(chain: &DhChain, flange: &Isometry3<f64>) -> Branches {
        Opw::of(chain).expect("an OPW arm").pose(chain, flange)
    }

    fn needle(chain: &DhChain, q: &Joints) -> (Point3<f64>, Vector3<f64>) {
        let f = chain.forward(q);
        let tool = crate::robot::Tool::new(TOOL, Default::default(), 0.0);
        (f.tool_tip(&tool), f.tool_axis(&tool))
    }

    fn same_angle(a: f64, b: f64) -> bool {
        crate::robot::dh::circular_distance(a, b) < 1e-7
    }

    fn check_round_trip(q: &Joints) -> Result<(), TestCaseError> {
        let (tip, axis) = needle(irb120(), q);
        let branches = solve_needle(irb120(), TOOL, &tip, &axis, q[5]);
        let mut found = false;
        for b in branches.iter().flatten() {
            let (t, a) = needle(irb120(), b);
            prop_assert!((t - tip).norm() <= 1e-9, "tip error {:e}", (t - tip).norm());
            prop_assert!((a - axis).norm() <= 1e-9, "axis error {:e}", (a - axis).norm());
            prop_assert_eq!(b[5], q[5]);
            found |= (0..5).all(|i| same_angle(b[i], q[i]));
        }
        prop_assert!(found, "{q:?} not among {branches:?}");
        Ok(())
    }

    fn joint_strategy() -> impl Strategy<Value = Joints> {
        let r = |i: usize| irb120().joints[i].range.min..irb120().joints[i].range.max;
        (r(0), r(1), r(2), r(3), r(4), r(5)).prop_map(|(a, b, c, d, e, f)| [a, b, c, d, e, f])
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn needle_branches_round_trip_and_contain_the_original(q in joint_strategy()) {
            // Away from the wrist singularity the original is recovered; near it q4 is arbitrary.
            prop_assume!(q[4].abs() > 1e-3);
            check_round_trip(&q)?;
        }

        #[test]
        fn pose_branches_round_trip_and_contain_the_original(q in joint_strategy()) {
            prop_assume!(q[4].abs() > 1e-3);
            let flange = irb120().flange(&q);
            let mut found = false;
            for b in solve_pose(irb120(), &flange).iter().flatten() {
                let f = irb120().flange(b);
                prop_assert!((f.translation.vector - flange.translation.vector).norm() <= 1e-9);
                prop_assert!(f.rotation.angle_to(&flange.rotation) <= 1e-9);
                found |= (0..JOINTS).all(|i| same_angle(b[i], q[i]));
            }
            prop_assert!(found);
        }
    }

    #[test]
    fn all_eight_branches_are_distinct_for_a_generic_target() {
        let q = [0.3, 0.2, -0.4, 0.5, 0.7, 0.1];
        let (tip, axis) = needle(irb120(), &q);
        let b = solve_needle(irb120(), TOOL, &tip, &axis, 0.0);
        let poses: Vec<Joints> = b.iter().flatten().copied().collect();
        assert_eq!(poses.len(), 8);
        for i in 0..8 {
            for j in 0..i {
                assert!((0..5).any(|k| !same_angle(poses[i][k], poses[j][k])), "{i} == {j}");
            }
        }
        // The branch bits mean what the constants say.
        assert!(b[WRIST_FLIP].unwrap()[4] <= 0.0 && b[0].unwrap()[4] >= 0.0);
        assert!(same_angle(b[SHOULDER_BACK].unwrap()[0], b[0].unwrap()[0] + PI));
    }

    #[test]
    fn branches_solved_one_at_a_time_in_any_order_are_the_same_poses() {
        let q = [0.3, 0.2, -0.4, 0.5, 0.7, 0.1];
        let (tip, axis) = needle(irb120(), &q);
        let all = solve_needle(irb120(), TOOL, &tip, &axis, 0.1);
        let mut solver = opw().needle(irb120(), TOOL, &tip, &axis, 0.1);
        for branch in [5, 1, 7, 0, 4, 2, 6, 3, 5] {
            assert_eq!(solver.branch(branch), all[branch], "branch {branch}");
        }
        assert_eq!(solver.branch(BRANCHES), None);
        let mut bad = opw().needle(irb120(), TOOL, &tip, &Vector3::zeros(), 0.0);
        assert!((0..BRANCHES).all(|b| bad.branch(b).is_none()));
    }

    #[test]
    fn home_is_branch_zero() {
        let (tip, axis) = needle(irb120(), &Robot::default().home);
        let b = solve_needle(irb120(), TOOL, &tip, &axis, 0.0)[0].unwrap();
        for (x, y) in b.iter().zip(Robot::default().home) {
            assert!((x - y).abs() < 1e-12, "{b:?}");
        }
    }

    #[test]
    fn wrist_centre_on_the_waist_axis_is_deterministic() {
        // Needle straight down with the wrist centre right above the base.
        let tip = Point3::new(0.0, 0.0, 0.4);
        let axis = -Vector3::z();
        let b = solve_needle(irb120(), TOOL, &tip, &axis, 0.0);
        assert_eq!(b.iter().flatten().count(), 8);
        for q in b.iter().flatten() {
            assert!(q.iter().all(|v| v.is_finite()));
            let (t, a) = needle(irb120(), q);
            assert!((t - tip).norm() < 1e-9 && (a - axis).norm() < 1e-9, "{q:?}");
        }
        assert_eq!(b[0].unwrap()[0], 0.0);
        assert_eq!(b, solve_needle(irb120(), TOOL, &tip, &axis, 0.0));
    }

    #[test]
    fn straight_wrist_is_deterministic_and_exact() {
        let q = [0.2, 0.1, -0.3, 0.9, 0.0, 0.4];
        let (tip, axis) = needle(irb120(), &q);
        let b = solve_needle(irb120(), TOOL, &tip, &axis, 0.4);
        // Only the original arm solution (branch 0) sees the wrist straight; both its wrist
        // branches then coincide with q4 set to 0.
        assert_eq!(b[0].unwrap()[3], 0.0);
        assert_eq!(b[0].unwrap()[..4], b[WRIST_FLIP].unwrap()[..4]);
        for p in b.iter().flatten() {
            assert!(p.iter().all(|v| v.is_finite()));
            let (t, a) = needle(irb120(), p);
            assert!((t - tip).norm() < 1e-9 && (a - axis).norm() < 1e-9);
        }
        // The full pose keeps the roll: q4 + q6 carries it when q5 = 0.
        let flange = irb120().flange(&q);
        for p in solve_pose(irb120(), &flange).iter().flatten() {
            let f = irb120().flange(p);
            assert!(f.rotation.angle_to(&flange.rotation) < 1e-9);
            assert!((f.translation.vector - flange.translation.vector).norm() < 1e-9);
        }
    }

    #[test]
    fn out_of_reach_and_bad_axes_give_no_pose() {
        let far = Point3::new(1.0, 0.0, 0.3);
        assert!(solve_needle(irb120(), TOOL, &far, &Vector3::x(), 0.0).iter().all(Option::is_none));
        let tip = Point3::new(0.3, 0.0, 0.3);
        assert!(solve_needle(irb120(), TOOL, &tip, &Vector3::zeros(), 0.0).iter().all(Option::is_none));
        let nan = Vector3::new(f64::NAN, 0.0, 1.0);
        assert!(solve_needle(irb120(), TOOL, &tip, &nan, 0.0).iter().all(Option::is_none));
        // Wrist centre at the shoulder: closer than the arm folds.
        let shoulder = Point3::new(0.0, 0.0, 0.290 + TOOL + 0.072);
        assert!(solve_needle(irb120(), TOOL, &shoulder, &Vector3::z(), 0.0).iter().all(Option::is_none));
    }

    #[test]
    fn q6_takes_the_in_range_equivalent_of_the_preference() {
        let q = [0.3, 0.2, -0.4, 0.5, 0.7, 0.1];
        let (tip, axis) = needle(irb120(), &q);
        let limit = irb120().joints[5].range.max;
        let b = solve_needle(irb120(), TOOL, &tip, &axis, limit + 0.5)[0].unwrap();
        assert!((b[5] - (limit + 0.5 - TAU)).abs() < 1e-12);
        assert_eq!(first_out_of_range(irb120(), &b), None);
        let mut out = b;
        out[2] = 1.5;
        assert_eq!(first_out_of_range(irb120(), &out), Some(2));
    }
}
