//! `pdac walk --robot DIR --plant spatial`: the sagittal PDAC gait on the whole robot in 3-D
//! (`pdac_sim::walk_spatial`, `docs/SEPARATION.md`, "The spatial walk"), its lateral plane
//! driven by the lateral controller through the foot placement. DIR holds the robot's plane
//! models (`sagittal.toml`, `lateral.toml`: the compiled-in reference robot's emitted code when
//! they are its, else compiled now and run on tapes) and its 3-D tree, `spatial.toml`. The
//! lateral robot is given the spatial robot's CIPM (mass, inertia about the lateral axis, l₀)
//! through its parameters, named from its own URDF ([`pdac_sim::walk_spatial::cipm_settings`]).
//! The walk starts at rest at the lateral design's release angle.
//!
//! Prints one row per step: step length, foot width, period, C after the contact, the roll at
//! the contact, and the stance contact's worst: its smallest normal force, largest friction
//! ratio and yaw moment, the impact's yaw impulse, the swing foot's least clearance.
//!
//! `--json` prints the keys of the other plants' walks (`steps[]` with `step`, `step_length`,
//! `period`, `c_before`, `c_after`, `velocity`, …; `fell`, `fall_reason`, `design`, …), the
//! 3-D walk's per-step keys where they apply (`foot_width`, `eps`, `sagittal_period`,
//! `lateral_period`, `c_s`, `phi_contact`, `next_sagittal_period`, `next_lateral_period`,
//! `phi1_planned`, `phi3_planned`, `coupling_failed`; `c_l`, `phi0` and `dl` null, the CIPM's
//! Δl not being realised on the 3-D joints), the contact's per step (`min_normal`,
//! `max_friction`, `max_yaw_moment`, `yaw_impulse`, `min_clearance`, `opening`), `fall_code`
//! and the per-walk `placements`. `--out DIR` writes `steps.csv`, `sagittal.csv`,
//! `spatial.csv` (the 3-D joints), `fig13.{svg,png}`, `fig14.{svg,png}` and `walk.svg` (side,
//! front and top views), each atomically.

use std::io::IsTerminal;
use std::path::Path;

use pdac_runtime::{LateralWalker, Walker};
use pdac_sim::plant::spatial::SpatialSettings;
use pdac_sim::walk_spatial::{SpatialLateral, SpatialRobot, SpatialWalk, walk_spatial};

use super::walk::{WalkArgs, clamp_name, command_json, design_json, print, settings, step_json};
use crate::CliError;
use crate::registry::Robot;

/// The spatial robot's file in a robot folder.
pub const SPATIAL_FILE: &str = "spatial.toml";

/// Run `pdac walk --plant spatial`.
pub fn run(a: &WalkArgs) -> Result<(), CliError> {
    let dir = Path::new(&a.robot);
    if !dir.is_dir() {
        return Err(CliError::msg(format!(
            "--plant spatial walks a robot folder with sagittal.toml, lateral.toml and \
             {SPATIAL_FILE} (e.g. robots/gorilla2); '{}' is not a folder",
            a.robot
        )));
    }
    let file = dir.join(SPATIAL_FILE);
    if !file.is_file() {
        return Err(CliError::msg(format!(
            "--plant spatial: {} has no {SPATIAL_FILE}, the robot's 3-D tree (its URDF, how \
             the plane models sit in its joints, which link is which after a step); see \
             robots/gorilla2/{SPATIAL_FILE} and docs/SEPARATION.md",
            dir.display()
        )));
    }
    if !a.set.is_empty() || a.free.is_some() || a.design || a.design_gamma {
        return Err(CliError::msg(
            "--set, --free and --design are not available for the spatial walk yet",
        ));
    }
    let unread = unread_flags(a);
    if !unread.is_empty() {
        return Err(CliError::msg(format!(
            "{} set the planar full plant's servos or the CIPM's foot width, which the spatial \
             walk does not read (its servos are its own, its feet where spatial.toml's tree puts \
             them): leave them out",
            unread.join(", ")
        )));
    }
    let (robot, _) = crate::registry::resolve_with_sets(&a.robot, &[], false)?;
    let spatial = SpatialRobot::load(&file)?;
    let cipm = |tree: &pdac_codegen::model::Robot| {
        pdac_sim::walk_spatial::cipm_settings(tree, &spatial.cipm, spatial.mass)
            .map_err(CliError::msg)
    };
    let refused = |name: &str, value: f64, why: String| {
        CliError::msg(format!(
            "the lateral robot takes the spatial robot's CIPM through its parameter '{name}' \
             = {value}: {why}"
        ))
    };
    match robot {
        Robot::Gorilla2ThreeD => {
            let tree = pdac_codegen::parse_urdf(crate::registry::REFERENCE_LATERAL_URDF)?;
            let mut lateral = pdac_generated::gorilla2_lateral::Robot::default();
            for (name, value) in cipm(&tree)? {
                if !lateral.params.set(&name, value) {
                    return Err(refused(&name, value, "no such parameter".into()));
                }
            }
            let sagittal = pdac_generated::gorilla2_sagittal::Robot::default();
            run_with(a, &sagittal, &lateral, "gorilla2", &spatial)
        }
        Robot::Pair(sagittal, lateral, name) => {
            let mut tape = pdac_sim::tape_lateral::TapeLateral::new(&lateral)?;
            for (p, value) in cipm(&lateral.robot)? {
                tape.set_parameter(&p, value)
                    .map_err(|e| refused(&p, value, e.to_string()))?;
            }
            crate::with_walker!(
                Robot::Compiled(sagittal),
                |r| run_with(a, &r, &tape, &name, &spatial),
                Err(CliError::msg("a folder inside a folder"))
            )
        }
        _ => Err(CliError::msg(format!(
            "--plant spatial: {} is not a robot folder with sagittal.toml and lateral.toml",
            dir.display()
        ))),
    }
}

