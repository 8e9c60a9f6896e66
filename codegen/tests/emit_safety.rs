//! Text from the input never becomes code: arbitrary robot names, link names and command lines
//! (newlines, carriage returns, comment closers, quotes, backticks, control characters, inner
//! attributes) are emitted and the file parses (`syn`) into exactly the items of the same robot
//! with plain names; names that sanitise to the same Rust identifier are refused, naming both.

use std::path::{Path, PathBuf};

use pdac_codegen::build::emit_compiled;
use pdac_codegen::compile::compile;
use pdac_codegen::emit::sanitize_identifier;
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
    // One file a call: the tests run in parallel.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let urdf = dir.join(format!("c{call}.urdf"));
    std::fs::write(&urdf, urdf_text).unwrap();
    let spec = parse_spec(&spec_text(name, &urdf), None).map_err(|e| e.to_string())?;
    let c = compile(spec, &[]).map_err(|e| e.to_string())?;
    emit_compiled(c, command).map_err(|e| e.to_string())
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
        // A name with a character a terminal does not show (a line break, a control or
        // text-direction character) is refused; every other case is emitted (a name is only a
        // name), as the same items; the command line is anything and always escaped.
        let src = emit_with(&format!("r{name}"), &format!("x{link}"), &cmd);
        let hidden = |s: &str| s.chars().any(pdac_codegen::input::is_hidden);
        if hidden(&name) || hidden(&link) {
            let e = src.unwrap_err();
            prop_assert!(e.contains("names must be printable"), "{}", e);
            return Ok(());
        }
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
    let err = emit_compiled(c, "test").unwrap_err().to_string();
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
        "c */ #![cfg(any())] pub fn evil() {} `\"",
        "x } pub fn evil2() {} //",
        "pdac codegen -o \"a\nb.rs\"\u{2028}\npub fn evil3() {}",
    )
    .expect("emitted");
    assert_eq!(items(&src), plain);
    assert!(src.contains("c */ #![cfg(any())] pub fn evil() {} `\""));
    assert!(src.contains("a\\nb.rs"));
    assert!(!src.lines().any(|l| l.starts_with("pub fn evil")));
    // Names with line breaks are refused at their place.
    let e = emit_with("c\n#![cfg(any())]\npub fn evil() {}", "hip", "pdac").unwrap_err();
    assert!(
        e.contains("U+000A") && e.contains("names must be printable"),
        "{e}"
    );
    let e = emit_with("compass", "x\n}\npub fn evil2() {}", "pdac").unwrap_err();
    assert!(e.contains("U+000A") && e.contains("line "), "{e}");
}

/// Names a spec may hold: plain ones, ones that differ only in case or separators once made
/// Rust identifiers, non-ASCII letters (which sanitise to `_`), Rust keywords.
fn spec_name() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => "[a-z][a-z0-9_]{0,4}",
        2 => prop::sample::select(vec!["a_b", "aB", "A_b", "ab_", "x", "x_jacobian"])
            .prop_map(str::to_string),
        2 => "[A-Z][a-zA-Z0-9_]{0,3}",
        1 => prop::sample::select(vec![
            "α", "β", "é", "ñx", "fn", "type", "self", "Self", "crate", "match", "r", "_", "_1",
            "a_b", "aB", "A_b", "x_jacobian", "main", "Main", "theta", "g", "m_hip",
        ])
        .prop_map(str::to_string),
    ]
}

/// An expression of the spec language in θ and the parameters `params`.
fn expression(params: Vec<String>) -> impl Strategy<Value = String> {
    let mut leaves: Vec<BoxedStrategy<String>> = vec![
        Just("theta".to_string()).boxed(),
        (-3.0f64..3.0).prop_map(|x| format!("{x:.3}")).boxed(),
    ];
    if !params.is_empty() {
        leaves.push(prop::sample::select(params).boxed());
    }
    let leaf = prop::strategy::Union::new(leaves);
    leaf.prop_recursive(3, 12, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a}) + ({b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a}) - ({b})")),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| format!("({a})*({b})")),
            inner.clone().prop_map(|a| format!("sin({a})")),
            inner.clone().prop_map(|a| format!("cos({a})")),
            inner.prop_map(|a| format!("({a})^2")),
        ]
    })
}

