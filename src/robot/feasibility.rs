//! Is a cut pose executable? A pose is feasible when its tip is on the target, every joint is in
//! range, the needle lies within the allowed tilt of the desired direction, no moving capsule goes
//! below the floor (z = 0), no link touches the object, and no point of the needle is inside it
//! but in the slit (within [`super::collision::SLIT_HALF_WIDTH`] of the cut plane, see [`Collider::with_slit`]).
//! The checks run in that order and the first failure is the reason. Collisions are decided
//! exactly ([`Collider::capsule_touches`]); a joint-space move is checked at samples no link point
//! moves more than a given step apart between. On the 0.15 m bunny (`benches/ik.rs`) all 8 poses
//! of a target with their reasons cost about 10 µs, the collision check of one feasible pose 7 µs.

use super::collision::{Capsule, Collider, PosedCapsule};
use super::dh::{Frames, Joints, JOINTS};
use super::ik::{first_out_of_range, NeedleBranches, NeedleSolver, BRANCHES};
use super::Robot;
use nalgebra::{Point3, Vector3};
use std::fmt;

/// Name of the needle in reasons (`collision:needle`).
pub const NEEDLE: &str = "needle";

/// The first reason a pose is not executable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Infeasible {
    /// No pose puts the tip on the target (or the given pose misses it).
    Reach,
    /// Joint `0`-based index out of its range; displays 1-based, `range:q3`.
    Range(usize),
    /// The needle is farther from the desired direction than allowed.
    Tilt,
    /// This part (a moving link or the needle) reaches below z = 0.
    Floor(&'static str),
    /// This part touches the object.
    Collision(&'static str),
    /// The wrist is within [`SINGULAR_MARGIN`] of straight (q5 near 0 or ±180°): q4 and q6 turn about
    /// one axis, and q4 turns 1/sin|q5| times as fast as the needle.
    Singular,
    /// A straight move cannot stay on its branch of the closed form: the joints jump.
    Branch,
    /// Feasible at the target, but no clear way in or out of it: what blocked the way (a part,
    /// `floor`, a joint `q1`…`q6`, `singular`, `branch`, `reach` or `tilt`).
    Access(&'static str),
}

/// The families skipped targets are counted by (`skipped_<family>` columns), in column order.
pub(crate) const REASON_FAMILIES: [&str; 5] = ["reach", "range", "singular", "collision", "access"];

/// Joint names for [`Infeasible::Access`].
const JOINT_NAMES: [&str; JOINTS] = ["q1", "q2", "q3", "q4", "q5", "q6"];

impl Infeasible {
    /// The family the reason is counted in: `reach`; `range` (a joint out of range, or the needle
    /// outside its cone); `singular` (the wrist straight, or a straight move leaving its branch);
    /// `collision` (a part in the object or below the floor); `access` (no clear way in or out).
    /// Index into [`REASON_FAMILIES`].
    pub(crate) fn family(&self) -> usize {
        match self {
            Self::Reach => 0,
            Self::Range(_) | Self::Tilt => 1,
            Self::Singular | Self::Branch => 2,
            Self::Floor(_) | Self::Collision(_) => 3,
            Self::Access(_) => 4,
        }
    }

    /// The same failure met on the way into or out of a target feasible in itself.
    pub fn on_the_way(self) -> Self {
        Self::Access(match self {
            Self::Reach => "reach",
            Self::Range(j) => JOINT_NAMES.get(j).copied().unwrap_or("range"),
            Self::Tilt => "tilt",
            Self::Floor(_) => "floor",
            Self::Collision(part) | Self::Access(part) => part,
            Self::Singular => "singular",
            Self::Branch => "branch",
        })
    }
}

/// q5 this near 0 or ±180° is the wrist singularity (1°): axes 4 and 6 line up, q4 turns 57
/// times as fast as the needle direction, and on the line it is undefined. Poses and straight
/// moves keep out of it.
pub const SINGULAR_MARGIN: f64 = std::f64::consts::PI / 180.0;

/// Whether q5 of `q` is within [`SINGULAR_MARGIN`] of a straight wrist (0, or ±180° on arms whose
/// wrist turns that far).
pub(crate) fn wrist_singular(q: &Joints) -> bool {
    let q5 = q[4].abs();
    q5 < SINGULAR_MARGIN || (std::f64::consts::PI - q5).abs() < SINGULAR_MARGIN
}

impl fmt::Display for Infeasible {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Reach => write!(f, "reach"),
            Self::Range(j) => write!(f, "range:q{}", j + 1),
            Self::Tilt => write!(f, "tilt"),
            Self::Floor(part) => write!(f, "floor:{part}"),
            Self::Collision(part) => write!(f, "collision:{part}"),
            Self::Singular => write!(f, "singular"),
            Self::Branch => write!(f, "branch"),
            Self::Access(what) => write!(f, "access:{what}"),
        }
    }
}

