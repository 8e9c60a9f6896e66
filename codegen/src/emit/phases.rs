//! The reduced phases, printed: one struct a phase implementing `pdac_runtime::ReducedModel`
//! (M(θ), G(θ), D(θ) exact or Chebyshev, the target dynamics F(θ) and the PDAC constant, the
//! interlock q = f(θ) and its derivatives), with its impact maps ([`super::impact::reduced`]),
//! its precomputed form ([`super::precomputed::phase`]), and the constructor `Robot::phase_…`.

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::{format_ident, quote};

use super::{EmitError, Names, PhaseInput, params_prelude, sanitize_identifier, upper_camel};
use crate::integrate::Antiderivative;
use crate::lower::{float, lower_t, ops_line};
use crate::sym::{Arena, SymId};

/// Every phase's items, in the input's order, and their constructors (methods of `Robot`); two
/// phase names that become the same type or constructor are refused ([`EmitError::Collision`]).
pub(super) fn phases(
    phases: &[PhaseInput],
    a: &mut Arena,
    n: usize,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<(Vec<TokenStream>, Vec<TokenStream>), EmitError> {
    let mut phase_items = Vec::new();
    let mut phase_ctors = Vec::new();
    let mut phase_types = Names::new("phase", "the type");
    let mut phase_fns = Names::new("phase", "the function");
    for ph in phases {
        let (items, ctor) = phase(ph, a, n, params, &mut phase_types, &mut phase_fns, table)?;
        phase_items.push(items);
        phase_ctors.push(ctor);
    }
    Ok((phase_items, phase_ctors))
}

/// One phase: `Phase…` with its `ReducedModel` implementation (M(θ) = M₁(f(θ)) f′(θ), Eq. 7;
/// G(θ) = G₁(f(θ)), Eq. 8; the interlock q = f(θ), Eq. 2), its impact maps and its precomputed
/// form; and its constructor.
fn phase(
    ph: &PhaseInput,
    a: &mut Arena,
    n: usize,
    params: &HashMap<SymId, Ident>,
    phase_types: &mut Names,
    phase_fns: &mut Names,
    table: &mut String,
) -> Result<(TokenStream, TokenStream), EmitError> {
    let r = ph.reduced;
    let th: HashMap<SymId, TokenStream> = HashMap::from([(r.theta, quote!(theta))]);
    let fname = |f: &str| format!("{f} of phase {}", ph.name);
    let l_m = lower_t(a, &fname("m"), &[r.m], &th, params)?;
    let l_g = lower_t(a, &fname("g"), &[r.g], &th, params)?;
    let l_q = lower_t(a, &fname("q"), &r.q, &th, params)?;
    let l_dq = lower_t(a, &fname("dq_dtheta"), &r.dq, &th, params)?;
    let l_ddq = lower_t(a, &fname("d2q_dtheta2"), &r.ddq, &th, params)?;
    let pname = ph.name;
    let monotone_fn = monotone(&r.monotone);
    table.push_str(&ops_line(&format!("{pname}: m"), &l_m));
    table.push_str(&ops_line(&format!("{pname}: g"), &l_g));
    table.push_str(&ops_line(&format!("{pname}: q"), &l_q));
    table.push_str(&ops_line(&format!("{pname}: dq_dtheta"), &l_dq));
    table.push_str(&ops_line(&format!("{pname}: d2q_dtheta2"), &l_ddq));
    let d_fn = target_dynamics(a, ph, &th, params, table)?;
    let ty = format_ident!("Phase{}", upper_camel(pname));
    phase_types.claim(&ty, pname)?;
    phase_types.claim(
        &format_ident!("Phase{}Precomputed", upper_camel(pname)),
        pname,
    )?;
    let impact_fns = match &ph.impact {
        None => TokenStream::new(),
        Some(im) => super::impact::reduced(a, pname, &ty, im, &th, params, table)?,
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
    let reduced = quote! {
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
    };
    let d_exact = match (&r.d, ph.d_normalized) {
        (Antiderivative::Exact(_), Some(dn)) => Some(dn),
        _ => None,
    };
    let precomputed = super::precomputed::phase(a, pname, &ty, r, d_exact, n, params, table)?;
    let cdoc = format!(" The reduced model of phase `{pname}` with these parameters.");
    let constructor = quote! {
        #[doc = #cdoc]
        pub fn #ctor(&self) -> #ty {
            #ty { params: self.params }
        }
    };
    Ok((quote!(#reduced #precomputed), constructor))
}

/// D(θ) (Eqs. 9-11): in closed form with D(θ₀) = 0, and then also the target dynamics
/// θ̇ = F(θ) = √(2(D(θ) + C))/M(θ) (Eq. 11) and the PDAC constant C = ½ (M(θ) θ̇)² − D(θ)
/// (Eq. 40) from one program of M and D; or as a Chebyshev expansion on the range.
fn target_dynamics(
    a: &mut Arena,
    ph: &PhaseInput,
    th: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let r = ph.reduced;
    let pname = ph.name;
    let fname = |f: &str| format!("{f} of phase {}", ph.name);
    Ok(match (&r.d, ph.d_normalized) {
        (Antiderivative::Exact(_), Some(dn)) => {
            let l_d = lower_t(a, &fname("d"), &[dn], th, params)?;
            table.push_str(&ops_line(&format!("{pname}: d"), &l_d));
            let (s, p, o) = (&l_d.stmts, params_prelude(&l_d), &l_d.outputs[0]);
            let l_md = lower_t(a, &fname("f"), &[r.m, dn], th, params)?;
            table.push_str(&ops_line(
                &format!("{pname}: m and d (f, pdac_constant)"),
                &l_md,
            ));
            let (smd, pmd) = (&l_md.stmts, params_prelude(&l_md));
            let (om, od) = (&l_md.outputs[0], &l_md.outputs[1]);
            let f_and_c = f_and_constant(
                &quote!(#pmd #(#smd)*),
                om,
                od,
                [
                    " The target dynamics θ̇ = F(θ) = √(2(D(θ) + C))/M(θ) (Eq. 11), M and D",
                    " computed together; `None` where D(θ) + C < 0 or M(θ) is not positive.",
                ],
                [
                    " The PDAC constant C = ½ (M(θ) θ̇)² − D(θ) (Eq. 40), M and D computed",
                    " together.",
                ],
            );
            quote! {
                /// D(θ) in closed form, D(θ₀) = 0 (Eqs. 9-11).
                fn d(&self, theta: f64) -> f64 {
                    #p
                    #(#s)*
                    #o
                }

                #f_and_c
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
    })
}

/// `ReducedModel::monotone`, where some fᵢ is not monotone on the range (the trait's default
/// says every joint is); nothing otherwise.
pub(super) fn monotone(monotone: &[bool]) -> TokenStream {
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

/// A phase's `f` and `pdac_constant` (Eqs. 11, 40) from M and D: `body` the straight-line code
/// that computes them, `m` and `d` their values' tokens, and each method's two doc lines (the
/// plain and the precomputed phase say differently where M and D come from).
pub(super) fn f_and_constant(
    body: &TokenStream,
    m: &TokenStream,
    d: &TokenStream,
    f_doc: [&str; 2],
    c_doc: [&str; 2],
) -> TokenStream {
    let ([f1, f2], [c1, c2]) = (f_doc, c_doc);
    quote! {
        #[doc = #f1]
        #[doc = #f2]
        fn f(&self, theta: f64, c: f64) -> Option<f64> {
            #body
            let m: f64 = #m;
            let e: f64 = 2.0f64 * (#d + c);
            if e >= 0.0 && m > 0.0 && e.is_finite() {
                Some(::pdac_runtime::math::sqrt(e) / m)
            } else {
                None
            }
        }

        #[doc = #c1]
        #[doc = #c2]
        fn pdac_constant(&self, theta: f64, theta_dot: f64) -> f64 {
            #body
            let p_: f64 = #m * theta_dot;
            0.5f64 * p_ * p_ - #d
        }
    }
}
