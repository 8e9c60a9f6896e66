//! The lateral plant of the 3-D walk: the Collision Inverted Pendulum Model (paper Sec. 3.2,
//! Figs. 5-7) of a lateral robot (`pdac_runtime::LateralWalker`), reduced or full, driven from one foot contact
//! to the next by the time the sagittal plant reaches its contact.
//!
//! Between two contacts the pendulum stands on one foot: phase B (it swings up toward the
//! foot and comes to rest at φ₃), then phase A (it falls back toward the other side, to the next
//! contact). At the rest point the lateral controller sets the next phase A (Sec. 3.2.3's last
//! sentence: Δl of Eq. 68 with φ₀ the measured rest angle and the next φ₃ = −φ₀ᵈ); at the
//! contact the 3-D walk sets the foot-width opening ε ([`LateralPlant::contact`]).
//!
//! - **Reduced**: the phase's target dynamics in momentum form, φ̇ = p/M(φ), ṗ = G(φ)
//!   (d/dt(Mφ̇) = G, Eqs. 57-59), l = f(φ) on the interlock; the impact is the controller's H_l
//!   (Eqs. 63-67) at the opened contact.
//! - **Full**: the emitted 2-DOF model in (φ, l), M(q)q̈ + C(q,q̇)q̇ − G(q) = τ with φ passive and
//!   the length joint a servo, τ_l = −G_l + (Cq̇)_l + K_v m (l̇ᵈ − l̇), l̇ᵈ = f′(φ)φ̇ + k(f(φ) − l):
//!   gravity and centrifugal feed-forward (the pelvis lift Δl is a fraction of a millimetre, far
//!   below what a pure velocity servo's sag under 216 N would leave) and the measured φ̇ in the
//!   feed-forward (F(φ) vanishes at the rest point). The impact is perfectly inelastic at the new
//!   foot: l̇⁺ = 0 and the angular momentum about the new foot, m l (v·e_φ) + Jφ̇, conserved.
//!
//! States are in the frame of the current [`Step`] of `pdac_runtime::lateral` (φ > 0 toward the
//! next stance foot); `side` (±1) maps it to the world's y, and the frame flips at each rest
//! point.

use pdac_runtime::coupling::{Opening, PhaseBPlan, PreContact, open_swing_leg};
use pdac_runtime::lateral::{LateralError, Options, Step, linear_dl, solve_dl};
use pdac_runtime::{FullModel, LateralWalker, Precompute, ReducedModel};

use super::FallReason;
use super::integrate::{Stepped, rk4, step_to_event};
use crate::walk::PlantKind;

/// One RK4 step of at most `h` of a lateral state `x` whose entry `velocity` is φ̇ (or the
/// momentum): in phase B it ends at the rest point, where that entry turns to 0 ([`step_to_event`]).
fn step_in_phase<const K: usize>(
    phase: LateralPhase,
    x: &[f64; K],
    h: f64,
    f: &mut impl FnMut(&[f64; K]) -> Option<[f64; K]>,
    velocity: usize,
) -> Result<Stepped<[f64; K]>, FallReason> {
    if phase == LateralPhase::B {
        step_to_event(x, h, f, |s| -s[velocity])
    } else {
        rk4(x, h, f).map(|x| Stepped { h, x, event: false })
    }
    .ok_or(FallReason::NumericalFailure)
}

/// The two phase models of the lateral robot for a [`Step`] (the contract's
/// [`LateralWalker::phases`]).
pub fn lateral_models<L: LateralWalker>(robot: &L, s: &Step) -> (L::PhaseA, L::PhaseB) {
    robot.phases(s)
}

/// [`lateral_models`] as the lateral controller evaluates them ([`Planned`]: the emitted
/// `precompute()` forms, made when D is first needed; the same M, G, D, equal to rounding).
pub fn lateral_planners<L: LateralWalker>(
    robot: &L,
    s: &Step,
) -> (Planned<L::PhaseA>, Planned<L::PhaseB>) {
    let (a, b) = robot.phases(s);
    (Planned::new(a), Planned::new(b))
}

/// A lateral phase model as the lateral controller evaluates it: the plain emitted model, and
/// its emitted `precompute()` form made the first time D is asked for (D is the costly one:
/// after one precomputation D, G and F are dot products of a few coefficients). M and the
/// interlock stay with the plain model, which computes them in fewer operations. The same
/// M, G, D as the plain model, equal to rounding.
#[derive(Debug, Clone)]
pub struct Planned<P: Precompute<2>> {
    plain: P,
    pre: std::cell::OnceCell<P::Out>,
}

