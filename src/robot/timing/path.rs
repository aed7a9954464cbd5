//! The time-optimal timing of a fixed path (TOPP-RA, Pham & Pham 2018), from rest to rest.
//!
//! The path is given by samples at shares `s` of the move; between them it is the natural cubic
//! spline through them, coordinate by coordinate (as TOPP-RA's own `SplineInterpolator` reads a
//! sampled path). On a grid of at least [`GRID_PER_MOVE`] steps that holds every sample, with
//! `x = ṡ²` at the grid points and `u = s̈` constant on each step (`x_{i+1} = x_i + 2Δ_i u_i`),
//! every coordinate `c` must keep `|c'(s)|·√x ≤ v` and `|c'(s)·u + c''(s)·x| ≤ a` at every grid
//! point: per point, a set of half-planes in `(u, x)`.
//! - Backwards, the largest `x` at each point from which the end is reached at rest: the highest
//!   point of a polygon, exact from the pairs of its lower and upper bounds on `u`.
//! - Forwards from rest, the largest `u` that keeps the next point inside.
//!
//! The spline and the grid are the model; what a reader checks are the samples and their times.
//! If their finite differences ([`super::difference_ratios`]) exceed a limit (the constraints hold
//! at the grid points, not between them), the whole move is slowed uniformly until they do not.

/// Fewest grid steps of a move (TOPP-RA's default grid has at least 100 points too).
pub(crate) const GRID_PER_MOVE: usize = 100;

/// Squared path speeds above this are capped (a path that hardly moves a coordinate), 1/s².
const MAX_SQUARED_SPEED: f64 = 1e12;

/// Speed and acceleration limit of one coordinate of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathLimit {
    pub(crate) speed: f64,
    pub(crate) accel: f64,
}

/// Second derivatives at the knots `s` of the natural cubic spline through `y`.
fn spline_moments(s: &[f64], y: &[f64]) -> Vec<f64> {
    let n = s.len();
    let mut m = vec![0.0; n];
    if n < 3 {
        return m;
    }
    // The tridiagonal system of the inner knots, by the Thomas algorithm.
    let (mut diag, mut rhs) = (vec![0.0; n], vec![0.0; n]);
    for k in 1..n - 1 {
        let (h0, h1) = (s[k] - s[k - 1], s[k + 1] - s[k]);
        diag[k] = 2.0 * (h0 + h1);
        rhs[k] = 6.0 * ((y[k + 1] - y[k]) / h1 - (y[k] - y[k - 1]) / h0);
        if k > 1 {
            let w = h0 / diag[k - 1];
            diag[k] -= w * h0;
            rhs[k] -= w * rhs[k - 1];
        }
    }
    for k in (1..n - 1).rev() {
        let h1 = s[k + 1] - s[k];
        let above = if k + 1 < n - 1 { h1 * m[k + 1] } else { 0.0 };
        m[k] = (rhs[k] - above) / diag[k];
    }
    m
}

/// First and second derivative at `x` in `[s0, s1]` of the spline piece through `(s0, y0)`,
/// `(s1, y1)` with moments `m0`, `m1`.
fn spline_derivatives(
    x: f64,
    (s0, s1): (f64, f64),
    (y0, y1): (f64, f64),
    (m0, m1): (f64, f64),
) -> (f64, f64) {
    let h = s1 - s0;
    let (a, b) = ((s1 - x) / h, (x - s0) / h);
    let d1 = (y1 - y0) / h - (3.0 * a * a - 1.0) / 6.0 * h * m0 + (3.0 * b * b - 1.0) / 6.0 * h * m1;
    (d1, a * m0 + b * m1)
}

/// The half-planes of one grid point: per coordinate that moves, a band `|u − slope·x| ≤ width`
/// (its acceleration limit: `u` between `slope·x − width` and `slope·x + width`), and the cap on
/// `x` of the speed limits. Fixed-size, as there is one per grid point of every move.
struct Bounds<const N: usize> {
    bands: [(f64, f64); N],
    count: usize,
    max_x: f64,
}

