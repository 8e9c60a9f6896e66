//! Emission: the derived model of a robot as a module of straight-line Rust.
//!
//! Takes the full [`Dynamics`] and the [`Reduced`] model of each phase and yields Rust tokens
//! (`quote`), formatted by `prettyplease`: a `Params` struct whose `Default` holds the URDF's and
//! the spec's values, a `Robot` implementing `pdac_runtime::FullModel`, and one struct a phase
//! implementing `pdac_runtime::ReducedModel`. Every shared subexpression of a function is computed
//! once, into a `let` (the DAG's sharing is the common-subexpression elimination); nothing
//! allocates; the code needs only `core` and `pdac-runtime` and uses absolute paths, so that it
//! compiles wherever it is put. Output is deterministic: the same input gives the same bytes.
//!
//! The module is printed artefact by artefact, one module each, from programs the lowering stage
//! makes (CSE and scheduling, `crate::lower`); this module holds the inputs, [`emit`] (which puts
//! the artefacts together, in the file's order) and what they share (identifiers, comments):
//!
//! - `params`: the `Params` struct, its `Default` and the parameters by name;
//! - `full`: the full model `Robot` (M, G, C(q, q̇)q̇);
//! - `precomputed`: `RobotPrecomputed` and each phase's `Phase…Precomputed`;
//! - `points`: the contact points and the centre of mass, with their Jacobians;
//! - `impact`: each phase's reduced impact maps and the full rigid impact;
//! - `phases`: the reduced model of each phase;
//! - `walker`: the robot contract `pdac_runtime::Walker` (or why the robot has none);
//! - `lateral`: the lateral robot contract `pdac_runtime::LateralWalker`.

use std::collections::{BTreeMap, HashMap};

use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};

use crate::dynamics::Dynamics;
use crate::lower::Lowered;
use crate::reduce::Reduced;
use crate::sym::{Arena, ExprId, SymId};

mod full;
mod impact;
mod lateral;
mod params;
mod phases;
mod points;
mod precomputed;
mod walker;

/// Why code could not be emitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EmitError {
    /// A constant of the model is NaN or infinite.
    #[error("the derived {function} contains the non-finite constant {value}")]
    NonFinite {
        /// The function being emitted.
        function: String,
        /// The value.
        value: f64,
    },
    /// An expression reads a symbol the function has no input for.
    #[error("the derived {function} depends on '{symbol}', which is not one of its inputs")]
    UnboundSymbol {
        /// The function being emitted.
        function: String,
        /// The symbol.
        symbol: String,
    },
    /// Two names of the input become the same Rust identifier.
    #[error(
        "the {kind} names '{first}' and '{second}' both become {ident} in the emitted code: rename one of them"
    )]
    Collision {
        /// What the names name (parameter, contact, phase).
        kind: &'static str,
        /// The first name.
        first: String,
        /// The second.
        second: String,
        /// The identifier both become.
        ident: String,
    },
    /// The tokens did not parse as a Rust file (a bug of the emitter).
    #[error("emitted tokens do not parse as Rust: {0}")]
    Syntax(String),
}

/// One phase to emit: its name and reduced model.
#[derive(Debug, Clone)]
pub struct PhaseInput<'a> {
    /// The phase name (`main` for a spec without phases).
    pub name: &'a str,
    /// The reduced model.
    pub reduced: &'a Reduced,
    /// D(θ) normalised so that D(θ₀) = 0 (exact case), see [`crate::integrate::normalize`].
    pub d_normalized: Option<ExprId>,
    /// The reduced impact maps, if the spec allows them.
    pub impact: Option<crate::reduced_impact::ReducedImpact>,
}

/// The full rigid-impact map's ingredients: the extended (floating-base) model and its foot
/// Jacobians, in the extended model's own arena, and the relabelling in the main arena, as the
/// walking stage derives them.
pub use crate::walker::RigidParts as RigidInput;

/// A named contact point of the full model and its Jacobian.
pub use crate::walker::ContactPoint as ContactInput;

