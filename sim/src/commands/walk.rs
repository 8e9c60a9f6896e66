//! `pdac walk`: walks a shipped robot on the reduced, the full or the spatial plant and prints
//! one row per step. `--robot robots/gorilla2` (the robot folder with both plane models) walks
//! in 3-D ([`super::walk3d`]); `--robot robots/gorilla2/sagittal.toml` walks the sagittal model
//! alone with the sagittal PDAC controller; `--robot robots/gorilla2 --plant spatial` walks the
//! whole robot in 3-D, its 3-D tree the folder's `spatial.toml` ([`super::walk_spatial`]).
//! Fixed interface:
//!
//! `pdac walk --robot robots/gorilla2[/sagittal.toml] --plant reduced|full|spatial --steps 25
//! --step-length 0.15 --period 0.7 [--ramp-steps 5] [--out DIR] [--json]`
//!
//! With `--json` it prints `{"steps": [{"step", "step_length", "period", "c_before",
//! "c_after", "velocity", …}…], "fell": bool, "fall_reason": string|null, …}` (keys may be
//! added, never renamed; the 3-D and the spatial walks add theirs). With `--out DIR` it writes
//! `DIR/trajectory.csv` (t, step, θ, θ̇, q, q̇, C) atomically, and the plots `joints.{svg,png}`
//! (joint angles and velocities over time, the paper's Figs. 13b/14b) and `phase.{svg,png}`
//! (θ–θ̇ with the impacts marked); the 3-D and the spatial walks write their own files.

use std::io::{IsTerminal, Write};
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use pdac_sim::plant::reduced::ImpactGain;
use pdac_sim::robot::Walker;
use pdac_sim::walk::{self, Command, FreeParameter, PlantKind, Walk, WalkOptions};

use crate::CliError;
use crate::args::{parse_set, parse_vector};
use pdac_runtime::math::Echo;

/// The plant to walk on.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum PlantArg {
    /// θ̇ = F(θ) and the reduced impact map.
    Reduced,
    /// The full Lagrangian dynamics, velocity servos, the rigid impact.
    Full,
    /// The whole robot in 3-D (a robot folder with `spatial.toml`): the spatial tree's
    /// dynamics, computed-torque servos, the 3-D impact, the lateral foot placement.
    Spatial,
}

/// The impact gain of the reduced plant and of the stabiliser.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum GainArg {
    /// The paper's H_s (Eq. 38).
    Paper,
    /// The exact gain on the interlock.
    Exact,
    /// The full rigid impact's angular momentum about the new foot, on the interlock state.
    Rigid,
}

/// The servo law of the full plant.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum ServoArg {
    /// The paper's velocity servos (Eqs. 13-16).
    Velocity,
    /// Computed torque along the interlock from the emitted full model, with PD feedback.
    ComputedTorque,
}

/// Where a walk starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum StartArg {
    /// On the designed gait: θ⁺ of the command at C^d.
    Gait,
    /// Near rest at the top of the pendulum, the step length ramped up (Sec. 4.2).
    Rest,
}

