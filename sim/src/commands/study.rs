//! `pdac study`: the robustness studies of the sagittal walk on the full plant
//! ([`pdac_sim::study`]), with the paper's impact gain and the exact one side by side.
//!
//! `pdac study model-error|sensing|push|stability [--trials N] [--seed S] [--shard i/n]
//! [--out DIR] [--json]` runs a study (its shard) in parallel with a progress bar on stderr and
//! prints a summary (or, with `--json`, the mergeable JSON). With `--out DIR` it writes
//! `DIR/<kind>.json` (a shard: `DIR/<kind>.shard-i-of-n.json`) and, for a whole study, the map
//! `DIR/<kind>-map.{svg,png}`. `pdac study merge FILE… [--out DIR] [--json]` merges the
//! shards' JSON into the whole study's (the same as the unsharded run's).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use pdac_sim::study::{self, StudyConfig, StudyKind, StudyResult};
use plotters::prelude::*;

use crate::CliError;
use crate::plot::{PlotResult, atomically, fonts};
use pdac_runtime::math::Echo;

/// What to run.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum KindArg {
    /// Plant masses, COM offsets, inertias ±20 %, leg length ±5 %.
    ModelError,
    /// Encoder noise and quantisation, ankle bias, contact signal timing.
    Sensing,
    /// A horizontal impulse at the hip.
    Push,
    /// The return map's eigenvalues and the largest recovered perturbation of C.
    Stability,
    /// Merge the JSON of shards (the FILES).
    Merge,
}

// The limits of the flags (each trial is two walks; the progress bar shows them), the
// library's, which `merge` checks every shard's settings against too. `--scale` is bounded
// since `--scale 1e7` asked the full plant for a history of 10⁵ s of states (28 GB).
use pdac_sim::study::{
    MAX_BISECT_ITERS as MAX_BISECT, MAX_DT, MAX_MAP_N, MAX_MAP_REPS, MAX_SCALE, MAX_TRIALS,
    MIN_STEPS,
};

/// A fraction as a percentage, or `none` where there is nothing to take it of.
fn percent(v: f64, none: &str) -> String {
    if v.is_finite() {
        format!("{:.1} %", 100.0 * v)
    } else {
        none.to_string()
    }
}

/// Run the study on one robot (any walker).
fn run_on<R: pdac_runtime::Walker<N> + Sync, const N: usize>(
    robot: &R,
    cfg: &StudyConfig,
    bar: &indicatif::ProgressBar,
) -> Result<StudyResult, CliError> {
    if cfg.kind == StudyKind::ModelError
        && let Some(missing) = study::model_error_missing(robot)
    {
        return Err(CliError::msg(format!(
            "the model-error study perturbs a three-link walker's leg and trunk parameters; \
             robot '{}' has no parameter '{missing}' (the sensing, push and stability studies \
             walk any robot)",
            robot.name()
        )));
    }
    Ok(study::run(robot, cfg, || bar.inc(1)))
}

/// Arguments of `pdac study`.
#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub struct StudyArgs {
    /// The study (or `merge`).
    #[arg(value_enum)]
    pub kind: KindArg,
    /// `merge`: the shards' JSON files.
    pub files: Vec<PathBuf>,
    /// The robot: any spec file (compiled now unless it is one compiled into pdac) or a
    /// compiled-in robot's name. The model-error study needs a three-link walker's leg and
    /// trunk parameters (the reference robot's); the others take any walker.
    #[arg(long, default_value = "robots/gorilla2/sagittal.toml")]
    pub robot: String,
    /// Random trials (each walked with both gains).
    #[arg(long, default_value_t = 1000)]
    pub trials: usize,
    /// Trial i draws its disturbance from seed S + i.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Run the jobs with index ≡ i (mod n): `i/n`.
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Steps per walk (the first 5 ramp the step length up), in [2, 10000].
    #[arg(long, default_value_t = 15)]
    pub steps: usize,
    /// The full plant's integration step (s), in [1e-6, 0.002]; a walk may take at most 2e8
    /// integration steps, estimated as --steps × 0.7 s / --dt.
    #[arg(long, default_value_t = 2e-4)]
    pub dt: f64,
    /// Multiply every disturbance's size by this, in [0, 100] (0: none; 100 makes the contact
    /// signal up to 1 s late or early, the ankle bias ±2 rad).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Grid points per axis of the map (0: no map).
    #[arg(long)]
    pub map_n: Option<usize>,
    /// Walks per map cell.
    #[arg(long, default_value_t = 1)]
    pub map_reps: usize,
    /// Stability: skip the eigenvalues and the bisection.
    #[arg(long)]
    pub no_analysis: bool,
    /// Stability: halvings of the bisection of the recovered perturbation.
    #[arg(long, default_value_t = 20)]
    pub bisect_iters: usize,
    /// Solve the gait design of the command first (the spec's `[gait]` parameter) and start
    /// every walk on the designed gait (a robot whose own parameters do not walk: a slope
    /// walker on level ground).
    #[arg(long)]
    pub design: bool,
    /// Write the JSON and the map here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
}

fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = || CliError::msg(format!("--shard: expected i/n with 0 <= i < n, got '{s}'"));
    let (a, b) = s.split_once('/').ok_or_else(bad)?;
    let (i, n) = (
        a.trim().parse::<usize>().map_err(|_| bad())?,
        b.trim().parse::<usize>().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Run `pdac study`.
pub fn run(a: &StudyArgs) -> Result<(), CliError> {
    if let Some(dir) = &a.out {
        super::walk::check_output_folder(dir)?;
    }
    let result = match a.kind {
        KindArg::Merge => {
            if a.files.is_empty() {
                return Err(CliError::msg("merge: give the shards' JSON files"));
            }
            let mut parts = vec![];
            for f in &a.files {
                let text = pdac_codegen::input::read_input(f)
                    .map_err(|e| CliError::msg(format!("{}: {e}", f.display())))?;
                let v: serde_json::Value = serde_json::from_str(&text)
                    .map_err(|e| CliError::msg(format!("{}: {e}", f.display())))?;
                // Every shard is checked against the command line's limits (and the rest of
                // `StudyResult::check`) before its numbers are used.
                let r = StudyResult::from_json(&v)
                    .map_err(|e| CliError::msg(format!("{}: {e}", f.display())))?;
                parts.push((f.display().to_string(), r));
            }
            study::merge_named(&parts).map_err(CliError::Message)?
        }
        k => {
            if !a.files.is_empty() {
                return Err(CliError::msg("only `merge` takes files"));
            }
            let kind = match k {
                KindArg::ModelError => StudyKind::ModelError,
                KindArg::Sensing => StudyKind::Sensing,
                KindArg::Push => StudyKind::Push,
                _ => StudyKind::Stability,
            };
            use super::walk::{MAX_STEPS, MIN_DT};
            if !(a.dt.is_finite() && (MIN_DT..=MAX_DT).contains(&a.dt)) {
                return Err(CliError::msg(format!(
                    "--dt: must be in [{MIN_DT:e}, {MAX_DT}] s, got {}",
                    Echo(a.dt)
                )));
            }
            if !(a.scale.is_finite() && (0.0..=MAX_SCALE).contains(&a.scale)) {
                return Err(CliError::msg(format!(
                    "--scale: must be in [0, {MAX_SCALE}], got {}",
                    Echo(a.scale)
                )));
            }
            if !(MIN_STEPS..=MAX_STEPS).contains(&a.steps) {
                return Err(CliError::msg(format!(
                    "--steps: must be in [{MIN_STEPS}, {MAX_STEPS}], got {}",
                    a.steps
                )));
            }
            let period = pdac_sim::walk::Command::default().period;
            let work = pdac_sim::walk::integration_steps(a.steps, period, a.dt);
            if work > pdac_sim::walk::MAX_INTEGRATION_STEPS {
                return Err(CliError::msg(format!(
                    "--steps {} with --dt {} s: about {work:.1e} integration steps a walk (of \
                     {period} s steps), more than the {} a walk may take; walk fewer --steps or \
                     take a larger --dt",
                    a.steps,
                    Echo(a.dt),
                    Echo(pdac_sim::walk::MAX_INTEGRATION_STEPS)
                )));
            }
            for (flag, v, max) in [
                ("--trials", a.trials, MAX_TRIALS),
                ("--map-n", a.map_n.unwrap_or(0), MAX_MAP_N),
                ("--map-reps", a.map_reps, MAX_MAP_REPS),
                ("--bisect-iters", a.bisect_iters, MAX_BISECT),
            ] {
                if v > max {
                    return Err(CliError::msg(format!("{flag}: at most {max}, got {v}")));
                }
            }
            let mut cfg = StudyConfig::new(kind);
            cfg.trials = a.trials;
            cfg.seed = a.seed;
            cfg.shard = parse_shard(&a.shard)?;
            cfg.steps = a.steps;
            cfg.dt = a.dt;
            cfg.scale = a.scale;
            if let Some(n) = a.map_n {
                cfg.map_n = if kind == StudyKind::Stability { 0 } else { n };
            }
            cfg.map_reps = a.map_reps.max(1);
            cfg.analysis = kind == StudyKind::Stability && !a.no_analysis;
            cfg.bisect_iters = a.bisect_iters;
            cfg.design = a.design;
            let (i, n) = cfg.shard;
            if n > cfg.jobs().max(1) {
                return Err(CliError::msg(format!(
                    "--shard {i}/{n}: {n} shards of a study of {} jobs (at most one shard a job)",
                    cfg.jobs()
                )));
            }
            let count = (0..cfg.jobs()).filter(|j| j % n == i).count();
            let bar = indicatif::ProgressBar::new(count as u64);
            if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
                "{} {{bar:40}} {{pos}}/{{len}} jobs ({{elapsed}}, eta {{eta}})",
                kind.name()
            )) {
                bar.set_style(style);
            }
            let robot = crate::registry::resolve(&a.robot, &[])?;
            let r = crate::with_walker!(robot, |r| run_on(&r, &cfg, &bar), {
                Err(CliError::msg(
                    "the studies walk a sagittal robot: give a spec file (robots/gorilla2/sagittal.toml)",
                ))
            })?;
            bar.finish_and_clear();
            r
        }
    };
    if let Some(dir) = &a.out {
        write_outputs(dir, &result)?;
    }
    // Nothing read from a shard reaches the terminal raw: the summary's text through
    // `terminal_text`, the JSON with every control character escaped.
    let text = if a.json {
        format!("{}\n", json_text(&serde_json::to_string(&result)?))
    } else {
        super::terminal_text(&summary(&result))
    };
    super::walk::print(&text)
}

