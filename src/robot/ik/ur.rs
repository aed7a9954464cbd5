//! Closed-form inverse kinematics for the Universal Robots family (UR3/UR5/UR10, e-Series), after
//! Hawkins (2013), "Analytic inverse kinematics for the Universal Robots UR-5/UR-10 arms". There is
//! no spherical wrist, but joints 2, 3, 4 are parallel (along z1), so the arm from the shoulder to
//! p5 = flange − d6·z6 (where axes 5 and 6 meet) moves in one plane normal to z1, d4 off the base
//! axis. So, from the flange back:
//! - p5·z1 = d4 fixes q1 (two shoulders);
//! - z6·z1 = cos q5 (two wrists), and the rest of z6, in the arm plane, gives q2 + q3 + q4;
//! - p4 = p5 − d5·z4 is then known, and q2, q3 are a planar two-link arm a2, a3 (two elbows).
//!
//! A needle target leaves the roll about the needle free; that roll is q6 alone, so q6 is chosen
//! by rule, not solved for. A full pose reads q6 from where z4 lies in the flange frame.

use super::{
    in_range_equivalent, needle_roll, wrap, Branches, ClosedForm, NeedleBranches, WristReach, BRANCHES,
};
use crate::robot::dh::{DhChain, Joints, JOINTS};
use nalgebra::{Isometry3, Point3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};

/// Branch bit 0: the other shoulder, q1 = ψ + π/2 − acos(d4/ρ) for p5 at polar (ρ, ψ) about the
/// base axis, which puts p5 on the +x1 side of the shoulder. 0 takes + acos: p5 on the −x1 side,
/// where UR's negative a2, a3 reach at zero q2, q3 (the side of `HOME`).
pub(crate) const SHOULDER_FLIP: usize = 1;
/// Branch bit 1: q3 ≤ 0 (0 takes q3 ≥ 0, the side of `HOME`: elbow up for shoulder bit 0).
pub(crate) const ELBOW_DOWN: usize = 2;
/// Branch bit 2: wrist flipped, q5 ≥ 0 with q2 + q3 + q4 turned by π (0 takes q5 ≤ 0, the side of
/// `HOME`).
pub(crate) const WRIST_FLIP: usize = 4;

/// p5 this close to the base axis (m) with d4 as small: any q1 puts it there, and q1 is set to
/// π/2 ± π/2.
const AXIS_EPS: f64 = 1e-12;
/// sin q5 below this: the wrist is straight (q5 taken as 0 or π, an axis error below 1e-12 rad),
/// joint 6 is parallel to joints 2–4, and q2 + q3 + q4 is set by [`straight_wrist_sum`].
const WRIST_EPS: f64 = 1e-12;
/// A cosine (of the shoulder or the elbow) this far past 1 still counts as in reach (rounding
/// where the two solutions meet).
const REACH_EPS: f64 = 1e-12;
/// How far a twist may be from the family's (rad), and a length that must be 0 from 0 (m).
const TWIST_EPS: f64 = 1e-9;
const LENGTH_EPS: f64 = 1e-12;

/// The link lengths the closed form needs, read from a chain with the UR structure: α = π/2, 0, 0,
/// π/2, −π/2, 0; a1 = a4 = a5 = a6 = 0; d2 = d3 = 0. Free: d1, a2, a3 (both non-zero; negative in
/// UR's tables), d4 ≥ 0, d5, d6 and the joint offsets (UR's are 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ur {
    d1: f64,
    a2: f64,
    a3: f64,
    d4: f64,
    d5: f64,
    d6: f64,
    offsets: [f64; JOINTS],
}

/// Whether `value` is `want` to within `eps` (false for NaN).
fn near(value: f64, want: f64, eps: f64) -> bool {
    (value - want).abs() <= eps
}

/// The UR twists with the way messages write them.
const TWISTS: [(f64, &str); JOINTS] =
    [(FRAC_PI_2, "π/2"), (0.0, "0"), (0.0, "0"), (FRAC_PI_2, "π/2"), (-FRAC_PI_2, "−π/2"), (0.0, "0")];

