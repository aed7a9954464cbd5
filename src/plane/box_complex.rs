//! The thesis' plane search, kept as the faithful baseline: Box's constrained "complex" method
//! (1965) over the plane coefficients `(A, B, C)` of `Ax + By + Cz = 0` through the centroid,
//! minimising `f = |V1 − V2|`. Six points inside the explicit bounds A, B ∈ [−5, 5], C ∈ [0, 5]
//! and the implicit one (not all zero); the worst point is reflected through the centroid of the
//! others by α = 1.3 and pulled halfway back while it stays the worst; the search stops after 100
//! iterations without improvement, when the complex has shrunk to nothing, or on an exact answer,
//! and returns the best point. `f` is memoised per point and only one half's volume is computed.
//!
//! The cost model is the thesis' too: each evaluation clips every triangle of the mesh (its time
//! grows linearly with the triangle count, thesis §4), with no acceleration structure.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use super::clip::volume_above_full_pass;
use crate::mesh::Mesh;
use crate::rng::SplitMix64;

const POINTS: usize = 6;
const ALPHA: f64 = 1.3;
const LOWER: [f64; 3] = [-5.0, -5.0, 0.0];
const UPPER: [f64; 3] = [5.0, 5.0, 5.0];
const START: [f64; 3] = [0.5, 0.5, 0.5];
const PATIENCE: usize = 100;
/// A reflected point that leaves the bounds is put back this far inside them (Box's δ).
const INSIDE: f64 = 1e-6;
/// How often a point that stays the worst is halved toward the centroid before giving up.
const MAX_HALVINGS: usize = 30;
/// Coefficients all below this in magnitude violate the implicit constraint.
const NOT_ALL_ZERO: f64 = 1e-9;

/// Normal of the best plane through `origin` (the centroid) found for a mesh of volume `total`
/// (unit), and the number of volume evaluations (memo misses).
pub(crate) fn box_normal(mesh: &Mesh, origin: Point3<f64>, total: f64, seed: u64) -> (Vector3<f64>, usize) {
    let mut rng = SplitMix64::new(seed);
    let mut memo: HashMap<[u64; 3], f64> = HashMap::new();
    let mut f = |x: &Vector3<f64>| -> f64 {
        *memo.entry([x.x.to_bits(), x.y.to_bits(), x.z.to_bits()]).or_insert_with(|| {
            let n = x.normalize();
            let v1 = volume_above_full_pass(mesh, origin, &n, 0.0);
            let v2 = total - v1;
            (v1 - v2).abs()
        })
    };

    let mut points: Vec<Vector3<f64>> = vec![Vector3::from(START)];
    while points.len() < POINTS {
        let mut x = Vector3::from_fn(|i, _| LOWER[i] + rng.next_f64() * (UPPER[i] - LOWER[i]));
        while !feasible(&x) {
            x = (x + centroid(&points, usize::MAX)) / 2.0;
        }
        points.push(x);
    }
    let mut values: Vec<f64> = points.iter().map(&mut f).collect();
    let mut best = argmin(&values);
    let mut since_improvement = 0;
    while since_improvement < PATIENCE && values[best] > 0.0 {
        let worst = argmax(&values);
        let c = centroid(&points, worst);
        if points.iter().all(|p| (p - c).norm() < 1e-14) {
            break;
        }
        let mut x = c + (c - points[worst]) * ALPHA;
        for i in 0..3 {
            x[i] = x[i].clamp(LOWER[i] + INSIDE, UPPER[i] - INSIDE);
        }
        while !feasible(&x) {
            x = (x + c) / 2.0;
        }
        let others_worst =
            values.iter().enumerate().filter(|&(i, _)| i != worst).map(|(_, v)| *v).fold(f64::MIN, f64::max);
        let mut value = f(&x);
        for _ in 0..MAX_HALVINGS {
            if value <= others_worst {
                break;
            }
            x = (x + c) / 2.0;
            value = f(&x);
        }
        points[worst] = x;
        values[worst] = value;
        let new_best = argmin(&values);
        if values[new_best] < values[best] {
            since_improvement = 0;
        } else {
            since_improvement += 1;
        }
        best = new_best;
    }
    let evaluations = memo.len();
    (points[best].normalize(), evaluations)
}

fn feasible(x: &Vector3<f64>) -> bool {
    x.amax() >= NOT_ALL_ZERO
}

/// Centroid of all points but `skip`.
fn centroid(points: &[Vector3<f64>], skip: usize) -> Vector3<f64> {
    let (sum, count) = points
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != skip)
        .fold((Vector3::zeros(), 0usize), |(s, k), (_, p)| (s + p, k + 1));
    sum / count.max(1) as f64
}

fn argmin(values: &[f64]) -> usize {
    (0..values.len()).min_by(|&a, &b| values[a].total_cmp(&values[b])).unwrap_or(0)
}

fn argmax(values: &[f64]) -> usize {
    (0..values.len()).max_by(|&a, &b| values[a].total_cmp(&values[b])).unwrap_or(0)
}
