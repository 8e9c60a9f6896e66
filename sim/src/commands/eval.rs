//! `pdac eval`: evaluates the derived expressions at given states. Two fixed interfaces, used by
//! others to check our numbers:
//!
//! - `pdac eval --urdf FILE --q … [--qd …] [--gravity x,y,z] --json` prints the full model
//!   `{"joints": [...], "M": [[...]...], "G": [...], "C": [...]}`: M(q), G(q) = −∂V/∂q and
//!   C(q, q̇)q̇ (zero without `--qd`), joints in q order. Mimic joints follow their leaders by
//!   default (`--mimic couple`): "joints" lists only the independent joints and M, G, C are the
//!   model in their coordinates (M = Sᵀ M_full S, …; see `pdac_codegen::dynamics`); with
//!   `--mimic independent` every DOF joint is a coordinate. Notes about the URDF (a `<mimic>` on
//!   a fixed joint, ignored) go to stderr;
//! - `pdac eval --robot SPEC --theta 0.0,0.05 [--phase NAME] [--set name=value …] --json` prints
//!   the reduced model of a phase `{"theta": [...], "M": [...], "G": [...], "D": [...],
//!   "q": [[...]...], "dq_dtheta": [[...]...]}` (Eqs. 2, 5, 7, 8, 9-11), D normalised so that
//!   D(0) = 0.

use std::path::PathBuf;

use clap::{Args, ValueEnum};
use pdac_codegen::compile::compile;
use pdac_codegen::dynamics::{Dynamics, MimicMode, Options, ParamMode};
use pdac_codegen::spec::{MAIN_PHASE, load_spec};

use crate::CliError;
use crate::args::{parse_gravity, parse_joint_vector, parse_vector};

/// What `--mimic` does with mimic joints.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum MimicArg {
    /// Each mimic joint follows its leader; the model is in the independent joints only.
    Couple,
    /// Mimic tags are ignored; every joint is independent.
    Independent,
}

