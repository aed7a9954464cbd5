//! Where to put the object so the robot can cut most of it. The cut targets are rigid with the
//! object, so a candidate placement (centre, yaw) only moves them and the one canonical solid
//! ([`Collider::placed`]) and asks the closed-form IK whether any pose of each target is feasible.
//! A coarse lattice on every k-th target finds the promising regions, a pattern search on all
//! targets climbs them, and the answer is the most robust placement near the best share: the one
//! whose worst share within ±25 mm and ±15° is highest. A turntable ORs each target over its angles.

use std::f64::consts::TAU;

use nalgebra::{Point3, Vector3};

mod lattice;

use super::Placement;
use crate::cut::CutResult;
use crate::mesh::PreparedMesh;
use crate::path::{build_path, PathOptions, ToolPose};
use crate::plane::Plane;
use crate::robot::cell::Positioner;
use crate::robot::{Collider, FeasibilityOptions, Robot};
use lattice::{cone_rings, Counter, Evaluator, Key, Memo};
use rayon::prelude::*;

/// A cut target: tip position and needle direction (unit, into the material).
pub type NeedleTarget = (Point3<f64>, Vector3<f64>);

/// The object as the search sees it: its solid in the canonical frame (centroid at the origin,
/// scaled, file axes) and the two numbers the constraints need.
#[derive(Debug, Clone)]
pub struct SearchObject {
    /// Scale and centroid; the search fills in centre and yaw.
    pub base: Placement,
    /// The solid, canonical frame.
    pub collider: Collider,
    /// Radius of a ball about the canonical origin that holds every vertex, metres.
    pub radius: f64,
    /// Lowest canonical z of a vertex, metres (yaw turns about z, so it holds for every yaw).
    pub min_z: f64,
}

impl SearchObject {
    /// The lowest centroid height that keeps the object above the floor however `positioner`
    /// holds it, metres: its lowest point's depth below the centroid, or, on a positioner that
    /// tilts it, its bounding ball's radius.
    pub fn floor_height(&self, positioner: &Positioner) -> f64 {
        if positioner.tilts() {
            self.radius
        } else {
            -self.min_z
        }
    }
}

impl SearchObject {
    /// From the solid and the vertices it was built from, both in the canonical frame of `base`.
    pub fn new(base: Placement, collider: Collider, vertices: &[Point3<f64>]) -> Self {
        let radius = vertices.iter().map(|p| p.coords.norm()).fold(0.0, f64::max);
        let min_z = vertices.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        Self { base, collider, radius, min_z: if min_z.is_finite() { min_z } else { 0.0 } }
    }

    /// From a prepared (closed, outward) mesh, scaled and centred as `base` says, cut along
    /// `plane` (file coordinates).
    pub fn from_prepared(prepared: &PreparedMesh, base: Placement, plane: &Plane) -> Result<Self, String> {
        let vertices: Vec<Point3<f64>> = prepared.mesh.positions.iter().map(|p| base.canonical(p)).collect();
        Ok(Self::uncut(base, &vertices, &prepared.mesh.triangles)?.cut_along(plane))
    }

    /// From the vertices of a closed, outward mesh in the canonical frame of `base`, with no
    /// slit: [`SearchObject::cut_along`] gives the same solid cut along any plane at no cost.
    pub fn uncut(base: Placement, vertices: &[Point3<f64>], triangles: &[[u32; 3]]) -> Result<Self, String> {
        let collider = Collider::of_outward_solid(vertices, triangles, Point3::origin())
            .map_err(|e| format!("collision model: {e}"))?;
        Ok(Self::new(base, collider, vertices))
    }

    /// The same object with the needle's slit along `plane` (file coordinates).
    pub fn cut_along(&self, plane: &Plane) -> Self {
        // The cut plane in the canonical frame: the same normal, the offset of a file point on it.
        let on_plane = Point3::from(plane.normal * plane.offset);
        let offset = plane.normal.dot(&self.base.canonical(&on_plane).coords);
        Self { collider: self.collider.with_slit(&plane.normal, offset), ..self.clone() }
    }
}

