//! Bad command lines and bad files through the `pdac` binary (docs/RELIABILITY.md): every
//! refusal exits with code 2, says on stderr what is wrong and where, prints nothing on stdout,
//! never panics, and never leaves a half-written or stale output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn path(rel: &str) -> String {
    root().join(rel).to_string_lossy().into_owned()
}

fn pdac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pdac"))
        .args(args)
        // From the workspace root, where the README's commands run.
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .expect("pdac runs")
}

/// A scratch folder of its own for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pdac-relcli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs `args`, which must fail cleanly: exit code 2, every needle on stderr, no panic, nothing
/// on stdout. Returns stderr.
#[track_caller]
fn refused(args: &[&str], needles: &[&str]) -> String {
    let out = pdac(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "exit code for {args:?}: {err}");
    assert!(!err.contains("panicked"), "panic for {args:?}: {err}");
    for needle in needles {
        assert!(
            err.contains(needle),
            "stderr of {args:?} lacks {needle:?}:\n{err}"
        );
    }
    assert!(
        out.stdout.is_empty(),
        "stdout on error: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    err
}

const SAGITTAL: &str = "robots/gorilla2/sagittal.toml";
const LATERAL: &str = "robots/gorilla2/lateral.toml";
const URDF: &str = "robots/gorilla2/sagittal.urdf";

/// Files in `dir` (to check that no temporary or partial file is left).
fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|d| {
            d.map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

// ---------------------------------------------------------------------------------------------
// Numbers on the command line
// ---------------------------------------------------------------------------------------------

#[test]
fn eval_q_too_long() {
    refused(
        &["eval", "--urdf", &path(URDF), "--q", "0,0,0,0", "--json"],
        &["--q", "expected 3 values", "got 4"],
    );
}

#[test]
fn eval_qd_wrong_length() {
    refused(
        &["eval", "--urdf", &path(URDF), "--q", "0,0,0", "--qd", "1"],
        &["--qd", "expected 3 values"],
    );
}

#[test]
fn eval_empty_q() {
    refused(
        &["eval", "--urdf", &path(URDF), "--q", ""],
        &["--q", "got nothing"],
    );
}

#[test]
fn eval_q_nan() {
    refused(
        &["eval", "--urdf", &path(URDF), "--q", "0,NaN,0"],
        &["--q", "entry 2", "not finite"],
    );
}

#[test]
fn eval_q_with_trailing_comma() {
    refused(
        &["eval", "--urdf", &path(URDF), "--q", "0,0,0,"],
        &["--q", "entry 4 ('')", "not a number"],
    );
}

#[test]
fn eval_gravity_wrong_count() {
    refused(
        &[
            "eval",
            "--urdf",
            &path(URDF),
            "--q",
            "0,0,0",
            "--gravity",
            "0,-9.81",
        ],
        &["--gravity", "expected 3 values"],
    );
}

#[test]
fn eval_theta_not_a_number() {
    refused(
        &["eval", "--robot", &path(SAGITTAL), "--theta", "0.1,abc"],
        &["--theta", "entry 2 ('abc')", "not a number"],
    );
}

#[test]
fn eval_theta_infinite() {
    refused(
        &["eval", "--robot", &path(SAGITTAL), "--theta", "-inf"],
        &["--theta", "not finite"],
    );
}

#[test]
fn eval_set_malformed() {
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--set",
            "beta",
        ],
        &["--set", "name=value"],
    );
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--set",
            "beta=1,2",
        ],
        &["--set beta", "one number"],
    );
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--set",
            "beta=nan",
        ],
        &["--set beta", "not finite"],
    );
}

#[test]
fn eval_set_unknown_parameter() {
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--set",
            "betta=0.1",
        ],
        &["'betta' is not a parameter"],
    );
}

#[test]
fn eval_set_that_leaves_the_joint_limits() {
    // β = 10 rad puts the ankle far outside its limits on the whole range.
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--set",
            "beta=10",
        ],
        &["sagittal.toml", "ankle"],
    );
}

#[test]
fn eval_unknown_phase() {
    refused(
        &[
            "eval",
            "--robot",
            &path(LATERAL),
            "--theta",
            "0.05",
            "--phase",
            "C",
        ],
        &["no phase 'C'", "A, B"],
    );
}

#[test]
fn eval_phased_spec_without_phase() {
    refused(
        &["eval", "--robot", &path(LATERAL), "--theta", "0.05"],
        &["choose one with --phase", "A, B"],
    );
}

#[test]
fn eval_flags_of_the_other_model() {
    // --q belongs to --urdf, --theta to --robot: refused rather than silently ignored.
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--q",
            "0,0,0",
        ],
        &["--q goes with --urdf, not with --robot"],
    );
    refused(
        &[
            "eval",
            "--urdf",
            &path(URDF),
            "--q",
            "0,0,0",
            "--theta",
            "1",
            "--set",
            "beta=1",
        ],
        &["--theta, --set go with --robot, not with --urdf"],
    );
    refused(
        &["eval", "--urdf", &path(URDF), "--robot", &path(SAGITTAL)],
        &["--robot"],
    );
}

