//! One module a subcommand.

pub mod codegen;
pub mod derive;
pub mod design;
pub mod eval;
pub mod study;
pub mod walk;
pub mod walk3d;
pub mod walk_spatial;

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
    crate::CliError::msg(match e {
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

/// A walk's hint as the command line says it: the settings it names are the flags that set
/// them (the library's [`pdac_sim::assess::Hint`] names the settings only).
pub fn hint_text(h: &pdac_sim::assess::Hint) -> String {
    use pdac_runtime::math::Readable;
    use pdac_sim::assess::Hint;
    use pdac_sim::plant::FallReason as F;
    match h {
        Hint::Fell(f) => match f {
            F::StabiliserUnreachable => "the stabiliser found no step angle: the robot has too \
                little or too much energy for any step on the interlock's range; try --design \
                or a shorter --step-length"
                .into(),
            F::FellBackward { .. } => "the robot fell back: it had too little energy to get \
                over the top of its pendulum; try --design (a periodic gait) or a larger \
                --start-speed"
                .into(),
            F::HipTooLow { .. } => "the centre of mass dropped too low: the servos do not \
                hold the interlock (raise --kv) or the gait is not feasible"
                .into(),
            _ => h.to_string(),
        },
        Hint::Saturated { peak_torque, limit } => format!(
            "the servos hit their torque limit ({} > {} N·m): raise --torque-limit or lower --kv",
            Readable(*peak_torque),
            Readable(*limit)
        ),
        Hint::GaitNotReached {
            step_length_error,
            period_error,
            full_plant,
        } => format!(
            "the commanded gait is not reached (step length off by {:.1} %, period by {:.1} %): \
             try --design to solve the free parameter for the command{}",
            100.0 * step_length_error,
            100.0 * period_error,
            if *full_plant {
                ", or stiffer servos (--kv, --connection-gain)"
            } else {
                ""
            }
        ),
        Hint::FirstStepInstant | Hint::TooShortToJudge => h.to_string(),
    }
}

/// The table's last line: how the walk of `steps` steps ended.
pub fn end_line(fell: Option<&pdac_sim::plant::FallReason>, steps: usize) -> String {
    match fell {
        Some(f) => format!("FELL after {steps} steps: {f}\n"),
        None => format!("walked {steps} steps without falling\n"),
    }
}

/// The line that says which files a command wrote into `dir`, safe for a terminal.
pub fn wrote_to(dir: &std::path::Path, written: &[String]) -> String {
    terminal_text(&format!(
        "wrote to {}: {}\n",
        dir.display(),
        written.join(", ")
    ))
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

/// The compiler's diagnostics as `main` prints them: for each, `error: ` and its line as the
/// compiler renders it (`file:line:col: message`), then, where it has a place, the offending
/// line of the spec or of the URDF with the place underlined (codespan-reporting). A
/// diagnostic without a place, or whose place cannot be shown, is its line alone.
pub fn render_diagnostics(diagnostics: &pdac_codegen::diagnostics::Diagnostics) -> String {
    use codespan_reporting::diagnostic::{Diagnostic, Label};
    use codespan_reporting::files::SimpleFiles;
    use codespan_reporting::term::{Config, emit_into_string};
    let mut files = SimpleFiles::new();
    // Each file once, however many diagnostics point into it.
    let mut ids: Vec<(&pdac_codegen::diagnostics::SourceFile, usize)> = Vec::new();
    let config = Config::default();
    let mut out = String::new();
    for d in diagnostics {
        let line = diagnostics.render(d);
        let shown = match (&d.file, &d.span) {
            (Some(file), Some(span)) => {
                let file: &pdac_codegen::diagnostics::SourceFile = file;
                let id = match ids.iter().find(|(f, _)| std::ptr::eq(*f, file)) {
                    Some((_, id)) => *id,
                    None => {
                        let id = files.add(file.name(), file.text.as_str());
                        ids.push((file, id));
                        id
                    }
                };
                let report = Diagnostic::error()
                    .with_message(&line)
                    .with_labels(vec![Label::primary(id, span.clone())]);
                emit_into_string(&config, &files, &report).ok()
            }
            _ => None,
        };
        out.push_str(&shown.unwrap_or_else(|| format!("error: {line}\n")));
    }
    out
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
