//! The rigid impact and relabelling of the reference robot in 3-D (`robots/gorilla2/spatial.urdf`,
//! `pdac_sim::spatial_impact`), against checks it does not compute itself:
//!
//! - the relabelled tree puts every point of every matched link where the old tree had it, and
//!   moves it with the same velocity (points and Jacobians from separately built tapes);
//! - the post-impact velocity is the one of the classical impulsive-constraint problem
//!   [Mₑ Cᵀ; C 0] written with explicit constraints: the landing foot's point at rest, its
//!   ankle locked, its shank without yaw about the contact (a KKT solve, not a null space);
//! - the angular momentum about the new contact point is conserved along the new stance
//!   ankle's roll and pitch axes (1e-9), energy is lost, the ground pushes;
//! - a configuration in the sagittal plane relabels as the planar model's relabelling says;
//! - the relabelled state has the kinetic energy of the old one but for the landing foot's
//!   own inertia, turned by its ankle.

use nalgebra::{DMatrix, DVector, Vector3};
use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};
use pdac_codegen::sym::{Tape, default_values};
use pdac_sim::spatial_impact::{LegMap, SpatialImpactModel, with_floating_base};
use pdac_sim::walk_spatial::SpatialRobot;
use proptest::prelude::*;

fn robot() -> pdac_codegen::Robot {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.urdf");
    pdac_codegen::load_urdf(&path).expect("the spatial robot loads")
}

fn options() -> Options {
    Options {
        params: ParamMode::Numeric,
        ..Options::default()
    }
}

/// The leg map of `robots/gorilla2/spatial.toml`, with every joint free through the impact.
/// Joints: 0 stance ankle roll, 1 stance ankle pitch, 2 stance knee, 3 stance hip pitch,
/// 4 stance hip roll, 5 swing hip roll, 6 swing hip pitch, 7 swing knee, 8 swing ankle pitch,
/// 9 swing ankle roll.
fn leg_map() -> LegMap {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.toml");
    let legs = SpatialRobot::load(&path).unwrap().legs;
    assert_eq!(
        legs.locked,
        vec![2, 4, 5, 7],
        "the file's servo-locked joints"
    );
    LegMap {
        locked: Vec::new(),
        ..legs
    }
}

/// A link's centre of mass c and c + x, c + side·y of its inertial frame, in the link's frame.
fn offsets(robot: &pdac_codegen::Robot, link: &str, side: f64) -> [[f64; 3]; 3] {
    let o = robot
        .bodies
        .iter()
        .flat_map(|b| &b.parts)
        .find(|p| p.link == link)
        .unwrap()
        .inertial
        .origin;
    let [r, p, y] = o.rpy;
    let rot = nalgebra::Rotation3::from_euler_angles(r, p, y);
    let c = Vector3::from(o.xyz);
    let (x, yv) = (c + rot * Vector3::x(), c + side * (rot * Vector3::y()));
    [o.xyz, [x[0], x[1], x[2]], [yv[0], yv[1], yv[2]]]
}

/// Material points of links (`offsets`) and their Jacobians, on a tape of its own.
struct Points {
    tape: Tape,
    values: Vec<Option<f64>>,
    q: Vec<pdac_codegen::sym::SymId>,
    n: usize,
}

impl Points {
    fn new(robot: &pdac_codegen::Robot, links: &[&str], side: f64) -> Points {
        let mut arena = pdac_codegen::sym::Arena::new();
        let d = Dynamics::derive(&mut arena, robot, &options());
        let mut out = Vec::new();
        for l in links {
            for off in offsets(robot, l, side) {
                let p = d.link_point(&mut arena, l, off).unwrap();
                let j = d.jacobian(&mut arena, p);
                out.extend(p);
                out.extend(j.iter().flatten());
            }
        }
        Points {
            tape: Tape::new(&arena, &out),
            values: default_values(&arena),
            q: d.q.clone(),
            n: d.dof(),
        }
    }

    /// Per point: its position and its Jacobian (3 × n).
    fn at(&mut self, q: &[f64]) -> Vec<(Vector3<f64>, DMatrix<f64>)> {
        for (s, v) in self.q.iter().zip(q) {
            self.values[s.index()] = Some(*v);
        }
        let out = self.tape.eval(&self.values).unwrap();
        out.chunks(3 + 3 * self.n)
            .map(|c| {
                (
                    Vector3::from_column_slice(&c[..3]),
                    DMatrix::from_row_slice(3, self.n, &c[3..]),
                )
            })
            .collect()
    }
}

/// The new frame's point p in the old frame: c + turn(ψ) mirror(p).
fn mapped(c: &Vector3<f64>, psi: f64, p: &Vector3<f64>) -> Vector3<f64> {
    let (s, co) = psi.sin_cos();
    let m = Vector3::new(p[0], -p[1], p[2]);
    c + Vector3::new(co * m[0] - s * m[1], s * m[0] + co * m[1], m[2])
}

