//! The sagittal PDAC controller as a state machine over the robot contract ([`Walker`]),
//! `no_std` and allocation-free: what a robot runs, in the order of the paper's Fig. 9.
//!
//! - **At each foot contact** (and once at the start) [`SagittalController::on_contact`] takes
//!   the PDAC constant measured just after the impact (Eq. 40, from the angular momentum about
//!   the new stance foot) and returns the [`StepPlan`] of the step that begins: the step angle
//!   θ⁻ at which the next contact should come (the stabiliser, Eqs. 47-48, aiming at the ramp's
//!   constant for the step after), the constant it aims at, and whether it had to clamp.
//! - **At each tick** [`SagittalController::servo`] gives the active joints' torques from the
//!   measured state: the paper's velocity servos (Eqs. 13-16, 33-35) or computed torque along
//!   the interlock ([`crate::servo::computed_torque`]).
//! - **The start** (Sec. 4.2): the commanded step length is ramped, λᵢ = λᵈ·min(1, i/ramp), and
//!   the constant aimed at for step i solves Eq. (44) for (Tᵈ, λᵢ); these are solved once, when
//!   the controller is made.
//!
//! The gait design (Cᵈ and the free parameter, Eqs. 44-46) is solved before, off line (by
//! `pdac design` or `pdac_sim::walk::design`), and handed in as a [`GaitCommand`].
//!
//! # The loop on a robot
//!
//! ```
//! use pdac_generated::gorilla2_sagittal::Robot; // any emitted robot
//! use pdac_runtime::controller::{ControllerOptions, GaitCommand, SagittalController};
//! use pdac_runtime::{ReducedModel, Walker, sagittal};
//!
//! let robot = Robot::default();
//! // Off line: the gait design's constant for 0.15 m steps every 0.7 s (Eq. 44).
//! let mut cmd = GaitCommand::level(&robot, 0.7, 0.15, 0, 0.0).expect("a reachable step");
//! let theta_plus = robot.impact(cmd.theta_hat).theta_plus;
//! cmd.c_desired =
//!     sagittal::constant_for_period(&robot.planner(), theta_plus, cmd.theta_hat, 0.7).unwrap();
//! let mut ctl = SagittalController::new(robot, cmd, ControllerOptions::default()).unwrap();
//!
//! // Just after an impact, on the gait: read q and q̇ from the encoders.
//! let phase = robot.phase();
//! let theta_dot = phase.f(theta_plus, cmd.c_desired).unwrap();
//! let q = phase.q(theta_plus);
//! let qd = phase.dq_dtheta(theta_plus).map(|v| v * theta_dot);
//! let plan = ctl.on_contact(ctl.measured_constant(&q, &qd)).expect("a step");
//! assert!((plan.theta_minus - cmd.theta_hat).abs() < 1e-6); // the gait repeats itself
//! // Every tick until θ of q reaches plan.theta_minus and the swing foot touches down:
//! let tau = ctl.servo(&q, &qd).expect("defined on the interlock");
//! assert_eq!(tau[robot.passive()], 0.0); // the stance ankle is passive
//! // … then, after the impact, ctl.on_contact(…) again.
//! ```

use crate::model::{FullModel, ReducedModel};
use crate::roots::{brent, minimise};
use crate::sagittal::{
    Clamp, StepChoice, constant_for_period, desired_joint_velocities, stabilising_step_mapped,
};
use crate::servo::{ComputedTorqueGains, computed_torque};
use crate::walker::Walker;

/// Which impact gain the stabiliser predicts the next constant with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImpactGain {
    /// The paper's H_s (Eq. 38, from the pendulums from each foot to the centre of mass).
    #[default]
    Paper,
    /// The exact gain on the interlock (angular momentum about the new contact conserved).
    Exact,
    /// The emitted full rigid impact applied to the state on the interlock:
    /// H = P⁺/(M(θ⁺) θ̇⁻) with P⁺ the angular momentum about the new stance foot just after
    /// the impact (the joint velocities after it are off the interlock; P⁺ is what the full
    /// plant's controller measures).
    Rigid,
}

