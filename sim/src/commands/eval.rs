//! `pdac eval --urdf FILE --q … [--qd …] [--gravity x,y,z] [--json]`: evaluates the derived
//! expressions of M(q), G(q) = −∂V/∂q and C(q, q̇)q̇ (zero without `--qd`) at one state.
//!
//! The JSON form is a fixed interface, used by others to check our numbers:
//! `{"joints": [...], "M": [[...]...], "G": [...], "C": [...]}`, joints in q order.

use std::path::PathBuf;

use clap::Args;
use pdac_codegen::dynamics::{Dynamics, Options, ParamMode};

use crate::CliError;
use crate::args::{parse_gravity, parse_joint_vector};

/// Arguments of `pdac eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// The robot's URDF.
    #[arg(long)]
    pub urdf: PathBuf,
    /// Joint coordinates, comma-separated, in q order.
    #[arg(long, allow_hyphen_values = true)]
    pub q: String,
    /// Joint velocities, comma-separated, in q order (zero if absent).
    #[arg(long, allow_hyphen_values = true)]
    pub qd: Option<String>,
    /// Gravitational acceleration in the root frame, x,y,z (default 0,0,-9.81).
    #[arg(long, allow_hyphen_values = true)]
    pub gravity: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Run `pdac eval`.
pub fn run(a: &EvalArgs) -> Result<(), CliError> {
    let robot = pdac_codegen::load_urdf(&a.urdf)?;
    let mut opts = Options {
        params: ParamMode::Symbolic,
        ..Options::default()
    };
    if let Some(g) = &a.gravity {
        opts.gravity = parse_gravity(g)?;
    }
    let joints = robot.joint_names();
    let q = parse_joint_vector("--q", &a.q, &joints)?;
    let qd = match &a.qd {
        Some(t) => parse_joint_vector("--qd", t, &joints)?,
        None => vec![0.0; joints.len()],
    };
    let dynamics = Dynamics::derive(&robot, &opts);
    let state = dynamics.evaluator().eval(&q, &qd)?;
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
        let fmt = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.8}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        println!("G(q) = [{}]", fmt(&state.gravity));
        println!("C(q, qd) qd = [{}]", fmt(&state.coriolis));
    }
    Ok(())
}