fn state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-0.4f64..0.4, 10),
        prop::collection::vec(-1.5f64..1.5, 10),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn the_impact_relabels_exactly_conserves_the_contact_momentum_and_solves_the_constrained_problem(
        (q, qd) in state(),
        servo_locked in any::<bool>(),
    ) {
        let robot = robot();
        // Free joints, or the knees and hip rolls held by their servos through the impact.
        let locked: Vec<usize> = if servo_locked { vec![2, 4, 5, 7] } else { Vec::new() };
        let map = LegMap { locked: locked.clone(), ..leg_map() };
        let mut model = SpatialImpactModel::new(&robot, map.clone(), &options()).unwrap();
        let r = model.impact(&q, &qd).unwrap();

        // Positions: every matched point of the new tree, mapped, is the old tree's.
        let news: Vec<&str> = map.rigid.iter().map(|(a, _)| a.as_str()).collect();
        let olds: Vec<&str> = map.rigid.iter().map(|(_, b)| b.as_str()).collect();
        let floating = with_floating_base(&robot);
        let mut new_pts = Points::new(&robot, &news, 1.0);
        let mut old_pts = Points::new(&floating, &olds, -1.0);
        let mut qe = vec![0.0; 14];
        qe[4..].copy_from_slice(&q);
        let c = Vector3::from_column_slice(&r.contact);
        let np = new_pts.at(&r.q);
        let op = old_pts.at(&qe);
        let qde_plus = DVector::from_column_slice(&r.qd_floating);
        let qdn = DVector::from_column_slice(&r.qd);
        for ((pn, jn), (po, jo)) in np.iter().zip(&op) {
            let d = (mapped(&c, r.yaw, pn) - po).amax();
            prop_assert!(d < 1e-10, "a relabelled point is {d} m off");
            // Velocities: the new tree's point velocity, mapped (a rotation of a vector), is
            // the old tree's after the impact.
            let vn = jn * &qdn;
            let vn = mapped(&Vector3::zeros(), r.yaw, &Vector3::new(vn[0], vn[1], vn[2]));
            let vo = jo * &qde_plus;
            let dv = (vn - Vector3::new(vo[0], vo[1], vo[2])).amax();
            prop_assert!(dv < 1e-9, "a relabelled point moves {dv} m/s off");
        }

        // The constrained problem with explicit constraints (KKT).
        let mut arena = pdac_codegen::sym::Arena::new();
        let fd = Dynamics::derive(&mut arena, &floating, &options());
        let sw = fd.link_point(&mut arena, "swing_foot", [0.0; 3]).unwrap();
        let jsw = fd.jacobian(&mut arena, sw);
        let shank: Vec<_> = [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
            .map(|o| fd.link_point(&mut arena, "swing_shank", o).unwrap())
            .to_vec();
        let mut outs: Vec<_> = fd.mass_matrix.iter().flatten().copied().collect();
        outs.extend(jsw.iter().flatten());
        for p in &shank {
            outs.extend(p);
            let j = fd.jacobian(&mut arena, *p);
            outs.extend(j.iter().flatten());
        }
        let tape = Tape::new(&arena, &outs);
        let mut values = default_values(&arena);
        for (s, v) in fd.q.iter().zip(&qe) {
            values[s.index()] = Some(*v);
        }
        for s in &fd.qd {
            values[s.index()] = Some(0.0);
        }
        let o = tape.eval(&values).unwrap();
        let me = DMatrix::from_row_slice(14, 14, &o[..196]);
        let k = 6 + locked.len();
        let mut cons = DMatrix::zeros(k, 14);
        for (i, &j) in locked.iter().enumerate() {
            cons[(6 + i, 4 + j)] = 1.0;
        }
        for r in 0..3 {
            for j in 0..14 {
                cons[(r, j)] = o[196 + 14 * r + j];
            }
        }
        // The landing foot's ankle locked to its shank.
        cons[(3, 4 + 8)] = 1.0;
        cons[(4, 4 + 9)] = 1.0;
        // No yaw of the landing shank about the contact: ω·n = 0, n normal to the new ankle's
        // axes (roll along the new root's x, pitch along its y turned by the roll q⁺₀ about
        // −x), ω by least squares from ω × eₓ = ėₓ, ω × e_y = ė_y.
        let base = 196 + 42;
        let pt = |k: usize| Vector3::from_column_slice(&o[base + 45 * k..base + 45 * k + 3]);
        let jt = |k: usize| DMatrix::from_row_slice(3, 14, &o[base + 45 * k + 3..base + 45 * (k + 1)]);
        let (ex, ey) = (pt(1) - pt(0), pt(2) - pt(0));
        let (dx, dy) = (jt(1) - jt(0), jt(2) - jt(0));
        let zero = Vector3::zeros();
        let a1 = mapped(&zero, r.yaw, &Vector3::x());
        let (s0, c0) = r.q[0].sin_cos();
        let a2 = mapped(&zero, r.yaw, &Vector3::new(0.0, c0, -s0));
        let n = a1.cross(&a2).normalize();
        let skew = |e: Vector3<f64>| DMatrix::from_row_slice(3, 3, &[0.0, e[2], -e[1], -e[2], 0.0, e[0], e[1], -e[0], 0.0]);
        // ω × e = −[e]× ω: stack −[eₓ]×, −[e_y]× (the rows of `skew` are e × basis).
        let mut s = DMatrix::zeros(6, 3);
        s.view_mut((0, 0), (3, 3)).copy_from(&skew(ex));
        s.view_mut((3, 0), (3, 3)).copy_from(&skew(ey));
        let pinv = s.clone().pseudo_inverse(1e-12).unwrap();
        let mut stacked = DMatrix::zeros(6, 14);
        stacked.view_mut((0, 0), (3, 14)).copy_from(&dx);
        stacked.view_mut((3, 0), (3, 14)).copy_from(&dy);
        let omega = &pinv * &stacked;
        for j in 0..14 {
            cons[(5, j)] = n[0] * omega[(0, j)] + n[1] * omega[(1, j)] + n[2] * omega[(2, j)];
        }
        let mut kkt = DMatrix::zeros(14 + k, 14 + k);
        kkt.view_mut((0, 0), (14, 14)).copy_from(&me);
        kkt.view_mut((0, 14), (14, k)).copy_from(&cons.transpose());
        kkt.view_mut((14, 0), (k, 14)).copy_from(&cons);
        let mut qde = DVector::zeros(14);
        qde.rows_mut(4, 10).copy_from(&DVector::from_column_slice(&qd));
        let mut rhs = DVector::zeros(14 + k);
        rhs.rows_mut(0, 14).copy_from(&(&me * &qde));
        let x = kkt.lu().solve(&rhs).unwrap();
        for j in 0..14 {
            prop_assert!((x[j] - r.qd_floating[j]).abs() < 1e-8 * (1.0 + x[j].abs()),
                "q̇ₑ⁺[{j}]: KKT {} against {}", x[j], r.qd_floating[j]);
        }

        // Momentum about the contact along the new ankle's axes; energy; the ground pushes.
        let (lb, la) = (Vector3::from_column_slice(&r.momentum_before), Vector3::from_column_slice(&r.momentum_after));
        for a in &r.contact_axes {
            let a = Vector3::from_column_slice(a);
            let d = a.dot(&(la - lb));
            prop_assert!(d.abs() < 1e-9 * (1.0 + lb.norm()), "ΔL along {a:?}: {d}");
        }
        prop_assert!(r.energy_after <= r.energy_before * (1.0 + 1e-12));
        prop_assert!(r.common_motions == 8 - locked.len(), "{} common motions", r.common_motions);
        // The relabelled tree carries the same kinetic energy but for the landing foot's own
        // rotational inertia, which its ankle's angle turns (0.2 kg at the contact point).
        let mismatch = (r.energy_relabelled - r.energy_after).abs();
        prop_assert!(mismatch < 1e-4 * r.energy_after + 1e-12, "relabelled energy off by {mismatch}");
    }
}

