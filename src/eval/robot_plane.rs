//! `--plane robot`: of the exact halving planes, the one whose plan the robot executes best (the
//! thesis' remedy for unreachable targets: "find the section with an alternative plane").
//! Every normal has exactly one halving plane and `n`, `−n` give the same one, so the choice is
//! a search over a hemisphere of normals. Many are screened cheaply: each plane's offset is
//! solved on one volume tree, the mesh cut, and its targets scored on a coarse lattice of
//! placements ([`RobotObject::screen`]; it predicts the plan's share within a few points). The
//! best few are refined by their neighbours in two rounds, and the leaders are placed and planned
//! in full beside the exact plane, until one executes every target. The plane whose plan
//! executes the largest share of its targets wins, ties to the shorter cycle and then to the
//! exact plane, so the choice never executes less than `exact`. An object whose exact plane
//! executes every target keeps it without a search.

use std::time::Instant;

use nalgebra::Vector3;
use rayon::prelude::*;

use super::cell::{CutPath, Planned, RobotObject};
use super::error::EvalError;
use super::object::ChosenPlane;
use super::EvalConfig;
use crate::cut::{cut_mesh, CutLoop};
use crate::mesh::{Frame, PreparedMesh};
use crate::plane::{HalvingPlanes, PlaneSearch};
use crate::record::Row;

/// Normals screened first, spread evenly over the hemisphere (a Fibonacci lattice).
const SCREENED_NORMALS: usize = 32;

/// The best screened normals whose neighbours are screened too, in each of two rounds.
const REFINED: usize = 3;

/// Planes placed and planned in full beside the exact one, best screened first, until one
/// executes every target.
const PLANNED: usize = 2;

/// Planes planned beyond [`PLANNED`] at most, each only while its screen promises more than the
/// best plan so far executes by [`PROMISE_PCT`] (the screen estimates the share feasible one
/// target at a time, which a plan does not exceed; a coarse lattice finds a little less).
const MORE_PLANNED: usize = 2;
const PROMISE_PCT: f64 = 1.0;

/// Normals closer than this to one already planned are not planned again, radians (1°).
const SAME_NORMAL: f64 = std::f64::consts::PI / 180.0;