/// Everything the emitter needs.
#[derive(Debug, Clone)]
pub struct EmitInput<'a> {
    /// Name of the robot (for docs).
    pub robot: &'a str,
    /// The command that regenerates the file, for its header.
    pub command: &'a str,
    /// The arena of every expression of the main model below (all but the rigid impact's
    /// extended model, which has its own): emission is the last stage, and lowers in it.
    pub arena: Arena,
    /// The full model.
    pub dynamics: &'a Dynamics,
    /// The phases.
    pub phases: Vec<PhaseInput<'a>>,
    /// The contact points.
    pub contacts: Vec<ContactInput>,
    /// The full rigid-impact map, if the spec has the contacts and the relabelling it needs.
    pub rigid: Option<RigidInput>,
    /// The centre of mass and its Jacobian, if they are to be emitted.
    pub center_of_mass: Option<([ExprId; 3], [Vec<ExprId>; 3])>,
    /// The robot contract `pdac_runtime::Walker`, or why the robot has none (a sentence, put in
    /// the emitted docs).
    pub walker: Result<crate::walker::WalkerParts, String>,
    /// The lateral robot contract `pdac_runtime::LateralWalker`, where the robot is a lateral
    /// CIPM.
    pub lateral: Option<crate::walker::LateralParts>,
}

/// The Rust names one kind of emitted item takes, with the input name each came from: two input
/// names that sanitise to the same identifier are refused ([`EmitError::Collision`]), never
/// renamed (user code setting one would change the other).
struct Names {
    kind: &'static str,
    what: &'static str,
    taken: BTreeMap<String, String>,
}

impl Names {
    /// No names taken yet: `kind` is what the names name (parameter, contact, phase), `what` the
    /// emitted item they become (the field of Params, the function, the type).
    fn new(kind: &'static str, what: &'static str) -> Names {
        Names {
            kind,
            what,
            taken: BTreeMap::new(),
        }
    }

    /// Take `ident` for the input name `source`; refused if another input name has it.
    fn claim(&mut self, ident: &Ident, source: &str) -> Result<(), EmitError> {
        let key = ident.to_string();
        match self.taken.get(&key) {
            Some(first) if first != source => Err(EmitError::Collision {
                kind: self.kind,
                first: comment_text(first),
                second: comment_text(source),
                ident: format!("{} `{key}`", self.what),
            }),
            _ => {
                self.taken.insert(key, source.to_string());
                Ok(())
            }
        }
    }
}

/// Text from the input (a robot, link, joint, contact or phase name, a path of the command
/// line), made safe to stand in a comment or a doc comment of emitted code: every control
/// character (newline, carriage return, tab, …) and every Unicode line or paragraph separator is
/// written as its escape (`\n`, `\u{2028}`), so that the text stays on its line and cannot add
/// lines of Rust to the module or end it. Every string that reaches a comment of emitted code
/// goes through here: the header's by name, the doc comments by `DocText`; strings in code are
/// literals, which `quote` escapes.
pub fn comment_text(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}') {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Rewrites every `#[doc = "…"]` of an emitted file through [`comment_text`] (prettyplease
/// prints a doc attribute as `///` lines, one per line of its text).
struct DocText;

impl syn::visit_mut::VisitMut for DocText {
    fn visit_attribute_mut(&mut self, attr: &mut syn::Attribute) {
        if let syn::Meta::NameValue(nv) = &mut attr.meta
            && nv.path.is_ident("doc")
            && let syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(text),
                ..
            }) = &mut nv.value
        {
            let safe = comment_text(&text.value());
            *text = syn::LitStr::new(&safe, text.span());
        }
    }
}

/// A Rust identifier for a name that may not be one: characters other than letters, digits
/// and `_` become `_`, a leading digit gets a `_` in front, keywords become raw identifiers.
pub fn sanitize_identifier(name: &str) -> Ident {
    let mut s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() || s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    if s == "_" {
        s.push('_');
    }
    match syn::parse_str::<Ident>(&s) {
        Ok(id) => id,
        Err(_) if matches!(s.as_str(), "self" | "Self" | "super" | "crate") => {
            format_ident!("{}_", s)
        }
        Err(_) => Ident::new_raw(&s, Span::call_site()),
    }
}

/// `let p = &self.params;`, the first statement of an emitted method whose program `l` reads a
/// parameter; nothing otherwise.
fn params_prelude(l: &Lowered) -> TokenStream {
    if l.uses_params {
        quote!(let p = &self.params;)
    } else {
        TokenStream::new()
    }
}

