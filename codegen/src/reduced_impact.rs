//! The reduced foot-contact maps as expressions of θ⁻, for emission: θ⁺ and the gain
//! θ̇⁺/θ̇⁻ of the paper's map H_s (Eqs. 36-39) and of the exact map on the interlock.
//!
//! Takes a compiled robot whose spec names the contacts `stance_foot` and `swing_foot` and has a
//! `[relabel]`. When its passive joint is interlocked affinely (θ_p = aθ + b), θ⁺ =
//! (R_p(f(θ⁻)) − b)/a is in closed form; otherwise the maps are left for the inverse f_p⁻¹,
//! which the emitted code and the tapes compute numerically ([`ReducedImpact::inverse`]).
//! Yields, with q⁻ = f(θ⁻) and q̇⁻ = f′(θ⁻)θ̇⁻:
//!
//! - the paper's H_s = l⁻M(θ⁻) cos(ξ⁻ + ξ⁺) / (l⁺M(θ⁺)), written without angles: with S and W the
//!   old and new stance feet and c the centre of mass, all projected on the plane normal to the
//!   passive axis, cos(ξ⁻ + ξ⁺) = (c − S)·(c − W)/(l⁻l⁺), so H_s = M(θ⁻)(c − S)·(c − W)/(M(θ⁺) l⁺²);
//! - the exact gain L_W/M(θ⁺), L_W = a·(L_O − W × P) the angular momentum about the new contact
//!   along the passive axis a, which the impulse at W cannot change (Eq. 36 after the impact).
//!
//! The numeric [`crate::testing::impact::ImpactModel`] computes the same maps (and the full
//! rigid one) from evaluated building blocks; a test checks that the two agree.

use std::collections::HashMap;

use crate::compile::Compiled;
use crate::sym::{Arena, ExprId, SymId, TrigOptions};

/// The reduced impact maps of one phase, as expressions of its θ (standing for θ⁻).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedImpact {
    /// θ⁺ after the impact and relabelling.
    pub theta_plus: ExprId,
    /// The paper's gain H_s (Eqs. 36-39).
    pub paper_gain: ExprId,
    /// The exact gain on the interlock.
    pub exact_gain: ExprId,
    /// θ of a configuration, (q_p − b)/a for the passive joint's interlock θ_p = aθ + b, as an
    /// expression of the passive joint's coordinate (a q symbol) and the parameters.
    pub theta_of_q: ExprId,
    /// The passive joint's interlock is not affine, so θ has no closed form: then
    /// `theta_plus` is the passive joint's value after the impact, R_p(f(θ⁻)), from which θ⁺ is
    /// the inverse f_p⁻¹ on the phase's range (monotone, checked by the compiler); `paper_gain`
    /// and `exact_gain` are the gains times M(θ⁺), to be divided by it; and `theta_of_q` is
    /// q_p itself, θ being f_p⁻¹(q_p).
    pub inverse: bool,
    /// The passive joint's index in q.
    pub passive: usize,
}

