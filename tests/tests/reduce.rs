//! The reduced target dynamics of the reference robot's sagittal model with the paper's
//! interlock θ₁ = θ − β, θ₂ = 2θ, θ₃ = θ (Eqs. 21-23), against the paper's closed forms
//! M_s = E₁ + E₂ cos(γ − θ), G_s = E₃ + E₄ sin θ (Eqs. 24-27) and D_s (Eq. 29, whose printed
//! term sin(γθ)/2 is a misprint for θ·sin γ/2), and against numerical quadrature.

use std::collections::HashMap;

use pdac_codegen::dynamics::ParamMode;
use pdac_codegen::integrate::Antiderivative;
use pdac_codegen::reduce::{Interlock, ReduceError, Reduced, reduce};
use pdac_codegen::sym::{Arena, ExprId, Tape, default_values};
use proptest::prelude::*;

use crate::common::{derive, load, root};

fn sym(a: &mut Arena, name: &str) -> ExprId {
    let s = a
        .find_symbol(name)
        .unwrap_or_else(|| panic!("no symbol {name}"));
    a.sym(s)
}

struct Sagittal {
    arena: Arena,
    r: Reduced,
    /// E₁ … E₄ of Eqs. (25), (27).
    e: [ExprId; 4],
    theta: ExprId,
    gamma: ExprId,
}

fn sagittal(
    interlock: impl Fn(&mut Arena, ExprId, ExprId) -> Vec<ExprId>,
) -> Result<Sagittal, ReduceError> {
    sagittal_on(interlock, (-0.35, 0.35))
}

fn sagittal_on(
    interlock: impl Fn(&mut Arena, ExprId, ExprId) -> Vec<ExprId>,
    range: (f64, f64),
) -> Result<Sagittal, ReduceError> {
    let robot = load(&root().join("robots/gorilla2/sagittal.urdf"));
    let (mut arena, mut d) = derive(&robot, ParamMode::Symbolic);
    let all = d.outputs();
    let a = &mut arena;
    // The paper writes l₁ for both hip offsets.
    let zt = a.find_symbol("z_hip_trunk").unwrap();
    let l1 = sym(a, "z_hip_swing");
    let map = HashMap::from([(zt, l1)]);
    let renamed = a.subs_all(&all, &map);
    let n = 3;
    for i in 0..n {
        for j in 0..n {
            d.mass_matrix[i][j] = renamed[i * n + j];
        }
        d.gravity[i] = renamed[n * n + i];
    }
    let theta = a.var("theta");
    let beta = a.param("beta", 0.0);
    let q = interlock(a, theta, beta);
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
    )?;
    let [m1, a1, j1] = ["m_stance_leg", "cz_stance_leg", "Iyy_stance_leg"].map(|s| sym(a, s));
    let [m2, cz2, j2] = ["m_swing_leg", "cz_swing_leg", "Iyy_swing_leg"].map(|s| sym(a, s));
    let [m3, a3] = ["m_trunk", "cz_trunk"].map(|s| sym(a, s));
    let [gamma, g] = ["pitch_hip_trunk", "g"].map(|s| sym(a, s));
    let a2 = a.neg(cz2);
    let sq = |a: &mut Arena, x| a.pow(x, 2);
    let (a1s, l1s, a2s) = (sq(a, a1), sq(a, l1), sq(a, a2));
    let t = [
        a.neg(j2),
        a.product(&[m1, a1s]),
        a.product(&[m2, l1s]),
        a.product(&[m2, a2s]),
        a.product(&[m3, l1s]),
    ];
    let t = [j1, t[0], t[1], t[2], a.neg(t[3]), t[4]];
    let e1 = a.sum(&t);
    let e2 = a.product(&[m3, a3, l1]);
    let sg = a.sin(gamma);
    let e3 = a.product(&[m3, g, a3, sg]);
    let k = [a.mul(m1, a1), a.mul(m2, l1), a.mul(m2, a2), a.mul(m3, l1)];
    let ks = a.sum(&k);
    let e4 = a.mul(ks, g);
    Ok(Sagittal {
        arena,
        r,
        e: [e1, e2, e3, e4],
        theta,
        gamma,
    })
}

