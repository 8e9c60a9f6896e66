//! Bracketed root finding and 1-D minimisation for the controller's design equations (paper
//! Eqs. 44, 45 and 47), allocation-free.

/// Why a root find failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RootError {
    /// f(a) and f(b) have the same sign.
    NoBracket {
        /// f(a).
        fa: f64,
        /// f(b).
        fb: f64,
    },
    /// f is undefined (`None` or non-finite) at this abscissa.
    Undefined {
        /// Where.
        at: f64,
    },
    /// The iteration budget ran out.
    NotConverged {
        /// The best abscissa found.
        best: f64,
    },
}

impl core::fmt::Display for RootError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RootError::NoBracket { fa, fb } => {
                write!(
                    f,
                    "no sign change in the interval (f = {fa} and {fb} at its ends)"
                )
            }
            RootError::Undefined { at } => write!(f, "the function is undefined at {at}"),
            RootError::NotConverged { best } => {
                write!(f, "no convergence (the best abscissa was {best})")
            }
        }
    }
}

impl core::error::Error for RootError {}

fn eval<F: FnMut(f64) -> Option<f64>>(f: &mut F, x: f64) -> Result<f64, RootError> {
    match f(x) {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(RootError::Undefined { at: x }),
    }
}

/// A root of f in [a, b] by Brent's method (inverse quadratic interpolation and secant steps,
/// safeguarded by bisection, so the bracket always holds a sign change). Stops when the bracket
/// is narrower than `xtol` (plus 4 ε|x|) or f is exactly 0.
pub fn brent<F: FnMut(f64) -> Option<f64>>(
    mut f: F,
    a: f64,
    b: f64,
    xtol: f64,
) -> Result<f64, RootError> {
    let fa = eval(&mut f, a)?;
    let fb = eval(&mut f, b)?;
    brent_with(&mut f, a, b, fa, fb, xtol)
}

/// The sign change of f nearest x = 0 in [−max, max]: a scan outward from 0 (where f is `f0`)
/// in `k` steps of max/k on both sides in turn, skipping points where f is undefined. Returns
/// the bracket (lo, hi, f(lo), f(hi)), or `None` if f keeps its sign. A zero of f at a scan
/// point is returned as the bracket (x, x, 0, 0).
pub fn bracket_outward<F: FnMut(f64) -> Option<f64>>(
    f: &mut F,
    f0: f64,
    max: f64,
    k: usize,
) -> Option<(f64, f64, f64, f64)> {
    let h = max / k as f64;
    let (mut prev_p, mut prev_n) = ((0.0, f0), (0.0, f0));
    for i in 1..=k {
        for (prev, x) in [(&mut prev_p, h * i as f64), (&mut prev_n, -h * i as f64)] {
            if let Some(v) = f(x).filter(|v| v.is_finite()) {
                if v == 0.0 {
                    return Some((x, x, 0.0, 0.0));
                }
                if v.signum() != prev.1.signum() {
                    return Some(if prev.0 < x {
                        (prev.0, x, prev.1, v)
                    } else {
                        (x, prev.0, v, prev.1)
                    });
                }
                *prev = (x, v);
            }
        }
    }
    None
}

/// [`brent`] with f(a) and f(b) already known.
pub fn brent_with<F: FnMut(f64) -> Option<f64>>(
    f: &mut F,
    a: f64,
    b: f64,
    fa: f64,
    fb: f64,
    xtol: f64,
) -> Result<f64, RootError> {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(RootError::NoBracket { fa, fb });
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = eval(f, b)?;
    }
    Err(RootError::NotConverged { best: b })
}

/// The minimum of a smooth f on [a, b]: the best of a 65-point grid, refined by golden-section
/// search between its neighbours. Returns (argmin, min). Finds the global minimum when the grid
/// resolves f's minima (as for D(θ) over a step).
pub fn minimise<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64) -> (f64, f64) {
    const K: usize = 64;
    let h = (b - a) / K as f64;
    let (mut best_i, mut best) = (0, f(a));
    for i in 1..=K {
        let v = f(a + h * i as f64);
        if v < best {
            best = v;
            best_i = i;
        }
    }
    let mut lo = a + h * best_i.saturating_sub(1) as f64;
    let mut hi = if best_i == K {
        b
    } else {
        a + h * (best_i + 1) as f64
    };
    let r = 0.5 * (crate::math::sqrt(5.0) - 1.0);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..80 {
        if f1 <= f2 {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        }
        if hi - lo <= 1e-15 * (lo.abs() + hi.abs()).max(1.0) {
            break;
        }
    }
    let (x, v) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
    // The ends of the interval are candidates too.
    let (fa, fb) = (f(a), f(b));
    if fa <= v && fa <= fb {
        (a, fa)
    } else if fb <= v {
        (b, fb)
    } else {
        (x, v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bracket_outward_finds_the_root_nearest_zero() {
        let mut f = |x: f64| Some((x - 0.3) * (x + 0.5));
        let (lo, hi, flo, fhi) = bracket_outward(&mut f, -0.15, 1.0, 10).unwrap();
        assert!(lo <= 0.3 && 0.3 <= hi && hi - lo <= 0.1 + 1e-15 && flo * fhi < 0.0);
        let mut g = |x: f64| (x.abs() > 0.05).then_some(x - 0.45);
        let (lo, hi, ..) = bracket_outward(&mut g, -0.45, 1.0, 10).unwrap();
        assert!(lo < 0.45 && 0.45 < hi);
        assert!(bracket_outward(&mut |x: f64| Some(1.0 + x * x), 1.0, 1.0, 10).is_none());
    }
}
