//! Checks shared by the tests of the shipped robots other than the reference robot's sagittal
//! model (`lateral.rs`, `compass.rs`, `rabbit.rs`): the emitted full model equals the derived
//! expressions, the emitted reduced model of a phase equals [`Compiled::eval_phase`] (what
//! `pdac eval --robot` prints), its d′ = m·g by central differences, and Gauss–Legendre
//! quadrature, an integrator the compiler does not share.

use std::path::Path;

use pdac_codegen::compile::{Compiled, compile_file};
use pdac_runtime::{FullModel, ReducedModel};
use proptest::prelude::*;

use crate::common::root;

/// Compile a shipped spec (a path relative to the workspace root), panicking with its errors.
pub fn compile(spec: &str) -> Compiled {
    compile_file(&root().join(Path::new(spec))).unwrap_or_else(|e| panic!("{e}"))
}

/// |a − b| ≤ tol · max(1, |b|), as a proptest failure.
pub fn close(what: &str, a: f64, b: f64, tol: f64) -> Result<(), TestCaseError> {
    let err = (a - b).abs();
    prop_assert!(
        err <= tol * b.abs().max(1.0),
        "{what}: {a} vs {b} (difference {err:e}, tolerance {tol:e})"
    );
    Ok(())
}

/// The emitted full model against the derived expressions at (q, q̇), relative 1e-12.
pub fn check_full<const N: usize>(
    c: &Compiled,
    robot: &impl FullModel<N>,
    q: &[f64; N],
    qd: &[f64; N],
) -> Result<(), TestCaseError> {
    let want = c.dynamics.evaluator(c.arena()).eval(q, qd).unwrap();
    let (m, g, cq) = (
        robot.mass_matrix(q),
        robot.gravity(q),
        robot.coriolis(q, qd),
    );
    for i in 0..N {
        for j in 0..N {
            close(
                &format!("M[{i}][{j}]"),
                m[i][j],
                want.mass_matrix[i][j],
                1e-12,
            )?;
        }
        close(&format!("G[{i}]"), g[i], want.gravity[i], 1e-12)?;
        close(&format!("C[{i}]"), cq[i], want.coriolis[i], 1e-12)?;
    }
    Ok(())
}

/// The emitted reduced model of `phase` against `Compiled::eval_phase` at θ (relative 1e-12 for
/// m, g, q, q′; 1e-10 for d), and d′ = m·g by central differences.
pub fn check_phase<const N: usize, P: ReducedModel<N>>(
    c: &Compiled,
    phase: &str,
    ph: &P,
    theta: f64,
) -> Result<(), TestCaseError> {
    let p = &c.eval_phase(phase, &[theta]).unwrap()[0];
    close("m", ph.m(theta), p.m, 1e-12)?;
    close("g", ph.g(theta), p.g, 1e-12)?;
    close("d", ph.d(theta), p.d, 1e-10)?;
    let (q, dq) = (ph.q(theta), ph.dq_dtheta(theta));
    for k in 0..N {
        close(&format!("q[{k}]"), q[k], p.q[k], 1e-12)?;
        close(&format!("dq[{k}]"), dq[k], p.dq_dtheta[k], 1e-12)?;
    }
    // Central differences, inside the range (a Chebyshev d is defined on it only).
    let (lo, hi) = ph.range();
    let h = 1e-5 * (hi - lo);
    let t = theta.clamp(lo + h, hi - h);
    let fd = (ph.d(t + h) - ph.d(t - h)) / (2.0 * h);
    let mg = ph.m(t) * ph.g(t);
    prop_assert!(
        (fd - mg).abs() < 1e-6 * mg.abs().max(1.0),
        "d' = {fd} vs m g = {mg} at {t}"
    );
    Ok(())
}

/// θ at the fraction `s` ∈ [0, 1] of a range.
pub fn at(range: (f64, f64), s: f64) -> f64 {
    range.0 + s * (range.1 - range.0)
}

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1] (Newton on Pₙ from the
/// Chebyshev-like initial guesses; converges to round-off for the n used here).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                // P_n(x) and P_n'(x) by the three-term recurrence.
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// ∫ₐᵇ f by composite Gauss–Legendre: `panels` panels of the rule `rule`.
pub fn quadrature(
    f: impl Fn(f64) -> f64,
    (a, b): (f64, f64),
    rule: &[(f64, f64)],
    panels: usize,
) -> f64 {
    let h = (b - a) / panels as f64;
    (0..panels)
        .map(|k| {
            let (lo, hi) = (a + k as f64 * h, a + (k + 1) as f64 * h);
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            rule.iter()
                .map(|&(x, w)| w * f(mid + half * x))
                .sum::<f64>()
                * half
        })
        .sum()
}

/// The emitted d − d(θ₀) against the quadrature of the emitted m·g from θ₀ at each θ of `thetas`;
/// returns the largest difference.
pub fn d_against_quadrature<const N: usize, P: ReducedModel<N>>(
    ph: &P,
    theta0: f64,
    thetas: &[f64],
) -> f64 {
    let rule = gauss_legendre(20);
    thetas
        .iter()
        .map(|&t| {
            let q = quadrature(|x| ph.m(x) * ph.g(x), (theta0, t), &rule, 8);
            (ph.d(t) - ph.d(theta0) - q).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn gauss_legendre_is_exact_for_polynomials() {
    let rule = gauss_legendre(20);
    let w: f64 = rule.iter().map(|&(_, w)| w).sum();
    assert!((w - 2.0).abs() < 1e-14, "{w}");
    // Degree 39 is exact; ∫₀¹ x³⁹ = 1/40, and ∫ cos on [0, 1] to round-off.
    let q = quadrature(|x| x.powi(39), (0.0, 1.0), &rule, 1);
    assert!((q - 1.0 / 40.0).abs() < 1e-15, "{q}");
    let q = quadrature(f64::cos, (0.0, 1.0), &rule, 3);
    assert!((q - 1f64.sin()).abs() < 1e-15, "{q}");
}
