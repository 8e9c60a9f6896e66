//! The rigid impact of a spatial walker at a foot contact, with the relabelling of its legs: the
//! step from one stance foot to the other of a robot whose tree is rooted at its stance foot's
//! point contact (as the reference robot's `spatial.urdf`), for any such robot.
//!
//! **The model.** Before the impact the robot turns about its old contact point through the
//! tree's first joints (the passive point contact: roll and pitch, no yaw); the swing foot, a
//! point of a link, hits the ground. After it, the robot is the same tree rooted at the new
//! contact point, read from the other foot: for a robot whose tree is its own mirror image, the
//! same tree mirrored in y ([`LegMap`] says which link of the new tree is which of the old).
//!
//! **The impact** is the classical one of impulsive constraints (Brogliato; the paper's
//! Eqs. 36-39 are its planar special case): the post-impact velocity is the one of the motions
//! both trees can make that is nearest to the pre-impact velocity in the kinetic-energy metric,
//!
//!   q̇ₑ⁺ = Q (Qᵀ Mₑ Q)⁻¹ Qᵀ Mₑ q̇ₑ⁻,
//!
//! with Mₑ the mass matrix of the old tree on a free-floating base (three translations and a
//! yaw before the tree's own root joints, so the old stance foot is free to lift off) and Q a
//! basis of the velocities that the new tree can make too: the new contact point at rest, the
//! new stance leg turning about it without yaw (the contact's friction holds yaw), and the
//! links welded in the new stance (the foot to its shank) turning as one, and the joints whose
//! servos hold them through the impact ([`LegMap::locked`]) at rest. Q is the null space
//! of the equations "each matched link's velocity and angular velocity in the old tree equals
//! the new tree's", computed numerically; the impulses that enforce it are the ground's force at
//! the contact point, its yaw moment, and internal moments in the welded joints. Because the
//! new tree can turn the whole robot about each of its root joints' axes, the angular momentum
//! about the new contact point along those axes is conserved exactly; along the third (yaw)
//! axis it changes by the ground's yaw impulse, which is reported.
//!
//! **The relabelling** finds the new tree's coordinates q⁺ and the yaw ψ of its root frame by
//! Gauss-Newton on the positions of three material points of every rigid link matched in pose
//! (its centre of mass, and one metre from it along its inertial frame's x and y; a link's own
//! frame may sit elsewhere in the other tree, as a thigh's at the knee on one leg and at the
//! hip on the other): the new frame is the old one translated to the contact, turned by ψ about
//! the vertical and mirrored in y, so the new tree's point along +y is the old tree's along −y. A tree that is its own mirror
//! image relabels exactly (the residual is reported); the velocities q̇⁺ come with Q.
//!
//! Every kinematic and dynamic quantity is the compiler's: the trees' link points, their
//! Jacobians (by symbolic differentiation), Mₑ and the momentum are derived by
//! `pdac_codegen::dynamics` and evaluated on tapes.

use nalgebra::{DMatrix, DVector, Vector3};

use pdac_codegen::dynamics::{Dynamics, Options, UnknownLink};
use pdac_codegen::model::{Body, Joint, JointKind, Pose, Robot};
use pdac_codegen::sym::{Arena, EvalError, ExprId, SymId, Tape, default_values};

/// Below this, a singular value of the matching equations counts as zero (relative to the
/// largest).
const NULL_TOLERANCE: f64 = 1e-10;

/// Gauss-Newton stops when the step is below this (rad or m).
const RELABEL_STEP: f64 = 1e-14;

/// Gauss-Newton iterations at most.
const RELABEL_ITERATIONS: usize = 50;

