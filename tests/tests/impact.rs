//! The three foot-contact maps of `pdac_codegen::testing::impact` on the reference robot
//! (`robots/gorilla2/sagittal.urdf`) with the paper's interlock θ₁ = θ − β, θ₂ = 2θ, θ₃ = θ
//! (Eqs. 21-23) and the relabelling ankle⁺ = ankle − hip_swing, hip_swing⁺ = −hip_swing,
//! hip_trunk⁺ = hip_trunk − hip_swing: the paper's H_s (Eqs. 36-39), the exact map on the
//! interlock (conservation of the angular momentum about the new contact point, with
//! P⁺ = M(θ⁺)θ̇⁺), and the full rigid impact of the extended (floating) model.
//!
//! θ⁻ = 0.15 rad is the reference gait's contact angle: the step λ = 2 l₁ sin θ is 0.149 m.
//! The maps are linear in θ̇⁻; θ̇⁻ = 1 rad/s (forward) is used where a velocity is needed.

use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};
use pdac_codegen::reduce::{Interlock, Reduced, reduce};
use pdac_codegen::sym::{Arena, ExprId, Tape, default_values};
use pdac_codegen::testing::impact::{ImpactError, ImpactModel};
use pdac_codegen::{Robot, parse_urdf};

use crate::common::{assert_close, derive, load, root};

/// The reference gait's contact angle.
const THETA_REF: f64 = 0.15;
/// Other contact angles to check.
const THETAS: [f64; 5] = [0.05, 0.1, 0.15, 0.2, 0.3];

struct Reference {
    arena: Arena,
    d: Dynamics,
    r: Reduced,
    model: ImpactModel,
}

fn urdf_text() -> String {
    std::fs::read_to_string(root().join("robots/gorilla2/sagittal.urdf")).unwrap()
}

