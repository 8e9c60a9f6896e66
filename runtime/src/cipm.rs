//! The foot-contact map of the lateral Collision Inverted Pendulum Model (paper Sec. 3.2.2-3.2.3,
//! Eqs. 63-67).
//!
//! Both pendulums are measured in the same sense (φ > 0 toward the new stance foot's side). At
//! the end of phase A the pendulum from the old foot has length l_A = f_A(φ₁) = l₀ + Δl, angle
//! φ₁ and l̇ = a₁φ̇₁; at the start of phase B the pendulum from the new foot has length
//! l_B = f_B(φ₂) = l₀ − Δl, angle φ₂ and l̇ = f_B′(φ₂)φ̇ = 0. The centre of mass moves with
//! v = l̇ e_r + l φ̇ e_φ, |v| = √(a₁² + l_A²) φ̇₁ (Eq. 66), at the angle ζ = atan(a₁/l_A) from e_φ
//! (Eq. 67). The collision is perfectly inelastic: the component of v along the new pendulum is
//! lost, the one across it kept, so φ̇₂ = |v| cos(φ₁ − φ₂ − ζ)/l_B (Eq. 63).
//!
//! **Misprint.** Eqs. (64)-(67) print `l + Δl` where the length at the end of phase A,
//! f_A(φ₁) = l₀ + Δl, is meant (Eq. 63 itself has l₀ − Δl in the denominator). This module uses
//! l_A = l₀ + Δl and l_B = l₀ − Δl, taken as arguments.

use crate::math::{cos, sqrt};

/// Eq. (64) read with l_A = l₀ + Δl: the gain H_l = φ̇₂/φ̇₁ of a point mass,
/// √(a₁² + l_A²) cos(φ₁ − φ₂ − ζ)/l_B with ζ = atan(a₁/l_A) (Eq. 67).
pub fn paper_impact_gain(a1: f64, l_a: f64, l_b: f64, phi1: f64, phi2: f64) -> f64 {
    // √(a₁² + l_A²) cos(x − ζ) = l_A cos x + a₁ sin x: no arctangent needed.
    let x = phi1 - phi2;
    let s = sqrt(a1 * a1 + l_a * l_a);
    let (cz, sz) = (l_a / s, a1 / s);
    s * (cos(x) * cz + crate::math::sin(x) * sz) / l_b
}

/// The exact gain of the pendulum with mass m and inertia J about its centre of mass: angular
/// momentum about the new foot is conserved through the impulse there,
/// (m l_B² + J) φ̇₂ = m l_B (v·e_φ⁺) + J φ̇₁, with v·e_φ⁺ = (l_A cos x + a₁ sin x) φ̇₁,
/// x = φ₁ − φ₂. With J = 0 it is [`paper_impact_gain`].
pub fn exact_impact_gain(m: f64, j: f64, a1: f64, l_a: f64, l_b: f64, phi1: f64, phi2: f64) -> f64 {
    let x = phi1 - phi2;
    let across = l_a * cos(x) + a1 * crate::math::sin(x);
    (m * l_b * across + j) / (m * l_b * l_b + j)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_mass_limits_agree() {
        let (a1, la, lb, p1, p2) = (0.0145, 0.602, 0.598, 0.1585, -0.1089);
        let h = paper_impact_gain(a1, la, lb, p1, p2);
        let e = exact_impact_gain(22.0, 0.0, a1, la, lb, p1, p2);
        assert!((h - e).abs() < 1e-15);
        assert!(h > 0.0 && h < 1.0, "{h}");
    }
}
