//! `pdac study`: the robustness studies of the sagittal walk on the full plant
//! ([`pdac_sim::study`]), with the paper's impact gain and the exact one side by side.
//!
//! `pdac study model-error|sensing|push|stability [--trials N] [--seed S] [--shard i/n]
//! [--out DIR] [--json]` runs a study (its shard) in parallel with a progress bar on stderr and
//! prints a summary (or, with `--json`, the mergeable JSON). With `--out DIR` it writes
//! `DIR/<kind>.json` (a shard: `DIR/<kind>.shard-i-of-n.json`) and, for a whole study, the map
//! `DIR/<kind>-map.{svg,png}`. `pdac study merge FILE… [--out DIR] [--json]` merges the
//! shards' JSON into the whole study's (the same as the unsharded run's).
//!
//! `--plant spatial` runs the model-error, sensing and push studies on the 3-D plant of
//! `--spatial-robot` (default `robots/gorilla2/spatial.toml`; the sagittal robot the compiled-in
//! reference one), at most 8 steps a walk (the unperturbed spatial walk's), no map;
//! `--push-direction lateral` pushes sideways (spatial plant only). Every refused flag is a
//! [`StudyArgError`].

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use pdac_sim::study::{
    self, PushDirection, StudyConfig, StudyConfigError, StudyKind, StudyPlant, StudyResult,
};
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

/// The plant a study walks.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PlantArg {
    /// The planar full plant of the sagittal robot.
    Full,
    /// The 3-D tree of `--spatial-robot`.
    Spatial,
}

impl From<PlantArg> for StudyPlant {
    fn from(a: PlantArg) -> Self {
        match a {
            PlantArg::Full => StudyPlant::Full,
            PlantArg::Spatial => StudyPlant::Spatial,
        }
    }
}

/// The direction of the push study's impulse.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PushDirectionArg {
    /// Forward or backward, up to ±8 N s.
    Sagittal,
    /// Sideways, up to ±4 N s (`--plant spatial` only).
    Lateral,
}

impl From<PushDirectionArg> for PushDirection {
    fn from(a: PushDirectionArg) -> Self {
        match a {
            PushDirectionArg::Sagittal => PushDirection::Sagittal,
            PushDirectionArg::Lateral => PushDirection::Lateral,
        }
    }
}

/// Why `pdac study`'s flags or files are refused (printed by `main` through [`CliError`]),
/// each naming the flag or the file.
#[derive(Debug, thiserror::Error)]
pub enum StudyArgError {
    /// `merge` without files.
    #[error("merge: give the shards' JSON files")]
    MergeWithoutFiles,
    /// Files for a study.
    #[error("only `merge` takes files")]
    FilesWithoutMerge,
    /// A shard's file that cannot be read or is not a study result.
    #[error("{file}: {why}")]
    File {
        /// The file.
        file: String,
        /// Why.
        why: String,
    },
    /// Shards that do not merge.
    #[error(transparent)]
    Merge(#[from] study::MergeError),
    /// `--dt` out of range.
    #[error("--dt: must be in [{min:e}, {MAX_DT}] s, got {got}", min = super::walk::MIN_DT, got = Echo(*.0))]
    Dt(f64),
    /// `--scale` out of range.
    #[error("--scale: must be in [0, {MAX_SCALE}], got {got}", got = Echo(*.0))]
    Scale(f64),
    /// `--steps` out of range.
    #[error("--steps: must be in [{MIN_STEPS}, {max}], got {0}", max = super::walk::MAX_STEPS)]
    Steps(usize),
    /// Too long a walk.
    #[error(
        "--steps {steps} with --dt {dt_} s: about {work:.1e} integration steps a walk (of \
         {period} s steps), more than the {max} a walk may take; walk fewer --steps or take a \
         larger --dt",
        dt_ = Echo(*dt),
        max = Echo(pdac_sim::walk::MAX_INTEGRATION_STEPS)
    )]
    TooMuchWork {
        /// `--steps`.
        steps: usize,
        /// `--dt`.
        dt: f64,
        /// The estimate.
        work: f64,
        /// The command's period.
        period: f64,
    },
    /// A count above its limit.
    #[error("{flag}: at most {max}, got {got}")]
    TooLarge {
        /// The flag.
        flag: &'static str,
        /// The limit.
        max: usize,
        /// The value.
        got: usize,
    },
    /// `--shard` not `i/n`.
    #[error("--shard: expected i/n with 0 <= i < n, got '{0}'")]
    Shard(String),
    /// More shards than jobs.
    #[error("--shard {i}/{n}: {n} shards of a study of {jobs} jobs (at most one shard a job)")]
    TooManyShards {
        /// The shard.
        i: usize,
        /// Of.
        n: usize,
        /// The study's jobs.
        jobs: usize,
    },
    /// The model-error study of a robot without the three-link walker's parameters.
    #[error(
        "the model-error study perturbs a three-link walker's leg and trunk parameters; robot \
         '{robot}' has no parameter '{missing}' (the sensing, push and stability studies walk \
         any robot)"
    )]
    ModelErrorParameters {
        /// The robot.
        robot: String,
        /// The parameter it lacks.
        missing: &'static str,
    },
    /// A robot that is not a sagittal walker.
    #[error("the studies walk a sagittal robot: give a spec file (robots/gorilla2/sagittal.toml)")]
    NotSagittal,
    /// A spatial study of another robot than the compiled-in reference one.
    #[error(
        "--plant spatial walks the compiled-in reference robot (robots/gorilla2/sagittal.toml) \
         on --spatial-robot, got --robot {0}"
    )]
    SpatialRobot(String),
    /// A combination of the settings the study refuses (its JSON field's name, as a flag).
    #[error("--{text}", text = flag_text(.0))]
    Config(#[from] StudyConfigError),
    /// The spatial study could not start.
    #[error(transparent)]
    Spatial(#[from] study::StudyError),
}

/// A settings error named by the flag that sets its field (`map_n` → `map-n`).
fn flag_text(e: &StudyConfigError) -> String {
    let t = e.to_string();
    match t.split_once(':') {
        Some((field, rest)) => format!("{}:{rest}", field.replace('_', "-")),
        None => t,
    }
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
        return Err(StudyArgError::ModelErrorParameters {
            robot: robot.name().to_string(),
            missing,
        }
        .into());
    }
    Ok(study::run(robot, cfg, || bar.inc(1)))
}

