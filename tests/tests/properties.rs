//! Properties of the derived full dynamics at random states, each against an oracle that is
//! not the derivation itself: finite differences of the potential and of M, the Lagrangian
//! identity for C(q, q̇)q̇, Cholesky for positive definiteness, finite differences of link
//! positions for their Jacobians.

use nalgebra::DMatrix;
use pdac_codegen::dynamics::{Dynamics, ParamMode};
use pdac_codegen::sym::{Arena, ExprId, Tape, default_values};
use proptest::prelude::*;

use crate::common::{derive, golden, load, root};

/// A derived model and its arena (the model's fields read through it).
struct Model {
    arena: Arena,
    d: Dynamics,
}

impl std::ops::Deref for Model {
    type Target = Dynamics;
    fn deref(&self) -> &Dynamics {
        &self.d
    }
}

fn model((arena, d): (Arena, Dynamics)) -> Model {
    Model { arena, d }
}

/// Robots and a link point on each, for the Jacobian check.
fn robots() -> Vec<(Model, &'static str, [f64; 3])> {
    let specs: [(std::path::PathBuf, &str, [f64; 3]); 4] = [
        (
            root().join("robots/gorilla2/sagittal.urdf"),
            "swing_foot",
            [0.0, 0.0, 0.0],
        ),
        (golden("chain6.urdf"), "link6", [0.1, -0.05, 0.2]),
        (golden("pend5.urdf"), "link5", [0.0, 0.0, 0.3]),
        (
            root().join("tests/data/tree/tree.urdf"),
            "right_toe",
            [0.05, 0.01, 0.0],
        ),
    ];
    specs
        .into_iter()
        .map(|(path, link, off)| (model(derive(&load(&path), ParamMode::Symbolic)), link, off))
        .collect()
}

/// Evaluate expressions at q (and q̇) with parameters at their defaults.
fn eval(d: &Model, es: &[ExprId], q: &[f64], qd: &[f64]) -> Vec<f64> {
    let tape = Tape::new(&d.arena, es);
    let mut v = default_values(&d.arena);
    for (s, x) in d.q.iter().zip(q) {
        v[s.index()] = Some(*x);
    }
    for (s, x) in d.qd.iter().zip(qd) {
        v[s.index()] = Some(*x);
    }
    tape.eval(&v).expect("finite")
}

fn mass(d: &Model, q: &[f64]) -> DMatrix<f64> {
    let n = d.dof();
    let flat: Vec<ExprId> = d.mass_matrix.iter().flatten().copied().collect();
    DMatrix::from_row_slice(n, n, &eval(d, &flat, q, &[]))
}

fn shifted(q: &[f64], dir: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(dir).map(|(a, b)| a + h * b).collect()
}

fn unit(n: usize, k: usize) -> Vec<f64> {
    (0..n).map(|i| if i == k { 1.0 } else { 0.0 }).collect()
}

fn state(n: usize, seed: &[f64]) -> (Vec<f64>, Vec<f64>) {
    // Deterministic spread of the random seed numbers over q ∈ (−1.5, 1.5), q̇ ∈ (−2, 2).
    let q = (0..n)
        .map(|i| 1.5 * (seed[i % seed.len()] * (i as f64 + 1.3)).sin())
        .collect();
    let qd = (0..n)
        .map(|i| 2.0 * (seed[(i + 1) % seed.len()] * (i as f64 + 2.1)).cos())
        .collect();
    (q, qd)
}

