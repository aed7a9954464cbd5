//! The exact halving plane through the volume centroid. `g(n) = V_above(n) − V/2` is continuous
//! and odd on the sphere of normals (`g(−n) = −g(n)`), so on the great circle
//! `n(θ) = cos θ·n0 + sin θ·u` it changes sign between `θ = −π/2` and `θ = π/2`: a root exists,
//! and bracketing root finding reaches it to machine precision.
//!
//! The rule that picks one plane among the many: `n0` is the axis of least inertia (the object's
//! longest direction, so the cut goes across it, as a person halves a banana) and `u` the axis of
//! greatest inertia. `g(0)` and `g(π/2)` tell on which side of `n0` the sign changes; Newton steps
//! start at `θ = 0` inside that quarter circle, kept in the shrinking sign-change bracket (bisection
//! where a step would leave it), so the root is the one Newton's method reaches from `n0` — in
//! practice the nearest on that side — in about half a dozen evaluations. The derivative comes with each
//! evaluation: turning the plane at rate `n′(θ)` changes `V_above` by `n′(θ)·∫ x dA` over the
//! cross-section.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{SymmetricEigen, Vector3};

use super::root::{newton_bracketed, Sample};
use super::volume_tree::VolumeTree;
use crate::mesh::volume::MassProperties;

/// Newton steps in θ below this (radians) are the last: the error after one is about its square.
const FINAL_STEP: f64 = 1e-9;

/// Normal of the halving plane through the tree's origin (the centroid) and the evaluations made.
pub(crate) fn exact_normal(tree: &VolumeTree, mass: &MassProperties) -> (Vector3<f64>, usize) {
    let (n0, u) = principal_axes(mass);
    let circle = GreatCircle { tree, n0, u };
    let normal = |theta: f64| circle.normal(theta);
    let mut evaluations = 0;
    let mut g = |theta: f64| {
        evaluations += 1;
        circle.sample(theta)
    };
    let start = g(0.0);
    if start.f == 0.0 {
        return (n0, evaluations);
    }
    let end = g(FRAC_PI_2);
    // g(−π/2) = −g(π/2), and so is its derivative: the sign change is on the side where g ends
    // opposite to g(0).
    let side = if end.f.signum() != start.f.signum() { 1.0 } else { -1.0 };
    let far = Sample { x: side * FRAC_PI_2, f: side * end.f, df: side * end.df };
    let root = root_between(g, start, far);
    (normal(root.x), evaluations)
}

/// The root of `g` between two samples of opposite sign, by bracketed Newton steps in θ.
pub(crate) fn root_between(mut g: impl FnMut(f64) -> Sample, a: Sample, b: Sample) -> Sample {
    let (root, _) = newton_bracketed(
        |theta| {
            let s = g(theta);
            (s.f, s.df)
        },
        a,
        b,
        FINAL_STEP,
    );
    root
}

/// The planes through the tree's origin with normals `n(θ) = cos θ·n0 + sin θ·u` (`n0 ⊥ u`,
/// both unit), and `g(θ) = V_above(n(θ)) − V/2` on them.
pub(crate) struct GreatCircle<'t, 'm> {
    pub tree: &'t VolumeTree<'m>,
    pub n0: Vector3<f64>,
    pub u: Vector3<f64>,
}

impl GreatCircle<'_, '_> {
    pub(crate) fn normal(&self, theta: f64) -> Vector3<f64> {
        self.n0 * theta.cos() + self.u * theta.sin()
    }

    /// `g(θ)` with its derivative: turning the plane at rate `n′(θ)` changes `V_above` by
    /// `n′(θ)·∫ x dA` over the cross-section.
    pub(crate) fn sample(&self, theta: f64) -> Sample {
        let slice = self.tree.slice(&self.normal(theta), 0.0);
        let turning = self.u * theta.cos() - self.n0 * theta.sin();
        Sample {
            x: theta,
            f: slice.volume_above - self.tree.volume() / 2.0,
            df: turning.dot(&slice.section_moment),
        }
    }
}

/// The axes of least and greatest inertia (unit, each with its largest component positive so the
/// choice does not depend on the eigen solver's sign).
pub(crate) fn principal_axes(mass: &MassProperties) -> (Vector3<f64>, Vector3<f64>) {
    let eigen = SymmetricEigen::new(mass.inertia);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let axis = |i: usize| canonical_sign(eigen.eigenvectors.column(order[i]).into_owned().normalize());
    let n0 = axis(0);
    // Make u exactly perpendicular to n0 so n(θ) stays unit.
    let u = axis(2);
    let u = (u - n0 * n0.dot(&u)).normalize();
    (n0, u)
}

/// `v` or `−v`, whichever points up: `z > 0`, else `y > 0`, else `x > 0` (the thesis' `C > 0`).
pub(crate) fn upward(v: Vector3<f64>) -> Vector3<f64> {
    let key = if v.z != 0.0 {
        v.z
    } else if v.y != 0.0 {
        v.y
    } else {
        v.x
    };
    if key < 0.0 {
        -v
    } else {
        v
    }
}

/// `v` or `−v`, whichever has its largest-magnitude component positive (ties: the first).
pub(crate) fn canonical_sign(v: Vector3<f64>) -> Vector3<f64> {
    let i = v.iamax();
    if v[i] < 0.0 {
        -v
    } else {
        v
    }
}
