//! `pdac walk --robot robots/gorilla2`: the paper's 3-D walk (sagittal and lateral PDAC
//! coupled through the foot width, `pdac_sim::walk3d`). Prints one row per step (step length,
//! foot width, sagittal and lateral periods, C_s, C_l, ε, velocity).
//!
//! `--json` prints the sagittal walk's keys (`steps[]` with `step`, `step_length`, `period`,
//! `c_before`, `c_after`, `velocity`, …; `fell`, `fall_reason`, `design`, …) plus, per step,
//! `foot_width`, `eps`, `lateral_period`, `c_s`, `c_l`, `phi0`, `dl`, … and a `lateral_design`
//! object. `--out DIR` writes `steps.csv`, `sagittal.csv`, `lateral.csv`, the figures
//! `fig13.{svg,png}` (joint angles, lateral (a) and sagittal (b)), `fig14.{svg,png}` (angular
//! velocities), `fig7c.{svg,png}` (the CIPM phase portrait) and `walk.svg` (the stick-figure
//! animation, side and front views), each written atomically.

use std::io::IsTerminal;

use pdac_runtime::lateral::Gain;
use pdac_runtime::{LateralWalker, Walker};
use pdac_sim::walk3d::{Walk3d, Walk3dOptions, walk3d};

use super::walk::{
    WalkArgs, clamp_name, command_json, design_json, plant_name, print, settings, step_json,
};
use crate::CliError;

/// Run the 3-D walk of the compiled-in reference robot (the registry recognised its two specs).
pub fn run(a: &WalkArgs) -> Result<(), CliError> {
    let robot = pdac_generated::gorilla2_sagittal::Robot::default();
    let lateral = pdac_generated::gorilla2_lateral::Robot::default();
    run_with(a, &robot, &lateral, "gorilla2")
}

/// Run the 3-D walk of a folder's two plane models compiled now, on tapes.
pub fn run_pair(
    a: &WalkArgs,
    sagittal: Box<pdac_codegen::compile::Compiled>,
    lateral: &pdac_codegen::compile::Compiled,
    name: &str,
) -> Result<(), CliError> {
    let lateral = pdac_sim::tape_lateral::TapeLateral::new(lateral)?;
    crate::with_walker!(
        crate::registry::Robot::Compiled(sagittal),
        |r| run_with(a, &r, &lateral, name),
        Err(CliError::msg("a folder inside a folder"))
    )
}

/// Run the 3-D walk of a sagittal robot and a lateral one; `name` is the JSON's `robot`.
fn run_with<R: Walker<N>, L: LateralWalker, const N: usize>(
    a: &WalkArgs,
    robot: &R,
    lateral: &L,
    name: &str,
) -> Result<(), CliError> {
    let (cmd, sagittal, kind) = settings(a)?;
    if !(a.foot_width.is_finite() && a.foot_width > 0.0) {
        return Err(CliError::msg(format!(
            "--foot-width: must be positive, got {}",
            a.foot_width
        )));
    }
    let mut opts = Walk3dOptions {
        sagittal,
        lateral_gain: Gain::Paper,
        foot_width: a.foot_width,
        coupling: !a.no_coupling,
        exact_coupling: !a.linear_coupling,
        exact_dl: !a.approximate,
        exact_amplitude: !a.approximate,
        ..Walk3dOptions::default()
    };
    opts.lateral.kv = a.kv;
    opts.lateral.connection = a.connection_gain;
    if let (Some(dt), pdac_sim::walk::PlantKind::Full) = (a.dt, kind) {
        opts.lateral.dt = dt;
    }
    let bar = (!a.json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(cmd.steps as u64);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("walking in 3-D {bar:40} {pos}/{len} steps")
        {
            b.set_style(style);
        }
        b
    });
    let w = walk3d(robot, lateral, kind, &cmd, &opts, |i| {
        if let Some(b) = &bar {
            b.set_position(i as u64);
        }
    })
    .map_err(super::walk_error)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let mut written = Vec::new();
    if let Some(dir) = &a.out {
        written = write_outputs(dir, &w)?;
    }
    let text = if a.json {
        format!("{}\n", to_json(&w, &opts, robot, lateral, name))
    } else {
        let mut t = table(&w);
        if let Some(dir) = &a.out {
            t.push_str(&super::wrote_to(dir, &written));
        }
        t
    };
    print(&text)
}

