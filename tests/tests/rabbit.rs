//! The RABBIT-like five-link biped (`robots/rabbit/rabbit.toml`): an interlock with non-affine
//! polynomials of θ (the swing leg's; the passive ankle is affine and the stance knee held), for
//! which M·G leaves the trigonometric normal form and D is a Chebyshev
//! expansion. Its error bound holds and is below 1e-10, the emitted d(θ) − d(0) matches
//! Gauss–Legendre quadrature of the emitted m(θ)·g(θ) to within it, the interlock's geometry is
//! the one documented in the spec (hip over the foot at θ = 0, swing foot touching down at the
//! end of the step and clearing the ground before), the relabelling maps the robot onto itself
//! with the legs exchanged, and the emitted module equals the compiler's evaluation.

use std::sync::LazyLock;

use pdac_codegen::compile::Compiled;
use pdac_codegen::integrate::Antiderivative;
use pdac_codegen::sym::{ExprId, Tape, default_values};
use pdac_generated::rabbit::{PhaseMain, Robot};
use pdac_runtime::ReducedModel;
use proptest::prelude::*;

use crate::shipped::{at, check_full, check_phase, compile, d_against_quadrature};

const SPEC: &str = "robots/rabbit/rabbit.toml";

static RABBIT: LazyLock<Compiled> = LazyLock::new(|| compile(SPEC));

/// The requirement for the non-affine robot.
const REQUIRED_BOUND: f64 = 1e-10;

fn chebyshev(c: &Compiled) -> &pdac_codegen::integrate::ChebyshevD {
    match &c.phase("main").unwrap().reduced.d {
        Antiderivative::Chebyshev(ch) => ch,
        Antiderivative::Exact(_) => {
            panic!("D of a non-affine interlock should be a Chebyshev expansion")
        }
    }
}

#[test]
fn chebyshev_bound_is_below_1e_10() {
    let ch = chebyshev(&RABBIT);
    assert_eq!(ch.range, PhaseMain::RANGE);
    assert!(
        ch.error_bound < REQUIRED_BOUND,
        "bound {:e} (degree {})",
        ch.error_bound,
        ch.coeffs.len() - 1
    );
    assert!(ch.error_bound > 0.0);
}

/// The emitted d(θ) − d(0) against 8 panels of 20-point Gauss–Legendre quadrature of the emitted
/// m·g (exact to round-off for this smooth integrand), at 41 points of the range: within the
/// bound, plus the round-off of d and of the quadrature (|D| ≲ 100 here, 1e-12 of it).
#[test]
fn emitted_d_matches_quadrature_within_the_bound() {
    let ch = chebyshev(&RABBIT);
    let ph = PhaseMain::default();
    assert!(ph.d(0.0).abs() < 1e-13, "d(0) = {}", ph.d(0.0));
    let thetas: Vec<f64> = (0..=40)
        .map(|i| at(PhaseMain::RANGE, i as f64 / 40.0))
        .collect();
    let err = d_against_quadrature(&ph, 0.0, &thetas);
    let roundoff = 1e-12 * thetas.iter().map(|&t| ph.d(t).abs()).fold(1.0, f64::max);
    assert!(
        err <= ch.error_bound + roundoff,
        "|d - quadrature| = {err:e} > bound {:e} + round-off {roundoff:e}",
        ch.error_bound
    );
}

/// Positions of named link points, in the world, as functions of q.
fn points(c: &Compiled, pts: &[(&str, [f64; 3])]) -> (Tape, Vec<Option<f64>>) {
    let mut arena = c.arena().clone();
    let mut outs: Vec<ExprId> = Vec::new();
    for (link, p) in pts {
        outs.extend(c.dynamics.link_point(&mut arena, link, *p).unwrap());
    }
    let values = default_values(&arena);
    (Tape::new(&arena, &outs), values)
}

fn eval_points(c: &Compiled, tape: &Tape, values: &mut [Option<f64>], q: &[f64; 5]) -> Vec<f64> {
    for (s, v) in c.dynamics.q.iter().zip(q) {
        values[s.index()] = Some(*v);
    }
    tape.eval(values).unwrap()
}

