//! `pdac-runtime`: what emitted robot code implements and what it needs, without `std` and
//! without allocation.
//!
//! - [`model`]: the traits of an emitted robot — the full model (M(q), G(q), C(q,q̇)q̇) and the
//!   reduced target dynamics of PDAC (M(θ), G(θ), D(θ), F(θ) = √(2(D + C))/M, paper Eqs. 7-12);
//! - [`walker`]: the robot contract — everything the controller and the plants need of a
//!   walking robot (full model, reduced phase, impact maps, contacts, centre of mass, θ of q,
//!   parameters by name), emitted for every spec;
//! - [`lateral_walker`]: the lateral robot contract — a lateral model in the form of the
//!   Collision Inverted Pendulum Model (phases A and B, the step's parameters), emitted for every
//!   spec of that form;
//! - [`math`]: `sin`, `cos`, `sqrt` for `no_std` code (from `libm`), and Chebyshev evaluation;
//! - [`linalg`]: a fixed-size linear solve (the rigid impact's contact system);
//! - [`cipm`]: the lateral pendulum's foot-contact map (Eqs. 63-67);
//! - [`lateral`]: the lateral PDAC controller: Eqs. 57-62, Δl (Eqs. 68-69), φ₀ᵈ(Tᵈ) (Eqs. 70-71);
//! - [`coupling`]: the foot-width adjustment ε that gives the lateral motion the sagittal
//!   period (Eqs. 72-77);
//! - [`sagittal`]: the sagittal PDAC controller's equations — desired joint velocities
//!   (Eqs. 13-16, 33-35), the constant after an impact (Eq. 40), the period (Eq. 49), the
//!   desired constant (Eqs. 43-46, exact and Taylor), the gait design (Eqs. 44-45 for C and γ),
//!   step-length stabilisation (Eqs. 47-48) — with [`quadrature`] for integrals with
//!   inverse-square-root endpoints and [`roots`] (Brent) beneath them.
//!
//! - [`controller`]: the sagittal controller as a state machine over the robot contract (the
//!   ramp, the stabiliser, the servo law; Fig. 9's order at each contact), with the loop a robot
//!   runs;
//! - [`servo`]: the computed-torque servo that holds the interlock from the full model (the
//!   alternative to the paper's velocity servos).
//!
//! The simulator that runs them is `pdac-sim`.
//!
//! # Example
//!
//! A reduced model written by hand instead of emitted: the linearised inverted pendulum of unit
//! inertia, M = 1 and G = θ, so D = ∫MG = θ²/2 and F(θ) = √(θ² + 2C). A step from −b to b then
//! lasts T = ∫dθ/F = 2 asinh(b/√(2C)) (Eq. 49 in closed form), which the controller's quadrature
//! reproduces.
//!
//! ```
//! use pdac_runtime::{ReducedModel, sagittal};
//!
//! struct Pendulum;
//! impl ReducedModel<1> for Pendulum {
//!     fn range(&self) -> (f64, f64) { (-1.0, 1.0) }
//!     fn m(&self, _theta: f64) -> f64 { 1.0 }
//!     fn g(&self, theta: f64) -> f64 { theta }
//!     fn d(&self, theta: f64) -> f64 { 0.5 * theta * theta }
//!     fn q(&self, theta: f64) -> [f64; 1] { [theta] }
//!     fn dq_dtheta(&self, _theta: f64) -> [f64; 1] { [1.0] }
//!     fn d2q_dtheta2(&self, _theta: f64) -> [f64; 1] { [0.0] }
//! }
//!
//! let (c, b) = (0.02, 0.15);
//! // θ̇ = F(θ) on the way, and the PDAC constant of that state is C again (Eqs. 10-12).
//! let v = Pendulum.f(0.1, c).unwrap();
//! assert!((Pendulum.pdac_constant(0.1, v) - c).abs() < 1e-15);
//! let t = sagittal::period(&Pendulum, c, -b, b)?;
//! assert!((t - 2.0 * (b / (2.0 * c).sqrt()).asinh()).abs() < 1e-10);
//! # Ok::<(), pdac_runtime::sagittal::SagittalError>(())
//! ```
#![no_std]
#![deny(missing_docs)]

pub mod cipm;
pub mod controller;
pub mod coupling;
pub mod lateral;
pub mod lateral_walker;
pub mod linalg;
pub mod math;
pub mod model;
pub mod quadrature;
pub mod roots;
pub mod sagittal;
pub mod servo;
pub mod walker;

pub use lateral_walker::{LateralWalker, Precompute};
pub use model::{FullModel, ReducedModel, RigidImpact};
pub use walker::{ImpactMaps, ParameterError, Walker};
