//! The two plants the walk runs, behind one interface ([`Plant`]): the reduced target dynamics
//! with the reduced impact map ([`reduced`]) and the full Lagrangian dynamics with velocity
//! servos and the rigid impact ([`full`]). A plant integrates one step at a time: from its
//! current state until θ reaches the step angle the stabiliser chose, then the impact.

pub mod full;
pub mod integrate;
pub mod lateral;
pub mod reduced;
pub mod spatial;

/// Why a walk ended before its last step.
///
/// Its message is the short code ([`FallReason::code`]) and what was measured.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FallReason {
    /// θ̇ turned negative before the step angle was reached: not enough energy to get over
    /// the top (D + C < 0 on the way).
    #[error("{} (theta = {theta:.6} rad)", self.code())]
    FellBackward {
        /// θ where the motion reversed.
        theta: f64,
    },
    /// θ left the phase's range (the robot fell over forwards or backwards).
    #[error("{} (theta = {theta:.6} rad)", self.code())]
    ThetaOutOfRange {
        /// θ.
        theta: f64,
    },
    /// The hip dropped below the allowed height.
    #[error("{} (hip height {height:.4} m)", self.code())]
    HipTooLow {
        /// The hip's height (m).
        height: f64,
    },
    /// The controller's θ̇ᵢᵈ is undefined: a joint's fᵢ⁻¹ outside the range.
    #[error("{} (theta = {theta:.6} rad)", self.code())]
    ControllerUndefined {
        /// θ.
        theta: f64,
    },
    /// The step took longer than the allowed time without reaching the step angle.
    #[error("{} (after {time:.3} s in the step)", self.code())]
    Stalled {
        /// The time spent in the step (s).
        time: f64,
    },
    /// The stabiliser found no reachable step angle (Eqs. 47-48).
    #[error("{}", self.code())]
    StabiliserUnreachable,
    /// The rigid impact's contact system is singular.
    #[error("{}", self.code())]
    SingularImpact,
    /// A non-finite number appeared in the state.
    #[error("{}", self.code())]
    NumericalFailure,
    /// The lateral pendulum fell sideways (passed over a foot, or out of its range).
    #[error("{} (phi = {phi:.6} rad)", self.code())]
    LateralFell {
        /// φ in the world frame (rad).
        phi: f64,
    },
    /// The lateral controller found no Δl or no foot-width opening (a short code says why).
    #[error("{} ({})", self.code(), .0)]
    LateralController(&'static str),
    /// The ground would have to pull the stance foot down (its normal force m(z̈ + g) of the
    /// centre of mass is negative): the robot would fly, which a model pinned at its stance foot
    /// cannot represent.
    #[error(
        "{} (theta = {theta:.6} rad: the normal force on the stance foot turned negative)",
        self.code()
    )]
    Flight {
        /// θ where it happened.
        theta: f64,
    },
    /// The step reached its contact angle θ⁻ in fewer than [`MIN_STEP_INTEGRATION_STEPS`]
    /// integration steps (or began at or past it): shorter than any step a robot takes, and than
    /// any the integrator resolves. Reported as a fall, not as a step of no length.
    #[error(
        "{} (the step reached its contact angle after {time:.2e} s, fewer than {} integration \
         steps)",
        self.code(),
        MIN_STEP_INTEGRATION_STEPS
    )]
    StepTooShort {
        /// How long the step lasted (s).
        time: f64,
    },
    /// The stance foot would slip: the contact needs more tangential over normal force (or
    /// impulse, at an impact) than the foot's friction coefficient gives.
    #[error(
        "{} (the stance foot needed {ratio:.4} of its normal force tangentially)",
        self.code()
    )]
    Slipped {
        /// The tangential over normal force it needed.
        ratio: f64,
    },
}

/// The fewest integration steps a step may take before its contact: a step shorter than this is
/// [`FallReason::StepTooShort`].
pub const MIN_STEP_INTEGRATION_STEPS: f64 = 3.0;

/// The stance foot's normal force, watched for flight: F_z = m (z̈ + g) with z the centre of
/// mass's height, z̈ its second difference over three states a constant step apart (the
/// integrator's fixed steps; `reset` after anything that is not one, an impact or a push).
#[derive(Debug, Clone, Copy)]
pub(crate) struct FlightWatch {
    g: f64,
    heights: [f64; 2],
    count: usize,
}

impl FlightWatch {
    /// A watch for gravity `g` (m/s²).
    pub(crate) fn new(g: f64) -> Self {
        FlightWatch {
            g,
            heights: [0.0; 2],
            count: 0,
        }
    }