/// Arguments of `pdac walk`.
#[derive(Args)]
#[command(allow_negative_numbers = true)]
pub struct WalkArgs {
    /// The robot: any spec file (compiled now unless it is one compiled into pdac), a folder
    /// with `sagittal.toml` and `lateral.toml` (the 3-D walk: robots/gorilla2 is the reference
    /// robot's; with `--plant spatial`, and `spatial.toml`, its 3-D tree), or a compiled-in
    /// robot's name.
    #[arg(long)]
    pub robot: String,
    /// Set a parameter of the robot (a URDF number or a spec parameter), `NAME=VALUE`;
    /// repeatable.
    #[arg(long = "set", allow_hyphen_values = true)]
    pub set: Vec<String>,
    /// Solve the gait design first (the free parameter that makes the command periodic,
    /// Eqs. 44-45) and walk at it.
    #[arg(long)]
    pub design: bool,
    /// The parameter the design solves for (default: the spec's `[gait] design`).
    #[arg(long)]
    pub free: Option<String>,
    /// The interval the free parameter is searched on, `LO,HI` (default: the spec's
    /// `[gait] range`).
    #[arg(long = "free-range", allow_hyphen_values = true)]
    pub free_range: Option<String>,
    /// The plant. `spatial` takes the sagittal flags (--steps, --step-length, --period,
    /// --ramp-steps, --start, --start-speed, --gain, --theta-min, --dt) and the lateral
    /// controller's (--no-coupling, --approximate, --linear-coupling); its servos and foot
    /// width are the robot's `spatial.toml`'s.
    #[arg(long, value_enum, default_value = "reduced")]
    pub plant: PlantArg,
    /// Number of steps, in [1, 10000]; steps × --period / --dt at most 2e8 integration steps.
    #[arg(long, default_value_t = 25)]
    pub steps: usize,
    /// Desired step length λᵈ (m), in (0, 5].
    #[arg(long, default_value_t = 0.15)]
    pub step_length: f64,
    /// Desired foot-contact period Tᵈ (s), in (0, 60].
    #[arg(long, default_value_t = 0.7)]
    pub period: f64,
    /// Steps over which the desired step length is ramped up to λᵈ.
    #[arg(long, default_value_t = 5)]
    pub ramp_steps: usize,
    /// Write the trajectory (CSV) and plots into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Impact gain of the reduced plant and the stabiliser (`paper` is the paper's Eq. 38, an
    /// approximation for a robot whose mass is in its trunk; `exact` holds for any robot).
    #[arg(long, value_enum, default_value = "exact")]
    pub gain: GainArg,
    /// Walk with the designed periodic trunk lean instead of the robot's own (the same as
    /// `--design`).
    #[arg(long)]
    pub design_gamma: bool,
    /// Where the walk starts: `gait`, on the designed gait (θ⁺ of the command at C^d, no
    /// ramp), or `rest`, near rest at the top of the pendulum with the step length ramped up
    /// (the paper's start, Sec. 4.2). Default: `gait` with `--design` (the design gives the
    /// gait), `rest` without.
    #[arg(long, value_enum)]
    pub start: Option<StartArg>,
    /// The same as `--start gait`.
    #[arg(long, conflicts_with = "start")]
    pub start_on_gait: bool,
    /// Initial θ̇ (rad/s) at the start (the top of the pendulum).
    #[arg(long, default_value_t = 0.05, allow_hyphen_values = true)]
    pub start_speed: f64,
    /// The shortest step angle the stabiliser may choose (rad).
    #[arg(long, default_value_t = 0.005)]
    pub theta_min: f64,
    /// Integration step (s), in [1e-6, 0.01]; default 1e-3 (reduced) or 2e-4 (full, spatial).
    /// A walk may take at most 2e8 integration steps, estimated as --steps × --period / --dt
    /// (at the full plant's default, 10000 steps of 0.7 s take 3.5e7): a finer step needs
    /// fewer steps.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Full plant: the servo law of the active joints (`velocity` is the paper's).
    #[arg(long, value_enum, default_value = "computed-torque")]
    pub servo: ServoArg,
    /// Full plant, computed-torque servo: the bandwidth ω of its PD feedback (rad/s).
    #[arg(long, default_value_t = pdac_sim::plant::full::FullSettings::default().ct_bandwidth)]
    pub ct_bandwidth: f64,
    /// Full plant: velocity-servo bandwidth K_v (1/s).
    #[arg(long, default_value_t = pdac_sim::plant::full::FullSettings::default().kv)]
    pub kv: f64,
    /// Full plant: the servos re-measure the PDAC constant continuously (default: the one
    /// measured after each impact, held for the step).
    #[arg(long)]
    pub continuous_constant: bool,
    /// Full plant: connection gains k₂ = k₃ of Eqs. (34)-(35) (1/s).
    #[arg(long, default_value_t = pdac_sim::plant::full::FullSettings::default().connection)]
    pub connection_gain: f64,
    /// Full plant: torque limit of the active joints (N·m).
    #[arg(long, default_value_t = pdac_sim::plant::full::FullSettings::default().torque_limit)]
    pub torque_limit: f64,
    /// 3-D walk: the distance between the feet before the coupling's adjustment (m).
    #[arg(long, default_value_t = pdac_sim::walk3d::Walk3dOptions::default().foot_width, allow_hyphen_values = true)]
    pub foot_width: f64,
    /// 3-D walk: no foot-width adjustment (ε = 0 at every contact).
    #[arg(long)]
    pub no_coupling: bool,
    /// 3-D walk: the paper's approximations of the lateral controller, Δl linear in Eq. (68)
    /// (Eq. 69) and φ₀ᵈ from the second-order expansion (Eq. 71); default: exact solves.
    #[arg(long)]
    pub approximate: bool,
    /// 3-D walk: the opening ε from the linearisation of Eq. (76) in ε (one Newton step from
    /// ε = 0) instead of its exact root.
    #[arg(long)]
    pub linear_coupling: bool,
}