/// Why a robot has no reduced impact maps (not an error: emission then leaves them out).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoImpact {
    /// The spec lacks a contact.
    #[error("the spec has no contact named '{0}'")]
    MissingContact(&'static str),
    /// The spec has no `[relabel]`.
    #[error("the spec has no [relabel]")]
    NoRelabel,
    /// The passive joint's interlock is not affine in θ (kept for callers; the maps now invert
    /// it numerically instead).
    #[error("the passive joint's interlock is not affine in θ, so θ⁺ has no closed form")]
    NotAffine,
    /// A contact link is not in the URDF.
    #[error("{0}")]
    Link(#[from] crate::dynamics::UnknownLink),
}

/// The world axis of the passive (root) joint.
fn passive_axis(c: &Compiled) -> [f64; 3] {
    let joint = c.robot.bodies[c.passive + 1]
        .joint
        .as_ref()
        .expect("a DOF body has a joint");
    let mut r = nalgebra::Rotation3::identity();
    for pose in joint
        .parent_chain
        .iter()
        .map(|p| &p.pose)
        .chain(std::iter::once(&joint.origin))
    {
        r *= nalgebra::Rotation3::from_euler_angles(pose.rpy[0], pose.rpy[1], pose.rpy[2]);
    }
    let a = r * nalgebra::Vector3::from(joint.axis);
    [a.x, a.y, a.z]
}

/// Build the maps for phase `phase` of `c`, as new expressions of `a`, the arena of `c`'s
/// expressions.
pub fn reduced_impact(
    a: &mut Arena,
    c: &Compiled,
    phase: usize,
) -> Result<ReducedImpact, NoImpact> {
    if c.relabel.is_empty() {
        return Err(NoImpact::NoRelabel);
    }
    let contact = |c: &Compiled, name: &'static str| {
        c.spec
            .contacts
            .iter()
            .find(|k| k.name == name)
            .map(|k| (k.link.value.clone(), k.point))
            .ok_or(NoImpact::MissingContact(name))
    };
    let (stance_link, stance_point) = contact(c, "stance_foot")?;
    let (swing_link, swing_point) = contact(c, "swing_foot")?;
    let axis = passive_axis(c);
    let r = &c.phases[phase].reduced;
    let theta: SymId = r.theta;
    let d = &c.dynamics;
    // θ_p = a θ + b, a and b free of θ (else `inverse`).
    let fp = r.q[c.passive];
    let a_coef = a.diff(fp, theta);
    let th = a.sym(theta);
    let at = a.mul(a_coef, th);
    let b_raw = a.sub(fp, at);
    let b = a
        .simplify_trig(b_raw, &TrigOptions::default())
        .unwrap_or(b_raw);
    let inverse = a.free_symbols(&[a_coef, b]).contains(&theta);
    // Everything at q⁻ = f(θ), q̇⁻ = f′(θ) (θ̇⁻ = 1).
    let mut on: HashMap<SymId, ExprId> = d.q.iter().copied().zip(r.q.iter().copied()).collect();
    on.extend(d.qd.iter().copied().zip(r.dq.iter().copied()));
    let s_pt = d.link_point(a, &stance_link, stance_point)?;
    let w_pt = d.link_point(a, &swing_link, swing_point)?;
    let mut exprs: Vec<ExprId> = s_pt.to_vec();
    exprs.extend(w_pt);
    exprs.extend(d.first_moment);
    exprs.push(d.total_mass);
    exprs.extend(d.momentum);
    exprs.push(c.relabel[c.passive]);
    let v = a.subs_all(&exprs, &on);
    let (s, w) = ([v[0], v[1], v[2]], [v[3], v[4], v[5]]);
    let mass_inv = a.pow(v[9], -1);
    let com = [v[6], v[7], v[8]].map(|h| a.mul(h, mass_inv));
    let (l_o, p_lin) = ([v[10], v[11], v[12]], [v[13], v[14], v[15]]);
    let relabelled_passive = v[16];
    // θ⁺ = (R_p(f(θ)) − b) / a; with an inverse, R_p(f(θ)) and M(θ⁺) = 1 (the gains' numerators).
    let (theta_plus, m_plus) = if inverse {
        (relabelled_passive, a.num(1.0))
    } else {
        let num = a.sub(relabelled_passive, b);
        let theta_plus_raw = a.div(num, a_coef);
        let theta_plus = a
            .simplify_trig(theta_plus_raw, &TrigOptions::default())
            .unwrap_or(theta_plus_raw);
        (
            theta_plus,
            a.subs(r.m, &HashMap::from([(theta, theta_plus)])),
        )
    };
    // Projections on the plane normal to the passive axis.
    let ax = axis.map(|x| a.num(x));
    let proj = |a: &mut Arena, x: [ExprId; 3]| -> [ExprId; 3] {
        let t: Vec<ExprId> = (0..3).map(|i| a.mul(x[i], ax[i])).collect();
        let dot = a.sum(&t);
        [0, 1, 2].map(|i| {
            let s = a.mul(dot, ax[i]);
            a.sub(x[i], s)
        })
    };
    let dot = |a: &mut Arena, x: [ExprId; 3], y: [ExprId; 3]| {
        let t: Vec<ExprId> = (0..3).map(|i| a.mul(x[i], y[i])).collect();
        a.sum(&t)
    };
    let cs = [0, 1, 2].map(|i| a.sub(com[i], s[i]));
    let cw = [0, 1, 2].map(|i| a.sub(com[i], w[i]));
    let (cs, cw) = (proj(a, cs), proj(a, cw));
    let cos_num = dot(a, cs, cw);
    let l_plus_sq = dot(a, cw, cw);
    let num = a.mul(r.m, cos_num);
    let den = a.mul(m_plus, l_plus_sq);
    let paper_gain = a.div(num, den);
    // L_W = a · (L_O − W × P).
    let wxp = [0, 1, 2].map(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let p = a.mul(w[j], p_lin[k]);
        let q = a.mul(w[k], p_lin[j]);
        a.sub(p, q)
    });
    let l_w = [0, 1, 2].map(|i| a.sub(l_o[i], wxp[i]));
    let l_axis = dot(a, ax, l_w);
    let exact_gain = a.div(l_axis, m_plus);
    let qp = a.sym(d.q[c.passive]);
    let theta_of_q = if inverse {
        qp
    } else {
        let num = a.sub(qp, b);
        a.div(num, a_coef)
    };
    Ok(ReducedImpact {
        theta_plus,
        paper_gain,
        exact_gain,
        theta_of_q,
        inverse,
        passive: c.passive,
    })
}
