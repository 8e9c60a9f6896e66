//! The reference robot walked on the spatial plant (`docs/SEPARATION.md`): the sagittal PDAC
//! gait of `robots/gorilla2` on the 3-D tree `robots/gorilla2/spatial.urdf`, its lateral plane
//! driven by the lateral controller (the CIPM of the spatial robot, the foot placement of
//! Eq. 77 where the robot file names its joints).
//!
//! ```text
//! cargo run --release -p pdac-sim --example spatial_walk \
//!     [-- STEPS ROLL0 KNEE [ROLLRATE0]] [ROBOT.toml] [--free] [--trace] \
//!     [--step-length M] [--period S] [--ramp STEPS]
//! ```
//!
//! ROLL0 outside (−1, 1) (e.g. 9) starts at rest at the lateral design's release angle. With a
//! fourth number, the walk starts on the designed gait (no ramp) with the lateral joint at ROLL0
//! moving at ROLLRATE0; else from the first step's separatrix with the lateral joint at rest at
//! ROLL0. ROBOT.toml replaces `robots/gorilla2/spatial.toml` (e.g. `spatial-bent.toml`);
//! KNEE replaces the file's clearance bend. `--free` leaves the lateral plane uncontrolled;
//! `--no-adapt` keeps the sagittal controller's impact gain the model's (else it is scaled by
//! the one each contact showed); `--trace` prints the lateral state and the joints every 40 ms.
//! `--step-length`, `--period` and `--ramp` replace the reference command's λᵈ = 0.15 m,
//! Tᵈ = 0.7 s and its 5-step ramp.

use pdac_generated::gorilla2_lateral::Robot as Lateral;
use pdac_generated::gorilla2_sagittal::Robot as Sagittal;
use pdac_sim::plant::spatial::SpatialSettings;
use pdac_sim::walk::{Command, WalkOptions};
use pdac_sim::walk_spatial::{SpatialLateral, SpatialRobot, walk_spatial};
use pdac_sim::walk3d::Walk3dOptions;

/// The flags that take a value: the command's step length, period and ramp.
const VALUE_FLAGS: [&str; 3] = ["--step-length", "--period", "--ramp"];

