//! The walk on the spatial plant ([`crate::plant::spatial`]): the sagittal robot's gait design
//! and PDAC controller, unchanged, drive the whole robot in 3-D through the same step loop as
//! the planar walks; each step ends at the swing foot's touchdown and the 3-D impact.

use pdac_codegen::dynamics::Options;
use pdac_codegen::model::Robot;

use crate::plant::spatial::{
    ContactReport, SpatialPlant, SpatialPlantError, SpatialSample, SpatialSettings,
};
use crate::plant::{FallReason, Sample};
use crate::robot::Walker;
use crate::separation::Views;
use crate::spatial_impact::{LegMap, SpatialImpact};
use crate::walk::{
    Command, Design, StepRecord, WalkError, WalkOptions, controller, design, step_loop,
};

/// What the spatial walk needs besides the sagittal robot ([`SpatialRobot::load`] reads it from
/// a file such as the reference robot's `spatial.toml`).
#[derive(Debug, Clone)]
pub struct SpatialRobot {
    /// The spatial tree, rooted at the stance contact.
    pub tree: Robot,
    /// How the sagittal coordinates and the lateral angle sit in its joints.
    pub views: Views,
    /// Which link is which after a step.
    pub legs: LegMap,
    /// How its model is derived.
    pub options: Options,
    /// The swing knee's clearance: its joint and its largest bend (rad).
    pub clearance: Option<(usize, f64)>,
}