/// The cut targets of `cut` (file frame, halving plane normal `normal`) in the canonical frame of
/// `base`, resampled at `spacing` as the pipeline's path does. The start of each loop is repeated
/// at its end, as the path visits it.
pub fn canonical_targets(
    base: &Placement,
    cut: &CutResult,
    normal: &Vector3<f64>,
    spacing: f64,
) -> Vec<NeedleTarget> {
    // Home only shapes the non-cut targets.
    let home = ToolPose { tip: Point3::origin(), axis: None };
    let options = PathOptions { spacing, ..PathOptions::default() };
    let path = build_path(&base.canonical_loops(&cut.loops), normal, &home, &options);
    path.cut_targets().into_iter().map(|t| (t.position, t.direction)).collect()
}

/// Settings of the search. The lattice is `step` in x, y, z (z counted up from the lowest centre
/// the floor allows) and `yaw_step` in yaw; every other lattice quantity is in lattice steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementOptions {
    /// What counts as a feasible pose.
    pub feasibility: FeasibilityOptions,
    /// Centre lattice step, metres (default 12.5 mm).
    pub step: f64,
    /// Yaw lattice step, radians (default 7.5°; rounded so a whole turn is a whole number of steps).
    pub yaw_step: f64,
    /// The coarse pass uses every this many lattice steps (default 4: 50 mm, 30°).
    pub coarse: i32,
    /// The coarse pass checks every k-th target, k chosen so at most this many (default 40).
    pub coarse_targets: usize,
    /// Best coarse cells, one per neighbourhood, that the pattern search starts from (default 6).
    pub starts: usize,
    /// Placements within this many percentage points of the best share are candidates (default 3).
    pub tolerance_pct: f64,
    /// Half-width of the robustness neighbourhood in lattice steps (default 2: ±25 mm, ±15°).
    pub robust_steps: i32,
    /// Candidates whose neighbourhoods are evaluated at most, best share first (default 12).
    pub max_candidates: usize,
    /// Candidates whose worst share is within this many percentage points of the most robust
    /// one's are ranked too (default 2): a target feasible alone may still have no clear way in
    /// or out, so the plan of the most robust placement can execute fewer targets than one
    /// nearly as robust. [`rank_placements`] returns them, most robust first.
    pub robust_tolerance_pct: f64,
    /// Horizontal gap kept between the object's bounding ball and the base housing, metres
    /// (default 0).
    pub base_clearance: f64,
}

impl Default for PlacementOptions {
    fn default() -> Self {
        Self {
            feasibility: FeasibilityOptions::default(),
            step: 0.0125,
            yaw_step: 7.5f64.to_radians(),
            coarse: 4,
            coarse_targets: 40,
            starts: 6,
            tolerance_pct: 3.0,
            robust_steps: 2,
            max_candidates: 12,
            robust_tolerance_pct: 2.0,
            base_clearance: 0.0,
        }
    }
}

/// The chosen placement and what it scores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementChoice {
    /// Scale and centroid of the object, centre and yaw found (yaw 0 on a turntable).
    pub placement: Placement,
    /// Targets feasible there (on a turntable: at some table angle).
    pub feasible: usize,
    /// Targets in all.
    pub targets: usize,
    /// `feasible / targets` in % (100 without targets), exact.
    pub share_pct: f64,
    /// Least share in its robustness neighbourhood, %, from the search's settled counts (large
    /// links within about a field cell of the object count as touching): a lower bound.
    pub worst_pct: f64,
    /// Best settled share of any placement the search evaluated on all targets, %.
    pub best_pct: f64,
    /// Placements evaluated on all targets.
    pub candidates_evaluated: usize,
    /// Placements evaluated on the coarse subsample.
    pub coarse_evaluated: usize,
}

