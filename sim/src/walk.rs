//! The walk: a commanded (Tᵈ, λᵈ) run through the gait design once, the start procedure, and
//! step after step of plant + step-length stabiliser (paper Secs. 3.1.4-3.1.5, 4.2).
//!
//! - **Gait design.** The trunk lean γ is the robot's own (`pitch_hip_trunk` of the emitted
//!   parameters): C^d solves Eq. (44) for it (`constant_for_period` on [−θ̂, θ̂]). The γ that
//!   makes the command exactly periodic (Eqs. 44-45, `design_gait`) is computed too and
//!   reported beside it; with [`WalkOptions::design_gamma`] the robot's γ is replaced by it.
//! - **Start (Sec. 4.2).** The desired step length is ramped over the first `ramp_steps` steps,
//!   λᵢ = λᵈ·min(1, i/ramp_steps); the constant the stabiliser aims at for step i is Eq. (44)'s
//!   C for (Tᵈ, λᵢ) (C^d from step `ramp_steps` on). The robot starts on the interlock at the
//!   top of its pendulum (θ* = argmin D on [−θ̂, θ̂]) with a small forward θ̇ (default
//!   0.05 rad/s): it has almost no energy, the stabiliser clamps to its shortest step
//!   (`theta_min`, millimetres) and gains energy from the trunk lean step by step.
//! - **Each step.** Knowing the step's constant ᵢC (measured just after the impact that began
//!   it), the stabiliser (Eqs. 47-48) chooses the step angle θ⁻ after which the next constant
//!   is the target; the plant runs to θ⁻, the impact gives the next constant.
//!
//! On the reduced plant the walk settles dead-beat on the command (λ = 0.15 m, T = 0.7 s from
//! step 8). On the full plant with this library's defaults, the paper's controller
//! ([`FullSettings::default`](crate::plant::full::FullSettings): velocity servos, K_v = 600 s⁻¹,
//! connection gains k = 30 s⁻¹; [`WalkOptions::default`]: the paper's impact gain H_s), it
//! settles on λ ≈ 0.1550 m, T ≈ 0.7069 s: the servos' tracking error keeps the state a little
//! off the interlock, so the measured constant is not conserved within a step and the
//! stabiliser's reduced prediction misses by that much. The computed-torque servo with the exact
//! gain gives λ ≈ 0.1495 m, T ≈ 0.7025 s. `pdac walk`'s defaults are those last two (they walk
//! every shipped and example robot); `docs/CONTROLLER.md` tabulates both.

use pdac_runtime::ReducedModel;
use pdac_runtime::controller::{
    ControllerError, ControllerOptions, GaitCommand, MAX_RAMP_STEPS, SagittalController, ServoLaw,
    StepPlan,
};
use pdac_runtime::math::{Echo, Readable};
use pdac_runtime::sagittal::{
    self, Clamp, SagittalError, constant_for_period, constant_for_period_within, separatrix,
    stabilising_step_mapped,
};
use pdac_runtime::servo::ComputedTorqueGains;

use crate::plant::full::{FullPlant, FullSettings, Servo};
use crate::plant::reduced::{ImpactGain, ReducedPlant};
use crate::plant::{Contact, FallReason, Plant, Sample};
use crate::robot::{Walker, step_angle};

pub use crate::assess::{Assessment, assess};

/// The most steps a walk may have (`pdac walk --steps`, `--ramp-steps`; `pdac study --steps`
/// and a study's settings read back by `pdac study merge`). With `--out` the trajectory is kept
/// in memory to be written: some 500 samples a second of walking.
pub const MAX_STEPS: usize = 10_000;

/// The smallest integration step (s) of the command line (`--dt`) and of a study's settings: below
/// it a walk's time is spent in rounding.
pub const MIN_DT: f64 = 1e-6;

/// The most integration steps a walk of the command line may take, estimated before it starts
/// as steps × Tᵈ / dt (`pdac walk --steps --period --dt`, the ramp's steps among the steps;
/// `pdac study` per walk, at its Tᵈ of 0.7 s): about two minutes of the full plant on the
/// reference robot (10⁴ steps of 0.7 s at dt = 1 µs, 7·10⁹ integration steps, would take
/// 80 minutes).
pub const MAX_INTEGRATION_STEPS: f64 = 2e8;

/// The estimate [`MAX_INTEGRATION_STEPS`] bounds: steps × period / dt.
pub fn integration_steps(steps: usize, period: f64, dt: f64) -> f64 {
    steps as f64 * period / dt
}

/// Which plant to walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlantKind {
    /// The reduced target dynamics and the reduced impact map.
    Reduced,
    /// The full Lagrangian dynamics with servos and the rigid impact.
    Full,
}

/// The walking command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Desired foot-contact period Tᵈ (s).
    pub period: f64,
    /// Desired step length λᵈ (m).
    pub step_length: f64,
    /// Number of steps to walk.
    pub steps: usize,
    /// Steps over which the desired step length is ramped up to λᵈ (0: no ramp).
    pub ramp_steps: usize,
}

impl Default for Command {
    fn default() -> Self {
        Command {
            period: 0.7,
            step_length: 0.15,
            steps: 25,
            ramp_steps: 5,
        }
    }
}

