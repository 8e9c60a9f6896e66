//! Helpers shared by the test modules: paths, loading, numeric comparison.

use std::path::PathBuf;

use pdac_codegen::Robot;
use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};
use pdac_codegen::sym::Arena;

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A golden URDF or JSON file by name.
pub fn golden(name: &str) -> PathBuf {
    root().join("tests/data/golden").join(name)
}

/// Load a URDF from the workspace, panicking with the error (tests only).
pub fn load(path: &std::path::Path) -> Robot {
    pdac_codegen::load_urdf(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Derive with the given parameter mode and default gravity: the model's arena and the model.
pub fn derive(robot: &Robot, params: ParamMode) -> (Arena, Dynamics) {
    let mut arena = Arena::new();
    let d = Dynamics::derive(
        &mut arena,
        robot,
        &Options {
            params,
            ..Options::default()
        },
    );
    (arena, d)
}

/// |a − b| ≤ tol · max(1, |b|), with a message naming what differs.
pub fn assert_close(what: &str, a: f64, b: f64, tol: f64) {
    let err = (a - b).abs();
    assert!(
        err <= tol * b.abs().max(1.0),
        "{what}: {a} vs {b} (difference {err:e}, tolerance {tol:e})"
    );
}

/// The shipped lateral model's two phases for the run-time parameters of a lateral step (the
/// `make` of `pdac_runtime::lateral` and `::coupling`).
pub fn lateral_phases(
    s: &pdac_runtime::lateral::Step,
) -> (
    pdac_generated::gorilla2_lateral::PhaseA,
    pdac_generated::gorilla2_lateral::PhaseB,
) {
    use pdac_generated::gorilla2_lateral::{Params, PhaseA, PhaseB};
    let params = Params {
        phi0: s.phi0,
        phi1: s.phi1,
        phi2: s.phi2,
        phi3: s.phi3,
        dl: s.dl,
        ..Params::default()
    };
    (PhaseA { params }, PhaseB { params })
}
