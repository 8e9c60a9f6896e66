//! The lateral PDAC controller (`pdac_runtime::lateral`, paper Eqs. 57-71) on the shipped
//! lateral model (`pdac_generated::gorilla2_lateral`): the emitted models follow the run-time
//! parameters (φ₀…φ₃, Δl), Δl solves Eq. (68) (as derived in the module docs) exactly, against
//! the paper's linear approximation (Eq. 69), and the amplitude φ₀ᵈ of Eq. (70) gives a periodic
//! rocking with the desired foot-contact period (Tᵈ = 0.7 s, robots/gorilla2/reference-params.json).

use pdac_generated::gorilla2_lateral::Params;
use pdac_runtime::ReducedModel;
use pdac_runtime::lateral::{
    Contact, Gain, Options, Step, amplitude_for_period, approx_amplitude_for_period,
    approx_rocking_period, contact_angles, dl_residual, eq68_sides, linear_dl, phase_time,
    rest_constant, rocking_period, solve_dl, step,
};
use pdac_runtime::roots::brent;

const T_D: f64 = 0.7;
const FOOT_WIDTH: f64 = 0.16;

use crate::common::lateral_phases as make;

fn defaults() -> Step {
    let p = Params::default();
    Step {
        phi0: p.phi0,
        phi1: p.phi1,
        phi2: p.phi2,
        phi3: p.phi3,
        dl: p.dl,
    }
}

fn options(gain: Gain, contact: Contact) -> Options {
    Options {
        gain,
        contact,
        dl_scale: 0.15,
        dl_step: 1e-6,
    }
}