/// Emit the module for one robot, formatted: the parameters, the full model, the robot's points
/// and rigid impact, the phases, the robot contracts, in that order, under a header with the
/// table of operations per function. Each artefact is lowered and printed in its module, in
/// that order too (lowering adds the nodes of expanded compound angles to the arenas of the
/// input, which emission consumes, and the order of the nodes is the order of the programs'
/// statements).
pub fn emit(mut input: EmitInput) -> Result<String, EmitError> {
    // Lowering adds to the arenas: they leave the input, which the artefacts then only read.
    let mut arena = std::mem::take(&mut input.arena);
    let mut rigid = input.rigid.take();
    let (input, a) = (&input, &mut arena);
    let d = input.dynamics;
    let n = d.dof();
    // Parameters: every parameter symbol of the arena, in declaration order.
    let param_fields = params::ParamFields::collect(a)?;
    let params = &param_fields.by_symbol;
    let q_inputs: HashMap<SymId, TokenStream> =
        d.q.iter()
            .enumerate()
            .map(|(i, s)| (*s, quote!(q[#i])))
            .chain(d.qd.iter().enumerate().map(|(i, s)| (*s, quote!(qd[#i]))))
            .collect();
    let mut table = String::new();

    let full = full::robot(d, a, &q_inputs, params, &mut table)?;
    let mut robot_fns = points::contacts(&input.contacts, a, n, &q_inputs, params, &mut table)?;
    if let Some(rg) = &mut rigid {
        robot_fns.push(impact::rigid(rg, n, &q_inputs, params, a, &mut table)?);
    }
    if let Some((com, jac)) = &input.center_of_mass {
        robot_fns.push(points::center_of_mass(
            com, jac, a, n, &q_inputs, params, &mut table,
        )?);
    }
    let (phase_items, phase_ctors) = phases::phases(&input.phases, a, n, params, &mut table)?;
    let params_items = param_fields.items();
    let walker = walker::walker(input, a, n, &q_inputs, params, &mut table)?;
    let lateral = match &input.lateral {
        Some(l) => lateral::lateral(input, a, l, params)?,
        None => TokenStream::new(),
    };
    let file = quote! {
        #params_items

        #full

        impl Robot {
            #(#phase_ctors)*
            #(#robot_fns)*
        }

        #(#phase_items)*

        #walker

        #lateral
    };
    format_module(input, file, &table)
}

/// The module's text: `file` parsed, every doc comment made safe ([`comment_text`]), formatted
/// by prettyplease, under the header (the robot's name, the command that regenerates it, and
/// the table of operations per function).
fn format_module(input: &EmitInput, file: TokenStream, table: &str) -> Result<String, EmitError> {
    let text = file.to_string();
    let mut parsed: syn::File =
        syn::parse2(file).map_err(|e| EmitError::Syntax(format!("{e} in {text}")))?;
    syn::visit_mut::VisitMut::visit_file_mut(&mut DocText, &mut parsed);
    let body = prettyplease::unparse(&parsed);
    let header = format!(
        "//! The `{}` robot, emitted by pdac. Generated by `{}`, do not edit by hand.\n//!\n//! Operations per function, written out as trees and as emitted (after common-subexpression\n//! elimination):\n//!\n//! | function | as trees | emitted | emitted, by kind |\n//! |---|---:|---:|---|\n{table}\n",
        comment_text(input.robot),
        comment_text(input.command)
    );
    Ok(header + &body)
}

/// A name in UpperCamelCase, for a type (`phase_a` → `PhaseA`): letters and digits kept, a
/// capital after every run of other characters, and a `P` in front of an empty name or one
/// that starts with a digit.
fn upper_camel(name: &str) -> String {
    let mut out = String::new();
    let mut up = true;
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if up {
                out.extend(c.to_uppercase());
            } else {
                out.push(c);
            }
            up = false;
        } else {
            up = true;
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'P');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identifiers_are_sanitized() {
        assert_eq!(sanitize_identifier("m_trunk").to_string(), "m_trunk");
        assert_eq!(sanitize_identifier("1_hip").to_string(), "_1_hip");
        assert_eq!(sanitize_identifier("type").to_string(), "r#type");
        assert_eq!(
            sanitize_identifier("left-knee.z").to_string(),
            "left_knee_z"
        );
        assert_eq!(sanitize_identifier("self").to_string(), "self_");
        assert_eq!(sanitize_identifier("").to_string(), "__");
        assert_eq!(upper_camel("main"), "Main");
        assert_eq!(upper_camel("phase_a"), "PhaseA");
    }
}
