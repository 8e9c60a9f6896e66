//! The walk on both plants (`pdac_sim::walk`) and its CLI (`pdac walk`): the reference robot
//! with the paper's command (Tᵈ = 0.7 s, λᵈ = 0.15 m, 5 ramp steps, Sec. 4.2).

use std::process::Command as Process;

use pdac_generated::gorilla2_sagittal::Robot as Gorilla2;
use pdac_runtime::ReducedModel;
use pdac_sim::plant::FallReason;
use pdac_sim::plant::Plant;
use pdac_sim::plant::reduced::ImpactGain;
use pdac_sim::plant::reduced::ReducedPlant;
use pdac_sim::robot::Walker;
use pdac_sim::walk::{Command, GammaSource, PlantKind, WalkOptions, design, design_with, walk};

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn pdac(args: &[&str]) -> std::process::Output {
    Process::new(env!("CARGO_BIN_EXE_pdac"))
        .current_dir(root())
        .args(args)
        .output()
        .expect("pdac runs")
}

fn print_steps(w: &pdac_sim::walk::Walk<3>) {
    for s in &w.steps {
        println!(
            "{:>3} λ = {:.5} T = {:.5} C⁻ = {:.6} C⁺ = {:.6} v = {:.4} {:?}",
            s.step, s.step_length, s.period, s.c_before, s.c_after, s.velocity, s.clamped
        );
    }
    println!("fell: {:?}", w.fell);
}

#[test]
fn reduced_plant_walks_the_paper_command() {
    let cmd = Command::default();
    let w = walk(
        &Gorilla2::default(),
        PlantKind::Reduced,
        &cmd,
        &WalkOptions::default(),
    )
    .unwrap();
    print_steps(&w);
    assert!(w.fell.is_none(), "{:?}", w.fell);
    assert_eq!(w.steps.len(), 25);
    assert_eq!(w.design.gamma_source, GammaSource::Robot);
    assert!(
        (w.design.c_desired - 1.7513).abs() < 1e-3,
        "{}",
        w.design.c_desired
    );
    for s in &w.steps[20..] {
        assert!((s.step_length - 0.15).abs() < 0.1 * 0.15, "{s:?}");
        assert!((s.period - 0.7).abs() < 0.05 * 0.7, "{s:?}");
        assert!((s.c_after - w.design.c_desired).abs() < 1e-6, "{s:?}");
    }
    // The start: short steps first, the stabiliser at its largest energy gain.
    assert!(w.steps[0].step_length < 0.1);
    assert!(w.steps[1..5].iter().any(|s| s.clamped.is_some()));
}

#[test]
fn reduced_plant_conserves_the_constant_between_contacts() {
    let w = walk(
        &Gorilla2::default(),
        PlantKind::Reduced,
        &Command::default(),
        &WalkOptions::default(),
    )
    .unwrap();
    assert!(w.fell.is_none());
    let mut worst = 0.0f64;
    for k in 1..=w.steps.len() {
        let c0 = if k == 1 {
            w.trace[0].c
        } else {
            w.steps[k - 2].c_after
        };
        let samples: Vec<_> = w.trace.iter().filter(|s| s.step == k).collect();
        assert!(samples.len() > 10, "step {k}: {} samples", samples.len());
        for s in samples {
            worst = worst.max((s.c - c0).abs());
        }
    }
    println!("largest drift of C within a step: {worst:e}");
    assert!(worst < 1e-9, "{worst}");
}

/// Starts at θ⁺ = −θ̂ with θ̇ = scale × the designed θ̇⁺ and walks 8 steps without a ramp.
fn perturbed(scale: f64) -> (f64, pdac_sim::walk::Walk<3>) {
    let robot = Gorilla2::default();
    let cmd = Command {
        ramp_steps: 0,
        steps: 8,
        ..Command::default()
    };
    let (_, d) = design(&robot, &cmd, false).unwrap();
    let v0 = robot.phase().f(-d.theta_hat, d.c_desired).unwrap();
    let opts = WalkOptions {
        start_theta: Some(-d.theta_hat),
        start_theta_dot: scale * v0,
        ..WalkOptions::default()
    };
    (
        d.c_desired,
        walk(&robot, PlantKind::Reduced, &cmd, &opts).unwrap(),
    )
}

