//! `pdac design --robot SPEC --period 0.7 --step-length 0.15 [--json]`: the gait design for a
//! commanded (Tᵈ, λᵈ) — the desired PDAC constant Cᵈ (Eq. 44) and the trunk lean γ that make
//! the command a periodic gait (Eqs. 44 and 45 together), with the paper's impact map H_s
//! (Eq. 38). Fixed interface: the JSON keys are `gamma`, `c_desired`, `theta_hat`, `gain`,
//! `period`, `step_length`, plus the robot's own lean and C for it (`gamma_robot`,
//! `c_desired_robot`) and the Taylor approximation's constant (`c_desired_taylor`).

use clap::Args;
use pdac_runtime::sagittal;
use pdac_sim::robot::{Gorilla2, SagittalRobot, Shipped};
use pdac_sim::walk::{Command, design};

use crate::CliError;

/// Arguments of `pdac design`.
#[derive(Args)]
pub struct DesignArgs {
    /// A shipped robot's spec (robots/gorilla2/sagittal.toml) or name.
    #[arg(long)]
    pub robot: String,
    /// Desired foot-contact period Tᵈ (s).
    #[arg(long)]
    pub period: f64,
    /// Desired step length λᵈ (m).
    #[arg(long = "step-length")]
    pub step_length: f64,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Run `pdac design`.
pub fn run(a: &DesignArgs) -> Result<(), CliError> {
    let robot = match Shipped::from_spec(&a.robot) {
        Some(Shipped::Gorilla2Sagittal | Shipped::Gorilla2) => Gorilla2::default(),
        None => {
            return Err(CliError(format!(
                "'{}' is not a shipped robot the simulator knows (robots/gorilla2/sagittal.toml)",
                a.robot
            )));
        }
    };
    if !(a.period.is_finite() && a.step_length.is_finite()) {
        return Err(CliError(
            "--period and --step-length must be finite numbers".into(),
        ));
    }
    let cmd = Command {
        period: a.period,
        step_length: a.step_length,
        ..Command::default()
    };
    let (_, own) = design(&robot, &cmd, false).map_err(|e| CliError(e.to_string()))?;
    let (designed, d) = design(&robot, &cmd, true).map_err(|e| CliError(e.to_string()))?;
    let phase = designed.phase();
    let taylor =
        sagittal::taylor_constant_for_period(&phase, -d.theta_hat, d.theta_hat, a.period).ok();
    if a.json {
        let out = serde_json::json!({
            "gamma": d.gamma,
            "c_desired": d.c_desired,
            "theta_hat": d.theta_hat,
            "gain": d.gain,
            "period": a.period,
            "step_length": a.step_length,
            "gamma_robot": own.gamma,
            "c_desired_robot": own.c_desired,
            "c_desired_taylor": taylor,
        });
        println!("{out}");
    } else {
        println!(
            "command: T^d = {} s, lambda^d = {} m (theta_hat = {:.9} rad)",
            a.period, a.step_length, d.theta_hat
        );
        println!("periodic gait (Eqs. 44-45, paper's H_s = {:.6}):", d.gain);
        println!("  trunk lean gamma = {:.9} rad", d.gamma);
        println!(
            "  desired PDAC constant C^d = {:.9} (D(0) = 0)",
            d.c_desired
        );
        match taylor {
            Some(t) => {
                println!("  Taylor approximation (Eq. 46 as the paper solves it): C^d = {t:.9}")
            }
            None => println!("  Taylor approximation: no solution"),
        }
        println!(
            "the robot's own lean gamma = {:.9}: C^d = {:.9}, Eq. 45 residual {:.3e}",
            own.gamma, own.c_desired, own.periodicity_residual
        );
    }
    Ok(())
}
