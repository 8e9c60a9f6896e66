//! Full rigid-body dynamics of a validated tree, derived symbolically.
//!
//! Takes a [`Robot`] and yields, as expressions of the joint coordinates q, velocities q̇ and
//! (optionally) the named model parameters:
//!
//! - the mass matrix M(q), by the composite-rigid-body algorithm (CRBA);
//! - the gravity vector G(q) = −∂V/∂q (the paper's sign, Eq. 3) and the potential V(q);
//! - the Coriolis/centrifugal vector C(q, q̇)q̇, by the recursive Newton–Euler algorithm (RNEA)
//!   with q̈ = 0 and gravity off;
//! - positions of named link points and their Jacobians.
//!
//! Both algorithms are written in world coordinates with spatial vectors taken at the world
//! origin (Featherstone's notation, angular part first): a body's spatial inertia is then a sum
//! over its links, composite inertias are plain sums, and velocities add along the tree. Each
//! step refers to the previous step's expressions, so the shared DAG grows with the number of
//! joints times the depth, not exponentially as an expanded Lagrangian does. In the RNEA each
//! link's force comes from its own Newton–Euler equations at its centre of mass, moved to the
//! origin (`Ctx::link_force`); the recursions are built under the arena flatten limit that
//! gives the shorter program ([`DERIVE_FLATTEN_LIMITS`]).
//!
//! Gravity is `9.81 m/s²` along −z of the root link's frame unless [`Options::gravity`] says
//! otherwise.
//!
//! # Mimic joints
//!
//! A robot with mimic joints ([`Robot::mimics`]) is, by default ([`MimicMode::Couple`]), derived
//! in its independent coordinates q: the full coordinates are q_full = S q + s0
//! ([`Robot::coupling`]; S has one entry per row, the multiplier, and s0 holds the offsets), and
//! the model is the full model restricted to that subspace, as Pinocchio builds it with mimic
//! joints: M = Sᵀ M_full(q_full) S, G = Sᵀ G_full(q_full), C q̇ = Sᵀ C_full(q_full, S q̇) S q̇
//! (S is constant, so the offset never enters a velocity and no extra Coriolis term appears).
//!
//! The substitution q_mimic := k·q_leader + c, q̇_mimic := k·q̇_leader is made where the
//! coordinates enter the derivation rather than on its results: the joint transform of a mimic
//! joint is built from the expression k·q_leader + c and the RNEA's joint rate from k·q̇_leader
//! (no symbol of a mimic coordinate is ever declared). Every expression of the full model —
//! frames, M_full, G_full, C_full, V, the momentum, link points — is then already the
//! substituted one, shares the DAG with the rest, and needs no substitution pass; the last step
//! applies Sᵀ(…)S to M_full and Sᵀ to G_full and C_full (sums of the full entries scaled by the
//! multipliers). Link-point Jacobians, taken by differentiating with respect to the independent
//! q, come out as J_full S by the chain rule. [`MimicMode::Independent`] ignores the couplings
//! and derives every DOF joint as independent, the model of a robot without mimic tags.

use std::collections::HashMap;

use crate::model::{CoupledCoordinate, JointKind, NamedPose, Pose, Robot};
use crate::sym::{Arena, EvalError, ExprId, SymId, Tape, default_values};

/// The arena flatten limits ([`Arena::with_flatten_limit`]) the recursions are built with; the
/// derivation keeps the one whose M, G and C take the fewest operations. With 1, every stage's
/// sums stay shared operands of the next stage and a number times a sum stays one product, so
/// that the program performs the algorithms' operations as written: that wins on spatial chains
/// (the 24-joint chain's M, G and C take 18 649 operations with named parameters and 17 218
/// with folded ones, against 20 909 and 32 894 with 8). With the arena's default, 8, like terms
/// meet and cancel: that wins on planar robots (the reference robot's 321 operations against
/// 338). Later stages (link points, the reduced models) build with the default.
pub const DERIVE_FLATTEN_LIMITS: [usize; 2] = [crate::sym::expr::FLATTEN_LIMIT, 1];

/// Whether the robot's numbers stay named symbols or are folded into the expressions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ParamMode {
    /// Every non-zero mass, centre-of-mass coordinate, inertia entry, joint-origin coordinate
    /// and joint-origin angle, and the gravity magnitude, is a parameter symbol with the URDF's
    /// value as its default, so that derived equations read like the paper's. Values that are
    /// exactly zero in the URDF are structural zeros.
    #[default]
    Symbolic,
    /// All numbers are folded into the expressions.
    Numeric,
    /// As [`ParamMode::Symbolic`], but the joint-origin angles are folded: each joint frame's
    /// rotation is a matrix of numbers, so that no sine or cosine of a constant angle is left to
    /// run time (masses, lengths, inertias and gravity stay named).
    SymbolicFoldedAngles,
}