/// A random compass spec: its name, parameters, phases (each with a range and the hip's
/// interlock, a random expression) and contacts, all with names from [`spec_name`].
#[derive(Debug, Clone)]
struct RandomSpec {
    robot: String,
    params: Vec<(String, f64)>,
    phases: Vec<(String, (f64, f64), String)>,
    contacts: Vec<String>,
}

fn random_spec() -> impl Strategy<Value = RandomSpec> {
    (
        spec_name(),
        prop::collection::vec((spec_name(), -1.0f64..1.0), 0..4),
        prop::collection::vec(spec_name(), 1..4),
        prop::collection::vec(spec_name(), 1..3),
        prop::bool::weighted(0.25),
    )
        .prop_flat_map(|(robot, params, mut phase_names, contacts, twin)| {
            // A phase whose name differs from the first only by a trailing separator: the two
            // become one Rust type, which must be refused.
            if twin {
                phase_names.push(format!("{}_", phase_names[0]));
            }
            let names: Vec<String> = params.iter().map(|p| p.0.clone()).collect();
            let phases = phase_names
                .into_iter()
                .map(|n| {
                    (
                        Just(n),
                        (-0.3f64..0.0, 0.05f64..0.3),
                        expression(names.clone()),
                    )
                })
                .collect::<Vec<_>>();
            (Just(robot), Just(params), phases, Just(contacts))
        })
        .prop_map(|(robot, params, phases, contacts)| RandomSpec {
            robot,
            params,
            phases,
            contacts,
        })
}

