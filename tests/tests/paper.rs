//! The derived M₁ row and G₁ of the reference robot's sagittal model
//! (`robots/gorilla2/sagittal.urdf`) against the paper's Eqs. (17)-(20), symbolically (equal
//! trigonometric normal forms) and numerically at random configurations.
//!
//! The URDF's parameter names map to the paper's symbols as: m_stance_leg = m₁,
//! cz_stance_leg = a₁, Iyy_stance_leg = J₁, z_hip_swing = z_hip_trunk = l₁, m_swing_leg = m₂,
//! cz_swing_leg = −a₂ (the swing leg's COM hangs below the hip), Iyy_swing_leg = J₂,
//! m_trunk = m₃, cz_trunk = a₃, Iyy_trunk = J₃, pitch_hip_trunk = γ, g = g.

use std::collections::HashMap;

use pdac_codegen::dynamics::{Dynamics, ParamMode};
use pdac_codegen::sym::{Arena, ExprId, Node, SymId, Tape, default_values};
use proptest::prelude::*;

use crate::common::{derive, load, root};

struct Paper {
    arena: Arena,
    d: Dynamics,
    m1: [ExprId; 3],
    g1: ExprId,
}

fn sym(a: &mut Arena, name: &str) -> ExprId {
    let s = a
        .find_symbol(name)
        .unwrap_or_else(|| panic!("no symbol {name}"));
    a.sym(s)
}

/// Eqs. (17)-(20), built from the URDF's symbols.
fn paper() -> Paper {
    let robot = load(&root().join("robots/gorilla2/sagittal.urdf"));
    let (mut arena, d) = derive(&robot, ParamMode::Symbolic);
    let a = &mut arena;
    let [m1, a1, j1] = ["m_stance_leg", "cz_stance_leg", "Iyy_stance_leg"].map(|n| sym(a, n));
    let [m2, cz2, j2] = ["m_swing_leg", "cz_swing_leg", "Iyy_swing_leg"].map(|n| sym(a, n));
    let [m3, a3, j3] = ["m_trunk", "cz_trunk", "Iyy_trunk"].map(|n| sym(a, n));
    let [l1, gamma, g] = ["z_hip_swing", "pitch_hip_trunk", "g"].map(|n| sym(a, n));
    let [t1, t2, t3] = ["q_ankle", "q_hip_swing", "q_hip_trunk"].map(|n| sym(a, n));
    let a2 = a.neg(cz2);
    let p = |a: &mut Arena, fs: &[ExprId]| a.product(fs);
    let two = a.num(2.0);
    let gamma_minus_t3 = a.sub(gamma, t3);
    let cos_g3 = a.cos(gamma_minus_t3);
    let cos_t2 = a.cos(t2);
    let sq = |a: &mut Arena, x| a.pow(x, 2);
    let (a1s, l1s, a2s, a3s) = (sq(a, a1), sq(a, l1), sq(a, a2), sq(a, a3));
    // Eq. (17)
    let m11_terms = [
        j1,
        j2,
        j3,
        p(a, &[m1, a1s]),
        p(a, &[m2, l1s]),
        p(a, &[m2, a2s]),
        {
            let t = p(a, &[two, m2, a2, l1, cos_t2]);
            a.neg(t)
        },
        p(a, &[m3, l1s]),
        p(a, &[m3, a3s]),
        p(a, &[two, m3, a3, l1, cos_g3]),
    ];
    let m11 = a.sum(&m11_terms);
    // Eq. (18)
    let m12_terms = [
        a.neg(j2),
        {
            let t = p(a, &[m2, a2s]);
            a.neg(t)
        },
        p(a, &[m2, a2, l1, cos_t2]),
    ];
    let m12 = a.sum(&m12_terms);
    // Eq. (19)
    let m13_terms = [
        a.neg(j3),
        {
            let t = p(a, &[m3, a3s]);
            a.neg(t)
        },
        {
            let t = p(a, &[m3, a3, l1, cos_g3]);
            a.neg(t)
        },
    ];
    let m13 = a.sum(&m13_terms);
    // Eq. (20)
    let k_terms = [p(a, &[m1, a1]), p(a, &[m2, l1]), p(a, &[m3, l1])];
    let k = a.sum(&k_terms);
    let s1 = a.sin(t1);
    let d21 = a.sub(t2, t1);
    let s21 = a.sin(d21);
    let arg3 = {
        let x = a.add(t1, gamma);
        a.sub(x, t3)
    };
    let s3 = a.sin(arg3);
    let g1_terms = [
        p(a, &[k, g, s1]),
        p(a, &[m2, g, a2, s21]),
        p(a, &[m3, g, a3, s3]),
    ];
    let g1 = a.sum(&g1_terms);
    Paper {
        arena,
        d,
        m1: [m11, m12, m13],
        g1,
    }
}

