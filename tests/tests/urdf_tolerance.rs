//! Real URDFs as they come: strict about what the dynamics reads, tolerant about the rest.
//! Malformed visual and collision content, namespaced materials, a second `<axis>`, attributes
//! URDF does not have and unknown elements load with a warning naming the element and its line,
//! and the dynamics is exactly that of the clean file (urdfdom's reading: the first of each
//! element). Inertias no rigid body has are refused by default, evaluated as given or balanced
//! (MuJoCo's `balanceinertia`) on request. Inverted limits warn, and are refused where the
//! spec's range check uses them.

use pdac_codegen::dynamics::ParamMode;
use pdac_codegen::{InertiaPolicy, Robot, UrdfOptions, parse_urdf, parse_urdf_with};

use crate::common::derive;

/// A two-link arm; `link_extra` goes inside link `upper` (after its inertial), `joint_extra`
/// inside joint `elbow`, `top` at the top level, and `inertia` is the lower link's tensor.
fn arm(link_extra: &str, joint_extra: &str, top: &str, inertia: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="arm">
  {top}
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.004"/>
    </inertial>
    {link_extra}
  </link>
  <link name="lower">
    <inertial>
      <origin xyz="0.01 0 0.15" rpy="0.1 0 0"/>
      <mass value="1.5"/>
      <inertia {inertia}/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="lower"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    {joint_extra}
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
</robot>
"#
    )
}

const BOX: &str = r#"ixx="0.02" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.003""#;

fn clean() -> String {
    arm("", "", "", BOX)
}

/// M, G and C of a robot at a few states.
fn dynamics_at(robot: &Robot) -> Vec<f64> {
    let (arena, d) = derive(robot, ParamMode::Numeric);
    let mut e = d.evaluator(&arena);
    let mut out = Vec::new();
    for (q, qd) in [
        ([0.3, -0.7], [0.5, 1.1]),
        ([-1.2, 0.4], [-0.3, 0.2]),
        ([0.0, 1.5], [2.0, -1.0]),
    ] {
        let s = e.eval(&q, &qd).unwrap();
        out.extend(s.mass_matrix.into_iter().flatten());
        out.extend(s.gravity);
        out.extend(s.coriolis);
    }
    out
}

fn warned(robot: &Robot, needles: &[&str]) {
    assert!(
        robot
            .warnings
            .iter()
            .any(|w| needles.iter().all(|n| w.contains(n))),
        "no warning with {needles:?} in {:#?}",
        robot.warnings
    );
}

