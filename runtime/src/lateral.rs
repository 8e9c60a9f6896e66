//! The lateral PDAC controller of the Collision Inverted Pendulum Model (paper Sec. 3.2.3,
//! Eqs. 57-71), generic over the two emitted phase models, `no_std` and allocation-free.
//!
//! - [`contact_angles`], [`Contact`]: φ₁, φ₂ of the foot contact for a Δl (Fig. 7(a));
//! - [`lateral_constant`], [`rest_constant`], [`target_dynamics`]: the PDAC constant and target
//!   dynamics of a phase, Eqs. (57)-(62);
//! - [`impact_gain`]: H_l of Eqs. (63)-(67) ([`crate::cipm`]) from the phase models;
//! - [`dl_residual`], [`solve_dl`], [`linear_dl`]: Δl from Eq. (68), exactly (Brent) and by the
//!   paper's linear approximation (Eq. 69);
//! - [`phase_time`], [`step`]: the times of the phases, and one step of the rocking (rest at φ₀,
//!   phase A, impact, phase B);
//! - [`rocking_period`], [`amplitude_for_period`]: Eq. (70) and φ₀ᵈ(Tᵈ) exactly;
//!   [`approx_rocking_period`], [`approx_amplitude_for_period`]: the paper's "two dimensional
//!   approximation" (Eq. 71).
//!
//! # Conventions
//!
//! As in the lateral robot contract ([`crate::lateral_walker`]) and [`crate::cipm`]: φ is
//! measured in the same sense from both feet, φ > 0 toward the new stance foot. Phase A runs from φ₀ > 0 (at rest, l = l₀)
//! to the foot contact at φ₁ (l = l₀ + Δl) about the old foot; phase B from φ₂ < 0 (l = l₀ − Δl)
//! to φ₃ < 0 (at rest, l = l₀) about the new foot. The next step is the mirror image: its φ₀ is
//! −φ₃. G = m g l sin φ (Eq. 59) and D′ = M·G (Eqs. 9, 60), so D increases on phase A
//! (φ > 0) and decreases on phase B (φ < 0). The models' D are normalised at a compile-time
//! point; only differences D(b) − D(a) enter here, so the normalisation cancels when the
//! controller changes φ₀, φ₃ and Δl at run time.
//!
//! A phase model is built for a [`Step`] by the caller (`make`), which sets the emitted
//! parameters (φ₀…φ₃, Δl): the coefficients a₁…c₂ (Eqs. 52-56) follow from them. The models
//! are `ReducedModel<2>` with q = (φ, l).
//!
//! # Derivations and misprints
//!
//! **Energy (Eqs. 57-62).** d/dt(Mφ̇) = G times Mφ̇ gives d/dt ½(Mφ̇)² = M G φ̇ = dD/dt, so
//! C = ½(Mφ̇)² − D is constant along a phase and φ̇ = F(φ) = √(2(D + C))/M.
//!
//! **Eq. (68).** Phase A starts at rest at φ₀: C_A = −D_A(φ₀), so at the contact
//! φ̇₁² = 2[D_A(φ₁) − D_A(φ₀)]/M_A(φ₁)². The impact gives φ̇₂ = H_l φ̇₁ (Eq. 65). Phase B ends
//! at rest at φ₃: C_B = −D_B(φ₃) and C_B = ½(M_B(φ₂)φ̇₂)² − D_B(φ₂), so
//! φ̇₂² = 2[D_B(φ₂) − D_B(φ₃)]/M_B(φ₂)². Hence
//!
//!   H_l² [D_A(φ₁) − D_A(φ₀)]/M_A(φ₁)² = [D_B(φ₂) − D_B(φ₃)]/M_B(φ₂)².
//!
//! The M's are placed as printed, but **the paper prints D_B(φ₃) − D_B(φ₂) on the right**, which
//! is negative (D_B decreases on [φ₂, φ₃]) while the left side is positive: a sign misprint.
//! Eq. (75), the same condition with the foot-width adjustment, has the sign of this
//! derivation: D_B(φ₃) − D_B(φ₂) + … = 0.
//!
//! **Eq. (75)** misses the factor ½: it should read D_B(φ₃) − D_B(φ₂ + δφ₂)
//! + ½(M_B(φ₂ + δφ₂)φ̇₂)² = 0 (C_B = ½(Mφ̇)² − D, Eq. 40), and its M is M_{l_B}.
//!
//! **φ₁, φ₂ follow Δl.** Fig. 7(a) makes (l₀ + Δl, φ₁) in Σᴿ and (l₀ − Δl, φ₂) in Σᴸ the same
//! point, so with the feet a fixed width apart φ₁ and φ₂ are functions of Δl
//! ([`contact_angles`], [`Contact::FootWidth`]); Eq. (69) writes Δl(φ₀, φ₃) only. The
//! geometry is sensitive (φ₁² − φ₂² ≈ 4Δl/l₀): holding the spec's φ₁ = 0.1585, φ₂ = −0.1089
//! (computed for Δl = 2 mm) while solving Eq. (68) for Δl ([`Contact::Fixed`]) asks for
//! Δl ≈ −72 mm at φ₀ = 0.02 (phase A then falls much further than phase B climbs), an
//! inconsistent step; with the geometry Δl ≈ 0.17-0.19 mm, "so small" as the paper says.
//!
//! **Eqs. (64)-(67)** print `l + Δl` for l_A = f_A(φ₁) = l₀ + Δl (see [`crate::cipm`]); here
//! l_A, a₁ = f_A′ and l_B are read off the phase models at φ₁ and φ₂.
//!
//! **Eqs. (72)-(74)** (in [`crate::coupling`]): Eq. (73) keeps φ₂ in the numerator of b₂ where
//! the shifted start φ₂ + δφ₂ is meant (f_B′(φ₂ + δφ₂) = 0 needs b₂ = −2(φ₂ + δφ₂)a₂), and
//! Fig. 8 writes l − Δl + δl for l₀ − Δl + δl.
//!
//! **Eq. (70).** Printed ∫_{φ₀ᵈ}^{φ₁} 1/F_A + ∫_{φ₂}^{φ₀ᵈ} 1/F_B = Tᵈ. Phase B runs from φ₂ to
//! φ₃ = −φ₀ᵈ (the section's last sentence), so the second upper limit is −φ₀ᵈ; with φ₀ᵈ the
//! integral would cross φ = 0, where phase B's pendulum never goes (it turns at φ₃ < 0). Read:
//!
//!   T(φ₀) = ∫_{φ₀}^{φ₁} dφ/F_A + ∫_{φ₂}^{−φ₀} dφ/F_B = Tᵈ,
//!
//! with C_A = −D_A(φ₀), C_B = −D_B(−φ₀) and Δl = Δl(φ₀, −φ₀) from Eq. (68) (so both are turning
//! points). This is the time between two foot contacts of the periodic gait (phase B of one step
//! and phase A of the next, the mirror image). The same misprint of a mirrored limit is in
//! Eq. (76): its phase-A integral starts at φ₃, where −φ₃ (the next step's φ₀) is meant.
//!
//! **Eq. (71), the "two dimensional approximation".** Read like the sagittal one
//! ([`crate::sagittal::TaylorModel`]): each phase's M ≈ M(0), D ≈ d₁φ + ½d₂φ² about φ = 0, with
//! Δl from the linear Eq. (69). With p = d₁/d₂, each phase time is closed-form,
//! T_A ≈ M_A(0)/√d₂ᴬ · acosh((φ₁ + p_A)/(φ₀ + p_A)) and
//! T_B ≈ M_B(0)/√d₂ᴮ · acosh((φ₂ + p_B)/(φ₃ + p_B)), and φ₀ᵈ is the root of their sum minus Tᵈ
//! (for the lateral models d₁ = M(0)G(0) = 0).

