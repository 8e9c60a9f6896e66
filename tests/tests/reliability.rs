//! Bad and hostile inputs (docs/RELIABILITY.md): each row of the table that is not tested
//! elsewhere is a test here. Every refusal is an `Err` whose message names what is wrong and
//! where; nothing panics, hangs or returns a non-finite number as if it were a result. The
//! proptest fuzz tests at the end feed random and damaged inputs to the URDF front end, the spec
//! parser and the expression parser, in bounded time.

use std::path::{Path, PathBuf};
use std::time::Duration;

use pdac_codegen::compile::compile;
use pdac_codegen::spec::{parse_expr, parse_spec};
use pdac_codegen::sym::Arena;
use pdac_codegen::{load_urdf, parse_urdf};
use proptest::prelude::*;

use crate::common::root;

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// The message of the refusal of `xml`, which must contain every one of `needles`.
#[track_caller]
fn urdf_refused(xml: &str, needles: &[&str]) -> String {
    let message = match parse_urdf(xml) {
        Ok(robot) => panic!(
            "accepted: {} with {} bodies",
            robot.name,
            robot.bodies.len()
        ),
        Err(e) => e.to_string(),
    };
    for needle in needles {
        assert!(
            message.contains(needle),
            "message lacks {needle:?}:\n{message}"
        );
    }
    message
}

/// A scratch folder of its own for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pdac-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// A bad input file shipped under tests/data/bad/.
fn bad(name: &str) -> PathBuf {
    root().join("tests/data/bad").join(name)
}

/// The reference spec's text.
fn sagittal_text() -> String {
    std::fs::read_to_string(root().join("robots/gorilla2/sagittal.toml")).expect("spec")
}

/// Compile the reference spec (in its own folder, so that its URDF resolves) after `edit`; the
/// rendered refusal, which must contain every one of `needles`.
#[track_caller]
fn spec_refused(edit: impl Fn(String) -> String, needles: &[&str]) -> String {
    let path = root().join("robots/gorilla2/sagittal.toml");
    let text = edit(sagittal_text());
    let message = match parse_spec(&text, Some(&path)) {
        Err(e) => e.to_string(),
        Ok(spec) => match compile(spec, &[]) {
            Ok(_) => panic!("the edited spec compiled:\n{text}"),
            Err(e) => e.to_string(),
        },
    };
    for needle in needles {
        assert!(
            message.contains(needle),
            "message lacks {needle:?}:\n{message}"
        );
    }
    message
}

/// Runs `f` on a thread of its own and fails if it takes longer than `limit` (a hang).
fn within<T: Send + 'static>(limit: Duration, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(limit)
        .unwrap_or_else(|_| panic!("did not finish within {limit:?}"))
}

/// A serial chain of `n` links joined by joints of type `kind`, each link with unit mass.
fn chain(n: usize, kind: &str) -> String {
    let mut xml = String::from("<robot name=\"long\">\n");
    for k in 0..n {
        xml.push_str(&format!(
            "<link name=\"l{k}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" ixy=\"0\" \
             ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"/></inertial></link>\n"
        ));
    }
    for k in 1..n {
        xml.push_str(&format!(
            "<joint name=\"j{k}\" type=\"{kind}\"><parent link=\"l{}\"/><child link=\"l{k}\"/>\
             <origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/></joint>\n",
            k - 1
        ));
    }
    xml.push_str("</robot>\n");
    xml
}

// ---------------------------------------------------------------------------------------------
// URDF files
// ---------------------------------------------------------------------------------------------

#[test]
fn urdf_unclosed_element() {
    urdf_refused(
        r#"<robot name="r"><link name="a"><inertial>"#,
        &["malformed URDF: line 1, column 32: <inertial> is never closed"],
    );
}

#[test]
fn urdf_mismatched_end_tag() {
    urdf_refused(
        r#"<robot name="r"><link name="a"></joint></robot>"#,
        &[
            "malformed URDF: line 1, column 32: </joint> does not close <link> (opened at line 1, \
           column 17)",
        ],
    );
}

#[test]
fn urdf_not_utf8_names_the_file() {
    let e = load_urdf(&bad("not_utf8.urdf")).expect_err("refused");
    let m = e.to_string();
    assert!(m.contains("not_utf8.urdf"), "{m}");
    assert!(m.contains("UTF-8"), "{m}");
}

#[test]
fn urdf_nan_axis() {
    urdf_refused(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="hinge" type="continuous"><parent link="a"/><child link="b"/>
           <axis xyz="nan 0 1"/></joint></robot>"#,
        &["joint 'hinge'", "axis", "finite"],
    );
}

#[test]
fn urdf_mass_overflowing_to_infinity() {
    // 1e400 is a well-formed number that reads as +∞.
    urdf_refused(
        r#"<robot name="r"><link name="a"><inertial><mass value="1e400"/>
           <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#,
        &["link 'a'", "mass inf"],
    );
}

