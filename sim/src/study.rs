//! Robustness studies of the sagittal walk on the full plant and of the whole robot on the
//! spatial plant (`pdac study`):
//! model error, sensing error, pushes and the stability of the step-to-step map, each as many
//! seeded trials walked with the paper's approximate impact gain ([`ImpactGain::Paper`]) and
//! with the exact one ([`ImpactGain::Exact`]) side by side, plus a map over two of the
//! disturbance's sizes.
//!
//! - **Jobs.** A study is a list of jobs: `trials` random trials (job i, trial i, draws its
//!   disturbance from SplitMix64 seeded with `seed + i`) followed by the map's cells (a grid,
//!   deterministic, `map_reps` repetitions each with seeds after the trials'). Every job walks
//!   the same disturbance twice, once per gain. `--shard i/n` runs the jobs whose index is
//!   ≡ i (mod n); the JSON of the shards [`merge`]s into exactly the unsharded result.
//! - **Survival.** A walk survives when it completes `steps` steps without a [`FallReason`].
//! - **Model error** ([`StudyKind::ModelError`]): the plant's parameters differ from the
//!   controller's model. The two legs are the same hardware (they swap roles at every impact,
//!   and the emitted model keeps one parameter set), so a leg's error is shared by both:
//!   mass, COM distance from the hip, inertia (each ±20 %), length l (±5 %; the hip joints'
//!   offsets and the swing foot move with it, the stance leg's COM stays at its distance from
//!   the hip); the trunk's mass, COM offset and inertia (each ±20 %). Map: trunk mass error ×
//!   leg length error (the trunk is 14 of the 22 kg; scaling every mass alike would change
//!   nothing but the torque limit's reach).
//! - **Sensing** ([`StudyKind::Sensing`]): encoder noise σ_q ∈ [0, 2] mrad and velocity noise
//!   σ_q̇ ∈ [0, 0.02] rad/s on every joint, angle quantum 0 or 2π/2ᵇ with b ∈ {10, 12, 14}, an
//!   ankle bias in ±0.02 rad, a contact signal up to 10 ms late or early. Map: ankle bias ×
//!   contact delay.
//! - **Push** ([`StudyKind::Push`]): a horizontal impulse at the hip of up to ±8 N·s (the robot's
//!   momentum is about 22 kg × 0.22 m/s ≈ 4.8 N·s) at a random phase of a random step after the
//!   start's ramp. Map: impulse × phase at step `ramp + 2`.
//! - **Stability** ([`StudyKind::Stability`]): trials perturb the constant just after a random
//!   impact by ΔC ∈ ±1.8 (about ±C*); the analysis ([`Analysis`], on the shard that holds job 0) computes
//!   the 2N × 2N Jacobian of the full plant's return map on the post-impact state by central
//!   differences, its eigenvalues, the derivative of the measured constant's map, the reduced
//!   model's eigenvalue ([`walk::stability`]) beside them, and the largest ΔC either way that the
//!   stabiliser recovers from (bisection).
//!
//! **On the spatial plant** ([`StudyPlant::Spatial`], [`run_spatial`]; `docs/ROBUSTNESS.md`,
//! "Robustness on the spatial plant") the model-error, sensing and push studies walk the 3-D
//! tree ([`crate::walk_spatial::walk_spatial`], the lateral plane placed by the lateral robot
//! with the spatial robot's CIPM, from the lateral design's release at rest) with the same
//! draws from the same seeds, except what the 3-D plant does not model:
//! - the nominal spatial walk completes [`SPATIAL_NOMINAL_STEPS`] steps of the reference
//!   command and falls in the next, so a spatial walk **survives** when it completes its
//!   `steps`, at most that many (default: all of them), without a fall;
//! - model error perturbs the tree's links ([`perturbed_tree`]): the links the relabelling
//!   swaps (the legs, one hardware) share the legs' errors of mass and inertia, the link it maps
//!   to itself (the trunk) has the trunk's of mass, COM offset and inertia; the leg length and
//!   the legs' COM are drawn but not applied (the 3-D geometry stays; a leg link's COM offset is
//!   in opposite frames in stance and in swing, so scaling it would make the relabelled legs
//!   two different bodies), and not listed;
//! - sensing perturbs what the controllers read ([`crate::plant::spatial::SpatialSettings`]'s
//!   `sensing`: the servos, the lateral placement, the constant at the contacts); the contact
//!   delay is drawn but not applied (the touchdown is the swing foot's), and not listed;
//! - a push is an impulse at the centre of mass, sagittal (±8 N·s) or lateral (±4 N·s,
//!   [`PushDirection`]), in a random step of 2 to `steps − 2` (the spatial walk has no steady
//!   gait to wait for).

use nalgebra::DMatrix;
use pdac_runtime::ReducedModel;
use rayon::prelude::*;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

use pdac_runtime::math::Echo;

use pdac_codegen::model::Robot as Tree;
use pdac_runtime::LateralWalker;

use crate::plant::FallReason;
use crate::plant::full::{KICK_JOINTS, Kick, Push, Sensing};
use crate::plant::reduced::ImpactGain;
use crate::plant::spatial::{SpatialPush, SpatialSettings};
use crate::robot::Walker;
use crate::walk::{self, Command, PlantKind, WalkOptions};
use crate::walk_spatial::{SpatialLateral, SpatialRobot, walk_spatial};

/// The kinds of study; in the JSON by their CLI names (`"model-error"`, `"sensing"`, `"push"`,
/// `"stability"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyKind {
    /// Plant parameters off the controller's model.
    ModelError,
    /// Encoder noise, quantisation, ankle bias, contact timing.
    Sensing,
    /// A horizontal impulse at the hip.
    Push,
    /// Perturbations of the constant, eigenvalues of the return map, recovered bound.
    Stability,
}

impl StudyKind {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            StudyKind::ModelError => "model-error",
            StudyKind::Sensing => "sensing",
            StudyKind::Push => "push",
            StudyKind::Stability => "stability",
        }
    }
    /// From the CLI name.
    pub fn from_name(s: &str) -> Option<Self> {
        [
            StudyKind::ModelError,
            StudyKind::Sensing,
            StudyKind::Push,
            StudyKind::Stability,
        ]
        .into_iter()
        .find(|k| k.name() == s)
    }
    /// The map's axes: (name, low, high) for x and y.
    pub fn map_axes(self) -> Option<[(&'static str, f64, f64); 2]> {
        match self {
            StudyKind::ModelError => Some([
                ("trunk mass error", -0.2, 0.2),
                ("leg length error", -0.05, 0.05),
            ]),
            StudyKind::Sensing => Some([
                ("ankle bias (rad)", -0.02, 0.02),
                ("contact delay (s)", -0.01, 0.01),
            ]),
            StudyKind::Push => Some([
                ("impulse (N s)", -8.0, 8.0),
                ("phase of the step", 0.0, 1.0),
            ]),
            StudyKind::Stability => None,
        }
    }
}

/// The two impact gains a study walks every disturbance with, side by side; in the JSON by
/// their names (`"paper"`, `"exact"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StudyGain {
    /// The paper's approximate impact gain H_s ([`ImpactGain::Paper`]).
    Paper,
    /// The exact impact gain ([`ImpactGain::Exact`]).
    Exact,
}

impl StudyGain {
    /// Both, in the order a study walks and writes them.
    pub const BOTH: [StudyGain; 2] = [StudyGain::Paper, StudyGain::Exact];

    /// The name (the JSON's).
    pub fn name(self) -> &'static str {
        match self {
            StudyGain::Paper => "paper",
            StudyGain::Exact => "exact",
        }
    }

    /// The gain the walk's controller uses.
    pub fn impact_gain(self) -> ImpactGain {
        match self {
            StudyGain::Paper => ImpactGain::Paper,
            StudyGain::Exact => ImpactGain::Exact,
        }
    }
}

impl std::fmt::Display for StudyGain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The plant a study walks; in the JSON by its CLI name (`"full"`, `"spatial"`; a file without
/// it: `"full"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyPlant {
    /// The planar full plant of the sagittal robot ([`PlantKind::Full`]).
    #[default]
    Full,
    /// The 3-D tree of the spatial robot ([`crate::plant::spatial::SpatialPlant`]).
    Spatial,
}

impl StudyPlant {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            StudyPlant::Full => "full",
            StudyPlant::Spatial => "spatial",
        }
    }
}

/// The direction of a push study's impulse; in the JSON by its CLI name (`"sagittal"`,
/// `"lateral"`; a file without it: `"sagittal"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PushDirection {
    /// Forward or backward (± x), up to ±8 N·s.
    #[default]
    Sagittal,
    /// Sideways (± y of the stance frame), up to ±4 N·s: the spatial plant only (the full
    /// plant is planar).
    Lateral,
}

impl PushDirection {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            PushDirection::Sagittal => "sagittal",
            PushDirection::Lateral => "lateral",
        }
    }

    /// The largest impulse of a trial before `scale` (N·s).
    pub fn max_impulse(self) -> f64 {
        match self {
            PushDirection::Sagittal => 8.0,
            PushDirection::Lateral => 4.0,
        }
    }
}

/// The steps the unperturbed spatial walk completes of the reference command (it falls in the
/// next, `docs/SEPARATION.md`): the longest horizon of a study on the spatial plant.
pub const SPATIAL_NOMINAL_STEPS: usize = 8;