use crate::cipm::{exact_impact_gain, paper_impact_gain};
use crate::math::sin_cos;
use crate::math::sqrt;
use crate::model::ReducedModel;
use crate::quadrature::{GL10_NODES, GL10_WEIGHTS, QuadError, adaptive_gauss_legendre};
use crate::roots::{RootError, bracket_outward, brent_with};
use crate::sagittal::TaylorModel;

/// The run-time parameters of one lateral step (Fig. 7(a)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// φ at the start of phase A (rest), rad, > 0.
    pub phi0: f64,
    /// φ at the foot contact, end of phase A, rad.
    pub phi1: f64,
    /// φ at the start of phase B, rad, < 0.
    pub phi2: f64,
    /// φ at the end of phase B (rest), rad, in (φ₂, 0).
    pub phi3: f64,
    /// The control value Δl, m.
    pub dl: f64,
}

/// Which impact gain H_l to use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Gain {
    /// The paper's point-mass gain, Eq. (64) (read with l_A = l₀ + Δl).
    Paper,
    /// Angular momentum about the new foot conserved with the body's inertia J
    /// ([`exact_impact_gain`]); the models' M = m l² + J has that J.
    WithInertia {
        /// m.
        m: f64,
        /// J.
        j: f64,
    },
}

/// Where the foot contact happens, i.e. what φ₁ and φ₂ are for a given Δl.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// φ₁ and φ₂ as given in the [`Step`], whatever Δl is. The centre of mass is then at the
    /// same place seen from both feet only for the Δl they were computed for.
    Fixed,
    /// φ₁, φ₂ from the geometry of Fig. 7(a) for the step's Δl ([`contact_angles`]): the
    /// point (l₀ + Δl, φ₁) about the old foot is the point (l₀ − Δl, φ₂) about the new foot,
    /// `width` away.
    FootWidth {
        /// l₀, m (the models' own).
        l0: f64,
        /// The distance between the feet, m.
        width: f64,
    },
}