/// What the derivation does with the robot's mimic joints ([`Robot::mimics`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MimicMode {
    /// Each mimic joint follows its leader, q_mimic = k·q_leader + c: the model is in the
    /// independent coordinates only (see the module documentation).
    #[default]
    Couple,
    /// Mimic tags are ignored: every DOF joint is an independent coordinate.
    Independent,
}

/// Options of the derivation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Symbolic or numeric parameters.
    pub params: ParamMode,
    /// Gravitational acceleration in the root frame (m/s²).
    pub gravity: [f64; 3],
    /// Couple mimic joints to their leaders, or treat them as independent.
    pub mimic: MimicMode,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            params: ParamMode::Symbolic,
            gravity: [0.0, 0.0, -9.81],
            mimic: MimicMode::Couple,
        }
    }
}

/// A link name that the robot does not have.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("robot has no link named '{0}'")]
pub struct UnknownLink(pub String);

type V3 = [ExprId; 3];
type M3 = [[ExprId; 3]; 3];
/// A spatial vector at the world origin: angular part, then linear part.
type SV = [ExprId; 6];

/// A frame in world coordinates: `world_p = pos + rot · local_p`.
#[derive(Debug, Clone, Copy)]
struct Frame {
    rot: M3,
    pos: V3,
}

/// A spatial inertia about the world origin, stored as mass m, first moment h = m·c and the
/// rotational inertia Ī about the origin; its matrix is [[Ī, [h]×], [[h]×ᵀ, m·1]].
#[derive(Debug, Clone, Copy)]
struct SpatialInertia {
    m: ExprId,
    h: V3,
    ibar: M3,
}

/// One link's mass m, world centre of mass c and rotational inertia about c in world axes
/// I_c = R I Rᵀ: what the Newton–Euler equations of the link need.
#[derive(Debug, Clone, Copy)]
struct LinkMass {
    m: ExprId,
    c: V3,
    ic: M3,
}

/// The derived full model of a robot: the ids of its expressions in the arena it was derived
/// into ([`Dynamics::derive`]), which the caller owns; every method that builds or reads
/// expressions takes that arena.
#[derive(Debug, Clone)]
pub struct Dynamics {
    /// Names of the joints whose coordinates q are, in q order: every DOF joint, or only the
    /// independent ones when mimic joints are coupled.
    pub joint_names: Vec<String>,
    /// The joint coordinates' symbols, in q order.
    pub q: Vec<SymId>,
    /// The joint velocities' symbols, in q order.
    pub qd: Vec<SymId>,
    /// M(q), row-major, symmetric (both halves are the same expressions).
    pub mass_matrix: Vec<Vec<ExprId>>,
    /// G(q) = −∂V/∂q.
    pub gravity: Vec<ExprId>,
    /// C(q, q̇) q̇.
    pub coriolis: Vec<ExprId>,
    /// The potential energy V(q).
    pub potential: ExprId,
    /// The robot's spatial momentum at the world origin, in world coordinates, as a function of
    /// q and q̇: angular momentum about the origin (3), then linear momentum (3). It is
    /// Σₖ Iₖ vₖ over the bodies, with vₖ the spatial velocities of the RNEA pass.
    pub momentum: [ExprId; 6],
    /// The robot's mass times its centre of mass, Σ m·c, in world coordinates (with
    /// [`Dynamics::total_mass`], the centre of mass).
    pub first_moment: [ExprId; 3],
    /// The robot's total mass.
    pub total_mass: ExprId,
    /// The coupling q_full = S q + s0 the model was derived with: one row per DOF joint of the
    /// robot, in the robot's q order (the identity when no joint is coupled).
    pub coupling: Vec<CoupledCoordinate>,
    /// The body of each coordinate of q.
    q_bodies: Vec<usize>,
    robot: Robot,
    frames: Vec<Frame>,
    mode: ParamMode,
    flatten_limit: usize,
}

/// Builds expressions for one robot.
struct Ctx<'a> {
    a: &'a mut Arena,
    mode: ParamMode,
}

