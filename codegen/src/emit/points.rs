//! The robot's points, printed: each contact point's world position `Robot::contact_…` and its
//! Jacobian `Robot::contact_…_jacobian`, and the centre of mass `Robot::center_of_mass` with its
//! Jacobian, as functions of q.

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::{ContactInput, EmitError, Names, params_prelude, sanitize_identifier};
use crate::lower::{lower_t, ops_line};
use crate::sym::{Arena, ExprId, SymId};

/// The contact points' functions, two a point (its position p(q) and its Jacobian ∂p/∂q), in
/// the input's order; two contact names that become the same function are refused
/// ([`EmitError::Collision`]).
pub(super) fn contacts(
    contacts: &[ContactInput],
    a: &mut Arena,
    n: usize,
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<Vec<TokenStream>, EmitError> {
    let mut contact_fns = Vec::new();
    let mut contact_names = Names::new("contact", "the function");
    for k in contacts {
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
            q_inputs,
            params,
            table,
        )?);
    }
    Ok(contact_fns)
}

/// The centre of mass c(q) = Σ m·c / Σ m and its Jacobian ∂c/∂q.
pub(super) fn center_of_mass(
    com: &[ExprId; 3],
    jac: &[Vec<ExprId>; 3],
    a: &mut Arena,
    n: usize,
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let names = PointNames {
        function: format_ident!("center_of_mass"),
        jacobian: format_ident!("center_of_mass_jacobian"),
        lowered: "center_of_mass".into(),
        lowered_jacobian: "center_of_mass_jacobian".into(),
        doc: " World position of the whole robot's centre of mass, Σ m·c / Σ m.".into(),
        jacobian_doc: " ∂/∂q of the centre of mass (rows x, y, z).".into(),
    };
    emit_point(a, n, &names, com, jac, q_inputs, params, table)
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
