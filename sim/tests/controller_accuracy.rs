//! The per-impact controller as the walks run it now (the precomputed reduced models, the
//! secant-started step search, D + C from the closed form where it is large) against the
//! controller as it was (`benches/before/`, commit 58017d2: the plain models, the grid-walk
//! step search, D + C always as an integral of M·G, adaptive quadrature at 10⁻¹³), over ranges
//! of inputs: the periods (Eq. 49, the lateral phase times of Eqs. 70 and 76) agree to 10⁻¹⁰
//! relative, the stabilising step (Eqs. 47-48) to 10⁻¹² rad and the lateral opening (Eq. 77)
//! to 10⁻¹⁰ rad (exact; the linear one, a finite difference, to 10⁻⁷ of itself).

#[path = "../benches/before/mod.rs"]
mod before;

use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Gorilla2;
use pdac_runtime::ReducedModel;
use pdac_runtime::coupling::{CouplingOptions, PreContact, foot_width_adjustment};
use pdac_runtime::lateral::{Contact, Gain, Options, Step, phase_time, solve_dl};
use pdac_runtime::sagittal::{self, StepChoice};
use pdac_sim::plant::lateral::{lateral_models, lateral_planners};
use pdac_sim::robot::Walker;
use proptest::prelude::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    /// Eq. (49) on [a, b] for C from 10⁻⁶ above the separatrix to 30 above it, symmetric steps
    /// and others, with the separatrix inside the step or at an end.
    #[test]
    fn period_agrees_with_the_adaptive_integral(
        th in 0.01f64..0.34,
        shift in -0.3f64..0.3,
        symmetric in any::<bool>(),
        log_gap in -6.0f64..1.5,
    ) {
        let robot = Gorilla2::default();
        let (plain, planner) = (robot.phase(), robot.planner());
        let (a, b) = if symmetric {
            (-th, th)
        } else {
            let a = (shift - 0.5 * th).max(-0.35);
            (a, (a + th).min(0.35))
        };
        let (_, c_min) = sagittal::separatrix(&plain, a, b);
        let gap = 10f64.powf(log_gap);
        let c = c_min + gap;
        let old = before::sagittal::period(&plain, c, a, b);
        let new = sagittal::period(&planner, c, a, b);
        let new_plain = sagittal::period(&plain, c, a, b);
        match old {
            Ok(t) => {
                let (n, np) = (new.unwrap(), new_plain.unwrap());
                // C_min = −D(θ*) is known to D's rounding only, ~10⁻¹³ for the plain model (its
                // closed form has large terms; the precomputed one's is smaller): the old code
                // took the least of its noisy samples, the new one D at the root of G. That
                // moves a period close to the separatrix by ~10⁻¹³/(C − C_min) (T diverges
                // like ln(C − C_min) there); away from it (C − C_min ≥ 10⁻³) the bound is
                // 10⁻¹⁰ + 10⁻¹⁰.
                let tol = 1e-10 + 1e-13 / gap;
                prop_assert!(rel(np, t) < tol, "plain {c} [{a}, {b}]: {np} against {t}");
                prop_assert!(rel(n, t) < tol, "{c} [{a}, {b}]: {n} against {t}");
                if gap >= 0.1 {
                    prop_assert!(rel(np, t) < 1e-10 && rel(n, t) < 1e-10, "{c}: {n}, {np} against {t}");
                }
            }
            Err(_) => prop_assert!(new.is_err() && new_plain.is_err()),
        }
    }

    /// Eqs. (47)-(48): the step chosen for constants around the walk's, from the shortest step
    /// to beyond the nominal one.
    #[test]
    fn stabilising_step_agrees_with_the_grid_search(
        c_actual in 0.2f64..3.5,
        c_desired in 0.5f64..2.5,
        theta_min in 0.002f64..0.03,
        nominal in 0.0f64..0.32,
    ) {
        let robot = Gorilla2::default();
        let (plain, planner) = (robot.phase(), robot.planner());
        let gain = |t: f64| robot.impact(t).paper_gain;
        let old = before::sagittal::stabilising_step(&plain, gain, c_actual, c_desired, theta_min, nominal);
        let new = sagittal::stabilising_step(&planner, gain, c_actual, c_desired, theta_min, nominal);
        match (old, new) {
            (Ok(before::sagittal::StepChoice::Exact(t0)), Ok(StepChoice::Exact(t1))) => {
                prop_assert!((t0 - t1).abs() < 1e-12, "{t1} against {t0}");
            }
            (Ok(before::sagittal::StepChoice::Clamped { theta: t0, .. }), Ok(StepChoice::Clamped { theta: t1, .. })) => {
                prop_assert!((t0 - t1).abs() < 1e-12, "clamped {t1} against {t0}");
            }
            (Err(_), Err(_)) => {}
            (o, n) => prop_assert!(false, "{o:?} against {n:?}"),
        }
    }

    /// The lateral phase times (Eqs. 70, 76) from a rest point (a turning point at the anchor)
    /// and with more energy than that, for rocking amplitudes 5 mrad to 0.09 rad.
    #[test]
    fn lateral_phase_times_agree_with_the_adaptive_integral(
        phi0 in 0.005f64..0.09,
        extra in prop_oneof![Just(0.0), 1e-6f64..1.0],
    ) {
        let params = Lateral::default();
        let o = options();
        let s = Step { phi0, phi1: 0.0, phi2: 0.0, phi3: -phi0, dl: 0.0 };
        let Ok(s) = solve_dl(&|s: &Step| lateral_models(&params, s), &s, &o) else {
            return Ok(());
        };
        let (a, b) = lateral_models(&params, &s);
        let (ap, bp) = lateral_planners(&params, &s);
        let (ca, cb) = (-a.d(s.phi0) + extra, -b.d(s.phi3) + extra);
        let old_a = before::lateral::phase_time(&a, ca, s.phi0, s.phi1).unwrap();
        let old_b = before::lateral::phase_time(&b, cb, s.phi2, s.phi3).unwrap();
        let new_a = phase_time(&ap, -ap.d(s.phi0) + extra, s.phi0, s.phi1).unwrap();
        let new_b = phase_time(&bp, -bp.d(s.phi3) + extra, s.phi2, s.phi3).unwrap();
        prop_assert!(rel(new_a, old_a) < 1e-10, "A {phi0} {extra}: {new_a} against {old_a}");
        prop_assert!(rel(new_b, old_b) < 1e-10, "B {phi0} {extra}: {new_b} against {old_b}");
        let plain_a = phase_time(&a, ca, s.phi0, s.phi1).unwrap();
        prop_assert!(rel(plain_a, old_a) < 1e-10, "A plain {phi0} {extra}: {plain_a} against {old_a}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// Eq. (77) exactly and linearised, at contacts around the periodic gait's, for sagittal
    /// periods from 0.6 s to 0.8 s.
    #[test]
    fn lateral_opening_agrees(
        dphi in -0.01f64..0.01,
        dphi_dot in -0.05f64..0.05,
        t_s in 0.6f64..0.8,
        exact in any::<bool>(),
    ) {
        let params = Lateral::default();
        let o = coupling_options();
        let pre = PreContact {
            phi1: 0.1355466 + dphi,
            phi1_dot: 0.4648847 + dphi_dot,
            l_a: 0.6001465,
            a1: 0.0020532,
        };
        let new = foot_width_adjustment(&|s: &Step| lateral_planners(&params, s), &pre, t_s, &o, exact);
        let (old_o, old_pre) = old_coupling(&o, &pre);
        let make_old = |s: &before::lateral::Step| {
            lateral_models(&params, &Step { phi0: s.phi0, phi1: s.phi1, phi2: s.phi2, phi3: s.phi3, dl: s.dl })
        };
        let old = before::coupling::foot_width_adjustment(&make_old, &old_pre, t_s, &old_o, exact);
        // The linear ε divides Eq. (76)'s left side's difference over ±10⁻⁵ rad by 2·10⁻⁵:
        // its ~10⁻¹³ rounding (of the quadrature, of the models) becomes ~10⁻⁸ of ε, and the
        // period at that ε moves by T′ δε.
        let (tol_eps, tol_t) = if exact {
            (1e-10, 1e-10)
        } else {
            (1e-7 * b_eps_scale(&new), 1e-6)
        };
        match (old, new) {
            (Ok(a), Ok(b)) => {
                prop_assert!((a.eps - b.eps).abs() < tol_eps, "{} against {}", b.eps, a.eps);
                prop_assert!(rel(b.period, a.period) < tol_t, "{} against {}", b.period, a.period);
                prop_assert!(rel(b.phase_b.t_b, a.phase_b.t_b) < tol_t);
            }
            (Err(_), Err(_)) => {}
            (a, b) => prop_assert!(false, "{a:?} against {b:?}"),
        }
    }
}

/// |ε| (at least 1 mrad) of an adjustment, for a relative tolerance.
fn b_eps_scale(
    r: &Result<pdac_runtime::coupling::Adjustment, pdac_runtime::coupling::CouplingError>,
) -> f64 {
    r.as_ref().map_or(1e-3, |a| a.eps.abs().max(1e-3))
}

fn options() -> Options {
    Options {
        gain: Gain::Paper,
        contact: Contact::FootWidth {
            l0: 0.6,
            width: 0.16,
        },
        dl_scale: 0.15,
        dl_step: 1e-6,
    }
}

fn coupling_options() -> CouplingOptions {
    CouplingOptions {
        lateral: options(),
        l0: 0.6,
        width: 0.16,
        phi0_d: 0.0641812,
        exact_dl: true,
        eps_max: 0.2,
    }
}

/// The same options and contact in the old module's types.
fn old_coupling(
    o: &CouplingOptions,
    pre: &PreContact,
) -> (
    before::coupling::CouplingOptions,
    before::coupling::PreContact,
) {
    use before::lateral as l;
    let lateral = l::Options {
        gain: l::Gain::Paper,
        contact: l::Contact::FootWidth {
            l0: 0.6,
            width: 0.16,
        },
        dl_scale: o.lateral.dl_scale,
        dl_step: o.lateral.dl_step,
    };
    (
        before::coupling::CouplingOptions {
            lateral,
            l0: o.l0,
            width: o.width,
            phi0_d: o.phi0_d,
            exact_dl: o.exact_dl,
            eps_max: o.eps_max,
        },
        before::coupling::PreContact {
            phi1: pre.phi1,
            phi1_dot: pre.phi1_dot,
            l_a: pre.l_a,
            a1: pre.a1,
        },
    )
}