/// Why a study's settings are not ones the command line allows ([`StudyConfig::check`]),
/// each named by its JSON field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyConfigError {
    /// A count above its limit.
    #[error("{field}: at most {max}, got {got}")]
    TooLarge {
        /// The JSON field.
        field: &'static str,
        /// The limit.
        max: usize,
        /// The value.
        got: usize,
    },
    /// No walk per map cell.
    #[error("map_reps: at least 1, got 0")]
    NoMapReps,
    /// Steps outside [`MIN_STEPS`]..=[`walk::MAX_STEPS`].
    #[error("steps: must be in [{MIN_STEPS}, {max}], got {0}", max = walk::MAX_STEPS)]
    Steps(usize),
    /// An integration step outside [`walk::MIN_DT`]..=[`MAX_DT`].
    #[error("dt: must be in [{min:e}, {MAX_DT}] s, got {got}", min = walk::MIN_DT, got = Echo(*.0))]
    Dt(f64),
    /// A scale outside [0, [`MAX_SCALE`]].
    #[error("scale: must be in [0, {MAX_SCALE}], got {got}", got = Echo(*.0))]
    Scale(f64),
    /// More integration steps a walk than a walk may take.
    #[error(
        "steps: {steps} steps of {period} s at dt {dt_} s are about {work:.1e} integration \
         steps a walk, more than the {max} a walk may take",
        dt_ = Echo(*dt),
        max = Echo(walk::MAX_INTEGRATION_STEPS)
    )]
    TooMuchWork {
        /// Steps.
        steps: usize,
        /// The command's period (s).
        period: f64,
        /// The integration step (s).
        dt: f64,
        /// The estimated integration steps.
        work: f64,
    },
    /// A map for the stability study.
    #[error("map_n: the stability study has no map, got {0}")]
    StabilityMap(usize),
    /// An analysis for another study.
    #[error("analysis: only the stability study has one")]
    AnalysisNotStability,
    /// The stability study on the spatial plant.
    #[error("plant: the stability study runs on the full plant only")]
    SpatialStability,
    /// A map on the spatial plant.
    #[error("map_n: the spatial plant's studies have no map, got {0}")]
    SpatialMap(usize),
    /// A horizon past the nominal spatial walk's.
    #[error(
        "steps: the spatial plant's studies walk at most the {SPATIAL_NOMINAL_STEPS} steps its \
         unperturbed walk completes, got {0}"
    )]
    SpatialSteps(usize),
    /// The gait design on the spatial plant.
    #[error("design: the spatial plant's studies start from rest on the robot's own gait")]
    SpatialDesign,
    /// A lateral push on the planar plant.
    #[error("push_direction: a lateral push needs the spatial plant (the full plant is planar)")]
    LateralOnPlanar,
    /// A push direction for a study that does not push.
    #[error("push_direction: only the push study pushes, this is the {0} study")]
    NotPush(&'static str),
}

/// Why a spatial study cannot start ([`run_spatial`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The settings.
    #[error(transparent)]
    Config(#[from] StudyConfigError),
    /// The settings are not the spatial plant's.
    #[error("plant: run_spatial walks the spatial plant, the settings say '{0}'")]
    NotSpatial(&'static str),
    /// The spatial robot's views do not map the sagittal robot.
    #[error(
        "the spatial robot's views map {views} sagittal coordinates, the sagittal robot has {joints}"
    )]
    Views {
        /// The views' sagittal coordinates.
        views: usize,
        /// The sagittal robot's joints.
        joints: usize,
    },
}

/// Why a study result read from a file is not one this simulator could have written
/// ([`StudyResult::from_json`], [`StudyResult::check`]), named by its JSON field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyFileError {
    /// Not of a study result's shape (serde's word for what is wrong).
    #[error("not a study result: {0}")]
    Shape(String),
    /// Its settings.
    #[error("config.{0}")]
    Config(#[from] StudyConfigError),
    /// Its shard, jobs or analysis (the first problem, by its place in the file).
    #[error("{0}")]
    Invalid(String),
}

/// Why shards do not merge ([`merge_named`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MergeError {
    /// No shards.
    #[error("nothing to merge")]
    Empty,
    /// A shard that is not one this simulator could have written.
    #[error("{name}: {error}")]
    Part {
        /// Its name (the file).
        name: String,
        /// What is wrong.
        error: StudyFileError,
    },
    /// A shard of another split.
    #[error("{name}: shard: of {got} shards, {first}'s of {n}")]
    ShardCount {
        /// The shard's name.
        name: String,
        /// Its number of shards.
        got: usize,
        /// The first shard's name.
        first: String,
        /// The first shard's number of shards.
        n: usize,
    },
    /// Settings that differ from the first shard's.
    #[error(
        "{name}: config.{field}: differs from {first}'s (the shards of one study have the same \
         settings)"
    )]
    Differs {
        /// The shard's name.
        name: String,
        /// The first differing field.
        field: &'static str,
        /// The first shard's name.
        first: String,
    },
    /// A shard given twice, by one name.
    #[error("{name}: shard {shard} given twice")]
    Twice {
        /// The shard's name.
        name: String,
        /// Its index.
        shard: usize,
    },
    /// Shards missing.
    #[error("shards {have} of {n}: shard {missing} is missing")]
    Missing {
        /// The shards given, comma separated.
        have: String,
        /// Of how many.
        n: usize,
        /// The missing, comma separated.
        missing: String,
    },
}

/// The most random trials a study may have (each is two walks).
pub const MAX_TRIALS: usize = 1_000_000;
/// The most grid points per axis of a study's map.
pub const MAX_MAP_N: usize = 101;
/// The most walks per map cell.
pub const MAX_MAP_REPS: usize = 1000;
/// The most halvings of the stability study's bisection.
pub const MAX_BISECT_ITERS: usize = 60;
/// The largest disturbance scale: the disturbances' sizes times 100 are far past any walk's
/// survival, and bounded (a contact signal at most 1 s off, an ankle bias of ±2 rad).
pub const MAX_SCALE: f64 = 100.0;
/// The fewest steps per walk of a study (the stability analysis perturbs after a step and
/// watches the next).
pub const MIN_STEPS: usize = 2;
/// The largest full-plant integration step of a study (s).
pub const MAX_DT: f64 = 0.002;

/// A study's settings. In the JSON (a result's `config`) every field by its name but the
/// shard, which a result writes beside it (`shard`); `design` may be missing (files from before
/// it: `false`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StudyConfig {
    /// The kind.
    pub kind: StudyKind,
    /// Random trials.
    pub trials: usize,
    /// Trial i draws from seed + i.
    pub seed: u64,
    /// (i, n): run the jobs with index ≡ i (mod n).
    #[serde(skip, default = "whole_study")]
    pub shard: (usize, usize),
    /// Steps per walk.
    pub steps: usize,
    /// The full plant's RK4 step (s).
    pub dt: f64,
    /// The disturbances' sizes are multiplied by this (0: no disturbance).
    pub scale: f64,
    /// The map's grid points per axis (0: no map).
    pub map_n: usize,
    /// Walks per map cell.
    pub map_reps: usize,
    /// Compute the stability analysis (stability study only).
    pub analysis: bool,
    /// Bisection halvings of the recovered-perturbation bound.
    pub bisect_iters: usize,
    /// Solve the gait design of the command first (the spec's `[gait]` parameter) and start
    /// every walk on the designed gait; `false`: the robot's own parameters and the paper's
    /// start near rest.
    #[serde(default)]
    pub design: bool,
    /// The plant walked (a file without it: the full plant).
    #[serde(default)]
    pub plant: StudyPlant,
    /// The push study's direction (a file without it: sagittal).
    #[serde(default)]
    pub push_direction: PushDirection,
}

/// The shard of a whole study, (0, 1).
fn whole_study() -> (usize, usize) {
    (0, 1)
}

impl StudyConfig {
    /// The defaults of a kind: 1000 trials, 15 steps (ramp 5), an 11 × 11 map.
    pub fn new(kind: StudyKind) -> Self {
        StudyConfig {
            kind,
            trials: 1000,
            seed: 1,
            shard: (0, 1),
            steps: 15,
            dt: 2e-4,
            scale: 1.0,
            map_n: if kind == StudyKind::Stability { 0 } else { 11 },
            map_reps: 1,
            analysis: kind == StudyKind::Stability,
            bisect_iters: 20,
            design: false,
            plant: StudyPlant::Full,
            push_direction: PushDirection::Sagittal,
        }
    }

    /// The defaults of a kind on the spatial plant: 1000 trials of [`SPATIAL_NOMINAL_STEPS`]
    /// steps, no map.
    pub fn spatial(kind: StudyKind) -> Self {
        StudyConfig {
            plant: StudyPlant::Spatial,
            steps: SPATIAL_NOMINAL_STEPS,
            map_n: 0,
            ..StudyConfig::new(kind)
        }
    }

    /// Number of jobs (trials, then map cells × repetitions).
    pub fn jobs(&self) -> usize {
        self.trials + self.map_n * self.map_n * self.map_reps
    }