/// The least tilt allowance: a "0°" cone still accepts rounding of the needle direction.
pub const MIN_TILT: f64 = 0.1 * std::f64::consts::PI / 180.0;

/// Feasibility settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeasibilityOptions {
    /// Allowed angle between needle and desired direction, radians (default 0, which means
    /// [`MIN_TILT`]).
    pub max_tilt: f64,
    /// Tip-to-target distance still on the target, metres (default 1e-6).
    pub reach_tol: f64,
}

impl Default for FeasibilityOptions {
    fn default() -> Self {
        Self { max_tilt: 0.0, reach_tol: 1e-6 }
    }
}

/// Name of posed capsule `link` of `robot` (the needle after the links).
fn part_name(robot: &Robot, link: usize) -> &'static str {
    robot.capsules.get(link).map_or(NEEDLE, |c| c.name)
}

/// The first part (from the base outwards, then the needle) that reaches below the floor, capsule
/// radii grown by `inflate`. The base (frame 0) stands on the floor and is not checked.
fn floor_reason(robot: &Robot, frames: &Frames, inflate: f64) -> Option<Infeasible> {
    for c in robot.posed_capsules(frames, true) {
        let z = c.capsule.a.z.min(c.capsule.b.z) - c.capsule.radius - inflate;
        if c.frame > 0 && z < 0.0 {
            return Some(Infeasible::Floor(part_name(robot, c.link)));
        }
    }
    if frames.tool_tip(&robot.tool).z < 0.0 {
        return Some(Infeasible::Floor(NEEDLE));
    }
    None
}

/// Floor and object checks of the posed robot, capsule radii grown by `inflate` (metres). The base
/// (frame 0) stands on the floor and is only checked against the object. Floor first for every
/// part, then collisions, both from the base outwards, then the needle.
pub fn collision_reason(
    robot: &Robot,
    collider: Option<&Collider>,
    frames: &Frames,
    inflate: f64,
) -> Option<Infeasible> {
    // The robot's capsules run from the base outwards and the needle comes last (see
    // the arm file), so the first part found is the innermost; nothing is collected per check.
    if let Some(reason) = floor_reason(robot, frames, inflate) {
        return Some(reason);
    }
    let collider = collider?;
    robot.posed_capsules(frames, true).find_map(|c| {
        let grown = Capsule { radius: c.capsule.radius + inflate, ..c.capsule };
        let touches = if is_needle(robot, &c) {
            collider.needle_touches(&grown)
        } else {
            collider.capsule_touches(&grown)
        };
        touches.then(|| Infeasible::Collision(part_name(robot, c.link)))
    })
}

/// True for the needle among the posed capsules (it comes after the links).
fn is_needle(robot: &Robot, c: &PosedCapsule) -> bool {
    c.link == robot.capsules.len()
}

/// Reach, range and tilt of pose `q` for the target (tip at `tip`, needle along `axis`): the
/// pose's frames when it passes them, else the first failure.
fn kinematic_check(
    robot: &Robot,
    q: &Joints,
    tip: &Point3<f64>,
    axis: &Vector3<f64>,
    opts: &FeasibilityOptions,
) -> Result<Frames, Infeasible> {
    let frames = robot.chain.forward(q);
    let miss = (frames.tool_tip(&robot.tool) - tip).norm();
    if miss.is_nan() || miss > opts.reach_tol {
        return Err(Infeasible::Reach);
    }
    if let Some(j) = first_out_of_range(&robot.chain, q) {
        return Err(Infeasible::Range(j));
    }
    if wrist_singular(q) {
        return Err(Infeasible::Singular);
    }
    let Some(desired) = axis.try_normalize(1e-12) else { return Err(Infeasible::Tilt) };
    let tilt = frames.tool_axis(&robot.tool).dot(&desired).clamp(-1.0, 1.0).acos();
    if tilt.is_nan() || tilt > opts.max_tilt.max(MIN_TILT) {
        return Err(Infeasible::Tilt);
    }
    Ok(frames)
}

