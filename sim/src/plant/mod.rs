//! The two plants the walk runs, behind one interface ([`Plant`]): the reduced target dynamics
//! with the reduced impact map ([`reduced`]) and the full Lagrangian dynamics with velocity
//! servos and the rigid impact ([`full`]). A plant integrates one step at a time: from its
//! current state until θ reaches the step angle the stabiliser chose, then the impact.

pub mod full;
pub mod lateral;
pub mod reduced;

use std::fmt;

/// Why a walk ended before its last step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FallReason {
    /// θ̇ turned negative before the step angle was reached: not enough energy to get over
    /// the top (D + C < 0 on the way).
    FellBackward {
        /// θ where the motion reversed.
        theta: f64,
    },
    /// θ left the phase's range (the robot fell over forwards or backwards).
    ThetaOutOfRange {
        /// θ.
        theta: f64,
    },
    /// The hip dropped below the allowed height.
    HipTooLow {
        /// The hip's height (m).
        height: f64,
    },
    /// The controller's θ̇ᵢᵈ is undefined: a joint's fᵢ⁻¹ outside the range.
    ControllerUndefined {
        /// θ.
        theta: f64,
    },
    /// The step took longer than the allowed time without reaching the step angle.
    Stalled {
        /// The time spent in the step (s).
        time: f64,
    },
    /// The stabiliser found no reachable step angle (Eqs. 47-48).
    StabiliserUnreachable,
    /// The rigid impact's contact system is singular.
    SingularImpact,
    /// A non-finite number appeared in the state.
    NumericalFailure,
    /// The lateral pendulum fell sideways (passed over a foot, or out of its range).
    LateralFell {
        /// φ in the world frame (rad).
        phi: f64,
    },
    /// The lateral controller found no Δl or no foot-width opening (a short code says why).
    LateralController(&'static str),
}

impl FallReason {
    /// A short stable identifier (the JSON `fall_reason` starts with it).
    pub fn code(&self) -> &'static str {
        match self {
            FallReason::FellBackward { .. } => "fell_backward",
            FallReason::ThetaOutOfRange { .. } => "theta_out_of_range",
            FallReason::HipTooLow { .. } => "hip_too_low",
            FallReason::ControllerUndefined { .. } => "controller_undefined",
            FallReason::Stalled { .. } => "stalled",
            FallReason::StabiliserUnreachable => "stabiliser_unreachable",
            FallReason::SingularImpact => "singular_impact",
            FallReason::NumericalFailure => "numerical_failure",
            FallReason::LateralFell { .. } => "lateral_fell",
            FallReason::LateralController(_) => "lateral_controller",
        }
    }
}

impl fmt::Display for FallReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.code())?;
        match self {
            FallReason::FellBackward { theta }
            | FallReason::ThetaOutOfRange { theta }
            | FallReason::ControllerUndefined { theta } => write!(f, " (theta = {theta:.6} rad)"),
            FallReason::HipTooLow { height } => write!(f, " (hip height {height:.4} m)"),
            FallReason::Stalled { time } => write!(f, " (after {time:.3} s in the step)"),
            FallReason::LateralFell { phi } => write!(f, " (phi = {phi:.6} rad)"),
            FallReason::LateralController(why) => write!(f, " ({why})"),
            _ => Ok(()),
        }
    }
}

/// One recorded state of a trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// θ (rad).
    pub theta: f64,
    /// θ̇ (rad/s).
    pub theta_dot: f64,
    /// Joint angles.
    pub q: [f64; N],
    /// Joint velocities.
    pub qd: [f64; N],
    /// The PDAC constant of the state, ½P² − D(θ) with P the angular momentum about the stance
    /// foot (Eq. 40).
    pub c: f64,
    /// The step the sample belongs to (1-based).
    pub step: usize,
}

/// A foot contact ending a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Time of the contact (s).
    pub t: f64,
    /// θ⁻ just before the impact.
    pub theta_minus: f64,
    /// θ̇⁻ just before the impact.
    pub theta_dot_minus: f64,
    /// θ⁺ after the impact and the relabelling.
    pub theta_plus: f64,
    /// θ̇⁺ after the impact and the relabelling.
    pub theta_dot_plus: f64,
    /// The PDAC constant just before the impact (measured).
    pub c_before: f64,
    /// The PDAC constant just after the impact (measured, Eq. 40): the next step's constant.
    pub c_after: f64,
    /// The step length: the swing foot's x at the contact (m).
    pub step_length: f64,
    /// For the full plant: whether the old stance foot lifts off and the ground pushes.
    pub impact_admissible: bool,
    /// For the full plant: the largest servo torque of the step, before clipping (N·m).
    pub peak_torque: f64,
}

/// A plant the walk drives one step at a time.
pub trait Plant<const N: usize> {
    /// The current time (s).
    fn time(&self) -> f64;
    /// The current θ.
    fn theta(&self) -> f64;
    /// The PDAC constant of the current state, from the measured angular momentum (Eq. 40).
    fn measured_constant(&self) -> f64;
    /// The current state as a sample of step `step`.
    fn sample(&self, step: usize) -> Sample<N>;
    /// Integrate until θ reaches `theta_minus`, then apply the impact and relabel. `c_ctrl` is
    /// the controller's PDAC constant for the step (the full plant's servos track F with it).
    /// Samples are pushed to `trace` (every `record_every`-th integration step).
    fn step(
        &mut self,
        step: usize,
        theta_minus: f64,
        c_ctrl: f64,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<Contact, FallReason>;
}

/// Classical fourth-order Runge–Kutta step of ẋ = f(x) (autonomous), `None` if f fails.
pub(crate) fn rk4<const K: usize>(
    x: &[f64; K],
    h: f64,
    f: &mut impl FnMut(&[f64; K]) -> Option<[f64; K]>,
) -> Option<[f64; K]> {
    let add = |a: &[f64; K], b: &[f64; K], s: f64| -> [f64; K] {
        let mut o = *a;
        for i in 0..K {
            o[i] += s * b[i];
        }
        o
    };
    let k1 = f(x)?;
    let k2 = f(&add(x, &k1, 0.5 * h))?;
    let k3 = f(&add(x, &k2, 0.5 * h))?;
    let k4 = f(&add(x, &k3, h))?;
    let mut o = *x;
    for i in 0..K {
        o[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    o.iter().all(|v| v.is_finite()).then_some(o)
}

/// Event location on one RK4 step: the step size h ∈ (0, h_max] at which `event(rk4(x, h))`
/// crosses zero (negative at h = 0, non-negative at h_max), by bisection (60 halvings).
pub(crate) fn locate<const K: usize>(
    x: &[f64; K],
    h_max: f64,
    f: &mut impl FnMut(&[f64; K]) -> Option<[f64; K]>,
    event: impl Fn(&[f64; K]) -> f64,
) -> Option<(f64, [f64; K])> {
    let (mut lo, mut hi) = (0.0, h_max);
    let mut best = rk4(x, h_max, f)?;
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let y = rk4(x, mid, f)?;
        if event(&y) >= 0.0 {
            hi = mid;
            best = y;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-15 * h_max.max(1e-300) {
            break;
        }
    }
    Some((hi, best))
}
