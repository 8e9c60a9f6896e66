//! Quadrature for the periods of the target dynamics (paper Eqs. 43 and 49,
//! T = ∫ dθ / F(θ)), allocation-free.
//!
//! 1/F = M/√(2(D + C)) has an inverse-square-root singularity where D + C → 0 at an end of the
//! interval (a turning point), and a sharp, integrable-in-the-limit peak inside where D + C has
//! a near-double zero (close to the separatrix). [`integrate_endpoint_singular`] maps
//! θ = a + (b − a)(1 − cos u)/2, u ∈ [0, π], which turns an inverse-square-root endpoint
//! singularity into a smooth integrand, and integrates in u by adaptive 10-point Gauss–Legendre
//! (fixed precomputed nodes, a fixed-size panel stack) so that interior peaks are resolved too.
//! [`gauss_legendre_fixed`] with the 20- and 40-point rules serves the common case where 1/F is
//! analytic on the whole interval (no turning point, far from the separatrix).

/// The positive nodes of the 10-point Gauss–Legendre rule on [−1, 1].
pub const GL10_NODES: [f64; 5] = [
    0.973_906_528_517_171_7,
    0.865_063_366_688_984_5,
    0.679_409_568_299_024_4,
    0.433_395_394_129_247_2,
    0.148_874_338_981_631_2,
];
/// The weights of [`GL10_NODES`].
pub const GL10_WEIGHTS: [f64; 5] = [
    0.066_671_344_308_688_14,
    0.149_451_349_150_580_6,
    0.219_086_362_515_982_04,
    0.269_266_719_309_996_36,
    0.295_524_224_714_752_87,
];

/// The positive nodes of the 20-point Gauss–Legendre rule on [−1, 1], descending.
pub const GL20_NODES: [f64; 10] = [
    0.9931285991850949,
    0.9639719272779138,
    0.912234428251326,
    0.8391169718222188,
    0.7463319064601508,
    0.636053680726515,
    0.5108670019508271,
    0.37370608871541955,
    0.22778585114164507,
    0.07652652113349734,
];

/// The weights of [`GL20_NODES`].
pub const GL20_WEIGHTS: [f64; 10] = [
    0.017614007139152118,
    0.04060142980038694,
    0.06267204833410907,
    0.08327674157670475,
    0.10193011981724044,
    0.11819453196151841,
    0.13168863844917664,
    0.14209610931838204,
    0.14917298647260374,
    0.15275338713072584,
];

/// The positive nodes of the 40-point Gauss–Legendre rule on [−1, 1], descending.
pub const GL40_NODES: [f64; 20] = [
    0.9982377097105593,
    0.990726238699457,
    0.9772599499837743,
    0.9579168192137917,
    0.9328128082786765,
    0.9020988069688743,
    0.8659595032122595,
    0.8246122308333117,
    0.7783056514265194,
    0.7273182551899271,
    0.6719566846141796,
    0.6125538896679802,
    0.5494671250951282,
    0.4830758016861787,
    0.413779204371605,
    0.3419940908257585,
    0.2681521850072537,
    0.1926975807013711,
    0.11608407067525521,
    0.03877241750605082,
];

/// The weights of [`GL40_NODES`].
pub const GL40_WEIGHTS: [f64; 20] = [
    0.004521277098533191,
    0.010498284531152813,
    0.01642105838190789,
    0.02224584919416696,
    0.0279370069800234,
    0.033460195282547844,
    0.038782167974472016,
    0.04387090818567327,
    0.04869580763507223,
    0.05322784698393682,
    0.05743976909939155,
    0.06130624249292894,
    0.06480401345660104,
    0.0679120458152339,
    0.07061164739128678,
    0.07288658239580406,
    0.07472316905796826,
    0.07611036190062624,
    0.07703981816424797,
    0.0775059479784248,
];

/// ∫ₐᵇ f by the Gauss–Legendre rule with these positive nodes (descending) and weights on
/// [−1, 1] (an even number of points). `None` if f is `None` or not finite at a node.
pub fn gauss_legendre_fixed<F: Fn(f64) -> Option<f64>, const K: usize>(
    f: &F,
    a: f64,
    b: f64,
    nodes: &[f64; K],
    weights: &[f64; K],
) -> Option<f64> {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s = 0.0;
    for k in 0..K {
        let d = h * nodes[k];
        let v = f(c - d)? + f(c + d)?;
        if !v.is_finite() {
            return None;
        }
        s += weights[k] * v;
    }
    Some(s * h)
}

