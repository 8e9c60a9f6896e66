//! The sagittal PDAC controller (paper Secs. 2.2-2.3 and 3.1.2-3.1.5), generic over an emitted
//! [`ReducedModel`], `no_std` and allocation-free.
//!
//! - [`desired_joint_velocities`]: θ̇ᵢᵈ of Eqs. (13)-(16), (33)-(35);
//! - [`constant_after_impact`]: the PDAC constant after a foot contact, Eqs. (38)-(40);
//! - [`period`]: the foot-contact period, Eqs. (43) and (49);
//! - [`constant_for_period`]: Eq. (44) solved exactly for C; [`taylor_constant_for_period`] the
//!   second-order (Taylor) approximation, for comparison;
//! - [`periodicity_residual`], [`periodic_constant`]: Eq. (45);
//! - [`design_gait`]: Eqs. (44) and (45) together, C_s^d(Tᵈ, λᵈ) of Eq. (46) and the trunk lean γ;
//! - [`stabilising_step`]: the step-length stabilisation, Eqs. (47)-(48).
//!
//! # How the equations are read
//!
//! D is the emitted one, D(0) = 0 (docs/DERIVATION.md); the paper's D_s of Eq. (29) differs by a
//! constant, so C here differs from the paper's C_s by the opposite constant. Eqs. (44), (45) and
//! (47) hold for either choice (only D + C and differences of D enter them).
//!
//! - **Eq. (43).** Level ground: the step starts at θ⁺ = −θ̂ and ends at θ⁻ = +θ̂ with
//!   θ̂ = asin(λᵈ/(2 l₁)) (the paper prints ᵢθ̂⁺ = ᵢ₊₁θ̂⁻ = asin(…), the magnitudes).
//!   T(C) = ∫_{−θ̂}^{θ̂} M(θ)/√(2(D(θ) + C)) dθ.
//! - **Eq. (44), T(C) = Tᵈ.** T is defined for C ≥ C_min = max_{[−θ̂, θ̂]} (−D) (below it the
//!   robot cannot pass θ* = argmin D: it falls back). On (C_min, ∞) T strictly decreases in C
//!   (each 1/√(2(D + C)) does), T → 0 as C → ∞, and as C ↓ C_min either T → ∞ (θ* inside the
//!   step: the separatrix, D + C gets a double zero, T diverges logarithmically) or T → T(C_min)
//!   finite (θ* at an end: a turning point there). So Eq. (44) has exactly one root when Tᵈ is
//!   below that limit; it is found by Brent's method in x = ln(C − C_min), where T is close to
//!   linear near the separatrix.
//! - **Eq. (45), ᵢθ̇⁺ = ᵢ₊₁θ̇⁺.** With θ̇⁻ = F(θ̂; C) at the end of the step and θ̇⁺ = H θ̇⁻
//!   (Eq. 39, H the model's gain at θ⁻ = θ̂), the constant after the impact,
//!   C⁺ = ½(M(−θ̂) H θ̇⁻)² − D(−θ̂) (Eq. 40), must equal C: the next step is the same step.
//!   C⁺ is affine in C: C⁺ = α(D(θ̂) + C) − D(−θ̂) with α = (H M(−θ̂)/M(θ̂))², so for a given
//!   model Eq. (45) alone fixes C = (αD(θ̂) − D(−θ̂))/(1 − α) ([`periodic_constant`]); a gait
//!   exists only when that C is above C_min.
//! - **Eqs. (44) + (45), Eq. (46).** Two equations; C and a model parameter (the trunk lean γ,
//!   which changes M, D and H) are the unknowns. [`design_gait`] nests: for each γ, C(γ) solves
//!   Eq. (44) exactly; γ is the root of the Eq. (45) residual C⁺(C(γ)) − C(γ) in a bracket.
//!   The paper solves "by two dimensional approximation"; [`taylor_period`] reads that as the
//!   second-order expansion about θ = 0: M ≈ M(0), D ≈ D₁θ + ½D₂θ² (D₁ = M(0)G(0),
//!   D₂ = M′(0)G(0) + M(0)G′(0)), whose period has the closed form
//!   T = M(0)/√D₂ · [asinh(√D₂(θ + p)/√q)]_{−θ̂}^{θ̂}, p = D₁/D₂, q = 2C − D₁²/D₂.
//! - **Eqs. (47)-(48).** After the impact that started the current step, its constant ᵢC is
//!   known. The step ends at θ⁻ = θ (to be chosen) with θ̇⁻² = 2(D(θ) + ᵢC)/M(θ)²; the next step
//!   starts at θ⁺ = −θ (level ground, mirror) with θ̇⁺ = H(θ)θ̇⁻, and should have the constant
//!   Cᵈ, i.e. θ̇⁺² = 2(Cᵈ + D(−θ))/M(−θ)². Eq. (47) is the equality of the two θ̇⁺²/2:
//!   (Cᵈ + D(−θ))/M(−θ)² = H(θ)² (D(θ) + ᵢC)/M(θ)². [`stabilising_step`] solves it for θ on
//!   [θ_min, θ_max], θ_max = min(RANGE.1, −RANGE.0): secant steps from the nominal step and
//!   Brent's method on the tight bracket they give when the root is within a grid interval of
//!   it (the walk's case), else a grid scan for sign changes and Brent's method on the bracket
//!   nearest the nominal step; it reports a clamped step when no θ in the range makes the
//!   constant Cᵈ. More energy (ᵢC > Cᵈ) asks for a longer step: the impact
//!   loses more, and the next step starts lower on the far side of the pendulum.

use crate::math::Readable;
use crate::model::ReducedModel;
use crate::quadrature::{
    GL10_NODES, GL10_WEIGHTS, GL20_NODES, GL20_WEIGHTS, GL40_NODES, GL40_WEIGHTS, QuadError,
    integrate_endpoint_singular_from,
};
use crate::roots::{RootError, brent, brent_with, minimise};

/// The relative tolerance of the period quadrature's panel test (a panel is accepted when its
/// halves agree with it to this, see [`crate::quadrature::adaptive_gauss_legendre`]; the
/// accepted halves are far more accurate than that: against an independent adaptive
/// Gauss–Kronrod oracle the periods of the reference robot agree to 10⁻¹² relative on the plain
/// model, `sim/tests/controller_accuracy.rs`).
pub const PERIOD_REL_TOL: f64 = 1e-11;

/// [`period`] takes D(θ) + C as the difference D(θ) − D(θ*) + (C − C_min) when C − C_min is at
/// least `DIRECT` × (1 + |D(θ*)| + |D(a)| + |D(b)|), and as the integral of M·G from θ*
/// otherwise. The difference's rounding error is a few 10⁻¹³ of 1 + |D| at most for the
/// shipped robots (measured against the integral), so its relative error is then below
/// ~3·10⁻¹¹, and the period's half that.
const DIRECT: f64 = 1e-2;