/// The first reason pose `q` cannot serve the target (tip at `tip`, needle along `axis`), or
/// `None` when it is feasible.
pub fn pose_reason(
    robot: &Robot,
    collider: Option<&Collider>,
    q: &Joints,
    tip: &Point3<f64>,
    axis: &Vector3<f64>,
    opts: &FeasibilityOptions,
) -> Option<Infeasible> {
    match kinematic_check(robot, q, tip, axis, opts) {
        Ok(frames) => collision_reason(robot, collider, &frames, 0.0),
        Err(reason) => Some(reason),
    }
}

/// Every pose of a needle target by branch (numbering of the arm's closed form, [`super::ik`]), each either
/// feasible or with its first reason; q6 is chosen near `q6_near`.
pub fn target_poses(
    robot: &Robot,
    collider: Option<&Collider>,
    tip: &Point3<f64>,
    axis: &Vector3<f64>,
    q6_near: f64,
    opts: &FeasibilityOptions,
) -> [Result<Joints, Infeasible>; BRANCHES] {
    let branches = robot.solve_needle(tip, axis, q6_near);
    branches.map(|b| {
        let q = b.ok_or(Infeasible::Reach)?;
        pose_reason(robot, collider, &q, tip, axis, opts).map_or(Ok(q), Err)
    })
}

/// Like [`any_feasible_pose`], but only what the distance field settles: a pose with a capsule
/// within the field's error of the surface counts as touching. So the answer is "feasible with a
/// margin of about a field cell (under 1 % of the object's size)": never feasible when the exact
/// test says otherwise, and several times cheaper where links pass close to the object.
pub fn settled_feasible_pose(
    robot: &Robot,
    collider: Option<&Collider>,
    tip: &Point3<f64>,
    axis: &Vector3<f64>,
    aims: &[Vector3<f64>],
    opts: &FeasibilityOptions,
    first: usize,
) -> Option<(usize, Joints)> {
    first_feasible_pose(robot, collider, tip, axis, aims, opts, first, SETTLED_EXACT_RADIUS)
}

/// A feasible pose of a needle target (tip at `tip`, desired needle direction `axis`), if it has
/// one, and its index `aim · 8 + branch`. The needle is aimed along each of `aims` in turn (only
/// along `axis` when empty; aims off `axis` serve a tilt cone), every branch of each, q6 near 0
/// (the roll about the needle moves no capsule). Candidates are tried from index `first` on,
/// cyclically: starting where the previous target of a path succeeded usually ends the search at
/// once. The answer to "is any pose feasible" is exact and independent of `first`; to get it
/// cheaply the collision checks go in two passes: the distance field settles most capsules, and
/// the exact mesh test runs only for poses the field left open, and only when no pose was
/// settled feasible by the field alone.
pub fn any_feasible_pose(
    robot: &Robot,
    collider: Option<&Collider>,
    tip: &Point3<f64>,
    axis: &Vector3<f64>,
    aims: &[Vector3<f64>],
    opts: &FeasibilityOptions,
    first: usize,
) -> Option<(usize, Joints)> {
    first_feasible_pose(robot, collider, tip, axis, aims, opts, first, f64::INFINITY)
}

/// Capsules up to this radius (the needle and the flange, metres) get the exact test in
/// [`settled_feasible_pose`]: the needle runs close to the surface by design.
const SETTLED_EXACT_RADIUS: f64 = 0.03;

/// A pose the field left open: its index, its joints, and the capsules only the exact test can
/// settle, each with whether it is the needle.
type OpenPose = (usize, Joints, Vec<(Capsule, bool)>);