/// Walk a sagittal robot and its lateral one on the spatial plant of `spatial`.
fn run_with<R, L, const N: usize>(
    a: &WalkArgs,
    robot: &R,
    lateral: &L,
    name: &str,
    spatial: &SpatialRobot,
) -> Result<(), CliError>
where
    R: Walker<N> + 'static,
    R::Planner: 'static,
    L: LateralWalker + 'static,
{
    let (cmd, mut opts, _) = settings(a)?;
    // The sagittal trace is kept only to be written.
    opts.record_every = if a.out.is_some() { 0 } else { 1 << 40 };
    let mut sets = SpatialSettings {
        adapt_gain: true,
        ..SpatialSettings::default()
    };
    if let Some(dt) = a.dt {
        sets.dt = dt;
    }
    let lateral_opts = pdac_sim::walk3d::Walk3dOptions {
        coupling: !a.no_coupling,
        exact_coupling: !a.linear_coupling,
        exact_dl: !a.approximate,
        exact_amplitude: !a.approximate,
        ..spatial.lateral_options()
    };
    let bar = (!a.json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(cmd.steps as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "walking on the spatial plant {bar:40} {pos}/{len} steps",
        ) {
            b.set_style(style);
        }
        b
    });
    let w: SpatialWalk<N> = walk_spatial(
        robot,
        spatial,
        Some(SpatialLateral {
            robot: lateral,
            options: &lateral_opts,
        }),
        &cmd,
        &opts,
        sets,
        None,
        |i| {
            if let Some(b) = &bar {
                b.set_position(i as u64);
            }
        },
    )
    .map_err(|e| match e {
        pdac_sim::walk_spatial::SpatialWalkError::Walk(e) => super::walk_error(e),
        e => CliError::msg(e.to_string()),
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let rows = rows(&w, spatial);
    let mut written = Vec::new();
    if let Some(dir) = &a.out {
        written = write_outputs(dir, &w, spatial, &rows, robot)?;
    }
    let text = if a.json {
        format!(
            "{}\n",
            to_json(&w, &rows, &lateral_opts, &sets, robot, lateral, name)
        )
    } else {
        let mut t = table(&w, &rows, name);
        if let Some(dir) = &a.out {
            t.push_str(&super::wrote_to(dir, &written));
        }
        t
    };
    print(&text)
}

/// The flags of the planar walks that the spatial walk does not read, where they were given a
/// value other than their default (a default is harmless, another value would be ignored).
fn unread_flags(a: &WalkArgs) -> Vec<&'static str> {
    let full = pdac_sim::plant::full::FullSettings::default();
    [
        (
            !matches!(a.servo, super::walk::ServoArg::ComputedTorque),
            "--servo",
        ),
        (a.ct_bandwidth != full.ct_bandwidth, "--ct-bandwidth"),
        (a.kv != full.kv, "--kv"),
        (a.continuous_constant, "--continuous-constant"),
        (a.connection_gain != full.connection, "--connection-gain"),
        (a.torque_limit != full.torque_limit, "--torque-limit"),
        (
            a.foot_width != pdac_sim::walk3d::Walk3dOptions::default().foot_width,
            "--foot-width",
        ),
    ]
    .into_iter()
    .filter_map(|(given, flag)| given.then_some(flag))
    .collect()
}

/// What the spatial walk adds to a step's record.
struct Row {
    foot_width: f64,
    roll: f64,
    eps: f64,
    opening: f64,
    contact: pdac_sim::plant::spatial::ContactReport,
    yaw_impulse: f64,
}