fn build(robot: &Robot, swing_link: &str, range: (f64, f64)) -> Result<Reference, ImpactError> {
    let (mut arena, d) = derive(robot, ParamMode::Symbolic);
    let a = &mut arena;
    let theta = a.var("theta");
    let beta = a.param("beta", 0.0);
    let q = vec![a.sub(theta, beta), a.scale(2.0, theta), theta];
    let ts = a.find_symbol("theta").unwrap();
    let r = reduce(
        a,
        &d,
        0,
        &Interlock {
            theta: ts,
            q_of_theta: q,
            range,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let [ankle, swing, trunk] = ["q_ankle", "q_hip_swing", "q_hip_trunk"].map(|n| {
        let s = a.find_symbol(n).unwrap();
        a.sym(s)
    });
    let relabel = vec![a.sub(ankle, swing), a.neg(swing), a.sub(trunk, swing)];
    let opts = Options {
        params: ParamMode::Symbolic,
        ..Options::default()
    };
    let model = ImpactModel::new(robot, a, &d, &r, 0, swing_link, [0.0; 3], &relabel, &opts)?;
    Ok(Reference { arena, d, r, model })
}

fn reference() -> Reference {
    let robot = load(&root().join("robots/gorilla2/sagittal.urdf"));
    build(&robot, "swing_foot", (-0.35, 0.35)).unwrap_or_else(|e| panic!("{e}"))
}

/// Expressions of the pinned model at (q, q̇), parameters at their defaults.
fn eval(a: &Arena, d: &Dynamics, es: &[ExprId], q: &[f64], qd: &[f64]) -> Vec<f64> {
    let tape = Tape::new(a, es);
    let mut v = default_values(a);
    for (s, x) in d.q.iter().zip(q) {
        v[s.index()] = Some(*x);
    }
    for (s, x) in d.qd.iter().zip(qd) {
        v[s.index()] = Some(*x);
    }
    tape.eval(&v).unwrap()
}

/// The centre of mass at q, from the derived first moment.
fn com(a: &Arena, d: &Dynamics, q: &[f64]) -> [f64; 3] {
    let mut es = d.first_moment.to_vec();
    es.push(d.total_mass);
    let v = eval(a, d, &es, q, &[0.0; 3]);
    [v[0] / v[3], v[1] / v[3], v[2] / v[3]]
}

/// (M(q) q̇)ₖ, the generalised momentum of joint k, from the evaluator of the full model
/// (independent of the impact module's tapes).
fn momentum_row(a: &Arena, d: &Dynamics, q: &[f64], qd: &[f64], k: usize) -> f64 {
    let s = d.evaluator(a).eval(q, qd).unwrap();
    (0..3).map(|j| s.mass_matrix[k][j] * qd[j]).sum()
}

/// M₁(q) q̇, the passive joint's row.
fn passive_row(a: &Arena, d: &Dynamics, q: &[f64], qd: &[f64]) -> f64 {
    momentum_row(a, d, q, qd, 0)
}

/// The URDF's numbers, written out (robots/gorilla2/sagittal.urdf, Fig. 3).
mod by_hand {
    pub const M1: f64 = 4.0;
    pub const A1: f64 = 0.3;
    pub const J1: f64 = 0.06;
    pub const M2: f64 = 4.0;
    pub const A2: f64 = 0.2;
    pub const J2: f64 = 0.06;
    pub const L1: f64 = 0.5;
    pub const L2: f64 = 0.5;
    pub const M3: f64 = 14.0;
    pub const A3: f64 = 0.2;
    pub const GAMMA: f64 = 0.013181;

    /// The centre of mass (x, z) of the 3-link model on the interlock at θ (β = 0): stance leg
    /// at angle θ, swing leg hanging from the hip at absolute angle θ₁ − θ₂ = −θ, trunk at
    /// θ₁ + γ − θ₃ = γ.
    pub fn com(theta: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        let hip = (L1 * s, L1 * c);
        let stance = (A1 * s, A1 * c);
        let swing = (hip.0 + A2 * s, hip.1 - A2 * c);
        let trunk = (hip.0 + A3 * GAMMA.sin(), hip.1 + A3 * GAMMA.cos());
        let m = M1 + M2 + M3;
        (
            (M1 * stance.0 + M2 * swing.0 + M3 * trunk.0) / m,
            (M1 * stance.1 + M2 * swing.1 + M3 * trunk.1) / m,
        )
    }

    /// The swing foot (x, z) at θ: the hip plus the swing leg's length along −θ.
    pub fn swing_foot(theta: f64) -> (f64, f64) {
        let (s, c) = theta.sin_cos();
        (L1 * s + L2 * s, L1 * c - L2 * c)
    }

    /// M_s(θ) = E₁ + E₂ cos(γ − θ) (Eqs. 24-25).
    pub fn m_s(theta: f64) -> f64 {
        let e1 = J1 - J2 + M1 * A1 * A1 + M2 * L1 * L1 - M2 * A2 * A2 + M3 * L1 * L1;
        let e2 = M3 * A3 * L1;
        e1 + e2 * (GAMMA - theta).cos()
    }
}

#[test]
fn theta_plus_is_minus_theta_minus_and_the_pendulums_are_nearly_symmetric() {
    let mut s = reference();
    for &t in &THETAS {
        let p = s.model.paper_gain(t).unwrap();
        assert_close("θ⁺", p.theta_plus, -t, 1e-12);
        assert!(p.position_residual < 1e-12, "{}", p.position_residual);
        // The swing foot is on the ground at every θ of the interlock (l₁ = l₂, β = 0).
        assert!(p.swing_foot[2].abs() < 1e-12, "{:?}", p.swing_foot);
        // The trunk leans forward by γ: the centre of mass is ahead of the midpoint between
        // the feet, so nearer the new stance foot: l⁺ < l⁻ and ξ⁺ < ξ⁻, by little.
        assert!(p.l_plus < p.l_minus && p.xi_plus < p.xi_minus, "{p:?}");
        assert!((p.l_minus - p.l_plus) / p.l_minus < 2e-3, "{p:?}");
        assert!(p.xi_minus > 0.0 && p.xi_plus > 0.0, "{p:?}");
    }
    // Upright trunk (γ = 0): the posture at contact is mirror-symmetric, l⁺ = l⁻, ξ⁺ = ξ⁻,
    // and M(θ⁺) = M(θ⁻) (M_s = E₁ + E₂ cos θ is even), so H_s = cos 2ξ.
    assert!(s.model.set_param("pitch_hip_trunk", 0.0));
    for &t in &THETAS {
        let p = s.model.paper_gain(t).unwrap();
        assert_close("l⁺ (γ = 0)", p.l_plus, p.l_minus, 1e-12);
        assert_close("ξ⁺ (γ = 0)", p.xi_plus, p.xi_minus, 1e-12);
        assert_close("M⁺ (γ = 0)", p.m_plus, p.m_minus, 1e-12);
        assert_close("H_s (γ = 0)", p.gain, (2.0 * p.xi_minus).cos(), 1e-12);
    }
}

#[test]
fn paper_gain_by_hand() {
    let s = reference();
    for &t in &THETAS {
        let p = s.model.paper_gain(t).unwrap();
        let (cx, cz) = by_hand::com(t);
        let (wx, wz) = by_hand::swing_foot(t);
        let l_minus = cx.hypot(cz);
        let xi_minus = cx.atan2(cz);
        let l_plus = (wx - cx).hypot(cz - wz);
        let xi_plus = (wx - cx).atan2(cz - wz);
        let h =
            l_minus * by_hand::m_s(t) / (l_plus * by_hand::m_s(-t)) * (xi_minus + xi_plus).cos();
        assert_close("com x", p.com[0], cx, 1e-12);
        assert_close("com z", p.com[2], cz, 1e-12);
        assert_close("l⁻", p.l_minus, l_minus, 1e-12);
        assert_close("l⁺", p.l_plus, l_plus, 1e-12);
        assert_close("ξ⁻", p.xi_minus, xi_minus, 1e-12);
        assert_close("ξ⁺", p.xi_plus, xi_plus, 1e-12);
        assert_close("M(θ⁻)", p.m_minus, by_hand::m_s(t), 1e-12);
        assert_close("M(θ⁺)", p.m_plus, by_hand::m_s(-t), 1e-12);
        assert_close("H_s", p.gain, h, 1e-12);
        assert!(p.gain > 0.0 && p.gain < 1.0, "{}", p.gain);
    }
}

#[test]
fn the_relabelled_configuration_is_the_same_posture_seen_from_the_new_stance_foot() {
    let s = reference();
    for &t in &THETAS {
        let q = s.model.on_interlock(t).unwrap().q;
        let c = com(&s.arena, &s.d, &q);
        let w = s.model.paper_gain(t).unwrap().swing_foot;
        let (q_plus, _) = s.model.relabel(&q, &[0.0; 3]).unwrap();
        let c_plus = com(&s.arena, &s.d, &q_plus);
        for i in 0..3 {
            assert_close(
                "COM from the new stance foot",
                c_plus[i],
                c[i] - w[i],
                1e-12,
            );
        }
    }
}

/// A small deterministic generator of states.
fn states(count: usize) -> Vec<([f64; 3], [f64; 3])> {
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let q = [0; 3].map(|_| 2.0 * next() - 1.0);
            let qd = [0; 3].map(|_| 6.0 * next() - 3.0);
            (q, qd)
        })
        .collect()
}