/// Run the study on the spatial plant of `spatial_robot`, its sagittal robot the compiled-in
/// reference one and its lateral plane placed by the lateral robot with the spatial robot's
/// CIPM (as `sim/examples/spatial_walk.rs`).
fn run_spatial(
    spatial_robot: &Path,
    cfg: &StudyConfig,
    bar: &indicatif::ProgressBar,
) -> Result<StudyResult, CliError> {
    let spatial = pdac_sim::walk_spatial::SpatialRobot::load(spatial_robot)?;
    let mut lateral = pdac_generated::gorilla2_lateral::Robot::default();
    lateral.params.m_body = spatial.mass;
    lateral.params.Ixx_body = spatial.cipm.inertia;
    lateral.params.l0 = spatial.cipm.l0;
    let sp = study::SpatialStudy {
        spatial: &spatial,
        lateral: &lateral,
    };
    let r = study::run_spatial(
        &pdac_generated::gorilla2_sagittal::Robot::default(),
        &sp,
        cfg,
        || bar.inc(1),
    )
    .map_err(StudyArgError::from)?;
    Ok(r)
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
    /// Steps per walk (the first 5 ramp the step length up), in [2, 10000]; default 15, on the
    /// spatial plant 8 (at most 8: the steps its unperturbed walk completes).
    #[arg(long)]
    pub steps: Option<usize>,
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
    /// The plant walked: the planar full plant, or the 3-D tree of --spatial-robot (the
    /// model-error, sensing and push studies).
    #[arg(long, value_enum, default_value = "full")]
    pub plant: PlantArg,
    /// The spatial robot's file (`--plant spatial`).
    #[arg(long, default_value = "robots/gorilla2/spatial.toml")]
    pub spatial_robot: PathBuf,
    /// The push study's direction (lateral: `--plant spatial` only).
    #[arg(long, value_enum, default_value = "sagittal")]
    pub push_direction: PushDirectionArg,
    /// Write the JSON and the map here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the JSON instead of the summary.
    #[arg(long)]
    pub json: bool,
}