/// The CIPM's mass m and inertia J about its centre of mass, read off the full model at q:
/// M(q) = diag(m l² + J, m) for a body at the end of a massless leg of length l (Eq. 57).
fn body_mass_inertia<F: FullModel<2>>(full: &F, q: &[f64; 2]) -> (f64, f64) {
    let mm = full.mass_matrix(q);
    let m = mm[1][1];
    (m, mm[0][0] - m * q[1] * q[1])
}

impl<P: Precompute<2>> Planned<P> {
    /// The plain model, its precomputed form to be made when needed.
    pub fn new(plain: P) -> Self {
        Planned {
            plain,
            pre: std::cell::OnceCell::new(),
        }
    }
    fn pre(&self) -> &P::Out {
        self.pre.get_or_init(|| self.plain.precompute())
    }
}

impl<P: Precompute<2> + ReducedModel<2>> ReducedModel<2> for Planned<P> {
    fn range(&self) -> (f64, f64) {
        self.plain.range()
    }
    fn m(&self, phi: f64) -> f64 {
        self.plain.m(phi)
    }
    fn g(&self, phi: f64) -> f64 {
        match self.pre.get() {
            Some(p) => p.g(phi),
            None => self.plain.g(phi),
        }
    }
    fn d(&self, phi: f64) -> f64 {
        self.pre().d(phi)
    }
    fn f(&self, phi: f64, c: f64) -> Option<f64> {
        self.pre().f(phi, c)
    }
    fn pdac_constant(&self, phi: f64, phi_dot: f64) -> f64 {
        self.pre().pdac_constant(phi, phi_dot)
    }
    fn q(&self, phi: f64) -> [f64; 2] {
        self.plain.q(phi)
    }
    fn dq_dtheta(&self, phi: f64) -> [f64; 2] {
        self.plain.dq_dtheta(phi)
    }
    fn d2q_dtheta2(&self, phi: f64) -> [f64; 2] {
        self.plain.d2q_dtheta2(phi)
    }
    fn monotone(&self, j: usize) -> bool {
        self.plain.monotone(j)
    }
    fn theta_of(&self, j: usize, value: f64) -> Option<f64> {
        self.plain.theta_of(j, value)
    }
}

/// Which phase of the CIPM the pendulum is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LateralPhase {
    /// Falling away from the stance foot toward the next one (Eq. 50).
    A,
    /// Swinging up over the new stance foot (Eq. 51).
    B,
}

/// One recorded lateral state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralSample {
    /// Time (s).
    pub t: f64,
    /// The step (1-based) the sample belongs to.
    pub step: usize,
    /// The phase.
    pub phase: LateralPhase,
    /// φ in the step's frame (rad).
    pub phi: f64,
    /// φ̇ in the step's frame (rad/s).
    pub phi_dot: f64,
    /// The pendulum's length l (m).
    pub l: f64,
    /// l̇ (m/s).
    pub l_dot: f64,
    /// φ in the world frame (positive toward +y) (rad).
    pub phi_world: f64,
    /// φ̇ in the world frame (rad/s).
    pub phi_world_dot: f64,
    /// The stance foot's y (m).
    pub foot_y: f64,
    /// The other foot's y: the previous stance foot (m).
    pub other_foot_y: f64,
    /// The centre of mass's y and z (m).
    pub com: [f64; 2],
    /// The PDAC constant of the phase, ½(M φ̇)² − D(φ) (Eq. 61).
    pub c: f64,
}

/// The lateral servo and integration settings of the full plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralSettings {
    /// Velocity-servo bandwidth of the length joint K_v (s⁻¹).
    pub kv: f64,
    /// Connection gain k (s⁻¹).
    pub connection: f64,
    /// RK4 step (s).
    pub dt: f64,
    /// Record every this many integration steps.
    pub record_every: usize,
    /// |φ| beyond which the robot has fallen sideways (rad).
    pub max_phi: f64,
}

impl Default for LateralSettings {
    fn default() -> Self {
        LateralSettings {
            kv: 600.0,
            connection: 30.0,
            dt: 2e-4,
            record_every: 10,
            max_phi: 0.5,
        }
    }
}