impl ClosedForm for Ur {
    type Needle<'a> = UrNeedle<'a>;

    /// The geometry of `chain`, or which parameter of which joint breaks the UR structure.
    fn of(chain: &DhChain) -> Result<Self, String> {
        let j = &chain.joints;
        for (i, (joint, (alpha, shown))) in j.iter().zip(TWISTS).enumerate() {
            if !near(joint.alpha, alpha, TWIST_EPS) {
                return Err(format!(
                    "joint {}: α = {:.3} rad, the UR family needs {shown}",
                    i + 1,
                    joint.alpha
                ));
            }
            // d2, d3 and a1, a4, a5, a6: the arm plane and the wrist offsets have no other lengths.
            let (name, value) = if matches!(i, 1 | 2) { ("d", joint.d) } else { ("a", joint.a) };
            if !near(value, 0.0, LENGTH_EPS) {
                return Err(format!("joint {}: {name} = {value:.4} m, the UR family needs 0", i + 1));
            }
            for (name, value) in [("d", joint.d), ("a", joint.a), ("offset", joint.offset)] {
                if !value.is_finite() {
                    return Err(format!(
                        "joint {}: {name} = {value}, the UR family needs a finite value",
                        i + 1
                    ));
                }
            }
        }
        for (i, value) in [(1, j[1].a), (2, j[2].a)] {
            if value.abs() <= LENGTH_EPS {
                return Err(format!(
                    "joint {}: a = {value:.4} m, the UR family needs a non-zero link",
                    i + 1
                ));
            }
        }
        if j[3].d < 0.0 {
            return Err(format!("joint 4: d = {:.4} m, the UR family needs d ≥ 0", j[3].d));
        }
        Ok(Self {
            d1: j[0].d,
            a2: j[1].a,
            a3: j[2].a,
            d4: j[3].d,
            d5: j[4].d,
            d6: j[5].d,
            offsets: j.map(|joint| joint.offset),
        })
    }

    /// The shoulder point: frame 1's origin, on the base axis at height d1, base frame.
    fn shoulder(&self) -> Point3<f64> {
        Point3::new(0.0, 0.0, self.d1)
    }

    /// Largest distance from the shoulder to the flange over all joint angles, metres
    /// (the wrist has no centre, so the reach is measured to the flange). From the shoulder the
    /// flange is a2·x2 + a3·x3 + d4·z1 + d5·z4 + d6·z6: the first two lie in the arm plane
    /// (≤ |a2| + |a3|) at right angles to d4·z1, and z4 ⊥ z6 always, so by the triangle inequality
    /// the distance is at most hypot(|a2| + |a3|, d4) + hypot(d5, d6). The bound is attained: with
    /// the elbow straight, q5 and q2 + q3 + q4 can turn the wrist part parallel to the arm part.
    fn flange_reach(&self) -> f64 {
        (self.a2.abs() + self.a3.abs()).hypot(self.d4) + self.d5.hypot(self.d6)
    }

    fn needle<'a>(
        &'a self,
        chain: &'a DhChain,
        tool_length: f64,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> UrNeedle<'a> {
        UrNeedle::new(chain, self, tool_length, tip, axis, q6_near)
    }

    fn pose(&self, chain: &DhChain, flange: &Isometry3<f64>) -> Branches {
        solve_pose(chain, self, flange)
    }

    /// p5 is p4 and d5 at right angles to the arm: at most hypot(|a2| + |a3|, d4) + d5 from the
    /// shoulder, as in [`ClosedForm::flange_reach`].
    fn wrist_reach(&self) -> WristReach {
        WristReach {
            behind: self.d6,
            min: 0.0,
            max: (self.a2.abs() + self.a3.abs()).hypot(self.d4) + self.d5.abs(),
        }
    }

    fn pose_branch(&self, chain: &DhChain, flange: &Isometry3<f64>, branch: usize) -> Option<Joints> {
        if branch >= BRANCHES {
            return None;
        }
        let (arm, q6) = flange_arm(chain, self, flange, branch & (SHOULDER_FLIP | WRIST_FLIP))?;
        Some(assemble(chain, self, &arm, branch & ELBOW_DOWN != 0, q6))
    }
}

