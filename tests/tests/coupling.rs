//! The sagittal-lateral coupling (`pdac_runtime::coupling`, paper Eqs. 72-77) on the shipped
//! lateral model: the opening ε that gives phase B and the next phase A the sagittal period.
//! Oracles: the direct geometric construction of Fig. 8, Eq. (75) evaluated on the emitted
//! models, and phase B integrated in time by RK4 (not by the quadrature the solver uses).

use pdac_generated::gorilla2_lateral::{Params, PhaseB};
use pdac_runtime::ReducedModel;
use pdac_runtime::coupling::{
    CouplingOptions, PreContact, foot_width_adjustment, interval_time, open_swing_leg,
    phase_b_after,
};
use pdac_runtime::lateral::{Contact, Gain, Options, Step, amplitude_for_period, step};
use proptest::prelude::*;

const T_D: f64 = 0.7;
const FOOT_WIDTH: f64 = 0.16;

use crate::common::lateral_phases as make;

fn options() -> CouplingOptions {
    let p = Params::default();
    let lateral = Options {
        gain: Gain::Paper,
        contact: Contact::FootWidth {
            l0: p.l0,
            width: FOOT_WIDTH,
        },
        dl_scale: 0.15,
        dl_step: 1e-6,
    };
    let tmpl = Step {
        phi0: p.phi0,
        phi1: p.phi1,
        phi2: p.phi2,
        phi3: p.phi3,
        dl: p.dl,
    };
    let sd = amplitude_for_period(&make, &tmpl, T_D, (1e-3, 0.1), &lateral).unwrap();
    CouplingOptions {
        lateral,
        l0: p.l0,
        width: FOOT_WIDTH,
        phi0_d: sd.phi0,
        exact_dl: true,
        eps_max: 0.2,
    }
}

/// The periodic rocking's state just before a contact.
fn steady_pre_contact(o: &CouplingOptions) -> (Step, PreContact) {
    let s = Step {
        phi0: o.phi0_d,
        phi1: 0.0,
        phi2: 0.0,
        phi3: -o.phi0_d,
        dl: 0.0,
    };
    let s = pdac_runtime::lateral::solve_dl(&make, &s, &o.lateral).unwrap();
    let run = step(&make, &s, &o.lateral).unwrap();
    let (a, _) = make(&s);
    (
        s,
        PreContact {
            phi1: s.phi1,
            phi1_dot: run.phi1_dot,
            l_a: a.q(s.phi1)[1],
            a1: a.dq_dtheta(s.phi1)[1],
        },
    )
}

/// The phase-B model of a plan, with its rest angle and start.
fn phase_b_model(s: &Step) -> PhaseB {
    make(s).1
}

/// Integrates phase B in momentum form (φ̇ = p/M, ṗ = G) from (φ₂, φ̇₂) until p = 0: the
/// rest angle and the time to it.
fn rk4_rest(b: &PhaseB, phi2: f64, phi2_dot: f64) -> (f64, f64) {
    let f = |x: [f64; 2]| [x[1] / b.m(x[0]), b.g(x[0])];
    let mut x = [phi2, b.m(phi2) * phi2_dot];
    let (mut t, h) = (0.0, 1e-5);
    loop {
        let k1 = f(x);
        let k2 = f([x[0] + 0.5 * h * k1[0], x[1] + 0.5 * h * k1[1]]);
        let k3 = f([x[0] + 0.5 * h * k2[0], x[1] + 0.5 * h * k2[1]]);
        let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
        let y = [
            x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ];
        if y[1] <= 0.0 {
            // Near the rest point p is linear in t: interpolate the crossing, and φ is
            // quadratic with zero slope there.
            let frac = x[1] / (x[1] - y[1]);
            let phi = x[0] + (y[0] - x[0]) * (1.0 - (1.0 - frac) * (1.0 - frac));
            return (phi, t + frac * h);
        }
        x = y;
        t += h;
        assert!(t < 5.0, "no rest point");
    }
}