/// Rounds of the pattern search at most (each moves every start by one step or halves its step).
const MAX_ROUNDS: usize = 64;

/// Neighbourhood points evaluated between two checks of whether a candidate already lost.
const HOOD_CHUNK: usize = 16;

/// Searches centre and yaw (centre only on a `positioner` that turns the object, where a
/// target counts when it is feasible at some positioner setting) for the placement that lets the most
/// cut targets be cut:
///
/// 1. every lattice point of the coarse grid (`coarse` steps apart, on the rays ahead and to the
///    sides of the robot, see `coarse_lattice`) that meets the constraints is scored on every
///    k-th target;
/// 2. from the best coarse points, no two in one coarse cell, a pattern search on all targets
///    moves to the best of the ±s neighbours along each axis while that improves, halving s
///    from `coarse / 2` down to one step;
/// 3. every placement scored on all targets within `tolerance_pct` of the best is a candidate,
///    and the winner has the highest worst share over its neighbourhood (the lattice points at
///    0 and ±`robust_steps` in each coordinate; a neighbour below the floor rests on it, one that
///    breaks another constraint is left out), then the lowest `cost`, then the higher share, then the
///    smaller yaw and the centre nearer the arm's default object centre.
///
/// Deterministic: every count is a pure function of its placement and ties are broken by total
/// orders. `None` when no lattice placement meets the constraints.
pub fn search_placement(
    robot: &Robot,
    object: &SearchObject,
    targets: &[NeedleTarget],
    opts: &PlacementOptions,
    positioner: &Positioner,
    cost: Option<&dyn Fn(&Placement) -> f64>,
) -> Option<PlacementChoice> {
    rank_placements(robot, object, targets, opts, positioner, cost).into_iter().next()
}

/// The placements [`search_placement`] chooses between: its choice first, then every candidate
/// whose worst share is within [`PlacementOptions::robust_tolerance_pct`] of it, by worst share,
/// then cost, then share and preference. Empty when no lattice placement meets the constraints.
pub fn rank_placements(
    robot: &Robot,
    object: &SearchObject,
    targets: &[NeedleTarget],
    opts: &PlacementOptions,
    positioner: &Positioner,
    cost: Option<&dyn Fn(&Placement) -> f64>,
) -> Vec<PlacementChoice> {
    let eval = evaluator(robot, object, targets, opts, positioner, false);
    let count = |k: Key, subset: &[usize]| eval.count(k, subset);
    let mut ranked = search_with(&eval, &count, targets.len(), cost);
    // The share reported is exact; the search compared settled counts, which never exceed it.
    let exact = Evaluator { exact: true, angles: eval.angles.clone(), cone: eval.cone.clone(), ..eval };
    let all: Vec<usize> = (0..targets.len()).collect();
    for choice in &mut ranked {
        let p = choice.placement;
        choice.feasible = exact.count_pose(p.centre, p.yaw, &all) as usize;
        choice.share_pct = pct(choice.feasible as u32, targets.len());
    }
    ranked
}

/// The counter of feasible targets for these settings; `exact` decides every collision exactly,
/// else only what the distance field settles (the search's own counts).
fn evaluator<'a>(
    robot: &'a Robot,
    object: &'a SearchObject,
    targets: &'a [NeedleTarget],
    opts: &'a PlacementOptions,
    positioner: &Positioner,
    exact: bool,
) -> Evaluator<'a> {
    Evaluator {
        robot,
        object,
        targets,
        opts,
        positioner: *positioner,
        angles: positioner.settings(),
        turntable: positioner.turns(),
        exact,
        cone: cone_rings(opts.feasibility.max_tilt),
        yaw_divisions: ((TAU / opts.yaw_step).round() as i32).max(1),
        z_floor: object.floor_height(positioner),
    }
}

/// Targets a screen scores its lattice on (see [`Screen`]).
const SCREEN_TARGETS: usize = 8;