#[test]
fn urdf_huge_finite_values_give_an_error_not_infinity() {
    // Accepted (every number is finite), but M overflows: the evaluation says so.
    let xml = r#"<robot name="r">
        <link name="base"/>
        <link name="arm"><inertial><origin xyz="1e200 0 0"/><mass value="1e300"/>
          <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="shoulder" type="continuous"><parent link="base"/><child link="arm"/>
          <axis xyz="0 1 0"/></joint></robot>"#;
    let robot = parse_urdf(xml).expect("finite numbers are accepted");
    let (arena, d) = crate::common::derive(&robot, pdac_codegen::ParamMode::Symbolic);
    let e = d
        .evaluator(&arena)
        .eval(&[0.3], &[0.0])
        .expect_err("M overflows");
    assert!(e.to_string().contains("not finite"), "{e}");
}

#[test]
fn urdf_missing_inertial_on_a_moving_link() {
    // urdf-rs reads a missing <inertial> as mass 0: the joint would move nothing, M singular.
    let robot = parse_urdf(
        r#"<robot name="r">
             <link name="base"><inertial><mass value="1"/>
               <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
             <link name="forearm"/>
             <joint name="elbow" type="revolute"><parent link="base"/><child link="forearm"/>
               <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
           </robot>"#,
    )
    .expect("a valid kinematic tree");
    // The front end builds the tree; the check before deriving M(q) refuses it.
    let m = pdac_codegen::urdf::check_for_dynamics(&robot)
        .expect_err("refused")
        .to_string();
    for needle in ["joint 'elbow'", "'forearm'", "no mass", "<inertial>"] {
        assert!(m.contains(needle), "{m}");
    }
}

#[test]
fn urdf_massless_link_carrying_mass_is_accepted() {
    // A massless intermediate link is fine when the links it carries have mass.
    let xml = r#"<robot name="r">
        <link name="base"/><link name="bracket"/>
        <link name="arm"><inertial><origin xyz="0 0 0.1"/><mass value="1"/>
          <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <joint name="yaw" type="continuous"><parent link="base"/><child link="bracket"/>
          <axis xyz="0 0 1"/></joint>
        <joint name="pitch" type="continuous"><parent link="bracket"/><child link="arm"/>
          <axis xyz="0 1 0"/></joint></robot>"#;
    let robot = parse_urdf(xml).expect("accepted");
    pdac_codegen::urdf::check_for_dynamics(&robot).expect("ready for dynamics");
}

#[test]
fn urdf_hundred_thousand_links_parse_quickly() {
    // 10⁵ links fixed to one base: the front end is linear in the number of links.
    let mut xml = chain(1, "fixed").replace("</robot>\n", "");
    for k in 1..100_000 {
        xml.push_str(&format!(
            "<link name=\"m{k}\"/><joint name=\"f{k}\" type=\"fixed\"><parent link=\"l0\"/>\
             <child link=\"m{k}\"/><origin xyz=\"0 0 0.1\"/></joint>\n"
        ));
    }
    xml.push_str("</robot>\n");
    let robot = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect("a wide tree of fixed joints is valid")
    });
    assert_eq!(robot.dof(), 0);
    assert_eq!(robot.bodies[0].parts.len(), 100_000);
}

#[test]
fn urdf_hundred_thousand_fixed_joints_deep_is_refused_quickly() {
    // A chain of 10⁵ fixed joints: each merged link keeps its chain, quadratic in the depth.
    let xml = chain(100_000, "fixed");
    let m = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect_err("too deep").to_string()
    });
    assert_eq!(
        m,
        "link 'l1001' hangs from a chain of more than 1000 fixed joints (from link 'l0')"
    );
}

#[test]
fn urdf_hundred_thousand_joint_cycle_is_refused_quickly() {
    // The same chain closed into a ring: a loop of 10⁵ joints, found in linear time.
    let mut xml = chain(100_000, "continuous");
    xml = xml.replace(
        "</robot>",
        "<joint name=\"close\" type=\"continuous\"><parent link=\"l99999\"/>\
         <child link=\"l0\"/></joint></robot>",
    );
    let m = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect_err("a ring").to_string()
    });
    assert!(
        m.contains("closed loop") && m.contains("'close'"),
        "{}",
        &m[..200]
    );
}

#[test]
fn urdf_too_many_degrees_of_freedom_for_the_cli() {
    // 10⁵ DOF would take forever to derive symbolically; the commands refuse it at once.
    let xml = chain(100_000, "continuous");
    let robot = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect("a valid tree")
    });
    assert_eq!(robot.dof(), 99_999);
    let e = pdac_codegen::urdf::check_for_dynamics(&robot)
        .expect_err("too large")
        .to_string();
    assert!(
        e.contains("99999 degrees of freedom") && e.contains("at most"),
        "{e}"
    );
}

#[test]
fn urdf_mimic_chain_resolves_transitively() {
    // j3 mimics j2 mimics j1: both follow j1, j3 = 2·(j2) = 2·j1.
    let robot = parse_urdf(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
           <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
           <joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="j1"/></joint>
           <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
             <mimic joint="j2" multiplier="2"/></joint></robot>"#,
    )
    .unwrap_or_else(|e| panic!("refused: {e}"));
    assert_eq!(robot.independent_joint_names(), ["j1"]);
    let m: Vec<(&str, &str, f64, f64)> = robot
        .mimics
        .iter()
        .map(|m| (m.joint.as_str(), m.leader.as_str(), m.multiplier, m.offset))
        .collect();
    assert_eq!(m, [("j2", "j1", 1.0, 0.0), ("j3", "j1", 2.0, 0.0)]);
}