/// Eq. (76) holds at the solved ε to rounding, Eq. (75) as corrected (with the ½) holds at the
/// solved φ₃, and the phase-B interlock is Eqs. (72)-(74) as corrected: l = l₀ − Δl + δl with
/// zero slope at φ₂ + δφ₂, l = l₀ at φ₃.
#[test]
fn the_opening_solves_eqs_75_and_76() {
    let o = options();
    let (_, pre) = steady_pre_contact(&o);
    for t_s in [0.55, 0.6, 0.65, 0.69, 0.7, 0.71, 0.75, 0.8] {
        let adj = foot_width_adjustment(&make, &pre, t_s, &o, true).unwrap();
        assert!((adj.period - t_s).abs() < 1e-10, "{t_s}: {}", adj.period);
        let plan = adj.phase_b;
        let s = plan.step;
        let b = phase_b_model(&s);
        let (phi2, phi3) = (s.phi2, s.phi3);
        assert!(phi2 < phi3 && phi3 < 0.0);
        let kinetic = 0.5 * (b.m(phi2) * plan.phi2_dot).powi(2);
        let eq75 = b.d(phi3) - b.d(phi2) + kinetic;
        assert!(eq75.abs() < 1e-12 * kinetic, "{t_s}: {eq75}");
        assert!((b.q(phi2)[1] - plan.opening.l_b).abs() < 1e-14);
        assert!(b.dq_dtheta(phi2)[1].abs() < 1e-14);
        assert!((b.q(phi3)[1] - o.l0).abs() < 1e-14);
        assert!((plan.opening.phi2 - (phi2)).abs() == 0.0);
        assert_eq!(plan.opening.d_phi2, -adj.eps);
        // The next phase A starts at rest where phase B ends, in the mirrored frame.
        assert!((adj.next.phi0 + phi3).abs() < 1e-15);
    }
}

/// The solver's phase B against time integration: RK4 from the opened contact comes to rest at
/// the φ₃ of Eq. (75) after the time of the quadrature.
#[test]
fn phase_b_comes_to_rest_where_eq75_says() {
    let o = options();
    let (_, pre) = steady_pre_contact(&o);
    for eps in [-0.005, 0.0, 0.004, 0.012] {
        let plan = phase_b_after(&make, &pre, eps, &o).unwrap();
        let b = phase_b_model(&plan.step);
        let (phi, t) = rk4_rest(&b, plan.step.phi2, plan.phi2_dot);
        assert!(
            (phi - plan.step.phi3).abs() < 1e-8,
            "{eps}: {phi} {:?}",
            plan.step
        );
        assert!((t - plan.t_b).abs() < 1e-6, "{eps}: {t} {}", plan.t_b);
    }
}

/// At the periodic rocking of Tᵈ no opening is needed; a longer sagittal period closes the leg
/// (ε < 0: the pendulum climbs nearer the top and lingers), a shorter one opens it; the period
/// falls monotonically with ε.
#[test]
fn no_opening_at_the_periodic_gait_and_the_right_sign_otherwise() {
    let o = options();
    let (_, pre) = steady_pre_contact(&o);
    let adj = foot_width_adjustment(&make, &pre, T_D, &o, true).unwrap();
    assert!(adj.eps.abs() < 1e-10, "{}", adj.eps);
    assert!((adj.period_unopened - T_D).abs() < 1e-10);
    assert!(
        foot_width_adjustment(&make, &pre, 0.75, &o, true)
            .unwrap()
            .eps
            < 0.0
    );
    assert!(
        foot_width_adjustment(&make, &pre, 0.65, &o, true)
            .unwrap()
            .eps
            > 0.0
    );
    let mut last = f64::INFINITY;
    for k in 0..=20 {
        let eps = -0.008 + 0.0014 * k as f64;
        let (t, _, _) = interval_time(&make, &pre, eps, &o).unwrap();
        assert!(t < last, "{eps}: {t} !< {last}");
        last = t;
    }
}