#[test]
fn momentum_about_the_stance_foot_is_the_passive_row_times_qdot() {
    let s = reference();
    for (q, qd) in states(25) {
        let m = s.model.momenta(&q, &qd).unwrap();
        let row = passive_row(&s.arena, &s.d, &q, &qd);
        assert_close(
            "a·L about the stance foot vs M₁q̇",
            m.about_stance,
            row,
            1e-12,
        );
        assert_close("M₁q̇ (impact tapes vs evaluator)", m.passive_row, row, 1e-12);
    }
}

#[test]
fn exact_map_conserves_momentum_about_the_new_contact() {
    let s = reference();
    let theta_dot_minus = 1.0;
    for &t in &THETAS {
        let before = s.model.on_interlock(t).unwrap();
        let qd_minus: Vec<f64> = before.dq.iter().map(|f| f * theta_dot_minus).collect();
        let l_sw = s.model.momenta(&before.q, &qd_minus).unwrap().about_swing;
        let gain = s.model.exact_gain(t).unwrap();
        let paper = s.model.paper_gain(t).unwrap();
        // After: on the interlock at θ⁺ = −θ⁻ with θ̇⁺ = gain · θ̇⁻; its angular momentum about
        // the (new) stance foot, from the full model, is L_sw before.
        let after = s.model.on_interlock(-t).unwrap();
        let qd_plus: Vec<f64> = after
            .dq
            .iter()
            .map(|f| f * gain * theta_dot_minus)
            .collect();
        let m_after = s.model.momenta(&after.q, &qd_plus).unwrap();
        assert_close(
            "L about the new contact after",
            m_after.about_stance,
            l_sw,
            1e-12,
        );
        assert_close(
            "M(θ⁺)θ̇⁺ vs M₁q̇ after",
            after.m * gain * theta_dot_minus,
            passive_row(&s.arena, &s.d, &after.q, &qd_plus),
            1e-12,
        );
        eprintln!(
            "θ⁻ = {t:.2}: exact gain {gain:.6}, paper H_s {:.6} (point-mass variant {:.6})",
            paper.gain, paper.point_mass_gain
        );
        assert!(gain > 0.0 && gain < 1.0, "{gain}");
        assert!(paper.gain > 0.0 && paper.gain < 1.0, "{}", paper.gain);
    }
}