/// Mean of the last `k` values (the steady state).
fn steady(values: impl DoubleEndedIterator<Item = f64>, k: usize) -> Option<f64> {
    let v: Vec<f64> = values.rev().take(k).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn table<const N: usize>(w: &Walk3d<N>) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let d = &w.design;
    let l = &w.lateral_design;
    let _ = writeln!(
        out,
        "gorilla2 in 3-D on the {} plant: T^d = {} s, lambda^d = {} m, ramp {} steps",
        plant_name(w.plant),
        w.command.period,
        w.command.step_length,
        w.command.ramp_steps
    );
    let _ = writeln!(
        out,
        "sagittal: gamma = {:.9} rad, C^d = {:.9} (D(0) = 0), theta_hat = {:.6} rad, H_s = {:.6}",
        d.gamma, d.c_desired, d.theta_hat, d.gain
    );
    let _ = writeln!(
        out,
        "lateral: phi0^d = {:.6} rad (rocking period {:.6} s), dl = {:.3} mm, phi1 = {:.5}, \
         phi2 = {:.5}; released at rest at phi0 = {:.5} rad for a first step of {:.4} s",
        l.phi0_d,
        l.period,
        1e3 * l.periodic.dl,
        l.periodic.phi1,
        l.periodic.phi2,
        l.start.phi0,
        l.first_period
    );
    let _ = writeln!(
        out,
        "{:>4} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10} {:>9} {:>8}  note",
        "step", "length_m", "width_m", "T_s_s", "T_l_s", "C_s", "C_l", "eps_mrad", "vel_m/s"
    );
    for s in &w.steps {
        let g = &s.sagittal;
        let mut note = clamp_name(g.clamped).unwrap_or("").to_string();
        if let Some(why) = s.coupling_failed {
            note.push_str(&format!(" coupling-failed:{why}"));
        }
        if !g.impact_admissible {
            note.push_str(" inadmissible-impact");
        }
        let _ = writeln!(
            out,
            "{:>4} {:>9.5} {:>9.5} {:>9.5} {:>9.5} {:>10.6} {:>10.6} {:>9.4} {:>8.4}  {}",
            g.step,
            g.step_length,
            s.foot_width,
            g.period,
            s.lateral_period,
            g.c_after,
            s.c_l,
            1e3 * s.eps,
            g.velocity,
            note.trim()
        );
    }
    out.push_str(&super::end_line(w.fell.as_ref(), w.steps.len()));
    let k = 10.min(w.steps.len());
    if let (Some(len), Some(t), Some(v)) = (
        steady(w.steps.iter().map(|s| s.sagittal.step_length), k),
        steady(w.steps.iter().map(|s| s.sagittal.period), k),
        steady(w.steps.iter().map(|s| s.sagittal.velocity), k),
    ) {
        let _ = writeln!(
            out,
            "last {k} steps: step length {len:.4} m, period {t:.4} s, velocity {v:.4} m/s \
             (the paper: about 0.15 m, 0.7 s, 0.23 m/s)"
        );
    }
    out
}