#[test]
fn interlock_geometry() {
    let c = &*RABBIT;
    let (tape, mut values) = points(
        c,
        &[
            ("stance_thigh", [0.0, 0.0, 0.4]),
            ("swing_foot", [0.0, 0.0, 0.0]),
            ("torso", [0.0, 0.0, 1.0]),
        ],
    );
    let ph = PhaseMain::default();
    let (lo, hi) = PhaseMain::RANGE;
    // θ = 0: the hip is over the stance foot, the torso leans forward by 0.1 rad.
    let p = eval_points(c, &tape, &mut values, &ph.q(0.0));
    assert!(p[0].abs() < 1e-15, "hip x = {}", p[0]);
    assert!(((p[6] - p[0]) / (p[8] - p[2]) - 0.1f64.tan()).abs() < 1e-12);
    for i in 0..=50 {
        let t = at((lo, hi), i as f64 / 50.0);
        let p = eval_points(c, &tape, &mut values, &ph.q(t));
        // The virtual stance leg is at θ from vertical; the swing virtual leg at −θ.
        assert!((p[0].atan2(p[2]) - t).abs() < 1e-12, "{t}");
        let (dx, dz) = (p[3] - p[0], p[2] - p[5]);
        assert!(
            (dx.atan2(dz) - t).abs() < 1e-12,
            "{t}: swing leg at {}",
            dx.atan2(dz)
        );
        // The torso is held at a 0.1 rad lean.
        let torso = (p[6] - p[0]).atan2(p[8] - p[2]);
        assert!((torso - 0.1).abs() < 1e-12, "{t}: torso {torso}");
        // The swing foot clears the ground between the two θ where the swing knee's flexion
        // 0.375 − 3.5θ² equals the stance knee's 0.171875, and touches it at them.
        let ts = ((0.375f64 - 0.171875) / 3.5).sqrt();
        if t.abs() < ts - 1e-9 {
            assert!(p[5] > 0.0, "{t}: swing foot at height {}", p[5]);
        } else if t.abs() > ts + 1e-9 {
            assert!(p[5] < 0.0, "{t}: swing foot at height {}", p[5]);
        }
    }
    let ts = ((0.375f64 - 0.171875) / 3.5).sqrt();
    for t in [-ts, ts] {
        let p = eval_points(c, &tape, &mut values, &ph.q(t));
        assert!(p[5].abs() < 1e-14, "touchdown height {} at {t}", p[5]);
    }
}

/// After the relabelling, seen from the new stance foot, every link's centre of mass is where
/// its partner's was (the legs exchanged, the torso kept): the robot is mapped onto itself.
#[test]
fn relabelling_exchanges_the_legs() {
    let c = &*RABBIT;
    let coms = [
        ("stance_shin", [0.0, 0.0, 0.16]),
        ("stance_thigh", [0.0, 0.0, 0.29]),
        ("torso", [0.0, 0.0, 0.24]),
        ("swing_thigh", [0.0, 0.0, -0.11]),
        ("swing_shin", [0.0, 0.0, -0.24]),
        ("swing_foot", [0.0, 0.0, 0.0]),
    ];
    let (tape, mut values) = points(c, &coms);
    let relabel = Tape::new(c.arena(), &c.relabel);
    let ph = PhaseMain::default();
    // Partner of each point after the exchange (the stance foot is the origin).
    let partner = [4, 3, 2, 1, 0];
    for &t in &[-0.25, -0.1, 0.0, 0.13, 0.25] {
        let q = ph.q(t);
        let before = eval_points(c, &tape, &mut values, &q);
        let mut rv = default_values(c.arena());
        for (s, v) in c.dynamics.q.iter().zip(q) {
            rv[s.index()] = Some(v);
        }
        let qp: [f64; 5] = relabel.eval(&rv).unwrap().try_into().unwrap();
        let after = eval_points(c, &tape, &mut values, &qp);
        let foot = &before[15..18];
        for (k, &j) in partner.iter().enumerate() {
            for x in 0..3 {
                let want = before[3 * j + x] - foot[x];
                assert!(
                    (after[3 * k + x] - want).abs() < 1e-14,
                    "{t}: {} coordinate {x}: {} vs {want}",
                    coms[k].0,
                    after[3 * k + x]
                );
            }
        }
        // The new swing foot is the old stance foot, the origin.
        for x in 0..3 {
            assert!((after[15 + x] + foot[x]).abs() < 1e-14);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn emitted_full_model_matches_the_expressions(
        q in prop::array::uniform5(-1.2f64..1.2),
        qd in prop::array::uniform5(-3.0f64..3.0),
    ) {
        check_full(&RABBIT, &Robot::default(), &q, &qd)?;
    }

    #[test]
    fn emitted_reduced_model_matches(s in 0.0f64..1.0) {
        check_phase(&RABBIT, "main", &PhaseMain::default(), at(PhaseMain::RANGE, s))?;
    }
}

#[test]
fn rabbit_report() {
    insta::assert_snapshot!(pdac_codegen::report::report(&RABBIT));
}
