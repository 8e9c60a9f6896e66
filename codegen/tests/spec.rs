//! The robot spec front end: the expression language, the TOML format, and the location of
//! every refusal (`path:line:col: message`).

use std::path::{Path, PathBuf};

use pdac_codegen::spec::lang::{ExprKind, Func, Span};
use pdac_codegen::spec::{
    Loc, MAIN_PHASE, Spec, SpecError, SpecErrorKind, SpecErrors, line_col, load_spec, parse_expr,
    parse_spec,
};
use pdac_codegen::sym::{Arena, ExprId, Tape, default_values};
use proptest::prelude::*;

const SAGITTAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../robots/gorilla2/sagittal.toml"
);

/// The sagittal spec without comments; the error cases below are edits of it, and their
/// expected locations refer to these lines.
const BASE: &str = r#"[robot]
name = "gorilla2_sagittal"
urdf = "sagittal.urdf"

[theta]
symbol = "theta"
passive = "ankle"
range = [-0.35, 0.35]

[parameters]
beta = 0.0

[interlock]
ankle = "theta - beta"
hip_swing = "2*theta"
hip_trunk = "theta"

[contacts]
stance_foot = { link = "stance_leg", point = [0.0, 0.0, 0.0] }
swing_foot = { link = "swing_foot", point = [0.0, 0.0, 0.0] }

[relabel]
ankle = "ankle - hip_swing"
hip_swing = "-hip_swing"
hip_trunk = "hip_trunk - hip_swing"
"#;

/// The lateral model of the paper (Sec. 3.2.3): two phases, with the coefficients of
/// Eqs. 52-56 as derived values.
const LATERAL: &str = r#"[robot]
name = "gorilla2_lateral"
urdf = "lateral.urdf"
gravity = [0, 0, -9.81]

[theta]
symbol = "theta"
passive = "phi"

[parameters]
phi0 = -0.1
phi1 = 0.05
phi2 = -0.05
phi3 = 0.1
dl = 0.01
l0 = 0.9

[derived]
a1 = "dl/(phi1 - phi0)"                                  # Eq. 52
b1 = "l0 - phi0/(phi1 - phi0)*dl"                        # Eq. 53
a2 = "dl/(phi3 - phi2)^2"                                # Eq. 54
b2 = "-2*phi2/(phi3 - phi2)^2*dl"                        # Eq. 55
c2 = "l0 - (phi3^2 - 2*phi2*phi3)/(phi3 - phi2)^2*dl"    # Eq. 56

[phases.A]                                               # Eq. 50
range = [-0.1, 0.05]
interlock = { phi = "theta", l = "a1*theta + b1" }

[phases.B]                                               # Eq. 51
range = [-0.05, 0.1]
interlock = { phi = "theta", l = "a2*theta^2 + b2*theta + c2" }

[contacts]
foot = { link = "leg", point = [0, 0, -0.9] }
"#;

/// `BASE` with `from` replaced by `to` (which must occur).
fn edit(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "BASE lacks {from:?}");
    BASE.replacen(from, to, 1)
}

fn accept(text: &str) -> Spec {
    match parse_spec(text, None) {
        Ok(spec) => spec,
        Err(e) => panic!("refused:\n{e}"),
    }
}

/// The rendered errors of `text`, one a line; fails the test if `text` is accepted.
fn refusal(text: &str) -> Vec<String> {
    match parse_spec(text, None) {
        Ok(spec) => panic!("accepted: {spec:#?}"),
        Err(e) => e.to_string().lines().map(str::to_string).collect(),
    }
}

/// Asserts that `text` is refused with exactly these errors (`line:col: message`).
#[track_caller]
fn assert_refused(text: &str, expected: &[&str]) {
    let got = refusal(text);
    let expected: Vec<String> = expected
        .iter()
        .map(|e| match e.strip_prefix(':') {
            Some(whole) => format!("<spec>:{whole}"),
            None => format!("<spec>:{e}"),
        })
        .collect();
    assert_eq!(got, expected, "\nfor:\n{text}");
}

// ---------------------------------------------------------------------------------------------
// Accepted specs
// ---------------------------------------------------------------------------------------------

