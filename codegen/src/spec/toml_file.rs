//! Reading a spec from TOML: a walk over the spanned document of `toml`, which checks every
//! section, key and value and collects all the problems it finds, each at its location.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use toml::Spanned;
use toml::de::{DeString, DeTable, DeValue};

use super::lang::{self, Expr, Func, Span};
use super::{
    Contact, Loc, Located, MAIN_PHASE, Phase, Spec, SpecError, SpecErrorKind, SpecErrors, inner_loc,
};
use crate::sym::{Arena, ExprId};

type Key<'a> = Spanned<DeString<'a>>;
type Val<'a> = Spanned<DeValue<'a>>;

fn loc<T>(s: &Spanned<T>) -> Loc {
    s.span().into()
}

/// The entries of a table in file order (`toml` keeps them sorted by key).
fn entries<'t, 'a>(t: &'t DeTable<'a>) -> Vec<(&'t Key<'a>, &'t Val<'a>)> {
    let mut v: Vec<_> = t.iter().collect();
    v.sort_by_key(|(k, _)| k.span().start);
    v
}

/// A table being read: its dotted name (`theta`, `phases.A`), where it is, its entries.
struct Section<'t, 'a> {
    name: String,
    loc: Loc,
    entries: Vec<(&'t Key<'a>, &'t Val<'a>)>,
}

impl<'t, 'a> Section<'t, 'a> {
    fn get(&self, key: &str) -> Option<(&'t Key<'a>, &'t Val<'a>)> {
        self.entries
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .copied()
    }

    /// `[name].key`, for messages.
    fn key_path(&self, key: &str) -> String {
        format!("[{}].{key}", self.name)
    }
}

struct Walker<'s> {
    src: &'s str,
    errors: Vec<SpecError>,
}

/// What an expression may refer to.
enum Scope<'x> {
    /// θ, the parameters and the derived values.
    Interlock,
    /// The parameters and the derived values before the one at this index.
    Derived(usize),
    /// Anything (names are checked against the URDF later).
    Relabel(&'x mut Arena),
}

/// The names and symbols known while checking expressions.
struct Names {
    theta: Option<String>,
    parameters: HashMap<String, Loc>,
    /// Derived names in file order.
    derived: Vec<String>,
    arena: Arena,
    values: HashMap<String, ExprId>,
}

impl<'s> Walker<'s> {
    /// A [`SpecErrorKind::Format`] error at `loc`.
    fn err(&mut self, loc: Loc, message: impl Into<String>) {
        self.errors
            .push(SpecError::at(SpecErrorKind::Format, loc, message));
    }

    /// A [`SpecErrorKind::Expression`] error at `loc`.
    fn expr_err(&mut self, loc: Loc, message: impl Into<String>) {
        self.errors
            .push(SpecError::at(SpecErrorKind::Expression, loc, message));
    }

    fn line(&self, loc: Loc) -> usize {
        super::line_col(self.src, loc.start).0
    }

    /// The table of `val`, as the section `[name]`.
    fn section<'t, 'a>(&mut self, name: &str, val: &'t Val<'a>) -> Option<Section<'t, 'a>> {
        match val.get_ref() {
            DeValue::Table(t) => Some(Section {
                name: name.to_string(),
                loc: loc(val),
                entries: entries(t),
            }),
            other => {
                self.err(
                    loc(val),
                    format!("[{name}] must be a table, found {}", other.type_str()),
                );
                None
            }
        }
    }

    /// Refuse the keys of `sec` that are not in `allowed`.
    fn check_keys(&mut self, sec: &Section, allowed: &[&str]) {
        for (k, _) in &sec.entries {
            if !allowed.contains(&k.get_ref().as_ref()) {
                self.err(
                    loc(*k),
                    format!("unknown key '{}' in [{}]", k.get_ref(), sec.name),
                );
            }
        }
    }

    fn missing(&mut self, sec: &Section, key: &str) {
        self.err(sec.loc, format!("missing {}", sec.key_path(key)));
    }

