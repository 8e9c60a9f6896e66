//! The whole robot as one spatial plant: a tree rooted at its stance foot's point contact
//! (as the reference robot's `spatial.urdf`), integrated in full 3-D dynamics, its joints driven by
//! servos that realise the sagittal robot's interlock, its steps ended by the swing foot's
//! touchdown and the 3-D rigid impact ([`crate::spatial_impact`]).
//!
//! **The servos** are computed torque on every joint but the contact's two passive ones (the
//! stance ankle's pitch, the sagittal model's passive joint, and its roll, the CIPM's angle).
//! The targets are q*(θ) = A q_s(θ) + b + e_k κ(θ):
//! - the sagittal interlock q_s(θ) of the walker (Eq. 4) through the views' map A;
//! - constant offsets b (e.g. bent knees, [`SpatialPlant::new`]);
//! - the swing knee's clearance bend κ = a sin⁴(πx), x the step's progress in θ from its start
//!   to θ⁻, zero with its first two derivatives at the ends;
//! - ramps s(y) = y³(10 − 15y + 6y²) of the joints outside the views from where the step starts
//!   them to their targets: the hip rolls of the lateral [`Placement`], and, with a swing
//!   height task, every such joint.
//!
//! The actuated joints follow q̈ₐ = q̈*ₐ + K_d(q̇*ₐ − q̇ₐ) + K_p(q*ₐ − qₐ), with q̈* from θ̈. θ is
//! read off the sagittal passive joint (as the stance leg's line, [`SpatialPlant::line`]), so
//! the passive rows M_pp q̈_p + M_pa q̈ₐ = G_p − C_p (τ_p = 0) become a system for the passive
//! accelerations, solved at every stage: 2 × 2, or 3 × 3 with the swing foot's height as a task
//! ([`SpatialSettings::swing_height`], z̈ = J_z q̈ + J̇_z q̇ on the task joint). The lateral plane
//! is passive between contacts: the robot rocks on its ankle roll as the CIPM does, and the
//! lateral controller acts through where the swing foot lands ([`Placement`]).
//!
//! **The stance contact** is checked at every integration step: the ground's force and yaw
//! moment on the foot are the floating-base rows of the floating model's equations,
//! (F, M_z) = (Mₑ q̈ₑ + Cₑ − Gₑ)_base with the base at rest. A negative normal force is
//! [`FallReason::Flight`]; more tangential force than `friction` times the normal force is
//! [`FallReason::Slipped`].
//!
//! **Disturbance hooks (the robustness studies on this plant, `pdac study --plant spatial`; off
//! by default, and then the plant is the one without them).** [`SpatialSettings::sensing`]:
//! the servos, the lateral placement and the constant the controller reads at a contact use
//! the joints as sensed (the full plant's [`Sensing`]: Gaussian noise on every angle and rate
//! drawn once per integration step, the passive pitch's bias, the angles' quantum; its contact
//! delay is not modelled here, the touchdown is the swing foot's), the dynamics, the contact
//! and the fall checks the true ones. [`SpatialSettings::push`]: a horizontal impulse on the
//! whole robot, spread over its links by mass (at the centre of mass, as the full plant's
//! push), Δq̇ = M⁻¹ J_cᵀ p with m J_c the floating model's base rows.
//!
//! The plant implements [`Plant`] in the sagittal robot's coordinates (s = A⁺(q − b)), so that
//! the walk's step loop, the sagittal PDAC controller and its records run on it unchanged. Its
//! PDAC constant is ½P² − D(θ) with P the whole robot's angular momentum about the stance
//! ankle's pitch axis, Σⱼ M_pj q̇ⱼ.

use nalgebra::DMatrix;

use pdac_codegen::dynamics::{Dynamics, Evaluator, Options};
use pdac_codegen::model::Robot;
use pdac_codegen::sym::{Arena, SymId, Tape, default_values};
use pdac_runtime::ReducedModel;

use crate::plant::full::{Sensing, SplitMix};
use crate::plant::{Contact, FallReason, Plant, Sample};
use crate::robot::Walker;
use crate::separation::Views;
use crate::spatial_impact::{LegMap, SpatialImpactError, SpatialImpactModel, with_floating_base};

/// Settings of the spatial plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialSettings {
    /// RK4 step (s).
    pub dt: f64,
    /// The computed-torque servo's bandwidth ω (rad/s): K_p = ω², K_d = 2ω.
    pub bandwidth: f64,
    /// The swing knee: its joint index and the largest bend of its clearance (rad).
    pub clearance: Option<(usize, f64)>,
    /// The swing foot's height as a task: the joint that realises it (the swing knee) and the
    /// lift of the profile z*(x) = lift · sin(πx) (m). Replaces the joint's target and its
    /// clearance bend.
    pub swing_height: Option<(usize, f64)>,
    /// Joints that follow the task joint's departure from its offset, cⱼ (q_task − b_task)
    /// added to their targets (the swing hip and ankle pitch keeping the leg's line as the
    /// knee changes the leg's length).
    pub companions: [Option<(usize, f64)>; 2],
    /// The friction coefficient the stance foot has (tangential over normal force).
    pub friction: f64,
    /// Record every this many integration steps.
    pub record_every: usize,
    /// |lateral joint| beyond which the robot has fallen sideways (rad).
    pub max_roll: f64,
    /// The walk's sagittal controller scales its impact gain by the one each contact showed
    /// ([`pdac_runtime::controller::SagittalController::set_gain_scale`]).
    pub adapt_gain: bool,
    /// What the controllers read of the joints (module doc; default: the true state).
    pub sensing: Sensing,
    /// A push during the walk (module doc; default: none).
    pub push: Option<SpatialPush>,
}