/// Which link of the new tree is which of the old one after a step.
#[derive(Debug, Clone, PartialEq)]
pub struct LegMap {
    /// (new tree's link, old tree's link): rigid links that are the same body before and after,
    /// matched in pose and velocity (the shanks, thighs and trunk, and the old stance foot that
    /// becomes the new swing foot).
    pub rigid: Vec<(String, String)>,
    /// (new, old): links that are the same body but whose pose in the new tree is not the old
    /// one (the swing foot that lands and is welded to its shank in stance, at whatever angle
    /// its ankle had): matched in velocity only.
    pub welded: Vec<(String, String)>,
    /// The swing foot: a link and a point in its frame, the new contact point.
    pub swing_link: String,
    /// The point, in the swing link's frame.
    pub swing_point: [f64; 3],
    /// The first guess of q⁺ for Gauss-Newton: (new joint, old joint, factor), q⁺ᵢ = factor·q⁻ⱼ
    /// (joints not listed start at zero).
    pub guess: Vec<(usize, usize, f64)>,
    /// The tree's root joints that the contact leaves free (roll and pitch): their axes are the
    /// directions along which the angular momentum about the contact is conserved.
    pub contact_joints: Vec<usize>,
    /// Joints of the old tree whose servos hold them through the impact: their rates after it
    /// are zero (impulsive actuator torques, as the interlock's servos hold a planar robot's
    /// joints on the interlock in the paper's impact map). Empty: every joint but the contact is
    /// free, the rigid impact of an unactuated tree.
    pub locked: Vec<usize>,
}