/// The paper's linear approximation of ε (Eq. 77) is close to the exact root for small period
/// changes, and off for large ones (the period is strongly convex in ε).
#[test]
fn linear_opening_is_close_only_for_small_changes() {
    let o = options();
    let (_, pre) = steady_pre_contact(&o);
    for t_s in [0.695, 0.705] {
        let e = foot_width_adjustment(&make, &pre, t_s, &o, true)
            .unwrap()
            .eps;
        let l = foot_width_adjustment(&make, &pre, t_s, &o, false)
            .unwrap()
            .eps;
        assert!(
            (l - e).abs() < 0.05 * e.abs(),
            "{t_s}: linear {l} exact {e}"
        );
    }
    let e = foot_width_adjustment(&make, &pre, 0.78, &o, true)
        .unwrap()
        .eps;
    let l = foot_width_adjustment(&make, &pre, 0.78, &o, false)
        .unwrap()
        .eps;
    assert!((l - e).abs() > 0.1 * e.abs(), "linear {l} exact {e}");
}

/// Eq. (73) as printed keeps φ₂ where the shifted start is meant: its interlock would not be
/// flat at φ₂ + δφ₂, so the pendulum's length would jump in velocity at the contact.
#[test]
fn eq73_as_printed_is_not_flat_at_the_shifted_start() {
    let (phi2, dphi2, phi3, dl, ddl) = (-0.1319f64, -0.01f64, -0.0642f64, 1.5e-4f64, 2e-5f64);
    let start = phi2 + dphi2;
    let den = (phi3 - start).powi(2);
    let a2 = (dl - ddl) / den;
    let b2_printed = -2.0 * phi2 / den * (dl - ddl);
    let b2_read = -2.0 * start / den * (dl - ddl);
    let slope = |b2: f64| 2.0 * a2 * start + b2;
    assert!(slope(b2_read).abs() < 1e-18);
    assert!(slope(b2_printed).abs() > 1e-5, "{}", slope(b2_printed));
}

/// The ½ of Eq. (75): at the rest angle that time integration confirms
/// ([`phase_b_comes_to_rest_where_eq75_says`]), the printed left side, with (M φ̇₂)², is not
/// zero but the whole kinetic term ½(M φ̇₂)².
#[test]
fn eq75_needs_the_half() {
    let o = options();
    let (_, pre) = steady_pre_contact(&o);
    let plan = phase_b_after(&make, &pre, 0.0, &o).unwrap();
    let b = phase_b_model(&plan.step);
    let (phi2, phi3) = (plan.step.phi2, plan.step.phi3);
    let printed = b.d(phi3) - b.d(phi2) + (b.m(phi2) * plan.phi2_dot).powi(2);
    let kinetic = 0.5 * (b.m(phi2) * plan.phi2_dot).powi(2);
    assert!(
        (printed - kinetic).abs() < 1e-12 * kinetic,
        "{printed} vs {kinetic}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    /// Fig. 8's geometry against the direct construction: the foot placed at the opened width,
    /// the pendulum from it to the hip, and the angle ε between the two legs at the hip.
    #[test]
    fn opening_matches_the_direct_construction(
        phi1 in 0.02f64..0.3,
        l_a in 0.4f64..0.8,
        w in 0.05f64..0.3,
        eps in -0.1f64..0.1,
    ) {
        let o = open_swing_leg(phi1, l_a, w, eps).unwrap();
        let hip = (l_a * phi1.sin(), l_a * phi1.cos());
        let (dy, dz) = (hip.0 - o.width, hip.1);
        prop_assert!((dy.hypot(dz) - o.l_b).abs() < 1e-13);
        prop_assert!((dy.atan2(dz) - o.phi2).abs() < 1e-13);
        let before = (w - hip.0).atan2(hip.1);
        let after = (o.width - hip.0).atan2(hip.1);
        prop_assert!((after - before - eps).abs() < 1e-13);
        let unopened = open_swing_leg(phi1, l_a, w, 0.0).unwrap();
        prop_assert!((o.d_l - (o.l_b - unopened.l_b)).abs() < 1e-15);
        prop_assert!((o.width > w) == (eps > 0.0) || eps == 0.0);
    }
}