/// The lateral plant (see the module doc).
#[derive(Debug, Clone)]
pub struct LateralPlant<L: LateralWalker> {
    kind: PlantKind,
    robot: L,
    /// Settings (the reduced plant uses `dt` and `record_every` only).
    pub settings: LateralSettings,
    /// The lateral controller's options for the Δl of each phase A.
    pub options: Options,
    /// φ₀ᵈ: the rest angle each phase A's Δl aims the next phase B at (−φ₀ᵈ).
    pub phi0_d: f64,
    /// Δl exactly from Eq. (68) (`true`) or by the linear Eq. (69).
    pub exact_dl: bool,
    t: f64,
    phase: LateralPhase,
    side: f64,
    foot_y: f64,
    other_y: f64,
    step_a: Step,
    step_b: Step,
    /// (φ, l) and (φ̇, l̇) in the step's frame.
    q: [f64; 2],
    qd: [f64; 2],
    /// When phase A crossed its planned contact angle φ₁.
    crossed: Option<f64>,
    /// The last rest angle (the φ₀ of the current phase A).
    rest: Option<f64>,
}

impl<L: LateralWalker> LateralPlant<L> {
    /// A plant at rest at the start of phase A (the start of Sec. 4.2: "we lifted up the lateral
    /// pendulum to the position at the beginning of phase (A) and released"), with phase A's
    /// step `a` (φ₀ = the release angle, its Δl and φ₁). The next foot is on the +y side.
    pub fn new(kind: PlantKind, robot: L, a: Step, options: Options, phi0_d: f64) -> Self {
        let (pa, _) = robot.phases(&a);
        let q = pa.q(a.phi0);
        LateralPlant {
            kind,
            robot,
            settings: LateralSettings::default(),
            options,
            phi0_d,
            exact_dl: true,
            t: 0.0,
            phase: LateralPhase::A,
            side: 1.0,
            foot_y: 0.0,
            other_y: match options.contact {
                pdac_runtime::lateral::Contact::FootWidth { width, .. } => width,
                pdac_runtime::lateral::Contact::Fixed => 0.0,
            },
            step_a: a,
            step_b: a,
            q,
            qd: [0.0, 0.0],
            crossed: None,
            rest: Some(a.phi0),
        }
    }

    /// The current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The current phase-A step (φ₀, Δl, planned φ₁).
    pub fn step_a(&self) -> Step {
        self.step_a
    }

    /// The rest angle that began the current phase A, if it has begun.
    pub fn rest_angle(&self) -> Option<f64> {
        self.rest
    }

    /// The time phase A crossed its planned contact angle φ₁, if it did.
    pub fn crossed(&self) -> Option<f64> {
        self.crossed
    }

    /// The stance foot's y (m).
    pub fn foot_y(&self) -> f64 {
        self.foot_y
    }

    /// The lateral robot.
    pub fn robot(&self) -> &L {
        &self.robot
    }

    fn models(&self) -> (L::PhaseA, L::PhaseB) {
        match self.phase {
            LateralPhase::A => self.robot.phases(&self.step_a),
            LateralPhase::B => self.robot.phases(&self.step_b),
        }
    }

    fn model_m(&self, phi: f64) -> f64 {
        let (a, b) = self.models();
        match self.phase {
            LateralPhase::A => a.m(phi),
            LateralPhase::B => b.m(phi),
        }
    }

    /// The PDAC constant of the current state in the current phase's model (Eq. 61).
    pub fn constant(&self) -> f64 {
        let (a, b) = self.models();
        let p = self.model_m(self.q[0]) * self.qd[0];
        let d = match self.phase {
            LateralPhase::A => a.d(self.q[0]),
            LateralPhase::B => b.d(self.q[0]),
        };
        0.5 * p * p - d
    }

    /// The current state as a sample of step `step`.
    pub fn sample(&self, step: usize) -> LateralSample {
        let (phi, l) = (self.q[0], self.q[1]);
        LateralSample {
            t: self.t,
            step,
            phase: self.phase,
            phi,
            phi_dot: self.qd[0],
            l,
            l_dot: self.qd[1],
            phi_world: self.side * phi,
            phi_world_dot: self.side * self.qd[0],
            foot_y: self.foot_y,
            other_foot_y: self.other_y,
            com: [self.foot_y + self.side * l * phi.sin(), l * phi.cos()],
            c: self.constant(),
        }
    }

