//! `pdac-runtime`: what emitted robot code implements and what it needs, without `std` and
//! without allocation.
//!
//! - [`model`]: the traits of an emitted robot — the full model (M(q), G(q), C(q,q̇)q̇) and the
//!   reduced target dynamics of PDAC (M(θ), G(θ), D(θ), F(θ) = √(2(D + C))/M, paper Eqs. 7-12);
//! - [`math`]: `sin`, `cos`, `sqrt` for `no_std` code (from `libm`), and Chebyshev evaluation;
//! - [`linalg`]: a fixed-size linear solve (the rigid impact's contact system);
//! - [`cipm`]: the lateral pendulum's foot-contact map (Eqs. 63-67).
//!
//! The PDAC controller (desired joint velocities, PDAC constant, step-length stabilisation,
//! lateral CIPM and coupling, paper Eqs. 13-77) arrives with issues 4 and 5.
#![no_std]
#![deny(missing_docs)]

pub mod cipm;
pub mod linalg;
pub mod math;
pub mod model;

pub use model::{FullModel, ReducedModel, RigidImpact};
