//! Needle targets from cut loops: resample, orient the needle, join loops by transits.
//!
//! Each loop is resampled so that no step exceeds the spacing (original vertices kept) and closed
//! by returning to its start. The needle lies in the cutting plane, perpendicular to the loop:
//! `±n × tangent`, the sign chosen so it points into the material (left of travel for an outer
//! loop wound counter-clockwise about `n`, right of travel for a hole). Loops are visited in the
//! given order, entered and left along the needle axis, and joined by transits lifted along `+n`.

use nalgebra::{Point3, Vector3};

use crate::cut::signed_area_about;
pub use crate::cut::{CutLoop, LoopKind};

/// What the robot does at a target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TargetKind {
    /// Just outside a loop start, needle aimed at it.
    Approach,
    /// On a loop: the points whose tool distance is measured.
    Cut,
    /// Retract and move between loops, outside the object.
    Transit,
    /// The home pose at the start and the end.
    Home,
}

impl TargetKind {
    /// Lower-case name used in the CSV files.
    pub fn as_str(self) -> &'static str {
        match self {
            TargetKind::Approach => "approach",
            TargetKind::Cut => "cut",
            TargetKind::Transit => "transit",
            TargetKind::Home => "home",
        }
    }
}

/// One tool target: where the tip should be and, if given, where the needle should point (unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Tool tip, robot frame.
    pub position: Point3<f64>,
    /// Needle axis, unit, robot frame.
    pub direction: Option<Vector3<f64>>,
    /// What the robot does here.
    pub kind: TargetKind,
}

/// The ordered targets of one object, and how many loops could not be cut.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NeedlePath {
    /// In the order the robot visits them.
    pub targets: Vec<Target>,
    /// Loops left out: `Inside` loops and degenerate ones (fewer than three distinct points, zero
    /// area or non-finite coordinates).
    pub dropped_loops: usize,
    /// For each loop the path follows, in the order it cuts them, its index among the cut's loops
    /// (the `loop` of `loops.csv`).
    pub followed_loops: Vec<usize>,
}

impl NeedlePath {
    /// Number of cut targets.
    pub fn cut_target_count(&self) -> usize {
        self.targets.iter().filter(|t| t.kind == TargetKind::Cut).count()
    }

    /// The cut targets with the loop each lies on (a new loop after every non-cut target), named
    /// by its index among the cut's loops where the path records it.
    pub fn cut_targets(&self) -> Vec<CutTarget> {
        let mut targets = Vec::new();
        let mut followed = 0;
        let mut in_loop = false;
        for t in &self.targets {
            match (t.kind, t.direction) {
                (TargetKind::Cut, Some(direction)) => {
                    let loop_id = self.followed_loops.get(followed).copied().unwrap_or(followed);
                    targets.push(CutTarget { position: t.position, direction, loop_id });
                    in_loop = true;
                }
                _ => {
                    if in_loop {
                        followed += 1;
                    }
                    in_loop = false;
                }
            }
        }
        targets
    }
}

/// One cut target of a path, in the frame the path was built in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutTarget {
    /// Tip position.
    pub position: Point3<f64>,
    /// Needle direction into the material, unit.
    pub direction: Vector3<f64>,
    /// The loop it lies on: its index among the cut's loops (see [`NeedlePath::followed_loops`]).
    pub loop_id: usize,
}

/// Default largest step between cut targets, metres.
pub const DEFAULT_SPACING: f64 = 0.005;
/// Default distance outside the loop at which the needle approaches and retracts, metres.
pub const DEFAULT_CLEARANCE: f64 = 0.03;
/// Default lift along `+n` for moves between loops, metres. It must exceed the object's extent above
/// the plane so the transit passes over it: 0.10 m clears an object scaled to 0.15 m.
pub const DEFAULT_LIFT: f64 = 0.10;

/// The most cut targets one object may have. The loops' length follows the object's size (it is
/// scaled to `--size`), so this bounds `size / spacing`: at the default 0.15 m and 5 mm a section
/// has about a hundred targets, and the bound allows a spacing a thousand times finer. Past it a
/// path would take minutes and gigabytes for no more information.
pub const MAX_CUT_TARGETS: usize = 100_000;

