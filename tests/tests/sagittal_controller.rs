//! The sagittal PDAC controller (`pdac_runtime::sagittal`, paper Eqs. 13-16, 33-49) on the
//! reference robot: the period quadrature against closed forms and a brute-force integration,
//! the gait design that reproduces the reference trunk lean γ (Eqs. 44-46), and the step-length
//! stabilisation (Eqs. 47-48).

use pdac_generated::gorilla2_sagittal::{Params, PhaseMain};
use pdac_runtime::ReducedModel;
use pdac_runtime::quadrature::{adaptive_gauss_legendre, integrate_endpoint_singular};
use pdac_runtime::sagittal::{
    self, Clamp, GaitDesign, SagittalError, StepChoice, TaylorModel, constant_after_impact,
    constant_for_period, period, periodic_constant, periodicity_residual, separatrix,
    stabilising_step, step_angle, taylor_constant_for_period, taylor_period,
};

const T_D: f64 = 0.7;
const LAMBDA: f64 = 0.15;
const L1: f64 = 0.5;

fn phase(gamma: f64) -> PhaseMain {
    PhaseMain {
        params: Params {
            pitch_hip_trunk: gamma,
            ..Params::default()
        },
    }
}

/// The paper's H_s (Eq. 38) at θ⁻ = θ̂.
fn model_for(gamma: f64, theta_hat: f64) -> (PhaseMain, f64) {
    let m = phase(gamma);
    let h = m.impact(theta_hat).1;
    (m, h)
}

fn design() -> GaitDesign {
    sagittal::design_gait(model_for, T_D, LAMBDA, L1, 0.0, 0.05).expect("a periodic gait")
}

#[test]
fn quadrature_closed_forms() {
    // ∫₋₁¹ dx/√(1 − x²) = π: inverse-square-root singularities at both ends.
    let v = integrate_endpoint_singular(|x| Some(1.0 / (1.0 - x * x).sqrt()), -1.0, 1.0, 1e-14)
        .unwrap();
    assert!((v - std::f64::consts::PI).abs() < 1e-10, "{v}");
    // ∫₀¹ dx/√x = 2 (one end), ∫₀¹ dx/√(x(1−x)(2−x)) (both ends, not a constant after the map).
    let v = integrate_endpoint_singular(|x| Some(1.0 / x.sqrt()), 0.0, 1.0, 1e-14).unwrap();
    assert!((v - 2.0).abs() < 1e-10, "{v}");
    // Pendulum-like: the harmonic turning points of D = −½kθ² + C with C = ½kA², M = m:
    // T = ∫ m/√(k(A² − θ²)) = π m/√k.
    let (m, k, amp) = (2.0, 3.0, 0.4);
    let c = 0.5 * k * amp * amp;
    let v = integrate_endpoint_singular(
        |t| {
            let e = 2.0 * (c - 0.5 * k * t * t);
            (e > 0.0).then(|| m / e.sqrt())
        },
        -amp,
        amp,
        1e-14,
    )
    .unwrap();
    let want = std::f64::consts::PI * m / k.sqrt();
    assert!((v - want).abs() < 1e-10 * want, "{v} {want}");
    // Near a separatrix: ∫₋₁¹ dx/√(x² + ε) = 2 asinh(1/√ε), a peak of width √ε inside.
    let eps: f64 = 1e-10;
    let f = |x: f64| Some(1.0 / (x * x + eps).sqrt());
    let v = adaptive_gauss_legendre(f, -1.0, 0.0, 1e-14).unwrap()
        + adaptive_gauss_legendre(f, 0.0, 1.0, 1e-14).unwrap();
    let want = 2.0 * (1.0 / eps.sqrt()).asinh();
    assert!((v - want).abs() < 1e-10 * want, "{v} {want}");
    // Undefined integrand: an error, not NaN.
    assert!(
        integrate_endpoint_singular(|x: f64| (x < 0.5).then_some(1.0), 0.0, 1.0, 1e-12).is_err()
    );
}