    /// The state just before a contact, as the controller measures it.
    pub fn pre_contact(&self) -> PreContact {
        let a1 = if self.qd[0] != 0.0 {
            self.qd[1] / self.qd[0]
        } else {
            0.0
        };
        PreContact {
            phi1: self.q[0],
            phi1_dot: self.qd[0],
            l_a: self.q[1],
            a1,
        }
    }

    /// The right-hand side of the current phase: reduced (φ, p) or full (φ, l, φ̇, l̇).
    fn rhs_reduced(&self) -> impl FnMut(&[f64; 2]) -> Option<[f64; 2]> + use<L> {
        let (a, b) = self.models();
        let phase = self.phase;
        move |x: &[f64; 2]| {
            let (m, g) = match phase {
                LateralPhase::A => (a.m(x[0]), a.g(x[0])),
                LateralPhase::B => (b.m(x[0]), b.g(x[0])),
            };
            (m > 0.0).then(|| [x[1] / m, g])
        }
    }

    fn rhs_full(&self) -> impl FnMut(&[f64; 4]) -> Option<[f64; 4]> + use<L> {
        let (a, b) = self.models();
        let phase = self.phase;
        let robot = self.robot.full();
        let (kv, k) = (self.settings.kv, self.settings.connection);
        move |x: &[f64; 4]| {
            let q = [x[0], x[1]];
            let qd = [x[2], x[3]];
            let (f, fp) = match phase {
                LateralPhase::A => (a.q(x[0])[1], a.dq_dtheta(x[0])[1]),
                LateralPhase::B => (b.q(x[0])[1], b.dq_dtheta(x[0])[1]),
            };
            let (mut mm, g, c) = robot.dynamics(&q, &qd);
            // The body's mass m = M_ll (Eq. 57).
            let m = mm[1][1];
            let l_dot_d = fp * qd[0] + k * (f - q[1]);
            let tau_l = -g[1] + c[1] + kv * m * (l_dot_d - qd[1]);
            let mut acc = [g[0] - c[0], g[1] - c[1] + tau_l];
            if !pdac_runtime::linalg::solve(&mut mm, &mut acc) {
                return None;
            }
            let out = [qd[0], qd[1], acc[0], acc[1]];
            out.iter().all(|v| v.is_finite()).then_some(out)
        }
    }

    /// Integrates to time `t_end` (the sagittal contact), handling the rest point of phase B
    /// (the frame flips, the controller sets the next phase A). Samples go to `trace`.
    pub fn advance_to(
        &mut self,
        t_end: f64,
        step: usize,
        trace: &mut Vec<LateralSample>,
    ) -> Result<(), FallReason> {
        let dt = self.settings.dt;
        let mut n = 0usize;
        while self.t < t_end - 1e-12 {
            let h = dt.min(t_end - self.t);
            let before = self.q[0];
            let turned = match self.kind {
                PlantKind::Reduced => self.advance_reduced(h)?,
                PlantKind::Full => self.advance_full(h)?,
            };
            if self.phase == LateralPhase::A
                && self.crossed.is_none()
                && before < self.step_a.phi1
                && self.q[0] >= self.step_a.phi1
            {
                // Linear interpolation within the step is ample for a period to 1e-6 s.
                let frac = (self.step_a.phi1 - before) / (self.q[0] - before);
                self.crossed = Some(self.t - h + frac * h);
            }
            if turned {
                trace.push(self.sample(step));
                self.begin_phase_a()?;
            }
            n += 1;
            if n.is_multiple_of(self.settings.record_every) {
                trace.push(self.sample(step));
            }
            if self.q[0].is_nan() || self.q[0].abs() >= self.settings.max_phi {
                return Err(FallReason::LateralFell {
                    phi: self.side * self.q[0],
                });
            }
        }
        Ok(())
    }

    /// One reduced step of at most `h`; `true` if it ended at phase B's rest point.
    fn advance_reduced(&mut self, h: f64) -> Result<bool, FallReason> {
        let m = self.model_m(self.q[0]);
        let x = [self.q[0], m * self.qd[0]];
        let mut f = self.rhs_reduced();
        let Stepped {
            h: used,
            x: y,
            event: turned,
        } = step_in_phase(self.phase, &x, h, &mut f, 1)?;
        self.t += used;
        let (a, b) = self.models();
        let (l, lp) = match self.phase {
            LateralPhase::A => (a.q(y[0])[1], a.dq_dtheta(y[0])[1]),
            LateralPhase::B => (b.q(y[0])[1], b.dq_dtheta(y[0])[1]),
        };
        let phi_dot = if turned {
            0.0
        } else {
            y[1] / self.model_m(y[0])
        };
        self.q = [y[0], l];
        self.qd = [phi_dot, lp * phi_dot];
        Ok(turned)
    }

