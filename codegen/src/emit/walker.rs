//! The robot contract, printed: `impl pdac_runtime::Walker for Robot` (the contacts, the centre
//! of mass, the impact maps, θ of a configuration, the parameters by name and the `[gait]`
//! design parameter, as [`crate::walker`] derived them) and `Robot::theta_of_q`; or, for a
//! robot that does not walk, the constant `NOT_A_WALKER` with the reason.

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::{EmitError, EmitInput, params_prelude, sanitize_identifier, upper_camel};
use crate::lower::{float, lower_t, ops_line};
use crate::sym::{Arena, SymId};

/// `impl pdac_runtime::Walker for Robot`, the robot contract, when the robot walks (with
/// `Robot::theta_of_q`: θ = (q_p − b)/a for an affine passive interlock θ_p = aθ + b, else
/// θ = f_p⁻¹(q_p) on the phase's range); otherwise a documented constant that says why not.
pub(super) fn walker(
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