impl Ctx<'_> {
    /// A model number: a structural zero, a folded number, or a named parameter.
    fn value(&mut self, name: &str, v: f64) -> ExprId {
        if v == 0.0 {
            return self.a.zero();
        }
        match self.mode {
            ParamMode::Numeric => self.a.num(v),
            ParamMode::Symbolic | ParamMode::SymbolicFoldedAngles => self.a.param(name, v),
        }
    }

    fn zero3(&mut self) -> V3 {
        let z = self.a.zero();
        [z; 3]
    }

    fn identity(&mut self) -> M3 {
        let (z, o) = (self.a.zero(), self.a.one());
        [[o, z, z], [z, o, z], [z, z, o]]
    }

    fn num3(&mut self, v: [f64; 3]) -> V3 {
        v.map(|x| self.a.num(x))
    }

    fn add3(&mut self, x: V3, y: V3) -> V3 {
        [0, 1, 2].map(|i| self.a.add(x[i], y[i]))
    }

    fn scale3(&mut self, s: ExprId, x: V3) -> V3 {
        x.map(|xi| self.a.mul(s, xi))
    }

    fn dot3(&mut self, x: V3, y: V3) -> ExprId {
        let t: Vec<ExprId> = (0..3).map(|i| self.a.mul(x[i], y[i])).collect();
        self.a.sum(&t)
    }

    fn cross(&mut self, x: V3, y: V3) -> V3 {
        let mut out = [x[0]; 3];
        for (i, o) in out.iter_mut().enumerate() {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let p = self.a.mul(x[j], y[k]);
            let q = self.a.mul(x[k], y[j]);
            *o = self.a.sub(p, q);
        }
        out
    }

    fn mat_vec(&mut self, m: &M3, x: V3) -> V3 {
        let rows = *m;
        rows.map(|r| self.dot3(r, x))
    }

    fn mat_mul(&mut self, x: &M3, y: &M3) -> M3 {
        let mut out = *x;
        for (i, row) in out.iter_mut().enumerate() {
            for (j, o) in row.iter_mut().enumerate() {
                let col = [y[0][j], y[1][j], y[2][j]];
                *o = self.dot3(x[i], col);
            }
        }
        out
    }

    /// Rotation about a coordinate axis (0: x, 1: y, 2: z) by an angle expression.
    fn axis_rotation(&mut self, axis: usize, angle: ExprId) -> M3 {
        let c = self.a.cos(angle);
        let s = self.a.sin(angle);
        let ns = self.a.neg(s);
        let mut r = self.identity();
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        r[i][i] = c;
        r[j][j] = c;
        r[i][j] = ns;
        r[j][i] = s;
        r
    }

    /// R = Rz(yaw) · Ry(pitch) · Rx(roll) of a pose. Symbolic angles are named after `name`;
    /// numeric rotations have round-off entries snapped to exact 0 and ±1.
    fn rpy_rotation(&mut self, name: &str, rpy: [f64; 3]) -> M3 {
        match self.mode {
            ParamMode::Numeric | ParamMode::SymbolicFoldedAngles => {
                let r = nalgebra::Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]);
                let m = r.matrix();
                let snap = |x: f64| {
                    if x.abs() < 1e-15 {
                        0.0
                    } else if (x.abs() - 1.0).abs() < 1e-15 {
                        x.signum()
                    } else {
                        x
                    }
                };
                [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.a.num(snap(m[(i, j)]))))
            }
            ParamMode::Symbolic => {
                let mut r = self.identity();
                for (axis, prefix) in [(2, "yaw"), (1, "pitch"), (0, "roll")] {
                    if rpy[axis] != 0.0 {
                        let ang = self.value(&format!("{prefix}_{name}"), rpy[axis]);
                        let e = self.axis_rotation(axis, ang);
                        r = self.mat_mul(&r, &e);
                    }
                }
                r
            }
        }
    }

    /// The frame `f` moved by a pose named `name` (xyz, then rpy, in `f`).
    fn compose(&mut self, f: Frame, name: &str, pose: &Pose) -> Frame {
        let xyz = [
            self.value(&format!("x_{name}"), pose.xyz[0]),
            self.value(&format!("y_{name}"), pose.xyz[1]),
            self.value(&format!("z_{name}"), pose.xyz[2]),
        ];
        let d = self.mat_vec(&f.rot, xyz);
        let pos = self.add3(f.pos, d);
        let r = self.rpy_rotation(name, pose.rpy);
        let rot = self.mat_mul(&f.rot, &r);
        Frame { rot, pos }
    }

    fn compose_chain(&mut self, mut f: Frame, chain: &[NamedPose]) -> Frame {
        for step in chain {
            f = self.compose(f, &step.name, &step.pose);
        }
        f
    }

    /// Rodrigues' rotation about a unit axis: R = cos q · 1 + sin q · [a]× + (1 − cos q) a aᵀ.
    fn joint_rotation(&mut self, axis: [f64; 3], q: ExprId) -> M3 {
        let c = self.a.cos(q);
        let s = self.a.sin(q);
        let one = self.a.one();
        let one_minus_c = self.a.sub(one, c);
        let skew = [
            [0.0, -axis[2], axis[1]],
            [axis[2], 0.0, -axis[0]],
            [-axis[1], axis[0], 0.0],
        ];
        let mut r = self.identity();
        for i in 0..3 {
            for j in 0..3 {
                let diag = if i == j { c } else { self.a.zero() };
                let sk = self.a.scale(skew[i][j], s);
                let outer = self.a.scale(axis[i] * axis[j], one_minus_c);
                r[i][j] = self.a.sum(&[diag, sk, outer]);
            }
        }
        r
    }

    // ---- spatial algebra ---------------------------------------------------------------

    fn split(v: SV) -> (V3, V3) {
        ([v[0], v[1], v[2]], [v[3], v[4], v[5]])
    }

    fn join(w: V3, l: V3) -> SV {
        [w[0], w[1], w[2], l[0], l[1], l[2]]
    }

    fn add6(&mut self, x: SV, y: SV) -> SV {
        [0, 1, 2, 3, 4, 5].map(|i| self.a.add(x[i], y[i]))
    }

    fn dot6(&mut self, x: SV, y: SV) -> ExprId {
        let t: Vec<ExprId> = (0..6).map(|i| self.a.mul(x[i], y[i])).collect();
        self.a.sum(&t)
    }

    fn scale6(&mut self, s: ExprId, x: SV) -> SV {
        x.map(|xi| self.a.mul(s, xi))
    }

    /// Motion cross product v ×ₘ u = [ω × ω_u; ω × v_u + v × ω_u].
    fn cross_motion(&mut self, v: SV, u: SV) -> SV {
        let (w, l) = Self::split(v);
        let (wu, lu) = Self::split(u);
        let a = self.cross(w, wu);
        let b1 = self.cross(w, lu);
        let b2 = self.cross(l, wu);
        let b = self.add3(b1, b2);
        Self::join(a, b)
    }

    /// I · v = [Ī ω + h × v; m v − h × ω].
    fn apply_inertia(&mut self, i: &SpatialInertia, v: SV) -> SV {
        let (w, l) = Self::split(v);
        let iw = self.mat_vec(&i.ibar, w);
        let hl = self.cross(i.h, l);
        let ang = self.add3(iw, hl);
        let ml = self.scale3(i.m, l);
        let hw = self.cross(i.h, w);
        let neg_hw = hw.map(|x| self.a.neg(x));
        let lin = self.add3(ml, neg_hw);
        Self::join(ang, lin)
    }

    /// The sum of two spatial inertias; the rotational part is summed on its upper triangle
    /// and mirrored, so that Ī stays one set of six expressions.
    #[allow(clippy::needless_range_loop)] // (i, j) over the upper triangle of both matrices
    fn add_inertia(&mut self, x: &SpatialInertia, y: &SpatialInertia) -> SpatialInertia {
        let m = self.a.add(x.m, y.m);
        let h = self.add3(x.h, y.h);
        let mut ibar = x.ibar;
        for i in 0..3 {
            for j in i..3 {
                let e = self.a.add(x.ibar[i][j], y.ibar[i][j]);
                ibar[i][j] = e;
                ibar[j][i] = e;
            }
        }
        SpatialInertia { m, h, ibar }
    }

    /// The spatial inertia about the world origin of one link whose frame is `link`:
    /// Ī = R I Rᵀ + m (|c|² 1 − c cᵀ) with c the world centre of mass (parallel axes).
    fn link_inertia(
        &mut self,
        name: &str,
        link: Frame,
        inertial: &crate::model::Inertial,
    ) -> (SpatialInertia, LinkMass) {
        let m = self.value(&format!("m_{name}"), inertial.mass);
        let com_local = [
            self.value(&format!("cx_{name}"), inertial.origin.xyz[0]),
            self.value(&format!("cy_{name}"), inertial.origin.xyz[1]),
            self.value(&format!("cz_{name}"), inertial.origin.xyz[2]),
        ];
        // The COM frame's orientation is folded numerically: the inertia in the link frame is
        // R_c I R_cᵀ, and its six entries are the link's parameters.
        let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.inertia;
        let i_com = nalgebra::Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        let rc = nalgebra::Rotation3::from_euler_angles(
            inertial.origin.rpy[0],
            inertial.origin.rpy[1],
            inertial.origin.rpy[2],
        );
        let i_link = rc.matrix() * i_com * rc.matrix().transpose();
        let names = [
            ["Ixx", "Ixy", "Ixz"],
            ["Ixy", "Iyy", "Iyz"],
            ["Ixz", "Iyz", "Izz"],
        ];
        let mut il = self.identity();
        for i in 0..3 {
            for j in 0..3 {
                il[i][j] = self.value(&format!("{}_{name}", names[i][j]), i_link[(i, j)]);
            }
        }
        let d = self.mat_vec(&link.rot, com_local);
        let c = self.add3(link.pos, d);
        let h = self.scale3(m, c);
        // R I Rᵀ is symmetric: (R I Rᵀ)ᵢⱼ = (R I)ᵢ · Rⱼ on the upper triangle, mirrored.
        let ri = self.mat_mul(&link.rot, &il);
        let cc = self.dot3(c, c);
        let (mut ibar, mut ic) = (il, il);
        for i in 0..3 {
            for j in i..3 {
                let rir = self.dot3(ri[i], link.rot[j]);
                ic[i][j] = rir;
                ic[j][i] = rir;
                let diag = if i == j { cc } else { self.a.zero() };
                let cij = self.a.mul(c[i], c[j]);
                let shift = self.a.sub(diag, cij);
                let ms = self.a.mul(m, shift);
                let e = self.a.add(rir, ms);
                ibar[i][j] = e;
                ibar[j][i] = e;
            }
        }
        (SpatialInertia { m, h, ibar }, LinkMass { m, c, ic })
    }

    /// The force f = I a + v ×* I v a link needs for its spatial acceleration a at velocity v
    /// (spatial vectors at the world origin), from its centre of mass (Newton–Euler):
    /// v_c = v_O + ω × c, a_c = a_O + α × c + ω × v_c, f = m a_c, n_c = I_c α + ω × I_c ω,
    /// and the moment about the origin n_O = n_c + c × f. Fewer operations than the spatial
    /// products at the origin, which carry the parallel-axis terms through both.
    fn link_force(&mut self, l: &LinkMass, v: SV, a: SV) -> SV {
        let (w, vo) = Self::split(v);
        let (al, ao) = Self::split(a);
        let wc = self.cross(w, l.c);
        let vc = self.add3(vo, wc);
        let ac1 = self.cross(al, l.c);
        let ac2 = self.cross(w, vc);
        let ac = self.add3(ao, ac1);
        let ac = self.add3(ac, ac2);
        let f = self.scale3(l.m, ac);
        let ia = self.mat_vec(&l.ic, al);
        let iw = self.mat_vec(&l.ic, w);
        let gyro = self.cross(w, iw);
        let nc = self.add3(ia, gyro);
        let cf = self.cross(l.c, f);
        let n = self.add3(nc, cf);
        Self::join(n, f)
    }
}