/// Best lattice points of a screen scored on every target.
const SCREEN_POINTS: usize = 3;

/// A quick estimate of the share [`search_placement`] would find, for comparing many cuts of one
/// object: the coarse lattice at twice the search's spacing (100 mm and 60° by default) scored on
/// at most [`SCREEN_TARGETS`] targets, then every target at its [`SCREEN_POINTS`] best points
/// (settled counts: a lower bound). The lattice depends only on the object's bounds, so it is laid
/// once for every cut.
pub struct Screen {
    opts: PlacementOptions,
    positioner: Positioner,
    keys: Vec<Key>,
}

impl Screen {
    /// The screen of `object` (any cut of it) held by `positioner`.
    pub fn new(
        robot: &Robot,
        object: &SearchObject,
        opts: &PlacementOptions,
        positioner: &Positioner,
    ) -> Self {
        let opts = PlacementOptions { coarse: opts.coarse.max(1) * 2, ..*opts };
        let keys = evaluator(robot, object, &[], &opts, positioner, false).coarse_lattice();
        Self { opts, positioner: *positioner, keys }
    }

    /// The estimated share of `targets` (of `object`, cut along their plane), %; 0 when no lattice
    /// placement meets the constraints.
    pub fn share(&self, robot: &Robot, object: &SearchObject, targets: &[NeedleTarget]) -> f64 {
        let eval = evaluator(robot, object, targets, &self.opts, &self.positioner, false);
        let n = targets.len();
        let subset: Vec<usize> = (0..n).step_by(n.div_ceil(SCREEN_TARGETS).max(1)).collect();
        let counts: Vec<u32> = self.keys.par_iter().map(|&k| eval.count(k, &subset)).collect();
        let mut order: Vec<usize> = (0..self.keys.len()).collect();
        order.sort_by(|&a, &b| counts[b].cmp(&counts[a]).then(eval.preference(self.keys[a], self.keys[b])));
        let all: Vec<usize> = (0..n).collect();
        let best: Vec<u32> = order
            .iter()
            .take(SCREEN_POINTS)
            .map(|&i| self.keys[i])
            .collect::<Vec<_>>()
            .par_iter()
            .map(|&k| eval.count(k, &all))
            .collect();
        best.into_iter().max().map_or(0.0, |c| pct(c, n))
    }
}

/// `count` of `n` in % (100 without targets).
fn pct(count: u32, n: usize) -> f64 {
    if n == 0 {
        100.0
    } else {
        100.0 * count as f64 / n as f64
    }
}