/// The derived expressions with z_hip_trunk renamed l₁ (= z_hip_swing), as in the paper.
fn derived(p: &mut Paper) -> ([ExprId; 3], ExprId) {
    let a = &mut p.arena;
    let zt: SymId = a.find_symbol("z_hip_trunk").expect("z_hip_trunk");
    let l1 = sym(a, "z_hip_swing");
    let map = HashMap::from([(zt, l1)]);
    let row = p.d.mass_matrix[0].clone();
    let m = a.subs_all(&row, &map);
    let g = a.subs(p.d.gravity[0], &map);
    ([m[0], m[1], m[2]], g)
}

#[test]
fn m1_and_g1_are_eqs_17_to_20_symbolically() {
    let mut p = paper();
    let (m, g) = derived(&mut p);
    for (i, (got, want)) in m.iter().zip(p.m1).enumerate() {
        assert!(
            p.arena.trig_equal(*got, want, 1e-15).expect("small"),
            "M1{} = {} differs from the paper's {}",
            i + 1,
            p.arena.to_text(*got),
            p.arena.to_text(want)
        );
    }
    assert!(
        p.arena.trig_equal(g, p.g1, 1e-15).expect("small"),
        "G1 differs from Eq. (20)"
    );
}

#[test]
fn simplified_m11_has_exactly_the_terms_of_eq_17() {
    // Eq. (17) has ten terms; the normal form of the derived M11 must have the same ten, with
    // no θ₁ and no leftover sin²+cos² pairs.
    let mut p = paper();
    let (m, _) = derived(&mut p);
    let s = p
        .arena
        .simplify_trig(m[0], &Default::default())
        .expect("small");
    let text = p.arena.to_text(s);
    let terms = match p.arena.node(s) {
        Node::Add(ts) => ts.len(),
        _ => 1,
    };
    assert_eq!(terms, 10, "{text}");
    assert!(!text.contains("q_ankle"), "{text}");
    assert!(
        text.contains("cos(pitch_hip_trunk - q_hip_trunk)"),
        "{text}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn m1_and_g1_are_eqs_17_to_20_numerically(
        t1 in -1.5f64..1.5, t2 in -3.0f64..3.0, t3 in -3.0f64..3.0,
    ) {
        let mut p = paper();
        let (m, g) = derived(&mut p);
        let a = &p.arena;
        let outs = [m[0], m[1], m[2], g, p.m1[0], p.m1[1], p.m1[2], p.g1];
        let tape = Tape::new(a, &outs);
        let mut v = default_values(a);
        for (name, x) in [("q_ankle", t1), ("q_hip_swing", t2), ("q_hip_trunk", t3)] {
            v[a.find_symbol(name).unwrap().index()] = Some(x);
        }
        let r = tape.eval(&v).unwrap();
        for i in 0..4 {
            prop_assert!((r[i] - r[i + 4]).abs() <= 1e-12 * r[i + 4].abs().max(1.0), "{} vs {}", r[i], r[i + 4]);
        }
    }
}