#[test]
fn urdf_mimic_cycle_names_every_joint_of_it() {
    let m = urdf_refused(
        r#"<robot name="r"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>
           <joint name="j1" type="continuous"><parent link="a"/><child link="b"/>
             <mimic joint="j3"/></joint>
           <joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="j1"/></joint>
           <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
             <mimic joint="j2" multiplier="2"/></joint></robot>"#,
        &[
            "joints 'j1', 'j3', 'j2' mimic each other in a cycle ('j1' mimics 'j3' mimics 'j2' \
           mimics 'j1')",
        ],
    );
    assert_eq!(m.lines().count(), 1, "{m}");
}

#[test]
fn urdf_hundred_thousand_joint_mimic_chain_resolves_quickly() {
    // Each joint mimics the one before it: resolving must be linear, not quadratic.
    let n = 100_000;
    let xml = chain(n, "continuous");
    let mut out = String::with_capacity(xml.len() + 60 * n);
    for line in xml.lines() {
        let mimic = line
            .strip_prefix("<joint name=\"j")
            .and_then(|rest| rest.split('"').next())
            .and_then(|k| k.parse::<usize>().ok())
            .filter(|&k| k >= 2);
        match mimic {
            Some(k) => out.push_str(&line.replace(
                "</joint>",
                &format!("<mimic joint=\"j{}\" offset=\"1e-6\"/></joint>", k - 1),
            )),
            None => out.push_str(line),
        }
        out.push('\n');
    }
    let xml = out;
    let robot = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect("a valid tree")
    });
    assert_eq!(robot.independent_joint_names(), ["j1"]);
    let last = robot.mimic(&format!("j{}", n - 1)).expect("mimics");
    assert_eq!(last.leader, "j1");
    assert!(
        (last.offset - (n - 2) as f64 * 1e-6).abs() < 1e-9,
        "{last:?}"
    );
}

#[test]
fn urdf_deeply_nested_elements() {
    // 10⁵ nested elements must not overflow the stack of a test thread.
    let depth = 100_000;
    let xml = format!(
        "<robot name=\"r\"><link name=\"a\"/>{}{}</robot>",
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    let m = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect_err("refused").to_string()
    });
    assert!(
        m.starts_with("malformed URDF: line 1, column ")
            && m.ends_with("<x> is nested more than 100 elements deep"),
        "{m}"
    );
    // Deep nesting behind markup the scan cannot read is refused at that markup.
    let xml = format!(
        "<robot name=\"r\"><link name=\"a\"/><x y=z>{}{}</robot>",
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    let m = within(Duration::from_secs(60), move || {
        parse_urdf(&xml).expect_err("refused").to_string()
    });
    assert!(
        m.starts_with("malformed URDF: line 1, column 33: not well-formed XML"),
        "{m}"
    );
}

#[test]
fn urdf_entity_expansion_bomb() {
    // "Billion laughs": internal entities must not be expanded without bound.
    let xml = std::fs::read_to_string(bad("laughs.urdf")).expect("file");
    let r = within(Duration::from_secs(30), move || {
        parse_urdf(&xml).map(|r| r.name.len())
    });
    if let Ok(len) = r {
        assert!(len < 1_000_000, "the entities were expanded");
    }
}

#[test]
fn urdf_joint_without_parent_element() {
    urdf_refused(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="knee" type="continuous"><child link="b"/></joint></robot>"#,
        &["joint 'knee' has no <parent> element"],
    );
}

#[test]
fn urdf_unknown_joint_type() {
    urdf_refused(
        r#"<robot name="r"><link name="a"/><link name="b"/>
           <joint name="knee" type="hinge"><parent link="a"/><child link="b"/></joint></robot>"#,
        &[
            "joint 'knee' is hinge: hinge joints are not supported (only revolute, continuous, \
           prismatic and fixed)",
        ],
    );
}

#[test]
fn urdf_non_numeric_mass() {
    urdf_refused(
        r#"<robot name="r"><link name="a"><inertial><mass value="heavy"/>
           <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link></robot>"#,
        &["link 'a': inertial/mass value=\"heavy\" is not a number"],
    );
}

#[test]
fn urdf_from_a_folder_names_the_path() {
    let dir = scratch("urdf-dir");
    let e = load_urdf(&dir).expect_err("a folder");
    let m = e.to_string();
    assert!(m.contains(&dir.display().to_string()), "{m}");
    let _ = std::fs::remove_dir_all(&dir);
}

// ---------------------------------------------------------------------------------------------
// Spec files
// ---------------------------------------------------------------------------------------------

#[test]
fn spec_passive_joint_held_constant_is_singular() {
    // f₁′ = 0: the passive joint does not follow θ (and M(θ) = M₁ f′ would vanish with it):
    // the cause is named.
    spec_refused(
        |t| t.replace("ankle = \"theta - beta\"", "ankle = \"0.1\""),
        &["passive joint 'ankle' does not depend on θ"],
    );
}

#[test]
fn spec_division_by_zero_inside_the_range() {
    // 1/θ parses (θ is not a number), but θ = 0 is in the range [-0.35, 0.35].
    spec_refused(
        |t| t.replace("hip_trunk = \"theta\"", "hip_trunk = \"0.01/theta\""),
        &["division by zero: the divisor 'theta' vanishes at θ = 0.000000"],
    );
}

