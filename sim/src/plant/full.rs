//! The full plant: the robot's complete Lagrangian dynamics from the emitted model,
//! M(q) q̈ + C(q, q̇)q̇ − G(q) = τ (Eq. 3), with the passive stance ankle (τ = 0), the active
//! joints as stiff velocity servos tracking the controller's θ̇ᵢᵈ (Eqs. 13-16, 33-35), the
//! emitted rigid impact at contact, and fall detection.
//!
//! - **Integration.** Fixed-step RK4 on (q, q̇) ([`super::integrate`]), q̈ from
//!   `pdac_runtime::linalg::solve`; the servo torques are re-evaluated at every stage (a
//!   continuous-time controller).
//! - **Servos.** τᵢ = K_v Mᵢᵢ(q) (θ̇ᵢᵈ − q̇ᵢ) for the active joints, clipped to ±`torque_limit`:
//!   scaled by the diagonal of M so that K_v is a bandwidth (s⁻¹) whatever the link's inertia.
//!   θ̇ᵢᵈ from `desired_joint_velocities` with the controller's PDAC constant of the step and
//!   connection gains kᵢ; where D + C < 0 at a joint's θᵢ′ (the measured state is a little
//!   below the target's energy) the constant is raised to the least one that defines F there
//!   (the servo then asks for θ̇ᵢ′ = 0 instead of failing).
//! - **Contact.** θ (the passive joint + slope) reaching the step angle, located by bisection
//!   on the last RK4 step; then the emitted `rigid_impact` (with relabelling) and the constant
//!   of the new step from the measured angular momentum about the new stance foot,
//!   C = ½P² − D(θ), P = Σⱼ M₁ⱼ(q) q̇ⱼ (Eq. 40 with P = M(θ)θ̇).
//! - **Falls.** θ̇ < 0 below the step's start (fell backward), θ outside the phase's range, the
//!   centre of mass below `min_hip_fraction` of its height at θ = 0, the controller undefined, a step longer than
//!   `max_step_time`, a singular impact, a non-finite state: a [`FallReason`], never a panic.
//! - **Disturbance hooks (robustness studies, `pdac study`; all off by default, and then the
//!   plant is bit-for-bit the one without them).** [`Sensing`]: the controller reads the joints
//!   through encoders with Gaussian noise (drawn once per integration step, i.e. a sensor sample
//!   held for `dt`, from a seeded SplitMix64), quantisation of the angles, a bias on the passive
//!   ankle's reading, and a contact signal `contact_delay` late (> 0) or early (< 0): the
//!   servos, the step-angle event and the constant after the impact all use the sensed state,
//!   the dynamics and the fall checks the true one. [`Push`]: a horizontal impulse p at the
//!   centre of mass at a phase of a step, Δq̇ = M(q)⁻¹ J_cᵀ p with J_c the emitted Jacobian of
//!   the centre of mass (x row). [`Kick`]: a perturbation of the state just after the impact ending a given step,
//!   before the constant is measured (Δq, Δq̇ and/or a change ΔC of the constant made by scaling
//!   q̇): the step-to-step return map's finite differences.

use pdac_runtime::controller::{passive_momentum, velocity_targets};
use pdac_runtime::servo::{ComputedTorqueGains, computed_torque};
use pdac_runtime::{FullModel, ReducedModel};

use super::integrate::{rk4, step_to_event};
use std::cell::Cell;
use std::collections::VecDeque;

use super::{Contact, FallReason, FlightWatch, Plant, Sample};
use crate::robot::{Walker, com_height_at};

/// The servo law of the active joints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Servo {
    /// The paper's velocity servos tracking θ̇ᵢᵈ (Eqs. 13-16, 33-35).
    #[default]
    Velocity,
    /// Computed torque from the controller's full model along the interlock, with PD feedback
    /// on the error (`pdac_runtime::servo::computed_torque`).
    ComputedTorque,
}

