//! The 3-D walk of the reference robot (paper Secs. 3.2-3.3, 4.2): sagittal and lateral PDAC
//! coupled through the foot width, on the reduced and the full plants.

use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Gorilla2;
use pdac_sim::plant::FallReason;
use pdac_sim::walk::{Command, PlantKind};
use pdac_sim::walk3d::{Walk3d, Walk3dOptions, walk3d};

fn walk(kind: PlantKind, opts: &Walk3dOptions) -> Walk3d<3> {
    walk3d(
        &Gorilla2::default(),
        &Lateral::default(),
        kind,
        &Command::default(),
        opts,
        |_| {},
    )
    .unwrap()
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

/// The acceptance: 25 steps without falling on both plants, the steady step length
/// within 10 % of 0.15 m and the period within 5 % of 0.7 s, with the velocity reported.
#[test]
fn walks_25_steps_in_3d_on_both_plants() {
    for kind in [PlantKind::Reduced, PlantKind::Full] {
        let w = walk(kind, &Walk3dOptions::default());
        assert!(w.fell.is_none(), "{kind:?}: {:?}", w.fell);
        assert_eq!(w.steps.len(), 25);
        let last = &w.steps[15..];
        let len = mean(last.iter().map(|s| s.sagittal.step_length));
        let t = mean(last.iter().map(|s| s.sagittal.period));
        let v = mean(last.iter().map(|s| s.sagittal.velocity));
        assert!((len - 0.15).abs() < 0.015, "{kind:?}: step length {len}");
        assert!((t - 0.7).abs() < 0.035, "{kind:?}: period {t}");
        assert!(
            (v - len / t).abs() < 1e-3 && v > 0.2,
            "{kind:?}: velocity {v}"
        );
        for s in &w.steps {
            assert!(
                s.foot_width > 0.13 && s.foot_width < 0.19,
                "{kind:?}: {s:?}"
            );
            assert!(s.coupling_failed.is_none(), "{kind:?}: {s:?}");
        }
        // The frames of the animation cover the walk.
        let t_end = w.steps.last().unwrap().sagittal.time;
        assert!(w.frames.len() as f64 >= 24.0 * t_end, "{}", w.frames.len());
    }
}

/// The coupling: the lateral pendulum reaches its planned contact angle when the sagittal
/// contact comes, within 1 % of the period, from the step after the first contact on — through
/// the start's ramp, where the sagittal period ranges from 0.54 to 0.79 s.
#[test]
fn lateral_period_follows_the_sagittal_one() {
    for kind in [PlantKind::Reduced, PlantKind::Full] {
        let w = walk(kind, &Walk3dOptions::default());
        let periods: Vec<f64> = w.steps.iter().map(|s| s.sagittal.period).collect();
        let spread = periods.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - periods.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(spread > 0.2, "the ramp changes the period: {spread}");
        for s in &w.steps[1..] {
            let rel = (s.lateral_period - s.sagittal.period).abs() / s.sagittal.period;
            assert!(
                rel < 0.01,
                "{kind:?} step {}: {rel:.4} {s:?}",
                s.sagittal.step
            );
        }
        // The opening is what does it: it moves while the period changes.
        let eps_max = w.steps[..8].iter().map(|s| s.eps.abs()).fold(0.0, f64::max);
        assert!(eps_max > 1e-3, "{kind:?}: {eps_max}");
    }
}

/// On the reduced plant the coupling's prediction (Eq. 76 by quadrature) is the simulated
/// lateral period (RK4 in time) of the next step, and the sagittal prediction (Eq. 49) the
/// simulated sagittal period.
#[test]
fn reduced_plant_meets_the_predictions() {
    let w = walk(PlantKind::Reduced, &Walk3dOptions::default());
    for pair in w.steps.windows(2) {
        let (s, next) = (&pair[0], &pair[1]);
        assert!(
            (s.next_lateral_period - next.lateral_period).abs() < 1e-9,
            "{s:?} {next:?}"
        );
        assert!((s.next_sagittal_period - next.sagittal.period).abs() < 1e-9);
        // The phase B that began at the contact rests where Eq. (75) said.
        assert!((next.phi0 + s.phi3_planned).abs() < 1e-4, "{s:?} {next:?}");
    }
}

/// The periodic rocking: in the steady state no coupling is needed (ε → 0 on the reduced
/// plant), the amplitude is equal step after step, and the lateral period is Tᵈ within 1 %.
#[test]
fn steady_rocking_has_equal_amplitude_and_the_desired_period() {
    let w = walk(PlantKind::Reduced, &Walk3dOptions::default());
    let phi0_d = w.lateral_design.phi0_d;
    for s in &w.steps[12..] {
        assert!(s.eps.abs() < 1e-5, "{s:?}");
        assert!((s.phi0 - phi0_d).abs() < 1e-4, "{} vs {phi0_d}", s.phi0);
        assert!((s.lateral_period - 0.7).abs() < 0.007, "{s:?}");
    }
    let amps: Vec<f64> = w.steps[12..].iter().map(|s| s.phi0).collect();
    let spread = amps.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - amps.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread < 1e-5, "{amps:?}");
    // On the full plant it settles too, with a small constant opening for the servo lag.
    let w = walk(PlantKind::Full, &Walk3dOptions::default());
    let amps: Vec<f64> = w.steps[15..].iter().map(|s| s.phi0).collect();
    let spread = amps.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - amps.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread < 1e-4, "{amps:?}");
}

