//! The pdac compiler: from a URDF and an interlocking spec to the robot's dynamics, derived
//! symbolically, reduced to PDAC's one degree of freedom and emitted as allocation-free Rust.
//!
//! The pipeline, one module a stage, in order:
//!
//! 1. [`input`] reads files (regular files only, bounded);
//! 2. [`urdf`] is the front end: the pre-scan, strict about what the dynamics reads and
//!    tolerant about the rest, then the validated tree of [`model`]; [`spec`] parses the
//!    interlocking spec;
//! 3. [`dynamics`] derives M(q), G(q), C(q,q̇)q̇, link points and their Jacobians on [`sym`], the
//!    computer-algebra core;
//! 4. [`compile`] is the one entry point of the pipeline ([`compile::compile`]): it checks the
//!    spec against the robot and runs [`reduce`] (M(θ), G(θ), Eqs. 7-8) and [`integrate`]
//!    (D(θ), Eqs. 9-11) on each phase; every refusal is a typed diagnostic of [`diagnostics`],
//!    located in the spec or in the URDF;
//! 5. [`reduced_impact`] derives each phase's foot-contact maps and [`walker`] the robot
//!    contract's parts (contact points, centre of mass, the full rigid impact on the extended
//!    model, whose own arena is read through an explicit [`sym::SymbolMap`]);
//! 6. `lower` (internal) turns expressions into straight-line programs: common-subexpression
//!    elimination, scheduling and operation counts, in a working copy of the model's arena;
//! 7. [`emit`] prints those programs as Rust, one module an artefact (parameters, full model,
//!    precomputed forms, contact points, impact maps, phases, robot contracts), and formats the
//!    file; [`build`] runs the whole pipeline (`generate`, and the build.rs
//!    [`build::Builder`]); [`report`] prints what was derived, for review.
//!
//! The expressions of a model live in one arena ([`sym::Arena`]), whose canonical form's
//! settings are fixed when it is made ([`sym::Arena::with_flatten_limit`]).
//!
//! [`testing`] holds what is not a stage: the numeric oracle of the impact maps and the
//! synthetic robots of the benchmarks and tests.
//!
//! # Example
//!
//! A URDF to its dynamics, and the dynamics evaluated: a point mass of 2 kg on a massless rod of
//! 1 m, where M = m l² and G = −m g l sin q.
//!
//! ```
//! use pdac_codegen::dynamics::{Dynamics, Options};
//! use pdac_codegen::sym::Arena;
//!
//! let urdf = r#"<robot name="pendulum"><link name="world"/>
//!   <link name="bob"><inertial><origin xyz="0 0 -1"/><mass value="2"/>
//!     <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
//!   <joint name="swing" type="continuous"><parent link="world"/><child link="bob"/>
//!     <axis xyz="0 1 0"/></joint></robot>"#;
//! let robot = pdac_codegen::parse_urdf(urdf)?;
//! let mut arena = Arena::new();
//! let dynamics = Dynamics::derive(&mut arena, &robot, &Options::default());
//! let state = dynamics.evaluator(&arena).eval(&[0.3], &[0.0])?;
//! assert!((state.mass_matrix[0][0] - 2.0).abs() < 1e-12);
//! assert!((state.gravity[0] + 2.0 * 9.81 * 0.3f64.sin()).abs() < 1e-12);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![deny(missing_docs)]

// The stages in pipeline order, a group for each item of the list above (1 and 2 together).
pub mod input;
pub mod model;
pub mod spec;
pub mod urdf;

pub mod dynamics;
pub mod sym;

pub mod compile;
pub mod diagnostics;
pub mod integrate;
pub mod reduce;

pub mod reduced_impact;
pub mod walker;

mod lower;

pub mod build;
pub mod emit;
pub mod report;

pub mod testing;

pub use dynamics::{Dynamics, ParamMode};
pub use model::Robot;
pub use urdf::{
    InertiaPolicy, UrdfError, UrdfOptions, load_urdf, load_urdf_with, parse_urdf, parse_urdf_with,
};