impl Contact {
    /// The step with φ₁, φ₂ set for its Δl (unchanged for [`Contact::Fixed`]).
    pub fn apply(&self, s: &Step) -> Option<Step> {
        match *self {
            Contact::Fixed => Some(*s),
            Contact::FootWidth { l0, width } => {
                let (phi1, phi2) = contact_angles(l0, s.dl, width)?;
                Some(Step { phi1, phi2, ..*s })
            }
        }
    }
}

/// The contact angles of Fig. 7(a): l_A = l₀ + Δl, l_B = l₀ − Δl, the feet `width` apart, and
/// l_A(sin φ₁, cos φ₁) − (width, 0) = l_B(sin φ₂, cos φ₂). From |·|²,
/// sin φ₁ = (l_A² + w² − l_B²)/(2 w l_A); φ₂ = atan2(l_A sin φ₁ − w, l_A cos φ₁).
pub fn contact_angles(l0: f64, dl: f64, width: f64) -> Option<(f64, f64)> {
    let (la, lb) = (l0 + dl, l0 - dl);
    if !(la > 0.0 && lb > 0.0 && width > 0.0) {
        return None;
    }
    let s1 = (la * la + width * width - lb * lb) / (2.0 * width * la);
    if !(-1.0..=1.0).contains(&s1) {
        return None;
    }
    let phi1 = libm::asin(s1);
    let phi2 = libm::atan2(la * s1 - width, la * libm::cos(phi1));
    Some((phi1, phi2))
}

/// The choices of the lateral controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// The impact gain.
    pub gain: Gain,
    /// How φ₁, φ₂ follow Δl.
    pub contact: Contact,
    /// [`solve_dl`] scans Δl ∈ [−scale, scale] (m) for the bracket.
    pub dl_scale: f64,
    /// The central-difference step (m) of the linear Eq. (69).
    pub dl_step: f64,
}

/// Why a lateral computation failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LateralError {
    /// Arguments out of their domain (not finite, or the angles not ordered φ₂ < φ₃ < 0 < φ₀ < φ₁).
    BadArgument,
    /// D + C < 0 at this φ: the pendulum cannot get there.
    Unreachable {
        /// Where.
        phi: f64,
    },
    /// No sign change of the residual in the searched interval.
    NoBracket,
    /// The quadrature failed.
    Quadrature(QuadError),
    /// A root find failed.
    Root(RootError),
}