/// Refuses a spacing that would put more than [`MAX_CUT_TARGETS`] on these loops, before any is
/// made; the message names the flag and the smallest spacing that would do.
pub fn check_target_count(loops: &[CutLoop], spacing: f64) -> Result<(), String> {
    let cut = loops.iter().filter(|l| l.kind != LoopKind::Inside);
    let length: f64 = cut
        .map(|l| {
            (0..l.points.len())
                .map(|i| (l.points[(i + 1) % l.points.len()] - l.points[i]).norm())
                .sum::<f64>()
        })
        .sum();
    let planned = length / spacing;
    if planned.is_finite() && planned <= MAX_CUT_TARGETS as f64 {
        return Ok(());
    }
    Err(format!(
        "--spacing {spacing} m would put about {planned:.3e} cut targets on this object's {length:.4} m of cut \
         loops (at most {MAX_CUT_TARGETS}); use --spacing {:.2e} or more",
        length / MAX_CUT_TARGETS as f64
    ))
}

/// How targets are made from loops.
#[derive(Debug, Clone, PartialEq)]
pub struct PathOptions {
    /// Largest step between cut targets, metres.
    pub spacing: f64,
    /// Distance outside a loop at which the needle approaches and retracts, metres.
    pub clearance: f64,
    /// Lift along `+n` for moves between loops, metres.
    pub lift: f64,
}

impl Default for PathOptions {
    fn default() -> Self {
        Self { spacing: DEFAULT_SPACING, clearance: DEFAULT_CLEARANCE, lift: DEFAULT_LIFT }
    }
}

/// Where the tool starts and ends: the tip position and, if given, the needle axis (unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolPose {
    /// Tool tip, robot frame.
    pub tip: Point3<f64>,
    /// Needle axis, robot frame.
    pub axis: Option<Vector3<f64>>,
}

/// Points of the closed loop with no step longer than `spacing`, original vertices kept, ending
/// back at the first point. Zero-length edges are skipped.
pub fn resample_loop(points: &[Point3<f64>], spacing: f64) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    let Some(&first) = points.first() else { return out };
    let n = points.len();
    for i in 0..n {
        let (a, b) = (points[i], points[(i + 1) % n]);
        let len = (b - a).norm();
        if len == 0.0 && i + 1 < n {
            continue;
        }
        out.push(a);
        // A relative slack keeps an edge of exactly k·spacing at k steps despite rounding.
        let steps =
            if spacing > 0.0 { ((len / spacing) * (1.0 - 1e-12)).ceil().max(1.0) as usize } else { 1 };
        for k in 1..steps {
            out.push(a + (b - a) * (k as f64 / steps as f64));
        }
    }
    out.push(first);
    out
}

/// Needle directions into the material at each point of a resampled closed loop (last = first).
/// `side` is +1 when the material lies left of travel about `n`, −1 when right.
fn needle_directions(closed: &[Point3<f64>], n: &Vector3<f64>, side: f64) -> Vec<Vector3<f64>> {
    let m = closed.len() - 1; // distinct points
    let mut dirs: Vec<Vector3<f64>> = (0..m)
        .map(|i| {
            let next = (closed[(i + 1) % m] - closed[i]).try_normalize(0.0).unwrap_or_else(Vector3::zeros);
            let prev =
                (closed[i] - closed[(i + m - 1) % m]).try_normalize(0.0).unwrap_or_else(Vector3::zeros);
            // At a corner the bisector of the two edges; on a straight run the edge itself.
            let tangent = (next + prev).try_normalize(1e-9).unwrap_or(next);
            let inward = n.cross(&tangent) * side;
            inward.try_normalize(1e-12).unwrap_or_else(Vector3::zeros)
        })
        .collect();
    dirs.push(dirs[0]);
    dirs
}

