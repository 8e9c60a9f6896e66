//! Text from the input never becomes code: arbitrary robot names, link names and command lines
//! (newlines, carriage returns, comment closers, quotes, backticks, control characters, inner
//! attributes) are emitted and the file parses (`syn`) into exactly the items of the same robot
//! with plain names; names that sanitise to the same Rust identifier are refused, naming both.

use std::path::{Path, PathBuf};

use pdac_codegen::build::emit_compiled;
use pdac_codegen::compile::compile;
use pdac_codegen::spec::parse_spec;
use proptest::prelude::*;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The compass's spec with this robot name (TOML-escaped) and a URDF at `urdf`.
fn spec_text(name: &str, urdf: &Path) -> String {
    let text = std::fs::read_to_string(root().join("robots/compass/compass.toml")).unwrap();
    let quoted = toml::Value::String(name.to_string()).to_string();
    text.replace("name = \"compass\"", &format!("name = {quoted}"))
        .replace(
            "urdf = \"compass.urdf\"",
            &format!("urdf = {}", toml::Value::String(urdf.display().to_string())),
        )
}

/// XML-escape for an attribute value.
fn xml(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '<' => "&lt;".to_string(),
            '>' => "&gt;".to_string(),
            '&' => "&amp;".to_string(),
            '"' => "&quot;".to_string(),
            '\'' => "&apos;".to_string(),
            '\n' | '\r' | '\t' => format!("&#{};", c as u32),
            c => c.to_string(),
        })
        .collect()
}

/// The top-level items of an emitted file, as (kind, name) pairs.
fn items(source: &str) -> Vec<String> {
    let file = syn::parse_file(source).unwrap_or_else(|e| panic!("{e}\n{source}"));
    assert!(
        file.attrs.iter().all(|a| a.path().is_ident("doc")),
        "only docs at the top"
    );
    file.items
        .iter()
        .map(|i| match i {
            syn::Item::Struct(s) => format!("struct {}", s.ident),
            syn::Item::Impl(im) => {
                let ty = &im.self_ty;
                let tr = im
                    .trait_
                    .as_ref()
                    .map(|(p, _)| quote::quote!(#p).to_string());
                format!("impl {:?} for {}", tr, quote::quote!(#ty))
            }
            syn::Item::Const(c) => format!("const {}", c.ident),
            other => format!("{:?}", std::mem::discriminant(other)),
        })
        .collect()
}

fn emit_with(name: &str, link: &str, command: &str) -> Result<String, String> {
    let dir = std::env::temp_dir().join(format!("pdac-emit-safety-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf_text = std::fs::read_to_string(root().join("robots/compass/compass.urdf"))
        .unwrap()
        .replace("link name=\"hip\"", &format!("link name=\"{}\"", xml(link)))
        .replace(
            "child link=\"hip\"",
            &format!("child link=\"{}\"", xml(link)),
        );
    let urdf = dir.join(format!("c{}.urdf", link.len()));
    std::fs::write(&urdf, urdf_text).unwrap();
    let spec = parse_spec(&spec_text(name, &urdf), None).map_err(|e| e.to_string())?;
    let c = compile(spec, &[]).map_err(|e| e.to_string())?;
    emit_compiled(&c, command).map_err(|e| e.to_string())
}

fn hostile() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop_oneof![
            Just("\n".to_string()),
            Just("\r".to_string()),
            Just("\r\n".to_string()),
            Just("*/".to_string()),
            Just("/*".to_string()),
            Just("//".to_string()),
            Just("\"".to_string()),
            Just("`".to_string()),
            Just("#![cfg(any())]".to_string()),
            Just("pub fn evil() {}".to_string()),
            Just("\u{2028}".to_string()),
            Just("\t".to_string()),
            "[a-z]{1,4}",
        ],
        1..8,
    )
    .prop_map(|v| v.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn input_text_never_becomes_code(name in hostile(), link in hostile(), cmd in hostile()) {
        let plain = items(&emit_with("compass", "hip", "pdac codegen").unwrap());
        // Every case is emitted (the link's name is only a name), as the same items.
        let src = emit_with(&format!("r{name}"), &format!("x{link}"), &cmd);
        prop_assert!(src.is_ok(), "{:?}", src);
        let src = src.unwrap();
        prop_assert_eq!(items(&src), plain);
        prop_assert!(!src.lines().any(|l| l.starts_with("pub fn evil")));
    }
}

#[test]
fn colliding_parameter_names_are_refused_naming_both() {
    // Two links whose names sanitise alike: 'hip' and a renamed swing leg 'hip-' both give the
    // mass parameters m_hip and m_hip_.
    let dir = std::env::temp_dir().join(format!("pdac-emit-collide-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(root().join("robots/compass/compass.urdf"))
        .unwrap()
        .replace("\"swing_leg\"", "\"stance.leg\"")
        .replace("\"stance_leg\"", "\"stance-leg\"");
    let urdf = dir.join("collide.urdf");
    std::fs::write(&urdf, text).unwrap();
    let spec_src =
        spec_text("compass", &urdf).replace("link = \"stance_leg\"", "link = \"stance-leg\"");
    let spec = parse_spec(&spec_src, None).unwrap();
    let c = compile(spec, &[]).unwrap();
    let err = emit_compiled(&c, "test").unwrap_err().to_string();
    assert!(
        err.contains("parameter names")
            && err.contains("'m_stance-leg'")
            && err.contains("'m_stance.leg'"),
        "{err}"
    );
    assert!(err.contains("the field of Params `m_stance_leg`"), "{err}");
}

#[test]
fn a_hostile_name_and_link_are_emitted_as_text() {
    let plain = items(&emit_with("compass", "hip", "pdac codegen").unwrap());
    let src = emit_with(
        "c\n#![cfg(any())]\npub fn evil() {}\r\n*/`\"",
        "x\n}\npub fn evil2() {}\r\n//\t",
        "pdac codegen -o \"a\nb.rs\"\u{2028}",
    )
    .expect("emitted");
    assert_eq!(items(&src), plain);
    assert!(src.contains("c\\n#![cfg(any())]\\npub fn evil() {}\\r\\n*/`\""));
    assert!(src.contains("x\\n}\\npub fn evil2() {}\\r\\n//\\t"));
    assert!(!src.lines().any(|l| l.starts_with("pub fn evil")));
}