impl core::fmt::Display for LateralError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            LateralError::BadArgument => f.write_str(
                "an argument is out of its domain (not finite, or the angles not ordered)",
            ),
            LateralError::Unreachable { phi } => {
                write!(f, "the lateral pendulum cannot get to phi = {phi:.6} rad")
            }
            LateralError::NoBracket => f.write_str("no solution in the searched interval"),
            LateralError::Quadrature(e) => write!(f, "the quadrature failed: {e}"),
            LateralError::Root(e) => write!(f, "a root search failed: {e}"),
        }
    }
}

impl core::error::Error for LateralError {}

impl From<QuadError> for LateralError {
    fn from(e: QuadError) -> Self {
        LateralError::Quadrature(e)
    }
}
impl From<RootError> for LateralError {
    fn from(e: RootError) -> Self {
        LateralError::Root(e)
    }
}

/// The lateral PDAC constant of a state (φ, φ̇), Eqs. (60)-(61): C = ½(M(φ)φ̇)² − D(φ).
pub fn lateral_constant<R: ReducedModel<2>>(model: &R, phi: f64, phi_dot: f64) -> f64 {
    model.pdac_constant(phi, phi_dot)
}

/// The constant of a phase that is at rest at φ (Eq. 61 with F(φ) = 0): C = −D(φ).
pub fn rest_constant<R: ReducedModel<2>>(model: &R, phi: f64) -> f64 {
    -model.d(phi)
}

/// The target dynamics φ̇ = F(φ) = √(2(D(φ) + C))/M(φ), Eqs. (61)-(62).
pub fn target_dynamics<R: ReducedModel<2>>(model: &R, phi: f64, c: f64) -> Option<f64> {
    model.f(phi, c)
}

/// H_l = φ̇₂/φ̇₁ (Eqs. 63-67) with l_A = f_A(φ₁), a₁ = f_A′(φ₁) and l_B = f_B(φ₂) from the phase
/// models (f_B′(φ₂) = 0 by Eqs. 54-56).
pub fn impact_gain<A: ReducedModel<2>, B: ReducedModel<2>>(
    a: &A,
    b: &B,
    phi1: f64,
    phi2: f64,
    gain: Gain,
) -> f64 {
    let (l_a, a1) = (a.q(phi1)[1], a.dq_dtheta(phi1)[1]);
    let l_b = b.q(phi2)[1];
    match gain {
        Gain::Paper => paper_impact_gain(a1, l_a, l_b, phi1, phi2),
        Gain::WithInertia { m, j } => exact_impact_gain(m, j, a1, l_a, l_b, phi1, phi2),
    }
}

fn check(s: &Step) -> Result<(), LateralError> {
    let ok = [s.phi0, s.phi1, s.phi2, s.phi3, s.dl]
        .iter()
        .all(|v| v.is_finite())
        && s.phi2 < s.phi3
        && s.phi3 < 0.0
        && 0.0 < s.phi0
        && s.phi0 < s.phi1;
    if ok {
        Ok(())
    } else {
        Err(LateralError::BadArgument)
    }
}

/// The two sides of Eq. (68) as derived in the module docs, (left, right):
/// left = H_l² [D_A(φ₁) − D_A(φ₀)]/M_A(φ₁)² (½φ̇₂² after the impact when phase A started at rest
/// at φ₀), right = [D_B(φ₂) − D_B(φ₃)]/M_B(φ₂)² (the ½φ̇₂² that brings phase B to rest at φ₃).
pub fn eq68_sides<A: ReducedModel<2>, B: ReducedModel<2>>(
    a: &A,
    b: &B,
    s: &Step,
    gain: Gain,
) -> (f64, f64) {
    let h = impact_gain(a, b, s.phi1, s.phi2, gain);
    let ma = a.m(s.phi1);
    let mb = b.m(s.phi2);
    let left = h * h * (a.d(s.phi1) - a.d(s.phi0)) / (ma * ma);
    let right = (b.d(s.phi2) - b.d(s.phi3)) / (mb * mb);
    (left, right)
}