/// The parameter that gait design solves for, and the interval it is searched on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeParameter {
    /// Its index among the robot's parameters ([`Walker::parameter_name`]).
    pub index: usize,
    /// The search interval [lo, hi].
    pub range: (f64, f64),
}

impl FreeParameter {
    /// The free parameter of a robot by name: `range` if given, else the spec's `[gait] range`
    /// when `name` is the spec's `[gait] design`. `name = None`: the spec's `[gait]` itself.
    pub fn of<R: Walker<N>, const N: usize>(
        robot: &R,
        name: Option<&str>,
        range: Option<(f64, f64)>,
    ) -> Result<FreeParameter, WalkError> {
        let spec = robot.design_parameter();
        let name = match (name, spec) {
            (Some(n), _) => n,
            (None, Some((n, _))) => n,
            (None, None) => {
                return Err(WalkError::NoDesignParameter {
                    robot: robot.name().to_string(),
                });
            }
        };
        let index = (0..robot.parameter_count())
            .find(|&i| robot.parameter_name(i) == Some(name))
            .ok_or_else(|| {
                let names: Vec<&str> = (0..robot.parameter_count())
                    .filter_map(|i| robot.parameter_name(i))
                    .collect();
                WalkError::BadCommand(format!(
                    "'{name}' is not a parameter of '{}' (its parameters: {})",
                    robot.name(),
                    names.join(", ")
                ))
            })?;
        let range = match (range, spec) {
            (Some(r), _) => r,
            (None, Some((n, r))) if n == name => r,
            _ => {
                return Err(WalkError::NoSearchInterval {
                    name: name.to_string(),
                });
            }
        };
        if !(range.0.is_finite() && range.1.is_finite() && range.0 < range.1) {
            return Err(WalkError::BadCommand(format!(
                "the search interval of '{name}' must be finite with LO < HI, got [{}, {}]",
                Echo(range.0),
                Echo(range.1)
            )));
        }
        Ok(FreeParameter { index, range })
    }

    /// The parameter's name.
    pub fn name<'r, R: Walker<N>, const N: usize>(&self, robot: &'r R) -> &'r str {
        robot.parameter_name(self.index).unwrap_or("?")
    }
}

/// Options of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkOptions {
    /// The impact gain of the reduced plant and of the stabiliser's prediction.
    pub gain: ImpactGain,
    /// The shortest step angle the stabiliser may choose (rad).
    pub theta_min: f64,
    /// The start: θ₀ (`None`: θ* = argmin D on [−θ̂, θ̂]).
    pub start_theta: Option<f64>,
    /// The start: θ̇₀ (rad/s).
    pub start_theta_dot: f64,
    /// Start on the designed gait instead (the paper's start, Sec. 4.2, is from near rest): at
    /// θ⁺ of the command with θ̇ = F(θ⁺; Cᵈ), the state just after a periodic step's impact.
    /// For robots whose energy source is weak (a walker without a trunk on a slight slope) the start from rest
    /// takes tens of steps to gain Cᵈ. There is then no ramp (the command's `ramp_steps` is
    /// taken as 0).
    pub start_on_gait: bool,
    /// Replace the free parameter's value (by default the spec's `[gait] design`, the
    /// reference robot's trunk lean γ) by the one that makes the command periodic.
    pub design_gamma: bool,
    /// The parameter gait design solves for and its search interval (`None`: the spec's
    /// `[gait]`).
    pub free: Option<FreeParameter>,
    /// When Eq. (47) has no solution because the step has too little energy, take the step
    /// angle that maximises the next constant (the largest energy gain: the trunk lean's gain
    /// D(θ) − D(−θ) against the impact's loss) instead of the runtime's clamp to `theta_min`.
    pub max_gain_when_short: bool,
    /// The reduced plant's RK4 step (s).
    pub reduced_dt: f64,
    /// The full plant's settings.
    pub full: FullSettings,
    /// Record every this many integration steps (0: one sample every
    /// [`RECORD_INTERVAL_REDUCED`] or [`RECORD_INTERVAL_FULL`] of simulated time, whatever the
    /// integration step; the full plant's own `record_every` is then not used).
    pub record_every: usize,
}

impl Default for WalkOptions {
    fn default() -> Self {
        WalkOptions {
            gain: ImpactGain::Paper,
            theta_min: 0.005,
            start_theta: None,
            start_theta_dot: 0.05,
            start_on_gait: false,
            design_gamma: false,
            free: None,
            max_gain_when_short: true,
            reduced_dt: 1e-3,
            full: FullSettings::default(),
            record_every: 0,
        }
    }
}

/// Where a walk's free parameter comes from; in the JSON (and the table) by its name:
/// `"robot"` or `"designed"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GammaSource {
    /// The robot's own value.
    Robot,
    /// Designed for the command (Eqs. 44-45).
    Designed,
}

impl GammaSource {
    /// The name (the JSON's).
    pub fn name(self) -> &'static str {
        match self {
            GammaSource::Robot => "robot",
            GammaSource::Designed => "designed",
        }
    }
}

