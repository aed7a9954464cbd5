//! The lattice the search walks: placements as integer keys (x, y, z in `step`s, yaw in
//! `yaw_step`s), their constraints, and the feasible-target counts at them, memoised per key.

use std::cmp::Ordering;
use std::f64::consts::TAU;

use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};

use super::{NeedleTarget, PlacementOptions, SearchObject};
use crate::robot::cell::{object_to_robot, Positioner, PositionerAngles};
use crate::robot::feasibility::{any_feasible_pose, settled_feasible_pose, MIN_TILT};
use crate::robot::{Collider, Robot};

/// Lattice point: x, y, z-above-the-floor-limit in `step`s, yaw in `yaw_step`s (wrapped).
pub(super) type Key = [i32; 4];

/// Counts feasible targets at lattice points; immutable, so it runs on any thread.
pub(super) struct Evaluator<'a> {
    pub(super) robot: &'a Robot,
    pub(super) object: &'a SearchObject,
    pub(super) targets: &'a [NeedleTarget],
    pub(super) opts: &'a PlacementOptions,
    /// What holds the object, and the angle settings of it tried per target.
    pub(super) positioner: Positioner,
    pub(super) angles: Vec<PositionerAngles>,
    /// The positioner turns the object about the vertical: the yaw is not searched.
    pub(super) turntable: bool,
    /// Exact collision tests, or only what the distance field settles (the search's own counts).
    pub(super) exact: bool,
    /// Rings of needle aims in the tilt cone (empty: the exact direction only).
    pub(super) cone: Vec<(f64, usize)>,
    pub(super) yaw_divisions: i32,
    /// Lowest centre z: the object's lowest point on the floor.
    pub(super) z_floor: f64,
}

impl Evaluator<'_> {
    pub(super) fn normalised(&self, [i, j, k, w]: Key) -> Key {
        [i, j, k, if self.turntable { 0 } else { w.rem_euclid(self.yaw_divisions) }]
    }

    pub(super) fn pose(&self, [i, j, k, w]: Key) -> (Point3<f64>, f64) {
        let s = self.opts.step;
        let centre = Point3::new(i as f64 * s, j as f64 * s, self.z_floor + k as f64 * s);
        (centre, w as f64 * TAU / self.yaw_divisions as f64)
    }

    /// The constraints: above the floor (`k ≥ 0`), the whole bounding ball within the needle's
    /// reach from the shoulder, the ball's horizontal distance from the waist axis at least
    /// the base radius plus the clearance (the base is a vertical cylinder; a ball that clears it
    /// sideways clears it at every height), and the ball clear of the arm at home, where every
    /// motion starts and ends.
    pub(super) fn admissible(&self, key: Key) -> bool {
        let (c, _) = self.pose(key);
        let r = self.object.radius;
        let home = self.robot.chain.forward(&self.robot.home);
        let home_clear = self
            .robot
            .posed_capsules(&home, true)
            .all(|p| (p.capsule.nearest_segment_point(&c) - c).norm() > r + p.capsule.radius);
        key[2] >= 0
            && (c - self.robot.shoulder()).norm() + r <= self.robot.max_tip_reach()
            && c.x.hypot(c.y) >= r + self.robot.base_radius + self.opts.base_clearance
            && home_clear
    }

    /// Feasible targets among `subset` (indices) at `key`: a target counts when some table angle
    /// has a feasible pose. The angle and branch that served the previous target are tried first
    /// (neighbouring targets usually share them); that changes the cost, not the count.
    pub(super) fn count(&self, key: Key, subset: &[usize]) -> u32 {
        let (centre, yaw) = self.pose(key);
        self.count_pose(centre, yaw, subset)
    }

    /// [`Evaluator::count`] at any centre and yaw.
    pub(super) fn count_pose(&self, centre: Point3<f64>, yaw: f64, subset: &[usize]) -> u32 {
        let frames: Vec<(Isometry3<f64>, Collider)> = self
            .angles
            .iter()
            .map(|a| {
                let iso = object_to_robot(&centre, yaw, &self.positioner, a);
                (iso, self.object.collider.placed(&iso))
            })
            .collect();
        // The index of the angle and of the aim and branch that served the previous target.
        let (mut angle, mut pose) = (0, 0);
        let mut aims = Vec::with_capacity(self.cone.len());
        let mut feasible = 0;
        for &t in subset {
            let (p, d) = &self.targets[t];
            for step in 0..frames.len() {
                let a = (angle + step) % frames.len();
                let (iso, collider) = &frames[a];
                let axis = iso * d;
                aims.clear();
                if !self.cone.is_empty() {
                    aims.extend(cone_aims(d, &self.cone).map(|v| iso * v));
                }
                let check = if self.exact { any_feasible_pose } else { settled_feasible_pose };
                let found =
                    check(self.robot, Some(collider), &(iso * p), &axis, &aims, &self.opts.feasibility, pose);
                if let Some((index, _)) = found {
                    (angle, pose) = (a, index);
                    feasible += 1;
                    break;
                }
            }
        }
        feasible
    }

    /// Tie-break when shares are equal and no cost decides: smallest yaw, then the centre nearest
    /// the default object centre, then the key.
    pub(super) fn preference(&self, a: Key, b: Key) -> Ordering {
        let yaw = |k: Key| {
            let w = k[3].rem_euclid(self.yaw_divisions);
            w.min(self.yaw_divisions - w)
        };
        let dist = |k: Key| (self.pose(k).0 - self.robot.object_centre).norm();
        yaw(a).cmp(&yaw(b)).then(dist(a).total_cmp(&dist(b))).then(a.cmp(&b))
    }
}

