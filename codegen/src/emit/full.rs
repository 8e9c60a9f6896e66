//! The full model, printed: the `Robot` struct with its joint names and its
//! `pdac_runtime::FullModel` implementation, M(q) (the composite-rigid-body algorithm),
//! G(q) = −∂V/∂q, C(q, q̇)q̇ (recursive Newton–Euler with q̈ = 0 and no gravity) and the three as
//! one program, preceded by the precomputed full model where there is one
//! ([`super::precomputed::full`]).

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::quote;

use super::{EmitError, params_prelude};
use crate::dynamics::Dynamics;
use crate::lower::{lower_t, ops_line};
use crate::sym::{Arena, ExprId, SymId};

/// `Robot` and `impl pdac_runtime::FullModel for Robot`, the model of paper Eq. 3,
/// M(q) q̈ + C(q, q̇)q̇ − G(q) = τ, with the precomputed model before them; the header's table
/// gets a line a function.
///
/// The working arena is made over with the derivation's flatten limit while M, G and C are
/// lowered (and back after), so that their expanded angles are built as M, G and C were.
pub(super) fn robot(
    d: &Dynamics,
    a: &mut Arena,
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let n = d.dof();
    // The full model's expanded angles are built as M, G and C were.
    let later = a.flatten_limit();
    *a = std::mem::take(a).rebuilt_with_flatten_limit(d.flatten_limit());
    let m_flat: Vec<ExprId> = d.mass_matrix.iter().flatten().copied().collect();
    let lm = lower_t(a, "mass_matrix", &m_flat, q_inputs, params)?;
    let lg = lower_t(a, "gravity", &d.gravity, q_inputs, params)?;
    let lc = lower_t(a, "coriolis", &d.coriolis, q_inputs, params)?;
    let mut all = m_flat.clone();
    all.extend(&d.gravity);
    all.extend(&d.coriolis);
    let lall = lower_t(a, "dynamics", &all, q_inputs, params)?;
    table.push_str(&ops_line("mass_matrix", &lm));
    table.push_str(&ops_line("gravity", &lg));
    table.push_str(&ops_line("coriolis", &lc));
    table.push_str(&ops_line("dynamics (M, G, C together)", &lall));
    let precomputed = super::precomputed::full(a, n, &all, q_inputs, params, &lall, table)?;
    *a = std::mem::take(a).rebuilt_with_flatten_limit(later);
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
    Ok(quote! {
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
    })
}
