//! `pdac`: the command-line tool of pdac. Today it evaluates and prints what the compiler
//! derives (full dynamics of a URDF, reduced target dynamics of a spec) and emits Rust for a
//! spec; and walks a shipped robot on the reduced or full plant (`pdac walk`).
//!
//! Every command returns a [`CliError`]; `main` prints it on stderr and exits with code 2.

mod args;
mod atomic;
mod commands;
mod plot;
mod plot3d;
mod registry;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A failure of a command, printed on stderr.
#[derive(Debug)]
pub struct CliError(pub String);

impl<E: std::fmt::Display> From<E> for CliError {
    fn from(e: E) -> Self {
        CliError(e.to_string())
    }
}

#[derive(Parser)]
#[command(
    name = "pdac",
    version,
    about = "Compile a robot description into its dynamics and a PDAC walking controller"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Evaluate the derived full dynamics M(q), G(q) and C(q, q̇)q̇ at one state.
    Eval(commands::eval::EvalArgs),
    /// Print the derived equations (full model of a URDF, or the reduced model of a spec).
    Derive(commands::derive::DeriveArgs),
    /// Compile a spec and write the emitted Rust module.
    Codegen(commands::codegen::CodegenArgs),
    /// The gait design of a command (T^d, lambda^d): C^d and the trunk lean of a periodic gait.
    Design(commands::design::DesignArgs),
    /// Walk a shipped robot on the reduced or the full plant: robots/gorilla2 in 3-D, or a
    /// sagittal model alone.
    Walk(commands::walk::WalkArgs),
    /// Robustness studies on the full plant (model error, sensing, pushes, stability), paper
    /// and exact impact gains side by side; `merge` joins shards.
    Study(commands::study::StudyArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Eval(a) => commands::eval::run(&a),
        Command::Derive(a) => commands::derive::run(&a),
        Command::Codegen(a) => commands::codegen::run(&a),
        Command::Design(a) => commands::design::run(&a),
        Command::Walk(a) => commands::walk::run(&a),
        Command::Study(a) => commands::study::run(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError(msg)) => {
            eprintln!("error: {}", commands::terminal_text(&msg));
            ExitCode::from(2)
        }
    }
}