#[test]
fn spec_division_by_a_parameter_that_is_zero() {
    // beta's default is 0: θ/β divides by zero once the parameter has its value.
    spec_refused(
        |t| t.replace("hip_trunk = \"theta\"", "hip_trunk = \"theta/beta\""),
        &[
            "division by zero: the divisor 'beta' vanishes",
            "sagittal.toml:",
        ],
    );
}

#[test]
fn spec_square_root_of_a_negative_number_on_the_range() {
    spec_refused(
        |t| t.replace("hip_trunk = \"theta\"", "hip_trunk = \"sqrt(theta)\""),
        &["not finite"],
    );
}

#[test]
fn spec_unknown_contact_link() {
    spec_refused(
        |t| t.replace("link = \"swing_foot\"", "link = \"swing_fot\""),
        &[
            "contact 'swing_foot': unknown link 'swing_fot'",
            "sagittal.toml:",
        ],
    );
}

#[test]
fn spec_range_with_infinity() {
    spec_refused(
        |t| t.replace("range = [-0.35, 0.35]", "range = [-inf, 0.35]"),
        &["[theta].range", "finite"],
    );
}

#[test]
fn spec_range_too_wide_for_the_joints() {
    spec_refused(
        |t| t.replace("range = [-0.35, 0.35]", "range = [-1e300, 1e300]"),
        &["θ"],
    );
}

#[test]
fn spec_huge_exponent_is_refused() {
    let m = spec_refused(
        |t| {
            t.replace(
                "hip_trunk = \"theta\"",
                "hip_trunk = \"theta + theta^99999\"",
            )
        },
        &["exponent 99999 is too large (at most 64 in magnitude)"],
    );
    let line = sagittal_text()
        .lines()
        .position(|l| l.starts_with("hip_trunk"))
        .unwrap()
        + 1;
    assert!(m.contains(&format!("sagittal.toml:{line}:")), "{m}");
}

#[test]
fn spec_largest_exponent_does_not_hang() {
    // θ + θ⁶⁵/… at the limit: compiled (or refused) in bounded time, never hung.
    let m = within(Duration::from_secs(120), || {
        let path = root().join("robots/gorilla2/sagittal.toml");
        let text = sagittal_text().replace(
            "hip_trunk = \"theta\"",
            "hip_trunk = \"theta + 0.1*theta^63\"",
        );
        let spec = parse_spec(&text, Some(&path)).expect("parses");
        compile(spec, &[]).map(|_| ()).map_err(|e| e.to_string())
    });
    if let Err(m) = m {
        assert!(m.contains("phase 'main'"), "{m}");
    }
}

#[test]
fn spec_phase_with_a_reversed_range() {
    let text = std::fs::read_to_string(root().join("robots/gorilla2/lateral.toml")).unwrap();
    let text = text.replace("range = [0.02, 0.1585]", "range = [0.1585, 0.02]");
    let e = parse_spec(&text, None).expect_err("refused").to_string();
    assert!(e.contains("range") && e.contains("less than"), "{e}");
}

#[test]
fn spec_phases_table_without_a_phase() {
    let text = std::fs::read_to_string(root().join("robots/gorilla2/lateral.toml")).unwrap();
    let start = text.find("[phases.A]").unwrap();
    let end = text.find("[contacts]").unwrap();
    let text = format!("{}[phases]\n{}", &text[..start], &text[end..]);
    let e = parse_spec(&text, None).expect_err("refused").to_string();
    assert!(e.contains("phase"), "{e}");
}

#[test]
fn spec_phase_ranges_that_do_not_match_the_parameters() {
    // The lateral phases end where the parameters say (φ₀…φ₃); a range that leaves the
    // interval the interlock is built for is refused... or reduced on its own range; either
    // way no NaN comes out of eval.
    let path = root().join("robots/gorilla2/lateral.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace("range = [-0.1089, -0.02]", "range = [-0.5, 0.5]");
    let spec = parse_spec(&text, Some(&path)).expect("parses");
    match compile(spec, &[]) {
        Err(e) => assert!(e.to_string().contains("phase 'B'"), "{e}"),
        Ok(c) => {
            let thetas: Vec<f64> = (0..=20).map(|k| -0.5 + 0.05 * f64::from(k)).collect();
            if let Ok(points) = c.eval_phase("B", &thetas) {
                for p in points {
                    assert!(p.m.is_finite() && p.g.is_finite() && p.d.is_finite());
                }
            }
        }
    }
}

#[test]
fn spec_deeply_nested_toml_arrays() {
    let depth = 100_000;
    let text = format!(
        "{}\nx = {}{}\n",
        sagittal_text(),
        "[".repeat(depth),
        "]".repeat(depth)
    );
    let e = within(Duration::from_secs(30), move || {
        parse_spec(&text, None)
            .map(|_| ())
            .map_err(|e| e.to_string())
    });
    assert!(e.is_err());
}

#[test]
fn spec_deeply_nested_expression() {
    let depth = 100_000;
    let text = sagittal_text().replace(
        "hip_trunk = \"theta\"",
        &format!(
            "hip_trunk = \"{}theta{}\"",
            "(".repeat(depth),
            ")".repeat(depth)
        ),
    );
    let e = within(Duration::from_secs(30), move || {
        parse_spec(&text, None)
            .map(|_| ())
            .map_err(|e| e.to_string())
    })
    .expect_err("refused");
    assert!(e.contains("nest"), "{e}");
}

#[test]
fn spec_not_utf8_names_the_file() {
    let e = pdac_codegen::spec::load_spec(&bad("not_utf8.toml"))
        .expect_err("refused")
        .to_string();
    assert!(e.contains("not_utf8.toml"), "{e}");
}

#[test]
fn spec_override_with_non_finite_value_is_refused() {
    let path = root().join("robots/gorilla2/sagittal.toml");
    let spec = parse_spec(&sagittal_text(), Some(&path)).unwrap();
    let e = compile(spec, &[("beta".to_string(), f64::NAN)])
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("--set: the value NaN of 'beta' is not finite"),
        "{e}"
    );
}