/// One shoulder and wrist solution: q1, q5 and q2 + q3 + q4 (DH angles θ, offsets not removed),
/// with p4 in the arm plane and the elbow angle |θ3|; only the elbow's sign is left.
#[derive(Debug, Clone, Copy)]
struct Arm {
    t1: f64,
    t5: f64,
    t234: f64,
    /// p4 from the shoulder, along x1 (radial) and along the base z (up).
    px: f64,
    py: f64,
    elbow: f64,
}

/// q1 of the two shoulders as (ψ + π/2, acos(d4/ρ)) for p5 at polar (ρ, ψ) about the base axis:
/// z1 = (sin θ1, −cos θ1, 0) and p5·z1 = d4, so ρ·sin(θ1 − ψ) = d4. `None` when p5 is nearer the
/// axis than d4 (or not finite).
fn shoulder_of(g: &Ur, p5: &Point3<f64>) -> Option<(f64, f64)> {
    let radius = p5.x.hypot(p5.y);
    if !radius.is_finite() || !p5.z.is_finite() {
        return None;
    }
    let (psi, ratio) = if radius > AXIS_EPS {
        (p5.y.atan2(p5.x), g.d4 / radius)
    } else if g.d4 <= AXIS_EPS {
        // On the axis with no shoulder offset: every q1 works; ψ = 0 makes them 0 and π.
        (0.0, 0.0)
    } else {
        return None;
    };
    if ratio > 1.0 + REACH_EPS {
        return None;
    }
    Some((psi + FRAC_PI_2, ratio.min(1.0).acos()))
}

/// θ1 of shoulder bit `shoulder` (0 or [`SHOULDER_FLIP`]) from [`shoulder_of`]'s pair.
fn shoulder_angle((base, gamma): (f64, f64), shoulder: usize) -> f64 {
    if shoulder == 0 {
        base + gamma
    } else {
        base - gamma
    }
}

/// q2 + q3 + q4 where the wrist is straight: joint 6 then turns about z1 like joints 2–4, so any
/// sum works for the needle and the choice only moves p4 on the circle of radius d5 about p5 (in
/// the arm plane, at (x, y) from the shoulder). z4 along ±(x, y) puts p4 nearest to and farthest
/// from the shoulder, at |ρ ∓ d5|; the one nearer max(|a2|, |a3|), the middle of the two-link
/// arm's annulus of reach, is kept. Where one of them is in reach this keeps a solution, so no
/// reachable target is lost unless |d5| > min(|a2|, |a3|) (never on a UR: 0.085–0.116 m
/// against ≥ 0.21 m).
fn straight_wrist_sum(g: &Ur, x: f64, y: f64) -> f64 {
    let rho = x.hypot(y);
    let (dx, dy) = if rho > AXIS_EPS { (x / rho, y / rho) } else { (1.0, 0.0) };
    let mid = g.a2.abs().max(g.a3.abs());
    let sigma = if ((rho - g.d5).abs() - mid).abs() <= ((rho + g.d5).abs() - mid).abs() { 1.0 } else { -1.0 };
    // z4 = sin θ234·x1 − cos θ234·z in the arm plane (see `arm_solution`).
    (sigma * dx).atan2(-sigma * dy)
}