    /// Whether the settings are within the limits the command line has (`pdac study`'s flags),
    /// the first that is not named by its JSON field: `map_n: at most 101, got 1000000000`.
    /// `pdac study merge` checks every shard's with it before trusting its numbers (a shard of
    /// 10⁹ map points per axis asked `map_rates` for 10¹⁸ cells). The shard is not checked here
    /// (see [`StudyResult::from_json`]).
    pub fn check(&self) -> Result<(), StudyConfigError> {
        use StudyConfigError as E;
        let at_most = |field: &'static str, v: usize, max: usize| {
            if v > max {
                Err(E::TooLarge { field, max, got: v })
            } else {
                Ok(())
            }
        };
        at_most("trials", self.trials, MAX_TRIALS)?;
        at_most("map_n", self.map_n, MAX_MAP_N)?;
        at_most("map_reps", self.map_reps, MAX_MAP_REPS)?;
        at_most("bisect_iters", self.bisect_iters, MAX_BISECT_ITERS)?;
        if self.map_reps == 0 {
            return Err(E::NoMapReps);
        }
        if !(MIN_STEPS..=walk::MAX_STEPS).contains(&self.steps) {
            return Err(E::Steps(self.steps));
        }
        if !(self.dt.is_finite() && (walk::MIN_DT..=MAX_DT).contains(&self.dt)) {
            return Err(E::Dt(self.dt));
        }
        if !(self.scale.is_finite() && (0.0..=MAX_SCALE).contains(&self.scale)) {
            return Err(E::Scale(self.scale));
        }
        let period = Command::default().period;
        let work = walk::integration_steps(self.steps, period, self.dt);
        if work > walk::MAX_INTEGRATION_STEPS {
            return Err(E::TooMuchWork {
                steps: self.steps,
                period,
                dt: self.dt,
                work,
            });
        }
        if self.kind == StudyKind::Stability && self.map_n != 0 {
            return Err(E::StabilityMap(self.map_n));
        }
        if self.analysis && self.kind != StudyKind::Stability {
            return Err(E::AnalysisNotStability);
        }
        if self.push_direction != PushDirection::Sagittal && self.kind != StudyKind::Push {
            return Err(E::NotPush(self.kind.name()));
        }
        match self.plant {
            StudyPlant::Full if self.push_direction == PushDirection::Lateral => {
                Err(E::LateralOnPlanar)
            }
            StudyPlant::Full => Ok(()),
            StudyPlant::Spatial if self.kind == StudyKind::Stability => Err(E::SpatialStability),
            StudyPlant::Spatial if self.map_n != 0 => Err(E::SpatialMap(self.map_n)),
            StudyPlant::Spatial if self.steps > SPATIAL_NOMINAL_STEPS => {
                Err(E::SpatialSteps(self.steps))
            }
            StudyPlant::Spatial if self.design => Err(E::SpatialDesign),
            StudyPlant::Spatial => Ok(()),
        }
    }

    /// The first field (by its JSON name) in which two studies' settings differ.
    fn differing_field(&self, other: &StudyConfig) -> Option<&'static str> {
        let (a, b) = (self, other);
        [
            ("kind", a.kind == b.kind),
            ("trials", a.trials == b.trials),
            ("seed", a.seed == b.seed),
            ("steps", a.steps == b.steps),
            ("dt", a.dt.to_bits() == b.dt.to_bits()),
            ("scale", a.scale.to_bits() == b.scale.to_bits()),
            ("map_n", a.map_n == b.map_n),
            ("map_reps", a.map_reps == b.map_reps),
            ("analysis", a.analysis == b.analysis),
            ("bisect_iters", a.bisect_iters == b.bisect_iters),
            ("design", a.design == b.design),
            ("plant", a.plant == b.plant),
            ("push_direction", a.push_direction == b.push_direction),
        ]
        .into_iter()
        .find(|(_, same)| !same)
        .map(|(f, _)| f)
    }

    fn command(&self) -> Command {
        Command {
            steps: self.steps,
            ..Command::default()
        }
    }
}

/// SplitMix64.
#[derive(Debug, Clone, Copy)]
pub struct Rng(u64);

impl Rng {
    /// Seeded.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    /// The next 64 bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [-a, a].
    pub fn sym(&mut self, a: f64) -> f64 {
        a * (2.0 * self.unit() - 1.0)
    }
    /// Uniform integer in [lo, hi].
    pub fn int(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }
}

/// One walk's outcome. `F` is the form of its fall: a [`Fall`], or (`String`) the text a file
/// has before [`StudyResult`]'s reading checks it. In the JSON every field by its name; `fall`
/// is `null` for none, and must be there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(serialize = "F: Serialize", deserialize = "F: Deserialize<'de>"))]
pub struct Outcome<F = Fall> {
    /// Completed every step.
    pub survived: bool,
    /// Steps completed.
    pub steps: usize,
    /// The fall, if it fell.
    #[serde(deserialize_with = "required")]
    pub fall: Option<F>,
    /// The last step's length (m; 0 if none).
    pub last_step_length: f64,
}

impl Outcome {
    /// A walk's outcome: it survived if it did not fall and completed all `steps`.
    fn of_walk(
        fell: Option<FallReason>,
        records: &[crate::walk::StepRecord],
        steps: usize,
    ) -> Self {
        Outcome {
            survived: fell.is_none() && records.len() == steps,
            steps: records.len(),
            fall: fell.map(|f| Fall::of(&f)),
            last_step_length: records.last().map_or(0.0, |s| s.step_length),
        }
    }

    /// The outcome of a walk that could not start.
    fn of_error(e: &dyn std::error::Error) -> Self {
        Outcome {
            survived: false,
            steps: 0,
            fall: Some(Fall::WalkError(e.to_string())),
            last_step_length: 0.0,
        }
    }
}

/// A field that must be in the JSON even though it is an `Option` (serde reads a missing
/// `Option` as `None` unless the field is deserialised `with` a function).
fn required<'de, D: Deserializer<'de>, T: Deserialize<'de>>(d: D) -> Result<T, D::Error> {
    T::deserialize(d)
}

/// A disturbance's named number (a job's `params`); in the JSON by its name (`"leg_mass"`).
/// What each does is in the module doc; which a job has depends on its study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    /// `leg_mass`: the legs' mass error (relative; model error).
    LegMass,
    /// `leg_com`: the legs' COM-from-the-hip error (relative; model error).
    LegCom,
    /// `leg_inertia`: the legs' inertia error (relative; model error).
    LegInertia,
    /// `leg_length`: the leg length's error (relative; model error).
    LegLength,
    /// `trunk_mass`: the trunk's mass error (relative; model error).
    TrunkMass,
    /// `trunk_com`: the trunk's COM offset error (relative; model error).
    TrunkCom,
    /// `trunk_inertia`: the trunk's inertia error (relative; model error).
    TrunkInertia,
    /// `encoder_noise`: the encoders' noise σ_q (rad; sensing).
    EncoderNoise,
    /// `velocity_noise`: the velocity noise σ_q̇ (rad/s; sensing).
    VelocityNoise,
    /// `quantum`: the angle quantum (rad, 0: none; sensing).
    Quantum,
    /// `ankle_bias`: the ankle angle's bias (rad; sensing).
    AnkleBias,
    /// `contact_delay`: the contact signal's delay (s, < 0: early; sensing).
    ContactDelay,
    /// `noise_seed`: the sensing noise's seed (an integer below 2⁵², as a number).
    NoiseSeed,
    /// `impulse`: the push's impulse at the hip (N·s).
    Impulse,
    /// `phase`: the push's phase of its step, in [0, 1).
    Phase,
    /// `step`: the step pushed.
    Step,
    /// `delta_c`: the perturbation ΔC of the constant (stability).
    DeltaC,
    /// `after_step`: the step after whose impact the constant is perturbed (stability).
    AfterStep,
}

impl Param {
    /// From its name (the JSON's).
    pub fn from_name(s: &str) -> Option<Self> {
        use serde::de::{IntoDeserializer, value::Error};
        Param::deserialize(IntoDeserializer::<Error>::into_deserializer(s)).ok()
    }
}

/// One job's disturbance (named numbers) and its two walks. `F` and `P` are the forms of its
/// falls and its numbers' names: [`Fall`] and [`Param`], or (`String`) the text a file has
/// before [`StudyResult`]'s reading checks it. In the JSON every field by its name, the cell as
/// `[ix, iy]` or `null`, the disturbance as `[[name, value], …]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(bound(
    serialize = "F: Serialize, P: Serialize",
    deserialize = "F: Deserialize<'de>, P: Deserialize<'de>"
))]
pub struct JobResult<F = Fall, P = Param> {
    /// The job's index.
    pub index: usize,
    /// The map cell (ix, iy) for map jobs; `None` for random trials.
    #[serde(default)]
    pub cell: Option<(usize, usize)>,
    /// The disturbance.
    pub params: Vec<(P, f64)>,
    /// With the paper's H_s.
    pub paper: Outcome<F>,
    /// With the exact impact gain.
    pub exact: Outcome<F>,
}

/// A job as a file has it, before it is checked.
type JobFile = JobResult<String, String>;

impl JobFile {
    /// The job with its falls ([`Fall`]'s `FromStr`) and its numbers' names ([`Param`]'s)
    /// read, the first that is not one the simulator writes named by its place in the file
    /// (`jobs[1].paper.fall: not a fall …`; a name: as any other change of the disturbance
    /// that `seed` draws, which [`StudyResult::check`] refuses).
    fn read(self, k: usize, seed: u64) -> Result<JobResult, String> {
        let params = self
            .params
            .into_iter()
            .map(|(n, v)| Some((Param::from_name(&n)?, v)))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                format!(
                    "jobs[{k}].params: not the disturbance that seed {seed} draws for job {}",
                    self.index
                )
            })?;
        let read = |o: Outcome<String>, which: &str| {
            let fall = o
                .fall
                .map(|f| f.parse::<Fall>())
                .transpose()
                .map_err(|e| format!("jobs[{k}].{which}.fall: {e}"))?;
            Ok::<_, String>(Outcome {
                survived: o.survived,
                steps: o.steps,
                fall,
                last_step_length: o.last_step_length,
            })
        };
        Ok(JobResult {
            index: self.index,
            cell: self.cell,
            params,
            paper: read(self.paper, "paper")?,
            exact: read(self.exact, "exact")?,
        })
    }
}

/// A disturbance of one walk of a robot `R`.
#[derive(Debug, Clone, Copy)]
struct Disturbance<R> {
    plant: Option<R>,
    sensing: Sensing,
    push: Option<Push>,
    kick: Option<Kick>,
}

impl<R> Default for Disturbance<R> {
    fn default() -> Self {
        Disturbance {
            plant: None,
            sensing: Sensing::default(),
            push: None,
            kick: None,
        }
    }
}

/// The parameters the model-error study perturbs, by name: the legs' (one parameter set per leg
/// role, the same hardware) and the trunk's, as a three-link walker with a trunk names them
/// (paper Fig. 3). A robot without them has no model-error study (yet): the study of model
/// error of any robot needs to know which of its links are the same hardware.
pub const MODEL_ERROR_PARAMETERS: [&str; 18] = [
    "m_stance_leg",
    "m_swing_leg",
    "cz_stance_leg",
    "cz_swing_leg",
    "Ixx_stance_leg",
    "Iyy_stance_leg",
    "Izz_stance_leg",
    "Ixx_swing_leg",
    "Iyy_swing_leg",
    "Izz_swing_leg",
    "z_hip_swing",
    "z_hip_trunk",
    "z_swing_foot_fixed",
    "m_trunk",
    "cz_trunk",
    "Ixx_trunk",
    "Iyy_trunk",
    "Izz_trunk",
];

