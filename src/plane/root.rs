//! Bracketing root finding with the derivative, run until the answer is as good as f64 allows:
//! Newton steps kept inside a shrinking sign-change bracket, bisection where a step would leave it.
//! Written here because it is a few dozen lines and the halving searches need its exact stopping
//! rule (a last Newton step below a given size, after which the error is about its square).

/// A point of a function with its value and derivative.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Sample {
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
pub(crate) fn newton_bracketed(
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
