//! The coupling of the lateral motion to the sagittal one through the foot width (paper
//! Sec. 3.2.4, Eqs. 72-77, Figs. 8-9), `no_std` and allocation-free. Derivation and checks:
//! `docs/COUPLING.md`.
//!
//! At a foot contact the sagittal controller has chosen the next step and knows its period
//! T_s (Eq. 49). The lateral controller then opens the landing swing leg by an angle ε
//! ([`open_swing_leg`], Fig. 8): the new foot lands wider (ε > 0) or narrower, which moves the
//! start of phase B from (l₀ − Δl, φ₂) to (l₀ − Δl + δl, φ₂ + δφ₂). ε is chosen so that phase B
//! and the phase A after it last T_s together (Eq. 76), phase B coming to rest at φ₃ (Eq. 75).
//!
//! - [`open_swing_leg`]: the geometry of Fig. 8, δφ₂ = −ε, l_B = h/cos(φ₂ − ε);
//! - [`phase_b_after`]: the contact with opening ε: H_l, φ̇₂, the rest angle φ₃ of Eq. (75) and
//!   the time of phase B;
//! - [`next_phase_a`]: the phase A that follows, at rest at −φ₃, with Δl of Eq. (68) aiming the
//!   next phase B at −φ₀ᵈ (Sec. 3.2.3's last sentence);
//! - [`interval_time`]: the left side of Eq. (76);
//! - [`foot_width_adjustment`]: ε of Eq. (77), exactly (Brent on Eq. 76) or by the paper's linear
//!   approximation in ε.
//!
//! # Conventions
//!
//! Those of [`crate::lateral`]: φ > 0 toward the new stance foot in both pendulums' frames;
//! phase B runs from φ₂ < 0 to its rest φ₃ ∈ (φ₂, 0); the phase A after it, about the same foot,
//! is measured in the mirrored frame and starts at rest at φ₀ = −φ₃.
//!
//! # Misprints of Eqs. (72)-(76) (derived again in `docs/COUPLING.md`)
//!
//! - Eq. (73) keeps φ₂ where the shifted start φ₂ + δφ₂ is meant: f_B′(φ₂ + δφ₂) = 0 needs
//!   b₂ = −2(φ₂ + δφ₂)a₂. Eqs. (72)-(74) are then Eqs. (54)-(56) with φ₂ → φ₂ + δφ₂ and
//!   Δl → Δl − δl, which is how the emitted phase-B model is set here (its `phi2` and `dl`).
//! - Eq. (75) misses the ½ of the kinetic term (C = ½(Mφ̇)² − D, Eq. 40): it reads
//!   D_B(φ₃) − D_B(φ₂ + δφ₂) + ½(M_B(φ₂ + δφ₂) φ̇₂)² = 0, with φ̇₂ the velocity after the
//!   impact at the opened contact (H_l of Eqs. 63-67 with l_B = l₀ − Δl + δl, φ₂ + δφ₂).
//! - Eq. (76)'s phase-A integral starts at φ₃ where its mirror −φ₃ (the next φ₀) is meant, as in
//!   Eq. (70); its upper limit φ₁ is the next step's contact angle, which follows that step's Δl.
//! - Fig. 8 writes l − Δl + δl for l₀ − Δl + δl.

use crate::cipm::{exact_impact_gain, paper_impact_gain};
use crate::lateral::{Gain, LateralError, Options, Step, linear_dl, phase_time, solve_dl};
use crate::math::{cos, sin};
use crate::model::ReducedModel;
use crate::roots::{bracket_outward, brent_with};

/// The new stance leg after opening the swing leg by ε (Fig. 8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Opening {
    /// The opening ε (rad).
    pub eps: f64,
    /// The new pendulum's angle φ₂ + δφ₂ = φ₂ − ε (rad).
    pub phi2: f64,
    /// The new pendulum's length l₀ − Δl + δl = h/cos(φ₂ − ε) (m).
    pub l_b: f64,
    /// The distance between the feet (m), `width` at ε = 0.
    pub width: f64,
    /// δφ₂ = −ε.
    pub d_phi2: f64,
    /// δl: the length change against the leg landing unopened (m).
    pub d_l: f64,
}