/// The controller's choices: the paper's point-mass gain (Eq. 64) or the one with J, and φ₁, φ₂
/// from the foot width for each Δl (Fig. 7(a)).
fn choices() -> [(&'static str, Options); 2] {
    let p = Params::default();
    let contact = Contact::FootWidth {
        l0: p.l0,
        width: FOOT_WIDTH,
    };
    [
        (
            "paper gain (point mass), foot width",
            options(Gain::Paper, contact),
        ),
        (
            "gain with J, foot width",
            options(
                Gain::WithInertia {
                    m: p.m_body,
                    j: p.Ixx_body,
                },
                contact,
            ),
        ),
    ]
}

/// The emitted M, G, D follow the run-time parameters: M = m f² + J, G = m g f sin φ with f of
/// Eqs. (50)-(56) for a changed Δl, φ₀, φ₃, and D′ = M·G (so D differences are exact).
#[test]
fn emitted_models_follow_runtime_parameters() {
    let s = Step {
        phi0: 0.05,
        phi3: -0.04,
        dl: 0.007,
        ..defaults()
    };
    let (a, b) = make(&s);
    let (m, j, g, l0) = (22.0, 0.6, 9.81, 0.6);
    for phi in [0.03, 0.07, 0.12] {
        let f = l0 + s.dl * (phi - s.phi0) / (s.phi1 - s.phi0);
        assert!((a.m(phi) - (m * f * f + j)).abs() < 1e-12);
        assert!((a.g(phi) - m * g * f * phi.sin()).abs() < 1e-12);
    }
    for phi in [-0.1, -0.07, -0.045] {
        let r = (phi - s.phi2) / (s.phi3 - s.phi2);
        let f = l0 - s.dl + s.dl * r * r;
        assert!((b.m(phi) - (m * f * f + j)).abs() < 1e-12);
        assert!((b.g(phi) - m * g * f * phi.sin()).abs() < 1e-12);
    }
    assert!((a.q(s.phi0)[1] - l0).abs() < 1e-15 && (a.q(s.phi1)[1] - l0 - s.dl).abs() < 1e-15);
    assert!((b.q(s.phi2)[1] - l0 + s.dl).abs() < 1e-15 && (b.q(s.phi3)[1] - l0).abs() < 1e-15);
    // D′ = M·G, by central differences (D away from its compile-time normalisation point).
    let h = 1e-5;
    for (phi, dd, mg) in [
        (
            0.09,
            (a.d(0.09 + h) - a.d(0.09 - h)) / (2.0 * h),
            a.m(0.09) * a.g(0.09),
        ),
        (
            -0.06,
            (b.d(-0.06 + h) - b.d(-0.06 - h)) / (2.0 * h),
            b.m(-0.06) * b.g(-0.06),
        ),
    ] {
        assert!(
            (dd - mg).abs() < 1e-6 * mg.abs(),
            "φ {phi}: D' {dd} vs MG {mg}"
        );
    }
}

/// The contact angles of the spec's defaults are those of the foot-width geometry at its Δl.
#[test]
fn contact_angles_of_the_spec() {
    let s = defaults();
    let (phi1, phi2) = contact_angles(0.6, s.dl, FOOT_WIDTH).unwrap();
    eprintln!(
        "contact angles at Δl = {}: φ1 = {phi1:.9}, φ2 = {phi2:.9}",
        s.dl
    );
    assert!((phi1 - s.phi1).abs() < 1e-4 && (phi2 - s.phi2).abs() < 1e-4);
    let (p1, p2) = contact_angles(0.6, 0.0, FOOT_WIDTH).unwrap();
    assert!((p1 + p2).abs() < 1e-15 && (p1 - (0.08f64 / 0.6).asin()).abs() < 1e-15);
}

fn check_dl(name: &str, s: &Step, o: &Options) -> (f64, f64) {
    let sd = solve_dl(&make, s, o).unwrap();
    let lin = linear_dl(&make, s, o).unwrap();
    let (a, b) = make(&sd);
    let (l, r) = eq68_sides(&a, &b, &sd, o.gain);
    let res = dl_residual(&make, &sd, o).unwrap();
    eprintln!(
        "Eq. 68 at φ0 = {}, φ3 = {}, {name}: Δl exact = {:.12e} m (φ1 = {:.9}, φ2 = {:.9}), \
         linear (Eq. 69) = {:.12e} m (rel. diff {:.3e}); sides {l:.15e} / {r:.15e}",
        s.phi0,
        s.phi3,
        sd.dl,
        sd.phi1,
        sd.phi2,
        lin.dl,
        (lin.dl - sd.dl) / sd.dl
    );
    // 1e-12 relative; D's closed form rounds at ~1e-12 relative to these sides when |Δl| is
    // large (the fixed-angle case, Δl ≈ −72 mm), so that case gets 1e-11.
    let tol = if o.contact == Contact::Fixed {
        1e-11
    } else {
        1e-12
    };
    assert!(res.abs() <= tol * l.abs().max(r.abs()), "residual {res}");
    // With the exact Δl the pendulum, run through phase A, the impact and phase B, comes to
    // rest at φ3.
    let run = step(&make, &sd, o).unwrap();
    let scale = run.c_a.abs().max(run.c_b.abs()).max(1.0);
    assert!(run.rest_residual.abs() < 1e-11 * scale, "{run:?}");
    let t_b = run.t_b.expect("phase B reaches φ3");
    eprintln!(
        "  step: φ̇1 = {:.9}, H = {:.9}, φ̇2 = {:.9}, T_A = {:.9} s, T_B = {:.9} s, T = {:.9} s",
        run.phi1_dot,
        run.gain,
        run.phi2_dot,
        run.t_a,
        t_b,
        run.t_a + t_b
    );
    (sd.dl, lin.dl)
}

/// Δl of Eq. (68), exact (Brent) and linear (Eq. 69), at the spec's default amplitude
/// (φ₀ = 0.02 = −φ₃). The exact root satisfies Eq. (68) (as derived in the module docs) to
/// 1e-12 relative to its sides.
#[test]
fn delta_l_solves_eq68() {
    let s = defaults();
    for (name, o) in choices() {
        let (dl, lin) = check_dl(name, &s, &o);
        assert!(dl > 0.0 && dl < 0.01, "Δl {dl}");
        assert!(
            (lin - dl).abs() < 0.05 * dl.abs(),
            "linear {lin} vs exact {dl}"
        );
        // Less Δl: the pendulum turns back before φ3; more: it passes φ3 moving.
        let less = step(&make, &Step { dl: 0.9 * dl, ..s }, &o).unwrap();
        let more = step(&make, &Step { dl: 1.1 * dl, ..s }, &o).unwrap();
        assert!(less.rest_residual < 0.0 && less.t_b.is_none());
        assert!(more.rest_residual > 0.0 && more.t_b.is_some());
    }
    // With φ1, φ2 held at the spec's values whatever Δl is (the centre of mass then not at one
    // place seen from both feet): the energy balance alone asks for a lowered pelvis.
    let o = options(Gain::Paper, Contact::Fixed);
    let (dl, _) = check_dl("paper gain, φ1 φ2 fixed", &s, &o);
    assert!(dl < 0.0);
}

/// φ₀ᵈ(Tᵈ = 0.7 s) of Eq. (70) (read with φ₃ = −φ₀ᵈ), exactly and in the paper's
/// approximation (Eq. 71). At the exact φ₀ᵈ the rocking — at rest at φ₀, phase A to φ₁, impact,
/// phase B to rest at φ₃ — has period Tᵈ within 1e-9 s, and the next step (mirror image,
/// φ₀′ = −φ₃) is the same step: the amplitude repeats.
#[test]
fn amplitude_for_the_desired_period() {
    let tmpl = defaults();
    let range = (1e-3, 0.1);
    for (name, o) in choices() {
        let sd = amplitude_for_period(&make, &tmpl, T_D, range, &o).unwrap();
        let (phi0, dl) = (sd.phi0, sd.dl);
        let (t, _) = rocking_period(&make, &tmpl, phi0, &o).unwrap();
        let sa = approx_amplitude_for_period(&make, &tmpl, T_D, range, &o).unwrap();
        let (phi0_apx, dl_apx) = (sa.phi0, sa.dl);
        let (t_apx_model, _) = approx_rocking_period(&make, &tmpl, phi0_apx, &o).unwrap();
        let (t_apx_true, _) = rocking_period(&make, &tmpl, phi0_apx, &o).unwrap();
        eprintln!(
            "Eq. 70, Tᵈ = {T_D} s, {name}: φ0ᵈ exact = {phi0:.12} rad (Δl = {dl:.9e} m, \
             T = {t:.12} s); approx (Eq. 71) φ0ᵈ = {phi0_apx:.9} rad (Δl = {dl_apx:.9e} m), its \
             approximate period {t_apx_model:.9} s, true period there {t_apx_true:.9} s"
        );
        assert!((t - T_D).abs() < 1e-9, "period {t}");
        assert!(phi0 > range.0 && phi0 < range.1);
        // Run the map twice, each time from the state the last step ended in.
        let mut phi0_k = phi0;
        let mut total = 0.0;
        for k in 0..2 {
            let s = Step {
                phi0: phi0_k,
                phi3: -phi0,
                dl: 0.0,
                ..tmpl
            };
            let sk = solve_dl(&make, &s, &o).unwrap();
            let dl_k = sk.dl;
            let run = step(&make, &sk, &o).unwrap();
            let t_b = run.t_b.expect("phase B reaches φ3");
            let scale = run.c_a.abs().max(run.c_b.abs()).max(1.0);
            assert!(run.rest_residual.abs() < 1e-11 * scale, "{run:?}");
            // Phase B ends at rest at φ3, exactly where D_B + C_B = 0.
            let (_, b) = make(&sk);
            assert!((rest_constant(&b, sk.phi3) - run.c_b).abs() < 1e-11 * scale);
            let period = run.t_a + t_b;
            eprintln!(
                "  step {k}: φ0 = {phi0_k:.15}, Δl = {dl_k:.12e}, T_A = {:.12}, T_B = {t_b:.12}, \
                 T = {period:.12} s",
                run.t_a
            );
            assert!((period - T_D).abs() < 1e-9, "step {k} period {period}");
            assert!((dl_k - dl).abs() < 1e-12, "step {k} Δl {dl_k} vs {dl}");
            total += period;
            // Where the pendulum actually turns: D_B(φ) + C_B = 0 near φ3. The mirrored frame:
            // the next step starts at rest there, φ0 = −φ_turn.
            let turn = brent(
                |p| Some(b.d(p) + run.c_b),
                sk.phi3 - 1e-3,
                sk.phi3 + 1e-3,
                1e-16,
            )
            .unwrap();
            eprintln!("    turns at φ = {turn:.15} (φ3 = {:.15})", sk.phi3);
            assert!((turn - sk.phi3).abs() < 1e-12, "turns at {turn}");
            phi0_k = -turn;
        }
        assert!((total - 2.0 * T_D).abs() < 2e-9);
        // A disturbed amplitude: with φ3 = −φ0ᵈ the controller's Δl(φ0, φ3) returns the
        // pendulum to the nominal amplitude in one step.
        let s = Step {
            phi0: 1.2 * phi0,
            phi3: -phi0,
            dl: 0.0,
            ..tmpl
        };
        let sk = solve_dl(&make, &s, &o).unwrap();
        let run = step(&make, &sk, &o).unwrap();
        let (_, b) = make(&sk);
        let turn = brent(
            |p| Some(b.d(p) + run.c_b),
            sk.phi3 - 1e-3,
            sk.phi3 + 1e-3,
            1e-16,
        )
        .unwrap();
        eprintln!(
            "  from φ0 = 1.2 φ0ᵈ: Δl = {:.9e}, turns at {turn:.12} (−φ0ᵈ = {:.12}), T = {:.9} s",
            sk.dl,
            -phi0,
            run.t_a + run.t_b.unwrap()
        );
        assert!((turn + phi0).abs() < 1e-12);
        // The approximation is close (a few per cent in φ0) but not exact.
        assert!((phi0_apx - phi0).abs() < 0.1 * phi0, "{phi0_apx} vs {phi0}");
    }
}

/// The phase time with a turning point against the linearised pendulum's closed form
/// (M, m g l constant: φ = φ₀ cosh(ωt)), for Δl = 0 and a small amplitude, where the two agree
/// to the order of the neglected φ² terms.
#[test]
fn phase_time_matches_the_linear_pendulum() {
    let s = Step {
        phi0: 0.002,
        phi1: 0.004,
        phi2: -0.004,
        phi3: -0.002,
        dl: 0.0,
    };
    let (a, _) = make(&s);
    let t = phase_time(&a, rest_constant(&a, s.phi0), s.phi0, s.phi1).unwrap();
    let (m, j, g, l) = (22.0f64, 0.6, 9.81, 0.6);
    let omega = (m * g * l / (m * l * l + j)).sqrt();
    let lin = (s.phi1 / s.phi0).acosh() / omega;
    eprintln!("phase time {t:.12} s vs linear pendulum {lin:.12} s");
    assert!((t - lin).abs() < 1e-5 * lin);
}

/// Time from rest at `start` until φ reaches `end` under d/dt(M φ̇) = G, by RK4 on (φ, p = Mφ̇)
/// with step `dt`, the last step shortened (secant on its length) to land on `end`.
/// Returns (time, φ̇ at `end`).
fn rk4_time_from_rest<R: ReducedModel<2>>(model: &R, start: f64, end: f64, dt: f64) -> (f64, f64) {
    let rhs = |y: [f64; 2]| [y[1] / model.m(y[0]), model.g(y[0])];
    let rk4 = |y: [f64; 2], h: f64| {
        let k1 = rhs(y);
        let k2 = rhs([y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]]);
        let k3 = rhs([y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]]);
        let k4 = rhs([y[0] + h * k3[0], y[1] + h * k3[1]]);
        [
            y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
            y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
        ]
    };
    let sign = (end - start).signum();
    let (mut y, mut t) = ([start, 0.0], 0.0);
    loop {
        let next = rk4(y, dt);
        if sign * (next[0] - end) >= 0.0 {
            // Secant on the last step's length h: φ(h) = end.
            let (mut h0, mut f0, mut h1, mut f1) = (0.0, y[0] - end, dt, next[0] - end);
            for _ in 0..50 {
                if f1 == f0 {
                    break;
                }
                let h2 = h1 - f1 * (h1 - h0) / (f1 - f0);
                (h0, f0) = (h1, f1);
                h1 = h2;
                f1 = rk4(y, h1)[0] - end;
                if f1.abs() < 1e-16 {
                    break;
                }
            }
            let last = rk4(y, h1);
            return (t + h1, last[1] / model.m(last[0]));
        }
        y = next;
        t += dt;
    }
}