/// The residual of Eq. (68), left − right ([`eq68_sides`]), for the models `make` builds for
/// `s` with φ₁, φ₂ set by `o.contact` for `s.dl`. Positive: phase B would get past φ₃.
/// `None` where the step is not ordered (φ₂ < φ₃ < 0 < φ₀ < φ₁) or undefined.
pub fn dl_residual<A, B, F>(make: &F, s: &Step, o: &Options) -> Option<f64>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let s = o.contact.apply(s)?;
    check(&s).ok()?;
    let (a, b) = make(&s);
    let (l, r) = eq68_sides(&a, &b, &s, o.gain);
    let v = l - r;
    v.is_finite().then_some(v)
}

/// Δl(φ₀, φ₃) solved exactly from Eq. (68) (Eq. 69 without the approximation): Brent's method
/// on [`dl_residual`] in Δl, bracketed by a scan outward from Δl = 0 in steps of
/// `o.dl_scale`/64 up to ±`o.dl_scale`, nearest bracket first. `s.dl` is ignored. Returns the
/// step with that Δl (and φ₁, φ₂ set by `o.contact`).
pub fn solve_dl<A, B, F>(make: &F, s: &Step, o: &Options) -> Result<Step, LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let scale = o.dl_scale;
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(LateralError::BadArgument);
    }
    let mut r = |dl: f64| dl_residual(make, &Step { dl, ..*s }, o);
    let done = |dl: f64| {
        o.contact
            .apply(&Step { dl, ..*s })
            .ok_or(LateralError::BadArgument)
    };
    let r0 = r(0.0).ok_or(LateralError::BadArgument)?;
    if r0 == 0.0 {
        return done(0.0);
    }
    let (lo, hi, flo, fhi) =
        bracket_outward(&mut r, r0, scale, 64).ok_or(LateralError::NoBracket)?;
    let dl = brent_with(&mut r, lo, hi, flo, fhi, 1e-17)?;
    done(dl)
}

/// The paper's linear approximation of Δl (Eq. 69): the residual of Eq. (68) linearised about
/// Δl = 0, Δl ≈ −r(0)/r′(0), r′ by a central difference with step `o.dl_step`. Returns the step
/// with that Δl (and φ₁, φ₂ set by `o.contact`).
pub fn linear_dl<A, B, F>(make: &F, s: &Step, o: &Options) -> Result<Step, LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let h = o.dl_step;
    let r = |dl: f64| dl_residual(make, &Step { dl, ..*s }, o).ok_or(LateralError::BadArgument);
    let r0 = r(0.0)?;
    let d = (r(h)? - r(-h)?) / (2.0 * h);
    let dl = -r0 / d;
    if !dl.is_finite() {
        return Err(LateralError::BadArgument);
    }
    o.contact
        .apply(&Step { dl, ..*s })
        .ok_or(LateralError::BadArgument)
}

/// The panel test's tolerance of [`phase_time`] (as [`crate::sagittal::PERIOD_REL_TOL`]).
const PERIOD_REL_TOL: f64 = 1e-11;