/// Shoulder and wrist solution for p5 and the flange z axis `z6` (unit, base frame) at shoulder
/// angle `t1`, the wrist flipped or not; `None` when p4 is out of the two-link arm's reach.
fn arm_solution(g: &Ur, p5: &Point3<f64>, z6: &Vector3<f64>, t1: f64, flip: bool) -> Option<Arm> {
    let (s1, c1) = t1.sin_cos();
    // The arm plane is spanned by x1 = (c1, s1, 0) and the base z; z1 = (s1, −c1, 0) is its
    // normal. With R04 = Rz(θ1)·Rx(π/2)·Rz(θ234)·Rx(π/2): x4 = cos θ234·x1 + sin θ234·z,
    // z4 = sin θ234·x1 − cos θ234·z, y4 = z1, and z6 = −sin θ5·x4 + cos θ5·z1.
    let (zr, zu, zn) = (z6.x * c1 + z6.y * s1, z6.z, z6.x * s1 - z6.y * c1);
    let (x, y) = (p5.x * c1 + p5.y * s1, p5.z - g.d1);
    // Hawkins reads cos θ5 from p6·z1 − d4 = d6·cos θ5; a needle gives z6 itself, which needs no
    // d6 ≠ 0, and |sin θ5| from the in-plane part keeps θ5 exact where the wrist is nearly straight.
    let sin5 = zr.hypot(zu);
    let (t5, t234) = if sin5 > WRIST_EPS {
        let t5 = sin5.atan2(zn);
        // (zr, zu) = −sin θ5·(cos θ234, sin θ234): divide by sin θ5 < 0 (bit 0) or > 0 (flipped).
        if flip {
            (t5, (-zu).atan2(-zr))
        } else {
            (-t5, zu.atan2(zr))
        }
    } else {
        // Both wrist branches are this one pose.
        (if zn >= 0.0 { 0.0 } else { PI }, straight_wrist_sum(g, x, y))
    };
    let (s234, c234) = t234.sin_cos();
    let (px, py) = (x - g.d5 * s234, y + g.d5 * c234);
    // p4 = a2·(c2, s2) + a3·(c23, s23) in the plane: the law of cosines gives θ3.
    let cos3 = (px * px + py * py - g.a2 * g.a2 - g.a3 * g.a3) / (2.0 * g.a2 * g.a3);
    if cos3.is_nan() || cos3.abs() > 1.0 + REACH_EPS {
        return None; // out of reach, or NaN
    }
    Some(Arm { t1, t5, t234, px, py, elbow: cos3.clamp(-1.0, 1.0).acos() })
}

/// The pose of `arm` with the elbow `down` or not and q6 as given (already a joint angle).
fn assemble(chain: &DhChain, g: &Ur, arm: &Arm, down: bool, q6: f64) -> Joints {
    let t3 = if down { -arm.elbow } else { arm.elbow };
    let (s3, c3) = t3.sin_cos();
    // p4 = e^{iθ2}·(a2 + a3·e^{iθ3}); where p4 is at the shoulder (|a2| = |a3|, folded) atan2(0, 0)
    // = 0 picks θ2, any of which is exact.
    let t2 = arm.py.atan2(arm.px) - (g.a3 * s3).atan2(g.a2 + g.a3 * c3);
    let t4 = arm.t234 - t2 - t3;
    let theta = [arm.t1, t2, t3, t4, arm.t5];
    let r = |i: usize| in_range_equivalent(&chain.joints[i].range, theta[i] - g.offsets[i]);
    [r(0), r(1), r(2), r(3), r(4), q6]
}

/// Index of a branch's shoulder and wrist solution (shoulder bit + 2 × wrist bit).
fn arm_index(branch: usize) -> usize {
    (branch & SHOULDER_FLIP) | ((branch & WRIST_FLIP) >> 1)
}

/// The poses of one needle target solved one branch at a time and only when asked: the shoulder
/// pair is solved up front (one atan2 and acos), each shoulder and wrist solution when a branch
/// first needs it; its two elbows share it. The needle is normalised here (no pose at all when it
/// is zero or not finite).
#[derive(Debug, Clone)]
pub struct UrNeedle<'a> {
    chain: &'a DhChain,
    g: &'a Ur,
    /// Unit needle direction; `None` for a bad axis.
    z6: Option<Vector3<f64>>,
    p5: Point3<f64>,
    /// [`shoulder_of`] p5, `None` when out of reach.
    shoulder: Option<(f64, f64)>,
    q6: f64,
    /// Per shoulder and wrist solution ([`arm_index`]), once solved.
    arms: [Option<Option<Arm>>; 4],
}