/// The search on any counter (the real one, or a synthetic landscape in the tests).
fn search_with(
    eval: &Evaluator<'_>,
    count: &Counter<'_>,
    n: usize,
    cost: Option<&dyn Fn(&Placement) -> f64>,
) -> Vec<PlacementChoice> {
    let opts = eval.opts;
    let co = opts.coarse.max(1);
    let coarse_keys = eval.coarse_lattice();
    if coarse_keys.is_empty() {
        return Vec::new();
    }
    let stride = n.div_ceil(opts.coarse_targets.max(1)).max(1);
    let mut coarse = Memo::new((0..n).step_by(stride).collect(), count);
    let coarse_counts = coarse.counts(&coarse_keys);
    let mut order: Vec<usize> = (0..coarse_keys.len()).collect();
    order.sort_by(|&a, &b| {
        coarse_counts[b].cmp(&coarse_counts[a]).then(eval.preference(coarse_keys[a], coarse_keys[b]))
    });
    let mut starts: Vec<Key> = Vec::new();
    for k in order.into_iter().map(|i| coarse_keys[i]) {
        if starts.len() >= opts.starts.max(1) {
            break;
        }
        if starts.iter().all(|&s| !eval.within(s, k, co)) {
            starts.push(k);
        }
    }

    let mut full = Memo::new((0..n).collect(), count);
    full.counts(&starts);
    let mut points: Vec<(Key, i32)> = starts.iter().map(|&k| (k, (co / 2).max(1))).collect();
    for _ in 0..MAX_ROUNDS {
        let active: Vec<usize> = (0..points.len()).filter(|&p| points[p].1 > 0).collect();
        if active.is_empty() {
            break;
        }
        let hoods: Vec<Vec<Key>> =
            active.iter().map(|&p| eval.axis_neighbours(points[p].0, points[p].1)).collect();
        full.counts(&hoods.concat());
        for (&p, hood) in active.iter().zip(&hoods) {
            let here = full.counts[&points[p].0];
            let best = hood
                .iter()
                .copied()
                .min_by(|&a, &b| full.counts[&b].cmp(&full.counts[&a]).then(eval.preference(a, b)));
            match best {
                Some(b) if full.counts[&b] > here => points[p].0 = b,
                _ => points[p].1 /= 2,
            }
        }
    }

    let best = full.counts.values().copied().max().unwrap_or(0);
    let threshold = best as f64 - opts.tolerance_pct / 100.0 * n as f64;
    let mut candidates: Vec<(Key, u32)> =
        full.counts.iter().filter(|(_, &c)| c as f64 >= threshold - 1e-9).map(|(&k, &c)| (k, c)).collect();
    candidates.sort_by(|a, b| b.1.cmp(&a.1).then(eval.preference(a.0, b.0)));
    candidates.truncate(opts.max_candidates.max(1));

    let mut best_worst: Option<u32> = None;
    let mut scored: Vec<(Key, u32, u32)> = Vec::new();
    let slack = opts.robust_tolerance_pct.max(0.0) / 100.0 * n as f64;
    let loses = |worst: u32, bar: Option<u32>| bar.is_some_and(|b| (worst as f64) < b as f64 - slack - 1e-9);
    for (key, here) in candidates {
        // The worst share cannot exceed the share itself, and candidates come best share first.
        if loses(here, best_worst) {
            break;
        }
        let hood = eval.neighbourhood(key, opts.robust_steps);
        let mut worst = here;
        for chunk in hood.chunks(HOOD_CHUNK) {
            worst = full.counts(chunk).into_iter().fold(worst, u32::min);
            if loses(worst, best_worst) {
                break;
            }
        }
        if !loses(worst, best_worst) {
            best_worst = Some(best_worst.map_or(worst, |b| b.max(worst)));
            scored.push((key, here, worst));
        }
    }
    let Some(bar) = best_worst else { return Vec::new() };
    let placement = |k: Key| {
        let (centre, yaw) = eval.pose(k);
        eval.object.base.moved(centre, yaw)
    };
    scored.retain(|s| !loses(s.2, Some(bar)));
    let costs: Vec<f64> = scored.iter().map(|s| cost.map_or(0.0, |c| c(&placement(s.0)))).collect();
    // `scored` is in candidate order (share, then preference): a stable sort keeps it among equal
    // worst shares and costs.
    let mut order: Vec<usize> = (0..scored.len()).collect();
    order.sort_by(|&a, &b| scored[b].2.cmp(&scored[a].2).then(costs[a].total_cmp(&costs[b])));
    let pct = |c: u32| pct(c, n);
    order
        .into_iter()
        .map(|i| {
            let (key, here, worst) = scored[i];
            PlacementChoice {
                placement: placement(key),
                feasible: here as usize,
                targets: n,
                share_pct: pct(here),
                worst_pct: pct(worst),
                best_pct: pct(best),
                candidates_evaluated: full.counts.len(),
                coarse_evaluated: coarse.counts.len(),
            }
        })
        .collect()
}

