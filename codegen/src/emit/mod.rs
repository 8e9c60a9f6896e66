//! Emission: the derived model of a robot as a module of straight-line Rust.
//!
//! Takes the full [`Dynamics`] and the [`Reduced`] model of each phase and yields Rust tokens
//! (`quote`), formatted by `prettyplease`: a `Params` struct whose `Default` holds the URDF's and
//! the spec's values, a `Robot` implementing `pdac_runtime::FullModel`, and one struct a phase
//! implementing `pdac_runtime::ReducedModel`. Every shared subexpression of a function is computed
//! once, into a `let` (the DAG's sharing is the common-subexpression elimination); nothing
//! allocates; the code needs only `core` and `pdac-runtime` and uses absolute paths, so that it
//! compiles wherever it is put. Output is deterministic: the same input gives the same bytes.

use std::collections::{BTreeMap, HashMap};

/// The Rust names one kind of emitted item takes, with the input name each came from: two input
/// names that sanitise to the same identifier are refused ([`EmitError::Collision`]), never
/// renamed (user code setting one would change the other).
struct Names {
    kind: &'static str,
    what: &'static str,
    taken: BTreeMap<String, String>,
}

impl Names {
    fn new(kind: &'static str, what: &'static str) -> Names {
        Names {
            kind,
            what,
            taken: BTreeMap::new(),
        }
    }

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

use proc_macro2::{Ident, Span, TokenStream};
use quote::{format_ident, quote};

use crate::dynamics::Dynamics;
use crate::integrate::Antiderivative;
use crate::lower::{Lowered, float, hoisted_nodes, lower, lower_t, ops_line};
use crate::reduce::Reduced;
use crate::sym::poly::separate;
use crate::sym::{Arena, ExprId, OpCount, SymId, SymbolKind, expand_compound_angles};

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

/// The full rigid-impact map's ingredients: the extended (floating-base) model's mass matrix and
/// foot Jacobians, in the extended model's own arena, and the relabelling in the main arena.
#[derive(Debug, Clone)]
pub struct RigidInput<'a> {
    /// The extended model's arena.
    pub arena: &'a Arena,
    /// The extended model's coordinates: three base translations, then the joints.
    pub q: Vec<SymId>,
    /// M_e(q).
    pub mass_matrix: Vec<Vec<ExprId>>,
    /// Rows of the new stance (swing) foot's Jacobian that are not structurally zero.
    pub swing_jacobian: Vec<Vec<ExprId>>,
    /// Which world axes (0 x, 1 y, 2 z) those rows are.
    pub swing_rows: Vec<usize>,
    /// The old stance foot's Jacobian (three rows).
    pub stance_jacobian: Vec<Vec<ExprId>>,
    /// The relabelling R(q), main arena.
    pub relabel: Vec<ExprId>,
    /// ∂R/∂q, main arena, row-major.
    pub relabel_jacobian: Vec<Vec<ExprId>>,
}

/// A named contact point of the full model and its Jacobian.
pub use crate::walker::ContactPoint as ContactInput;

/// Everything the emitter needs.
#[derive(Debug, Clone)]
pub struct EmitInput<'a> {
    /// Name of the robot (for docs).
    pub robot: &'a str,
    /// The command that regenerates the file, for its header.
    pub command: &'a str,
    /// The full model.
    pub dynamics: &'a Dynamics,
    /// The phases.
    pub phases: Vec<PhaseInput<'a>>,
    /// The contact points.
    pub contacts: Vec<ContactInput>,
    /// The full rigid-impact map, if the spec has the contacts and the relabelling it needs.
    pub rigid: Option<RigidInput<'a>>,
    /// The centre of mass and its Jacobian, if they are to be emitted.
    pub center_of_mass: Option<([ExprId; 3], [Vec<ExprId>; 3])>,
    /// The robot contract `pdac_runtime::Walker`, or why the robot has none (a sentence, put in
    /// the emitted docs).
    pub walker: Result<crate::walker::WalkerParts, String>,
    /// The lateral robot contract `pdac_runtime::LateralWalker`, where the robot is a lateral
    /// CIPM.
    pub lateral: Option<crate::walker::LateralParts>,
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

/// A precomputed full model is emitted when its `precompute` takes a `sin_cos` call or at least
/// this share of the one-call program's operations out of every call.
const PRECOMPUTE_MIN_SHARE: f64 = 0.05;

