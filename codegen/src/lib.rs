//! The pdac compiler: from a URDF (and, later, an interlocking spec) to a robot's dynamics,
//! derived symbolically.
//!
//! The stages, each a module: [`urdf`] (front end and validation) → [`model`] (the validated
//! tree) → [`sym`] (the computer-algebra core) → [`dynamics`] (full M(q), G(q), C(q,q̇)q̇ and
//! link-point Jacobians).
#![deny(missing_docs)]

pub mod build;
pub mod compile;
pub mod dynamics;
pub mod emit;
pub mod impact;
pub mod input;
pub mod integrate;
pub mod model;
pub mod reduce;
pub mod reduced_impact;
pub mod report;
pub mod spec;
pub mod sym;
pub mod synthetic;
pub mod urdf;
pub mod walker;

pub use dynamics::{Dynamics, ParamMode};
pub use model::Robot;
pub use urdf::{
    InertiaPolicy, UrdfError, UrdfOptions, load_urdf, load_urdf_with, parse_urdf, parse_urdf_with,
};