/// In the sagittal plane (rolls and knees at zero) the relabelling is the sagittal model's
/// (robots/gorilla2/sagittal.toml): ankle⁺ = ankle − hip_swing, hip_swing⁺ = −hip_swing,
/// hip_trunk⁺ = hip_trunk − hip_swing, through the map of docs/ROBOT3D.md.
#[test]
fn in_the_sagittal_plane_the_legs_relabel_as_the_planar_models() {
    let robot = robot();
    let mut model = SpatialImpactModel::new(&robot, leg_map(), &options()).unwrap();
    for (ankle, swing, trunk) in [(0.15, 0.3, 0.05), (-0.1, -0.25, 0.2), (0.2, 0.4, -0.1)] {
        let mut q = [0.0; 10];
        q[1] = ankle;
        q[3] = trunk;
        q[6] = swing - trunk;
        let r = model.impact(&q, &[0.0; 10]).unwrap();
        let (a, s, t) = (ankle - swing, -swing, trunk - swing);
        let want = [0.0, a, 0.0, t, 0.0, 0.0, s - t, 0.0, 0.0, 0.0];
        for (k, (got, want)) in r.q.iter().zip(want).enumerate() {
            assert!(
                (got - want).abs() < 1e-10,
                "q⁺[{k}] = {got}, the planar relabelling {want}"
            );
        }
        assert!(r.yaw.abs() < 1e-12, "yaw {}", r.yaw);
    }
}
