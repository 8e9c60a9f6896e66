//! The committed code in `generated/` is what the compiler emits today (rust-analyzer's
//! "generated code cannot go stale" test), emission is deterministic, and the emitted functions
//! compute what the derived expressions do.

use pdac_codegen::compile::compile_file;
use pdac_generated::gorilla2_sagittal::{PhaseMain, Robot};
use pdac_runtime::{FullModel, ReducedModel};
use proptest::prelude::*;

use crate::common::root;

/// Every shipped robot: its spec and its committed module, relative to the workspace root.
const SHIPPED: &[(&str, &str)] = &[
    (
        "robots/gorilla2/sagittal.toml",
        "generated/src/gorilla2_sagittal.rs",
    ),
    (
        "robots/gorilla2/lateral.toml",
        "generated/src/gorilla2_lateral.rs",
    ),
    ("robots/compass/compass.toml", "generated/src/compass.rs"),
    ("robots/rabbit/rabbit.toml", "generated/src/rabbit.rs"),
];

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
        let want = c.dynamics.evaluator(c.arena()).eval(&q, &qd).unwrap();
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

/// `dynamics` (one emitted program for M, G and C) equals the three separate calls to 1e-12,
/// the emitted `f` and `pdac_constant` (M and D computed together) equal the trait's defaults
/// built from `m` and `d`, and every phase's `precompute()`d model equals the phase, for every
/// shipped robot on random states.
#[test]
fn combined_calls_equal_the_separate_ones() {
    use pdac_generated::{compass, gorilla2_lateral, rabbit};
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1.0)
    }
    fn check_full<const N: usize>(robot: &impl FullModel<N>, seed: u64) {
        let mut x = seed;
        let mut rnd = |scale: f64| {
            // xorshift64*: uniform in [−scale, scale).
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            let u = (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
            scale * (2.0 * u - 1.0)
        };
        for _ in 0..200 {
            let q: [f64; N] = core::array::from_fn(|_| rnd(core::f64::consts::PI));
            let qd: [f64; N] = core::array::from_fn(|_| rnd(3.0));
            let (m, g, c) = robot.dynamics(&q, &qd);
            let (m1, g1, c1) = (
                robot.mass_matrix(&q),
                robot.gravity(&q),
                robot.coriolis(&q, &qd),
            );
            for i in 0..N {
                for j in 0..N {
                    assert!(close(m[i][j], m1[i][j]), "M[{i}][{j}] at {q:?}");
                }
                assert!(close(g[i], g1[i]), "G[{i}] at {q:?}");
                assert!(close(c[i], c1[i]), "C[{i}] at {q:?}, {qd:?}");
            }
        }
    }
    fn check_reduced<const N: usize, P: ReducedModel<N>>(ph: &P) {
        let (lo, hi) = ph.range();
        for i in 0..=200 {
            let t = lo + (hi - lo) * i as f64 / 200.0;
            let (m, d) = (ph.m(t), ph.d(t));
            for c in [-1.0, 0.0, 0.5, 3.0] {
                let e = 2.0 * (d + c);
                let want = (e >= 0.0 && m > 0.0 && e.is_finite()).then(|| e.sqrt() / m);
                match (ph.f(t, c), want) {
                    (Some(a), Some(b)) => assert!(close(a, b), "f({t}, {c}): {a} vs {b}"),
                    (a, b) => assert_eq!(a, b, "f({t}, {c})"),
                }
            }
            for td in [-1.0, 0.3, 2.0] {
                let want = 0.5 * (m * td) * (m * td) - d;
                assert!(
                    close(ph.pdac_constant(t, td), want),
                    "pdac_constant({t}, {td})"
                );
            }
        }
    }
    /// The precomputed model against the phase it comes from.
    fn check_precomputed<const N: usize, P: ReducedModel<N>, Q: ReducedModel<N>>(ph: &P, pre: &Q) {
        assert_eq!(ph.range(), pre.range());
        let (lo, hi) = ph.range();
        for i in 0..=200 {
            let t = lo + (hi - lo) * i as f64 / 200.0;
            let near = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
            assert!(
                near(pre.m(t), ph.m(t)),
                "m({t}): {} vs {}",
                pre.m(t),
                ph.m(t)
            );
            assert!(
                near(pre.g(t), ph.g(t)),
                "g({t}): {} vs {}",
                pre.g(t),
                ph.g(t)
            );
            // D sums terms that cancel at θ₀ (D(θ₀) = 0): regrouped, it agrees to rounding of
            // its largest terms, as `emitted_reduced_model_matches` allows (1e-10).
            let (dp, dq) = (pre.d(t), ph.d(t));
            assert!(
                (dp - dq).abs() <= 1e-10 * dq.abs().max(1.0),
                "d({t}): {dp} vs {dq}"
            );
            assert_eq!(pre.q(t), ph.q(t));
            assert_eq!(pre.dq_dtheta(t), ph.dq_dtheta(t));
        }
        check_reduced(pre);
    }
    let sagittal = Robot::default();
    check_full(&sagittal, 1);
    let mut leaning = sagittal.phase_main();
    leaning.params.pitch_hip_trunk = 0.07;
    leaning.params.m_trunk *= 1.3;
    check_precomputed(&leaning, &leaning.precompute());
    assert_eq!(leaning.precompute().params(), &leaning.params);
    check_precomputed(&sagittal.phase_main(), &sagittal.phase_main().precompute());
    check_precomputed(
        &gorilla2_lateral::Robot::default().phase_a(),
        &gorilla2_lateral::Robot::default().phase_a().precompute(),
    );
    check_precomputed(
        &gorilla2_lateral::Robot::default().phase_b(),
        &gorilla2_lateral::Robot::default().phase_b().precompute(),
    );
    check_precomputed(
        &compass::Robot::default().phase_main(),
        &compass::Robot::default().phase_main().precompute(),
    );
    check_precomputed(
        &rabbit::Robot::default().phase_main(),
        &rabbit::Robot::default().phase_main().precompute(),
    );
    check_reduced(&sagittal.phase_main());
    let lateral = gorilla2_lateral::Robot::default();
    check_full(&lateral, 2);
    check_reduced(&lateral.phase_a());
    check_reduced(&lateral.phase_b());
    let compass = compass::Robot::default();
    check_full(&compass, 3);
    check_reduced(&compass.phase_main());
    let rabbit = rabbit::Robot::default();
    check_full(&rabbit, 4);
    check_reduced(&rabbit.phase_main());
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

/// The numeric impact maps of the reference robot (`pdac_codegen::testing::impact`), from its spec.
fn reference_impact_model() -> pdac_codegen::testing::impact::ImpactModel {
    let c = compile_file(&root().join(SHIPPED[0].0)).unwrap();
    let mut arena = c.arena().clone();
    pdac_codegen::testing::impact::ImpactModel::new(
        &c.robot,
        &mut arena,
        &c.dynamics,
        &c.phases[0].reduced,
        c.passive,
        "swing_foot",
        [0.0; 3],
        &c.relabel,
        &pdac_codegen::dynamics::Options::default(),
    )
    .unwrap()
}

/// The emitted reduced impact maps (expressions of θ⁻, `reduced_impact`) against the numeric
/// `ImpactModel`, which evaluates the pendulum geometry and the momenta separately.
#[test]
fn emitted_impact_maps_match_the_numeric_maps() {
    let model = reference_impact_model();
    let ph = PhaseMain::default();
    for &theta in &[0.05, 0.1, 0.15, 0.25] {
        let (theta_plus, paper, exact) = ph.impact(theta);
        let p = model.paper_gain(theta).unwrap();
        assert!(
            (theta_plus - p.theta_plus).abs() < 1e-12,
            "θ⁺ {theta_plus} vs {}",
            p.theta_plus
        );
        assert!((paper - p.gain).abs() < 1e-12, "H_s {paper} vs {}", p.gain);
        let e = model.exact_gain(theta).unwrap();
        assert!((exact - e).abs() < 1e-12, "exact {exact} vs {e}");
    }
    // Contact points: the stance foot is the origin, the swing foot l₂ from the hip.
    let robot = Robot::default();
    let q = [0.15, 0.3, 0.15];
    assert_eq!(robot.contact_stance_foot(&q), [0.0, 0.0, 0.0]);
    let w = robot.contact_swing_foot(&q);
    assert!(
        w[2].abs() < 1e-15,
        "mirrored legs put the swing foot on the ground: {w:?}"
    );
    assert!(
        (w[0] - 2.0 * 0.5 * f64::sin(0.15)).abs() < 1e-14,
        "step length 2 l sin θ: {w:?}"
    );
    let j = robot.contact_swing_foot_jacobian(&q);
    let h = 1e-6;
    for k in 0..3 {
        let (mut qp, mut qm) = (q, q);
        qp[k] += h;
        qm[k] -= h;
        let (wp, wm) = (robot.contact_swing_foot(&qp), robot.contact_swing_foot(&qm));
        for r in 0..3 {
            assert!((j[r][k] - (wp[r] - wm[r]) / (2.0 * h)).abs() < 1e-8);
        }
    }
}

#[test]
fn interlock_inverse_is_exact_on_the_range() {
    let ph = PhaseMain::default();
    for &theta in &[-0.34, -0.1, 0.0, 0.123, 0.34] {
        let q = ph.q(theta);
        for (j, &qj) in q.iter().enumerate() {
            let t = ph.theta_of(j, qj).expect("on the range");
            assert!((t - theta).abs() < 1e-12, "joint {j}: {t} vs {theta}");
        }
    }
    assert_eq!(
        ph.theta_of(1, 5.0),
        None,
        "hip_swing = 2θ never reaches 5 on ±0.35"
    );
    assert_eq!(ph.theta_of(7, 0.0), None, "no joint 7");
    assert_eq!(ph.theta_of(0, f64::NAN), None);
}

/// The emitted full rigid impact against the numeric `ImpactModel::rigid` at the reference
/// gait's contact state, and its physics: the new stance foot ends at rest, the ground pushes,
/// the old stance foot lifts off.
#[test]
fn emitted_rigid_impact_matches_the_numeric_map() {
    let model = reference_impact_model();
    let robot = Robot::default();
    let theta = 0.15;
    let q = PhaseMain::default().q(theta);
    let qd = PhaseMain::default().dq_dtheta(theta).map(|d| 1.2 * d);
    let got = robot.rigid_impact(&q, &qd).expect("nonsingular");
    let want = model.rigid(&q, &qd).unwrap();
    for j in 0..3 {
        assert!(
            (got.qd_relabelled[j] - want.qd_relabelled[j]).abs() < 1e-10,
            "{got:?} vs {want:?}"
        );
        assert!((got.q_relabelled[j] - want.q_relabelled[j]).abs() < 1e-12);
        assert!((got.impulse[j] - want.impulse[j]).abs() < 1e-9);
    }
    assert!(got.impulse[2] > 0.0, "the ground pushes: {:?}", got.impulse);
    assert!(
        got.stance_foot_velocity[2] >= 0.0,
        "the old stance foot lifts off"
    );
    // The new stance foot is at rest: the base (the old stance foot) moves with
    // `stance_foot_velocity`, so the swing foot's velocity is that plus J q̇⁺.
    let j = robot.contact_swing_foot_jacobian(&q);
    for (r, row) in j.iter().enumerate() {
        let v: f64 =
            got.stance_foot_velocity[r] + (0..3).map(|k| row[k] * got.qd_plus[k]).sum::<f64>();
        assert!(v.abs() < 1e-12, "swing foot velocity {v}");
    }
}

/// The rabbit's swing knee bends and straightens again on the range, so it has no inverse: its
/// velocity servo (Eq. 15) reads the measured θ, and on the interlock every joint's target is
/// f′ᵢ(θ) F(θ) — by finite differences of the emitted f, not by the function under test.
#[test]
fn a_joint_that_turns_around_is_servoed_from_the_measured_theta() {
    let robot = pdac_generated::rabbit::Robot::default();
    check_turning_knee(&robot.phase_main());
    check_turning_knee(&robot.phase_main().precompute());
}

fn check_turning_knee<P: ReducedModel<5>>(ph: &P) {
    let monotone: Vec<bool> = (0..5).map(|j| ph.monotone(j)).collect();
    assert_eq!(
        monotone,
        [true, true, true, true, false],
        "knee_sw turns at θ = 0"
    );
    assert_eq!(ph.theta_of(4, 0.3), None, "no inverse for the knee");
    let c = 100.0;
    for &theta in &[-0.24, -0.1, 0.0, 0.05, 0.2] {
        let q = ph.q(theta);
        let gains = [0.0, 10.0, 10.0, 10.0, 10.0];
        let v = pdac_runtime::sagittal::desired_joint_velocities(ph, c, 0, &q, theta, &gains)
            .expect("defined on the interlock");
        let f = (2.0 * (ph.d(theta) + c)).sqrt() / ph.m(theta);
        let h = 1e-6;
        let (qp, qm) = (ph.q(theta + h), ph.q(theta - h));
        for j in 0..5 {
            let want = (qp[j] - qm[j]) / (2.0 * h) * f;
            let tol = 1e-7 * want.abs().max(1.0);
            assert!((v[j] - want).abs() < tol, "joint {j}: {} vs {want}", v[j]);
        }
    }
}
