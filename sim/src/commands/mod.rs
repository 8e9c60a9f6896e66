//! One module a subcommand.

pub mod codegen;
pub mod derive;
pub mod eval;
pub mod walk;