/// JSON text with the control characters serde_json leaves raw (DEL, the C1 controls such as
/// U+009B, a terminal's CSI) and the line separators U+2028 and U+2029 written as `\uXXXX`
/// escapes: the same JSON value, safe to print.
fn json_text(json: &str) -> String {
    let mut out = String::with_capacity(json.len());
    for c in json.chars() {
        // Below U+0020 serde_json escapes them in strings; outside strings they are the
        // pretty printer's line breaks.
        if (c.is_control() && c >= '\u{7f}') || matches!(c, '\u{2028}' | '\u{2029}') {
            out.push_str(&format!("\\u{:04x}", c as u32));
        } else {
            out.push(c);
        }
    }
    out
}

fn file_stem(r: &StudyResult) -> String {
    let (i, n) = r.config.shard;
    if n > 1 {
        format!("{}.shard-{i}-of-{n}", r.config.kind.name())
    } else {
        r.config.kind.name().to_string()
    }
}

fn write_outputs(dir: &Path, r: &StudyResult) -> Result<(), CliError> {
    super::walk::output_folder(dir)?;
    let stem = file_stem(r);
    let json = json_text(&serde_json::to_string_pretty(r)?);
    crate::atomic::write(&dir.join(format!("{stem}.json")), json.as_bytes())?;
    if r.config.shard.1 == 1
        && let (Some(axes), Some((paper, exact))) = (r.config.kind.map_axes(), study::map_rates(r))
    {
        let name = r.config.kind.name();
        let scale = r.config.scale;
        let (x, y) = (
            (axes[0].0, axes[0].1 * scale, axes[0].2 * scale),
            (axes[1].0, axes[1].1, axes[1].2),
        );
        // The second axis of the model-error and sensing maps scales too.
        let y = if r.config.kind == StudyKind::Push {
            y
        } else {
            (y.0, y.1 * scale, y.2 * scale)
        };
        let size = (1200, 560);
        atomically(&dir.join(format!("{name}-map.svg")), |p| {
            heatmaps(
                SVGBackend::new(p, size).into_drawing_area(),
                name,
                x,
                y,
                &paper,
                &exact,
            )
        })?;
        atomically(&dir.join(format!("{name}-map.png")), |p| {
            heatmaps(
                BitMapBackend::new(p, size).into_drawing_area(),
                name,
                x,
                y,
                &paper,
                &exact,
            )
        })?;
    }
    Ok(())
}

fn colour(rate: f64) -> RGBColor {
    if rate.is_nan() {
        return RGBColor(200, 200, 200);
    }
    // Red (0 %) → yellow → green (100 %).
    let r = rate.clamp(0.0, 1.0);
    if r < 0.5 {
        RGBColor(220, (440.0 * r) as u8, 40)
    } else {
        RGBColor((220.0 * (2.0 - 2.0 * r)) as u8, 200, 40)
    }
}