/// Fig. 8: the swing leg, from the hip to the foot, opened by ε about the hip. In the
/// Collision Inverted Pendulum Model the hip is the centre of mass, at height
/// h = l_A cos φ₁ and at y = l_A sin φ₁ from the old foot; unopened, the new foot lands `width`
/// away, the new leg at φ₂ = atan2(y − width, h) from the vertical (in the frame of the new
/// foot, φ > 0 toward the old one's far side, so φ₂ < 0 for a foot beyond the hip). Rotating the
/// leg by ε away from the body and letting it reach the ground gives the new pendulum
///
///   φ₂ + δφ₂ = φ₂ − ε,   l₀ − Δl + δl = h / cos(φ₂ − ε),   width + δw = y − h tan(φ₂ − ε).
///
/// `None` if the hip is not above the ground or the opened leg does not reach it.
pub fn open_swing_leg(phi1: f64, l_a: f64, width: f64, eps: f64) -> Option<Opening> {
    let (s1, c1) = (sin(phi1), cos(phi1));
    let h = l_a * c1;
    let y = l_a * s1;
    if !(h > 0.0 && width.is_finite() && eps.is_finite()) {
        return None;
    }
    let phi2_closed = libm::atan2(y - width, h);
    let phi2 = phi2_closed - eps;
    let c2 = cos(phi2);
    if c2.is_nan() || c2 <= 1e-3 {
        return None;
    }
    let l_b = h / c2;
    let l_closed = h / cos(phi2_closed);
    Some(Opening {
        eps,
        phi2,
        l_b,
        width: y - h * sin(phi2) / c2,
        d_phi2: -eps,
        d_l: l_b - l_closed,
    })
}

/// The lateral pendulum just before a foot contact, in the frame of the step that ends
/// (φ > 0 toward the new foot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreContact {
    /// φ₁ (rad).
    pub phi1: f64,
    /// φ̇₁ (rad/s), > 0.
    pub phi1_dot: f64,
    /// The pendulum's length l_A (m).
    pub l_a: f64,
    /// l̇/φ̇ (m/rad): a₁ = f_A′ on the interlock (Eq. 66).
    pub a1: f64,
}

/// The choices of the coupling.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CouplingOptions {
    /// The lateral controller's options (gain, contact geometry of the next step, Δl search).
    pub lateral: Options,
    /// l₀ (m).
    pub l0: f64,
    /// The nominal distance between the feet (m).
    pub width: f64,
    /// The rocking amplitude φ₀ᵈ(Tᵈ) (Eq. 71) the next phase B is aimed at (φ₃ = −φ₀ᵈ).
    pub phi0_d: f64,
    /// Δl of the next step exactly from Eq. (68) (`true`) or by the linear Eq. (69).
    pub exact_dl: bool,
    /// ε is searched in [−eps_max, eps_max] (rad).
    pub eps_max: f64,
}

/// The contact with opening ε and the phase B after it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseBPlan {
    /// The opened leg.
    pub opening: Opening,
    /// H_l at the opened contact.
    pub gain: f64,
    /// φ̇₂ = H_l φ̇₁.
    pub phi2_dot: f64,
    /// The phase-B step: `phi2` = φ₂ − ε, `phi3` = the rest angle of Eq. (75), `dl` = l₀ − l_B
    /// (= Δl − δl, Eqs. 72-74); `phi0`, `phi1` copy the pre-contact phase A.
    pub step: Step,
    /// C_B = −D_B(φ₃) = ½(M_B(φ₂)φ̇₂)² − D_B(φ₂).
    pub c_b: f64,
    /// The time of phase B, φ₂ − ε → φ₃ (s).
    pub t_b: f64,
}

/// Why a coupling computation failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CouplingError {
    /// The opened leg does not reach the ground, or arguments are not finite.
    BadGeometry,
    /// The impact leaves φ̇₂ ≤ 0: the pendulum falls back toward the old foot.
    Backward,
    /// Phase B has the energy to pass over the new foot (no rest angle φ₃ < 0).
    OverTheTop,
    /// No ε in the searched interval gives the period (Eq. 76).
    NoBracket,
    /// A lateral computation failed.
    Lateral(LateralError),
}

impl core::fmt::Display for CouplingError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            CouplingError::BadGeometry => f.write_str(
                "the opened leg does not reach the ground, or an argument is not finite",
            ),
            CouplingError::Backward => {
                f.write_str("the impact sends the lateral pendulum back toward the old foot")
            }
            CouplingError::OverTheTop => {
                f.write_str("phase B has the energy to pass over the new foot (no rest angle)")
            }
            CouplingError::NoBracket => {
                f.write_str("no foot-width opening in the searched interval gives the period")
            }
            CouplingError::Lateral(e) => write!(f, "a lateral computation failed: {e}"),
        }
    }
}

/// The lateral error's message is part of this one's, as for the runtime's other errors.
impl core::error::Error for CouplingError {}

impl From<LateralError> for CouplingError {
    fn from(e: LateralError) -> Self {
        CouplingError::Lateral(e)
    }
}

