//! Mimic joints (URDF `<mimic joint="leader" multiplier="k" offset="c"/>`): the coupled model
//! q_full = S q + s0 against two oracles.
//!
//! - Pinocchio 4.1.0's mimic model of `tests/data/mimic/gripper.urdf` (an arm of three joints and
//!   two prismatic fingers, finger_r = −finger_l + 0.005), at eight states written by
//!   `tests/data/mimic/make_golden.py` into `gripper.json`. Pinocchio's conventions:
//!   `nle = C(q, q̇)q̇ + g` with `g = +∂V/∂q`, so pdac's G is `−g` and C(q, q̇)q̇ is `nle − g`.
//! - pdac's own uncoupled model (`MimicMode::Independent`) evaluated at q_full = S q + s0 and
//!   q̇_full = S q̇ and restricted by hand: M = Sᵀ M_full S, G = Sᵀ G_full, C = Sᵀ C_full. This one
//!   also covers what Pinocchio's file does not: a chain of mimics, a revolute mimic in another
//!   branch, multipliers other than ±1, and link-point Jacobians (J = J_full S).

use pdac_codegen::dynamics::{Dynamics, MimicMode, Options, ParamMode};
use pdac_codegen::model::CoupledCoordinate;
use pdac_codegen::sym::Arena;
use pdac_codegen::{Robot, parse_urdf};
use serde_json::Value;

use crate::common::{load, root};

/// Relative agreement asked of both oracles: per quantity, |a − b| ≤ TOL · max‖b‖∞.
const TOL: f64 = 1e-9;

fn gripper() -> Robot {
    load(&root().join("tests/data/mimic/gripper.urdf"))
}

/// The model's arena and the model.
fn derive(robot: &Robot, params: ParamMode, mimic: MimicMode) -> (Arena, Dynamics) {
    let mut arena = Arena::new();
    let d = Dynamics::derive(
        &mut arena,
        robot,
        &Options {
            params,
            mimic,
            ..Options::default()
        },
    );
    (arena, d)
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().expect("number"))
        .collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(numbers).collect()
}

/// The largest |a − b| over a quantity, relative to its largest |b| (at least 1e-300); asserts
/// it is within [`TOL`] and returns it.
#[track_caller]
fn agree(what: &str, a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1e-300_f64, |m, x| m.max(x.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()))
        / scale;
    assert!(
        err <= TOL,
        "{what}: relative difference {err:e}\n  pdac   {a:?}\n  oracle {b:?}"
    );
    err
}

#[test]
fn gripper_matches_pinocchio_mimic_model() {
    let text = std::fs::read_to_string(root().join("tests/data/mimic/gripper.json"))
        .expect("gripper.json");
    let data: Value = serde_json::from_str(&text).expect("gripper.json parses");
    let robot = gripper();
    assert_eq!(robot.mimics.len(), 1);
    let joints: Vec<String> = data["joints"]
        .as_array()
        .expect("joints")
        .iter()
        .map(|j| j.as_str().expect("name").to_string())
        .collect();
    assert_eq!(robot.independent_joint_names(), joints);
    let states = data["states"].as_array().expect("states");
    assert_eq!(states.len(), 8);
    for params in [ParamMode::Symbolic, ParamMode::Numeric] {
        let (arena, d) = derive(&robot, params, MimicMode::Couple);
        assert_eq!(d.joint_names, joints);
        let mut eval = d.evaluator(&arena);
        let mut worst = 0.0_f64;
        for (i, s) in states.iter().enumerate() {
            let (q, qd) = (numbers(&s["q"]), numbers(&s["qd"]));
            let m = matrix(&s["M"]);
            let g = numbers(&s["g"]);
            let nle = numbers(&s["nle"]);
            let st = eval.eval(&q, &qd).expect("finite");
            let flat = |m: &[Vec<f64>]| m.concat();
            let minus_g: Vec<f64> = g.iter().map(|x| -x).collect();
            let c: Vec<f64> = nle.iter().zip(&g).map(|(n, g)| n - g).collect();
            worst = worst.max(agree(
                &format!("{params:?} state {i}: M"),
                &flat(&st.mass_matrix),
                &flat(&m),
            ));
            worst = worst.max(agree(
                &format!("{params:?} state {i}: G"),
                &st.gravity,
                &minus_g,
            ));
            worst = worst.max(agree(&format!("{params:?} state {i}: C"), &st.coriolis, &c));
        }
        eprintln!("gripper vs Pinocchio's mimic model ({params:?}): worst relative {worst:e}");
    }
}

/// S as a dense matrix (rows: full coordinates; columns: independent) and s0.
fn selection(coupling: &[CoupledCoordinate], m: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut s = vec![vec![0.0; m]; coupling.len()];
    for (i, c) in coupling.iter().enumerate() {
        s[i][c.independent] = c.multiplier;
    }
    (s, coupling.iter().map(|c| c.offset).collect())
}

