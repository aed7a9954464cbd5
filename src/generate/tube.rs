//! Tubes swept along curves: circles of radius `a(s)` in the plane normal to a centre curve.
//! By Pappus' theorem for tubes, while `a` stays below the curvature radius and distant parts do
//! not touch, the volume is `∫ π a(s)² ds` whatever the curve's shape. Rings use a frame (N, B)
//! with `N × B = T`, so they run counter-clockwise about the direction of travel and the shell
//! faces outward, like the rings of a lathe.

use std::f64::consts::{PI, TAU};

use nalgebra::{Point3, Vector3};

use super::build::{capped_grid, periodic_grid};
use super::quadrature;
use crate::mesh::Mesh;

/// The ring of `m` points of radius `a` about `centre` in the plane spanned by `n` and `b`.
fn ring(centre: Point3<f64>, n: Vector3<f64>, b: Vector3<f64>, a: f64, m: usize) -> Vec<Point3<f64>> {
    (0..m)
        .map(|i| {
            let u = TAU * i as f64 / m as f64;
            centre + a * (u.cos() * n + u.sin() * b)
        })
        .collect()
}

/// A (p, q) torus knot on the torus of radii `major`, `minor`: the curve winds p times about the
/// z axis and q times through the hole.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TorusKnot {
    pub p: f64,
    pub q: f64,
    pub major: f64,
    pub minor: f64,
}

impl TorusKnot {
    pub(crate) fn point(&self, t: f64) -> Point3<f64> {
        let rho = self.major + self.minor * (self.q * t).cos();
        Point3::new(rho * (self.p * t).cos(), rho * (self.p * t).sin(), self.minor * (self.q * t).sin())
    }

    pub(crate) fn derivative(&self, t: f64) -> Vector3<f64> {
        let rho = self.major + self.minor * (self.q * t).cos();
        let drho = -self.minor * self.q * (self.q * t).sin();
        let (c, s) = ((self.p * t).cos(), (self.p * t).sin());
        Vector3::new(
            drho * c - rho * self.p * s,
            drho * s + rho * self.p * c,
            self.minor * self.q * (self.q * t).cos(),
        )
    }

    /// The torus' outward normal where the knot passes. The knot lies on the torus, so this is
    /// exactly perpendicular to its tangent: a closed, twist-free frame without parallel transport.
    pub(crate) fn normal(&self, t: f64) -> Vector3<f64> {
        let (c, s) = ((self.p * t).cos(), (self.p * t).sin());
        let (cq, sq) = ((self.q * t).cos(), (self.q * t).sin());
        Vector3::new(cq * c, cq * s, sq)
    }

    /// Length of the closed curve: the periodic trapezoid rule, exponentially accurate.
    pub(crate) fn length(&self) -> f64 {
        quadrature::periodic(8192, |t| self.derivative(t).norm())
    }

    /// A tube of radius `a` along the knot: `m` points per ring, `rings` rings equally spaced in
    /// the parameter.
    pub(crate) fn tube(&self, a: f64, m: usize, rings: usize) -> Mesh {
        let rings: Vec<_> = (0..rings)
            .map(|j| {
                let t = TAU * j as f64 / rings as f64;
                let tangent = self.derivative(t).normalize();
                let n = self.normal(t);
                ring(self.point(t), n, tangent.cross(&n), a, m)
            })
            .collect();
        periodic_grid(&rings)
    }
}

/// A banana: a tube along a circular arc of radius `bend` in the xy plane, spanning `sweep`
/// radians, whose radius tapers as `a(τ) = a_max √sin(πτ)` to closed, rounded tips.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Banana {
    pub bend: f64,
    pub sweep: f64,
    pub a_max: f64,
}

impl Banana {
    /// `∫ π a² ds = π a_max² · bend · sweep · ∫₀¹ sin(πτ) dτ = 2 a_max² · bend · sweep`
    /// (exact for the solid: each disc lies in a half-plane through the z axis with its centroid
    /// at distance `bend`).
    pub(crate) fn volume(&self) -> f64 {
        2.0 * self.a_max * self.a_max * self.bend * self.sweep
    }

    /// `m` points per ring, `steps` steps from tip to tip. The rings cluster towards the tips
    /// (`τ = (1 − cos(πk/steps))/2`), where the radius changes fastest.
    pub(crate) fn mesh(&self, m: usize, steps: usize) -> Mesh {
        let start = -self.sweep / 2.0;
        let at = |tau: f64| {
            let phi = start + self.sweep * tau;
            let n = Vector3::new(phi.cos(), phi.sin(), 0.0);
            (Point3::from(self.bend * n), n)
        };
        // The tangent (−sin φ, cos φ, 0) and N = (cos φ, sin φ, 0) give B = T × N = −z.
        let b = -Vector3::z();
        let rings: Vec<_> = (1..steps)
            .map(|k| {
                let tau = (1.0 - (PI * k as f64 / steps as f64).cos()) / 2.0;
                let (centre, n) = at(tau);
                ring(centre, n, b, self.a_max * (PI * tau).sin().sqrt(), m)
            })
            .collect();
        capped_grid(at(0.0).0, &rings, at(1.0).0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn knot_frame_is_orthonormal_and_closes() {
        let knot = TorusKnot { p: 2.0, q: 3.0, major: 2.0, minor: 1.0 };
        for k in 0..100 {
            let t = TAU * k as f64 / 100.0;
            assert_relative_eq!(knot.normal(t).dot(&knot.derivative(t)), 0.0, epsilon = 1e-12);
            assert_relative_eq!(knot.normal(t).norm(), 1.0, epsilon = 1e-15);
        }
        assert_relative_eq!(knot.point(0.0), knot.point(TAU), epsilon = 1e-12);
    }

    #[test]
    fn circle_knot_length_is_exact() {
        // p = 1, q = 0, minor = 0: the circle of radius `major`.
        let circle = TorusKnot { p: 1.0, q: 0.0, major: 1.5, minor: 0.0 };
        assert_relative_eq!(circle.length(), TAU * 1.5, max_relative = 1e-14);
    }
}