#[test]
fn spec_override_that_makes_the_model_non_finite() {
    // A parameter set to 1e300 makes the interlock leave every limit: refused at compile time.
    let path = root().join("robots/gorilla2/sagittal.toml");
    let spec = parse_spec(&sagittal_text(), Some(&path)).unwrap();
    let e = compile(spec, &[("beta".to_string(), 1e300)])
        .expect_err("refused")
        .to_string();
    assert!(e.contains("ankle"), "{e}");
}

// ---------------------------------------------------------------------------------------------
// Runtime states
// ---------------------------------------------------------------------------------------------

mod runtime {
    use pdac_generated::gorilla2_lateral::{Params as LParams, PhaseA, PhaseB};
    use pdac_generated::gorilla2_sagittal::PhaseMain;
    use pdac_runtime::ReducedModel;
    use pdac_runtime::lateral::{self, Contact, Gain, LateralError, Options, Step};
    use pdac_runtime::sagittal::{self, SagittalError};

    fn sagittal() -> PhaseMain {
        PhaseMain::default()
    }

    fn make(s: &Step) -> (PhaseA, PhaseB) {
        let params = LParams {
            phi0: s.phi0,
            phi1: s.phi1,
            phi2: s.phi2,
            phi3: s.phi3,
            dl: s.dl,
            ..LParams::default()
        };
        (PhaseA { params }, PhaseB { params })
    }

    fn step() -> Step {
        let p = LParams::default();
        Step {
            phi0: p.phi0,
            phi1: p.phi1,
            phi2: p.phi2,
            phi3: p.phi3,
            dl: p.dl,
        }
    }

    fn options() -> Options {
        Options {
            gain: Gain::Paper,
            contact: Contact::Fixed,
            dl_scale: 0.15,
            dl_step: 1e-6,
        }
    }

    /// A constant with D + C < 0 somewhere in [−0.2, 0.2].
    fn too_low() -> f64 {
        let m = sagittal();
        let (_, c_min) = sagittal::separatrix(&m, -0.2, 0.2);
        c_min - 1.0
    }

    #[test]
    fn target_dynamics_below_the_separatrix_is_none() {
        let m = sagittal();
        let c = too_low();
        let (theta, _) = sagittal::separatrix(&m, -0.2, 0.2);
        assert!(m.d(theta) + c < 0.0);
        assert_eq!(m.f(theta, c), None);
        assert_eq!(m.f(0.0, f64::NAN), None);
        assert_eq!(m.f(f64::NAN, 1.0), None);
    }

    #[test]
    fn period_below_the_separatrix_is_unreachable() {
        let m = sagittal();
        let r = sagittal::period(&m, too_low(), -0.2, 0.2);
        assert!(matches!(r, Err(SagittalError::Unreachable { .. })), "{r:?}");
    }

    #[test]
    fn period_with_nan_arguments() {
        let m = sagittal();
        for (c, a, b) in [
            (f64::NAN, -0.2, 0.2),
            (1.0, f64::NAN, 0.2),
            (1.0, -0.2, f64::INFINITY),
        ] {
            assert_eq!(
                sagittal::period(&m, c, a, b),
                Err(SagittalError::BadArgument)
            );
        }
    }

    #[test]
    fn constant_for_period_with_bad_periods() {
        let m = sagittal();
        for t in [f64::NAN, -0.7, 0.0, f64::INFINITY] {
            let r = sagittal::constant_for_period(&m, -0.15, 0.15, t);
            assert_eq!(r, Err(SagittalError::BadArgument), "T = {t}");
        }
        let r = sagittal::constant_for_period(&m, f64::NAN, 0.15, 0.7);
        assert_eq!(r, Err(SagittalError::BadArgument));
    }

    #[test]
    fn desired_velocities_below_the_separatrix_is_none() {
        let m = sagittal();
        let theta = 0.0;
        let q = m.q(theta);
        let c = -m.d(theta) - 1.0;
        let v = sagittal::desired_joint_velocities(&m, c, 0, &q, theta, &[0.0, 10.0, 10.0]);
        assert_eq!(v, None);
    }

