//! The emitted code of a spec whose passive joint is not interlocked affinely
//! (`tests/data/nonaffine/`, the reference robot with ankle = θ − β + 0.2θ³): θ⁺ and θ of q are
//! the interlock's numeric inverse. Checked against the compiler's numeric impact model
//! (`pdac_codegen::testing::impact::ImpactModel`, built from evaluated building blocks), and θ⁺
//! against its definition f_p(θ⁺) = R_p(f(θ⁻)).

// The emitted module has more than this test calls.
#[allow(dead_code, clippy::all)]
mod nonaffine {
    include!(concat!(env!("OUT_DIR"), "/nonaffine.rs"));
}

use pdac_codegen::compile::compile_file;
use pdac_codegen::dynamics::{Options, ParamMode};
use pdac_codegen::testing::impact::ImpactModel;
use pdac_runtime::{ReducedModel, Walker};

use crate::common::root;

#[test]
fn emitted_numeric_inverse_matches_the_impact_model() {
    let c = compile_file(&root().join("tests/data/nonaffine/nonaffine.toml")).unwrap();
    let (r, relabel, robot) = (&c.phases[0].reduced, &c.relabel, &c.robot);
    let mut arena = c.arena().clone();
    let opts = Options {
        params: ParamMode::Symbolic,
        ..Options::default()
    };
    let model = ImpactModel::new(
        robot,
        &mut arena,
        &c.dynamics,
        r,
        0,
        "swing_foot",
        [0.0; 3],
        relabel,
        &opts,
    )
    .unwrap();
    let emitted = nonaffine::Robot::default();
    let phase = Walker::phase(&emitted);
    let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * (1.0 + b.abs());
    for theta in [0.05, 0.1, 0.15, 0.2, 0.3] {
        let maps = Walker::impact(&emitted, theta);
        let paper = model.paper_gain(theta).unwrap();
        assert!(close(maps.theta_plus, paper.theta_plus, 1e-12), "{theta}");
        assert!(close(maps.paper_gain, paper.gain, 1e-10), "{theta}");
        assert!(close(
            maps.exact_gain,
            model.exact_gain(theta).unwrap(),
            1e-10
        ));
        let q = phase.q(theta);
        assert!(close(phase.q(maps.theta_plus)[0], q[0] - q[1], 1e-13));
        assert!(close(Walker::theta_of_q(&emitted, &q), theta, 1e-13));
        assert!(close(
            Walker::theta_of_q(&emitted, &q),
            model.theta_of(q[0]).unwrap(),
            1e-13
        ));
    }
    // Outside the range θ of q has no value: NaN, never a wrong number.
    assert!(Walker::theta_of_q(&emitted, &phase.q(0.35).map(|v| v + 1.0)).is_nan());
}