impl<const N: usize> Bounds<N> {
    fn of(d1: &[f64; N], d2: &[f64; N], limits: &[PathLimit; N]) -> Self {
        let mut bounds = Self { bands: [(0.0, 0.0); N], count: 0, max_x: MAX_SQUARED_SPEED };
        for j in 0..N {
            let (v, a) = (limits[j].speed, limits[j].accel);
            if d1[j].abs() > 1e-12 {
                bounds.max_x = bounds.max_x.min((v / d1[j]).powi(2));
                bounds.bands[bounds.count] = (-d2[j] / d1[j], a / d1[j].abs());
                bounds.count += 1;
            } else if d2[j] != 0.0 {
                bounds.max_x = bounds.max_x.min(a / d2[j].abs());
            }
        }
        bounds
    }

    /// The largest `x` at which some `u` satisfies every bound and leads over a step `step` to a
    /// next `x` in `[0, reach]` (0 is always such an `x`): the bounds as lines `u = slope·x + at`,
    /// the bands' and the step's own (the next `x` at least 0, at most `reach`), and of each pair of
    /// a lower and an upper line the `x` where they cross.
    fn highest(&self, step: f64, reach: f64) -> f64 {
        let run = -1.0 / (2.0 * step);
        let bands = &self.bands[..self.count];
        let mut best = self.max_x;
        for (ls, la) in bands.iter().map(|&(s, w)| (s, -w)).chain([(run, 0.0)]) {
            for (us, ua) in bands.iter().copied().chain([(run, reach / (2.0 * step))]) {
                // ls·x + la ≤ us·x + ua bounds x from above where ls > us.
                if ls > us {
                    best = best.min((ua - la) / (ls - us));
                }
            }
        }
        best.max(0.0)
    }

    /// The largest `u` at `x` with the next `x` at most `reach` over a step `step`.
    fn fastest(&self, x: f64, step: f64, reach: f64) -> f64 {
        let bands = self.bands[..self.count].iter();
        bands.map(|&(s, w)| s * x + w).fold((reach - x) / (2.0 * step), f64::min)
    }
}