/// Why a sagittal computation failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SagittalError {
    /// The interval is empty or reversed, or an argument is not finite or out of its domain.
    BadArgument,
    /// D + C < 0 inside the interval: with this constant the robot cannot reach the end.
    Unreachable {
        /// Where D is least (θ*).
        theta: f64,
        /// The least constant that gets over θ*: C_min = −D(θ*).
        c_min: f64,
    },
    /// C is on the separatrix (C = C_min with θ* inside the interval): the period is infinite.
    Separatrix {
        /// θ*.
        theta: f64,
    },
    /// The requested period is longer than any constant gives (θ* at an end of the step, where
    /// T(C_min) is finite), or beyond the resolution of C near the separatrix.
    PeriodTooLong {
        /// The longest period found.
        t_max: f64,
    },
    /// The requested period is shorter than any representable constant gives.
    PeriodTooShort,
    /// The step length exceeds 2 l₁ (Eq. 43 has no step angle).
    StepTooLong,
    /// The quadrature failed.
    Quadrature(QuadError),
    /// A root find failed.
    Root(RootError),
    /// Eq. (45) alone has no solution (α = 1: a lossless impact).
    Lossless,
    /// The computation spent its budget of model evaluations (M, G and D together) before it
    /// finished ([`PERIOD_EVALUATIONS`], [`CONSTANT_FOR_PERIOD_EVALUATIONS`], or the caller's,
    /// [`constant_for_period_within`]): a bound on the time, whatever the model's numbers.
    Budget {
        /// The budget that ran out.
        evaluations: usize,
    },
}

impl core::fmt::Display for SagittalError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SagittalError::BadArgument => {
                f.write_str("an argument is empty, reversed, not finite or out of its domain")
            }
            SagittalError::Unreachable { theta, c_min } => write!(
                f,
                "the robot cannot get over theta = {} rad with this PDAC constant (it needs at least {})",
                Readable(*theta),
                Readable(*c_min)
            ),
            SagittalError::Separatrix { theta } => write!(
                f,
                "the constant is on the separatrix (the robot comes to rest at theta = {} rad): the period is infinite",
                Readable(*theta)
            ),
            SagittalError::PeriodTooLong { t_max } => write!(
                f,
                "the period is longer than any gait of this step has (at most {} s)",
                Readable(*t_max)
            ),
            SagittalError::PeriodTooShort => {
                f.write_str("the period is shorter than any gait of this step has")
            }
            SagittalError::StepTooLong => f.write_str("the step is longer than the legs reach"),
            SagittalError::Quadrature(e) => write!(f, "the period's quadrature failed: {e}"),
            SagittalError::Root(e) => write!(f, "a root search failed: {e}"),
            SagittalError::Lossless => {
                f.write_str("the impact loses no energy, so Eq. 45 has no solution")
            }
            SagittalError::Budget { evaluations } => write!(
                f,
                "the period's computation did not finish within its budget of {evaluations} \
                 evaluations of the model (its numbers are far from any walking robot's?)"
            ),
        }
    }
}

impl core::error::Error for SagittalError {}

impl From<QuadError> for SagittalError {
    fn from(e: QuadError) -> Self {
        SagittalError::Quadrature(e)
    }
}
impl From<RootError> for SagittalError {
    fn from(e: RootError) -> Self {
        SagittalError::Root(e)
    }
}

/// Desired joint velocities, Eqs. (13)-(16) (sagittal instance Eqs. 33-35):
/// θ̇ᵢᵈ = fᵢ′(θᵢ′) F(θᵢ′) + kᵢ(fᵢ(θ) − θᵢ) with θᵢ′ = fᵢ⁻¹(θᵢ) for the active joints (Eq. 15),
/// θ̇ᵈ = f′ F(f⁻¹(θ_passive)) for the passive joint `passive` (Eq. 14, where f₁′ = 1), and
/// θ̇ᵢᵈ = kᵢ(fᵢ(θ) − θᵢ) for joints held constant (fᵢ′(θ) = 0, where fᵢ⁻¹ does not exist), and
/// θ̇ᵢᵈ = fᵢ′(θ) F(θ) + kᵢ(fᵢ(θ) − θᵢ) for an active joint whose fᵢ is not monotone on the range
/// (fᵢ⁻¹ does not exist either: the measured θ stands in for θᵢ′).
/// `joints` are the measured angles, `theta` the measured θ (from θ₁ and the ground slope),
/// `c` the PDAC constant. `None` where a joint's fᵢ⁻¹(θᵢ) is outside the phase's range or F is
/// undefined there (D + C < 0), or where an input or an output is not finite.
pub fn desired_joint_velocities<R: ReducedModel<N>, const N: usize>(
    model: &R,
    c: f64,
    passive: usize,
    joints: &[f64; N],
    theta: f64,
    gains: &[f64; N],
) -> Option<[f64; N]> {
    let inputs_finite = theta.is_finite()
        && c.is_finite()
        && joints.iter().chain(gains.iter()).all(|v| v.is_finite());
    if !inputs_finite {
        return None;
    }
    let q = model.q(theta);
    let dq = model.dq_dtheta(theta);
    let mut out = [0.0; N];
    for i in 0..N {
        let connection = gains[i] * (q[i] - joints[i]);
        if dq[i] == 0.0 {
            out[i] = connection;
            continue;
        }
        let v = if i != passive && !model.monotone(i) {
            dq[i] * model.f(theta, c)?
        } else {
            let ti = model.theta_of(i, joints[i])?;
            model.dq_dtheta(ti)[i] * model.f(ti, c)?
        };
        out[i] = if i == passive { v } else { v + connection };
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// The PDAC constant after a foot contact, Eqs. (38)-(40): θ̇⁺ = H θ̇⁻ (Eq. 39) and
/// C⁺ = ½(M(θ⁺) H θ̇⁻)² − D(θ⁺) (Eq. 40). `gain` is H (e.g. the paper's H_s of Eq. 38).
/// `None` if an input or the result is not finite.
pub fn constant_after_impact<R: ReducedModel<N>, const N: usize>(
    model: &R,
    theta_plus: f64,
    gain: f64,
    theta_dot_minus: f64,
) -> Option<f64> {
    let c = model.pdac_constant(theta_plus, gain * theta_dot_minus);
    c.is_finite().then_some(c)
}

/// The step angle of a step length, Eq. (43): θ̂ = asin(λ/(2 l₁)). `None` unless
/// 0 ≤ λ ≤ 2 l₁.
pub fn step_angle(lambda: f64, l1: f64) -> Option<f64> {
    let s = lambda / (2.0 * l1);
    if (0.0..=1.0).contains(&s) {
        Some(libm::asin(s))
    } else {
        None
    }
}

/// The separatrix of the step [a, b] (Eq. 44's lower limit): (θ*, C_min) with θ* = argmin D on
/// [a, b] and C_min = −D(θ*), the least constant with which the robot gets from a to b.
pub fn separatrix<R: ReducedModel<N>, const N: usize>(model: &R, a: f64, b: f64) -> (f64, f64) {
    let (t, d) = minimise(|t| model.d(t), a, b);
    (t, -d)
}

fn interior(t: f64, a: f64, b: f64) -> bool {
    let margin = 1e-9 * (b - a);
    t > a + margin && t < b - margin
}

/// The foot-contact period, Eqs. (43) and (49): T = ∫ₐᵇ dθ/F(θ) = ∫ₐᵇ M/√(2(D + C)) dθ from
/// θ⁺ = a to θ⁻ = b. Split at θ* = argmin D when it is inside, and each piece integrated by
/// [`integrate_endpoint_singular_from`] (turning points at the ends, the near-separatrix peak at θ*).
/// When D + C is bounded away from 0 on the whole step (C − C_min at least `DIRECT` of the
/// scale of D: a walk's steps), first the 40-point Gauss–Legendre rule over [a, b], accepted
/// when the 20-point rule agrees with it (`fixed_period`): 60 evaluations of M and D.
/// Errors: [`SagittalError::Unreachable`] when D + C < 0 somewhere in [a, b],
/// [`SagittalError::Separatrix`] when C = C_min with θ* inside (the period is infinite).
/// Within 10⁻¹² (relative) above a turning point at an end, the adaptive rule no longer sees the
/// end's dip of √(2(C − C_min))/(M·G): T is then that much long (2·10⁻⁷ of it at 10⁻¹³).
/// At most [`PERIOD_EVALUATIONS`] evaluations of the model: [`SagittalError::Budget`] beyond.
pub fn period<R: ReducedModel<N>, const N: usize>(
    model: &R,
    c: f64,
    a: f64,
    b: f64,
) -> Result<f64, SagittalError> {
    period_within(model, c, a, b, &mut PERIOD_EVALUATIONS.clone())
}

/// The most evaluations of M, G and D that one [`period`] makes. A walk's period takes 60 (the
/// fixed rule); near a separatrix or a turning point the adaptive quadrature takes up to some
/// 10⁴ (the shipped robots, 10⁻¹⁵ above the separatrix). The quadrature's own panel limit
/// would allow 10⁷, minutes on a robot interpreted from its tapes.
pub const PERIOD_EVALUATIONS: usize = 1_000_000;

/// The most evaluations of M, G and D that one [`constant_for_period`] makes (its periods
/// together). The shipped robots need up to 2·10⁵ (a period out of reach, every constant down
/// to 10⁻¹⁵ above the separatrix tried).
pub const CONSTANT_FOR_PERIOD_EVALUATIONS: usize = 4_000_000;

/// [`period`] within a budget of model evaluations shared with the caller's other work:
/// `budget` is what is left, and is decreased by what this call evaluates; when it runs out,
/// [`SagittalError::Budget`].
pub fn period_within<R: ReducedModel<N>, const N: usize>(
    model: &R,
    c: f64,
    a: f64,
    b: f64,
    budget: &mut usize,
) -> Result<f64, SagittalError> {
    metered(model, budget, |m| period_of(m, c, a, b))
}

/// A model that counts its evaluations of M, G and D against a budget and answers NaN once it
/// is spent (every computation here fails on a NaN, at once: none loops on one).
struct Metered<'a, R> {
    model: &'a R,
    left: core::cell::Cell<usize>,
    ran_out: core::cell::Cell<bool>,
}

impl<R> Metered<'_, R> {
    fn take(&self) -> bool {
        match self.left.get() {
            0 => {
                self.ran_out.set(true);
                false
            }
            n => {
                self.left.set(n - 1);
                true
            }
        }
    }
}