/// The contact with opening ε and the phase B after it (Eqs. 63-67, 72-75): the opened leg
/// ([`open_swing_leg`]), φ̇₂ = H_l φ̇₁ with the gain at the opened geometry, and the rest angle
/// φ₃ ∈ (φ₂ − ε, 0) of Eq. (75), D_B(φ₃) − D_B(φ₂ − ε) + ½(M_B(φ₂ − ε)φ̇₂)² = 0, where the
/// phase-B model itself depends on φ₃ (its interlock ends at rest at φ₃, Eqs. 72-74): Brent's
/// method on φ₃. `make` builds the phase models of a [`Step`], as in [`crate::lateral`].
pub fn phase_b_after<A, B, F>(
    make: &F,
    pre: &PreContact,
    eps: f64,
    o: &CouplingOptions,
) -> Result<PhaseBPlan, CouplingError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let finite = [pre.phi1, pre.phi1_dot, pre.l_a, pre.a1, eps, o.l0]
        .iter()
        .all(|v| v.is_finite());
    if !finite {
        return Err(CouplingError::BadGeometry);
    }
    let opening =
        open_swing_leg(pre.phi1, pre.l_a, o.width, eps).ok_or(CouplingError::BadGeometry)?;
    let gain = match o.lateral.gain {
        Gain::Paper => paper_impact_gain(pre.a1, pre.l_a, opening.l_b, pre.phi1, opening.phi2),
        Gain::WithInertia { m, j } => {
            exact_impact_gain(m, j, pre.a1, pre.l_a, opening.l_b, pre.phi1, opening.phi2)
        }
    };
    let phi2_dot = gain * pre.phi1_dot;
    if phi2_dot.is_nan() || phi2_dot <= 0.0 {
        return Err(CouplingError::Backward);
    }
    let phi2 = opening.phi2;
    if phi2.is_nan() || phi2 >= 0.0 {
        return Err(CouplingError::OverTheTop);
    }
    let step_for = |phi3: f64| Step {
        phi0: 0.5 * pre.phi1,
        phi1: pre.phi1,
        phi2,
        phi3,
        dl: o.l0 - opening.l_b,
    };
    let kinetic = |b: &B| {
        let p = b.m(phi2) * phi2_dot;
        0.5 * p * p
    };
    // Eq. (75): positive while phase B would still be moving at φ₃.
    let residual = |phi3: f64| {
        let (_, b) = make(&step_for(phi3));
        let r = b.d(phi3) - b.d(phi2) + kinetic(&b);
        r.is_finite().then_some(r)
    };
    let hi = phi2 * 1e-9;
    let r_hi = residual(hi).ok_or(CouplingError::BadGeometry)?;
    if r_hi >= 0.0 {
        return Err(CouplingError::OverTheTop);
    }
    let (_, b0) = make(&step_for(hi));
    let r_lo = kinetic(&b0);
    let mut f = |x: f64| residual(x);
    let phi3 = brent_with(&mut f, phi2, hi, r_lo, r_hi, 1e-16)
        .map_err(|e| CouplingError::Lateral(LateralError::Root(e)))?;
    let step = step_for(phi3);
    let (_, b) = make(&step);
    let c_b = -b.d(phi3);
    let t_b = phase_time(&b, c_b, phi2, phi3)?;
    Ok(PhaseBPlan {
        opening,
        gain,
        phi2_dot,
        step,
        c_b,
        t_b,
    })
}

/// The phase A after a phase B that rests at `phi3`, in the mirrored frame: at rest at
/// φ₀ = −φ₃, with Δl of Eq. (68) (exact or Eq. 69, `o.exact_dl`) so that the next phase B would
/// rest at −φ₀ᵈ; φ₁, φ₂ from `o.lateral.contact`. Returns (the step, the time of phase A to φ₁).
pub fn next_phase_a<A, B, F>(
    make: &F,
    phi3: f64,
    o: &CouplingOptions,
) -> Result<(Step, f64), CouplingError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let phi0 = -phi3;
    let template = Step {
        phi0,
        phi1: 2.0 * phi0.max(o.phi0_d),
        phi2: -2.0 * o.phi0_d,
        phi3: -o.phi0_d,
        dl: 0.0,
    };
    let s = if o.exact_dl {
        solve_dl(make, &template, &o.lateral)?
    } else {
        linear_dl(make, &template, &o.lateral)?
    };
    let (a, _) = make(&s);
    let t_a = phase_time(&a, -a.d(s.phi0), s.phi0, s.phi1)?;
    Ok((s, t_a))
}

/// The left side of Eq. (76) for an opening ε: the time of phase B after the opened contact
/// plus that of the phase A after it. Returns (the time, phase B, the next phase A's step).
pub fn interval_time<A, B, F>(
    make: &F,
    pre: &PreContact,
    eps: f64,
    o: &CouplingOptions,
) -> Result<(f64, PhaseBPlan, Step), CouplingError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let b = phase_b_after(make, pre, eps, o)?;
    let (next, t_a) = next_phase_a(make, b.step.phi3, o)?;
    Ok((b.t_b + t_a, b, next))
}

