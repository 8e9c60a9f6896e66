//! The `Params` struct: one `f64` field a parameter symbol of the model (the URDF's numbers and
//! the spec's runtime parameters), its `Default` (the values they were compiled with), and the
//! parameters by name (`Params::NAMES`, `get`, `set`).

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::quote;

use super::{EmitError, Names, sanitize_identifier};
use crate::lower::float;
use crate::sym::{Arena, SymId, SymbolKind};

/// The model's parameters as emitted: the field each parameter symbol is read from (`p.field`)
/// and the pieces of the `Params` items.
pub(super) struct ParamFields {
    /// The field of each parameter symbol, what lowering reads a parameter from.
    pub(super) by_symbol: HashMap<SymId, Ident>,
    /// The fields' declarations, with their docs.
    fields: Vec<TokenStream>,
    /// The fields' default values.
    defaults: Vec<TokenStream>,
    /// Each parameter's name in the URDF or the spec, and its field.
    names: Vec<(String, Ident)>,
}

impl ParamFields {
    /// Every parameter symbol of the arena, in declaration order, as a field named by
    /// [`sanitize_identifier`]; two names that become the same field are refused
    /// ([`EmitError::Collision`]), a non-finite default too.
    pub(super) fn collect(a: &Arena) -> Result<ParamFields, EmitError> {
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
        Ok(ParamFields {
            by_symbol: params,
            fields: param_fields,
            defaults: param_defaults,
            names: param_names,
        })
    }

    /// `Params`, its `Default` and its parameters by name.
    pub(super) fn items(&self) -> TokenStream {
        let (param_fields, param_defaults) = (&self.fields, &self.defaults);
        let params_by_name = emit_params_by_name(&self.names);
        quote! {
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
        }
    }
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
