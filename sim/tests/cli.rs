//! The `pdac` binary as a user runs it: the fixed `pdac eval --json` interface against
//! Pinocchio's golden values, and its errors (stderr, exit code 2).

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn pdac(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pdac"))
        .args(args)
        // From the workspace root, where the README's commands run.
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("pdac runs")
}

fn join(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:e}"))
        .collect::<Vec<_>>()
        .join(",")
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

#[test]
fn eval_json_matches_pinocchio() {
    let urdf = root().join("tests/data/golden/chain6.urdf");
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("tests/data/golden/chain6.json")).unwrap(),
    )
    .unwrap();
    let s = &golden["states"][3];
    let (q, v) = (floats(&s["q"]), floats(&s["v"]));
    let out = pdac(&[
        "eval",
        "--urdf",
        urdf.to_str().unwrap(),
        "--q",
        &join(&q),
        "--qd",
        &join(&v),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let keys: Vec<&str> = got
        .as_object()
        .unwrap()
        .keys()
        .map(|k| k.as_str())
        .collect();
    assert_eq!(keys, ["joints", "M", "G", "C"]);
    assert_eq!(got["joints"], golden["joint_names"]);
    let (g, nle) = (floats(&s["g"]), floats(&s["nle"]));
    for i in 0..6 {
        let m = floats(&got["M"][i]);
        let want = floats(&s["M"][i]);
        for j in 0..6 {
            assert!((m[j] - want[j]).abs() < 1e-9 * want[j].abs().max(1.0));
        }
        let (gi, ci) = (floats(&got["G"])[i], floats(&got["C"])[i]);
        assert!((gi + g[i]).abs() < 1e-9 * g[i].abs().max(1.0));
        assert!((ci - (nle[i] - g[i])).abs() < 1e-9 * nle[i].abs().max(1.0));
    }
}

#[test]
fn eval_without_qd_has_zero_coriolis() {
    let urdf = root().join("robots/gorilla2/sagittal.urdf");
    let out = pdac(&[
        "eval",
        "--urdf",
        urdf.to_str().unwrap(),
        "--q",
        "0.1,-0.2,0.3",
        "--json",
    ]);
    assert!(out.status.success());
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(floats(&got["C"]), vec![0.0; 3]);
    assert_eq!(
        got["joints"],
        serde_json::json!(["ankle", "hip_swing", "hip_trunk"])
    );
}

fn assert_refused(args: &[&str], needle: &str) {
    let out = pdac(args);
    assert_eq!(out.status.code(), Some(2), "exit code for {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "stderr {err:?} lacks {needle:?}");
    assert!(out.stdout.is_empty(), "nothing on stdout on error");
}

#[test]
fn eval_errors_exit_2_with_a_message() {
    let urdf = root().join("robots/gorilla2/sagittal.urdf");
    let u = urdf.to_str().unwrap();
    assert_refused(
        &["eval", "--urdf", u, "--q", "0.1,0.2", "--json"],
        "expected 3 values",
    );
    assert_refused(
        &["eval", "--urdf", u, "--q", "0.1,x,0.2"],
        "entry 2 ('x') is not a number",
    );
    assert_refused(
        &["eval", "--urdf", u, "--q", "0,0,0", "--qd", "1,inf,0"],
        "not finite",
    );
    assert_refused(
        &["eval", "--urdf", "/no/such.urdf", "--q", "0"],
        "/no/such.urdf",
    );
    let dir = std::env::temp_dir().join(format!("pdac-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(
        &bad,
        "<robot name='r'><link name='a'/><link name='b'/></robot>",
    )
    .unwrap();
    assert_refused(
        &["eval", "--urdf", bad.to_str().unwrap(), "--q", "0"],
        "several root links",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn derive_prints_the_paper_terms() {
    let urdf = root().join("robots/gorilla2/sagittal.urdf");
    let out = pdac(&["derive", "--urdf", urdf.to_str().unwrap()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("M[hip_swing,hip_trunk] = 0"), "{text}");
    assert!(
        text.contains("cos(pitch_hip_trunk - q_hip_trunk)"),
        "{text}"
    );
}

#[test]
fn design_reproduces_the_reference_lean() {
    // reference-params.json: gamma = 0.013181 is the lean that makes (0.7 s, 0.15 m) periodic.
    let out = pdac(&[
        "design",
        "--robot",
        "robots/gorilla2/sagittal.toml",
        "--period",
        "0.7",
        "--step-length",
        "0.15",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let got: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let gamma = got["gamma"].as_f64().unwrap();
    assert!((gamma - 0.013181).abs() < 1e-5, "{gamma}");
    for key in ["c_desired", "theta_hat", "gain", "period", "step_length"] {
        assert!(got[key].is_number(), "{key} missing");
    }
    assert_refused(
        &[
            "design",
            "--robot",
            "robots/gorilla2/lateral.toml",
            "--period",
            "0.7",
            "--step-length",
            "0.15",
        ],
        "cannot walk: the spec has 2 phases",
    );
    assert_refused(
        &[
            "design",
            "--robot",
            "robots/gorilla2/sagittal.toml",
            "--period",
            "0.7",
            "--step-length",
            "2.5",
        ],
        "step-length",
    );
}

fn json_of(args: &[&str]) -> serde_json::Value {
    let out = pdac(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn design_solves_any_specs_named_parameter() {
    // The compass's [gait] solves the slope; the kneeless walker of the build.rs example runs
    // on tapes (it is not compiled into pdac).
    for (spec, free) in [
        ("robots/compass/compass.toml", "beta"),
        ("examples/build-rs-walker/robot/walker.toml", "beta"),
    ] {
        let got = json_of(&[
            "design",
            "--robot",
            spec,
            "--period",
            "0.7",
            "--step-length",
            "0.15",
            "--json",
        ]);
        assert_eq!(got["free"], free, "{spec}");
        let beta = got["gamma"].as_f64().unwrap();
        assert!(beta < 0.0 && beta > -0.2, "{spec}: downhill, got {beta}");
    }
    // No value of the spread gives the kneeless walker a gait on level ground: the error says
    // what was searched and what is feasible.
    assert_refused(
        &[
            "design",
            "--robot",
            "examples/build-rs-walker/robot/walker.toml",
            "--period",
            "0.7",
            "--step-length",
            "0.15",
            "--free",
            "spread",
            "--free-range",
            "0,0.3",
        ],
        "no value of 'spread' in [0, 0.3] makes the command a periodic gait",
    );
    assert_refused(
        &[
            "design",
            "--robot",
            "robots/compass/compass.toml",
            "--period",
            "0.7",
            "--step-length",
            "0.15",
            "--free",
            "m_hips",
        ],
        "'m_hips' is not a parameter of 'compass' (its parameters: ",
    );
}

/// A spec is recognised by its content: the reference robot's files with a heavier trunk,
/// saved under the same path names, are a different robot (compiled now, on tapes), and
/// `--set` changes any parameter by name.
#[test]
fn walk_recognises_a_spec_by_content_and_sets_parameters_by_name() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = std::env::temp_dir().join(format!("pdac-cli-content-{}", std::process::id()));
    let sub = dir.join("robots/gorilla2");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::copy(
        root.join("robots/gorilla2/sagittal.toml"),
        sub.join("sagittal.toml"),
    )
    .unwrap();
    let urdf = std::fs::read_to_string(root.join("robots/gorilla2/sagittal.urdf")).unwrap();
    assert!(urdf.contains("<mass value=\"14.0\"/>"), "the trunk's mass");
    let heavier = urdf.replace("<mass value=\"14.0\"/>", "<mass value=\"16.0\"/>");
    std::fs::write(sub.join("sagittal.urdf"), heavier).unwrap();
    let args = |spec: &str| -> Vec<String> {
        [
            "design",
            "--robot",
            spec,
            "--period",
            "0.7",
            "--step-length",
            "0.15",
            "--json",
        ]
        .map(String::from)
        .to_vec()
    };
    let copy = sub.join("sagittal.toml").display().to_string();
    let a = json_of(
        &args("robots/gorilla2/sagittal.toml")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    let b = json_of(&args(&copy).iter().map(String::as_str).collect::<Vec<_>>());
    assert!((a["gamma"].as_f64().unwrap() - 0.013181).abs() < 1e-5);
    assert!(
        (a["gamma"].as_f64().unwrap() - b["gamma"].as_f64().unwrap()).abs() > 1e-4,
        "a heavier trunk needs another lean: {} vs {}",
        a["gamma"],
        b["gamma"]
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // --set on a compiled-in robot, and its refusal of an unknown name.
    let w = json_of(&[
        "walk",
        "--robot",
        "robots/gorilla2/sagittal.toml",
        "--steps",
        "3",
        "--set",
        "pitch_hip_trunk=0.02",
        "--json",
    ]);
    assert!((w["design"]["gamma"].as_f64().unwrap() - 0.02).abs() < 1e-15);
    assert_refused(
        &[
            "walk",
            "--robot",
            "robots/compass/compass.toml",
            "--set",
            "nope=1",
        ],
        "'nope' is not a parameter of the model",
    );
}

#[test]
fn walk_reports_whether_the_command_was_reached_with_both_servos() {
    for servo in ["velocity", "computed-torque"] {
        let w = json_of(&[
            "walk",
            "--robot",
            "robots/gorilla2/sagittal.toml",
            "--plant",
            "full",
            "--steps",
            "25",
            "--servo",
            servo,
            "--json",
        ]);
        assert_eq!(w["options"]["full"]["servo"], servo);
        let a = &w["assessment"];
        assert_eq!(a["reached"], true, "{servo}: {a}");
        assert!(a["peak_torque"].as_f64().unwrap() < a["torque_limit"].as_f64().unwrap());
        assert!(a["hints"].as_array().unwrap().is_empty());
    }
    // A walk too short to judge says so.
    let w = json_of(&[
        "walk",
        "--robot",
        "robots/compass/compass.toml",
        "--steps",
        "3",
        "--json",
    ]);
    assert_eq!(w["assessment"]["reached"], false);
    assert!(
        w["assessment"]["hints"][0]
            .as_str()
            .unwrap()
            .contains("too short")
    );
}

/// A robot with no moving joints (an object) is an empty model, not a refused command line.
#[test]
fn eval_of_an_object_prints_an_empty_model() {
    let dir = std::env::temp_dir().join(format!("pdac-cli-object-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("box.urdf");
    std::fs::write(
        &urdf,
        r#"<?xml version="1.0"?>
<robot name="box"><link name="base"><inertial><origin xyz="0 0 0"/><mass value="1"/>
<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link></robot>"#,
    )
    .unwrap();
    let path = urdf.display().to_string();
    for args in [
        vec!["eval", "--urdf", &path, "--json"],
        vec!["eval", "--urdf", &path, "--q", "", "--json"],
    ] {
        let got = json_of(&args);
        assert_eq!(
            got,
            serde_json::json!({"joints": [], "M": [], "G": [], "C": []})
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `pdac walk --robot FOLDER` walks any folder of two plane models in 3-D: a copy of the
/// reference robot's that is not byte for byte the shipped one runs on tapes, with the same
/// JSON as the emitted pair.
#[test]
fn a_folder_of_two_plane_models_walks_in_3d_on_tapes() {
    let dir = std::env::temp_dir().join(format!("pdac-cli-pair-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let g = root().join("robots/gorilla2");
    for f in ["sagittal.urdf", "lateral.urdf", "lateral.toml"] {
        std::fs::copy(g.join(f), dir.join(f)).unwrap();
    }
    let sag = std::fs::read_to_string(g.join("sagittal.toml")).unwrap();
    std::fs::write(dir.join("sagittal.toml"), format!("# a copy\n{sag}")).unwrap();
    let run = |robot: &str| {
        let out = pdac(&[
            "walk", "--robot", robot, "--plant", "reduced", "--steps", "8", "--json",
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let tapes = run(&dir.to_string_lossy());
    let emitted = run(&g.to_string_lossy());
    assert_eq!(tapes["lateral_robot"], "gorilla2_lateral");
    assert_eq!(tapes["fell"], false);
    let (a, b) = (
        tapes["steps"].as_array().unwrap(),
        emitted["steps"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 8);
    for (x, y) in a.iter().zip(b) {
        for key in ["step_length", "period", "foot_width"] {
            let (u, v) = (x[key].as_f64().unwrap(), y[key].as_f64().unwrap());
            assert!((u - v).abs() <= 1e-5 * (1.0 + v.abs()), "{key}: {u} vs {v}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--inertia strict|as-given|balance` on `eval` and `derive`, over a URDF whose link breaks the
/// triangle inequality (as CAD exports do), and warnings on stderr, never on stdout; a spec
/// whose URDF has inverted limits is refused where the limits are used (the range check),
/// while `eval --urdf` of the same URDF only warns.
#[test]
fn inertia_policies_and_warnings_of_the_command_line() {
    let dir = std::env::temp_dir().join(format!("pdac-cli-inertia-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/compass/compass.urdf"),
    )
    .unwrap();
    // The hip mass gets a tensor with 1 + 1 < 3; a visual with a bad mesh scale.
    let cad = text.replacen(
        r#"<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="swing_leg">"#,
        r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03"/>
    </inertial>
    <visual><geometry><mesh filename="hip.stl" scale="1 1 1 1"/></geometry></visual>
  </link>
  <link name="swing_leg">"#,
        1,
    );
    assert_ne!(cad, text);
    let urdf = dir.join("cad.urdf");
    std::fs::write(&urdf, &cad).unwrap();
    let path = urdf.display().to_string();
    let eval = |policy: Option<&str>| {
        let mut args = vec!["eval", "--urdf", &path, "--q", "0.1,0.3", "--json"];
        if let Some(p) = policy {
            args.extend(["--inertia", p]);
        }
        pdac(&args)
    };
    let strict = eval(None);
    let err = String::from_utf8_lossy(&strict.stderr);
    assert_eq!(strict.status.code(), Some(2), "{err}");
    assert!(
        err.contains("triangle inequality") && err.contains("as-given"),
        "{err}"
    );
    let m = |out: &std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
        v["M"][0][0].as_f64().unwrap()
    };
    let given = eval(Some("as-given"));
    let balanced = eval(Some("balance"));
    let warn = String::from_utf8_lossy(&given.stderr);
    assert!(
        warn.contains("cad.urdf: warning:") && warn.contains("evaluated as given"),
        "{warn}"
    );
    assert!(warn.contains("mesh scale=\"1 1 1 1\""), "{warn}");
    assert!(
        String::from_utf8_lossy(&balanced.stderr).contains("balanceinertia"),
        "{}",
        String::from_utf8_lossy(&balanced.stderr)
    );
    // The hip mass rides on the stance leg, turned by the ankle about y: M₁₁ changes by iyy.
    let (mg, mb) = (m(&given), m(&balanced));
    let plain = {
        let p = dir.join("plain.urdf");
        std::fs::write(&p, &text).unwrap();
        let ps = p.display().to_string();
        m(&pdac(&["eval", "--urdf", &ps, "--q", "0.1,0.3", "--json"]))
    };
    assert!(((mg - plain) - 0.01).abs() < 1e-12, "{mg} {plain}");
    assert!(((mb - plain) - 0.05 / 3.0).abs() < 1e-12, "{mb} {plain}");
    let derive = pdac(&["derive", "--urdf", &path, "--inertia", "balance"]);
    assert!(
        derive.status.success(),
        "{}",
        String::from_utf8_lossy(&derive.stderr)
    );
    assert!(String::from_utf8_lossy(&derive.stderr).contains("warning:"));

    // Inverted limits: eval warns, the spec's range check refuses.
    let inverted = text.replacen(
        r#"<limit lower="-1.5707963267948966" upper="1.5707963267948966""#,
        r#"<limit lower="1.5707963267948966" upper="-1.5707963267948966""#,
        1,
    );
    assert_ne!(inverted, text);
    std::fs::write(dir.join("compass.urdf"), &inverted).unwrap();
    let ip = dir.join("compass.urdf").display().to_string();
    let out = pdac(&["eval", "--urdf", &ip, "--q", "0.1,0.3", "--json"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("lower limit 1.5707963267948966 above"));
    std::fs::copy(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/compass/compass.toml"),
        dir.join("compass.toml"),
    )
    .unwrap();
    let spec = dir.join("compass.toml").display().to_string();
    let out = pdac(&["eval", "--robot", &spec, "--theta", "0.1", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("joint 'ankle' has lower limit")
            && err.contains("interlock is checked against"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A third round of hostile inputs, the parts of the model: a `--set` that gives a link a
/// negative mass or a tensor no rigid body has is refused, for a compiled-in robot (checked
/// against its URDF's links) as for a spec compiled now; gravity of any magnitude gives a
/// finite G (|g| was computed as √Σgᵢ², which overflowed at 1e155); a robot's name with a
/// terminal escape is refused at its place; `codegen` prints the output path escaped.
#[test]
fn physical_overrides_gravity_and_printable_names() {
    let dir = std::env::temp_dir().join(format!("pdac-cli-third-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    // A copy of the sagittal spec is compiled now; the shipped one is compiled in.
    let copy = dir.join("sagittal.toml");
    std::fs::write(
        &copy,
        std::fs::read_to_string(root.join("robots/gorilla2/sagittal.toml")).unwrap()
            + "\n# a copy\n",
    )
    .unwrap();
    std::fs::copy(
        root.join("robots/gorilla2/sagittal.urdf"),
        dir.join("sagittal.urdf"),
    )
    .unwrap();
    let copy = copy.display().to_string();
    for spec in ["robots/gorilla2/sagittal.toml", copy.as_str()] {
        for (set, needle) in [
            (
                "m_trunk=-1",
                "the mass of link 'trunk' must be non-negative",
            ),
            ("Iyy_trunk=-1", "link 'trunk' would have principal moments"),
            ("Ixx_trunk=2", "break the triangle inequality"),
        ] {
            let out = pdac(&["walk", "--robot", spec, "--steps", "3", "--set", set]);
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{spec} {set}: {err}");
            assert!(err.contains(needle), "{spec} {set}: {err}");
        }
        let out = pdac(&[
            "eval",
            "--robot",
            spec,
            "--theta",
            "0.1",
            "--set",
            "m_trunk=-1",
        ]);
        assert_eq!(out.status.code(), Some(2), "{spec}");
    }
    let compass = root
        .join("robots/compass/compass.urdf")
        .display()
        .to_string();
    for g in ["0,0,-1e155", "0,0,-1e-300"] {
        let v: serde_json::Value = serde_json::from_slice(
            &pdac(&[
                "eval",
                "--urdf",
                &compass,
                "--q",
                "0.1,0.2",
                "--gravity",
                g,
                "--json",
            ])
            .stdout,
        )
        .unwrap();
        let g0 = v["G"][0].as_f64().unwrap();
        let scale: f64 = g.rsplit(',').next().unwrap().parse::<f64>().unwrap().abs();
        assert!(
            g0 != 0.0 && (g0 / scale).is_finite() && (g0 / scale).abs() > 1.0,
            "{g}: {v}"
        );
    }
    let named = dir.join("named.toml");
    std::fs::write(
        &named,
        std::fs::read_to_string(root.join("robots/compass/compass.toml"))
            .unwrap()
            .replace("name = \"compass\"", "name = \"com\\u001b[2Jpass\"")
            .replace("urdf = \"compass.urdf\"", &format!("urdf = \"{compass}\"")),
    )
    .unwrap();
    let out = pdac(&["derive", "--robot", named.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("U+001B") && err.contains("names must be printable"),
        "{err}"
    );
    assert!(!err.contains('\u{1b}') && out.stdout.is_empty());
    let odd = dir.join("a\nb\u{1b}[2J.rs");
    let out = pdac(&[
        "codegen",
        "--robot",
        &root
            .join("robots/compass/compass.toml")
            .display()
            .to_string(),
        "-o",
        odd.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("\\u{1b}") && !err.contains('\u{1b}'), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `derive --urdf` of a 16-joint chain printed equations of millions of operations (minutes);
/// an entry too long to read is shown by its operation counts.
#[test]
fn derive_of_a_long_chain_is_bounded() {
    let mut s = String::from("<robot name=\"chain16\"><link name=\"l0\"/>\n");
    for k in 1..=16 {
        let axis = ["1 0 0", "0 1 0", "0 0 1"][k % 3];
        s.push_str(&format!(
            "<link name=\"l{k}\"><inertial><origin xyz=\"0 0 0.1\"/><mass value=\"1\"/>\
             <inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/>\
             </inertial></link>\n<joint name=\"j{k}\" type=\"revolute\"><parent link=\"l{}\"/>\
             <child link=\"l{k}\"/><origin xyz=\"0 0 0.2\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>\n",
            k - 1
        ));
    }
    s.push_str("</robot>\n");
    let dir = std::env::temp_dir().join(format!("pdac-cli-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("chain16.urdf");
    std::fs::write(&urdf, s).unwrap();
    let out = pdac(&["derive", "--urdf", urdf.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("M[j1,j1] = <") && text.contains("too long to read"),
        "{text}"
    );
    // A short robot's entries are still equations.
    let compass = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../robots/compass/compass.urdf"
    );
    let out = pdac(&["derive", "--urdf", compass]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("M[ankle,ankle] = ") && !text.contains("= <"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A copy of the sagittal robot in a folder of its own, spec and URDF edited; the spec's path.
fn edited_robot(
    name: &str,
    spec: impl Fn(String) -> String,
    urdf: impl Fn(String) -> String,
) -> PathBuf {
    let from = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2");
    let dir = std::env::temp_dir().join(format!("pdac-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = |f: &str| std::fs::read_to_string(from.join(f)).unwrap();
    std::fs::write(dir.join("sagittal.urdf"), urdf(text("sagittal.urdf"))).unwrap();
    std::fs::write(dir.join("sagittal.toml"), spec(text("sagittal.toml"))).unwrap();
    dir.join("sagittal.toml")
}

/// The compiler's refusals are shown once, with the offending line of the file underlined: a
/// spec error in the spec, a URDF error in the URDF (its typed error kept to the CLI).
#[test]
fn compile_errors_underline_the_offending_line() {
    let spec = edited_robot(
        "bad-spec",
        |s| {
            s.replace(
                "hip_trunk = \"theta\" ",
                "hip_trunk = \"theta\"\nknee = \"theta\" ",
            )
        },
        |u| u,
    );
    let out_file = spec.with_extension("rs");
    // `pdac codegen` of a spec that does not compile: exit code 2, what it says on stderr.
    let refused = |spec: &std::path::Path| {
        let out = pdac(&[
            "codegen",
            "--robot",
            spec.to_str().unwrap(),
            "-o",
            out_file.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let err = refused(&spec);
    assert!(err.contains("unknown joint 'knee'"), "{err}");
    let line = std::fs::read_to_string(&spec)
        .unwrap()
        .lines()
        .position(|l| l.starts_with("knee"))
        .unwrap()
        + 1;
    assert!(err.contains(&format!("{line} │ knee = \"theta\"")), "{err}");
    assert!(err.contains("│ ^^^^"), "the joint's name underlined: {err}");
    assert_eq!(
        err.matches("unknown joint 'knee'").count(),
        1,
        "rendered once: {err}"
    );
    assert!(!out_file.exists());

    let spec = edited_robot(
        "bad-urdf",
        |s| s,
        |u| u.replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>", 1),
    );
    let err = refused(&spec);
    assert!(err.contains("in the spec's URDF"), "{err}");
    assert!(err.contains("joint 'ankle' has axis (0, 0, 0)"), "{err}");
    assert!(err.contains("sagittal.urdf:"), "the URDF's place: {err}");
    assert!(
        err.contains("│   <joint name=\"ankle\" type=\"revolute\">"),
        "the joint's line: {err}"
    );
    assert!(err.contains("│   ^^^^^^^^^^"), "underlined: {err}");
    std::fs::remove_dir_all(spec.parent().unwrap()).unwrap();
}
