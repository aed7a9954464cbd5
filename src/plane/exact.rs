//! The exact halving plane through the volume centroid. `g(n) = V_above(n) − V/2` is continuous
//! and odd on the sphere of normals (`g(−n) = −g(n)`), so on the great circle
//! `n(θ) = cos θ·n0 + sin θ·u` it changes sign between `θ = −π/2` and `θ = π/2`: a root exists,
//! and bracketing root finding reaches it to machine precision.
//!
//! The rule that picks one plane among the many: `n0` is the axis of least inertia (the object's
//! longest direction, so the cut goes across it, as a person halves a banana) and `u` the axis of
//! greatest inertia. Steps of π/64, π/32, … π/2 go out from `θ = 0` on the side where `g` changes
//! sign; the first bracket found is refined by Brent's method, so the root is the one nearest to
//! `n0` on that side at the resolution of the steps.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{SymmetricEigen, Vector3};

use super::root::brent;
use super::volume_tree::VolumeTree;
use crate::mesh::volume::MassProperties;

/// Normal of the halving plane through the tree's origin (the centroid) and the evaluations made.
pub fn exact_normal(tree: &VolumeTree, mass: &MassProperties) -> (Vector3<f64>, usize) {
    let (n0, u) = principal_axes(mass);
    let half = tree.volume() / 2.0;
    let normal = |theta: f64| n0 * theta.cos() + u * theta.sin();
    let mut evaluations = 0;
    let mut g = |theta: f64| {
        evaluations += 1;
        tree.volume_above(&normal(theta), 0.0) - half
    };
    let g0 = g(0.0);
    if g0 == 0.0 {
        return (n0, evaluations);
    }
    let g_end = g(FRAC_PI_2);
    // g(−π/2) = −g(π/2): the sign change is on the side where g ends opposite to g0.
    let side = if g_end.signum() != g0.signum() { 1.0 } else { -1.0 };
    let (mut lo, mut g_lo) = (0.0, g0);
    let mut step = FRAC_PI_2 / 32.0;
    let (hi, g_hi) = loop {
        let theta = (lo + step).min(FRAC_PI_2);
        let value = if theta >= FRAC_PI_2 { side * g_end } else { g(side * theta) };
        if value == 0.0 || value.signum() != g_lo.signum() || theta >= FRAC_PI_2 {
            break (theta, value);
        }
        (lo, g_lo) = (theta, value);
        step *= 2.0;
    };
    // Refine in the signed angle; brent's counter adds to ours through the closure.
    let (root, _) = brent(&mut g, side * lo, g_lo, side * hi, g_hi);
    (normal(root), evaluations)
}

/// The axes of least and greatest inertia (unit, each with its largest component positive so the
/// choice does not depend on the eigen solver's sign).
pub fn principal_axes(mass: &MassProperties) -> (Vector3<f64>, Vector3<f64>) {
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
pub fn upward(v: Vector3<f64>) -> Vector3<f64> {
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
pub fn canonical_sign(v: Vector3<f64>) -> Vector3<f64> {
    let i = v.iamax();
    if v[i] < 0.0 {
        -v
    } else {
        v
    }
}
