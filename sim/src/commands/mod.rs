//! One module a subcommand.

pub mod codegen;
pub mod derive;
pub mod design;
pub mod eval;
pub mod study;
pub mod walk;
pub mod walk3d;
