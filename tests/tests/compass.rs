//! The compass-gait walker (`robots/compass/compass.toml`) with the paper's interlock
//! θ₁ = θ − β, θ₂ = 2θ (Eqs. 22-23): the reduced model against a closed form derived by hand,
//! symbolically and numerically; the relabelling; the emitted module against the compiler.
//!
//! # The closed form
//!
//! Legs of length l, each a point mass m at a from its foot (b = l − a from the hip), a point
//! mass m_H at the hip, at l_H from the stance foot (l_H = l; the URDF names them apart). In the
//! sagittal plane (x forward, z up), with θ₁ the stance leg's angle from vertical and
//! ψ = θ₁ − θ₂ the swing leg's (the URDF's conventions):
//!
//! - stance mass at a(sin θ₁, cos θ₁), hip mass at l_H(sin θ₁, cos θ₁),
//! - swing mass at l(sin θ₁, cos θ₁) − b(sin ψ, cos ψ).
//!
//! Kinetic energy: the swing mass's velocity is l θ̇₁(cos θ₁, −sin θ₁) − b ψ̇(cos ψ, −sin ψ), so
//!
//!   2T = (m a² + m_H l_H² + m l²) θ̇₁² + m b² ψ̇² − 2 m l b cos(θ₁ − ψ) θ̇₁ ψ̇,  θ₁ − ψ = θ₂.
//!
//! The ankle's coordinate is cyclic and M₁·q̇ = ∂T/∂θ̇₁ (θ̇₂ held, ∂ψ̇/∂θ̇₁ = 1) is the angular
//! momentum about the stance foot:
//!
//!   ∂T/∂θ̇₁ = (m a² + m_H l_H² + m l²) θ̇₁ + m b² ψ̇ − m l b cos θ₂ (θ̇₁ + ψ̇).
//!
//! On the interlock θ̇₁ = θ̇ and ψ̇ = θ̇₁ − θ̇₂ = −θ̇: the coupling term vanishes, and Eq. (7) gives
//!
//!   M(θ) = m a² + m_H l_H² + m l² − m b²,  a constant (15 kg m² for a = b = 0.5 m, l = 1 m).
//!
//! Potential: V = g (m a cos θ₁ + m_H l_H cos θ₁ + m (l cos θ₁ − b cos ψ)), so
//! G₁ = −∂V/∂θ₁ = g ((m a + m_H l_H + m l) sin θ₁ − m b sin ψ), and with θ₁ = θ − β,
//! ψ = −θ − β (Eq. 8):
//!
//!   G(θ) = g ((m a + m_H l_H + m l) sin(θ − β) + m b sin(θ + β)).
//!
//! Then D(θ) − D(0) = ∫₀^θ M G = M g ((m a + m_H l_H + m l)(cos β − cos(θ − β))
//!                                    + m b (cos β − cos(θ + β))).
//!
//! URDF names: m_stance_leg = m_swing_leg = m, cz_stance_leg = a, cz_swing_leg = −b, z_hip = l,
//! m_hip = m_H, z_hip_mass = l_H, g = g.

use std::sync::LazyLock;

use pdac_codegen::compile::Compiled;
use pdac_codegen::sym::{Arena, ExprId, Tape, default_values};
use pdac_generated::compass::{PhaseMain, Robot};
use pdac_runtime::ReducedModel;
use proptest::prelude::*;

use crate::shipped::{at, check_full, check_phase, compile, d_against_quadrature};

const SPEC: &str = "robots/compass/compass.toml";

static COMPASS: LazyLock<Compiled> = LazyLock::new(|| compile(SPEC));

fn sym(a: &mut Arena, name: &str) -> ExprId {
    let s = a
        .find_symbol(name)
        .unwrap_or_else(|| panic!("no symbol {name}"));
    a.sym(s)
}

