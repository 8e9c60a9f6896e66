//! The URDF front end: what it refuses (each message naming the offending link or joint) and
//! the trees it builds from what it accepts.

use pdac_codegen::model::{JointKind, Mimic, NamedPose, Pose, Robot};
use pdac_codegen::{UrdfError, load_urdf, parse_urdf};
use proptest::prelude::*;

/// The message of the refusal of `xml`; fails the test if `xml` is accepted.
fn refusal(xml: &str) -> String {
    match parse_urdf(xml) {
        Ok(robot) => panic!("accepted: {robot:#?}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts that `xml` is refused with a message containing every one of `needles`.
#[track_caller]
fn assert_refused(xml: &str, needles: &[&str]) -> String {
    let message = refusal(xml);
    for needle in needles {
        assert!(
            message.contains(needle),
            "message lacks {needle:?}:\n{message}"
        );
    }
    message
}

fn accept(xml: &str) -> Robot {
    match parse_urdf(xml) {
        Ok(robot) => robot,
        Err(e) => panic!("refused:\n{e}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Refusals
// ---------------------------------------------------------------------------------------------

#[test]
fn floating_joint() {
    let xml = r#"
        <robot name="r">
          <link name="world"/>
          <link name="trunk"/>
          <joint name="free" type="floating">
            <parent link="world"/><child link="trunk"/>
          </joint>
        </robot>"#;
    let m = assert_refused(xml, &["joint 'free' is floating"]);
    assert_eq!(
        m,
        "joint 'free' is floating: floating and planar joints are not supported yet"
    );
    assert!(matches!(
        parse_urdf(xml),
        Err(UrdfError::FloatingOrPlanar { .. })
    ));
}

#[test]
fn planar_joint() {
    let xml = r#"
        <robot name="r">
          <link name="world"/>
          <link name="sled"/>
          <joint name="slide2d" type="planar">
            <parent link="world"/><child link="sled"/>
            <axis xyz="0 0 1"/>
          </joint>
        </robot>"#;
    assert_refused(
        xml,
        &["joint 'slide2d' is planar: floating and planar joints are not supported yet"],
    );
}

#[test]
fn spherical_joint() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="ball" type="spherical"><parent link="a"/><child link="b"/></joint>
        </robot>"#;
    assert_refused(xml, &["joint 'ball' is spherical", "not supported"]);
}

#[test]
fn link_with_two_parents() {
    // a -> b -> c and a -> c: a kinematic loop.
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/><link name="c"/>
          <joint name="ab" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="bc" type="continuous"><parent link="b"/><child link="c"/></joint>
          <joint name="ac" type="continuous"><parent link="a"/><child link="c"/></joint>
        </robot>"#;
    assert_refused(xml, &["link 'c'", "'bc'", "'ac'", "loop"]);
}

#[test]
fn closed_loop_cut_off_from_the_root() {
    // Every link has one parent joint, but x and y only hold each other.
    let xml = r#"
        <robot name="r">
          <link name="base"/><link name="x"/><link name="y"/>
          <joint name="xy" type="continuous"><parent link="x"/><child link="y"/></joint>
          <joint name="yx" type="continuous"><parent link="y"/><child link="x"/></joint>
        </robot>"#;
    assert_refused(xml, &["'xy'", "'yx'", "'x'", "'y'", "loop"]);
}

#[test]
fn several_roots() {
    let xml = r#"
        <robot name="r">
          <link name="base"/><link name="arm"/><link name="stray"/>
          <joint name="shoulder" type="continuous"><parent link="base"/><child link="arm"/></joint>
        </robot>"#;
    let m = assert_refused(xml, &["several root links", "'base'", "'stray'"]);
    assert!(!m.contains("'arm'"), "{m}");
}

#[test]
fn missing_parent_link() {
    let xml = r#"
        <robot name="r">
          <link name="shin"/>
          <joint name="knee" type="continuous"><parent link="thigh"/><child link="shin"/></joint>
        </robot>"#;
    assert_refused(xml, &["joint 'knee'", "parent link 'thigh'", "not defined"]);
}

#[test]
fn missing_child_link() {
    let xml = r#"
        <robot name="r">
          <link name="thigh"/>
          <joint name="knee" type="continuous"><parent link="thigh"/><child link="shin"/></joint>
        </robot>"#;
    assert_refused(xml, &["joint 'knee'", "child link 'shin'", "not defined"]);
}

#[test]
fn duplicate_link() {
    let xml = r#"
        <robot name="r">
          <link name="base"/><link name="arm"/><link name="arm"/>
          <joint name="shoulder" type="continuous"><parent link="base"/><child link="arm"/></joint>
        </robot>"#;
    assert_refused(xml, &["link 'arm' is defined more than once"]);
}

#[test]
fn duplicate_joint() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/><link name="c"/>
          <joint name="j" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="j" type="continuous"><parent link="b"/><child link="c"/></joint>
        </robot>"#;
    assert_refused(xml, &["joint 'j' is defined more than once"]);
}

#[test]
fn joint_from_a_link_to_itself() {
    let xml = r#"
        <robot name="r">
          <link name="a"/>
          <joint name="spin" type="continuous"><parent link="a"/><child link="a"/></joint>
        </robot>"#;
    assert_refused(xml, &["joint 'spin'", "'a'", "both parent and child"]);
}

#[test]
fn no_links() {
    assert_refused(r#"<robot name="empty"></robot>"#, &["no links"]);
}

#[test]
fn negative_mass() {
    let xml = r#"
        <robot name="r">
          <link name="ghost">
            <inertial>
              <mass value="-1.5"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
            </inertial>
          </link>
        </robot>"#;
    assert_refused(xml, &["link 'ghost'", "mass -1.5"]);
}

#[test]
fn nan_mass() {
    let xml = r#"
        <robot name="r">
          <link name="ghost">
            <inertial>
              <mass value="NaN"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
            </inertial>
          </link>
        </robot>"#;
    assert_refused(xml, &["link 'ghost'", "mass NaN"]);
}

#[test]
fn non_finite_inertia() {
    let xml = r#"
        <robot name="r">
          <link name="blob">
            <inertial>
              <mass value="1"/>
              <inertia ixx="1" ixy="inf" ixz="0" iyy="1" iyz="0" izz="1"/>
            </inertial>
          </link>
        </robot>"#;
    assert_refused(xml, &["link 'blob'", "non-finite inertia"]);
}

#[test]
fn inertia_not_positive_semi_definite() {
    // Positive diagonal, but the off-diagonal term makes an eigenvalue negative (1 - 2 = -1).
    let xml = r#"
        <robot name="r">
          <link name="base"/>
          <joint name="j" type="continuous"><parent link="base"/><child link="warped"/></joint>
          <link name="warped">
            <inertial>
              <mass value="1"/>
              <inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/>
            </inertial>
          </link>
        </robot>"#;
    assert_refused(xml, &["link 'warped'", "not positive semi-definite"]);
    assert!(matches!(
        parse_urdf(xml),
        Err(UrdfError::NotPositiveSemiDefinite { .. })
    ));
}

#[test]
fn inertia_breaking_the_triangle_inequality() {
    // Positive definite, but izz > ixx + iyy: no mass distribution has these moments. (On a
    // link that moves: the root's inertia enters no dynamics, and only warns.)
    let xml = r#"
        <robot name="r">
          <link name="base"/>
          <joint name="j" type="continuous"><parent link="base"/><child link="impossible"/></joint>
          <link name="impossible">
            <inertial>
              <mass value="1"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/>
            </inertial>
          </link>
        </robot>"#;
    assert_refused(xml, &["link 'impossible'", "triangle inequality"]);
    assert!(matches!(
        parse_urdf(xml),
        Err(UrdfError::TriangleInequality { .. })
    ));
}

#[test]
fn degenerate_inertias_are_accepted() {
    // A point mass (zero tensor) and a thin rod (0, I, I) sit on the boundary and are valid.
    let xml = r#"
        <robot name="r">
          <link name="point"><inertial><mass value="1"/>
            <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
          <link name="rod"><inertial><mass value="1"/>
            <inertia ixx="0" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.25"/></inertial></link>
          <joint name="j" type="fixed"><parent link="point"/><child link="rod"/></joint>
        </robot>"#;
    accept(xml);
}

#[test]
fn zero_axis() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="hinge" type="continuous">
            <parent link="a"/><child link="b"/>
            <axis xyz="0 0 0"/>
          </joint>
        </robot>"#;
    assert_refused(xml, &["joint 'hinge'", "axis (0, 0, 0)"]);
}

#[test]
fn mimic_joint_is_a_coupling() {
    let xml = r#"
        <robot name="r">
          <link name="palm"/><link name="left"/><link name="right"/>
          <joint name="finger_l" type="continuous"><parent link="palm"/><child link="left"/></joint>
          <joint name="finger_r" type="continuous">
            <parent link="palm"/><child link="right"/>
            <mimic joint="finger_l" multiplier="-1" offset="0.25"/>
          </joint>
        </robot>"#;
    let robot = accept(xml);
    assert_eq!(robot.joint_names(), ["finger_l", "finger_r"]);
    assert_eq!(robot.independent_joint_names(), ["finger_l"]);
    assert_eq!(
        robot.mimics,
        [Mimic {
            joint: "finger_r".into(),
            leader: "finger_l".into(),
            multiplier: -1.0,
            offset: 0.25,
        }]
    );
    assert!(robot.warnings.is_empty());
}

/// Links a, b, … (`links` of them) with b under a continuous joint `j1` on a, then the joints
/// `extra` (URDF text).
fn two_joints(links: usize, extra: &str) -> String {
    let links: String = (b'a'..b'a' + links as u8)
        .map(|c| format!("<link name=\"{}\"/>", c as char))
        .collect();
    format!(
        r#"<robot name="r">{links}
             <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
             {extra}</robot>"#
    )
}

#[test]
fn mimic_of_an_unknown_joint() {
    let xml = two_joints(
        3,
        r#"<joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="ghost"/></joint>"#,
    );
    let m = assert_refused(&xml, &[]);
    assert_eq!(
        m,
        "joint 'j2' mimics 'ghost', which is not a joint of the URDF (with independent mimic \
         joints, the tag is ignored)"
    );
    assert!(matches!(
        parse_urdf(&xml),
        Err(UrdfError::MimicOfUnknownJoint { .. })
    ));
}

#[test]
fn mimic_of_a_fixed_joint() {
    let xml = two_joints(
        4,
        r#"<joint name="weld" type="fixed"><parent link="b"/><child link="c"/></joint>
           <joint name="j2" type="continuous"><parent link="c"/><child link="d"/>
             <mimic joint="weld"/></joint>"#,
    );
    let m = assert_refused(&xml, &[]);
    assert_eq!(
        m,
        "joint 'j2' mimics 'weld', which is a fixed joint: a mimic joint must follow a revolute, \
         continuous or prismatic joint"
    );
    assert!(matches!(
        parse_urdf(&xml),
        Err(UrdfError::MimicOfFixedJoint { .. })
    ));
}

#[test]
fn mimic_cycle_of_two_joints_and_of_one() {
    let xml = two_joints(
        4,
        r#"<joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="j3"/></joint>
           <joint name="j3" type="continuous"><parent link="c"/><child link="d"/>
             <mimic joint="j2"/></joint>"#,
    );
    let m = assert_refused(&xml, &[]);
    assert_eq!(
        m,
        "joints 'j2', 'j3' mimic each other in a cycle ('j2' mimics 'j3' mimics 'j2'): one of \
         them must be independent"
    );
    assert!(matches!(
        parse_urdf(&xml),
        Err(UrdfError::MimicCycle { .. })
    ));
    let xml = two_joints(
        3,
        r#"<joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="j2"/></joint>"#,
    );
    assert_refused(
        &xml,
        &["joints 'j2' mimic each other in a cycle ('j2' mimics 'j2')"],
    );
}

#[test]
fn mimic_with_a_non_finite_multiplier() {
    let xml = two_joints(
        3,
        r#"<joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
             <mimic joint="j1" multiplier="inf" offset="1"/></joint>"#,
    );
    assert_refused(
        &xml,
        &["joint 'j2' mimics 'j1' with multiplier inf and offset 1: both must be finite"],
    );
}

#[test]
fn mimic_on_a_fixed_joint_is_ignored_with_a_warning() {
    let xml = two_joints(
        3,
        r#"<joint name="weld" type="fixed"><parent link="b"/><child link="c"/>
             <mimic joint="nowhere"/></joint>"#,
    );
    let robot = accept(&xml);
    assert!(robot.mimics.is_empty());
    assert_eq!(
        robot.warnings,
        ["joint 'weld' is fixed: its <mimic joint=\"nowhere\"> means nothing and is ignored"]
    );
}

#[test]
fn bad_number_in_xyz() {
    // urdf-rs drops the unparsable token and reads (1, 2, 3).
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="elbow" type="fixed">
            <parent link="a"/><child link="b"/>
            <origin xyz="1 x 2 3" rpy="0 0 0"/>
          </joint>
        </robot>"#;
    assert_refused(
        xml,
        &[
            "joint 'elbow'",
            "origin",
            "xyz=\"1 x 2 3\"",
            "three numbers",
        ],
    );

    // With two numbers left urdf-rs does complain, without naming the joint; we do.
    let xml = xml.replace("1 x 2 3", "1 x 2");
    assert_refused(&xml, &["joint 'elbow'", "xyz=\"1 x 2\""]);
}

#[test]
fn bad_number_in_inertial_rpy_and_wrong_count() {
    let xml = r#"
        <robot name="r">
          <link name="shin">
            <inertial>
              <origin xyz="0 0 0" rpy="0 0 0.1 0.2"/>
              <mass value="1"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
            </inertial>
          </link>
          <link name="foot"/>
          <joint name="ankle" type="continuous">
            <parent link="shin"/><child link="foot"/>
            <axis xyz="0,1,0"/>
          </joint>
        </robot>"#;
    // Both problems are reported, one per line.
    let m = assert_refused(
        xml,
        &[
            "link 'shin'",
            "inertial/origin rpy=\"0 0 0.1 0.2\"",
            "joint 'ankle'",
            "axis xyz",
        ],
    );
    assert_eq!(m.lines().count(), 2, "{m}");
}

#[test]
fn commented_out_garbage_is_ignored() {
    let xml = r#"<?xml version="1.0"?>
        <!-- <origin xyz="not numbers"/> -->
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="j" type="fixed">
            <parent link="a"/><child link="b"/>
            <!-- old: <origin xyz="1 x 2 3"/> -->
            <origin xyz=" 1  2 3 " rpy='0 0 1e-3'/>
          </joint>
        </robot>"#;
    let robot = accept(xml);
    assert_eq!(robot.bodies[0].parts[1].chain[0].pose.xyz, [1.0, 2.0, 3.0]);
}

#[test]
fn non_finite_origin() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="wrist" type="continuous">
            <parent link="a"/><child link="b"/>
            <origin xyz="0 inf 0" rpy="0 0 NaN"/>
          </joint>
        </robot>"#;
    assert_refused(xml, &["joint 'wrist'", "non-finite origin"]);
}

#[test]
fn limits_lower_above_upper_are_a_warning() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="hip" type="revolute">
            <parent link="a"/><child link="b"/>
            <limit lower="1.0" upper="-1.0" effort="10" velocity="1"/>
          </joint>
        </robot>"#;
    // Irrelevant to M, G and C: a warning here, refused where limits are used (the spec's
    // range check; `tests/tests/urdf_tolerance.rs`).
    let robot = pdac_codegen::parse_urdf(xml).expect("loads");
    assert!(
        robot
            .warnings
            .iter()
            .any(|w| w.contains("joint 'hip'")
                && w.contains("lower limit 1 above its upper limit -1")),
        "{:?}",
        robot.warnings
    );
}

#[test]
fn prismatic_with_non_finite_limits() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="slide" type="prismatic">
            <parent link="a"/><child link="b"/>
            <limit lower="-inf" upper="0.5" effort="10" velocity="1"/>
          </joint>
        </robot>"#;
    assert_refused(xml, &["joint 'slide'", "non-finite limits"]);
}

#[test]
fn revolute_without_limit() {
    // urdf-rs would silently give this joint the limits [0, 0].
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="hip" type="revolute"><parent link="a"/><child link="b"/></joint>
        </robot>"#;
    assert_refused(xml, &["joint 'hip' is revolute but has no <limit"]);
}

#[test]
fn quaternion_before_urdf_1_1() {
    // URDF 1.0 (no version attribute) ignores quat_xyzw; so would urdf-rs, silently.
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/>
          <joint name="mount" type="fixed">
            <parent link="a"/><child link="b"/>
            <origin xyz="0 0 0" quat_xyzw="0 0 0.7071 0.7071"/>
          </joint>
        </robot>"#;
    assert_refused(xml, &["joint 'mount'", "quat_xyzw", "version"]);
    // Declared as 1.1 it is honoured.
    let robot = accept(&xml.replace(r#"<robot name="r">"#, r#"<robot name="r" version="1.1">"#));
    let yaw = robot.bodies[0].parts[1].chain[0].pose.rpy[2];
    assert!((yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-3, "{yaw}");
}

#[test]
fn not_a_robot() {
    assert_refused(
        r#"<sdf version="1.6"><model name="m"/></sdf>"#,
        &["<sdf>", "<robot>"],
    );
    assert!(matches!(parse_urdf("<robot"), Err(UrdfError::Xml(_))));
    assert!(matches!(parse_urdf(""), Err(UrdfError::Xml(_))));
}

#[test]
fn every_problem_is_reported() {
    let xml = r#"
        <robot name="r">
          <link name="base"/>
          <link name="heavy">
            <inertial>
              <mass value="-2"/>
              <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="5"/>
            </inertial>
          </link>
          <link name="tip"/>
          <joint name="j1" type="floating"><parent link="base"/><child link="heavy"/></joint>
          <joint name="j2" type="continuous">
            <parent link="heavy"/><child link="tip"/>
            <axis xyz="0 0 0"/>
            <mimic joint="ghost"/>
          </joint>
        </robot>"#;
    let err = parse_urdf(xml).expect_err("refused");
    let UrdfError::Many(errors) = &err else {
        panic!("not Many: {err:?}")
    };
    assert_eq!(errors.len(), 5, "{err}");
    let m = err.to_string();
    for needle in [
        "link 'heavy' has mass -2",
        "link 'heavy' has principal moments",
        "joint 'j1' is floating",
        "joint 'j2' mimics 'ghost', which is not a joint",
        "joint 'j2' has axis",
    ] {
        assert!(m.contains(needle), "lacks {needle:?}:\n{m}");
    }
    assert_eq!(m.lines().count(), 5, "{m}");
}

#[test]
fn load_urdf_names_the_path() {
    let missing = std::path::Path::new("/nonexistent/robot.urdf");
    let e = load_urdf(missing).expect_err("refused");
    assert!(matches!(e, UrdfError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/robot.urdf"), "{e}");

    let dir = std::env::temp_dir().join(format!("pdac-urdf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("bad.urdf");
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/><link name="c"/>
          <joint name="j" type="floating"><parent link="a"/><child link="b"/></joint>
          <joint name="k" type="planar"><parent link="b"/><child link="c"/></joint>
        </robot>"#;
    std::fs::write(&path, xml).expect("write");
    let e = load_urdf(&path).expect_err("refused");
    let _ = std::fs::remove_dir_all(&dir);
    let m = e.to_string();
    assert_eq!(m.lines().count(), 2, "{m}");
    for line in m.lines() {
        assert!(
            line.starts_with(&format!("{}: joint '", path.display())),
            "{m}"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// No input makes the front end panic.
    #[test]
    fn never_panics_on_arbitrary_text(s in "\\PC{0,200}") {
        let _ = parse_urdf(&s);
    }

    /// Nor does a golden URDF with a stretch of it replaced by something arbitrary.
    #[test]
    fn never_panics_on_damaged_urdf(at in 0usize..4000, len in 0usize..20, junk in "[<>/=\"' a-z0-9.!-]{0,12}") {
        let xml = std::fs::read_to_string(golden("chain3.urdf")).expect("golden file");
        let mut bytes = xml.into_bytes();
        let at = at.min(bytes.len());
        let end = (at + len).min(bytes.len());
        bytes.splice(at..end, junk.bytes());
        let damaged = String::from_utf8_lossy(&bytes);
        let _ = parse_urdf(&damaged);
    }
}

// ---------------------------------------------------------------------------------------------
// Accepted trees
// ---------------------------------------------------------------------------------------------

/// A link with some inertial data, so that parts are distinguishable.
const INERTIAL: &str = r#"<inertial><origin xyz="0 0 0.1"/><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>"#;

#[test]
fn tree_bodies_in_depth_first_file_order() {
    // trunk has two branches, the left one listed first in the file; the right hip's joint
    // comes before the left knee's in the file, but depth-first the left leg comes first.
    let xml = r#"
        <robot name="biped">
          <link name="trunk"/>
          <link name="l_thigh"/><link name="l_shin"/>
          <link name="r_thigh"/><link name="r_shin"/>
          <joint name="l_hip" type="revolute">
            <parent link="trunk"/><child link="l_thigh"/>
            <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
          </joint>
          <joint name="r_hip" type="revolute">
            <parent link="trunk"/><child link="r_thigh"/>
            <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
          </joint>
          <joint name="l_knee" type="continuous">
            <parent link="l_thigh"/><child link="l_shin"/><axis xyz="0 1 0"/>
          </joint>
          <joint name="r_knee" type="prismatic">
            <parent link="r_thigh"/><child link="r_shin"/><axis xyz="0 0 1"/>
            <limit lower="-0.1" upper="0" effort="1" velocity="1"/>
          </joint>
        </robot>"#;
    let robot = accept(xml);
    assert_eq!(robot.name, "biped");
    assert_eq!(robot.dof(), 4);
    assert_eq!(robot.joint_names(), ["l_hip", "l_knee", "r_hip", "r_knee"]);
    let names: Vec<&str> = robot.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["trunk", "l_thigh", "l_shin", "r_thigh", "r_shin"]);
    let parents: Vec<Option<usize>> = robot.bodies.iter().map(|b| b.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), Some(0), Some(3)]);
    assert!(robot.bodies[0].joint.is_none());
    let kinds: Vec<JointKind> = robot.joints().map(|j| j.kind).collect();
    assert_eq!(
        kinds,
        [
            JointKind::Revolute {
                lower: -1.0,
                upper: 1.0
            },
            JointKind::Continuous,
            JointKind::Revolute {
                lower: -1.0,
                upper: 1.0
            },
            JointKind::Prismatic {
                lower: -0.1,
                upper: 0.0
            },
        ]
    );
    // A root that is not the first link in the file.
    let xml = r#"
        <robot name="r">
          <link name="tip"/><link name="base"/>
          <joint name="j" type="continuous"><parent link="base"/><child link="tip"/></joint>
        </robot>"#;
    let robot = accept(xml);
    assert_eq!(robot.bodies[0].name, "base");
    assert_eq!(robot.bodies[1].name, "tip");
}

#[test]
fn fixed_joint_merges_child_into_parent_body() {
    let xml = format!(
        r#"
        <robot name="r">
          <link name="pelvis">{INERTIAL}</link>
          <link name="imu">{INERTIAL}</link>
          <link name="battery">{INERTIAL}</link>
          <joint name="imu_mount" type="fixed">
            <parent link="pelvis"/><child link="imu"/>
            <origin xyz="0.1 0 0.2" rpy="0 0 1.5"/>
          </joint>
          <joint name="battery_mount" type="fixed">
            <parent link="imu"/><child link="battery"/>
            <origin xyz="0 0 -0.05"/>
          </joint>
        </robot>"#
    );
    let robot = accept(&xml);
    assert_eq!(robot.dof(), 0);
    assert_eq!(robot.bodies.len(), 1);
    let body = &robot.bodies[0];
    assert_eq!(body.name, "pelvis");
    let links: Vec<&str> = body.parts.iter().map(|p| p.link.as_str()).collect();
    assert_eq!(links, ["pelvis", "imu", "battery"]);
    let imu_mount = NamedPose {
        name: "imu_mount".into(),
        pose: Pose {
            xyz: [0.1, 0.0, 0.2],
            rpy: [0.0, 0.0, 1.5],
        },
    };
    let battery_mount = NamedPose {
        name: "battery_mount".into(),
        pose: Pose {
            xyz: [0.0, 0.0, -0.05],
            rpy: [0.0; 3],
        },
    };
    assert!(body.parts[0].chain.is_empty());
    assert_eq!(body.parts[1].chain, std::slice::from_ref(&imu_mount));
    assert_eq!(body.parts[2].chain, [imu_mount, battery_mount]);
    // Inertias are carried as written, not combined.
    for part in &body.parts {
        assert_eq!(part.inertial.mass, 1.0);
        assert_eq!(part.inertial.origin.xyz, [0.0, 0.0, 0.1]);
        assert_eq!(part.inertial.inertia, [0.01, 0.0, 0.0, 0.01, 0.0, 0.01]);
    }
    assert_eq!(
        robot.find_link("battery").map(|(k, c)| (k, c.len())),
        Some((0, 2))
    );
}

#[test]
fn revolute_after_fixed_gets_parent_chain() {
    let xml = format!(
        r#"
        <robot name="r">
          <link name="world"/>
          <link name="base">{INERTIAL}</link>
          <link name="bracket">{INERTIAL}</link>
          <link name="arm">{INERTIAL}</link>
          <joint name="base_joint" type="revolute">
            <parent link="world"/><child link="base"/>
            <origin xyz="0 0 1"/><axis xyz="0 0 1"/>
            <limit lower="-3" upper="3" effort="1" velocity="1"/>
          </joint>
          <joint name="bracket_mount" type="fixed">
            <parent link="base"/><child link="bracket"/>
            <origin xyz="0.3 0 0" rpy="0.1 0 0"/>
          </joint>
          <joint name="shoulder" type="continuous">
            <parent link="bracket"/><child link="arm"/>
            <origin xyz="0 0 0.05"/><axis xyz="0 1 0"/>
          </joint>
        </robot>"#
    );
    let robot = accept(&xml);
    assert_eq!(robot.joint_names(), ["base_joint", "shoulder"]);
    let names: Vec<&str> = robot.bodies.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["world", "base", "arm"]);
    assert_eq!(robot.bodies[2].parent, Some(1));
    let base = &robot.bodies[1];
    assert_eq!(base.parts.len(), 2);
    assert_eq!(base.parts[1].link, "bracket");
    let base_joint = base.joint.as_ref().expect("joint");
    assert!(base_joint.parent_chain.is_empty());
    let shoulder = robot.bodies[2].joint.as_ref().expect("joint");
    assert_eq!(
        shoulder.parent_chain,
        [NamedPose {
            name: "bracket_mount".into(),
            pose: Pose {
                xyz: [0.3, 0.0, 0.0],
                rpy: [0.1, 0.0, 0.0]
            },
        }]
    );
    assert_eq!(
        shoulder.origin,
        Pose {
            xyz: [0.0, 0.0, 0.05],
            rpy: [0.0; 3]
        }
    );
    assert_eq!(robot.bodies[2].parts.len(), 1);
    assert!(robot.bodies[2].parts[0].chain.is_empty());
}

#[test]
fn fixed_subtrees_are_visited_in_place() {
    // base's children in file order: a fixed mount carrying joint `first`, then joint `second`.
    let xml = r#"
        <robot name="r">
          <link name="base"/><link name="mount"/><link name="one"/><link name="two"/>
          <joint name="mount_joint" type="fixed"><parent link="base"/><child link="mount"/></joint>
          <joint name="second" type="continuous"><parent link="base"/><child link="two"/></joint>
          <joint name="first" type="continuous"><parent link="mount"/><child link="one"/></joint>
        </robot>"#;
    let robot = accept(xml);
    assert_eq!(robot.joint_names(), ["first", "second"]);
    assert_eq!(
        robot.bodies[1].joint.as_ref().map(|j| j.parent_chain.len()),
        Some(1)
    );
    assert_eq!(
        robot.bodies[2].joint.as_ref().map(|j| j.parent_chain.len()),
        Some(0)
    );
}

#[test]
fn axis_is_normalised() {
    let xml = r#"
        <robot name="r">
          <link name="a"/><link name="b"/><link name="c"/><link name="d"/>
          <joint name="tilted" type="continuous">
            <parent link="a"/><child link="b"/><axis xyz="0 3 4"/>
          </joint>
          <joint name="tiny" type="continuous">
            <parent link="b"/><child link="c"/><axis xyz="1e-200 0 -1e-200"/>
          </joint>
          <joint name="default" type="continuous">
            <parent link="c"/><child link="d"/>
          </joint>
        </robot>"#;
    let robot = accept(xml);
    let axes: Vec<[f64; 3]> = robot.joints().map(|j| j.axis).collect();
    assert_eq!(axes[0], [0.0, 0.6, 0.8]);
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((axes[1][0] - h).abs() < 1e-15 && axes[1][1] == 0.0 && (axes[1][2] + h).abs() < 1e-15);
    assert_eq!(axes[2], [1.0, 0.0, 0.0], "URDF default axis");
}

fn golden(name: &str) -> String {
    format!(
        "{}/{name}",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/golden")
    )
}

#[test]
fn golden_chain6() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/data/golden/chain6.urdf"
    );
    let robot = load_urdf(std::path::Path::new(path)).expect("chain6 loads");
    assert_eq!(robot.name, "chain6");
    assert_eq!(robot.dof(), 6);
    assert_eq!(robot.joint_names(), ["j1", "j2", "j3", "j4", "j5", "j6"]);
    assert_eq!(robot.bodies[0].name, "world");
    for (k, body) in robot.bodies.iter().enumerate().skip(1) {
        assert_eq!(body.parent, Some(k - 1));
        assert_eq!(body.name, format!("link{k}"));
        let joint = body.joint.as_ref().expect("joint");
        assert!(matches!(joint.kind, JointKind::Revolute { .. }));
        let n: f64 = joint.axis.iter().map(|x| x * x).sum();
        assert!((n - 1.0).abs() < 1e-15);
    }
}

/// The `joint_names` array of a golden JSON file, read without a JSON parser.
fn golden_joint_names(json: &str) -> Vec<String> {
    let start = json.find("\"joint_names\"").expect("joint_names");
    let rest = &json[start..];
    let open = rest.find('[').expect("[");
    let close = rest.find(']').expect("]");
    rest[open + 1..close]
        .split(',')
        .map(|s| s.trim().trim_matches('"').to_owned())
        .filter(|s| !s.is_empty())
        .collect()
}

#[test]
fn every_golden_urdf_loads_with_the_golden_joint_order() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/golden");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).expect("golden dir") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "urdf") {
            let robot = load_urdf(&path).unwrap_or_else(|e| panic!("{e}"));
            let json = std::fs::read_to_string(path.with_extension("json")).expect("json");
            assert_eq!(
                robot.joint_names(),
                golden_joint_names(&json),
                "{}",
                path.display()
            );
            count += 1;
        }
    }
    assert!(count >= 15, "only {count} golden URDFs");
}

/// Files that only xacro can read are refused as such, at the first construct; a `${` in a
/// comment is only text.
#[test]
fn xacro_files_are_refused_with_their_first_construct() {
    let body = |mass: &str| {
        format!(
            r#"<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <!-- a property ${{m1}} mentioned in a comment -->
  <link name="base"/>
  <link name="l1">
    <inertial><origin xyz="0 0 0"/><mass value="{mass}"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>
  </link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
</robot>"#
        )
    };
    let m = assert_refused(&body("${m1}"), &["this is a xacro file: run xacro first"]);
    assert!(m.contains("line 6") && m.contains("${m1}"), "{m}");
    assert_refused(&body("$(optenv MASS 1)"), &["xacro", "$(optenv MASS 1)"]);
    let with_macro = body("1").replace(
        "<link name=\"base\"/>",
        "<xacro:include filename=\"$(find arm)/parts.xacro\"/>\n  <link name=\"base\"/>",
    );
    assert_refused(
        &with_macro,
        &["xacro", "line 4", "<xacro:include filename="],
    );
    // The comment alone is not a xacro construct.
    assert_eq!(accept(&body("1")).dof(), 1);
}