impl std::fmt::Display for GammaSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The gait design used by a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// The free parameter's value walked with (the reference robot's trunk lean γ; the JSON
    /// key `gamma` keeps its name).
    pub gamma: f64,
    /// Where `gamma` comes from (the JSON's `gamma_source`).
    pub gamma_source: GammaSource,
    /// The value that makes the command periodic (Eqs. 44-45), if found.
    pub gamma_periodic: Option<f64>,
    /// The free parameter (`None`: the robot has none and was walked as it is).
    pub free: Option<FreeParameter>,
    /// C^d for `gamma` (Eq. 44), D(0) = 0 convention.
    pub c_desired: f64,
    /// θ⁻ of the command: the step angle whose step length is λᵈ (Eq. 43).
    pub theta_hat: f64,
    /// θ⁺ of the command: where the next step starts after the impact at θ̂ (−θ̂ for the
    /// paper's mirror interlock).
    pub theta_plus: f64,
    /// The impact gain at θ̂.
    pub gain: f64,
    /// Eq. (45)'s residual C⁺ − C at C^d with `gamma` (zero for an exactly periodic gait).
    pub periodicity_residual: f64,
}

/// How well the designed gait fits what the method assumes at its contact:
/// reported, not refused, since even the paper's interlock is not impact invariant on a slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactFit {
    /// The swing contact's height above the stance contact at θ̂ (m): 0 when the swing foot
    /// reaches level ground exactly at the step's end; > 0 it lands in the air, < 0 below.
    pub swing_height: f64,
    /// The relabelled configuration after the full rigid impact at θ̂, off the interlock at its
    /// own θ⁺: the largest |q⁺ᵢ − fᵢ(θ⁺)| (rad, or m for a prismatic joint). 0 when the
    /// relabelling maps the interlock onto itself (impact invariance, positions).
    pub position_offset: f64,
    /// The relabelled velocities after the rigid impact, off the interlock's direction f′(θ⁺)
    /// (their component across it), relative to their size: 0 when the impact leaves the robot
    /// on the interlock (impact invariance, velocities).
    pub velocity_offset: f64,
}

/// The [`ContactFit`] of the gait `design` of `robot` (the designed robot): the rigid impact
/// of the state at θ̂ with θ̇ = F(θ̂) at C^d, relabelled. `None` if that state or its impact is
/// undefined.
pub fn contact_fit<R: Walker<N>, const N: usize>(robot: &R, design: &Design) -> Option<ContactFit> {
    let phase = robot.phase();
    let th = design.theta_hat;
    let q = phase.q(th);
    let td = phase.f(th, design.c_desired)?;
    let dq = phase.dq_dtheta(th);
    let qd: [f64; N] = core::array::from_fn(|i| dq[i] * td);
    let imp = robot.rigid_impact(&q, &qd)?;
    let tp = robot.theta_of_q(&imp.q_relabelled);
    let on = phase.q(tp);
    let position_offset = (0..N)
        .map(|i| (imp.q_relabelled[i] - on[i]).abs())
        .fold(0.0, f64::max);
    let f = phase.dq_dtheta(tp);
    let v = imp.qd_relabelled;
    let ff: f64 = f.iter().map(|x| x * x).sum();
    let along = f.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>() / ff;
    let across = (0..N)
        .map(|i| (v[i] - along * f[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let size = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let fit = ContactFit {
        swing_height: robot.swing_height(&q),
        position_offset,
        velocity_offset: if size > 0.0 { across / size } else { 0.0 },
    };
    [fit.swing_height, fit.position_offset, fit.velocity_offset]
        .iter()
        .all(|x| x.is_finite())
        .then_some(fit)
}

/// Why no value of the free parameter makes a command periodic, with what is feasible.
#[derive(Debug, Clone, PartialEq)]
pub struct Infeasible {
    /// The free parameter's name.
    pub name: String,
    /// The interval searched.
    pub range: (f64, f64),
    /// The sub-interval (of the grid points) where a periodic gait of the commanded step
    /// length exists at all (Eq. 45's constant above the separatrix), if any.
    pub feasible: Option<(f64, f64)>,
    /// The periods those gaits have, shortest and longest (s).
    pub periods: Option<(f64, f64)>,
}

impl std::fmt::Display for Infeasible {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no value of '{}' in [{}, {}] makes the command a periodic gait",
            self.name,
            Echo(self.range.0),
            Echo(self.range.1)
        )?;
        match (self.feasible, self.periods) {
            (Some((a, b)), Some((t0, t1))) => write!(
                f,
                "; gaits of this step length exist for '{}' in [{}, {}], with periods from {} s \
                 to {} s",
                self.name,
                Readable(a),
                Readable(b),
                Readable(t0),
                Readable(t1)
            ),
            _ => write!(
                f,
                "; no value there gives a periodic gait of this step length at all (the impact \
                 takes more energy than the step can gain)"
            ),
        }
    }
}

/// One step of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepRecord {
    /// Step number (1-based).
    pub step: usize,
    /// Step length: the swing foot's x at contact (m).
    pub step_length: f64,
    /// Time since the previous contact (or the start) (s).
    pub period: f64,
    /// The PDAC constant just before the impact ending the step (measured).
    pub c_before: f64,
    /// The PDAC constant just after it (measured): the next step's constant.
    pub c_after: f64,
    /// The constant the stabiliser aimed at for the next step.
    pub c_target: f64,
    /// step_length / period (m/s).
    pub velocity: f64,
    /// Time of the contact (s).
    pub time: f64,
    /// θ⁻ chosen by the stabiliser.
    pub theta_minus: f64,
    /// θ̇ just after the impact.
    pub theta_dot_plus: f64,
    /// `None` if Eq. (47) was solved; else which way it was out of reach.
    pub clamped: Option<Clamp>,
    /// Full plant: the impact pushes and the old stance foot lifts off.
    pub impact_admissible: bool,
    /// Full plant: the largest servo torque of the step before clipping (N·m).
    pub peak_torque: f64,
}