/// Composite Simpson on a fine grid, for an integrand without singularities.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for i in 1..n {
        s += f(a + h * i as f64) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

#[test]
fn period_against_brute_force() {
    let m = phase(0.013181);
    let th = step_angle(LAMBDA, L1).unwrap();
    let (ts, c_min) = separatrix(&m, -th, th);
    // Well above the separatrix, 1/F is smooth: Simpson on 200 000 panels.
    for c in [c_min + 0.5, c_min + 2.0, c_min + 10.0] {
        let t = period(&m, c, -th, th).unwrap();
        let want = simpson(|x| 1.0 / m.f(x, c).unwrap(), -th, th, 200_000);
        println!(
            "C − C_min = {:.2}: T = {t:.15}, Simpson {want:.15}",
            c - c_min
        );
        assert!((t - want).abs() < 1e-11, "{t} {want}");
    }
    // Below the separatrix: a typed error; on it: infinite.
    assert!(matches!(
        period(&m, c_min - 0.1, -th, th),
        Err(SagittalError::Unreachable { .. })
    ));
    assert!(matches!(
        period(&m, c_min, -th, th),
        Err(SagittalError::Separatrix { .. })
    ));
    assert!(ts > -th && ts < th, "{ts}");
    // Near it, T grows like a logarithm and stays finite.
    let t1 = period(&m, c_min + 1e-6, -th, th).unwrap();
    let t2 = period(&m, c_min + 1e-8, -th, th).unwrap();
    println!("T(C_min + 1e-6) = {t1}, T(C_min + 1e-8) = {t2}");
    assert!(t2 > t1 && t1 > 0.7);
    // A turning point at an end: start the step at rest at θ = 0.1 and go forward.
    let c0 = -m.d(0.1);
    let tp = period(&m, c0, 0.1, 0.3).unwrap();
    // Reference: θ = 0.1 + s², dθ = 2s ds makes the integrand smooth; Simpson in s, with the
    // limit 2M/√(2MG) at s = 0.
    let lim = 2.0 * m.m(0.1) / (2.0 * m.m(0.1) * m.g(0.1)).sqrt();
    let smooth = |s: f64| {
        if s == 0.0 {
            lim
        } else {
            let t = 0.1 + s * s;
            2.0 * s * m.m(t) / (2.0 * (m.d(t) + c0)).max(0.0).sqrt()
        }
    };
    // (Coarse on purpose: D's rounding near the turning point is amplified by 1/√(D + C), and
    // more nodes near s = 0 see more of it.)
    let want = simpson(smooth, 0.0, 0.2f64.sqrt(), 4_000);
    println!("turning point at θ = 0.1: T = {tp:.12}, Simpson in s {want:.12}");
    assert!((tp - want).abs() < 1e-10, "{tp} {want}");
}

