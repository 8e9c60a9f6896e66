//! The emitter on specs built from arbitrary names and expressions: a robot name, a link name,
//! parameters, phases with the hip's interlock and contacts, all strings from the fuzzer, on the
//! compass's URDF. What is refused is refused with a message; what is emitted parses (`syn`)
//! into structs, impls and constants only, with no attribute but docs at the top: text from the
//! input never becomes code.
#![no_main]

use std::path::PathBuf;
use std::sync::OnceLock;

use libfuzzer_sys::arbitrary::{self, Arbitrary};
use libfuzzer_sys::fuzz_target;
use pdac_codegen::build::emit_compiled;
use pdac_codegen::compile::compile;
use pdac_codegen::spec::parse_spec;

#[derive(Debug, Arbitrary)]
struct Input {
    robot: String,
    link: String,
    command: String,
    params: Vec<(String, f64)>,
    phases: Vec<(String, f64, f64, String)>,
    contacts: Vec<String>,
}

const URDF: &str = include_str!("../../robots/compass/compass.urdf");

/// XML-escape for an attribute value.
fn xml(s: &str) -> String {
    let mut out = String::new();
    for c in s.chars() {
        match c {
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '&' => out.push_str("&amp;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if (c as u32) < 0x20 => out.push_str(&format!("&#{};", c as u32)),
            c => out.push(c),
        }
    }
    out
}

fn key(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

fn dir() -> &'static PathBuf {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = std::env::temp_dir().join(format!("pdac-fuzz-emit-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    })
}

fuzz_target!(|input: Input| {
    if input.phases.len() > 4 || input.params.len() > 6 || input.contacts.len() > 3 {
        return;
    }
    let link = if input.link.is_empty() { "hip" } else { &input.link };
    let urdf_text = URDF
        .replace("link name=\"hip\"", &format!("link name=\"{}\"", xml(link)))
        .replace("child link=\"hip\"", &format!("child link=\"{}\"", xml(link)));
    let urdf = dir().join("compass.urdf");
    std::fs::write(&urdf, urdf_text).unwrap();
    let mut t = format!(
        "[robot]\nname = {}\nurdf = {}\n\n[theta]\nsymbol = \"theta\"\npassive = \"ankle\"\n\n",
        key(&input.robot),
        key(&urdf.display().to_string())
    );
    if !input.params.is_empty() {
        t.push_str("[parameters]\n");
        for (n, v) in &input.params {
            let v = if v.is_finite() { *v } else { 0.0 };
            t.push_str(&format!("{} = {v:?}\n", key(n)));
        }
    }
    if input.phases.is_empty() {
        t.push_str("[interlock]\nankle = \"theta\"\nhip = \"2*theta\"\n");
    }
    for (n, lo, hi, hip) in &input.phases {
        let (lo, hi) = (lo.clamp(-0.5, 0.5), hi.clamp(-0.5, 0.5));
        t.push_str(&format!(
            "\n[phases.{}]\nrange = [{lo:?}, {hi:?}]\ninterlock = {{ ankle = \"theta\", hip = {} }}\n",
            key(n),
            key(hip)
        ));
    }
    t.push_str("\n[contacts]\n");
    for (i, n) in input.contacts.iter().enumerate() {
        let link = if i == 0 { "stance_leg" } else { "swing_foot" };
        t.push_str(&format!(
            "{} = {{ link = \"{link}\", point = [0.0, 0.0, 0.0] }}\n",
            key(n)
        ));
    }
    let Ok(spec) = parse_spec(&t, None) else {
        return;
    };
    let c = match compile(spec, &[]) {
        Ok(c) => c,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let src = match emit_compiled(c, &input.command) {
        Ok(src) => src,
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
    };
    let file = syn::parse_file(&src).unwrap_or_else(|e| panic!("emitted code does not parse: {e}\n{t}"));
    assert!(
        file.attrs.iter().all(|a| a.path().is_ident("doc")),
        "an attribute other than docs at the top:\n{t}"
    );
    for item in &file.items {
        assert!(
            matches!(
                item,
                syn::Item::Struct(_) | syn::Item::Impl(_) | syn::Item::Const(_)
            ),
            "an item that is not a struct, impl or const:\n{t}"
        );
    }
});