    /// A string value; `what` names it in messages.
    fn string_value(&mut self, what: &str, val: &Val) -> Option<Located<String>> {
        match val.get_ref() {
            DeValue::String(s) if s.trim().is_empty() => {
                self.err(loc(val), format!("{what} is empty"));
                None
            }
            DeValue::String(s) => Some(Located::new(s.to_string(), loc(val))),
            other => {
                self.err(
                    loc(val),
                    format!("{what} must be a string, found {}", other.type_str()),
                );
                None
            }
        }
    }

    /// The string `[sec].key`, reporting it missing if `required`.
    fn string(&mut self, sec: &Section, key: &str, required: bool) -> Option<Located<String>> {
        match sec.get(key) {
            Some((_, v)) => self.string_value(&sec.key_path(key), v),
            None => {
                if required {
                    self.missing(sec, key);
                }
                None
            }
        }
    }

    /// A finite number (integer or float).
    fn number(&mut self, what: &str, val: &Val) -> Option<f64> {
        let x = match val.get_ref() {
            DeValue::Integer(i) => match i64::from_str_radix(i.as_str(), i.radix()) {
                Ok(i) => i as f64,
                Err(_) => {
                    let raw = self.src.get(val.span()).unwrap_or("?");
                    self.err(
                        loc(val),
                        format!(
                            "{what}: the integer {raw} is beyond TOML's integers (64 bits); \
                             write it as a float ({raw}.0)"
                        ),
                    );
                    return None;
                }
            },
            DeValue::Float(f) => f.as_str().parse().unwrap_or(f64::NAN),
            other => {
                self.err(
                    loc(val),
                    format!("{what} must be a number, found {}", other.type_str()),
                );
                return None;
            }
        };
        if !x.is_finite() {
            let raw = self.src.get(val.span()).unwrap_or("?");
            self.err(
                loc(val),
                format!("{what} must be a finite number, found {raw}"),
            );
            return None;
        }
        Some(x)
    }

    /// An array of `n` finite numbers.
    fn numbers(&mut self, what: &str, val: &Val, n: usize, shape: &str) -> Option<Vec<f64>> {
        let items = match val.get_ref() {
            DeValue::Array(a) if a.len() == n => a,
            _ => {
                self.err(
                    loc(val),
                    format!("{what} must be an array of {n} numbers {shape}"),
                );
                return None;
            }
        };
        let xs: Vec<Option<f64>> = items.iter().map(|x| self.number(what, x)).collect();
        xs.into_iter().collect()
    }

    /// A range `[lower, upper]` with lower < upper.
    fn range(&mut self, what: &str, val: &Val) -> Option<(f64, f64)> {
        let xs = self.numbers(what, val, 2, "[lower, upper]")?;
        if xs[0] >= xs[1] {
            self.err(
                loc(val),
                format!(
                    "{what}: the lower bound {} must be less than the upper bound {}",
                    xs[0], xs[1]
                ),
            );
            return None;
        }
        Some((xs[0], xs[1]))
    }

    /// A range of θ: a [`Self::range`] within [−π, π], since θ is an angle about the contact
    /// point (a range of 1e308 made every check of the interlock NaN).
    fn theta_range(&mut self, what: &str, val: &Val) -> Option<(f64, f64)> {
        let (lo, hi) = self.range(what, val)?;
        let pi = std::f64::consts::PI;
        if lo < -pi || hi > pi {
            self.err(
                loc(val),
                format!(
                    "{what}: [{lo}, {hi}] is not within [-π, π]: θ is an angle about the contact \
                     point"
                ),
            );
            return None;
        }
        Some((lo, hi))
    }

    /// An expression in a string: parsed, its errors located inside the string.
    fn expr(&mut self, what: &str, val: &Val) -> Option<Located<Expr>> {
        let DeValue::String(text) = val.get_ref() else {
            self.err(
                loc(val),
                format!(
                    "{what} must be a string holding an expression, found {}",
                    val.get_ref().type_str()
                ),
            );
            return None;
        };
        match lang::parse_expr(text) {
            Ok(e) => Some(Located::new(e, loc(val))),
            Err(e) => {
                let at = inner_loc(self.src, loc(val), e.span);
                self.expr_err(at, e.message);
                None
            }
        }
    }