/// A horizontal impulse on the spatial plant, at the whole robot's centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpatialPush {
    /// The step it happens in (1-based).
    pub step: usize,
    /// Once θ has swept this fraction of the step from its start to θ⁻, in [0, 1).
    pub phase: f64,
    /// The impulse (N s) along the stance frame's x (forward) and y (lateral).
    pub impulse: [f64; 2],
}

impl Default for SpatialSettings {
    fn default() -> Self {
        SpatialSettings {
            dt: 2e-4,
            bandwidth: 60.0,
            clearance: None,
            swing_height: None,
            companions: [None; 2],
            friction: 1.0,
            record_every: 10,
            max_roll: 0.6,
            adapt_gain: true,
            sensing: Sensing::default(),
            push: None,
        }
    }
}

/// One recorded state of the spatial plant.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialSample {
    /// Time (s).
    pub t: f64,
    /// The step (1-based).
    pub step: usize,
    /// The spatial joints.
    pub q: Vec<f64>,
    /// Their velocities.
    pub qd: Vec<f64>,
    /// The ground's force on the stance foot (N, stance frame).
    pub force: [f64; 3],
    /// The ground's yaw moment about the contact (N m).
    pub yaw_moment: f64,
}

/// The worst of the stance contact over a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactReport {
    /// The smallest normal force (N).
    pub min_normal: f64,
    /// The largest tangential over normal force.
    pub max_friction: f64,
    /// The largest |yaw moment| (N m).
    pub max_yaw_moment: f64,
    /// The swing foot's lowest height over the middle of the step, x ∈ [0.2, 0.8] of its
    /// progress in θ (m): negative where it would scuff the ground.
    pub min_clearance: f64,
}

/// The spatial plant (module doc).
pub struct SpatialPlant<R: Walker<N>, const N: usize> {
    robot: R,
    phase: R::Phase,
    views: Views,
    /// A⁺: s = A⁺ (q − b).
    left_inverse: DMatrix<f64>,
    /// b: the targets' constant offsets (the knees' nominal bend and the pitches that keep
    /// each leg's hip-to-ankle line where the straight leg has it), q* = A s + b.
    offsets: Vec<f64>,
    /// M, G, C of the tree; in a cell, as [`Plant::measured_constant`] evaluates it from `&self`.
    model: std::cell::RefCell<Evaluator>,
    floating: Evaluator,
    /// The swing point's position, the Jacobian row of its height and J̇_z q̇, with the
    /// values and the q, q̇ symbols they are evaluated at.
    swing: (Tape, Vec<Option<f64>>, Vec<SymId>, Vec<SymId>),
    impact: SpatialImpactModel,
    n: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    t: f64,
    /// The settings.
    pub settings: SpatialSettings,
    /// Every recorded 3-D state.
    pub trace: Vec<SpatialSample>,
    /// The stance contact's worst, one per step walked.
    pub contacts: Vec<ContactReport>,
    /// The impacts, one per step walked.
    pub impacts: Vec<crate::spatial_impact::SpatialImpact>,
    peak_torque: f64,
    /// The swing foot's height at the step's start (m).
    swing_start: f64,
    /// The lateral foot placement (module doc), if the lateral plane is controlled.
    pub placement: Option<Placement>,
    /// This step's ramped joints: (joint, from, to, over [x₀, x₁] of the step's progress).
    ramps: Vec<(usize, f64, f64, f64, f64)>,
    /// Whether this step's placement has been chosen.
    placed: bool,
    /// φ, φ̇ at the step's start and the smallest φ since ([`LateralNow`]).
    lateral_start: (f64, f64),
    lateral_lowest: f64,
    /// The lateral displacement δw of each step's landing foot the placement chose (m).
    pub openings: Vec<f64>,
    /// The θ⁻ each step was planned to end at (rad).
    pub planned: Vec<f64>,
    /// The stance leg's line: the passive coordinate is read as σ = q_pitch + Σ cⱼ (qⱼ − bⱼ)
    /// (with a bent stance knee, c = −½ on it: the line from the ankle to the hip turns by
    /// half the knee's change for equal shank and thigh).
    pub line: Vec<(usize, f64)>,
    /// The sensing noise's generator and the present sample's noise on (q, q̇).
    noise: (Option<SplitMix>, Vec<f64>, Vec<f64>),
    /// Whether the push has been applied.
    pushed: bool,
}

/// The lateral state at the placement's decision, for [`Placement::choose`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LateralNow {
    /// φ: the CIPM's angle from the stance foot, positive toward the swing foot (rad).
    pub phi: f64,
    /// φ̇ (rad/s).
    pub phi_dot: f64,
    /// θ (rad).
    pub theta: f64,
    /// θ̇ (rad/s).
    pub theta_dot: f64,
    /// The step's θ⁻ (rad).
    pub theta_minus: f64,
    /// φ and φ̇ at the step's start, just after the contact (rad, rad/s).
    pub start: (f64, f64),
    /// The smallest φ of the step so far: the rest angle, once φ̇ has turned (rad).
    pub lowest: f64,
}

/// The lateral foot placement: once the step has reached `at` (of its progress x in θ),
/// `choose` maps the lateral state ([`LateralNow`]) to the landing foot's lateral displacement
/// δw (m, positive away from the stance foot) against the unopened leg; the `swing` joint (the
/// swing hip roll) moves the foot there over the rest of the step. Before, it returns from
/// where the last step left it to its offset, as the `stance` joint (the stance hip roll) does
/// over the whole step. `None` from `choose` keeps the leg unopened.
pub struct Placement {
    /// The joint that opens the swing leg.
    pub swing: usize,
    /// The stance leg's joint of the same kind.
    pub stance: usize,
    /// The progress x of the step at which the placement is chosen, in (0, 1).
    pub at: f64,
    /// δw(state).
    pub choose: Box<dyn FnMut(LateralNow) -> Option<f64>>,
}

/// Why a spatial plant cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpatialPlantError {
    /// The impact model.
    #[error(transparent)]
    Impact(#[from] SpatialImpactError),
    /// The views or the state do not fit.
    #[error("the spatial plant does not fit: {0}")]
    Fit(String),
}

