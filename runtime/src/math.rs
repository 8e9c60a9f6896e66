//! Elementary functions for `no_std` code (core's `f64` has no `sin`, `cos`, `sqrt`), and the
//! Chebyshev evaluation used by antiderivatives that have no closed form.

/// Sine.
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// Cosine.
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// Sine and cosine of one angle.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Square root.
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// Σₖ cₖ Tₖ(x) by Clenshaw's recurrence (Chebyshev polynomials of the first kind).
pub fn chebyshev(c: &[f64], x: f64) -> f64 {
    let (mut b1, mut b2) = (0.0, 0.0);
    let mut k = c.len();
    while k > 1 {
        k -= 1;
        let b0 = 2.0 * x * b1 - b2 + c[k];
        b2 = b1;
        b1 = b0;
    }
    x * b1 - b2 + if c.is_empty() { 0.0 } else { c[0] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chebyshev_matches_the_polynomials() {
        // T0 + 2 T1 + 3 T2 = 1 + 2x + 3(2x² − 1)
        for &x in &[-1.0, -0.3, 0.0, 0.5, 1.0] {
            let want = 1.0 + 2.0 * x + 3.0 * (2.0 * x * x - 1.0);
            assert!((chebyshev(&[1.0, 2.0, 3.0], x) - want).abs() < 1e-15);
        }
        assert_eq!(chebyshev(&[], 0.3), 0.0);
    }
}
