//! The reference robot's lateral model, the Collision Inverted Pendulum Model
//! (`robots/gorilla2/lateral.toml`, paper Sec. 3.2): the reduced model of each phase against the
//! paper's M = m f(φ)² + J (Eq. 58) and G = m g f(φ) sin φ (Eq. 59), with f_A, f_B of Eqs. (50)-(51)
//! and their coefficients of Eqs. (52)-(56) built here from the runtime parameters, symbolically
//! (equal trigonometric normal forms) and numerically; D′ = M·G exactly; the interlock's end
//! conditions; the emitted module against the compiler's evaluation.
//!
//! Names: m_body = m, Ixx_body = J (the body's inertia about the axis of φ), q_phi = φ, q_l = l.

use std::sync::LazyLock;

use pdac_codegen::compile::Compiled;
use pdac_codegen::integrate::Antiderivative;
use pdac_codegen::sym::{Arena, ExprId, Tape, default_values};
use pdac_generated::gorilla2_lateral::{PhaseA, PhaseB, Robot};
use pdac_runtime::ReducedModel;
use proptest::prelude::*;

use crate::shipped::{at, check_full, check_phase, compile, d_against_quadrature};

const SPEC: &str = "robots/gorilla2/lateral.toml";

static LATERAL: LazyLock<Compiled> = LazyLock::new(|| compile(SPEC));

fn sym(a: &mut Arena, name: &str) -> ExprId {
    let s = a
        .find_symbol(name)
        .unwrap_or_else(|| panic!("no symbol {name}"));
    a.sym(s)
}

/// f_A(φ) = a₁φ + b₁ and f_B(φ) = a₂φ² + b₂φ + c₂ with Eqs. (52)-(56), from the parameters.
fn paper_interlock(a: &mut Arena) -> [ExprId; 2] {
    let [phi, p0, p1, p2, p3, l0, dl] =
        ["phi", "phi0", "phi1", "phi2", "phi3", "l0", "dl"].map(|n| sym(a, n));
    let d10 = a.sub(p1, p0);
    let d32 = a.sub(p3, p2);
    let d32s = a.pow(d32, 2);
    // Eqs. (52)-(53).
    let a1 = a.div(dl, d10);
    let r = a.div(p0, d10);
    let rdl = a.mul(r, dl);
    let b1 = a.sub(l0, rdl);
    // Eqs. (54)-(56).
    let a2 = a.div(dl, d32s);
    let m2 = a.scale(-2.0, p2);
    let m2dl = a.mul(m2, dl);
    let b2 = a.div(m2dl, d32s);
    let p3s = a.pow(p3, 2);
    let p23 = a.product(&[p2, p3]);
    let two_p23 = a.scale(2.0, p23);
    let num = a.sub(p3s, two_p23);
    let frac = a.div(num, d32s);
    let fdl = a.mul(frac, dl);
    let c2 = a.sub(l0, fdl);
    let a1phi = a.mul(a1, phi);
    let f_a = a.add(a1phi, b1);
    let phis = a.pow(phi, 2);
    let t2 = a.mul(a2, phis);
    let t1 = a.mul(b2, phi);
    let f_b = a.sum(&[t2, t1, c2]);
    [f_a, f_b]
}

/// Eqs. (58)-(59) for the interlock `f`.
fn paper_m_g(a: &mut Arena, f: ExprId) -> (ExprId, ExprId) {
    let [phi, m, j, g] = ["phi", "m_body", "Ixx_body", "g"].map(|n| sym(a, n));
    let f2 = a.pow(f, 2);
    let mf2 = a.mul(m, f2);
    let mm = a.add(mf2, j);
    let s = a.sin(phi);
    let gg = a.product(&[m, g, f, s]);
    (mm, gg)
}

