//! The robot spec: which joint is passive, how every joint is interlocked with the angle θ
//! around the contact point, the contact points and the relabelling of joints at foot contact.
//!
//! A spec is a TOML file next to the robot's URDF (see `robots/gorilla2/sagittal.toml`):
//!
//! | section | what | paper |
//! |---|---|---|
//! | `[robot]` | `name`, `urdf` (relative to the spec file), optional `gravity = [x, y, z]` and `inertia = "strict" \| "as-given" \| "balance"` ([`crate::urdf::InertiaPolicy`]) | |
//! | `[theta]` | `symbol` (θ's name in expressions), `passive` (the joint with τ = 0), `range = [lo, hi]` | Eqs. 1-2 |
//! | `[parameters]` | runtime parameters of the interlock with their defaults (`beta = 0.0`) | Eq. 22 |
//! | `[derived]` | optional named expressions of parameters, in order, each may use earlier ones | Eqs. 52-56 |
//! | `[interlock]` | every DOF joint as an expression of θ and the parameters | Eqs. 21-23 |
//! | `[phases.<name>]` | instead of `[interlock]` and `[theta].range`: `range` and `interlock` of each phase | Eqs. 50-51 |
//! | `[contacts]` | `name = { link = "...", point = [x, y, z] }`, points in the link's frame | |
//! | `[relabel]` | optional: each joint's value after foot contact, as an expression of the joints before it | |
//!
//! Expressions are strings in the language of [`lang`]. [`parse_spec`] checks everything
//! that needs no URDF (sections and keys, types, ranges, names, every expression, the names an
//! interlock uses) and reports all problems it finds, each at its place in the file; the
//! checks against the URDF (unknown or missing joints and links, relabel names) belong to later
//! stages, which report at spec locations through [`Spec::source`], [`Spec::error_at`] and
//! [`SpecErrors::new`].

pub mod error;
pub mod lang;
mod strings;
mod toml_file;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::sym::{Arena, ExprId};

pub use error::{SpecError, SpecErrorKind, SpecErrors};
pub use lang::{Expr, ExprKind, Func, LangError, Span, parse_expr};
pub use strings::inner_loc;

/// The name of the single phase of a spec written with `[interlock]`.
pub const MAIN_PHASE: &str = "main";

/// A byte range `start..end` of the spec file's text.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Loc {
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

impl Loc {
    /// The location `start..end`.
    pub fn new(start: usize, end: usize) -> Loc {
        Loc { start, end }
    }
}

impl From<std::ops::Range<usize>> for Loc {
    fn from(r: std::ops::Range<usize>) -> Loc {
        Loc::new(r.start, r.end)
    }
}

/// A value with the place in the spec file it was read from.
#[derive(Debug, Clone, PartialEq)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// Where: for a key, the key; for a value, the whole value (a string's quotes included).
    pub loc: Loc,
}

impl<T> Located<T> {
    /// `value` at `loc`.
    pub fn new(value: T, loc: Loc) -> Located<T> {
        Located { value, loc }
    }
}

/// One phase of the interlock: a range of θ and every joint as a function of θ on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Phase {
    /// `main` for a spec with `[interlock]`, else the key of `[phases.<name>]`.
    pub name: String,
    /// θ's range in the phase, lower < upper (rad).
    pub range: (f64, f64),
    /// Joint name → its expression of θ, the parameters and the derived values, in file order.
    pub interlock: Vec<(Located<String>, Located<Expr>)>,
}

/// A named point fixed to a link (a foot's contact point).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// The contact's name (its key in `[contacts]`).
    pub name: String,
    /// The link it is fixed to.
    pub link: Located<String>,
    /// The point in the link's frame (m).
    pub point: [f64; 3],
}

/// A parsed, syntactically and semantically checked robot spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    /// `[robot].name`.
    pub name: String,
    /// The spec file, if it was loaded from one.
    pub path: Option<PathBuf>,
    /// The spec's text: every [`Loc`] is a byte range of it.
    pub source: String,
    /// The URDF, resolved relative to the spec file's folder (as written if there is no file).
    pub urdf: PathBuf,
    /// What to do with the URDF's inertia tensors that no rigid body has (`[robot].inertia`,
    /// default strict; the command line and the builder may set it).
    pub inertia: crate::urdf::InertiaPolicy,
    /// Gravity in the root frame (m/s²), if the spec sets it.
    pub gravity: Option<[f64; 3]>,
    /// The name of θ, the angle around the contact point (paper Eq. 2), in expressions.
    pub theta: String,
    /// The passive joint (τ = 0, paper Eq. 1).
    pub passive: Located<String>,
    /// Runtime parameters of the interlock with their defaults, in file order.
    pub parameters: Vec<(Located<String>, f64)>,
    /// Named expressions of the parameters, in order; each may use the earlier ones.
    pub derived: Vec<(Located<String>, Located<Expr>)>,
    /// The interlock's phases: exactly one, named [`MAIN_PHASE`], for a spec with `[interlock]`.
    pub phases: Vec<Phase>,
    /// The contact points, in file order.
    pub contacts: Vec<Contact>,
    /// At foot contact, each joint's new value as an expression of the joints' old values.
    /// Only parsed here: that its names are joints is checked against the URDF later.
    pub relabel: Vec<(Located<String>, Located<Expr>)>,
    /// `[gait]`: the parameter that gait design solves for by default, and where to search it.
    pub gait: Option<Gait>,
}