const H: f64 = 1e-5;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(seed in prop::collection::vec(-3.0f64..3.0, 3)) {
        for (d, _, _) in robots() {
            let (q, _) = state(d.dof(), &seed);
            let m = mass(&d, &q);
            prop_assert!((&m - m.transpose()).amax() == 0.0);
            prop_assert!(m.clone().cholesky().is_some(), "M not positive definite at {q:?}: {m}");
        }
    }

    #[test]
    fn gravity_is_minus_gradient_of_potential(seed in prop::collection::vec(-3.0f64..3.0, 3)) {
        for (mut d, _, _) in robots() {
            let n = d.dof();
            let (q, _) = state(n, &seed);
            let g = eval(&d, &d.gravity, &q, &[]);
            // Finite differences of V.
            for k in 0..n {
                let e = unit(n, k);
                let vp = eval(&d, &[d.potential], &shifted(&q, &e, H), &[])[0];
                let vm = eval(&d, &[d.potential], &shifted(&q, &e, -H), &[])[0];
                let fd = -(vp - vm) / (2.0 * H);
                prop_assert!((g[k] - fd).abs() <= 1e-6 * fd.abs().max(1.0), "G[{k}] {} vs FD {fd}", g[k]);
            }
            // Symbolic differentiation of V.
            let Model { arena, d: dynamics } = &mut d;
            let dv: Vec<ExprId> = dynamics.q.iter().map(|&s| arena.diff(dynamics.potential, s)).collect();
            let dv = eval(&d, &dv, &q, &[]);
            for k in 0..n {
                prop_assert!((g[k] + dv[k]).abs() <= 1e-10 * g[k].abs().max(1.0));
            }
        }
    }

    /// C(q, q̇)q̇ = Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q (Lagrange's equations), with Ṁ and the gradient by
    /// central differences; and q̇ᵀ(Ṁ − 2C)q̇ = 0 follows.
    #[test]
    fn coriolis_follows_from_the_mass_matrix(seed in prop::collection::vec(-3.0f64..3.0, 3)) {
        for (d, _, _) in robots() {
            let n = d.dof();
            let (q, qd) = state(n, &seed);
            let c = eval(&d, &d.coriolis, &q, &qd);
            let v = nalgebra::DVector::from_column_slice(&qd);
            let mdot = (mass(&d, &shifted(&q, &qd, H)) - mass(&d, &shifted(&q, &qd, -H))) / (2.0 * H);
            let mut want = &mdot * &v;
            for k in 0..n {
                let e = unit(n, k);
                let mp = mass(&d, &shifted(&q, &e, H));
                let mm = mass(&d, &shifted(&q, &e, -H));
                let dk = (v.dot(&(&mp * &v)) - v.dot(&(&mm * &v))) / (2.0 * H);
                want[k] -= 0.5 * dk;
            }
            for k in 0..n {
                prop_assert!((c[k] - want[k]).abs() <= 1e-6 * want[k].abs().max(1.0), "C[{k}] {} vs {}", c[k], want[k]);
            }
            let power: f64 = (0..n).map(|k| qd[k] * c[k]).sum();
            let half_mdot = 0.5 * v.dot(&(&mdot * &v));
            prop_assert!((power - half_mdot).abs() <= 1e-6 * half_mdot.abs().max(1.0));
        }
    }

    #[test]
    fn point_jacobian_matches_finite_differences(seed in prop::collection::vec(-3.0f64..3.0, 3)) {
        for (mut d, link, off) in robots() {
            let n = d.dof();
            let (q, _) = state(n, &seed);
            let p = d.d.link_point(&mut d.arena, link, off).expect("link exists");
            let j = d.d.jacobian(&mut d.arena, p);
            let jflat: Vec<ExprId> = j.iter().flatten().copied().collect();
            let jv = eval(&d, &jflat, &q, &[]);
            for k in 0..n {
                let e = unit(n, k);
                let pp = eval(&d, &p, &shifted(&q, &e, H), &[]);
                let pm = eval(&d, &p, &shifted(&q, &e, -H), &[]);
                for r in 0..3 {
                    let fd = (pp[r] - pm[r]) / (2.0 * H);
                    prop_assert!((jv[r * n + k] - fd).abs() <= 1e-7, "J[{r}][{k}] {} vs {fd}", jv[r * n + k]);
                }
            }
        }
    }
}

#[test]
fn unknown_link_point_is_an_error() {
    let (mut arena, d) = derive(&load(&golden("pend2.urdf")), ParamMode::Numeric);
    let e = d
        .link_point(&mut arena, "no_such_link", [0.0; 3])
        .unwrap_err();
    assert!(e.to_string().contains("no_such_link"));
}

#[test]
fn swing_foot_is_where_the_paper_puts_it() {
    // Fig. 3: the swing foot is l₂ below the hip along the swing leg, whose absolute angle is
    // θ₁ − θ₂; the hip is l₁ up the stance leg at angle θ₁.
    let mut d = model(derive(
        &load(&root().join("robots/gorilla2/sagittal.urdf")),
        ParamMode::Symbolic,
    ));
    let p =
        d.d.link_point(&mut d.arena, "swing_foot", [0.0; 3])
            .expect("swing_foot");
    let (t1, t2) = (0.2, 0.5);
    let r = eval(&d, &p, &[t1, t2, 0.1], &[]);
    let (l1, l2) = (0.5, 0.5);
    let want_x = l1 * f64::sin(t1) - l2 * f64::sin(t1 - t2);
    let want_z = l1 * f64::cos(t1) - l2 * f64::cos(t1 - t2);
    assert!(
        (r[0] - want_x).abs() < 1e-14 && r[1].abs() < 1e-14 && (r[2] - want_z).abs() < 1e-14,
        "{r:?}"
    );
}