impl ImpactGain {
    /// (θ⁺, H) at θ⁻ for a robot. `Rigid` falls back to the exact gain where the contact system
    /// is singular.
    pub fn at<R: Walker<N>, const N: usize>(self, robot: &R, theta_minus: f64) -> (f64, f64) {
        let maps = robot.impact(theta_minus);
        let tp = maps.theta_plus;
        match self {
            ImpactGain::Paper => (tp, maps.paper_gain),
            ImpactGain::Exact => (tp, maps.exact_gain),
            ImpactGain::Rigid => (
                tp,
                rigid_gain(robot, theta_minus).unwrap_or(maps.exact_gain),
            ),
        }
    }
    /// H at θ⁻ for a robot.
    pub fn gain<R: Walker<N>, const N: usize>(self, robot: &R, theta_minus: f64) -> f64 {
        self.at(robot, theta_minus).1
    }
}

/// The gain of the full rigid impact on the interlock state at θ⁻ (see [`ImpactGain::Rigid`]).
pub fn rigid_gain<R: Walker<N>, const N: usize>(robot: &R, theta_minus: f64) -> Option<f64> {
    let phase = robot.phase();
    let q = phase.q(theta_minus);
    let qd = phase.dq_dtheta(theta_minus);
    let imp = robot.rigid_impact(&q, &qd)?;
    let momentum = passive_momentum(
        &robot.full(),
        robot.passive(),
        &imp.q_relabelled,
        &imp.qd_relabelled,
    );
    let theta_plus = robot.theta_of_q(&imp.q_relabelled);
    let h = momentum / phase.m(theta_plus);
    h.is_finite().then_some(h)
}

/// The angular momentum about the stance foot, P = Σⱼ M_pj(q) q̇ⱼ (p the passive joint), the
/// P = M(θ)θ̇ of Eq. (40) off the interlock too.
pub fn passive_momentum<F: FullModel<N>, const N: usize>(
    full: &F,
    passive: usize,
    q: &[f64; N],
    qd: &[f64; N],
) -> f64 {
    let m = full.mass_matrix(q);
    (0..N).map(|j| m[passive][j] * qd[j]).sum()
}

/// The step angle θ⁻ of a commanded step length λ: the root of the swing contact's horizontal
/// offset from the stance contact on the interlock, λ(θ) = λᵈ (Eq. 43 for any geometry; the
/// paper's θ̂ = asin(λ/(2l₁)) for two equal straight legs). Searched on the phase's range above
/// the θ where λ(θ) changes sign (the legs pass each other) on a 256-interval grid, refined by
/// Brent's method. `None` if no θ in the range makes that step.
pub fn step_angle<R: Walker<N>, const N: usize>(robot: &R, lambda: f64) -> Option<f64> {
    if !(lambda.is_finite() && lambda > 0.0) {
        return None;
    }
    let (lo, hi) = robot.phase().range();
    let r = |t: f64| {
        let v = robot.step_length_at(t) - lambda;
        v.is_finite().then_some(v)
    };
    const K: usize = 256;
    let at = |i: usize| lo + (hi - lo) * i as f64 / K as f64;
    // From the top of the range down, the first interval where λ(θ) − λᵈ changes sign.
    let mut upper = (at(K), r(at(K))?);
    if upper.1 == 0.0 {
        return Some(upper.0);
    }
    for i in (0..K).rev() {
        let t = at(i);
        let v = r(t)?;
        if v == 0.0 {
            return Some(t);
        }
        if v.signum() != upper.1.signum() {
            return brent(r, t, upper.0, 1e-15).ok();
        }
        upper = (t, v);
    }
    None
}

/// The most steps the start's ramp may take ([`GaitCommand::ramp_steps`]).
pub const MAX_RAMP_STEPS: usize = 64;

/// What the controller walks: the commanded period and step length, the ramp of the start and
/// the designed constant, with the step angles they mean on the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitCommand {
    /// Tᵈ (s).
    pub period: f64,
    /// λᵈ (m).
    pub step_length: f64,
    /// Steps over which λ is ramped up to λᵈ (0: none; at most [`MAX_RAMP_STEPS`]).
    pub ramp_steps: usize,
    /// Cᵈ (Eq. 44 for (Tᵈ, λᵈ), D(0) = 0 convention).
    pub c_desired: f64,
    /// θ̂: the step angle of λᵈ (Eq. 43).
    pub theta_hat: f64,
}

impl GaitCommand {
    /// The command (Tᵈ, λᵈ) on a robot with the designed constant Cᵈ; `None` if λᵈ is not
    /// reached on the interlock's range.
    pub fn level<R: Walker<N>, const N: usize>(
        robot: &R,
        period: f64,
        step_length: f64,
        ramp_steps: usize,
        c_desired: f64,
    ) -> Option<GaitCommand> {
        Some(GaitCommand {
            period,
            step_length,
            ramp_steps,
            c_desired,
            theta_hat: step_angle(robot, step_length)?,
        })
    }