fn paper_interlock(a: &mut Arena, theta: ExprId, beta: ExprId) -> Vec<ExprId> {
    vec![a.sub(theta, beta), a.scale(2.0, theta), theta]
}

fn exact(r: &Reduced) -> ExprId {
    match r.d {
        Antiderivative::Exact(d) => d,
        Antiderivative::Chebyshev(_) => panic!("the paper's interlock has a closed-form D"),
    }
}

/// Eq. (29) without C_s, with its sin(γθ)/2 read as θ·sin γ/2 (`corrected`) or as printed.
fn eq29(s: &mut Sagittal, corrected: bool) -> ExprId {
    let a = &mut s.arena;
    let [e1, e2, e3, e4] = s.e;
    let (t, g) = (s.theta, s.gamma);
    let first = if corrected {
        let sg = a.sin(g);
        let half = a.num(0.5);
        a.product(&[half, t, sg])
    } else {
        let gt = a.mul(g, t);
        let s = a.sin(gt);
        a.scale(0.5, s)
    };
    let two_t = a.scale(2.0, t);
    let arg = a.sub(two_t, g);
    let c = a.cos(arg);
    let quarter = a.scale(0.25, c);
    let bracket = a.sub(first, quarter);
    let tm = a.sub(t, g);
    let s_tm = a.sin(tm);
    let ct = a.cos(t);
    let terms = [
        a.product(&[e2, e4, bracket]),
        a.product(&[e2, e3, s_tm]),
        {
            let x = a.product(&[e1, e4, ct]);
            a.neg(x)
        },
        a.product(&[e1, e3, t]),
    ];
    a.sum(&terms)
}

#[test]
fn reduced_m_and_g_are_eqs_24_to_27() {
    let mut s = sagittal(paper_interlock).unwrap();
    let a = &mut s.arena;
    // With β = 0, as the paper's Eqs. (24)-(27) assume.
    let beta = a.find_symbol("beta").unwrap();
    let zero = a.zero();
    let at0 = HashMap::from([(beta, zero)]);
    let (m, g) = (a.subs(s.r.m, &at0), a.subs(s.r.g, &at0));
    let [e1, e2, e3, e4] = s.e;
    let gmt = a.sub(s.gamma, s.theta);
    let c = a.cos(gmt);
    let e2c = a.mul(e2, c);
    let want_m = a.add(e1, e2c);
    let st = a.sin(s.theta);
    let e4s = a.mul(e4, st);
    let want_g = a.add(e3, e4s);
    assert!(
        a.trig_equal(m, want_m, 1e-14).unwrap(),
        "M_s = {}",
        a.to_text(m)
    );
    assert!(
        a.trig_equal(g, want_g, 1e-14).unwrap(),
        "G_s = {}",
        a.to_text(g)
    );
}

#[test]
fn d_is_eq_29_with_its_misprint_corrected() {
    let mut s = sagittal(paper_interlock).unwrap();
    let d = exact(&s.r);
    let corrected = eq29(&mut s, true);
    let printed = eq29(&mut s, false);
    let a = &mut s.arena;
    let beta = a.find_symbol("beta").unwrap();
    let zero = a.zero();
    let d0 = a.subs(d, &HashMap::from([(beta, zero)]));
    // Equal up to a constant: the difference does not depend on θ.
    let theta = a.find_symbol("theta").unwrap();
    let diff = a.sub(d0, corrected);
    let simplified = a.simplify_trig(diff, &Default::default()).unwrap();
    assert!(
        !a.free_symbols(&[simplified]).contains(&theta),
        "D − Eq.29 = {}",
        a.to_text(simplified)
    );
    // As printed, Eq. (29) is not an antiderivative of M·G.
    let diff = a.sub(d0, printed);
    let simplified = a.simplify_trig(diff, &Default::default()).unwrap();
    assert!(a.free_symbols(&[simplified]).contains(&theta));
}