impl<R: Walker<N>, const N: usize> SpatialPlant<R, N> {
    /// A plant of the spatial `tree` walking the sagittal `robot`'s interlock through `views`
    /// with the targets' constant `offsets` b (one per joint, or none), started on the
    /// interlock at θ₀ with θ̇₀ and the lateral joint at `roll` = (angle, rate).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: R,
        tree: &Robot,
        views: Views,
        legs: LegMap,
        offsets: &[f64],
        opts: &Options,
        theta0: f64,
        theta_dot0: f64,
        roll: (f64, f64),
    ) -> Result<Self, SpatialPlantError> {
        let mut arena = Arena::new();
        let dynamics = Dynamics::derive(&mut arena, tree, opts);
        let n = dynamics.dof();
        views
            .check(n, N)
            .map_err(|e| SpatialPlantError::Fit(e.to_string()))?;
        let a = DMatrix::from_fn(n, N, |i, j| views.sagittal_map[i][j]);
        let left_inverse = a
            .clone()
            .pseudo_inverse(1e-12)
            .map_err(|e| SpatialPlantError::Fit(e.to_string()))?;
        let offsets = match offsets.len() {
            0 => vec![0.0; n],
            k if k == n && offsets.iter().all(|b| b.is_finite()) => offsets.to_vec(),
            k => {
                return Err(SpatialPlantError::Fit(format!(
                    "{k} target offsets for {n} joints, or not finite"
                )));
            }
        };
        let p = dynamics
            .link_point(&mut arena, &legs.swing_link, legs.swing_point)
            .map_err(SpatialImpactError::from)?;
        let [_, _, jz] = dynamics.jacobian(&mut arena, p);
        // J̇_z q̇ = Σᵢⱼ ∂²z/∂qᵢ∂qⱼ q̇ᵢ q̇ⱼ.
        let (qs, qds) = (dynamics.q.clone(), dynamics.qd.clone());
        let mut terms = Vec::new();
        for (i, &ji) in jz.iter().enumerate() {
            for (j, &qj) in qs.iter().enumerate() {
                let d = arena.diff(ji, qj);
                let (vi, vj) = (arena.sym(qds[i]), arena.sym(qds[j]));
                let t = arena.mul(vi, vj);
                terms.push(arena.mul(d, t));
            }
        }
        let hz = arena.sum(&terms);
        let mut outputs = p.to_vec();
        outputs.extend(&jz);
        outputs.push(hz);
        let swing = (Tape::new(&arena, &outputs), default_values(&arena), qs, qds);
        let model = dynamics.evaluator(&arena);
        let mut floating_arena = Arena::new();
        let floating = Dynamics::derive(&mut floating_arena, &with_floating_base(tree), opts)
            .evaluator(&floating_arena);
        let impact = SpatialImpactModel::new(tree, legs, opts)?;
        let phase = robot.phase();
        let s0 = phase.q(theta0);
        let ds = phase.dq_dtheta(theta0);
        let mut q: Vec<f64> = (0..n)
            .map(|i| offsets[i] + (0..N).map(|j| a[(i, j)] * s0[j]).sum::<f64>())
            .collect();
        let mut qd: Vec<f64> = (0..n)
            .map(|i| (0..N).map(|j| a[(i, j)] * ds[j] * theta_dot0).sum())
            .collect();
        q[views.lateral_joint] += roll.0;
        qd[views.lateral_joint] += roll.1;
        Ok(SpatialPlant {
            robot,
            phase,
            views,
            left_inverse,
            offsets,
            model: std::cell::RefCell::new(model),
            floating,
            swing,
            impact,
            n,
            q,
            qd,
            t: 0.0,
            settings: SpatialSettings::default(),
            trace: Vec::new(),
            contacts: Vec::new(),
            impacts: Vec::new(),
            peak_torque: 0.0,
            swing_start: 0.0,
            placement: None,
            ramps: Vec::new(),
            placed: false,
            lateral_start: (0.0, 0.0),
            lateral_lowest: f64::INFINITY,
            openings: Vec::new(),
            planned: Vec::new(),
            line: Vec::new(),
            noise: (None, vec![0.0; n], vec![0.0; n]),
            pushed: false,
        })
    }

    /// The joints as the controllers read them ([`SpatialSettings::sensing`]): the present
    /// sample's noise, the passive pitch's bias, the angles' quantum.
    fn sense(&self, q: &[f64], qd: &[f64]) -> (Vec<f64>, Vec<f64>) {
        let sens = &self.settings.sensing;
        let (mut qs, mut qds) = (q.to_vec(), qd.to_vec());
        if !sens.is_active() {
            return (qs, qds);
        }
        for i in 0..self.n {
            qs[i] += self.noise.1[i];
            if i == self.views.sagittal_passive {
                qs[i] += sens.ankle_bias;
            }
            if sens.quantum > 0.0 {
                qs[i] = (qs[i] / sens.quantum).round() * sens.quantum;
            }
            qds[i] += self.noise.2[i];
        }
        (qs, qds)
    }

    /// A new sensor sample's noise (nothing drawn without noise).
    fn draw_noise(&mut self) {
        let sens = self.settings.sensing;
        if sens.encoder_noise == 0.0 && sens.velocity_noise == 0.0 {
            return;
        }
        let rng = self.noise.0.get_or_insert(SplitMix(sens.seed));
        for i in 0..self.n {
            self.noise.1[i] = sens.encoder_noise * rng.normal();
            self.noise.2[i] = sens.velocity_noise * rng.normal();
        }
    }

    /// The [`SpatialPush`]'s impulse p = (pₓ, p_y) on the present state: Δq̇ = M⁻¹ J_cᵀ p,
    /// m J_c the x and y base rows of the floating model's M (the base's translations move
    /// every link alike), m its base's own entry.
    fn apply_push(&mut self, p: [f64; 2]) -> Result<(), FallReason> {
        let n = self.n;
        let mut qe = vec![0.0; n + 4];
        qe[4..].copy_from_slice(&self.q);
        let mut qde = vec![0.0; n + 4];
        qde[4..].copy_from_slice(&self.qd);
        let fl = self
            .floating
            .eval(&qe, &qde)
            .map_err(|_| FallReason::NumericalFailure)?;
        let mass = fl.mass_matrix[0][0];
        let rhs = nalgebra::DVector::from_fn(n, |j, _| {
            (fl.mass_matrix[0][4 + j] * p[0] + fl.mass_matrix[1][4 + j] * p[1]) / mass
        });
        let s = self
            .model
            .get_mut()
            .eval(&self.q, &self.qd)
            .map_err(|_| FallReason::NumericalFailure)?;
        let m = DMatrix::from_fn(n, n, |i, j| s.mass_matrix[i][j]);
        let dqd = m.lu().solve(&rhs).ok_or(FallReason::NumericalFailure)?;
        for (v, d) in self.qd.iter_mut().zip(dqd.iter()) {
            *v += d;
        }
        Ok(())
    }

    /// The placement's decision ([`Placement`]) once the step's progress has reached its
    /// `at`: δw from `choose`, turned into the swing joint's target by ∂y/∂q_swing of the swing
    /// foot (a central difference), and the joint's ramp from its present target to it over
    /// the rest of the step.
    fn place(
        &mut self,
        q: &[f64],
        qd: &[f64],
        theta: f64,
        theta_dot: f64,
        span: (f64, f64),
    ) -> Result<(), FallReason> {
        let Some(pl) = &mut self.placement else {
            self.placed = true;
            return Ok(());
        };
        let at = pl.at.clamp(0.05, 0.95);
        if (theta - span.0) < at * (span.1 - span.0) {
            return Ok(());
        }
        self.placed = true;
        let lat = self.views.lateral_joint;
        let now = LateralNow {
            phi: q[lat] + self.views.lateral_rest,
            phi_dot: qd[lat],
            theta,
            theta_dot,
            theta_minus: span.1,
            start: self.lateral_start,
            lowest: self.lateral_lowest,
        };
        let dw = (pl.choose)(now).unwrap_or(0.0);
        let sw = pl.swing;
        let h = 1e-6;
        let mut qp = q.to_vec();
        qp[sw] += h;
        let yp = self.swing_point(&qp).ok_or(FallReason::NumericalFailure)?[1];
        qp[sw] -= 2.0 * h;
        let ym = self.swing_point(&qp).ok_or(FallReason::NumericalFailure)?[1];
        let dy = (yp - ym) / (2.0 * h);
        if dy.abs() < 1e-6 {
            return Err(FallReason::NumericalFailure);
        }
        let from = self.targets(theta, span).0[sw];
        self.ramps.retain(|r| r.0 != sw);
        self.ramps
            .push((sw, from, self.offsets[sw] + dw / dy, at, 1.0));
        self.openings.push(dw);
        Ok(())
    }

    /// Set the lateral joint to `angle` moving at `rate` (rad, rad/s), the rest unchanged.
    pub fn set_lateral(&mut self, angle: f64, rate: f64) {
        self.q[self.views.lateral_joint] = angle;
        self.qd[self.views.lateral_joint] = rate;
    }

    /// The sagittal coordinates s = A⁺ (q − b) of a spatial pose, the passive one read as the
    /// stance leg's line, σ = s_p + Σ cⱼ (qⱼ − bⱼ) ([`SpatialPlant::line`]).
    fn sagittal(&self, q: &[f64]) -> [f64; N] {
        let mut s = [0.0; N];
        for (j, sj) in s.iter_mut().enumerate() {
            *sj = (0..self.n)
                .map(|i| self.left_inverse[(j, i)] * (q[i] - self.offsets[i]))
                .sum();
        }
        let p = self.robot.passive();
        for &(j, c) in &self.line {
            s[p] += c * (q[j] - self.offsets[j]);
        }
        s
    }

    /// The sagittal velocities ṡ = A⁺ q̇, σ̇ = ṡ_p + Σ cⱼ q̇ⱼ.
    fn sagittal_rate(&self, qd: &[f64]) -> [f64; N] {
        let mut s = [0.0; N];
        for (j, sj) in s.iter_mut().enumerate() {
            *sj = (0..self.n).map(|i| self.left_inverse[(j, i)] * qd[i]).sum();
        }
        let p = self.robot.passive();
        for &(j, c) in &self.line {
            s[p] += c * qd[j];
        }
        s
    }

    /// θ and θ̇ of a spatial state (the sagittal passive joint's interlock inverted).
    fn theta_of(&self, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let theta = self.robot.theta_of_q(&self.sagittal(q));
        let p = self.robot.passive();
        let slope = self.phase.dq_dtheta(theta)[p];
        (theta, self.sagittal_rate(qd)[p] / slope)
    }

    /// The swing point at (q, q̇): its position (stance frame), the Jacobian row J_z of its
    /// height and J̇_z q̇.
    fn swing_state(&mut self, q: &[f64], qd: &[f64]) -> Option<([f64; 3], Vec<f64>, f64)> {
        let (tape, values, qs, qds) = &mut self.swing;
        for ((s, sd), (v, vd)) in qs.iter().zip(qds.iter()).zip(q.iter().zip(qd)) {
            values[s.index()] = Some(*v);
            values[sd.index()] = Some(*vd);
        }
        let v = tape.eval(values).ok()?;
        let n = qs.len();
        Some(([v[0], v[1], v[2]], v[3..3 + n].to_vec(), v[3 + n]))
    }

    /// The swing foot's position (stance frame).
    fn swing_point(&mut self, q: &[f64]) -> Option<[f64; 3]> {
        let zero = vec![0.0; q.len()];
        self.swing_state(q, &zero).map(|s| s.0)
    }

    /// The targets q*, and q̇* = u θ̇, q̈* = u θ̈ + w θ̇² with u, w (module doc); the clearance
    /// bend over the step from θ_start to θ⁻ (after θ⁻ the knee is straight).
    fn targets(&self, theta: f64, span: (f64, f64)) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let (qs, d1, d2) = (
            self.phase.q(theta),
            self.phase.dq_dtheta(theta),
            self.phase.d2q_dtheta2(theta),
        );
        let map = |v: &[f64; N]| -> Vec<f64> {
            (0..self.n)
                .map(|i| (0..N).map(|j| self.views.sagittal_map[i][j] * v[j]).sum())
                .collect()
        };
        let (mut q, mut u, mut w) = (map(&qs), map(&d1), map(&d2));
        for (qi, bi) in q.iter_mut().zip(&self.offsets) {
            *qi += bi;
        }
        let width = span.1 - span.0;
        if width.abs() > 1e-12 {
            for &(j, from, to, x0, x1) in &self.ramps {
                // s(y) = y³(10 − 15y + 6y²), y = (x − x₀)/(x₁ − x₀): level at both ends with
                // its second derivative.
                let len = (x1 - x0) * width;
                let y = ((theta - span.0 - x0 * width) / len).clamp(0.0, 1.0);
                let inside = if y > 0.0 && y < 1.0 { 1.0 } else { 0.0 };
                let (sy, dsy, ddsy) = (
                    y * y * y * (10.0 - 15.0 * y + 6.0 * y * y),
                    inside * 30.0 * y * y * (1.0 - y) * (1.0 - y),
                    inside * 60.0 * y * (1.0 - y) * (1.0 - 2.0 * y),
                );
                q[j] = from + (to - from) * sy;
                u[j] = (to - from) * dsy / len;
                w[j] = (to - from) * ddsy / (len * len);
            }
        }
        if let Some((k, amp)) = self.settings.clearance {
            let width = span.1 - span.0;
            let x = ((theta - span.0) / width).clamp(0.0, 1.0);
            if width > 0.0 && x > 0.0 && x < 1.0 {
                // κ = a sin⁴(πx): its first two derivatives vanish at the step's ends, so the
                // targets' accelerations are continuous.
                let pi = core::f64::consts::PI;
                let (sn, cs) = (pi * x).sin_cos();
                q[k] += amp * sn.powi(4);
                u[k] += amp * 4.0 * pi * sn.powi(3) * cs / width;
                w[k] += amp * 4.0 * pi * pi * sn * sn * (3.0 * cs * cs - sn * sn) / (width * width);
            }
        }
        (q, u, w)
    }

    /// q̈ at (q, q̇) under the servos (module doc), and the actuated torques' largest magnitude.
    fn accelerations(
        &mut self,
        q: &[f64],
        qd: &[f64],
        span: (f64, f64),
    ) -> Option<(Vec<f64>, f64)> {
        let n = self.n;
        let s = self.model.get_mut().eval(q, qd).ok()?;
        // The dynamics are the true state's; the servos read the sensed one.
        let (q, qd) = &self.sense(q, qd);
        let (theta, theta_dot) = self.theta_of(q, qd);
        let (mut qt, u, w) = self.targets(theta, span);
        let (pitch, roll) = (self.views.sagittal_passive, self.views.lateral_joint);
        let slope = u[pitch];
        if slope.abs() < 1e-9 {
            return None;
        }
        let (kp, kd) = (
            self.settings.bandwidth * self.settings.bandwidth,
            2.0 * self.settings.bandwidth,
        );
        let task = self.settings.swing_height;
        let task_joint = task.map(|t| t.0);
        // The companions' share of the task joint: targets + c (q_t − b_t), rates + c q̇_t,
        // accelerations + c q̈_t (an unknown: the task's column of P below).
        let mut follow = vec![0.0; n];
        if let Some(t) = task_joint {
            for &(j, c) in self.settings.companions.iter().flatten() {
                follow[j] = c;
            }
            let dev = q[t] - self.offsets[t];
            for j in 0..n {
                if follow[j] != 0.0 {
                    qt[j] += follow[j] * dev;
                }
            }
        }
        // Each actuated joint's servo: q̈ᵢ = uᵢ θ̈ + wᵢ θ̇² + PDᵢ.
        let mut pd = vec![0.0; n];
        for i in 0..n {
            if i == pitch || i == roll || Some(i) == task_joint {
                continue;
            }
            let rate = u[i] * theta_dot + task_joint.map_or(0.0, |t| follow[i] * qd[t]);
            pd[i] = kp * (qt[i] - q[i]) + kd * (rate - qd[i]);
        }
        // θ from the passive coordinate σ = q_pitch + Σ cⱼ (qⱼ − bⱼ) (the stance leg's line):
        // σ̈ = u_pitch θ̈ + w_pitch θ̇² with q̈ⱼ from their servos gives θ̈ = (q̈_pitch + e)/u′,
        // u′ = u_pitch − Σ cⱼ uⱼ and e = Σ cⱼ (wⱼ θ̇² + PDⱼ) − w_pitch θ̇².
        let td2 = theta_dot * theta_dot;
        let mut slope_eff = slope;
        let mut e = -w[pitch] * td2;
        for &(j, c) in &self.line {
            slope_eff -= c * u[j];
            e += c * (w[j] * td2 + pd[j]);
        }
        if slope_eff.abs() < 1e-9 {
            return None;
        }
        // q̈ₐ = kₐ q̈_pitch + rₐ.
        let mut k = vec![0.0; n];
        let mut r = vec![0.0; n];
        for i in 0..n {
            if i == pitch || i == roll || Some(i) == task_joint {
                continue;
            }
            k[i] = u[i] / slope_eff;
            r[i] = k[i] * e + w[i] * td2 + pd[i];
        }
        // The unknowns x = (q̈_roll, q̈_pitch[, q̈_task]), q̈ = P x + r with the columns of P
        // e_roll, k + e_pitch[, e_task]: the passive rows Mₚ q̈ = Gₚ − Cₚ, and the swing
        // foot's height z̈ = J_z q̈ + J̇_z q̇ = z̈* + K_d(ż* − ż) + K_p(z* − z).
        let mut a = [[0.0; 3]; 3];
        let mut b = [0.0; 3];
        let col = |row: &[f64]| -> [f64; 3] {
            [
                row[roll],
                row[pitch] + (0..n).map(|j| row[j] * k[j]).sum::<f64>(),
                task_joint.map_or(0.0, |t| {
                    row[t] + (0..n).map(|j| row[j] * follow[j]).sum::<f64>()
                }),
            ]
        };
        for (row, &p) in [roll, pitch].iter().enumerate() {
            let m = &s.mass_matrix[p];
            a[row] = col(m);
            b[row] = s.gravity[p] - s.coriolis[p] - (0..n).map(|j| m[j] * r[j]).sum::<f64>();
        }
        let dim = if let Some((_, lift)) = task {
            let (pos, jz, hz) = self.swing_state(q, qd)?;
            let z_dot: f64 = (0..n).map(|j| jz[j] * qd[j]).sum();
            // z*(x) = lift sin(πx), x = (θ − θ_start)/(θ⁻ − θ_start): up from the ground and
            // down through it at θ⁻; ż* = z*′ θ̇/Δ, z̈* = z*″ θ̇²/Δ² + z*′ θ̈/Δ.
            let width = span.1 - span.0;
            if width.abs() < 1e-9 {
                return None;
            }
            let pi = core::f64::consts::PI;
            let x = (theta - span.0) / width;
            let (sn, cs) = (pi * x).sin_cos();
            // The height at the step's start blended out by h(x) = (1 − x)²(1 + 2x) (level
            // ends), so that the profile starts where the foot is.
            let z0 = self.swing_start;
            let xc = x.clamp(0.0, 1.0);
            let inside = if x > 0.0 && x < 1.0 { 1.0 } else { 0.0 };
            let (h, dh, ddh) = (
                (1.0 - xc) * (1.0 - xc) * (1.0 + 2.0 * xc),
                inside * 6.0 * xc * (xc - 1.0),
                inside * (12.0 * xc - 6.0),
            );
            let z_t = lift * sn + z0 * h;
            let dz = (lift * pi * cs + z0 * dh) / width;
            let ddz = (-lift * pi * pi * sn + z0 * ddh) / (width * width);
            let rhs = ddz * td2
                + dz * e / slope_eff
                + kd * (dz * theta_dot - z_dot)
                + kp * (z_t - pos[2]);
            a[2] = col(&jz);
            a[2][1] -= dz / slope_eff;
            b[2] = rhs - hz - (0..n).map(|j| jz[j] * r[j]).sum::<f64>();
            3
        } else {
            a[0][2] = 0.0;
            a[1][2] = 0.0;
            a[2] = [0.0, 0.0, 1.0];
            2
        };
        let x = solve3(a, b)?;
        let mut qdd: Vec<f64> = (0..n)
            .map(|i| k[i] * x[1] + r[i] + follow[i] * x[2])
            .collect();
        qdd[roll] = x[0];
        qdd[pitch] = x[1];
        if let (Some(t), 3) = (task_joint, dim) {
            qdd[t] = x[2];
        }
        let mut peak = 0.0f64;
        for i in 0..n {
            if i != pitch && i != roll {
                let tau: f64 = (0..n).map(|j| s.mass_matrix[i][j] * qdd[j]).sum::<f64>()
                    + s.coriolis[i]
                    - s.gravity[i];
                peak = peak.max(tau.abs());
            }
        }
        qdd.iter().all(|v| v.is_finite()).then_some((qdd, peak))
    }

    /// The ground's force and yaw moment on the stance foot at (q, q̇, q̈): the floating
    /// model's base rows with the base at rest.
    fn contact_wrench(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> Option<([f64; 3], f64)> {
        let n = self.n;
        let mut qe = vec![0.0; n + 4];
        qe[4..].copy_from_slice(q);
        let mut qde = vec![0.0; n + 4];
        qde[4..].copy_from_slice(qd);
        let s = self.floating.eval(&qe, &qde).ok()?;
        let row = |r: usize| -> f64 {
            (0..n)
                .map(|j| s.mass_matrix[r][4 + j] * qdd[j])
                .sum::<f64>()
                + s.coriolis[r]
                - s.gravity[r]
        };
        Some(([row(0), row(1), row(2)], row(3)))
    }

    /// One RK4 step of the servoed dynamics from (q, q̇), whose accelerations `a1` the caller
    /// has already evaluated (for the contact check).
    fn rk4(
        &mut self,
        q: &[f64],
        qd: &[f64],
        a1: &[f64],
        h: f64,
        span: (f64, f64),
    ) -> Option<(Vec<f64>, Vec<f64>)> {
        let n = self.n;
        let f = |x: &[f64], v: &[f64], me: &mut Self| {
            me.accelerations(x, v, span).map(|(a, p)| {
                me.peak_torque = me.peak_torque.max(p);
                a
            })
        };
        let add = |a: &[f64], b: &[f64], s: f64| -> Vec<f64> {
            a.iter().zip(b).map(|(x, y)| x + s * y).collect()
        };
        let (q2, v2) = (add(q, qd, 0.5 * h), add(qd, a1, 0.5 * h));
        let a2 = f(&q2, &v2, self)?;
        let (q3, v3) = (add(q, &v2, 0.5 * h), add(qd, &a2, 0.5 * h));
        let a3 = f(&q3, &v3, self)?;
        let (q4, v4) = (add(q, &v3, h), add(qd, &a3, h));
        let a4 = f(&q4, &v4, self)?;
        let qn = (0..n)
            .map(|i| q[i] + h / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]))
            .collect();
        let vn = (0..n)
            .map(|i| qd[i] + h / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]))
            .collect();
        Some((qn, vn))
    }
}