    /// One full step of at most `h`; `true` if it ended at phase B's rest point.
    fn advance_full(&mut self, h: f64) -> Result<bool, FallReason> {
        let x = [self.q[0], self.q[1], self.qd[0], self.qd[1]];
        let mut f = self.rhs_full();
        let Stepped {
            h: used,
            x: y,
            event: turned,
        } = step_in_phase(self.phase, &x, h, &mut f, 2)?;
        self.t += used;
        self.q = [y[0], y[1]];
        self.qd = [if turned { 0.0 } else { y[2] }, y[3]];
        Ok(turned)
    }

    /// At phase B's rest point: flip the frame and set phase A with Δl of Eq. (68) for the
    /// measured rest angle, aiming the next phase B at −φ₀ᵈ.
    fn begin_phase_a(&mut self) -> Result<(), FallReason> {
        let phi0 = -self.q[0];
        if phi0.is_nan() || phi0 <= 0.0 {
            return Err(FallReason::LateralFell {
                phi: self.side * self.q[0],
            });
        }
        let robot = self.robot.clone();
        let make = |s: &Step| lateral_planners(&robot, s);
        let template = Step {
            phi0,
            phi1: 2.0 * phi0,
            phi2: -2.0 * self.phi0_d,
            phi3: -self.phi0_d,
            dl: 0.0,
        };
        let a = if self.exact_dl {
            solve_dl(&make, &template, &self.options)
        } else {
            linear_dl(&make, &template, &self.options)
        }
        .map_err(|e| FallReason::LateralController(lateral_code(e)))?;
        self.side = -self.side;
        self.q[0] = phi0;
        self.qd[0] = -self.qd[0];
        self.phase = LateralPhase::A;
        self.step_a = a;
        self.crossed = None;
        self.rest = Some(phi0);
        Ok(())
    }

    /// The foot contact with the swing leg opened by `plan.opening.eps`: the new stance foot
    /// `plan.opening.width` from the old one, the impact, and phase B with the interlock of
    /// `plan.step` (Eqs. 72-74 as corrected). The geometry and the impact are recomputed from
    /// the plant's own state (the plan is the controller's prediction of them).
    /// `width` is the nominal distance between the feet the opening is measured from.
    pub fn contact(&mut self, width: f64, plan: &PhaseBPlan) -> Result<Opening, FallReason> {
        let pre = self.pre_contact();
        let opening = open_swing_leg(pre.phi1, pre.l_a, width, plan.opening.eps).ok_or(
            FallReason::LateralFell {
                phi: self.side * pre.phi1,
            },
        )?;
        let x = pre.phi1 - opening.phi2;
        let across = pre.l_a * self.qd[0] * x.cos() + self.qd[1] * x.sin();
        let phi_dot_plus = match self.kind {
            PlantKind::Reduced => plan.gain * pre.phi1_dot,
            PlantKind::Full => {
                let (m, j) = body_mass_inertia(&self.robot.full(), &[pre.phi1, pre.l_a]);
                (m * opening.l_b * across + j * self.qd[0]) / (m * opening.l_b * opening.l_b + j)
            }
        };
        self.other_y = self.foot_y;
        self.foot_y += self.side * opening.width;
        self.step_b = plan.step;
        self.phase = LateralPhase::B;
        self.q = [opening.phi2, opening.l_b];
        self.qd = [phi_dot_plus, 0.0];
        if let PlantKind::Reduced = self.kind {
            let (_, b) = self.models();
            self.q[1] = b.q(opening.phi2)[1];
        }
        self.crossed = None;
        self.rest = None;
        if phi_dot_plus.is_nan() || phi_dot_plus <= 0.0 {
            return Err(FallReason::LateralFell {
                phi: self.side * opening.phi2,
            });
        }
        Ok(opening)
    }
}

/// A short code of a lateral controller failure.
pub fn lateral_code(e: LateralError) -> &'static str {
    match e {
        LateralError::BadArgument => "bad_argument",
        LateralError::Unreachable { .. } => "unreachable",
        LateralError::NoBracket => "no_bracket",
        LateralError::Quadrature(_) => "quadrature",
        LateralError::Root(_) => "root",
    }
}