/// The time ∫ₐᵇ dφ/F(φ; C) of a phase from φ = a to φ = b (a < b), Eq. (70)'s integrals.
/// D(φ) + C is evaluated as e + ∫_φₑ^φ M·G (GL10) from the end φₑ where |D + C| is least, with
/// e = D(φₑ) + C set to 0 when it is within rounding of 0 (a turning point there: the
/// difference of D's large closed-form terms would be rounding noise next to it). The
/// inverse-square-root singularity of a turning point is removed by the substitution of
/// [`crate::quadrature::integrate_endpoint_singular`], θ = a + (b − a)(1 − cos u)/2, written as
/// a + (b − a) sin²(u/2): the library's form loses θ − a to the cancellation in 1 − cos u near
/// u = 0 and does not converge at 1e-13 for small φ₀ (a defect of `quadrature.rs`, not fixed
/// there because this helper may not edit it). Adaptive 10-point Gauss–Legendre in u.
pub fn phase_time<R: ReducedModel<2>>(
    model: &R,
    c: f64,
    a: f64,
    b: f64,
) -> Result<f64, LateralError> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) || a > b {
        return Err(LateralError::BadArgument);
    }
    if a == b {
        return Ok(0.0);
    }
    let (da, db) = (model.d(a), model.d(b));
    let tol = 1e-12 * (1.0 + c.abs() + da.abs() + db.abs());
    let (ea, eb) = (da + c, db + c);
    let (anchor, e) = if ea.abs() <= eb.abs() {
        (a, ea)
    } else {
        (b, eb)
    };
    let e = if e.abs() <= tol { 0.0 } else { e };
    if e < 0.0 {
        return Err(LateralError::Unreachable { phi: anchor });
    }
    let anchor_is_a = anchor == a;
    let w = b - a;
    // θ = a + w sin²(u/2) = b − w cos²(u/2), u ∈ [0, π] (the substitution of
    // `integrate_endpoint_singular`, written so that the offset from the nearer end is
    // computed without the cancellation of 1 − cos u): the offset from the anchor, not θ − φₑ
    // after rounding θ, enters D + C.
    let integrand = |u: f64| {
        let (sn, cs) = sin_cos(0.5 * u);
        let (da, db) = (w * sn * sn, w * cs * cs);
        let theta = if da <= db { a + da } else { b - db };
        let width = match (anchor_is_a, da <= db) {
            (true, true) => da,
            (false, false) => -db,
            _ => theta - anchor,
        };
        let en = 2.0 * (e + mg_integral(model, anchor, width));
        let m = model.m(theta);
        let jac = w * sn * cs;
        if m.is_nan() || m <= 0.0 || en.is_nan() {
            None
        } else if en > 0.0 {
            Some(m / sqrt(en) * jac)
        } else if en > -2.0 * tol {
            // On the turning point to rounding (the substitution keeps the true integrand
            // finite there): the node's weight is negligible.
            Some(0.0)
        } else {
            None
        }
    };
    let mut bad = f64::NAN;
    let r = adaptive_gauss_legendre(
        |u| {
            let v = integrand(u);
            if v.is_none() {
                let (sn, _) = sin_cos(0.5 * u);
                bad = a + w * sn * sn;
            }
            v
        },
        0.0,
        core::f64::consts::PI,
        PERIOD_REL_TOL,
    );
    r.map_err(|e| match e {
        QuadError::Undefined { .. } => LateralError::Unreachable { phi: bad },
        other => LateralError::Quadrature(other),
    })
}

/// ∫ M·G over [x, x + width] by Gauss–Legendre, with the width exact (not recovered from
/// rounded end points): 5 points up to |width| = 0.15 rad, 10 beyond. M·G is smooth (here
/// m g l sin φ (m l² + J) with l a low-degree polynomial of φ, |M·G| ≲ 10³): the 5-point rule's
/// error, (width)¹¹ (5!)⁴/(11 (10!)³) |(M·G)⁽¹⁰⁾| ≤ 4·10⁻²² |(M·G)⁽¹⁰⁾| at 0.15 rad, is below
/// rounding, like the 10-point rule's on the phases' wider intervals.
fn mg_integral<R: ReducedModel<2>>(model: &R, x: f64, width: f64) -> f64 {
    let h = 0.5 * width;
    let c = x + h;
    let mg = |t: f64| model.m(t) * model.g(t);
    if width.abs() <= 0.15 {
        let mut s = GL5_WEIGHTS[2] * mg(c);
        for k in 0..2 {
            let d = h * GL5_NODES[k];
            s += GL5_WEIGHTS[k] * (mg(c - d) + mg(c + d));
        }
        return s * h;
    }
    let mut s = 0.0;
    for k in 0..5 {
        let d = h * GL10_NODES[k];
        s += GL10_WEIGHTS[k] * (mg(c - d) + mg(c + d));
    }
    s * h
}

/// The positive nodes of the 5-point Gauss–Legendre rule on [−1, 1] (and 0).
const GL5_NODES: [f64; 2] = [0.906_179_845_938_664, 0.538_469_310_105_683_1];
/// The weights of [`GL5_NODES`], and of the node 0 last.
const GL5_WEIGHTS: [f64; 3] = [
    0.236_926_885_056_189_08,
    0.478_628_670_499_366_47,
    0.568_888_888_888_888_9,
];

