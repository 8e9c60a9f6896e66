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
#![no_std]
#![deny(missing_docs)]

/// The kneeless walker, as emitted by pdac at build time.
pub mod walker {
    include!(concat!(env!("OUT_DIR"), "/kneeless_walker.rs"));
}