#[test]
fn rigid_map_conserves_momentum_and_leaves_the_interlock() {
    let s = reference();
    let theta_dot_minus = 1.0;
    for &t in &THETAS {
        let before = s.model.on_interlock(t).unwrap();
        let qd_minus: Vec<f64> = before.dq.iter().map(|f| f * theta_dot_minus).collect();
        let r = s.model.rigid(&before.q, &qd_minus).unwrap();
        let scale = r.momentum_before.abs();
        assert!(
            (r.momentum_after - r.momentum_before).abs() <= 1e-10 * scale,
            "L_sw {} before, {} after",
            r.momentum_before,
            r.momentum_after
        );
        assert!(
            (r.momentum_relabelled - r.momentum_before).abs() <= 1e-10 * scale,
            "L_sw {} before, M₁q̇ {} after relabelling",
            r.momentum_before,
            r.momentum_relabelled
        );
        // Independently, from the full model's mass matrix at the relabelled state.
        let row = passive_row(&s.arena, &s.d, &r.q_relabelled, &r.qd_relabelled);
        assert!((row - r.momentum_before).abs() <= 1e-10 * scale, "{row}");
        // The trunk's angular momentum about the hip is conserved (no impulse acts on it but
        // the hip's): its joint's generalised momentum, before and after relabelling.
        let trunk_before = momentum_row(&s.arena, &s.d, &before.q, &qd_minus, 2);
        let trunk_after = momentum_row(&s.arena, &s.d, &r.q_relabelled, &r.qd_relabelled, 2);
        assert_close(
            "trunk momentum about the hip",
            trunk_after,
            trunk_before,
            1e-10,
        );
        // The new stance foot is at rest; the planar robot stays planar.
        for v in r.swing_foot_velocity {
            assert!(v.abs() < 1e-12, "{:?}", r.swing_foot_velocity);
        }
        assert!(r.base_velocity[1].abs() < 1e-12 && r.impulse[1].abs() < 1e-12);
        assert!(r.dropped_rows.is_empty(), "{:?}", r.dropped_rows);
        // The impulse is the change of linear momentum (the relabelled pinned model moves as
        // the robot does just after impact: its stance foot is at rest).
        let p_before = s.model.momenta(&before.q, &qd_minus).unwrap().linear;
        let p_after = s
            .model
            .momenta(&r.q_relabelled, &r.qd_relabelled)
            .unwrap()
            .linear;
        for i in 0..3 {
            assert_close("Λ = ΔP", r.impulse[i], p_after[i] - p_before[i], 1e-10);
        }
        // The ground pushes, the old stance foot lifts off.
        assert!(r.pushes && r.impulse[2] > 0.0, "Λ = {:?}", r.impulse);
        assert!(
            r.lifts_off && r.stance_foot_velocity[2] > 0.0,
            "{:?}",
            r.stance_foot_velocity
        );
        // On the interlock in position, off it in velocity (the reduced impact map's premise).
        assert_close("θ⁺", r.theta_plus, -t, 1e-12);
        assert!(r.position_residual < 1e-12);
        assert!(r.velocity_residual > 1e-3, "{}", r.velocity_residual);
        // The rigid map's angular momentum gives the exact map's θ̇⁺.
        let exact = s.model.exact_gain(t).unwrap();
        assert_close("P⁺/M(θ⁺) vs exact gain", r.theta_dot_momentum, exact, 1e-10);
        eprintln!(
            "θ⁻ = {t:.2}: Λ = ({:.4}, {:.4}, {:.4}) N·s, old stance foot v = ({:.4}, {:.4}) m/s, \
             residual ‖q̇⁺ − f′θ̇⁺_fit‖ = {:.4} rad/s, θ̇⁺: fit {:.4}, passive {:.4}, momentum {:.4}",
            r.impulse[0],
            r.impulse[1],
            r.impulse[2],
            r.stance_foot_velocity[0],
            r.stance_foot_velocity[2],
            r.velocity_residual,
            r.theta_dot_fit,
            r.theta_dot_passive,
            r.theta_dot_momentum,
        );
    }
}

