//! One module a subcommand.

pub mod derive;
pub mod eval;