/// The impact gain of a `--gain` flag.
pub(crate) fn impact_gain(g: GainArg) -> ImpactGain {
    match g {
        GainArg::Paper => ImpactGain::Paper,
        GainArg::Exact => ImpactGain::Exact,
        GainArg::Rigid => ImpactGain::Rigid,
    }
}

/// The largest magnitude a `--set` value may have: a robot's masses (kg), lengths (m),
/// inertias (kg·m²) and angles (rad) are far below it, and above it the model's numbers
/// overflow (10³⁰⁰ for a mass makes D and the centre of mass infinite).
pub(crate) const MAX_SET: f64 = 1e9;

/// The largest gravity `--set g` may have (m/s²): a hundred times the Earth's.
pub(crate) const MAX_GRAVITY: f64 = 1000.0;

/// The `--set` settings: each parameter once.
pub(crate) fn sets(set: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    let sets: Vec<(String, f64)> = set.iter().map(|s| parse_set(s)).collect::<Result<_, _>>()?;
    for (i, (name, _)) in sets.iter().enumerate() {
        if sets[..i].iter().any(|(n, _)| n == name) {
            return Err(CliError::msg(format!(
                "--set {name}: given more than once; set each parameter once"
            )));
        }
    }
    Ok(sets)
}

/// The `--set` settings of a command that walks (`walk`, `design`): [`sets`], no magnitude
/// above [`MAX_SET`], and the gravity `g` (the URDF model's symbol) in (0, [`MAX_GRAVITY`]]
/// m/s²: the method walks a pendulum that gravity pulls down to the ground; with g ≤ 0 there is
/// no such pendulum (the robot would hang from its foot), and the gait design and the period
/// have no meaning. (`pdac eval` evaluates the dynamics at any finite value.)
pub(crate) fn walk_sets(set: &[String]) -> Result<Vec<(String, f64)>, CliError> {
    let sets = sets(set)?;
    for (name, value) in &sets {
        let v = Echo(*value);
        if name == "g" && !(*value > 0.0 && *value <= MAX_GRAVITY) {
            return Err(CliError::msg(format!(
                "--set g={v}: the gravity must be in (0, {MAX_GRAVITY}] m/s^2 (it pulls the \
                 robot's pendulum down to the ground; PDAC has no gait without it)"
            )));
        }
        if value.abs() > MAX_SET {
            return Err(CliError::msg(format!(
                "--set {name}={v}: at most {} in magnitude (SI units: kg, m, kg m^2, rad); \
                 beyond it the robot's numbers overflow",
                Echo(MAX_SET)
            )));
        }
    }
    Ok(sets)
}

/// `--free-range LO,HI`.
pub(crate) fn free_range(text: Option<&str>) -> Result<Option<(f64, f64)>, CliError> {
    let Some(t) = text else { return Ok(None) };
    match parse_vector("--free-range", t)?.as_slice() {
        [lo, hi] if lo < hi => Ok(Some((*lo, *hi))),
        _ => Err(CliError::msg(format!(
            "--free-range: expected LO,HI with LO < HI, got '{t}'"
        ))),
    }
}