#[test]
fn design_reproduces_the_reference_lean() {
    let g = design();
    let m = phase(g.gamma);
    let t = period(&m, g.c, -g.theta_hat, g.theta_hat).unwrap();
    let (_, c_min) = separatrix(&m, -g.theta_hat, g.theta_hat);
    println!(
        "γ = {:.9}, C^d = {:.12} (C_min = {c_min:.12}, C^d − C_min = {:.6}), θ̂ = {:.9}, H_s = {:.9}, T = {t:.15}",
        g.gamma,
        g.c,
        g.c - c_min,
        g.theta_hat,
        g.gain
    );
    assert!((g.gamma - 0.013181).abs() < 1e-5, "{}", g.gamma);
    assert!((t - T_D).abs() < 1e-9, "{t}");
    // Eq. (45): the constant after the impact is C^d again.
    let v = m.f(g.theta_hat, g.c).unwrap();
    let c_plus = constant_after_impact(&m, -g.theta_hat, g.gain, v).unwrap();
    assert!((c_plus - g.c).abs() < 1e-9, "{c_plus} {}", g.c);
    assert!(
        periodicity_residual(&m, g.theta_hat, g.gain, g.c)
            .unwrap()
            .abs()
            < 1e-9
    );
    // Eq. (45) alone gives the same constant in closed form.
    let cp = periodic_constant(&m, g.theta_hat, g.gain).unwrap();
    assert!((cp - g.c).abs() < 1e-8, "{cp} {}", g.c);

    // The exact gain instead of H_s gives another lean (printed for the record).
    let exact = sagittal::design_gait(
        |gm, th| {
            let m = phase(gm);
            let h = m.impact(th).2;
            (m, h)
        },
        T_D,
        LAMBDA,
        L1,
        0.0,
        0.05,
    );
    println!("with the exact gain: {exact:?}");

    // The paper's second-order approximation, at the same γ.
    let ct = taylor_constant_for_period(&m, -g.theta_hat, g.theta_hat, T_D).unwrap();
    let tay = TaylorModel::of(&m);
    let t_of_ct = period(&m, ct, -g.theta_hat, g.theta_hat).unwrap();
    let t_taylor_of_c = taylor_period(&tay, g.c, -g.theta_hat, g.theta_hat).unwrap();
    println!(
        "Taylor: C^d = {ct:.9} (exact {:.9}, Δ = {:.3e}, C_min Taylor {:.9}); exact T(C_Taylor) = {t_of_ct:.9} s; Taylor T(C_exact) = {t_taylor_of_c:.9} s",
        g.c,
        ct - g.c,
        tay.c_min()
    );
    assert!((ct - g.c).abs() < 0.05 * (g.c - c_min), "{ct} {}", g.c);
}

#[test]
fn constant_for_period_is_exact_and_monotone() {
    let m = phase(0.013181);
    let th = step_angle(LAMBDA, L1).unwrap();
    let mut last = f64::NEG_INFINITY;
    for t_d in [1.5, 1.0, 0.7, 0.5, 0.3] {
        let c = constant_for_period(&m, -th, th, t_d).unwrap();
        let t = period(&m, c, -th, th).unwrap();
        assert!((t - t_d).abs() < 1e-9, "{t_d}: {t}");
        assert!(
            c > last,
            "T decreasing in C: a shorter period needs a larger constant"
        );
        last = c;
    }
    // A period longer than the resolution of C near the separatrix allows: a typed error.
    assert!(matches!(
        constant_for_period(&m, -th, th, 100.0),
        Err(SagittalError::PeriodTooLong { .. })
    ));
    // θ* at an end (the step [0.1, 0.3] starts past the top): T(C_min) is finite, and a longer
    // period does not exist.
    let t_max = period(&m, -m.d(0.1), 0.1, 0.3).unwrap();
    assert!(matches!(
        constant_for_period(&m, 0.1, 0.3, t_max + 0.1),
        Err(SagittalError::PeriodTooLong { .. })
    ));
    let c = constant_for_period(&m, 0.1, 0.3, 0.5 * t_max).unwrap();
    assert!((period(&m, c, 0.1, 0.3).unwrap() - 0.5 * t_max).abs() < 1e-9);
}

#[test]
fn no_gait_below_the_threshold_lean() {
    // An independent computation found that at λ = 0.15 m a gait needs γ > 0.0107 rad — Eq. (45)'s constant is below the
    // separatrix for smaller leans (the robot would stop on top of the stance foot).
    let th = step_angle(LAMBDA, L1).unwrap();
    let margin = |gamma: f64| {
        let (m, h) = model_for(gamma, th);
        periodic_constant(&m, th, h).unwrap() - separatrix(&m, -th, th).1
    };
    let g0 = pdac_runtime::roots::brent(|g| Some(margin(g)), 0.0, 0.05, 1e-12).unwrap();
    println!("threshold lean for λ = 0.15 m: γ = {g0:.6}");
    assert!(margin(0.0105) < 0.0 && margin(0.0109) > 0.0);
    assert!((g0 - 0.0107).abs() < 1e-4, "{g0}");
}