/// [`any_feasible_pose`] (every capsule the field leaves open gets the exact test) or
/// [`settled_feasible_pose`] (only those up to `exact_radius`; larger open ones count as touching).
#[allow(clippy::too_many_arguments)]
fn first_feasible_pose(
    robot: &Robot,
    collider: Option<&Collider>,
    tip: &Point3<f64>,
    axis: &Vector3<f64>,
    aims: &[Vector3<f64>],
    opts: &FeasibilityOptions,
    first: usize,
    exact_radius: f64,
) -> Option<(usize, Joints)> {
    let aims = if aims.is_empty() { std::slice::from_ref(axis) } else { aims };
    let count = aims.len() * BRANCHES;
    let mut solvers: Vec<Option<NeedleSolver>> = vec![None; aims.len()];
    let mut open: Vec<OpenPose> = Vec::new();
    for k in 0..count {
        let index = (first + k) % count;
        let (aim, branch) = (index / BRANCHES, index % BRANCHES);
        let solver = solvers[aim].get_or_insert_with(|| robot.needle_solver(tip, &aims[aim], 0.0));
        let Some(q) = solver.branch(branch) else { continue };
        // Ranges first: they need no forward kinematics, and most poses that fail, fail there.
        if first_out_of_range(&robot.chain, &q).is_some() {
            continue;
        }
        let Ok(frames) = kinematic_check(robot, &q, tip, axis, opts) else { continue };
        if floor_reason(robot, &frames, 0.0).is_some() {
            continue;
        }
        let Some(collider) = collider else { return Some((index, q)) };
        let mut near = Vec::new();
        let mut touches = false;
        for c in robot.posed_capsules(&frames, true) {
            let needle = is_needle(robot, &c);
            let settled = if needle {
                collider.needle_touches_by_field(&c.capsule)
            } else {
                collider.capsule_touches_by_field(&c.capsule)
            };
            match settled {
                Some(true) => {
                    touches = true;
                    break;
                }
                Some(false) => {}
                None if c.capsule.radius <= exact_radius => near.push((c.capsule, needle)),
                None => {
                    touches = true;
                    break;
                }
            }
        }
        if touches {
            continue;
        }
        if near.is_empty() {
            return Some((index, q));
        }
        open.push((index, q, near));
    }
    let collider = collider?;
    let touches = |(c, needle): &(Capsule, bool)| {
        if *needle {
            collider.needle_touches(c)
        } else {
            collider.capsule_touches(c)
        }
    };
    open.into_iter().find(|(_, _, near)| !near.iter().any(touches)).map(|(index, q, _)| (index, q))
}

/// For each joint, a bound on the distance of any point it moves (link capsules, the needle and
/// tip) from its axis: from a point on the axis (the origin of the frame carrying it) through the
/// link offsets to the capsule's frame (triangle inequality; the joint's own `d` runs along its
/// axis and adds nothing), plus the capsule's farthest end and its radius.
pub fn sweep_radii(robot: &Robot) -> Joints {
    let links = &robot.chain.joints;
    // Bound on the distance from axis j to the origin of frame f (> j).
    let reach =
        |j: usize, f: usize| links[j].a.abs() + links[j + 1..f].iter().map(|l| l.a.hypot(l.d)).sum::<f64>();
    std::array::from_fn(|j| {
        let needle = reach(j, JOINTS) + robot.tool.reach() + robot.needle_radius;
        robot
            .capsules
            .iter()
            .filter(|c| c.frame > j)
            .map(|c| reach(j, c.frame) + c.a.coords.norm().max(c.b.coords.norm()) + c.radius)
            .fold(needle, f64::max)
    })
}

/// Sweep settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// Largest distance any robot point moves between two checked samples, metres (default 2 mm).
    pub max_step: f64,
    /// Capsules are grown by this much at every sample (default 0). With `max_step / 2` every
    /// point of the motion lies within the grown capsules of the nearest sample, so a clear answer
    /// covers the whole move, not only the samples.
    pub inflate: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self { max_step: 0.002, inflate: 0.0 }
    }
}

/// The first colliding sample of a joint-space move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepHit {
    /// Interpolation parameter of the sample, 0 at `from`, 1 at `to`.
    pub t: f64,
    /// The joints there.
    pub q: Joints,
    /// What touches.
    pub reason: Infeasible,
}

/// Number of intervals the move `from → to` is cut into so that no point moves more than
/// `max_step` within one: Σ |Δq_j| · r_j over the joints bounds every point's path length.
pub fn sweep_intervals(radii: &Joints, from: &Joints, to: &Joints, max_step: f64) -> usize {
    let travel: f64 = (0..JOINTS).map(|j| (to[j] - from[j]).abs() * radii[j]).sum();
    ((travel / max_step).ceil() as usize).max(1)
}

