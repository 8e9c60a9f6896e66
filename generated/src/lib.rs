//! `pdac-generated`: the code pdac emits for each robot shipped in `robots/`, one module a
//! robot, committed and reviewed. Regenerate with `pdac codegen` (the command is in each
//! module's header); the test `generated_code_is_fresh` in `pdac-tests` fails when a module is
//! stale, and rewrites it when run outside CI.
//!
//! ```
//! use pdac_runtime::{FullModel, ReducedModel};
//! use pdac_generated::gorilla2_sagittal::{PhaseMain, Robot};
//!
//! // The full model at a state, and the reduced phase on the interlock (Eqs. 7-12).
//! let (m, g, c) = Robot::default().dynamics(&[0.1, 0.2, 0.1], &[1.0, 2.0, 1.0]);
//! assert!(m[0][0] > 0.0 && g[0].is_finite() && c[0].is_finite());
//! let phase = PhaseMain::default();
//! let q = phase.q(0.1);
//! assert_eq!(q[1], 0.2); // the swing hip: f₂(θ) = 2θ (Eq. 23)
//! assert!(phase.f(0.0, 1.8).is_some_and(|v| v > 0.0));
//! ```
#![no_std]
#![deny(missing_docs)]

// Emitted code is formatted by prettyplease, and the staleness test compares it byte for byte.
#[rustfmt::skip]
pub mod gorilla2_sagittal;
#[rustfmt::skip]
pub mod gorilla2_lateral;
#[rustfmt::skip]
pub mod compass;
#[rustfmt::skip]
pub mod rabbit;
