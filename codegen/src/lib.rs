//! The pdac compiler: from a URDF and an interlocking spec to the robot's dynamics, derived
//! symbolically, reduced to PDAC's one degree of freedom and emitted as allocation-free Rust.
//!
//! The pipeline, one module a stage, in order, each with what it takes and returns (`A` is the
//! pipeline's one [`sym::Arena`]):
//!
//! 1. [`input`]: a path → its text (regular files only, bounded);
//! 2. the front end: [`urdf`] → [`Robot`] (the validated tree of [`model`]), [`spec`] → a spec;
//! 3. [`dynamics`]: `&mut A`, `&Robot` → [`Dynamics`], the ids of M(q), G(q), C(q,q̇)q̇, …;
//! 4. [`reduce`], [`integrate`]: `&mut A`, `&Dynamics`, interlock → [`reduce::Reduced`], Eqs. 7-11;
//! 5. [`compile`], the driver: spec → [`compile::Compiled`] (owns `A`) or [`diagnostics`], via 3-4;
//! 6. [`walker`], [`reduced_impact`]: `Compiled` (by value) → [`walker::Walking`] (owns `A` on);
//! 7. `lower` (internal): expressions → straight-line programs (CSE, scheduling, counts);
//! 8. [`emit`]: [`emit::EmitInput`] (by value, with `A`) → the module's text; [`build`] runs 5-8.
//!
//! Who owns what: the expressions live in one arena ([`sym`] is the computer-algebra core),
//! append-only, whose canonical form's settings are fixed when it is made
//! ([`sym::Arena::with_flatten_limit`]). [`compile::compile`] makes it and lends `&mut A` to
//! each stage in turn; a stage's output ([`Dynamics`], [`reduce::Reduced`],
//! [`compile::CompiledPhase`]) holds only ids, and no stage writes into another's output.
//! [`compile::Compiled`] owns the arena at the end and shows it read-only
//! ([`compile::Compiled::arena`]); the walking stage takes the compiled robot over, adds its
//! expressions (the rigid impact's extended model lives in an arena of its own, matched to the
//! main one by an explicit [`sym::SymbolMap`]) and hands it on in [`walker::Walking`]; emission
//! consumes the arenas it lowers in (lowering adds the nodes of expanded compound angles).
//! [`report`] prints what was derived, for review, from a copy. Used alone,
//! [`Dynamics::derive`] builds into the caller's arena, as in the example below.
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
