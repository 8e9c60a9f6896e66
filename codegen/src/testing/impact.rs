//! The foot-contact (impact) maps of PDAC, three of them, so that their differences can be
//! studied.
//!
//! Model: a planar or spatial robot pinned at its stance foot (the origin of the passive
//! joint, the root of the tree), whose swing foot (a point of a named link) hits level ground.
//! Afterwards the roles swap through a relabelling q⁺ = R(q⁻): one expression per joint, in the
//! old joint coordinates (for the reference robot `robots/gorilla2/sagittal.urdf`:
//! ankle⁺ = ankle − hip_swing, hip_swing⁺ = −hip_swing, hip_trunk⁺ = hip_trunk − hip_swing).
//! θ⁺ is the θ of the relabelled configuration: the passive joint's interlock f₁ is inverted
//! numerically on the phase's θ range (for the paper's f₁(θ) = θ − β, θ⁺ = q₁⁺ + β, Eq. 33).
//!
//! 1. **The paper's map H_s** (Eqs. 36-39, Fig. 4, [`ImpactModel::paper_gain`]):
//!    θ̇⁺ = (l⁻ M(θ⁻)) / (l⁺ M(θ⁺)) · cos(ξ⁻ + ξ⁺) · θ̇⁻, with l, ξ the length and inclination
//!    from vertical of the pendulum from a stance foot to the whole robot's centre of mass.
//! 2. **The exact map on the interlock** ([`ImpactModel::exact_gain`]): the angular momentum
//!    about the new contact point, along the passive joint's world axis a, is conserved
//!    through the impact (the ground's impulse acts at that point), with the velocities before
//!    and after on the interlock: before, q̇⁻ = f′(θ⁻)θ̇⁻ (Eq. 5); after, P⁺ = M(θ⁺)θ̇⁺ (Eq. 36,
//!    the reduced M(θ) = M₁ f′ of Eq. 7 times θ̇ is the angular momentum about the contact). So
//!    θ̇⁺ = L_sw(q⁻, f′(θ⁻)θ̇⁻) / M(θ⁺) with L_sw = a · (L_O − p_sw × P_lin).
//! 3. **The full rigid impact** ([`ImpactModel::rigid`]) on the extended model
//!    q_e = (base_x, base_y, base_z, q) of [`Robot::with_floating_translation`]:
//!    [M_e −Jᵀ; J 0] [q̇_e⁺; Λ] = [M_e q̇_e⁻; 0], J the swing foot's Jacobian, Λ the ground's
//!    impulse on it; then the relabelling, and how far the result leaves the interlock.
//!
//! How they relate: the rigid map conserves the same angular momentum as the exact map, so the
//! post-impact momentum of the rigid map divided by M(θ⁺) *is* the exact gain; but the rigid
//! map's joint velocities are off the interlock (q̇⁺ ≠ f′(θ⁺)θ̇⁺), and the θ̇⁺ read off them by
//! a least-squares fit along f′(θ⁺), or from the passive joint alone, differs from it. On the
//! reference robot the difference is large: without an impulsive hip torque the old stance leg
//! (the new swing leg) keeps turning with the new stance leg (q̇₂⁺ ≈ 0 where the interlock wants
//! 2θ̇⁺), so the fitted θ̇⁺ is well below the others. The
//! paper's H_s replaces the robot by a point mass at its centre of mass that keeps the velocity
//! component perpendicular to the new pendulum; note that, as printed, Eq. (37) puts l⁻ with P⁻
//! (l⁺P⁺ = l⁻P⁻cos), whereas conservation of a point mass's angular momentum about the new
//! contact gives l⁻P⁺ = l⁺P⁻cos; [`PaperImpact::point_mass_gain`] is that variant. The two
//! differ by (l⁻/l⁺)², which is 1 for a symmetric posture.
//!
//! Every function evaluates derived symbolic expressions: the tapes are built once, by
//! [`ImpactModel::new`], with every parameter at its default unless [`ImpactModel::set_param`]
//! says otherwise.

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

use crate::dynamics::{Dynamics, Options};
use crate::model::Robot;
use crate::reduce::Reduced;
use crate::sym::{Arena, EvalError, ExprId, SymId, Tape, default_values};

/// Below this reciprocal condition number (σ_min/σ_max) the contact system
/// [M_e −Jᵀ; J 0] is reported as singular rather than solved.
pub const SINGULAR_RCOND: f64 = 1e-12;