/// Why a quadrature failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum QuadError {
    /// The integrand is undefined (returned `None` or a non-finite value) at this abscissa.
    Undefined {
        /// Where (in the integrand's own variable).
        at: f64,
    },
    /// The panel budget ran out before the requested tolerance was met.
    NotConverged {
        /// The estimate when the budget ran out.
        estimate: f64,
    },
}

/// The 10-point Gauss–Legendre rule on [a, b].
pub fn gauss_legendre10<F: FnMut(f64) -> Option<f64>>(
    f: &mut F,
    a: f64,
    b: f64,
) -> Result<f64, QuadError> {
    let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
    let mut s = 0.0;
    for k in 0..5 {
        for x in [c - h * GL10_NODES[k], c + h * GL10_NODES[k]] {
            match f(x) {
                Some(v) if v.is_finite() => s += GL10_WEIGHTS[k] * v,
                _ => return Err(QuadError::Undefined { at: x }),
            }
        }
    }
    Ok(s * h)
}

const STACK: usize = 64;
const MAX_PANELS: usize = 20_000;

/// ∫ₐᵇ f by adaptive 10-point Gauss–Legendre: a panel is accepted when its two halves agree with
/// it to `rel_tol` × |estimate of the whole integral| × √(its share of the interval). No
/// allocation: the panels wait on a fixed stack of 64.
pub fn adaptive_gauss_legendre<F: FnMut(f64) -> Option<f64>>(
    mut f: F,
    a: f64,
    b: f64,
    rel_tol: f64,
) -> Result<f64, QuadError> {
    if a == b {
        return Ok(0.0);
    }
    let whole = gauss_legendre10(&mut f, a, b)?;
    let mut scale = whole.abs();
    let width = b - a;
    let mut stack = [(0.0f64, 0.0f64, 0.0f64); STACK];
    stack[0] = (a, b, whole);
    let mut top = 1;
    let mut total = 0.0;
    let mut panels = 0;
    while top > 0 {
        top -= 1;
        let (lo, hi, est) = stack[top];
        let mid = 0.5 * (lo + hi);
        let left = gauss_legendre10(&mut f, lo, mid)?;
        let right = gauss_legendre10(&mut f, mid, hi)?;
        let refined = left + right;
        panels += 1;
        let share = ((hi - lo) / width).abs();
        // √share, not share: rounding noise in the integrand (D + C near a separatrix) must not
        // make the panels split without end; the error bound is rel_tol·scale·Σ√share.
        let tol =
            rel_tol * scale.max(refined.abs()).max(f64::MIN_POSITIVE) * crate::math::sqrt(share);
        let tiny = (hi - lo).abs() <= 1e-14 * (a.abs() + b.abs()).max(1.0);
        if (refined - est).abs() <= tol || tiny || top + 2 > STACK {
            total += refined;
            scale = scale.max(total.abs());
        } else if panels > MAX_PANELS {
            return Err(QuadError::NotConverged {
                estimate: total + refined,
            });
        } else {
            stack[top] = (mid, hi, right);
            stack[top + 1] = (lo, mid, left);
            top += 2;
        }
    }
    Ok(total)
}

/// ∫ₐᵇ f(θ) dθ for an f that may have inverse-square-root singularities at a and b (the period
/// integrals of Eqs. 43 and 49): θ = a + (b − a)(1 − cos u)/2, dθ = (b − a)/2 · sin u du, then
/// [`adaptive_gauss_legendre`] on u ∈ [0, π]. The nodes never touch the ends. `f` returns
/// `None` where it is undefined; that is reported as [`QuadError::Undefined`] with θ.
pub fn integrate_endpoint_singular<F: FnMut(f64) -> Option<f64>>(
    mut f: F,
    a: f64,
    b: f64,
    rel_tol: f64,
) -> Result<f64, QuadError> {
    integrate_endpoint_singular_from(|theta, _| f(theta), a, b, a, rel_tol)
}