#[test]
fn lean_of_ten_centiradians_needs_a_longer_step() {
    // The same computation found that with γ = 0.10 the 0.7 s gait would need a 0.30 m step.
    let residual = |lambda: f64| {
        let th = step_angle(lambda, L1).unwrap();
        let (m, h) = model_for(0.10, th);
        let c = constant_for_period(&m, -th, th, T_D).ok()?;
        periodicity_residual(&m, th, h, c)
    };
    let lambda = pdac_runtime::roots::brent(residual, 0.15, 0.45, 1e-12).unwrap();
    println!("γ = 0.10: periodic at T = 0.7 s with λ = {lambda:.4} m");
    assert!((lambda - 0.30).abs() < 0.01, "{lambda}");
    assert!(residual(0.15).unwrap().abs() > 1e-3);
}

#[test]
fn stabiliser_keeps_the_designed_step_and_lengthens_with_energy() {
    let g = design();
    let m = phase(g.gamma);
    let gain = |t: f64| m.impact(t).1;
    let step = |ci: f64| stabilising_step(&m, gain, ci, g.c, 0.02, g.theta_hat).unwrap();
    let s0 = step(g.c);
    println!("ᵢC = C^d: {s0:?} (θ̂ = {})", g.theta_hat);
    assert!(matches!(s0, StepChoice::Exact(_)));
    assert!((s0.theta() - g.theta_hat).abs() < 1e-9, "{s0:?}");
    // More energy: a longer step, which loses more at the impact.
    let more = step(g.c + 0.2);
    let less = step(g.c - 0.2);
    println!("ᵢC = C^d ± 0.2: {more:?}, {less:?}");
    assert!(more.theta() > g.theta_hat && less.theta() < g.theta_hat);
    for (ci, s) in [(g.c + 0.2, more), (g.c - 0.2, less)] {
        // After the chosen step the constant is C^d.
        let t = s.theta();
        let c_after = constant_after_impact(&m, -t, gain(t), m.f(t, ci).unwrap()).unwrap();
        assert!((c_after - g.c).abs() < 1e-9, "{c_after}");
    }
    // Far too much energy: clamped at the longest step.
    let huge = step(g.c + 1e3);
    assert!(
        matches!(
            huge,
            StepChoice::Clamped {
                why: Clamp::TooMuchEnergy,
                ..
            }
        ),
        "{huge:?}"
    );
}

#[test]
fn desired_joint_velocities_on_and_off_the_interlock() {
    let m = phase(0.013181);
    let c = 2.0;
    let th = 0.05;
    let q = m.q(th);
    let k = [0.0, 10.0, 10.0];
    let v = sagittal::desired_joint_velocities(&m, c, 0, &q, th, &k).unwrap();
    let f = m.f(th, c).unwrap();
    // Eqs. (33)-(35) on the interlock: (F, 2F, F).
    for (vi, want) in v.iter().zip([f, 2.0 * f, f]) {
        assert!((vi - want).abs() < 1e-12, "{v:?}");
    }
    // Off it: the connection term pulls the joint back (Eq. 34).
    let mut q2 = q;
    q2[1] += 0.01;
    let v2 = sagittal::desired_joint_velocities(&m, c, 0, &q2, th, &k).unwrap();
    let want = 2.0 * m.f(q2[1] / 2.0, c).unwrap() + 10.0 * (2.0 * th - q2[1]);
    assert!((v2[1] - want).abs() < 1e-12, "{v2:?} {want}");
    // Below the separatrix: None.
    assert!(sagittal::desired_joint_velocities(&m, -m.d(th) - 1.0, 0, &q, th, &k).is_none());
}