impl<R: ReducedModel<N>, const N: usize> ReducedModel<N> for Metered<'_, R> {
    fn range(&self) -> (f64, f64) {
        self.model.range()
    }
    fn m(&self, theta: f64) -> f64 {
        if self.take() {
            self.model.m(theta)
        } else {
            f64::NAN
        }
    }
    fn g(&self, theta: f64) -> f64 {
        if self.take() {
            self.model.g(theta)
        } else {
            f64::NAN
        }
    }
    fn d(&self, theta: f64) -> f64 {
        if self.take() {
            self.model.d(theta)
        } else {
            f64::NAN
        }
    }
    fn q(&self, theta: f64) -> [f64; N] {
        self.model.q(theta)
    }
    fn dq_dtheta(&self, theta: f64) -> [f64; N] {
        self.model.dq_dtheta(theta)
    }
    fn d2q_dtheta2(&self, theta: f64) -> [f64; N] {
        self.model.d2q_dtheta2(theta)
    }
    fn monotone(&self, j: usize) -> bool {
        self.model.monotone(j)
    }
}

/// Runs `f` on `model` metered by `budget` (decreased by what `f` evaluates).
fn metered<R: ReducedModel<N>, const N: usize, T>(
    model: &R,
    budget: &mut usize,
    f: impl FnOnce(&Metered<'_, R>) -> Result<T, SagittalError>,
) -> Result<T, SagittalError> {
    let start = *budget;
    let m = Metered {
        model,
        left: core::cell::Cell::new(start),
        ran_out: core::cell::Cell::new(false),
    };
    let r = f(&m);
    *budget = m.left.get();
    if m.ran_out.get() {
        return Err(SagittalError::Budget { evaluations: start });
    }
    r
}

/// [`period`] without a budget of its own (the caller's model is metered).
fn period_of<R: ReducedModel<N>, const N: usize>(
    model: &R,
    c: f64,
    a: f64,
    b: f64,
) -> Result<f64, SagittalError> {
    if !(a.is_finite() && b.is_finite() && c.is_finite()) || a > b {
        return Err(SagittalError::BadArgument);
    }
    if a == b {
        return Ok(0.0);
    }
    let (ts, c_min) = separatrix_refined(model, a, b);
    // C_min is known to D's rounding (~10⁻¹³ of 1 + |D| for the shipped robots): a C within
    // 10⁻¹² of it is on the separatrix (or the turning point), e.g. [`separatrix`]'s C_min,
    // which takes the least of its noisy samples of D where this takes D at the root of G.
    let tol = 1e-12 * (1.0 + c.abs() + c_min.abs());
    let gap = c - c_min;
    if gap < -tol {
        return Err(SagittalError::Unreachable { theta: ts, c_min });
    }
    let inside = interior(ts, a, b);
    if inside && gap <= tol {
        return Err(SagittalError::Separatrix { theta: ts });
    }
    let gap = gap.max(0.0);
    // D(θ) + C = (C − C_min) + ∫_{θ*}^{θ} M·G (Eq. 9, D′ = M·G): near θ* the difference D(θ) −
    // D(θ*) would be rounding noise of D's large terms, the integral of M·G is accurate there.
    // When C − C_min (the least D + C on the step) is large against that noise (in a walk:
    // C − C_min ≈ 1.7) the difference is used as it is, one D instead of ten M·G (see
    // [`DIRECT`]); the choice is made for the whole step, so that the integrand stays smooth.
    let d_star = model.d(ts);
    let direct = gap >= DIRECT * (1.0 + d_star.abs() + model.d(a).abs() + model.d(b).abs());
    if direct && let Some(t) = fixed_period(model, gap, d_star, a, b) {
        return Ok(t);
    }
    // `from` is θ − θ* (exact when θ* is an end of the piece: the offset of the substitution,
    // not the difference of a rounded θ and θ*, whose noise near a turning point at an end would
    // be the whole of D + C there).
    let integrand = |t: f64, from: f64| {
        let dd = if direct {
            model.d(t) - d_star
        } else {
            mg_integral(model, ts, from)
        };
        let e = 2.0 * (gap + dd);
        let m = model.m(t);
        if m.is_nan() || m <= 0.0 {
            None
        } else if e > 0.0 {
            Some(m / crate::math::sqrt(e))
        } else if e > -2.0 * tol {
            // On a turning point (an end, where the substitution's sin u keeps the true
            // integrand finite), rounded to the wrong side: the node's weight is negligible.
            Some(0.0)
        } else {
            None
        }
    };
    let q =
        |lo: f64, hi: f64| integrate_endpoint_singular_from(integrand, lo, hi, ts, PERIOD_REL_TOL);
    let t = if inside {
        q(a, ts)? + q(ts, b)?
    } else {
        q(a, b)?
    };
    Ok(t)
}

/// ∫ M·G over [x, x + width] by the 10-point Gauss–Legendre rule, with the width exact (not
/// recovered from rounded end points): D(x + width) − D(x), accurate where the difference of D
/// is rounding noise.
fn mg_integral<R: ReducedModel<N>, const N: usize>(model: &R, x: f64, width: f64) -> f64 {
    let h = 0.5 * width;
    let c = x + h;
    let mut s = 0.0;
    for k in 0..5 {
        let d = h * GL10_NODES[k];
        s += GL10_WEIGHTS[k] * (model.m(c - d) * model.g(c - d) + model.m(c + d) * model.g(c + d));
    }
    s * h
}

/// [`separatrix`] with θ* refined as the root of G (D′ = M·G = 0) when it is inside: the
/// 64-interval grid's least D, then Brent's method on G between its grid neighbours when G
/// changes sign there (a minimum of D inside; M > 0), without [`separatrix`]'s golden-section
/// search, which the root of G replaces. Otherwise (the least D at an end, or no sign change)
/// [`separatrix`] and the root of G near its minimum, as before.
fn separatrix_refined<R: ReducedModel<N>, const N: usize>(model: &R, a: f64, b: f64) -> (f64, f64) {
    const K: usize = 64;
    let h = (b - a) / K as f64;
    let at = |i: usize| if i == K { b } else { a + h * i as f64 };
    let (mut best_i, mut best) = (0, model.d(a));
    for i in 1..=K {
        let v = model.d(at(i));
        if v < best {
            best = v;
            best_i = i;
        }
    }
    if best_i > 0 && best_i < K {
        let (lo, hi) = (at(best_i - 1), at(best_i + 1));
        let (glo, ghi) = (model.g(lo), model.g(hi));
        if glo < 0.0 && ghi > 0.0 {
            let mut g = |s: f64| Some(model.g(s));
            if let Ok(r) = brent_with(&mut g, lo, hi, glo, ghi, 1e-16) {
                let dr = model.d(r);
                if dr <= best + 1e-15 * (1.0 + best.abs()) && interior(r, a, b) {
                    return (r, -dr);
                }
            }
        }
    }
    let (t, c_min) = separatrix(model, a, b);
    if !interior(t, a, b) {
        return (t, c_min);
    }
    let (lo, hi) = ((t - h).max(a), (t + h).min(b));
    match brent(|s| Some(model.g(s)), lo, hi, 1e-16) {
        Ok(r) if model.d(r) <= -c_min + 1e-15 * (1.0 + c_min.abs()) => (r, -model.d(r)),
        _ => (t, c_min),
    }
}

/// The relative agreement of the 20- and 40-point rules that [`fixed_period`] accepts.
const FIXED_CHECK: f64 = 1e-8;

/// Eq. (49) on [a, b] by the 40-point Gauss–Legendre rule in θ itself, when D + C is bounded
/// away from 0 on the whole step (no turning point, far from the separatrix: the integrand is
/// analytic on [a, b], its nearest singularities the complex zeros of D + C near θ*), checked
/// against the 20-point rule: accepted when they agree to [`FIXED_CHECK`] (the 40-point rule's
/// error, about the square of the 20-point one's, is then ~10⁻¹⁵; over the reference robot's
/// steps the periods agree with an independent Gauss–Kronrod oracle to 10⁻¹² relative,
/// `sim/tests/controller_accuracy.rs`). `None` otherwise: the
/// caller integrates adaptively. D + C = (C − C_min) + D(θ) − D(θ*) as in [`period`].
fn fixed_period<R: ReducedModel<N>, const N: usize>(
    model: &R,
    gap: f64,
    d_star: f64,
    a: f64,
    b: f64,
) -> Option<f64> {
    let f = |t: f64| {
        let e = 2.0 * (gap + (model.d(t) - d_star));
        let m = model.m(t);
        (e > 0.0 && m > 0.0).then(|| m / crate::math::sqrt(e))
    };
    let t40 = crate::quadrature::gauss_legendre_fixed(&f, a, b, &GL40_NODES, &GL40_WEIGHTS)?;
    let t20 = crate::quadrature::gauss_legendre_fixed(&f, a, b, &GL20_NODES, &GL20_WEIGHTS)?;
    ((t40 - t20).abs() <= FIXED_CHECK * t40.abs() && t40.is_finite()).then_some(t40)
}

/// Solves T(C) = t_d for C > c_min, T decreasing, by Brent's method in x = ln(C − c_min).
/// `t_at_c_min`: T(c_min) when it is finite (θ* at an end of the step: a turning point), the
/// supremum of T; a longer t_d is [`SagittalError::PeriodTooLong`] with it, at once.
fn solve_for_period<T: FnMut(f64) -> Result<f64, SagittalError>>(
    mut period_of: T,
    c_min: f64,
    t_d: f64,
    t_at_c_min: Option<f64>,
) -> Result<f64, SagittalError> {
    if !(t_d > 0.0 && t_d.is_finite() && c_min.is_finite()) {
        return Err(SagittalError::BadArgument);
    }
    if let Some(t_max) = t_at_c_min
        && t_d >= t_max
    {
        return Err(SagittalError::PeriodTooLong { t_max });
    }
    let scale = c_min.abs().max(1.0);
    // The period itself, not T − t_d, is kept for the errors: t_d + (T − t_d) is 0 when t_d is
    // 10³⁰⁰.
    let mut t_of = |x: f64| period_of(c_min + libm::exp(x));
    // Upper end: T < t_d.
    let mut hi = libm::log(scale);
    let mut t_hi = t_of(hi)?;
    while t_hi > t_d {
        hi += 2.0;
        if hi > 700.0 {
            return Err(SagittalError::PeriodTooShort);
        }
        t_hi = t_of(hi)?;
    }
    // Lower end: T > t_d (the separatrix's divergence, or the turning point's limit).
    let floor = libm::log(1e-15 * scale);
    let mut lo = hi - 2.0;
    let mut t_lo = match t_of(lo) {
        Ok(v) => v,
        Err(_) => return Err(SagittalError::PeriodTooLong { t_max: t_hi }),
    };
    while t_lo < t_d {
        let t_max = t_lo;
        lo -= 2.0;
        if lo < floor {
            return Err(SagittalError::PeriodTooLong { t_max });
        }
        t_lo = match t_of(lo) {
            Ok(v) => v,
            // On the separatrix to rounding: no longer period is resolved.
            Err(_) => return Err(SagittalError::PeriodTooLong { t_max }),
        };
    }
    let mut err = None;
    let x = brent(
        |x| match t_of(x) {
            Ok(v) => Some(v - t_d),
            Err(e) => {
                err = Some(e);
                None
            }
        },
        lo,
        hi,
        1e-13,
    );
    match (x, err) {
        (Ok(x), _) => Ok(c_min + libm::exp(x)),
        (Err(_), Some(e)) => Err(e),
        (Err(e), None) => Err(e.into()),
    }
}

/// Eq. (44) solved exactly: the PDAC constant C with T(C) = ∫ₐᵇ dθ/F(θ; C) = t_d (Eq. 43),
/// a = θ⁺, b = θ⁻ (level ground: a = −θ̂, b = θ̂). Unique on (C_min, ∞), see the module doc.
/// When θ* is an end of the step (a turning point, not a separatrix), T(C_min) is finite and
/// the longest period there is: a longer t_d is [`SagittalError::PeriodTooLong`] with it.
/// At most [`CONSTANT_FOR_PERIOD_EVALUATIONS`] evaluations of the model:
/// [`SagittalError::Budget`] beyond.
pub fn constant_for_period<R: ReducedModel<N>, const N: usize>(
    model: &R,
    a: f64,
    b: f64,
    t_d: f64,
) -> Result<f64, SagittalError> {
    constant_for_period_within(
        model,
        a,
        b,
        t_d,
        &mut CONSTANT_FOR_PERIOD_EVALUATIONS.clone(),
    )
}

/// [`constant_for_period`] within a budget of model evaluations shared with the caller's other
/// work (a gait design solves Eq. 44 at a hundred values of its parameter): `budget` is what is
/// left, decreased by what this call evaluates; when it runs out, [`SagittalError::Budget`].
pub fn constant_for_period_within<R: ReducedModel<N>, const N: usize>(
    model: &R,
    a: f64,
    b: f64,
    t_d: f64,
    budget: &mut usize,
) -> Result<f64, SagittalError> {
    if a.is_nan() || b.is_nan() || a >= b {
        return Err(SagittalError::BadArgument);
    }
    metered(model, budget, |model| {
        let (ts, c_min) = separatrix_refined(model, a, b);
        // θ* at an end: T(C_min) is finite when D′ = M·G is not 0 there (a simple zero of
        // D + C, which the substitution integrates in some 10³ evaluations); when it is (or θ*
        // is within 10⁻⁹ of the step from an end), T(C_min) diverges and the quadrature would
        // spend its panels on it: a tenth of a period's budget, then the scan.
        let t_at_c_min = if interior(ts, a, b) {
            None
        } else {
            period_within(model, c_min, a, b, &mut (PERIOD_EVALUATIONS / 10))
                .ok()
                .filter(|t| t.is_finite())
        };
        solve_for_period(|c| period_of(model, c, a, b), c_min, t_d, t_at_c_min)
    })
}

/// The second-order expansion of the target dynamics about θ = 0 used by the paper's "two
/// dimensional approximation" (Sec. 3.1.4): M ≈ m0, D ≈ d1 θ + ½ d2 θ².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaylorModel {
    /// M(0).
    pub m0: f64,
    /// D′(0) = M(0)G(0) (Eq. 9).
    pub d1: f64,
    /// D″(0) = M′(0)G(0) + M(0)G′(0).
    pub d2: f64,
}