#[test]
fn shipped_sagittal_spec() {
    let path = Path::new(SAGITTAL);
    let spec = load_spec(path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(spec.name, "gorilla2_sagittal");
    assert_eq!(spec.path.as_deref(), Some(path));
    assert_eq!(spec.urdf, path.parent().unwrap().join("sagittal.urdf"));
    assert!(spec.urdf.is_file(), "{}", spec.urdf.display());
    assert_eq!(spec.gravity, None);
    assert_eq!(spec.theta, "theta");
    assert_eq!(spec.passive.value, "ankle");
    assert_eq!(
        &spec.source[spec.passive.loc.start..spec.passive.loc.end],
        "\"ankle\""
    );
    let params: Vec<(&str, f64)> = spec
        .parameters
        .iter()
        .map(|(n, v)| (n.value.as_str(), *v))
        .collect();
    assert_eq!(params, [("beta", 0.0)]);
    assert!(spec.derived.is_empty());
    assert!(!spec.is_phased());
    assert_eq!(spec.phases.len(), 1);
    let main = spec.phase(MAIN_PHASE).unwrap();
    assert_eq!(main.range, (-0.35, 0.35));
    let interlock: Vec<(&str, String)> = main
        .interlock
        .iter()
        .map(|(j, e)| (j.value.as_str(), e.value.to_string()))
        .collect();
    assert_eq!(
        interlock,
        [
            ("ankle", "theta - beta".to_string()),
            ("hip_swing", "2*theta".to_string()),
            ("hip_trunk", "theta".to_string()),
        ]
    );
    let contacts: Vec<(&str, &str, [f64; 3])> = spec
        .contacts
        .iter()
        .map(|c| (c.name.as_str(), c.link.value.as_str(), c.point))
        .collect();
    assert_eq!(
        contacts,
        [
            ("stance_foot", "stance_leg", [0.0; 3]),
            ("swing_foot", "swing_foot", [0.0; 3])
        ]
    );
    let relabel: Vec<(&str, Vec<&str>)> = spec
        .relabel
        .iter()
        .map(|(j, e)| (j.value.as_str(), e.value.names()))
        .collect();
    assert_eq!(
        relabel,
        [
            ("ankle", vec!["ankle", "hip_swing"]),
            ("hip_swing", vec!["hip_swing"]),
            ("hip_trunk", vec!["hip_trunk", "hip_swing"]),
        ]
    );
}

#[test]
fn shipped_spec_has_the_semantics_of_the_commentless_one() {
    let shipped = load_spec(Path::new(SAGITTAL)).unwrap();
    let base = accept(BASE);
    let strip = |s: &Spec| {
        (
            s.name.clone(),
            s.theta.clone(),
            s.passive.value.clone(),
            s.parameters
                .iter()
                .map(|(n, v)| (n.value.clone(), *v))
                .collect::<Vec<_>>(),
            s.phases
                .iter()
                .map(|p| {
                    (
                        p.name.clone(),
                        p.range,
                        p.interlock
                            .iter()
                            .map(|(j, e)| (j.value.clone(), e.value.to_string()))
                            .collect::<Vec<_>>(),
                    )
                })
                .collect::<Vec<_>>(),
            s.contacts
                .iter()
                .map(|c| (c.name.clone(), c.link.value.clone(), c.point))
                .collect::<Vec<_>>(),
            s.relabel
                .iter()
                .map(|(j, e)| (j.value.clone(), e.value.to_string()))
                .collect::<Vec<_>>(),
        )
    };
    assert_eq!(strip(&shipped), strip(&base));
    // Without a file, the URDF path is as written.
    assert_eq!(base.urdf, PathBuf::from("sagittal.urdf"));
}

/// Evaluates `e` with the arena's parameter defaults and `theta`.
fn eval_at(arena: &Arena, e: ExprId, theta: f64) -> f64 {
    let mut values = default_values(arena);
    values[arena.find_symbol("theta").unwrap().index()] = Some(theta);
    Tape::new(arena, &[e]).eval(&values).unwrap()[0]
}

#[test]
fn lateral_phases_and_derived_values() {
    let spec = accept(LATERAL);
    assert!(spec.is_phased());
    assert_eq!(spec.gravity, Some([0.0, 0.0, -9.81]));
    assert_eq!(spec.parameters.len(), 6);
    assert_eq!(spec.parameter("l0"), Some(0.9));
    let derived: Vec<&str> = spec.derived.iter().map(|(n, _)| n.value.as_str()).collect();
    assert_eq!(derived, ["a1", "b1", "a2", "b2", "c2"]);
    let names: Vec<&str> = spec.phases.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["A", "B"]);
    assert_eq!(spec.phase("A").unwrap().range, (-0.1, 0.05));
    assert_eq!(spec.phase("B").unwrap().range, (-0.05, 0.1));
    assert_eq!(spec.contacts[0].point, [0.0, 0.0, -0.9]);

    // The interlock meets the paper's conditions: f_A(φ0) = l0, f_A(φ1) = l0 + Δl,
    // f_B(φ2) = l0 − Δl, f_B(φ3) = l0.
    let mut arena = Arena::new();
    let table = spec.sym_table(&mut arena).unwrap();
    let l_of = |arena: &mut Arena, phase: &str| {
        let il = spec
            .interlock_sym(spec.phase(phase).unwrap(), arena, &table)
            .unwrap();
        assert_eq!(il[0].0, "phi");
        assert_eq!(il[0].1, table.theta);
        il[1].1
    };
    let la = l_of(&mut arena, "A");
    let lb = l_of(&mut arena, "B");
    let (l0, dl) = (0.9, 0.01);
    for (e, theta, want) in [
        (la, -0.1, l0),
        (la, 0.05, l0 + dl),
        (lb, -0.05, l0 - dl),
        (lb, 0.1, l0),
    ] {
        let got = eval_at(&arena, e, theta);
        assert!((got - want).abs() < 1e-12, "{got} vs {want} at {theta}");
    }
}

