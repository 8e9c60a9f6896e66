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

/// A walk's error as the command line says it: the settings it names are the flags that set
/// them (the library's messages name the settings only).
pub fn walk_error(e: pdac_sim::walk::WalkError) -> crate::CliError {
    use pdac_runtime::math::{Echo, Readable};
    use pdac_sim::walk::WalkError as E;
    crate::CliError(match e {
        E::Period(p) => format!("--period must be positive, got {}", Echo(p)),
        E::StepNotReached {
            step_length,
            range: (lo, hi),
            longest,
        } => format!(
            "--step-length {} m is not reached on the interlock's range [{lo}, {hi}] rad (the \
             longest step there is {} m)",
            Echo(step_length),
            Readable(longest)
        ),
        E::FeetNotFinite { step_length, hi } => format!(
            "--step-length {} m: the robot's feet have no finite position at the end of the \
             interlock's range (theta = {hi} rad): a parameter far out of any robot's range?",
            Echo(step_length)
        ),
        E::NoDesignParameter { robot } => format!(
            "the spec of '{robot}' has no [gait] design parameter: name one with --free NAME \
             (and its search interval with --free-range LO,HI)"
        ),
        E::NoSearchInterval { name } => format!(
            "no search interval for '{name}': the spec's [gait] names another parameter; give \
             one with --free-range LO,HI"
        ),
        E::RampTooLong { steps, max } => {
            format!("--ramp-steps must be at most {max}, got {steps}")
        }
        E::FootWidth(w) => format!("--foot-width must be in (0, 0.5) m, got {w}"),
        e => e.to_string(),
    })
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