#[test]
fn reduced_model_is_eqs_58_59_symbolically() {
    let c = &*LATERAL;
    let mut a = c.arena().clone();
    let phi = c.theta;
    let fs = paper_interlock(&mut a);
    for (name, f) in ["A", "B"].into_iter().zip(fs) {
        let r = &c.phase(name).unwrap().reduced;
        assert_eq!(r.q[0], a.sym(phi), "phase {name}: phi = theta");
        assert!(
            a.trig_equal(r.q[1], f, 1e-14).unwrap(),
            "phase {name}: l = f_{name}(phi)"
        );
        let (m, g) = paper_m_g(&mut a, f);
        assert!(
            a.trig_equal(r.m, m, 1e-12).unwrap(),
            "phase {name}: M = m f^2 + J (Eq. 58)"
        );
        assert!(
            a.trig_equal(r.g, g, 1e-12).unwrap(),
            "phase {name}: G = m g f sin(phi) (Eq. 59)"
        );
        // D is exact, and D' = M G (Eqs. 9-11) in the normal form.
        let Antiderivative::Exact(d) = r.d else {
            panic!("phase {name}: D should be exact (a polynomial times sin)")
        };
        let dd = a.diff(d, phi);
        let mg = a.mul(m, g);
        assert!(
            a.trig_equal(dd, mg, 1e-12).unwrap(),
            "phase {name}: D' = M G"
        );
        let dn = c
            .phase(name)
            .unwrap()
            .d_normalized
            .expect("exact D is normalised");
        let ddn = a.diff(dn, phi);
        assert!(
            a.trig_equal(ddn, mg, 1e-12).unwrap(),
            "phase {name}: normalised D' = M G"
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Eqs. (58)-(59) numerically at random φ of each phase, with the paper's f evaluated here.
    #[test]
    fn reduced_model_is_eqs_58_59_numerically(s in 0.0f64..1.0) {
        let c = &*LATERAL;
        let mut a = c.arena().clone();
        let fs = paper_interlock(&mut a);
        let (m, j, g) = (22.0, 0.6, 9.81);
        for (name, f) in ["A", "B"].into_iter().zip(fs) {
            let range = c.phase(name).unwrap().reduced.range;
            let phi = at(range, s);
            let tape = Tape::new(&a, &[f]);
            let mut values = default_values(&a);
            values[c.theta.index()] = Some(phi);
            let l = tape.eval(&values).unwrap()[0];
            let p = &c.eval_phase(name, &[phi]).unwrap()[0];
            let want_m = m * l * l + j;
            let want_g = m * g * l * phi.sin();
            prop_assert!((p.m - want_m).abs() < 1e-12 * want_m, "{name}: M {} vs {want_m}", p.m);
            prop_assert!((p.g - want_g).abs() < 1e-12 * want_g.abs().max(1.0), "{name}: G {} vs {want_g}", p.g);
            prop_assert!((p.q[1] - l).abs() < 1e-14);
        }
    }

    #[test]
    fn emitted_full_model_matches_the_expressions(
        phi in -1.0f64..1.0,
        l in 0.3f64..0.9,
        qd in prop::array::uniform2(-3.0f64..3.0),
    ) {
        check_full(&LATERAL, &Robot::default(), &[phi, l], &qd)?;
    }

    #[test]
    fn emitted_reduced_model_matches(s in 0.0f64..1.0) {
        let c = &*LATERAL;
        check_phase(c, "A", &PhaseA::default(), at(PhaseA::RANGE, s))?;
        check_phase(c, "B", &PhaseB::default(), at(PhaseB::RANGE, s))?;
    }
}

/// The conditions that define f_A and f_B (after Eq. 56), at the parameters' defaults:
/// f_A(φ₀) = l₀, f_A(φ₁) = l₀ + Δl, f_B(φ₂) = l₀ − Δl, f_B′(φ₂) = 0, f_B(φ₃) = l₀; l increases
/// on both phases; the ranges are [φ₀, φ₁] and [φ₂, φ₃].
#[test]
fn interlock_meets_the_papers_conditions() {
    let robot = Robot::default();
    let p = robot.params;
    let (a, b) = (robot.phase_a(), robot.phase_b());
    assert_eq!(PhaseA::RANGE, (p.phi0, p.phi1));
    assert_eq!(PhaseB::RANGE, (p.phi2, p.phi3));
    let eps = 1e-15;
    assert!((a.q(p.phi0)[1] - p.l0).abs() < eps);
    assert!((a.q(p.phi1)[1] - (p.l0 + p.dl)).abs() < eps);
    assert!((b.q(p.phi2)[1] - (p.l0 - p.dl)).abs() < eps);
    assert!(b.dq_dtheta(p.phi2)[1].abs() < 1e-14);
    assert!((b.q(p.phi3)[1] - p.l0).abs() < eps);
    for i in 1..=100 {
        let s = i as f64 / 100.0;
        assert!(a.dq_dtheta(at(PhaseA::RANGE, s))[1] > 0.0);
        assert!(b.dq_dtheta(at(PhaseB::RANGE, s))[1] > 0.0);
        assert_eq!(a.dq_dtheta(at(PhaseA::RANGE, s))[0], 1.0);
    }
    // a₁ = Δl/(φ₁ − φ₀) (Eq. 52).
    assert!((a.dq_dtheta(0.1)[1] - p.dl / (p.phi1 - p.phi0)).abs() < 1e-15);
    // At foot contact the centre of mass is where both feet see it (the defaults' choice, to
    // the 4 decimals of φ₁ and φ₂): (l₀ + Δl) sin φ₁ − (l₀ − Δl) sin φ₂ = 0.16 m, equal heights.
    let (la, lb) = (p.l0 + p.dl, p.l0 - p.dl);
    assert!((la * p.phi1.sin() - lb * p.phi2.sin() - 0.16).abs() < 1e-4);
    assert!((la * p.phi1.cos() - lb * p.phi2.cos()).abs() < 1e-4);
    // D vanishes at the start of each phase (neither range holds 0).
    assert_eq!(a.d(p.phi0), 0.0);
    assert!(b.d(p.phi2).abs() < 1e-12);
}

/// The emitted d − d(φ₀) against Gauss–Legendre quadrature of the emitted m·g.
#[test]
fn emitted_d_is_the_integral_of_m_g() {
    let thetas = |r: (f64, f64)| (0..=10).map(|i| at(r, i as f64 / 10.0)).collect::<Vec<_>>();
    let (a, b) = (PhaseA::default(), PhaseB::default());
    let err_a = d_against_quadrature(&a, PhaseA::RANGE.0, &thetas(PhaseA::RANGE));
    let err_b = d_against_quadrature(&b, PhaseB::RANGE.0, &thetas(PhaseB::RANGE));
    assert!(err_a < 1e-11, "{err_a:e}");
    assert!(err_b < 1e-11, "{err_b:e}");
}

/// The coefficients of Eqs. (52)-(56) hold negative powers of sums of parameters; the normal
/// form must see (φ₁ − φ₀)⁻² and ((φ₁ − φ₀)⁻¹)² as the same (it once made each negative power of
/// a sum its own atom, and `trig_equal` refused M = m f² + J).
#[test]
fn negative_powers_of_sums_have_one_normal_form() {
    let mut a = Arena::new();
    let [x, y] = ["x", "y"].map(|n| a.param(n, 1.0));
    let s = a.sub(y, x);
    let inv = a.pow(s, -1);
    let inv_sq = a.pow(inv, 2);
    let direct = a.pow(s, -2);
    let prod = a.product(&[inv, inv]);
    let t = a.var("t");
    let lhs = a.product(&[inv_sq, t]);
    let rhs = a.product(&[direct, t]);
    assert!(a.trig_equal(lhs, rhs, 0.0).unwrap());
    assert!(a.trig_equal(prod, direct, 0.0).unwrap());
    // (s⁻¹ + t)² = s⁻² + 2 t s⁻¹ + t², expanded.
    let q = a.add(inv, t);
    let q2 = a.pow(q, 2);
    let t2 = a.pow(t, 2);
    let two_t = a.scale(2.0, t);
    let expanded = [direct, a.mul(two_t, inv), t2];
    let expanded = a.sum(&expanded);
    assert!(a.trig_equal(q2, expanded, 0.0).unwrap());
}

#[test]
fn gorilla2_lateral_report() {
    insta::assert_snapshot!(pdac_codegen::report::report(&LATERAL));
}
