//! The derived M(q), G(q) and C(q, q̇)q̇ against Pinocchio 4.1.0 (cross-checked with MuJoCo
//! 4.0.1) on every golden URDF, at the eight states stored with each (see
//! `tests/data/golden/PROVENANCE.md`). Pinocchio's conventions: `nle = C(q, q̇)q̇ + g` with
//! `g = +∂V/∂q`, so the paper's G is `−g` and C(q, q̇)q̇ is `nle − g`.

use pdac_codegen::dynamics::ParamMode;
use serde_json::Value;

use crate::common::{assert_close, derive, golden, load, root};

const MODELS: &[&str] = &[
    "paper3link",
    "paper3link_aligned",
    "pend2",
    "pend3",
    "pend4",
    "pend5",
    "pend6",
    "pend7",
    "pend8",
    "pend9",
    "pend10",
    "chain3",
    "chain6",
    "chain12",
    "chain24",
];

fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn check_model(name: &str, params: ParamMode) {
    check_files(
        name,
        &golden(&format!("{name}.urdf")),
        &golden(&format!("{name}.json")),
        params,
    );
}

pub(crate) fn check_files(
    name: &str,
    urdf: &std::path::Path,
    json: &std::path::Path,
    params: ParamMode,
) {
    let robot = load(urdf);
    let text = std::fs::read_to_string(json).expect("golden json");
    let data: Value = serde_json::from_str(&text).expect("golden json parses");
    let joints: Vec<String> = data["joint_names"]
        .as_array()
        .expect("joint_names")
        .iter()
        .map(|j| j.as_str().expect("name").to_string())
        .collect();
    assert_eq!(robot.joint_names(), joints, "{name}: joint order");
    let (arena, d) = derive(&robot, params);
    let mut eval = d.evaluator(&arena);
    let states = data["states"].as_array().expect("states");
    assert_eq!(states.len(), 8);
    for (k, s) in states.iter().enumerate() {
        let q = vec_of(&s["q"]);
        let v = vec_of(&s["v"]);
        let got = eval.eval(&q, &v).expect("finite");
        let g_pin = vec_of(&s["g"]);
        let nle = vec_of(&s["nle"]);
        for (i, row) in s["M"].as_array().expect("M").iter().enumerate() {
            for (j, want) in vec_of(row).into_iter().enumerate() {
                assert_close(
                    &format!("{name} state {k} M[{i}][{j}]"),
                    got.mass_matrix[i][j],
                    want,
                    1e-9,
                );
            }
        }
        for i in 0..q.len() {
            assert_close(
                &format!("{name} state {k} G[{i}]"),
                got.gravity[i],
                -g_pin[i],
                1e-9,
            );
            assert_close(
                &format!("{name} state {k} C[{i}]"),
                got.coriolis[i],
                nle[i] - g_pin[i],
                1e-9,
            );
        }
    }
}

#[test]
fn symbolic_parameters_match_pinocchio() {
    for name in MODELS {
        check_model(name, ParamMode::Symbolic);
    }
}

#[test]
fn folded_parameters_match_pinocchio() {
    for name in MODELS {
        check_model(name, ParamMode::Numeric);
    }
}

/// A branching tree with fixed joints mid-chain, a continuous and a prismatic joint, against
/// values made by `tests/data/tree/make_golden.py` with Pinocchio.
#[test]
fn tree_matches_pinocchio() {
    let dir = root().join("tests/data/tree");
    for params in [ParamMode::Symbolic, ParamMode::Numeric] {
        check_files(
            "tree",
            &dir.join("tree.urdf"),
            &dir.join("tree.json"),
            params,
        );
    }
}
