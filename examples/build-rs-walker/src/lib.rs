//! An example of pdac used from a build script: `build.rs` compiles `robot/walker.toml` (a
//! kneeless point-foot walker that is not one of pdac's shipped robots) with
//! [`pdac_codegen::build::Builder`](https://docs.rs/pdac-codegen), and the emitted module is
//! included here from `OUT_DIR`. The crate itself depends on `pdac-runtime` only.
//!
//! ```
//! use pdac_example_build_rs::walker::Robot;
//! use pdac_runtime::{FullModel, ReducedModel};
//!
//! let robot = Robot::default();
//! let m = robot.mass_matrix(&[0.1, 0.2]);
//! assert!(m[0][0] > 0.0 && m[0][1] == m[1][0]);
//! // The target dynamics at θ = 0.1 for a PDAC constant C = 1: θ̇ = F(θ).
//! assert!(robot.phase_main().f(0.1, 1.0).is_some());
//! ```
//!
//! The emitted robot implements the robot contract `pdac_runtime::Walker`, so the generic
//! simulator walks it through the library: the gait design solves the slope (the spec's
//! `[gait] design = "beta"`) that makes 0.15 m steps every 0.7 s periodic, and the reduced plant
//! walks 25 steps of it. This walker is not mirror-symmetric (θ⁺ = −θ⁻ − spread).
//!
//! ```
//! use pdac_example_build_rs::walker::Robot;
//! use pdac_sim::walk::{Command, PlantKind, WalkOptions, assess, walk};
//!
//! let robot = Robot::default();
//! let cmd = Command::default(); // Tᵈ = 0.7 s, λᵈ = 0.15 m, 25 steps, a 5-step ramp
//! let opts = WalkOptions { design_gamma: true, ..WalkOptions::default() };
//! let w = walk(&robot, PlantKind::Reduced, &cmd, &opts).expect("a periodic gait exists");
//! assert!(w.fell.is_none() && w.steps.len() == 25);
//! assert!(w.design.gamma < 0.0); // downhill
//! let last = w.steps.last().unwrap();
//! assert!((last.step_length - 0.15).abs() < 1e-6 && (last.period - 0.7).abs() < 1e-6);
//! assert!(assess(&w, &opts).reached);
//! ```
#![no_std]
#![deny(missing_docs)]

/// The kneeless walker, as emitted by pdac at build time.
pub mod walker {
    include!(concat!(env!("OUT_DIR"), "/kneeless_walker.rs"));
}
