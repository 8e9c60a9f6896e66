//! The impact maps, printed: each phase's reduced maps `Phase…::impact` (θ⁺, the paper's gain
//! H_s of Eqs. 36-39 and the exact gain on the interlock, as derived by
//! [`crate::reduced_impact`]) and the full rigid impact `Robot::rigid_impact` (the standard
//! rigid-impact system on the floating extended model, whose mass matrix, foot Jacobians and
//! relabelling [`crate::walker`] derives). The maps are derived by those stages; this only
//! lowers and prints them (the numeric [`crate::testing::impact::ImpactModel`] is their
//! oracle).

use std::collections::HashMap;

use proc_macro2::{Ident, TokenStream};
use quote::quote;

use super::{EmitError, RigidInput, params_prelude};
use crate::lower::{lower, lower_t, ops_line};
use crate::reduced_impact::ReducedImpact;
use crate::sym::{Arena, ExprId, SymId, SymbolKind};

/// `impl Phase… { fn impact }`: the foot-contact maps at θ⁻, `(θ⁺, H_s, exact)`: θ⁺ after the
/// impact and the relabelling, the paper's gain H_s = l⁻M(θ⁻) cos(ξ⁻ + ξ⁺) / (l⁺M(θ⁺))
/// (Eqs. 36-39) and the exact gain L_W/M(θ⁺) from the angular momentum about the new contact.
/// Where the passive interlock is not affine, θ⁺ = f_p⁻¹(R_p(f(θ⁻))) is solved at run time and
/// the gains are their numerators over M(θ⁺).
pub(super) fn reduced(
    a: &mut Arena,
    pname: &str,
    ty: &Ident,
    im: &ReducedImpact,
    th: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let li = lower_t(
        a,
        &format!("impact maps of phase {pname}"),
        &[im.theta_plus, im.paper_gain, im.exact_gain],
        th,
        params,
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
    Ok(quote! {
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
    })
}

/// `Robot::rigid_impact`: the standard rigid-impact system on the extended model,
/// [M_e −Jᵀ; J 0] [q̇_e⁺; Λ] = [M_e q̇_e⁻; 0] with q̇_e⁻ = (0, 0, 0, q̇⁻), solved in place, then
/// the relabelling q⁺ = R(q⁻), q̇⁺ = (∂R/∂q) q̇⁺.
pub(super) fn rigid(
    rg: &mut RigidInput,
    n: usize,
    q_inputs: &HashMap<SymId, TokenStream>,
    params: &HashMap<SymId, Ident>,
    main: &mut Arena,
    table: &mut String,
) -> Result<TokenStream, EmitError> {
    let e = n + 3;
    let rows = rg.swing_rows.len();
    let k = e + rows;
    // The extended model's parameters are the main model's, through the map made where the
    // extended model was derived.
    let mut ext_params = HashMap::new();
    for (i, s) in rg.arena.symbols().iter().enumerate() {
        if s.kind == SymbolKind::Parameter {
            let ext = SymId(i as u32);
            match rg.parameters.get(ext).and_then(|m| params.get(&m)) {
                Some(id) => {
                    ext_params.insert(ext, id.clone());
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
    for (i, s) in rg.extended.q.iter().enumerate() {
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
    let mut outs: Vec<ExprId> = rg.extended.mass_matrix.iter().flatten().copied().collect();
    outs.extend(rg.swing_jacobian.iter().flatten());
    outs.extend(rg.stance_jacobian.iter().flatten());
    let le = lower(
        &mut rg.arena,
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