fn rows<const N: usize>(w: &SpatialWalk<N>, spatial: &SpatialRobot) -> Vec<Row> {
    let lat = spatial.views.lateral_joint;
    w.steps
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let imp = w.impacts.get(i);
            Row {
                foot_width: imp.map_or(f64::NAN, |m| m.contact[1].abs()),
                roll: w
                    .spatial_trace
                    .iter()
                    .rev()
                    .find(|x| x.step == s.step)
                    .and_then(|x| x.q.get(lat).copied())
                    .unwrap_or(f64::NAN),
                eps: w.placements.get(i).map_or(f64::NAN, |p| p.eps),
                opening: w.openings.get(i).copied().unwrap_or(f64::NAN),
                contact: w.contacts.get(i).copied().unwrap_or_default(),
                yaw_impulse: imp.map_or(f64::NAN, |m| m.yaw_impulse),
            }
        })
        .collect()
}

/// A JSON number, or null where it is not finite (NaN: no placement that step).
fn num(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, serde_json::Value::Number)
}

fn table<const N: usize>(w: &SpatialWalk<N>, rows: &[Row], name: &str) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let d = &w.design;
    let _ = writeln!(
        out,
        "{name} on the spatial plant (the whole robot in 3-D): T^d = {} s, lambda^d = {} m, \
         ramp {} steps",
        w.command.period, w.command.step_length, w.command.ramp_steps
    );
    let _ = writeln!(
        out,
        "sagittal: gamma = {:.9} rad, C^d = {:.9} (D(0) = 0), theta_hat = {:.6} rad, H_s = {:.6}",
        d.gamma, d.c_desired, d.theta_hat, d.gain
    );
    let _ = writeln!(
        out,
        "{:>4} {:>9} {:>9} {:>9} {:>10} {:>9} {:>9} {:>8} {:>8} {:>9} {:>8}  note",
        "step",
        "length_m",
        "width_m",
        "period_s",
        "C_after",
        "roll_rad",
        "N_min",
        "mu_max",
        "Mz_max",
        "yaw_Nms",
        "clear_mm"
    );
    for (s, r) in w.steps.iter().zip(rows) {
        let mut note = clamp_name(s.clamped).unwrap_or("").to_string();
        if !s.impact_admissible {
            note.push_str(" inadmissible-impact");
        }
        let _ = writeln!(
            out,
            "{:>4} {:>9.5} {:>9.5} {:>9.5} {:>10.6} {:>9.4} {:>9.1} {:>8.3} {:>8.3} {:>9.4} {:>8.1}  {}",
            s.step,
            s.step_length,
            r.foot_width,
            s.period,
            s.c_after,
            r.roll,
            r.contact.min_normal,
            r.contact.max_friction,
            r.contact.max_yaw_moment,
            r.yaw_impulse,
            1e3 * r.contact.min_clearance,
            note.trim()
        );
    }
    out.push_str(&super::end_line(w.fell.as_ref(), w.steps.len()));
    let _ = writeln!(
        out,
        "(the spatial walk is work in progress: docs/SEPARATION.md, \"The spatial walk\")"
    );
    out
}