#[test]
fn three_maps_at_the_reference_gait() {
    let s = reference();
    let t = THETA_REF;
    let paper = s.model.paper_gain(t).unwrap();
    let exact = s.model.exact_gain(t).unwrap();
    let before = s.model.on_interlock(t).unwrap();
    let r = s.model.rigid(&before.q, &before.dq).unwrap();
    eprintln!(
        "θ⁻ = {t} (step {:.4} m), θ⁺ = {:.6}:\n\
         \x20 paper H_s (Eq. 38)        {:.6}   [l⁻ = {:.6}, l⁺ = {:.6}, ξ⁻ = {:.6}, ξ⁺ = {:.6}, \
         M⁻ = {:.6}, M⁺ = {:.6}]\n\
         \x20 paper, point-mass l's     {:.6}\n\
         \x20 exact (L_sw / M(θ⁺))      {:.6}\n\
         \x20 rigid, fitted along f′    {:.6}   [residual {:.6} rad/s per rad/s]\n\
         \x20 rigid, passive joint only {:.6}\n\
         \x20 rigid, P⁺/M(θ⁺)           {:.6}\n\
         \x20 rigid: Λ = {:?} N·s per rad/s, old stance foot v = {:?}, q̇⁺ = {:?} (relabelled)",
        paper.swing_foot[0] - paper.stance_foot[0],
        paper.theta_plus,
        paper.gain,
        paper.l_minus,
        paper.l_plus,
        paper.xi_minus,
        paper.xi_plus,
        paper.m_minus,
        paper.m_plus,
        paper.point_mass_gain,
        exact,
        r.theta_dot_fit,
        r.velocity_residual,
        r.theta_dot_passive,
        r.theta_dot_momentum,
        r.impulse,
        r.stance_foot_velocity,
        r.qd_relabelled,
    );
    // The maps that follow the angular momentum about the new contact agree: the paper's
    // point-mass pendulum, the exact map, and the rigid map read at its passive joint.
    let gains = [paper.gain, exact, r.theta_dot_passive];
    for &g in &[paper.gain, exact] {
        assert!(g > 0.0 && g < 1.0, "{gains:?}");
    }
    let (lo, hi) = gains.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &g| {
        (lo.min(g), hi.max(g))
    });
    assert!(hi / lo < 1.3, "gains differ by more than 30%: {gains:?}");
    // H_s and the exact map are within 1% of each other at the reference gait.
    assert!((paper.gain - exact).abs() < 0.01 * exact, "{gains:?}");
    // The rigid map conserves that momentum, so P⁺/M(θ⁺) is the exact gain...
    assert_close("rigid P⁺/M(θ⁺)", r.theta_dot_momentum, exact, 1e-10);
    // ...but not the interlock: the old stance leg, now the swing leg, keeps turning forward
    // with the new stance leg (relative hip velocity q̇₂⁺ ≈ 0, where the interlock wants
    // 2θ̇⁺ — its absolute angular velocity would have to reverse, which takes an impulsive
    // hip torque). The least-squares θ̇⁺ along f′ = (1, 2, 1) is dragged far below the
    // others, and the residual is of the size of θ̇⁻ itself: the fit is not a gain of the
    // same kind, only a measure of how far the impact leaves the constraint surface.
    assert!(
        r.qd_relabelled[1].abs() < 0.2 * r.theta_dot_passive,
        "{:?}",
        r.qd_relabelled
    );
    assert!(r.theta_dot_fit < 0.5 * exact, "{}", r.theta_dot_fit);
    assert!(r.velocity_residual > 0.5, "{}", r.velocity_residual);
}

