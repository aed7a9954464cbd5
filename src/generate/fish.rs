//! A flat, nearly two-dimensional fish: a lens whose outline is a polar curve `r(θ)` (an elliptic
//! body plus two Gaussian tail lobes, so it is star-shaped about the origin by construction) and
//! whose half-thickness falls from `H` in the middle to zero at the outline as `H(1 − s²)`, `s` the
//! fraction of the way out. The volume is `∫∫ 2H(1 − s²) s r² ds dθ = (H/2) ∫ r(θ)² dθ`.

use std::f64::consts::{PI, TAU};

use nalgebra::Point3;

use super::build::capped_grid;
use super::quadrature;
use crate::mesh::Mesh;

/// Fish outline and thickness. Length ≈ `body + tail` along x, head towards +x.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Fish {
    /// Half-length of the elliptic body.
    pub body: f64,
    /// Half-height of the body.
    pub girth: f64,
    /// How far the tail lobes reach beyond the body.
    pub tail: f64,
    /// Half the thickness in the middle.
    pub half_thickness: f64,
}

impl Fish {
    /// The outline's distance from the origin in the direction θ.
    pub(crate) fn outline(&self, theta: f64) -> f64 {
        let (a, b) = (self.body, self.girth);
        let ellipse = a * b / ((b * theta.cos()).hypot(a * theta.sin()));
        // Two lobes at θ = π ± 0.35 leave a notch at θ = π: a forked tail fin.
        let lobe = |centre: f64| {
            let mut d = (theta - centre).rem_euclid(TAU);
            if d > PI {
                d -= TAU;
            }
            (-(d / 0.13).powi(2)).exp()
        };
        ellipse + self.tail * (lobe(PI - 0.35) + lobe(PI + 0.35))
    }

    pub(crate) fn volume(&self) -> f64 {
        self.half_thickness / 2.0 * quadrature::periodic(1 << 14, |t| self.outline(t).powi(2))
    }

    /// `around` points per ring and `rings` rings on each face between centre and outline.
    pub(crate) fn mesh(&self, around: usize, rings: usize) -> Mesh {
        let ring = |s: f64, z: f64| -> Vec<Point3<f64>> {
            (0..around)
                .map(|i| {
                    let theta = TAU * i as f64 / around as f64;
                    let r = s * self.outline(theta);
                    Point3::new(r * theta.cos(), r * theta.sin(), z)
                })
                .collect()
        };
        let h = |s: f64| self.half_thickness * (1.0 - s * s);
        // Bottom face outward from the centre, the shared outline, then the top face inward.
        let mut all: Vec<Vec<Point3<f64>>> = (1..=rings)
            .map(|j| {
                let s = j as f64 / rings as f64;
                ring(s, -h(s))
            })
            .collect();
        all.extend((1..rings).rev().map(|j| {
            let s = j as f64 / rings as f64;
            ring(s, h(s))
        }));
        capped_grid(
            Point3::new(0.0, 0.0, -self.half_thickness),
            &all,
            Point3::new(0.0, 0.0, self.half_thickness),
        )
    }
}