/// One step of the rocking with the step's own Δl, as it happens (not assuming Eq. 68).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMotion {
    /// The step run (φ₁, φ₂ set by the contact).
    pub step: Step,
    /// C_A = −D_A(φ₀) (at rest at φ₀).
    pub c_a: f64,
    /// φ̇₁ = F_A(φ₁).
    pub phi1_dot: f64,
    /// H_l.
    pub gain: f64,
    /// φ̇₂ = H_l φ̇₁.
    pub phi2_dot: f64,
    /// C_B = ½(M_B(φ₂)φ̇₂)² − D_B(φ₂) (Eq. 40).
    pub c_b: f64,
    /// D_B(φ₃) + C_B = ½(M_B(φ₃)φ̇₃)²: 0 when the pendulum comes to rest at φ₃ (Eq. 68 holds);
    /// negative when it turns back before φ₃.
    pub rest_residual: f64,
    /// Time of phase A, φ₀ → φ₁.
    pub t_a: f64,
    /// Time of phase B, φ₂ → φ₃ (`None` when it turns back before φ₃).
    pub t_b: Option<f64>,
}

/// Runs one step: at rest at φ₀, phase A to φ₁, the impact (H_l), phase B from φ₂ with the
/// constant the impact gives, up to φ₃. φ₁, φ₂ are set by `o.contact` for `s.dl`.
pub fn step<A, B, F>(make: &F, s: &Step, o: &Options) -> Result<StepMotion, LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let s = o.contact.apply(s).ok_or(LateralError::BadArgument)?;
    check(&s)?;
    let (a, b) = make(&s);
    let c_a = rest_constant(&a, s.phi0);
    let phi1_dot = a
        .f(s.phi1, c_a)
        .ok_or(LateralError::Unreachable { phi: s.phi1 })?;
    let h = impact_gain(&a, &b, s.phi1, s.phi2, o.gain);
    let phi2_dot = h * phi1_dot;
    let c_b = lateral_constant(&b, s.phi2, phi2_dot);
    let rest_residual = b.d(s.phi3) + c_b;
    let t_a = phase_time(&a, c_a, s.phi0, s.phi1)?;
    let t_b = phase_time(&b, c_b, s.phi2, s.phi3).ok();
    Ok(StepMotion {
        step: s,
        c_a,
        phi1_dot,
        gain: h,
        phi2_dot,
        c_b,
        rest_residual,
        t_a,
        t_b,
    })
}

/// The symmetric step of amplitude φ₀ on `template`'s contact: φ₃ = −φ₀, Δl = 0 (to be solved).
fn symmetric(template: &Step, phi0: f64) -> Step {
    Step {
        phi0,
        phi3: -phi0,
        dl: 0.0,
        ..*template
    }
}

/// Eq. (70) as read in the module docs: the period of the symmetric rocking with amplitude φ₀
/// (φ₃ = −φ₀, Δl solved exactly from Eq. 68 by [`solve_dl`]), T_A + T_B with both phases at
/// rest at their outer ends. Returns (T, the step). `template` gives φ₁, φ₂ for
/// [`Contact::Fixed`].
pub fn rocking_period<A, B, F>(
    make: &F,
    template: &Step,
    phi0: f64,
    o: &Options,
) -> Result<(f64, Step), LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let s = solve_dl(make, &symmetric(template, phi0), o)?;
    check(&s)?;
    let (a, b) = make(&s);
    let t_a = phase_time(&a, rest_constant(&a, s.phi0), s.phi0, s.phi1)?;
    let t_b = phase_time(&b, rest_constant(&b, s.phi3), s.phi2, s.phi3)?;
    Ok((t_a + t_b, s))
}

/// Brent on φ₀ ∈ [lo, hi] for `period(φ₀) = t_d`.
fn solve_amplitude<P: FnMut(f64) -> Result<f64, LateralError>>(
    mut period: P,
    lo: f64,
    hi: f64,
    t_d: f64,
) -> Result<f64, LateralError> {
    if !(t_d > 0.0 && t_d.is_finite() && lo > 0.0 && lo < hi) {
        return Err(LateralError::BadArgument);
    }
    let flo = period(lo)? - t_d;
    let fhi = period(hi)? - t_d;
    if flo.signum() == fhi.signum() {
        return Err(LateralError::NoBracket);
    }
    let mut err = None;
    let mut f = |x: f64| match period(x) {
        Ok(t) => Some(t - t_d),
        Err(e) => {
            err = Some(e);
            None
        }
    };
    let r = brent_with(&mut f, lo, hi, flo, fhi, 1e-15);
    match (r, err) {
        (Ok(x), _) => Ok(x),
        (Err(_), Some(e)) => Err(e),
        (Err(e), None) => Err(e.into()),
    }
}

