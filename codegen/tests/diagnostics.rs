//! What `compile` returns on refusal: typed diagnostics, each with its kind, the file and byte
//! span it is about, and the stage's own error (a `UrdfError` stays a `UrdfError`).

use std::path::{Path, PathBuf};

use pdac_codegen::UrdfError;
use pdac_codegen::compile::{compile, compile_file};
use pdac_codegen::diagnostics::DiagnosticKind;
use pdac_codegen::spec::{SpecErrorKind, parse_spec};

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2")
}

/// A scratch copy of the sagittal robot, its URDF edited by `edit`; the spec's path.
fn scratch(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pdac-diag-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = std::fs::read_to_string(robots().join("sagittal.urdf")).unwrap();
    std::fs::write(dir.join("sagittal.urdf"), edit(urdf)).unwrap();
    let spec = dir.join("sagittal.toml");
    std::fs::copy(robots().join("sagittal.toml"), &spec).unwrap();
    spec
}

#[test]
fn a_refused_urdf_is_a_typed_diagnostic_at_its_element() {
    let spec = scratch("axis", |u| {
        u.replacen("<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>", 1)
    });
    let e = compile_file(&spec).expect_err("a zero axis is refused");
    assert_eq!(e.len(), 1, "{e}");
    let d = &e.diagnostics[0];
    assert_eq!(d.kind, DiagnosticKind::Urdf);
    assert!(
        matches!(d.urdf_error(), Some(UrdfError::BadAxis { joint, .. }) if joint == "ankle"),
        "{d:?}"
    );
    let file = d.file.as_ref().expect("the URDF's text");
    assert_eq!(
        file.path.as_deref(),
        Some(spec.with_extension("urdf").as_path())
    );
    let span = d.span.clone().expect("the joint's place");
    assert!(
        file.text[span].starts_with("<joint name=\"ankle\""),
        "the span is the joint's start tag"
    );
    // The source chain reaches the typed error.
    let source = std::error::Error::source(d).expect("a source");
    assert!(source.downcast_ref::<UrdfError>().is_some());
    // The rendering names the spec, then the URDF.
    let text = e.to_string();
    assert!(text.contains("in the spec's URDF: "), "{text}");
    assert!(text.contains("joint 'ankle' has axis (0, 0, 0)"), "{text}");
}

#[test]
fn every_urdf_error_is_a_diagnostic_of_its_own() {
    let spec = scratch("many", |u| {
        u.replace("<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 0 0\"/>")
    });
    let e = compile_file(&spec).expect_err("refused");
    assert_eq!(e.len(), 2, "{e}");
    assert!(
        e.iter()
            .all(|d| d.kind == DiagnosticKind::Urdf && d.span.is_some())
    );
}

#[test]
fn malformed_xml_is_located_at_the_reported_place() {
    let spec = scratch("xml", |u| u.replacen("<axis xyz", "<axis xyz=\"1\" xyz", 1));
    let e = compile_file(&spec).expect_err("refused");
    let d = &e.diagnostics[0];
    assert!(matches!(d.urdf_error(), Some(UrdfError::Xml(_))), "{d:?}");
    let file = d.file.as_ref().unwrap();
    let span = d.span.clone().expect("the pre-scan's line and column");
    assert!(file.text[span].starts_with("<axis"), "{e}");
}

#[test]
fn a_missing_urdf_is_a_read_diagnostic() {
    let path = robots().join("sagittal.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap()
        .replace("urdf = \"sagittal.urdf\"", "urdf = \"nowhere.urdf\"");
    let e = compile(parse_spec(&text, Some(&path)).unwrap(), &[]).expect_err("refused");
    let d = &e.diagnostics[0];
    assert_eq!(d.kind, DiagnosticKind::UrdfRead);
    assert!(matches!(d.urdf_error(), Some(UrdfError::Io { .. })));
    assert!(d.file.is_none() && d.span.is_none());
    assert!(e.to_string().contains("nowhere.urdf"), "{e}");
}

#[test]
fn spec_errors_keep_their_kind_and_place() {
    let path = robots().join("sagittal.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "hip_trunk = \"theta\" ",
        "hip_trunk = \"theta\"\nknee = \"theta\" ",
    );
    let e = compile(parse_spec(&text, Some(&path)).unwrap(), &[]).expect_err("refused");
    let d = &e.diagnostics[0];
    assert_eq!(d.kind, DiagnosticKind::Spec(SpecErrorKind::UnknownJoint));
    assert_eq!(
        d.spec_error().map(|s| s.kind),
        Some(SpecErrorKind::UnknownJoint)
    );
    let span = d.span.clone().expect("at the name");
    assert_eq!(&text[span], "knee");
    let line = text.lines().position(|l| l.starts_with("knee")).unwrap() + 1;
    assert!(
        e.to_string()
            .starts_with(&format!("{}:{line}:", path.display())),
        "{e}"
    );
    // A syntax error of the spec, through the same type.
    let e: pdac_codegen::diagnostics::Diagnostics =
        parse_spec("[robot", None).expect_err("not TOML").into();
    assert_eq!(
        e.diagnostics[0].kind,
        DiagnosticKind::Spec(SpecErrorKind::Syntax)
    );
}