#[test]
fn perturbed_speeds_return_to_the_desired_constant() {
    // +20 % and +10 % in θ̇⁺; below, the kinetic energy at −θ̂ is barely above the hump at θ*
    // (D(−θ̂) ≈ 7.1 against ½(Mθ̇⁺)² ≈ 8.9): θ̇⁺ more than ≈ 10.5 % low cannot get over the
    // top, so the low side is tested at −3 % and −5 % and −20 % is a (typed) fall.
    for scale in [0.95, 0.97, 1.1, 1.2] {
        let (cd, w) = perturbed(scale);
        let mut errs = vec![(w.trace[0].c - cd).abs()];
        errs.extend(w.steps.iter().map(|s| (s.c_after - cd).abs()));
        println!("θ̇₀ × {scale}: |C − C^d| = {errs:.3?}");
        assert!(w.fell.is_none(), "{:?}", w.fell);
        assert!(errs[0] > 0.2, "perturbed: {errs:?}");
        // Contraction: each error at most the previous one (to rounding), and back within
        // a few steps.
        for p in errs.windows(2) {
            assert!(p[1] <= p[0] + 1e-9, "{errs:?}");
        }
        assert!(errs[4] < 1e-6, "{errs:?}");
    }
    let (_, w) = perturbed(0.8);
    assert!(
        matches!(w.fell, Some(FallReason::FellBackward { .. })),
        "{:?}",
        w.fell
    );
    assert!(w.steps.is_empty());
}

#[test]
fn perturbed_constants_return_to_the_desired_constant() {
    // ±20 % in C itself (the stance energy), from θ⁺ = −θ̂.
    let robot = Gorilla2::default();
    let cmd = Command {
        ramp_steps: 0,
        steps: 8,
        ..Command::default()
    };
    let (_, d) = design(&robot, &cmd, false).unwrap();
    let phase = robot.phase();
    for scale in [0.8, 1.2] {
        let c0 = scale * d.c_desired;
        let v0 = phase.f(-d.theta_hat, c0).unwrap();
        let opts = WalkOptions {
            start_theta: Some(-d.theta_hat),
            start_theta_dot: v0,
            ..WalkOptions::default()
        };
        let w = walk(&robot, PlantKind::Reduced, &cmd, &opts).unwrap();
        let mut errs = vec![(w.trace[0].c - d.c_desired).abs()];
        errs.extend(w.steps.iter().map(|s| (s.c_after - d.c_desired).abs()));
        println!("C₀ × {scale}: |C − C^d| = {errs:.3?}");
        assert!(w.fell.is_none(), "{:?}", w.fell);
        for p in errs.windows(2) {
            assert!(p[1] <= p[0] + 1e-9, "{errs:?}");
        }
        assert!(errs[3] < 1e-6, "{errs:?}");
    }
}

#[test]
fn stability_of_the_reduced_map() {
    let w = walk(
        &Gorilla2::default(),
        PlantKind::Reduced,
        &Command {
            steps: 1,
            ..Command::default()
        },
        &WalkOptions::default(),
    )
    .unwrap();
    let s = w.stability.expect("stability");
    println!("{s:?}");
    assert!((s.fixed_point_c - w.design.c_desired).abs() < 1e-9);
    assert!(s.eigenvalue.abs() < 1e-6, "dead-beat: {}", s.eigenvalue);
    assert!(s.open_loop_eigenvalue > 0.0 && s.open_loop_eigenvalue < 1.0);
}

#[test]
fn too_little_energy_is_a_typed_fall() {
    let robot = Gorilla2::default();
    // At rest behind the top: it falls back, never reaches the step angle.
    let mut p = ReducedPlant::new(robot, -0.1, 0.0);
    let mut trace = Vec::new();
    let r = p.step(1, 0.1, 0.0, &mut trace);
    assert!(matches!(r, Err(FallReason::FellBackward { .. })), "{r:?}");
    assert!(trace.iter().all(|s| s.theta.is_finite() && s.c.is_finite()));
}