/// Builds the path from `home`: home, then each cuttable loop in the given order (approach, cut around and back
/// to the start, retract), loops joined by transits lifted by `opts.lift` along `+n`, then home.
/// A loop wound against its promise (negative area) is still cut with the needle into the material.
pub fn build_path(
    loops: &[CutLoop],
    normal: &Vector3<f64>,
    home: &ToolPose,
    opts: &PathOptions,
) -> NeedlePath {
    let mut path = NeedlePath::default();
    let home = Target { position: home.tip, direction: home.axis, kind: TargetKind::Home };
    path.targets.push(home);
    let n = normal.try_normalize(1e-12).filter(|n| n.iter().all(|c| c.is_finite()));
    let mut last_exit: Option<(Point3<f64>, Vector3<f64>)> = None;
    for (index, l) in loops.iter().enumerate() {
        let side = match l.kind {
            LoopKind::Outer => 1.0,
            LoopKind::Hole => -1.0,
            LoopKind::Inside => {
                path.dropped_loops += 1;
                continue;
            }
        };
        let finite = l.points.iter().all(|p| p.coords.iter().all(|c| c.is_finite()));
        let Some(n) = n.filter(|_| finite) else {
            path.dropped_loops += 1;
            continue;
        };
        let closed = resample_loop(&l.points, opts.spacing);
        let area = signed_area_about(&closed, &n);
        if closed.len() < 4
            || area.abs()
                <= f64::EPSILON * closed.iter().map(|p| (p - closed[0]).norm_squared()).fold(0.0, f64::max)
        {
            path.dropped_loops += 1;
            continue;
        }
        let dirs = needle_directions(&closed, &n, side * area.signum());
        let (start, into) = (closed[0], dirs[0]);
        let outside = start - into * opts.clearance;
        if let Some((exit, exit_dir)) = last_exit {
            let lift = n * opts.lift;
            path.targets.push(Target {
                position: exit + lift,
                direction: Some(exit_dir),
                kind: TargetKind::Transit,
            });
            path.targets.push(Target {
                position: outside + lift,
                direction: Some(into),
                kind: TargetKind::Transit,
            });
        }
        path.targets.push(Target { position: outside, direction: Some(into), kind: TargetKind::Approach });
        path.followed_loops.push(index);
        for (p, d) in closed.iter().zip(&dirs) {
            path.targets.push(Target { position: *p, direction: Some(*d), kind: TargetKind::Cut });
        }
        path.targets.push(Target { position: outside, direction: Some(into), kind: TargetKind::Transit });
        last_exit = Some((outside, into));
    }
    path.targets.push(home);
    path
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn square(centre: Point3<f64>, half: f64, ccw: bool) -> Vec<Point3<f64>> {
        let mut p = vec![
            centre + Vector3::new(-half, -half, 0.0),
            centre + Vector3::new(half, -half, 0.0),
            centre + Vector3::new(half, half, 0.0),
            centre + Vector3::new(-half, half, 0.0),
        ];
        if !ccw {
            p.reverse();
        }
        p
    }

    fn home() -> ToolPose {
        ToolPose { tip: Point3::new(0.3, 0.0, 0.5), axis: None }
    }

    #[test]
    fn square_resamples_to_five_millimetre_steps_and_closes() {
        let sq = square(Point3::new(0.4, 0.0, 0.2), 0.05, true);
        let r = resample_loop(&sq, 0.005);
        // 4 sides of 0.1 m at 5 mm: 80 distinct points, plus the return to the start.
        assert_eq!(r.len(), 81);
        assert_eq!(r[0], r[80]);
        for w in r.windows(2) {
            assert!((w[1] - w[0]).norm() <= 0.005 + 1e-15);
        }
        for v in &sq {
            assert!(r.contains(v), "vertex {v} kept");
        }
    }

    #[test]
    fn outer_directions_point_inward_and_hole_directions_away_from_the_hole() {
        let c = Point3::new(0.4, 0.0, 0.2);
        let n = Vector3::z();
        for kind in [LoopKind::Outer, LoopKind::Hole] {
            let path = build_path(
                &[CutLoop { kind, solid: 0, points: square(c, 0.05, true) }],
                &n,
                &home(),
                &PathOptions::default(),
            );
            let cuts: Vec<_> = path.targets.iter().filter(|t| t.kind == TargetKind::Cut).collect();
            assert_eq!(cuts.len(), 81);
            for t in cuts {
                let d = t.direction.expect("cut targets carry a direction");
                assert_relative_eq!(d.norm(), 1.0, epsilon = 1e-12);
                assert!(d.dot(&n).abs() < 1e-12, "in the plane");
                let towards_centre = (c - t.position).dot(&d);
                match kind {
                    LoopKind::Outer => assert!(towards_centre > 0.0),
                    _ => assert!(towards_centre < 0.0),
                }
                // Perpendicular to the side except at corners (bisector there).
                let r = t.position - c;
                let on_corner = r.x.abs() > 0.0499 && r.y.abs() > 0.0499;
                if !on_corner {
                    assert!(d.x.abs() < 1e-12 || d.y.abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn a_clockwise_outer_loop_still_points_inward() {
        let c = Point3::new(0.4, 0.0, 0.2);
        let path = build_path(
            &[CutLoop { kind: LoopKind::Outer, solid: 0, points: square(c, 0.05, false) }],
            &Vector3::z(),
            &home(),
            &PathOptions::default(),
        );
        for t in path.targets.iter().filter(|t| t.kind == TargetKind::Cut) {
            assert!((c - t.position).dot(&t.direction.expect("direction")) > 0.0);
        }
    }

    #[test]
    fn loops_are_joined_outside_and_inside_loops_dropped() {
        let n = Vector3::z();
        let loops = [
            CutLoop {
                kind: LoopKind::Outer,
                solid: 0,
                points: square(Point3::new(0.4, 0.0, 0.2), 0.05, true),
            },
            CutLoop {
                kind: LoopKind::Inside,
                solid: 0,
                points: square(Point3::new(0.4, 0.0, 0.2), 0.01, true),
            },
            CutLoop {
                kind: LoopKind::Hole,
                solid: 0,
                points: square(Point3::new(0.4, 0.0, 0.2), 0.02, true),
            },
            CutLoop { kind: LoopKind::Outer, solid: 0, points: vec![Point3::origin(); 2] },
        ];
        let opts = PathOptions::default();
        let path = build_path(&loops, &n, &home(), &opts);
        assert_eq!(path.dropped_loops, 2);
        let kinds: Vec<_> = path.targets.iter().map(|t| t.kind).collect();
        assert_eq!(kinds.first(), Some(&TargetKind::Home));
        assert_eq!(kinds.last(), Some(&TargetKind::Home));
        assert_eq!(path.cut_target_count(), 81 + 33);
        // Between the loops: retract, two lifted transits, approach.
        let first_end = kinds.iter().position(|&k| k == TargetKind::Transit).expect("retract");
        assert_eq!(
            &kinds[first_end..first_end + 4],
            &[TargetKind::Transit, TargetKind::Transit, TargetKind::Transit, TargetKind::Approach]
        );
        let lifted = &path.targets[first_end + 1];
        assert_relative_eq!(lifted.position.z, 0.2 + opts.lift, epsilon = 1e-12);
        // The approach stands off by the clearance, outside the material.
        let approach = &path.targets[1];
        assert_relative_eq!(
            (approach.position - path.targets[2].position).norm(),
            opts.clearance,
            epsilon = 1e-12
        );
    }

    #[test]
    fn a_spacing_that_would_make_millions_of_targets_is_refused() {
        let l = CutLoop { points: square(Point3::origin(), 0.05, true), kind: LoopKind::Outer, solid: 0 };
        assert!(check_target_count(std::slice::from_ref(&l), 0.005).is_ok());
        let err = check_target_count(std::slice::from_ref(&l), 1e-7).unwrap_err();
        assert!(err.starts_with("--spacing 0.0000001 m would put about 4.000e6 cut targets"), "{err}");
        assert!(err.ends_with("use --spacing 4.00e-6 or more"), "{err}");
        assert!(check_target_count(&[l], 0.0).is_err());
    }
}