#[test]
fn what_dynamics_never_reads_warns_and_loads_the_same_model() {
    let plain = dynamics_at(&parse_urdf(&clean()).unwrap());
    assert!(parse_urdf(&clean()).unwrap().warnings.is_empty());
    let visual = r#"<visual>
      <origin xyz="0 0 0.2" rpy="0 0"/>
      <geometry><mesh filename="package://arm/upper.stl" scale="1 1 1 1"/></geometry>
      <material name="grey" xmlns="http://www.w3.org/2000/xmlns/"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
    <collision><geometry><cone radius="0.1" length="0.2"/></geometry></collision>
    <collision><geometry><box size="0.1 0.1"/></geometry></collision>
    <visual><geometry><cylinder radius="x" length="0.4"/></geometry></visual>"#;
    let top = r#"<material name="grey" xmlns:foo="urn:x"><color rgba="0.5 0.5 0.5 1"/></material>
  <gazebo reference="upper"><mu1>0.2</mu1></gazebo>
  <jiont name="typo"/>"#;
    // A second <axis> (urdfdom reads the first), an attribute URDF does not have, an element
    // that means nothing in a joint.
    let joint = r#"<axis xyz="0 0 1"/><dynamics damping="0.1" stiffness="3"/><hardware id="7"/>"#;
    let text = arm(visual, joint, top, BOX);
    let robot = parse_urdf(&text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(dynamics_at(&robot), plain, "the dynamics of the clean file");
    let line = |needle: &str| {
        text.lines()
            .position(|l| l.contains(needle))
            .map(|k| format!("line {},", k + 1))
            .unwrap()
    };
    warned(
        &robot,
        &[
            &line("scale=\"1 1 1 1\""),
            "link 'upper'",
            "visual/geometry/mesh scale=\"1 1 1 1\" is not three numbers",
        ],
    );
    warned(
        &robot,
        &[
            &line("origin xyz=\"0 0 0.2\" rpy=\"0 0\""),
            "visual/origin rpy",
        ],
    );
    warned(
        &robot,
        &[&line("<cone"), "collision/geometry/cone", "not a geometry"],
    );
    warned(&robot, &[&line("box size"), "size=\"0.1 0.1\""]);
    warned(
        &robot,
        &[&line("radius=\"x\""), "radius=\"x\" is not a number"],
    );
    warned(
        &robot,
        &[&line("<jiont"), "<jiont> is not part of a URDF robot model"],
    );
    warned(
        &robot,
        &[
            &line("<axis xyz=\"0 0 1\"/>"),
            "joint 'elbow'",
            "a second <axis>",
        ],
    );
    warned(
        &robot,
        &[&line("stiffness"), "attribute 'stiffness' is not URDF's"],
    );
    warned(
        &robot,
        &[
            &line("<hardware"),
            "<hardware> is not part of URDF's <joint>",
        ],
    );
    // The namespaced materials, the gazebo block: no warning (valid URDF extensions).
    assert!(
        !robot
            .warnings
            .iter()
            .any(|w| w.contains("material") || w.contains("gazebo") || w.contains("xmlns")),
        "{:#?}",
        robot.warnings
    );
}

#[test]
fn what_dynamics_reads_stays_strict() {
    // The same defects in the inertial or the joint are errors, at their place.
    for (link_extra, joint_extra, needle) in [
        (
            "",
            r#"<origin xyz="0 0" rpy="0 0 0"/>"#,
            "xyz=\"0 0\" is not three numbers",
        ),
        (
            "",
            r#"<mimic joint="shoulder" multiplier="two"/>"#,
            "multiplier=\"two\" is not a number",
        ),
    ] {
        // A first <origin> in the joint is replaced by the test's (the fixture's comes first
        // otherwise): build the joint without it.
        let text = arm(link_extra, joint_extra, "", BOX)
            .replace("    <origin xyz=\"0 0 0.4\" rpy=\"0 0 0\"/>\n", "");
        let err = parse_urdf(&text).map(|_| ()).unwrap_err().to_string();
        assert!(
            err.contains(needle) && err.contains("joint 'elbow'"),
            "{err}"
        );
    }
    // Attributes urdfdom requires, which urdf-rs would report as "missing field" without a
    // place.
    for (from, to, needle) in [
        (
            "<parent link=\"base\"/>",
            "<parent/>",
            "joint 'shoulder': <parent> has no link attribute",
        ),
        (
            "effort=\"10\" velocity=\"5\"/>\n  </joint>\n</robot>",
            "/>\n  </joint>\n</robot>",
            "joint 'elbow': <limit> has no effort, velocity attributes",
        ),
        (
            r#"ixy="0" ixz="0" iyy="0.03""#,
            r#"iyy="0.03""#,
            "<inertial/inertia> has no ixy, ixz",
        ),
        (
            "<link name=\"base\"/>",
            "<link/>",
            "a <link> has no name attribute",
        ),
    ] {
        let text = clean().replacen(from, to, 1);
        assert_ne!(text, clean(), "{from}");
        let err = parse_urdf(&text).map(|_| ()).unwrap_err().to_string();
        assert!(err.contains(needle) && err.contains("line "), "{err}");
    }
    let text = clean().replace("<mass value=\"2\"/>", "<mass value=\"2 kg\"/>");
    let err = parse_urdf(&text).map(|_| ()).unwrap_err().to_string();
    assert!(
        err.contains("link 'upper'") && err.contains("inertial/mass value=\"2 kg\""),
        "{err}"
    );
}

/// 1 + 1 < 3 (×0.01): the triangle inequality fails, as in CAD exports.
const CAD: &str = r#"ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.03""#;

#[test]
fn inertias_no_body_has_are_refused_kept_or_balanced_on_request() {
    let text = arm("", "", "", CAD);
    let err = parse_urdf(&text).map(|_| ()).unwrap_err().to_string();
    assert!(
        err.contains("link 'lower'")
            && err.contains("triangle inequality")
            && err.contains("as-given"),
        "{err}"
    );

    let lower = |r: &Robot| {
        r.bodies
            .iter()
            .flat_map(|b| &b.parts)
            .find(|p| p.link == "lower")
            .unwrap()
            .inertial
            .inertia
    };
    let given = parse_urdf_with(
        &text,
        &UrdfOptions {
            inertia: InertiaPolicy::AsGiven,
            ..UrdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!(lower(&given), [0.01, 0.0, 0.0, 0.01, 0.0, 0.03]);
    warned(
        &given,
        &["link 'lower'", "triangle inequality", "evaluated as given"],
    );

    let balanced = parse_urdf_with(
        &text,
        &UrdfOptions {
            inertia: InertiaPolicy::Balance,
            ..UrdfOptions::default()
        },
    )
    .unwrap();
    let mean = (0.01 + 0.01 + 0.03) / 3.0;
    assert_eq!(lower(&balanced), [mean, 0.0, 0.0, mean, 0.0, mean]);
    warned(&balanced, &["link 'lower'", "balanced", "balanceinertia"]);

    // The balanced model is the clean model with the balanced tensor, term by term.
    let by_hand = arm(
        "",
        "",
        "",
        &format!(r#"ixx="{mean}" ixy="0" ixz="0" iyy="{mean}" iyz="0" izz="{mean}""#),
    );
    assert_eq!(
        dynamics_at(&balanced),
        dynamics_at(&parse_urdf(&by_hand).unwrap())
    );
    // A tensor that is fine is never changed by the balance.
    let fine = parse_urdf_with(
        &clean(),
        &UrdfOptions {
            inertia: InertiaPolicy::Balance,
            ..UrdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!(lower(&fine), [0.02, 0.001, 0.0, 0.02, 0.0, 0.003]);
    assert!(fine.warnings.is_empty());
}

#[test]
fn limits_that_mean_nothing_warn() {
    let text = clean().replace(
        r#"<limit lower="-2" upper="2" effort="10" velocity="5"/>
  </joint>
</robot>"#,
        r#"<limit lower="2" upper="-2" effort="-10" velocity="-5"/>
  </joint>
</robot>"#,
    );
    let robot = parse_urdf(&text).unwrap_or_else(|e| panic!("{e}"));
    warned(
        &robot,
        &["joint 'elbow'", "lower limit 2 above its upper limit -2"],
    );
    warned(&robot, &["joint 'elbow'", "effort limit -10"]);
    warned(&robot, &["joint 'elbow'", "velocity limit -5"]);
}

/// Links that never move (the root, and what fixed joints weld to it: a camera on the base) enter
/// no entry of a fixed-base M, G or C: a tensor no body has there is a warning, not a refusal.
/// Real quadrupeds' files give their root 1e-6 in every entry (moments 0, 0, 3e-6).
#[test]
fn inertias_of_links_that_never_move_only_warn() {
    let junk = r#"ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6""#;
    let text = clean().replace(
        r#"<link name="base"/>"#,
        &format!(
            r#"<link name="base"><inertial><mass value="1e-6"/><inertia {junk}/></inertial></link>
  <link name="camera"><inertial><mass value="0.1"/><inertia {CAD}/></inertial></link>
  <joint name="camera_fixed" type="fixed"><parent link="base"/><child link="camera"/></joint>"#
        ),
    );
    let robot = parse_urdf(&text).unwrap_or_else(|e| panic!("{e}"));
    warned(&robot, &["link 'base'", "never moves"]);
    warned(&robot, &["link 'camera'", "never moves"]);
    assert!(
        robot.warnings.iter().all(|w| !w.contains("0.0000000")),
        "tiny numbers in scientific notation: {:#?}",
        robot.warnings
    );
    assert_eq!(
        dynamics_at(&robot),
        dynamics_at(&parse_urdf(&clean()).unwrap())
    );
    // The same tensor on a link that moves is refused.
    let moving = arm("", "", "", junk);
    let err = parse_urdf(&moving).map(|_| ()).unwrap_err().to_string();
    assert!(err.contains("link 'lower'") && err.contains("e-6"), "{err}");
}

/// A mimic tag naming a joint that does not exist is refused when mimics couple, and ignored
/// (with a warning) when mimic joints are independent.
#[test]
fn mimic_tags_are_ignored_when_mimic_joints_are_independent() {
    let text = arm("", r#"<mimic joint="nowhere" multiplier="2"/>"#, "", BOX);
    let err = parse_urdf(&text).map(|_| ()).unwrap_err().to_string();
    assert!(err.contains("mimics 'nowhere'"), "{err}");
    let robot = parse_urdf_with(
        &text,
        &UrdfOptions {
            ignore_mimics: true,
            ..UrdfOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(robot.mimics.is_empty());
    warned(&robot, &["1 <mimic> tag ignored"]);
}

/// What the XML reader beneath urdf-rs would misread or report without a place, caught by the
/// pre-scan at the place in the file: a hidden character in a name (a terminal escape, a
/// text-direction override), an attribute given twice, a quaternion that is not one; a scaled
/// quaternion is read normalised (as the rotation it stands for), and character references in
/// numbers are read as the XML reader reads them.
#[test]
fn the_xml_reader_sees_only_what_the_prescan_passed() {
    for (from, to, needle) in [
        ("name=\"elbow\"", "name=\"el&#x9b;2Jbow\"", "U+009B"),
        ("name=\"elbow\"", "name=\"el&#x202e;bow\"", "U+202E"),
        (
            "<robot name=\"arm\">",
            "<robot name=\"arm&#27;[2J\">",
            "U+001B",
        ),
        (
            "<mass value=\"2\"/>",
            "<mass value=\"2\" value=\"-1\"/>",
            "<mass> has the attribute 'value' twice",
        ),
    ] {
        let text = clean().replacen(from, to, 1);
        assert_ne!(text, clean());
        let err = parse_urdf(&text).map(|_| ()).unwrap_err().to_string();
        assert!(err.contains(needle) && err.contains("line "), "{err}");
        assert!(
            !err.contains("Line: "),
            "no position in a rebuilt document: {err}"
        );
    }
    // quat_xyzw (URDF 1.1): a scaled quaternion is the rotation it stands for.
    let rotated = |orientation: &str| {
        clean()
            .replace(
                "<robot name=\"arm\">",
                "<robot name=\"arm\" version=\"1.1\">",
            )
            .replace(
                "<origin xyz=\"0 0 0.4\" rpy=\"0 0 0\"/>",
                &format!("<origin xyz=\"0 0 0.4\" {orientation}/>"),
            )
    };
    let by_rpy = dynamics_at(&parse_urdf(&rotated("rpy=\"0.5 0 0\"")).unwrap());
    let unit = format!("quat_xyzw=\"{} 0 0 {}\"", 0.25f64.sin(), 0.25f64.cos());
    let scaled = format!(
        "quat_xyzw=\"{} 0 0 {}\"",
        1e200 * 0.25f64.sin(),
        1e200 * 0.25f64.cos()
    );
    for q in [unit, scaled] {
        let got = dynamics_at(&parse_urdf(&rotated(&q)).unwrap_or_else(|e| panic!("{q}: {e}")));
        for (a, b) in got.iter().zip(&by_rpy) {
            assert!((a - b).abs() < 1e-12, "{q}: {a} vs {b}");
        }
    }
    for (q, needle) in [
        ("quat_xyzw=\"0 0 0 0\"", "not four finite numbers"),
        ("quat_xyzw=\"nan 0 0 1\"", "not four finite numbers"),
        ("quat_xyzw=\"1 0 0\"", "not four finite numbers"),
        (
            "rpy=\"0 0 0\" quat_xyzw=\"0 0 0 1\"",
            "both rpy and quat_xyzw",
        ),
    ] {
        let err = parse_urdf(&rotated(q)).map(|_| ()).unwrap_err().to_string();
        assert!(
            err.contains(needle) && err.contains("joint 'elbow'"),
            "{q}: {err}"
        );
    }
    // &#50; is "2": the same model.
    let refs = clean().replace("<mass value=\"2\"/>", "<mass value=\"&#50;\"/>");
    assert_eq!(
        dynamics_at(&parse_urdf(&refs).unwrap()),
        dynamics_at(&parse_urdf(&clean()).unwrap())
    );
}