#[test]
fn a_step_of_no_length_is_a_typed_fall() {
    use pdac_sim::plant::full::FullPlant;
    // Moving forward at θ = 0.1, asked to step at θ⁻ = 0.05 (behind it) or at 0.1001 (one
    // integration step away): a step of no length is a fall, not a step of 0 s.
    for theta_minus in [0.05, 0.1001] {
        let mut trace = Vec::new();
        let r =
            ReducedPlant::new(Gorilla2::default(), 0.1, 1.0).step(1, theta_minus, 0.0, &mut trace);
        assert!(matches!(r, Err(FallReason::StepTooShort { .. })), "{r:?}");
        assert!(
            r.unwrap_err()
                .to_string()
                .starts_with("step_too_short (the step reached")
        );
        let r = FullPlant::new(Gorilla2::default(), 0.1, 1.0).step(1, theta_minus, 0.0, &mut trace);
        assert!(matches!(r, Err(FallReason::StepTooShort { .. })), "{r:?}");
    }
    // Twenty integration steps away is a (short) step.
    let mut trace = Vec::new();
    let r = ReducedPlant::new(Gorilla2::default(), 0.1, 1.0).step(1, 0.12, 0.0, &mut trace);
    assert!(r.is_ok(), "{r:?}");
}

#[test]
fn full_plant_falls_with_a_reason() {
    use pdac_sim::plant::full::FullPlant;
    // At rest behind the top of the pendulum: it falls back, typed, no NaN.
    let mut p = FullPlant::new(Gorilla2::default(), -0.1, 0.0);
    let mut trace = Vec::new();
    let r = p.step(1, 0.1, 0.0, &mut trace);
    println!("{r:?}");
    assert!(
        matches!(
            r,
            Err(FallReason::FellBackward { .. }
                | FallReason::ThetaOutOfRange { .. }
                | FallReason::HipTooLow { .. })
        ),
        "{r:?}"
    );
    assert!(trace.iter().all(|s| s.q.iter().all(|v| v.is_finite())));
}

#[test]
fn full_plant_walks_25_steps() {
    let w = walk(
        &Gorilla2::default(),
        PlantKind::Full,
        &Command::default(),
        &WalkOptions::default(),
    )
    .unwrap();
    print_steps(&w);
    assert!(w.fell.is_none(), "{:?}", w.fell);
    assert_eq!(w.steps.len(), 25);
    assert!(w.trace.iter().all(|s| s.q.iter().all(|v| v.is_finite())));
    // The interlock error stays bounded: after each rigid impact the swing leg starts off the
    // interlock (it is left nearly at rest) and the servos bring it back.
    let phase = Gorilla2::default().phase();
    let worst = w
        .trace
        .iter()
        .map(|s| {
            let want = phase.q(s.theta);
            (0..3)
                .map(|i| (want[i] - s.q[i]).abs())
                .fold(0.0f64, f64::max)
        })
        .fold(0.0f64, f64::max);
    eprintln!("largest interlock position error over the walk: {worst:.4} rad");
    assert!(worst < 0.05, "interlock error {worst}");
    // Steady, within 10 % of the step length and 5 % of the period (the criterion of `pdac_sim::assess`).
    let last = &w.steps[24];
    let prev = &w.steps[23];
    assert!((last.step_length - prev.step_length).abs() < 1e-3);
    assert!((last.step_length - 0.15).abs() < 0.10 * 0.15, "{last:?}");
    assert!((last.period - 0.7).abs() < 0.05 * 0.7, "{last:?}");
}

#[test]
fn design_md_servos_walk_but_lag() {
    // K_v = 300 1/s, k = 10 1/s (the gains an independent computation first walked it with): 25 steps, but the servos lag the
    // interlock and the steady step is about 10 % long; documented, not hidden.
    let mut opts = WalkOptions::default();
    opts.full.kv = 300.0;
    opts.full.connection = 10.0;
    let w = walk(
        &Gorilla2::default(),
        PlantKind::Full,
        &Command::default(),
        &opts,
    )
    .unwrap();
    assert!(w.fell.is_none(), "{:?}", w.fell);
    let last = &w.steps[24];
    assert!(
        last.step_length > 0.16 && last.step_length < 0.17,
        "{last:?}"
    );
}