impl<'a> UrNeedle<'a> {
    fn new(
        chain: &'a DhChain,
        g: &'a Ur,
        tool_length: f64,
        tip: &Point3<f64>,
        axis: &Vector3<f64>,
        q6_near: f64,
    ) -> Self {
        // A NaN axis normalises to NaN, a huge one to zero through an overflowing norm: the length
        // check refuses both.
        let z6 = axis.try_normalize(1e-12).filter(|a| a.norm_squared() > 0.5);
        let (p5, shoulder) = match &z6 {
            Some(z6) => {
                let p5 = tip - z6 * (tool_length + g.d6);
                (p5, shoulder_of(g, &p5))
            }
            None => (*tip, None),
        };
        Self { chain, g, z6, p5, shoulder, q6: needle_roll(chain, q6_near), arms: [None; 4] }
    }
}

impl NeedleBranches for UrNeedle<'_> {
    fn branch(&mut self, branch: usize) -> Option<Joints> {
        if branch >= BRANCHES {
            return None;
        }
        let (g, z6) = (self.g, self.z6.as_ref()?);
        let shoulder = self.shoulder?;
        let p5 = &self.p5;
        let arm = self.arms[arm_index(branch)]
            .get_or_insert_with(|| {
                let t1 = shoulder_angle(shoulder, branch & SHOULDER_FLIP);
                arm_solution(g, p5, z6, t1, branch & WRIST_FLIP != 0)
            })
            .as_ref()?;
        Some(assemble(self.chain, g, arm, branch & ELBOW_DOWN != 0, self.q6))
    }
}

/// Every pose that puts the flange at `flange` (base frame), with the same branch numbering as
/// the needle solver; q6 is the equivalent inside its range nearest to the (−π, π] value. `None`
/// everywhere for a non-finite pose.
fn solve_pose(chain: &DhChain, g: &Ur, flange: &Isometry3<f64>) -> Branches {
    let mut out = [None; BRANCHES];
    for arm_bits in [0, SHOULDER_FLIP, WRIST_FLIP, SHOULDER_FLIP | WRIST_FLIP] {
        let Some((arm, q6)) = flange_arm(chain, g, flange, arm_bits) else { continue };
        for down in [0, ELBOW_DOWN] {
            out[arm_bits | down] = Some(assemble(chain, g, &arm, down != 0, q6));
        }
    }
    out
}

/// The shoulder and wrist solution `arm_bits` (shoulder and wrist bits) that puts the flange at
/// `flange`, with its q6; the elbow's sign is left.
fn flange_arm(chain: &DhChain, g: &Ur, flange: &Isometry3<f64>, arm_bits: usize) -> Option<(Arm, f64)> {
    let x6 = flange.rotation * Vector3::x();
    let y6 = flange.rotation * Vector3::y();
    let z6 = flange.rotation * Vector3::z();
    if !x6.iter().chain(y6.iter()).chain(z6.iter()).all(|v| v.is_finite()) {
        return None;
    }
    let p5 = Point3::from(flange.translation.vector - z6 * g.d6);
    let t1 = shoulder_angle(shoulder_of(g, &p5)?, arm_bits & SHOULDER_FLIP);
    let arm = arm_solution(g, &p5, &z6, t1, arm_bits & WRIST_FLIP != 0)?;
    // z4 in the flange frame is (−sin θ6, −cos θ6, 0) whatever θ5: q6 turns the known z4 (from θ1,
    // θ234) onto it. No division by sin θ5, so it also holds at a straight wrist, where θ234 was
    // chosen and θ6 absorbs the rest of the roll.
    let (s1, c1) = arm.t1.sin_cos();
    let (s234, c234) = arm.t234.sin_cos();
    let z4 = Vector3::new(s234 * c1, s234 * s1, -c234);
    let theta6 = wrap((-z4.dot(&x6)).atan2(-z4.dot(&y6)) - g.offsets[5]);
    Some((arm, chain.joints[5].range.best_equivalent(theta6, theta6)))
}

#[cfg(test)]
#[path = "ur_tests.rs"]
mod tests;