/// Why the impact model cannot be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpatialImpactError {
    /// A link of the map is not in the robot.
    #[error(transparent)]
    UnknownLink(#[from] UnknownLink),
    /// The map does not fit the robot.
    #[error("the leg map does not fit the robot: {0}")]
    Map(String),
    /// A tape could not be evaluated.
    #[error("the impact's model cannot be evaluated: {0}")]
    Eval(#[from] EvalError),
    /// The state has the wrong length or is not finite.
    #[error("the pre-impact state is not {0} finite joint coordinates and velocities")]
    State(usize),
    /// Gauss-Newton did not find the new coordinates.
    #[error("no relabelling of the legs: the link positions are matched only to {0:.3e} m")]
    Relabel(f64),
    /// The matching equations leave no common motion, or a singular metric on it.
    #[error("the new tree can make none of the old tree's motions ({0})")]
    NoCommonMotion(String),
}

/// The result of one impact and relabelling.
#[derive(Debug, Clone, PartialEq)]
pub struct SpatialImpact {
    /// q⁺: the new tree's coordinates.
    pub q: Vec<f64>,
    /// q̇⁺.
    pub qd: Vec<f64>,
    /// The new root frame's origin, the contact point, in the old root frame (m).
    pub contact: [f64; 3],
    /// ψ: the new root frame's turn about the vertical from the old one (before the mirror) (rad).
    pub yaw: f64,
    /// The largest distance between a matched point of the old and the new tree (m).
    pub relabel_residual: f64,
    /// The ground's impulse at the contact point, the change of the linear momentum (N s).
    pub impulse: [f64; 3],
    /// The angular momentum about the contact point before and after the impact (old frame).
    pub momentum_before: [f64; 3],
    /// After.
    pub momentum_after: [f64; 3],
    /// The contact joints' axes after the impact (unit, old frame).
    pub contact_axes: Vec<[f64; 3]>,
    /// The ground's yaw impulse: the change of the angular momentum about the contact along the
    /// normal of the contact axes (N m s).
    pub yaw_impulse: f64,
    /// The old stance foot's velocity after the impact (m/s, old frame).
    pub old_foot_velocity: [f64; 3],
    /// The old tree's velocity after the impact on its floating base, q̇ₑ⁺ = (ẋ, ẏ, ż, ψ̇, q̇).
    pub qd_floating: Vec<f64>,
    /// Kinetic energy before and after (J).
    pub energy_before: f64,
    /// After, on the old tree's floating model.
    pub energy_after: f64,
    /// After, from (q⁺, q̇⁺) on the new tree: differs from `energy_after` only by what the map
    /// changes (the welded links' orientation).
    pub energy_relabelled: f64,
    /// The dimension of the common motions.
    pub common_motions: usize,
}

/// Three material points of a link (its centre of mass c and c + x, c ± y of its inertial
/// frame) and their Jacobians, evaluated.
#[derive(Debug, Clone)]
struct LinkFrame {
    /// c, c + x, c ± y.
    points: [Vector3<f64>; 3],
    /// ∂point/∂q, 3 × n each.
    jacobians: [DMatrix<f64>; 3],
}

impl LinkFrame {
    /// Rows of (v_origin, ω) per joint rate: 6 × n. ω = ½ Σ eᵢ × ėᵢ over the frame's unit
    /// vectors (eᵢ × (ω × eᵢ) summed over an orthonormal frame is 2ω).
    fn twist_rows(&self) -> DMatrix<f64> {
        let n = self.jacobians[0].ncols();
        let ex = self.points[1] - self.points[0];
        let ey = self.points[2] - self.points[0];
        let ez = ex.cross(&ey);
        let mut rows = DMatrix::zeros(6, n);
        for j in 0..n {
            let col = |k: usize| column(&self.jacobians[k], j);
            let (v0, dx, dy) = (col(0), col(1) - col(0), col(2) - col(0));
            let dz = dx.cross(&ey) + ex.cross(&dy);
            let w = 0.5 * (ex.cross(&dx) + ey.cross(&dy) + ez.cross(&dz));
            for r in 0..3 {
                rows[(r, j)] = v0[r];
                rows[(3 + r, j)] = w[r];
            }
        }
        rows
    }
}

/// Column j of a 3 × n Jacobian.
fn column(m: &DMatrix<f64>, j: usize) -> Vector3<f64> {
    Vector3::new(m[(0, j)], m[(1, j)], m[(2, j)])
}

/// Link points of one tree, their Jacobians, and more, on one tape.
#[derive(Debug, Clone)]
struct Kinematics {
    tape: Tape,
    values: Vec<Option<f64>>,
    q: Vec<SymId>,
    qd: Vec<SymId>,
    n: usize,
    links: usize,
    /// Extra outputs after the link frames (Mₑ, the momentum, the swing point).
    extra: usize,
}

impl Kinematics {
    /// Material points of `links` (3 each, in the links' frames) and their Jacobians, then
    /// `extra` outputs.
    fn new(
        a: &mut Arena,
        d: &Dynamics,
        links: &[MaterialPoints<'_>],
        extra: impl FnOnce(&mut Arena, &Dynamics) -> Result<Vec<ExprId>, UnknownLink>,
    ) -> Result<Kinematics, UnknownLink> {
        let mut outputs = Vec::new();
        for (link, offsets) in links {
            for offset in *offsets {
                let p = d.link_point(a, link, offset)?;
                let j = d.jacobian(a, p);
                outputs.extend(p);
                outputs.extend(j.iter().flatten());
            }
        }
        let extra = extra(a, d)?;
        let count = extra.len();
        outputs.extend(extra);
        Ok(Kinematics {
            tape: Tape::new(a, &outputs),
            values: default_values(a),
            q: d.q.clone(),
            qd: d.qd.clone(),
            n: d.dof(),
            links: links.len(),
            extra: count,
        })
    }

    /// The link frames and the extra outputs at (q, q̇).
    fn eval(&mut self, q: &[f64], qd: &[f64]) -> Result<(Vec<LinkFrame>, Vec<f64>), EvalError> {
        for (s, v) in self.q.iter().zip(q) {
            self.values[s.index()] = Some(*v);
        }
        for (s, v) in self.qd.iter().zip(qd) {
            self.values[s.index()] = Some(*v);
        }
        let out = self.tape.eval(&self.values)?;
        let n = self.n;
        let per_point = 3 + 3 * n;
        let frames = (0..self.links)
            .map(|l| {
                let at = |k: usize| &out[(3 * l + k) * per_point..(3 * l + k + 1) * per_point];
                LinkFrame {
                    points: [0, 1, 2].map(|k| Vector3::from_column_slice(&at(k)[..3])),
                    jacobians: [0, 1, 2].map(|k| DMatrix::from_row_slice(3, n, &at(k)[3..])),
                }
            })
            .collect();
        let extra = out[self.links * 3 * per_point..][..self.extra].to_vec();
        Ok((frames, extra))
    }
}

/// A link and three of its material points (in its frame).
type MaterialPoints<'a> = (&'a str, [[f64; 3]; 3]);

/// The material points of a link in its frame: its centre of mass c, c + R eₓ and c + `side` R e_y
/// with R its inertial frame's rotation (URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll)).
fn material_points(
    robot: &Robot,
    link: &str,
    side: f64,
) -> Result<[[f64; 3]; 3], SpatialImpactError> {
    let inertial = robot
        .bodies
        .iter()
        .flat_map(|b| &b.parts)
        .find(|p| p.link == link)
        .map(|p| p.inertial.origin)
        .ok_or_else(|| UnknownLink(link.to_string()))?;
    let (c, [r, p, y]) = (inertial.xyz, inertial.rpy);
    let (sr, cr) = r.sin_cos();
    let (sp, cp) = p.sin_cos();
    let (sy, cy) = y.sin_cos();
    // Columns x and y of Rz(y) Ry(p) Rx(r).
    let ex = [cy * cp, sy * cp, -sp];
    let ey = [cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr];
    Ok([
        c,
        [c[0] + ex[0], c[1] + ex[1], c[2] + ex[2]],
        [
            c[0] + side * ey[0],
            c[1] + side * ey[1],
            c[2] + side * ey[2],
        ],
    ])
}

/// `robot` on a free-floating base: translations along x, y, z and a turn about z before the
/// root's own joints, q_e = (x, y, z, ψ, q).
pub fn with_floating_base(robot: &Robot) -> Robot {
    let mut r = robot.with_floating_translation();
    let parts = std::mem::take(&mut r.bodies[3].parts);
    for b in &mut r.bodies[4..] {
        b.parent = b.parent.map(|p| if p >= 3 { p + 1 } else { p });
    }
    r.bodies.insert(
        4,
        Body {
            name: "base_yaw".into(),
            parent: Some(3),
            joint: Some(Joint {
                name: "base_yaw".into(),
                kind: JointKind::Continuous,
                parent_chain: Vec::new(),
                origin: Pose::IDENTITY,
                axis: [0.0, 0.0, 1.0],
            }),
            parts,
        },
    );
    r
}

/// The impact and relabelling of one robot (module doc): tapes built once.
#[derive(Debug, Clone)]
pub struct SpatialImpactModel {
    map: LegMap,
    n: usize,
    /// The new (pinned) tree: link frames of `names`, then M (n²).
    pinned: Kinematics,
    /// The old tree on a floating base: link frames of `names`, then Mₑ (n_e²), the momentum
    /// (6, at the origin, angular first), the swing point (3).
    floating: Kinematics,
    /// Every link the map names, in order; the pairs index into it.
    names: Vec<String>,
    rigid: Vec<(usize, usize)>,
    welded: Vec<(usize, usize)>,
}

/// The reflection y → −y.
fn mirror(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v[0], -v[1], v[2])
}