    /// λᵢ = λᵈ·min(1, i/ramp_steps).
    pub fn lambda_of(&self, i: usize) -> f64 {
        let (ramp, lam) = (self.ramp_steps, self.step_length);
        if ramp == 0 || i >= ramp {
            lam
        } else {
            lam * i as f64 / ramp as f64
        }
    }
}

/// The servo law of the active joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ServoLaw {
    /// The paper's velocity servos, τᵢ = K_v Mᵢᵢ(q)(θ̇ᵢᵈ − q̇ᵢ) with θ̇ᵢᵈ of Eqs. (13)-(16),
    /// (33)-(35) and connection gains kᵢ.
    Velocity {
        /// K_v (s⁻¹), scaled by the diagonal of M so that it is a bandwidth.
        kv: f64,
        /// The connection gains kᵢ (s⁻¹).
        connection: f64,
    },
    /// Computed torque along the interlock ([`computed_torque`]).
    ComputedTorque(ComputedTorqueGains),
}

/// The controller's settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerOptions {
    /// The gain the stabiliser predicts the impact with.
    pub gain: ImpactGain,
    /// The shortest step angle the stabiliser may choose (rad).
    pub theta_min: f64,
    /// When Eq. (47) has no solution because the step has too little energy, take the step
    /// angle that maximises the next constant (the largest energy gain) instead of the shortest
    /// step.
    pub max_gain_when_short: bool,
    /// The servo law.
    pub servo: ServoLaw,
    /// The torque limit of the active joints (N·m); the servo's torques are clipped to it.
    pub torque_limit: f64,
}

impl Default for ControllerOptions {
    fn default() -> Self {
        ControllerOptions {
            gain: ImpactGain::Paper,
            theta_min: 0.005,
            max_gain_when_short: true,
            servo: ServoLaw::Velocity {
                kv: 600.0,
                connection: 30.0,
            },
            torque_limit: 300.0,
        }
    }
}

/// Why a controller could not be made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerError {
    /// `theta_min` is not in (0, θ̂).
    ThetaMin,
    /// The ramp is longer than [`MAX_RAMP_STEPS`].
    RampTooLong,
    /// The command's numbers are not finite and positive.
    BadCommand,
}

impl core::fmt::Display for ControllerError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            ControllerError::ThetaMin => "theta_min must be in (0, theta_hat)",
            ControllerError::RampTooLong => "the ramp is longer than MAX_RAMP_STEPS steps",
            ControllerError::BadCommand => "the command's period and step length must be positive",
        })
    }
}

impl core::error::Error for ControllerError {}

/// The step that begins at a contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepPlan {
    /// The step's number (1-based).
    pub step: usize,
    /// θ⁻: the step angle at which the step should end.
    pub theta_minus: f64,
    /// The constant the stabiliser aimed at for the next step.
    pub c_target: f64,
    /// The constant the step began with (the measurement handed in).
    pub c: f64,
    /// `None` if Eq. (47) was solved; else which way it was out of reach.
    pub clamped: Option<Clamp>,
}

/// The sagittal PDAC controller (see the module doc).
#[derive(Debug, Clone)]
pub struct SagittalController<W: Walker<N>, const N: usize> {
    robot: W,
    planner: W::Planner,
    phase: W::Phase,
    cmd: GaitCommand,
    opts: ControllerOptions,
    /// (θ⁻ᵢ, Eq. (44)'s C) for ramp step i at index i (index 0 unused).
    ramp: [(f64, f64); MAX_RAMP_STEPS],
    /// The constant the servos track in the current step.
    c_step: f64,
    /// Steps begun so far.
    steps: usize,
    /// The factor the predicted impact gain is scaled by ([`SagittalController::set_gain_scale`]).
    gain_scale: f64,
}