/// `n` normals spread evenly over the upper hemisphere (`z > 0`): a Fibonacci lattice, the `k`-th
/// at height `1 − (k + ½)/n`, turned by the golden angle from the one before.
pub(crate) fn hemisphere(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|k| {
            let z = 1.0 - (k as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * k as f64;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// The four normals `angle` from `n` along two directions square to it and each other, each
/// turned to the upper hemisphere (one plane has two normals).
fn neighbours(n: &Vector3<f64>, angle: f64) -> [Vector3<f64>; 4] {
    let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = n.cross(&helper).normalize();
    let v = n.cross(&u);
    let (c, s) = (angle.cos(), angle.sin());
    [u, -u, v, -v].map(|w| upward(&(n * c + w * s)))
}

/// `n` or `−n`, whichever points up (`z ≥ 0`).
fn upward(n: &Vector3<f64>) -> Vector3<f64> {
    if n.z < 0.0 {
        -n
    } else {
        *n
    }
}

/// A screened normal: its screen share (%), its target count, and its place in the screen order.
#[derive(Debug, Clone, Copy)]
struct Screened {
    normal: Vector3<f64>,
    share: f64,
    targets: usize,
    order: usize,
}

/// What the search works on: the object in unit coordinates, its tree, and its robot stage.
struct Search<'a, 's> {
    prepared: &'a PreparedMesh,
    frame: &'a Frame,
    config: &'a EvalConfig,
    object: &'a RobotObject<'s>,
    planes: HalvingPlanes<'a>,
}

impl Search<'_, '_> {
    /// The cut of the halving plane `search` found (unit coordinates) and its path; `None` when
    /// the plane gives no closed cut or no usable path (another normal will).
    fn cut(&self, search: PlaneSearch) -> Option<(ChosenPlane, CutPath)> {
        let started = Instant::now();
        let cut = cut_mesh(self.prepared, &search.plane, self.config.on_plane_epsilon).ok()?;
        let cut_ms = started.elapsed().as_secs_f64() * 1e3;
        let plane = search.plane.to_file(self.frame);
        let loops: Vec<CutLoop> = cut
            .loops
            .iter()
            .map(|l| CutLoop {
                points: l.points.iter().map(|p| self.frame.to_file(p)).collect(),
                ..l.clone()
            })
            .collect();
        let path = self.object.cut_path(&plane, &loops).ok()?;
        Some((ChosenPlane { plane, search, cut, cut_ms, retries: 0 }, path))
    }

    /// The screens of `normals` (in parallel), numbered from `first`, and the volume evaluations
    /// their planes took.
    fn screen(&self, normals: &[Vector3<f64>], first: usize) -> (Vec<Screened>, usize) {
        let screened: Vec<(Option<Screened>, usize)> = normals
            .par_iter()
            .enumerate()
            .map(|(k, &normal)| {
                let search = self.planes.along(&normal);
                let evaluations = search.evaluations;
                let screened = self.cut(search).map(|(_, path)| Screened {
                    normal,
                    share: self.object.screen(&path),
                    targets: path.targets.len(),
                    order: first + k,
                });
                (screened, evaluations)
            })
            .collect();
        let evaluations = screened.iter().map(|s| s.1).sum();
        (screened.into_iter().filter_map(|s| s.0).collect(), evaluations)
    }
}

/// What the search chose, and what it compared.
pub(crate) struct Choice<'s> {
    /// The chosen plane and its cut (file coordinates).
    pub(crate) plane: ChosenPlane,
    /// Its path and plan.
    pub(crate) path: CutPath,
    pub(crate) planned: Planned<'s>,
}

/// Chooses the halving plane for the robot, starting from the `exact` one (its cut, path and
/// plan): fills `plane_candidates`, `plane_planned` and `exact_plane_feasible_pct` of `row`, and
/// adds the search's plane evaluations and wall time to the chosen plane's.
pub(crate) fn choose_plane<'s>(
    prepared: &PreparedMesh,
    frame: &Frame,
    config: &EvalConfig,
    object: &RobotObject<'s>,
    exact: (ChosenPlane, CutPath, Planned<'s>),
    row: &mut Row,
) -> Result<Choice<'s>, EvalError> {
    let started = Instant::now();
    let (exact_plane, exact_path, exact_planned) = exact;
    row.exact_plane_feasible_pct = Some(exact_planned.executed_pct());
    let mut best = Choice { plane: exact_plane, path: exact_path, planned: exact_planned };
    if best.planned.executed_pct() >= 100.0 {
        // No plane executes more.
        return Ok(best);
    }
    let exact_normal = upward(&best.plane.plane.normal);
    let planes = HalvingPlanes::new(&prepared.mesh, &prepared.mass);
    let search = Search { prepared, frame, config, object, planes };

    // Screen the hemisphere, the exact plane's normal first, then around the best.
    let mut normals = vec![exact_normal];
    normals.extend(hemisphere(SCREENED_NORMALS));
    let (mut screened, mut evaluations) = search.screen(&normals, 0);
    let mut tried = normals.len();
    let rank = |list: &mut Vec<Screened>| {
        list.sort_by(|a, b| {
            b.share.total_cmp(&a.share).then(a.targets.cmp(&b.targets)).then(a.order.cmp(&b.order))
        })
    };
    rank(&mut screened);
    // Two rounds around the best, at half and a quarter of the lattice's spacing (a hemisphere
    // of 2π sr in SCREENED_NORMALS cells), unless a screen promises every target already.
    let step = 0.5 * (std::f64::consts::TAU / SCREENED_NORMALS as f64).sqrt();
    for step in [step, step / 2.0] {
        if screened.first().is_some_and(|s| s.share >= 100.0) {
            break;
        }
        let around: Vec<Vector3<f64>> =
            screened.iter().take(REFINED).flat_map(|s| neighbours(&s.normal, step)).collect();
        let (refined, more) = search.screen(&around, tried);
        screened.extend(refined);
        (tried, evaluations) = (tried + around.len(), evaluations + more);
        rank(&mut screened);
    }

    // Plan the leaders in full beside the exact plane, until one executes every target: the
    // first PLANNED, then up to MORE_PLANNED more while their screens promise more than the best
    // plan executes. The best plan wins.
    let mut planned_normals = vec![exact_normal];
    for s in &screened {
        let alternatives = planned_normals.len() - 1;
        let promising = s.share > best.planned.executed_pct() + PROMISE_PCT;
        if best.planned.executed_pct() >= 100.0
            || alternatives >= PLANNED + MORE_PLANNED
            || (alternatives >= PLANNED && !promising)
        {
            break;
        }
        if planned_normals.iter().any(|n| n.angle(&s.normal) < SAME_NORMAL) {
            continue;
        }
        planned_normals.push(s.normal);
        let plane = search.planes.along(&s.normal);
        evaluations += plane.evaluations;
        let Some((mut plane, path)) = search.cut(plane) else { continue };
        let planned = object.plan(&path);
        if planned.beats(&best.planned) {
            plane.cut.to_file(frame);
            best = Choice { plane, path, planned };
        }
    }
    row.plane_candidates = Some(tried as u64);
    row.plane_planned = Some(planned_normals.len() as u64);
    best.plane.search.evaluations += evaluations;
    best.plane.search.elapsed_ms += started.elapsed().as_secs_f64() * 1e3;
    Ok(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hemisphere_lattice_is_even_and_upward() {
        let normals = hemisphere(SCREENED_NORMALS);
        assert_eq!(normals.len(), SCREENED_NORMALS);
        assert!(normals.iter().all(|n| (n.norm() - 1.0).abs() < 1e-12 && n.z > 0.0));
        // Every normal's nearest neighbour is about the lattice's spacing away: none crowd.
        let spacing = (std::f64::consts::TAU / SCREENED_NORMALS as f64).sqrt();
        for (i, a) in normals.iter().enumerate() {
            let nearest = normals
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, b)| a.angle(b))
                .fold(f64::MAX, f64::min);
            assert!((0.5 * spacing..1.5 * spacing).contains(&nearest), "{i}: {nearest} vs {spacing}");
        }
    }

    #[test]
    fn neighbours_are_the_given_angle_away_and_upward() {
        for n in hemisphere(8) {
            for m in neighbours(&n, 0.2) {
                assert!(m.z >= 0.0);
                // A neighbour may have been turned over: the angle between the planes counts.
                let angle = n.angle(&m).min(n.angle(&-m));
                assert!((angle - 0.2).abs() < 1e-12, "{angle}");
            }
        }
    }
}