/// Whether `robot` has every parameter of [`MODEL_ERROR_PARAMETERS`]; the first it lacks.
pub fn model_error_missing<R: Walker<N>, const N: usize>(robot: &R) -> Option<&'static str> {
    MODEL_ERROR_PARAMETERS
        .into_iter()
        .find(|n| robot.parameter(n).is_none())
}

/// The model error of a plant: relative errors of the legs' (mass, COM from the hip, inertia,
/// length) and the trunk's (mass, COM, inertia), set by name ([`MODEL_ERROR_PARAMETERS`];
/// [`model_error_missing`] is checked before a study starts).
fn perturbed_robot<R: Walker<N>, const N: usize>(robot: &R, e: &[(Param, f64)]) -> R {
    let get = |k: Param| e.iter().find(|(n, _)| *n == k).map_or(0.0, |(_, v)| *v);
    let p = |n: &str| robot.parameter(n).unwrap_or(f64::NAN);
    let mut out = robot.clone();
    let mut set = |n: &str, v: f64| {
        // The names were checked by `model_error_missing`; a value the robot refuses leaves
        // the parameter as it was.
        let _ = out.set_parameter(n, v);
    };
    let leg_d = -p("cz_swing_leg") * (1.0 + get(Param::LegCom));
    let l = p("z_hip_swing") * (1.0 + get(Param::LegLength));
    for n in ["m_stance_leg", "m_swing_leg"] {
        set(n, p(n) * (1.0 + get(Param::LegMass)));
    }
    let il = 1.0 + get(Param::LegInertia);
    for n in [
        "Ixx_stance_leg",
        "Iyy_stance_leg",
        "Izz_stance_leg",
        "Ixx_swing_leg",
        "Iyy_swing_leg",
        "Izz_swing_leg",
    ] {
        set(n, p(n) * il);
    }
    set("z_hip_swing", l);
    set("z_hip_trunk", l);
    set("z_swing_foot_fixed", -l);
    set("cz_stance_leg", l - leg_d);
    set("cz_swing_leg", -leg_d);
    set("m_trunk", p("m_trunk") * (1.0 + get(Param::TrunkMass)));
    set("cz_trunk", p("cz_trunk") * (1.0 + get(Param::TrunkCom)));
    let it = 1.0 + get(Param::TrunkInertia);
    for n in ["Ixx_trunk", "Iyy_trunk", "Izz_trunk"] {
        set(n, p(n) * it);
    }
    out
}

/// The model error of a spatial plant's tree (module doc): the links `spatial`'s relabelling
/// swaps (its legs, [`crate::spatial_impact::LegMap`]'s pairs of two links) get the legs'
/// relative errors of mass, COM offset (the COM's x and z in the link's frame) and inertia, a
/// link it maps to itself (the trunk) the trunk's; the rest (the joints' geometry) stays.
/// (The spatial study applies no leg COM error: see the module doc.)
pub fn perturbed_tree(spatial: &SpatialRobot, e: &[(Param, f64)]) -> Tree {
    let get = |k: Param| e.iter().find(|(n, _)| *n == k).map_or(0.0, |(_, v)| *v);
    let pairs = spatial.legs.rigid.iter().chain(&spatial.legs.welded);
    let is_leg = |link: &str| {
        pairs
            .clone()
            .any(|(a, b)| a != b && (a == link || b == link))
    };
    let is_trunk = |link: &str| pairs.clone().any(|(a, b)| a == b && a == link);
    let mut out = spatial.tree.clone();
    for part in out.bodies.iter_mut().flat_map(|b| b.parts.iter_mut()) {
        let (m, c, i) = if is_leg(&part.link) {
            (Param::LegMass, Param::LegCom, Param::LegInertia)
        } else if is_trunk(&part.link) {
            (Param::TrunkMass, Param::TrunkCom, Param::TrunkInertia)
        } else {
            continue;
        };
        let inertial = &mut part.inertial;
        inertial.mass *= 1.0 + get(m);
        // The offset in the sagittal plane (x, z; for the trunk, along it from the hips'
        // middle): its y is where the link sits between the legs, which the relabelling
        // mirrors (scaled, the trunk of the tree read from the other foot would be another
        // body and the impact's match of the links fails).
        for k in [0, 2] {
            inertial.origin.xyz[k] *= 1.0 + get(c);
        }
        for x in &mut inertial.inertia {
            *x *= 1.0 + get(i);
        }
    }
    out
}

/// The spatial plant a study walks ([`run_spatial`]): the spatial robot and the lateral robot
/// whose controller places its feet (the CIPM of the spatial robot, as
/// `sim/examples/spatial_walk.rs` sets it up).
#[derive(Debug, Clone, Copy)]
pub struct SpatialStudy<'a, L> {
    /// The spatial robot (its tree the nominal plant).
    pub spatial: &'a SpatialRobot,
    /// The lateral robot.
    pub lateral: &'a L,
}

/// One walk of a spatial study: the nominal spatial robot's controllers on the disturbed plant,
/// released at rest from the lateral design's angle.
fn walk_spatial_once<R, L, const N: usize>(
    robot: &R,
    sp: &SpatialStudy<'_, L>,
    cfg: &StudyConfig,
    gain: ImpactGain,
    params: &[(Param, f64)],
) -> Outcome
where
    R: Walker<N> + 'static,
    R::Planner: 'static,
    L: LateralWalker + 'static,
{
    let get = |k: Param| {
        params
            .iter()
            .find(|(n, _)| *n == k)
            .map_or(0.0, |(_, x)| *x)
    };
    let mut settings = SpatialSettings {
        dt: cfg.dt,
        record_every: usize::MAX,
        ..SpatialSettings::default()
    };
    let perturbed;
    let mut spatial = sp.spatial;
    match cfg.kind {
        StudyKind::ModelError => {
            perturbed = SpatialRobot {
                tree: perturbed_tree(sp.spatial, params),
                ..sp.spatial.clone()
            };
            spatial = &perturbed;
        }
        StudyKind::Sensing => {
            settings.sensing = Sensing {
                encoder_noise: get(Param::EncoderNoise),
                velocity_noise: get(Param::VelocityNoise),
                quantum: get(Param::Quantum),
                ankle_bias: get(Param::AnkleBias),
                contact_delay: 0.0,
                seed: get(Param::NoiseSeed) as u64,
            }
        }
        StudyKind::Push => {
            let i = get(Param::Impulse);
            settings.push = Some(SpatialPush {
                step: get(Param::Step) as usize,
                phase: get(Param::Phase),
                impulse: match cfg.push_direction {
                    PushDirection::Sagittal => [i, 0.0],
                    PushDirection::Lateral => [0.0, i],
                },
            })
        }
        // Refused by the settings' check.
        StudyKind::Stability => {}
    }
    let options = sp.spatial.lateral_options();
    let opts = WalkOptions {
        gain,
        record_every: 1 << 40,
        ..WalkOptions::default()
    };
    match walk_spatial(
        robot,
        spatial,
        Some(SpatialLateral {
            robot: sp.lateral,
            options: &options,
        }),
        &cfg.command(),
        &opts,
        settings,
        None,
        |_| {},
    ) {
        Ok(w) => Outcome::of_walk(w.fell, &w.steps, cfg.steps),
        Err(e) => Outcome::of_error(&e),
    }
}

/// Run job `j` of a spatial study.
pub fn run_spatial_job<R, L, const N: usize>(
    robot: &R,
    sp: &SpatialStudy<'_, L>,
    cfg: &StudyConfig,
    j: usize,
) -> JobResult
where
    R: Walker<N> + 'static,
    R::Planner: 'static,
    L: LateralWalker + 'static,
{
    let (cell, params) = job_disturbance(cfg, j);
    JobResult {
        index: j,
        cell,
        paper: walk_spatial_once(robot, sp, cfg, ImpactGain::Paper, &params),
        exact: walk_spatial_once(robot, sp, cfg, ImpactGain::Exact, &params),
        params,
    }
}

/// Run a study (its shard) on the spatial plant ([`StudyPlant::Spatial`], module doc), calling
/// `progress` after each job: the same jobs, shards and JSON as [`run`]'s.
pub fn run_spatial<R, L, const N: usize>(
    robot: &R,
    sp: &SpatialStudy<'_, L>,
    cfg: &StudyConfig,
    progress: impl Fn() + Sync,
) -> Result<StudyResult, StudyError>
where
    R: Walker<N> + Sync + 'static,
    R::Planner: 'static,
    L: LateralWalker + Sync + 'static,
{
    if cfg.plant != StudyPlant::Spatial {
        return Err(StudyError::NotSpatial(cfg.plant.name()));
    }
    cfg.check()?;
    let views = sp.spatial.views.sagittal_map.first().map_or(0, Vec::len);
    if views != N {
        return Err(StudyError::Views { views, joints: N });
    }
    Ok(run_jobs(cfg, progress, |j| {
        run_spatial_job(robot, sp, cfg, j)
    }))
}

/// The jobs of a study's shard, in parallel, by index.
fn run_jobs(
    cfg: &StudyConfig,
    progress: impl Fn() + Sync,
    job: impl Fn(usize) -> JobResult + Sync,
) -> StudyResult {
    let (i, n) = cfg.shard;
    let idx: Vec<usize> = (0..cfg.jobs()).filter(|j| j % n == i).collect();
    let mut jobs: Vec<JobResult> = idx
        .par_iter()
        .map(|&j| {
            let r = job(j);
            progress();
            r
        })
        .collect();
    jobs.sort_by_key(|r| r.index);
    StudyResult {
        config: *cfg,
        shards: vec![i],
        jobs,
        analysis: None,
    }
}