impl<R: Walker<N>, const N: usize> Plant<N> for SpatialPlant<R, N> {
    fn time(&self) -> f64 {
        self.t
    }

    fn theta(&self) -> f64 {
        self.theta_of(&self.q, &self.qd).0
    }

    /// As the controller reads it: from the sensed joints ([`SpatialSettings::sensing`]).
    fn measured_constant(&self) -> f64 {
        let p = self.views.sagittal_passive;
        let (q, qd) = self.sense(&self.q, &self.qd);
        let l: f64 = match self.model.borrow_mut().eval(&q, &qd) {
            Ok(s) => (0..self.n).map(|j| s.mass_matrix[p][j] * qd[j]).sum(),
            Err(_) => return f64::NAN,
        };
        0.5 * l * l - self.phase.d(self.theta_of(&q, &qd).0)
    }

    fn sample(&self, step: usize) -> Sample<N> {
        let (theta, theta_dot) = self.theta_of(&self.q, &self.qd);
        Sample {
            t: self.t,
            theta,
            theta_dot,
            q: self.sagittal(&self.q),
            qd: self.sagittal_rate(&self.qd),
            c: self.measured_constant(),
            step,
        }
    }

    fn step(
        &mut self,
        step: usize,
        theta_minus: f64,
        _c_ctrl: f64,
        trace: &mut Vec<Sample<N>>,
    ) -> Result<Contact, FallReason> {
        let st = self.settings;
        let (lo, hi) = self.phase.range();
        let theta_start = self.theta();
        let span = (theta_start, theta_minus);
        let t0 = self.t;
        self.peak_torque = 0.0;
        let q_start = self.q.clone();
        self.planned.push(theta_minus);
        self.swing_start = self
            .swing_point(&q_start)
            .ok_or(FallReason::NumericalFailure)?[2];
        self.ramps.clear();
        // The joints outside the views (knees, hip and ankle rolls, the swing ankle) move from
        // where the step starts them to their offsets, so that the relabelled legs do not
        // jump at the servos.
        let (pitch, roll) = (self.views.sagittal_passive, self.views.lateral_joint);
        for (j, &start) in q_start.iter().enumerate() {
            let in_views = self.views.sagittal_map[j].iter().any(|a| *a != 0.0);
            let task = self.settings.swing_height.map(|t| t.0) == Some(j);
            if !(in_views || task || j == pitch || j == roll)
                && self.settings.swing_height.is_some()
            {
                self.ramps.push((j, start, self.offsets[j], 0.0, 1.0));
            }
        }
        self.placed = false;
        let lat = self.views.lateral_joint;
        self.lateral_start = (q_start[lat] + self.views.lateral_rest, self.qd[lat]);
        self.lateral_lowest = f64::INFINITY;
        if let Some(pl) = &self.placement {
            let (sw, stj, at) = (pl.swing, pl.stance, pl.at);
            self.ramps.retain(|r| r.0 != sw && r.0 != stj);
            self.ramps
                .push((sw, q_start[sw], self.offsets[sw], 0.0, at.clamp(0.05, 0.95)));
            self.ramps
                .push((stj, q_start[stj], self.offsets[stj], 0.0, 1.0));
        }
        let mut report = ContactReport {
            min_normal: f64::INFINITY,
            min_clearance: f64::INFINITY,
            ..ContactReport::default()
        };
        let c_before;
        let mut count = 0usize;
        loop {
            if let Some(p) = st.push.filter(|p| !self.pushed && p.step == step) {
                let theta = self.theta();
                if theta - theta_start >= p.phase * (theta_minus - theta_start) {
                    self.pushed = true;
                    self.apply_push(p.impulse)?;
                }
            }
            self.draw_noise();
            let (q, qd) = (self.q.clone(), self.qd.clone());
            let (theta, theta_dot) = self.theta_of(&q, &qd);
            if !(lo..=hi).contains(&theta) {
                return Err(FallReason::ThetaOutOfRange { theta });
            }
            if theta_dot < 0.0 {
                return Err(FallReason::FellBackward { theta });
            }
            if q[self.views.lateral_joint].abs() > st.max_roll {
                return Err(FallReason::LateralFell {
                    phi: q[self.views.lateral_joint] + self.views.lateral_rest,
                });
            }
            if self.t - t0 > 5.0 {
                return Err(FallReason::Stalled { time: self.t - t0 });
            }
            let lat = self.views.lateral_joint;
            self.lateral_lowest = self.lateral_lowest.min(q[lat] + self.views.lateral_rest);
            if !self.placed {
                let (sq, sqd) = self.sense(&q, &qd);
                let (s_theta, s_theta_dot) = self.theta_of(&sq, &sqd);
                self.place(&sq, &sqd, s_theta, s_theta_dot, span)?;
            }
            // The stance contact at this state.
            let (qdd, peak) = self
                .accelerations(&q, &qd, span)
                .ok_or(FallReason::ControllerUndefined { theta })?;
            self.peak_torque = self.peak_torque.max(peak);
            let (force, yaw) = self
                .contact_wrench(&q, &qd, &qdd)
                .ok_or(FallReason::NumericalFailure)?;
            let tangential = force[0].hypot(force[1]);
            report.min_normal = report.min_normal.min(force[2]);
            if force[2] <= 0.0 {
                return Err(FallReason::Flight { theta });
            }
            let ratio = tangential / force[2];
            report.max_friction = report.max_friction.max(ratio);
            report.max_yaw_moment = report.max_yaw_moment.max(yaw.abs());
            if ratio > st.friction {
                return Err(FallReason::Slipped { ratio });
            }
            if count.is_multiple_of(st.record_every.max(1)) {
                trace.push(self.sample(step));
                self.trace.push(SpatialSample {
                    t: self.t,
                    step,
                    q: q.clone(),
                    qd: qd.clone(),
                    force,
                    yaw_moment: yaw,
                });
            }
            let before = self.swing_point(&q).ok_or(FallReason::NumericalFailure)?;
            let x = (theta - theta_start) / (theta_minus - theta_start);
            if (0.2..=0.8).contains(&x) {
                report.min_clearance = report.min_clearance.min(before[2]);
            }
            let (qn, vn) = self
                .rk4(&q, &qd, &qdd, st.dt, span)
                .ok_or(FallReason::ControllerUndefined { theta })?;
            let after = self.swing_point(&qn).ok_or(FallReason::NumericalFailure)?;
            count += 1;
            let past_middle = 2.0 * theta > theta_start + theta_minus;
            if past_middle && after[2] <= 0.0 && before[2] > 0.0 {
                // Touchdown inside this step: the fraction where the height crosses zero, by
                // the secant on re-integrated sub-steps.
                let (mut a, mut b) = (0.0, 1.0);
                let (mut za, mut zb) = (before[2], after[2]);
                let mut best = (qn, vn, st.dt);
                for _ in 0..40 {
                    let x = (a + (b - a) * za / (za - zb))
                        .clamp(a + 1e-3 * (b - a), b - 1e-3 * (b - a));
                    let (qx, vx) = self
                        .rk4(&q, &qd, &qdd, x * st.dt, span)
                        .ok_or(FallReason::NumericalFailure)?;
                    let z = self.swing_point(&qx).ok_or(FallReason::NumericalFailure)?[2];
                    best = (qx, vx, x * st.dt);
                    if z.abs() < 1e-12 || (b - a) < 1e-12 {
                        break;
                    }
                    if z > 0.0 {
                        (a, za) = (x, z);
                    } else {
                        (b, zb) = (x, z);
                    }
                }
                self.q = best.0;
                self.qd = best.1;
                self.t += best.2;
                c_before = self.measured_constant();
                break;
            }
            self.q = qn;
            self.qd = vn;
            self.t += st.dt;
            if !self.q.iter().chain(&self.qd).all(|v| v.is_finite()) {
                return Err(FallReason::NumericalFailure);
            }
        }
        let (theta_m, theta_dot_m) = self.theta_of(&self.q, &self.qd);
        let imp = self.impact.impact(&self.q, &self.qd).map_err(|e| match e {
            SpatialImpactError::NoCommonMotion(_) => FallReason::SingularImpact,
            _ => FallReason::NumericalFailure,
        })?;
        let admissible = imp.impulse[2] > 0.0 && imp.old_foot_velocity[2] >= -1e-9;
        let impulse_ratio = imp.impulse[0].hypot(imp.impulse[1]) / imp.impulse[2].max(1e-300);
        if imp.impulse[2] > 0.0 && impulse_ratio > st.friction {
            return Err(FallReason::Slipped {
                ratio: impulse_ratio,
            });
        }
        self.q = imp.q.clone();
        self.qd = imp.qd.clone();
        let step_length = imp.contact[0];
        self.impacts.push(imp);
        self.contacts.push(report);
        let (theta_plus, theta_dot_plus) = self.theta_of(&self.q, &self.qd);
        Ok(Contact {
            t: self.t,
            theta_minus: theta_m,
            theta_dot_minus: theta_dot_m,
            theta_plus,
            theta_dot_plus,
            c_before,
            c_after: self.measured_constant(),
            step_length,
            impact_admissible: admissible,
            peak_torque: self.peak_torque,
        })
    }
}

