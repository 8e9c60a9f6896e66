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
//! step 8). On the full plant with the default servos (K_v = 300 s⁻¹, k = 10 s⁻¹) it settles
//! on λ ≈ 0.165 m, T ≈ 0.719 s: the servos' tracking error keeps the state a little off the
//! interlock, the measured constant is not conserved within a step (≈ 2.007 after the impact,
//! ≈ 1.874 at the next contact) and the stabiliser's reduced prediction misses by that much;
//! stiffer servos (K_v = 1000 s⁻¹, k = 100 s⁻¹) give λ ≈ 0.1522 m, T ≈ 0.703 s.

use pdac_runtime::ReducedModel;
use pdac_runtime::sagittal::{
    self, Clamp, SagittalError, StepChoice, constant_for_period, separatrix, stabilising_step,
    step_angle,
};

use crate::plant::full::{FullPlant, FullSettings};
use crate::plant::reduced::{ImpactGain, ReducedPlant};
use crate::plant::{FallReason, Plant, Sample};
use crate::robot::SagittalRobot;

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
    /// Replace the robot's γ by the designed periodic one.
    pub design_gamma: bool,
    /// When Eq. (47) has no solution because the step has too little energy, take the step
    /// angle that maximises the next constant (the largest energy gain: the trunk lean's gain
    /// D(θ) − D(−θ) against the impact's loss) instead of the runtime's clamp to `theta_min`.
    pub max_gain_when_short: bool,
    /// The reduced plant's RK4 step (s).
    pub reduced_dt: f64,
    /// The full plant's settings.
    pub full: FullSettings,
    /// Record every this many integration steps (0: the plant's default).
    pub record_every: usize,
}

impl Default for WalkOptions {
    fn default() -> Self {
        WalkOptions {
            gain: ImpactGain::Paper,
            theta_min: 0.005,
            start_theta: None,
            start_theta_dot: 0.05,
            design_gamma: false,
            max_gain_when_short: true,
            reduced_dt: 1e-3,
            full: FullSettings::default(),
            record_every: 0,
        }
    }
}

/// The gait design used by a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// The trunk lean γ walked with.
    pub gamma: f64,
    /// Where `gamma` comes from: `"robot"` (the emitted `pitch_hip_trunk`) or `"designed"`.
    pub gamma_source: &'static str,
    /// The γ that makes the command periodic (Eqs. 44-45), if found.
    pub gamma_periodic: Option<f64>,
    /// C^d for `gamma` (Eq. 44), D(0) = 0 convention.
    pub c_desired: f64,
    /// θ̂ of the command (Eq. 43).
    pub theta_hat: f64,
    /// The impact gain at θ̂.
    pub gain: f64,
    /// Eq. (45)'s residual C⁺ − C at C^d with `gamma` (zero for an exactly periodic gait).
    pub periodicity_residual: f64,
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
    pub joints: [&'static str; N],
}

/// Why a walk could not start.
#[derive(Debug, Clone, PartialEq)]
pub enum WalkError {
    /// The command is not a valid one (non-positive period, too long a step, …).
    BadCommand(String),
    /// The gait design failed.
    Design(SagittalError),
}

impl std::fmt::Display for WalkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WalkError::BadCommand(s) => write!(f, "{s}"),
            WalkError::Design(e) => write!(f, "gait design failed: {e:?}"),
        }
    }
}

impl std::error::Error for WalkError {}

/// The gait design of a command for a robot (see the module doc).
pub fn design<R: SagittalRobot<N>, const N: usize>(
    robot: &R,
    cmd: &Command,
    design_gamma: bool,
) -> Result<(R, Design), WalkError> {
    if !(cmd.period > 0.0 && cmd.period.is_finite()) {
        return Err(WalkError::BadCommand(format!(
            "--period must be positive, got {}",
            cmd.period
        )));
    }
    let l1 = robot.leg_length();
    let theta_hat = step_angle(cmd.step_length, l1)
        .filter(|t| *t > 0.0)
        .ok_or_else(|| {
            WalkError::BadCommand(format!(
                "--step-length must be in (0, 2 l1 = {}], got {}",
                2.0 * l1,
                cmd.step_length
            ))
        })?;
    let model_for = |g: f64, th: f64| {
        let r = robot.with_gamma(g);
        (r.planner(), r.impact(th).1)
    };
    let periodic = sagittal::design_gait(model_for, cmd.period, cmd.step_length, l1, 0.0, 0.05)
        .ok()
        .map(|d| d.gamma);
    let (robot, source) = match (design_gamma, periodic) {
        (true, Some(g)) => (robot.with_gamma(g), "designed"),
        (true, None) => {
            return Err(WalkError::BadCommand(
                "no trunk lean in [0, 0.05] rad makes the command periodic".into(),
            ));
        }
        (false, _) => (robot.clone(), "robot"),
    };
    let phase = robot.planner();
    let c = constant_for_period(&phase, -theta_hat, theta_hat, cmd.period)
        .map_err(WalkError::Design)?;
    let gain = robot.impact(theta_hat).1;
    let residual = sagittal::periodicity_residual(&phase, theta_hat, gain, c).unwrap_or(f64::NAN);
    Ok((
        robot.clone(),
        Design {
            gamma: robot.gamma(),
            gamma_source: source,
            gamma_periodic: periodic,
            c_desired: c,
            theta_hat,
            gain,
            periodicity_residual: residual,
        },
    ))
}

