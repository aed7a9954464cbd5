//! Bracketing root finding, run until the answer is as good as f64 allows: Brent's method
//! (inverse quadratic interpolation and secant steps, falling back to bisection) when only values
//! are known, and safeguarded Newton when each evaluation also gives the derivative. Written here
//! because each is a few dozen lines and the halving searches need their exact stopping rules.

/// A root of `f` in `[a, b]` where `f(a)` and `f(b)` differ in sign (values given), with the
/// number of evaluations of `f` made. Returns the end of the final bracket with the smaller |f|.
pub fn brent(
    mut f: impl FnMut(f64) -> f64,
    mut a: f64,
    mut fa: f64,
    mut b: f64,
    mut fb: f64,
) -> (f64, usize) {
    let mut evaluations = 0;
    if fa == 0.0 {
        return (a, 0);
    }
    if fb == 0.0 {
        return (b, 0);
    }
    debug_assert!(fa.signum() != fb.signum(), "brent needs a bracket");
    let (mut c, mut fc) = (a, fa);
    let mut e = b - a;
    let mut step = e;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            (c, fc) = (a, fa);
            e = b - a;
            step = e;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + f64::MIN_POSITIVE;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            break;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = step;
                step = p / q;
            } else {
                step = m;
                e = m;
            }
        } else {
            step = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if step.abs() > tol { step } else { tol.copysign(m) };
        fb = f(b);
        evaluations += 1;
    }
    let best = if fc.abs() < fb.abs() && fc.signum() != fb.signum() { c } else { b };
    (best, evaluations)
}

/// A point of a function with its value and derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub x: f64,
    pub f: f64,
    /// `f′(x)`; NaN or 0 where unknown, which makes the first step a bisection.
    pub df: f64,
}

/// Evaluations after which [`newton_bracketed`] stops whatever happens.
const MAX_NEWTON: usize = 100;

/// A root of `f` (returning value and derivative) between samples `a` and `b` whose values differ
/// in sign, with the number of evaluations made. Newton steps go from the newest point (first:
/// `a`); a step that would leave the current bracket, or that is not half
/// the one before (rtsafe's rule against slow progress), is replaced by bisection, and every value
/// shrinks the bracket by its sign. Stops on a zero, when the bracket cannot be split, or after
/// evaluating a Newton step no longer than `final_step`: convergence is then quadratic, so that
/// last point is exact to rounding. Returns the evaluated sample with the smallest |f|.
pub fn newton_bracketed(
    mut f: impl FnMut(f64) -> (f64, f64),
    a: Sample,
    b: Sample,
    final_step: f64,
) -> (Sample, usize) {
    let mut best = if a.f.abs() <= b.f.abs() { a } else { b };
    if best.f == 0.0 {
        return (best, 0);
    }
    // Newton starts from `a`: the caller decides which end the root should be near.
    let mut current = a;
    debug_assert!(a.f.signum() != b.f.signum(), "newton_bracketed needs a bracket");
    let (mut neg, mut pos) = if a.f < 0.0 { (a, b) } else { (b, a) };
    let mut previous_step = (b.x - a.x).abs();
    let mut evaluations = 0;
    while evaluations < MAX_NEWTON {
        let (lo, hi) = (neg.x.min(pos.x), neg.x.max(pos.x));
        let step = -current.f / current.df;
        let newton = current.x + step;
        let use_newton = newton > lo && newton < hi && step.abs() <= 0.5 * previous_step;
        let x = if use_newton { newton } else { lo + 0.5 * (hi - lo) };
        if x <= lo || x >= hi {
            break;
        }
        previous_step = (x - current.x).abs();
        let (fx, dfx) = f(x);
        evaluations += 1;
        current = Sample { x, f: fx, df: dfx };
        if fx.abs() < best.f.abs() {
            best = current;
        }
        if fx == 0.0 || (use_newton && step.abs() <= final_step) {
            break;
        }
        if fx < 0.0 {
            neg = current;
        } else {
            pos = current;
        }
    }
    (best, evaluations)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_to_machine_precision() {
        let (x, n) = brent(|x| x * x - 2.0, 0.0, -2.0, 2.0, 2.0);
        assert!((x - std::f64::consts::SQRT_2).abs() <= 4.0 * f64::EPSILON, "{x}");
        assert!(n < 20, "{n} evaluations");
        let (x, _) = brent(|x| x.cos() - x, 0.0, 1.0, 1.0, 1f64.cos() - 1.0);
        assert!((x.cos() - x).abs() < 1e-15);
    }

    #[test]
    fn newton_converges_fast_and_keeps_its_bracket() {
        let f = |x: f64| (x * x - 2.0, 2.0 * x);
        let a = Sample { x: 0.0, f: -2.0, df: 0.0 };
        let b = Sample { x: 2.0, f: 2.0, df: 4.0 };
        let (root, n) = newton_bracketed(f, a, b, 1e-9);
        assert!((root.x - std::f64::consts::SQRT_2).abs() <= 4.0 * f64::EPSILON, "{root:?}");
        assert!(n <= 7, "{n} evaluations");
        // A derivative of the wrong sign sends Newton out of the bracket: bisection still finds it.
        let lying = |x: f64| (x.powi(3) - 0.5, -1.0);
        let (root, n) = newton_bracketed(
            lying,
            Sample { x: 0.0, f: -0.5, df: -1.0 },
            Sample { x: 1.0, f: 0.5, df: -1.0 },
            1e-12,
        );
        assert!((root.x - 0.5f64.cbrt()).abs() < 1e-15, "{root:?}");
        assert!(n < MAX_NEWTON, "{n}");
    }
}