impl<W: Walker<N>, const N: usize> SagittalController<W, N> {
    /// The controller of a robot for a command, with the ramp's step angles and constants
    /// solved once here.
    pub fn new(
        robot: W,
        cmd: GaitCommand,
        opts: ControllerOptions,
    ) -> Result<Self, ControllerError> {
        if !(cmd.period > 0.0 && cmd.step_length > 0.0 && cmd.c_desired.is_finite()) {
            return Err(ControllerError::BadCommand);
        }
        if !(opts.theta_min > 0.0 && opts.theta_min < cmd.theta_hat) {
            return Err(ControllerError::ThetaMin);
        }
        if cmd.ramp_steps > MAX_RAMP_STEPS {
            return Err(ControllerError::RampTooLong);
        }
        let planner = robot.planner();
        let mut ramp = [(cmd.theta_hat, cmd.c_desired); MAX_RAMP_STEPS];
        for (i, slot) in ramp.iter_mut().enumerate().take(cmd.ramp_steps).skip(1) {
            let lam = cmd.lambda_of(i);
            if lam == cmd.step_length {
                continue;
            }
            if let Some(tm) = step_angle(&robot, lam) {
                let tp = robot.impact(tm).theta_plus;
                let c = constant_for_period(&planner, tp, tm, cmd.period).unwrap_or(cmd.c_desired);
                *slot = (tm, c);
            }
        }
        Ok(SagittalController {
            phase: robot.phase(),
            planner,
            robot,
            cmd,
            opts,
            ramp,
            c_step: cmd.c_desired,
            steps: 0,
            gain_scale: 1.0,
        })
    }

    /// The robot the controller models.
    pub fn robot(&self) -> &W {
        &self.robot
    }

    /// The command.
    pub fn command(&self) -> &GaitCommand {
        &self.cmd
    }

    /// The options.
    pub fn options(&self) -> &ControllerOptions {
        &self.opts
    }

    /// Scale the impact gain the stabiliser predicts with, H → k H (1 at construction): for a
    /// plant whose impacts keep more or less of θ̇ than the model's, with k measured there (the
    /// whole robot in 3-D, whose lateral velocity at the contact changes the sagittal one).
    /// Ignored unless finite and positive.
    pub fn set_gain_scale(&mut self, k: f64) {
        if k.is_finite() && k > 0.0 {
            self.gain_scale = k;
        }
    }

    /// The factor the predicted impact gain is scaled by.
    pub fn gain_scale(&self) -> f64 {
        self.gain_scale
    }

    /// The constant aimed at for step i (Eq. 44 for (Tᵈ, λᵢ)).
    pub fn target_of(&self, i: usize) -> f64 {
        if self.cmd.lambda_of(i) == self.cmd.step_length || i >= self.cmd.ramp_steps {
            return self.cmd.c_desired;
        }
        self.ramp[i].1
    }

    /// The nominal step angle θ⁻ᵢ of step i (θ̂ from the ramp's end on).
    pub fn nominal_of(&self, i: usize) -> f64 {
        if self.cmd.lambda_of(i) == self.cmd.step_length || i >= self.cmd.ramp_steps {
            return self.cmd.theta_hat;
        }
        self.ramp[i].0
    }

    /// The PDAC constant of a measured state, C = ½P² − D(θ) with P the angular momentum about
    /// the stance foot (Eq. 40).
    pub fn measured_constant(&self, q: &[f64; N], qd: &[f64; N]) -> f64 {
        let p = passive_momentum(&self.robot.full(), self.robot.passive(), q, qd);
        0.5 * p * p - self.phase.d(self.robot.theta_of_q(q))
    }

    /// The stabiliser's step angle for step `i` that starts with constant `c` (Eqs. 47-48),
    /// and whether it was clamped; `None` if no step angle is reachable.
    pub fn choose_step(&self, i: usize, c: f64) -> Option<(Option<Clamp>, f64)> {
        let nominal = self.nominal_of(i).max(self.opts.theta_min);
        let c_target = self.target_of(i + 1);
        let (gain, k) = (self.opts.gain, self.gain_scale);
        let choice = stabilising_step_mapped(
            &self.planner,
            |t| {
                let (tp, h) = gain.at(&self.robot, t);
                (tp, k * h)
            },
            c,
            c_target,
            self.opts.theta_min,
            nominal,
        )
        .ok()?;
        Some(match choice {
            StepChoice::Exact(t) => (None, t),
            StepChoice::Clamped {
                why: Clamp::TooLittleEnergy,
                theta,
            } if self.opts.max_gain_when_short => (
                Some(Clamp::TooLittleEnergy),
                self.max_gain_step(c).unwrap_or(theta),
            ),
            StepChoice::Clamped { why, theta } => (Some(why), theta),
        })
    }