#[test]
fn unknown_swing_link_is_an_error_naming_it() {
    let robot = load(&root().join("robots/gorilla2/sagittal.urdf"));
    let e = build(&robot, "left_toe", (-0.35, 0.35))
        .err()
        .expect("refused");
    assert!(
        matches!(e, ImpactError::UnknownLink(ref l) if l == "left_toe"),
        "{e}"
    );
    assert!(e.to_string().contains("'left_toe'"), "{e}");
}

#[test]
fn theta_plus_outside_the_range_is_an_error() {
    let robot = load(&root().join("robots/gorilla2/sagittal.urdf"));
    let s = build(&robot, "swing_foot", (-0.2, 0.35)).unwrap_or_else(|e| panic!("{e}"));
    assert!(s.model.exact_gain(0.15).is_ok());
    let e = s.model.exact_gain(0.3).expect_err("θ⁺ = −0.3 < −0.2");
    assert!(matches!(e, ImpactError::ThetaOutOfRange { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("ankle") && msg.contains("-0.3"), "{msg}");
    assert!(s.model.paper_gain(0.3).is_err());
}

#[test]
fn a_massless_trunk_makes_the_contact_system_singular() {
    // Without the trunk's mass its joint moves nothing and the contact does not constrain it:
    // [M −Jᵀ; J 0] has a zero row, and the map refuses instead of returning NaN.
    let text = urdf_text();
    let start = text.find("<link name=\"trunk\">").unwrap();
    let end = start + text[start..].find("</link>").unwrap();
    let massless = format!("{}<link name=\"trunk\">{}", &text[..start], &text[end..]);
    let robot = parse_urdf(&massless).unwrap_or_else(|e| panic!("{e}"));
    let s = build(&robot, "swing_foot", (-0.35, 0.35)).unwrap_or_else(|e| panic!("{e}"));
    let before = s.model.on_interlock(THETA_REF).unwrap();
    let e = s.model.rigid(&before.q, &before.dq).expect_err("singular");
    assert!(matches!(e, ImpactError::SingularContact { .. }), "{e}");
    assert!(e.to_string().contains("singular"), "{e}");
    // The maps on the interlock do not need the trunk's joint and still work.
    assert!(s.model.exact_gain(THETA_REF).is_ok());
    let _ = &s.r;
}