impl StepRecord {
    /// The record of step `step`, ended by `contact`, begun at `t_prev`.
    pub fn of_contact(
        step: usize,
        contact: &crate::plant::Contact,
        t_prev: f64,
        c_target: f64,
        clamped: Option<Clamp>,
    ) -> Self {
        let period = contact.t - t_prev;
        StepRecord {
            step,
            step_length: contact.step_length,
            period,
            c_before: contact.c_before,
            c_after: contact.c_after,
            c_target,
            velocity: if period > 0.0 {
                contact.step_length / period
            } else {
                0.0
            },
            time: contact.t,
            theta_minus: contact.theta_minus,
            theta_dot_plus: contact.theta_dot_plus,
            clamped,
            impact_admissible: contact.impact_admissible,
            peak_torque: contact.peak_torque,
        }
    }
}

/// The stability of the reduced plant's step-to-step map of the PDAC constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stability {
    /// The fixed point of the stabilised map Cᵢ → Cᵢ₊₁ (Eqs. 47-48 choosing each step).
    pub fixed_point_c: f64,
    /// Its derivative there, by central differences (0: dead-beat).
    pub eigenvalue: f64,
    /// The fixed point of the map with the step fixed at θ̂ (no stabiliser).
    pub open_loop_fixed_point_c: f64,
    /// Its derivative α = (H M(−θ̂)/M(θ̂))² (by central differences).
    pub open_loop_eigenvalue: f64,
}

/// A finished (or fallen) walk.
#[derive(Debug, Clone)]
pub struct Walk<const N: usize> {
    /// The plant walked.
    pub plant: PlantKind,
    /// The command.
    pub command: Command,
    /// The gait design.
    pub design: Design,
    /// One record per completed step.
    pub steps: Vec<StepRecord>,
    /// Why the walk ended early, if it did.
    pub fell: Option<FallReason>,
    /// The recorded trajectory.
    pub trace: Vec<Sample<N>>,
    /// The reduced map's stability at the design, if computable.
    pub stability: Option<Stability>,
    /// Joint names in q order.
    pub joints: [String; N],
}

/// Why a walk could not start. The messages name the command's settings, not the flags of a
/// command line that sets them (the CLI adds those when it renders the error).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WalkError {
    /// The command is not a valid one for this robot (a parameter that cannot be set, an
    /// impact leaving the interlock's range, …): the sentence says why.
    #[error("{0}")]
    BadCommand(String),
    /// The command's period is not positive (or not finite).
    #[error("the period must be positive, got {}", Echo(*.0))]
    Period(f64),
    /// The commanded step length is longer than any step on the interlock's range.
    #[error(
        "the step length {} m is not reached on the interlock's range [{}, {}] rad (the longest \
         step there is {} m)",
        Echo(*step_length), range.0, range.1, Readable(*longest)
    )]
    StepNotReached {
        /// The commanded step length (m).
        step_length: f64,
        /// The interlock's range of θ (rad).
        range: (f64, f64),
        /// The longest step on it (m).
        longest: f64,
    },
    /// The feet have no finite position at the end of the interlock's range, so no step length
    /// can be reached.
    #[error(
        "the step length {} m: the robot's feet have no finite position at the end of the \
         interlock's range (theta = {hi} rad): a parameter far out of any robot's range?",
        Echo(*step_length)
    )]
    FeetNotFinite {
        /// The commanded step length (m).
        step_length: f64,
        /// The end of the range (rad).
        hi: f64,
    },
    /// Gait design was asked for, but no free parameter is named and the spec has no `[gait]`
    /// design parameter.
    #[error(
        "the spec of '{robot}' has no [gait] design parameter: name the free parameter (and its \
         search interval)"
    )]
    NoDesignParameter {
        /// The robot's name.
        robot: String,
    },
    /// The free parameter has no search interval: the spec's `[gait]` names another one.
    #[error("no search interval for '{name}': the spec's [gait] names another parameter; give one")]
    NoSearchInterval {
        /// The free parameter.
        name: String,
    },
    /// The command's ramp is longer than the controller allows.
    #[error("the ramp must be at most {max} steps, got {steps}")]
    RampTooLong {
        /// The ramp asked for.
        steps: usize,
        /// The longest one.
        max: usize,
    },
    /// The 3-D walk's foot width is outside (0, 0.5) m.
    #[error("the foot width must be in (0, 0.5) m, got {0}")]
    FootWidth(f64),
    /// The gait design failed.
    #[error("gait design failed: {0}")]
    Design(SagittalError),
    /// No value of the free parameter makes the command periodic.
    #[error("{0}")]
    Infeasible(Infeasible),
}

/// A sentence for a controller error (its `Display`).
pub fn sagittal_sentence(e: &SagittalError) -> String {
    e.to_string()
}