impl TaylorModel {
    /// The expansion of a reduced model at θ = 0 (M′ and G′ by central differences).
    pub fn of<R: ReducedModel<N>, const N: usize>(model: &R) -> Self {
        let h = 1e-5;
        let (m0, g0) = (model.m(0.0), model.g(0.0));
        let dm = (model.m(h) - model.m(-h)) / (2.0 * h);
        let dg = (model.g(h) - model.g(-h)) / (2.0 * h);
        TaylorModel {
            m0,
            d1: m0 * g0,
            d2: dm * g0 + m0 * dg,
        }
    }
    /// The separatrix constant of the expansion, d1²/(2 d2) (D + C has a double zero).
    pub fn c_min(&self) -> f64 {
        self.d1 * self.d1 / (2.0 * self.d2)
    }
}

/// The period of Eq. (43) for the expansion [`TaylorModel`], in closed form:
/// T = m0/√d2 · [asinh(√d2 (θ + p)/√q)]ₐᵇ with p = d1/d2, q = 2C − d1²/d2. `None` unless
/// d2 > 0 and q > 0 (above the expansion's separatrix).
pub fn taylor_period(t: &TaylorModel, c: f64, a: f64, b: f64) -> Option<f64> {
    if t.d2.is_nan() || t.d2 <= 0.0 {
        return None;
    }
    let p = t.d1 / t.d2;
    let q = 2.0 * c - t.d1 * p;
    if q.is_nan() || q <= 0.0 {
        return None;
    }
    let s = crate::math::sqrt(t.d2 / q);
    let r = t.m0 / crate::math::sqrt(t.d2) * (libm::asinh(s * (b + p)) - libm::asinh(s * (a + p)));
    Some(r)
}