#[allow(clippy::too_many_arguments)]
fn to_json<R: Walker<N>, L: LateralWalker, const N: usize>(
    w: &SpatialWalk<N>,
    rows: &[Row],
    lateral_opts: &pdac_sim::walk3d::Walk3dOptions,
    sets: &SpatialSettings,
    robot: &R,
    lateral: &L,
    name: &str,
) -> serde_json::Value {
    let steps: Vec<_> = w
        .steps
        .iter()
        .zip(rows)
        .enumerate()
        .map(|(i, (s, r))| {
            let p = w.placements.get(i);
            let mut v = step_json(s);
            let extra = serde_json::json!({
                "c_s": s.c_after,
                "foot_width": num(r.foot_width),
                "eps": num(r.eps),
                "opening": num(r.opening),
                "sagittal_period": s.period,
                // One contact ends both planes' steps on the spatial plant.
                "lateral_period": s.period,
                "phi_contact": num(r.roll),
                "min_normal": num(r.contact.min_normal),
                "max_friction": num(r.contact.max_friction),
                "max_yaw_moment": num(r.contact.max_yaw_moment),
                "yaw_impulse": num(r.yaw_impulse),
                "min_clearance": num(r.contact.min_clearance),
                // The 3-D walk's lateral keys, as far as the placement gives them: the next
                // sagittal period it aimed at, the interval it predicted, φ₁ and φ₃; the CIPM's
                // C_l, φ₀ and Δl are not realised on the 3-D joints (null).
                "next_sagittal_period": p.map_or(serde_json::Value::Null, |p| num(p.next_period)),
                "next_lateral_period": p.map_or(serde_json::Value::Null, |p| num(p.period)),
                "phi1_planned": p.map_or(serde_json::Value::Null, |p| num(p.phi1)),
                "phi3_planned": p.map_or(serde_json::Value::Null, |p| num(p.phi3)),
                "coupling_failed": (!r.eps.is_finite()).then_some("no_placement"),
                "c_l": null,
                "phi0": null,
                "dl": null,
            });
            if let (Some(v), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
                v.extend(e);
            }
            v
        })
        .collect();
    let placements: Vec<_> = w
        .placements
        .iter()
        .map(|p| {
            serde_json::json!({
                "eps": num(p.eps),
                "remaining": num(p.remaining),
                "next_period": num(p.next_period),
                "phi1": num(p.phi1),
                "period": num(p.period),
                "phi3": num(p.phi3),
                "t_b": num(p.t_b),
                "phi2_dot": num(p.phi2_dot),
                "energy_factor": num(p.energy_factor),
            })
        })
        .collect();
    serde_json::json!({
        "steps": steps,
        "fell": w.fell.is_some(),
        "fall_reason": w.fell.map(|f| f.to_string()),
        "fall_code": w.fell.map(|f| f.code()),
        "robot": name,
        "sagittal_robot": robot.name(),
        "lateral_robot": lateral.name(),
        "plant": "spatial",
        "command": command_json(&w.command),
        "design": design_json(&w.design),
        "placements": placements,
        "options": {
            "coupling": lateral_opts.coupling,
            "exact_coupling": lateral_opts.exact_coupling,
            "exact_dl": lateral_opts.exact_dl,
            "exact_amplitude": lateral_opts.exact_amplitude,
            "foot_width": lateral_opts.foot_width,
            "dt": sets.dt,
            "friction": sets.friction,
            "adapt_gain": sets.adapt_gain,
        },
    })
}

fn write_outputs<R: Walker<N>, const N: usize>(
    dir: &Path,
    w: &SpatialWalk<N>,
    spatial: &SpatialRobot,
    rows: &[Row],
    robot: &R,
) -> Result<Vec<String>, CliError> {
    super::walk::output_folder(dir)?;
    let mut files = vec!["steps.csv", "sagittal.csv", "spatial.csv"];
    files.extend(crate::plot_spatial::PLOT_FILES);
    crate::atomic::prepare_dir(dir, &files)?;
    let mut steps = String::from(
        "step,time,step_length,foot_width,period,c_before,c_after,velocity,theta_minus,\
         phi_contact,eps,opening,min_normal,max_friction,max_yaw_moment,yaw_impulse,\
         min_clearance\n",
    );
    for (s, r) in w.steps.iter().zip(rows) {
        let c = &r.contact;
        let _ = std::fmt::Write::write_fmt(
            &mut steps,
            format_args!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                s.step,
                s.time,
                s.step_length,
                r.foot_width,
                s.period,
                s.c_before,
                s.c_after,
                s.velocity,
                s.theta_minus,
                r.roll,
                r.eps,
                r.opening,
                c.min_normal,
                c.max_friction,
                c.max_yaw_moment,
                r.yaw_impulse,
                c.min_clearance
            ),
        );
    }
    crate::atomic::write(&dir.join("steps.csv"), steps.as_bytes())?;
    let joints: Vec<String> = robot.joint_names().iter().map(|j| j.to_string()).collect();
    let sag = super::walk::trace_csv(&joints, &w.trace);
    crate::atomic::write(&dir.join("sagittal.csv"), sag.as_bytes())?;
    let names = spatial.tree.joint_names();
    let mut csv = String::from("t,step");
    for j in &names {
        csv.push_str(&format!(",q_{j}"));
    }
    for j in &names {
        csv.push_str(&format!(",qd_{j}"));
    }
    csv.push_str(",force_x,force_y,force_z,yaw_moment\n");
    for s in &w.spatial_trace {
        csv.push_str(&format!("{},{}", s.t, s.step));
        for v in s.q.iter().chain(&s.qd).chain(&s.force) {
            csv.push_str(&format!(",{v}"));
        }
        csv.push_str(&format!(",{}\n", s.yaw_moment));
    }
    crate::atomic::write(&dir.join("spatial.csv"), csv.as_bytes())?;
    let mut written = vec![
        "steps.csv".to_string(),
        "sagittal.csv".into(),
        "spatial.csv".into(),
    ];
    written.extend(crate::plot_spatial::write_plots(dir, w, spatial)?);
    Ok(written)
}
