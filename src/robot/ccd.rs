//! Cyclic Coordinate Descent: one joint at a time, from the flange back to the waist, each turned
//! about its own axis by the exact angle that best aligns a moving vector with a goal vector
//! (both projected on the plane normal to the axis; the angle is the atan2 of the two projections),
//! then clamped to its range. With a needle direction the wrist joints aim the needle and the arm
//! joints place the wrist centre where the tip lands once the needle is aimed; position-only sweeps
//! finish. CCD is the thesis' tracker: in a plan it re-solves each planned target from the pose
//! planned before it, and its answer is executed only where the feasibility test passes it.

use super::collision::Collider;
use super::dh::{Frames, Joints, JOINTS};
use super::Robot;
use nalgebra::{Point3, Vector3};

/// Sweeps without a new best before the orientation phase gives up.
const ORIENTATION_PATIENCE: usize = 8;

/// Joint index of the wrist centre frame (origin where axes 4, 5 and 6 meet).
const WRIST_FRAME: usize = 4;

/// Default tip-to-target distance at which CCD stops, metres (0.01 mm).
pub(crate) const DEFAULT_IK_TOL: f64 = 1e-5;
/// Default sweeps per target at most (see [`IkOptions::max_sweeps`]).
pub(crate) const DEFAULT_IK_MAX_SWEEPS: u64 = 1000;

/// CCD settings.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// Tip-to-target distance at which a target counts as reached, metres (default 1e-5 = 0.01 mm).
    pub tol: f64,
    /// Needle-axis error at which the orientation counts as reached, radians (default 1e-4 ≈ 0.006°).
    pub orientation_tol: f64,
    /// Maximum number of sweeps per target, both phases together (default 1000). Warm-started
    /// tracking along a path needs a handful; near the edge of reach (nearly stretched arm) CCD
    /// converges slowly, and 200 sweeps lost 2.6 % of the planned targets against 0.6 % with 1000.
    pub max_sweeps: usize,
    /// Fraction of each joint's CCD angle that is applied (1 = plain CCD). Values below 1 damp the
    /// zig-zag of joints that fight each other, at the price of slower progress.
    pub damping: f64,
    /// Push link capsules out of the object after each sweep (only with a collider).
    pub push_out: bool,
    /// Extra distance beyond the penetration by which a link point is pushed out, metres.
    pub push_margin: f64,
    /// When the warm start stalls short of the target (CCD stuck at a joint limit, e.g. a target
    /// behind the robot that needs the arm over the top), retry from up to this many fixed seed
    /// poses spread over the joint space and keep the closest answer (default 8).
    pub restarts: usize,
    /// Restarts run only when the warm start ends farther than this, metres (default 1e-4 =
    /// 0.1 mm): a restart lands in another arm configuration, and a joint-space jump across the
    /// workspace for a few micrometres costs cycle time and sweeps the arm through the object.
    pub restart_above: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            tol: DEFAULT_IK_TOL,
            orientation_tol: 1e-4,
            max_sweeps: DEFAULT_IK_MAX_SWEEPS as usize,
            damping: 1.0,
            push_out: true,
            push_margin: 0.002,
            restarts: 8,
            restart_above: 1e-4,
        }
    }
}

/// The answer for one target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint angles, every one inside its range.
    pub q: Joints,
    /// Tool tip by forward kinematics of `q`.
    pub tip: Point3<f64>,
    /// Tip-to-target distance, metres.
    pub distance: f64,
    /// Angle between the needle axis and the desired direction, degrees (`None` without one).
    pub orientation_error_deg: Option<f64>,
    /// Sweeps used.
    pub sweeps: usize,
}

/// Exact CCD angle about unit `axis` that turns `from` closest to `to` (both relative to a point on
/// the axis). Zero when either vector lies along the axis, where turning cannot help.
fn ccd_angle(axis: &Vector3<f64>, from: &Vector3<f64>, to: &Vector3<f64>) -> f64 {
    let u = from - axis * axis.dot(from);
    let v = to - axis * axis.dot(to);
    if u.norm_squared() < 1e-24 || v.norm_squared() < 1e-24 {
        return 0.0;
    }
    axis.dot(&u.cross(&v)).atan2(u.dot(&v))
}