/// Why an impact map cannot be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImpactError {
    /// The swing foot's link is not a link of the robot.
    #[error("unknown swing link '{0}': the robot has no link of that name")]
    UnknownLink(String),
    /// The passive joint does not turn the whole robot about the stance foot.
    #[error(
        "passive joint '{0}' must be the revolute joint at the root of the tree (the stance \
         foot's angular momentum, Eq. 36, is about its axis)"
    )]
    PassiveNotAtRoot(String),
    /// A length or index does not match the robot.
    #[error("{what}: expected {expected}, got {got}")]
    Dimension {
        /// What has the wrong size.
        what: String,
        /// The size needed.
        expected: usize,
        /// The size given.
        got: usize,
    },
    /// The robot and the derived dynamics are not the same robot.
    #[error(
        "the robot's joints ({}) are not the dynamics' joints ({})",
        robot.join(", "),
        dynamics.join(", ")
    )]
    RobotMismatch {
        /// The robot's DOF joints.
        robot: Vec<String>,
        /// The dynamics' DOF joints.
        dynamics: Vec<String>,
    },
    /// A relabelling expression reads something other than the old joint coordinates and the
    /// model's parameters.
    #[error(
        "relabelling of joint '{joint}' reads '{symbol}', which is neither a joint coordinate \
         nor a parameter"
    )]
    Relabel {
        /// The joint whose relabelling is wrong.
        joint: String,
        /// The offending symbol.
        symbol: String,
    },
    /// The contact system [M_e −Jᵀ; J 0] is (numerically) singular.
    #[error(
        "the contact system [M −Jᵀ; J 0] is singular (reciprocal condition number {rcond:.3e} \
         < {SINGULAR_RCOND:e}): some motion is massless and unconstrained by the contact"
    )]
    SingularContact {
        /// σ_min / σ_max of the system's matrix.
        rcond: f64,
    },
    /// The relabelled passive joint is not reached by the interlock on the θ range.
    #[error(
        "θ⁺ is outside the range [{lo}, {hi}]: joint '{joint}' = {value:.6} after the \
         relabelling, but the interlock gives it values between {reach_lo:.6} and {reach_hi:.6} \
         only"
    )]
    ThetaOutOfRange {
        /// The passive joint.
        joint: String,
        /// Its relabelled value.
        value: f64,
        /// Its value at the low end of the range.
        reach_lo: f64,
        /// Its value at the high end of the range.
        reach_hi: f64,
        /// The range's low end.
        lo: f64,
        /// The range's high end.
        hi: f64,
    },
    /// A derived quantity has no finite value.
    #[error("{what} is not finite")]
    NotFinite {
        /// What, and where.
        what: String,
    },
    /// A derived expression reads a symbol that was given no value.
    #[error("{what} reads symbol '{symbol}', which has no value")]
    Unbound {
        /// What was evaluated.
        what: String,
        /// The symbol.
        symbol: String,
    },
}

/// The paper's impact map H_s (Eqs. 36-39) at one θ⁻, with the quantities of Fig. 4.
///
/// Sign conventions (x ahead, z up, in the sagittal x-z plane; the paper's Fig. 4 draws the
/// two pendulums on either side of the vertical through the centre of mass): ξ⁻ is positive
/// when the centre of mass is ahead (+x) of the old stance foot, ξ⁺ positive when it is behind
/// the new stance foot (the old swing foot). The unit vectors from the feet to the centre of
/// mass are then (sin ξ⁻, cos ξ⁻) and (−sin ξ⁺, cos ξ⁺), and ξ⁻ + ξ⁺ is the angle between the two
/// pendulum lines, as in Eq. (37).
#[derive(Debug, Clone, PartialEq)]
pub struct PaperImpact {
    /// H_s = l⁻ M(θ⁻) cos(ξ⁻ + ξ⁺) / (l⁺ M(θ⁺)) (Eqs. 38-39): θ̇⁺ = H_s θ̇⁻.
    pub gain: f64,
    /// The point-mass variant l⁺ M(θ⁻) cos(ξ⁻ + ξ⁺) / (l⁻ M(θ⁺)): Eq. (37) with l⁻ and l⁺
    /// exchanged, as the angular momentum of a point mass about the new contact gives (see the
    /// module documentation).
    pub point_mass_gain: f64,
    /// l⁻: distance from the old stance foot to the centre of mass, in the x-z plane (m).
    pub l_minus: f64,
    /// l⁺: distance from the new stance foot (the old swing foot) to the centre of mass (m).
    pub l_plus: f64,
    /// ξ⁻: inclination from vertical of the old pendulum, positive with the centre of mass
    /// ahead of the old stance foot (rad).
    pub xi_minus: f64,
    /// ξ⁺: inclination from vertical of the new pendulum, positive with the centre of mass
    /// behind the new stance foot (rad).
    pub xi_plus: f64,
    /// θ⁺: the θ of the relabelled configuration R(f(θ⁻)).
    pub theta_plus: f64,
    /// M(θ⁻) (Eq. 7).
    pub m_minus: f64,
    /// M(θ⁺) (Eq. 7).
    pub m_plus: f64,
    /// The centre of mass at impact, in world coordinates (m).
    pub com: [f64; 3],
    /// The old stance foot (the passive joint's origin) in world coordinates (m).
    pub stance_foot: [f64; 3],
    /// The old swing foot in world coordinates (m); its z is the step's ground height.
    pub swing_foot: [f64; 3],
    /// ‖R(f(θ⁻)) − f(θ⁺)‖: whether the relabelled configuration is on the interlock (0 for an
    /// interlock whose positions are impact invariant, as the paper's with β = 0).
    pub position_residual: f64,
}