impl Dynamics {
    /// Derive the full model of `robot` into `arena`: once for each of [`DERIVE_FLATTEN_LIMITS`]
    /// (each in a copy of `arena`), keeping the derivation whose M, G and C together take the
    /// fewest operations (the first on a tie). `arena` keeps its own flatten limit, which the
    /// later stages build with.
    pub fn derive(arena: &mut Arena, robot: &Robot, opts: &Options) -> Dynamics {
        let mut best: Option<(f64, Arena, Dynamics)> = None;
        for limit in DERIVE_FLATTEN_LIMITS {
            let mut trial = arena.clone();
            let d = Self::derive_with_flatten_limit(&mut trial, robot, opts, limit);
            let ops = crate::sym::dag_ops(&trial, &d.outputs()).total();
            if best.as_ref().is_none_or(|(b, ..)| ops < *b) {
                best = Some((ops, trial, d));
            }
        }
        let (_, trial, d) = best.expect("DERIVE_FLATTEN_LIMITS is not empty");
        *arena = trial;
        d
    }

    /// Derive the full model of `robot` into `arena`, the recursions built with the arena
    /// flatten limit `limit` ([`Arena::with_flatten_limit`]); `arena` is then handed back with
    /// its own limit, which the later stages build with.
    pub fn derive_with_flatten_limit(
        arena: &mut Arena,
        robot: &Robot,
        opts: &Options,
        limit: usize,
    ) -> Dynamics {
        let own = arena.flatten_limit();
        let mut built = std::mem::take(arena).rebuilt_with_flatten_limit(limit);
        let d = Self::build(&mut built, robot, opts, limit);
        *arena = built.rebuilt_with_flatten_limit(own);
        d
    }