    /// Check that `name` may name a parameter, a derived value or a contact.
    fn check_name(&mut self, kind: &str, name: &Located<String>, theta: Option<&str>) -> bool {
        let n = name.value.as_str();
        if Func::from_name(n).is_some() {
            self.err(
                name.loc,
                format!("'{n}' is a function and cannot name a {kind}"),
            );
            false
        } else if !lang::is_name(n) {
            self.err(
                name.loc,
                format!(
                    "'{n}' is not a valid {kind} name (letters, digits and '_', not starting \
                     with a digit)"
                ),
            );
            false
        } else if Some(n) == theta {
            self.err(
                name.loc,
                format!("{kind} '{n}' has the name of the θ symbol ([theta].symbol)"),
            );
            false
        } else {
            true
        }
    }

    /// Check the names an expression uses and build it in the scratch arena; errors are
    /// located in the spec file. Returns the expression's id if it is sound.
    fn check_expr(
        &mut self,
        expr: &Located<Expr>,
        names: &mut Names,
        scope: Scope,
    ) -> Option<ExprId> {
        let at = |span: Span, src: &str| inner_loc(src, expr.loc, span);
        let mut bad = false;
        let mut reported: HashSet<&str> = HashSet::new();
        if !matches!(scope, Scope::Relabel(_)) {
            for (n, span) in expr.value.name_uses() {
                let is_theta = names.theta.as_deref() == Some(n);
                let is_param = names.parameters.contains_key(n);
                let derived_index = names.derived.iter().position(|d| d == n);
                let message = match (&scope, is_theta, is_param, derived_index) {
                    (_, _, true, _) => continue,
                    (Scope::Interlock, true, _, _) => continue,
                    (Scope::Interlock, _, _, Some(_)) => continue,
                    (Scope::Derived(me), _, _, Some(i)) if i < *me => continue,
                    (Scope::Derived(_), true, _, _) => format!(
                        "the θ symbol '{n}' cannot be used in [derived]: derived values are \
                         constants of the interlock"
                    ),
                    (Scope::Derived(_), _, _, Some(_)) => {
                        format!("'{n}' is used before it is defined in [derived]")
                    }
                    _ if names.theta.is_none() => continue,
                    _ => format!("unknown name '{n}'"),
                };
                bad = true;
                if reported.insert(n) {
                    self.expr_err(at(span, self.src), message);
                }
            }
        }
        if bad {
            return None;
        }
        let result = match scope {
            Scope::Relabel(arena) => expr
                .value
                .to_sym(arena, &mut |n: &str, a: &mut Arena| Some(a.var(n))),
            _ => {
                let Names { arena, values, .. } = names;
                // A name whose definition was refused (already reported) gets a placeholder.
                expr.value.to_sym(arena, &mut |n: &str, a: &mut Arena| {
                    values.get(n).copied().or_else(|| Some(a.var(n)))
                })
            }
        };
        match result {
            Ok(e) => Some(e),
            Err(e) => {
                self.expr_err(at(e.span, self.src), e.message);
                None
            }
        }
    }

    /// The entries of `sec` as joint → expression, each parsed and checked: in the scope of an
    /// interlock, or (`relabel`) with any name allowed.
    fn joint_exprs(
        &mut self,
        sec: &Section,
        names: &mut Names,
        relabel: bool,
    ) -> Vec<(Located<String>, Located<Expr>)> {
        let mut out = Vec::new();
        let mut scratch = Arena::new();
        for (k, v) in &sec.entries {
            let Some(expr) = self.expr(&sec.key_path(k.get_ref()), v) else {
                continue;
            };
            let scope = if relabel {
                Scope::Relabel(&mut scratch)
            } else {
                Scope::Interlock
            };
            if self.check_expr(&expr, names, scope).is_some() {
                out.push((Located::new(k.get_ref().to_string(), loc(*k)), expr));
            }
        }
        out
    }
}