    #[test]
    fn desired_velocities_with_a_nan_joint_reading_is_none() {
        let m = sagittal();
        let theta = 0.05;
        let c = 1.0;
        let mut q = m.q(theta);
        for k in 0..3 {
            q[k] = f64::NAN;
            let v = sagittal::desired_joint_velocities(&m, c, 0, &q, theta, &[0.0, 10.0, 10.0]);
            assert_eq!(v, None, "NaN in joint {k}");
            q = m.q(theta);
        }
    }

    #[test]
    fn desired_velocities_with_a_nan_constant_is_none() {
        let m = sagittal();
        let theta = 0.05;
        let q = m.q(theta);
        let v = sagittal::desired_joint_velocities(&m, f64::NAN, 0, &q, theta, &[0.0, 10.0, 10.0]);
        assert_eq!(v, None);
    }

    #[test]
    fn step_angle_out_of_its_domain() {
        assert_eq!(sagittal::step_angle(f64::NAN, 0.5), None);
        assert_eq!(sagittal::step_angle(1.5, 0.5), None);
        assert_eq!(sagittal::step_angle(-0.1, 0.5), None);
        assert_eq!(sagittal::step_angle(0.1, 0.0), None);
    }

    #[test]
    fn interlock_inverse_of_nan_or_unreachable_values() {
        let m = sagittal();
        assert_eq!(m.theta_of(1, f64::NAN), None);
        assert_eq!(m.theta_of(1, f64::INFINITY), None);
        assert_eq!(m.theta_of(1, 100.0), None);
        assert_eq!(m.theta_of(7, 0.0), None);
    }

    #[test]
    fn stabilising_step_with_bad_bounds() {
        let m = sagittal();
        for theta_min in [f64::NAN, -0.1, 0.0, 1.0] {
            let r = sagittal::stabilising_step(&m, |_| 0.9, 1.0, 1.0, theta_min, 0.07);
            assert_eq!(r, Err(SagittalError::BadArgument), "θ_min {theta_min}");
        }
    }

    #[test]
    fn stabilising_step_with_nan_constants_or_gain_is_an_error() {
        let m = sagittal();
        for (gain, c_actual, c_desired) in [
            (0.9, f64::NAN, 1.0),
            (0.9, 1.0, f64::NAN),
            (f64::NAN, 1.0, 1.0),
        ] {
            let r = sagittal::stabilising_step(&m, |_| gain, c_actual, c_desired, 0.02, 0.07);
            assert!(r.is_err(), "{gain} {c_actual} {c_desired}: {r:?}");
        }
    }

    #[test]
    fn desired_velocities_with_a_nan_theta_is_none() {
        let m = sagittal();
        let q = m.q(0.05);
        for theta in [f64::NAN, f64::INFINITY] {
            let v = sagittal::desired_joint_velocities(&m, 1.0, 0, &q, theta, &[0.0, 10.0, 10.0]);
            assert_eq!(v, None, "θ = {theta}");
        }
        let v = sagittal::desired_joint_velocities(&m, 1.0, 0, &q, 0.05, &[0.0, f64::NAN, 10.0]);
        assert_eq!(v, None, "a NaN gain");
    }

    #[test]
    fn constant_after_impact_with_nan_velocity_or_gain_is_none() {
        let m = sagittal();
        assert_eq!(
            sagittal::constant_after_impact(&m, -0.1, 0.9, f64::NAN),
            None
        );
        assert_eq!(
            sagittal::constant_after_impact(&m, -0.1, f64::NAN, 1.0),
            None
        );
        assert_eq!(
            sagittal::constant_after_impact(&m, f64::NAN, 0.9, 1.0),
            None
        );
        assert_eq!(sagittal::periodicity_residual(&m, 0.1, f64::NAN, 1.0), None);
        assert!(sagittal::constant_after_impact(&m, -0.1, 0.9, 1.0).is_some());
    }

    #[test]
    fn nan_gain_or_constants_are_bad_arguments() {
        let m = sagittal();
        assert_eq!(
            sagittal::periodic_constant(&m, 0.1, f64::NAN),
            Err(SagittalError::BadArgument)
        );
        for (c_actual, c_desired) in [(f64::NAN, 1.0), (1.0, f64::NAN), (f64::INFINITY, 1.0)] {
            let r = sagittal::stabilising_step(&m, |_| 0.9, c_actual, c_desired, 0.02, 0.07);
            assert_eq!(r, Err(SagittalError::BadArgument), "{c_actual} {c_desired}");
        }
    }

    #[test]
    fn lateral_nan_angles_are_bad_arguments() {
        let o = options();
        for k in 0..5 {
            let mut s = step();
            match k {
                0 => s.phi0 = f64::NAN,
                1 => s.phi1 = f64::NAN,
                2 => s.phi2 = f64::NAN,
                3 => s.phi3 = f64::NAN,
                _ => s.dl = f64::NAN,
            }
            assert_eq!(lateral::dl_residual(&make, &s, &o), None, "field {k}");
            if k == 4 {
                // solve_dl and step solve for Δl: the step's own Δl is not read.
                continue;
            }
            let r = lateral::solve_dl(&make, &s, &o);
            assert!(
                matches!(
                    r,
                    Err(LateralError::BadArgument) | Err(LateralError::NoBracket)
                ),
                "field {k}: {r:?}"
            );
            assert!(lateral::step(&make, &s, &o).is_err(), "field {k}");
        }
    }

