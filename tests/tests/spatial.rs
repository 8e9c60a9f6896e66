//! The reference robot in 3-D (`robots/gorilla2/spatial.urdf`): its spatial model against
//! Pinocchio, and the planar models as its views. With the roll joints and the knees locked at
//! zero, its pitch motion is the sagittal 3-link model's (`sagittal.urdf`, the paper's Fig. 3)
//! under the linear map of `docs/ROBOT3D.md`; with every joint but the stance ankle's roll
//! locked, it is the CIPM (`lateral.urdf`) of a fixed length, with the mass, length, lean and
//! frontal inertia the robot's links give (Steiner's theorem over the URDF's links, an oracle
//! independent of the derivation).

use pdac_codegen::dynamics::ParamMode;
use pdac_runtime::FullModel;
use proptest::prelude::*;

use crate::common::{assert_close, derive, load, root};

fn spatial() -> pdac_codegen::Robot {
    load(&root().join("robots/gorilla2/spatial.urdf"))
}

/// Pinocchio's M, G and C at 8 random states (`tests/data/spatial/make_golden.py`).
#[test]
fn spatial_model_matches_pinocchio() {
    let dir = root().join("tests/data/spatial");
    for params in [ParamMode::Symbolic, ParamMode::Numeric] {
        crate::golden::check_files(
            "gorilla2_spatial",
            &root().join("robots/gorilla2/spatial.urdf"),
            &dir.join("spatial.json"),
            params,
        );
    }
}

/// Index of the 3-D joints.
const ROLL_ST: usize = 0;
const PITCH_ANKLE: usize = 1;
const PITCH_HIP_ST: usize = 3;
const PITCH_HIP_SW: usize = 6;

/// The map from the sagittal model's (θ₁, θ₂, θ₃) to the 3-D joints (rolls and knees at 0):
/// stance ankle pitch = θ₁, stance hip pitch = θ₃, swing hip pitch = θ₂ − θ₃.
fn sagittal_map() -> [[f64; 3]; 10] {
    let mut a = [[0.0; 3]; 10];
    a[PITCH_ANKLE][0] = 1.0;
    a[PITCH_HIP_ST][2] = 1.0;
    a[PITCH_HIP_SW][1] = 1.0;
    a[PITCH_HIP_SW][2] = -1.0;
    a
}

fn times(a: &[[f64; 3]; 10], x: &[f64; 3]) -> Vec<f64> {
    a.iter()
        .map(|r| r.iter().zip(x).map(|(p, q)| p * q).sum())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Aᵀ M(Aθ) A, Aᵀ G(Aθ) and Aᵀ C(Aθ, Aθ̇) of the 3-D model are the sagittal model's M, G
    /// and C (A constant, so the Christoffel terms transform as M does).
    #[test]
    fn with_rolls_and_knees_locked_the_pitch_motion_is_the_sagittal_models(
        th in prop::array::uniform3(-0.8f64..0.8),
        thd in prop::array::uniform3(-2.0f64..2.0),
    ) {
        let (arena, d) = derive(&spatial(), ParamMode::Numeric);
        let mut e = d.evaluator(&arena);
        let a = sagittal_map();
        let s = e.eval(&times(&a, &th), &times(&a, &thd)).unwrap();
        let planar = pdac_generated::gorilla2_sagittal::Robot::default();
        let (m, g, c) = planar.dynamics(&th, &thd);
        for i in 0..3 {
            for j in 0..3 {
                let mut v = 0.0;
                for k in 0..10 {
                    for l in 0..10 {
                        v += a[k][i] * s.mass_matrix[k][l] * a[l][j];
                    }
                }
                prop_assert!((v - m[i][j]).abs() < 1e-9, "M[{i}][{j}]: {v} vs {}", m[i][j]);
            }
            let gi: f64 = (0..10).map(|k| a[k][i] * s.gravity[k]).sum();
            let ci: f64 = (0..10).map(|k| a[k][i] * s.coriolis[k]).sum();
            prop_assert!((gi - g[i]).abs() < 1e-9, "G[{i}]: {gi} vs {}", g[i]);
            prop_assert!((ci - c[i]).abs() < 1e-9, "C[{i}]: {ci} vs {}", c[i]);
        }
    }
}

