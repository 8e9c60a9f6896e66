//! The full plant: the robot's complete Lagrangian dynamics from the emitted model,
//! M(q) q̈ + C(q, q̇)q̇ − G(q) = τ (Eq. 3), with the passive stance ankle (τ = 0), the active
//! joints as stiff velocity servos tracking the controller's θ̇ᵢᵈ (Eqs. 13-16, 33-35), the
//! emitted rigid impact at contact, and fall detection.
//!
//! - **Integration.** Fixed-step RK4 on (q, q̇), q̈ from `pdac_runtime::linalg::solve`; the
//!   servo torques are re-evaluated at every stage (a continuous-time controller).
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
use super::{Contact, FallReason, Plant, Sample};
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
struct SplitMix(u64);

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
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The default servos are stiffer than the K_v = 300 s⁻¹, k = 10 s⁻¹ with which an independent
/// computation first walked this robot (DESIGN.md): those walk too, but they lag the interlock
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

    fn step(
        &mut self,
        step: usize,
        theta_minus: f64,
        c_ctrl: f64,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<Contact, FallReason> {
        let s = self.settings;
        let (lo, hi) = self.phase.range();
        let passive = self.robot.passive();
        let mut gains = [s.connection; N];
        gains[passive] = 0.0;
        let (full, phase, robot) = (self.full.clone(), self.phase.clone(), self.plant.clone());
        let controller_full = self.robot.full();
        let ct_gains = ComputedTorqueGains::critically_damped(s.ct_bandwidth);
        // The fall check's reference: the centre of mass's height at θ = 0 on the interlock (the
        // middle of the range if 0 is outside it).
        let com_reference = com_height_at(&robot, 0.0f64.clamp(lo, hi));
        let undefined = std::cell::Cell::new(false);
        let peak = std::cell::Cell::new(0.0f64);
        let sens = s.sensing;
        let sensing = sens.is_active();
        let mut rng = self.rng.unwrap_or(SplitMix(sens.seed));
        // The sensor noise of the current sample (held for one integration step).
        let noise = std::cell::Cell::new([[0.0f64; N]; 2]);
        let sense = |q: &[f64; N], qd: &[f64; N]| -> ([f64; N], [f64; N]) {
            if !sensing {
                return (*q, *qd);
            }
            let n = noise.get();
            let (mut qs, mut qds) = (*q, *qd);
            for i in 0..N {
                qs[i] += n[0][i];
                if i == passive {
                    qs[i] += sens.ankle_bias;
                }
                if sens.quantum > 0.0 {
                    qs[i] = (qs[i] / sens.quantum).round() * sens.quantum;
                }
                qds[i] += n[1][i];
            }
            (qs, qds)
        };
        let draw = |rng: &mut SplitMix| {
            if sens.encoder_noise != 0.0 || sens.velocity_noise != 0.0 {
                let mut n = [[0.0f64; N]; 2];
                let [nq, nv] = &mut n;
                for (a, b) in nq.iter_mut().zip(nv.iter_mut()) {
                    *a = sens.encoder_noise * rng.normal();
                    *b = sens.velocity_noise * rng.normal();
                }
                noise.set(n);
            }
        };
        // x = [q, q̇].
        let mut f = |x: &[[f64; N]; 2]| -> Option<[[f64; N]; 2]> {
            let (q, qd) = (&x[0], &x[1]);
            let (qs, qds) = sense(q, qd);
            let theta = robot.theta_of_q(&qs);
            let c = if s.continuous_constant {
                let p = passive_momentum(&full, passive, &qs, &qds);
                0.5 * p * p - phase.d(theta)
            } else {
                c_ctrl
            };
            let (m, g, cq) = full.dynamics(q, qd);
            let raw = match s.servo {
                Servo::Velocity => {
                    let Some(want) = velocity_targets(&phase, c, passive, &qs, theta, &gains)
                    else {
                        undefined.set(true);
                        return None;
                    };
                    let mut raw = [0.0; N];
                    for i in 0..N {
                        if i != passive {
                            raw[i] = s.kv * m[i][i] * (want[i] - qds[i]);
                        }
                    }
                    raw
                }
                Servo::ComputedTorque => {
                    let Some(raw) = computed_torque(
                        &controller_full,
                        &phase,
                        passive,
                        &qs,
                        &qds,
                        theta,
                        ct_gains,
                    ) else {
                        undefined.set(true);
                        return None;
                    };
                    raw
                }
            };
            let mut rhs = [0.0; N];
            for i in 0..N {
                let tau = if i == passive {
                    0.0
                } else {
                    peak.set(peak.get().max(raw[i].abs()));
                    raw[i].clamp(-s.torque_limit, s.torque_limit)
                };
                rhs[i] = tau + g[i] - cq[i];
            }
            let mut a = m;
            if !pdac_runtime::linalg::solve(&mut a, &mut rhs) {
                return None;
            }
            Some([*qd, rhs])
        };
        let t0 = self.t;
        let theta_start = self.theta();
        let mut x = [self.q, self.qd];
        let mut n = 0usize;
        let fail = |undefined: &std::cell::Cell<bool>, theta: f64| {
            if undefined.get() {
                FallReason::ControllerUndefined { theta }
            } else {
                FallReason::NumericalFailure
            }
        };
        let th = |x: &[[f64; N]; 2]| robot.theta_of_q(&x[0]);
        // The θ the controller reads (the step-angle event).
        let th_sensed = |x: &[[f64; N]; 2]| robot.theta_of_q(&sense(&x[0], &x[1]).0);
        let push = s.push.filter(|p| p.step == step);
        let push_theta = push.map(|p| theta_start + p.phase * (theta_minus - theta_start));
        let mut pushed = false;
        // The recent states, for a contact signal that comes early: the last |delay| of the
        // step (never more than the step itself, which is at most `max_step_time`), every
        // `stride` integration steps so that at most `HISTORY_STATES` are kept whatever the
        // delay and the step (10⁷ states for a 10 s step at dt = 1 µs; `--scale 1e7` asked for
        // 28 GB). With the delays of the studies (10 ms at 0.2 ms) the stride is 1.
        let (keep, stride) = if s.contact_delay_early() {
            let span = (-sens.contact_delay).min(s.max_step_time);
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
        let mut history: std::collections::VecDeque<(f64, [[f64; N]; 2])> =
            std::collections::VecDeque::with_capacity(keep + 1);
        draw(&mut rng);
        let mut flight = super::FlightWatch::new(robot.parameter("g").unwrap_or(9.81));
        if th_sensed(&x) < theta_minus {
            loop {
                if keep > 0 && n.is_multiple_of(stride) {
                    if history.len() > keep {
                        history.pop_front();
                    }
                    history.push_back((self.t, x));
                }
                let y = step_to_event(&x, s.dt, &mut f, |v| th_sensed(v) - theta_minus)
                    .ok_or_else(|| fail(&undefined, th(&x)))?;
                self.t += y.h;
                x = y.x;
                if y.event {
                    break;
                }
                if let (Some(p), Some(at)) = (push, push_theta)
                    && !pushed
                    && th(&x) >= at
                {
                    pushed = true;
                    let m = full.mass_matrix(&x[0]);
                    let jc = robot.center_of_mass_jacobian(&x[0]);
                    let mut jt = [0.0; N];
                    for (j, v) in jt.iter_mut().enumerate() {
                        *v = jc[0][j] * p.impulse;
                    }
                    let mut a = m;
                    if !pdac_runtime::linalg::solve(&mut a, &mut jt) {
                        return Err(FallReason::NumericalFailure);
                    }
                    for i in 0..N {
                        x[1][i] += jt[i];
                    }
                    flight.reset();
                }
                self.q = x[0];
                self.qd = x[1];
                n += 1;
                if n.is_multiple_of(s.record_every) {
                    trace.push(self.sample(step));
                }
                let theta = th(&x);
                if x[1][passive] < 0.0 && theta < theta_start - 0.02 {
                    return Err(FallReason::FellBackward { theta });
                }
                if theta < lo || theta > hi {
                    return Err(FallReason::ThetaOutOfRange { theta });
                }
                let height = robot.center_of_mass(&x[0])[2] - robot.stance_contact(&x[0])[2];
                if height < s.min_hip_fraction * com_reference {
                    return Err(FallReason::HipTooLow { height });
                }
                flight.push(height, s.dt, theta)?;
                if self.t - t0 > s.max_step_time {
                    return Err(FallReason::Stalled { time: self.t - t0 });
                }
                draw(&mut rng);
            }
        }
        if self.t - t0 < super::MIN_STEP_INTEGRATION_STEPS * s.dt {
            // Too short for the flight watch's differences: a flight is checked on the
            // interlock at this (θ, θ̇), and reported as the cause if it is one.
            self.q = x[0];
            self.qd = x[1];
            let theta = self.theta();
            let slope = self.phase.dq_dtheta(theta)[passive];
            let theta_dot = self.theta_dot() / slope;
            flight.check_state(&self.robot, &self.phase, theta, theta_dot)?;
            return Err(FallReason::StepTooShort { time: self.t - t0 });
        }
        if sens.contact_delay > 0.0 {
            // The contact signal comes late: the step goes on for the delay.
            // A delay that would make the step longer than `max_step_time` is the step's
            // stall, as any step that long.
            let t_end = self.t + sens.contact_delay;
            while self.t < t_end {
                let h = s.dt.min(t_end - self.t);
                x = rk4(&x, h, &mut f).ok_or_else(|| fail(&undefined, th(&x)))?;
                self.t += h;
                let theta = th(&x);
                if theta < lo || theta > hi {
                    return Err(FallReason::ThetaOutOfRange { theta });
                }
                if self.t - t0 > s.max_step_time {
                    return Err(FallReason::Stalled { time: self.t - t0 });
                }
                draw(&mut rng);
            }
        } else if keep > 0 {
            // Early: the impact at the state `-contact_delay` before the event (the step's
            // start if the step was shorter).
            let t_at = (self.t + sens.contact_delay).max(t0);
            while history.len() > 1 && history.back().is_some_and(|(t, _)| *t > t_at) {
                history.pop_back();
            }
            if let Some((tb, xb)) = history.back().copied() {
                let h = t_at - tb;
                x = xb;
                if h > 0.0 {
                    // Up to `stride` steps of at most dt (one step of h with a stride of 1).
                    let k = (h / s.dt).ceil().clamp(1.0, stride as f64 + 1.0);
                    for _ in 0..k as usize {
                        x = rk4(&x, h / k, &mut f).ok_or_else(|| fail(&undefined, th(&x)))?;
                    }
                }
                self.t = tb + h.max(0.0);
                while trace.last().is_some_and(|p| p.t > self.t) {
                    trace.pop();
                }
            }
        }
        self.q = x[0];
        self.qd = x[1];
        trace.push(self.sample(step));
        let c_before = self.sensed_constant(&sense);
        let theta_minus_reached = self.theta();
        let td_minus = self.theta_dot();
        let step_length = robot.step_length(&self.q);
        let imp = robot
            .rigid_impact(&self.q, &self.qd)
            .ok_or(FallReason::SingularImpact)?;
        let admissible = imp.impulse[2] > 0.0 && imp.stance_foot_velocity[2] >= -1e-9;
        self.q = imp.q_relabelled;
        self.qd = imp.qd_relabelled;
        if let Some(k) = s.kick.filter(|k| k.after_step == step) {
            self.apply_kick(&k);
        }
        if !(self.q.iter().chain(self.qd.iter()).all(|v| v.is_finite())) {
            return Err(FallReason::NumericalFailure);
        }
        draw(&mut rng);
        let c_after = self.sensed_constant(&sense);
        self.rng = Some(rng);
        trace.push(self.sample(step + 1));
        Ok(Contact {
            t: self.t,
            theta_minus: theta_minus_reached,
            theta_dot_minus: td_minus,
            theta_plus: self.theta(),
            theta_dot_plus: self.theta_dot(),
            c_before,
            c_after,
            step_length,
            impact_admissible: admissible,
            peak_torque: peak.get(),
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
    fn sensed_constant(
        &self,
        sense: &impl Fn(&[f64; N], &[f64; N]) -> ([f64; N], [f64; N]),
    ) -> f64 {
        if !self.settings.sensing.is_active() {
            return self.measured_constant();
        }
        let (q, qd) = sense(&self.q, &self.qd);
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