    #[test]
    fn lateral_phase_time_with_nan_or_unreachable_constant() {
        let (a, _) = make(&step());
        let s = step();
        assert_eq!(
            lateral::phase_time(&a, f64::NAN, s.phi0, s.phi1),
            Err(LateralError::BadArgument)
        );
        // At rest at φ₀ is the least constant: below it the pendulum never gets to φ₁.
        let c = lateral::rest_constant(&a, s.phi0) - 1.0;
        let r = lateral::phase_time(&a, c, s.phi0, s.phi1);
        assert!(r.is_err(), "{r:?}");
        assert_eq!(lateral::target_dynamics(&a, s.phi0, c), None);
    }

    #[test]
    fn lateral_contact_angles_out_of_their_domain() {
        assert_eq!(lateral::contact_angles(f64::NAN, 0.0, 0.16), None);
        assert_eq!(lateral::contact_angles(0.6, f64::NAN, 0.16), None);
        assert_eq!(lateral::contact_angles(0.6, 0.0, 0.0), None);
        assert_eq!(lateral::contact_angles(0.6, 0.7, 0.16), None);
        assert_eq!(lateral::contact_angles(0.6, 0.0, 5.0), None);
    }

    #[test]
    fn lateral_rocking_period_with_a_nan_amplitude() {
        let r = lateral::rocking_period(&make, &step(), f64::NAN, &options());
        assert!(r.is_err(), "{r:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// Fuzzing in CI (bounded): random and damaged inputs never panic
// ---------------------------------------------------------------------------------------------

/// Replaces `len` bytes at `at` of `text` by `junk` (clamped to the text).
fn damage(text: &str, at: usize, len: usize, junk: &str) -> String {
    let mut bytes = text.as_bytes().to_vec();
    let at = at % (bytes.len() + 1);
    let end = (at + len).min(bytes.len());
    bytes.splice(at..end, junk.bytes());
    String::from_utf8_lossy(&bytes).into_owned()
}

fn reference_urdf() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        std::fs::read_to_string(root().join("robots/gorilla2/sagittal.urdf")).expect("urdf")
    })
}

fn reference_spec() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(sagittal_text)
}

fn lateral_spec() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        std::fs::read_to_string(root().join("robots/gorilla2/lateral.toml")).expect("spec")
    })
}

/// The spec parser end to end on `text`: Ok or rendered errors, and the symbols of what parses.
fn spec_front_end(text: &str) {
    match parse_spec(text, Some(Path::new("fuzz.toml"))) {
        Ok(spec) => {
            let mut arena = Arena::new();
            let _ = spec.sym_table(&mut arena);
        }
        Err(e) => {
            let m = e.to_string();
            assert!(!m.is_empty());
        }
    }
}