/// The disturbance of job `j` (its named numbers and what they do).
/// A job's map cell and named numbers.
type JobSpec = (Option<(usize, usize)>, Vec<(Param, f64)>);

fn job_disturbance(cfg: &StudyConfig, j: usize) -> JobSpec {
    let k = cfg.scale;
    let mut rng = Rng::new(cfg.seed.wrapping_add(j as u64));
    let ramp = Command::default().ramp_steps;
    let spatial = cfg.plant == StudyPlant::Spatial;
    let (first, last) = if spatial {
        // The spatial walk has no steady gait to wait for: any step but the last.
        let first = 2.min(cfg.steps);
        (first, cfg.steps.saturating_sub(2).max(first))
    } else {
        let first = (ramp + 1).min(cfg.steps.max(1));
        (first, cfg.steps.saturating_sub(3).max(first))
    };
    let p = |v: &[(Param, f64)]| v.to_vec();
    if j < cfg.trials {
        let mut v: Vec<(Param, f64)> = match cfg.kind {
            StudyKind::ModelError => p(&[
                (Param::LegMass, rng.sym(0.2 * k)),
                (Param::LegCom, rng.sym(0.2 * k)),
                (Param::LegInertia, rng.sym(0.2 * k)),
                (Param::LegLength, rng.sym(0.05 * k)),
                (Param::TrunkMass, rng.sym(0.2 * k)),
                (Param::TrunkCom, rng.sym(0.2 * k)),
                (Param::TrunkInertia, rng.sym(0.2 * k)),
            ]),
            StudyKind::Sensing => {
                let bits = [0.0, 10.0, 12.0, 14.0][rng.int(0, 3)];
                let quantum = if bits > 0.0 && k > 0.0 {
                    std::f64::consts::TAU / 2f64.powf(bits)
                } else {
                    0.0
                };
                p(&[
                    (Param::EncoderNoise, 2e-3 * k * rng.unit()),
                    (Param::VelocityNoise, 0.02 * k * rng.unit()),
                    (Param::Quantum, quantum),
                    (Param::AnkleBias, rng.sym(0.02 * k)),
                    (Param::ContactDelay, rng.sym(0.01 * k)),
                    (Param::NoiseSeed, (rng.next_u64() >> 12) as f64),
                ])
            }
            StudyKind::Push => p(&[
                (
                    Param::Impulse,
                    rng.sym(cfg.push_direction.max_impulse() * k),
                ),
                (Param::Phase, rng.unit()),
                (Param::Step, rng.int(first, last) as f64),
            ]),
            StudyKind::Stability => p(&[
                (Param::DeltaC, rng.sym(1.8 * k)),
                (Param::AfterStep, rng.int(first, last) as f64),
            ]),
        };
        if spatial {
            // Drawn (the same stream as the full plant's trial), not applied: the 3-D geometry
            // stays, the touchdown is the swing foot's, and a leg link's COM offset is in a frame
            // at its distal joint in stance and its proximal one in swing (scaled alike, the
            // two would be different bodies, and the impact's match of the relabelled legs
            // fails: every trial a `numerical_failure` in its first step).
            v.retain(|(n, _)| !matches!(n, Param::LegLength | Param::LegCom | Param::ContactDelay));
        }
        return (None, v);
    }
    let c = (j - cfg.trials) / cfg.map_reps.max(1);
    let (ix, iy) = (c % cfg.map_n, c / cfg.map_n);
    let [(_, x0, x1), (_, y0, y1)] = cfg.kind.map_axes().unwrap_or([("", 0.0, 0.0); 2]);
    let at = |i: usize, a: f64, b: f64| {
        if cfg.map_n < 2 {
            0.5 * (a + b)
        } else {
            a + (b - a) * i as f64 / (cfg.map_n - 1) as f64
        }
    };
    let (x, y) = (at(ix, x0, x1) * k, at(iy, y0, y1));
    let v = match cfg.kind {
        StudyKind::ModelError => p(&[(Param::TrunkMass, x), (Param::LegLength, y * k)]),
        StudyKind::Sensing => p(&[
            (Param::AnkleBias, x),
            (Param::ContactDelay, y * k),
            (Param::NoiseSeed, (rng.next_u64() >> 12) as f64),
        ]),
        StudyKind::Push => p(&[
            (Param::Impulse, x),
            (Param::Phase, y.min(0.999)),
            (Param::Step, (ramp + 2).min(cfg.steps) as f64),
        ]),
        StudyKind::Stability => p(&[(Param::DeltaC, x), (Param::AfterStep, (ramp + 2) as f64)]),
    };
    (Some((ix, iy)), v)
}

fn disturbance<R: Walker<N>, const N: usize>(
    robot: &R,
    kind: StudyKind,
    v: &[(Param, f64)],
) -> Disturbance<R> {
    let get = |k: Param| v.iter().find(|(n, _)| *n == k).map_or(0.0, |(_, x)| *x);
    let mut d = Disturbance::default();
    match kind {
        StudyKind::ModelError => d.plant = Some(perturbed_robot(robot, v)),
        StudyKind::Sensing => {
            d.sensing = Sensing {
                encoder_noise: get(Param::EncoderNoise),
                velocity_noise: get(Param::VelocityNoise),
                quantum: get(Param::Quantum),
                ankle_bias: get(Param::AnkleBias),
                contact_delay: get(Param::ContactDelay),
                seed: get(Param::NoiseSeed) as u64,
            }
        }
        StudyKind::Push => {
            d.push = Some(Push {
                step: get(Param::Step) as usize,
                phase: get(Param::Phase),
                impulse: get(Param::Impulse),
            })
        }
        StudyKind::Stability => {
            d.kick = Some(Kick::constant(
                get(Param::AfterStep) as usize,
                get(Param::DeltaC),
            ))
        }
    }
    d
}

fn options<R>(cfg: &StudyConfig, gain: ImpactGain, d: &Disturbance<R>) -> WalkOptions {
    let mut o = WalkOptions {
        gain,
        record_every: 1 << 40,
        design_gamma: cfg.design,
        start_on_gait: cfg.design,
        ..WalkOptions::default()
    };
    o.full.dt = cfg.dt;
    o.full.sensing = d.sensing;
    o.full.push = d.push;
    o.full.kick = d.kick;
    o
}

fn walk_once<R: Walker<N>, const N: usize>(
    robot: &R,
    cfg: &StudyConfig,
    gain: ImpactGain,
    d: &Disturbance<R>,
) -> Outcome {
    let opts = options(cfg, gain, d);
    match walk::walk_on_plant(
        robot,
        d.plant.as_ref(),
        PlantKind::Full,
        &cfg.command(),
        &opts,
        |_| {},
    ) {
        Ok(w) => Outcome::of_walk(w.fell, &w.steps, cfg.steps),
        Err(e) => Outcome::of_error(&e),
    }
}

/// Run job `j`.
pub fn run_job<R: Walker<N>, const N: usize>(robot: &R, cfg: &StudyConfig, j: usize) -> JobResult {
    let (cell, params) = job_disturbance(cfg, j);
    let d = disturbance(robot, cfg.kind, &params);
    JobResult {
        index: j,
        cell,
        paper: walk_once(robot, cfg, ImpactGain::Paper, &d),
        exact: walk_once(robot, cfg, ImpactGain::Exact, &d),
        params,
    }
}

/// The stability analysis of one gain. In the JSON every field by its name, the eigenvalues
/// as `[[re, im], …]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GainAnalysis {
    /// The gain.
    pub gain: StudyGain,
    /// The reduced model's stabilised eigenvalue and the open-loop one (step fixed at θ̂).
    pub reduced_eigenvalue: f64,
    /// The reduced model's eigenvalue with the step held at θ̂ (no stabiliser).
    pub reduced_open_loop_eigenvalue: f64,
    /// d C_{k+1} / d C_k of the full plant (the measured constant, ΔC kick).
    pub full_c_derivative: f64,
    /// The same two steps on: d C_{k+2} / d C_k.
    pub full_c_derivative_2: f64,
    /// Eigenvalues (re, im) of the 2N × 2N Jacobian of the post-impact return map, by modulus.
    pub eigenvalues: Vec<(f64, f64)>,
    /// The Jacobian (rows = outputs q⁺, q̇⁺).
    pub jacobian: Vec<Vec<f64>>,
    /// The largest ΔC > 0 recovered from.
    pub recovered_up: f64,
    /// The largest |ΔC| of a ΔC < 0 recovered from.
    pub recovered_down: f64,
    /// The constant just after the impact that is perturbed (unperturbed walk).
    pub c_nominal: f64,
}

/// The stability analysis (both gains). In the JSON every field by its name.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Analysis {
    /// The step after whose impact the state is perturbed.
    pub after_step: usize,
    /// Paper, exact.
    pub gains: Vec<GainAnalysis>,
}

/// The post-impact state after step `k` (the first sample of step k + 1) and the constants.
fn post_impact_states<R: Walker<N>, const N: usize>(
    robot: &R,
    cfg: &StudyConfig,
    gain: ImpactGain,
    kick: Option<Kick>,
    steps: usize,
) -> Option<(Vec<Vec<f64>>, Vec<f64>)> {
    let d = Disturbance::<R> {
        kick,
        ..Disturbance::default()
    };
    let mut opts = options(cfg, gain, &d);
    opts.record_every = 1 << 40;
    let cmd = Command {
        steps,
        ..cfg.command()
    };
    let w = walk::walk_on_plant(robot, None, PlantKind::Full, &cmd, &opts, |_| {}).ok()?;
    if w.fell.is_some() {
        return None;
    }
    let mut states = vec![];
    for i in 1..=steps {
        let s = w.trace.iter().find(|s| s.step == i + 1)?;
        states.push(s.q.iter().chain(s.qd.iter()).copied().collect());
    }
    Some((states, w.steps.iter().map(|s| s.c_after).collect()))
}