/// The command's step on a robot: θ⁻ with step length λᵈ (Eq. 43), θ⁺ after the impact there
/// and the impact gain `gain` at θ⁻ (the paper's H_s by default).
fn command_step<R: Walker<N>, const N: usize>(
    robot: &R,
    step_length: f64,
    gain: ImpactGain,
) -> Result<(f64, f64, f64), WalkError> {
    let (lo, hi) = robot.phase().range();
    let theta_minus = step_angle(robot, step_length).ok_or_else(|| {
        let longest = robot.step_length_at(hi);
        if longest.is_finite() {
            WalkError::StepNotReached {
                step_length,
                range: (lo, hi),
                longest,
            }
        } else {
            WalkError::FeetNotFinite { step_length, hi }
        }
    })?;
    let (theta_plus, h) = gain.at(robot, theta_minus);
    if !(lo..=hi).contains(&theta_plus) || !h.is_finite() {
        return Err(WalkError::BadCommand(
            if theta_plus.is_finite() && h.is_finite() {
                format!(
                    "after the impact at theta = {} rad the next step would start at theta = {} \
                 rad (gain {}), outside the interlock's range [{lo}, {hi}]",
                    Readable(theta_minus),
                    Readable(theta_plus),
                    Readable(h)
                )
            } else {
                format!(
                    "the impact at theta = {} rad is not finite (the next step's theta+ {}, the \
                 gain {}): a parameter far out of any robot's range?",
                    Readable(theta_minus),
                    Readable(theta_plus),
                    Readable(h)
                )
            },
        ));
    }
    Ok((theta_minus, theta_plus, h))
}

/// The robot with parameter `free` set to `value`.
fn with_value<R: Walker<N>, const N: usize>(
    robot: &R,
    free: &FreeParameter,
    value: f64,
) -> Result<R, WalkError> {
    let mut r = robot.clone();
    let name = free.name(robot).to_string();
    r.set_parameter(&name, value)
        .map_err(|e| WalkError::BadCommand(format!("cannot set '{name}': {e}")))?;
    Ok(r)
}

/// The most evaluations of M, G and D that one gait design ([`design_parameter`]: Eq. 44 at the
/// 65 grid values and Brent's iterations, and the feasibility scan) makes together. The shipped
/// robots need up to 1.1·10⁷ (a period no gait of the step has, every value scanned to the
/// separatrix); a walk's design some 10⁶. About 10 s on a robot interpreted from its tapes, a
/// second on emitted code; beyond it the design is [`SagittalError::Budget`].
pub const DESIGN_EVALUATIONS: usize = 30_000_000;

/// Eq. (45)'s residual for the command with the free parameter at `value`, and what it needs;
/// Eq. (44) within what is left of the design's `budget`.
fn eq45<R: Walker<N>, const N: usize>(
    robot: &R,
    free: &FreeParameter,
    value: f64,
    cmd: &Command,
    gain: ImpactGain,
    budget: &mut usize,
) -> Result<f64, Option<SagittalError>> {
    let r = with_value(robot, free, value).map_err(|_| None)?;
    let (tm, tp, h) = command_step(&r, cmd.step_length, gain).map_err(|_| None)?;
    let phase = r.planner();
    let c = match constant_for_period_within(&phase, tp, tm, cmd.period, budget) {
        Ok(c) => c,
        Err(e @ SagittalError::Budget { .. }) => return Err(Some(e)),
        Err(_) => return Err(None),
    };
    sagittal::periodicity_residual_at(&phase, tm, tp, h, c).ok_or(None)
}

/// The value of the free parameter that makes the command periodic (Eqs. 44-45): Eq. (45)'s
/// residual at Eq. (44)'s C, on a 64-interval grid over the search interval, the sign change
/// nearest the robot's own value refined by Brent's method. When there is none, what is
/// feasible: where Eq. (45) alone has a gait of the commanded step length, and its periods.
pub fn design_parameter<R: Walker<N>, const N: usize>(
    robot: &R,
    free: &FreeParameter,
    cmd: &Command,
    gain: ImpactGain,
) -> Result<f64, WalkError> {
    const K: usize = 64;
    let (lo, hi) = free.range;
    let at = |i: usize| lo + (hi - lo) * i as f64 / K as f64;
    let own = robot.parameter(free.name(robot)).unwrap_or(0.5 * (lo + hi));
    let mut budget = DESIGN_EVALUATIONS;
    let mut values: Vec<Option<f64>> = Vec::with_capacity(K + 1);
    for i in 0..=K {
        values.push(match eq45(robot, free, at(i), cmd, gain, &mut budget) {
            Ok(v) => Some(v),
            Err(Some(e)) => return Err(WalkError::Design(e)),
            Err(None) => None,
        });
    }
    let mut best: Option<(usize, f64)> = None;
    for i in 0..K {
        if let (Some(a), Some(b)) = (values[i], values[i + 1])
            && (a == 0.0 || a.signum() != b.signum())
        {
            let dist = (0.5 * (at(i) + at(i + 1)) - own).abs();
            if best.is_none_or(|(_, d)| dist < d) {
                best = Some((i, dist));
            }
        }
    }
    if let Some((i, _)) = best {
        let (a, b) = (at(i), at(i + 1));
        if values[i] == Some(0.0) {
            return Ok(a);
        }
        let mut out_of_budget = None;
        let root = pdac_runtime::roots::brent(
            |v| match eq45(robot, free, v, cmd, gain, &mut budget) {
                Ok(r) => Some(r),
                Err(e) => {
                    out_of_budget = out_of_budget.or(e);
                    None
                }
            },
            a,
            b,
            1e-13,
        );
        return match (root, out_of_budget) {
            (_, Some(e)) => Err(WalkError::Design(e)),
            (r, None) => r.map_err(|e| WalkError::Design(e.into())),
        };
    }
    // Infeasible: where a gait of this step length exists at all, and its periods.
    let mut feasible: Option<(f64, f64)> = None;
    let mut periods: Option<(f64, f64)> = None;
    for i in 0..=K {
        let v = at(i);
        let Ok(r) = with_value(robot, free, v) else {
            continue;
        };
        let Ok((tm, tp, h)) = command_step(&r, cmd.step_length, gain) else {
            continue;
        };
        let phase = r.planner();
        let Ok(c) = sagittal::periodic_constant_at(&phase, tm, tp, h) else {
            continue;
        };
        let t = match sagittal::period_within(&phase, c, tp, tm, &mut budget) {
            Ok(t) => t,
            Err(e @ SagittalError::Budget { .. }) => return Err(WalkError::Design(e)),
            Err(_) => continue,
        };
        feasible = Some(feasible.map_or((v, v), |(a, b)| (a.min(v), b.max(v))));
        periods = Some(periods.map_or((t, t), |(a, b)| (a.min(t), b.max(t))));
    }
    Err(WalkError::Infeasible(Infeasible {
        name: free.name(robot).to_string(),
        range: free.range,
        feasible,
        periods,
    }))
}