/// Apply `--set` to a walker; errors name the setting.
pub(crate) fn apply_sets<R: Walker<N>, const N: usize>(
    robot: &mut R,
    sets: &[(String, f64)],
) -> Result<(), CliError> {
    for (name, value) in sets {
        robot.set_parameter(name, *value).map_err(|e| {
            let names: Vec<&str> = (0..robot.parameter_count())
                .filter_map(|i| robot.parameter_name(i))
                .collect();
            CliError::msg(match e {
                pdac_runtime::ParameterError::Unknown => format!(
                    "--set {name}={value}: '{name}' is not a parameter of '{}' (its parameters: {})",
                    robot.name(),
                    names.join(", ")
                ),
                e => format!("--set {name}={value}: {e}"),
            })
        })?;
    }
    Ok(())
}

/// Run `pdac walk`.
pub fn run(a: &WalkArgs) -> Result<(), CliError> {
    // Before any work, for the sagittal and the 3-D walk alike (a walk may take minutes).
    if let Some(dir) = &a.out {
        check_output_folder(dir)?;
    }
    if let PlantArg::Spatial = a.plant {
        return super::walk_spatial::run(a);
    }
    let (robot, sets) = crate::registry::resolve_with_sets(
        &a.robot,
        &walk_sets(&a.set)?,
        a.design || a.design_gamma || a.free.is_some(),
    )?;
    if let crate::registry::Robot::Pair(sagittal, lateral, name) = robot {
        if !sets.is_empty() || a.free.is_some() {
            return Err(CliError::msg(
                "--set and --free are not available for the 3-D walk yet",
            ));
        }
        return super::walk3d::run_pair(a, sagittal, &lateral, &name);
    }
    crate::with_walker!(robot, |r| walk_robot(r, a, &sets), {
        if !sets.is_empty() || a.free.is_some() {
            return Err(CliError::msg(
                "--set and --free are not available for the 3-D walk yet",
            ));
        }
        super::walk3d::run(a)
    })
}

/// Walk one sagittal robot (any walker) and print or write what the flags ask for.
fn walk_robot<R: Walker<N>, const N: usize>(
    mut robot: R,
    a: &WalkArgs,
    sets: &[(String, f64)],
) -> Result<(), CliError> {
    apply_sets(&mut robot, sets)?;
    let (cmd, mut opts, kind) = settings(a)?;
    let range = free_range(a.free_range.as_deref())?;
    if a.free.is_some() || range.is_some() {
        opts.free =
            Some(FreeParameter::of(&robot, a.free.as_deref(), range).map_err(super::walk_error)?);
    }
    let bar = (!a.json && std::io::stderr().is_terminal()).then(|| {
        let b = indicatif::ProgressBar::new(cmd.steps as u64);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("walking {bar:40} {pos}/{len} steps")
        {
            b.set_style(style);
        }
        b
    });
    let w = walk::walk_with_progress(&robot, kind, &cmd, &opts, |i| {
        if let Some(b) = &bar {
            b.set_position(i as u64);
        }
    })
    .map_err(super::walk_error)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(dir) = &a.out {
        write_outputs(dir, &w)?;
    }
    let text = if a.json {
        format!("{}\n", to_json(&robot, &w, &opts))
    } else {
        table(&robot, &w, &opts)
    };
    print(&text)
}

/// The most steps a walk may have and the smallest integration step (the library's, which
/// `pdac study merge` checks a shard's settings against too).
pub(crate) use pdac_sim::walk::{MAX_STEPS, MIN_DT};

/// The longest foot-contact period `--period` may ask for (s): a step of a minute is no walk,
/// and a longer one is no longer resolved near the separatrix.
pub(crate) const MAX_PERIOD: f64 = 60.0;

