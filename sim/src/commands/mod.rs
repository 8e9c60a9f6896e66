//! One module a subcommand.

pub mod codegen;
pub mod derive;
pub mod design;
pub mod eval;
pub mod study;
pub mod walk;
pub mod walk3d;

/// `--inertia`: what to do with a URDF's inertia tensors that no rigid body has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InertiaArg {
    /// Refuse them (the default).
    Strict,
    /// Evaluate them as given, as Pinocchio does, with a warning per link.
    AsGiven,
    /// Set their principal moments to the mean, as MuJoCo's balanceinertia, with a warning.
    Balance,
}

impl From<InertiaArg> for pdac_codegen::InertiaPolicy {
    fn from(a: InertiaArg) -> Self {
        match a {
            InertiaArg::Strict => pdac_codegen::InertiaPolicy::Strict,
            InertiaArg::AsGiven => pdac_codegen::InertiaPolicy::AsGiven,
            InertiaArg::Balance => pdac_codegen::InertiaPolicy::Balance,
        }
    }
}

/// A message made safe for a terminal: control characters (other than the line breaks of a
/// message of several lines) from names in the input are written as escapes, so that a file
/// cannot move the cursor, clear the screen or retitle the window of whoever reads it.
pub fn terminal_text(msg: &str) -> String {
    msg.chars()
        .map(|c| {
            if c != '\n' && pdac_codegen::input::is_hidden(c) {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

/// Prints a URDF's warnings on stderr, each as `FILE: warning: …`.
pub fn print_warnings(file: &std::path::Path, warnings: &[String]) {
    for w in warnings {
        eprintln!(
            "{}",
            terminal_text(&format!("{}: warning: {w}", file.display()))
        );
    }
}