/// Tilts (radians) of the needle aims tried in a cone of half-angle `max_tilt`, and how many aims
/// go round each ring: the exact direction first, then rings at half and the full allowance.
pub(super) fn cone_rings(max_tilt: f64) -> Vec<(f64, usize)> {
    if max_tilt <= MIN_TILT {
        return Vec::new();
    }
    // A hair inside the cone, so rounding of the solved needle never fails the tilt check.
    let edge = max_tilt * (1.0 - 1e-9);
    vec![(0.0, 1), (edge / 2.0, CONE_AZIMUTHS), (edge, CONE_AZIMUTHS)]
}

/// Aims round each ring of the tilt cone.
pub(super) const CONE_AZIMUTHS: usize = 8;

/// The aims of `rings` about the direction `d` (empty rings: no aims, the exact direction only).
pub(super) fn cone_aims<'a>(
    d: &'a Vector3<f64>,
    rings: &'a [(f64, usize)],
) -> impl Iterator<Item = Vector3<f64>> + 'a {
    let d = d.normalize();
    let u = d.cross(&if d.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() }).normalize();
    let v = d.cross(&u);
    rings.iter().flat_map(move |&(tilt, count)| {
        (0..count).map(move |k| {
            let phi = TAU * k as f64 / count as f64;
            d * tilt.cos() + (u * phi.cos() + v * phi.sin()) * tilt.sin()
        })
    })
}

/// How many of a target subset (indices) are feasible at a lattice point; `Sync`, so lattice
/// points are counted in parallel.
pub(super) type Counter<'a> = dyn Fn(Key, &[usize]) -> u32 + Sync + 'a;

/// Memoised counts on one target subset.
pub(super) struct Memo<'a> {
    pub(super) subset: Vec<usize>,
    pub(super) counts: FxHashMap<Key, u32>,
    pub(super) count: &'a Counter<'a>,
}

impl<'a> Memo<'a> {
    pub(super) fn new(subset: Vec<usize>, count: &'a Counter<'a>) -> Self {
        Self { subset, counts: FxHashMap::default(), count }
    }