/// The longest step `--step-length` may ask for (m): legs of more than 2.5 m.
pub(crate) const MAX_STEP_LENGTH: f64 = 5.0;

/// `--period` and `--step-length` (of `walk` and `design`): in (0, [`MAX_PERIOD`]] s and
/// (0, [`MAX_STEP_LENGTH`]] m.
pub(crate) fn check_command(period: f64, step_length: f64) -> Result<(), CliError> {
    for (flag, v, max, unit) in [
        ("--step-length", step_length, MAX_STEP_LENGTH, "m"),
        ("--period", period, MAX_PERIOD, "s"),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(CliError::msg(format!(
                "{flag}: must be positive, got {}",
                Echo(v)
            )));
        }
        if v > max {
            return Err(CliError::msg(format!(
                "{flag}: at most {max} {unit}, got {}",
                Echo(v)
            )));
        }
    }
    Ok(())
}

/// The command, the options and the plant of the arguments, checked.
pub(crate) fn settings(a: &WalkArgs) -> Result<(Command, WalkOptions, PlantKind), CliError> {
    check_command(a.period, a.step_length)?;
    for (flag, v) in [
        ("--kv", a.kv),
        ("--ct-bandwidth", a.ct_bandwidth),
        ("--torque-limit", a.torque_limit),
        ("--theta-min", a.theta_min),
        ("--connection-gain", a.connection_gain),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(CliError::msg(format!(
                "{flag}: must be positive, got {}",
                Echo(v)
            )));
        }
    }
    if !a.start_speed.is_finite() {
        return Err(CliError::msg("--start-speed: must be finite"));
    }
    if let Some(dt) = a.dt
        && !(dt.is_finite() && (MIN_DT..=0.01).contains(&dt))
    {
        return Err(CliError::msg(format!(
            "--dt: must be in [{MIN_DT:e}, 0.01] s, got {dt:e}"
        )));
    }
    if !(1..=MAX_STEPS).contains(&a.steps) {
        return Err(CliError::msg(format!(
            "--steps: must be in [1, {MAX_STEPS}], got {}",
            a.steps
        )));
    }
    if a.ramp_steps > MAX_STEPS {
        return Err(CliError::msg(format!(
            "--ramp-steps: at most {MAX_STEPS}, got {}",
            a.ramp_steps
        )));
    }
    let dt = a.dt.unwrap_or(match a.plant {
        PlantArg::Reduced => WalkOptions::default().reduced_dt,
        PlantArg::Full => pdac_sim::plant::full::FullSettings::default().dt,
        PlantArg::Spatial => pdac_sim::plant::spatial::SpatialSettings::default().dt,
    });
    let work = walk::integration_steps(a.steps, a.period, dt);
    if work > walk::MAX_INTEGRATION_STEPS {
        return Err(CliError::msg(format!(
            "--steps {} with --period {} s and --dt {} s: about {work:.1e} integration steps, \
             more than the {} a walk may take (it would run for hours); walk fewer --steps or \
             take a larger --dt",
            a.steps,
            Echo(a.period),
            Echo(dt),
            Echo(walk::MAX_INTEGRATION_STEPS)
        )));
    }
    let cmd = Command {
        period: a.period,
        step_length: a.step_length,
        steps: a.steps,
        ramp_steps: a.ramp_steps,
    };
    let mut opts = WalkOptions {
        gain: impact_gain(a.gain),
        theta_min: a.theta_min,
        start_theta_dot: a.start_speed,
        start_on_gait: match a.start {
            Some(start) => start == StartArg::Gait,
            None => a.start_on_gait || a.design,
        },
        design_gamma: a.design_gamma || a.design,
        // The trajectory is kept only to be written: without --out, a walk's memory does not
        // grow with its length beyond one record per step.
        record_every: if a.out.is_some() { 0 } else { 1 << 40 },
        ..WalkOptions::default()
    };
    opts.full.kv = a.kv;
    opts.full.servo = match a.servo {
        ServoArg::Velocity => pdac_sim::plant::full::Servo::Velocity,
        ServoArg::ComputedTorque => pdac_sim::plant::full::Servo::ComputedTorque,
    };
    opts.full.ct_bandwidth = a.ct_bandwidth;
    opts.full.torque_limit = a.torque_limit;
    opts.full.continuous_constant = a.continuous_constant;
    opts.full.connection = a.connection_gain;
    let kind = match a.plant {
        PlantArg::Reduced => PlantKind::Reduced,
        // The spatial walk's sagittal options are the full plant's (its own settings are
        // `commands::walk_spatial`'s).
        PlantArg::Full | PlantArg::Spatial => PlantKind::Full,
    };
    if let Some(dt) = a.dt {
        match kind {
            PlantKind::Reduced => opts.reduced_dt = dt,
            PlantKind::Full => opts.full.dt = dt,
        }
    }
    Ok((cmd, opts, kind))
}