/// The exact gait's phase times against a direct time integration of Eq. (57), d/dt((ml² + J)φ̇)
/// = m g l sin φ on each interlock: phase A from rest at φ₀ to φ₁, and phase B backward in time
/// from rest at φ₃ to φ₂ (time reversal); the backward run's velocity at φ₂ is the one the
/// impact gives (Eq. 68 as derived, checked dynamically).
#[test]
fn periods_match_time_integration() {
    let tmpl = defaults();
    let (name, o) = choices()[1];
    let s = amplitude_for_period(&make, &tmpl, T_D, (1e-3, 0.1), &o).unwrap();
    let run = step(&make, &s, &o).unwrap();
    let (a, b) = make(&s);
    let (t_a, v1) = rk4_time_from_rest(&a, s.phi0, s.phi1, 1e-4);
    let (t_b, v2) = rk4_time_from_rest(&b, s.phi3, s.phi2, 1e-4);
    let t_b_run = run.t_b.unwrap();
    eprintln!(
        "{name}: RK4 T_A = {t_a:.12} (quadrature {:.12}), T_B = {t_b:.12} (quadrature \
         {t_b_run:.12}), φ̇1 = {v1:.12} ({:.12}), φ̇2 = {:.12} ({:.12})",
        run.t_a, run.phi1_dot, -v2, run.phi2_dot
    );
    assert!((t_a - run.t_a).abs() < 1e-9 && (t_b - t_b_run).abs() < 1e-9);
    assert!((t_a + t_b - T_D).abs() < 2e-9);
    assert!((v1 - run.phi1_dot).abs() < 1e-9 && (-v2 - run.phi2_dot).abs() < 1e-9);
}