fn to_json<R: Walker<N>, L: LateralWalker, const N: usize>(
    w: &Walk3d<N>,
    opts: &Walk3dOptions,
    robot: &R,
    lateral: &L,
    name: &str,
) -> serde_json::Value {
    let steps: Vec<_> = w
        .steps
        .iter()
        .map(|s| {
            let g = &s.sagittal;
            let mut v = step_json(g);
            let lateral = serde_json::json!({
                "c_s": g.c_after,
                "foot_width": s.foot_width,
                "eps": s.eps,
                "sagittal_period": g.period,
                "lateral_period": s.lateral_period,
                "next_sagittal_period": s.next_sagittal_period,
                "next_lateral_period": s.next_lateral_period,
                "c_l": s.c_l,
                "phi0": s.phi0,
                "dl": s.dl,
                "phi1_planned": s.phi1_planned,
                "phi_contact": s.phi_contact,
                "phi3_planned": s.phi3_planned,
                "coupling_failed": s.coupling_failed,
            });
            if let (Some(v), serde_json::Value::Object(l)) = (v.as_object_mut(), lateral) {
                v.extend(l);
            }
            v
        })
        .collect();
    let l = &w.lateral_design;
    serde_json::json!({
        "steps": steps,
        "fell": w.fell.is_some(),
        "fall_reason": w.fell.map(|f| f.to_string()),
        "robot": name,
        "sagittal_robot": robot.name(),
        "lateral_robot": lateral.name(),
        "plant": plant_name(w.plant),
        "command": command_json(&w.command),
        "design": design_json(&w.design),
        "lateral_design": {
            "phi0_d": l.phi0_d,
            "period": l.period,
            "dl": l.periodic.dl,
            "phi1": l.periodic.phi1,
            "phi2": l.periodic.phi2,
            "start_phi0": l.start.phi0,
            "start_dl": l.start.dl,
            "first_period": l.first_period,
            "foot_width": opts.foot_width,
        },
        "options": {
            "coupling": opts.coupling,
            "exact_coupling": opts.exact_coupling,
            "exact_dl": opts.exact_dl,
            "exact_amplitude": opts.exact_amplitude,
            "lateral_kv": opts.lateral.kv,
            "lateral_connection_gain": opts.lateral.connection,
        },
    })
}

fn write_outputs<const N: usize>(
    dir: &std::path::Path,
    w: &Walk3d<N>,
) -> Result<Vec<String>, CliError> {
    let mut files = vec!["steps.csv", "sagittal.csv", "lateral.csv"];
    files.extend(crate::plot3d::PLOT_FILES);
    crate::atomic::prepare_dir(dir, &files)?;
    let mut steps = String::from(
        "step,time,step_length,foot_width,sagittal_period,lateral_period,c_s,c_l,eps,velocity,phi0,dl\n",
    );
    for s in &w.steps {
        let g = &s.sagittal;
        steps.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}\n",
            g.step,
            g.time,
            g.step_length,
            s.foot_width,
            g.period,
            s.lateral_period,
            g.c_after,
            s.c_l,
            s.eps,
            g.velocity,
            s.phi0,
            s.dl
        ));
    }
    crate::atomic::write(&dir.join("steps.csv"), steps.as_bytes())?;
    let sag = super::walk::trace_csv(&w.joints, &w.sagittal_trace);
    crate::atomic::write(&dir.join("sagittal.csv"), sag.as_bytes())?;
    let mut lat = String::from("t,step,phase,phi,phi_dot,l,l_dot,phi_world,foot_y,com_y,com_z,c\n");
    for s in &w.lateral_trace {
        lat.push_str(&format!(
            "{},{},{:?},{},{},{},{},{},{},{},{},{}\n",
            s.t,
            s.step,
            s.phase,
            s.phi,
            s.phi_dot,
            s.l,
            s.l_dot,
            s.phi_world,
            s.foot_y,
            s.com[0],
            s.com[1],
            s.c
        ));
    }
    crate::atomic::write(&dir.join("lateral.csv"), lat.as_bytes())?;
    let mut written = vec![
        "steps.csv".to_string(),
        "sagittal.csv".into(),
        "lateral.csv".into(),
    ];
    written.extend(crate::plot3d::write_plots(dir, w)?);
    Ok(written)
}