/// Checks the straight joint-space move `from → to` (both ends included) for floor and object
/// contacts and returns the first sample that has one. Ranges are not checked: the move between
/// two in-range poses stays in range.
pub fn swept_collision(
    robot: &Robot,
    collider: Option<&Collider>,
    from: &Joints,
    to: &Joints,
    opts: &SweepOptions,
) -> Option<SweepHit> {
    let n = sweep_intervals(&sweep_radii(robot), from, to, opts.max_step);
    (0..=n).find_map(|k| {
        let t = k as f64 / n as f64;
        let q: Joints = std::array::from_fn(|j| from[j] + (to[j] - from[j]) * t);
        let frames = robot.chain.forward(&q);
        collision_reason(robot, collider, &frames, opts.inflate).map(|reason| SweepHit { t, q, reason })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::collision::tests::box_mesh;
    use crate::robot::Robot;

    /// The cube cut along y = 0.
    fn cube() -> Collider {
        let (v, t) = box_mesh(Point3::new(0.3, 0.0, 0.3), Vector3::repeat(0.075));
        Collider::new(&v, &t).expect("closed cube").with_slit(&Vector3::y(), 0.0)
    }

    #[test]
    fn reasons_display_as_documented() {
        assert_eq!(Infeasible::Reach.to_string(), "reach");
        assert_eq!(Infeasible::Range(2).to_string(), "range:q3");
        assert_eq!(Infeasible::Collision("upper_arm").to_string(), "collision:upper_arm");
        assert_eq!(Infeasible::Collision(NEEDLE).to_string(), "collision:needle");
        assert_eq!(Infeasible::Floor("wrist").to_string(), "floor:wrist");
    }

    #[test]
    fn the_top_of_the_cube_from_above_is_feasible() {
        let robot = Robot::default();
        let c = cube();
        let tip = Point3::new(0.3, 0.0, 0.375);
        let poses = target_poses(&robot, Some(&c), &tip, &-Vector3::z(), 0.0, &Default::default());
        let q = poses[0].expect("the home-like branch is feasible");
        assert!(
            (q[1] - Robot::default().home[1]).abs() < 0.5 && (q[4] - Robot::default().home[4]).abs() < 0.5,
            "{q:?}"
        );
        // 5 cm deep in the slit (the plane y = 0) the needle is cutting: allowed. Tilted 1° out of
        // that plane it has points up to 0.9 mm off it inside the cube: a collision, as a
        // link's is. Without a slit the whole needle is checked, its tip included.
        let deep = tip - Vector3::z() * 0.05;
        let poses = target_poses(&robot, Some(&c), &deep, &-Vector3::z(), 0.0, &Default::default());
        assert!(poses[0].is_ok(), "{:?}", poses[0]);
        let tilted = Vector3::new(0.0, 1f64.to_radians().sin(), -1f64.to_radians().cos());
        let poses = target_poses(&robot, Some(&c), &deep, &tilted, 0.0, &Default::default());
        assert_eq!(poses[0], Err(Infeasible::Collision(NEEDLE)));
        let (v, t) = box_mesh(Point3::new(0.3, 0.0, 0.3), Vector3::repeat(0.075));
        let uncut = Collider::new(&v, &t).expect("closed cube");
        let poses = target_poses(&robot, Some(&uncut), &tip, &-Vector3::z(), 0.0, &Default::default());
        assert_eq!(poses[0], Err(Infeasible::Collision(NEEDLE)));
    }

    #[test]
    fn the_plane_deviation_of_the_needle_is_its_farthest_point_inside() {
        let c = cube();
        // A needle from (0.3, 0.02, 0.40) down to (0.3, 0.001, 0.34): inside the cube (z < 0.375)
        // from z = 0.375 down, where y = 0.001 + 0.019·(0.375 − 0.34)/0.06.
        let (a, b) = (Point3::new(0.3, 0.02, 0.40), Point3::new(0.3, 0.001, 0.34));
        let needle = Capsule { a, b, radius: 0.0 };
        let entry = 0.001 + 0.019 * (0.375 - 0.34) / 0.06;
        let d = c.needle_plane_deviation(&needle, true);
        assert!((d - entry).abs() <= 2e-9, "{d} vs {entry}");
        assert!(c.needle_touches(&needle));
        // Within the slit: the tip's own distance.
        let flat = Capsule { a: Point3::new(0.3, 0.0, 0.40), b: Point3::new(0.3, 5e-5, 0.34), radius: 0.0 };
        assert!((c.needle_plane_deviation(&flat, true) - 5e-5).abs() < 2e-9);
        assert!(!c.needle_touches(&flat));
    }

    #[test]
    fn any_feasible_pose_agrees_with_the_branches_and_the_settled_check_never_exceeds_it() {
        let robot = Robot::default();
        let c = cube();
        let mut rng = crate::rng::SplitMix64::new(3);
        let (mut some, mut settled) = (0, 0);
        for _ in 0..300 {
            let tip = Point3::new(rng.range(0.2, 0.4), rng.range(-0.1, 0.1), rng.range(0.2, 0.4));
            let axis = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0));
            let opts = FeasibilityOptions::default();
            let poses = target_poses(&robot, Some(&c), &tip, &axis, 0.0, &opts);
            let first = (rng.next_u64() % 8) as usize;
            let any = any_feasible_pose(&robot, Some(&c), &tip, &axis, &[], &opts, first);
            assert_eq!(any.is_some(), poses.iter().any(Result::is_ok), "{tip} {axis}");
            if let Some((b, q)) = any {
                assert_eq!(poses[b], Ok(q));
                some += 1;
            }
            if let Some((b, q)) = settled_feasible_pose(&robot, Some(&c), &tip, &axis, &[], &opts, first) {
                assert_eq!(poses[b], Ok(q));
                settled += 1;
            }
        }
        assert!(some > 0 && settled <= some, "{settled} settled of {some}");
    }

    #[test]
    fn the_cube_bottom_from_below_is_infeasible_in_every_branch() {
        let robot = Robot::default();
        let c = cube();
        let tip = Point3::new(0.3, 0.0, 0.225);
        let axis = Vector3::z();
        let poses = target_poses(&robot, Some(&c), &tip, &axis, 0.0, &Default::default());
        let solved = robot.solve_needle(&tip, &axis, 0.0);
        for (b, (result, q)) in poses.iter().zip(&solved).enumerate() {
            let reason = result.expect_err("no branch may be feasible");
            // The reason is the true first failure of that branch.
            match reason {
                Infeasible::Reach => assert!(q.is_none()),
                Infeasible::Range(j) => assert_eq!(first_out_of_range(&robot.chain, &q.unwrap()), Some(j)),
                Infeasible::Floor(_) | Infeasible::Collision(_) => {
                    let q = q.unwrap();
                    assert_eq!(first_out_of_range(&robot.chain, &q), None);
                    let frames = robot.chain.forward(&q);
                    let (Infeasible::Floor(name) | Infeasible::Collision(name)) = reason else {
                        unreachable!()
                    };
                    let part =
                        robot.posed_capsules(&frames, true).find(|p| part_name(&robot, p.link) == name);
                    let part = part.expect("named part exists");
                    if let Infeasible::Collision(_) = reason {
                        assert!(c.capsule_touches_mesh(&part.capsule), "branch {b}: {reason}");
                    }
                }
                Infeasible::Tilt => panic!("analytic poses have no tilt"),
                Infeasible::Singular => assert!(wrist_singular(&q.unwrap())),
                Infeasible::Branch | Infeasible::Access(_) => panic!("a pose alone has no moves: {reason}"),
            }
        }
    }

    #[test]
    fn given_poses_that_miss_are_reach_and_tilt() {
        let robot = Robot::default();
        let home = robot.home_pose();
        let (tip, axis) = (home.tip, home.axis.expect("home has an axis"));
        let opts = FeasibilityOptions::default();
        assert_eq!(pose_reason(&robot, None, &Robot::default().home, &tip, &axis, &opts), None);
        let off = tip + Vector3::x() * 1e-3;
        assert_eq!(
            pose_reason(&robot, None, &Robot::default().home, &off, &axis, &opts),
            Some(Infeasible::Reach)
        );
        let tilted = (axis + Vector3::x() * 0.01).normalize(); // 0.57°
        assert_eq!(
            pose_reason(&robot, None, &Robot::default().home, &tip, &tilted, &opts),
            Some(Infeasible::Tilt)
        );
        let cone = FeasibilityOptions { max_tilt: 1f64.to_radians(), ..opts };
        assert_eq!(pose_reason(&robot, None, &Robot::default().home, &tip, &tilted, &cone), None);
        let mut q = Robot::default().home;
        q[2] = 1.5;
        let frames = robot.chain.forward(&q);
        let (t, a) = (frames.tool_tip(&robot.tool), frames.tool_axis(&robot.tool));
        assert_eq!(pose_reason(&robot, None, &q, &t, &a, &opts), Some(Infeasible::Range(2)));
    }

    #[test]
    fn reaching_down_to_the_floor_is_caught() {
        let robot = Robot::default();
        // Needle straight down to a tip on the floor: the tip is fine at z = 0, lower is not.
        let tip = Point3::new(0.4, 0.0, -0.01);
        let poses = target_poses(&robot, None, &tip, &-Vector3::z(), 0.0, &Default::default());
        assert!(poses.iter().all(|p| matches!(p, Err(Infeasible::Floor(_) | Infeasible::Range(_)))));
        assert!(poses.contains(&Err(Infeasible::Floor(NEEDLE))), "{poses:?}");
    }

    #[test]
    fn sweep_radii_bound_every_point() {
        let robot = Robot::default();
        let radii = sweep_radii(&robot);
        let mut rng = crate::rng::SplitMix64::new(3);
        for _ in 0..500 {
            let q: Joints = std::array::from_fn(|i| {
                rng.range(
                    Robot::default().chain.joints[i].range.min,
                    Robot::default().chain.joints[i].range.max,
                )
            });
            let frames = robot.chain.forward(&q);
            let tip = frames.tool_tip(&robot.tool);
            for (j, &radius) in radii.iter().enumerate() {
                let (p, k) = frames.joint_axis(j);
                let from_axis = |x: &Point3<f64>| (x - p - k * k.dot(&(x - p))).norm();
                assert!(from_axis(&tip) <= radius + 1e-12, "joint {j}");
                for c in robot.posed_capsules(&frames, true).filter(|c| c.frame > j) {
                    let far = from_axis(&c.capsule.a).max(from_axis(&c.capsule.b)) + c.capsule.radius;
                    assert!(far <= radius + 1e-12, "joint {j}");
                }
            }
        }
    }

    #[test]
    fn a_sweep_through_a_box_is_caught_and_a_clear_one_is_not() {
        let robot = Robot::default();
        // At all-zero joints the forearm and needle point forward at z = 0.63 m, the tip reaching
        // x = 0.524 m; the box sits across that line, so the waist turn from −1 to +1 rad crosses it.
        let (v, t) = box_mesh(Point3::new(0.45, 0.0, 0.63), Vector3::repeat(0.03));
        let c = Collider::new(&v, &t).expect("closed box");
        let a = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let b = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        for q in [a, b] {
            assert_eq!(collision_reason(&robot, Some(&c), &robot.chain.forward(&q), 0.0), None);
        }
        let opts = SweepOptions::default();
        let hit = swept_collision(&robot, Some(&c), &a, &b, &opts).expect("crosses the box");
        assert!(hit.t > 0.0 && hit.t < 0.5, "{hit:?}");
        assert!(
            matches!(hit.reason, Infeasible::Collision("wrist" | "flange" | "forearm" | NEEDLE)),
            "{hit:?}"
        );
        let away = [1.5, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert_eq!(swept_collision(&robot, Some(&c), &b, &away, &opts), None);
        // The sample spacing holds: consecutive samples move the tip at most max_step.
        let n = sweep_intervals(&sweep_radii(&robot), &a, &b, opts.max_step);
        let tip = |t: f64| robot.tip(&std::array::from_fn(|j| a[j] + (b[j] - a[j]) * t));
        for k in 0..n {
            assert!((tip((k + 1) as f64 / n as f64) - tip(k as f64 / n as f64)).norm() <= opts.max_step);
        }
    }

    #[test]
    fn timing_per_check() {
        // Printed with --nocapture; the figures go into the module notes.
        let robot = Robot::default();
        let (v, t) = crate::robot::collision::tests::sphere_mesh(Point3::new(0.3, 0.0, 0.3), 0.075, 64);
        let c = Collider::new(&v, &t).expect("closed sphere");
        let mut rng = crate::rng::SplitMix64::new(11);
        let targets: Vec<_> = (0..200)
            .map(|_| {
                let n = Vector3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.range(-1.0, 1.0))
                    .normalize();
                (Point3::new(0.3, 0.0, 0.3) + n * 0.075, -n)
            })
            .collect();
        let start = std::time::Instant::now();
        let mut feasible = 0;
        for (tip, axis) in &targets {
            let poses = target_poses(&robot, Some(&c), tip, axis, 0.0, &Default::default());
            feasible += poses.iter().filter(|p| p.is_ok()).count();
        }
        let per_target = start.elapsed().as_secs_f64() * 1e6 / targets.len() as f64;
        println!("target_poses: {per_target:.1} µs per target (8 branches), {feasible} feasible poses");
    }
}