fn heatmaps<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    name: &str,
    x: (&str, f64, f64),
    y: (&str, f64, f64),
    paper: &[Vec<f64>],
    exact: &[Vec<f64>],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let text = fonts();
    root.fill(&WHITE)?;
    let panels = root.split_evenly((1, 2));
    for (area, (title, rates)) in panels
        .iter()
        .zip([("paper's H_s", paper), ("exact impact gain", exact)])
    {
        let n = rates.len().max(1);
        let (dx, dy) = (
            (x.2 - x.1) / (n.max(2) - 1) as f64,
            (y.2 - y.1) / (n.max(2) - 1) as f64,
        );
        let mut b = ChartBuilder::on(area);
        b.margin(15);
        if text {
            b.caption(format!("{name}: survival, {title}"), ("sans-serif", 20))
                .x_label_area_size(40)
                .y_label_area_size(60);
        }
        let mut chart = b.build_cartesian_2d(
            (x.1 - 0.5 * dx)..(x.2 + 0.5 * dx),
            (y.1 - 0.5 * dy)..(y.2 + 0.5 * dy),
        )?;
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh();
        if text {
            mesh.x_desc(x.0).y_desc(y.0);
        } else {
            mesh.x_labels(0).y_labels(0);
        }
        mesh.draw()?;
        for (iy, row) in rates.iter().enumerate() {
            for (ix, r) in row.iter().enumerate() {
                let (cx, cy) = (x.1 + dx * ix as f64, y.1 + dy * iy as f64);
                chart.draw_series(std::iter::once(Rectangle::new(
                    [
                        (cx - 0.5 * dx, cy - 0.5 * dy),
                        (cx + 0.5 * dx, cy + 0.5 * dy),
                    ],
                    colour(*r).filled(),
                )))?;
                if text && !r.is_nan() {
                    chart.draw_series(std::iter::once(Text::new(
                        format!("{:.0}", 100.0 * r),
                        (cx - 0.2 * dx, cy + 0.15 * dy),
                        ("sans-serif", 12),
                    )))?;
                }
            }
        }
    }
    root.present()?;
    Ok(())
}

fn summary(r: &StudyResult) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let c = &r.config;
    let (p, e) = study::trial_survival(r);
    let _ = writeln!(
        out,
        "{} study: {} trials (seed {}, shards {} of {}), {} steps, dt {}, scale {}",
        c.kind.name(),
        p.n,
        c.seed,
        r.shards
            .iter()
            .map(|s| s.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        c.shard.1,
        c.steps,
        Echo(c.dt),
        Echo(c.scale)
    );
    let _ = writeln!(
        out,
        "survival: paper {}/{} ({}), exact {}/{} ({})",
        p.survived,
        p.n,
        percent(p.rate(), "no trials"),
        e.survived,
        e.n,
        percent(e.rate(), "no trials")
    );
    let (lp, le) = study::step_length_error(r);
    let _ = writeln!(
        out,
        "survivors' last step off lambda^d = 0.15 m by (median): paper {}, exact {}",
        percent(lp, "none survived"),
        percent(le, "none survived")
    );
    for (code, a, b) in study::fall_counts(r) {
        let _ = writeln!(out, "  fell: {code}: paper {a}, exact {b}");
    }
    if let Some((mp, me)) = study::map_rates(r) {
        let cells = mp.iter().flatten().filter(|v| !v.is_nan()).count();
        let mean = |m: &Vec<Vec<f64>>| {
            m.iter().flatten().filter(|v| !v.is_nan()).sum::<f64>() / cells.max(1) as f64
        };
        let _ = writeln!(
            out,
            "map ({} x {} cells): mean survival paper {:.1} %, exact {:.1} %",
            c.map_n,
            c.map_n,
            100.0 * mean(&mp),
            100.0 * mean(&me)
        );
        for (name, m) in [("paper", &mp), ("exact", &me)] {
            let _ = writeln!(out, "  {name} (rows: y from low to high; columns: x)");
            for row in m {
                let cells: Vec<String> =
                    row.iter().map(|v| format!("{:>4.0}", 100.0 * v)).collect();
                let _ = writeln!(out, "   {}", cells.join(""));
            }
        }
    }
    if let Some(a) = &r.analysis {
        let _ = writeln!(
            out,
            "return map after the impact ending step {}:",
            a.after_step
        );
        for g in &a.gains {
            let eig: Vec<String> = g
                .eigenvalues
                .iter()
                .map(|(re, im)| {
                    if im.abs() > 1e-12 {
                        format!("{re:.4}{im:+.4}i")
                    } else {
                        format!("{re:.4}")
                    }
                })
                .collect();
            let _ = writeln!(
                out,
                "  {}: C* = {:.6}; reduced dC'/dC = {:.3e} (open loop {:.6}); full dC_k+1/dC_k = {:.4}, dC_k+2/dC_k = {:.4}",
                g.gain,
                g.c_nominal,
                g.reduced_eigenvalue,
                g.reduced_open_loop_eigenvalue,
                g.full_c_derivative,
                g.full_c_derivative_2
            );
            let _ = writeln!(
                out,
                "    eigenvalues of the 6x6 Jacobian: {}",
                eig.join(", ")
            );
            let _ = writeln!(
                out,
                "    recovered: dC up to +{:.4}, down to -{:.4}",
                g.recovered_up, g.recovered_down
            );
        }
    }
    out
}