/// The reduced step-to-step map of the constant: the constant after the step that starts
/// with constant `c` and ends at the stabiliser's choice for target `c_target` (or at
/// `fixed_theta`).
fn step_map<R: SagittalRobot<N>, const N: usize>(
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
        None => stabilising_step(
            &phase,
            |t| gain.gain(robot, t),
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

/// The step angle in [θ_min, θ_max] that maximises the constant after the impact for a step
/// with constant `c` (the reduced prediction of Eqs. 39-40). `None` if no angle is reached.
pub fn max_gain_step<R: SagittalRobot<N>, const N: usize>(
    robot: &R,
    gain: ImpactGain,
    c: f64,
    theta_min: f64,
) -> Option<f64> {
    let (lo, hi) = <R::Phase as ReducedModel<N>>::RANGE;
    let theta_max = hi.min(-lo);
    let after = |t: f64| step_map(robot, gain, c, c, theta_min, t, Some(t));
    let (t, v) = pdac_runtime::roots::minimise(
        |t| after(t).map_or(f64::INFINITY, |v| -v),
        theta_min,
        theta_max,
    );
    v.is_finite().then_some(t)
}

/// The stability of the reduced map at the design (see [`Stability`]).
pub fn stability<R: SagittalRobot<N>, const N: usize>(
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
    let open_fixed = sagittal::periodic_constant(&phase, th, g).ok()?;
    let open_eig = (s0(open_fixed + h)? - s0(open_fixed - h)?) / (2.0 * h);
    Some(Stability {
        fixed_point_c: fixed,
        eigenvalue: eig,
        open_loop_fixed_point_c: open_fixed,
        open_loop_eigenvalue: open_eig,
    })
}

/// Walk a robot: design, start, then `cmd.steps` steps (or until it falls).
pub fn walk<R: SagittalRobot<N>, const N: usize>(
    robot: &R,
    kind: PlantKind,
    cmd: &Command,
    opts: &WalkOptions,
) -> Result<Walk<N>, WalkError> {
    walk_with_progress(robot, kind, cmd, opts, |_| {})
}

/// [`walk`], calling `progress(step)` after each completed step.
pub fn walk_with_progress<R: SagittalRobot<N>, const N: usize>(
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
pub fn walk_on_plant<R: SagittalRobot<N>, const N: usize>(
    robot: &R,
    plant_robot: Option<&R>,
    kind: PlantKind,
    cmd: &Command,
    opts: &WalkOptions,
    mut progress: impl FnMut(usize),
) -> Result<Walk<N>, WalkError> {
    let (robot, design) = design(robot, cmd, opts.design_gamma)?;
    let plant_robot = plant_robot.cloned().unwrap_or_else(|| robot.clone());
    let phase = robot.phase();
    let th = design.theta_hat;
    let theta0 = opts
        .start_theta
        .unwrap_or_else(|| separatrix(&phase, -th, th).0);
    if !(opts.theta_min > 0.0 && opts.theta_min < th) {
        return Err(WalkError::BadCommand(format!(
            "theta_min must be in (0, theta_hat = {th}), got {}",
            opts.theta_min
        )));
    }
    let mut plant = make_plant(&robot, &plant_robot, kind, theta0, opts);
    let ramp = Ramp::new(&robot, cmd, &design);
    let mut trace = vec![plant.sample(1)];
    let mut steps = Vec::with_capacity(cmd.steps);
    let mut fell = None;
    let mut c = plant.measured_constant();
    let mut t_prev = 0.0;
    for i in 1..=cmd.steps {
        let c_target = ramp.target_of(i + 1);
        let Some((clamped, theta_minus)) = choose_step(&robot, &ramp, opts, i, c) else {
            fell = Some(FallReason::StabiliserUnreachable);
            break;
        };
        let contact = match plant.step(i, theta_minus, c, &mut trace) {
            Ok(k) => k,
            Err(e) => {
                fell = Some(e);
                break;
            }
        };
        steps.push(StepRecord::of_contact(
            i, &contact, t_prev, c_target, clamped,
        ));
        t_prev = contact.t;
        progress(i);
        c = contact.c_after;
    }
    let stability = stability(&robot, &design, opts);
    Ok(Walk {
        plant: kind,
        command: *cmd,
        design,
        steps,
        fell,
        trace,
        stability,
        joints: robot.joint_names(),
    })
}

/// The plant of a walk, started on the interlock at θ₀ with the options' initial speed.
pub(crate) fn make_plant<'a, R: SagittalRobot<N> + 'a, const N: usize>(
    robot: &R,
    plant_robot: &R,
    kind: PlantKind,
    theta0: f64,
    opts: &WalkOptions,
) -> Box<dyn Plant<N> + 'a> {
    match kind {
        PlantKind::Reduced => {
            let mut p = ReducedPlant::new(plant_robot.clone(), theta0, opts.start_theta_dot);
            p.gain = opts.gain;
            p.dt = opts.reduced_dt;
            if opts.record_every > 0 {
                p.record_every = opts.record_every;
            }
            Box::new(p)
        }
        PlantKind::Full => {
            let mut p = FullPlant::new(robot.clone(), theta0, opts.start_theta_dot)
                .with_plant(plant_robot.clone());
            p.settings = opts.full;
            if opts.record_every > 0 {
                p.settings.record_every = opts.record_every;
            }
            Box::new(p)
        }
    }
}

/// The start's ramp (Sec. 4.2): the desired step length λᵢ = λᵈ·min(1, i/ramp_steps) of step i
/// and the constant the stabiliser aims at for it (Eq. 44's C for (Tᵈ, λᵢ)), with the
/// controller's model `P` ([`SagittalRobot::Planner`]). The ramp is fixed by the command, so
/// its constants are solved once here, not at the impacts.
#[derive(Debug, Clone)]
pub struct Ramp<P> {
    phase: P,
    l1: f64,
    cmd: Command,
    c_desired: f64,
    /// Eq. (44)'s C for step i < ramp_steps at index i (index 0 unused).
    targets: Vec<f64>,
}

impl<P> Ramp<P> {
    /// The ramp of a command for a robot and its gait design.
    pub fn new<R: SagittalRobot<N, Planner = P>, const N: usize>(
        robot: &R,
        cmd: &Command,
        design: &Design,
    ) -> Self
    where
        P: ReducedModel<N>,
    {
        let mut ramp = Ramp {
            phase: robot.planner(),
            l1: robot.leg_length(),
            cmd: *cmd,
            c_desired: design.c_desired,
            targets: Vec::new(),
        };
        // Steps up to cmd.steps + 1 are aimed at (the target of step i + 1 is chosen at step i).
        let targets = (0..cmd.ramp_steps.min(cmd.steps + 2))
            .map(|i| {
                if i == 0 {
                    design.c_desired
                } else {
                    ramp.solve_target(i)
                }
            })
            .collect();
        ramp.targets = targets;
        ramp
    }

    /// λᵢ.
    pub fn lambda_of(&self, i: usize) -> f64 {
        let (ramp, lam) = (self.cmd.ramp_steps, self.cmd.step_length);
        if ramp == 0 || i >= ramp {
            lam
        } else {
            lam * i as f64 / ramp as f64
        }
    }

    /// The constant aimed at for step i.
    pub fn target_of(&self, i: usize) -> f64 {
        let lam = self.lambda_of(i);
        if lam == self.cmd.step_length {
            return self.c_desired;
        }
        self.targets.get(i).copied().unwrap_or(self.c_desired)
    }

    /// Eq. (44) for (Tᵈ, λᵢ).
    fn solve_target<const N: usize>(&self, i: usize) -> f64
    where
        P: ReducedModel<N>,
    {
        let lam = self.lambda_of(i);
        if lam == self.cmd.step_length {
            return self.c_desired;
        }
        step_angle(lam, self.l1)
            .and_then(|t| constant_for_period(&self.phase, -t, t, self.cmd.period).ok())
            .unwrap_or(self.c_desired)
    }
}

/// The stabiliser's step angle for step `i` that starts with constant `c` (Eqs. 47-48), and
/// whether it was clamped; `None` if no step angle is reachable. This is the sagittal
/// controller's whole update at the impact that begins step `i`, as the walks run it.
pub fn choose_step<R: SagittalRobot<N>, const N: usize>(
    robot: &R,
    ramp: &Ramp<R::Planner>,
    opts: &WalkOptions,
    i: usize,
    c: f64,
) -> Option<(Option<Clamp>, f64)> {
    let th = step_angle(ramp.cmd.step_length, ramp.l1)?;
    let nominal = step_angle(ramp.lambda_of(i), ramp.l1)
        .unwrap_or(th)
        .max(opts.theta_min);
    let c_target = ramp.target_of(i + 1);
    let choice = stabilising_step(
        &ramp.phase,
        |t| opts.gain.gain(robot, t),
        c,
        c_target,
        opts.theta_min,
        nominal,
    )
    .ok()?;
    Some(match choice {
        StepChoice::Exact(t) => (None, t),
        StepChoice::Clamped {
            why: Clamp::TooLittleEnergy,
            theta,
        } if opts.max_gain_when_short => (
            Some(Clamp::TooLittleEnergy),
            max_gain_step(robot, opts.gain, c, opts.theta_min).unwrap_or(theta),
        ),
        StepChoice::Clamped { why, theta } => (Some(why), theta),
    })
}