/// The gait design of a command for a robot (see the module doc): the free parameter is the
/// spec's `[gait] design` (the reference robot's trunk lean) unless `opts.free` names another.
pub fn design<R: Walker<N>, const N: usize>(
    robot: &R,
    cmd: &Command,
    design_gamma: bool,
) -> Result<(R, Design), WalkError> {
    design_with(robot, cmd, design_gamma, None, ImpactGain::Paper)
}

/// [`design`] with the free parameter given (`None`: the spec's `[gait]`, if it has one; a
/// robot without one is walked as it is, and asking to design it is an error) and the impact
/// gain of Eq. (45) (the walk's: the one the stabiliser predicts with).
pub fn design_with<R: Walker<N>, const N: usize>(
    robot: &R,
    cmd: &Command,
    design_gamma: bool,
    free: Option<FreeParameter>,
    gain: ImpactGain,
) -> Result<(R, Design), WalkError> {
    if !(cmd.period > 0.0 && cmd.period.is_finite()) {
        return Err(WalkError::Period(cmd.period));
    }
    let free = match free {
        Some(f) => Some(f),
        None if robot.design_parameter().is_some() || design_gamma => {
            Some(FreeParameter::of(robot, None, None)?)
        }
        None => None,
    };
    command_step(robot, cmd.step_length, gain)?;
    let periodic = match &free {
        Some(f) if design_gamma => Some(design_parameter(robot, f, cmd, gain)?),
        Some(f) => design_parameter(robot, f, cmd, gain).ok(),
        None => None,
    };
    let (robot, source) = match (design_gamma, periodic, &free) {
        (true, Some(g), Some(f)) => (with_value(robot, f, g)?, GammaSource::Designed),
        _ => (robot.clone(), GammaSource::Robot),
    };
    let (theta_hat, theta_plus, h) = command_step(&robot, cmd.step_length, gain)?;
    let gain = h;
    let phase = robot.planner();
    let c = constant_for_period(&phase, theta_plus, theta_hat, cmd.period)
        .map_err(WalkError::Design)?;
    let residual = sagittal::periodicity_residual_at(&phase, theta_hat, theta_plus, gain, c)
        .unwrap_or(f64::NAN);
    let gamma = free
        .as_ref()
        .and_then(|f| robot.parameter(f.name(&robot)))
        .unwrap_or(f64::NAN);
    Ok((
        robot.clone(),
        Design {
            gamma,
            gamma_source: source,
            gamma_periodic: periodic,
            free,
            c_desired: c,
            theta_hat,
            theta_plus,
            gain,
            periodicity_residual: residual,
        },
    ))
}

/// The reduced step-to-step map of the constant: the constant after the step that starts
/// with constant `c` and ends at the stabiliser's choice for target `c_target` (or at
/// `fixed_theta`).
fn step_map<R: Walker<N>, const N: usize>(
    robot: &R,
    gain: ImpactGain,
    c: f64,
    c_target: f64,
    theta_min: f64,
    theta_nominal: f64,
    fixed_theta: Option<f64>,
) -> Option<f64> {
    let phase = robot.planner();
    let theta = match fixed_theta {
        Some(t) => t,
        None => stabilising_step_mapped(
            &phase,
            |t| gain.at(robot, t),
            c,
            c_target,
            theta_min,
            theta_nominal,
        )
        .ok()?
        .theta(),
    };
    let v = phase.f(theta, c)?;
    let (theta_plus, h) = gain.at(robot, theta);
    Some(phase.pdac_constant(theta_plus, h * v))
}