/// A turn by ψ about z.
fn turn(psi: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = psi.sin_cos();
    Vector3::new(c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])
}

impl SpatialImpactModel {
    /// Build the tapes for `robot` (rooted at its stance contact) and its leg map.
    pub fn new(robot: &Robot, map: LegMap, opts: &Options) -> Result<Self, SpatialImpactError> {
        let n = robot.joint_names().len();
        let bad = |m: String| Err(SpatialImpactError::Map(m));
        if let Some((i, j, _)) = map.guess.iter().find(|(i, j, _)| *i >= n || *j >= n) {
            return bad(format!("the guess names joint {i} or {j} of {n}"));
        }
        if map.contact_joints.is_empty() || map.contact_joints.iter().any(|&j| j >= n) {
            return bad(format!("the contact joints must be among the {n} joints"));
        }
        if let Some(j) = map
            .locked
            .iter()
            .find(|&&j| j >= n || map.contact_joints.contains(&j))
        {
            return bad(format!(
                "locked joint {j} is not an actuated joint of the {n}"
            ));
        }
        if map.rigid.is_empty() {
            return bad("no rigid link is matched".into());
        }
        let mut names: Vec<String> = Vec::new();
        let mut index = |s: &str| match names.iter().position(|x| x == s) {
            Some(i) => i,
            None => {
                names.push(s.to_string());
                names.len() - 1
            }
        };
        let rigid: Vec<(usize, usize)> = map
            .rigid
            .iter()
            .map(|(a, b)| (index(a), index(b)))
            .collect();
        let welded: Vec<(usize, usize)> = map
            .welded
            .iter()
            .map(|(a, b)| (index(a), index(b)))
            .collect();
        // The new tree's points along +y, the old tree's along −y: mirror images.
        let points = |side: f64| -> Result<Vec<MaterialPoints<'_>>, SpatialImpactError> {
            names
                .iter()
                .map(|l| Ok((l.as_str(), material_points(robot, l, side)?)))
                .collect()
        };
        let (new_points, old_points) = (points(1.0)?, points(-1.0)?);

