//! The lateral robot contract, printed: `impl pdac_runtime::LateralWalker for Robot`, for a robot
//! that is a lateral CIPM (Eqs. 57-71): its two phases for a step, with the step's φ₀…φ₃ and Δl
//! set as parameters, and the nominal length l₀ (Fig. 7(a)).

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::{EmitError, EmitInput, upper_camel};
use crate::sym::{Arena, SymId};

/// `impl pdac_runtime::LateralWalker for Robot`: the phases of a step set its φ₀…φ₃ and Δl (the
/// parameters [`crate::walker::LATERAL_PARAMETERS`]), everything else is the robot's.
pub(super) fn lateral(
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
