//! The emitted code of spatial robots (`tests/build.rs` emits it: rotated joint frames, oblique
//! axes, full inertia tensors; a branching tree with fixed, continuous and prismatic joints)
//! against Pinocchio 4.1.0's M, g and nle at the golden states, both as `Robot` (parameters read
//! at run time) and as `Robot::precompute()` (the parameter-only subexpressions computed once),
//! and the one-program `dynamics` against the three separate calls. The shipped robots in
//! `generated/` are planar, so this is where the precomputed full model and the spatial cases of
//! the emitter are checked against an oracle that is not ours.

use pdac_runtime::FullModel;
use serde_json::Value;

use crate::common::{assert_close, golden, root};

#[allow(dead_code, clippy::all)]
mod chain6 {
    include!(concat!(env!("OUT_DIR"), "/chain6.rs"));
}

#[allow(dead_code, clippy::all)]
mod tree {
    include!(concat!(env!("OUT_DIR"), "/tree.rs"));
}

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

/// M, G = −g and C q̇ = nle − g of `model` at every golden state of `json`, to 1e-9 relative.
fn check<const N: usize, M: FullModel<N>>(name: &str, model: &M, json: &std::path::Path) {
    let data: Value =
        serde_json::from_str(&std::fs::read_to_string(json).expect("golden json")).expect("json");
    let joints: Vec<&str> = data["joint_names"]
        .as_array()
        .expect("joint_names")
        .iter()
        .map(|j| j.as_str().expect("name"))
        .collect();
    assert_eq!(joints, model.joint_names().to_vec(), "{name}: joint order");
    for (k, s) in data["states"]
        .as_array()
        .expect("states")
        .iter()
        .enumerate()
    {
        let q: [f64; N] = vec_of(&s["q"]).try_into().expect("nq");
        let v: [f64; N] = vec_of(&s["v"]).try_into().expect("nv");
        let (m, g, c) = model.dynamics(&q, &v);
        let (m1, g1, c1) = (
            model.mass_matrix(&q),
            model.gravity(&q),
            model.coriolis(&q, &v),
        );
        let g_pin = vec_of(&s["g"]);
        let nle = vec_of(&s["nle"]);
        for (i, row) in s["M"].as_array().expect("M").iter().enumerate() {
            for (j, want) in vec_of(row).into_iter().enumerate() {
                let what = format!("{name} state {k} M[{i}][{j}]");
                assert_close(&what, m[i][j], want, 1e-9);
                assert_close(&what, m1[i][j], m[i][j], 1e-12);
            }
        }
        for i in 0..N {
            let what = format!("{name} state {k} G[{i}]");
            assert_close(&what, g[i], -g_pin[i], 1e-9);
            assert_close(&what, g1[i], g[i], 1e-12);
            let what = format!("{name} state {k} C[{i}]");
            assert_close(&what, c[i], nle[i] - g_pin[i], 1e-9);
            assert_close(&what, c1[i], c[i], 1e-12);
        }
    }
}

#[test]
fn chain6_plain_and_precomputed_match_pinocchio() {
    let robot = chain6::Robot::default();
    let json = golden("chain6.json");
    check("chain6", &robot, &json);
    let pre = robot.precompute();
    check("chain6 precomputed", &pre, &json);
    assert_eq!(pre.params(), &robot.params);
}

#[test]
fn tree_plain_and_precomputed_match_pinocchio() {
    let robot = tree::Robot::default();
    let json = root().join("tests/data/tree/tree.json");
    check("tree", &robot, &json);
    check("tree precomputed", &robot.precompute(), &json);
}

/// A precomputed model follows its parameters: precomputed from changed parameters, it equals
/// the plain model with those parameters (and differs from the default model).
#[test]
fn precomputed_model_follows_changed_parameters() {
    let mut robot = chain6::Robot::default();
    let default = robot.precompute();
    robot.params = chain6::Params {
        m_link3: 2.5 * chain6::Params::default().m_link3,
        ..chain6::Params::default()
    };
    let pre = robot.precompute();
    let q = [0.3, -0.7, 1.1, 0.2, -0.4, 0.9];
    let v = [0.5, -1.0, 0.25, 2.0, -0.3, 0.8];
    let (a, b) = (robot.dynamics(&q, &v), pre.dynamics(&q, &v));
    for i in 0..6 {
        for j in 0..6 {
            assert_close("M", b.0[i][j], a.0[i][j], 1e-12);
        }
        assert_close("G", b.1[i], a.1[i], 1e-12);
        assert_close("C", b.2[i], a.2[i], 1e-12);
    }
    assert!(
        default.dynamics(&q, &v).1 != b.1,
        "the heavier link changes G"
    );
}