/// M, G and D(θ) − D(0) of the closed form, in the model's symbols.
fn closed_form(a: &mut Arena) -> [ExprId; 3] {
    let [theta, beta] = ["theta", "beta"].map(|n| sym(a, n));
    let [m_st, a_st, m_sw, cz_sw] = [
        "m_stance_leg",
        "cz_stance_leg",
        "m_swing_leg",
        "cz_swing_leg",
    ]
    .map(|n| sym(a, n));
    let [l, m_h, l_h, g] = ["z_hip", "m_hip", "z_hip_mass", "g"].map(|n| sym(a, n));
    let b = a.neg(cz_sw);
    let sq = |a: &mut Arena, x| a.pow(x, 2);
    let (a2, l2, lh2, b2) = (sq(a, a_st), sq(a, l), sq(a, l_h), sq(a, b));
    let t = [a.mul(m_st, a2), a.mul(m_h, lh2), a.mul(m_sw, l2), {
        let x = a.mul(m_sw, b2);
        a.neg(x)
    }];
    let m = a.sum(&t);
    let t = [a.mul(m_st, a_st), a.mul(m_h, l_h), a.mul(m_sw, l)];
    let k1 = a.sum(&t);
    let k2 = a.mul(m_sw, b);
    let tm = a.sub(theta, beta);
    let tp = a.add(theta, beta);
    let (s_m, s_p) = (a.sin(tm), a.sin(tp));
    let parts = [a.mul(k1, s_m), a.mul(k2, s_p)];
    let inner = a.sum(&parts);
    let gg = a.mul(g, inner);
    let cb = a.cos(beta);
    let (c_m, c_p) = (a.cos(tm), a.cos(tp));
    let dm = a.sub(cb, c_m);
    let dp = a.sub(cb, c_p);
    let parts = [a.mul(k1, dm), a.mul(k2, dp)];
    let inner = a.sum(&parts);
    let d = a.product(&[m, g, inner]);
    [m, gg, d]
}

#[test]
fn reduced_model_is_the_closed_form_symbolically() {
    let c = &*COMPASS;
    let ph = c.phase("main").unwrap();
    let mut a = c.arena().clone();
    let [m, g, d] = closed_form(&mut a);
    assert!(a.trig_equal(ph.reduced.m, m, 1e-14).unwrap(), "M");
    assert!(a.trig_equal(ph.reduced.g, g, 1e-14).unwrap(), "G");
    let dn = ph.d_normalized.expect("D is exact");
    assert!(a.trig_equal(dn, d, 1e-14).unwrap(), "D");
}

#[test]
fn reduced_model_numbers() {
    // a = b = 0.5 m, l = l_H = 1 m, m = 5 kg, m_H = 10 kg, β = 0: M = 15 kg m²,
    // G = g (2.5 + 10 + 5 + 2.5) sin θ = 196.2 sin θ.
    let ph = PhaseMain::default();
    for i in 0..=20 {
        let t = at(PhaseMain::RANGE, i as f64 / 20.0);
        assert!((ph.m(t) - 15.0).abs() < 1e-13, "{}", ph.m(t));
        assert!((ph.g(t) - 196.2 * t.sin()).abs() < 1e-12, "{}", ph.g(t));
        assert!((ph.d(t) - 15.0 * 196.2 * (1.0 - t.cos())).abs() < 1e-10);
    }
    // On a slope the two legs' terms turn apart.
    let mut slope = PhaseMain::default();
    slope.params.beta = 0.05;
    let t = 0.2f64;
    let want = 9.81 * (17.5 * (t - 0.05).sin() + 2.5 * (t + 0.05).sin());
    assert!((slope.g(t) - want).abs() < 1e-12);
}

/// The relabelling maps the interlock at θ to the interlock at −θ (level ground): the legs'
/// roles swap and the configuration is the mirror image.
#[test]
fn relabelling_mirrors_the_step() {
    let c = &*COMPASS;
    let a = c.arena();
    let tape = Tape::new(a, &c.relabel);
    let ph = PhaseMain::default();
    for &t in &[-0.3, -0.1, 0.0, 0.17, 0.3] {
        let mut values = default_values(a);
        for (s, v) in c.dynamics.q.iter().zip(ph.q(t)) {
            values[s.index()] = Some(v);
        }
        let after = tape.eval(&values).unwrap();
        let want = ph.q(-t);
        for k in 0..2 {
            assert!(
                (after[k] - want[k]).abs() < 1e-15,
                "{t}: {after:?} vs {want:?}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn emitted_full_model_matches_the_expressions(
        q in prop::array::uniform2(-1.5f64..1.5),
        qd in prop::array::uniform2(-3.0f64..3.0),
    ) {
        check_full(&COMPASS, &Robot::default(), &q, &qd)?;
    }

    #[test]
    fn emitted_reduced_model_matches(s in 0.0f64..1.0) {
        check_phase(&COMPASS, "main", &PhaseMain::default(), at(PhaseMain::RANGE, s))?;
    }
}

#[test]
fn emitted_d_is_the_integral_of_m_g() {
    let thetas: Vec<f64> = (0..=12)
        .map(|i| at(PhaseMain::RANGE, i as f64 / 12.0))
        .collect();
    let err = d_against_quadrature(&PhaseMain::default(), 0.0, &thetas);
    assert!(err < 1e-11, "{err:e}");
}

#[test]
fn compass_report() {
    insta::assert_snapshot!(pdac_codegen::report::report(&COMPASS));
}
