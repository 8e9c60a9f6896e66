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

/// A number as messages print it: six decimals between 10⁻⁴ and 10⁶ in magnitude (and 0),
/// scientific notation outside (`1e300` is `1.000000e300`, not 301 digits; `1e-150` is not
/// `0.000000`); NaN and infinities as Rust prints them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Readable(pub f64);

impl core::fmt::Display for Readable {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || x == 0.0 || (1e-4..1e6).contains(&a) {
            write!(f, "{x:.6}")
        } else {
            write!(f, "{x:.6e}")
        }
    }
}

/// A number given by a user, as messages echo it: as written when it is between 10⁻⁴ and 10⁶
/// in magnitude (`0.15`, `-9.81`, shortest round-trip form), in scientific notation outside
/// (`1e300`, `1e-300`: Rust's `{}` writes every digit of those).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Echo(pub f64);

impl core::fmt::Display for Echo {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || x == 0.0 || (1e-4..1e6).contains(&a) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        extern crate std;
        use std::format;
        assert_eq!(format!("{}", Readable(8.157297117)), "8.157297");
        assert_eq!(format!("{}", Readable(1e300)), "1.000000e300");
        assert_eq!(format!("{}", Readable(1.5e-150)), "1.500000e-150");
        assert_eq!(format!("{}", Readable(0.0)), "0.000000");
        assert_eq!(format!("{}", Readable(f64::NAN)), "NaN");
        assert_eq!(format!("{}", Echo(0.15)), "0.15");
        assert_eq!(format!("{}", Echo(-1e308)), "-1e308");
        assert_eq!(format!("{}", Echo(1e-300)), "1e-300");
        assert_eq!(format!("{}", Echo(1e6)), "1e6");
    }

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