/// Eq. (44) solved with the paper's approximation ([`taylor_period`]) instead of the exact
/// period: for comparison with [`constant_for_period`].
pub fn taylor_constant_for_period<R: ReducedModel<N>, const N: usize>(
    model: &R,
    a: f64,
    b: f64,
    t_d: f64,
) -> Result<f64, SagittalError> {
    let t = TaylorModel::of(model);
    if t.d2.is_nan() || t.d2 <= 0.0 || a.is_nan() || b.is_nan() || a >= b {
        return Err(SagittalError::BadArgument);
    }
    solve_for_period(
        |c| taylor_period(&t, c, a, b).ok_or(SagittalError::BadArgument),
        t.c_min(),
        t_d,
        None,
    )
}

/// The residual of Eq. (45) for the level-ground step [−θ̂, θ̂]: C⁺ − C, with
/// C⁺ = ½(M(−θ̂) H F(θ̂; C))² − D(−θ̂) (Eqs. 39-40). Zero when the step repeats itself.
/// `None` where F(θ̂; C) is undefined.
pub fn periodicity_residual<R: ReducedModel<N>, const N: usize>(
    model: &R,
    theta_hat: f64,
    gain: f64,
    c: f64,
) -> Option<f64> {
    periodicity_residual_at(model, theta_hat, -theta_hat, gain, c)
}

/// [`periodicity_residual`] for the step [θ⁺, θ⁻] of any relabelling: C⁺ − C with
/// C⁺ = ½(M(θ⁺) H F(θ⁻; C))² − D(θ⁺).
pub fn periodicity_residual_at<R: ReducedModel<N>, const N: usize>(
    model: &R,
    theta_minus: f64,
    theta_plus: f64,
    gain: f64,
    c: f64,
) -> Option<f64> {
    let v = model.f(theta_minus, c)?;
    Some(constant_after_impact(model, theta_plus, gain, v)? - c)
}