/// The servo and integration settings of the full plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullSettings {
    /// The servo law.
    pub servo: Servo,
    /// The computed-torque servo's bandwidth ω (rad/s): K_p = ω², K_d = 2ω.
    pub ct_bandwidth: f64,
    /// Velocity-servo bandwidth K_v (s⁻¹).
    pub kv: f64,
    /// Connection gains kᵢ of Eqs. (15), (34)-(35) (s⁻¹), one per joint (the passive one is
    /// unused).
    pub connection: f64,
    /// Torque limit of each active joint (N·m).
    pub torque_limit: f64,
    /// RK4 step (s).
    pub dt: f64,
    /// Record every this many integration steps.
    pub record_every: usize,
    /// The longest a step may take (s).
    pub max_step_time: f64,
    /// The lowest height of the centre of mass above the stance contact allowed, as a fraction
    /// of its height at θ = 0 on the interlock (the fall reason keeps its name `hip_too_low`).
    pub min_hip_fraction: f64,
    /// The servos' PDAC constant: `false` (default) the constant measured just after the
    /// impact that began the step, held for the step; `true` re-measured from the angular
    /// momentum at every evaluation, C = ½P² − D(θ).
    pub continuous_constant: bool,
    /// Sensing errors of the controller's joint readings (default: none).
    pub sensing: Sensing,
    /// A horizontal impulse at the centre of mass during one step (default: none).
    pub push: Option<Push>,
    /// A perturbation of the post-impact state of one step (default: none).
    pub kick: Option<Kick>,
}

/// The controller's sensing errors (all zero: perfect sensing, the default).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sensing {
    /// Standard deviation of the encoder noise on every joint angle (rad).
    pub encoder_noise: f64,
    /// Standard deviation of the noise on every joint velocity reading (rad/s).
    pub velocity_noise: f64,
    /// Quantum of the angle readings (rad; 0: none), applied after noise and bias.
    pub quantum: f64,
    /// Bias added to the passive ankle's reading (rad).
    pub ankle_bias: f64,
    /// The contact signal's delay (s): > 0 the impact comes this long after the sensed θ reached
    /// the step angle, < 0 this long before (at the step's start if the step was shorter). A
    /// step made longer than `max_step_time` by a late signal is a `stalled` fall; an early
    /// one keeps at most [`HISTORY_STATES`] states of the step, whatever the delay.
    pub contact_delay: f64,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl Sensing {
    /// Whether any reading is disturbed.
    pub fn is_active(&self) -> bool {
        self.encoder_noise != 0.0
            || self.velocity_noise != 0.0
            || self.quantum != 0.0
            || self.ankle_bias != 0.0
    }
}

/// A horizontal impulse at the centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// The step it happens in (1-based).
    pub step: usize,
    /// Where in the step: the fraction of the step's sweep of θ (from its start to the step
    /// angle) after which it is applied, in [0, 1).
    pub phase: f64,
    /// The impulse (N·s, + forward).
    pub impulse: f64,
}

/// Joints a [`Kick`] can perturb.
pub const KICK_JOINTS: usize = 8;

/// A perturbation of the state just after the impact ending step `after_step` (after the
/// relabelling, before the next step's constant is measured).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kick {
    /// The step whose ending impact is followed by the kick (1-based).
    pub after_step: usize,
    /// Δq (the first N entries are used).
    pub dq: [f64; KICK_JOINTS],
    /// Δq̇ (the first N entries are used).
    pub dqd: [f64; KICK_JOINTS],
    /// ΔC: then q̇ is scaled so that the constant from the angular momentum changes by ΔC (to
    /// P = 0 if C + ΔC + D(θ) < 0).
    pub delta_c: f64,
}

impl Kick {
    /// A kick of the constant alone.
    pub fn constant(after_step: usize, delta_c: f64) -> Self {
        Kick {
            after_step,
            dq: [0.0; KICK_JOINTS],
            dqd: [0.0; KICK_JOINTS],
            delta_c,
        }
    }
}