    /// The derivation proper, in `a` (whose flatten limit is `limit`).
    fn build(a: &mut Arena, robot: &Robot, opts: &Options, limit: usize) -> Dynamics {
        let mut cx = Ctx {
            a,
            mode: opts.params,
        };
        // The full model has `n` coordinates; q has `joint_names.len()` of them.
        let n = robot.dof();
        let (joint_names, coupling) = match opts.mimic {
            MimicMode::Couple => (robot.independent_joint_names(), robot.coupling()),
            MimicMode::Independent => (
                robot.joint_names(),
                (0..n)
                    .map(|k| CoupledCoordinate {
                        independent: k,
                        multiplier: 1.0,
                        offset: 0.0,
                    })
                    .collect(),
            ),
        };
        let independent: std::collections::HashSet<&str> =
            joint_names.iter().map(String::as_str).collect();
        let q_bodies: Vec<usize> = (1..robot.bodies.len())
            .filter(|&k| {
                robot.bodies[k]
                    .joint
                    .as_ref()
                    .is_some_and(|j| independent.contains(j.name.as_str()))
            })
            .collect();
        let q: Vec<SymId> = joint_names
            .iter()
            .map(|j| {
                cx.a.declare(&format!("q_{j}"), crate::sym::SymbolKind::Variable, None)
            })
            .collect();
        let qd: Vec<SymId> = joint_names
            .iter()
            .map(|j| {
                cx.a.declare(&format!("qd_{j}"), crate::sym::SymbolKind::Variable, None)
            })
            .collect();

        // Forward kinematics, motion subspaces and spatial inertias, root to leaves.
        let root = Frame {
            rot: cx.identity(),
            pos: cx.zero3(),
        };
        let mut frames = vec![root];
        let mut subspaces: Vec<SV> = Vec::with_capacity(n);
        let mut inertias: Vec<SpatialInertia> = Vec::with_capacity(robot.bodies.len());
        let mut masses: Vec<Vec<LinkMass>> = Vec::with_capacity(robot.bodies.len());
        for (k, body) in robot.bodies.iter().enumerate() {
            if let (Some(parent), Some(joint)) = (body.parent, &body.joint) {
                let pf = cx.compose_chain(frames[parent], &joint.parent_chain);
                let jf = cx.compose(pf, &joint.name, &joint.origin);
                let qk = coupled(cx.a, &coupling[k - 1], &q, true);
                let axis = cx.num3(joint.axis);
                let axis_w = cx.mat_vec(&jf.rot, axis);
                let (frame, s) = match joint.kind {
                    JointKind::Revolute { .. } | JointKind::Continuous => {
                        let r = cx.joint_rotation(joint.axis, qk);
                        let rot = cx.mat_mul(&jf.rot, &r);
                        let lin = cx.cross(jf.pos, axis_w);
                        (Frame { rot, pos: jf.pos }, Ctx::join(axis_w, lin))
                    }
                    JointKind::Prismatic { .. } => {
                        let d = cx.scale3(qk, axis_w);
                        let pos = cx.add3(jf.pos, d);
                        let z = cx.zero3();
                        (Frame { rot: jf.rot, pos }, Ctx::join(z, axis_w))
                    }
                };
                frames.push(frame);
                subspaces.push(s);
            }
            let zero = cx.a.zero();
            let mut inertia = SpatialInertia {
                m: zero,
                h: cx.zero3(),
                ibar: [[zero; 3]; 3],
            };
            let mut parts = Vec::with_capacity(body.parts.len());
            for part in &body.parts {
                let lf = cx.compose_chain(frames[k], &part.chain);
                let (li, lm) = cx.link_inertia(&part.link, lf, &part.inertial);
                inertia = cx.add_inertia(&inertia, &li);
                parts.push(lm);
            }
            inertias.push(inertia);
            masses.push(parts);
        }

        // CRBA: composite inertias leaves to root, then M_kj = S_jᵀ (I_c,k S_k) for j on the
        // path from k to the root.
        let mut composite = inertias.clone();
        for k in (1..robot.bodies.len()).rev() {
            if let Some(p) = robot.bodies[k].parent {
                composite[p] = cx.add_inertia(&composite[p], &composite[k]);
            }
        }
        let zero = cx.a.zero();
        let mut mass_matrix = vec![vec![zero; n]; n];
        for k in 1..=n {
            let f = cx.apply_inertia(&composite[k], subspaces[k - 1]);
            let mut j = k;
            loop {
                let mkj = cx.dot6(subspaces[j - 1], f);
                mass_matrix[k - 1][j - 1] = mkj;
                mass_matrix[j - 1][k - 1] = mkj;
                match robot.bodies[j].parent {
                    Some(p) if p >= 1 => j = p,
                    _ => break,
                }
            }
        }

        // Gravity: a spatial acceleration a_g = [0; −g] applied to every body; the generalised
        // force it needs is S_kᵀ (I_c,k a_g) = +∂V/∂q_k, and G = −∂V/∂q.
        // |g| scaled by its largest entry, so that neither 1e155 nor 1e-300 over- or underflows.
        let gmax = opts.gravity.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let gmag = if gmax > 0.0 {
            gmax * (opts
                .gravity
                .iter()
                .map(|x| (x / gmax) * (x / gmax))
                .sum::<f64>())
            .sqrt()
        } else {
            0.0
        };
        let gsym = cx.value("g", gmag);
        let gdir = if gmag > 0.0 {
            opts.gravity.map(|x| x / gmag)
        } else {
            [0.0; 3]
        };
        let gdir = cx.num3(gdir);
        let gvec = cx.scale3(gsym, gdir);
        let up = gvec.map(|x| cx.a.neg(x));
        let z3 = cx.zero3();
        let a_g = Ctx::join(z3, up);
        let gravity: Vec<ExprId> = (1..=n)
            .map(|k| {
                let f = cx.apply_inertia(&composite[k], a_g);
                let t = cx.dot6(subspaces[k - 1], f);
                cx.a.neg(t)
            })
            .collect();
        // V = −Σ m g·c = −g · Σ h.
        let potential = {
            let hsum = composite[0].h;
            let d = cx.dot3(gvec, hsum);
            cx.a.neg(d)
        };

        // RNEA with q̈ = 0 and no gravity: C(q, q̇) q̇.
        let z6 = [zero; 6];
        let mut vel = vec![z6; robot.bodies.len()];
        let mut acc = vec![z6; robot.bodies.len()];
        let mut force = vec![z6; robot.bodies.len()];
        for k in 1..robot.bodies.len() {
            let p = robot.bodies[k].parent.unwrap_or(0);
            let qdk = coupled(cx.a, &coupling[k - 1], &qd, false);
            let sq = cx.scale6(qdk, subspaces[k - 1]);
            vel[k] = cx.add6(vel[p], sq);
            let ca = cx.cross_motion(vel[k], sq);
            acc[k] = cx.add6(acc[p], ca);
            for part in &masses[k] {
                let f = cx.link_force(part, vel[k], acc[k]);
                force[k] = cx.add6(force[k], f);
            }
        }
        for k in (1..robot.bodies.len()).rev() {
            if let Some(p) = robot.bodies[k].parent.filter(|&p| p >= 1) {
                force[p] = cx.add6(force[p], force[k]);
            }
        }
        let coriolis: Vec<ExprId> = (1..=n)
            .map(|k| cx.dot6(subspaces[k - 1], force[k]))
            .collect();
        let (mass_matrix, gravity, coriolis) = if joint_names.len() == n {
            (mass_matrix, gravity, coriolis)
        } else {
            restrict(
                cx.a,
                &coupling,
                joint_names.len(),
                &mass_matrix,
                &gravity,
                &coriolis,
            )
        };
        let mut momentum = z6;
        for k in 1..robot.bodies.len() {
            let mk = cx.apply_inertia(&inertias[k], vel[k]);
            momentum = cx.add6(momentum, mk);
        }

        Dynamics {
            joint_names,
            q,
            qd,
            mass_matrix,
            gravity,
            coriolis,
            potential,
            momentum,
            first_moment: composite[0].h,
            total_mass: composite[0].m,
            coupling,
            q_bodies,
            robot: robot.clone(),
            frames,
            mode: opts.params,
            flatten_limit: limit,
        }
    }

