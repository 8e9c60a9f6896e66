//! `pdac walk --plant spatial` as a user runs it: the whole robot in 3-D from the robot folder's
//! `spatial.toml`. Its JSON has the keys of the full plant's walk and the contact's; `--out`
//! writes its CSVs and figures; a folder without `spatial.toml` is refused with a message.
//! (A debug spatial step takes seconds: the walks here are short.)

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::{Command, Output};

fn pdac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pdac"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("pdac runs")
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pdac-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn step_keys(v: &serde_json::Value) -> BTreeSet<String> {
    v["steps"][0]
        .as_object()
        .expect("a step")
        .keys()
        .cloned()
        .collect()
}

#[test]
fn spatial_walk_prints_the_full_plants_keys_and_writes_its_files() {
    let dir = temp("spatial-out");
    let d = dir.display().to_string();
    let spatial = json(&pdac(&[
        "walk",
        "--robot",
        "robots/gorilla2",
        "--plant",
        "spatial",
        "--steps",
        "2",
        "--json",
        "--out",
        &d,
    ]));
    let full = json(&pdac(&[
        "walk",
        "--robot",
        "robots/gorilla2",
        "--plant",
        "full",
        "--steps",
        "1",
        "--json",
    ]));
    let (have, want) = (step_keys(&spatial), step_keys(&full));
    let missing: Vec<_> = want.difference(&have).collect();
    assert!(
        missing.is_empty(),
        "keys of --plant full missing: {missing:?}"
    );
    for k in [
        "min_normal",
        "max_friction",
        "max_yaw_moment",
        "yaw_impulse",
        "min_clearance",
        "foot_width",
        "lateral_period",
    ] {
        assert!(have.contains(k), "no per-step key {k}: {have:?}");
    }
    let top: BTreeSet<_> = spatial.as_object().expect("object").keys().collect();
    for k in full.as_object().expect("object").keys() {
        if !["lateral_design"].contains(&k.as_str()) {
            assert!(top.contains(k), "no key {k} of --plant full: {top:?}");
        }
    }
    assert_eq!(spatial["plant"], "spatial");
    assert!(spatial["placements"].is_array());
    let steps = spatial["steps"].as_array().expect("steps");
    assert_eq!(steps.len(), 2, "{spatial}");
    assert_eq!(spatial["fell"], false, "{spatial}");
    for s in steps {
        let l = s["step_length"].as_f64().expect("a step length");
        assert!(l.is_finite() && l > 0.0, "{s}");
        let n = s["min_normal"].as_f64().expect("a normal force");
        assert!(n > 0.0, "{s}");
    }
    for f in [
        "steps.csv",
        "sagittal.csv",
        "spatial.csv",
        "fig13.svg",
        "fig13.png",
        "fig14.svg",
        "fig14.png",
        "walk.svg",
    ] {
        let bytes = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(bytes.len() > 100, "{f} is {} bytes", bytes.len());
        let text = String::from_utf8_lossy(&bytes);
        if f.ends_with(".svg") {
            assert!(text.contains("<svg") && text.contains("</svg>"), "{f}");
        }
        if f.ends_with(".csv") {
            assert!(text.lines().count() > 2, "{f}: {text}");
        }
    }
    let csv = std::fs::read_to_string(dir.join("spatial.csv")).expect("spatial.csv");
    assert!(
        csv.starts_with("t,step,q_stance_ankle_roll"),
        "{}",
        &csv[..80]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_folder_without_spatial_toml_is_refused() {
    let dir = temp("no-spatial");
    std::fs::create_dir_all(&dir).expect("a folder");
    for f in [
        "sagittal.toml",
        "sagittal.urdf",
        "lateral.toml",
        "lateral.urdf",
    ] {
        let from = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2");
        std::fs::copy(from.join(f), dir.join(f)).expect("copied");
    }
    let d = dir.display().to_string();
    for robot in [d.as_str(), "robots/gorilla2/sagittal.toml"] {
        let out = pdac(&[
            "walk", "--robot", robot, "--plant", "spatial", "--steps", "3", "--json",
        ]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(out.stdout.is_empty());
        assert!(
            err.starts_with("error: ") && err.contains("spatial.toml"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The planar walks' servo and foot-width flags are refused with another value than their
/// default, since the spatial walk would ignore them; their defaults pass.
#[test]
fn flags_the_spatial_walk_does_not_read_are_refused() {
    let walk = |flags: &[&str]| {
        let mut args = vec![
            "walk",
            "--robot",
            "robots/gorilla2",
            "--plant",
            "spatial",
            "--steps",
            "1",
        ];
        args.extend_from_slice(flags);
        pdac(&args)
    };
    for flags in [
        &["--kv", "300"][..],
        &["--servo", "velocity"],
        &["--foot-width", "0.2"],
        &["--torque-limit", "100", "--continuous-constant"],
    ] {
        let out = walk(flags);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{flags:?}: {err}");
        assert!(
            err.contains(flags[0]) && err.contains("does not read"),
            "{err}"
        );
    }
    let out = walk(&["--foot-width", "0.16"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A robot folder that is not the compiled-in one walks on tapes, its lateral robot given the
/// spatial robot's CIPM through the parameters its URDF names: a copy of the reference robot
/// (its specs changed by a comment) walks as the reference robot does.
#[test]
fn a_robot_folder_on_tapes_walks_as_the_compiled_in_one() {
    let dir = temp("spatial-tapes");
    std::fs::create_dir_all(&dir).expect("a folder");
    let from = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2");
    for f in std::fs::read_dir(&from).expect("robots/gorilla2") {
        let f = f.expect("a file").path();
        if f.is_file() {
            let to = dir.join(f.file_name().expect("a name"));
            std::fs::copy(&f, &to).expect("copied");
            if to.ends_with("sagittal.toml") || to.ends_with("lateral.toml") {
                let text = std::fs::read_to_string(&to).expect("a spec") + "# a copy\n";
                std::fs::write(&to, text).expect("written");
            }
        }
    }
    let d = dir.display().to_string();
    let walk = |robot: &str| {
        json(&pdac(&[
            "walk", "--robot", robot, "--plant", "spatial", "--steps", "1", "--json",
        ]))
    };
    let (tapes, builtin) = (walk(&d), walk("robots/gorilla2"));
    assert_eq!(
        tapes["robot"],
        format!("pdac-spatial-tapes-{}", std::process::id())
    );
    for k in [
        "step_length",
        "period",
        "c_after",
        "foot_width",
        "min_normal",
    ] {
        let (a, b) = (
            tapes["steps"][0][k].as_f64().expect("a number"),
            builtin["steps"][0][k].as_f64().expect("a number"),
        );
        assert!((a - b).abs() <= 1e-6 * b.abs().max(1.0), "{k}: {a} vs {b}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The CIPM's parameters are named from the lateral robot's URDF: its one massive link's mass
/// and inertia about the axis of φ, and l0; a tape robot takes them by name.
#[test]
fn the_cipm_is_set_through_the_lateral_robots_parameters() {
    use pdac_runtime::LateralWalker;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2");
    let tree = pdac_codegen::load_urdf(&root.join("lateral.urdf")).expect("the lateral URDF");
    let cipm = pdac_sim::separation::LateralView {
        l0: 0.7,
        rest: 0.1,
        inertia: 1.5,
    };
    let sets = pdac_sim::walk_spatial::cipm_settings(&tree, &cipm, 30.0).expect("a CIPM");
    assert_eq!(
        sets,
        [
            ("m_body".to_string(), 30.0),
            ("Ixx_body".to_string(), 1.5),
            ("l0".to_string(), 0.7)
        ]
    );
    let compiled = pdac_codegen::compile::compile_file(&root.join("lateral.toml")).expect("spec");
    let mut lateral = pdac_sim::tape_lateral::TapeLateral::new(&compiled).expect("a CIPM robot");
    for (name, value) in &sets {
        lateral.set_parameter(name, *value).expect("a parameter");
    }
    assert_eq!(lateral.nominal_length(), 0.7);
    assert!(lateral.set_parameter("no_such", 1.0).is_err());
    assert!(lateral.set_parameter("l0", f64::NAN).is_err());
    // A tree with two massive links is not in the CIPM form.
    let sagittal = pdac_codegen::load_urdf(&root.join("sagittal.urdf")).expect("a URDF");
    assert!(pdac_sim::walk_spatial::cipm_settings(&sagittal, &cipm, 30.0).is_err());
}
