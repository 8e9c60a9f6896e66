//! The path form on the reference robot: the emitted model compiles in place and evaluates.

mod gorilla {
    pdac_macros::robot!(path = "../../../robots/gorilla2/sagittal.toml");
}

use pdac_runtime::{FullModel, ReducedModel};

fn main() {
    let robot = gorilla::Robot::default();
    let m = robot.mass_matrix(&[0.1, 0.2, 0.1]);
    assert!(m[0][0] > 0.0);
    assert_eq!(m[0][1], m[1][0]);
    let phase = robot.phase_main();
    // At θ = 0 D = 0, so F(0) = √(2C)/M(0).
    let f = phase.f(0.0, 2.0).expect("reachable");
    assert!((f - 2.0 / phase.m(0.0)).abs() < 1e-12);
    assert_eq!(gorilla::PhaseMain::RANGE, (-0.35, 0.35));
    assert_eq!(gorilla::Params::default().beta, 0.0);
}