/// Whether the walk recovers from ΔC after step k: no fall in the `tail` steps after it and
/// the last step's length within 1 % of the unperturbed walk's.
fn recovers<R: Walker<N>, const N: usize>(
    robot: &R,
    cfg: &StudyConfig,
    gain: ImpactGain,
    k: usize,
    tail: usize,
    dc: f64,
    nominal: f64,
) -> bool {
    let c = StudyConfig {
        steps: k + tail,
        ..*cfg
    };
    let d = Disturbance {
        kick: Some(Kick::constant(k, dc)),
        ..Disturbance::default()
    };
    let o = walk_once(robot, &c, gain, &d);
    o.survived && (o.last_step_length - nominal).abs() <= 0.01 * nominal
}

#[allow(clippy::too_many_arguments)]
fn bisect_bound<R: Walker<N>, const N: usize>(
    robot: &R,
    cfg: &StudyConfig,
    gain: ImpactGain,
    k: usize,
    tail: usize,
    sign: f64,
    nominal: f64,
    limit: f64,
) -> f64 {
    let (mut ok, mut bad) = (0.0, 0.25);
    while bad < limit && recovers(robot, cfg, gain, k, tail, sign * bad, nominal) {
        ok = bad;
        bad *= 2.0;
    }
    if bad >= limit {
        bad = limit;
        if recovers(robot, cfg, gain, k, tail, sign * bad, nominal) {
            return limit;
        }
    }
    for _ in 0..cfg.bisect_iters {
        let mid = 0.5 * (ok + bad);
        if recovers(robot, cfg, gain, k, tail, sign * mid, nominal) {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    ok
}

/// The stability analysis of the full plant's return map (see the module doc).
pub fn analysis<R: Walker<N>, const N: usize>(robot: &R, cfg: &StudyConfig) -> Option<Analysis> {
    let k = (Command::default().ramp_steps + 5).min(cfg.steps.max(2) - 1);
    let tail = 10;
    let mut gains = vec![];
    for name in StudyGain::BOTH {
        let gain = name.impact_gain();
        let opts = options(cfg, gain, &Disturbance::<R>::default());
        let (r, design) = walk::design(robot, &cfg.command(), cfg.design).ok()?;
        let red = walk::stability(&r, &design, &opts)?;
        let (_, c0) = post_impact_states(robot, cfg, gain, None, k + 2)?;
        let c_nominal = c0[k - 1];
        let hc = 1e-3;
        let (_, cp) = post_impact_states(robot, cfg, gain, Some(Kick::constant(k, hc)), k + 2)?;
        let (_, cm) = post_impact_states(robot, cfg, gain, Some(Kick::constant(k, -hc)), k + 2)?;
        let dc1 = (cp[k] - cm[k]) / (2.0 * hc);
        let dc2 = (cp[k + 1] - cm[k + 1]) / (2.0 * hc);
        let n2 = 2 * N.min(KICK_JOINTS);
        let mut jac = vec![vec![0.0; n2]; n2];
        for j in 0..n2 {
            let h = if j < n2 / 2 { 1e-4 } else { 1e-3 };
            let kick = |s: f64| {
                let mut kk = Kick::constant(k, 0.0);
                if j < n2 / 2 {
                    kk.dq[j] = s * h;
                } else {
                    kk.dqd[j - n2 / 2] = s * h;
                }
                kk
            };
            let (xp, _) = post_impact_states(robot, cfg, gain, Some(kick(1.0)), k + 1)?;
            let (xm, _) = post_impact_states(robot, cfg, gain, Some(kick(-1.0)), k + 1)?;
            for (i, row) in jac.iter_mut().enumerate() {
                row[j] = (xp[k][i] - xm[k][i]) / (2.0 * h);
            }
        }
        let m = DMatrix::from_fn(n2, n2, |i, j| jac[i][j]);
        let mut eig: Vec<(f64, f64)> = m
            .complex_eigenvalues()
            .iter()
            .map(|z| (z.re, z.im))
            .collect();
        eig.sort_by(|a, b| b.0.hypot(b.1).total_cmp(&a.0.hypot(a.1)));
        let nominal_len = walk_once(
            robot,
            &StudyConfig {
                steps: k + tail,
                ..*cfg
            },
            gain,
            &Disturbance::<R>::default(),
        )
        .last_step_length;
        let phase = robot.phase();
        let floor = c_nominal + phase.d(-design.theta_hat);
        let up = bisect_bound(robot, cfg, gain, k, tail, 1.0, nominal_len, 64.0);
        let down = bisect_bound(
            robot,
            cfg,
            gain,
            k,
            tail,
            -1.0,
            nominal_len,
            floor.max(0.25),
        );
        gains.push(GainAnalysis {
            gain: name,
            reduced_eigenvalue: red.eigenvalue,
            reduced_open_loop_eigenvalue: red.open_loop_eigenvalue,
            full_c_derivative: dc1,
            full_c_derivative_2: dc2,
            eigenvalues: eig,
            jacobian: jac,
            recovered_up: up,
            recovered_down: down,
            c_nominal,
        });
    }
    Some(Analysis {
        after_step: k,
        gains,
    })
}

/// A study's (or a shard's) result. Its JSON (`Serialize`) is the mergeable file `pdac study`
/// writes; read back (`Deserialize`, [`StudyResult::from_json`]) only if it passes
/// [`StudyResult::check`], since a file is untrusted.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(try_from = "StudyFile")]
pub struct StudyResult {
    /// The settings (the shard is the part this result holds; (0, 1) after a merge).
    pub config: StudyConfig,
    /// The shards merged into this result (indices of n).
    pub shards: Vec<usize>,
    /// The jobs, by index.
    pub jobs: Vec<JobResult>,
    /// The stability analysis, if computed.
    pub analysis: Option<Analysis>,
}

/// Run a study (its shard), calling `progress` after each job.
pub fn run<R: Walker<N> + Sync, const N: usize>(
    robot: &R,
    cfg: &StudyConfig,
    progress: impl Fn() + Sync,
) -> StudyResult {
    let mut r = run_jobs(cfg, progress, |j| run_job(robot, cfg, j));
    r.analysis = (cfg.analysis && cfg.shard.0 == 0)
        .then(|| analysis(robot, cfg))
        .flatten();
    r
}

/// Merge shards of one study. Errors if their settings differ, a shard is repeated or missing.
pub fn merge(parts: &[StudyResult]) -> Result<StudyResult, MergeError> {
    let named: Vec<(String, StudyResult)> = parts
        .iter()
        .enumerate()
        .map(|(k, p)| (format!("part {}", k + 1), p.clone()))
        .collect();
    merge_named(&named)
}

/// [`merge`] of shards read from files, each with its file's name for the errors: every part
/// must pass [`StudyResult::check`] (what [`StudyResult::from_json`] checks), and the parts
/// must agree on the settings (the first field that differs is named, with both files).
pub fn merge_named(parts: &[(String, StudyResult)]) -> Result<StudyResult, MergeError> {
    let (first_name, first) = parts.first().ok_or(MergeError::Empty)?;
    for (name, p) in parts {
        p.check().map_err(|error| MergeError::Part {
            name: name.clone(),
            error,
        })?;
    }
    let n = first.config.shard.1;
    let mut base = first.config;
    base.shard = (0, 1);
    let mut shards = vec![];
    let mut jobs = vec![];
    let mut analysis = None;
    for (name, p) in parts {
        let mut c = p.config;
        if c.shard.1 != n {
            return Err(MergeError::ShardCount {
                name: name.clone(),
                got: c.shard.1,
                first: first_name.clone(),
                n,
            });
        }
        c.shard = (0, 1);
        if let Some(field) = base.differing_field(&c) {
            return Err(MergeError::Differs {
                name: name.clone(),
                field,
                first: first_name.clone(),
            });
        }
        for s in &p.shards {
            if shards.contains(s) {
                return Err(MergeError::Twice {
                    name: name.clone(),
                    shard: *s,
                });
            }
            shards.push(*s);
        }
        jobs.extend(p.jobs.iter().cloned());
        if p.analysis.is_some() {
            analysis = p.analysis.clone();
        }
    }
    shards.sort_unstable();
    if shards != (0..n).collect::<Vec<_>>() {
        let missing: Vec<String> = (0..n)
            .filter(|i| !shards.contains(i))
            .map(|i| i.to_string())
            .collect();
        let have: Vec<String> = shards.iter().map(|i| i.to_string()).collect();
        // Each shard is below n (checked) and given once (above): some are missing.
        return Err(MergeError::Missing {
            have: have.join(", "),
            n,
            missing: missing.join(", "),
        });
    }
    jobs.sort_by_key(|r| r.index);
    Ok(StudyResult {
        config: base,
        shards: vec![0],
        jobs,
        analysis,
    })
}

/// Survival counts of one gain over a set of jobs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Survival {
    /// Walks.
    pub n: usize,
    /// Survived.
    pub survived: usize,
}

impl Survival {
    /// The rate in [0, 1] (NaN for none).
    pub fn rate(&self) -> f64 {
        self.survived as f64 / self.n as f64
    }
}

/// (paper, exact) survival over the random trials.
pub fn trial_survival(r: &StudyResult) -> (Survival, Survival) {
    let mut s = (Survival::default(), Survival::default());
    for j in r.jobs.iter().filter(|j| j.cell.is_none()) {
        s.0.n += 1;
        s.1.n += 1;
        s.0.survived += j.paper.survived as usize;
        s.1.survived += j.exact.survived as usize;
    }
    s
}

/// The median of |λ − λᵈ|/λᵈ over the surviving trials' last steps, (paper, exact).
pub fn step_length_error(r: &StudyResult) -> (f64, f64) {
    let lam = Command::default().step_length;
    let med = |pick: &dyn Fn(&JobResult) -> &Outcome| {
        let mut v: Vec<f64> = r
            .jobs
            .iter()
            .filter(|j| j.cell.is_none())
            .map(pick)
            .filter(|o| o.survived)
            .map(|o| (o.last_step_length - lam).abs() / lam)
            .collect();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    (med(&|j| &j.paper), med(&|j| &j.exact))
}

/// Survival rates over the map's grid, `[iy][ix]`.
pub type Grid = Vec<Vec<f64>>;

/// The map: survival rate per cell `[iy][ix]`, (paper, exact).
pub fn map_rates(r: &StudyResult) -> Option<(Grid, Grid)> {
    let n = r.config.map_n;
    if n == 0 {
        return None;
    }
    let mut cnt = vec![vec![(0usize, 0usize, 0usize); n]; n];
    for j in &r.jobs {
        if let Some((ix, iy)) = j.cell {
            let c = &mut cnt[iy][ix];
            c.0 += 1;
            c.1 += j.paper.survived as usize;
            c.2 += j.exact.survived as usize;
        }
    }
    let rate = |a: usize, b: usize| {
        if a == 0 {
            f64::NAN
        } else {
            b as f64 / a as f64
        }
    };
    Some((
        cnt.iter()
            .map(|r| r.iter().map(|c| rate(c.0, c.1)).collect())
            .collect(),
        cnt.iter()
            .map(|r| r.iter().map(|c| rate(c.0, c.2)).collect())
            .collect(),
    ))
}

/// How many random trials completed each number of steps, `[0..=steps]`, (paper, exact).
pub fn steps_walked(r: &StudyResult) -> (Vec<usize>, Vec<usize>) {
    let n = r.config.steps + 1;
    let (mut p, mut e) = (vec![0; n], vec![0; n]);
    for j in r.jobs.iter().filter(|j| j.cell.is_none()) {
        p[j.paper.steps.min(n - 1)] += 1;
        e[j.exact.steps.min(n - 1)] += 1;
    }
    (p, e)
}

/// Fall reasons over the trials: (code, paper count, exact count).
pub fn fall_counts(r: &StudyResult) -> Vec<(String, usize, usize)> {
    let mut v: Vec<(String, usize, usize)> = vec![];
    for j in r.jobs.iter().filter(|j| j.cell.is_none()) {
        for (o, which) in [(&j.paper, 0), (&j.exact, 1)] {
            if let Some(f) = &o.fall {
                let f = f.to_string();
                let e = match v.iter().position(|(c, _, _)| *c == f) {
                    Some(p) => &mut v[p],
                    None => {
                        v.push((f, 0, 0));
                        v.last_mut().expect("just pushed")
                    }
                };
                if which == 0 {
                    e.1 += 1;
                } else {
                    e.2 += 1;
                }
            }
        }
    }
    v.sort();
    v
}

/// The prefix of a [`Fall`] for a walk that could not start (the walk's error follows it).
pub const WALK_ERROR: &str = "walk_error";

/// The code of a [`FallReason`] (its [`FallReason::code`]): a closed set, one for each reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FallCode {
    /// [`FallReason::FellBackward`].
    FellBackward,
    /// [`FallReason::ThetaOutOfRange`].
    ThetaOutOfRange,
    /// [`FallReason::HipTooLow`].
    HipTooLow,
    /// [`FallReason::ControllerUndefined`].
    ControllerUndefined,
    /// [`FallReason::Stalled`].
    Stalled,
    /// [`FallReason::StabiliserUnreachable`].
    StabiliserUnreachable,
    /// [`FallReason::SingularImpact`].
    SingularImpact,
    /// [`FallReason::NumericalFailure`].
    NumericalFailure,
    /// [`FallReason::LateralFell`].
    LateralFell,
    /// [`FallReason::LateralController`].
    LateralController,
    /// [`FallReason::Flight`].
    Flight,
    /// [`FallReason::StepTooShort`].
    StepTooShort,
    /// [`FallReason::Slipped`].
    Slipped,
}

impl FallCode {
    /// Every code, in the order [`FallReason`] declares its reasons.
    pub const ALL: [FallCode; 13] = [
        FallCode::FellBackward,
        FallCode::ThetaOutOfRange,
        FallCode::HipTooLow,
        FallCode::ControllerUndefined,
        FallCode::Stalled,
        FallCode::StabiliserUnreachable,
        FallCode::SingularImpact,
        FallCode::NumericalFailure,
        FallCode::LateralFell,
        FallCode::LateralController,
        FallCode::Flight,
        FallCode::StepTooShort,
        FallCode::Slipped,
    ];

    /// The code of a fall reason. The match is exhaustive: a new fall reason needs a code here
    /// (and in [`FallCode::ALL`]), or `pdac study merge` would refuse the shards that record it.
    pub fn of(f: &FallReason) -> Self {
        match f {
            FallReason::FellBackward { .. } => FallCode::FellBackward,
            FallReason::ThetaOutOfRange { .. } => FallCode::ThetaOutOfRange,
            FallReason::HipTooLow { .. } => FallCode::HipTooLow,
            FallReason::ControllerUndefined { .. } => FallCode::ControllerUndefined,
            FallReason::Stalled { .. } => FallCode::Stalled,
            FallReason::StabiliserUnreachable => FallCode::StabiliserUnreachable,
            FallReason::SingularImpact => FallCode::SingularImpact,
            FallReason::NumericalFailure => FallCode::NumericalFailure,
            FallReason::LateralFell { .. } => FallCode::LateralFell,
            FallReason::LateralController(_) => FallCode::LateralController,
            FallReason::Flight { .. } => FallCode::Flight,
            FallReason::StepTooShort { .. } => FallCode::StepTooShort,
            FallReason::Slipped { .. } => FallCode::Slipped,
        }
    }

    /// The name: [`FallReason::code`] of its reasons (`fell_backward`).
    pub fn name(self) -> &'static str {
        self.example().code()
    }

    /// A reason with this code (its details zero).
    fn example(self) -> FallReason {
        match self {
            FallCode::FellBackward => FallReason::FellBackward { theta: 0.0 },
            FallCode::ThetaOutOfRange => FallReason::ThetaOutOfRange { theta: 0.0 },
            FallCode::HipTooLow => FallReason::HipTooLow { height: 0.0 },
            FallCode::ControllerUndefined => FallReason::ControllerUndefined { theta: 0.0 },
            FallCode::Stalled => FallReason::Stalled { time: 0.0 },
            FallCode::StabiliserUnreachable => FallReason::StabiliserUnreachable,
            FallCode::SingularImpact => FallReason::SingularImpact,
            FallCode::NumericalFailure => FallReason::NumericalFailure,
            FallCode::LateralFell => FallReason::LateralFell { phi: 0.0 },
            FallCode::LateralController => FallReason::LateralController(""),
            FallCode::Flight => FallReason::Flight { theta: 0.0 },
            FallCode::StepTooShort => FallReason::StepTooShort { time: 0.0 },
            FallCode::Slipped => FallReason::Slipped { ratio: 0.0 },
        }
    }

    /// From its name.
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s)
    }
}

