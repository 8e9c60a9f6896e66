//! The precomputed forms, printed: `RobotPrecomputed` (the full model with its parameter-only
//! subexpressions computed once, by `Robot::precompute`) and each phase's `Phase…Precomputed`
//! (the reduced model with its θ-free coefficients computed once, by `Phase….precompute`), with
//! their `pdac_runtime::FullModel`, `ReducedModel` and `Precompute` implementations.

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::{EmitError, params_prelude};
use crate::lower::{
    Lowered, Separated, hoisted_nodes, lower, lower_separated, ops_line, ops_line_without_trees,
};
use crate::reduce::Reduced;
use crate::sym::{Arena, ExprId, SymId, expand_compound_angles};

/// A precomputed full model is emitted when its `precompute` takes a `sin_cos` call or at least
/// this share of the one-call program's operations out of every call.
const PRECOMPUTE_MIN_SHARE: f64 = 0.05;

/// `RobotPrecomputed` and `Robot::precompute`: the full model with the parameter-only
/// subexpressions of M, G and C ([`hoisted_nodes`]) computed once from the parameters, so that
/// each call computes only what depends on q and q̇, as a library's model holds its joint
/// placements and link inertias. Nothing when there is little to take out (see
/// [`PRECOMPUTE_MIN_SHARE`]), e.g. with every number folded.
pub(super) fn full(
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

/// `Phase…Precomputed`: the reduced model with every θ-free coefficient computed once, by
/// `Phase….precompute()`. M(θ), G(θ) and D(θ) are written as Σ cⱼ · (monomial in θ, sin θ,
/// cos θ, …) ([`Separated`]) after the compound angles are expanded; at run time only the
/// monomials (after one `sin_cos(θ)`) and the dot products with the stored cⱼ are left.
#[allow(clippy::too_many_arguments)]
pub(super) fn phase(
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
    let sep = Separated::new(a, &expanded, r.theta);
    let lk = lower(
        a,
        &function,
        "k",
        &sep.coeffs,
        &HashMap::new(),
        params,
        &HashMap::new(),
    )?;
    table.push_str(&ops_line(&format!("{pname}: precompute"), &lk));
    let th: HashMap<SymId, TokenStream> = HashMap::from([(r.theta, quote!(theta))]);
    // The stored coefficients, as the precomputed model reads them.
    let stored: Vec<TokenStream> = (0..sep.coeffs.len()).map(|i| quote!(self.k[#i])).collect();
    // The straight-line body computing the polynomials `which`, with their values' tokens.
    let mut body =
        |which: &[usize], label: &str| -> Result<(TokenStream, Vec<TokenStream>), EmitError> {
            let l = lower_separated(a, &function, &sep, which, &stored, &th, params)?;
            table.push_str(&ops_line_without_trees(
                &format!("{pname}: precomputed {label}"),
                &l,
            ));
            let (p, stmts) = (params_prelude(&l), &l.stmts);
            Ok((quote!(#p #(#stmts)*), l.outputs))
        };
    let (bm, vm) = body(&[0], "m")?;
    let (bg, vg) = body(&[1], "g")?;
    let (vm, vg) = (&vm[0], &vg[0]);
    let exact = if d.is_some() {
        let (bd, vd) = body(&[2], "d")?;
        let (bmd, vmd) = body(&[0, 2], "m and d")?;
        let (vd, om, od) = (&vd[0], &vmd[0], &vmd[1]);
        let f_and_c = super::phases::f_and_constant(
            &bmd,
            om,
            od,
            [
                " The target dynamics θ̇ = F(θ) = √(2(D(θ) + C))/M(θ) (Eq. 11), from the",
                " precomputed coefficients; `None` where D(θ) + C < 0 or M(θ) is not positive.",
            ],
            [
                " The PDAC constant C = ½ (M(θ) θ̇)² − D(θ) (Eq. 40), from the precomputed",
                " coefficients.",
            ],
        );
        quote! {
            /// D(θ) in closed form, D(θ₀) = 0 (Eqs. 9-11), from the precomputed coefficients.
            fn d(&self, theta: f64) -> f64 {
                #bd
                #vd
            }

            #f_and_c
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
    let monotone_fn = super::phases::monotone(&r.monotone);
    let nk = sep.coeffs.len();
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
