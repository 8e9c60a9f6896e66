//! The antiderivative D(θ) of M(θ)·G(θ) (paper Eqs. 9-11).
//!
//! Takes the integrand as an expression of θ and yields D:
//!
//! - exactly, in the trigonometric normal form, when M·G is a polynomial in θ times sines and
//!   cosines of integer multiples of θ (see [`crate::sym::trig`]); this covers affine interlocks
//!   of angles (the paper's sagittal Eqs. 21-23) and polynomial interlocks of lengths (the
//!   lateral Eqs. 50-51);
//! - otherwise (e.g. an angle interlocked by a polynomial of θ, giving cos(θ²)), as a Chebyshev
//!   expansion of M·G on the θ range, integrated term by term, with a bound on its error. The
//!   expansion is computed at the parameters' default values.

use crate::sym::{Arena, ExprId, SymId, Tape, TrigError, TrigOptions, default_values};

/// The antiderivative D(θ).
#[derive(Debug, Clone, PartialEq)]
pub enum Antiderivative {
    /// In closed form (the normal form's antiderivative, zero constant term).
    Exact(ExprId),
    /// A Chebyshev expansion on the θ range.
    Chebyshev(ChebyshevD),
}

/// D(θ) = Σₖ cₖ Tₖ(x), x = (2θ − a − b)/(b − a), on [a, b], with D(θ₀) = 0 for θ₀ = 0 if the
/// range holds 0 and θ₀ = a otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct ChebyshevD {
    /// The range [a, b].
    pub range: (f64, f64),
    /// Coefficients of D in Chebyshev polynomials of x.
    pub coeffs: Vec<f64>,
    /// Bound on |M·G − p| over the range for the integrand's expansion p (the larger of the
    /// discarded coefficients' sum and the largest error seen on a dense check grid).
    pub integrand_error: f64,
    /// Bound on |D − ∫p| over the range: `integrand_error · (b − a)`.
    pub error_bound: f64,
}

impl ChebyshevD {
    fn x_of(&self, theta: f64) -> f64 {
        let (a, b) = self.range;
        (2.0 * theta - a - b) / (b - a)
    }

    /// D(θ), by Clenshaw's recurrence.
    pub fn eval(&self, theta: f64) -> f64 {
        clenshaw(&self.coeffs, self.x_of(theta))
    }
}

/// Σₖ cₖ Tₖ(x) by Clenshaw's recurrence.
pub fn clenshaw(c: &[f64], x: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    for &ck in c.iter().skip(1).rev() {
        let b0 = 2.0 * x * b1 - b2 + ck;
        b2 = b1;
        b1 = b0;
    }
    x * b1 - b2 + c.first().copied().unwrap_or(0.0)
}

/// Why D could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrateError {
    /// M·G has no finite value somewhere on the range.
    #[error("M·G is not finite at θ = {0:.6}")]
    NotFinite(f64),
    /// The Chebyshev expansion did not reach the tolerance with the largest degree tried.
    #[error(
        "Chebyshev expansion of M·G reached only {error:.3e} (tolerance {tol:.1e}) with degree {degree}"
    )]
    NoConvergence {
        /// The error reached.
        error: f64,
        /// The tolerance.
        tol: f64,
        /// The largest degree tried.
        degree: usize,
    },
}

/// Relative tolerance of the Chebyshev fallback on the integrand.
pub const CHEBYSHEV_TOL: f64 = 1e-13;

/// D(θ) with D′ = `mg`, exactly when the normal form allows, otherwise by Chebyshev expansion on
/// `range` at the parameters' defaults.
pub fn antiderivative(
    arena: &mut Arena,
    mg: ExprId,
    theta: SymId,
    range: (f64, f64),
) -> Result<Antiderivative, IntegrateError> {
    match arena.integrate_trig(mg, theta, &TrigOptions::default()) {
        Ok(d) => Ok(Antiderivative::Exact(d)),
        Err(TrigError::NotIntegrable(_) | TrigError::TooLarge(_)) => {
            let tape = Tape::new(arena, &[mg]);
            let mut values = default_values(arena);
            let mut f = |t: f64| -> Result<f64, IntegrateError> {
                values[theta.index()] = Some(t);
                tape.eval(&values)
                    .map(|v| v[0])
                    .map_err(|_| IntegrateError::NotFinite(t))
            };
            chebyshev_antiderivative(&mut f, range, CHEBYSHEV_TOL).map(Antiderivative::Chebyshev)
        }
    }
}

/// D normalised to vanish at θ₀ (0 if the range holds 0, its lower end otherwise), as the
/// emitted `d(θ)` and `pdac eval` give it: D(θ) − D(θ₀).
pub fn normalize(arena: &mut Arena, d: ExprId, theta: SymId, (a, b): (f64, f64)) -> ExprId {
    let t0 = if a <= 0.0 && 0.0 <= b { 0.0 } else { a };
    let t0e = arena.num(t0);
    let at0 = arena.subs(d, &std::collections::HashMap::from([(theta, t0e)]));
    arena.sub(d, at0)
}