/// The lateral controller's decision at a foot contact (Eq. 77).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adjustment {
    /// ε (rad).
    pub eps: f64,
    /// The contact and phase B with this ε.
    pub phase_b: PhaseBPlan,
    /// The next phase A as planned (its φ₀ = −φ₃).
    pub next: Step,
    /// The predicted time to the next contact, Eq. (76)'s left side (s).
    pub period: f64,
    /// The same without opening (ε = 0) (s).
    pub period_unopened: f64,
}

/// ε(φ, φ̇, T_s) of Eq. (77): the opening for which phase B and the next phase A last `t_s`
/// (Eq. 76). `exact`: Brent's method on Eq. (76), bracketed by a scan outward from ε = 0 in
/// steps of `eps_max`/32; otherwise the paper's linear approximation in ε,
/// ε = (T_s − T(0))/T′(0) with T′ by a central difference (step 10⁻⁵ rad).
pub fn foot_width_adjustment<A, B, F>(
    make: &F,
    pre: &PreContact,
    t_s: f64,
    o: &CouplingOptions,
    exact: bool,
) -> Result<Adjustment, CouplingError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    if !(t_s > 0.0 && t_s.is_finite() && o.eps_max > 0.0 && o.eps_max.is_finite()) {
        return Err(CouplingError::BadGeometry);
    }
    let time = |eps: f64| interval_time(make, pre, eps, o).map(|r| r.0);
    let t0 = time(0.0)?;
    let eps = if exact {
        let r0 = t0 - t_s;
        if r0 == 0.0 {
            0.0
        } else {
            find_bracketed(|e| time(e).ok().map(|t| t - t_s), r0, o.eps_max)?
        }
    } else {
        const H: f64 = 1e-5;
        let d = (time(H)? - time(-H)?) / (2.0 * H);
        let e = (t_s - t0) / d;
        if !e.is_finite() {
            return Err(CouplingError::NoBracket);
        }
        e.clamp(-o.eps_max, o.eps_max)
    };
    let (period, phase_b, next) = interval_time(make, pre, eps, o)?;
    Ok(Adjustment {
        eps,
        phase_b,
        next,
        period,
        period_unopened: t0,
    })
}

/// The root of `r` nearest 0 in [−max, max] (r(0) = `r0`): [`bracket_outward`] in 32 steps,
/// then Brent's method.
fn find_bracketed<R: FnMut(f64) -> Option<f64>>(
    mut r: R,
    r0: f64,
    max: f64,
) -> Result<f64, CouplingError> {
    let (lo, hi, flo, fhi) =
        bracket_outward(&mut r, r0, max, 32).ok_or(CouplingError::NoBracket)?;
    brent_with(&mut r, lo, hi, flo, fhi, 1e-14)
        .map_err(|e| CouplingError::Lateral(LateralError::Root(e)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The opened leg against a direct construction: the foot placed at the opened width, the
    /// pendulum from it to the hip, and the angle between the two legs at the hip.
    #[test]
    fn opening_is_the_geometry_of_fig_8() {
        let (phi1, l_a, w) = (0.1585, 0.602, 0.16);
        let hip = (l_a * sin(phi1), l_a * cos(phi1));
        for eps in [-0.05, -0.01, 0.0, 0.003, 0.02, 0.08] {
            let o = open_swing_leg(phi1, l_a, w, eps).unwrap();
            // The new foot on the ground at y = width + δw.
            let foot = (o.width, 0.0);
            let (dy, dz) = (hip.0 - foot.0, hip.1 - foot.1);
            assert!((libm::hypot(dy, dz) - o.l_b).abs() < 1e-14);
            assert!((libm::atan2(dy, dz) - o.phi2).abs() < 1e-14);
            // The angle at the hip between the unopened leg (to (w, 0)) and the opened one.
            // Angles of the legs from the downward vertical, positive away from the body.
            let a0 = libm::atan2(w - hip.0, hip.1);
            let a1 = libm::atan2(foot.0 - hip.0, hip.1 - foot.1);
            assert!((a1 - a0 - eps).abs() < 1e-14, "{eps}");
            assert_eq!(o.d_phi2, -eps);
        }
        let o = open_swing_leg(phi1, l_a, w, 0.0).unwrap();
        assert!((o.width - w).abs() < 1e-15 && o.d_l == 0.0);
        // Wider with ε > 0.
        assert!(open_swing_leg(phi1, l_a, w, 0.01).unwrap().width > w);
        assert!(open_swing_leg(phi1, l_a, w, 1.6).is_none());
    }
}