    /// The arena flatten limit M, G and C were built with ([`DERIVE_FLATTEN_LIMITS`]).
    pub fn flatten_limit(&self) -> usize {
        self.flatten_limit
    }

    /// Number of degrees of freedom.
    pub fn dof(&self) -> usize {
        self.q.len()
    }

    /// The robot the model was derived from.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The joints of the coordinates q, in q order (without the coupled mimic joints).
    pub fn joints(&self) -> impl Iterator<Item = &crate::model::Joint> {
        self.q_bodies
            .iter()
            .filter_map(|&b| self.robot.bodies[b].joint.as_ref())
    }

    /// Whether joint `k` (in q order) is a revolute or continuous joint that is the only joint
    /// on the root body, so that it turns the whole robot.
    pub fn is_root_revolute(&self, k: usize) -> bool {
        let bodies = &self.robot.bodies;
        let on_root = bodies.iter().filter(|b| b.parent == Some(0)).count();
        self.q_bodies
            .get(k)
            .and_then(|&b| bodies.get(b))
            .is_some_and(|b| {
                b.parent == Some(0)
                    && on_root == 1
                    && matches!(
                        b.joint.as_ref().map(|j| j.kind),
                        Some(JointKind::Revolute { .. } | JointKind::Continuous)
                    )
            })
    }

