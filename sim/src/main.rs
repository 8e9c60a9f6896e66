//! `pdac`: the command-line tool of pdac. Today it evaluates and prints what the compiler
//! derives (full dynamics of a URDF, reduced target dynamics of a spec) and emits Rust for a
//! spec; and walks a shipped robot on the reduced or full plant (`pdac walk`).
//!
//! Every command returns a [`CliError`]; `main` prints it on stderr, once, and exits with code 2.

mod args;
mod atomic;
mod commands;
mod plot;
mod plot3d;
mod plot_spatial;
mod registry;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A failure of a command, printed on stderr once, by `main` ([`CliError::render`]).
#[derive(Debug)]
pub enum CliError {
    /// A message of the command line itself (a flag's value, a file it cannot write).
    Message(String),
    /// The compiler refused a spec or its URDF: each diagnostic is shown with the offending
    /// line of its file underlined.
    Compile(Box<pdac_codegen::diagnostics::Diagnostics>),
    /// Any other error, with its sources.
    Other(Box<dyn std::error::Error + Send + Sync>),
}

impl CliError {
    /// A message of the command line.
    pub fn msg(message: impl Into<String>) -> CliError {
        CliError::Message(message.into())
    }

    /// What `main` prints on stderr: `error: …` a problem, and for the compiler's diagnostics
    /// the offending line of the spec or the URDF, underlined (codespan-reporting), every
    /// control character from the input escaped ([`commands::terminal_text`]).
    pub fn render(&self) -> String {
        match self {
            CliError::Message(m) => format!("error: {}\n", commands::terminal_text(m)),
            CliError::Other(e) => {
                let mut out = format!("error: {}\n", commands::terminal_text(&e.to_string()));
                for cause in causes(e.as_ref()) {
                    out.push_str(&format!(
                        "  caused by: {}\n",
                        commands::terminal_text(&cause)
                    ));
                }
                out
            }
            CliError::Compile(d) => commands::terminal_text(&commands::render_diagnostics(d)),
        }
    }
}

/// The messages of an error's sources ([`std::error::Error::source`]), outermost first, each
/// one left out where the message before it already says it (an error that prints its source
/// with `{0}` would otherwise show it twice).
fn causes(e: &(dyn std::error::Error + 'static)) -> Vec<String> {
    let mut said = e.to_string();
    let mut out = Vec::new();
    let mut next = e.source();
    while let Some(cause) = next {
        let message = cause.to_string();
        if !said.contains(&message) {
            out.push(message.clone());
        }
        said = message;
        next = cause.source();
    }
    out
}

/// The error's message, without location snippets (the message of a [`CliError::Message`], the
/// compiler's diagnostics one a line, another error's `Display`).
impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CliError::Message(m) => f.write_str(m),
            CliError::Compile(d) => d.fmt(f),
            CliError::Other(e) => e.fmt(f),
        }
    }
}

/// Keeps the error as it is: the compiler's diagnostics (or a spec's errors, which are
/// diagnostics of the spec alone) to be rendered with their files, anything else with its
/// sources.
impl<E: std::error::Error + Send + Sync + 'static> From<E> for CliError {
    fn from(e: E) -> Self {
        use pdac_codegen::diagnostics::Diagnostics;
        let e: Box<dyn std::error::Error + Send + Sync> = Box::new(e);
        let e = match e.downcast::<Diagnostics>() {
            Ok(d) => return CliError::Compile(d),
            Err(e) => e,
        };
        let e = match e.downcast::<pdac_codegen::build::BuildError>() {
            Ok(b) => {
                return match *b {
                    pdac_codegen::build::BuildError::Compile(d) => CliError::Compile(Box::new(d)),
                    other => CliError::Other(Box::new(other)),
                };
            }
            Err(e) => e,
        };
        match e.downcast::<pdac_codegen::spec::SpecErrors>() {
            Ok(s) => CliError::Compile(Box::new(Diagnostics::from(*s))),
            Err(e) => CliError::Other(e),
        }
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
    /// Walk a shipped robot on the reduced, the full or the spatial plant: robots/gorilla2 in
    /// 3-D (its plane models coupled, or the whole robot with --plant spatial), or a sagittal
    /// model alone.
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
        Err(e) => {
            eprint!("{}", e.render());
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::CliError;

    /// An error with a source, which its own message may or may not repeat.
    #[derive(Debug, thiserror::Error)]
    enum Outer {
        #[error("cannot read the robot file")]
        Silent(#[source] std::io::Error),
        #[error("cannot read the robot file: {0}")]
        Says(#[source] std::io::Error),
    }

    fn not_found() -> std::io::Error {
        std::io::Error::new(
            std::io::ErrorKind::NotFound,
            "robots/x/spec.toml: no such file",
        )
    }

    #[test]
    fn other_errors_list_the_sources_their_message_does_not_say() {
        assert_eq!(
            CliError::from(Outer::Silent(not_found())).render(),
            "error: cannot read the robot file\n  caused by: robots/x/spec.toml: no such file\n"
        );
        assert_eq!(
            CliError::from(Outer::Says(not_found())).render(),
            "error: cannot read the robot file: robots/x/spec.toml: no such file\n"
        );
    }
}