#[test]
fn integers_and_literal_strings_are_accepted() {
    let spec = accept(
        &edit("beta = 0.0", "beta = 0x10\nk = 1_000")
            .replace("\"2*theta\"", "'2*theta'")
            .replace(
                "\"theta\"\n\n[contacts]",
                "\"\"\"\ntheta\"\"\"\n\n[contacts]",
            ),
    );
    assert_eq!(spec.parameter("beta"), Some(16.0));
    assert_eq!(spec.parameter("k"), Some(1000.0));
    assert_eq!(spec.phases[0].interlock[2].1.value.to_string(), "theta");
}

// ---------------------------------------------------------------------------------------------
// The expression language
// ---------------------------------------------------------------------------------------------

/// Evaluates `text` with the given values of names.
fn eval(text: &str, values: &[(&str, f64)]) -> f64 {
    let e = parse_expr(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    let mut arena = Arena::new();
    let id = e
        .to_sym(&mut arena, &mut |n, a| {
            values
                .iter()
                .find(|(m, _)| *m == n)
                .map(|(m, v)| a.param(m, *v))
        })
        .unwrap_or_else(|e| panic!("{text}: {e}"));
    let vals = default_values(&arena);
    Tape::new(&arena, &[id]).eval(&vals).unwrap()[0]
}

#[test]
fn precedence_and_associativity() {
    let v = [("a", 1.0), ("b", 2.0), ("c", 3.0), ("x", 3.0)];
    for (text, want) in [
        ("2^3^2", 512.0),
        ("(2^3)^2", 64.0),
        ("-x^2", -9.0),
        ("(-x)^2", 9.0),
        ("a-b-c", -4.0),
        ("a-(b-c)", 2.0),
        ("a/b/c", 1.0 / 6.0),
        ("a+b*c", 7.0),
        ("(a+b)*c", 9.0),
        ("-a*b", -2.0),
        ("+a - -b", 3.0),
        ("x^-1", 1.0 / 3.0),
        ("x^(-2)", 1.0 / 9.0),
        ("2^-1^2", 0.5),
        ("1e-3*x", 3e-3),
        (".5 + 2.", 2.5),
        ("sin(x)^2 + cos(x)^2", 1.0),
        ("sqrt(b*8)", 4.0),
        ("cos(0)", 1.0),
    ] {
        let got = eval(text, &v);
        assert!((got - want).abs() < 1e-12, "{text}: {got} vs {want}");
    }
}

#[test]
fn trees_calls_and_unicode_names() {
    let e = parse_expr("-x^2").unwrap();
    let ExprKind::Neg(inner) = &e.kind else {
        panic!("{e:?}")
    };
    assert!(matches!(inner.kind, ExprKind::Pow(..)));
    let e = parse_expr("a-b-c").unwrap();
    let ExprKind::Sub(lhs, _) = &e.kind else {
        panic!("{e:?}")
    };
    assert!(matches!(lhs.kind, ExprKind::Sub(..)));
    let e = parse_expr("sqrt(θ*φ_1) + sin(θ)").unwrap();
    assert_eq!(e.names(), ["θ", "φ_1"]);
    let ExprKind::Add(call, _) = &e.kind else {
        panic!("{e:?}")
    };
    assert!(matches!(call.kind, ExprKind::Call(Func::Sqrt, _)));
    // spans are bytes: θ is two
    assert_eq!(call.span, Span::new(0, 13));
    assert_eq!(e.name_uses()[1], ("φ_1", Span::new(8, 12)));
    let got = eval("θ*φ", &[("θ", 2.0), ("φ", 0.25)]);
    assert_eq!(got, 0.5);
}

#[test]
fn language_errors_and_their_spans() {
    let cases: [(&str, &str, (usize, usize)); 15] = [
        ("", "empty expression", (0, 0)),
        ("  ", "empty expression", (0, 2)),
        ("2 $ x", "unexpected character '$'", (2, 3)),
        ("2 *", "unexpected end of expression", (3, 3)),
        ("(2 + x", "unclosed '('", (0, 1)),
        ("2 + x)", "unmatched ')'", (5, 6)),
        (
            "2 x",
            "unexpected name 'x' after a complete expression (missing operator?)",
            (2, 3),
        ),
        ("tan(x)", "unknown function 'tan'", (0, 3)),
        ("1e999", "number '1e999' is not finite", (0, 5)),
        ("1.2.3", "invalid number '1.2.3'", (0, 5)),
        ("sin(x, y)", "sin takes one argument", (5, 6)),
        ("cos()", "cos takes one argument", (3, 5)),
        (
            "sqrt",
            "function 'sqrt' needs an argument: sqrt(...)",
            (0, 4),
        ),
        ("x + ()", "empty parentheses", (4, 6)),
        ("θ @", "unexpected character '@'", (3, 4)),
    ];
    for (text, message, (start, end)) in cases {
        let e = parse_expr(text).expect_err(text);
        assert_eq!(
            (e.message.as_str(), e.span),
            (message, Span::new(start, end)),
            "{text}"
        );
        assert_eq!(e.to_string(), message);
    }
}

#[test]
fn conversion_errors_and_their_spans() {
    let cases = [
        ("x^0.5", "exponent must be an integer number", (2, 5)),
        ("x^y", "exponent must be an integer number", (2, 3)),
        ("x^(1/2)", "exponent must be an integer number", (2, 7)),
        ("x^(y-y)", "exponent must be an integer number", (2, 7)),
        ("x/0", "division by zero", (2, 3)),
        ("x/(2-2)", "division by zero", (2, 7)),
        ("x/(y-y)", "division by zero", (2, 7)),
        ("x + 0^-1", "division by zero", (4, 8)),
        ("x + nope", "unknown name 'nope'", (4, 8)),
        (
            "1e200*1e200 + x",
            "the expression folds to a number that is not finite",
            (0, 11),
        ),
    ];
    for (text, message, (start, end)) in cases {
        let e = parse_expr(text).unwrap();
        let mut arena = Arena::new();
        let err = e
            .to_sym(&mut arena, &mut |n, a| {
                (n == "x" || n == "y").then(|| a.var(n))
            })
            .expect_err(text);
        assert_eq!(
            (err.message.as_str(), err.span),
            (message, Span::new(start, end)),
            "{text}"
        );
    }
    // Integer-valued exponents are fine, signs and parentheses included.
    for text in [
        "x^2", "x^-1", "x^(-2)", "x^2.0", "x^+3", "x^(1+1)", "x^3^2", "x/(2-1)",
    ] {
        let e = parse_expr(text).unwrap();
        let mut arena = Arena::new();
        e.to_sym(&mut arena, &mut |n, a| Some(a.var(n)))
            .unwrap_or_else(|e| panic!("{text}: {e}"));
    }
}

#[test]
fn display_parses_back() {
    for text in [
        "a - (b - c)",
        "-(a + b)^2",
        "(-a)^-2",
        "a/(b/c)",
        "2^3^2",
        "(2^3)^2",
        "sin(-θ)*cos(φ + 1e-3)",
        "--x",
    ] {
        let e = parse_expr(text).unwrap();
        let shown = e.to_string();
        let again = parse_expr(&shown).unwrap();
        assert_eq!(again.to_string(), shown, "{text}");
    }
}

// ---------------------------------------------------------------------------------------------
// Refusals, each with its location
// ---------------------------------------------------------------------------------------------

#[test]
fn toml_syntax_error() {
    assert_refused(
        &edit("[theta]", "[theta"),
        &["5:7: unclosed table, expected `]`"],
    );
    assert_refused(
        &edit("beta = 0.0", "beta = "),
        &["11:8: string values must be quoted, expected literal string"],
    );
}

#[test]
fn unknown_section_and_key() {
    assert_refused(
        &format!("{BASE}\n[interlok]\nankle = \"theta\"\n"),
        &["27:2: unknown section [interlok]"],
    );
    assert_refused(
        &edit(
            "range = [-0.35, 0.35]",
            "range = [-0.35, 0.35]\ninterlok = 1",
        ),
        &["9:1: unknown key 'interlok' in [theta]"],
    );
    assert_refused(
        &edit("stance_leg\", point", "stance_leg\", pint"),
        &[
            "19:38: unknown key 'pint' in [contacts.stance_foot]",
            "19:15: missing [contacts.stance_foot].point",
        ],
    );
    assert_refused(
        &format!("answer = 42\n{BASE}"),
        &["1:1: unknown key 'answer' at the top level"],
    );
}

#[test]
fn missing_sections_and_keys() {
    assert_refused(
        &edit("passive = \"ankle\"\n", ""),
        &["5:1: missing [theta].passive"],
    );
    assert_refused(
        &edit("range = [-0.35, 0.35]\n", ""),
        &["5:1: missing [theta].range"],
    );
    let no_robot = BASE.replacen("[robot]", "[robot]\n", 1);
    let no_robot = &no_robot[no_robot.find("[theta]").unwrap()..];
    assert_refused(no_robot, &[": missing [robot]"]);
    let text = edit(
        "[interlock]\nankle = \"theta - beta\"\nhip_swing = \"2*theta\"\nhip_trunk = \"theta\"\n",
        "",
    );
    assert_refused(
        &text,
        &[": missing [interlock] (or [phases], for an interlock in phases)"],
    );
    assert_refused(
        &edit("ankle = \"theta - beta\"\n", ""),
        &["7:11: the passive joint 'ankle' has no expression in [interlock]"],
    );
}

#[test]
fn bad_ranges_and_numbers() {
    assert_refused(
        &edit("[-0.35, 0.35]", "[0.35, -0.35]"),
        &["8:9: [theta].range: the lower bound 0.35 must be less than the upper bound -0.35"],
    );
    assert_refused(
        &edit("[-0.35, 0.35]", "[0.35, 0.35]"),
        &["8:9: [theta].range: the lower bound 0.35 must be less than the upper bound 0.35"],
    );
    assert_refused(
        &edit("[-0.35, 0.35]", "[-0.35]"),
        &["8:9: [theta].range must be an array of 2 numbers [lower, upper]"],
    );
    assert_refused(
        &edit("[-0.35, 0.35]", "[-0.35, \"x\"]"),
        &["8:17: [theta].range must be a number, found string"],
    );
    // non-finite numbers, in TOML and in an expression
    assert_refused(
        &edit("beta = 0.0", "beta = inf"),
        &["11:8: [parameters].beta must be a finite number, found inf"],
    );
    assert_refused(
        &edit("[0.0, 0.0, 0.0] }\nswing", "[0.0, nan, 0.0] }\nswing"),
        &["19:52: [contacts.stance_foot].point must be a finite number, found nan"],
    );
    assert_refused(
        &edit("\"2*theta\"", "\"1e999*theta\""),
        &["15:14: number '1e999' is not finite"],
    );
}

#[test]
fn both_interlock_and_phases() {
    let text =
        format!("{BASE}\n[phases.A]\nrange = [0.0, 1.0]\ninterlock = {{ ankle = \"theta\" }}\n");
    assert_refused(
        &text,
        &[
            "27:2: both [interlock] and [phases]: a spec has either one [interlock] or [phases]",
            "8:1: [theta].range is not allowed with [phases]: each phase has its own range",
        ],
    );
}

#[test]
fn expression_errors_point_inside_the_string() {
    // `hip_swing = "` is 13 characters: the string's contents start at column 14.
    assert_refused(
        &edit("\"2*theta\"", "\"2*theta # 1\""),
        &["15:22: unexpected character '#'"],
    );
    assert_refused(
        &edit("\"2*theta\"", "\"2*(theta\""),
        &["15:16: unclosed '('"],
    );
    assert_refused(
        &edit("hip_trunk = \"theta\"", "hip_trunk = \"theta + gamma\""),
        &["16:22: unknown name 'gamma'"],
    );
    assert_refused(
        &edit("hip_trunk = \"theta\"", "hip_trunk = \"tan(theta)\""),
        &["16:14: unknown function 'tan'"],
    );
    assert_refused(
        &edit("\"2*theta\"", "\"theta^0.5\""),
        &["15:20: exponent must be an integer number"],
    );
    assert_refused(
        &edit("\"2*theta\"", "\"theta^beta\""),
        &["15:20: exponent must be an integer number"],
    );
    assert_refused(
        &edit("\"2*theta\"", "\"theta/(2-2)\""),
        &["15:20: division by zero"],
    );
    assert_refused(
        &edit("\"2*theta\"", "\"theta/0\""),
        &["15:20: division by zero"],
    );
    // relabel expressions are parsed and converted too (their names are checked later)
    assert_refused(
        &edit("\"-hip_swing\"", "\"-hip_swing^(1/2)\""),
        &["24:25: exponent must be an integer number"],
    );
    // an interlock may not refer to joints
    assert_refused(
        &edit("hip_trunk = \"theta\"", "hip_trunk = \"hip_swing\""),
        &["16:14: unknown name 'hip_swing'"],
    );
}

#[test]
fn locations_inside_strings_with_escapes_and_unicode() {
    // "\t" is two characters of source for one of value.
    assert_refused(
        &edit("hip_trunk = \"theta\"", "hip_trunk = \"theta\\t+ gamma\""),
        &["16:23: unknown name 'gamma'"],
    );
    // "\u03b8" is θ: six characters of source, two bytes of value.
    let text = edit("symbol = \"theta\"", "symbol = \"θ\"")
        .replace("theta - beta", "\\u03b8 - beta")
        .replace("\"2*theta\"", "\"2*θ\"")
        .replace("hip_trunk = \"theta\"", "hip_trunk = \"θ + gamma\"");
    assert_refused(&text, &["16:18: unknown name 'gamma'"]);
    let text = text.replace("θ + gamma", "θ");
    let spec = accept(&text);
    assert_eq!(spec.theta, "θ");
    assert_eq!(spec.phases[0].interlock[0].1.value.to_string(), "θ - beta");
    // In a multi-line string the first newline is not part of the value.
    assert_refused(
        &edit(
            "hip_trunk = \"theta\"",
            "hip_trunk = \"\"\"\n  theta +\n  gamma\"\"\"",
        ),
        &["18:3: unknown name 'gamma'"],
    );
}

#[test]
fn names_of_parameters_and_derived_values() {
    // A duplicate key is a TOML error.
    assert_refused(
        &edit("beta = 0.0", "beta = 0.0\nbeta = 1.0"),
        &["12:1: duplicate key 'beta'"],
    );
    assert_refused(
        &edit("beta = 0.0", "beta = 0.0\n\n[derived]\nbeta = \"2\""),
        &["14:1: duplicate name 'beta': it is already a parameter (line 11)"],
    );
    assert_refused(
        &edit("beta = 0.0", "theta = 0.0"),
        &[
            "11:1: parameter 'theta' has the name of the θ symbol ([theta].symbol)",
            "14:18: unknown name 'beta'",
        ],
    );
    assert_refused(
        &edit("beta = 0.0", "beta = 0.0\n\"2x\" = 1.0\nsin = 2.0"),
        &[
            "12:1: '2x' is not a valid parameter name (letters, digits and '_', not starting \
             with a digit)",
            "13:1: 'sin' is a function and cannot name a parameter",
        ],
    );
}

#[test]
fn theta_and_order_in_derived() {
    assert_refused(
        &edit("beta = 0.0", "beta = 0.0\n\n[derived]\nb2 = \"2*theta\""),
        &[
            "14:9: the θ symbol 'theta' cannot be used in [derived]: derived values are \
             constants of the interlock",
        ],
    );
    assert_refused(
        &edit(
            "beta = 0.0",
            "beta = 0.0\n\n[derived]\nb = \"2*c\"\nc = \"beta\"",
        ),
        &["14:8: 'c' is used before it is defined in [derived]"],
    );
    let spec = accept(&edit(
        "beta = 0.0",
        "beta = 0.0\n\n[derived]\nc = \"beta/2\"\nb = \"2*c\"",
    ));
    let mut arena = Arena::new();
    let table = spec.sym_table(&mut arena).unwrap();
    assert_eq!(table.values["b"], table.values["beta"]);
}

#[test]
fn many_errors_are_reported_at_once() {
    let text = edit("symbol = \"theta\"", "symbol = \"theta\"\nsymbl = 1")
        .replace("[-0.35, 0.35]", "[1, 0]")
        .replace("\"2*theta\"", "\"2*thetaa\"")
        .replace("\"theta\"\n\n[contacts]", "\"tan(theta)\"\n\n[contacts]");
    let got = refusal(&text);
    assert_eq!(
        got,
        [
            "<spec>:7:1: unknown key 'symbl' in [theta]",
            "<spec>:9:9: [theta].range: the lower bound 1 must be less than the upper bound 0",
            "<spec>:16:16: unknown name 'thetaa'",
            "<spec>:17:14: unknown function 'tan'",
        ]
    );
}

#[test]
fn type_errors() {
    assert_refused(
        &edit("name = \"gorilla2_sagittal\"", "name = 3"),
        &["2:8: [robot].name must be a string, found integer"],
    );
    assert_refused(
        &edit("\"2*theta\"", "2"),
        &["15:13: [interlock].hip_swing must be a string holding an expression, found integer"],
    );
    assert_refused(
        &format!("{BASE}gravity = [0, -9.81]\n"),
        &["26:11: [relabel].gravity must be a string holding an expression, found array"],
    );
    assert_refused(
        &format!("parameters = 1\n{}", edit("[parameters]\nbeta = 0.0\n", "")),
        &[
            "1:14: [parameters] must be a table, found integer",
            "13:18: unknown name 'beta'",
        ],
    );
}

#[test]
fn io_errors_name_the_path() {
    let path = Path::new("/nonexistent/pdac/spec.toml");
    let e = load_spec(path).unwrap_err();
    let text = e.to_string();
    assert!(
        text.starts_with(
            "/nonexistent/pdac/spec.toml: cannot read spec file /nonexistent/pdac/spec.toml: "
        ),
        "{text}"
    );
}

#[test]
fn errors_name_the_file() {
    let e = parse_spec(
        &edit("[theta]", "[theta"),
        Some(Path::new("robots/x/spec.toml")),
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "robots/x/spec.toml:5:7: unclosed table, expected `]`"
    );
}

#[test]
fn later_stages_report_at_spec_locations() {
    // What the URDF check will do: refuse a relabel name that is not a joint, at the name.
    let spec = load_spec(Path::new(SAGITTAL)).unwrap();
    let (_, expr) = &spec.relabel[2];
    let (name, span) = expr.value.name_uses()[1];
    assert_eq!(name, "hip_swing");
    let error = spec.expr_error(
        SpecErrorKind::UnknownJoint,
        expr,
        span,
        "no joint 'hip_swing' in the URDF (example)",
    );
    let errors = spec.errors(vec![
        error,
        spec.error_at(
            SpecErrorKind::UnknownJoint,
            spec.passive.loc,
            "example at the passive joint",
        ),
        SpecError::whole(SpecErrorKind::Format, "example of the whole file"),
    ]);
    let lines: Vec<String> = errors.to_string().lines().map(str::to_string).collect();
    let (line, col) = spec.line_col(spec.resolve_loc(expr, span));
    assert_eq!(
        &spec.source[spec.resolve_loc(expr, span).start..spec.resolve_loc(expr, span).end],
        "hip_swing"
    );
    assert_eq!(
        lines[0],
        format!("{SAGITTAL}:{line}:{col}: no joint 'hip_swing' in the URDF (example)")
    );
    assert!(lines[1].ends_with(": example at the passive joint"));
    assert_eq!(lines[2], format!("{SAGITTAL}: example of the whole file"));
    // and from nothing but the parts:
    let standalone = SpecErrors::new(
        "a\nbθc",
        None,
        vec![SpecError::at(SpecErrorKind::Format, Loc::new(5, 6), "here")],
    );
    assert_eq!(standalone.to_string(), "<spec>:2:3: here");
}

#[test]
fn line_and_column() {
    let text = "ab\nθx\n";
    assert_eq!(line_col(text, 0), (1, 1));
    assert_eq!(line_col(text, 2), (1, 3));
    assert_eq!(line_col(text, 3), (2, 1));
    assert_eq!(line_col(text, 5), (2, 2)); // after θ (two bytes)
    assert_eq!(line_col(text, 4), (2, 1)); // inside θ: θ itself
    assert_eq!(line_col(text, 7), (3, 1));
    assert_eq!(line_col(text, 99), (3, 1));
}

// ---------------------------------------------------------------------------------------------
// Robustness
// ---------------------------------------------------------------------------------------------

/// Random expressions of the grammar, as text.
fn expr_text() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![
        (0u32..100).prop_map(|n| n.to_string()),
        (0u32..1000).prop_map(|n| format!("{}", f64::from(n) / 100.0)),
        prop::sample::select(vec!["x", "y", "θ", "beta_1"]).prop_map(str::to_string),
    ];
    leaf.prop_recursive(6, 64, 2, |inner| {
        prop_oneof![
            (
                inner.clone(),
                prop::sample::select(vec!["+", "-", "*", "/", "^"]),
                inner.clone()
            )
                .prop_map(|(a, op, b)| format!("{a}{op}{b}")),
            inner.clone().prop_map(|a| format!("-{a}")),
            inner.clone().prop_map(|a| format!("({a})")),
            (prop::sample::select(vec!["sin", "cos", "sqrt"]), inner)
                .prop_map(|(f, a)| format!("{f}({a})")),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn parse_expr_never_panics(text in ".{0,40}") {
        if let Err(e) = parse_expr(&text) {
            prop_assert!(e.span.start <= e.span.end && e.span.end <= text.len());
        }
    }

    #[test]
    fn parse_expr_never_panics_on_near_expressions(
        text in "[-+*/^() 0-9.eθxsinco,]{0,30}"
    ) {
        if let Ok(e) = parse_expr(&text) {
            let mut arena = Arena::new();
            let _ = e.to_sym(&mut arena, &mut |n, a| Some(a.var(n)));
        }
    }

    #[test]
    fn display_round_trips(text in expr_text()) {
        let e = parse_expr(&text).unwrap();
        let shown = e.to_string();
        let again = parse_expr(&shown).unwrap();
        prop_assert_eq!(again.to_string(), shown);
    }

    #[test]
    fn parse_spec_never_panics_on_random_text(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let text = String::from_utf8_lossy(&bytes);
        check_never_panics(&text);
    }

    #[test]
    fn parse_spec_never_panics_on_mutated_specs(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..4, ".{0,3}"), 1..4),
        lateral in any::<bool>(),
    ) {
        let mut chars: Vec<char> = if lateral { LATERAL } else { BASE }.chars().collect();
        for (at, len, insert) in edits {
            let i = at.index(chars.len() + 1);
            let end = (i + len).min(chars.len());
            chars.splice(i..end, insert.chars());
        }
        let text: String = chars.into_iter().collect();
        check_never_panics(&text);
    }
}

/// Parses `text`; on refusal every location must lie in it and render.
fn check_never_panics(text: &str) {
    if let Err(e) = parse_spec(text, None) {
        assert!(!e.is_empty());
        for err in &e {
            if let Some(loc) = err.loc {
                assert!(loc.start <= loc.end && loc.end <= text.len(), "{err:?}");
            }
        }
        let _ = e.to_string();
    }
}