/// Arguments of `pdac eval`.
#[derive(Args)]
#[command(group = clap::ArgGroup::new("model").required(true).args(["urdf", "robot"]))]
pub struct EvalArgs {
    /// The robot's URDF (full model).
    #[arg(long)]
    pub urdf: Option<PathBuf>,
    /// The robot's spec (reduced model of one phase).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Joint coordinates, comma-separated, in q order (with --urdf).
    #[arg(long, allow_hyphen_values = true, requires = "urdf")]
    pub q: Option<String>,
    /// Joint velocities, comma-separated, in q order (with --urdf; zero if absent).
    #[arg(long, allow_hyphen_values = true, requires = "urdf")]
    pub qd: Option<String>,
    /// Gravitational acceleration in the root frame, x,y,z (with --urdf; default 0,0,-9.81).
    #[arg(long, allow_hyphen_values = true, requires = "urdf")]
    pub gravity: Option<String>,
    /// Mimic joints: follow their leaders (couple, the default) or independent (with --urdf).
    #[arg(long, value_enum, requires = "urdf")]
    pub mimic: Option<MimicArg>,
    /// What to do with inertia tensors no rigid body has (principal moments not positive or
    /// breaking the triangle inequality); with --robot, over the spec's `[robot].inertia`.
    #[arg(long, value_enum)]
    pub inertia: Option<super::InertiaArg>,
    /// Values of θ, comma-separated (with --robot).
    #[arg(long, allow_hyphen_values = true, requires = "robot")]
    pub theta: Option<String>,
    /// The phase (with --robot; default: the spec's only phase).
    #[arg(long, requires = "robot")]
    pub phase: Option<String>,
    /// Set a parameter, name=value (with --robot; repeatable).
    #[arg(long = "set", requires = "robot", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// The flags given of those named, for the error about flags of the other model.
fn given(flags: &[(&str, bool)]) -> Vec<String> {
    flags
        .iter()
        .filter(|(_, present)| *present)
        .map(|(f, _)| f.to_string())
        .collect()
}

/// Run `pdac eval`.
pub fn run(a: &EvalArgs) -> Result<(), CliError> {
    // clap's `requires` does not stop these flags from being given with the other model, where
    // they would be ignored without a word.
    let full_only = given(&[
        ("--q", a.q.is_some()),
        ("--qd", a.qd.is_some()),
        ("--gravity", a.gravity.is_some()),
        ("--mimic", a.mimic.is_some()),
    ]);
    let reduced_only = given(&[
        ("--theta", a.theta.is_some()),
        ("--phase", a.phase.is_some()),
        ("--set", !a.set.is_empty()),
    ]);
    if a.robot.is_some() && !full_only.is_empty() {
        return Err(CliError::msg(format!(
            "{} go{} with --urdf, not with --robot (a spec is evaluated at --theta)",
            full_only.join(", "),
            if full_only.len() == 1 { "es" } else { "" }
        )));
    }
    if a.urdf.is_some() && !reduced_only.is_empty() {
        return Err(CliError::msg(format!(
            "{} go{} with --robot, not with --urdf (a URDF is evaluated at --q)",
            reduced_only.join(", "),
            if reduced_only.len() == 1 { "es" } else { "" }
        )));
    }
    match (&a.urdf, &a.robot) {
        (Some(urdf), None) => run_full(a, urdf),
        (None, Some(spec)) => run_reduced(a, spec),
        _ => Err(CliError::msg("give exactly one of --urdf and --robot")),
    }
}

fn run_full(a: &EvalArgs, urdf: &std::path::Path) -> Result<(), CliError> {
    let options = pdac_codegen::UrdfOptions {
        inertia: a.inertia.map(Into::into).unwrap_or_default(),
        ignore_mimics: matches!(a.mimic, Some(MimicArg::Independent)),
    };
    let robot = pdac_codegen::load_urdf_with(urdf, &options)?;
    super::print_warnings(urdf, &robot.warnings);
    let singular = pdac_codegen::urdf::check_for_evaluation(&robot)
        .map_err(|e| CliError::msg(format!("{}: {e}", urdf.display())))?;
    super::print_warnings(urdf, &singular);
    let mimic = match a.mimic {
        None | Some(MimicArg::Couple) => MimicMode::Couple,
        Some(MimicArg::Independent) => MimicMode::Independent,
    };
    let mut opts = Options {
        params: ParamMode::Symbolic,
        mimic,
        ..Options::default()
    };
    if let Some(g) = &a.gravity {
        opts.gravity = parse_gravity(g)?;
    }
    let joints = match mimic {
        MimicMode::Couple => robot.independent_joint_names(),
        MimicMode::Independent => robot.joint_names(),
    };
    // A robot with no moving joints (an object) is an empty model: no --q needed.
    let q = match &a.q {
        Some(t) if joints.is_empty() && t.trim().is_empty() => Vec::new(),
        Some(t) => parse_joint_vector("--q", t, &joints)?,
        None if joints.is_empty() => Vec::new(),
        None => return Err(CliError::msg("--q is required with --urdf")),
    };
    let qd = match &a.qd {
        Some(t) if joints.is_empty() && t.trim().is_empty() => Vec::new(),
        Some(t) => parse_joint_vector("--qd", t, &joints)?,
        None => vec![0.0; joints.len()],
    };
    let mut arena = pdac_codegen::sym::Arena::new();
    let dynamics = Dynamics::derive(&mut arena, &robot, &opts);
    let state = dynamics.evaluator(&arena).eval(&q, &qd)?;
    if a.json {
        let out = serde_json::json!({
            "joints": joints,
            "M": state.mass_matrix,
            "G": state.gravity,
            "C": state.coriolis,
        });
        println!("{out}");
    } else {
        println!("joints: {}", joints.join(", "));
        println!("M(q) =");
        for row in &state.mass_matrix {
            let cells: Vec<String> = row.iter().map(|x| format!("{x:>14.8}")).collect();
            println!("  [{}]", cells.join(" "));
        }
        println!("G(q) = [{}]", fmt(&state.gravity));
        println!("C(q, qd) qd = [{}]", fmt(&state.coriolis));
    }
    Ok(())
}

fn fmt(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.8}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn run_reduced(a: &EvalArgs, path: &std::path::Path) -> Result<(), CliError> {
    let thetas = match &a.theta {
        Some(t) => parse_vector("--theta", t)?,
        None => return Err(CliError::msg("--theta is required with --robot")),
    };
    let overrides = super::walk::sets(&a.set)?;
    let mut spec = load_spec(path)?;
    if let Some(p) = a.inertia {
        spec.inertia = p.into();
    }
    let phase = match &a.phase {
        Some(p) => p.clone(),
        None if !spec.is_phased() => MAIN_PHASE.to_string(),
        None => {
            let names: Vec<&str> = spec.phases.iter().map(|p| p.name.as_str()).collect();
            return Err(CliError::msg(format!(
                "the spec has phases ({}): choose one with --phase",
                names.join(", ")
            )));
        }
    };
    let compiled = compile(spec, &overrides)?;
    super::print_warnings(&compiled.spec.urdf, &compiled.robot.warnings);
    let points = compiled.eval_phase(&phase, &thetas)?;
    // Outside the phase's range the compiler's checks (limits, M > 0) say nothing.
    if let Some(p) = compiled.spec.phase(&phase) {
        let (lo, hi) = p.range;
        for t in thetas.iter().filter(|t| !(lo..=hi).contains(*t)) {
            eprintln!(
                "{}",
                super::terminal_text(&format!(
                    "{}: warning: θ = {t} is outside the range [{lo}, {hi}] of phase '{phase}', where \
                     the interlock was checked (joint limits, M > 0)",
                    path.display()
                ))
            );
        }
    }
    if a.json {
        let out = serde_json::json!({
            "theta": thetas,
            "M": points.iter().map(|p| p.m).collect::<Vec<_>>(),
            "G": points.iter().map(|p| p.g).collect::<Vec<_>>(),
            "D": points.iter().map(|p| p.d).collect::<Vec<_>>(),
            "q": points.iter().map(|p| p.q.clone()).collect::<Vec<_>>(),
            "dq_dtheta": points.iter().map(|p| p.dq_dtheta.clone()).collect::<Vec<_>>(),
        });
        println!("{out}");
    } else {
        let joints = &compiled.dynamics.joint_names;
        println!("phase {phase}; joints: {}", joints.join(", "));
        println!("{:>12} {:>14} {:>14} {:>14}  q", "theta", "M", "G", "D");
        for p in &points {
            println!(
                "{:>12.6} {:>14.8} {:>14.8} {:>14.8}  [{}]",
                p.theta,
                p.m,
                p.g,
                p.d,
                fmt(&p.q)
            );
        }
    }
    Ok(())
}