fn parse_shard(s: &str) -> Result<(usize, usize), StudyArgError> {
    let bad = || StudyArgError::Shard(s.to_string());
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
                return Err(StudyArgError::MergeWithoutFiles.into());
            }
            let mut parts = vec![];
            for f in &a.files {
                let file = |why: String| StudyArgError::File {
                    file: f.display().to_string(),
                    why,
                };
                let text = pdac_codegen::input::read_input(f).map_err(|e| file(e.to_string()))?;
                let v: serde_json::Value =
                    serde_json::from_str(&text).map_err(|e| file(e.to_string()))?;
                // Every shard is checked against the command line's limits (and the rest of
                // `StudyResult::check`) before its numbers are used.
                let r = StudyResult::from_json(&v).map_err(|e| file(e.to_string()))?;
                parts.push((f.display().to_string(), r));
            }
            study::merge_named(&parts).map_err(StudyArgError::from)?
        }
        k => {
            if !a.files.is_empty() {
                return Err(StudyArgError::FilesWithoutMerge.into());
            }
            let kind = match k {
                KindArg::ModelError => StudyKind::ModelError,
                KindArg::Sensing => StudyKind::Sensing,
                KindArg::Push => StudyKind::Push,
                _ => StudyKind::Stability,
            };
            let plant = StudyPlant::from(a.plant);
            let mut cfg = match plant {
                StudyPlant::Full => StudyConfig::new(kind),
                StudyPlant::Spatial => StudyConfig::spatial(kind),
            };
            let steps = a.steps.unwrap_or(cfg.steps);
            use super::walk::{MAX_STEPS, MIN_DT};
            if !(a.dt.is_finite() && (MIN_DT..=MAX_DT).contains(&a.dt)) {
                return Err(StudyArgError::Dt(a.dt).into());
            }
            if !(a.scale.is_finite() && (0.0..=MAX_SCALE).contains(&a.scale)) {
                return Err(StudyArgError::Scale(a.scale).into());
            }
            if !(MIN_STEPS..=MAX_STEPS).contains(&steps) {
                return Err(StudyArgError::Steps(steps).into());
            }
            let period = pdac_sim::walk::Command::default().period;
            let work = pdac_sim::walk::integration_steps(steps, period, a.dt);
            if work > pdac_sim::walk::MAX_INTEGRATION_STEPS {
                return Err(StudyArgError::TooMuchWork {
                    steps,
                    dt: a.dt,
                    work,
                    period,
                }
                .into());
            }
            for (flag, v, max) in [
                ("--trials", a.trials, MAX_TRIALS),
                ("--map-n", a.map_n.unwrap_or(0), MAX_MAP_N),
                ("--map-reps", a.map_reps, MAX_MAP_REPS),
                ("--bisect-iters", a.bisect_iters, MAX_BISECT),
            ] {
                if v > max {
                    return Err(StudyArgError::TooLarge { flag, max, got: v }.into());
                }
            }
            cfg.trials = a.trials;
            cfg.seed = a.seed;
            cfg.shard = parse_shard(&a.shard)?;
            cfg.steps = steps;
            cfg.dt = a.dt;
            cfg.scale = a.scale;
            if let Some(n) = a.map_n {
                cfg.map_n = if kind == StudyKind::Stability { 0 } else { n };
            }
            cfg.map_reps = a.map_reps.max(1);
            cfg.analysis = kind == StudyKind::Stability && !a.no_analysis;
            cfg.bisect_iters = a.bisect_iters;
            cfg.design = a.design;
            cfg.push_direction = a.push_direction.into();
            // The combinations the study refuses (a lateral push on the planar plant, the
            // stability study or a map on the spatial one, …), by their flags.
            cfg.check().map_err(StudyArgError::from)?;
            let (i, n) = cfg.shard;
            if n > cfg.jobs().max(1) {
                return Err(StudyArgError::TooManyShards {
                    i,
                    n,
                    jobs: cfg.jobs(),
                }
                .into());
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
            let r = match plant {
                StudyPlant::Spatial => {
                    use crate::registry::{Builtin, Robot};
                    if !matches!(robot, Robot::Builtin(Builtin::Gorilla2Sagittal)) {
                        return Err(StudyArgError::SpatialRobot(a.robot.clone()).into());
                    }
                    run_spatial(&a.spatial_robot, &cfg, &bar)?
                }
                StudyPlant::Full => crate::with_walker!(robot, |r| run_on(&r, &cfg, &bar), {
                    Err(StudyArgError::NotSagittal.into())
                })?,
            };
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

/// `<kind>`, on the spatial plant `spatial-<kind>` (a lateral push: `spatial-push-lateral`), and
/// for a shard `.shard-i-of-n` after it.
fn file_stem(r: &StudyResult) -> String {
    let c = &r.config;
    let mut name = c.kind.name().to_string();
    if c.plant == StudyPlant::Spatial {
        name = format!("spatial-{name}");
    }
    if c.push_direction == PushDirection::Lateral {
        name = format!("{name}-lateral");
    }
    let (i, n) = c.shard;
    if n > 1 {
        format!("{name}.shard-{i}-of-{n}")
    } else {
        name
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
    let plant = match (c.plant, c.push_direction) {
        (StudyPlant::Full, PushDirection::Sagittal) => String::new(),
        (p, PushDirection::Sagittal) => format!(" on the {} plant", p.name()),
        (p, d) => format!(" ({} pushes) on the {} plant", d.name(), p.name()),
    };
    let _ = writeln!(
        out,
        "{}{plant} study: {} trials (seed {}, shards {} of {}), {} steps, dt {}, scale {}",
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
    // Steps completed by the trials, most first (the survivors completed all of them).
    let (sp, se) = study::steps_walked(r);
    for (name, counts) in [("paper", &sp), ("exact", &se)] {
        let cells: Vec<String> = counts
            .iter()
            .enumerate()
            .rev()
            .filter(|(_, n)| **n > 0)
            .map(|(k, n)| format!("{k}: {n}"))
            .collect();
        let _ = writeln!(out, "  steps walked, {name}: {}", cells.join(", "));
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