/// The fixed JSON keys of one sagittal step (`pdac walk … --json`).
pub(crate) fn step_json(s: &pdac_sim::walk::StepRecord) -> serde_json::Value {
    serde_json::json!({
        "step": s.step,
        "step_length": s.step_length,
        "period": s.period,
        "c_before": s.c_before,
        "c_after": s.c_after,
        "velocity": s.velocity,
        "time": s.time,
        "theta_minus": s.theta_minus,
        "theta_dot_plus": s.theta_dot_plus,
        "c_target": s.c_target,
        "clamped": clamp_name(s.clamped),
        "impact_admissible": s.impact_admissible,
        "peak_torque": s.peak_torque,
    })
}

/// The CSV of a sagittal trace (`trajectory.csv`, and the 3-D walk's `sagittal.csv`): t, step,
/// θ, θ̇, the joint angles and velocities by name, the measured constant.
pub(crate) fn trace_csv<const N: usize>(
    joints: &[String],
    trace: &[pdac_sim::plant::Sample<N>],
) -> String {
    let mut csv = String::from("t,step,theta,theta_dot");
    for j in joints {
        csv.push_str(&format!(",q_{j}"));
    }
    for j in joints {
        csv.push_str(&format!(",qd_{j}"));
    }
    csv.push_str(",c\n");
    for s in trace {
        csv.push_str(&format!("{},{},{},{}", s.t, s.step, s.theta, s.theta_dot));
        for v in s.q.iter().chain(s.qd.iter()) {
            csv.push_str(&format!(",{v}"));
        }
        csv.push_str(&format!(",{}\n", s.c));
    }
    csv
}

/// Prints the result; a closed pipe (`pdac walk … | head`) is not an error of the walk.
pub(crate) fn print(text: &str) -> Result<(), CliError> {
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(CliError::msg(format!("cannot write to stdout: {e}")))
        }
        _ => Ok(()),
    }
}

pub(crate) fn plant_name(k: PlantKind) -> &'static str {
    match k {
        PlantKind::Reduced => "reduced",
        PlantKind::Full => "full",
    }
}

/// The `--gain` name of an impact gain (the JSON's `options.gain`).
fn gain_name(g: ImpactGain) -> &'static str {
    match g {
        ImpactGain::Paper => "paper",
        ImpactGain::Exact => "exact",
        ImpactGain::Rigid => "rigid",
    }
}

pub(crate) fn clamp_name(c: Option<pdac_runtime::sagittal::Clamp>) -> Option<&'static str> {
    c.map(|c| match c {
        pdac_runtime::sagittal::Clamp::TooMuchEnergy => "too_much_energy",
        pdac_runtime::sagittal::Clamp::TooLittleEnergy => "too_little_energy",
    })
}

/// The JSON of a walk's command (the `command` key of `walk --json`, sagittal and 3-D).
pub(crate) fn command_json(c: &Command) -> serde_json::Value {
    serde_json::json!({
        "period": c.period,
        "step_length": c.step_length,
        "steps": c.steps,
        "ramp_steps": c.ramp_steps,
    })
}