/// The file's form (see the reference robot's `spatial.toml`).
#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SpatialFile {
    robot: RobotSection,
    views: ViewsSection,
    legs: LegsSection,
    #[serde(default)]
    servos: ServosSection,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotSection {
    urdf: String,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ViewsSection {
    sagittal: Vec<std::collections::BTreeMap<String, f64>>,
    sagittal_passive: String,
    lateral: String,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct LegsSection {
    rigid: Vec<(String, String)>,
    #[serde(default)]
    welded: Vec<(String, String)>,
    swing_link: String,
    swing_point: [f64; 3],
    #[serde(default)]
    guess: Vec<(String, String, f64)>,
    contact: Vec<String>,
    #[serde(default)]
    locked: Vec<String>,
}

#[derive(Debug, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct ServosSection {
    clearance: Option<Clearance>,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Clearance {
    joint: String,
    bend: f64,
}

/// Why a spatial robot's file cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpatialFileError {
    /// The file cannot be read.
    #[error("{path}: {why}")]
    Read {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
    /// The file is not a spatial robot's.
    #[error("{path}: {why}")]
    Invalid {
        /// The file.
        path: String,
        /// Why.
        why: String,
    },
}

impl SpatialRobot {
    /// Read a spatial robot's file: its URDF, views, leg map and servos; φᵣ is read off the
    /// model ([`crate::separation::lateral_view`]).
    pub fn load(path: &std::path::Path) -> Result<SpatialRobot, SpatialFileError> {
        let shown = path.display().to_string();
        let read = |why: String| SpatialFileError::Read {
            path: shown.clone(),
            why,
        };
        let invalid = |why: String| SpatialFileError::Invalid {
            path: shown.clone(),
            why,
        };
        let text = std::fs::read_to_string(path).map_err(|e| read(e.to_string()))?;
        let file: SpatialFile = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
        let urdf = path
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join(&file.robot.urdf);
        let tree = pdac_codegen::load_urdf(&urdf).map_err(|e| invalid(e.to_string()))?;
        let joints = tree.joint_names();
        let n = joints.len();
        let index = |name: &str| {
            joints
                .iter()
                .position(|j| j == name)
                .ok_or_else(|| invalid(format!("'{name}' is not a joint of {}", file.robot.urdf)))
        };
        let mut sagittal_map = vec![vec![0.0; file.views.sagittal.len()]; n];
        for (col, terms) in file.views.sagittal.iter().enumerate() {
            for (joint, k) in terms {
                if !k.is_finite() {
                    return Err(invalid(format!(
                        "the coefficient of '{joint}' is not finite"
                    )));
                }
                sagittal_map[index(joint)?][col] += k;
            }
        }
        let lateral_joint = index(&file.views.lateral)?;
        let options = Options {
            params: pdac_codegen::dynamics::ParamMode::Numeric,
            ..Options::default()
        };
        let mass: f64 = tree
            .bodies
            .iter()
            .flat_map(|b| &b.parts)
            .map(|p| p.inertial.mass)
            .sum();
        let mut model = pdac_codegen::dynamics::Dynamics::derive(&tree, &options).evaluator();
        let view = crate::separation::lateral_view(&mut model, n, lateral_joint, mass, 9.81)
            .map_err(|e| invalid(e.to_string()))?;
        let views = Views {
            sagittal_map,
            sagittal_passive: index(&file.views.sagittal_passive)?,
            lateral_joint,
            lateral_rest: view.rest,
        };
        let l = &file.legs;
        let legs = LegMap {
            rigid: l.rigid.clone(),
            welded: l.welded.clone(),
            swing_link: l.swing_link.clone(),
            swing_point: l.swing_point,
            guess: l
                .guess
                .iter()
                .map(|(a, b, k)| Ok((index(a)?, index(b)?, *k)))
                .collect::<Result<_, SpatialFileError>>()?,
            contact_joints: l
                .contact
                .iter()
                .map(|j| index(j))
                .collect::<Result<_, _>>()?,
            locked: l
                .locked
                .iter()
                .map(|j| index(j))
                .collect::<Result<_, _>>()?,
        };
        let clearance = match &file.servos.clearance {
            Some(c) if c.bend.is_finite() && c.bend.abs() <= 1.5 => {
                Some((index(&c.joint)?, c.bend))
            }
            Some(c) => {
                return Err(invalid(format!(
                    "the clearance bend {} is not in [-1.5, 1.5] rad",
                    c.bend
                )));
            }
            None => None,
        };
        Ok(SpatialRobot {
            tree,
            views,
            legs,
            options,
            clearance,
        })
    }
}

/// A finished (or fallen) spatial walk.
#[derive(Debug, Clone)]
pub struct SpatialWalk<const N: usize> {
    /// The command.
    pub command: Command,
    /// The sagittal gait design.
    pub design: Design,
    /// One record per completed step (the sagittal view).
    pub steps: Vec<StepRecord>,
    /// The stance contact's worst per step.
    pub contacts: Vec<ContactReport>,
    /// The impacts.
    pub impacts: Vec<SpatialImpact>,
    /// Why the walk ended early.
    pub fell: Option<FallReason>,
    /// The sagittal view of the trajectory.
    pub trace: Vec<Sample<N>>,
    /// The 3-D trajectory.
    pub spatial_trace: Vec<SpatialSample>,
}

/// Why a spatial walk cannot start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpatialWalkError {
    /// The sagittal design or controller.
    #[error(transparent)]
    Walk(#[from] WalkError),
    /// The plant.
    #[error(transparent)]
    Plant(#[from] SpatialPlantError),
}

/// Walk `robot`'s designed gait on the spatial plant of `spatial`, starting at the separatrix
/// of the first step, or on the designed gait at θ⁺ with `opts.start_on_gait`, with the
/// lateral joint at `roll` = (angle, rate) (rad, rad/s).
pub fn walk_spatial<R: Walker<N>, const N: usize>(
    robot: &R,
    spatial: &SpatialRobot,
    cmd: &Command,
    opts: &WalkOptions,
    settings: SpatialSettings,
    roll: (f64, f64),
    progress: impl FnMut(usize),
) -> Result<SpatialWalk<N>, SpatialWalkError> {
    let (robot, design) = design(robot, cmd, opts.design_gamma)?;
    let phase = robot.phase();
    let cmd = &Command {
        ramp_steps: if opts.start_on_gait {
            0
        } else {
            cmd.ramp_steps
        },
        ..*cmd
    };
    let (theta0, theta_dot0) = if opts.start_on_gait {
        let tp = design.theta_plus;
        let v = pdac_runtime::ReducedModel::f(&robot.planner(), tp, design.c_desired).ok_or_else(
            || WalkError::BadCommand(format!("the designed gait is not defined at theta+ = {tp}")),
        )?;
        (tp, v)
    } else {
        let t0 = opts.start_theta.unwrap_or_else(|| {
            pdac_runtime::sagittal::separatrix(&phase, design.theta_plus, design.theta_hat).0
        });
        (t0, opts.start_theta_dot)
    };
    let mut plant = SpatialPlant::new(
        robot.clone(),
        &spatial.tree,
        spatial.views.clone(),
        spatial.legs.clone(),
        &spatial.options,
        theta0,
        theta_dot0,
        roll,
    )?;
    plant.settings = SpatialSettings {
        clearance: settings.clearance.or(spatial.clearance),
        ..settings
    };
    let mut ctl = controller(&robot, cmd, &design, opts)?;
    use crate::plant::Plant;
    let mut trace = vec![plant.sample(1)];
    let first = ctl.on_contact(plant.measured_constant());
    let (records, fell) = step_loop(
        &mut plant,
        &mut ctl,
        first,
        cmd.steps,
        &mut trace,
        |_, _, _, _| Ok(()),
        progress,
    );
    Ok(SpatialWalk {
        command: *cmd,
        design,
        steps: records.into_iter().map(|(r, ())| r).collect(),
        contacts: plant.contacts.clone(),
        impacts: plant.impacts.clone(),
        fell,
        trace,
        spatial_trace: std::mem::take(&mut plant.trace),
    })
}