    /// The constant after the step that starts with constant `c` and ends at θ⁻ = `theta`
    /// (the reduced prediction of Eqs. 39-40).
    pub fn constant_after(&self, c: f64, theta: f64) -> Option<f64> {
        let v = self.planner.f(theta, c)?;
        let (theta_plus, h) = self.opts.gain.at(&self.robot, theta);
        Some(
            self.planner
                .pdac_constant(theta_plus, self.gain_scale * h * v),
        )
    }

    /// The step angle in [θ_min, RANGE.1] that maximises the constant after the impact for a
    /// step with constant `c`. `None` if no angle is reached.
    pub fn max_gain_step(&self, c: f64) -> Option<f64> {
        let theta_max = self.planner.range().1;
        let (t, v) = minimise(
            |t| self.constant_after(c, t).map_or(f64::INFINITY, |v| -v),
            self.opts.theta_min,
            theta_max,
        );
        v.is_finite().then_some(t)
    }

    /// At a foot contact (or the start): the constant measured just after the impact, `c`;
    /// returns the plan of the step that begins. `None` if no step angle is reachable (the
    /// robot cannot take another step: a fall the caller handles).
    pub fn on_contact(&mut self, c: f64) -> Option<StepPlan> {
        let i = self.steps + 1;
        let (clamped, theta_minus) = self.choose_step(i, c)?;
        self.steps = i;
        self.c_step = c;
        Some(StepPlan {
            step: i,
            theta_minus,
            c_target: self.target_of(i + 1),
            c,
            clamped,
        })
    }

    /// The active joints' torques at a measured state, clipped to the torque limit, with the
    /// largest before clipping; τ_p = 0. The velocity servos track F with the step's constant
    /// (raised where needed to the least that defines F at every joint); `None` where the servo
    /// law is undefined (a joint's fᵢ⁻¹ outside the range, a singular passive row).
    pub fn servo_with_peak(&self, q: &[f64; N], qd: &[f64; N]) -> Option<([f64; N], f64)> {
        let p = self.robot.passive();
        let theta = self.robot.theta_of_q(q);
        let raw = match self.opts.servo {
            ServoLaw::Velocity { kv, connection } => {
                let mut gains = [connection; N];
                gains[p] = 0.0;
                let want = velocity_targets(&self.phase, self.c_step, p, q, theta, &gains)?;
                let m = self.robot.full().mass_matrix(q);
                let mut raw = [0.0; N];
                for i in 0..N {
                    if i != p {
                        raw[i] = kv * m[i][i] * (want[i] - qd[i]);
                    }
                }
                raw
            }
            ServoLaw::ComputedTorque(gains) => {
                computed_torque(&self.robot.full(), &self.phase, p, q, qd, theta, gains)?
            }
        };
        let mut peak = 0.0f64;
        let mut tau = [0.0; N];
        for i in 0..N {
            if i != p {
                peak = peak.max(libm::fabs(raw[i]));
                tau[i] = raw[i].clamp(-self.opts.torque_limit, self.opts.torque_limit);
            }
        }
        Some((tau, peak))
    }

    /// [`SagittalController::servo_with_peak`] without the peak.
    pub fn servo(&self, q: &[f64; N], qd: &[f64; N]) -> Option<[f64; N]> {
        self.servo_with_peak(q, qd).map(|(t, _)| t)
    }
}

/// θ̇ᵢᵈ of Eqs. (13)-(16) with the constant raised, where needed, to the least one that defines
/// F at every active joint's θᵢ′ (the servo then asks for θ̇ᵢ′ = 0 instead of failing). `None`
/// if a joint's fᵢ⁻¹ is outside the range.
pub fn velocity_targets<P: ReducedModel<N>, const N: usize>(
    phase: &P,
    c: f64,
    passive: usize,
    q: &[f64; N],
    theta: f64,
    gains: &[f64; N],
) -> Option<[f64; N]> {
    if let Some(v) = desired_joint_velocities(phase, c, passive, q, theta, gains) {
        return Some(v);
    }
    let dq = phase.dq_dtheta(theta);
    // F at the measured θ too, where a joint that is not monotone reads it.
    let mut c_eff = c.max(-phase.d(theta));
    for i in 0..N {
        if dq[i] != 0.0 && phase.monotone(i) {
            let ti = phase.theta_of(i, q[i])?;
            c_eff = c_eff.max(-phase.d(ti));
        }
    }
    desired_joint_velocities(phase, c_eff, passive, q, theta, gains)
}