/// SplitMix64: the sensing noise's generator.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SplitMix(pub(crate) u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1).
    fn uniform(&mut self) -> f64 {
        ((self.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub(crate) fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The default servos are stiffer than the K_v = 300 s⁻¹, k = 10 s⁻¹ with which an independent
/// computation first walked this robot: those walk too, but they lag the interlock
/// enough that the steady step is 10.1 % long (0.1651 m, 0.7193 s); K_v = 600 s⁻¹, k = 30 s⁻¹
/// give 0.1550 m and 0.7069 s with at most 185 N·m (docs/CONTROLLER.md).
impl Default for FullSettings {
    fn default() -> Self {
        FullSettings {
            servo: Servo::Velocity,
            ct_bandwidth: 30.0,
            kv: 600.0,
            connection: 30.0,
            torque_limit: 300.0,
            dt: 2e-4,
            record_every: 10,
            max_step_time: 10.0,
            min_hip_fraction: 0.7,
            continuous_constant: false,
            sensing: Sensing::default(),
            push: None,
            kick: None,
        }
    }
}

/// The full plant of a robot.
#[derive(Debug, Clone)]
pub struct FullPlant<R: Walker<N>, const N: usize> {
    /// The controller's model of the robot (servo targets, the constant's D).
    robot: R,
    /// The robot as simulated (its dynamics, impacts, feet); the controller's model unless
    /// [`FullPlant::with_plant`] says otherwise, for model-error studies.
    plant: R,
    full: R::Full,
    phase: R::Phase,
    /// Servo and integration settings.
    pub settings: FullSettings,
    t: f64,
    q: [f64; N],
    qd: [f64; N],
    /// The sensing noise's generator, seeded from `settings.sensing.seed` at the first step.
    rng: Option<SplitMix>,
}

impl<R: Walker<N>, const N: usize> FullPlant<R, N> {
    /// A plant on the interlock at θ with velocity θ̇: q = f(θ), q̇ = f′(θ) θ̇.
    pub fn new(robot: R, theta: f64, theta_dot: f64) -> Self {
        let phase = robot.phase();
        let q = phase.q(theta);
        let dq = phase.dq_dtheta(theta);
        let mut qd = [0.0; N];
        for i in 0..N {
            qd[i] = dq[i] * theta_dot;
        }
        FullPlant {
            full: robot.full(),
            plant: robot.clone(),
            robot,
            phase,
            settings: FullSettings::default(),
            t: 0.0,
            q,
            qd,
            rng: None,
        }
    }

    /// Simulate `plant` (its M, C, G, rigid impact and feet) while the controller keeps its own
    /// model: the plant's parameters differ from the controller's. The angular momentum that
    /// the controller's constant is measured from is the plant's true one (perfect sensing).
    pub fn with_plant(mut self, plant: R) -> Self {
        self.full = plant.full();
        self.plant = plant;
        self
    }

    /// The joint state (q, q̇).
    pub fn state(&self) -> ([f64; N], [f64; N]) {
        (self.q, self.qd)
    }

    /// θ̇ measured: the passive joint's velocity.
    fn theta_dot(&self) -> f64 {
        self.qd[self.robot.passive()]
    }
}

impl<R: Walker<N>, const N: usize> Plant<N> for FullPlant<R, N> {
    fn time(&self) -> f64 {
        self.t
    }
    fn theta(&self) -> f64 {
        self.robot.theta_of_q(&self.q)
    }
    fn measured_constant(&self) -> f64 {
        let p = passive_momentum(&self.full, self.robot.passive(), &self.q, &self.qd);
        0.5 * p * p - self.phase.d(self.theta())
    }
    fn sample(&self, step: usize) -> Sample<N> {
        Sample {
            t: self.t,
            theta: self.theta(),
            theta_dot: self.theta_dot(),
            q: self.q,
            qd: self.qd,
            c: self.measured_constant(),
            step,
        }
    }

    /// One step, in the order of its hooks (private methods of the plant, documented in its
    /// source): `swing` until the contact the controller senses, `check_not_too_short`, the
    /// contact signal's delay (`delay_contact`), then `impact`.
    fn step(
        &mut self,
        step: usize,
        theta_minus: f64,
        c_ctrl: f64,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<Contact, FallReason> {
        let dynamics = self.step_dynamics(c_ctrl);
        let mut rng = self.rng.unwrap_or(SplitMix(self.settings.sensing.seed));
        let t0 = self.t;
        let mut flight = FlightWatch::new(dynamics.plant.parameter("g").unwrap_or(9.81));
        let (x, history) =
            self.swing(step, theta_minus, &dynamics, &mut flight, &mut rng, trace)?;
        self.check_not_too_short(t0, x, &flight)?;
        let x = self.delay_contact(t0, x, history, &dynamics, &mut rng, trace)?;
        self.q = x[0];
        self.qd = x[1];
        trace.push(self.sample(step));
        let contact = self.impact(step, &dynamics, &mut rng)?;
        self.rng = Some(rng);
        trace.push(self.sample(step + 1));
        Ok(contact)
    }
}

/// The state (q, q̇) the full plant integrates.
type Joints<const N: usize> = [[f64; N]; 2];

/// The controller's view of the joints: the [`Sensing`] hook. Without sensing errors the
/// readings are the true state.
#[derive(Debug, Clone)]
struct Sensor<const N: usize> {
    sensing: Sensing,
    passive: usize,
    /// The noise of the current sensor sample, [angles, velocities] (held for one integration
    /// step).
    noise: Cell<Joints<N>>,
}

impl<const N: usize> Sensor<N> {
    /// The readings of a true state (q, q̇): noise, then the passive ankle's bias, then the
    /// angles' quantisation.
    fn sense(&self, q: &[f64; N], qd: &[f64; N]) -> ([f64; N], [f64; N]) {
        let sens = &self.sensing;
        if !sens.is_active() {
            return (*q, *qd);
        }
        let n = self.noise.get();
        let (mut qs, mut qds) = (*q, *qd);
        for i in 0..N {
            qs[i] += n[0][i];
            if i == self.passive {
                qs[i] += sens.ankle_bias;
            }
            if sens.quantum > 0.0 {
                qs[i] = (qs[i] / sens.quantum).round() * sens.quantum;
            }
            qds[i] += n[1][i];
        }
        (qs, qds)
    }

    /// A new sensor sample's noise from `rng` (nothing drawn without noise).
    fn draw(&self, rng: &mut SplitMix) {
        let sens = &self.sensing;
        if sens.encoder_noise != 0.0 || sens.velocity_noise != 0.0 {
            let mut n = [[0.0f64; N]; 2];
            let [nq, nv] = &mut n;
            for (a, b) in nq.iter_mut().zip(nv.iter_mut()) {
                *a = sens.encoder_noise * rng.normal();
                *b = sens.velocity_noise * rng.normal();
            }
            self.noise.set(n);
        }
    }
}

/// What one step's integration reads: the simulated robot, the servos with the controller's
/// model and constant, and the controller's sensed view of the joints.
struct StepDynamics<R: Walker<N>, const N: usize> {
    /// The robot as simulated.
    plant: R,
    /// Its full model.
    full: R::Full,
    /// The controller's full model (the computed-torque servo's feed-forward).
    controller_full: R::Full,
    /// The controller's interlock.
    phase: R::Phase,
    settings: FullSettings,
    passive: usize,
    /// The connection gains kᵢ (0 at the passive joint).
    gains: [f64; N],
    ct_gains: ComputedTorqueGains,
    /// The controller's PDAC constant of the step.
    c_ctrl: f64,
    /// The phase's range of θ.
    range: (f64, f64),
    /// The fall check's reference: the centre of mass's height at θ = 0 on the interlock (the
    /// nearest end of the range if 0 is outside it).
    com_reference: f64,
    sensor: Sensor<N>,
    /// Whether the controller was undefined where the right-hand side failed.
    undefined: Cell<bool>,
    /// The largest servo torque of the step, before clipping.
    peak: Cell<f64>,
}

impl<R: Walker<N>, const N: usize> StepDynamics<R, N> {
    /// ẋ = (q̇, q̈) of the full model with the servos, M(q) q̈ = τ + G(q) − C(q, q̇)q̇ (Eq. 3):
    /// τ = 0 at the passive joint, [`StepDynamics::servo_torques`] clipped to ±`torque_limit`
    /// at the active ones, from the sensed state. `None` where the controller is undefined or M
    /// is singular.
    fn rhs(&self, x: &Joints<N>) -> Option<Joints<N>> {
        let (q, qd) = (&x[0], &x[1]);
        let (qs, qds) = self.sensor.sense(q, qd);
        let theta = self.plant.theta_of_q(&qs);
        let (m, g, cq) = self.full.dynamics(q, qd);
        let raw = self.servo_torques(&qs, &qds, theta, &m)?;
        let s = &self.settings;
        let mut rhs = [0.0; N];
        for i in 0..N {
            let tau = if i == self.passive {
                0.0
            } else {
                self.peak.set(self.peak.get().max(raw[i].abs()));
                raw[i].clamp(-s.torque_limit, s.torque_limit)
            };
            rhs[i] = tau + g[i] - cq[i];
        }
        let mut a = m;
        if !pdac_runtime::linalg::solve(&mut a, &mut rhs) {
            return None;
        }
        Some([*qd, rhs])
    }

    /// The servos' PDAC constant at a sensed state: the controller's for the step, or (with
    /// `continuous_constant`) re-measured from the angular momentum, C = ½P² − D(θ) (Eq. 40).
    fn servo_constant(&self, qs: &[f64; N], qds: &[f64; N], theta: f64) -> f64 {
        if self.settings.continuous_constant {
            let p = passive_momentum(&self.full, self.passive, qs, qds);
            0.5 * p * p - self.phase.d(theta)
        } else {
            self.c_ctrl
        }
    }

    /// The active joints' torques before clipping, from the sensed state (qs, q̇s) at θ, with
    /// `m` the true mass matrix. Velocity servos: τᵢ = K_v Mᵢᵢ(q) (θ̇ᵢᵈ − q̇ᵢ), θ̇ᵢᵈ the
    /// controller's velocity targets (Eqs. 13-16, 33-35); or computed torque. `None` (and
    /// `undefined` set) where the controller is undefined.
    fn servo_torques(
        &self,
        qs: &[f64; N],
        qds: &[f64; N],
        theta: f64,
        m: &[[f64; N]; N],
    ) -> Option<[f64; N]> {
        let s = &self.settings;
        let raw = match s.servo {
            Servo::Velocity => {
                let c = self.servo_constant(qs, qds, theta);
                velocity_targets(&self.phase, c, self.passive, qs, theta, &self.gains).map(|want| {
                    let mut raw = [0.0; N];
                    for i in 0..N {
                        if i != self.passive {
                            raw[i] = s.kv * m[i][i] * (want[i] - qds[i]);
                        }
                    }
                    raw
                })
            }
            Servo::ComputedTorque => computed_torque(
                &self.controller_full,
                &self.phase,
                self.passive,
                qs,
                qds,
                theta,
                self.ct_gains,
            ),
        };
        if raw.is_none() {
            self.undefined.set(true);
        }
        raw
    }

    /// The fall a failed integration step from `x` is.
    fn failure(&self, x: &Joints<N>) -> FallReason {
        if self.undefined.get() {
            FallReason::ControllerUndefined {
                theta: self.theta(x),
            }
        } else {
            FallReason::NumericalFailure
        }
    }

    /// θ of a true state.
    fn theta(&self, x: &Joints<N>) -> f64 {
        self.plant.theta_of_q(&x[0])
    }

    /// θ as the controller reads it: the step-angle event's.
    fn sensed_theta(&self, x: &Joints<N>) -> f64 {
        self.plant.theta_of_q(&self.sensor.sense(&x[0], &x[1]).0)
    }

    /// The [`Push`] hook: a horizontal impulse p at the centre of mass, Δq̇ = M(q)⁻¹ J_cᵀ p with
    /// J_c the x row of the centre of mass's Jacobian.
    fn push(&self, x: &mut Joints<N>, impulse: f64) -> Result<(), FallReason> {
        let m = self.full.mass_matrix(&x[0]);
        let jc = self.plant.center_of_mass_jacobian(&x[0]);
        let mut jt = [0.0; N];
        for (j, v) in jt.iter_mut().enumerate() {
            *v = jc[0][j] * impulse;
        }
        let mut a = m;
        if !pdac_runtime::linalg::solve(&mut a, &mut jt) {
            return Err(FallReason::NumericalFailure);
        }
        for i in 0..N {
            x[1][i] += jt[i];
        }
        Ok(())
    }

    /// The fall checks after an integration step of the swing, on the true state `x`, `elapsed`
    /// into a step that began at `theta_start`: θ̇ < 0 below the start (fell backward), θ out of
    /// the phase's range, the centre of mass below `min_hip_fraction` of its reference height,
    /// a negative normal force ([`FlightWatch`]), a step longer than `max_step_time`.
    fn check_fall(
        &self,
        x: &Joints<N>,
        theta_start: f64,
        flight: &mut FlightWatch,
        elapsed: f64,
    ) -> Result<(), FallReason> {
        let s = &self.settings;
        let theta = self.theta(x);
        if x[1][self.passive] < 0.0 && theta < theta_start - 0.02 {
            return Err(FallReason::FellBackward { theta });
        }
        self.check_range(theta)?;
        let height = self.plant.center_of_mass(&x[0])[2] - self.plant.stance_contact(&x[0])[2];
        if height < s.min_hip_fraction * self.com_reference {
            return Err(FallReason::HipTooLow { height });
        }
        flight.push(height, s.dt, theta)?;
        self.check_time(elapsed)
    }

    /// θ inside the phase's range.
    fn check_range(&self, theta: f64) -> Result<(), FallReason> {
        let (lo, hi) = self.range;
        if theta < lo || theta > hi {
            return Err(FallReason::ThetaOutOfRange { theta });
        }
        Ok(())
    }

    /// A step no longer than `max_step_time`.
    fn check_time(&self, elapsed: f64) -> Result<(), FallReason> {
        if elapsed > self.settings.max_step_time {
            return Err(FallReason::Stalled { time: elapsed });
        }
        Ok(())
    }
}

/// The recent states of a step, for a contact signal that comes early: the last |delay| of the
/// step (never more than the step itself, which is at most `max_step_time`), every `stride`
/// integration steps so that at most [`HISTORY_STATES`] are kept whatever the delay and the
/// step (10⁷ states for a 10 s step at dt = 1 µs would be 28 GB). With the delays of the
/// studies (10 ms at 0.2 ms) the stride is 1. Nothing is kept without an early signal.
struct ContactHistory<const N: usize> {
    /// How many states are kept (0: none).
    keep: usize,
    stride: usize,
    states: VecDeque<(f64, Joints<N>)>,
}

impl<const N: usize> ContactHistory<N> {
    /// The history the settings' contact delay needs.
    fn new(s: &FullSettings) -> Self {
        let (keep, stride) = if s.contact_delay_early() {
            let span = (-s.sensing.contact_delay).min(s.max_step_time);
            let steps = (span / s.dt).ceil();
            let steps = if steps.is_finite() {
                steps.min(1e15) as usize + 2
            } else {
                2
            };
            let stride = steps.div_ceil(HISTORY_STATES).max(1);
            (steps.div_ceil(stride) + usize::from(stride > 1), stride)
        } else {
            (0, 1)
        };
        ContactHistory {
            keep,
            stride,
            states: VecDeque::with_capacity(keep + 1),
        }
    }

    /// The state `x` at time `t`, before the `n`-th integration step of the swing.
    fn record(&mut self, n: usize, t: f64, x: &Joints<N>) {
        if self.keep > 0 && n.is_multiple_of(self.stride) {
            if self.states.len() > self.keep {
                self.states.pop_front();
            }
            self.states.push_back((t, *x));
        }
    }

    /// The last kept state at or before `t` (the first kept if all are later).
    fn last_before(&mut self, t: f64) -> Option<(f64, Joints<N>)> {
        while self.states.len() > 1 && self.states.back().is_some_and(|(tb, _)| *tb > t) {
            self.states.pop_back();
        }
        self.states.back().copied()
    }
}

impl<R: Walker<N>, const N: usize> FullPlant<R, N> {
    /// The servos, the sensing and the fall checks of one step with the controller's constant
    /// `c_ctrl`.
    fn step_dynamics(&self, c_ctrl: f64) -> StepDynamics<R, N> {
        let s = self.settings;
        let passive = self.robot.passive();
        let mut gains = [s.connection; N];
        gains[passive] = 0.0;
        let (lo, hi) = self.phase.range();
        StepDynamics {
            com_reference: com_height_at(&self.plant, 0.0f64.clamp(lo, hi)),
            plant: self.plant.clone(),
            full: self.full.clone(),
            controller_full: self.robot.full(),
            phase: self.phase.clone(),
            settings: s,
            passive,
            gains,
            ct_gains: ComputedTorqueGains::critically_damped(s.ct_bandwidth),
            c_ctrl,
            range: (lo, hi),
            sensor: Sensor {
                sensing: s.sensing,
                passive,
                noise: Cell::new([[0.0; N]; 2]),
            },
            undefined: Cell::new(false),
            peak: Cell::new(0.0),
        }
    }

    /// The swing: fixed RK4 steps of `dt` from the step's start until the θ the controller
    /// senses reaches the step angle θ⁻, located on the last step ([`step_to_event`]). After
    /// every step: the [`Push`] of this step once θ passes its phase, a sample every
    /// `record_every` steps, the fall checks ([`StepDynamics::check_fall`]) and a new sensor
    /// sample. Returns the state at the sensed contact and the states an early contact signal
    /// goes back to.
    fn swing(
        &mut self,
        step: usize,
        theta_minus: f64,
        d: &StepDynamics<R, N>,
        flight: &mut FlightWatch,
        rng: &mut SplitMix,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<(Joints<N>, ContactHistory<N>), FallReason> {
        let s = self.settings;
        let mut f = |x: &Joints<N>| d.rhs(x);
        let t0 = self.t;
        let theta_start = self.theta();
        let mut x = [self.q, self.qd];
        let mut push = s
            .push
            .filter(|p| p.step == step)
            .map(|p| (p, theta_start + p.phase * (theta_minus - theta_start)));
        let mut history = ContactHistory::new(&s);
        d.sensor.draw(rng);
        if d.sensed_theta(&x) < theta_minus {
            let mut n = 0usize;
            loop {
                history.record(n, self.t, &x);
                let y = step_to_event(&x, s.dt, &mut f, |v| d.sensed_theta(v) - theta_minus)
                    .ok_or_else(|| d.failure(&x))?;
                self.t += y.h;
                x = y.x;
                if y.event {
                    break;
                }
                if let Some((p, _)) = push.take_if(|(_, at)| d.theta(&x) >= *at) {
                    d.push(&mut x, p.impulse)?;
                    flight.reset();
                }
                self.q = x[0];
                self.qd = x[1];
                n += 1;
                if n.is_multiple_of(s.record_every) {
                    trace.push(self.sample(step));
                }
                d.check_fall(&x, theta_start, flight, self.t - t0)?;
                d.sensor.draw(rng);
            }
        }
        Ok((x, history))
    }

    /// A step that reached its contact in fewer than [`super::MIN_STEP_INTEGRATION_STEPS`]
    /// integration steps is a fall ([`FallReason::StepTooShort`]); too short for the flight
    /// watch's differences, a flight is checked on the interlock at this (θ, θ̇) and reported
    /// as the cause if it is one.
    fn check_not_too_short(
        &mut self,
        t0: f64,
        x: Joints<N>,
        flight: &FlightWatch,
    ) -> Result<(), FallReason> {
        if self.t - t0 < super::MIN_STEP_INTEGRATION_STEPS * self.settings.dt {
            self.q = x[0];
            self.qd = x[1];
            let theta = self.theta();
            let slope = self.phase.dq_dtheta(theta)[self.robot.passive()];
            let theta_dot = self.theta_dot() / slope;
            flight.check_state(&self.robot, &self.phase, theta, theta_dot)?;
            return Err(FallReason::StepTooShort { time: self.t - t0 });
        }
        Ok(())
    }

    /// The contact signal's delay ([`Sensing::contact_delay`]), from the sensed contact `x`:
    /// late, the step goes on for the delay (θ's range and the step's time checked; a delay
    /// that makes the step longer than `max_step_time` is its stall); early, the impact comes
    /// at the state `-contact_delay` before (the step's start if the step was shorter),
    /// integrated from the last kept state before it, and the trace is cut there. Returns the
    /// state at the impact.
    fn delay_contact(
        &mut self,
        t0: f64,
        mut x: Joints<N>,
        mut history: ContactHistory<N>,
        d: &StepDynamics<R, N>,
        rng: &mut SplitMix,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<Joints<N>, FallReason> {
        let s = self.settings;
        let delay = s.sensing.contact_delay;
        let mut f = |x: &Joints<N>| d.rhs(x);
        if delay > 0.0 {
            let t_end = self.t + delay;
            while self.t < t_end {
                let h = s.dt.min(t_end - self.t);
                x = rk4(&x, h, &mut f).ok_or_else(|| d.failure(&x))?;
                self.t += h;
                d.check_range(d.theta(&x))?;
                d.check_time(self.t - t0)?;
                d.sensor.draw(rng);
            }
        } else if history.keep > 0 {
            let t_at = (self.t + delay).max(t0);
            if let Some((tb, xb)) = history.last_before(t_at) {
                let h = t_at - tb;
                x = xb;
                if h > 0.0 {
                    // Up to `stride` steps of at most dt (one step of h with a stride of 1).
                    let k = (h / s.dt).ceil().clamp(1.0, history.stride as f64 + 1.0);
                    for _ in 0..k as usize {
                        x = rk4(&x, h / k, &mut f).ok_or_else(|| d.failure(&x))?;
                    }
                }
                self.t = tb + h.max(0.0);
                while trace.last().is_some_and(|p| p.t > self.t) {
                    trace.pop();
                }
            }
        }
        Ok(x)
    }

    /// The contact at the current state: the emitted rigid impact with the relabelling
    /// (admissible if the ground's impulse pushes and the old stance foot lifts off), the
    /// [`Kick`] of this step, then a new sensor sample and the new step's constant from the
    /// sensed angular momentum about the new stance foot (Eq. 40).
    fn impact(
        &mut self,
        step: usize,
        d: &StepDynamics<R, N>,
        rng: &mut SplitMix,
    ) -> Result<Contact, FallReason> {
        let c_before = self.sensed_constant(&d.sensor);
        let theta_minus = self.theta();
        let theta_dot_minus = self.theta_dot();
        let step_length = d.plant.step_length(&self.q);
        let imp = d
            .plant
            .rigid_impact(&self.q, &self.qd)
            .ok_or(FallReason::SingularImpact)?;
        let admissible = imp.impulse[2] > 0.0 && imp.stance_foot_velocity[2] >= -1e-9;
        self.q = imp.q_relabelled;
        self.qd = imp.qd_relabelled;
        if let Some(k) = self.settings.kick.filter(|k| k.after_step == step) {
            self.apply_kick(&k);
        }
        if !(self.q.iter().chain(self.qd.iter()).all(|v| v.is_finite())) {
            return Err(FallReason::NumericalFailure);
        }
        d.sensor.draw(rng);
        let c_after = self.sensed_constant(&d.sensor);
        Ok(Contact {
            t: self.t,
            theta_minus,
            theta_dot_minus,
            theta_plus: self.theta(),
            theta_dot_plus: self.theta_dot(),
            c_before,
            c_after,
            step_length,
            impact_admissible: admissible,
            peak_torque: d.peak.get(),
        })
    }
}

/// The most states the full plant keeps for a contact signal that comes early (see
/// [`Sensing::contact_delay`]): with a longer delay (or a finer `dt`) they are kept every few
/// integration steps, and the state at the signal integrated from the last one before it.
pub const HISTORY_STATES: usize = 4096;

impl FullSettings {
    /// Whether the contact signal comes early.
    fn contact_delay_early(&self) -> bool {
        self.sensing.contact_delay < 0.0
    }
}

impl<R: Walker<N>, const N: usize> FullPlant<R, N> {
    /// The constant the controller measures: from the sensed state (the true one without
    /// sensing errors).
    fn sensed_constant(&self, sensor: &Sensor<N>) -> f64 {
        if !self.settings.sensing.is_active() {
            return self.measured_constant();
        }
        let (q, qd) = sensor.sense(&self.q, &self.qd);
        let p = passive_momentum(&self.full, self.robot.passive(), &q, &qd);
        0.5 * p * p - self.phase.d(self.robot.theta_of_q(&q))
    }

    /// Apply a [`Kick`] to the current state.
    fn apply_kick(&mut self, k: &Kick) {
        for i in 0..N.min(KICK_JOINTS) {
            self.q[i] += k.dq[i];
            self.qd[i] += k.dqd[i];
        }
        if k.delta_c != 0.0 {
            let p = passive_momentum(&self.full, self.robot.passive(), &self.q, &self.qd);
            let d = self.phase.d(self.theta());
            let c = 0.5 * p * p - d;
            let want = (2.0 * (c + k.delta_c + d)).max(0.0).sqrt();
            let scale = if p != 0.0 { want / p.abs() } else { 0.0 };
            for v in self.qd.iter_mut() {
                *v *= scale;
            }
        }
    }
}