/// The full rigid impact (item 3 of the module documentation) at one pre-impact state.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidImpact {
    /// q̇⁺, the joint velocities just after impact, in the old labels.
    pub qd_plus: Vec<f64>,
    /// The floating base's translational velocity just after impact (m/s).
    pub base_velocity: [f64; 3],
    /// Λ, the ground's impulse on the swing foot, in world coordinates (N·s); zero in rows that
    /// were dropped as structurally zero.
    pub impulse: [f64; 3],
    /// Λ_z > 0: the ground pushes (it may push, never pull).
    pub pushes: bool,
    /// The old stance foot's velocity just after impact (m/s).
    pub stance_foot_velocity: [f64; 3],
    /// The old stance foot leaves the ground: its z-velocity is ≥ −1e-12 m/s.
    pub lifts_off: bool,
    /// The new stance foot's velocity just after impact (zero: the contact holds).
    pub swing_foot_velocity: [f64; 3],
    /// L_sw before the impact: a · (L_O − p_sw × P) at (q⁻, q̇⁻), a the passive axis.
    pub momentum_before: f64,
    /// The same angular momentum about the new contact point just after the impact.
    pub momentum_after: f64,
    /// q⁺ = R(q⁻).
    pub q_relabelled: Vec<f64>,
    /// q̇⁺ = (∂R/∂q) q̇⁺ in the new labels.
    pub qd_relabelled: Vec<f64>,
    /// M₁(q⁺) q̇⁺ in the new labels: the angular momentum about the new stance foot as the
    /// pinned model of the next step sees it (equals `momentum_after`).
    pub momentum_relabelled: f64,
    /// θ⁺, from the relabelled passive joint.
    pub theta_plus: f64,
    /// θ̇⁺ of the least-squares fit of q̇⁺ (new labels) along f′(θ⁺).
    pub theta_dot_fit: f64,
    /// θ̇⁺ from the passive joint alone: q̇₁⁺ / f₁′(θ⁺) (the paper's θ̇₁, Eq. 33).
    pub theta_dot_passive: f64,
    /// θ̇⁺ from the angular momentum: P⁺ / M(θ⁺) (Eq. 36); the exact map's value.
    pub theta_dot_momentum: f64,
    /// ‖q̇⁺ − f′(θ⁺) θ̇⁺_fit‖: how far the relabelled velocities leave the interlock (rad/s).
    pub velocity_residual: f64,
    /// ‖q⁺ − f(θ⁺)‖: how far the relabelled configuration leaves the interlock (rad).
    pub position_residual: f64,
    /// Rows of the swing foot's Jacobian (0: x, 1: y, 2: z) dropped as structurally zero.
    pub dropped_rows: Vec<usize>,
    /// σ_min / σ_max of the contact system's matrix.
    pub rcond: f64,
}

/// Angular and linear momenta of the pinned model at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct Momenta {
    /// Angular momentum about the stance foot along the passive axis: a · (L_O − p_st × P).
    pub about_stance: f64,
    /// Angular momentum about the swing foot along the passive axis: a · (L_O − p_sw × P).
    pub about_swing: f64,
    /// M₁(q) q̇, the passive row of the mass matrix times q̇ (the left side of Eq. 4).
    pub passive_row: f64,
    /// The linear momentum P (kg·m/s).
    pub linear: [f64; 3],
}

/// The reduced model at one θ.
#[derive(Debug, Clone, PartialEq)]
pub struct OnInterlock {
    /// q = f(θ) (Eq. 2).
    pub q: Vec<f64>,
    /// f′(θ) (Eq. 5).
    pub dq: Vec<f64>,
    /// M(θ) (Eq. 7).
    pub m: f64,
}

/// Outputs of the pinned model's state tape, in order.
struct StateOut {
    first_moment: [f64; 3],
    total_mass: f64,
    swing: [f64; 3],
    stance: [f64; 3],
    axis: [f64; 3],
    momentum: [f64; 6],
    passive_row: f64,
    relabel: Vec<f64>,
    /// ∂Rᵢ/∂qⱼ, row-major.
    relabel_jac: Vec<f64>,
}

/// Outputs of the extended model's tape, in order.
struct ExtOut {
    /// M_e, row-major, N × N.
    mass: Vec<f64>,
    /// The swing foot's Jacobian rows that are kept, each N long.
    j_swing: Vec<Vec<f64>>,
    /// The old stance foot's Jacobian, 3 rows of N.
    j_stance: Vec<Vec<f64>>,
    momentum: [f64; 6],
    swing: [f64; 3],
}