/// The stability of the reduced map at the design (see [`Stability`]).
pub fn stability<R: Walker<N>, const N: usize>(
    robot: &R,
    design: &Design,
    opts: &WalkOptions,
) -> Option<Stability> {
    let th = design.theta_hat;
    let cd = design.c_desired;
    let h = 1e-4 * (1.0 + cd.abs());
    let s = |c: f64| step_map(robot, opts.gain, c, cd, opts.theta_min, th, None);
    let s0 = |c: f64| step_map(robot, opts.gain, c, cd, opts.theta_min, th, Some(th));
    let fixed = s(cd)?;
    let eig = (s(cd + h)? - s(cd - h)?) / (2.0 * h);
    let phase = robot.planner();
    let g = opts.gain.gain(robot, th);
    let open_fixed =
        sagittal::periodic_constant_at(&phase, th, opts.gain.at(robot, th).0, g).ok()?;
    let open_eig = (s0(open_fixed + h)? - s0(open_fixed - h)?) / (2.0 * h);
    Some(Stability {
        fixed_point_c: fixed,
        eigenvalue: eig,
        open_loop_fixed_point_c: open_fixed,
        open_loop_eigenvalue: open_eig,
    })
}

/// Walk a robot: design, start, then `cmd.steps` steps (or until it falls).
pub fn walk<R: Walker<N>, const N: usize>(
    robot: &R,
    kind: PlantKind,
    cmd: &Command,
    opts: &WalkOptions,
) -> Result<Walk<N>, WalkError> {
    walk_with_progress(robot, kind, cmd, opts, |_| {})
}

/// [`walk`], calling `progress(step)` after each completed step.
pub fn walk_with_progress<R: Walker<N>, const N: usize>(
    robot: &R,
    kind: PlantKind,
    cmd: &Command,
    opts: &WalkOptions,
    progress: impl FnMut(usize),
) -> Result<Walk<N>, WalkError> {
    walk_on_plant(robot, None, kind, cmd, opts, progress)
}

/// [`walk_with_progress`] on a plant whose parameters differ from the controller's model
/// (`plant`; `None`: the controller's model, after the gait design): the controller designs,
/// plans and servos with `robot`, the plant integrates, impacts and measures with `plant`.
pub fn walk_on_plant<R: Walker<N>, const N: usize>(
    robot: &R,
    plant_robot: Option<&R>,
    kind: PlantKind,
    cmd: &Command,
    opts: &WalkOptions,
    progress: impl FnMut(usize),
) -> Result<Walk<N>, WalkError> {
    let (robot, design) = design_with(robot, cmd, opts.design_gamma, opts.free, opts.gain)?;
    // On the gait from the start, there is nothing to ramp up.
    let cmd = &Command {
        ramp_steps: if opts.start_on_gait {
            0
        } else {
            cmd.ramp_steps
        },
        ..*cmd
    };
    let plant_robot = plant_robot.cloned().unwrap_or_else(|| robot.clone());
    let phase = robot.phase();
    let th = design.theta_hat;
    let (theta0, theta_dot0) = if opts.start_on_gait {
        let tp = design.theta_plus;
        let v = robot.planner().f(tp, design.c_desired).ok_or_else(|| {
            WalkError::BadCommand(format!(
                "the designed gait is not defined at theta+ = {} rad (C^d = {})",
                Readable(tp),
                Readable(design.c_desired)
            ))
        })?;
        (tp, v)
    } else {
        let t0 = opts
            .start_theta
            .unwrap_or_else(|| separatrix(&phase, design.theta_plus, th).0);
        (t0, opts.start_theta_dot)
    };
    let mut plant = make_plant(&robot, &plant_robot, kind, theta0, theta_dot0, opts);
    let mut ctl = controller(&robot, cmd, &design, opts)?;
    let mut trace = vec![plant.sample(1)];
    let first = ctl.on_contact(plant.measured_constant());
    let (records, fell) = step_loop(
        plant.as_mut(),
        &mut ctl,
        first,
        cmd.steps,
        &mut trace,
        plan_step,
        |_, _, _, _| Ok(()),
        progress,
    );
    let steps = records.into_iter().map(|(r, ())| r).collect();
    let stability = stability(&robot, &design, opts);
    Ok(Walk {
        plant: kind,
        command: *cmd,
        design,
        steps,
        fell,
        trace,
        stability,
        joints: robot.joint_names().map(String::from),
    })
}

/// The controller's update at a contact (Fig. 9): the stabiliser's plan of the next step from
/// the constant measured after the impact.
pub(crate) fn plan_step<R: Walker<N>, const N: usize>(
    contact: &Contact,
    ctl: &mut SagittalController<R, N>,
) -> Option<StepPlan> {
    ctl.on_contact(contact.c_after)
}