    /// Counts at `keys` (normalised, admissible), evaluating the new ones in parallel. The order
    /// of evaluation does not change any count, and results are stored in key order.
    pub(super) fn counts(&mut self, keys: &[Key]) -> Vec<u32> {
        let mut seen = FxHashSet::default();
        let missing: Vec<Key> =
            keys.iter().copied().filter(|k| !self.counts.contains_key(k) && seen.insert(*k)).collect();
        let (count, subset) = (self.count, &self.subset);
        let found: Vec<u32> = missing.par_iter().map(|&k| count(k, subset)).collect();
        self.counts.extend(missing.into_iter().zip(found));
        keys.iter().map(|k| self.counts[k]).collect()
    }
}

impl Evaluator<'_> {
    /// Number of lattice coordinates searched: x, y, z and, without a turntable, yaw.
    pub(super) fn dims(&self) -> usize {
        if self.turntable {
            3
        } else {
            4
        }
    }

    /// Admissible points of the coarse grid on three rays from the waist axis: straight ahead
    /// (+x) and to either side (±y), every `coarse` steps out, up and in yaw, in key order.
    /// Turning the object and its centre together about the waist axis changes nothing for the
    /// arm but q1, so the rays stand for every direction: ahead, where the shoulder cannot turn
    /// back over the object (q1 would leave ±165°), and beside the robot, where it can.
    pub(super) fn coarse_lattice(&self) -> Vec<Key> {
        let co = self.opts.coarse.max(1);
        let cell = self.opts.step * co as f64;
        let reach = self.robot.max_tip_reach();
        let out = (reach / cell).floor() as i32;
        let up = ((self.robot.shoulder().z + reach - self.z_floor) / cell).floor() as i32;
        let yaws: Vec<i32> =
            if self.turntable { vec![0] } else { (0..self.yaw_divisions).step_by(co as usize).collect() };
        let mut keys = Vec::new();
        for (di, dj) in [(1, 0), (0, -1), (0, 1)] {
            for m in 1..=out {
                for k in (0..=up).map(|u| u * co) {
                    let (i, j) = (di * m * co, dj * m * co);
                    keys.extend(yaws.iter().map(|&w| [i, j, k, w]).filter(|&key| self.admissible(key)));
                }
            }
        }
        keys.sort_unstable();
        keys
    }

    /// True when `b` lies within `r` steps of `a` in every searched coordinate (yaw cyclically).
    pub(super) fn within(&self, a: Key, b: Key, r: i32) -> bool {
        let w = (a[3] - b[3]).rem_euclid(self.yaw_divisions);
        (0..3).all(|d| (a[d] - b[d]).abs() <= r) && (self.turntable || w.min(self.yaw_divisions - w) <= r)
    }

    /// The admissible points `s` steps from `key` along one coordinate, in a fixed order.
    pub(super) fn axis_neighbours(&self, key: Key, s: i32) -> Vec<Key> {
        let mut out = Vec::new();
        for d in 0..self.dims() {
            for sign in [-1, 1] {
                let mut k = key;
                k[d] += sign * s;
                let k = self.normalised(k);
                if k != key && self.admissible(k) {
                    out.push(k);
                }
            }
        }
        out
    }

    /// The lattice points at 0 and ±`r` from `key` in every searched coordinate, `key` itself
    /// left out: z is clamped to the floor, points that break another constraint are left out.
    pub(super) fn neighbourhood(&self, key: Key, r: i32) -> Vec<Key> {
        let dims = self.dims();
        let mut out = Vec::new();
        for code in 0..3usize.pow(dims as u32) {
            let mut k = key;
            let mut rest = code;
            for coord in k.iter_mut().take(dims) {
                *coord += (rest % 3) as i32 * r - r;
                rest /= 3;
            }
            k[2] = k[2].max(0);
            let k = self.normalised(k);
            if k != key && self.admissible(k) && !out.contains(&k) {
                out.push(k);
            }
        }
        out
    }
}
