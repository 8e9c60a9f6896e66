//! The walker emitted by build.rs, checked against itself: the reduced model is the full one
//! restricted to the interlock (Eqs. 7-8), D′ = M·G by finite differences (Eqs. 9-10), the
//! target dynamics F(θ) exists over a step, and the `robot!` macro on the same spec emits the
//! same model.

use pdac_example_build_rs::walker::{Params, PhaseMain, Robot};
use pdac_runtime::{FullModel, ReducedModel};

/// The same robot, expanded in place by the proc macro (path relative to this crate).
mod by_macro {
    pdac_macros::robot!(path = "robot/walker.toml");
}

/// Samples of θ across the phase's range, ends included.
fn thetas() -> impl Iterator<Item = f64> {
    let (lo, hi) = PhaseMain::RANGE;
    (0..=20).map(move |i| lo + (hi - lo) * f64::from(i) / 20.0)
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

#[test]
fn the_interlock_is_the_specs() {
    let phase = Robot::default().phase_main();
    let spread = Params::default().spread;
    assert_eq!(spread, 0.1);
    assert_eq!(Robot::JOINTS, ["ankle", "hip"]);
    assert_eq!(PhaseMain::RANGE, (-0.3, 0.3));
    for t in thetas() {
        let q = phase.q(t);
        assert!(
            close(q[0], t, 1e-15) && close(q[1], 2.0 * t + spread, 1e-15),
            "{q:?}"
        );
        assert_eq!(phase.dq_dtheta(t), [1.0, 2.0]);
    }
}

#[test]
fn the_reduced_model_is_the_full_one_on_the_interlock() {
    let robot = Robot::default();
    let phase = robot.phase_main();
    for t in thetas() {
        let q = phase.q(t);
        let dq = phase.dq_dtheta(t);
        let m = robot.mass_matrix(&q);
        // Eq. 7: M(θ) = M₁(f(θ)) f′(θ), the passive joint's row.
        let m_theta: f64 = (0..2).map(|j| m[0][j] * dq[j]).sum();
        assert!(close(phase.m(t), m_theta, 1e-12), "M at θ = {t}");
        // Eq. 8: G(θ) = G₁(f(θ)).
        assert!(
            close(phase.g(t), robot.gravity(&q)[0], 1e-12),
            "G at θ = {t}"
        );
    }
}

#[test]
fn d_is_the_antiderivative_of_m_g() {
    let phase = Robot::default().phase_main();
    assert_eq!(phase.d(0.0), 0.0);
    let h = 1e-5;
    for t in thetas() {
        let fd = (phase.d(t + h) - phase.d(t - h)) / (2.0 * h);
        let mg = phase.m(t) * phase.g(t);
        assert!(close(fd, mg, 1e-7), "θ = {t}: D′ ≈ {fd}, M·G = {mg}");
    }
}

#[test]
fn the_target_dynamics_exist_over_a_step() {
    let phase = Robot::default().phase_main();
    // An inverted pendulum: D grows away from its minimum, where G = 0. The swing leg's lead
    // puts the mass centre ahead of the foot at θ = 0, so that minimum is slightly behind.
    assert!(phase.g(-0.03) < 0.0 && phase.g(0.0) > 0.0);
    assert!(phase.d(-0.01) < 0.0 && phase.d(0.3) > 0.0 && phase.d(-0.3) > 0.0);
    let lowest = thetas().map(|t| phase.d(t)).fold(f64::INFINITY, f64::min);
    let c = 0.5 - lowest;
    for t in thetas() {
        let f = phase.f(t, c).expect("D + C > 0 on the range");
        assert!(f > 0.0);
        // Eq. 40 inverts Eq. 11: the state (θ, F(θ)) has the PDAC constant C.
        assert!(close(phase.pdac_constant(t, f), c, 1e-12));
    }
    // Too little energy: the robot cannot get there.
    let top = thetas()
        .map(|t| phase.d(t))
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(phase.f(0.3, -top - 1.0).is_none());
}

#[test]
fn the_macro_emits_the_same_model() {
    let (a, b) = (
        Robot::default().phase_main(),
        by_macro::Robot::default().phase_main(),
    );
    for t in thetas() {
        assert_eq!(a.m(t), b.m(t));
        assert_eq!(a.g(t), b.g(t));
        assert_eq!(a.d(t), b.d(t));
        assert_eq!(
            Robot::default().mass_matrix(&a.q(t)),
            by_macro::Robot::default().mass_matrix(&b.q(t))
        );
    }
}
