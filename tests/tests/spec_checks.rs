//! The checks of a spec against its robot (compile time): each refusal names what fails and
//! where — the file, line and column of the offending key or expression, or the θ at which an
//! interlock fails on its range.

use pdac_codegen::compile::compile;
use pdac_codegen::spec::parse_spec;

use crate::common::root;

/// Compile the reference spec with `edit` applied to its text; the rendered errors.
fn refused(edit: impl Fn(String) -> String) -> String {
    let path = root().join("robots/gorilla2/sagittal.toml");
    let text = edit(std::fs::read_to_string(&path).unwrap());
    let spec = parse_spec(&text, Some(&path))
        .unwrap_or_else(|e| panic!("the edited spec must parse: {e}"));
    match compile(spec, &[]) {
        Ok(_) => panic!("the edited spec compiled"),
        Err(e) => e.to_string(),
    }
}

fn line_of(needle: &str) -> usize {
    let text = std::fs::read_to_string(root().join("robots/gorilla2/sagittal.toml")).unwrap();
    text.lines()
        .position(|l| l.contains(needle))
        .expect("needle in the spec")
        + 1
}

#[test]
fn unknown_joint_in_the_interlock_is_located() {
    let msg = refused(|t| t.replace("hip_trunk = \"theta\"", "hip_trunc = \"theta\""));
    let line = line_of("hip_trunk = \"theta\"");
    assert!(
        msg.contains(&format!(
            "sagittal.toml:{line}:1: unknown joint 'hip_trunc'"
        )),
        "{msg}"
    );
    assert!(msg.contains("no interlock for joint hip_trunk"), "{msg}");
}

#[test]
fn unknown_passive_joint_is_located() {
    let msg = refused(|t| {
        t.replace("passive = \"ankle\"", "passive = \"ankel\"")
            .replace("ankle = \"theta - beta\"", "ankel = \"theta - beta\"")
    });
    assert!(
        msg.contains(&format!(":{}:", line_of("passive = \"ankle\"")))
            && msg.contains("unknown joint 'ankel'"),
        "{msg}"
    );
    assert!(
        msg.contains("ankle, hip_swing, hip_trunk"),
        "lists the joints: {msg}"
    );
}

#[test]
fn parameter_clashing_with_the_model_is_located() {
    let msg = refused(|t| t.replace("beta = 0.0", "beta = 0.0\ng = 1.0"));
    assert!(
        msg.contains("'g' is already a name of the robot model"),
        "{msg}"
    );
}

#[test]
fn non_invertible_passive_interlock_names_theta() {
    // θ is measured through the passive joint: its interlock must be monotone.
    let msg = refused(|t| {
        t.replace(
            "ankle = \"theta - beta\"",
            "ankle = \"theta - 2*theta^2 - beta\"",
        )
    });
    assert!(
        msg.contains("ankle") && msg.contains("not invertible") && msg.contains("θ = "),
        "{msg}"
    );
}

#[test]
fn a_passive_joint_that_does_not_turn_with_theta_is_refused() {
    // Issue 14, class 5: θ could not be recovered from the passive joint.
    let msg = refused(|t| t.replace("ankle = \"theta - beta\"", "ankle = \"0.1 - beta\""));
    assert!(
        msg.contains("'ankle'") && msg.contains("does not depend on θ"),
        "{msg}"
    );
}

#[test]
fn an_active_joint_may_turn_around_on_the_range() {
    // A joint that is not monotone (a swing knee that bends and straightens) compiles, marked
    // so that its velocity servo reads the measured θ instead of fᵢ⁻¹ (Eq. 13).
    let path = root().join("robots/gorilla2/sagittal.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "hip_swing = \"2*theta\"",
        "hip_swing = \"2*theta + 2*theta^2\"",
    );
    let spec = parse_spec(&text, Some(&path)).expect("parses");
    let c = compile(spec, &[]).unwrap_or_else(|e| panic!("{e}"));
    // d/dθ (2θ + 2θ²) = 2 + 4θ turns at θ = −0.5, outside [−0.35, 0.35]: still monotone.
    assert_eq!(c.phases[0].reduced.monotone, vec![true, true, true]);
    let text = text.replace("2*theta + 2*theta^2", "2*theta + 4*theta^2");
    let spec = parse_spec(&text, Some(&path)).expect("parses");
    let c = compile(spec, &[]).unwrap_or_else(|e| panic!("{e}"));
    // 2 + 8θ turns at θ = −0.25, inside.
    assert_eq!(c.phases[0].reduced.monotone, vec![true, false, true]);
}

#[test]
fn joint_limits_on_the_range_name_theta() {
    let msg = refused(|t| t.replace("hip_swing = \"2*theta\"", "hip_swing = \"12*theta\""));
    assert!(
        msg.contains("leaves its limits") && msg.contains("hip_swing"),
        "{msg}"
    );
}

#[test]
fn non_positive_inertia_names_theta() {
    let msg = refused(|t| {
        t.replace("hip_swing = \"2*theta\"", "hip_swing = \"-40*theta\"")
            .replace("range = [-0.35, 0.35]", "range = [-0.05, 0.05]")
    });
    assert!(msg.contains("M(θ)") && msg.contains("≤ 0"), "{msg}");
}

#[test]
fn relabel_with_an_unknown_name_is_located() {
    let msg = refused(|t| t.replace("hip_swing = \"-hip_swing\"", "hip_swing = \"-hip_swng\""));
    assert!(msg.contains("unknown name 'hip_swng'"), "{msg}");
    let line = line_of("hip_swing = \"-hip_swing\"");
    assert!(msg.contains(&format!(":{line}:")), "{msg}");
}

#[test]
fn missing_urdf_names_the_file() {
    let msg = refused(|t| t.replace("urdf = \"sagittal.urdf\"", "urdf = \"nowhere.urdf\""));
    assert!(msg.contains("nowhere.urdf"), "{msg}");
}

/// θ is an angle about the contact point: a range beyond [−π, π] is refused where it is written
/// (a range of ±1e308 made every check of the interlock NaN).
#[test]
fn theta_ranges_are_angles() {
    let path = root().join("robots/gorilla2/sagittal.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("range = [-0.35, 0.35]", "range = [-1e308, 1e308]");
    let e = parse_spec(&text, Some(&path)).unwrap_err().to_string();
    assert!(
        e.contains(&format!(":{}:", line_of("range = [-0.35, 0.35]")))
            && e.contains("is not within [-π, π]"),
        "{e}"
    );
}

/// An integer beyond TOML's 64 bits is named as such, not as "not finite".
#[test]
fn integers_beyond_toml_are_named() {
    let path = root().join("robots/gorilla2/sagittal.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("beta = 0.0 ", "beta = 9223372036854775808 ");
    let e = parse_spec(&text, Some(&path)).unwrap_err().to_string();
    assert!(e.contains("beyond TOML's integers"), "{e}");
}