/// The JSON of a walk's gait design (the `design` key of `walk --json`, sagittal and 3-D).
pub(crate) fn design_json(d: &pdac_sim::walk::Design) -> serde_json::Value {
    serde_json::json!({
        "gamma": d.gamma,
        "gamma_source": d.gamma_source,
        "gamma_periodic": d.gamma_periodic,
        "c_desired": d.c_desired,
        "c_convention": "D(0) = 0",
        "theta_hat": d.theta_hat,
        "gain": d.gain,
        "periodicity_residual": d.periodicity_residual,
    })
}

fn to_json<R: Walker<N>, const N: usize>(
    robot: &R,
    w: &Walk<N>,
    opts: &WalkOptions,
) -> serde_json::Value {
    let steps: Vec<_> = w.steps.iter().map(step_json).collect();
    let d = &w.design;
    serde_json::json!({
        "steps": steps,
        "fell": w.fell.is_some(),
        "fall_reason": w.fell.map(|f| f.to_string()),
        "robot": robot.name(),
        "plant": plant_name(w.plant),
        "command": command_json(&w.command),
        "design": design_json(&w.design),
        "options": {
            "gain": gain_name(opts.gain),
            "theta_min": opts.theta_min,
            "start_theta_dot": opts.start_theta_dot,
            "start_on_gait": opts.start_on_gait,
            "reduced_dt": opts.reduced_dt,
            "full": {
                "servo": match opts.full.servo {
                    pdac_sim::plant::full::Servo::Velocity => "velocity",
                    pdac_sim::plant::full::Servo::ComputedTorque => "computed-torque",
                },
                "ct_bandwidth": opts.full.ct_bandwidth,
                "kv": opts.full.kv,
                "connection_gain": opts.full.connection,
                "torque_limit": opts.full.torque_limit,
                "dt": opts.full.dt,
                "continuous_constant": opts.full.continuous_constant,
            },
        },
        "assessment": assessment_json(&walk::assess(w, opts)),
        "free_parameter": d.free.map(|f| f.name(robot).to_string()),
        "theta_plus": d.theta_plus,
        "stability": w.stability.map(|s| serde_json::json!({
            "fixed_point_c": s.fixed_point_c,
            "eigenvalue": s.eigenvalue,
            "open_loop_fixed_point_c": s.open_loop_fixed_point_c,
            "open_loop_eigenvalue": s.open_loop_eigenvalue,
        })),
    })
}

/// The JSON of an [`walk::Assessment`].
pub(crate) fn assessment_json(a: &walk::Assessment) -> serde_json::Value {
    serde_json::json!({
        "reached": a.reached,
        "steady_steps": a.steady_steps,
        "step_length_error": a.step_length_error,
        "period_error": a.period_error,
        "peak_torque": a.peak_torque,
        "torque_limit": a.torque_limit,
        "saturated": a.saturated,
        "hints": a.hints.iter().map(super::hint_text).collect::<Vec<_>>(),
    })
}