    /// World position of the point `offset` (in the link's frame) of a URDF link, built in the
    /// model's arena.
    pub fn link_point(
        &self,
        arena: &mut Arena,
        link: &str,
        offset: [f64; 3],
    ) -> Result<[ExprId; 3], UnknownLink> {
        let (body, chain) = self
            .robot
            .find_link(link)
            .ok_or_else(|| UnknownLink(link.to_string()))?;
        let chain = chain.to_vec();
        let mut cx = Ctx {
            a: arena,
            mode: self.mode,
        };
        let f = cx.compose_chain(self.frames[body], &chain);
        let off = cx.num3(offset);
        let d = cx.mat_vec(&f.rot, off);
        Ok(cx.add3(f.pos, d))
    }

    /// The Jacobian ∂p/∂q of a point (3 rows, one column per joint), by differentiation in the
    /// model's arena.
    pub fn jacobian(&self, arena: &mut Arena, p: [ExprId; 3]) -> [Vec<ExprId>; 3] {
        let cols: Vec<Vec<ExprId>> = self.q.iter().map(|&s| arena.diff_all(&p, s)).collect();
        [0, 1, 2].map(|r| cols.iter().map(|c| c[r]).collect())
    }

    /// Every expression of the full model, in the order M (row-major), G, C.
    pub fn outputs(&self) -> Vec<ExprId> {
        let mut v: Vec<ExprId> = self.mass_matrix.iter().flatten().copied().collect();
        v.extend(&self.gravity);
        v.extend(&self.coriolis);
        v
    }

    /// An evaluator of M, G and C at numeric states, with the parameters at their defaults in
    /// the model's arena.
    pub fn evaluator(&self, arena: &Arena) -> Evaluator {
        Evaluator {
            tape: Tape::new(arena, &self.outputs()),
            values: default_values(arena),
            q: self.q.clone(),
            qd: self.qd.clone(),
        }
    }

    /// The parameter symbols of the model's arena and their values, in declaration order.
    pub fn parameters(&self, arena: &Arena) -> Vec<(String, f64)> {
        arena
            .symbols()
            .iter()
            .filter_map(|s| s.default.map(|v| (s.name.clone(), v)))
            .collect()
    }

    /// Substitution map fixing every parameter of the model's arena to its value (to fold a
    /// symbolic model).
    pub fn parameter_values(&self, arena: &mut Arena) -> HashMap<SymId, ExprId> {
        let syms: Vec<(SymId, f64)> = (0..arena.symbols().len())
            .filter_map(|i| arena.symbols()[i].default.map(|v| (SymId(i as u32), v)))
            .collect();
        syms.into_iter().map(|(s, v)| (s, arena.num(v))).collect()
    }
}

