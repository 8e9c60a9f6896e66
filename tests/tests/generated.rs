//! The committed code in `generated/` is what the compiler emits today (rust-analyzer's
//! "generated code cannot go stale" test), emission is deterministic, and the emitted functions
//! compute what the derived expressions do.

use pdac_codegen::compile::compile_file;
use pdac_generated::gorilla2_sagittal::{PhaseMain, Robot};
use pdac_runtime::{FullModel, ReducedModel};
use proptest::prelude::*;

use crate::common::root;

/// Every shipped robot: its spec and its committed module, relative to the workspace root.
const SHIPPED: &[(&str, &str)] = &[(
    "robots/gorilla2/sagittal.toml",
    "generated/src/gorilla2_sagittal.rs",
)];

fn command(spec: &str, out: &str) -> String {
    format!("pdac codegen --robot {spec} -o {out}")
}

#[test]
fn generated_code_is_fresh() {
    let mut stale = Vec::new();
    for (spec, out) in SHIPPED {
        let want = pdac_codegen::build::generate(&root().join(spec), &command(spec, out))
            .unwrap_or_else(|e| panic!("{e}"));
        let path = root().join(out);
        let have = std::fs::read_to_string(&path).unwrap_or_default();
        if have != want {
            if std::env::var_os("CI").is_none() {
                std::fs::write(&path, &want).expect("rewrite the stale module");
            }
            stale.push(*out);
        }
    }
    assert!(
        stale.is_empty(),
        "stale generated code: {stale:?}; it was regenerated (unless CI is set): review and commit it"
    );
}

#[test]
fn emission_is_deterministic() {
    let (spec, out) = SHIPPED[0];
    let a = pdac_codegen::build::generate(&root().join(spec), &command(spec, out)).unwrap();
    let b = pdac_codegen::build::generate(&root().join(spec), &command(spec, out)).unwrap();
    assert_eq!(a, b);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// The emitted full model equals the evaluated expressions (1e-12), at random states.
    #[test]
    fn emitted_full_model_matches_the_expressions(
        q in prop::array::uniform3(-1.5f64..1.5),
        qd in prop::array::uniform3(-3.0f64..3.0),
    ) {
        let c = compile_file(&root().join(SHIPPED[0].0)).unwrap();
        let want = c.dynamics.evaluator().eval(&q, &qd).unwrap();
        let robot = Robot::default();
        let (m, g, cq) = (robot.mass_matrix(&q), robot.gravity(&q), robot.coriolis(&q, &qd));
        for i in 0..3 {
            for j in 0..3 {
                prop_assert!((m[i][j] - want.mass_matrix[i][j]).abs() < 1e-12);
            }
            prop_assert!((g[i] - want.gravity[i]).abs() < 1e-12);
            prop_assert!((cq[i] - want.coriolis[i]).abs() < 1e-12);
        }
    }

    /// The emitted reduced model equals `pdac eval --robot`'s evaluation, and its d′ = m·g by
    /// central differences (an oracle the emitter does not share).
    #[test]
    fn emitted_reduced_model_matches(theta in -0.34f64..0.34) {
        let c = compile_file(&root().join(SHIPPED[0].0)).unwrap();
        let p = &c.eval_phase("main", &[theta]).unwrap()[0];
        let ph = PhaseMain::default();
        prop_assert!((ph.m(theta) - p.m).abs() < 1e-12);
        prop_assert!((ph.g(theta) - p.g).abs() < 1e-12);
        prop_assert!((ph.d(theta) - p.d).abs() < 1e-10);
        prop_assert_eq!(ph.q(theta).to_vec(), p.q.clone());
        prop_assert_eq!(ph.dq_dtheta(theta).to_vec(), p.dq_dtheta.clone());
        let h = 1e-5;
        let fd = (ph.d(theta + h) - ph.d(theta - h)) / (2.0 * h);
        let mg = ph.m(theta) * ph.g(theta);
        prop_assert!((fd - mg).abs() < 1e-7 * mg.abs().max(1.0), "{fd} vs {mg}");
    }
}

#[test]
fn target_dynamics_and_pdac_constant() {
    let ph = PhaseMain::default();
    assert_eq!(ph.d(0.0), 0.0);
    // F(θ) = √(2(D + C))/M and C = ½(M θ̇)² − D are inverse to each other (Eqs. 11, 40).
    let (theta, c) = (0.1, 2.0);
    let f = ph.f(theta, c).expect("reachable");
    assert!((ph.pdac_constant(theta, f) - c).abs() < 1e-12);
    // Below the potential's level the robot cannot get there: None, never NaN.
    assert_eq!(ph.f(0.3, -ph.d(0.3) - 1.0), None);
    // Parameters can be perturbed: a heavier trunk changes M.
    let mut heavy = PhaseMain::default();
    heavy.params.m_trunk *= 1.2;
    assert!(heavy.m(0.1) > ph.m(0.1));
    assert_eq!(PhaseMain::RANGE, (-0.35, 0.35));
    assert_eq!(Robot::JOINTS, ["ankle", "hip_swing", "hip_trunk"]);
}
