//! A needle mounted off the flange axis (or turned from it). A needle target (tip and direction)
//! then no longer fixes the wrist centre: turning the tool about the needle by φ moves the
//! flange. The planner's rule still gives q6, so φ is solved per branch: the family's full-pose
//! closed form gives the branch's pose of the flange frame `target · Rz(φ) · tcp⁻¹`, and φ is the
//! root of "that pose's q6 less the rule's". The root is the one the secant method reaches from
//! φ = 0 (the needle's frame turned onto the target by the shortest rotation), a few closed-form
//! solves; where that fails (out of reach on the way, or no convergence), a scan of φ over the
//! turn brackets the roots, regula falsi refines one to 1e-13 rad, and of
//! several the root nearest φ = 0 is taken. With the needle on the axis q6 − φ is constant; a mount
//! turned by θ from the axis makes the slope about cos θ, which is why
//! [`crate::robot::tool::MAX_TILT_DEG`] bounds the turn.

use std::f64::consts::{PI, TAU};

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::{needle_roll, wrap, Kinematics, NeedleBranches, BRANCHES};
use crate::robot::dh::{DhChain, Joints};
use crate::robot::tool::Tool;

/// Points of the scan over the turn.
const GRID: usize = 24;
/// Secant steps at most from φ = 0.
const SECANT_STEPS: usize = 12;
/// Refinement steps at most per root.
const STEPS: usize = 60;
/// |q6 − rule| that ends the refinement, radians.
const TOLERANCE: f64 = 1e-13;

/// A turn of the miss nearer zero than this, radians, is looked at for two close roots: the
/// miss changes by at most about its slope (≈ 1) times the scan's step (0.26 rad) between points.
const TURN_NEAR: f64 = 0.3;

/// Whether the wrist point can be in reach at some turn of the tool frame `target` about its z
/// axis: it runs on a circle about the needle, whose nearest and farthest points from the
/// shoulder are closed-form. Most targets a placement search tries are far out of reach; this
/// answers them for the cost of one pose instead of a scan.
fn wrist_may_reach(ik: &Kinematics, target: &Isometry3<f64>, tcp_inverse: &Isometry3<f64>) -> bool {
    let reach = ik.wrist_reach();
    let wrist = tcp_inverse * Point3::new(0.0, 0.0, -reach.behind);
    let axis = target.rotation * Vector3::z();
    let centre = target * Point3::new(0.0, 0.0, wrist.z);
    let radius = wrist.x.hypot(wrist.y);
    let v = ik.shoulder() - centre;
    let along = v.dot(&axis);
    let across = (v - axis * along).norm();
    let (nearest, farthest) = (along.hypot((across - radius).abs()), along.hypot(across + radius));
    nearest <= reach.max + 1e-9 && farthest >= reach.min - 1e-9
}

/// The poses of one needle target with an offset tool, solved one branch at a time.
#[derive(Debug, Clone)]
pub struct OffsetNeedle<'a> {
    ik: &'a Kinematics,
    chain: &'a DhChain,
    /// The DH flange frame in the tool frame.
    tcp_inverse: Isometry3<f64>,
    /// The tool frame at φ = 0 (tip, z along the needle); `None` for a bad target.
    target: Option<Isometry3<f64>>,
    q6: f64,
    solved: [Option<Option<Joints>>; BRANCHES],
}