/// x of A x = b for a 3 × 3 system, by Gaussian elimination with partial pivoting; `None` if A
/// is singular (a pivot below 10⁻¹² of the largest entry) or not finite.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    let scale = a.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return None;
    }
    for c in 0..3 {
        let p = (c..3).max_by(|&i, &j| a[i][c].abs().total_cmp(&a[j][c].abs()))?;
        if a[p][c].abs() <= 1e-12 * scale {
            return None;
        }
        a.swap(c, p);
        b.swap(c, p);
        for r in c + 1..3 {
            let f = a[r][c] / a[c][c];
            let pivot_row = a[c];
            for (x, p) in a[r].iter_mut().zip(pivot_row).skip(c) {
                *x -= f * p;
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = [0.0; 3];
    for c in (0..3).rev() {
        let tail: f64 = (c + 1..3).map(|k| a[c][k] * x[k]).sum();
        x[c] = (b[c] - tail) / a[c][c];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::solve3;
    use proptest::prelude::*;

    proptest! {
        /// Gaussian elimination against nalgebra's LU on random well-conditioned systems.
        #[test]
        fn solve3_is_nalgebras_lu(
            entries in proptest::array::uniform9(-10.0f64..10.0),
            b in proptest::array::uniform3(-10.0f64..10.0),
        ) {
            let a = [
                [entries[0] + 25.0, entries[1], entries[2]],
                [entries[3], entries[4] - 25.0, entries[5]],
                [entries[6], entries[7], entries[8] + 25.0],
            ];
            let m = nalgebra::Matrix3::from_fn(|i, j| a[i][j]);
            let want = m.lu().solve(&nalgebra::Vector3::from(b)).unwrap();
            let got = solve3(a, b).unwrap();
            for i in 0..3 {
                prop_assert!((got[i] - want[i]).abs() < 1e-12 * (1.0 + want[i].abs()));
            }
        }
    }

    #[test]
    fn solve3_refuses_a_singular_system() {
        let a = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]];
        assert!(solve3(a, [1.0, 2.0, 3.0]).is_none());
        assert!(solve3([[f64::NAN; 3]; 3], [0.0; 3]).is_none());
        assert!(solve3([[0.0; 3]; 3], [0.0; 3]).is_none());
    }
}