/// Without the foot-width adjustment the start's short first step desynchronises the planes and
/// the lateral pendulum goes over the new foot at the first contact: the coupling is needed.
#[test]
fn without_coupling_the_start_falls_sideways() {
    for kind in [PlantKind::Reduced, PlantKind::Full] {
        let opts = Walk3dOptions {
            coupling: false,
            ..Walk3dOptions::default()
        };
        let w = walk(kind, &opts);
        assert!(
            matches!(
                w.fell,
                Some(FallReason::LateralController(_) | FallReason::LateralFell { .. })
            ),
            "{kind:?}: {:?}",
            w.fell
        );
        assert!(w.steps.len() < 5);
    }
}

/// The paper's approximations of the lateral controller (Eq. 69 for Δl, Eq. 71 for φ₀ᵈ) walk
/// as well as the exact solves.
#[test]
fn paper_approximations_walk_too() {
    for kind in [PlantKind::Reduced, PlantKind::Full] {
        let opts = Walk3dOptions {
            exact_dl: false,
            exact_amplitude: false,
            ..Walk3dOptions::default()
        };
        let w = walk(kind, &opts);
        assert!(w.fell.is_none(), "{kind:?}: {:?}", w.fell);
        let exact = walk(kind, &Walk3dOptions::default());
        let (a, b) = (&w.steps[24], &exact.steps[24]);
        assert!((a.sagittal.step_length - b.sagittal.step_length).abs() < 1e-3);
        assert!((w.lateral_design.phi0_d - exact.lateral_design.phi0_d).abs() < 1e-4);
    }
}

/// `pdac walk --robot robots/gorilla2 --json`: the sagittal walk's keys plus the lateral ones.
#[test]
fn cli_json_has_the_sagittal_and_the_lateral_keys() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pdac"))
        .args([
            "walk",
            "--robot",
            "robots/gorilla2",
            "--plant",
            "reduced",
            "--steps",
            "8",
        ])
        .arg("--json")
        .current_dir(&root)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["fell"], false);
    assert_eq!(v["steps"].as_array().unwrap().len(), 8);
    for key in [
        "step",
        "step_length",
        "period",
        "c_before",
        "c_after",
        "velocity",
        "foot_width",
        "eps",
        "sagittal_period",
        "lateral_period",
        "c_s",
        "c_l",
    ] {
        assert!(v["steps"][0].get(key).is_some(), "{key}");
    }
    for key in ["phi0_d", "period", "dl", "start_phi0", "foot_width"] {
        assert!(v["lateral_design"].get(key).is_some(), "{key}");
    }
    // A bad foot width is refused with a message and exit code 2.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pdac"))
        .args(["walk", "--robot", "robots/gorilla2", "--foot-width", "-1"])
        .current_dir(&root)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--foot-width"));
}