/// The one step loop of every walk (the sagittal one and the 3-D one): the plant to the step
/// angle of the step's plan (`first`, for step 1), then at the contact the controller's update
/// for the next step (Fig. 9: the impact's constant, the stabiliser's step angle), then
/// `at_contact(i, contact, t_start, next)` for what else happens there (the 3-D walk's lateral
/// plane; `t_start` is when step i began), whose result is kept with the step's record. Ends
/// after `steps` steps or at the first fall (the stabiliser finding no step angle is one).
/// `plan(contact, ctl)` is the controller's update at each contact: [`plan_step`] for the
/// planar walks; the spatial walk adapts the controller to what the contact measured first.
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_loop<R: Walker<N>, T, const N: usize>(
    plant: &mut dyn Plant<N>,
    ctl: &mut SagittalController<R, N>,
    first: Option<StepPlan>,
    steps: usize,
    trace: &mut Vec<Sample<N>>,
    mut plan_next: impl FnMut(&Contact, &mut SagittalController<R, N>) -> Option<StepPlan>,
    mut at_contact: impl FnMut(usize, &Contact, f64, Option<&StepPlan>) -> Result<T, FallReason>,
    mut progress: impl FnMut(usize),
) -> (Vec<(StepRecord, T)>, Option<FallReason>) {
    let mut records = Vec::with_capacity(steps);
    let mut plan = first;
    let mut c = plant.measured_constant();
    let mut t_prev = 0.0;
    for i in 1..=steps {
        let Some(p) = plan else {
            return (records, Some(FallReason::StabiliserUnreachable));
        };
        let contact = match plant.step(i, p.theta_minus, c, trace) {
            Ok(k) => k,
            Err(e) => return (records, Some(e)),
        };
        c = contact.c_after;
        plan = plan_next(&contact, ctl);
        let extra = match at_contact(i, &contact, t_prev, plan.as_ref()) {
            Ok(x) => x,
            Err(e) => return (records, Some(e)),
        };
        records.push((
            StepRecord::of_contact(i, &contact, t_prev, p.c_target, p.clamped),
            extra,
        ));
        t_prev = contact.t;
        progress(i);
    }
    (records, None)
}

/// The trace's sampling interval on the reduced plant (s): every step at the default 1 ms.
pub const RECORD_INTERVAL_REDUCED: f64 = 1e-3;
/// The trace's sampling interval on the full plant (s): every tenth step at the default 0.2 ms.
pub const RECORD_INTERVAL_FULL: f64 = 2e-3;

/// Integration steps between two samples of the trace for an interval: the trace's memory is
/// proportional to the time walked, whatever the integration step.
fn samples_every(interval: f64, dt: f64) -> usize {
    let n = (interval / dt).round();
    if n.is_finite() && n >= 1.0 {
        n.min(1e12) as usize
    } else {
        1
    }
}

/// The plant of a walk, started on the interlock at θ₀ with θ̇₀.
pub(crate) fn make_plant<'a, R: Walker<N> + 'a, const N: usize>(
    robot: &R,
    plant_robot: &R,
    kind: PlantKind,
    theta0: f64,
    theta_dot0: f64,
    opts: &WalkOptions,
) -> Box<dyn Plant<N> + 'a> {
    match kind {
        PlantKind::Reduced => {
            let mut p = ReducedPlant::new(plant_robot.clone(), theta0, theta_dot0);
            p.gain = opts.gain;
            p.dt = opts.reduced_dt;
            p.record_every = if opts.record_every > 0 {
                opts.record_every
            } else {
                samples_every(RECORD_INTERVAL_REDUCED, p.dt)
            };
            Box::new(p)
        }
        PlantKind::Full => {
            let mut p =
                FullPlant::new(robot.clone(), theta0, theta_dot0).with_plant(plant_robot.clone());
            p.settings = opts.full;
            p.settings.record_every = if opts.record_every > 0 {
                opts.record_every
            } else {
                samples_every(RECORD_INTERVAL_FULL, p.settings.dt)
            };
            Box::new(p)
        }
    }
}

/// The runtime's sagittal controller (`pdac_runtime::controller`) for a walk: the command and
/// its design, and the options' gain, shortest step, clamp rule, servo law and torque limit.
pub fn controller<R: Walker<N>, const N: usize>(
    robot: &R,
    cmd: &Command,
    design: &Design,
    opts: &WalkOptions,
) -> Result<SagittalController<R, N>, WalkError> {
    let gait = GaitCommand {
        period: cmd.period,
        step_length: cmd.step_length,
        ramp_steps: cmd.ramp_steps,
        c_desired: design.c_desired,
        theta_hat: design.theta_hat,
    };
    SagittalController::new(robot.clone(), gait, controller_options(opts)).map_err(|e| {
        WalkError::BadCommand(match e {
            ControllerError::ThetaMin => format!(
                "theta_min must be in (0, theta_hat = {}), got {}",
                Readable(design.theta_hat),
                Echo(opts.theta_min)
            ),
            ControllerError::RampTooLong => {
                return WalkError::RampTooLong {
                    steps: cmd.ramp_steps,
                    max: MAX_RAMP_STEPS,
                };
            }
            e => e.to_string(),
        })
    })
}

/// The controller's options of a walk's options.
pub fn controller_options(opts: &WalkOptions) -> ControllerOptions {
    let f = &opts.full;
    ControllerOptions {
        gain: opts.gain,
        theta_min: opts.theta_min,
        max_gain_when_short: opts.max_gain_when_short,
        servo: match f.servo {
            Servo::Velocity => ServoLaw::Velocity {
                kv: f.kv,
                connection: f.connection,
            },
            Servo::ComputedTorque => {
                ServoLaw::ComputedTorque(ComputedTorqueGains::critically_damped(f.ct_bandwidth))
            }
        },
        torque_limit: f.torque_limit,
    }
}