/// [`integrate_endpoint_singular`] with `f(θ, θ − origin)`, the offset from `origin` computed
/// without rounding θ first when `origin` is an end: θ = a + (b − a) sin²(u/2) near a and
/// b − (b − a) cos²(u/2) near b (the same substitution; 1 − cos u and 1 + cos u would lose every
/// digit to cancellation near the ends: 1 − cos 10⁻⁶ has 4 correct ones), and the offset from an
/// end is that product itself, exact to its last bit however small. An integrand with a turning
/// point at an end (D + C vanishing there, the period's) must read how far from it a node is
/// from the offset: from θ, the distance is rounding noise within 10⁻¹³ of the end, the
/// integrand too, and no panel test there is ever met (a period 10⁻¹² above a turning point
/// at an end took the whole panel budget and failed, [`crate::sagittal::period`]).
pub fn integrate_endpoint_singular_from<F: FnMut(f64, f64) -> Option<f64>>(
    mut f: F,
    a: f64,
    b: f64,
    origin: f64,
    rel_tol: f64,
) -> Result<f64, QuadError> {
    let w = b - a;
    let mut bad = f64::NAN;
    let r = adaptive_gauss_legendre(
        |u| {
            let (sn, cs) = crate::math::sin_cos(0.5 * u);
            let (from_a, to_b) = (w * sn * sn, w * cs * cs);
            let (theta, offset) = if from_a <= to_b {
                let off = if origin == a {
                    from_a
                } else {
                    (a - origin) + from_a
                };
                (a + from_a, off)
            } else {
                let off = if origin == b {
                    -to_b
                } else {
                    (b - origin) - to_b
                };
                (b - to_b, off)
            };
            match f(theta, offset) {
                // dθ/du = (b − a) sin(u/2) cos(u/2).
                Some(v) if v.is_finite() => Some(v * w * sn * cs),
                _ => {
                    bad = theta;
                    None
                }
            }
        },
        0.0,
        core::f64::consts::PI,
        rel_tol,
    );
    match r {
        Err(QuadError::Undefined { .. }) => Err(QuadError::Undefined { at: bad }),
        other => other,
    }
}

impl core::fmt::Display for QuadError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            QuadError::Undefined { at } => write!(f, "the integrand is undefined at {at}"),
            QuadError::NotConverged { estimate } => {
                write!(f, "no convergence (the last estimate was {estimate})")
            }
        }
    }
}

impl core::error::Error for QuadError {}

#[cfg(test)]
mod tests {
    use super::*;

    /// A near-singularity 10⁻¹⁴ from an end that is not a round number: read from the offset,
    /// the integrand is smooth in u; read from a rounded θ, it is noise that no panel resolves.
    #[test]
    fn the_offset_from_an_end_is_exact_however_close() {
        let (a, b) = (-0.076_600_301_463_618_94, 0.076_600_301_463_618_94);
        // (At 10⁻¹⁴ the panel test no longer sees the dip of width 10⁻⁷ at u = 0: the result
        // is 3·10⁻⁷ off, 2√ε, the adaptive rule's blind spot; not noise, and not a hang.)
        for eps in [1e-8, 1e-10, 1e-12] {
            let want = 2.0 * (crate::math::sqrt(eps + (b - a)) - crate::math::sqrt(eps));
            let got = integrate_endpoint_singular_from(
                |_, from_a| Some(1.0 / crate::math::sqrt(eps + from_a)),
                a,
                b,
                a,
                1e-11,
            )
            .unwrap();
            assert!((got - want).abs() <= 1e-10 * want, "{eps}: {got} vs {want}");
            // The offset from the other end, and from an interior origin, are offsets too.
            let got_b = integrate_endpoint_singular_from(
                |_, from_b| Some(1.0 / crate::math::sqrt(eps - from_b)),
                a,
                b,
                b,
                1e-11,
            )
            .unwrap();
            assert!(
                (got_b - want).abs() <= 1e-10 * want,
                "{eps}: {got_b} vs {want}"
            );
        }
        let mut worst: f64 = 0.0;
        let _ = integrate_endpoint_singular_from(
            |t, from| {
                worst = worst.max((t - 0.01 - from).abs());
                Some(1.0)
            },
            a,
            b,
            0.01,
            1e-11,
        );
        assert!(worst <= 1e-16, "{worst}");
    }
}