#[test]
fn stiffer_servos_bring_the_full_plant_to_the_command() {
    // The steady offset of soft servos (K_v = 300 1/s, k = 10 1/s: steps ≈ 10 % long) is
    // their tracking error: off the interlock the measured constant drifts within the step.
    let mut opts = WalkOptions::default();
    opts.full.kv = 1000.0;
    opts.full.connection = 100.0;
    let w = walk(
        &Gorilla2::default(),
        PlantKind::Full,
        &Command::default(),
        &opts,
    )
    .unwrap();
    print_steps(&w);
    assert!(w.fell.is_none(), "{:?}", w.fell);
    for s in &w.steps[20..] {
        assert!((s.step_length - 0.15).abs() < 0.03 * 0.15, "{s:?}");
        assert!((s.period - 0.7).abs() < 0.01 * 0.7, "{s:?}");
    }
}

#[test]
fn cli_json_has_the_fixed_keys() {
    let out = pdac(&[
        "walk",
        "--robot",
        "robots/gorilla2/sagittal.toml",
        "--plant",
        "reduced",
        "--steps",
        "10",
        "--step-length",
        "0.15",
        "--period",
        "0.7",
        "--ramp-steps",
        "5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "no progress bar with --json");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 10);
    for s in steps {
        for k in [
            "step",
            "step_length",
            "period",
            "c_before",
            "c_after",
            "velocity",
        ] {
            assert!(s[k].is_number(), "{k} in {s}");
        }
    }
    assert_eq!(v["fell"], serde_json::Value::Bool(false));
    assert!(v["fall_reason"].is_null());
    assert!(v["stability"]["fixed_point_c"].is_number());
    assert!(v["stability"]["eigenvalue"].is_number());
    assert_eq!(v["design"]["gamma_source"], "robot");
}

#[test]
fn cli_full_plant_and_outputs() {
    let dir = std::env::temp_dir().join(format!("pdac-walk-{}", std::process::id()));
    let out = pdac(&[
        "walk",
        "--robot",
        "robots/gorilla2/sagittal.toml",
        "--plant",
        "full",
        "--steps",
        "6",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    println!("{text}");
    assert!(text.contains("walked 6 steps without falling"));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(header.starts_with("t,step,theta,theta_dot,q_"), "{header}");
    let n = header.split(',').count();
    assert!(lines.clone().count() > 100);
    assert!(lines.all(|l| l.split(',').count() == n));
    for f in ["joints.svg", "phase.svg"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cli_refuses_unknown_robots_and_bad_flags() {
    // A spec is recognised by its content: a missing file is refused even when its path
    // looks like a shipped robot's.
    let out = pdac(&["walk", "--robot", "/nonexistent/gorilla2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no such spec file"));
    let out = pdac(&["walk", "--robot", "/nonexistent/gorilla2/sagittal.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let out = pdac(&[
        "walk",
        "--robot",
        "robots/gorilla2/sagittal.toml",
        "--step-length",
        "1.5",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--step-length"));
}

/// The plant's parameters may differ from the controller's (model error): a trunk 5 % heavier
/// than the controller believes. The walk survives on both plants and settles near the command;
/// with an identical plant the result is the unperturbed walk, bit for bit. (Measured once, not
/// asserted: 0.95 and 0.90 also walk on both plants; 1.10 walks on the reduced plant but the
/// full plant falls backward at θ = −0.19 — a first data point for the model-error study.)
#[test]
fn plant_and_controller_models_can_differ() {
    use pdac_sim::walk::walk_on_plant;
    let controller = Gorilla2::default();
    let mut heavy = Gorilla2::default();
    heavy.params.m_trunk *= 1.05;
    for kind in [PlantKind::Reduced, PlantKind::Full] {
        let same = walk_on_plant(
            &controller,
            Some(&controller),
            kind,
            &Command::default(),
            &WalkOptions::default(),
            |_| {},
        )
        .unwrap();
        let plain = walk(
            &controller,
            kind,
            &Command::default(),
            &WalkOptions::default(),
        )
        .unwrap();
        assert_eq!(
            same.steps.last().map(|s| s.step_length),
            plain.steps.last().map(|s| s.step_length)
        );
        let w = walk_on_plant(
            &controller,
            Some(&heavy),
            kind,
            &Command::default(),
            &WalkOptions::default(),
            |_| {},
        )
        .unwrap();
        assert!(w.fell.is_none(), "{kind:?}: {:?}", w.fell);
        let last = w.steps.last().unwrap();
        eprintln!(
            "{kind:?} plant with a 5 % heavier trunk: steady {:.4} m, {:.4} s",
            last.step_length, last.period
        );
        assert!((last.step_length - 0.15).abs() < 0.2 * 0.15, "{last:?}");
        assert_ne!(
            Some(last.step_length),
            plain.steps.last().map(|s| s.step_length),
            "the plant's model is used"
        );
    }
}

/// The shipped walkers on both plants, 25 steps of the paper's command (0.7 s, 0.15 m): the
/// last 10 steps within 10 % of the step length and 5 % of the period (`walk::assess`), and the
/// reference robot with the computed-torque servo within 1 % of both, with less torque than the
/// velocity servos need.
#[test]
fn shipped_walkers_reach_the_command_on_both_plants() {
    use pdac_sim::plant::full::Servo;
    use pdac_sim::plant::reduced::ImpactGain;
    use pdac_sim::walk::assess;
    let cmd = Command::default();
    let designed = WalkOptions {
        design_gamma: true,
        ..WalkOptions::default()
    };
    let mut ct = designed;
    ct.full.servo = Servo::ComputedTorque;
    let gorilla = Gorilla2::default();
    for (kind, opts) in [(PlantKind::Reduced, designed), (PlantKind::Full, designed)] {
        let w = walk(&gorilla, kind, &cmd, &opts).unwrap();
        assert!(assess(&w, &opts).reached, "gorilla2 {kind:?}");
    }
    let w = walk(&gorilla, PlantKind::Full, &cmd, &ct).unwrap();
    let a = assess(&w, &ct);
    assert!(
        a.reached && a.step_length_error < 0.01 && a.period_error < 0.01,
        "{a:?}"
    );
    let velocity = assess(
        &walk(&gorilla, PlantKind::Full, &cmd, &designed).unwrap(),
        &designed,
    );
    assert!(a.peak_torque < velocity.peak_torque, "{a:?} {velocity:?}");

    // The compass gait down the designed slope: its energy comes from the slope alone, so it
    // starts on the gait, and the stabiliser predicts the impact with the exact gain.
    let compass = pdac_generated::compass::Robot::default();
    let mut opts = designed;
    opts.start_on_gait = true;
    let w = walk(&compass, PlantKind::Reduced, &cmd, &opts).unwrap();
    assert!(assess(&w, &opts).reached);
    assert!(w.design.gamma < 0.0, "downhill: beta = {}", w.design.gamma);
    opts.full.servo = Servo::ComputedTorque;
    opts.gain = ImpactGain::Exact;
    let w = walk(&compass, PlantKind::Full, &cmd, &opts).unwrap();
    let a = assess(&w, &opts);
    assert!(a.reached && !a.saturated, "{a:?}");
}

/// The contact diagnostics of a designed gait, against the geometry: the
/// reference robot's mirrored legs put the swing foot on level ground at every θ, and its
/// relabelling maps the interlock onto itself (θ₁⁺ = θ₁ − θ₂, θ₂⁺ = −θ₂: q⁺ = f(−θ)); the
/// rigid impact's velocities are not on the interlock (the servos correct them), and the part
/// across it is the velocity of the old stance leg the impact leaves.
#[test]
fn contact_fit_of_the_reference_gait() {
    let (robot, d) = design(&Gorilla2::default(), &Command::default(), true).expect("design");
    let fit = pdac_sim::walk::contact_fit(&robot, &d).expect("defined");
    assert!(fit.swing_height.abs() < 1e-12, "{fit:?}");
    assert!(fit.position_offset < 1e-12, "{fit:?}");
    assert!(
        fit.velocity_offset > 0.1 && fit.velocity_offset < 1.0,
        "{fit:?}"
    );
    // The same across, by hand: the relabelled velocities minus their projection on f′(θ⁺).
    let phase = robot.phase();
    let q = phase.q(d.theta_hat);
    let td = phase.f(d.theta_hat, d.c_desired).unwrap();
    let qd = phase.dq_dtheta(d.theta_hat).map(|x| x * td);
    let imp = robot.rigid_impact(&q, &qd).unwrap();
    let f = phase.dq_dtheta(robot.theta_of_q(&imp.q_relabelled));
    let v = imp.qd_relabelled;
    let k = (f[0] * v[0] + f[1] * v[1] + f[2] * v[2]) / (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    let across: f64 = (0..3)
        .map(|i| (v[i] - k * f[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let size: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((fit.velocity_offset - across / size).abs() < 1e-12);
}

/// The full plant with a contact signal `delay` s late (negative: early), 3 steps.
fn walk_with_delay(delay: f64, dt: f64) -> (usize, Option<FallReason>) {
    use pdac_sim::walk::walk_on_plant;
    let robot = pdac_generated::gorilla2_sagittal::Robot::default();
    let mut opts = WalkOptions {
        record_every: 1 << 40,
        ..WalkOptions::default()
    };
    opts.full.dt = dt;
    opts.full.sensing.contact_delay = delay;
    let cmd = Command {
        steps: 3,
        ..Command::default()
    };
    let w = walk_on_plant(&robot, None, PlantKind::Full, &cmd, &opts, |_| {}).unwrap();
    (w.steps.len(), w.fell)
}

/// A contact signal 10⁵ s early (`study sensing --scale 1e7`) asked for a history of 10⁵ s
/// of states (28 GB, an abort); now at most `HISTORY_STATES` of the step are kept. One 10⁵ s
/// late would integrate 10⁵ s; it ends at `max_step_time` at the latest (a stall).
#[test]
fn no_contact_delay_needs_unbounded_memory_or_time() {
    let (steps, fell) = walk_with_delay(-1e5, 2e-4);
    assert!(
        steps == 3 || fell.is_some(),
        "early: {steps} steps, {fell:?}"
    );
    // (Here the robot overruns its range first: a typed fall either way.)
    let (_, fell) = walk_with_delay(1e5, 2e-4);
    assert!(fell.is_some(), "late: {fell:?}");
    // Early by more than HISTORY_STATES integration steps (10⁴ at dt = 1 µs): the states
    // are kept every third step, and the walk is the one kept at every step (10³ at
    // dt = 10 µs) to the integration's accuracy (at these fine steps it flies off at the
    // same θ, the flight watch's second differences being what they are).
    let (coarse, fine) = (walk_with_delay(-0.01, 1e-5), walk_with_delay(-0.01, 1e-6));
    assert_eq!(coarse.0, fine.0);
    let theta = |f: Option<FallReason>| match f {
        Some(FallReason::Flight { theta }) => theta,
        None => 0.0,
        other => panic!("{other:?}"),
    };
    assert!(
        (theta(coarse.1) - theta(fine.1)).abs() < 1e-4,
        "{coarse:?} {fine:?}"
    );
    let infinite = walk_with_delay(f64::NEG_INFINITY, 2e-4);
    assert!(infinite.0 == 3 || infinite.1.is_some());
}

/// No value of a parameter makes the gait design run without end: a gravity that points up
/// (the pendulum hangs: θ* at an end of every step), one of 10³⁰⁰ (D about 10³⁰⁰), one of
/// 10⁻³⁰⁰, and none, each end in bounded time (the evaluation budgets of Eq. 44 and of the
/// design), with an error or finite numbers.
#[test]
fn no_gravity_makes_the_design_hang() {
    for g in [-9.81, 1e300, -1e300, 1e-300, 0.0] {
        let mut robot = pdac_generated::gorilla2_sagittal::Robot::default();
        robot.set_parameter("g", g).unwrap();
        let r = design_with(&robot, &Command::default(), true, None, ImpactGain::Paper);
        if let Ok((_, d)) = r {
            assert!(
                d.c_desired.is_finite() && d.gamma.is_finite(),
                "g = {g}: {d:?}"
            );
        }
    }
}

/// A parameter whose value makes the robot's numbers overflow (a trunk of 10³⁰⁰ kg: the
/// centre of mass on the tapes is not finite, and with it every point the tape computes) is
/// refused with a sentence, not "the longest step there is NaN m".
#[test]
fn an_overflowing_parameter_is_named_not_printed_as_nan() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/sagittal.toml");
    let compiled = pdac_codegen::compile::compile_file(&path).unwrap();
    let mut robot = pdac_sim::tape::TapeWalker::<3>::new(&compiled).unwrap();
    robot.set_parameter("m_trunk", 1e300).unwrap();
    let e = design_with(&robot, &Command::default(), false, None, ImpactGain::Paper)
        .unwrap_err()
        .to_string();
    assert!(!e.contains("NaN") && !e.contains("inf"), "{e}");
    assert!(e.contains("no finite position"), "{e}");
}