fn key(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

impl RandomSpec {
    fn toml(&self, urdf: &Path) -> String {
        let mut t = format!(
            "[robot]\nname = {}\nurdf = {}\n\n[theta]\nsymbol = \"theta\"\npassive = \"ankle\"\n\n",
            key(&self.robot),
            key(&urdf.display().to_string())
        );
        if !self.params.is_empty() {
            t.push_str("[parameters]\n");
            for (n, v) in &self.params {
                t.push_str(&format!("{} = {v}\n", key(n)));
            }
        }
        for (n, (lo, hi), hip) in &self.phases {
            t.push_str(&format!(
                "\n[phases.{}]\nrange = [{lo}, {hi}]\ninterlock = {{ ankle = \"theta\", hip = {} }}\n",
                key(n),
                key(hip)
            ));
        }
        t.push_str("\n[contacts]\n");
        for (i, n) in self.contacts.iter().enumerate() {
            let link = if i == 0 { "stance_leg" } else { "swing_foot" };
            t.push_str(&format!(
                "{} = {{ link = \"{link}\", point = [0.0, 0.0, 0.0] }}\n",
                key(n)
            ));
        }
        t
    }
}

/// The text of an identifier as the file spells it (a keyword as a raw identifier).
fn rust_ident(s: &str) -> String {
    sanitize_identifier(s).to_string()
}

fn upper_camel(name: &str) -> String {
    let mut out = String::new();
    for part in name.split(|c: char| !c.is_ascii_alphanumeric()) {
        let mut cs = part.chars();
        if let Some(c) = cs.next() {
            out.extend(c.to_uppercase());
            out.extend(cs);
        }
    }
    out
}

/// The named fields of the struct `name` of a parsed file.
fn struct_fields(file: &syn::File, name: &str) -> Vec<String> {
    file.items
        .iter()
        .find_map(|i| match i {
            syn::Item::Struct(s) if s.ident == name => Some(
                s.fields
                    .iter()
                    .map(|f| f.ident.as_ref().unwrap().to_string())
                    .collect(),
            ),
            _ => None,
        })
        .unwrap_or_default()
}

/// The methods of every inherent `impl Robot` block.
fn robot_methods(file: &syn::File) -> Vec<String> {
    let mut out = Vec::new();
    for i in &file.items {
        if let syn::Item::Impl(im) = i
            && im.trait_.is_none()
            && quote::quote!(#im.self_ty).to_string().contains("Robot")
        {
            let ty = &im.self_ty;
            if quote::quote!(#ty).to_string() != "Robot" {
                continue;
            }
            for it in &im.items {
                if let syn::ImplItem::Fn(f) = it {
                    out.push(f.sig.ident.to_string());
                }
            }
        }
    }
    out
}

/// Specs with random names and interlocks are either refused with a message or emitted as a
/// file that parses into exactly the items its names call for: a `Params` field per parameter,
/// two structs per phase, a function and a Jacobian per contact, and nothing else at the top
/// level. Names that become one identifier are refused (never renamed), naming both.
#[test]
fn random_specs_emit_exactly_their_items_or_are_refused() {
    use proptest::test_runner::{Config, TestRunner};
    let dir = std::env::temp_dir().join(format!("pdac-emit-random-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = dir.join("compass.urdf");
    std::fs::copy(root().join("robots/compass/compass.urdf"), &urdf).unwrap();
    let plain = syn::parse_file(&emit_with("compass", "hip", "pdac codegen").unwrap()).unwrap();
    let urdf_fields: Vec<String> = struct_fields(&plain, "Params")
        .into_iter()
        .filter(|f| f != "beta")
        .collect();

    let emitted = std::cell::Cell::new(0usize);
    let collisions = std::cell::Cell::new(0usize);
    let cases = 160;
    let mut runner = TestRunner::new(Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    });
    runner
        .run(&random_spec(), |s| {
            let text = s.toml(&urdf);
            let result = parse_spec(&text, None)
                .map_err(|e| e.to_string())
                .and_then(|spec| compile(spec, &[]).map_err(|e| e.to_string()))
                .and_then(|c| emit_compiled(c, "pdac codegen").map_err(|e| e.to_string()));
            let src = match result {
                Err(e) => {
                    prop_assert!(!e.trim().is_empty());
                    if e.contains("both become") {
                        collisions.set(collisions.get() + 1);
                    }
                    return Ok(());
                }
                Ok(src) => src,
            };
            emitted.set(emitted.get() + 1);
            let file = syn::parse_file(&src)
                .map_err(|e| proptest::test_runner::TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert!(file.attrs.iter().all(|a| a.path().is_ident("doc")));
            // Only structs, impls and constants at the top level.
            for i in &file.items {
                prop_assert!(
                    matches!(
                        i,
                        syn::Item::Struct(_) | syn::Item::Impl(_) | syn::Item::Const(_)
                    ),
                    "unexpected item in\n{text}"
                );
            }
            let mut structs: Vec<String> = file
                .items
                .iter()
                .filter_map(|i| match i {
                    syn::Item::Struct(s) => Some(s.ident.to_string()),
                    _ => None,
                })
                .collect();
            structs.sort();
            let mut want = vec!["Params".to_string(), "Robot".to_string()];
            for (n, _, _) in &s.phases {
                let c = upper_camel(n);
                let c = if c.is_empty() || c.starts_with(|c: char| c.is_ascii_digit()) {
                    format!("P{c}")
                } else {
                    c
                };
                want.push(format!("Phase{c}"));
                want.push(format!("Phase{c}Precomputed"));
            }
            want.sort();
            prop_assert_eq!(&structs, &want, "{}", text);
            let mut fields = struct_fields(&file, "Params");
            fields.sort();
            let mut want: Vec<String> = urdf_fields
                .iter()
                .cloned()
                .chain(s.params.iter().map(|p| rust_ident(&p.0)))
                .collect();
            want.sort();
            prop_assert_eq!(&fields, &want, "{}", text);
            let methods = robot_methods(&file);
            for c in &s.contacts {
                let id = rust_ident(c);
                let id = id.trim_start_matches("r#");
                prop_assert!(methods.contains(&format!("contact_{id}")), "{text}");
                prop_assert!(
                    methods.contains(&format!("contact_{id}_jacobian")),
                    "{text}"
                );
            }
            Ok(())
        })
        .unwrap();
    // The strategy must exercise both outcomes, not refuse everything, and make collisions.
    assert!(collisions.get() > 0, "no collision in {cases} random specs");
    assert!(
        emitted.get() * 4 >= cases as usize,
        "only {} of {cases} random specs were emitted",
        emitted.get()
    );
    eprintln!(
        "{} of {cases} emitted, {} refused as collisions",
        emitted.get(),
        collisions.get()
    );
}