/// Eq. (45) alone solved for C (it is affine in C): C = (αD(θ̂) − D(−θ̂))/(1 − α),
/// α = (H M(−θ̂)/M(θ̂))². A gait with step θ̂ exists when this C is above the separatrix
/// ([`separatrix`] on [−θ̂, θ̂]); its period is then [`period`].
pub fn periodic_constant<R: ReducedModel<N>, const N: usize>(
    model: &R,
    theta_hat: f64,
    gain: f64,
) -> Result<f64, SagittalError> {
    periodic_constant_at(model, theta_hat, -theta_hat, gain)
}

/// [`periodic_constant`] for the step [θ⁺, θ⁻] of any relabelling:
/// C = (αD(θ⁻) − D(θ⁺))/(1 − α), α = (H M(θ⁺)/M(θ⁻))².
pub fn periodic_constant_at<R: ReducedModel<N>, const N: usize>(
    model: &R,
    theta_minus: f64,
    theta_plus: f64,
    gain: f64,
) -> Result<f64, SagittalError> {
    if !(gain.is_finite() && theta_minus.is_finite() && theta_plus.is_finite()) {
        return Err(SagittalError::BadArgument);
    }
    let r = gain * model.m(theta_plus) / model.m(theta_minus);
    let alpha = r * r;
    if !(alpha.is_finite()) || (1.0 - alpha).abs() < 1e-15 {
        return Err(SagittalError::Lossless);
    }
    Ok((alpha * model.d(theta_minus) - model.d(theta_plus)) / (1.0 - alpha))
}

/// A gait designed by [`design_gait`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitDesign {
    /// The model parameter that makes the gait periodic (the trunk lean γ).
    pub gamma: f64,
    /// The desired PDAC constant C_s^d(Tᵈ, λᵈ) (Eq. 46), in the D(0) = 0 convention.
    pub c: f64,
    /// The step angle θ̂ (Eq. 43).
    pub theta_hat: f64,
    /// The impact gain H at θ̂ with that γ.
    pub gain: f64,
}

/// Gait design, Eqs. (43)-(46): for the command (Tᵈ, λᵈ) and l₁, find γ in [γ_lo, γ_hi] and
/// C_s^d such that T(C) = Tᵈ (Eq. 44) and the step repeats itself (Eq. 45). `model_for(γ, θ̂)`
/// returns the reduced model with parameter γ and its impact gain H at θ⁻ = θ̂. Nested: C(γ)
/// from [`constant_for_period`], then Brent's method over γ on [`periodicity_residual`] at C(γ).
pub fn design_gait<R, const N: usize, F>(
    mut model_for: F,
    t_d: f64,
    lambda: f64,
    l1: f64,
    gamma_lo: f64,
    gamma_hi: f64,
) -> Result<GaitDesign, SagittalError>
where
    R: ReducedModel<N>,
    F: FnMut(f64, f64) -> (R, f64),
{
    let theta_hat = step_angle(lambda, l1).ok_or(SagittalError::StepTooLong)?;
    let mut eq45 = |gamma: f64| -> Result<(f64, f64, f64), SagittalError> {
        let (m, h) = model_for(gamma, theta_hat);
        let c = constant_for_period(&m, -theta_hat, theta_hat, t_d)?;
        let r = periodicity_residual(&m, theta_hat, h, c).ok_or(SagittalError::Unreachable {
            theta: theta_hat,
            c_min: c,
        })?;
        Ok((r, c, h))
    };
    let mut err = None;
    let gamma = brent(
        |g| match eq45(g) {
            Ok((r, _, _)) => Some(r),
            Err(e) => {
                err = Some(e);
                None
            }
        },
        gamma_lo,
        gamma_hi,
        1e-13,
    );
    let gamma = match (gamma, err) {
        (Ok(g), _) => g,
        (Err(_), Some(e)) => return Err(e),
        (Err(e), None) => return Err(e.into()),
    };
    let (_, c, gain) = eq45(gamma)?;
    Ok(GaitDesign {
        gamma,
        c,
        theta_hat,
        gain,
    })
}

/// Why [`stabilising_step`] clamped the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clamp {
    /// Even the longest reachable step leaves more than Cᵈ after the impact.
    TooMuchEnergy,
    /// Even the shortest step leaves less than Cᵈ after the impact.
    TooLittleEnergy,
}

/// The step chosen by [`stabilising_step`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepChoice {
    /// θ⁻ = θ solves Eq. (47) exactly.
    Exact(f64),
    /// No θ in the range solves Eq. (47); θ is the nearest end of the reachable range.
    Clamped {
        /// The step angle to use.
        theta: f64,
        /// Which way Eq. (47) is out of reach.
        why: Clamp,
    },
}

impl StepChoice {
    /// The step angle, exact or clamped.
    pub fn theta(&self) -> f64 {
        match *self {
            StepChoice::Exact(t) | StepChoice::Clamped { theta: t, .. } => t,
        }
    }
}

/// The residual of Eq. (47) at θ⁻ = θ, θ⁺ = −θ: H(θ)²(D(θ) + ᵢC)/M(θ)² − (Cᵈ + D(−θ))/M(−θ)²,
/// i.e. ½θ̇⁺² reached minus ½θ̇⁺² wanted, evaluated as ½(H² F(θ; ᵢC)² − F(−θ; Cᵈ)²). `None`
/// where θ is not reached with ᵢC (D(θ) + ᵢC < 0), Cᵈ does not exist at −θ (Cᵈ + D(−θ) < 0),
/// M is not positive, or the value is not finite.
pub fn step_residual<R: ReducedModel<N>, const N: usize>(
    model: &R,
    gain: f64,
    c_actual: f64,
    c_desired: f64,
    theta: f64,
) -> Option<f64> {
    // (D + C)/M² = F²/2 (Eq. 11): one F evaluates M and D together (one sine and cosine in
    // emitted code) where D and M apart take two. F is `None` exactly where D + C < 0 or M ≤ 0.
    step_residual_at(model, -theta, gain, c_actual, c_desired, theta)
}

/// [`step_residual`] for any relabelling: the next step starts at θ⁺ = `theta_plus` (the
/// impact map's θ⁺(θ⁻), which is −θ⁻ for the paper's mirror interlock on level ground).
/// `None` also where θ⁺ is outside the phase's range.
pub fn step_residual_at<R: ReducedModel<N>, const N: usize>(
    model: &R,
    theta_plus: f64,
    gain: f64,
    c_actual: f64,
    c_desired: f64,
    theta: f64,
) -> Option<f64> {
    let (lo, hi) = model.range();
    if !(lo..=hi).contains(&theta_plus) {
        return None;
    }
    let reached = model.f(theta, c_actual)?;
    let wanted = model.f(theta_plus, c_desired)?;
    let v = 0.5 * ((gain * reached) * (gain * reached) - wanted * wanted);
    v.is_finite().then_some(v)
}