/// Rodrigues rotation of `v` about unit `axis` by the angle with sine `s` and cosine `c`.
fn rotate(axis: &Vector3<f64>, v: &Vector3<f64>, s: f64, c: f64) -> Vector3<f64> {
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

/// Turns joint `j` by `delta` (damped, then brought into range) and returns the turn applied.
fn turn(robot: &Robot, q: &mut Joints, j: usize, delta: f64) -> f64 {
    let range = robot.chain.joints[j].range;
    let new = range.best_equivalent(q[j] + delta, q[j]);
    let applied = new - q[j];
    q[j] = new;
    applied
}

/// Needle-axis error in radians.
fn axis_error(axis: &Vector3<f64>, desired: &Vector3<f64>) -> f64 {
    axis.cross(desired).norm().atan2(axis.dot(desired))
}

/// One orientation sweep: wrist joints 5 and 4 aim the needle along `dir`, then joints 3, 2, 1 move
/// the wrist centre to `wrist_goal`, or for a needle off the flange axis to where it puts the tip
/// on `target` as the wrist now holds the needle. Joint 6 keeps its angle: on the axis it turns
/// the needle about itself and changes nothing.
fn orientation_sweep(
    robot: &Robot,
    q: &mut Joints,
    frames: &Frames,
    (dir, target): (&Vector3<f64>, &Point3<f64>),
    wrist_goal: Option<&Point3<f64>>,
    damping: f64,
) {
    let mut needle = frames.tool_axis(&robot.tool);
    let mut wrist: Point3<f64> = frames.frames[WRIST_FRAME].translation.vector.into();
    // Wrist centre to tip, turned with the wrist joints as the needle is.
    let mut held = frames.tool_tip(&robot.tool) - wrist;
    for j in [4, 3] {
        let (_, k) = frames.joint_axis(j);
        let applied = turn(robot, q, j, damping * ccd_angle(&k, &needle, dir));
        let (s, c) = applied.sin_cos();
        needle = rotate(&k, &needle, s, c);
        held = rotate(&k, &held, s, c);
    }
    let wrist_goal = wrist_goal.copied().unwrap_or_else(|| target - held);
    for j in [2, 1, 0] {
        let (p, k) = frames.joint_axis(j);
        let applied = turn(robot, q, j, damping * ccd_angle(&k, &(wrist - p), &(wrist_goal - p)));
        let (s, c) = applied.sin_cos();
        wrist = p + rotate(&k, &(wrist - p), s, c);
    }
}

/// One position sweep: joints 5 … 1 each bring the tip closest to `target`.
fn position_sweep(robot: &Robot, q: &mut Joints, frames: &Frames, target: &Point3<f64>, damping: f64) {
    let mut tip = frames.tool_tip(&robot.tool);
    for j in (0..JOINTS - 1).rev() {
        let (p, k) = frames.joint_axis(j);
        let applied = turn(robot, q, j, damping * ccd_angle(&k, &(tip - p), &(target - p)));
        let (s, c) = applied.sin_cos();
        tip = p + rotate(&k, &(tip - p), s, c);
    }
}

/// Thesis push-out: every link capsule that penetrates the object has its segment point nearest the
/// object centre moved away from the centre by the penetration (plus a margin), by CCD over the
/// joints that carry that link. Returns whether any link was pushed.
fn push_out(robot: &Robot, q: &mut Joints, collider: &Collider, margin: f64) -> bool {
    let centre = collider.centre();
    let mut pushed = false;
    for link in 0..robot.capsules.len() {
        let frames = robot.chain.forward(q);
        let Some(posed) = robot.posed_capsules(&frames, false).nth(link) else { break };
        let Some(depth) = collider.capsule_penetration(&posed.capsule) else { continue };
        let point = posed.capsule.nearest_segment_point(&centre);
        let Some(out) = (point - centre).try_normalize(1e-12) else { continue };
        let goal = point + out * (depth + margin);
        let mut moving = point;
        for j in (0..posed.frame.min(JOINTS)).rev() {
            let (p, k) = frames.joint_axis(j);
            let applied = turn(robot, q, j, ccd_angle(&k, &(moving - p), &(goal - p)));
            let (s, c) = applied.sin_cos();
            moving = p + rotate(&k, &(moving - p), s, c);
        }
        pushed = true;
    }
    pushed
}

/// Seed pose `k` for restarts: a Halton sequence (bases 2, 3, 5, 7, 11) over the ranges of joints
/// 1–5, so seeds are spread evenly and identical on every run; joint 6 keeps its value.
pub(crate) fn restart_seed(robot: &Robot, k: usize, keep: &Joints) -> Joints {
    const BASES: [usize; 5] = [2, 3, 5, 7, 11];
    let mut q = *keep;
    for (j, &base) in BASES.iter().enumerate() {
        let (mut i, mut f, mut h) = (k + 1, 1.0, 0.0);
        while i > 0 {
            f /= base as f64;
            h += f * (i % base) as f64;
            i /= base;
        }
        let r = robot.chain.joints[j].range;
        q[j] = r.min + (r.max - r.min) * h;
    }
    q
}

/// Solves one target by CCD from `start` (the previous solution when tracking). `direction` is the
/// desired needle axis (any length; ignored when zero or not finite). With a `collider` and
/// `opts.push_out`, links are pushed out of the object after each sweep. If the warm start stalls
/// farther than `opts.restart_above`, up to `opts.restarts` seed poses are tried and the closest answer kept.
pub fn solve(
    robot: &Robot,
    start: &Joints,
    target: &Point3<f64>,
    direction: Option<&Vector3<f64>>,
    opts: &IkOptions,
    collider: Option<&Collider>,
) -> IkSolution {
    let mut best = solve_from(robot, start, target, direction, opts, collider);
    let mut sweeps = best.sweeps;
    for k in 0..opts.restarts {
        if best.distance <= opts.tol.max(opts.restart_above) || !target.coords.iter().all(|c| c.is_finite()) {
            break;
        }
        let s = solve_from(robot, &restart_seed(robot, k, start), target, direction, opts, collider);
        sweeps += s.sweeps;
        if s.distance < best.distance {
            best = s;
        }
    }
    best.sweeps = sweeps;
    best
}

/// One CCD run from `start`, without restarts.
fn solve_from(
    robot: &Robot,
    start: &Joints,
    target: &Point3<f64>,
    direction: Option<&Vector3<f64>>,
    opts: &IkOptions,
    collider: Option<&Collider>,
) -> IkSolution {
    let mut q = robot.chain.clamp(start);
    let dir = direction.and_then(|d| d.try_normalize(1e-12)).filter(|d| d.iter().all(|c| c.is_finite()));
    let collider = collider.filter(|_| opts.push_out);
    let tool = &robot.tool;
    let mut sweeps = 0;

    if let Some(dir) = dir {
        // Tip = wrist centre + (flange offset + tool)·needle for a spherical wrist and a needle on
        // the flange axis; off the axis the wrist centre's goal depends on the roll.
        let reach = robot.chain.joints[JOINTS - 1].d + tool.on_flange_axis().unwrap_or(tool.reach());
        let wrist_goal = tool.on_flange_axis().map(|_| target - dir * reach);
        let (mut best, mut stalled) = (f64::INFINITY, 0);
        while sweeps < opts.max_sweeps {
            let frames = robot.chain.forward(&q);
            let distance = (frames.tool_tip(tool) - target).norm();
            let angle = axis_error(&frames.tool_axis(&robot.tool), &dir);
            if distance <= opts.tol && angle <= opts.orientation_tol {
                break;
            }
            // Both errors in metres of tip motion. The wrist and the arm undo a little of each
            // other's work each sweep, so progress is not monotone: stop only after a few sweeps
            // without a new best.
            let score = distance + angle * reach;
            if score < best * (1.0 - 1e-9) {
                (best, stalled) = (score, 0);
            } else {
                stalled += 1;
                if stalled >= ORIENTATION_PATIENCE {
                    break;
                }
            }
            orientation_sweep(robot, &mut q, &frames, (&dir, target), wrist_goal.as_ref(), opts.damping);
            if let Some(c) = collider {
                push_out(robot, &mut q, c, opts.push_margin);
            }
            sweeps += 1;
        }
    }

    let mut previous = f64::INFINITY;
    while sweeps < opts.max_sweeps {
        let frames = robot.chain.forward(&q);
        let distance = (frames.tool_tip(tool) - target).norm();
        if distance <= opts.tol || distance >= previous * (1.0 - 1e-9) {
            break;
        }
        previous = distance;
        position_sweep(robot, &mut q, &frames, target, opts.damping);
        if let Some(c) = collider {
            push_out(robot, &mut q, c, opts.push_margin);
        }
        sweeps += 1;
    }

    // Recompute from the final joints: the incremental updates above drift by rounding, and the
    // exported tip must be exactly the forward kinematics of the exported joints.
    let frames = robot.chain.forward(&q);
    let tip = frames.tool_tip(tool);
    IkSolution {
        q,
        tip,
        distance: (tip - target).norm(),
        orientation_error_deg: dir.map(|d| axis_error(&frames.tool_axis(&robot.tool), &d).to_degrees()),
        sweeps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Robot;
    use proptest::prelude::*;

    fn rng_joints(seed: &mut u64) -> Joints {
        std::array::from_fn(|i| {
            *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (*seed >> 11) as f64 / (1u64 << 53) as f64;
            let r = Robot::default().chain.joints[i].range;
            r.min + (r.max - r.min) * u
        })
    }

    #[test]
    fn ccd_angle_is_exact_for_a_single_joint() {
        let axis = Vector3::z();
        let from = Vector3::new(1.0, 0.0, 0.3);
        let to = Vector3::new(0.0, 2.0, -1.0);
        let a = ccd_angle(&axis, &from, &to);
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }

    #[test]
    fn random_reachable_targets_from_home_are_reached() {
        let robot = Robot::default();
        let opts = IkOptions::default();
        let mut seed = 7;
        let n = 2000;
        let (mut reached, mut sweeps) = (0, 0);
        for _ in 0..n {
            let target = robot.tip(&rng_joints(&mut seed));
            let s = solve(&robot, &robot.home, &target, None, &opts, None);
            assert!(robot.chain.contains(&s.q));
            reached += usize::from(s.distance <= 1e-4);
            sweeps += s.sweeps;
        }
        let rate = 100.0 * reached as f64 / n as f64;
        println!(
            "position-only random targets from home: {rate:.2} % within 0.1 mm, mean sweeps {:.1}",
            sweeps as f64 / n as f64
        );
        assert!(rate >= 99.0, "reach rate {rate} %");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn solutions_never_leave_the_joint_ranges(
            start in proptest::array::uniform6(-8.0f64..8.0),
            target in proptest::array::uniform3(-1.0f64..1.0),
            dir in proptest::array::uniform3(-1.0f64..1.0),
            with_dir in any::<bool>(),
        ) {
            let robot = Robot::default();
            let d = Vector3::from(dir);
            let s = solve(&robot, &start, &Point3::from(target), with_dir.then_some(&d), &IkOptions { max_sweeps: 50, ..IkOptions::default() }, None);
            prop_assert!(robot.chain.contains(&s.q), "{:?}", s.q);
            prop_assert_eq!(robot.chain.violations(&s.q), 0);
        }
    }
}