fn mat_vec(a: &[Vec<f64>], x: &[f64]) -> Vec<f64> {
    a.iter()
        .map(|r| r.iter().zip(x).map(|(a, b)| a * b).sum())
        .collect()
}

/// Sᵀ v.
fn project(s: &[Vec<f64>], v: &[f64]) -> Vec<f64> {
    let m = s[0].len();
    (0..m)
        .map(|b| (0..s.len()).map(|i| s[i][b] * v[i]).sum())
        .collect()
}

/// Checks the coupled model of `robot` against its uncoupled model restricted by hand, at a few
/// deterministic pseudo-random states; returns the worst relative difference.
fn check_against_uncoupled(name: &str, robot: &Robot) -> f64 {
    let (coupled_arena, coupled) = derive(robot, ParamMode::Symbolic, MimicMode::Couple);
    let (full_arena, full) = derive(robot, ParamMode::Symbolic, MimicMode::Independent);
    let m = coupled.dof();
    let n = full.dof();
    assert_eq!(n, robot.dof());
    assert_eq!(m, robot.independent_joint_names().len());
    assert_eq!(full.joint_names, robot.joint_names());
    // No symbol of a mimic coordinate exists in the coupled model.
    for mimic in &robot.mimics {
        assert!(
            coupled_arena
                .find_symbol(&format!("q_{}", mimic.joint))
                .is_none(),
            "{name}: q_{} is a symbol",
            mimic.joint
        );
    }
    let (s, s0) = selection(&robot.coupling(), m);
    let (mut ce, mut fe) = (
        coupled.evaluator(&coupled_arena),
        full.evaluator(&full_arena),
    );
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut rand = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut worst = 0.0_f64;
    for i in 0..8 {
        let q: Vec<f64> = (0..m).map(|_| 2.0 * rand()).collect();
        let qd: Vec<f64> = (0..m).map(|_| 1.5 * rand()).collect();
        let qf: Vec<f64> = mat_vec(&s, &q)
            .iter()
            .zip(&s0)
            .map(|(a, b)| a + b)
            .collect();
        let qdf = mat_vec(&s, &qd);
        let c = ce.eval(&q, &qd).expect("finite");
        let f = fe.eval(&qf, &qdf).expect("finite");
        // Sᵀ M S: column b of M S is M s_b, then project.
        let mut m_ind = vec![vec![0.0; m]; m];
        for b in 0..m {
            let sb: Vec<f64> = s.iter().map(|r| r[b]).collect();
            let col = project(&s, &mat_vec(&f.mass_matrix, &sb));
            for a in 0..m {
                m_ind[a][b] = col[a];
            }
        }
        worst = worst.max(agree(
            &format!("{name} state {i}: M"),
            &c.mass_matrix.concat(),
            &m_ind.concat(),
        ));
        worst = worst.max(agree(
            &format!("{name} state {i}: G"),
            &c.gravity,
            &project(&s, &f.gravity),
        ));
        worst = worst.max(agree(
            &format!("{name} state {i}: C"),
            &c.coriolis,
            &project(&s, &f.coriolis),
        ));
    }
    worst
}

#[test]
fn gripper_matches_its_uncoupled_model_restricted_by_hand() {
    let worst = check_against_uncoupled("gripper", &gripper());
    eprintln!("gripper vs S^T(uncoupled)S: worst relative {worst:e}");
}

/// A chain of mimics (tip mimics mid mimics j1, composed to 0.5·(−2·q1 + 0.1) − 0.3), a revolute
/// mimic in another branch (side mimics j2 with 0.5) and an offset-only mimic (k = 1).
const CHAIN: &str = r#"
<robot name="chain">
  <link name="base"/>
  <link name="a"><inertial><origin xyz="0.1 0 0.02"/><mass value="1.2"/>
    <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.02" iyz="0" izz="0.015"/></inertial></link>
  <link name="b"><inertial><origin xyz="0.2 0.01 0"/><mass value="0.8"/>
    <inertia ixx="0.004" ixy="0" ixz="0.0002" iyy="0.01" iyz="0" izz="0.011"/></inertial></link>
  <link name="c"><inertial><origin xyz="0.05 0 0.01"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0.0001" izz="0.002"/></inertial></link>
  <link name="d"><inertial><origin xyz="0 0.03 0"/><mass value="0.3"/>
    <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.0004" iyz="0" izz="0.0006"/></inertial></link>
  <link name="e"><inertial><origin xyz="0.02 0 0.04"/><mass value="0.4"/>
    <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0003"/></inertial></link>
  <link name="f"><inertial><origin xyz="0.03 0.01 0"/><mass value="0.2"/>
    <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0002"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/>
    <origin xyz="0.3 0 0" rpy="0.2 0 0.1"/><axis xyz="0 1 0"/></joint>
  <joint name="mid" type="revolute"><parent link="b"/><child link="c"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="-2" offset="0.1"/></joint>
  <joint name="tip" type="prismatic"><parent link="c"/><child link="d"/>
    <origin xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="mid" multiplier="0.5" offset="-0.3"/></joint>
  <joint name="side" type="revolute"><parent link="a"/><child link="e"/>
    <origin xyz="0 0.1 0"/><axis xyz="1 0 0"/><limit lower="-3" upper="3" effort="1" velocity="1"/>
    <mimic joint="j2" multiplier="0.5"/></joint>
  <joint name="twin" type="continuous"><parent link="e"/><child link="f"/>
    <origin xyz="0.05 0 0"/><axis xyz="0 0 1"/>
    <mimic joint="j2" offset="0.25"/></joint>