/// Every [`FallReason`] code ([`FallCode::ALL`]'s names).
pub fn fall_codes() -> impl Iterator<Item = &'static str> {
    FallCode::ALL.into_iter().map(FallCode::name)
}

/// Why a walk of a study did not survive, as its [`Outcome`] records it. In the JSON as its
/// text ([`Display`](std::fmt::Display)): the code (`fell_backward`), the code and details
/// (`fell_backward (theta = 0.100000 rad)`), or `walk_error: ` and the walk's error; read back
/// only if it is one of those ([`FromStr`](std::str::FromStr), [`is_fall_code`]).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub enum Fall {
    /// A [`FallReason`] by its code. The simulator writes the code alone; `details` is the text
    /// of the parentheses its `Display` writes after the code (`theta = 0.100000 rad`), which a
    /// file may have.
    Reason {
        /// The code.
        code: FallCode,
        /// The details, if any (never empty).
        details: Option<String>,
    },
    /// A walk that could not start: its error (never empty).
    WalkError(String),
}

impl Fall {
    /// The fall a study records for a fall reason: its code.
    pub fn of(f: &FallReason) -> Self {
        Fall::Reason {
            code: FallCode::of(f),
            details: None,
        }
    }
}

impl std::fmt::Display for Fall {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fall::Reason {
                code,
                details: None,
            } => f.write_str(code.name()),
            Fall::Reason {
                code,
                details: Some(d),
            } => write!(f, "{} ({d})", code.name()),
            Fall::WalkError(e) => write!(f, "{WALK_ERROR}: {e}"),
        }
    }
}

impl std::str::FromStr for Fall {
    type Err = String;

    /// A fall as [`Display`](std::fmt::Display) writes it; else (text that would reach the
    /// terminal in the summary) the error names what a fall may be.
    fn from_str(fall: &str) -> Result<Self, String> {
        let refused = || {
            format!(
                "not a fall the simulator records (one of {}, or '{WALK_ERROR}: …')",
                fall_codes().collect::<Vec<_>>().join(", ")
            )
        };
        if let Some(why) = fall
            .strip_prefix(WALK_ERROR)
            .and_then(|r| r.strip_prefix(": "))
        {
            return if why.is_empty() {
                Err(refused())
            } else {
                Ok(Fall::WalkError(why.to_string()))
            };
        }
        // A code has no space: the details, if any, follow the first.
        let (code, details) = match fall.split_once(' ') {
            None => (fall, None),
            Some((code, rest)) => {
                let inner = rest
                    .strip_prefix('(')
                    .and_then(|r| r.strip_suffix(')'))
                    .filter(|d| !d.is_empty())
                    .ok_or_else(refused)?;
                (code, Some(inner.to_string()))
            }
        };
        let code = FallCode::from_name(code).ok_or_else(refused)?;
        Ok(Fall::Reason { code, details })
    }
}

impl TryFrom<String> for Fall {
    type Error = String;