fn table<R: Walker<N>, const N: usize>(robot: &R, w: &Walk<N>, opts: &WalkOptions) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let d = &w.design;
    let _ = writeln!(
        out,
        "{} on the {} plant: T^d = {} s, lambda^d = {} m, ramp {} steps",
        robot.name(),
        plant_name(w.plant),
        w.command.period,
        w.command.step_length,
        w.command.ramp_steps
    );
    let periodic = d
        .gamma_periodic
        .map(|g| format!("{g:.9}"))
        .unwrap_or_else(|| "none".into());
    let free = d.free.map_or("(no free parameter)", |f| f.name(robot));
    let _ = writeln!(
        out,
        "{free} = {:.9} ({}; periodic {periodic}), C^d = {:.9} (D(0) = 0), \
         theta_hat = {:.6} rad, theta+ = {:.6} rad, H = {:.6}, Eq. 45 residual {:.2e}",
        d.gamma,
        d.gamma_source,
        d.c_desired,
        d.theta_hat,
        d.theta_plus,
        d.gain,
        d.periodicity_residual
    );
    let _ = writeln!(
        out,
        "{:>4} {:>10} {:>9} {:>12} {:>12} {:>9} {:>9} {:>10} {:>9}  note",
        "step",
        "length_m",
        "period_s",
        "C_before",
        "C_after",
        "vel_m/s",
        "time_s",
        "theta-",
        "tau_max"
    );
    for s in &w.steps {
        let mut note = clamp_name(s.clamped).unwrap_or("").to_string();
        if !s.impact_admissible {
            note.push_str(" inadmissible-impact");
        }
        let _ = writeln!(
            out,
            "{:>4} {:>10.5} {:>9.5} {:>12.6} {:>12.6} {:>9.4} {:>9.4} {:>10.6} {:>9.2}  {}",
            s.step,
            s.step_length,
            s.period,
            s.c_before,
            s.c_after,
            s.velocity,
            s.time,
            s.theta_minus,
            s.peak_torque,
            note.trim()
        );
    }
    out.push_str(&super::end_line(w.fell.as_ref(), w.steps.len()));
    if let Some(s) = &w.stability {
        let _ = writeln!(
            out,
            "reduced step-to-step map of C: stabilised fixed point {:.9}, eigenvalue {:.3e}; \
             fixed step theta_hat: fixed point {:.9}, eigenvalue {:.6}",
            s.fixed_point_c, s.eigenvalue, s.open_loop_fixed_point_c, s.open_loop_eigenvalue
        );
    }
    let a = walk::assess(w, opts);
    let _ = writeln!(
        out,
        "command {}: last {} steps within {:.2} % of the step length and {:.2} % of the period; \
         peak servo torque {:.1} N·m{}",
        if a.reached { "reached" } else { "NOT reached" },
        a.steady_steps,
        100.0 * a.step_length_error,
        100.0 * a.period_error,
        a.peak_torque,
        a.torque_limit
            .map(|l| format!(
                " (limit {l:.1}{})",
                if a.saturated { ", SATURATED" } else { "" }
            ))
            .unwrap_or_default()
    );
    for h in &a.hints {
        let _ = writeln!(out, "hint: {}", super::hint_text(h));
    }
    out
}

/// What a path that exists is, when it is not a folder.
fn not_a_folder(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_block_device() || t.is_char_device() {
            return "a device";
        }
    }
    if meta.is_file() {
        "a regular file"
    } else {
        "not a folder"
    }
}

/// `--out DIR` (of `walk`, `study`): refused before any work when DIR exists and is not a
/// folder (a regular file, a FIFO, a device, a dangling link), with what it is.
pub(crate) fn check_output_folder(dir: &std::path::Path) -> Result<(), CliError> {
    let refuse = |what: &str| {
        Err(CliError::msg(format!(
            "--out {}: it is {what}, not a folder; give a folder, or a path that does not exist \
             yet (it is created)",
            dir.display()
        )))
    };
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(m) => refuse(not_a_folder(&m)),
        Err(_) if std::fs::symlink_metadata(dir).is_ok() => refuse("a symbolic link to nothing"),
        Err(_) => Ok(()),
    }
}

/// [`check_output_folder`], then the folder created with its parents.
pub(crate) fn output_folder(dir: &std::path::Path) -> Result<(), CliError> {
    check_output_folder(dir)?;
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::msg(format!(
            "--out {}: cannot create the folder: {e}",
            dir.display()
        ))
    })
}

fn write_outputs<const N: usize>(dir: &std::path::Path, w: &Walk<N>) -> Result<(), CliError> {
    output_folder(dir)?;
    let mut files = vec!["trajectory.csv"];
    files.extend(crate::plot::PLOT_FILES);
    crate::atomic::prepare_dir(dir, &files)?;
    let csv = trace_csv(&w.joints, &w.trace);
    crate::atomic::write(&dir.join("trajectory.csv"), csv.as_bytes())?;
    crate::plot::write_plots(dir, w)?;
    Ok(())
}
