//! The separation measurement (`pdac_sim::separation`) on the reference robot in 3-D
//! (`robots/gorilla2/spatial.urdf`), against oracles it does not compute itself:
//!
//! - its ∂T/∂q (central differences of the compiler's M) satisfies Lagrange's identity
//!   C(q, q̇) = Ṁ q̇ − ∂T/∂q with the compiler's C, which the RNEA derives on another path;
//! - its planar terms are the emitted planar models': the sagittal momentum is the sagittal
//!   model's angular momentum about the contact, Mₛ,₁(θ)·θ̇, and its gravity term Gₛ,₁(θ); the
//!   lateral ones are the 3-D robot's CIPM (m l₀² + J) φ̇ and m g l₀ sin φ, with the mass, length
//!   and inertia that Steiner's theorem gives (`docs/ROBOT3D.md`);
//! - every coupling term is zero where the planes are apart: the sagittal ones with the lateral
//!   coordinate at zero and at rest, the lateral ones with the sagittal coordinates at zero and
//!   at rest.

use pdac_codegen::dynamics::{Dynamics, Evaluator, Options, ParamMode};
use pdac_runtime::FullModel;
use pdac_sim::separation::{GaitState, Views, kinetic_gradient, lateral_view, terms};
use proptest::prelude::*;

fn model() -> Evaluator {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.urdf");
    let robot = pdac_codegen::load_urdf(&path).expect("the spatial robot loads");
    let mut arena = pdac_codegen::sym::Arena::new();
    Dynamics::derive(
        &mut arena,
        &robot,
        &Options {
            params: ParamMode::Numeric,
            ..Options::default()
        },
    )
    .evaluator(&arena)
}

/// The views of `robots/gorilla2/spatial.toml` (docs/ROBOT3D.md): stance ankle pitch = θ₁,
/// stance hip pitch = θ₃, swing hip pitch = θ₂ − θ₃; φ on the stance ankle roll, its rest
/// angle read off the model by the loader and equal to Steiner's.
fn views() -> Views {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.toml");
    let v = pdac_sim::walk_spatial::SpatialRobot::load(&path)
        .unwrap()
        .views;
    assert!(
        (v.lateral_rest - PHI_REST).abs() < 1e-6,
        "rest {}",
        v.lateral_rest
    );
    v
}

/// The 3-D robot's CIPM (`docs/ROBOT3D.md`, Steiner's theorem over the links).
const MASS: f64 = 22.0;
const L0: f64 = 0.560275;
const PHI_REST: f64 = 0.143277;
const J: f64 = 1.285657;

fn state(s: [f64; 3], s_dot: [f64; 3], phi: f64, phi_dot: f64) -> GaitState {
    GaitState {
        t: 0.0,
        step: 1,
        phase: 0.0,
        s: s.to_vec(),
        s_dot: s_dot.to_vec(),
        phi,
        phi_dot,
    }
}

/// The CIPM read off the compiler's G and M is the one Steiner's theorem gives over the links.
#[test]
fn the_lateral_view_is_the_cipm_of_the_links() {
    let v = lateral_view(&mut model(), 10, 0, MASS, 9.81).unwrap();
    assert!((v.l0 - L0).abs() < 1e-6, "l0 {}", v.l0);
    assert!((v.rest - PHI_REST).abs() < 1e-6, "rest {}", v.rest);
    assert!((v.inertia - J).abs() < 1e-6, "J {}", v.inertia);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// C = Ṁq̇ − ∂T/∂q: the compiler's C (RNEA) against central differences of its M (CRBA).
    #[test]
    fn the_kinetic_gradient_satisfies_lagranges_identity(
        q in prop::collection::vec(-0.6f64..0.6, 10),
        qd in prop::collection::vec(-2.0f64..2.0, 10),
    ) {
        let mut m = model();
        let grad = kinetic_gradient(&mut m, &q, &qd).unwrap();
        let h = 1e-6;
        let at = |m: &mut Evaluator, s: f64| {
            let x: Vec<f64> = q.iter().zip(&qd).map(|(a, v)| a + s * v).collect();
            m.eval(&x, &qd).unwrap().mass_matrix
        };
        let (plus, minus) = (at(&mut m, h), at(&mut m, -h));
        let c = m.eval(&q, &qd).unwrap().coriolis;
        for i in 0..10 {
            let mdot_qd: f64 = (0..10).map(|j| (plus[i][j] - minus[i][j]) / (2.0 * h) * qd[j]).sum();
            let lagrange = mdot_qd - grad[i];
            prop_assert!((lagrange - c[i]).abs() < 1e-6 * (1.0 + c[i].abs()),
                "row {i}: Ṁq̇ − ∂T/∂q = {lagrange}, C = {}", c[i]);
        }
    }

    /// The planar terms are the planar models', and the coupling terms vanish where the planes
    /// are apart.
    #[test]
    fn the_planar_terms_are_the_planar_models_and_apart_the_coupling_vanishes(
        s in prop::array::uniform3(-0.5f64..0.5),
        s_dot in prop::array::uniform3(-2.0f64..2.0),
        phi in -0.3f64..0.3,
        phi_dot in -1.0f64..1.0,
    ) {
        let (mut m, v) = (model(), views());
        let planar = pdac_generated::gorilla2_sagittal::Robot::default();
        let (ms, gs, _) = planar.dynamics(&s, &s_dot);
        let t = terms(&mut m, &v, &state(s, s_dot, phi, phi_dot)).unwrap();
        let l_planar: f64 = (0..3).map(|j| ms[0][j] * s_dot[j]).sum();
        prop_assert!((t.sagittal.momentum_view - l_planar).abs() < 1e-9);
        prop_assert!((t.sagittal.gravity_view - gs[0]).abs() < 1e-9);
        let l_cipm = (MASS * L0 * L0 + J) * phi_dot;
        prop_assert!((t.lateral.momentum_view - l_cipm).abs() < 1e-5 * (1.0 + l_cipm.abs()));
        let g_cipm = MASS * 9.81 * L0 * phi.sin();
        prop_assert!((t.lateral.gravity_view - g_cipm).abs() < 1e-4 * (1.0 + g_cipm.abs()));

        // The lateral coordinate at rest and at zero: nothing couples into the sagittal row.
        let apart = terms(&mut m, &v, &state(s, s_dot, PHI_REST, 0.0)).unwrap().sagittal;
        for (name, x) in [("pose", apart.momentum_from_pose), ("other", apart.momentum_from_other),
                          ("gravity", apart.gravity_from_pose), ("velocity", apart.velocity)] {
            prop_assert!(x.abs() < 1e-9, "sagittal {name} coupling {x} with the planes apart");
        }
        let apart = terms(&mut m, &v, &state([0.0; 3], [0.0; 3], phi, phi_dot)).unwrap().lateral;
        for (name, x) in [("pose", apart.momentum_from_pose), ("other", apart.momentum_from_other),
                          ("gravity", apart.gravity_from_pose), ("velocity", apart.velocity)] {
            prop_assert!(x.abs() < 1e-8, "lateral {name} coupling {x} with the planes apart");
        }

        // Without a roll rate the tilted robot still turns about a fixed pitch axis: T does not
        // depend on the pitch joint. The roll is the root: T never depends on it.
        let still = terms(&mut m, &v, &state(s, s_dot, phi, 0.0)).unwrap();
        prop_assert!(still.sagittal.velocity.abs() < 1e-8, "∂T/∂q_pitch = {}", still.sagittal.velocity);
        prop_assert!(t.lateral.velocity.abs() < 1e-8, "∂T/∂q_roll = {}", t.lateral.velocity);
    }
}