/// Full coordinate `c` as an expression of the independent ones: `multiplier · xs[independent]`
/// plus `offset` if `with_offset` (q_full = S q + s0 for coordinates, q̇_full = S q̇ for rates).
/// The multiplier and offset are folded numbers, like the joint axes. An uncoupled coordinate is
/// the symbol itself, built as the derivation always built it.
fn coupled(a: &mut Arena, c: &CoupledCoordinate, xs: &[SymId], with_offset: bool) -> ExprId {
    let x = a.sym(xs[c.independent]);
    if c.multiplier == 1.0 && (c.offset == 0.0 || !with_offset) {
        return x;
    }
    let scaled = a.scale(c.multiplier, x);
    if with_offset && c.offset != 0.0 {
        let offset = a.num(c.offset);
        a.add(scaled, offset)
    } else {
        scaled
    }
}

/// The full model restricted to q_full = S q + s0 (see the module documentation): from the
/// full model's M_full, G_full and C_full (already expressions of q and q̇), returns
/// M = Sᵀ M_full S, G = Sᵀ G_full and C q̇ = Sᵀ C_full, as expressions, for `m` independent
/// coordinates. Entry (a, b) of M is Σ k_i k_j M_full[i][j] over the full coordinates i coupled to
/// a and j coupled to b; M is built on its upper triangle and mirrored, so that it stays one set
/// of expressions.
fn restrict(
    a: &mut Arena,
    coupling: &[CoupledCoordinate],
    m: usize,
    mass_matrix: &[Vec<ExprId>],
    gravity: &[ExprId],
    coriolis: &[ExprId],
) -> (Vec<Vec<ExprId>>, Vec<ExprId>, Vec<ExprId>) {
    // The full coordinates coupled to each independent one, with their multipliers.
    let mut columns: Vec<Vec<(usize, f64)>> = vec![Vec::new(); m];
    for (i, c) in coupling.iter().enumerate() {
        columns[c.independent].push((i, c.multiplier));
    }
    let zero = a.zero();
    let mut m_ind = vec![vec![zero; m]; m];
    for r in 0..m {
        for s in r..m {
            let mut terms = Vec::new();
            for &(i, ki) in &columns[r] {
                for &(j, kj) in &columns[s] {
                    terms.push(a.scale(ki * kj, mass_matrix[i][j]));
                }
            }
            let e = a.sum(&terms);
            m_ind[r][s] = e;
            m_ind[s][r] = e;
        }
    }
    let mut project = |v: &[ExprId]| -> Vec<ExprId> {
        columns
            .iter()
            .map(|col| {
                let terms: Vec<ExprId> = col.iter().map(|&(i, k)| a.scale(k, v[i])).collect();
                a.sum(&terms)
            })
            .collect()
    };
    let g_ind = project(gravity);
    let c_ind = project(coriolis);
    (m_ind, g_ind, c_ind)
}

/// The full model at one state.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// M(q), row-major.
    pub mass_matrix: Vec<Vec<f64>>,
    /// G(q) = −∂V/∂q.
    pub gravity: Vec<f64>,
    /// C(q, q̇) q̇.
    pub coriolis: Vec<f64>,
}

/// Evaluates the derived expressions of M, G and C (see [`Dynamics::evaluator`]).
#[derive(Debug, Clone)]
pub struct Evaluator {
    tape: Tape,
    values: Vec<Option<f64>>,
    q: Vec<SymId>,
    qd: Vec<SymId>,
}

impl Evaluator {
    /// Set a parameter by name (for studies with a perturbed model). Returns whether it exists.
    pub fn set_param(&mut self, arena: &Arena, name: &str, value: f64) -> bool {
        match arena.find_symbol(name) {
            Some(s) if arena.symbol(s).default.is_some() => {
                self.values[s.index()] = Some(value);
                true
            }
            _ => false,
        }
    }

    /// M, G and C at (q, q̇). Panics if the lengths are not the number of joints; callers check.
    pub fn eval(&mut self, q: &[f64], qd: &[f64]) -> Result<State, EvalError> {
        assert_eq!(q.len(), self.q.len(), "q has the wrong length");
        assert_eq!(qd.len(), self.qd.len(), "qd has the wrong length");
        for (s, v) in self.q.iter().zip(q) {
            self.values[s.index()] = Some(*v);
        }
        for (s, v) in self.qd.iter().zip(qd) {
            self.values[s.index()] = Some(*v);
        }
        let out = self.tape.eval(&self.values)?;
        let n = q.len();
        Ok(State {
            mass_matrix: (0..n).map(|i| out[i * n..(i + 1) * n].to_vec()).collect(),
            gravity: out[n * n..n * n + n].to_vec(),
            coriolis: out[n * n + n..n * n + 2 * n].to_vec(),
        })
    }
}