#[test]
fn derive_flags_of_the_other_model() {
    refused(
        &["derive", "--robot", &path(SAGITTAL), "--numeric"],
        &["--numeric goes with --urdf, not with --robot"],
    );
    refused(
        &["derive", "--robot", &path(SAGITTAL), "--numeric", "--stats"],
        &["--numeric, --stats go with --urdf, not with --robot"],
    );
}

#[test]
fn unknown_command_and_flag() {
    refused(&["evaluate"], &["evaluate"]);
    refused(&["eval", "--urdf", &path(URDF), "--kew", "0"], &["--kew"]);
}

// ---------------------------------------------------------------------------------------------
// Bad files through the commands
// ---------------------------------------------------------------------------------------------

#[test]
fn eval_urdf_not_utf8() {
    refused(
        &[
            "eval",
            "--urdf",
            &path("tests/data/bad/not_utf8.urdf"),
            "--q",
            "0",
        ],
        &["not_utf8.urdf", "UTF-8"],
    );
}

#[test]
fn eval_urdf_is_a_folder() {
    refused(
        &["eval", "--urdf", &path("tests/data"), "--q", "0"],
        &["tests/data"],
    );
}

#[test]
fn eval_urdf_with_huge_values_prints_no_infinity() {
    let dir = scratch("huge");
    let urdf = dir.join("huge.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="base"/>
           <link name="arm"><inertial><origin xyz="1e200 0 0"/><mass value="1e300"/>
             <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
           <joint name="shoulder" type="continuous"><parent link="base"/><child link="arm"/>
             <axis xyz="0 1 0"/></joint></robot>"#,
    )
    .unwrap();
    refused(
        &[
            "eval",
            "--urdf",
            urdf.to_str().unwrap(),
            "--q",
            "0.3",
            "--json",
        ],
        &["not finite"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eval_urdf_with_a_massless_moving_link() {
    let dir = scratch("massless");
    let urdf = dir.join("massless.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="base"/><link name="arm"/>
           <joint name="shoulder" type="continuous"><parent link="base"/><child link="arm"/>
             <axis xyz="0 1 0"/></joint></robot>"#,
    )
    .unwrap();
    // Evaluating is not inverting: M is singular (its row is zero), as Pinocchio gives it, and
    // said so on stderr; a spec compile, which needs M⁻¹, refuses it (tests/reliability.rs).
    for args in [
        vec![
            "eval",
            "--urdf",
            urdf.to_str().unwrap(),
            "--q",
            "0.3",
            "--json",
        ],
        vec!["derive", "--urdf", urdf.to_str().unwrap()],
    ] {
        let out = pdac(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {err}");
        for needle in [
            "massless.urdf: warning:",
            "joint 'shoulder'",
            "no mass",
            "row and column of M are zero",
        ] {
            assert!(err.contains(needle), "{args:?}: {err}");
        }
    }
    let out = pdac(&[
        "eval",
        "--urdf",
        urdf.to_str().unwrap(),
        "--q",
        "0.3",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["M"], serde_json::json!([[0.0]]));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn derive_urdf_with_a_hundred_thousand_joints_does_not_hang() {
    let dir = scratch("long");
    let urdf = dir.join("long.urdf");
    let mut xml = String::from("<robot name=\"long\">\n");
    let n = 100_000;
    for k in 0..n {
        xml.push_str(&format!(
            "<link name=\"l{k}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" \
             ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
        ));
    }
    for k in 1..n {
        xml.push_str(&format!(
            "<joint name=\"j{k}\" type=\"continuous\"><parent link=\"l{}\"/>\
             <child link=\"l{k}\"/><origin xyz=\"0 0 0.1\"/></joint>\n",
            k - 1
        ));
    }
    xml.push_str("</robot>\n");
    std::fs::write(&urdf, xml).unwrap();
    let start = std::time::Instant::now();
    refused(
        &["derive", "--urdf", urdf.to_str().unwrap(), "--stats"],
        &["long.urdf", "99999 degrees of freedom", "at most"],
    );
    assert!(start.elapsed().as_secs() < 60, "{:?}", start.elapsed());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn derive_spec_that_does_not_parse() {
    let dir = scratch("derive-bad-spec");
    let spec = dir.join("bad.toml");
    std::fs::write(&spec, "[robot\nname = 1\n").unwrap();
    refused(
        &["derive", "--robot", spec.to_str().unwrap()],
        &["bad.toml:1:"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Output files
// ---------------------------------------------------------------------------------------------

#[test]
fn codegen_into_a_missing_folder() {
    let dir = scratch("missing-folder");
    let out = dir.join("no/such/folder/robot.rs");
    refused(
        &[
            "codegen",
            "--robot",
            &path(SAGITTAL),
            "-o",
            out.to_str().unwrap(),
        ],
        &["cannot write", "no/such/folder/robot.rs"],
    );
    assert_eq!(files(&dir), Vec::<String>::new());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn codegen_into_an_unwritable_folder() {
    // /proc refuses new files even to root (a chmod'ed folder would not stop root).
    refused(
        &[
            "codegen",
            "--robot",
            &path(SAGITTAL),
            "-o",
            "/proc/pdac-robot.rs",
        ],
        &["cannot write", "/proc/pdac-robot.rs"],
    );
}

#[test]
fn codegen_below_a_file() {
    let dir = scratch("below-file");
    let file = dir.join("plain");
    std::fs::write(&file, "x").unwrap();
    let out = file.join("robot.rs");
    refused(
        &[
            "codegen",
            "--robot",
            &path(SAGITTAL),
            "-o",
            out.to_str().unwrap(),
        ],
        &["cannot write", "plain/robot.rs"],
    );
    assert_eq!(files(&dir), ["plain"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn codegen_onto_a_folder() {
    let dir = scratch("onto-folder");
    let target = dir.join("taken");
    std::fs::create_dir(&target).unwrap();
    refused(
        &[
            "codegen",
            "--robot",
            &path(SAGITTAL),
            "-o",
            target.to_str().unwrap(),
        ],
        &["cannot write", "taken"],
    );
    assert_eq!(files(&dir), ["taken"], "no temporary file left");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn codegen_of_a_bad_spec_keeps_the_old_output() {
    let dir = scratch("keeps-old");
    let spec = dir.join("sagittal.toml");
    let text = std::fs::read_to_string(root().join(SAGITTAL))
        .unwrap()
        .replace(
            "urdf = \"sagittal.urdf\"",
            &format!("urdf = {:?}", path(URDF)),
        )
        .replace("hip_swing = \"2*theta\"", "hip_swing = \"2*thetta\"");
    std::fs::write(&spec, text).unwrap();
    let out = dir.join("robot.rs");
    std::fs::write(&out, "// the previous output\n").unwrap();
    refused(
        &[
            "codegen",
            "--robot",
            spec.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &["sagittal.toml:", "unknown name 'thetta'"],
    );
    assert_eq!(
        std::fs::read_to_string(&out).unwrap(),
        "// the previous output\n"
    );
    assert_eq!(files(&dir), ["robot.rs", "sagittal.toml"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn codegen_missing_spec() {
    let dir = scratch("missing-spec");
    let out = dir.join("robot.rs");
    refused(
        &[
            "codegen",
            "--robot",
            "/no/such/spec.toml",
            "-o",
            out.to_str().unwrap(),
        ],
        &["/no/such/spec.toml"],
    );
    assert_eq!(files(&dir), Vec::<String>::new());
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Mimic joints
// ---------------------------------------------------------------------------------------------

const GRIPPER: &str = "tests/data/mimic/gripper.urdf";

/// `pdac eval` of the gripper at `q` (and `extra` flags), which must succeed: the JSON object.
fn eval_gripper(q: &str, extra: &[&str]) -> (serde_json::Value, String) {
    let urdf = path(GRIPPER);
    let mut args = vec!["eval", "--urdf", &urdf, "--q", q, "--json"];
    args.extend_from_slice(extra);
    let out = pdac(&args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    let json = serde_json::from_slice(&out.stdout).expect("one JSON object");
    (json, err)
}

fn names(v: &serde_json::Value) -> Vec<&str> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_str().expect("name"))
        .collect()
}

#[test]
fn eval_mimic_joints_follow_their_leaders_by_default() {
    // The first state of the Pinocchio golden file (tests/data/mimic/gripper.json).
    let text = std::fs::read_to_string(root().join("tests/data/mimic/gripper.json")).unwrap();
    let golden: serde_json::Value = serde_json::from_str(&text).unwrap();
    let s = &golden["states"][0];
    let q: Vec<String> = s["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| format!("{:?}", x.as_f64().unwrap()))
        .collect();
    let (j, err) = eval_gripper(&q.join(","), &[]);
    assert!(err.is_empty(), "{err}");
    assert_eq!(
        names(&j["joints"]),
        ["shoulder", "elbow", "wrist", "finger_l"]
    );
    let m = j["M"].as_array().unwrap();
    assert_eq!(m.len(), 4);
    for (r, row) in m.iter().enumerate() {
        for (c, x) in row.as_array().unwrap().iter().enumerate() {
            let (a, b) = (x.as_f64().unwrap(), s["M"][r][c].as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-9 * 0.13,
                "M[{r}][{c}]: {a} vs Pinocchio {b}"
            );
        }
    }
    for (k, g) in j["G"].as_array().unwrap().iter().enumerate() {
        let (a, b) = (g.as_f64().unwrap(), -s["g"][k].as_f64().unwrap());
        assert!(
            (a - b).abs() <= 1e-9 * 4.0,
            "G[{k}]: {a} vs Pinocchio's -g {b}"
        );
    }
    // --mimic couple is the default, said or not.
    let (same, _) = eval_gripper(&q.join(","), &["--mimic", "couple"]);
    assert_eq!(same, j);
}

#[test]
fn eval_mimic_independent_lists_every_joint() {
    let (j, _) = eval_gripper("0.1,0.2,0.3,0.01,-0.02", &["--mimic", "independent"]);
    assert_eq!(
        names(&j["joints"]),
        ["shoulder", "elbow", "wrist", "finger_l", "finger_r"]
    );
    assert_eq!(j["M"].as_array().unwrap().len(), 5);
    assert_eq!(j["G"].as_array().unwrap().len(), 5);
    assert_eq!(j["C"].as_array().unwrap().len(), 5);
}

#[test]
fn eval_mimic_q_of_every_joint_is_refused_when_coupled() {
    refused(
        &["eval", "--urdf", &path(GRIPPER), "--q", "0,0,0,0,0"],
        &[
            "--q",
            "expected 4 values (joints shoulder, elbow, wrist, finger_l), got 5",
        ],
    );
}

#[test]
fn eval_mimic_goes_with_urdf_only() {
    refused(
        &[
            "eval",
            "--robot",
            &path(SAGITTAL),
            "--theta",
            "0",
            "--mimic",
            "independent",
        ],
        &["--mimic"],
    );
    refused(
        &[
            "eval",
            "--urdf",
            &path(GRIPPER),
            "--q",
            "0,0,0,0",
            "--mimic",
            "both",
        ],
        &["--mimic", "both"],
    );
}

#[test]
fn eval_mimic_of_an_unknown_joint_is_refused() {
    let dir = scratch("mimic-unknown");
    let urdf = dir.join("r.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
           <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
           <joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="j0"/></joint></robot>"#,
    )
    .unwrap();
    refused(
        &["eval", "--urdf", urdf.to_str().unwrap(), "--q", "0"],
        &[
            "r.urdf",
            "joint 'j2' mimics 'j0', which is not a joint of the URDF",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn eval_mimic_on_a_fixed_joint_is_a_warning() {
    let dir = scratch("mimic-fixed");
    let urdf = dir.join("r.urdf");
    std::fs::write(
        &urdf,
        r#"<robot name="r"><link name="a"/>
           <link name="b"><inertial><mass value="1"/>
             <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
           <link name="c"/>
           <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
           <joint name="weld" type="fixed"><parent link="b"/><child link="c"/>
             <mimic joint="j1"/></joint></robot>"#,
    )
    .unwrap();
    let u = urdf.to_str().unwrap();
    let out = pdac(&["eval", "--urdf", u, "--q", "0.5", "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("r.urdf: warning: joint 'weld' is fixed: its <mimic joint=\"j1\"> means nothing and is ignored"),
        "{err}"
    );
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    assert_eq!(names(&j["joints"]), ["j1"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 14, class 3: an output path that is a symbolic link (to a file pdac was not asked to
/// write) or a FIFO is refused, for `codegen -o` and for the files of `walk --out`; the linked
/// file is untouched and no temporary file is left.
#[cfg(unix)]
#[test]
fn output_files_are_never_written_through_a_link_or_into_a_pipe() {
    let dir = scratch("links");
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"keep").unwrap();
    let link = dir.join("out.rs");
    std::os::unix::fs::symlink(&victim, &link).unwrap();
    let spec = path("robots/compass/compass.toml");
    let out = link.to_string_lossy().into_owned();
    refused(
        &["codegen", "--robot", &spec, "-o", &out],
        &["symbolic link"],
    );
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
    // walk --out: its trajectory file is a link.
    let walk_dir = dir.join("walk");
    std::fs::create_dir_all(&walk_dir).unwrap();
    std::os::unix::fs::symlink(&victim, walk_dir.join("trajectory.csv")).unwrap();
    let wd = walk_dir.to_string_lossy().into_owned();
    refused(
        &[
            "walk", "--robot", &spec, "--steps", "2", "--design", "--out", &wd,
        ],
        &["trajectory.csv", "symbolic link"],
    );
    assert_eq!(std::fs::read(&victim).unwrap(), b"keep");
    // A FIFO as the target: refused without blocking.
    let fifo = dir.join("pipe.rs");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let f = fifo.to_string_lossy().into_owned();
        refused(
            &["codegen", "--robot", &spec, "-o", &f],
            &["not a regular file"],
        );
    }
    for d in [&dir, &walk_dir] {
        assert!(
            files(d).iter().all(|n| !n.starts_with('.')),
            "temporary files left: {:?}",
            files(d)
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 14, class 4: input files that are not regular files (a FIFO, which would block, a
/// device, which would never end) are refused at once; sizes on the command line have limits.
#[cfg(unix)]
#[test]
fn unbounded_inputs_are_refused() {
    let dir = scratch("bounds");
    let fifo = dir.join("spec.toml");
    if std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        let f = fifo.to_string_lossy().into_owned();
        refused(&["walk", "--robot", &f], &["not a regular file"]);
        refused(&["derive", "--robot", &f], &["not a regular file"]);
    }
    refused(&["eval", "--urdf", "/dev/zero"], &["not a regular file"]);
    // A spec whose URDF is a device.
    let spec = std::fs::read_to_string(root().join("robots/compass/compass.toml"))
        .unwrap()
        .replace("compass.urdf", "/dev/zero");
    let s = dir.join("dev.toml");
    std::fs::write(&s, spec).unwrap();
    refused(
        &["walk", "--robot", &s.to_string_lossy()],
        &["/dev/zero", "not a regular file"],
    );
    let compass = path("robots/compass/compass.toml");
    refused(
        &["walk", "--robot", &compass, "--steps", "100000000"],
        &["--steps", "10000"],
    );
    refused(
        &["walk", "--robot", &compass, "--ramp-steps", "100000000"],
        &["--ramp-steps"],
    );
    refused(
        &["walk", "--robot", &compass, "--dt", "1e-300"],
        &["--dt", "1e-6"],
    );
    refused(
        &[
            "study",
            "sensing",
            "--robot",
            &compass,
            "--trials",
            "1000000000",
        ],
        &["--trials", "at most"],
    );
    refused(
        &["study", "push", "--map-n", "100000"],
        &["--map-n", "at most"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Issue 14, class 5: a walk started with an absurd speed is a typed fall (flight: the ground
/// would have to pull the stance foot down), not "walked without falling" with steps of no
/// time.
#[test]
fn a_walk_that_would_fly_is_a_typed_fall() {
    for plant in ["reduced", "full"] {
        let out = pdac(&[
            "walk",
            "--robot",
            &path("robots/gorilla2/sagittal.toml"),
            "--plant",
            plant,
            "--steps",
            "5",
            "--start-speed",
            "1000",
            "--json",
        ]);
        assert_eq!(out.status.code(), Some(0), "{plant}");
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        assert_eq!(v["fell"], true, "{plant}");
        let reason = v["fall_reason"].as_str().unwrap_or_default();
        assert!(reason.starts_with("flight"), "{plant}: {reason}");
    }
}

/// Issue 14, class 6: the small ones.
#[test]
fn small_defects_of_the_command_line() {
    let compass = path("robots/compass/compass.toml");
    // A negative number as a flag's value is read as the number, and judged.
    refused(
        &["walk", "--robot", &compass, "--step-length", "-0.1"],
        &["--step-length: must be positive, got -0.1"],
    );
    // A repeated --set is refused, not the last one taken.
    refused(
        &[
            "walk",
            "--robot",
            &compass,
            "--set",
            "beta=-0.01",
            "--set",
            "beta=-0.02",
        ],
        &["--set beta", "more than once"],
    );
    // A document with a second root element.
    let dir = scratch("small");
    let two = dir.join("two.urdf");
    std::fs::write(
        &two,
        "<robot name=\"a\"><link name=\"l\"/></robot>\n<robot name=\"b\"/>",
    )
    .unwrap();
    refused(
        &["eval", "--urdf", &two.to_string_lossy()],
        &["second document element", "line 2"],
    );
    // Control characters of a name are not echoed raw to the terminal.
    let spec = std::fs::read_to_string(root().join("robots/compass/compass.toml")).unwrap();
    let evil = dir.join("evil.toml");
    std::fs::write(
        &evil,
        // TOML's own escape: the value holds ESC.
        spec.replace("passive = \"ankle\"", "passive = \"an\\u001b[2Jkle\""),
    )
    .unwrap();
    let err = refused(&["walk", "--robot", &evil.to_string_lossy()], &["\\u{1b}"]);
    assert!(!err.contains('\u{1b}'), "raw escape in {err:?}");
    // --trials 0 prints no NaN.
    let out = pdac(&[
        "study", "sensing", "--robot", &compass, "--trials", "0", "--map-n", "0",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("NaN"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

// ---------------------------------------------------------------------------------------------
// Third round of hostile inputs: the simulator (docs/RELIABILITY.md, its last section)
// ---------------------------------------------------------------------------------------------

/// Runs `args`, which must succeed (exit 0, no panic), within `limit` seconds; returns stdout.
#[track_caller]
fn succeeds_within(args: &[&str], limit: f64) -> String {
    let t0 = std::time::Instant::now();
    let out = pdac(args);
    let secs = t0.elapsed().as_secs_f64();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    assert!(secs <= limit, "{args:?} took {secs:.1} s (limit {limit} s)");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A copy of the compass (a spec compiled at run time, walked on its tapes) designs and walks
/// in a second or so, as the compiled-in one does. The gait design solved Eq. (44) at 65 slopes,
/// and at the steep ones (the top of the pendulum at the start of the step, a turning point)
/// the period's quadrature read the distance to the turning point from a rounded θ: rounding
/// noise that no panel resolved, each such Eq. (44) 5 s of tape evaluations (release build:
/// `walk` 92 s, `design` over 150 s; now 0.13 s and 0.22 s).
#[test]
fn a_spec_compiled_at_run_time_designs_and_walks_in_seconds() {
    let dir = scratch("compass-copy");
    let spec = std::fs::read_to_string(root().join("robots/compass/compass.toml")).unwrap();
    std::fs::write(dir.join("compass.toml"), format!("{spec}\n# a copy\n")).unwrap();
    std::fs::copy(
        root().join("robots/compass/compass.urdf"),
        dir.join("compass.urdf"),
    )
    .unwrap();
    let copy = dir.join("compass.toml").to_string_lossy().into_owned();
    let out = succeeds_within(
        &[
            "design",
            "--robot",
            &copy,
            "--period",
            "0.7",
            "--step-length",
            "0.15",
        ],
        30.0,
    );
    assert!(out.contains("beta = "), "{out}");
    let out = succeeds_within(&["walk", "--robot", &copy, "--steps", "1"], 30.0);
    assert!(out.contains("walked 1 steps"), "{out}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A gravity that does not pull the robot down (or one of 10³⁰⁰) is refused by `walk` and
/// `design` (it made the gait design's period quadrature run without end).
#[test]
fn gravity_must_be_positive_and_bounded() {
    for g in ["-9.81", "0", "1e300", "1001"] {
        let set = format!("g={g}");
        refused(
            &["walk", "--robot", SAGITTAL, "--steps", "1", "--set", &set],
            &["--set g=", "(0, 1000] m/s^2"],
        );
        refused(
            &[
                "design",
                "--robot",
                SAGITTAL,
                "--period",
                "0.7",
                "--step-length",
                "0.15",
                "--set",
                &set,
            ],
            &["--set g=", "(0, 1000] m/s^2"],
        );
    }
    // A gravity within the bounds walks.
    succeeds_within(
        &[
            "walk", "--robot", SAGITTAL, "--steps", "1", "--set", "g=9.7",
        ],
        60.0,
    );
}

/// An override whose magnitude no robot has is refused with its name, not walked into "the
/// longest step there is NaN m".
#[test]
fn absurd_overrides_are_refused() {
    let err = refused(
        &[
            "walk",
            "--robot",
            SAGITTAL,
            "--steps",
            "1",
            "--set",
            "m_trunk=1e300",
        ],
        &["--set m_trunk=1e300", "at most 1e9"],
    );
    assert!(!err.contains("NaN"), "{err}");
}

/// No run of 20 digits in a message (Rust's `{}` writes 10³⁰⁰ with 301).
#[track_caller]
fn readable(err: &str) {
    let mut run = 0;
    for c in err.chars() {
        run = if c.is_ascii_digit() { run + 1 } else { 0 };
        assert!(run < 20, "an unreadable number in {err:?}");
    }
}

/// --period and --step-length have limits; the longest period there is is right (it said
/// "at most 0.000000 s" for --period 1e300); numbers in messages are short.
#[test]
fn command_limits_and_readable_numbers() {
    let compass = path("robots/compass/compass.toml");
    let c = compass.as_str();
    for (args, needles) in [
        (
            vec!["walk", "--robot", c, "--period", "1e300"],
            vec!["--period: at most 60 s, got 1e300"],
        ),
        (
            vec!["walk", "--robot", c, "--step-length", "1e300"],
            vec!["--step-length: at most 5 m, got 1e300"],
        ),
        (
            vec!["walk", "--robot", c, "--period", "10"],
            vec![
                "longer than any gait of this step has (at most 8.157",
                " s)",
            ],
        ),
        (
            vec!["walk", "--robot", c, "--period", "60"],
            vec!["(at most 8.157"],
        ),
        (
            vec![
                "design",
                "--robot",
                c,
                "--period",
                "0.7",
                "--step-length",
                "1e300",
            ],
            vec!["--step-length: at most 5 m, got 1e300"],
        ),
        (
            vec![
                "design",
                "--robot",
                c,
                "--period",
                "0.7",
                "--step-length",
                "0.15",
                "--free-range",
                "-1e308,1e308",
            ],
            vec!["[-1e308, 1e308]"],
        ),
        (
            vec!["walk", "--robot", c, "--theta-min", "1e300"],
            vec!["got 1e300"],
        ),
        (
            vec!["study", "sensing", "--robot", c, "--dt", "1e-300"],
            vec!["--dt", "got 1e-300"],
        ),
        (
            vec!["study", "sensing", "--robot", c, "--scale", "1e300"],
            vec!["--scale", "got 1e300"],
        ),
    ] {
        let err = refused(&args, &needles);
        readable(&err);
    }
}

/// `walk --out` onto a FIFO or a regular file: "it is a FIFO, not a folder", before the walk
/// (it said "cannot create w/fifo: File exists (os error 17)").
#[cfg(unix)]
#[test]
fn walk_out_onto_what_is_not_a_folder() {
    let dir = scratch("out-not-folder");
    let fifo = dir.join("fifo");
    let made_fifo = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    let file = dir.join("file");
    std::fs::write(&file, "x").unwrap();
    let compass = path("robots/compass/compass.toml");
    let mut cases = vec![(file, "it is a regular file, not a folder")];
    if made_fifo {
        cases.push((fifo, "it is a FIFO, not a folder"));
    }
    for (out, needle) in cases {
        let o = out.to_string_lossy().into_owned();
        for robot in [compass.as_str(), "robots/gorilla2"] {
            refused(
                &["walk", "--robot", robot, "--steps", "2", "--out", &o],
                &["--out", needle],
            );
        }
        refused(
            &[
                "study", "sensing", "--trials", "1", "--steps", "2", "--out", &o,
            ],
            &["--out", needle],
        );
    }
    assert_eq!(std::fs::read_to_string(dir.join("file")).unwrap(), "x");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A real shard of a small study (2 sensing trials of 2 steps, no map), as JSON.
fn small_shard(shard: &str) -> serde_json::Value {
    let out = pdac(&[
        "study", "sensing", "--trials", "2", "--steps", "2", "--map-n", "0", "--shard", shard,
        "--json",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// `study merge` checks every shard against the command line's limits before it uses a number
/// of it, and refuses with the file and the field: a shard count of 10¹⁷ (an allocation of
/// 8·10¹⁷ bytes, an abort), 2⁶³ ("capacity overflow"), 10⁹ map points per axis (an abort in
/// `map_rates`), a negative dt, job 0 copied 10⁵ times (summarised as 10⁵ trials).
#[test]
fn study_merge_trusts_no_shard() {
    let dir = scratch("merge-hostile");
    let good = small_shard("0/1");
    let write = |name: &str, v: &serde_json::Value| {
        let p = dir.join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p.to_string_lossy().into_owned()
    };
    let ok = write("good.json", &good);
    let merged = succeeds_within(&["study", "merge", &ok], 30.0);
    assert!(merged.contains("sensing study: 2 trials"), "{merged}");
    let tampered = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = good.clone();
        edit(&mut v);
        v
    };
    let job0 = good["jobs"][0].clone();
    let cases: Vec<(&str, serde_json::Value, Vec<&str>)> = vec![
        (
            "count.json",
            tampered(&|v| v["shard"] = serde_json::json!([0, 100_000_000_000_000_000u64])),
            vec!["count.json", "shard:"],
        ),
        (
            "count63.json",
            tampered(&|v| v["shard"] = serde_json::json!([0, 1u64 << 63])),
            vec!["count63.json", "shard:"],
        ),
        (
            "index.json",
            tampered(&|v| v["shard"] = serde_json::json!([3, 2])),
            vec!["index.json", "shard: expected [i, n] with i < n"],
        ),
        (
            "map.json",
            tampered(&|v| v["config"]["map_n"] = 1_000_000_000.into()),
            vec!["map.json", "config.map_n: at most 101"],
        ),
        (
            "dt.json",
            tampered(&|v| v["config"]["dt"] = (-1.0).into()),
            vec!["dt.json", "config.dt: must be in [1e-6, 0.002]", "got -1"],
        ),
        (
            "trials.json",
            tampered(&|v| v["config"]["trials"] = 2_000_000.into()),
            vec!["trials.json", "config.trials: at most 1000000"],
        ),
        (
            "reps.json",
            tampered(&|v| v["config"]["map_reps"] = 5000.into()),
            vec!["reps.json", "config.map_reps: at most 1000"],
        ),
        (
            "steps.json",
            tampered(&|v| v["config"]["steps"] = 20000.into()),
            vec!["steps.json", "config.steps"],
        ),
        (
            "scale.json",
            tampered(&|v| v["config"]["scale"] = 1e300.into()),
            vec!["scale.json", "config.scale", "got 1e300"],
        ),
        (
            "copies.json",
            tampered(&|v| {
                // (10⁵ copies: 2·10⁵ of this job are more than an input file's 64 MiB.)
                v["config"]["trials"] = 100_000.into();
                v["jobs"] = serde_json::Value::Array(vec![job0.clone(); 100_000]);
            }),
            vec!["copies.json", "jobs[1].index: expected 1"],
        ),
        (
            "missing.json",
            tampered(&|v| v["jobs"].as_array_mut().unwrap().truncate(1)),
            vec!["missing.json", "jobs: shard 0 of 1 has 2 jobs, the file 1"],
        ),
        (
            "params.json",
            tampered(&|v| v["jobs"][1]["params"][3][1] = 0.5.into()),
            vec!["params.json", "jobs[1].params"],
        ),
        (
            "steps-walked.json",
            tampered(&|v| v["jobs"][0]["paper"]["steps"] = 99.into()),
            vec![
                "steps-walked.json",
                "jobs[0].paper.steps: at most the 2 steps",
            ],
        ),
    ];
    for (name, v, needles) in &cases {
        let f = write(name, v);
        let err = refused(&["study", "merge", &f], needles);
        readable(&err);
    }
    // Shards that disagree on their settings: the field and both files.
    let a = small_shard("0/2");
    let mut b = small_shard("1/2");
    let fa = write("a.json", &a);
    let both = succeeds_within(&["study", "merge", &fa, &write("b.json", &b)], 30.0);
    assert_eq!(both, merged, "the merged shards are the whole study");
    b["config"]["seed"] = 2.into();
    b["jobs"] = small_shard_with_seed_2("1/2");
    let fb = write("b2.json", &b);
    refused(
        &["study", "merge", &fa, &fb],
        &["b2.json: config.seed: differs from", "a.json"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The jobs of shard `shard` of the small study with seed 2.
fn small_shard_with_seed_2(shard: &str) -> serde_json::Value {
    let out = pdac(&[
        "study", "sensing", "--trials", "2", "--steps", "2", "--map-n", "0", "--shard", shard,
        "--seed", "2", "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    v["jobs"].clone()
}

/// A fall read back from a shard must be one the simulator records; nothing from a file reaches
/// the terminal raw (`"fall":"over\u001b[2J\u009bthe\ntop"` cleared the screen).
#[test]
fn study_merge_prints_no_escape_sequence() {
    let dir = scratch("merge-escape");
    let good = small_shard("0/1");
    let write = |name: &str, v: &serde_json::Value| {
        let p = dir.join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p.to_string_lossy().into_owned()
    };
    // Job 1 fell (fell_backward, both gains) in this small study.
    assert_eq!(good["jobs"][1]["paper"]["survived"], false);
    let with_fall = |fall: &str| {
        let mut v = good.clone();
        v["jobs"][1]["paper"]["fall"] = fall.into();
        v
    };
    let evil = write("evil.json", &with_fall("over\u{1b}[2J\u{9b}the\ntop"));
    let err = refused(
        &["study", "merge", &evil],
        &[
            "evil.json",
            "jobs[1].paper.fall: not a fall the simulator records",
        ],
    );
    assert!(
        !err.contains('\u{1b}') && !err.contains('\u{9b}'),
        "{err:?}"
    );
    // The codes with their details are what the simulator writes; a walk's error carries text
    // of the robot's (its name), printed escaped, in the summary and in the JSON.
    let details = write(
        "details.json",
        &with_fall("fell_backward (theta = 0.100000 rad)"),
    );
    let out = succeeds_within(&["study", "merge", &details], 30.0);
    assert!(
        out.contains("fell: fell_backward (theta = 0.100000 rad): paper 1"),
        "{out}"
    );
    let walk_error = write(
        "walk-error.json",
        &with_fall("walk_error: robot 'a\u{1b}[2J\u{9b}b' cannot walk"),
    );
    let out = succeeds_within(&["study", "merge", &walk_error], 30.0);
    assert!(
        !out.contains('\u{1b}') && !out.contains('\u{9b}'),
        "{out:?}"
    );
    assert!(out.contains("a\\u{1b}[2J\\u{9b}b"), "{out}");
    let out = succeeds_within(&["study", "merge", &walk_error, "--json"], 30.0);
    assert!(
        !out.contains('\u{1b}') && !out.contains('\u{9b}'),
        "{out:?}"
    );
    let v: serde_json::Value = serde_json::from_str(&out).expect("still JSON");
    assert_eq!(
        v["jobs"][1]["paper"]["fall"],
        "walk_error: robot 'a\u{1b}[2J\u{9b}b' cannot walk"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--scale` is bounded (`--scale 1e7` aborted: a contact signal 10⁵ s early asked the full
/// plant for 28 GB of history; the history is bounded too, `plant::full` unit test).
#[test]
fn study_scale_is_bounded() {
    refused(
        &[
            "study", "sensing", "--trials", "1", "--steps", "3", "--scale", "1e7",
        ],
        &["--scale: must be in [0, 100], got 1e7"],
    );
    succeeds_within(
        &[
            "study", "sensing", "--trials", "1", "--steps", "3", "--scale", "100", "--map-n", "0",
        ],
        60.0,
    );
}

/// A walk whose integration would take hours is refused up front, naming the flags
/// (`--plant full --dt 1e-6 --steps 10000`, each within its limit: 7e9 integration steps,
/// some 80 minutes).
#[test]
fn walks_of_hours_are_refused_up_front() {
    let t0 = std::time::Instant::now();
    refused(
        &[
            "walk", "--robot", SAGITTAL, "--plant", "full", "--dt", "1e-6", "--steps", "10000",
        ],
        &[
            "--steps 10000",
            "--period 0.7 s",
            "--dt 1e-6 s",
            "7.0e9",
            "2e8",
        ],
    );
    refused(
        &["study", "push", "--dt", "1e-6", "--steps", "10000"],
        &["--steps 10000", "--dt 1e-6 s", "2e8"],
    );
    assert!(t0.elapsed().as_secs() < 30);
    // At the full plant's default dt the longest walk is within the budget.
    refused(
        &[
            "walk", "--robot", SAGITTAL, "--plant", "full", "--steps", "10000", "--period", "61",
        ],
        &["--period: at most 60 s"],
    );
}