/// Feasible targets at `placement` (its scale and centroid must be `object.base`'s); with
/// a positioner a target counts when it is feasible at some setting of it.
pub fn feasible_count(
    robot: &Robot,
    object: &SearchObject,
    targets: &[NeedleTarget],
    placement: &Placement,
    feasibility: &FeasibilityOptions,
    positioner: &Positioner,
) -> usize {
    let opts = PlacementOptions { feasibility: *feasibility, ..PlacementOptions::default() };
    let eval = evaluator(robot, object, targets, &opts, positioner, true);
    let all: Vec<usize> = (0..targets.len()).collect();
    eval.count_pose(placement.centre, placement.yaw, &all) as usize
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cut::{cut_mesh, DEFAULT_ON_PLANE_EPSILON};
    use crate::path::DEFAULT_SPACING;
    use crate::plane::{find_halving_plane, PlaneMethod};
    use crate::robot::cell::{TILT_TURN, TURNTABLE};

    use std::time::Instant;

    /// A shipped object at 0.15 m with the targets of its volume-halving cut.
    fn shipped(name: &str) -> (SearchObject, Vec<NeedleTarget>) {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("objects").join(format!("{name}.obj"));
        let prepared = crate::mesh::load(&path).expect("shipped objects load");
        let search = find_halving_plane(&prepared.mesh, &prepared.mass, PlaneMethod::Exact, 1);
        let cut = cut_mesh(&prepared, &search.plane, DEFAULT_ON_PLANE_EPSILON).expect("cuts");
        let base = Placement::new(&prepared, 0.15, Robot::default().object_centre);
        let targets = canonical_targets(&base, &cut, &search.plane.normal, DEFAULT_SPACING);
        (SearchObject::from_prepared(&prepared, base, &search.plane).expect("solid"), targets)
    }

    const SHIPPED: [&str; 7] =
        ["uv_sphere", "cube", "bunny", "torus_r3", "teapot", "banana", "hollow_sphere_t0_1"];

    #[test]
    #[ignore = "measurement: prints the chosen shares of the shipped objects in three modes"]
    fn shares_of_the_shipped_objects() {
        let robot = Robot::default();
        let modes: [(&str, PlacementOptions, Positioner); 4] = [
            ("auto", PlacementOptions::default(), Positioner::None),
            (
                "tilt20",
                PlacementOptions {
                    feasibility: FeasibilityOptions { max_tilt: 20f64.to_radians(), ..Default::default() },
                    ..Default::default()
                },
                Positioner::None,
            ),
            ("turntable", PlacementOptions::default(), TURNTABLE),
            ("tilt-turn", PlacementOptions::default(), TILT_TURN),
        ];
        // `PLACEMENT_OBJECTS=bunny,teapot` measures a few only.
        let only = std::env::var("PLACEMENT_OBJECTS").unwrap_or_default();
        let names: Vec<&str> = if only.is_empty() { SHIPPED.to_vec() } else { only.split(',').collect() };
        let objects: Vec<_> = names.iter().map(|n| (n, shipped(n))).collect();
        let mode_filter = std::env::var("PLACEMENT_MODES").unwrap_or_default();
        for (mode, opts, angles) in
            modes.iter().filter(|m| mode_filter.is_empty() || mode_filter.contains(m.0))
        {
            let (mut feasible, mut total) = (0, 0);
            for (name, (object, targets)) in &objects {
                let started = Instant::now();
                let choice =
                    search_placement(&robot, object, targets, opts, angles, None).expect("placeable");
                let ms = started.elapsed().as_secs_f64() * 1e3;
                let fixed = feasible_count(
                    &robot,
                    object,
                    targets,
                    &object.base,
                    &opts.feasibility,
                    &Positioner::None,
                );
                println!(
                    "{mode:9} {name:20} n={:4} share {:5.1} % worst {:5.1} % best {:5.1} % (default {:5.1} %) \
                     at ({:.3}, {:.3}, {:.3}) yaw {:5.1}° | {} full + {} coarse evaluations, {ms:.0} ms",
                    choice.targets,
                    choice.share_pct,
                    choice.worst_pct,
                    choice.best_pct,
                    100.0 * fixed as f64 / targets.len() as f64,
                    choice.placement.centre.x,
                    choice.placement.centre.y,
                    choice.placement.centre.z,
                    choice.placement.yaw.to_degrees(),
                    choice.candidates_evaluated,
                    choice.coarse_evaluated,
                );
                feasible += choice.feasible;
                total += choice.targets;
            }
            println!(
                "{mode:9} pooled {:.1} % ({feasible} of {total})",
                100.0 * feasible as f64 / total as f64
            );
        }
    }

    fn assert_admissible(robot: &Robot, object: &SearchObject, choice: &PlacementChoice) {
        let c = choice.placement.centre;
        let reach = robot.max_tip_reach();
        assert!((c - robot.shoulder()).norm() + object.radius <= reach + 1e-12, "out of reach: {c}");
        assert!(c.z + object.min_z >= -1e-12, "below the floor: {c}");
        assert!(c.x.hypot(c.y) >= object.radius + robot.base_radius - 1e-12, "inside the base: {c}");
        assert_eq!(choice.placement.scale, object.base.scale);
        assert!(choice.share_pct >= 0.0 && choice.share_pct <= 100.0);
        assert!(choice.worst_pct <= choice.share_pct + 1e-9, "{choice:?}");
    }

    #[test]
    fn the_choice_meets_the_constraints_and_beats_the_default_placement() {
        let robot = Robot::default();
        let (object, targets) = shipped("cube");
        let opts = PlacementOptions::default();
        let choice =
            search_placement(&robot, &object, &targets, &opts, &Positioner::None, None).expect("placeable");
        assert_admissible(&robot, &object, &choice);
        let at_default =
            feasible_count(&robot, &object, &targets, &object.base, &opts.feasibility, &Positioner::None);
        assert!(choice.feasible > at_default, "{choice:?} vs {at_default}");
        // The reported count is the exact one at the reported placement.
        let exact = feasible_count(
            &robot,
            &object,
            &targets,
            &choice.placement,
            &opts.feasibility,
            &Positioner::None,
        );
        assert_eq!(choice.feasible, exact);
        assert!(choice.candidates_evaluated > 0 && choice.coarse_evaluated > 0);
    }

    #[test]
    fn the_search_is_deterministic() {
        let robot = Robot::default();
        let (object, targets) = shipped("cube");
        let opts = PlacementOptions::default();
        let once = search_placement(&robot, &object, &targets, &opts, &Positioner::None, None);
        let twice = search_placement(&robot, &object, &targets, &opts, &Positioner::None, None);
        assert_eq!(once, twice);
        // Nor does the thread count change it.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool");
        let single =
            pool.install(|| search_placement(&robot, &object, &targets, &opts, &Positioner::None, None));
        assert_eq!(once, single);
    }

    #[test]
    fn the_robust_choice_prefers_a_plateau_to_a_spike() {
        let robot = Robot::default();
        let (object, targets) = shipped("cube");
        let opts = PlacementOptions::default();
        let eval = Evaluator {
            robot: &robot,
            object: &object,
            targets: &targets,
            opts: &opts,
            positioner: Positioner::None,
            angles: vec![[0.0, 0.0]],
            turntable: false,
            exact: false,
            cone: Vec::new(),
            yaw_divisions: 48,
            z_floor: -object.min_z,
        };
        // A spike of 100 % at one coarse point ahead, a plateau of 98 % (within the 3 points)
        // 8 steps wide to the side, 50 % everywhere else.
        let spike: Key = [24, 0, 16, 0];
        let plateau: Key = [0, 24, 16, 0];
        let share = |k: Key| -> f64 {
            let w = k[3].rem_euclid(48).min(48 - k[3].rem_euclid(48));
            if k == spike {
                100.0
            } else if (0..3).all(|d| (k[d] - plateau[d]).abs() <= 8) && w <= 8 {
                98.0
            } else {
                50.0
            }
        };
        let count = |k: Key, subset: &[usize]| (share(k) * subset.len() as f64 / 100.0).round() as u32;
        let choice = search_with(&eval, &count, 100, None).into_iter().next().expect("a choice");
        assert_eq!(choice.best_pct, 100.0, "the spike is found: {choice:?}");
        assert_eq!((choice.share_pct, choice.worst_pct), (98.0, 98.0), "{choice:?}");
        // A cost breaks the tie between the plateau's points: the one nearest a given point.
        let goal = Point3::new(0.02, 0.31, 0.0);
        let cost = |p: &Placement| (p.centre.xy() - goal.xy()).norm();
        let costed = search_with(&eval, &count, 100, Some(&cost)).into_iter().next().expect("a choice");
        assert_eq!(costed.worst_pct, 98.0);
        assert!(cost(&costed.placement) <= cost(&choice.placement), "{costed:?}");
        // The ranking behind the choice: most robust first, none far less robust (the spike,
        // whose neighbourhood is at 50 %, is not among them).
        let ranked = search_with(&eval, &count, 100, None);
        assert_eq!(ranked[0], choice);
        assert!(ranked.windows(2).all(|w| w[0].worst_pct >= w[1].worst_pct), "{ranked:?}");
        assert!(ranked.iter().all(|c| c.worst_pct >= 98.0 - opts.robust_tolerance_pct), "{ranked:?}");
    }

    #[test]
    fn a_turntable_cuts_at_least_what_any_of_its_angles_cuts() {
        let robot = Robot::default();
        let (object, targets) = shipped("cube");
        let opts = PlacementOptions::default();
        let choice = search_placement(&robot, &object, &targets, &opts, &TURNTABLE, None).expect("placeable");
        assert_admissible(&robot, &object, &choice);
        assert_eq!(choice.placement.yaw, 0.0);
        let best_fixed = TURNTABLE
            .settings()
            .iter()
            .map(|a| {
                let fixed = choice.placement.moved(choice.placement.centre, a[0]);
                feasible_count(&robot, &object, &targets, &fixed, &opts.feasibility, &Positioner::None)
            })
            .max()
            .expect("angles");
        assert!(choice.feasible >= best_fixed, "{choice:?} vs {best_fixed}");
    }

    #[test]
    fn tilting_only_adds_targets_and_keeps_the_tilted_object_above_the_floor() {
        let robot = Robot::default();
        let (object, targets) = shipped("torus_r3");
        let opts = PlacementOptions::default();
        let choice = search_placement(&robot, &object, &targets, &opts, &TILT_TURN, None).expect("placeable");
        assert!(choice.placement.centre.z >= object.radius - 1e-12, "{choice:?}");
        let turned =
            feasible_count(&robot, &object, &targets, &choice.placement, &opts.feasibility, &TURNTABLE);
        assert!(choice.feasible >= turned, "{choice:?} vs {turned} on the turntable");
    }

    #[test]
    fn a_tilt_cone_only_adds_targets() {
        let robot = Robot::default();
        let (object, targets) = shipped("cube");
        let plain = FeasibilityOptions::default();
        let cone = FeasibilityOptions { max_tilt: 20f64.to_radians(), ..plain };
        let straight = feasible_count(&robot, &object, &targets, &object.base, &plain, &Positioner::None);
        let tilted = feasible_count(&robot, &object, &targets, &object.base, &cone, &Positioner::None);
        assert!(tilted > straight, "{tilted} vs {straight}");
    }

    #[test]
    fn no_placement_fits_an_object_beyond_reach() {
        let robot = Robot::default();
        let (mut object, targets) = shipped("cube");
        object.radius = 1.0;
        assert_eq!(
            search_placement(
                &robot,
                &object,
                &targets,
                &PlacementOptions::default(),
                &Positioner::None,
                None
            ),
            None
        );
    }
}