fn eval_at(s: &Sagittal, es: &[ExprId], theta: f64, beta: f64) -> Vec<f64> {
    let a = &s.arena;
    let tape = Tape::new(a, es);
    let mut v = default_values(a);
    v[a.find_symbol("theta").unwrap().index()] = Some(theta);
    v[a.find_symbol("beta").unwrap().index()] = Some(beta);
    tape.eval(&v).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// D′(θ) = M(θ) G(θ) to 1e-10 (relative), by symbolic differentiation, and D(θ) − D(θ₀)
    /// against 64-point Gauss–Legendre quadrature of M·G.
    #[test]
    fn d_is_the_antiderivative_of_m_g(theta in -0.35f64..0.35, beta in -0.1f64..0.1) {
        let mut s = sagittal(paper_interlock).unwrap();
        let d = exact(&s.r);
        let ts = s.arena.find_symbol("theta").unwrap();
        let dd = s.arena.diff(d, ts);
        let v = eval_at(&s, &[dd, s.r.m, s.r.g, d], theta, beta);
        let mg = v[1] * v[2];
        prop_assert!((v[0] - mg).abs() <= 1e-10 * mg.abs().max(1.0), "D' {} vs MG {mg}", v[0]);
        let rule = crate::shipped::gauss_legendre(64);
        let (lo, hi) = (-0.2, theta);
        let mut integral = 0.0;
        for &(xi, wi) in &rule {
            let t = 0.5 * (hi - lo) * xi + 0.5 * (hi + lo);
            let r = eval_at(&s, &[s.r.m, s.r.g], t, beta);
            integral += 0.5 * (hi - lo) * wi * r[0] * r[1];
        }
        let d_lo = eval_at(&s, &[d], lo, beta)[0];
        prop_assert!((v[3] - d_lo - integral).abs() <= 1e-10 * integral.abs().max(1.0));
    }
}

#[test]
fn refusals_name_the_theta_where_they_fail() {
    // θ₁ = θ − 2θ² turns around at θ = 0.25: θ cannot be measured through the passive joint.
    let e = sagittal(|a, t, _| {
        let t2 = a.pow(t, 2);
        let bend = a.scale(-2.0, t2);
        vec![a.add(t, bend), a.scale(2.0, t), t]
    })
    .err()
    .expect("refused");
    match e {
        ReduceError::NotInvertible { joint, theta } => {
            assert_eq!(joint, "ankle");
            assert!((theta - 0.25).abs() < 1e-3, "{theta}");
        }
        other => panic!("{other}"),
    }
    // θ₂ = θ² turns around too, but it is an active joint: reduced, and marked.
    let s = sagittal(|a, t, b| vec![a.sub(t, b), a.pow(t, 2), t]).expect("reduced");
    assert_eq!(s.r.monotone, vec![true, false, true]);
    // θ₁ = 10θ leaves the ankle's ±π/2 limits.
    let e = sagittal(|a, t, b| vec![a.sub(t, b), a.scale(10.0, t), t])
        .err()
        .expect("refused");
    assert!(
        matches!(
            e,
            ReduceError::JointLimit { .. } | ReduceError::NonPositiveInertia { .. }
        ),
        "{e}"
    );
    let msg = sagittal(|a, t, _| vec![a.scale(10.0, t), t, t])
        .err()
        .expect("refused")
        .to_string();
    assert!(msg.contains("ankle") && msg.contains("θ ="), "{msg}");
}

#[test]
fn negative_inertia_is_refused() {
    // θ₂ = −40θ: M = M₁₁ − 40 M₁₂ + M₁₃ with M₁₂ = −J₂ − m₂a₂² + m₂a₂l₁ cos θ₂ > 0 near θ = 0.
    let e = sagittal_on(
        |a, t, b| vec![a.sub(t, b), a.scale(-40.0, t), t],
        (-0.05, 0.05),
    )
    .err()
    .expect("refused");
    match e {
        ReduceError::NonPositiveInertia { theta, value } => {
            assert!(value <= 0.0 && theta.abs() < 0.05)
        }
        other => panic!("{other}"),
    }
}