    fn try_from(s: String) -> Result<Self, String> {
        s.parse()
    }
}

impl From<Fall> for String {
    fn from(f: Fall) -> String {
        f.to_string()
    }
}

/// Whether a fall read back from a study's JSON is one the simulator writes ([`Fall`]'s
/// `FromStr`): a [`FallReason`] code, alone or followed by its details as `Display` writes
/// them (` (…)`), or `walk_error: ` and the walk's error. Anything else (text that would reach
/// the terminal in the summary) is refused.
pub fn is_fall_code(fall: &str) -> bool {
    fall.parse::<Fall>().is_ok()
}

/// A study result as its JSON has it (what [`StudyResult`]'s `Serialize` writes): the study,
/// the settings, the shard, and the numbers computed from the jobs (the survival, the map, the
/// falls; written for the reader, never read back) before the analysis and the jobs.
#[derive(Serialize)]
struct StudyJson<'a> {
    study: StudyKind,
    config: &'a StudyConfig,
    shard: (usize, usize),
    shards: &'a [usize],
    survival: SurvivalJson,
    map: Option<MapJson>,
    falls: Vec<(String, usize, usize)>,
    steps_walked: StepsWalkedJson,
    analysis: Option<&'a Analysis>,
    jobs: &'a [JobResult],
}

/// How many random trials completed each number of steps, 0 to `steps` (index), both gains.
#[derive(Serialize)]
struct StepsWalkedJson {
    paper: Vec<usize>,
    exact: Vec<usize>,
}

/// The random trials' survival, both gains.
#[derive(Serialize)]
struct SurvivalJson {
    trials: usize,
    paper: usize,
    exact: usize,
    paper_rate: f64,
    exact_rate: f64,
    median_step_length_error: (f64, f64),
}

/// The map's survival rates and its axes.
#[derive(Serialize)]
struct MapJson {
    x: AxisJson,
    y: AxisJson,
    paper: Grid,
    exact: Grid,
}

/// One of the map's axes.
#[derive(Serialize)]
struct AxisJson {
    name: &'static str,
    lo: f64,
    hi: f64,
}

impl<'a> StudyJson<'a> {
    fn of(r: &'a StudyResult) -> Self {
        let c = &r.config;
        let (p, e) = trial_survival(r);
        let map = c
            .kind
            .map_axes()
            .filter(|_| c.map_n > 0)
            .zip(map_rates(r))
            .map(|(ax, (paper, exact))| MapJson {
                x: AxisJson {
                    name: ax[0].0,
                    lo: ax[0].1 * c.scale,
                    hi: ax[0].2 * c.scale,
                },
                y: AxisJson {
                    name: ax[1].0,
                    lo: ax[1].1,
                    hi: ax[1].2,
                },
                paper,
                exact,
            });
        StudyJson {
            study: c.kind,
            config: c,
            shard: c.shard,
            shards: &r.shards,
            survival: SurvivalJson {
                trials: p.n,
                paper: p.survived,
                exact: e.survived,
                paper_rate: p.rate(),
                exact_rate: e.rate(),
                median_step_length_error: step_length_error(r),
            },
            map,
            falls: fall_counts(r),
            steps_walked: {
                let (paper, exact) = steps_walked(r);
                StepsWalkedJson { paper, exact }
            },
            analysis: r.analysis.as_ref(),
            jobs: &r.jobs,
        }
    }
}

/// A study result as a file has it, before it is checked: what [`StudyResult`]'s
/// `Deserialize` reads (the computed numbers and `study` are not read; the settings' kind is
/// the study's).
#[derive(Deserialize)]
struct StudyFile {
    config: StudyConfig,
    shard: (usize, usize),
    shards: Vec<usize>,
    jobs: Vec<JobFile>,
    #[serde(default)]
    analysis: Option<Analysis>,
}

impl TryFrom<StudyFile> for StudyResult {
    type Error = StudyFileError;

    /// The result, if it passes [`StudyResult::check`] (and its falls are falls).
    fn try_from(f: StudyFile) -> Result<Self, StudyFileError> {
        let config = StudyConfig {
            shard: f.shard,
            ..f.config
        };
        let jobs = f
            .jobs
            .into_iter()
            .enumerate()
            .map(|(k, j)| j.read(k, config.seed))
            .collect::<Result<_, _>>()
            .map_err(StudyFileError::Invalid)?;
        let r = StudyResult {
            config,
            shards: f.shards,
            jobs,
            analysis: f.analysis,
        };
        r.check()?;
        Ok(r)
    }
}

impl Serialize for StudyResult {
    /// The mergeable JSON (every number round-trips): the study, its settings and shard, the
    /// survival, map and falls computed from the jobs, the analysis, the jobs.
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        StudyJson::of(self).serialize(s)
    }
}

impl StudyResult {
    /// The mergeable JSON (its `Serialize`; every number round-trips).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("a study result is JSON: its keys are strings")
    }

    /// Read back [`StudyResult::to_json`] (its `Deserialize`): a value of the wrong shape is
    /// refused with serde's word for what is wrong after `not a study result: ` (a missing
    /// field, a string for a number), one that does not pass [`StudyResult::check`] with the
    /// check's.
    pub fn from_json(v: &Value) -> Result<Self, StudyFileError> {
        let file = StudyFile::deserialize(v).map_err(|e| StudyFileError::Shape(e.to_string()))?;
        StudyResult::try_from(file)
    }

    /// Whether a study result read from a file is one this simulator could have written: its
    /// settings within the command line's limits ([`StudyConfig::check`]), its shard `i/n` with
    /// i < n ≤ the number of jobs (at least 1), every job of the shard exactly once with the
    /// disturbance its seed draws and its map cell, every outcome's steps within the walk's and
    /// its fall one the simulator writes ([`is_fall_code`]), the analysis on shard 0 of a
    /// stability study only, with a square Jacobian of at most 2·[`KICK_JOINTS`] rows. The
    /// first problem is named by its JSON field.
    pub fn check(&self) -> Result<(), StudyFileError> {
        self.config.check()?;
        self.check_parts().map_err(StudyFileError::Invalid)
    }

    /// [`StudyResult::check`] past the settings.
    fn check_parts(&self) -> Result<(), String> {
        let c = &self.config;
        let (i, n) = c.shard;
        let jobs = c.jobs();
        if n == 0 || i >= n {
            return Err(format!("shard: expected [i, n] with i < n, got [{i}, {n}]"));
        }
        if n > jobs.max(1) {
            return Err(format!(
                "shard: {n} shards of a study of {jobs} jobs (at most one shard a job)"
            ));
        }
        if self.shards != [i] {
            return Err(format!(
                "shards: expected [{i}] (the shard's own index), got [{}]",
                self.shards
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let expected = (0..jobs).filter(|j| j % n == i);
        let count = expected.clone().count();
        if self.jobs.len() != count {
            return Err(format!(
                "jobs: shard {i} of {n} has {count} jobs, the file {}",
                self.jobs.len()
            ));
        }
        for (k, (job, j)) in self.jobs.iter().zip(expected).enumerate() {
            if job.index != j {
                return Err(format!(
                    "jobs[{k}].index: expected {j} (shard {i} of {n}, in order, each once), got {}",
                    job.index
                ));
            }
            let (cell, params) = job_disturbance(c, j);
            if job.cell != cell {
                return Err(format!(
                    "jobs[{k}].cell: job {j} is {}, the file says {}",
                    cell.map_or("a random trial".to_string(), |(x, y)| format!(
                        "cell [{x}, {y}]"
                    )),
                    job.cell
                        .map_or("a random trial".to_string(), |(x, y)| format!(
                            "cell [{x}, {y}]"
                        ))
                ));
            }
            let same = params.len() == job.params.len()
                && params
                    .iter()
                    .zip(&job.params)
                    .all(|((a, x), (b, y))| a == b && x.to_bits() == y.to_bits());
            if !same {
                return Err(format!(
                    "jobs[{k}].params: not the disturbance that seed {} draws for job {j}",
                    c.seed
                ));
            }
            for (which, o) in [("paper", &job.paper), ("exact", &job.exact)] {
                let at = format!("jobs[{k}].{which}");
                if o.steps > c.steps {
                    return Err(format!(
                        "{at}.steps: at most the {} steps of a walk, got {}",
                        c.steps, o.steps
                    ));
                }
                match &o.fall {
                    None if !(o.survived && o.steps == c.steps) => {
                        return Err(format!(
                            "{at}: no fall, but {} of {} steps and survived {}",
                            o.steps, c.steps, o.survived
                        ));
                    }
                    Some(_) if o.survived => {
                        return Err(format!("{at}: survived, but with a fall"));
                    }
                    // A fall made in code (not read) may be one no file has: empty details.
                    Some(f) => {
                        if let Err(e) = f.to_string().parse::<Fall>() {
                            return Err(format!("{at}.fall: {e}"));
                        }
                    }
                    _ => {}
                }
            }
        }
        if let Some(a) = &self.analysis {
            if !(c.analysis && i == 0) {
                return Err(
                    "analysis: only shard 0 of a stability study with its analysis has one".into(),
                );
            }
            if a.after_step >= c.steps || a.gains.len() > 2 {
                return Err(format!(
                    "analysis: after step {} of {} with {} gains",
                    a.after_step,
                    c.steps,
                    a.gains.len()
                ));
            }
            for (k, g) in a.gains.iter().enumerate() {
                let n2 = g.jacobian.len();
                if n2 > 2 * KICK_JOINTS
                    || g.jacobian.iter().any(|r| r.len() != n2)
                    || g.eigenvalues.len() != n2
                    || a.gains[..k].iter().any(|h| h.gain == g.gain)
                {
                    return Err(format!(
                        "analysis.gains[{k}]: not the analysis of one gain (a square Jacobian \
                         of at most {} rows, its eigenvalues, each gain once)",
                        2 * KICK_JOINTS
                    ));
                }
            }
        }
        Ok(())
    }
}