/// The value of a flag of [`VALUE_FLAGS`], if given.
fn flag(name: &str) -> Option<f64> {
    let args: Vec<String> = std::env::args().collect();
    let i = args.iter().position(|a| a == name)?;
    args.get(i + 1)?.parse().ok()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let all: Vec<String> = std::env::args().skip(1).collect();
    // The positional numbers: every number that is not a flag's value.
    let args: Vec<f64> = all
        .iter()
        .enumerate()
        .filter(|(i, _)| *i == 0 || !VALUE_FLAGS.contains(&all[i - 1].as_str()))
        .filter_map(|(_, a)| a.parse().ok())
        .collect();
    let steps = args.first().copied().unwrap_or(25.0) as usize;
    let roll0 = args.get(1).copied().filter(|r| r.abs() < 1.0);
    let knee = args.get(2).copied();
    let rate = args.get(3).copied();
    let path = std::env::args()
        .find(|a| a.ends_with(".toml"))
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/spatial.toml")
        });
    let spatial = SpatialRobot::load(&path)?;
    let settings = SpatialSettings {
        clearance: spatial.clearance.map(|(j, b)| (j, knee.unwrap_or(b))),
        adapt_gain: std::env::args().all(|a| a != "--no-adapt"),
        ..SpatialSettings::default()
    };
    let default = Command::default();
    let cmd = Command {
        steps,
        step_length: flag("--step-length").unwrap_or(default.step_length),
        period: flag("--period").unwrap_or(default.period),
        ramp_steps: flag("--ramp").map_or(default.ramp_steps, |r| r as usize),
    };
    // The lateral robot with the spatial robot's CIPM, through the parameters its URDF names.
    let mut lateral = Lateral::default();
    let tree = pdac_codegen::load_urdf(
        &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/gorilla2/lateral.urdf"),
    )?;
    for (name, value) in pdac_sim::walk_spatial::cipm_settings(&tree, &spatial.cipm, spatial.mass)?
    {
        if !lateral.params.set(&name, value) {
            return Err(format!("the lateral robot has no parameter '{name}'").into());
        }
    }
    let lateral_opts = Walk3dOptions {
        coupling: std::env::args().all(|a| a != "--free"),
        ..spatial.lateral_options()
    };
    let w = walk_spatial(
        &Sagittal::default(),
        &spatial,
        Some(SpatialLateral {
            robot: &lateral,
            options: &lateral_opts,
        }),
        &cmd,
        &WalkOptions {
            start_on_gait: rate.is_some(),
            ..WalkOptions::default()
        },
        settings,
        roll0.map(|r| (r, rate.unwrap_or(0.0))),
        |_| {},
    )?;
    println!(
        "| step | length (m) | period (s) | θ⁻ | C after | roll at contact | foot width (m) | min normal (N) | max friction | max yaw moment (N m) | yaw impulse (N m s) | clearance (mm) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for (i, s) in w.steps.iter().enumerate() {
        let (c, imp) = (&w.contacts[i], &w.impacts[i]);
        let roll = w
            .spatial_trace
            .iter()
            .rev()
            .find(|x| x.step == s.step)
            .map_or(f64::NAN, |x| x.q[0]);
        println!(
            "| {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.1} | {:.3} | {:.3} | {:.4} | {:.1} |",
            s.step,
            s.step_length,
            s.period,
            s.theta_minus,
            s.c_after,
            roll,
            imp.contact[1].abs(),
            c.min_normal,
            c.max_friction,
            c.max_yaw_moment,
            imp.yaw_impulse,
            1e3 * c.min_clearance
        );
    }
    println!(
        "openings δw (mm): {:?}",
        w.openings
            .iter()
            .map(|d| (d * 1e4).round() / 10.0)
            .collect::<Vec<_>>()
    );
    for (i, p) in w.placements.iter().enumerate() {
        println!(
            "placement {}: ε {:.4} remaining {:.3} s next period {:.3} s φ₁ {:.4} predicted interval {:.3} s, φ̇₂ {:.4} φ₃ {:.4} in {:.3} s, k {:.3}",
            i + 1,
            p.eps,
            p.remaining,
            p.next_period,
            p.phi1,
            p.period,
            p.phi2_dot,
            p.phi3,
            p.t_b,
            p.energy_factor
        );
    }
    for s in &w.steps {
        println!(
            "step {} C before {:.4} after {:.4} target {:.4} θ̇⁺ {:.4} θ⁻ planned {:.4} reached {:.4} {:?}",
            s.step,
            s.c_before,
            s.c_after,
            s.c_target,
            s.theta_dot_plus,
            w.planned_theta_minus
                .get(s.step - 1)
                .copied()
                .unwrap_or(f64::NAN),
            s.theta_minus,
            s.clamped
        );
    }
    // When the sagittal plane reached each step's planned θ⁻ (or the contact, if it did not).
    for s in &w.steps {
        let planned = w
            .planned_theta_minus
            .get(s.step - 1)
            .copied()
            .unwrap_or(f64::NAN);
        let samples: Vec<_> = w.trace.iter().filter(|x| x.step == s.step).collect();
        let (Some(first), Some(last)) = (samples.first(), samples.last()) else {
            continue;
        };
        let hit = samples
            .iter()
            .find(|x| x.theta >= planned)
            .map(|x| x.t - first.t);
        let rate = last.theta_dot;
        println!(
            "sagittal {}: reached θ⁻ planned after {:?} s (step took {:.3} s, θ at contact {:.4}, θ̇ {:.3}; extrapolated {:.3} s)",
            s.step,
            hit.map(|h| (h * 1e3).round() / 1e3),
            last.t - first.t,
            last.theta,
            rate,
            last.t - first.t + (planned - last.theta) / rate
        );
    }
    // The first impact again with the roll rate zeroed: how much of the sagittal gain the lateral
    // velocity at the contact takes.
    if let Some(pre) = w.spatial_trace.iter().rev().find(|x| x.step == 1) {
        let mut model = pdac_sim::spatial_impact::SpatialImpactModel::new(
            &spatial.tree,
            spatial.legs.clone(),
            &spatial.options,
        )?;
        let (p, lat) = (spatial.views.sagittal_passive, spatial.views.lateral_joint);
        for zeroed in [false, true] {
            let mut qd = pre.qd.clone();
            if zeroed {
                qd[lat] = 0.0;
            }
            let imp = model.impact(&pre.q, &qd)?;
            println!(
                "first impact{}: pitch rate {:.4} -> {:.4} (x {:.4}), roll rate {:+.4} -> {:+.4}",
                if zeroed { ", roll rate zeroed" } else { "" },
                qd[p],
                imp.qd[p],
                imp.qd[p] / qd[p],
                qd[lat],
                imp.qd[lat]
            );
        }
    }
    if std::env::args().any(|a| a == "--trace") {
        let lat = spatial.views.lateral_joint;
        let mut next = 0.0;
        for x in &w.spatial_trace {
            if x.t >= next {
                println!(
                    "t {:.3} step {} phi {:+.4} phid {:+.4} q {:?}",
                    x.t,
                    x.step,
                    x.q[lat] + spatial.views.lateral_rest,
                    x.qd[lat],
                    x.q.iter()
                        .map(|v| (v * 1e3).round() / 1e3)
                        .collect::<Vec<_>>()
                );
                next = x.t + 0.04;
            }
        }
    }
    println!("fell: {:?}", w.fell.map(|f| f.to_string()));
    Ok(())
}