/// The expression parser and its conversion on `text`; what parses prints and parses back.
fn expr_front_end(text: &str) {
    if let Ok(e) = parse_expr(text) {
        let shown = e.to_string();
        let again = parse_expr(&shown).unwrap_or_else(|err| panic!("{shown:?}: {err}"));
        assert_eq!(again.to_string(), shown);
        let mut arena = Arena::new();
        let _ = e.to_sym(&mut arena, &mut |n, a| Some(a.var(n)));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn fuzz_urdf_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = parse_urdf(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn fuzz_urdf_damaged(at in 0usize..5000, len in 0usize..16,
                         junk in "[<>/=\"' a-z0-9.eE+-]{0,10}") {
        let _ = parse_urdf(&damage(reference_urdf(), at, len, &junk));
    }

    #[test]
    fn fuzz_urdf_wrong_numbers(at in 0usize..5000, junk in "(nan|inf|-inf|1e999|-1|0|1e-300|x| )") {
        // A number somewhere replaced by a bad one: refused or accepted, never a panic, and
        // what is accepted has finite values only.
        let text = reference_urdf();
        let at = at % text.len();
        let Some(q) = text[at..].find('"').map(|k| at + k + 1) else { return Ok(()); };
        let Some(end) = text[q..].find('"').map(|k| q + k) else { return Ok(()); };
        let damaged = format!("{}{}{}", &text[..q], junk, &text[end..]);
        if let Ok(robot) = parse_urdf(&damaged) {
            for body in &robot.bodies {
                for part in &body.parts {
                    prop_assert!(part.inertial.mass.is_finite());
                    prop_assert!(part.inertial.inertia.iter().all(|v| v.is_finite()));
                }
            }
        }
    }

    #[test]
    fn fuzz_spec_random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        spec_front_end(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn fuzz_spec_damaged(at in 0usize..4000, len in 0usize..16,
                         junk in "[\\[\\]{}=\"'#a-z0-9.,+*/^() \n-]{0,10}", lateral in any::<bool>()) {
        let text = if lateral { lateral_spec() } else { reference_spec() };
        spec_front_end(&damage(text, at, len, &junk));
    }

    #[test]
    fn fuzz_expr_random_text(s in "\\PC{0,60}") {
        expr_front_end(&s);
    }

    #[test]
    fn fuzz_expr_grammar(s in "([-+*/^(), ]|theta|beta|sin|cos|sqrt|[0-9]|\\.|e|1e9|0)*") {
        expr_front_end(&s);
    }
}

#[test]
fn every_shipped_and_golden_urdf_is_ready_for_dynamics() {
    // The massless-joint and size checks refuse none of the robots pdac ships or is checked on.
    let mut paths = Vec::new();
    for dir in [
        "tests/data/golden",
        "tests/data/tree",
        "robots/gorilla2",
        "robots/compass",
        "robots/rabbit",
    ] {
        for entry in std::fs::read_dir(root().join(dir)).expect("dir") {
            let path = entry.expect("entry").path();
            if path.extension().is_some_and(|e| e == "urdf") {
                paths.push(path);
            }
        }
    }
    assert!(paths.len() >= 18, "{paths:?}");
    for path in paths {
        let robot = crate::common::load(&path);
        pdac_codegen::urdf::check_for_dynamics(&robot)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

#[test]
fn spec_whose_urdf_has_a_massless_moving_link() {
    let dir = scratch("massless");
    let urdf = std::fs::read_to_string(root().join("robots/gorilla2/sagittal.urdf")).unwrap();
    // Drop the trunk's <inertial>: hip_trunk then moves nothing.
    let start = urdf.find("<link name=\"trunk\"").expect("trunk link");
    let open = start + urdf[start..].find("<inertial>").expect("inertial");
    let close = open + urdf[open..].find("</inertial>").expect("end") + "</inertial>".len();
    let urdf = format!("{}{}", &urdf[..open], &urdf[close..]);
    std::fs::write(dir.join("sagittal.urdf"), urdf).unwrap();
    let path = dir.join("sagittal.toml");
    std::fs::write(&path, sagittal_text()).unwrap();
    let spec = pdac_codegen::spec::load_spec(&path).unwrap();
    let e = compile(spec, &[]).expect_err("refused").to_string();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        e.contains("sagittal.urdf") && e.contains("joint 'hip_trunk'") && e.contains("no mass"),
        "{e}"
    );
}

#[test]
fn spec_division_by_a_divisor_that_vanishes_in_the_range() {
    // A pole at θ = 0.1, inside [-0.35, 0.35], though M(θ) stays positive on most of it.
    let m = spec_refused(
        |t| {
            t.replace(
                "hip_trunk = \"theta\"",
                "hip_trunk = \"theta + 1e-9/(theta - 0.1)\"",
            )
        },
        &[
            "division by zero: the divisor 'theta - 0.1' vanishes at θ = 0.100000",
            "phase 'main'",
        ],
    );
    let line = sagittal_text()
        .lines()
        .position(|l| l.starts_with("hip_trunk"))
        .unwrap()
        + 1;
    assert!(m.contains(&format!("sagittal.toml:{line}:")), "{m}");
}

#[test]
fn spec_negative_power_of_a_vanishing_base() {
    spec_refused(
        |t| {
            t.replace(
                "hip_trunk = \"theta\"",
                "hip_trunk = \"theta + 1e-9*(theta - 0.2)^-2\"",
            )
        },
        &["division by zero: the divisor 'theta - 0.2' vanishes at θ = 0.200000"],
    );
}

/// cargo-fuzz found RustyXML (beneath urdf-rs) panicking on namespaces it cannot format: a
/// default namespace on an element, a name with an empty prefix, an unbound prefix. The
/// pre-scan first refused them; now urdf-rs reads a document rebuilt from the dynamics' tags
/// only, so namespaces (valid XML, which urdfdom ignores) never reach it: they load, the
/// namespaced parts left out, and nothing panics.
#[test]
fn urdf_namespaces_never_reach_the_xml_reader() {
    let robot = |inner: &str| {
        format!(
            r#"<?xml version="1.0"?><robot name="r" xmlns:xacro="http://ros.org/wiki/xacro">
  <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  {inner}
</robot>"#
        )
    };
    let weld = r#"<joint name="w" type="fixed"><parent link="a"/><child link="b"/></joint>"#;
    let (b1, b2, b4) = (
        format!(r#"<link name="b" xmlns="-1.57"/>{weld}"#),
        format!(r#"<link name="b" :upper="1"/>{weld}"#),
        format!(r#"<link name="b" bar:x="1"/>{weld}"#),
    );
    for (inner, links) in [
        (b1.as_str(), 2),
        (b2.as_str(), 2),
        (r#"<foo:link name="b"/>"#, 1),
        (b4.as_str(), 2),
        (
            r#"<material name="grey" xmlns="http://www.w3.org/2000/xmlns/"><color rgba="0.5 0.5 0.5 1"/></material>"#,
            1,
        ),
    ] {
        let parsed = pdac_codegen::parse_urdf(&robot(inner));
        let r = parsed.unwrap_or_else(|e| panic!("{inner}: {e}"));
        let names: usize = r.bodies.iter().map(|b| b.parts.len()).sum();
        assert_eq!(names, links, "{inner}");
    }
    // The input cargo-fuzz saved: refused or read, never a panic, never parser internals.
    let crash =
        std::fs::read(crate::common::root().join("tests/data/bad/fuzz_urdf_namespace.urdf"))
            .unwrap();
    let text = String::from_utf8_lossy(&crash);
    if let Err(e) = pdac_codegen::parse_urdf(&text) {
        assert!(!e.to_string().contains("xmlns/"), "{e}");
    }
}