/// The three impact maps of one robot, interlock and relabelling (see the module
/// documentation), as tapes built once and evaluated many times.
#[derive(Debug, Clone)]
pub struct ImpactModel {
    n: usize,
    passive: usize,
    joint_names: Vec<String>,
    range: (f64, f64),
    /// Symbol values of the pinned model's arena (parameters; variables are set per call).
    values: Vec<Option<f64>>,
    theta: SymId,
    q: Vec<SymId>,
    qd: Vec<SymId>,
    /// q(θ) (n), f′(θ) (n), M(θ) (1).
    theta_tape: Tape,
    /// See [`StateOut`].
    state_tape: Tape,
    /// Parameter name → symbol index in the pinned arena.
    params: HashMap<String, usize>,
    /// Symbol values of the extended model's arena.
    ext_values: Vec<Option<f64>>,
    ext_q: Vec<SymId>,
    ext_qd: Vec<SymId>,
    /// See [`ExtOut`].
    ext_tape: Tape,
    ext_params: HashMap<String, usize>,
    /// Kept rows of the swing foot's Jacobian.
    kept_rows: Vec<usize>,
}

fn run(tape: &Tape, values: &[Option<f64>], what: &str) -> Result<Vec<f64>, ImpactError> {
    tape.eval(values).map_err(|e| match e {
        EvalError::NotFinite { index, value } => ImpactError::NotFinite {
            what: format!("{what} (output {index} = {value})"),
        },
        EvalError::Unbound(symbol) => ImpactError::Unbound {
            what: what.to_string(),
            symbol,
        },
    })
}

fn finite(what: &str, x: f64) -> Result<f64, ImpactError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ImpactError::NotFinite {
            what: format!("{what} ({x})"),
        })
    }
}

fn check_len(what: &str, expected: usize, got: usize) -> Result<(), ImpactError> {
    if expected == got {
        Ok(())
    } else {
        Err(ImpactError::Dimension {
            what: what.to_string(),
            expected,
            got,
        })
    }
}

fn three(v: &[f64]) -> [f64; 3] {
    [v[0], v[1], v[2]]
}

fn cross(x: [f64; 3], y: [f64; 3]) -> [f64; 3] {
    [
        x[1] * y[2] - x[2] * y[1],
        x[2] * y[0] - x[0] * y[2],
        x[0] * y[1] - x[1] * y[0],
    ]
}

fn dot(x: [f64; 3], y: [f64; 3]) -> f64 {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}

/// a · (L_O − p × P): the angular momentum about the point p along a, from the spatial
/// momentum at the origin.
fn axial_momentum(axis: [f64; 3], momentum: [f64; 6], p: [f64; 3]) -> f64 {
    let l = three(&momentum[..3]);
    let lin = three(&momentum[3..]);
    let pxp = cross(p, lin);
    dot(axis, [l[0] - pxp[0], l[1] - pxp[1], l[2] - pxp[2]])
}

/// Parameter names of an arena and their symbol indices.
fn parameter_index(arena: &crate::sym::Arena) -> HashMap<String, usize> {
    arena
        .symbols()
        .iter()
        .enumerate()
        .filter(|(_, s)| s.default.is_some())
        .map(|(i, s)| (s.name.clone(), i))
        .collect()
}