/// The times of the samples `points` (at shares `s`, ascending from 0 to 1) of a path from rest to
/// rest, each coordinate within its `limits`: time-optimal on the spline through the samples, and
/// the samples' finite differences within every limit. The first time is 0.
pub(crate) fn time_optimal<const N: usize>(
    s: &[f64],
    points: &[[f64; N]],
    limits: &[PathLimit; N],
) -> Vec<f64> {
    let n = s.len();
    let moves = (1..n).any(|k| (0..N).any(|j| points[k][j] != points[0][j]));
    if n < 2 || !moves {
        return vec![0.0; n];
    }
    let moments: Vec<Vec<f64>> =
        (0..N).map(|j| spline_moments(s, &points.iter().map(|p| p[j]).collect::<Vec<_>>())).collect();
    // The grid: every sample, and each step between two split evenly, GRID_PER_MOVE steps in all
    // at least. `sample_at[k]` is sample k's grid point.
    let mut grid: Vec<(f64, usize)> = Vec::new();
    let mut sample_at = Vec::with_capacity(n);
    let span = s[n - 1] - s[0];
    for k in 0..n - 1 {
        sample_at.push(grid.len());
        let parts = ((s[k + 1] - s[k]) / span * GRID_PER_MOVE as f64).ceil().max(1.0) as usize;
        for p in 0..parts {
            grid.push((s[k] + (s[k + 1] - s[k]) * p as f64 / parts as f64, k));
        }
    }
    sample_at.push(grid.len());
    grid.push((s[n - 1], n - 2));
    let bounds: Vec<Bounds<N>> = grid
        .iter()
        .map(|&(x, k)| {
            let mut d1 = [0.0; N];
            let mut d2 = [0.0; N];
            for j in 0..N {
                (d1[j], d2[j]) = spline_derivatives(
                    x,
                    (s[k], s[k + 1]),
                    (points[k][j], points[k + 1][j]),
                    (moments[j][k], moments[j][k + 1]),
                );
            }
            Bounds::of(&d1, &d2, limits)
        })
        .collect();
    let last = grid.len() - 1;
    let step = |i: usize| grid[i + 1].0 - grid[i].0;
    // Backwards: the highest controllable squared speed at each point.
    let mut reach = vec![0.0; grid.len()];
    for i in (0..last).rev() {
        reach[i] = bounds[i].highest(step(i), reach[i + 1]);
    }
    // Forwards from rest, the greedy pass.
    let mut x = vec![0.0; grid.len()];
    for i in 0..last {
        let u = bounds[i].fastest(x[i], step(i), reach[i + 1]);
        x[i + 1] = (x[i] + 2.0 * step(i) * u).clamp(0.0, reach[i + 1]);
    }
    let mut t = vec![0.0; grid.len()];
    for i in 0..last {
        let speeds = x[i].sqrt() + x[i + 1].sqrt();
        t[i + 1] = t[i] + if speeds > 0.0 { 2.0 * step(i) / speeds } else { f64::INFINITY };
    }
    let mut times: Vec<f64> = sample_at.iter().map(|&i| t[i]).collect();
    let speed = limits.map(|l| l.speed);
    let accel = limits.map(|l| l.accel);
    let (speed_ratio, accel_ratio) = super::difference_ratios(&super::steps(&times), points, &speed, &accel);
    let slower = speed_ratio.max(accel_ratio.sqrt());
    if slower > 1.0 {
        for time in &mut times {
            *time *= slower;
        }
    }
    times
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: [PathLimit; 1] = [PathLimit { speed: 1.0, accel: 1.0 }];

    fn line(n: usize, length: f64) -> (Vec<f64>, Vec<[f64; 1]>) {
        let s: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
        let points = s.iter().map(|s| [s * length]).collect();
        (s, points)
    }

    #[test]
    fn a_straight_line_is_bang_bang_under_a_speed_cap() {
        // 4 m at 1 m/s and 1 m/s²: 1 s up, 3 s at speed, 1 s down.
        let (s, points) = line(9, 4.0);
        let times = time_optimal(&s, &points, &ONE);
        assert!((times[8] - 5.0).abs() < 0.02, "{}", times[8]);
        // 0.25 m: never at speed, 2·√(0.25 / 1) = 1 s, half of it to the middle sample.
        let (s, points) = line(3, 0.25);
        let times = time_optimal(&s, &points, &ONE);
        assert!((times[2] - 1.0).abs() < 0.01 && (times[1] - 0.5).abs() < 0.01, "{times:?}");
        assert!(times.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn a_curved_path_keeps_every_finite_difference_within_its_limits() {
        // A joint that turns back halfway (a parabola in s) and one that runs on: the turning one
        // limits the speed where its acceleration term c''·ṡ² is large.
        let n = 41;
        let s: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64).collect();
        let points: Vec<[f64; 2]> = s.iter().map(|&s| [4.0 * s * (1.0 - s), 0.5 * s]).collect();
        let limits = [PathLimit { speed: 2.0, accel: 3.0 }, PathLimit { speed: 1.0, accel: 1.0 }];
        let times = time_optimal(&s, &points, &limits);
        let (speed, accel) = super::super::difference_ratios(
            &super::super::steps(&times),
            &points,
            &limits.map(|l| l.speed),
            &limits.map(|l| l.accel),
        );
        assert!(speed <= 1.0 + 1e-9 && accel <= 1.0 + 1e-9, "{speed} {accel}");
        assert!(accel > 0.9, "some limit is used to the full: {accel}");
        assert!(times.windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn a_path_that_does_not_move_takes_no_time() {
        assert_eq!(time_optimal(&[0.0, 1.0], &[[2.0], [2.0]], &ONE), vec![0.0, 0.0]);
    }

    #[test]
    fn a_natural_spline_is_exact_on_lines_and_bends_with_a_parabola() {
        let s = [0.0, 0.3, 0.5, 1.0];
        let y: Vec<f64> = s.iter().map(|x| x * x).collect();
        let m = spline_moments(&s, &y);
        assert_eq!((m[0], m[3]), (0.0, 0.0));
        // A natural spline is exact on lines.
        let flat = spline_moments(&s, &s.iter().map(|x| 3.0 * x - 1.0).collect::<Vec<_>>());
        assert!(flat.iter().all(|m| m.abs() < 1e-12));
        assert!(m[1] > 0.0 && m[2] > 0.0);
    }
}
