//! The reference volumes of shapes without a closed form (blob, fish, knot length) come from
//! quadratures that converge exponentially for smooth periodic integrands: the trapezoid rule in a
//! periodic angle and Gauss–Legendre in a non-periodic one. With the node counts used here they
//! agree with the exact integral to ~1e-13, far below any mesh's discretisation error.

use std::f64::consts::{PI, TAU};

/// `∫_0^{2π} f(θ) dθ` by the trapezoid rule with `n` nodes (spectrally accurate when f is smooth
/// and 2π-periodic).
pub(super) fn periodic(n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = TAU / n as f64;
    (0..n).map(|i| f(i as f64 * h)).sum::<f64>() * h
}

/// Gauss–Legendre nodes and weights on `[-1, 1]`: Newton's method on `P_n` from the Chebyshev-like
/// initial guess `cos(π(i + 3/4)/(n + 1/2))`, which converges for every root.
pub(super) fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            for _ in 0..100 {
                let (p, dp) = legendre(n, x);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, dp) = legendre(n, x);
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// `P_n(x)` and `P_n'(x)` by the three-term recurrence.
fn legendre(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let k = k as f64;
        let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
    }
    let dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, dp)
}

/// `∫_{S²} f(d) dω` over unit directions `d`: Gauss–Legendre in `z = cos θ` times the trapezoid
/// rule in the azimuth.
pub(super) fn sphere(n_z: usize, n_phi: usize, f: impl Fn([f64; 3]) -> f64) -> f64 {
    gauss_legendre(n_z)
        .into_iter()
        .map(|(z, w)| {
            let s = (1.0 - z * z).sqrt();
            w * periodic(n_phi, |phi| f([s * phi.cos(), s * phi.sin(), z]))
        })
        .sum()
}

/// Γ(x) for x > 0 by the Lanczos approximation (g = 7, 9 terms; relative error ~1e-15),
/// lifted through Γ(x) = Γ(x+1)/x below 1/2 where the series is less accurate.
pub(super) fn gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return gamma(x + 1.0) / x;
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (i, c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    (TAU).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

/// The Beta function B(a, b) = Γ(a)Γ(b)/Γ(a+b).
pub(super) fn beta(a: f64, b: f64) -> f64 {
    gamma(a) * gamma(b) / gamma(a + b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn gamma_hits_known_values() {
        assert_relative_eq!(gamma(1.0), 1.0, max_relative = 1e-14);
        assert_relative_eq!(gamma(5.0), 24.0, max_relative = 1e-14);
        assert_relative_eq!(gamma(0.5), PI.sqrt(), max_relative = 1e-14);
        assert_relative_eq!(gamma(0.125), 7.533_941_598_797_612, max_relative = 1e-13);
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let rule = gauss_legendre(12);
        let integral: f64 = rule.iter().map(|&(x, w)| w * x.powi(22)).sum();
        assert_relative_eq!(integral, 2.0 / 23.0, max_relative = 1e-13);
    }

    #[test]
    fn sphere_area_and_moment() {
        assert_relative_eq!(sphere(16, 32, |_| 1.0), 4.0 * PI, max_relative = 1e-14);
        // ∫ z² dω = 4π/3.
        assert_relative_eq!(sphere(16, 32, |d| d[2] * d[2]), 4.0 * PI / 3.0, max_relative = 1e-14);
    }
}