/// The step of the amplitude φ₀ ∈ [lo, hi] whose rocking period is `t_d`, with
/// `period(φ₀) = (T, step)` ([`rocking_period`] or [`approx_rocking_period`]).
fn amplitude_of(
    period: impl Fn(f64) -> Result<(f64, Step), LateralError>,
    t_d: f64,
    (lo, hi): (f64, f64),
) -> Result<Step, LateralError> {
    let phi0 = solve_amplitude(|p| period(p).map(|(t, _)| t), lo, hi, t_d)?;
    period(phi0).map(|(_, s)| s)
}

/// φ₀ᵈ(Tᵈ) exactly (Eq. 70 as read, Δl exact from Eq. 68 at every trial φ₀): Brent's method on
/// φ₀ ∈ [lo, hi] (the period decreases with φ₀; hi < −φ₂). Returns the step (φ₀ = φ₀ᵈ,
/// φ₃ = −φ₀ᵈ, its Δl).
pub fn amplitude_for_period<A, B, F>(
    make: &F,
    template: &Step,
    t_d: f64,
    (lo, hi): (f64, f64),
    o: &Options,
) -> Result<Step, LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    amplitude_of(|p| rocking_period(make, template, p, o), t_d, (lo, hi))
}

/// The time of a phase in the second-order expansion about φ = 0 ([`TaylorModel`]) from the
/// turning point `rest` to `end` (either order): M(0)/√d₂ · acosh((end + p)/(rest + p)),
/// p = d₁/d₂. `None` unless d₂ > 0 and the ratio is ≥ 1.
pub fn taylor_phase_time(t: &TaylorModel, rest: f64, end: f64) -> Option<f64> {
    if t.d2.is_nan() || t.d2 <= 0.0 {
        return None;
    }
    let p = t.d1 / t.d2;
    let ratio = (end + p) / (rest + p);
    if ratio.is_nan() || ratio < 1.0 {
        return None;
    }
    Some(t.m0 / sqrt(t.d2) * libm::acosh(ratio))
}

/// Eq. (70) in the paper's approximation (Eq. 71 as read in the module docs): Δl by the linear
/// Eq. (69) ([`linear_dl`]), each phase by [`taylor_phase_time`]. Returns (T, the step).
pub fn approx_rocking_period<A, B, F>(
    make: &F,
    template: &Step,
    phi0: f64,
    o: &Options,
) -> Result<(f64, Step), LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    let s = linear_dl(make, &symmetric(template, phi0), o)?;
    check(&s)?;
    let (a, b) = make(&s);
    let (ta, tb) = (TaylorModel::of(&a), TaylorModel::of(&b));
    let t_a = taylor_phase_time(&ta, s.phi0, s.phi1).ok_or(LateralError::BadArgument)?;
    let t_b = taylor_phase_time(&tb, s.phi3, s.phi2).ok_or(LateralError::BadArgument)?;
    Ok((t_a + t_b, s))
}

/// φ₀ᵈ(Tᵈ) in the paper's approximation (Eq. 71): the root of [`approx_rocking_period`] − Tᵈ
/// on [lo, hi]. Returns the step.
pub fn approx_amplitude_for_period<A, B, F>(
    make: &F,
    template: &Step,
    t_d: f64,
    (lo, hi): (f64, f64),
    o: &Options,
) -> Result<Step, LateralError>
where
    A: ReducedModel<2>,
    B: ReducedModel<2>,
    F: Fn(&Step) -> (A, B),
{
    amplitude_of(
        |p| approx_rocking_period(make, template, p, o),
        t_d,
        (lo, hi),
    )
}
