//! `pdac design --robot SPEC --period 0.7 --step-length 0.15 [--free NAME] [--json]`: the gait
//! design for a commanded (Tᵈ, λᵈ) of any robot that walks — the value of the free parameter
//! (by default the spec's `[gait] design`; the reference robot's trunk lean γ) that makes the
//! command a periodic gait (Eqs. 44 and 45 together) and the desired PDAC constant Cᵈ (Eq. 44),
//! with the paper's impact map H_s (Eq. 38). When no value in the search interval makes one, a
//! clear error with the interval where gaits of that step length exist and their periods.
//! Fixed interface: the JSON keys are `gamma` (the free parameter's value), `c_desired`,
//! `theta_hat`, `gain`, `period`, `step_length`, the robot's own value and C for it
//! (`gamma_robot`, `c_desired_robot`), the Taylor approximation's constant
//! (`c_desired_taylor`), and `free` (the parameter's name), `theta_plus`, `robot`.

use clap::Args;
use pdac_runtime::sagittal;
use pdac_sim::robot::Walker;
use pdac_sim::walk::{Command, FreeParameter, design_with};

use super::walk::{GainArg, apply_sets, check_command, free_range, impact_gain, walk_sets};
use crate::CliError;

/// Arguments of `pdac design`.
#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub struct DesignArgs {
    /// The robot: any spec file, or a compiled-in robot's name.
    #[arg(long)]
    pub robot: String,
    /// Desired foot-contact period Tᵈ (s), in (0, 60].
    #[arg(long)]
    pub period: f64,
    /// Desired step length λᵈ (m), in (0, 5].
    #[arg(long = "step-length")]
    pub step_length: f64,
    /// The parameter to solve for (default: the spec's `[gait] design`).
    #[arg(long)]
    pub free: Option<String>,
    /// Its search interval `LO,HI` (default: the spec's `[gait] range`).
    #[arg(long = "free-range", allow_hyphen_values = true)]
    pub free_range: Option<String>,
    /// Set a parameter first, `NAME=VALUE`; repeatable.
    #[arg(long = "set", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// The impact gain of Eq. (45): the paper's H_s, the exact gain on the interlock, or the
    /// full rigid impact's (what the full plant's controller measures).
    #[arg(long, value_enum, default_value = "paper")]
    pub gain: GainArg,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Run `pdac design`.
pub fn run(a: &DesignArgs) -> Result<(), CliError> {
    check_command(a.period, a.step_length)?;
    let (robot, sets) = crate::registry::resolve_with_sets(&a.robot, &walk_sets(&a.set)?, true)?;
    crate::with_walker!(
        robot,
        |r| design_robot(r, a, &sets),
        design_robot(
            pdac_generated::gorilla2_sagittal::Robot::default(),
            a,
            &sets
        )
    )
}

fn design_robot<R: Walker<N>, const N: usize>(
    mut robot: R,
    a: &DesignArgs,
    sets: &[(String, f64)],
) -> Result<(), CliError> {
    apply_sets(&mut robot, sets)?;
    let cmd = Command {
        period: a.period,
        step_length: a.step_length,
        ..Command::default()
    };
    let free = FreeParameter::of(
        &robot,
        a.free.as_deref(),
        free_range(a.free_range.as_deref())?,
    )
    .map_err(super::walk_error)?;
    let gain = impact_gain(a.gain);
    let (_, own) = design_with(&robot, &cmd, false, Some(free), gain).map_err(super::walk_error)?;
    let (designed, d) =
        design_with(&robot, &cmd, true, Some(free), gain).map_err(super::walk_error)?;
    let phase = designed.planner();
    let taylor =
        sagittal::taylor_constant_for_period(&phase, d.theta_plus, d.theta_hat, a.period).ok();
    let name = free.name(&robot);
    let fit = pdac_sim::walk::contact_fit(&designed, &d);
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
            "free": name,
            "theta_plus": d.theta_plus,
            "robot": robot.name(),
            "contact_fit": fit.map(|f| serde_json::json!({
                "swing_height": f.swing_height,
                "position_offset": f.position_offset,
                "velocity_offset": f.velocity_offset,
            })),
        });
        println!("{out}");
    } else {
        println!(
            "{}: command T^d = {} s, lambda^d = {} m (theta_hat = {:.9} rad, theta+ = {:.9} rad)",
            robot.name(),
            a.period,
            a.step_length,
            d.theta_hat,
            d.theta_plus
        );
        println!(
            "periodic gait (Eqs. 44-45, {} impact gain H = {:.6}):",
            clap::ValueEnum::to_possible_value(&a.gain)
                .map(|v| v.get_name().to_string())
                .unwrap_or_default(),
            d.gain
        );
        println!("  {name} = {:.9}", d.gamma);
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
            "the robot's own {name} = {:.9}: C^d = {:.9}, Eq. 45 residual {:.3e}",
            own.gamma, own.c_desired, own.periodicity_residual
        );
        match fit {
            Some(f) => println!(
                "at the contact: swing foot {:.3e} m above the stance foot; after the rigid impact \
                 the relabelled state is {:.3e} off the interlock in position and {:.2} % across it \
                 in velocity (0 and 0: impact invariant)",
                f.swing_height,
                f.position_offset,
                100.0 * f.velocity_offset
            ),
            None => println!("at the contact: the rigid impact of the designed state is undefined"),
        }
    }
    Ok(())
}
