//! The reduced model against the full model under the constraint: the full M, C, G (CRBA and
//! RNEA) with the interlock enforced exactly — the active joints' torques are whatever keeps
//! q = f(θ), the passive joint's is zero (Eq. 1) — give the passive row
//!
//!   M₁(q) (f′(θ) θ̈ + f″(θ) θ̇²) + (C(q, q̇) q̇)₁ − G₁(q) = 0,
//!
//! an ODE for θ alone that uses none of the reduction. Integrated over a step with RK4, it must
//! follow θ̇ = F(θ) (Eq. 11): the PDAC constant C = ½(M(θ)θ̇)² − D(θ) (Eq. 40) stays constant.

use pdac_codegen::compile::{Compiled, compile};
use pdac_codegen::spec::parse_spec;
use pdac_codegen::sym::{Tape, default_values};

use crate::common::root;

struct Plant {
    c: Compiled,
    full: pdac_codegen::dynamics::Evaluator,
    /// f(θ), f′(θ), f″(θ).
    interlock: Tape,
}

impl Plant {
    fn new(c: Compiled) -> Plant {
        let r = &c.phases[0].reduced;
        let mut outs = r.q.clone();
        outs.extend(&r.dq);
        outs.extend(&r.ddq);
        let interlock = Tape::new(c.arena(), &outs);
        let full = c.dynamics.evaluator(c.arena());
        Plant { c, full, interlock }
    }

    /// θ̈ from the passive row of the full model.
    fn accel(&mut self, theta: f64, theta_dot: f64) -> f64 {
        let n = self.c.dynamics.dof();
        let mut v = default_values(self.c.arena());
        v[self.c.theta.index()] = Some(theta);
        let f = self.interlock.eval(&v).expect("finite");
        let (q, dq, ddq) = (&f[..n], &f[n..2 * n], &f[2 * n..]);
        let qd: Vec<f64> = dq.iter().map(|d| d * theta_dot).collect();
        let s = self.full.eval(q, &qd).expect("finite");
        let p = self.c.passive;
        let m1 = &s.mass_matrix[p];
        let m1_dq: f64 = m1.iter().zip(dq).map(|(a, b)| a * b).sum();
        let m1_ddq: f64 = m1.iter().zip(ddq).map(|(a, b)| a * b).sum();
        (s.gravity[p] - s.coriolis[p] - m1_ddq * theta_dot * theta_dot) / m1_dq
    }

    fn pdac_constant(&self, theta: f64, theta_dot: f64) -> f64 {
        let pt = &self
            .c
            .eval_phase(&self.c.phases[0].name, &[theta])
            .expect("in range")[0];
        0.5 * (pt.m * theta_dot).powi(2) - pt.d
    }
}

/// Integrate one step from θ = −0.15 with θ̇ = 1 until θ = 0.15 (or 1.5 s) by RK4; return the
/// largest drift of C relative to its start.
fn drift(c: Compiled) -> (f64, f64) {
    let mut plant = Plant::new(c);
    let (mut th, mut w) = (-0.15, 1.0);
    let c0 = plant.pdac_constant(th, w);
    let dt = 5e-4;
    let mut worst = 0.0f64;
    let mut t = 0.0;
    while th < 0.15 && t < 1.5 {
        let k1 = (w, plant.accel(th, w));
        let k2 = (
            w + 0.5 * dt * k1.1,
            plant.accel(th + 0.5 * dt * k1.0, w + 0.5 * dt * k1.1),
        );
        let k3 = (
            w + 0.5 * dt * k2.1,
            plant.accel(th + 0.5 * dt * k2.0, w + 0.5 * dt * k2.1),
        );
        let k4 = (w + dt * k3.1, plant.accel(th + dt * k3.0, w + dt * k3.1));
        th += dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        w += dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        t += dt;
        worst = worst.max((plant.pdac_constant(th, w) - c0).abs());
    }
    assert!(th >= 0.15, "the step did not finish: θ = {th} after {t} s");
    (worst, c0)
}

#[test]
fn paper_interlock_conserves_the_pdac_constant() {
    let c =
        pdac_codegen::compile::compile_file(&root().join("robots/gorilla2/sagittal.toml")).unwrap();
    let (worst, c0) = drift(c);
    eprintln!("paper interlock: C = {c0}, largest drift over the step {worst:e}");
    assert!(worst < 1e-9, "C drifted by {worst:e}");
}

/// A non-affine interlock (θ₂ = 2θ + θ³/2, θ₃ = θ − θ²): f″ ≠ 0 exercises the f″θ̇² term, and
/// sin(θ₁ + γ − θ₃) = sin(γ + θ²) puts M·G outside the normal form, so D is the Chebyshev
/// expansion.
#[test]
fn polynomial_interlock_conserves_the_pdac_constant() {
    let text = std::fs::read_to_string(root().join("robots/gorilla2/sagittal.toml")).unwrap();
    let text = text
        .replace(
            "hip_swing = \"2*theta\"",
            "hip_swing = \"2*theta + 0.5*theta^3\"",
        )
        .replace("hip_trunk = \"theta\"", "hip_trunk = \"theta - theta^2\"");
    assert!(text.contains("theta^3") && text.contains("theta^2"));
    let spec = parse_spec(&text, Some(&root().join("robots/gorilla2/sagittal.toml"))).unwrap();
    let c = compile(spec, &[]).unwrap_or_else(|e| panic!("{e}"));
    assert!(matches!(
        c.phases[0].reduced.d,
        pdac_codegen::integrate::Antiderivative::Chebyshev(_)
    ));
    let (worst, c0) = drift(c);
    eprintln!("polynomial interlock: C = {c0}, largest drift over the step {worst:e}");
    assert!(worst < 1e-9, "C drifted by {worst:e}");
}