/// `[gait]` of a spec: which parameter `pdac design` solves for by default (`design`, a URDF
/// parameter or a spec parameter; the reference robot's trunk lean `pitch_hip_trunk`) and the
/// interval it is searched on (`range`, in the parameter's unit).
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// The parameter's name.
    pub design: Located<String>,
    /// The search interval [lo, hi].
    pub range: (f64, f64),
}

/// The expressions, in one arena, of θ, the parameters and the derived values of a spec.
#[derive(Debug, Clone)]
pub struct SymTable {
    /// θ, a variable.
    pub theta: ExprId,
    /// Parameters (as arena parameters with their defaults) and derived values (as their
    /// expressions of the parameters), by name.
    pub values: HashMap<String, ExprId>,
}

impl SymTable {
    /// The expression of a name an interlock may use: θ, a parameter or a derived value.
    pub fn get(&self, theta_name: &str, name: &str) -> Option<ExprId> {
        if name == theta_name {
            Some(self.theta)
        } else {
            self.values.get(name).copied()
        }
    }
}

/// 1-based line and column of a byte offset of `text`; the column counts characters. An
/// offset past the end is the end; one inside a character is that character.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.matches('\n').count() + 1;
    let col = before[line_start..].chars().count() + 1;
    (line, col)
}

/// Parse and check a spec. `path` is the file it came from, if any: the URDF is resolved
/// relative to its folder, and errors name it.
pub fn parse_spec(text: &str, path: Option<&Path>) -> Result<Spec, SpecErrors> {
    toml_file::parse(text, path)
}

/// Read, parse and check a spec file.
pub fn load_spec(path: &Path) -> Result<Spec, SpecErrors> {
    match crate::input::read_input(path) {
        Ok(text) => parse_spec(&text, Some(path)),
        Err(e) => Err(SpecErrors::new(
            "",
            Some(path.to_path_buf()),
            vec![SpecError::whole(
                SpecErrorKind::Read,
                format!("cannot read spec file {}: {e}", path.display()),
            )],
        )),
    }
}

impl Spec {
    /// The phase of a name.
    pub fn phase(&self, name: &str) -> Option<&Phase> {
        self.phases.iter().find(|p| p.name == name)
    }

    /// The default of a parameter.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|(n, _)| n.value == name)
            .map(|(_, v)| *v)
    }

    /// Whether the spec was written with `[phases]` rather than `[interlock]`.
    pub fn is_phased(&self) -> bool {
        !(self.phases.len() == 1 && self.phases[0].name == MAIN_PHASE)
    }

    /// The location in the spec file of the bytes `inner` of an expression's text (a span of a
    /// node of `expr.value`, which is relative to the string's contents).
    pub fn resolve_loc(&self, expr: &Located<Expr>, inner: Span) -> Loc {
        inner_loc(&self.source, expr.loc, inner)
    }

    /// An error at the node `inner` of an expression of this spec.
    pub fn expr_error(
        &self,
        kind: SpecErrorKind,
        expr: &Located<Expr>,
        inner: Span,
        message: impl Into<String>,
    ) -> SpecError {
        SpecError::at(kind, self.resolve_loc(expr, inner), message)
    }

    /// An error at a location of this spec.
    pub fn error_at(&self, kind: SpecErrorKind, loc: Loc, message: impl Into<String>) -> SpecError {
        SpecError::at(kind, loc, message)
    }

    /// Errors of this spec, with its text and path, ready to render.
    pub fn errors(&self, errors: Vec<SpecError>) -> SpecErrors {
        SpecErrors::new(self.source.clone(), self.path.clone(), errors)
    }

    /// 1-based line and column (in characters) of a location of this spec.
    pub fn line_col(&self, loc: Loc) -> (usize, usize) {
        line_col(&self.source, loc.start)
    }

    /// θ (a variable), the parameters (arena parameters with the spec's defaults) and the
    /// derived values (their expressions, built in order) in `arena`.
    ///
    /// Names are declared with [`Arena::declare`], which returns an existing symbol of the same
    /// name: a parameter of the spec named like a parameter of the URDF model would share it.
    pub fn sym_table(&self, arena: &mut Arena) -> Result<SymTable, SpecErrors> {
        let theta = arena.var(&self.theta);
        let mut values = HashMap::new();
        for (name, default) in &self.parameters {
            values.insert(name.value.clone(), arena.param(&name.value, *default));
        }
        let mut errors = Vec::new();
        for (name, expr) in &self.derived {
            let mut resolve = |n: &str, _: &mut Arena| values.get(n).copied();
            match expr.value.to_sym(arena, &mut resolve) {
                Ok(e) => {
                    values.insert(name.value.clone(), e);
                }
                Err(e) => {
                    errors.push(self.expr_error(SpecErrorKind::Expression, expr, e.span, e.message))
                }
            }
        }
        if errors.is_empty() {
            Ok(SymTable { theta, values })
        } else {
            Err(self.errors(errors))
        }
    }

    /// The interlock of a phase in `arena`: each joint with its expression, in file order.
    pub fn interlock_sym(
        &self,
        phase: &Phase,
        arena: &mut Arena,
        table: &SymTable,
    ) -> Result<Vec<(String, ExprId)>, SpecErrors> {
        let mut out = Vec::new();
        let mut errors = Vec::new();
        for (joint, expr) in &phase.interlock {
            let mut resolve = |n: &str, _: &mut Arena| table.get(&self.theta, n);
            match expr.value.to_sym(arena, &mut resolve) {
                Ok(e) => out.push((joint.value.clone(), e)),
                Err(e) => {
                    errors.push(self.expr_error(SpecErrorKind::Expression, expr, e.span, e.message))
                }
            }
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(self.errors(errors))
        }
    }
}