impl ImpactModel {
    /// Build the tapes of the three maps.
    ///
    /// - `robot`: the robot `dynamics` was derived from (its extended model
    ///   q_e = (base_x, base_y, base_z, q), [`Robot::with_floating_translation`], is derived
    ///   here with `opts`, which should be the options `dynamics` was derived with);
    /// - `arena`: the arena `dynamics` was derived into (the maps' expressions are added to it);
    /// - `reduced`: the reduced model of the stance phase (Eqs. 5-8), in `arena`;
    /// - `passive`: the passive joint's index in q (the stance ankle, τ₁ = 0, Eq. 1); the
    ///   stance foot is its origin and its world axis is the axis of the angular momenta;
    /// - `swing_link`, `swing_point`: the swing foot, a point (in the link's frame) of a URDF
    ///   link;
    /// - `relabel`: q⁺ = R(q⁻), one expression per joint in q order, in `arena`, of
    ///   the old joint coordinates and parameters only.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        robot: &Robot,
        arena: &mut Arena,
        dynamics: &Dynamics,
        reduced: &Reduced,
        passive: usize,
        swing_link: &str,
        swing_point: [f64; 3],
        relabel: &[ExprId],
        opts: &Options,
    ) -> Result<ImpactModel, ImpactError> {
        let n = dynamics.dof();
        let joint_names = dynamics.joint_names.clone();
        if robot.joint_names() != joint_names {
            return Err(ImpactError::RobotMismatch {
                robot: robot.joint_names(),
                dynamics: joint_names,
            });
        }
        if passive >= n {
            return Err(ImpactError::Dimension {
                what: "passive joint index (number of joints)".into(),
                expected: n,
                got: passive,
            });
        }
        if !dynamics.is_root_revolute(passive) {
            return Err(ImpactError::PassiveNotAtRoot(joint_names[passive].clone()));
        }
        check_len("relabelling (one expression per joint)", n, relabel.len())?;
        check_len("interlock f(θ)", n, reduced.q.len())?;
        check_len("interlock f′(θ)", n, reduced.dq.len())?;
        // The relabelling reads old coordinates and parameters only.
        for (k, &e) in relabel.iter().enumerate() {
            for s in arena.free_symbols(&[e]) {
                let sym = arena.symbol(s);
                if !dynamics.q.contains(&s) && sym.default.is_none() {
                    return Err(ImpactError::Relabel {
                        joint: joint_names[k].clone(),
                        symbol: sym.name.clone(),
                    });
                }
            }
        }

        // The passive joint's body: its frame origin is the stance foot, and it turns about
        // the joint's world axis, which is fixed (the joint is at the root).
        let child = dynamics.robot().bodies[passive + 1].name.clone();
        let unknown = |e: crate::dynamics::UnknownLink| ImpactError::UnknownLink(e.0);
        let swing = dynamics
            .link_point(arena, swing_link, swing_point)
            .map_err(unknown)?;
        let stance = dynamics
            .link_point(arena, &child, [0.0; 3])
            .map_err(unknown)?;
        let axis_local = dynamics.robot().bodies[passive + 1]
            .joint
            .as_ref()
            .map(|j| j.axis)
            .expect("a non-root body has a joint");
        let tip = dynamics
            .link_point(arena, &child, axis_local)
            .map_err(unknown)?;
        let a = &mut *arena;
        let axis: Vec<ExprId> = (0..3).map(|i| a.sub(tip[i], stance[i])).collect();
        let row: Vec<ExprId> = (0..n)
            .map(|j| {
                let v = a.sym(dynamics.qd[j]);
                a.mul(dynamics.mass_matrix[passive][j], v)
            })
            .collect();
        let passive_row = a.sum(&row);
        let mut relabel_jac = Vec::with_capacity(n * n);
        for &r in relabel {
            for &s in &dynamics.q {
                relabel_jac.push(a.diff(r, s));
            }
        }
        let mut outs: Vec<ExprId> = dynamics.first_moment.to_vec();
        outs.push(dynamics.total_mass);
        outs.extend(swing);
        outs.extend(stance);
        outs.extend(axis);
        outs.extend(dynamics.momentum);
        outs.push(passive_row);
        outs.extend(relabel);
        outs.extend(relabel_jac);
        let state_tape = Tape::new(arena, &outs);
        let mut theta_outs = reduced.q.clone();
        theta_outs.extend(&reduced.dq);
        theta_outs.push(reduced.m);
        let theta_tape = Tape::new(arena, &theta_outs);

        // The extended model: the same robot on a translating base, in an arena of its own.
        let mut ext_arena = Arena::new();
        let ext = Dynamics::derive(&mut ext_arena, &robot.with_floating_translation(), opts);
        let big_n = ext.dof();
        check_len("joints of the extended model", n + 3, big_n)?;
        let ext_swing = ext
            .link_point(&mut ext_arena, swing_link, swing_point)
            .map_err(unknown)?;
        let ext_stance = ext
            .link_point(&mut ext_arena, &child, [0.0; 3])
            .map_err(unknown)?;
        let j_swing = ext.jacobian(&mut ext_arena, ext_swing);
        let j_stance = ext.jacobian(&mut ext_arena, ext_stance);
        let kept_rows: Vec<usize> = (0..3)
            .filter(|&r| j_swing[r].iter().any(|&e| !ext_arena.is_num(e, 0.0)))
            .collect();
        let mut ext_outs: Vec<ExprId> = ext.mass_matrix.iter().flatten().copied().collect();
        for &r in &kept_rows {
            ext_outs.extend(&j_swing[r]);
        }
        for row in &j_stance {
            ext_outs.extend(row);
        }
        ext_outs.extend(ext.momentum);
        ext_outs.extend(ext_swing);
        let ext_tape = Tape::new(&ext_arena, &ext_outs);

        Ok(ImpactModel {
            n,
            passive,
            joint_names,
            range: reduced.range,
            values: default_values(arena),
            theta: reduced.theta,
            q: dynamics.q.clone(),
            qd: dynamics.qd.clone(),
            theta_tape,
            state_tape,
            params: parameter_index(arena),
            ext_values: default_values(&ext_arena),
            ext_q: ext.q.clone(),
            ext_qd: ext.qd.clone(),
            ext_tape,
            ext_params: parameter_index(&ext_arena),
            kept_rows,
        })
    }

    /// Set a parameter (by its name in the derived model, e.g. `pitch_hip_trunk` or the
    /// interlock's `beta`) in every tape. Returns whether some tape has it.
    pub fn set_param(&mut self, name: &str, value: f64) -> bool {
        let mut found = false;
        if let Some(&i) = self.params.get(name) {
            self.values[i] = Some(value);
            found = true;
        }
        if let Some(&i) = self.ext_params.get(name) {
            self.ext_values[i] = Some(value);
            found = true;
        }
        found
    }

    /// Number of joints of the pinned model.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// The reduced model at θ: f(θ), f′(θ) (Eqs. 2, 5) and M(θ) (Eq. 7).
    pub fn on_interlock(&self, theta: f64) -> Result<OnInterlock, ImpactError> {
        let mut v = self.values.clone();
        v[self.theta.index()] = Some(theta);
        let out = run(
            &self.theta_tape,
            &v,
            &format!("the interlock at θ = {theta}"),
        )?;
        let n = self.n;
        Ok(OnInterlock {
            q: out[..n].to_vec(),
            dq: out[n..2 * n].to_vec(),
            m: out[2 * n],
        })
    }

    /// θ with f₁(θ) = `q_passive` on the phase's range, f₁ the passive joint's interlock (for
    /// the paper's f₁ = θ − β, Eq. 33: θ = q₁ + β), by bracketed Newton iteration; an error if
    /// the interlock does not reach `q_passive` on the range.
    pub fn theta_of(&self, q_passive: f64) -> Result<f64, ImpactError> {
        let p = self.passive;
        finite("the passive joint's coordinate", q_passive)?;
        let g = |t: f64| -> Result<(f64, f64), ImpactError> {
            let r = self.on_interlock(t)?;
            Ok((r.q[p] - q_passive, r.dq[p]))
        };
        let (lo, hi) = self.range;
        let (g_lo, _) = g(lo)?;
        let (g_hi, _) = g(hi)?;
        if g_lo == 0.0 {
            return Ok(lo);
        }
        if g_hi == 0.0 {
            return Ok(hi);
        }
        if g_lo.signum() == g_hi.signum() {
            return Err(ImpactError::ThetaOutOfRange {
                joint: self.joint_names[p].clone(),
                value: q_passive,
                reach_lo: g_lo + q_passive,
                reach_hi: g_hi + q_passive,
                lo,
                hi,
            });
        }
        // h(t) = s·g(t) rises through zero on [a, b].
        let s = g_hi.signum();
        let (mut a, mut b) = (lo, hi);
        let mut t = 0.5 * (lo + hi);
        for _ in 0..200 {
            let (gt, dg) = g(t)?;
            let h = s * gt;
            if h == 0.0 {
                return Ok(t);
            }
            if h < 0.0 {
                a = t;
            } else {
                b = t;
            }
            let newton = t - gt / dg;
            let next = if newton.is_finite() && newton > a && newton < b {
                newton
            } else {
                0.5 * (a + b)
            };
            if (next - t).abs() <= 4.0 * f64::EPSILON * t.abs().max(1.0) || b - a <= f64::EPSILON {
                return Ok(next);
            }
            t = next;
        }
        Ok(t)
    }

    fn state(&self, q: &[f64], qd: &[f64]) -> Result<StateOut, ImpactError> {
        check_len("q", self.n, q.len())?;
        check_len("q̇", self.n, qd.len())?;
        let mut v = self.values.clone();
        for (s, x) in self.q.iter().zip(q) {
            v[s.index()] = Some(*x);
        }
        for (s, x) in self.qd.iter().zip(qd) {
            v[s.index()] = Some(*x);
        }
        let o = run(&self.state_tape, &v, "the pinned model")?;
        let n = self.n;
        let mut momentum = [0.0; 6];
        momentum.copy_from_slice(&o[13..19]);
        Ok(StateOut {
            first_moment: three(&o[0..3]),
            total_mass: o[3],
            swing: three(&o[4..7]),
            stance: three(&o[7..10]),
            axis: three(&o[10..13]),
            momentum,
            passive_row: o[19],
            relabel: o[20..20 + n].to_vec(),
            relabel_jac: o[20 + n..20 + n + n * n].to_vec(),
        })
    }

    /// The extended model at q_e = (0, 0, 0, q) and q̇_e (all N = n + 3 components).
    fn extended(&self, q: &[f64], qd_e: &[f64]) -> Result<ExtOut, ImpactError> {
        let big_n = self.n + 3;
        let mut v = self.ext_values.clone();
        for (k, (s, sd)) in self.ext_q.iter().zip(&self.ext_qd).enumerate() {
            let x = if k < 3 { 0.0 } else { q[k - 3] };
            v[s.index()] = Some(x);
            v[sd.index()] = Some(qd_e[k]);
        }
        let o = run(&self.ext_tape, &v, "the extended (floating) model")?;
        let nn = big_n * big_n;
        let k = self.kept_rows.len();
        let mut at = nn;
        let mut rows = |count: usize| -> Vec<Vec<f64>> {
            let r = (0..count)
                .map(|i| o[at + i * big_n..at + (i + 1) * big_n].to_vec())
                .collect();
            at += count * big_n;
            r
        };
        let j_swing = rows(k);
        let j_stance = rows(3);
        let mut momentum = [0.0; 6];
        momentum.copy_from_slice(&o[at..at + 6]);
        Ok(ExtOut {
            mass: o[..nn].to_vec(),
            j_swing,
            j_stance,
            momentum,
            swing: three(&o[at + 6..at + 9]),
        })
    }

    /// The pinned model's momenta at (q, q̇): angular momentum along the passive axis about
    /// the stance foot and about the swing foot, M₁(q)q̇ (Eq. 4), and the linear momentum.
    pub fn momenta(&self, q: &[f64], qd: &[f64]) -> Result<Momenta, ImpactError> {
        let s = self.state(q, qd)?;
        Ok(Momenta {
            about_stance: axial_momentum(s.axis, s.momentum, s.stance),
            about_swing: axial_momentum(s.axis, s.momentum, s.swing),
            passive_row: s.passive_row,
            linear: three(&s.momentum[3..]),
        })
    }

    /// The relabelling: q⁺ = R(q) and q̇⁺ = (∂R/∂q) q̇.
    pub fn relabel(&self, q: &[f64], qd: &[f64]) -> Result<(Vec<f64>, Vec<f64>), ImpactError> {
        let s = self.state(q, qd)?;
        let n = self.n;
        let qd_plus = (0..n)
            .map(|i| (0..n).map(|j| s.relabel_jac[i * n + j] * qd[j]).sum())
            .collect();
        Ok((s.relabel, qd_plus))
    }

    /// The paper's impact map H_s at θ⁻ (Eqs. 36-39, Fig. 4), computed from the x-z
    /// components of the centre of mass and the feet at q⁻ = f(θ⁻); see [`PaperImpact`] for
    /// the sign conventions. Positions do not change through the impact, so l⁺ and ξ⁺ are
    /// those of the same centre of mass seen from the old swing foot.
    pub fn paper_gain(&self, theta_minus: f64) -> Result<PaperImpact, ImpactError> {
        let before = self.on_interlock(theta_minus)?;
        let zeros = vec![0.0; self.n];
        let s = self.state(&before.q, &zeros)?;
        let com = s.first_moment.map(|h| h / s.total_mass);
        let (st, sw) = (s.stance, s.swing);
        let (dx_m, dz_m) = (com[0] - st[0], com[2] - st[2]);
        let (dx_p, dz_p) = (sw[0] - com[0], com[2] - sw[2]);
        let l_minus = dx_m.hypot(dz_m);
        let l_plus = dx_p.hypot(dz_p);
        let xi_minus = dx_m.atan2(dz_m);
        let xi_plus = dx_p.atan2(dz_p);
        let theta_plus = self.theta_of(s.relabel[self.passive])?;
        let after = self.on_interlock(theta_plus)?;
        let c = (xi_minus + xi_plus).cos();
        let gain = finite("H_s", l_minus * before.m * c / (l_plus * after.m))?;
        let point_mass_gain = finite(
            "the point-mass gain",
            l_plus * before.m * c / (l_minus * after.m),
        )?;
        let position_residual = s
            .relabel
            .iter()
            .zip(&after.q)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        Ok(PaperImpact {
            gain,
            point_mass_gain,
            l_minus,
            l_plus,
            xi_minus,
            xi_plus,
            theta_plus,
            m_minus: before.m,
            m_plus: after.m,
            com,
            stance_foot: st,
            swing_foot: sw,
            position_residual,
        })
    }

    /// The exact map on the interlock: θ̇⁺/θ̇⁻ = L_sw(f(θ⁻), f′(θ⁻)) / M(θ⁺), from the
    /// conservation of the angular momentum about the new contact point along the passive
    /// axis, with P⁺ = M(θ⁺)θ̇⁺ (Eq. 36) after the impact and q̇⁻ = f′(θ⁻)θ̇⁻ (Eq. 5) before.
    pub fn exact_gain(&self, theta_minus: f64) -> Result<f64, ImpactError> {
        let before = self.on_interlock(theta_minus)?;
        let s = self.state(&before.q, &before.dq)?;
        let l_sw = axial_momentum(s.axis, s.momentum, s.swing);
        let theta_plus = self.theta_of(s.relabel[self.passive])?;
        let after = self.on_interlock(theta_plus)?;
        finite("the exact gain L_sw / M(θ⁺)", l_sw / after.m)
    }

    /// The full rigid impact at (q⁻, q̇⁻), the old stance foot at rest before it: on the
    /// extended model with q_e⁻ = (0, 0, 0, q⁻), q̇_e⁻ = (0, 0, 0, q̇⁻), solve
    /// [M_e −Jᵀ; J 0] [q̇_e⁺; Λ] = [M_e q̇_e⁻; 0] (J the swing foot's Jacobian without its
    /// structurally zero rows), then relabel and measure how far the state leaves the
    /// interlock. A numerically singular system (σ_min/σ_max < [`SINGULAR_RCOND`]) is an error.
    pub fn rigid(&self, q_minus: &[f64], qd_minus: &[f64]) -> Result<RigidImpact, ImpactError> {
        let n = self.n;
        check_len("q⁻", n, q_minus.len())?;
        check_len("q̇⁻", n, qd_minus.len())?;
        for (what, xs) in [("q⁻", q_minus), ("q̇⁻", qd_minus)] {
            if let Some(x) = xs.iter().find(|x| !x.is_finite()) {
                return Err(ImpactError::NotFinite {
                    what: format!("{what} ({x})"),
                });
            }
        }
        let big_n = n + 3;
        let pre = self.state(q_minus, qd_minus)?;
        let momentum_before = axial_momentum(pre.axis, pre.momentum, pre.swing);
        let mut qd_e_minus = vec![0.0; big_n];
        qd_e_minus[3..].copy_from_slice(qd_minus);
        let e = self.extended(q_minus, &qd_e_minus)?;
        let k = e.j_swing.len();
        let size = big_n + k;
        let m = DMatrix::from_row_slice(big_n, big_n, &e.mass);
        let qd_e = DVector::from_column_slice(&qd_e_minus);
        let mut a = DMatrix::zeros(size, size);
        a.view_mut((0, 0), (big_n, big_n)).copy_from(&m);
        for (r, row) in e.j_swing.iter().enumerate() {
            for (c, &x) in row.iter().enumerate() {
                a[(big_n + r, c)] = x;
                a[(c, big_n + r)] = -x;
            }
        }
        let mut rhs = DVector::zeros(size);
        rhs.rows_mut(0, big_n).copy_from(&(&m * &qd_e));
        let sv = a.clone().singular_values();
        let (smax, smin) = (sv.max(), sv.min());
        let rcond = if smax > 0.0 { smin / smax } else { 0.0 };
        if rcond.is_nan() || rcond < SINGULAR_RCOND {
            return Err(ImpactError::SingularContact { rcond });
        }
        let x = a
            .lu()
            .solve(&rhs)
            .ok_or(ImpactError::SingularContact { rcond })?;
        if let Some(v) = x.iter().find(|v| !v.is_finite()) {
            return Err(ImpactError::NotFinite {
                what: format!("the solution of the contact system ({v})"),
            });
        }
        let qd_e_plus: Vec<f64> = x.rows(0, big_n).iter().copied().collect();
        let mut impulse = [0.0; 3];
        for (r, &row) in self.kept_rows.iter().enumerate() {
            impulse[row] = x[big_n + r];
        }
        let post = self.extended(q_minus, &qd_e_plus)?;
        let times = |j: &[f64]| j.iter().zip(&qd_e_plus).map(|(a, b)| a * b).sum::<f64>();
        let stance_foot_velocity = [0, 1, 2].map(|r| times(&e.j_stance[r]));
        let mut swing_foot_velocity = [0.0; 3];
        for (r, &row) in self.kept_rows.iter().enumerate() {
            swing_foot_velocity[row] = times(&e.j_swing[r]);
        }
        let momentum_after = axial_momentum(pre.axis, post.momentum, post.swing);
        let qd_plus = qd_e_plus[3..].to_vec();
        let q_relabelled = pre.relabel.clone();
        let qd_relabelled: Vec<f64> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| pre.relabel_jac[i * n + j] * qd_plus[j])
                    .sum()
            })
            .collect();
        let rel = self.state(&q_relabelled, &qd_relabelled)?;
        let momentum_relabelled = rel.passive_row;
        let theta_plus = self.theta_of(q_relabelled[self.passive])?;
        let on = self.on_interlock(theta_plus)?;
        let ff: f64 = on.dq.iter().map(|x| x * x).sum();
        let theta_dot_fit = finite(
            "the fitted θ̇⁺ (f′(θ⁺) = 0?)",
            on.dq
                .iter()
                .zip(&qd_relabelled)
                .map(|(a, b)| a * b)
                .sum::<f64>()
                / ff,
        )?;
        let velocity_residual = on
            .dq
            .iter()
            .zip(&qd_relabelled)
            .map(|(f, v)| (v - f * theta_dot_fit).powi(2))
            .sum::<f64>()
            .sqrt();
        let position_residual =
            on.q.iter()
                .zip(&q_relabelled)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
        let theta_dot_passive = finite(
            "θ̇⁺ from the passive joint (f₁′(θ⁺) = 0?)",
            qd_relabelled[self.passive] / on.dq[self.passive],
        )?;
        let theta_dot_momentum = finite("P⁺ / M(θ⁺)", momentum_relabelled / on.m)?;
        Ok(RigidImpact {
            qd_plus,
            base_velocity: three(&qd_e_plus[..3]),
            impulse,
            pushes: impulse[2] > 0.0,
            stance_foot_velocity,
            lifts_off: stance_foot_velocity[2] >= -1e-12,
            swing_foot_velocity,
            momentum_before,
            momentum_after,
            q_relabelled,
            qd_relabelled,
            momentum_relabelled,
            theta_plus,
            theta_dot_fit,
            theta_dot_passive,
            theta_dot_momentum,
            velocity_residual,
            position_residual,
            dropped_rows: (0..3).filter(|r| !self.kept_rows.contains(r)).collect(),
            rcond,
        })
    }
}