/// Step-length stabilisation, Eqs. (47)-(48): the step angle θ = ᵢ₊₁θ⁻ (level ground,
/// ᵢ₊₁θ⁺ = −θ) after which the PDAC constant is Cᵈ, given the current step's constant ᵢC.
/// `gain_at(θ)` is the impact gain H at θ⁻ = θ. First by secant steps from `theta_nominal`
/// (in a walk the root is next to it), refined by Brent's method, when they find a root within
/// one grid interval (below) of it: a handful of residual evaluations. Otherwise searched on
/// [θ_min, min(RANGE.1, −RANGE.0)]
/// on a 64-interval grid: from the grid point nearest `theta_nominal` outward on both sides in
/// turn to the first sign change of [`step_residual`] (the bracket nearest the nominal step,
/// where defined values connect it to the nominal point), refined by Brent's method; if there
/// is none that way, the whole grid's nearest bracket. When there is none at all, the step is
/// clamped (see [`Clamp`]).
/// Error [`SagittalError::Unreachable`] when no θ in the range is reached with ᵢC.
pub fn stabilising_step<R: ReducedModel<N>, const N: usize, H: FnMut(f64) -> f64>(
    model: &R,
    mut gain_at: H,
    c_actual: f64,
    c_desired: f64,
    theta_min: f64,
    theta_nominal: f64,
) -> Result<StepChoice, SagittalError> {
    let (lo, hi) = model.range();
    let theta_max = hi.min(-lo);
    let r = |t: f64| {
        let h = gain_at(t);
        step_residual(model, h, c_actual, c_desired, t)
    };
    search_step(
        model,
        r,
        c_actual,
        c_desired,
        theta_min,
        theta_max,
        theta_nominal,
    )
}

/// [`stabilising_step`] for any relabelling: `impact_at(θ)` gives the impact map at θ⁻ = θ,
/// (θ⁺, H), and the next step starts at that θ⁺ (Eq. 47 with ᵢ₊₁θ⁺ = θ⁺(θ) instead of −θ).
/// Searched on [θ_min, RANGE.1]; the residual is undefined where θ⁺ leaves the range.
pub fn stabilising_step_mapped<R, const N: usize, H>(
    model: &R,
    mut impact_at: H,
    c_actual: f64,
    c_desired: f64,
    theta_min: f64,
    theta_nominal: f64,
) -> Result<StepChoice, SagittalError>
where
    R: ReducedModel<N>,
    H: FnMut(f64) -> (f64, f64),
{
    let theta_max = model.range().1;
    let r = |t: f64| {
        let (tp, h) = impact_at(t);
        step_residual_at(model, tp, h, c_actual, c_desired, t)
    };
    search_step(
        model,
        r,
        c_actual,
        c_desired,
        theta_min,
        theta_max,
        theta_nominal,
    )
}

/// The search of [`stabilising_step`] on [θ_min, θ_max] for a root of the residual `r`.
fn search_step<R: ReducedModel<N>, const N: usize, F: FnMut(f64) -> Option<f64>>(
    model: &R,
    mut r: F,
    c_actual: f64,
    c_desired: f64,
    theta_min: f64,
    theta_max: f64,
    theta_nominal: f64,
) -> Result<StepChoice, SagittalError> {
    if !(theta_min > 0.0 && theta_min < theta_max && c_actual.is_finite() && c_desired.is_finite())
    {
        return Err(SagittalError::BadArgument);
    }
    const K: usize = 64;
    let step = (theta_max - theta_min) / K as f64;
    // The grid θ_min + i·step, i = 0…K. First walk outward from the grid point nearest the
    // nominal angle, both sides in turn, to the first sign change: in a walk the root is next
    // to the nominal step and this costs a few evaluations. Only when there is none is the
    // whole grid scanned, for the clamp.
    let at = |i: usize| {
        if i == K {
            theta_max
        } else {
            theta_min + step * i as f64
        }
    };
    // In a walk the root is next to the nominal step: a secant search from it finds it in a
    // few evaluations and hands Brent's method a bracket a few ulps to micro-radians wide.
    // Only a root within one grid interval of the nominal angle is taken this way (the grid
    // walk below finds a sign change there first); otherwise the grid decides.
    if theta_nominal.is_finite()
        && let Some(t) = root_near(&mut r, theta_min, theta_max, theta_nominal, step)
    {
        return Ok(StepChoice::Exact(t?));
    }
    let centre = (libm::round((theta_nominal - theta_min) / step).max(0.0) as usize).min(K);
    if let Some(v0) = r(at(centre)) {
        if v0 == 0.0 {
            return Ok(StepChoice::Exact(at(centre)));
        }
        let (mut lo_prev, mut hi_prev) = (Some((centre, v0)), Some((centre, v0)));
        for _ in 1..=K {
            for side in [1isize, -1] {
                let prev = if side > 0 { &mut hi_prev } else { &mut lo_prev };
                let Some((ip, vp)) = *prev else { continue };
                let i = ip as isize + side;
                if i < 0 || i > K as isize {
                    *prev = None;
                    continue;
                }
                let i = i as usize;
                match r(at(i)) {
                    Some(0.0) => return Ok(StepChoice::Exact(at(i))),
                    Some(v) if v.signum() != vp.signum() => {
                        let (a, b, fa, fb) = if side > 0 {
                            (at(ip), at(i), vp, v)
                        } else {
                            (at(i), at(ip), v, vp)
                        };
                        let t = brent_with(&mut r, a, b, fa, fb, 1e-15)?;
                        return Ok(StepChoice::Exact(t));
                    }
                    Some(v) => *prev = Some((i, v)),
                    None => *prev = None,
                }
            }
            if lo_prev.is_none() && hi_prev.is_none() {
                break;
            }
        }
    }
    let mut prev: Option<(f64, f64)> = None;
    let mut best: Option<(f64, f64, f64, f64)> = None;
    let (mut any_pos, mut any_neg) = (false, false);
    let mut last_defined = None;
    let mut first_defined = None;
    for i in 0..=K {
        let t = at(i);
        let v = r(t);
        if let Some(v) = v {
            if v == 0.0 {
                return Ok(StepChoice::Exact(t));
            }
            if v > 0.0 {
                any_pos = true;
            } else {
                any_neg = true;
            }
            first_defined.get_or_insert(t);
            last_defined = Some(t);
            if let Some((tp, vp)) = prev
                && vp.signum() != v.signum()
            {
                let dist = (0.5 * (tp + t) - theta_nominal).abs();
                let closer = match best {
                    Some((a, b, _, _)) => dist < (0.5 * (a + b) - theta_nominal).abs(),
                    None => true,
                };
                if closer {
                    best = Some((tp, t, vp, v));
                }
            }
            prev = Some((t, v));
        } else {
            prev = None;
        }
    }
    if let Some((a, b, fa, fb)) = best {
        let t = brent_with(&mut r, a, b, fa, fb, 1e-15)?;
        return Ok(StepChoice::Exact(t));
    }
    match (first_defined, last_defined) {
        (Some(lo), Some(hi)) => {
            if any_pos && !any_neg {
                Ok(StepChoice::Clamped {
                    theta: hi,
                    why: Clamp::TooMuchEnergy,
                })
            } else {
                Ok(StepChoice::Clamped {
                    theta: lo,
                    why: Clamp::TooLittleEnergy,
                })
            }
        }
        _ => Err(SagittalError::Unreachable {
            theta: theta_min,
            c_min: -model.d(theta_min),
        }),
    }
}