/// `RobotPrecomputed` and `Robot::precompute`: the full model with the parameter-only
/// subexpressions of M, G and C ([`hoisted_nodes`]) computed once from the parameters, so that
/// each call computes only what depends on q and q̇, as a library's model holds its joint
/// placements and link inertias. Nothing when there is little to take out (see
/// [`PRECOMPUTE_MIN_SHARE`]), e.g. with every number folded.
fn emit_precomputed_full(
    a: &mut Arena,
    n: usize,
    all: &[ExprId],
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    lall: &Lowered,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let all = expand_compound_angles(a, all);
    let hoisted = hoisted_nodes(a, &all, q_inputs);
    if hoisted.is_empty() {
        return Ok(TokenStream::new());
    }
    let lk = lower(
        a,
        "precompute",
        "k",
        &hoisted,
        &HashMap::new(),
        params,
        &HashMap::new(),
    )?;
    if lk.calls == 0 && lk.ops.total() < PRECOMPUTE_MIN_SHARE * lall.ops.total() {
        return Ok(TokenStream::new());
    }
    let cached: HashMap<ExprId, TokenStream> = hoisted
        .iter()
        .enumerate()
        .map(|(i, &e)| (e, quote!(k[#i])))
        .collect();
    let nn = n * n;
    let mut lower_cached =
        |name: &str, outs: &[ExprId]| lower(a, name, "t", outs, q_inputs, params, &cached);
    let lm = lower_cached("mass_matrix", &all[..nn])?;
    let lg = lower_cached("gravity", &all[nn..nn + n])?;
    let lc = lower_cached("coriolis", &all[nn + n..])?;
    let lp = lower_cached("dynamics", &all)?;
    table.push_str(&ops_line("precompute() (parameters only, once)", &lk));
    table.push_str(&ops_line("precomputed: mass_matrix", &lm));
    table.push_str(&ops_line("precomputed: gravity", &lg));
    table.push_str(&ops_line("precomputed: coriolis", &lc));
    table.push_str(&ops_line("precomputed: dynamics (M, G, C together)", &lp));
    let count = hoisted.len();
    let (sk, ok) = (&lk.stmts, &lk.outputs);
    let rows = |l: &Lowered| -> Vec<TokenStream> {
        l.outputs[..nn]
            .chunks(n)
            .map(|r| quote!([#(#r),*]))
            .collect()
    };
    let (mrows, prows) = (rows(&lm), rows(&lp));
    let (sm, pm) = (&lm.stmts, params_prelude(&lm));
    let (sg, pg, og) = (&lg.stmts, params_prelude(&lg), &lg.outputs);
    let (sc, pc, oc) = (&lc.stmts, params_prelude(&lc), &lc.outputs);
    let (sp, pp) = (&lp.stmts, params_prelude(&lp));
    let (opg, opc) = (&lp.outputs[nn..nn + n], &lp.outputs[nn + n..]);
    let doc_pre = format!(
        " The {count} parameter-only subexpressions of M, G and C ({} operations, {} sine/cosine \
         calls), computed once: the model they give computes only what depends on q and q̇.",
        lk.ops.total(),
        lk.calls
    );
    Ok(quote! {
        /// The full model with its parameter-only subexpressions computed once
        /// ([`Robot::precompute`]): the same M, G and C(q, q̇)q̇ as [`Robot`], from shorter
        /// programs. It keeps the parameters it was computed from; to change them, change
        /// [`Robot::params`] and precompute again.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct RobotPrecomputed {
            params: Params,
            k: [f64; #count],
        }

        impl Robot {
            #[doc = #doc_pre]
            #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
            pub fn precompute(&self) -> RobotPrecomputed {
                let p = &self.params;
                #(#sk)*
                RobotPrecomputed { params: self.params, k: [#(#ok),*] }
            }
        }

        impl RobotPrecomputed {
            /// The parameters it was computed from.
            pub fn params(&self) -> &Params {
                &self.params
            }
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl ::pdac_runtime::FullModel<#n> for RobotPrecomputed {
            fn joint_names(&self) -> [&str; #n] {
                Robot::JOINTS
            }

            /// M(q), by the composite-rigid-body algorithm.
            fn mass_matrix(&self, q: &[f64; #n]) -> [[f64; #n]; #n] {
                let k = &self.k;
                #pm
                #(#sm)*
                [#(#mrows),*]
            }

            /// G(q) = −∂V/∂q.
            fn gravity(&self, q: &[f64; #n]) -> [f64; #n] {
                let k = &self.k;
                #pg
                #(#sg)*
                [#(#og),*]
            }

            /// C(q, q̇)q̇, by the recursive Newton–Euler algorithm with q̈ = 0 and no gravity.
            fn coriolis(&self, q: &[f64; #n], qd: &[f64; #n]) -> [f64; #n] {
                let k = &self.k;
                #pc
                #(#sc)*
                [#(#oc),*]
            }

            /// M(q), G(q) and C(q, q̇)q̇ as one straight-line program.
            fn dynamics(&self, q: &[f64; #n], qd: &[f64; #n]) -> ([[f64; #n]; #n], [f64; #n], [f64; #n]) {
                let k = &self.k;
                #pp
                #(#sp)*
                ([#(#prows),*], [#(#opg),*], [#(#opc),*])
            }
        }
    })
}

fn params_prelude(l: &Lowered) -> TokenStream {
    if l.uses_params {
        quote!(let p = &self.params;)
    } else {
        TokenStream::new()
    }
}

/// Emit the module for one robot, formatted.
pub fn emit(input: &EmitInput) -> Result<String, EmitError> {
    let d = input.dynamics;
    // A working copy: lowering adds the nodes of the expanded compound angles.
    let mut work = d.arena.clone();
    let a = &mut work;
    let n = d.dof();
    // Parameters: every parameter symbol of the arena, in declaration order.
    let mut params: HashMap<SymId, Ident> = HashMap::new();
    let mut param_fields = Vec::new();
    let mut param_defaults = Vec::new();
    let mut param_names: Vec<(String, Ident)> = Vec::new();
    let mut fields = Names::new("parameter", "the field of Params");
    for (i, s) in a.symbols().iter().enumerate() {
        if s.kind != SymbolKind::Parameter {
            continue;
        }
        let ident = sanitize_identifier(&s.name);
        fields.claim(&ident, &s.name)?;
        let value = s.default.unwrap_or(0.0);
        let lit = float("Params", value)?;
        let doc = format!(" `{}` (default {value}).", s.name);
        param_fields.push(quote!(#[doc = #doc] pub #ident: f64,));
        param_defaults.push(quote!(#ident: #lit,));
        param_names.push((s.name.clone(), ident.clone()));
        params.insert(crate::sym::SymId(i as u32), ident);
    }
    let q_inputs: HashMap<SymId, TokenStream> =
        d.q.iter()
            .enumerate()
            .map(|(i, s)| (*s, quote!(q[#i])))
            .chain(d.qd.iter().enumerate().map(|(i, s)| (*s, quote!(qd[#i]))))
            .collect();
    let mut table = String::new();

    // The full model's expanded angles are built as M, G and C were.
    let flatten = a.set_flatten_limit(d.flatten_limit());
    let m_flat: Vec<ExprId> = d.mass_matrix.iter().flatten().copied().collect();
    let lm = lower_t(a, "mass_matrix", &m_flat, &q_inputs, &params)?;
    let lg = lower_t(a, "gravity", &d.gravity, &q_inputs, &params)?;
    let lc = lower_t(a, "coriolis", &d.coriolis, &q_inputs, &params)?;
    let mut all = m_flat.clone();
    all.extend(&d.gravity);
    all.extend(&d.coriolis);
    let lall = lower_t(a, "dynamics", &all, &q_inputs, &params)?;
    table.push_str(&ops_line("mass_matrix", &lm));
    table.push_str(&ops_line("gravity", &lg));
    table.push_str(&ops_line("coriolis", &lc));
    table.push_str(&ops_line("dynamics (M, G, C together)", &lall));
    let precomputed = emit_precomputed_full(a, n, &all, &q_inputs, &params, &lall, &mut table)?;
    a.set_flatten_limit(flatten);
    let all_rows: Vec<TokenStream> = lall.outputs[..n * n]
        .chunks(n)
        .map(|r| quote!([#(#r),*]))
        .collect();
    let (sa, pa) = (&lall.stmts, params_prelude(&lall));
    let (oag, oac) = (&lall.outputs[n * n..n * n + n], &lall.outputs[n * n + n..]);
    let rows: Vec<TokenStream> = lm.outputs.chunks(n).map(|r| quote!([#(#r),*])).collect();
    let (sm, pm) = (&lm.stmts, params_prelude(&lm));
    let (sg, pg, og) = (&lg.stmts, params_prelude(&lg), &lg.outputs);
    let (sc, pc, oc) = (&lc.stmts, params_prelude(&lc), &lc.outputs);
    let joints = &d.joint_names;
    let full = quote! {
        #precomputed

        /// The full model of the robot pinned at its stance foot (paper Eq. 3).
        #[derive(Debug, Clone, Copy, PartialEq, Default)]
        pub struct Robot {
            /// The model's parameters.
            pub params: Params,
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl Robot {
            /// Joint names in q order.
            pub const JOINTS: [&'static str; #n] = [#(#joints),*];
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl ::pdac_runtime::FullModel<#n> for Robot {
            fn joint_names(&self) -> [&str; #n] {
                Robot::JOINTS
            }

            /// M(q), by the composite-rigid-body algorithm.
            fn mass_matrix(&self, q: &[f64; #n]) -> [[f64; #n]; #n] {
                #pm
                #(#sm)*
                [#(#rows),*]
            }

            /// G(q) = −∂V/∂q.
            fn gravity(&self, q: &[f64; #n]) -> [f64; #n] {
                #pg
                #(#sg)*
                [#(#og),*]
            }

            /// C(q, q̇)q̇, by the recursive Newton–Euler algorithm with q̈ = 0 and no gravity.
            fn coriolis(&self, q: &[f64; #n], qd: &[f64; #n]) -> [f64; #n] {
                #pc
                #(#sc)*
                [#(#oc),*]
            }

            /// M(q), G(q) and C(q, q̇)q̇ as one straight-line program: what the three share
            /// (kinematics, sines and cosines) is computed once.
            fn dynamics(&self, q: &[f64; #n], qd: &[f64; #n]) -> ([[f64; #n]; #n], [f64; #n], [f64; #n]) {
                #pa
                #(#sa)*
                ([#(#all_rows),*], [#(#oag),*], [#(#oac),*])
            }
        }
    };

    let mut contact_fns = Vec::new();
    let mut contact_names = Names::new("contact", "the function");
    for k in &input.contacts {
        let id = sanitize_identifier(&k.name).to_string();
        let id = id.trim_start_matches("r#");
        contact_names.claim(&format_ident!("contact_{}", id), &k.name)?;
        contact_names.claim(&format_ident!("contact_{}_jacobian", id), &k.name)?;
        let names = PointNames {
            function: format_ident!("contact_{}", id),
            jacobian: format_ident!("contact_{}_jacobian", id),
            lowered: format!("contact {}", k.name),
            lowered_jacobian: format!("jacobian of contact {}", k.name),
            doc: format!(" World position of the contact point `{}`.", k.name),
            jacobian_doc: format!(
                " ∂/∂q of the world position of the contact point `{}` (rows x, y, z).",
                k.name
            ),
        };
        contact_fns.push(emit_point(
            a,
            n,
            &names,
            &k.point,
            &k.jacobian,
            &q_inputs,
            &params,
            &mut table,
        )?);
    }

    if let Some(rg) = &input.rigid {
        contact_fns.push(emit_rigid(rg, n, &q_inputs, &params, a, &mut table)?);
    }
    if let Some((com, jac)) = &input.center_of_mass {
        let names = PointNames {
            function: format_ident!("center_of_mass"),
            jacobian: format_ident!("center_of_mass_jacobian"),
            lowered: "center_of_mass".into(),
            lowered_jacobian: "center_of_mass_jacobian".into(),
            doc: " World position of the whole robot's centre of mass, Σ m·c / Σ m.".into(),
            jacobian_doc: " ∂/∂q of the centre of mass (rows x, y, z).".into(),
        };
        contact_fns.push(emit_point(
            a, n, &names, com, jac, &q_inputs, &params, &mut table,
        )?);
    }

    let mut phase_items = Vec::new();
    let mut phase_ctors = Vec::new();
    let mut phase_types = Names::new("phase", "the type");
    let mut phase_fns = Names::new("phase", "the function");
    for ph in &input.phases {
        let r = ph.reduced;
        let th: HashMap<SymId, TokenStream> = HashMap::from([(r.theta, quote!(theta))]);
        let fname = |f: &str| format!("{f} of phase {}", ph.name);
        let l_m = lower_t(a, &fname("m"), &[r.m], &th, &params)?;
        let l_g = lower_t(a, &fname("g"), &[r.g], &th, &params)?;
        let l_q = lower_t(a, &fname("q"), &r.q, &th, &params)?;
        let l_dq = lower_t(a, &fname("dq_dtheta"), &r.dq, &th, &params)?;
        let l_ddq = lower_t(a, &fname("d2q_dtheta2"), &r.ddq, &th, &params)?;
        let pname = ph.name;
        let monotone_fn = emit_monotone(&r.monotone);
        table.push_str(&ops_line(&format!("{pname}: m"), &l_m));
        table.push_str(&ops_line(&format!("{pname}: g"), &l_g));
        table.push_str(&ops_line(&format!("{pname}: q"), &l_q));
        table.push_str(&ops_line(&format!("{pname}: dq_dtheta"), &l_dq));
        table.push_str(&ops_line(&format!("{pname}: d2q_dtheta2"), &l_ddq));
        let d_fn = match (&r.d, ph.d_normalized) {
            (Antiderivative::Exact(_), Some(dn)) => {
                let l_d = lower_t(a, &fname("d"), &[dn], &th, &params)?;
                table.push_str(&ops_line(&format!("{pname}: d"), &l_d));
                let (s, p, o) = (&l_d.stmts, params_prelude(&l_d), &l_d.outputs[0]);
                let l_md = lower_t(a, &fname("f"), &[r.m, dn], &th, &params)?;
                table.push_str(&ops_line(
                    &format!("{pname}: m and d (f, pdac_constant)"),
                    &l_md,
                ));
                let (smd, pmd) = (&l_md.stmts, params_prelude(&l_md));
                let (om, od) = (&l_md.outputs[0], &l_md.outputs[1]);
                quote! {
                    /// D(θ) in closed form, D(θ₀) = 0 (Eqs. 9-11).
                    fn d(&self, theta: f64) -> f64 {
                        #p
                        #(#s)*
                        #o
                    }

                    /// The target dynamics θ̇ = F(θ) = √(2(D(θ) + C))/M(θ) (Eq. 11), M and D
                    /// computed together; `None` where D(θ) + C < 0 or M(θ) is not positive.
                    fn f(&self, theta: f64, c: f64) -> Option<f64> {
                        #pmd
                        #(#smd)*
                        let m: f64 = #om;
                        let e: f64 = 2.0f64 * (#od + c);
                        if e >= 0.0 && m > 0.0 && e.is_finite() {
                            Some(::pdac_runtime::math::sqrt(e) / m)
                        } else {
                            None
                        }
                    }

                    /// The PDAC constant C = ½ (M(θ) θ̇)² − D(θ) (Eq. 40), M and D computed
                    /// together.
                    fn pdac_constant(&self, theta: f64, theta_dot: f64) -> f64 {
                        #pmd
                        #(#smd)*
                        let p_: f64 = #om * theta_dot;
                        0.5f64 * p_ * p_ - #od
                    }
                }
            }
            (Antiderivative::Chebyshev(c), _) => {
                let coeffs: Vec<TokenStream> = c
                    .coeffs
                    .iter()
                    .map(|&x| float(&fname("d"), x))
                    .collect::<Result<_, _>>()?;
                let len = coeffs.len();
                let (lo, hi) = (float("range", c.range.0)?, float("range", c.range.1)?);
                let doc = format!(
                    " D(θ) as a Chebyshev expansion of degree {} on the phase's range (the integrand has no closed-form antiderivative); |error| ≤ {:e} at the parameters' defaults.",
                    len - 1,
                    c.error_bound
                );
                quote! {
                    #[doc = #doc]
                    fn d(&self, theta: f64) -> f64 {
                        const COEFFS: [f64; #len] = [#(#coeffs),*];
                        let x = (2.0f64 * theta - #lo - #hi) / (#hi - #lo);
                        ::pdac_runtime::math::chebyshev(&COEFFS, x)
                    }
                }
            }
            (Antiderivative::Exact(_), None) => {
                return Err(EmitError::Syntax(format!(
                    "phase {pname}: missing normalised D"
                )));
            }
        };
        let ty = format_ident!("Phase{}", upper_camel(pname));
        phase_types.claim(&ty, pname)?;
        phase_types.claim(
            &format_ident!("Phase{}Precomputed", upper_camel(pname)),
            pname,
        )?;
        let impact_fns = match &ph.impact {
            None => TokenStream::new(),
            Some(im) => {
                let li = lower_t(
                    a,
                    &fname("impact maps"),
                    &[im.theta_plus, im.paper_gain, im.exact_gain],
                    &th,
                    &params,
                )?;
                table.push_str(&ops_line(&format!("{pname}: impact maps"), &li));
                let (si, pi, oi) = (&li.stmts, params_prelude(&li), &li.outputs);
                let (tp, hp, he) = (&oi[0], &oi[1], &oi[2]);
                let result = if im.inverse {
                    let passive = im.passive;
                    quote! {
                        // The passive interlock is not affine: θ⁺ = f_p⁻¹(R_p(f(θ⁻))) on the
                        // range, and the gains are their numerators over M(θ⁺).
                        let theta_plus = ::pdac_runtime::ReducedModel::theta_of(self, #passive, #tp)
                            .unwrap_or(f64::NAN);
                        let m_plus = ::pdac_runtime::ReducedModel::m(self, theta_plus);
                        (theta_plus, (#hp) / m_plus, (#he) / m_plus)
                    }
                } else {
                    quote!((#tp, #hp, #he))
                };
                quote! {
                    #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
                    impl #ty {
                        /// The foot-contact maps at θ⁻ = `theta`: θ⁺ after the impact and the
                        /// relabelling, the paper's gain H_s = θ̇⁺/θ̇⁻ (Eqs. 36-39, from the
                        /// pendulums from each foot to the centre of mass), and the exact gain on
                        /// the interlock (angular momentum about the new contact conserved, the
                        /// velocities before and after on the interlock): `(θ⁺, H_s, exact)`.
                        pub fn impact(&self, theta: f64) -> (f64, f64, f64) {
                            #pi
                            #(#si)*
                            #result
                        }
                    }
                }
            }
        };
        let ctor = format_ident!(
            "phase_{}",
            sanitize_identifier(pname)
                .to_string()
                .trim_start_matches("r#")
                .to_lowercase()
        );
        phase_fns.claim(&ctor, pname)?;
        let (lo, hi) = (float("range", r.range.0)?, float("range", r.range.1)?);
        let (sm, pm, om) = (&l_m.stmts, params_prelude(&l_m), &l_m.outputs[0]);
        let (sg, pg, og) = (&l_g.stmts, params_prelude(&l_g), &l_g.outputs[0]);
        let (sq, pq, oq) = (&l_q.stmts, params_prelude(&l_q), &l_q.outputs);
        let (sd, pd, od) = (&l_dq.stmts, params_prelude(&l_dq), &l_dq.outputs);
        let (sdd, pdd, odd) = (&l_ddq.stmts, params_prelude(&l_ddq), &l_ddq.outputs);
        let doc = format!(" The reduced target dynamics of phase `{pname}` (paper Eqs. 7-12).");
        phase_items.push(quote! {
            #[doc = #doc]
            #[derive(Debug, Clone, Copy, PartialEq, Default)]
            pub struct #ty {
                /// The model's parameters.
                pub params: Params,
            }

            impl #ty {
                /// The θ range of the phase (rad).
                pub const RANGE: (f64, f64) = (#lo, #hi);
            }

            #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
            impl ::pdac_runtime::ReducedModel<#n> for #ty {
                fn range(&self) -> (f64, f64) {
                    #ty::RANGE
                }

                /// M(θ) = M₁(f(θ)) f′(θ) (Eq. 7).
                fn m(&self, theta: f64) -> f64 {
                    #pm
                    #(#sm)*
                    #om
                }

                /// G(θ) = G₁(f(θ)) (Eq. 8).
                fn g(&self, theta: f64) -> f64 {
                    #pg
                    #(#sg)*
                    #og
                }

                #d_fn

                /// The interlock q = f(θ) (Eq. 2).
                fn q(&self, theta: f64) -> [f64; #n] {
                    #pq
                    #(#sq)*
                    [#(#oq),*]
                }

                /// f′(θ) (Eq. 5).
                fn dq_dtheta(&self, theta: f64) -> [f64; #n] {
                    #pd
                    #(#sd)*
                    [#(#od),*]
                }

                /// f″(θ).
                fn d2q_dtheta2(&self, theta: f64) -> [f64; #n] {
                    #pdd
                    #(#sdd)*
                    [#(#odd),*]
                }

                #monotone_fn
            }

            #impact_fns
        });
        let d_exact = match (&r.d, ph.d_normalized) {
            (Antiderivative::Exact(_), Some(dn)) => Some(dn),
            _ => None,
        };
        phase_items.push(emit_precomputed(
            a, pname, &ty, r, d_exact, n, &params, &mut table,
        )?);
        let cdoc = format!(" The reduced model of phase `{pname}` with these parameters.");
        phase_ctors.push(quote! {
            #[doc = #cdoc]
            pub fn #ctor(&self) -> #ty {
                #ty { params: self.params }
            }
        });
    }

    let params_by_name = emit_params_by_name(&param_names);
    let walker = emit_walker(input, a, n, &q_inputs, &params, &mut table)?;
    let lateral = match &input.lateral {
        Some(l) => emit_lateral(input, a, l, &params)?,
        None => TokenStream::new(),
    };
    let file = quote! {
        /// The parameters of the model: the URDF's numbers and the spec's runtime parameters,
        /// by name. `Default` gives the values they were compiled with.
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[allow(non_snake_case)]
        pub struct Params {
            #(#param_fields)*
        }

        impl Default for Params {
            fn default() -> Self {
                Params { #(#param_defaults)* }
            }
        }

        #params_by_name

        #full

        impl Robot {
            #(#phase_ctors)*
            #(#contact_fns)*
        }

        #(#phase_items)*

        #walker

        #lateral
    };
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

/// `ReducedModel::monotone`, where some fᵢ is not monotone on the range (the trait's default
/// says every joint is); nothing otherwise.
fn emit_monotone(monotone: &[bool]) -> TokenStream {
    if monotone.iter().all(|&m| m) {
        return TokenStream::new();
    }
    let n = monotone.len();
    quote! {
        /// Whether fⱼ is monotone on the range (Eq. 13's fⱼ⁻¹ exists), as the compiler found it.
        fn monotone(&self, j: usize) -> bool {
            const MONOTONE: [bool; #n] = [#(#monotone),*];
            j < #n && MONOTONE[j]
        }
    }
}

/// `Phase…Precomputed`: the reduced model with every θ-free coefficient computed once, by
/// `Phase….precompute()`. M(θ), G(θ) and D(θ) are written as Σ cⱼ · (monomial in θ, sin θ, cos θ,
/// …) ([`separate`]) after the compound angles are expanded; at run time only the monomials
/// (after one `sin_cos(θ)`) and the dot products with the stored cⱼ are left.
#[allow(clippy::too_many_arguments)]
fn emit_precomputed(
    a: &mut Arena,
    pname: &str,
    ty: &Ident,
    r: &Reduced,
    d: Option<ExprId>,
    n: usize,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let function = format!("precomputed model of phase {pname}");
    let outs: Vec<ExprId> = [r.m, r.g].into_iter().chain(d).collect();
    let expanded = expand_compound_angles(a, &outs);
    let polys = separate(a, &expanded, r.theta);
    // The coefficients that are not plain numbers, in order of first use.
    let mut coeffs: Vec<ExprId> = Vec::new();
    let mut slot: HashMap<ExprId, usize> = HashMap::new();
    for p in &polys {
        for c in p.values() {
            if a.as_num(*c).is_none() && !slot.contains_key(c) {
                slot.insert(*c, coeffs.len());
                coeffs.push(*c);
            }
        }
    }
    let lk = lower(
        a,
        &function,
        "k",
        &coeffs,
        &HashMap::new(),
        params,
        &HashMap::new(),
    )?;
    table.push_str(&ops_line(&format!("{pname}: precompute"), &lk));
    let th: HashMap<SymId, TokenStream> = HashMap::from([(r.theta, quote!(theta))]);
    // The straight-line body computing the polynomials `which`, with their values' tokens.
    let mut body = |which: &[usize],
                    label: &str|
     -> Result<(TokenStream, Vec<TokenStream>), EmitError> {
        let mut atoms: Vec<ExprId> = Vec::new();
        for &w in which {
            for mono in polys[w].keys() {
                for x in mono {
                    if !atoms.contains(x) {
                        atoms.push(*x);
                    }
                }
            }
        }
        let la = lower(a, &function, "t", &atoms, &th, params, &HashMap::new())?;
        let atom_tok: HashMap<ExprId, TokenStream> = atoms
            .iter()
            .copied()
            .zip(la.outputs.iter().cloned())
            .collect();
        let mut stmts = la.stmts.clone();
        let mut mono_tok: HashMap<Vec<ExprId>, TokenStream> = HashMap::new();
        let mut count = OpCount::default();
        count.add += la.ops.add;
        count.mul += la.ops.mul;
        count.trig += la.ops.trig;
        count.sqrt += la.ops.sqrt;
        count.div += la.ops.div;
        let mut values = Vec::new();
        for &w in which {
            let mut terms = Vec::new();
            for (mono, c) in &polys[w] {
                // Monomials share their prefixes: [a, a, b] is [a, a] times b.
                for len in 2..=mono.len() {
                    let key = mono[..len].to_vec();
                    if !mono_tok.contains_key(&key) {
                        let prev = if len == 2 {
                            atom_tok[&mono[0]].clone()
                        } else {
                            mono_tok[&mono[..len - 1]].clone()
                        };
                        let last = &atom_tok[&mono[len - 1]];
                        let name = format_ident!("u{}", mono_tok.len());
                        stmts.push(quote!(let #name: f64 = #prev * #last;));
                        count.mul += 1.0;
                        mono_tok.insert(key, quote!(#name));
                    }
                }
                let ctok = match a.as_num(*c) {
                    Some(x) => float(&function, x)?,
                    None => {
                        let i = slot[c];
                        quote!(self.k[#i])
                    }
                };
                terms.push(match mono.len() {
                    0 => ctok,
                    1 => {
                        count.mul += 1.0;
                        let t = &atom_tok[&mono[0]];
                        quote!(#ctok * #t)
                    }
                    _ => {
                        count.mul += 1.0;
                        let t = &mono_tok[mono];
                        quote!(#ctok * #t)
                    }
                });
            }
            count.add += terms.len().saturating_sub(1) as f64;
            values.push(if terms.is_empty() {
                quote!(0.0f64)
            } else {
                quote!((#(#terms)+*))
            });
        }
        table.push_str(&format!(
            "//! | `{pname}: precomputed {label}` | — | {} | {} add, {} mul, {} div, {} sqrt, {} sin/cos in {} calls |\n",
            count.total(),
            count.add,
            count.mul,
            count.div,
            count.sqrt,
            count.trig,
            la.calls
        ));
        let p = params_prelude(&la);
        Ok((quote!(#p #(#stmts)*), values))
    };
    let (bm, vm) = body(&[0], "m")?;
    let (bg, vg) = body(&[1], "g")?;
    let (vm, vg) = (&vm[0], &vg[0]);
    let exact = if d.is_some() {
        let (bd, vd) = body(&[2], "d")?;
        let (bmd, vmd) = body(&[0, 2], "m and d")?;
        let (vd, om, od) = (&vd[0], &vmd[0], &vmd[1]);
        quote! {
            /// D(θ) in closed form, D(θ₀) = 0 (Eqs. 9-11), from the precomputed coefficients.
            fn d(&self, theta: f64) -> f64 {
                #bd
                #vd
            }

            /// The target dynamics θ̇ = F(θ) = √(2(D(θ) + C))/M(θ) (Eq. 11), from the
            /// precomputed coefficients; `None` where D(θ) + C < 0 or M(θ) is not positive.
            fn f(&self, theta: f64, c: f64) -> Option<f64> {
                #bmd
                let m: f64 = #om;
                let e: f64 = 2.0f64 * (#od + c);
                if e >= 0.0 && m > 0.0 && e.is_finite() {
                    Some(::pdac_runtime::math::sqrt(e) / m)
                } else {
                    None
                }
            }

            /// The PDAC constant C = ½ (M(θ) θ̇)² − D(θ) (Eq. 40), from the precomputed
            /// coefficients.
            fn pdac_constant(&self, theta: f64, theta_dot: f64) -> f64 {
                #bmd
                let p_: f64 = #om * theta_dot;
                0.5f64 * p_ * p_ - #od
            }
        }
    } else {
        quote! {
            /// D(θ), as the phase computes it.
            fn d(&self, theta: f64) -> f64 {
                #ty { params: self.params }.d(theta)
            }
        }
    };
    let pty = format_ident!("{}Precomputed", ty);
    let monotone_fn = emit_monotone(&r.monotone);
    let nk = coeffs.len();
    let (sk, pk, ok) = (&lk.stmts, params_prelude(&lk), &lk.outputs);
    let doc = format!(
        " The reduced model of phase `{pname}` with its {nk} θ-free coefficients computed once \
         (by [`{ty}::precompute`]): M(θ), G(θ), D(θ) and F(θ) are dot products of them with \
         monomials of θ, sin θ and cos θ."
    );
    let cdoc = format!(
        " The reduced model with its coefficients computed for these parameters (see [`{pty}`])."
    );
    Ok(quote! {
        #[doc = #doc]
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub struct #pty {
            params: Params,
            k: [f64; #nk],
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl #ty {
            #[doc = #cdoc]
            pub fn precompute(&self) -> #pty {
                #pk
                #(#sk)*
                #pty { params: self.params, k: [#(#ok),*] }
            }
        }

        impl #pty {
            /// The parameters the coefficients were computed for.
            pub fn params(&self) -> &Params {
                &self.params
            }
        }

        impl ::pdac_runtime::Precompute<#n> for #ty {
            type Out = #pty;
            fn precompute(&self) -> #pty {
                #ty::precompute(self)
            }
        }

        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl ::pdac_runtime::ReducedModel<#n> for #pty {
            fn range(&self) -> (f64, f64) {
                #ty::RANGE
            }

            /// M(θ) = M₁(f(θ)) f′(θ) (Eq. 7), from the precomputed coefficients.
            fn m(&self, theta: f64) -> f64 {
                #bm
                #vm
            }

            /// G(θ) = G₁(f(θ)) (Eq. 8), from the precomputed coefficients.
            fn g(&self, theta: f64) -> f64 {
                #bg
                #vg
            }

            #exact

            /// The interlock q = f(θ) (Eq. 2).
            fn q(&self, theta: f64) -> [f64; #n] {
                #ty { params: self.params }.q(theta)
            }

            /// f′(θ) (Eq. 5).
            fn dq_dtheta(&self, theta: f64) -> [f64; #n] {
                #ty { params: self.params }.dq_dtheta(theta)
            }

            /// f″(θ).
            fn d2q_dtheta2(&self, theta: f64) -> [f64; #n] {
                #ty { params: self.params }.d2q_dtheta2(theta)
            }

            #monotone_fn
        }
    })
}

/// `Robot::rigid_impact`: the standard rigid-impact system on the extended model,
/// [M_e −Jᵀ; J 0] [q̇_e⁺; Λ] = [M_e q̇_e⁻; 0] with q̇_e⁻ = (0, 0, 0, q̇⁻), solved in place, then
/// the relabelling q⁺ = R(q⁻), q̇⁺ = (∂R/∂q) q̇⁺.
fn emit_rigid(
    rg: &RigidInput,
    n: usize,
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    main: &mut Arena,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let mut ext = rg.arena.clone();
    let e = n + 3;
    let rows = rg.swing_rows.len();
    let k = e + rows;
    // The extended model's parameters are the main model's, by name.
    let by_name: HashMap<&str, &Ident> = params
        .iter()
        .map(|(s, id)| (main.symbol(*s).name.as_str(), id))
        .collect();
    let mut ext_params = HashMap::new();
    for (i, s) in rg.arena.symbols().iter().enumerate() {
        if s.kind == SymbolKind::Parameter {
            match by_name.get(s.name.as_str()) {
                Some(id) => {
                    ext_params.insert(SymId(i as u32), (*id).clone());
                }
                None => {
                    return Err(EmitError::UnboundSymbol {
                        function: "rigid_impact".into(),
                        symbol: s.name.clone(),
                    });
                }
            }
        }
    }
    let mut ext_inputs: HashMap<SymId, TokenStream> = HashMap::new();
    for (i, s) in rg.q.iter().enumerate() {
        ext_inputs.insert(
            *s,
            if i < 3 {
                quote!(0.0f64)
            } else {
                let j = i - 3;
                quote!(q[#j])
            },
        );
    }
    let mut outs: Vec<ExprId> = rg.mass_matrix.iter().flatten().copied().collect();
    outs.extend(rg.swing_jacobian.iter().flatten());
    outs.extend(rg.stance_jacobian.iter().flatten());
    let le = lower(
        &mut ext,
        "rigid_impact",
        "e",
        &outs,
        &ext_inputs,
        &ext_params,
        &HashMap::new(),
    )?;
    let mut routs = rg.relabel.clone();
    routs.extend(rg.relabel_jacobian.iter().flatten());
    let lr = lower(
        main,
        "rigid_impact (relabelling)",
        "r",
        &routs,
        q_inputs,
        params,
        &HashMap::new(),
    )?;
    table.push_str(&ops_line("rigid_impact: extended model", &le));
    table.push_str(&ops_line("rigid_impact: relabelling", &lr));
    let o = &le.outputs;
    let (me, js, jst) = (
        &o[..e * e],
        &o[e * e..e * e + rows * e],
        &o[e * e + rows * e..],
    );
    let mut fill = Vec::new();
    for i in 0..e {
        for j in 0..e {
            let v = &me[i * e + j];
            fill.push(quote!(a[#i][#j] = #v;));
        }
    }
    for r in 0..rows {
        for j in 0..e {
            let v = &js[r * e + j];
            let row = e + r;
            fill.push(quote!(a[#row][#j] = #v; a[#j][#row] = -(#v);));
        }
    }
    let mut rhs = Vec::new();
    for i in 0..e {
        let terms: Vec<TokenStream> = (3..e)
            .map(|j| {
                let v = &me[i * e + j];
                let jj = j - 3;
                quote!(#v * qd[#jj])
            })
            .collect();
        rhs.push(quote!(b[#i] = #(#terms)+*;));
    }
    let stance_vel: Vec<TokenStream> = (0..3)
        .map(|r| {
            let terms: Vec<TokenStream> = (0..e)
                .map(|j| {
                    let v = &jst[r * e + j];
                    quote!(#v * b[#j])
                })
                .collect();
            quote!(#(#terms)+*)
        })
        .collect();
    let impulse: Vec<TokenStream> = (0..3)
        .map(|axis| match rg.swing_rows.iter().position(|&r| r == axis) {
            Some(r) => {
                let idx = e + r;
                quote!(b[#idx])
            }
            None => quote!(0.0f64),
        })
        .collect();
    let qd_plus: Vec<TokenStream> = (0..n)
        .map(|j| {
            let i = j + 3;
            quote!(b[#i])
        })
        .collect();
    let ro = &lr.outputs;
    let q_rel = &ro[..n];
    let qd_rel: Vec<TokenStream> = (0..n)
        .map(|i| {
            let terms: Vec<TokenStream> = (0..n)
                .map(|j| {
                    let v = &ro[n + i * n + j];
                    quote!(#v * qd_plus[#j])
                })
                .collect();
            quote!(#(#terms)+*)
        })
        .collect();
    let (se, sr) = (&le.stmts, &lr.stmts);
    let p = if le.uses_params || lr.uses_params {
        quote!(let p = &self.params;)
    } else {
        TokenStream::new()
    };
    Ok(quote! {
        /// The full rigid impact of the swing foot on the ground (the standard rigid-impact
        /// model on the floating extended model, Eqs. 36-39 being its pendulum approximation):
        /// solves [M_e −Jᵀ; J 0] [q̇_e⁺; Λ] = [M_e q̇_e⁻; 0] with the old stance foot at rest
        /// before, then relabels. `None` if the contact system is singular.
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        pub fn rigid_impact(&self, q: &[f64; #n], qd: &[f64; #n]) -> Option<::pdac_runtime::RigidImpact<#n>> {
            #p
            #(#se)*
            #(#sr)*
            let mut a = [[0.0f64; #k]; #k];
            let mut b = [0.0f64; #k];
            #(#fill)*
            #(#rhs)*
            if !::pdac_runtime::linalg::solve(&mut a, &mut b) {
                return None;
            }
            let qd_plus = [#(#qd_plus),*];
            Some(::pdac_runtime::RigidImpact {
                qd_plus,
                stance_foot_velocity: [#(#stance_vel),*],
                impulse: [#(#impulse),*],
                q_relabelled: [#(#q_rel),*],
                qd_relabelled: [#(#qd_rel),*],
            })
        }
    })
}

/// `Params::NAMES`, `Params::get` and `Params::set`: the parameters by their names in the URDF
/// and the spec.
fn emit_params_by_name(names: &[(String, Ident)]) -> TokenStream {
    let k = names.len();
    let strs: Vec<&str> = names.iter().map(|(s, _)| s.as_str()).collect();
    let idents: Vec<&Ident> = names.iter().map(|(_, i)| i).collect();
    quote! {
        impl Params {
            /// The parameters' names (the URDF's and the spec's), in field order.
            pub const NAMES: [&'static str; #k] = [#(#strs),*];

            /// A parameter's value by its name; `None` for an unknown name.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    #(#strs => Some(self.#idents),)*
                    _ => None,
                }
            }

            /// Set a parameter by its name; `false` (and nothing changed) for an unknown name.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                match name {
                    #(#strs => { self.#idents = value; true })*
                    _ => false,
                }
            }
        }
    }
}

/// The names and docs of a point's two emitted functions (its position and its Jacobian).
struct PointNames {
    function: Ident,
    jacobian: Ident,
    /// The names lowering reports errors with.
    lowered: String,
    lowered_jacobian: String,
    doc: String,
    jacobian_doc: String,
}

/// A point of the robot as two functions of q: its world position and its Jacobian ∂p/∂q;
/// the header's table gets a line for each, named after the functions.
#[allow(clippy::too_many_arguments)]
fn emit_point(
    a: &mut Arena,
    n: usize,
    names: &PointNames,
    point: &[ExprId; 3],
    jac: &[Vec<ExprId>; 3],
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let lp = lower_t(a, &names.lowered, point, q_inputs, params)?;
    let jflat: Vec<ExprId> = jac.iter().flatten().copied().collect();
    let lj = lower_t(a, &names.lowered_jacobian, &jflat, q_inputs, params)?;
    let (pname, jname) = (&names.function, &names.jacobian);
    table.push_str(&ops_line(&pname.to_string(), &lp));
    table.push_str(&ops_line(&jname.to_string(), &lj));
    let (sp, pp, op) = (&lp.stmts, params_prelude(&lp), &lp.outputs);
    let (sj, pj) = (&lj.stmts, params_prelude(&lj));
    let jrows: Vec<TokenStream> = lj
        .outputs
        .chunks(n.max(1))
        .map(|r| quote!([#(#r),*]))
        .collect();
    let (dp, dj) = (&names.doc, &names.jacobian_doc);
    Ok(quote! {
        #[doc = #dp]
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        pub fn #pname(&self, q: &[f64; #n]) -> [f64; 3] {
            #pp
            #(#sp)*
            [#(#op),*]
        }

        #[doc = #dj]
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        pub fn #jname(&self, q: &[f64; #n]) -> [[f64; #n]; 3] {
            #pj
            #(#sj)*
            [#(#jrows),*]
        }
    })
}

/// `impl pdac_runtime::Walker for Robot`, the robot contract, when the robot walks; otherwise a
/// documented constant that says why not.
/// `impl pdac_runtime::LateralWalker for Robot`: the phases of a step set its φ₀…φ₃ and Δl (the
/// parameters [`crate::walker::LATERAL_PARAMETERS`]), everything else is the robot's.
fn emit_lateral(
    input: &EmitInput,
    a: &Arena,
    l: &crate::walker::LateralParts,
    params: &HashMap<SymId, Ident>,
) -> Result<TokenStream, EmitError> {
    let field = |name: &str| {
        a.find_symbol(name)
            .and_then(|s| params.get(&s))
            .cloned()
            .ok_or_else(|| EmitError::Syntax(format!("lateral parameter '{name}' has no field")))
    };
    let [phi0, phi1, phi2, phi3, dl, l0] = crate::walker::LATERAL_PARAMETERS.map(field);
    let (phi0, phi1, phi2, phi3, dl, l0) = (phi0?, phi1?, phi2?, phi3?, dl?, l0?);
    let ty = |i: usize| format_ident!("Phase{}", upper_camel(input.phases[i].name));
    let (ta, tb) = (ty(l.phase_a), ty(l.phase_b));
    let name = input.robot;
    Ok(quote! {
        /// The lateral robot contract (`pdac_runtime::LateralWalker`): the CIPM's two phases for
        /// a step, as derived by the compiler.
        impl ::pdac_runtime::LateralWalker for Robot {
            type Full = Robot;
            type PhaseA = #ta;
            type PhaseB = #tb;

            fn name(&self) -> &str {
                #name
            }
            fn full(&self) -> Robot {
                *self
            }
            fn phases(&self, s: &::pdac_runtime::lateral::Step) -> (#ta, #tb) {
                let params = Params {
                    #phi0: s.phi0,
                    #phi1: s.phi1,
                    #phi2: s.phi2,
                    #phi3: s.phi3,
                    #dl: s.dl,
                    ..self.params
                };
                (#ta { params }, #tb { params })
            }
            fn step(&self) -> ::pdac_runtime::lateral::Step {
                let p = &self.params;
                ::pdac_runtime::lateral::Step {
                    phi0: p.#phi0,
                    phi1: p.#phi1,
                    phi2: p.#phi2,
                    phi3: p.#phi3,
                    dl: p.#dl,
                }
            }
            fn nominal_length(&self) -> f64 {
                self.params.#l0
            }
        }
    })
}

fn emit_walker(
    input: &EmitInput,
    a: &mut Arena,
    n: usize,
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let w = match &input.walker {
        Ok(w) => w,
        Err(why) => {
            let doc = format!(" This robot does not implement `pdac_runtime::Walker`: {why}.");
            return Ok(quote! {
                #[doc = #doc]
                pub const NOT_A_WALKER: &str = #why;
            });
        }
    };
    let Some(phase) = input.phases.first() else {
        return Err(EmitError::Syntax("a walker without a phase".into()));
    };
    let ty = format_ident!("Phase{}", upper_camel(phase.name));
    let pty = format_ident!("Phase{}Precomputed", upper_camel(phase.name));
    let ctor = format_ident!(
        "phase_{}",
        sanitize_identifier(phase.name)
            .to_string()
            .trim_start_matches("r#")
            .to_lowercase()
    );
    let passive_idx = w.passive;
    let contact_fn = |i: usize| {
        let id = sanitize_identifier(&input.contacts[i].name).to_string();
        let id = id.trim_start_matches("r#").to_string();
        (
            format_ident!("contact_{}", id),
            format_ident!("contact_{}_jacobian", id),
        )
    };
    let (stance, _) = contact_fn(w.stance);
    let (swing, swing_jac) = contact_fn(w.swing);
    let lt = lower_t(a, "theta_of_q", &[w.impact.theta_of_q], q_inputs, params)?;
    table.push_str(&ops_line("theta_of_q", &lt));
    let (st, pt, ot) = (&lt.stmts, params_prelude(&lt), &lt.outputs[0]);
    let (theta_doc, theta_value) = if w.impact.inverse {
        (
            " θ of a measured configuration, θ = f_p⁻¹(q_p) on the phase's range (the passive \
             joint's interlock is not affine; NaN outside the range).",
            quote! {
                ::pdac_runtime::ReducedModel::theta_of(&self.#ctor(), #passive_idx, #ot)
                    .unwrap_or(f64::NAN)
            },
        )
    } else {
        (
            " θ of a measured configuration, θ = (q_p − b)/a for the passive joint's interlock \
             θ_p = aθ + b.",
            quote!(#ot),
        )
    };
    let passive = w.passive;
    let name = input.robot;
    let design = match &w.design {
        Some((p, (lo, hi))) => {
            let (lo, hi) = (float("[gait] range", *lo)?, float("[gait] range", *hi)?);
            quote!(Some((#p, (#lo, #hi))))
        }
        None => quote!(None),
    };
    let set = if w.tabulated {
        quote! {
            if !value.is_finite() {
                return Err(::pdac_runtime::ParameterError::NotFinite);
            }
            match self.params.get(name) {
                Some(_) => Err(::pdac_runtime::ParameterError::Tabulated),
                None => Err(::pdac_runtime::ParameterError::Unknown),
            }
        }
    } else {
        quote! {
            if !value.is_finite() {
                return Err(::pdac_runtime::ParameterError::NotFinite);
            }
            if self.params.set(name, value) {
                Ok(())
            } else {
                Err(::pdac_runtime::ParameterError::Unknown)
            }
        }
    };
    Ok(quote! {
        #[allow(clippy::all, clippy::pedantic, unused_parens, unused_variables)]
        impl Robot {
            #[doc = #theta_doc]
            pub fn theta_of_q(&self, q: &[f64; #n]) -> f64 {
                #pt
                #(#st)*
                #theta_value
            }
        }

        /// The robot contract (`pdac_runtime::Walker`): what the controller and the plants need,
        /// as derived by the compiler.
        impl ::pdac_runtime::Walker<#n> for Robot {
            type Full = Robot;
            type Phase = #ty;
            type Planner = #pty;

            fn name(&self) -> &str {
                #name
            }
            fn passive(&self) -> usize {
                #passive
            }
            fn full(&self) -> Robot {
                *self
            }
            fn phase(&self) -> #ty {
                self.#ctor()
            }
            fn planner(&self) -> #pty {
                self.#ctor().precompute()
            }
            fn impact(&self, theta_minus: f64) -> ::pdac_runtime::ImpactMaps {
                let (theta_plus, paper_gain, exact_gain) = self.#ctor().impact(theta_minus);
                ::pdac_runtime::ImpactMaps { theta_plus, paper_gain, exact_gain }
            }
            fn rigid_impact(&self, q: &[f64; #n], qd: &[f64; #n]) -> Option<::pdac_runtime::RigidImpact<#n>> {
                Robot::rigid_impact(self, q, qd)
            }
            fn stance_contact(&self, q: &[f64; #n]) -> [f64; 3] {
                self.#stance(q)
            }
            fn swing_contact(&self, q: &[f64; #n]) -> [f64; 3] {
                self.#swing(q)
            }
            fn swing_contact_jacobian(&self, q: &[f64; #n]) -> [[f64; #n]; 3] {
                self.#swing_jac(q)
            }
            fn center_of_mass(&self, q: &[f64; #n]) -> [f64; 3] {
                Robot::center_of_mass(self, q)
            }
            fn center_of_mass_jacobian(&self, q: &[f64; #n]) -> [[f64; #n]; 3] {
                Robot::center_of_mass_jacobian(self, q)
            }
            fn theta_of_q(&self, q: &[f64; #n]) -> f64 {
                Robot::theta_of_q(self, q)
            }
            fn parameter_count(&self) -> usize {
                Params::NAMES.len()
            }
            fn parameter_name(&self, i: usize) -> Option<&str> {
                Params::NAMES.get(i).copied()
            }
            fn parameter(&self, name: &str) -> Option<f64> {
                self.params.get(name)
            }
            fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), ::pdac_runtime::ParameterError> {
                #set
            }
            fn joint_names(&self) -> [&str; #n] {
                Robot::JOINTS
            }
            fn design_parameter(&self) -> Option<(&str, (f64, f64))> {
                #design
            }
        }
    })
}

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