        let mut arena = Arena::new();
        let pinned = Dynamics::derive(&mut arena, robot, opts);
        let pinned = Kinematics::new(&mut arena, &pinned, &new_points, |_, d| {
            Ok(d.mass_matrix.iter().flatten().copied().collect())
        })?;
        let mut arena = Arena::new();
        let floating = Dynamics::derive(&mut arena, &with_floating_base(robot), opts);
        let (link, point) = (map.swing_link.clone(), map.swing_point);
        let floating = Kinematics::new(&mut arena, &floating, &old_points, |a, d| {
            let mut v: Vec<ExprId> = d.mass_matrix.iter().flatten().copied().collect();
            v.extend(d.momentum);
            v.extend(d.link_point(a, &link, point)?);
            Ok(v)
        })?;
        Ok(SpatialImpactModel {
            map,
            n,
            pinned,
            floating,
            names,
            rigid,
            welded,
        })
    }

    /// The names of the links the map matches.
    pub fn links(&self) -> &[String] {
        &self.names
    }

    /// The new tree's matched points mapped into the old frame: c + turn(ψ, mirror(p)).
    fn mapped(c: &Vector3<f64>, psi: f64, p: &Vector3<f64>) -> Vector3<f64> {
        c + turn(psi, &mirror(p))
    }

    /// Gauss-Newton for (q⁺, ψ): the rigid links' three points of the new tree, mapped, on the
    /// old tree's. Returns q⁺, ψ and the largest remaining distance.
    fn relabel(
        &mut self,
        old: &[LinkFrame],
        c: &Vector3<f64>,
        q_minus: &[f64],
    ) -> Result<(Vec<f64>, f64, f64), SpatialImpactError> {
        let n = self.n;
        let mut x = vec![0.0; n + 1];
        for &(i, j, k) in &self.map.guess {
            x[i] = k * q_minus[j];
        }
        let zero = vec![0.0; n];
        let mut worst = f64::INFINITY;
        for _ in 0..RELABEL_ITERATIONS {
            let (new, _) = self.pinned.eval(&x[..n], &zero)?;
            let psi = x[n];
            let rows = 9 * self.rigid.len();
            let mut r = DVector::zeros(rows);
            let mut jac = DMatrix::zeros(rows, n + 1);
            for (k, &(a, b)) in self.rigid.iter().enumerate() {
                for p in 0..3 {
                    let target = old[b].points[p];
                    let here = Self::mapped(c, psi, &new[a].points[p]);
                    let row = 9 * k + 3 * p;
                    let d = target - here;
                    let dpsi = Vector3::z().cross(&(here - c));
                    for j in 0..n {
                        let col = column(&new[a].jacobians[p], j);
                        let m = turn(psi, &mirror(&col));
                        for e in 0..3 {
                            jac[(row + e, j)] = m[e];
                        }
                    }
                    for e in 0..3 {
                        r[row + e] = d[e];
                        jac[(row + e, n)] = dpsi[e];
                    }
                }
            }
            worst = r.amax();
            let step = jac
                .svd(true, true)
                .solve(&r, 1e-12)
                .map_err(|e| SpatialImpactError::NoCommonMotion(e.to_string()))?;
            for (xi, si) in x.iter_mut().zip(step.iter()) {
                *xi += si;
            }
            if step.amax() < RELABEL_STEP {
                break;
            }
        }
        // The residual at the final coordinates.
        let (new, _) = self.pinned.eval(&x[..n], &zero)?;
        let mut residual = 0.0f64;
        for &(a, b) in &self.rigid {
            for p in 0..3 {
                let d = old[b].points[p] - Self::mapped(c, x[n], &new[a].points[p]);
                residual = residual.max(d.amax());
            }
        }
        if residual.is_nan() || residual >= 1e-8 {
            return Err(SpatialImpactError::Relabel(residual.min(worst)));
        }
        let psi = x[n];
        x.truncate(n);
        Ok((x, psi, residual))
    }

    /// The impact at (q⁻, q̇⁻) of the old tree, the swing foot touching the ground (module doc).
    pub fn impact(&mut self, q: &[f64], qd: &[f64]) -> Result<SpatialImpact, SpatialImpactError> {
        let n = self.n;
        if q.len() != n || qd.len() != n || q.iter().chain(qd).any(|v| !v.is_finite()) {
            return Err(SpatialImpactError::State(n));
        }
        let ne = n + 4;
        let mut qe = vec![0.0; ne];
        qe[4..].copy_from_slice(q);
        let mut qde = vec![0.0; ne];
        qde[4..].copy_from_slice(qd);
        let (old, extra) = self.floating.eval(&qe, &qde)?;
        let me = DMatrix::from_row_slice(ne, ne, &extra[..ne * ne]);
        let momentum = |h: &[f64]| {
            (
                Vector3::from_column_slice(&h[..3]),
                Vector3::from_column_slice(&h[3..6]),
            )
        };
        let (l_before_o, p_before) = momentum(&extra[ne * ne..ne * ne + 6]);
        let c = Vector3::from_column_slice(&extra[ne * ne + 6..ne * ne + 9]);

        let (q_plus, psi, relabel_residual) = self.relabel(&old, &c, q)?;
        let zero = vec![0.0; n];
        let (new, extra_new) = self.pinned.eval(&q_plus, &zero)?;

        // The matching equations: (v, ω) of each matched link, old (extended rates) against new
        // (mapped: v → turn(mirror v), ω → −turn(mirror ω), ω being axial).
        let pairs: Vec<(usize, usize)> = self.rigid.iter().chain(&self.welded).copied().collect();
        let rows = 6 * pairs.len() + self.map.locked.len();
        let mut a = DMatrix::zeros(rows, ne + n);
        for (k, &j) in self.map.locked.iter().enumerate() {
            a[(6 * pairs.len() + k, 4 + j)] = 1.0;
        }
        for (k, &(pa, pb)) in pairs.iter().enumerate() {
            let to = old[pb].twist_rows();
            let tn = new[pa].twist_rows();
            for j in 0..ne {
                for r in 0..6 {
                    a[(6 * k + r, j)] = to[(r, j)];
                }
            }
            for j in 0..n {
                let v = turn(
                    psi,
                    &mirror(&Vector3::new(tn[(0, j)], tn[(1, j)], tn[(2, j)])),
                );
                let w = -turn(
                    psi,
                    &mirror(&Vector3::new(tn[(3, j)], tn[(4, j)], tn[(5, j)])),
                );
                for r in 0..3 {
                    a[(6 * k + r, ne + j)] = -v[r];
                    a[(6 * k + 3 + r, ne + j)] = -w[r];
                }
            }
        }
        // Its null space: the right singular vectors of the (numerically) zero singular values
        // (zero rows pad the matrix to square at least, so that the thin SVD is complete).
        let cols = ne + n;
        let padded = if rows < cols {
            a.clone().resize_vertically(cols, 0.0)
        } else {
            a.clone()
        };
        let svd = padded.svd(false, true);
        let vt = svd
            .v_t
            .ok_or_else(|| SpatialImpactError::NoCommonMotion("no singular vectors".into()))?;
        let smax = svd.singular_values.max();
        let basis: Vec<DVector<f64>> = svd
            .singular_values
            .iter()
            .enumerate()
            .filter(|(_, s)| **s <= NULL_TOLERANCE * smax)
            .map(|(k, _)| vt.row(k).transpose())
            .collect();
        let dim = basis.len();
        if dim == 0 {
            return Err(SpatialImpactError::NoCommonMotion(
                "the matching equations leave none".into(),
            ));
        }
        let mut qe_basis = DMatrix::zeros(ne, dim);
        let mut qn_basis = DMatrix::zeros(n, dim);
        for (k, b) in basis.iter().enumerate() {
            qe_basis.column_mut(k).copy_from(&b.rows(0, ne));
            qn_basis.column_mut(k).copy_from(&b.rows(ne, n));
        }
        let qde_minus = DVector::from_column_slice(&qde);
        let metric = qe_basis.transpose() * &me * &qe_basis;
        let rhs = qe_basis.transpose() * &me * &qde_minus;
        let alpha = metric
            .clone()
            .cholesky()
            .map(|ch| ch.solve(&rhs))
            .ok_or_else(|| {
                SpatialImpactError::NoCommonMotion(
                    "the kinetic metric on the common motions is singular".into(),
                )
            })?;
        let qde_plus = &qe_basis * &alpha;
        let qd_plus: Vec<f64> = (&qn_basis * &alpha).iter().copied().collect();

        let (_, extra_after) = self.floating.eval(&qe, qde_plus.as_slice())?;
        let (l_after_o, p_after) = momentum(&extra_after[ne * ne..ne * ne + 6]);
        let about_c = |l: Vector3<f64>, p: Vector3<f64>| l - c.cross(&p);
        let (lb, la) = (about_c(l_before_o, p_before), about_c(l_after_o, p_after));
        // The contact joints' axes: the new tree's angular velocity per unit rate of each, mapped.
        let tn = new[self.rigid[0].0].twist_rows();
        let contact_axes: Vec<Vector3<f64>> = self
            .map
            .contact_joints
            .iter()
            .map(|&j| {
                -turn(
                    psi,
                    &mirror(&Vector3::new(tn[(3, j)], tn[(4, j)], tn[(5, j)])),
                )
            })
            .collect();
        let normal = match contact_axes.as_slice() {
            [a1, a2, ..] => a1.cross(a2).normalize(),
            _ => Vector3::z(),
        };
        let m_new = DMatrix::from_row_slice(n, n, &extra_new[..n * n]);
        let qdn = DVector::from_column_slice(&qd_plus);
        let arr = |v: Vector3<f64>| [v[0], v[1], v[2]];
        Ok(SpatialImpact {
            q: q_plus,
            qd: qd_plus,
            contact: arr(c),
            yaw: psi,
            relabel_residual,
            impulse: arr(p_after - p_before),
            momentum_before: arr(lb),
            momentum_after: arr(la),
            contact_axes: contact_axes.into_iter().map(arr).collect(),
            yaw_impulse: normal.dot(&(la - lb)),
            old_foot_velocity: [qde_plus[0], qde_plus[1], qde_plus[2]],
            qd_floating: qde_plus.iter().copied().collect(),
            energy_before: 0.5 * qde_minus.dot(&(&me * &qde_minus)),
            energy_after: 0.5 * qde_plus.dot(&(&me * &qde_plus)),
            energy_relabelled: 0.5 * qdn.dot(&(&m_new * &qdn)),
            common_motions: dim,
        })
    }
}