/// The root of `r` within `half` of `t0` (clamped to [lo, hi]) by secant steps from t0, then
/// Brent's method on the bracket they find (t0 and t0 ± half/4, the secant root ts, and a
/// point just past the secant root from ts). `None` when a value is undefined, no sign
/// change turns up, or the root is farther than `half` from t0: the caller searches then.
fn root_near<R: FnMut(f64) -> Option<f64>>(
    r: &mut R,
    lo: f64,
    hi: f64,
    t0: f64,
    half: f64,
) -> Option<Result<f64, RootError>> {
    let t0 = t0.clamp(lo, hi);
    let (wlo, whi) = ((t0 - half).max(lo), (t0 + half).min(hi));
    let inside = |t: f64| t >= wlo && t <= whi;
    let refine = |r: &mut R, (a, fa): (f64, f64), (b, fb): (f64, f64)| {
        let (a, b, fa, fb) = if a < b {
            (a, b, fa, fb)
        } else {
            (b, a, fb, fa)
        };
        brent_with(r, a, b, fa, fb, 1e-15)
    };
    let v0 = r(t0)?;
    if v0 == 0.0 {
        return Some(Ok(t0));
    }
    let d = 0.25 * half;
    let t1 = if t0 + d <= whi { t0 + d } else { t0 - d };
    let v1 = r(t1)?;
    if v1.signum() != v0.signum() {
        return Some(refine(r, (t0, v0), (t1, v1)));
    }
    let ts = t1 - v1 * (t1 - t0) / (v1 - v0);
    if !(ts.is_finite() && inside(ts)) {
        return None;
    }
    let vs = r(ts)?;
    if vs == 0.0 {
        return Some(Ok(ts));
    }
    let (tp, vp) = if (t1 - ts).abs() < (t0 - ts).abs() {
        (t1, v1)
    } else {
        (t0, v0)
    };
    if vs.signum() != vp.signum() {
        return Some(refine(r, (tp, vp), (ts, vs)));
    }
    // The secant from (tp, vp) and (ts, vs) again, and twice its step past ts (at least a few
    // ulps): the root is then between ts and tq unless r curves strongly here.
    let t2 = ts - vs * (ts - tp) / (vs - vp);
    let dir = t2 - ts;
    if !dir.is_finite() {
        return None;
    }
    let min_step = 8.0 * f64::EPSILON * ts.abs().max(1e-3);
    let sign = -vs.signum() * (ts - tp).signum() * (vs - vp).signum();
    let tq = ts + (2.0 * dir.abs()).max(min_step).copysign(sign);
    if !inside(tq) {
        return None;
    }
    let vq = r(tq)?;
    if vq.signum() != vs.signum() || vq == 0.0 {
        return Some(refine(r, (ts, vs), (tq, vq)));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// M = 1, G = k: D = kθ, least at the start of every step (a turning point there, not a
    /// separatrix), T(C) = (√(2(kb + C)) − √(2(ka + C)))/k.
    struct Ramp(f64);

    impl ReducedModel<1> for Ramp {
        fn range(&self) -> (f64, f64) {
            (-0.3, 0.3)
        }
        fn m(&self, _: f64) -> f64 {
            1.0
        }
        fn g(&self, _: f64) -> f64 {
            self.0
        }
        fn d(&self, theta: f64) -> f64 {
            self.0 * theta
        }
        fn q(&self, theta: f64) -> [f64; 1] {
            [theta]
        }
        fn dq_dtheta(&self, _: f64) -> [f64; 1] {
            [1.0]
        }
        fn d2q_dtheta2(&self, _: f64) -> [f64; 1] {
            [0.0]
        }
    }

    const A: f64 = -0.076_600_301_463_618_94;
    const B: f64 = 0.076_600_301_463_618_94;

    fn exact(k: f64, c: f64) -> f64 {
        (crate::math::sqrt(2.0 * (k * B + c)) - crate::math::sqrt(2.0 * (k * A + c))) / k
    }

    /// Just above a turning point at an end, the period converges in a few thousand
    /// evaluations (it took the whole panel budget, 4.4·10⁶ evaluations, and failed, before
    /// the quadrature read the offset from the end exactly). Below 10⁻¹² of C the panel test
    /// no longer sees the dip √(2(C − C_min))/k at the end (10⁻¹³: T is 2·10⁻⁷ short).
    #[test]
    fn period_just_above_a_turning_point_at_an_end_converges() {
        let m = Ramp(300.0);
        let c_min = -m.d(A);
        for rel in [1e-6, 1e-9, 1e-11, 1e-12] {
            let c = c_min + rel * c_min;
            let mut budget = PERIOD_EVALUATIONS;
            let t = period_within(&m, c, A, B, &mut budget).unwrap();
            let used = PERIOD_EVALUATIONS - budget;
            let want = exact(300.0, c);
            assert!((t - want).abs() <= 1e-9 * want, "{rel}: {t} vs {want}");
            assert!(used <= 50_000, "{rel}: {used} evaluations");
        }
    }

    /// A period longer than the turning point's T(C_min) is refused at once with T(C_min)
    /// itself, whatever the period asked for (10³⁰⁰ said "at most 0.000000 s": t_d + (T − t_d)).
    #[test]
    fn too_long_a_period_names_the_longest_there_is() {
        let m = Ramp(300.0);
        let t_max = exact(300.0, -m.d(A));
        for t_d in [10.0, 1e300] {
            let mut budget = CONSTANT_FOR_PERIOD_EVALUATIONS;
            match constant_for_period_within(&m, A, B, t_d, &mut budget) {
                Err(SagittalError::PeriodTooLong { t_max: got }) => {
                    assert!((got - t_max).abs() <= 1e-9 * t_max, "{got} vs {t_max}")
                }
                other => panic!("{other:?}"),
            }
            assert!(CONSTANT_FOR_PERIOD_EVALUATIONS - budget <= 20_000);
        }
        // Within reach, the constant is found.
        let c = constant_for_period(&m, A, B, 0.5 * t_max).unwrap();
        assert!((exact(300.0, c) - 0.5 * t_max).abs() <= 1e-10);
    }

    /// However the model's numbers make the quadrature work, a computation stops at its budget
    /// with the typed error; the budget is shared by the calls that are given it.
    #[test]
    fn an_evaluation_budget_bounds_the_work() {
        let m = Ramp(300.0);
        let mut budget = 100;
        assert_eq!(
            constant_for_period_within(&m, A, B, 0.05, &mut budget),
            Err(SagittalError::Budget { evaluations: 100 })
        );
        assert_eq!(budget, 0);
        assert_eq!(
            period_within(&m, 50.0, A, B, &mut budget),
            Err(SagittalError::Budget { evaluations: 0 })
        );
        // Absurd numbers (g = 10³⁰⁰ makes D about 10³⁰⁰) end, within the default budget.
        for k in [1e300, -1e300, 1e-300] {
            let _ = constant_for_period(&Ramp(k), A, B, 0.7);
        }
    }
}