impl<'a> OffsetNeedle<'a> {
    pub(super) fn new(
        ik: &'a Kinematics,
        chain: &'a DhChain,
        tool: &Tool,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> Self {
        let finite = tip.coords.iter().all(|c| c.is_finite());
        let target = axis.try_normalize(1e-12).filter(|_| finite).map(|a| {
            let turn = UnitQuaternion::rotation_between(&Vector3::z(), &a)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI));
            Isometry3::from_parts(Translation3::from(tip.coords), turn)
        });
        let q6 = needle_roll(chain, q6_near);
        let tcp_inverse = tool.tcp().inverse();
        let target = target.filter(|t| wrist_may_reach(ik, t, &tcp_inverse));
        Self { ik, chain, tcp_inverse, target, q6, solved: [None; BRANCHES] }
    }

    /// The point of the turn nearest `outside` (out of reach for `branch`) from `inside` (in
    /// reach) where the branch is in reach, with its miss: bisection to 1e-9 rad.
    fn reach_end(
        &self,
        target: &Isometry3<f64>,
        branch: usize,
        mut inside: f64,
        mut outside: f64,
    ) -> (f64, Option<f64>) {
        let mut miss = self.branch_miss(target, branch, inside).map(|(_, m)| m);
        while (outside - inside).abs() > 1e-9 {
            let middle = 0.5 * (inside + outside);
            match self.branch_miss(target, branch, middle) {
                Some((_, m)) => (inside, miss) = (middle, Some(m)),
                None => outside = middle,
            }
        }
        (inside, miss)
    }

    /// Where `branch`'s miss is largest in `[a, b]` (smallest when not `largest`): golden-section
    /// search to 1e-10 rad.
    fn turning_point(
        &self,
        target: &Isometry3<f64>,
        branch: usize,
        mut a: f64,
        mut b: f64,
        largest: bool,
    ) -> (f64, Option<f64>) {
        const GOLDEN: f64 = 0.618_033_988_749_895;
        let value = |x: f64| {
            let miss = self.branch_miss(target, branch, x).map(|(_, m)| m);
            (miss, miss.map_or(f64::NEG_INFINITY, |m| if largest { m } else { -m }))
        };
        let (mut x1, mut x2) = (b - GOLDEN * (b - a), a + GOLDEN * (b - a));
        let (mut v1, mut v2) = (value(x1), value(x2));
        while b - a > 1e-10 {
            if v1.1 > v2.1 {
                (b, x2, v2) = (x2, x1, v1);
                x1 = b - GOLDEN * (b - a);
                v1 = value(x1);
            } else {
                (a, x1, v1) = (x1, x2, v2);
                x2 = a + GOLDEN * (b - a);
                v2 = value(x2);
            }
        }
        if v1.1 > v2.1 {
            (x1, v1.0)
        } else {
            (x2, v2.0)
        }
    }

    /// `branch`'s pose and miss with the tool turned by `phi` about the needle.
    fn branch_miss(&self, target: &Isometry3<f64>, branch: usize, phi: f64) -> Option<(Joints, f64)> {
        let turned = target * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), phi);
        let q = self.ik.pose_branch(self.chain, &(turned * self.tcp_inverse), branch)?;
        Some((q, wrap(q[5] - self.q6)))
    }

    /// `q` with the rule's q6 in place of its own (equal to 1e-13 rad).
    fn with_rule(&self, mut q: Joints) -> Joints {
        q[5] = self.q6;
        q
    }

    /// The root the secant method reaches from φ = 0 (the first step taking the slope as 1, as it
    /// is with the needle on the flange axis).
    fn secant(&self, target: &Isometry3<f64>, branch: usize) -> Option<Joints> {
        let (mut phi, (mut q, mut miss)) = (0.0, self.branch_miss(target, branch, 0.0)?);
        let mut slope = 1.0;
        for _ in 0..SECANT_STEPS {
            if miss.abs() <= TOLERANCE {
                return Some(self.with_rule(q));
            }
            let step = (-miss / slope).clamp(-0.5, 0.5);
            let (next_q, next_miss) = self.branch_miss(target, branch, phi + step)?;
            slope = wrap(next_miss - miss) / step;
            if slope.is_nan() || slope.abs() <= 0.05 {
                return None;
            }
            (phi, q, miss) = (phi + step, next_q, next_miss);
        }
        None
    }

    /// The root of `branch`'s miss in `[a, b]`, where the misses `fa`, `fb` differ in sign, by
    /// regula falsi (the Illinois variant, which keeps both ends moving).
    fn refine(
        &self,
        target: &Isometry3<f64>,
        branch: usize,
        (mut a, mut fa): (f64, f64),
        (mut b, mut fb): (f64, f64),
    ) -> Option<Joints> {
        let mut side = 0;
        for _ in 0..STEPS {
            let x = if fa == fb { 0.5 * (a + b) } else { b - fb * (b - a) / (fb - fa) };
            let (q, fx) = self.branch_miss(target, branch, x)?;
            if fx.abs() <= TOLERANCE || ((b - a).abs() <= 4.0 * f64::EPSILON && fx.abs() <= 1e-10) {
                return Some(self.with_rule(q));
            }
            if (b - a).abs() <= 4.0 * f64::EPSILON {
                return None; // a jump of q6 (the wrist straight), not a root
            }
            if (fx < 0.0) == (fb < 0.0) {
                (b, fb) = (x, fx);
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                (a, fa) = (x, fx);
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        None
    }
}

impl NeedleBranches for OffsetNeedle<'_> {
    fn branch(&mut self, branch: usize) -> Option<Joints> {
        if branch >= BRANCHES {
            return None;
        }
        if let Some(known) = self.solved[branch] {
            return known;
        }
        let target = self.target?;
        if let Some(q) = self.secant(&target, branch) {
            self.solved[branch] = Some(Some(q));
            return Some(q);
        }
        let step = TAU / GRID as f64;
        let phi = |i: usize| -PI + step * i as f64;
        let scan: [Option<f64>; GRID] =
            std::array::from_fn(|i| self.branch_miss(&target, branch, phi(i)).map(|m| m.1));
        // The branch's misses along the turn, with the ends of every stretch it reaches located
        // where the scan steps into or out of reach (a root can lie between the last point in
        // reach and the reach's end).
        let mut samples: Vec<(f64, Option<f64>)> = Vec::with_capacity(GRID + 4);
        for i in 0..=GRID {
            let (a, b) = (scan[i % GRID], scan[(i + 1) % GRID]);
            samples.push((phi(i), a));
            if i < GRID && a.is_some() != b.is_some() {
                let (inside, outside) = if a.is_some() { (phi(i), phi(i + 1)) } else { (phi(i + 1), phi(i)) };
                samples.push(self.reach_end(&target, branch, inside, outside));
            }
        }
        samples.sort_by(|x, y| x.0.total_cmp(&y.0));
        // Where the miss comes near zero and turns back without crossing it (or the reach ends
        // there), two roots may lie closer than the scan's step: the turning point is located and
        // sampled too.
        let turns: Vec<(f64, Option<f64>)> = (0..samples.len())
            .filter_map(|i| {
                let f = samples[i].1?;
                let neighbour =
                    |j: Option<usize>| j.and_then(|j| samples.get(j)).and_then(|&(x, m)| Some((x, m?)));
                let (before, after) = (neighbour(i.checked_sub(1)), neighbour(Some(i + 1)));
                let nearer = |n: Option<(f64, f64)>| {
                    n.is_none_or(|(_, m)| (m < 0.0) == (f < 0.0) && f.abs() < m.abs())
                };
                let ends = (before.map_or(samples[i].0, |n| n.0), after.map_or(samples[i].0, |n| n.0));
                (f.abs() < TURN_NEAR && ends.0 < ends.1 && nearer(before) && nearer(after))
                    .then(|| self.turning_point(&target, branch, ends.0, ends.1, f < 0.0))
            })
            .collect();
        samples.extend(turns);
        samples.sort_by(|x, y| x.0.total_cmp(&y.0));
        // Brackets: neighbours in reach whose misses differ in sign by less than a half turn (a
        // wrap of the miss is no root), nearest to φ = 0 first.
        let mut brackets: Vec<((f64, f64), (f64, f64))> = samples
            .windows(2)
            .filter_map(|w| {
                let ((a, fa), (b, fb)) = ((w[0].0, w[0].1?), (w[1].0, w[1].1?));
                ((fa <= 0.0) != (fb <= 0.0) && (fb - fa).abs() < PI).then_some(((a, fa), (b, fb)))
            })
            .collect();
        let middle = |b: &((f64, f64), (f64, f64))| wrap(0.5 * (b.0 .0 + b.1 .0)).abs();
        brackets.sort_by(|x, y| middle(x).total_cmp(&middle(y)));
        let q = brackets.into_iter().find_map(|(a, b)| self.refine(&target, branch, a, b));
        self.solved[branch] = Some(q);
        q
    }
}
