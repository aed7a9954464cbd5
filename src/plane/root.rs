//! Bracketing root finding (Brent's method: inverse quadratic interpolation and secant steps,
//! falling back to bisection), run until the bracket is as small as f64 allows. Written here
//! because it is twenty lines and the halving searches need its exact stopping rule.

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
}
