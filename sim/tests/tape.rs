//! The robot contract on tapes (`pdac_sim::tape::TapeWalker`, what `pdac walk` runs for a spec
//! that is not compiled in) against the emitted code of the same spec: every function of the
//! contract agrees at random states, and 25-step walks on both plants agree step by step.

use pdac_codegen::compile::compile_file;
use pdac_runtime::{FullModel, ReducedModel, Walker};
use pdac_sim::tape::TapeWalker;
use pdac_sim::walk::{Command, PlantKind, WalkOptions, walk};
use proptest::prelude::*;

fn spec(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

fn gorilla_tapes() -> TapeWalker<3> {
    TapeWalker::new(&compile_file(&spec("robots/gorilla2/sagittal.toml")).unwrap()).unwrap()
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

fn assert_walks_agree<A: Walker<N>, B: Walker<N>, const N: usize>(
    a: &A,
    b: &B,
    kind: PlantKind,
    cmd: &Command,
    opts: &WalkOptions,
) {
    let wa = walk(a, kind, cmd, opts).unwrap();
    let wb = walk(b, kind, cmd, opts).unwrap();
    assert!(
        wa.fell.is_none() && wb.fell.is_none(),
        "{:?} {:?}",
        wa.fell,
        wb.fell
    );
    assert_eq!(wa.steps.len(), cmd.steps);
    assert_eq!(wa.steps.len(), wb.steps.len());
    // The last step the stabiliser was clamped at, in either walk.
    let last_clamped = wa
        .steps
        .iter()
        .chain(&wb.steps)
        .filter(|s| s.clamped.is_some())
        .map(|s| s.step)
        .max()
        .unwrap_or(0);
    for (x, y) in wa.steps.iter().zip(&wb.steps) {
        assert_eq!(x.clamped, y.clamped, "step {}", x.step);
        // While the stabiliser is clamped for want of energy (the start), each step is the
        // maximum of the energy gain over the step angle: a flat maximum, found to about √ε
        // (1e-8 rad) by either model, whose rounding differs (emitted precomputed against
        // interpreted). Where Eq. (47) is solved, the dead-beat stabiliser takes the two walks
        // back together within a few steps.
        let tol = if x.step <= last_clamped + 4 {
            1e-5
        } else {
            1e-9
        };
        for (what, u, v) in [
            ("step length", x.step_length, y.step_length),
            ("period", x.period, y.period),
            ("C after", x.c_after, y.c_after),
            ("theta-", x.theta_minus, y.theta_minus),
        ] {
            assert!(close(u, v, tol), "step {}: {what} {u} vs {v}", x.step);
        }
    }
    assert!(close(wa.design.c_desired, wb.design.c_desired, 1e-12));
    assert!(
        cmd.steps > last_clamped + 8,
        "the walk must settle: clamped until step {last_clamped}"
    );
}

#[test]
fn reference_robot_walks_the_same_on_tapes_and_emitted_code() {
    let emitted = pdac_generated::gorilla2_sagittal::Robot::default();
    let tapes = gorilla_tapes();
    let cmd = Command::default();
    let opts = WalkOptions::default();
    assert_walks_agree(&emitted, &tapes, PlantKind::Reduced, &cmd, &opts);
    assert_walks_agree(&emitted, &tapes, PlantKind::Full, &cmd, &opts);
}

#[test]
fn compass_walks_down_a_slope_the_same_on_tapes_and_emitted_code() {
    let emitted = pdac_generated::compass::Robot::default();
    let tapes: TapeWalker<2> =
        TapeWalker::new(&compile_file(&spec("robots/compass/compass.toml")).unwrap()).unwrap();
    let opts = WalkOptions {
        design_gamma: true,
        ..WalkOptions::default()
    };
    assert_walks_agree(
        &emitted,
        &tapes,
        PlantKind::Reduced,
        &Command::default(),
        &opts,
    );
}

#[test]
fn parameters_by_name_agree_and_refuse_unknown_names() {
    let mut emitted = pdac_generated::gorilla2_sagittal::Robot::default();
    let mut tapes = gorilla_tapes();
    assert_eq!(emitted.parameter_count(), tapes.parameter_count());
    for i in 0..emitted.parameter_count() {
        let name = emitted.parameter_name(i).unwrap();
        assert_eq!(Some(name), tapes.parameter_name(i));
        assert_eq!(emitted.parameter(name), tapes.parameter(name), "{name}");
    }
    emitted.set_parameter("beta", 0.03).unwrap();
    tapes.set_parameter("beta", 0.03).unwrap();
    assert!(close(emitted.phase().d(0.2), tapes.phase().d(0.2), 1e-12));
    assert_eq!(
        emitted.set_parameter("no_such", 1.0),
        Err(pdac_runtime::ParameterError::Unknown)
    );
    assert_eq!(
        tapes.set_parameter("beta", f64::NAN),
        Err(pdac_runtime::ParameterError::NotFinite)
    );
    assert_eq!(
        emitted.design_parameter(),
        Some(("pitch_hip_trunk", (0.0, 0.3)))
    );
    assert_eq!(emitted.design_parameter(), tapes.design_parameter());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Every function of the contract, emitted against tapes, at random states.
    #[test]
    fn contract_functions_agree(
        q in prop::array::uniform3(-0.6f64..0.6),
        qd in prop::array::uniform3(-2.0f64..2.0),
        theta in -0.35f64..0.35,
    ) {
        let e = pdac_generated::gorilla2_sagittal::Robot::default();
        let t = gorilla_tapes();
        let (m1, g1, c1) = e.full().dynamics(&q, &qd);
        let (m2, g2, c2) = t.full().dynamics(&q, &qd);
        for i in 0..3 {
            for j in 0..3 {
                prop_assert!(close(m1[i][j], m2[i][j], 1e-12));
            }
            prop_assert!(close(g1[i], g2[i], 1e-12));
            prop_assert!(close(c1[i], c2[i], 1e-12));
        }
        let (pe, pt) = (e.phase(), t.phase());
        prop_assert!(close(pe.m(theta), pt.m(theta), 1e-12));
        prop_assert!(close(pe.g(theta), pt.g(theta), 1e-12));
        prop_assert!(close(pe.d(theta), pt.d(theta), 1e-12));
        let (ie, it) = (e.impact(theta), t.impact(theta));
        prop_assert!(close(ie.theta_plus, it.theta_plus, 1e-12));
        prop_assert!(close(ie.paper_gain, it.paper_gain, 1e-12));
        prop_assert!(close(ie.exact_gain, it.exact_gain, 1e-12));
        let (se, st) = (e.swing_contact(&q), t.swing_contact(&q));
        let (ce, ct) = (e.center_of_mass(&q), t.center_of_mass(&q));
        let (je, jt) = (e.center_of_mass_jacobian(&q), t.center_of_mass_jacobian(&q));
        for k in 0..3 {
            prop_assert!(close(se[k], st[k], 1e-12));
            prop_assert!(close(ce[k], ct[k], 1e-12));
            for j in 0..3 {
                prop_assert!(close(je[k][j], jt[k][j], 1e-12));
            }
        }
        prop_assert!(close(e.theta_of_q(&q), t.theta_of_q(&q), 1e-14));
        let (re, rt) = (e.rigid_impact(&q, &qd).unwrap(), t.rigid_impact(&q, &qd).unwrap());
        for k in 0..3 {
            prop_assert!(close(re.qd_plus[k], rt.qd_plus[k], 1e-10));
            prop_assert!(close(re.qd_relabelled[k], rt.qd_relabelled[k], 1e-10));
            prop_assert!(close(re.q_relabelled[k], rt.q_relabelled[k], 1e-12));
            prop_assert!(close(re.impulse[k], rt.impulse[k], 1e-10));
            prop_assert!(close(re.stance_foot_velocity[k], rt.stance_foot_velocity[k], 1e-10));
        }
    }

    /// The centre of mass's Jacobian against central differences of the centre of mass.
    #[test]
    fn center_of_mass_jacobian_is_its_derivative(q in prop::array::uniform3(-0.6f64..0.6)) {
        let e = pdac_generated::gorilla2_sagittal::Robot::default();
        let j = e.center_of_mass_jacobian(&q);
        let h = 1e-6;
        for k in 0..3 {
            let (mut qp, mut qm) = (q, q);
            qp[k] += h;
            qm[k] -= h;
            let (cp, cm) = (e.center_of_mass(&qp), e.center_of_mass(&qm));
            for r in 0..3 {
                prop_assert!(((cp[r] - cm[r]) / (2.0 * h) - j[r][k]).abs() < 1e-8);
            }
        }
    }
}

/// A spec whose passive joint is not interlocked affinely (ankle = θ − β + 0.2θ³): θ⁺ and θ of
/// q are the interlock's numeric inverse, in the tapes as in emitted code. Checked against the
/// compiler's numeric impact model (`pdac_codegen::testing::impact::ImpactModel`, built from
/// evaluated building blocks, not from the reduced-impact expressions), and θ⁺ against its
/// definition f_p(θ⁺) = R_p(f(θ⁻)).
#[test]
fn non_affine_passive_joint_is_inverted_numerically() {
    use pdac_codegen::dynamics::{Options, ParamMode};
    let urdf = spec("robots/gorilla2/sagittal.urdf");
    let text = std::fs::read_to_string(spec("robots/gorilla2/sagittal.toml"))
        .unwrap()
        .replace(
            "urdf = \"sagittal.urdf\"",
            &format!("urdf = {:?}", urdf.display().to_string()),
        )
        .replace(
            "ankle = \"theta - beta\"",
            "ankle = \"theta - beta + 0.2*theta^3\"",
        );
    assert!(text.contains("0.2*theta^3"));
    let s = pdac_codegen::spec::parse_spec(&text, None).unwrap();
    let c = pdac_codegen::compile::compile(s, &[]).unwrap();
    let tapes: TapeWalker<3> = TapeWalker::new(&c).unwrap();
    let opts = Options {
        params: ParamMode::Symbolic,
        ..Options::default()
    };
    let mut arena = c.arena().clone();
    let model = pdac_codegen::testing::impact::ImpactModel::new(
        &c.robot,
        &mut arena,
        &c.dynamics,
        &c.phases[0].reduced,
        0,
        "swing_foot",
        [0.0; 3],
        &c.relabel,
        &opts,
    )
    .unwrap();
    let phase = tapes.phase();
    for theta in [0.05, 0.1, 0.15, 0.2] {
        let maps = tapes.impact(theta);
        let paper = model.paper_gain(theta).unwrap();
        assert!(close(maps.theta_plus, paper.theta_plus, 1e-12), "{theta}");
        assert!(close(maps.paper_gain, paper.gain, 1e-10), "{theta}");
        assert!(close(
            maps.exact_gain,
            model.exact_gain(theta).unwrap(),
            1e-10
        ));
        // f_p(θ⁺) = R_p(f(θ⁻)) = ankle − hip_swing at q⁻.
        let q = phase.q(theta);
        assert!(close(phase.q(maps.theta_plus)[0], q[0] - q[1], 1e-13));
        assert!(close(tapes.theta_of_q(&q), theta, 1e-13));
    }
    // The reduced plant walks it.
    let w = walk(
        &tapes,
        PlantKind::Reduced,
        &Command::default(),
        &WalkOptions::default(),
    );
    assert!(w.unwrap().fell.is_none());
}

/// A robot whose D is a Chebyshev expansion (the rabbit): the tapes fit D again when a
/// parameter changes. The new D agrees with the compiler's own fit for a spec compiled with
/// that value, and its differences with Gauss–Legendre quadrature of M·G (40 points).
#[test]
fn tabulated_d_is_fitted_again_when_a_parameter_changes() {
    let path = spec("robots/rabbit/rabbit.toml");
    let c = compile_file(&path).unwrap();
    let mut tapes: TapeWalker<5> = TapeWalker::new(&c).unwrap();
    let before = tapes.phase().d(0.2);
    tapes.set_parameter("cz_torso", 0.3).unwrap();
    let s = pdac_codegen::spec::load_spec(&path).unwrap();
    let other = pdac_codegen::compile::compile(s, &[("cz_torso".to_string(), 0.3)]).unwrap();
    let refit: TapeWalker<5> = TapeWalker::new(&other).unwrap();
    let (p, q) = (tapes.phase(), refit.phase());
    assert!((p.d(0.2) - before).abs() > 1e-3, "D changed with the torso");
    for i in 0..=20 {
        let t = -0.25 + 0.025 * i as f64;
        assert!(
            close(p.d(t), q.d(t), 1e-11),
            "{t}: {} vs {}",
            p.d(t),
            q.d(t)
        );
    }
    let (a, b) = (-0.2, 0.22);
    let integral = pdac_runtime::quadrature::gauss_legendre_fixed(
        &|t: f64| Some(p.m(t) * p.g(t)),
        a,
        b,
        &pdac_runtime::quadrature::GL40_NODES,
        &pdac_runtime::quadrature::GL40_WEIGHTS,
    )
    .unwrap();
    assert!(
        close(p.d(b) - p.d(a), integral, 1e-9),
        "{} vs {integral}",
        p.d(b) - p.d(a)
    );
    // The emitted rabbit, fixed at its compiled parameters, refuses instead.
    let mut emitted = pdac_generated::rabbit::Robot::default();
    assert_eq!(
        emitted.set_parameter("cz_torso", 0.3),
        Err(pdac_runtime::ParameterError::Tabulated)
    );
}

/// The lateral robot contract on tapes (`TapeLateral`, what `pdac walk --robot FOLDER` runs for
/// a folder of two plane models that are not compiled in) against the emitted lateral model:
/// the phases of random steps agree function by function, and the reference robot's 3-D walk
/// on tapes agrees step by step with the emitted one, on the reduced plants.
#[test]
fn the_3d_walk_runs_the_same_on_tapes_and_emitted_code() {
    use pdac_runtime::LateralWalker;
    use pdac_runtime::lateral::Step;
    use pdac_sim::tape_lateral::TapeLateral;
    use pdac_sim::walk3d::{Walk3dOptions, walk3d};
    let emitted = pdac_generated::gorilla2_lateral::Robot::default();
    let tapes =
        TapeLateral::new(&compile_file(&spec("robots/gorilla2/lateral.toml")).unwrap()).unwrap();
    assert_eq!(emitted.step(), tapes.step());
    assert!(close(
        emitted.nominal_length(),
        tapes.nominal_length(),
        1e-15
    ));
    let s = Step {
        phi0: 0.03,
        phi1: 0.14,
        phi2: -0.11,
        phi3: -0.025,
        dl: 0.0015,
    };
    let ((ea, eb), (ta, tb)) = (emitted.phases(&s), tapes.phases(&s));
    for k in 0..=20 {
        let u = k as f64 / 20.0;
        let (pa, pb) = (0.03 + u * 0.11, -0.11 + u * 0.085);
        assert!(close(ea.m(pa), ta.m(pa), 1e-12) && close(eb.m(pb), tb.m(pb), 1e-12));
        assert!(close(ea.g(pa), ta.g(pa), 1e-12) && close(eb.g(pb), tb.g(pb), 1e-12));
        assert!(close(ea.d(pa), ta.d(pa), 1e-12) && close(eb.d(pb), tb.d(pb), 1e-12));
        assert!(close(ea.q(pa)[1], ta.q(pa)[1], 1e-12) && close(eb.q(pb)[1], tb.q(pb)[1], 1e-12));
        let q = [pa, 0.6 + 0.01 * u];
        let (me, ge, ce) = emitted.full().dynamics(&q, &[0.3, -0.01]);
        let (mt, gt, ct) = tapes.full().dynamics(&q, &[0.3, -0.01]);
        for i in 0..2 {
            assert!(close(ge[i], gt[i], 1e-12) && close(ce[i], ct[i], 1e-12));
            for j in 0..2 {
                assert!(close(me[i][j], mt[i][j], 1e-12));
            }
        }
    }
    let sagittal = pdac_generated::gorilla2_sagittal::Robot::default();
    let cmd = Command::default();
    let opts = Walk3dOptions::default();
    let we = walk3d(&sagittal, &emitted, PlantKind::Reduced, &cmd, &opts, |_| {}).unwrap();
    let wt = walk3d(
        &gorilla_tapes(),
        &tapes,
        PlantKind::Reduced,
        &cmd,
        &opts,
        |_| {},
    )
    .unwrap();
    assert!(
        we.fell.is_none() && wt.fell.is_none(),
        "{:?} {:?}",
        we.fell,
        wt.fell
    );
    assert_eq!(we.steps.len(), wt.steps.len());
    for (x, y) in we.steps.iter().zip(&wt.steps) {
        let i = x.sagittal.step;
        for (what, u, v) in [
            (
                "step length",
                x.sagittal.step_length,
                y.sagittal.step_length,
            ),
            ("period", x.sagittal.period, y.sagittal.period),
            ("foot width", x.foot_width, y.foot_width),
            ("C_l", x.c_l, y.c_l),
            ("dl", x.dl, y.dl),
        ] {
            assert!(close(u, v, 1e-5), "step {i}: {what} {u} vs {v}");
        }
    }
}