/// Chebyshev coefficients of the degree-(n−1) interpolant of `f` at the n Chebyshev points of the
/// first kind on [a, b] (c₀ already halved, so that p = Σ cₖ Tₖ).
fn interpolate(
    f: &mut dyn FnMut(f64) -> Result<f64, IntegrateError>,
    (a, b): (f64, f64),
    n: usize,
) -> Result<Vec<f64>, IntegrateError> {
    let pi = std::f64::consts::PI;
    let values: Vec<f64> = (0..n)
        .map(|j| {
            let x = (pi * (j as f64 + 0.5) / n as f64).cos();
            f(0.5 * (b - a) * x + 0.5 * (a + b))
        })
        .collect::<Result<_, _>>()?;
    let mut c: Vec<f64> = (0..n)
        .map(|k| {
            let s: f64 = values
                .iter()
                .enumerate()
                .map(|(j, v)| v * (pi * k as f64 * (j as f64 + 0.5) / n as f64).cos())
                .sum();
            2.0 * s / n as f64
        })
        .collect();
    c[0] *= 0.5;
    Ok(c)
}

/// The Chebyshev antiderivative of `f` on `range` with relative tolerance `tol` on `f`.
pub fn chebyshev_antiderivative(
    f: &mut dyn FnMut(f64) -> Result<f64, IntegrateError>,
    range: (f64, f64),
    tol: f64,
) -> Result<ChebyshevD, IntegrateError> {
    let (a, b) = range;
    let mut last_error = f64::INFINITY;
    let mut n = 16;
    while n <= 512 {
        let c = interpolate(f, range, n)?;
        let scale = c
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()))
            .max(f64::MIN_POSITIVE);
        // Keep the smallest degree whose discarded tail is below tolerance; the tail of the
        // top quarter estimates what even the full interpolant misses.
        let tail_from = |k: usize| c[k..].iter().map(|x| x.abs()).sum::<f64>();
        let keep = (1..=n)
            .find(|&k| k == n || tail_from(k) <= tol * scale)
            .unwrap_or(n);
        let estimate = if keep < n {
            tail_from(keep)
        } else {
            tail_from(3 * n / 4)
        };
        let p: Vec<f64> = c[..keep].to_vec();
        // Check on a dense grid that is not the interpolation grid.
        let mut seen = 0.0f64;
        for i in 0..=4 * n {
            let t = a + (b - a) * (i as f64 + 0.37) / (4 * n + 1) as f64;
            let x = (2.0 * t - a - b) / (b - a);
            seen = seen.max((f(t)? - clenshaw(&p, x)).abs());
        }
        let err = estimate.max(seen);
        last_error = err;
        if err <= 100.0 * tol * scale.max(1.0) {
            let coeffs = integrate_series(&p, (b - a) / 2.0);
            let mut d = ChebyshevD {
                range,
                coeffs,
                integrand_error: err,
                error_bound: err * (b - a),
            };
            let t0 = if a <= 0.0 && 0.0 <= b { 0.0 } else { a };
            let offset = d.eval(t0);
            d.coeffs[0] -= offset;
            return Ok(d);
        }
        n *= 2;
    }
    Err(IntegrateError::NoConvergence {
        error: last_error,
        tol,
        degree: 512,
    })
}

/// Coefficients of ∫ Σ pₖ Tₖ(x) dx · `jac` (the constant term left 0): Aₖ = (p̃ₖ₋₁ − pₖ₊₁)/(2k) with
/// p̃₀ = 2p₀.
fn integrate_series(p: &[f64], jac: f64) -> Vec<f64> {
    let n = p.len();
    let get = |k: usize| if k < n { p[k] } else { 0.0 };
    let mut out = vec![0.0; n + 1];
    for (k, o) in out.iter_mut().enumerate().skip(1) {
        let prev = if k == 1 { 2.0 * get(0) } else { get(k - 1) };
        *o = jac * (prev - get(k + 1)) / (2.0 * k as f64);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_integrates_what_the_normal_form_cannot() {
        // ∫₀^θ cos(t²) dt (a Fresnel integral) on [−1, 1.5], against Simpson's rule.
        let mut f = |t: f64| Ok((t * t).cos());
        let d = chebyshev_antiderivative(&mut f, (-1.0, 1.5), 1e-13).unwrap();
        assert!(d.error_bound < 1e-10, "{}", d.error_bound);
        for &theta in &[-1.0, -0.3, 0.0, 0.7, 1.5] {
            let n = 20_000;
            let h = theta / n as f64;
            let mut s = (0.0f64).cos() + (theta * theta).cos();
            for i in 1..n {
                let t = i as f64 * h;
                s += if i % 2 == 1 { 4.0 } else { 2.0 } * (t * t).cos();
            }
            let simpson = s * h / 3.0;
            assert!(
                (d.eval(theta) - simpson).abs() < 1e-11,
                "{theta}: {} vs {simpson}",
                d.eval(theta)
            );
        }
    }

    #[test]
    fn exact_when_possible() {
        let mut a = Arena::new();
        let t = a.var("t");
        let ts = a.find_symbol("t").unwrap();
        let c = a.cos(t);
        assert!(matches!(
            antiderivative(&mut a, c, ts, (-1.0, 1.0)),
            Ok(Antiderivative::Exact(_))
        ));
        let t2 = a.pow(t, 2);
        let c2 = a.cos(t2);
        assert!(matches!(
            antiderivative(&mut a, c2, ts, (-1.0, 1.0)),
            Ok(Antiderivative::Chebyshev(_))
        ));
    }
}