</robot>"#;

#[test]
fn mimic_chain_and_branches_match_the_uncoupled_model_restricted_by_hand() {
    let robot = parse_urdf(CHAIN).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(robot.independent_joint_names(), ["j1", "j2"]);
    let tip = robot.mimic("tip").expect("tip mimics");
    assert_eq!(tip.leader, "j1");
    assert!((tip.multiplier - -1.0).abs() < 1e-15, "{tip:?}");
    assert!((tip.offset - (0.5 * 0.1 - 0.3)).abs() < 1e-15, "{tip:?}");
    let worst = check_against_uncoupled("chain", &robot);
    eprintln!("mimic chain vs S^T(uncoupled)S: worst relative {worst:e}");
}

#[test]
fn link_point_jacobians_are_the_full_ones_times_s() {
    let robot = parse_urdf(CHAIN).unwrap_or_else(|e| panic!("{e}"));
    let mut coupled = derive(&robot, ParamMode::Numeric, MimicMode::Couple);
    let mut full = derive(&robot, ParamMode::Numeric, MimicMode::Independent);
    let (s, s0) = selection(&robot.coupling(), coupled.1.dof());
    let q = [0.4, -0.7];
    let qf: Vec<f64> = mat_vec(&s, &q)
        .iter()
        .zip(&s0)
        .map(|(a, b)| a + b)
        .collect();
    for link in ["d", "f"] {
        let eval = |(a, d): &mut (Arena, Dynamics), at: &[f64]| -> Vec<f64> {
            let p = d.link_point(a, link, [0.01, 0.02, 0.03]).expect("link");
            let j = d.jacobian(a, p);
            let mut outs: Vec<_> = p.to_vec();
            outs.extend(j.iter().flatten());
            let tape = pdac_codegen::sym::Tape::new(a, &outs);
            let mut values = pdac_codegen::sym::default_values(a);
            for (sym, v) in d.q.iter().zip(at) {
                values[sym.index()] = Some(*v);
            }
            for sym in &d.qd {
                values[sym.index()] = Some(0.0);
            }
            tape.eval(&values).expect("finite")
        };
        let c = eval(&mut coupled, &q);
        let f = eval(&mut full, &qf);
        let (m, n) = (q.len(), qf.len());
        agree(&format!("{link}: position"), &c[..3], &f[..3]);
        let mut js = Vec::new();
        for r in 0..3 {
            let row = &f[3 + r * n..3 + (r + 1) * n];
            for b in 0..m {
                js.push((0..n).map(|i| row[i] * s[i][b]).sum::<f64>());
            }
        }
        agree(&format!("{link}: Jacobian"), &c[3..3 + 3 * m], &js);
    }
}

#[test]
fn a_mimic_on_a_fixed_joint_is_ignored_with_a_warning() {
    let robot = parse_urdf(
        r#"<robot name="r"><link name="a"/>
             <link name="b"><inertial><mass value="1"/>
               <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
             <link name="c"/>
             <joint name="hinge" type="continuous"><parent link="a"/><child link="b"/></joint>
             <joint name="weld" type="fixed"><parent link="b"/><child link="c"/>
               <mimic joint="hinge" multiplier="2"/></joint></robot>"#,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(robot.mimics.is_empty());
    assert_eq!(robot.joint_names(), ["hinge"]);
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    assert!(
        robot.warnings[0].contains("joint 'weld' is fixed")
            && robot.warnings[0].contains("ignored"),
        "{:?}",
        robot.warnings
    );
}

#[test]
fn a_robot_without_mimics_derives_the_same_in_both_modes() {
    let robot = load(&root().join("tests/data/golden/chain6.urdf"));
    assert!(robot.mimics.is_empty() && robot.warnings.is_empty());
    let (arena_a, a) = derive(&robot, ParamMode::Symbolic, MimicMode::Couple);
    let (arena_b, b) = derive(&robot, ParamMode::Symbolic, MimicMode::Independent);
    assert_eq!(a.joint_names, b.joint_names);
    assert_eq!(arena_a.len(), arena_b.len());
    assert_eq!(a.outputs(), b.outputs());
}