    /// Forget the previous states.
    pub(crate) fn reset(&mut self) {
        self.count = 0;
    }

    /// The normal force of a state (θ, θ̇) on the interlock of `phase`, checked at once (a
    /// step too short for three integration steps is checked too): z = h(θ) the centre of
    /// mass's height above the stance contact, z̈ = h″θ̇² + h′θ̈ with θ̈ = (G − M′θ̇²)/M from
    /// d(Mθ̇)/dt = G (Eqs. 7-8), the derivatives by central differences.
    pub(crate) fn check_state<R: crate::robot::Walker<N>, const N: usize>(
        &self,
        robot: &R,
        phase: &R::Phase,
        theta: f64,
        theta_dot: f64,
    ) -> Result<(), FallReason> {
        use pdac_runtime::ReducedModel;
        let h = |t: f64| {
            let q = phase.q(t);
            robot.center_of_mass(&q)[2] - robot.stance_contact(&q)[2]
        };
        let d = 1e-5;
        let (hp, h0, hm) = (h(theta + d), h(theta), h(theta - d));
        let dh = (hp - hm) / (2.0 * d);
        let ddh = (hp - 2.0 * h0 + hm) / (d * d);
        let dm = (phase.m(theta + d) - phase.m(theta - d)) / (2.0 * d);
        let m = phase.m(theta);
        let theta_ddot = (phase.g(theta) - dm * theta_dot * theta_dot) / m;
        let acc = ddh * theta_dot * theta_dot + dh * theta_ddot;
        if acc.is_finite() && acc + self.g < -1e-3 * self.g {
            return Err(FallReason::Flight { theta });
        }
        Ok(())
    }

    /// The centre of mass's height `z` one step `dt` after the previous one, at θ; `Flight` if
    /// the normal force is negative (by more than 0.1 % of the weight, far above the second
    /// difference's rounding).
    pub(crate) fn push(&mut self, z: f64, dt: f64, theta: f64) -> Result<(), FallReason> {
        if self.count >= 2 {
            let acc = (z - 2.0 * self.heights[1] + self.heights[0]) / (dt * dt);
            if acc + self.g < -1e-3 * self.g {
                return Err(FallReason::Flight { theta });
            }
        }
        self.heights = [self.heights[1], z];
        self.count += 1;
        Ok(())
    }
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
            FallReason::Flight { .. } => "flight",
            FallReason::StepTooShort { .. } => "step_too_short",
            FallReason::Slipped { .. } => "slipped",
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

#[cfg(test)]
mod tests {
    use super::FallReason as F;

    /// Every fall's message: its code, then what was measured (the JSON's `fall_reason`).
    #[test]
    fn fall_messages_are_the_code_and_the_measurement() {
        let cases = [
            (
                F::FellBackward { theta: 0.5 },
                "fell_backward (theta = 0.500000 rad)",
            ),
            (
                F::ThetaOutOfRange { theta: -1.0 },
                "theta_out_of_range (theta = -1.000000 rad)",
            ),
            (
                F::HipTooLow { height: 0.25 },
                "hip_too_low (hip height 0.2500 m)",
            ),
            (
                F::ControllerUndefined { theta: 0.1 },
                "controller_undefined (theta = 0.100000 rad)",
            ),
            (
                F::Stalled { time: 10.5 },
                "stalled (after 10.500 s in the step)",
            ),
            (F::StabiliserUnreachable, "stabiliser_unreachable"),
            (F::SingularImpact, "singular_impact"),
            (F::NumericalFailure, "numerical_failure"),
            (
                F::LateralFell { phi: 0.2 },
                "lateral_fell (phi = 0.200000 rad)",
            ),
            (
                F::LateralController("no_bracket"),
                "lateral_controller (no_bracket)",
            ),
            (
                F::Flight { theta: 0.3 },
                "flight (theta = 0.300000 rad: the normal force on the stance foot turned negative)",
            ),
            (
                F::StepTooShort { time: 1e-4 },
                "step_too_short (the step reached its contact angle after 1.00e-4 s, fewer than 3 \
                 integration steps)",
            ),
            (
                F::Slipped { ratio: 1.5 },
                "slipped (the stance foot needed 1.5000 of its normal force tangentially)",
            ),
        ];
        for (f, text) in cases {
            assert_eq!(f.to_string(), text);
            assert!(text.starts_with(f.code()));
        }
    }
}