/// The whole robot's mass, centre of mass and frontal inertia about it (kg, m, kg m²) with all
/// joints at zero, by Steiner's theorem over the URDF's links: every joint origin of this file
/// is a translation, and the only rotated inertial frame is the trunk's, pitched by the lean
/// (a rotation about y, which `pitch` applies to its tensor).
pub fn frontal_properties() -> (f64, [f64; 3], f64) {
    let robot = spatial();
    let mut mass = 0.0;
    let mut first = [0.0; 3];
    // Σ m (y² + z²) + ixx, about the world x axis through the origin (the contact point).
    let mut second = 0.0;
    for body in &robot.bodies {
        for part in &body.parts {
            let (world, rot) = frame(&robot, body, part);
            let i = &part.inertial;
            let c = add(world, mul(&rot, i.origin.xyz));
            mass += i.mass;
            for k in 0..3 {
                first[k] += i.mass * c[k];
            }
            // ixx in the world frame: (R I Rᵀ)_xx for the rotation R about y.
            let rot = matmul(&rot, &pitch(i.origin.rpy));
            let [ixx, _, ixz, _, _, izz] = i.inertia;
            let (r00, r02) = (rot[0][0], rot[0][2]);
            let ixx_world = r00 * r00 * ixx + 2.0 * r00 * r02 * ixz + r02 * r02 * izz;
            second += ixx_world + i.mass * (c[1] * c[1] + c[2] * c[2]);
        }
    }
    let com = first.map(|v| v / mass);
    let j = second - mass * (com[1] * com[1] + com[2] * com[2]);
    (mass, com, j)
}

type Mat = [[f64; 3]; 3];

fn mul(r: &Mat, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| r[i][0] * v[0] + r[i][1] * v[1] + r[i][2] * v[2])
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn matmul(a: &Mat, b: &Mat) -> Mat {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

/// A pose's rotation, for origins that only pitch (rpy = (0, p, 0)): the file's only kind.
fn pitch(rpy: [f64; 3]) -> Mat {
    assert!(rpy[0] == 0.0 && rpy[2] == 0.0, "only pitched origins");
    let (s, c) = rpy[1].sin_cos();
    [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
}

/// The world pose of a link part at q = 0: its body's chain of joint origins, then the part's
/// chain of fixed joints.
fn frame(
    robot: &pdac_codegen::Robot,
    body: &pdac_codegen::model::Body,
    part: &pdac_codegen::model::LinkPart,
) -> ([f64; 3], Mat) {
    // Poses from the body up to the root, each body's in reverse (origin, then the fixed
    // joints before it), reversed below.
    let mut chain = Vec::new();
    let mut b = body;
    loop {
        if let Some(j) = &b.joint {
            chain.push(j.origin);
            chain.extend(j.parent_chain.iter().rev().map(|n| n.pose));
        }
        match b.parent {
            Some(p) => b = &robot.bodies[p],
            None => break,
        }
    }
    let mut pos = [0.0; 3];
    let mut rot: Mat = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for pose in chain.iter().rev() {
        pos = add(pos, mul(&rot, pose.xyz));
        rot = matmul(&rot, &pitch(pose.rpy));
    }
    for named in &part.chain {
        pos = add(pos, mul(&rot, named.pose.xyz));
        rot = matmul(&rot, &pitch(named.pose.rpy));
    }
    (pos, rot)
}

/// With every joint but the stance ankle's roll locked at zero the robot is one rigid body
/// turning about the contact point in the frontal plane: the CIPM at the fixed length l₀ = |c|,
/// its angle φ = q_roll + φ₀ (φ₀ = atan(c_y / c_z), the lean toward the swing side that the
/// hip width gives), M = m l₀² + J and G = m g l₀ sin φ (Eq. 57), with m, c and J from the
/// links by Steiner's theorem.
#[test]
fn with_the_pitch_joints_locked_the_frontal_motion_is_the_cipms() {
    let (m, c, j) = frontal_properties();
    assert_close("total mass", m, 22.0, 1e-12);
    let l0 = (c[1] * c[1] + c[2] * c[2]).sqrt();
    let phi0 = c[1].atan2(c[2]);
    let (arena, d) = derive(&spatial(), ParamMode::Numeric);
    let mut e = d.evaluator(&arena);
    let mut cipm = pdac_generated::gorilla2_lateral::Robot::default();
    assert!(cipm.params.set("m_body", m) && cipm.params.set("Ixx_body", j));
    for k in 0..=20 {
        let roll = -0.5 + 0.05 * f64::from(k);
        let mut q = [0.0; 10];
        q[ROLL_ST] = roll;
        let mut qd = [0.0; 10];
        qd[ROLL_ST] = 0.7;
        let s = e.eval(&q, &qd).unwrap();
        let p = [roll + phi0, l0];
        let (mc, gc, cc) = cipm.dynamics(&p, &[0.7, 0.0]);
        assert_close("M", s.mass_matrix[ROLL_ST][ROLL_ST], mc[0][0], 1e-9);
        assert_close("G", s.gravity[ROLL_ST], gc[0], 1e-9);
        assert_close("C", s.coriolis[ROLL_ST], cc[0], 1e-9);
    }
    println!("m = {m} kg, c = {c:?} m, l0 = {l0:.6} m, phi0 = {phi0:.6} rad, J = {j:.6} kg m^2");
}