/// A TOML syntax error as a spec error.
fn toml_error(src: &str, e: &toml::de::Error) -> SpecError {
    let span = e.span();
    let mut message = e.message().to_string();
    if message == "duplicate key"
        && let Some(key) = span.clone().and_then(|s| src.get(s))
    {
        message = format!("duplicate key '{}'", key.trim_matches(['"', '\'']));
    }
    SpecError::new(SpecErrorKind::Syntax, message, span.map(Loc::from))
}

/// See [`super::parse_spec`].
pub(crate) fn parse(text: &str, path: Option<&Path>) -> Result<Spec, SpecErrors> {
    let fail = |errors| SpecErrors::new(text, path.map(Path::to_path_buf), errors);
    let (root, syntax) = DeTable::parse_recoverable(text);
    if !syntax.is_empty() {
        return Err(fail(syntax.iter().map(|e| toml_error(text, e)).collect()));
    }
    let mut w = Walker {
        src: text,
        errors: Vec::new(),
    };

    // ---- the sections ----
    const SECTIONS: [&str; 9] = [
        "robot",
        "theta",
        "parameters",
        "derived",
        "interlock",
        "phases",
        "contacts",
        "relabel",
        "gait",
    ];
    let mut sections: HashMap<&str, (Loc, Option<Section>)> = HashMap::new();
    for (k, v) in entries(root.get_ref()) {
        let name = k.get_ref().as_ref();
        match SECTIONS.iter().find(|s| **s == name) {
            Some(s) => {
                let sec = w.section(s, v);
                sections.insert(s, (loc(k), sec));
            }
            None if v.get_ref().is_table() => w.err(loc(k), format!("unknown section [{name}]")),
            None => w.err(loc(k), format!("unknown key '{name}' at the top level")),
        }
    }
    for required in ["robot", "theta"] {
        if !sections.contains_key(required) {
            w.errors.push(SpecError::whole(
                SpecErrorKind::Format,
                format!("missing [{required}]"),
            ));
        }
    }
    let phases_key = sections.get("phases").map(|(l, _)| *l);
    let interlock_key = sections.get("interlock").map(|(l, _)| *l);
    match (interlock_key, phases_key) {
        (Some(a), Some(b)) => w.err(
            if b.start > a.start { b } else { a },
            "both [interlock] and [phases]: a spec has either one [interlock] or [phases]",
        ),
        (None, None) => w.errors.push(SpecError::whole(
            SpecErrorKind::Format,
            "missing [interlock] (or [phases], for an interlock in phases)",
        )),
        _ => {}
    }
    let phased = phases_key.is_some();
    let mut take = |s: &str| sections.remove(s).and_then(|(_, sec)| sec);

    // ---- [robot] ----
    let mut name = None;
    let mut urdf = None;
    let mut gravity = None;
    let mut inertia = crate::urdf::InertiaPolicy::default();
    if let Some(sec) = take("robot") {
        w.check_keys(&sec, &["name", "urdf", "gravity", "inertia"]);
        name = w.string(&sec, "name", true);
        if let Some(n) = &name
            && let Some(c) = n.value.chars().find(|&c| crate::input::is_hidden(c))
        {
            w.err(
                n.loc,
                format!(
                    "the robot's name has the character U+{:04X}, which a terminal does not show \
                     as itself (a control or text-direction character): names must be printable",
                    u32::from(c)
                ),
            );
        }
        urdf = w.string(&sec, "urdf", true);
        if let Some(policy) = w.string(&sec, "inertia", false) {
            match policy.value.parse() {
                Ok(p) => inertia = p,
                Err(e) => w.err(policy.loc, e),
            }
        }
        if let Some((_, v)) = sec.get("gravity") {
            gravity = w
                .numbers(&sec.key_path("gravity"), v, 3, "[x, y, z]")
                .map(|g| [g[0], g[1], g[2]]);
        }
    }

    // ---- [theta] ----
    let mut theta = None;
    let mut passive = None;
    let mut main_range = None;
    if let Some(sec) = take("theta") {
        w.check_keys(&sec, &["symbol", "passive", "range"]);
        if let Some(sym) = w.string(&sec, "symbol", true)
            && w.check_name("θ symbol", &sym, None)
        {
            theta = Some(sym.value);
        }
        passive = w.string(&sec, "passive", true);
        match (sec.get("range"), phased) {
            (Some((k, _)), true) => w.err(
                loc(k),
                "[theta].range is not allowed with [phases]: each phase has its own range",
            ),
            (Some((_, v)), false) => main_range = w.theta_range("[theta].range", v),
            (None, false) => w.missing(&sec, "range"),
            (None, true) => {}
        }
    }

    // ---- [parameters] ----
    let mut names = Names {
        theta: theta.clone(),
        parameters: HashMap::new(),
        derived: Vec::new(),
        arena: Arena::new(),
        values: HashMap::new(),
    };
    if let Some(t) = &theta {
        let e = names.arena.var(t);
        names.values.insert(t.clone(), e);
    }
    let mut parameters = Vec::new();
    if let Some(sec) = take("parameters") {
        for (k, v) in &sec.entries {
            let pname = Located::new(k.get_ref().to_string(), loc(*k));
            let ok = w.check_name("parameter", &pname, theta.as_deref());
            let value = w.number(&sec.key_path(k.get_ref()), v);
            if ok {
                // Known as a parameter even if its value is refused, so that its uses are not
                // reported again.
                names.parameters.insert(pname.value.clone(), pname.loc);
                let e = names.arena.param(&pname.value, value.unwrap_or(0.0));
                names.values.insert(pname.value.clone(), e);
                if let Some(x) = value {
                    parameters.push((pname, x));
                }
            }
        }
    }

    // ---- [derived] ----
    let mut derived = Vec::new();
    if let Some(sec) = take("derived") {
        names.derived = sec
            .entries
            .iter()
            .map(|(k, _)| k.get_ref().to_string())
            .collect();
        for (i, (k, v)) in sec.entries.iter().enumerate() {
            let dname = Located::new(k.get_ref().to_string(), loc(*k));
            let mut ok = w.check_name("derived value", &dname, theta.as_deref());
            if let Some(&ploc) = names.parameters.get(&dname.value) {
                let line = w.line(ploc);
                w.err(
                    dname.loc,
                    format!(
                        "duplicate name '{}': it is already a parameter (line {line})",
                        dname.value
                    ),
                );
                ok = false;
            }
            let Some(expr) = w.expr(&sec.key_path(k.get_ref()), v) else {
                continue;
            };
            if let Some(e) = w.check_expr(&expr, &mut names, Scope::Derived(i))
                && ok
            {
                names.values.insert(dname.value.clone(), e);
                derived.push((dname, expr));
            }
        }
    }

    // ---- [interlock] / [phases] ----
    let mut phases = Vec::new();
    // Each interlock table's name and joints, refused expressions included.
    let mut interlock_keys: Vec<(String, Vec<String>)> = Vec::new();
    let keys_of = |sec: &Section| -> Vec<String> {
        sec.entries
            .iter()
            .map(|(k, _)| k.get_ref().to_string())
            .collect()
    };
    if let Some(sec) = take("interlock") {
        interlock_keys.push(("[interlock]".to_string(), keys_of(&sec)));
        let interlock = w.joint_exprs(&sec, &mut names, false);
        if sec.entries.is_empty() {
            w.err(sec.loc, "[interlock] is empty");
        }
        if let Some(range) = main_range {
            phases.push(Phase {
                name: MAIN_PHASE.to_string(),
                range,
                interlock,
            });
        }
    }
    if let Some(sec) = take("phases") {
        if sec.entries.is_empty() {
            w.err(sec.loc, "[phases] has no phase");
        }
        for (k, v) in &sec.entries {
            let pname = k.get_ref().to_string();
            if pname == MAIN_PHASE {
                w.err(
                    loc(*k),
                    format!("phase name '{MAIN_PHASE}' is reserved for a spec with [interlock]"),
                );
            } else if !lang::is_name(&pname) {
                w.err(loc(*k), format!("'{pname}' is not a valid phase name"));
            }
            let Some(ph) = w.section(&format!("phases.{pname}"), v) else {
                continue;
            };
            w.check_keys(&ph, &["range", "interlock"]);
            let range = match ph.get("range") {
                Some((_, r)) => w.theta_range(&ph.key_path("range"), r),
                None => {
                    w.missing(&ph, "range");
                    None
                }
            };
            let interlock = match ph.get("interlock") {
                Some((_, il)) => w
                    .section(&format!("phases.{pname}.interlock"), il)
                    .map(|il| {
                        interlock_keys.push((format!("[phases.{pname}].interlock"), keys_of(&il)));
                        if il.entries.is_empty() {
                            w.err(il.loc, format!("[phases.{pname}].interlock is empty"));
                        }
                        w.joint_exprs(&il, &mut names, false)
                    }),
                None => {
                    w.missing(&ph, "interlock");
                    None
                }
            };
            if let (Some(range), Some(interlock)) = (range, interlock) {
                phases.push(Phase {
                    name: pname,
                    range,
                    interlock,
                });
            }
        }
    }
    if let Some(p) = &passive {
        for (section, joints) in &interlock_keys {
            if !joints.contains(&p.value) {
                w.err(
                    p.loc,
                    format!(
                        "the passive joint '{}' has no expression in {section}",
                        p.value
                    ),
                );
            }
        }
    }

    // ---- [contacts] ----
    let mut contacts = Vec::new();
    if let Some(sec) = take("contacts") {
        for (k, v) in &sec.entries {
            let cname = Located::new(k.get_ref().to_string(), loc(*k));
            let ok = w.check_name("contact", &cname, None);
            let Some(c) = w.section(&format!("contacts.{}", cname.value), v) else {
                continue;
            };
            w.check_keys(&c, &["link", "point"]);
            let link = w.string(&c, "link", true);
            let point = match c.get("point") {
                Some((_, p)) => w.numbers(&c.key_path("point"), p, 3, "[x, y, z]"),
                None => {
                    w.missing(&c, "point");
                    None
                }
            };
            if let (true, Some(link), Some(p)) = (ok, link, point) {
                contacts.push(Contact {
                    name: cname.value,
                    link,
                    point: [p[0], p[1], p[2]],
                });
            }
        }
    }

    // ---- [relabel] ----
    let relabel = match take("relabel") {
        Some(sec) => w.joint_exprs(&sec, &mut names, true),
        None => Vec::new(),
    };

    // ---- [gait] ----
    let mut gait = None;
    if let Some(sec) = take("gait") {
        w.check_keys(&sec, &["design", "range"]);
        let design = w.string(&sec, "design", true);
        let range = match sec.get("range") {
            Some((_, v)) => w.range(&sec.key_path("range"), v),
            None => {
                w.missing(&sec, "range");
                None
            }
        };
        if let (Some(design), Some(range)) = (design, range) {
            gait = Some(super::Gait { design, range });
        }
    }

    if !w.errors.is_empty() {
        return Err(fail(w.errors));
    }
    let (Some(name), Some(urdf), Some(theta), Some(passive)) = (name, urdf, theta, passive) else {
        // Unreachable: each of them missing was reported.
        return Err(fail(vec![SpecError::whole(
            SpecErrorKind::Format,
            "incomplete spec",
        )]));
    };
    let urdf_path = match path.and_then(Path::parent) {
        Some(dir) => dir.join(&urdf.value),
        None => PathBuf::from(&urdf.value),
    };
    Ok(Spec {
        name: name.value,
        path: path.map(Path::to_path_buf),
        source: text.to_string(),
        urdf: urdf_path,
        inertia,
        gravity,
        theta,
        passive,
        parameters,
        derived,
        phases,
        contacts,
        relabel,
        gait,
    })
}
