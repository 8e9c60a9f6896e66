//! The walk on the spatial plant ([`crate::plant::spatial`]): the sagittal robot's gait design
//! and PDAC controller drive the whole robot in 3-D through the same step loop as the planar
//! walks; each step ends at the swing foot's touchdown and the 3-D impact. With a lateral robot
//! (the CIPM of the spatial one), the lateral controller acts through the foot placement
//! (`placement_rule`, Eq. 77 on the swing hip roll), and the sagittal controller learns the
//! impact gain the 3-D contacts show ([`SpatialSettings::adapt_gain`]). What it walks, and why
//! not further: `docs/SEPARATION.md`.

use pdac_codegen::dynamics::Options;
use pdac_codegen::model::Robot;

use pdac_runtime::coupling::{CouplingOptions, PreContact, foot_width_adjustment};
use pdac_runtime::lateral::{Step as LateralStep, contact_angles, phase_time};
use pdac_runtime::{LateralWalker, ReducedModel, sagittal};

use crate::plant::lateral::lateral_planners;
use crate::plant::spatial::{
    ContactReport, LateralNow, Placement, SpatialPlant, SpatialPlantError, SpatialSample,
    SpatialSettings,
};
use crate::plant::{FallReason, Sample};
use crate::robot::Walker;
use crate::separation::Views;
use crate::spatial_impact::{LegMap, SpatialImpact};
use crate::walk::{
    Command, Design, StepRecord, WalkError, WalkOptions, controller, design, step_loop,
};
use crate::walk3d::{Walk3dOptions, lateral_design, lateral_options};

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
    /// The swing foot's height as a task: its joint and the profile's lift (m).
    pub swing_height: Option<(usize, f64)>,
    /// The joints that follow the task joint ([`SpatialSettings::companions`]).
    pub companions: [Option<(usize, f64)>; 2],
    /// The targets' constant offsets b, one per joint (rad): q* = A s + b.
    pub offsets: Vec<f64>,
    /// The lateral pendulum (CIPM) of the whole robot, read off its model.
    pub cipm: crate::separation::LateralView,
    /// Its total mass (kg).
    pub mass: f64,
    /// The lateral placement's joints (swing, stance), if the file names them.
    pub placement: Option<(usize, usize)>,
    /// The stance leg's line ([`SpatialPlant::line`]).
    pub line: Vec<(usize, f64)>,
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
    swing_height: Option<SwingHeight>,
    #[serde(default)]
    offsets: std::collections::BTreeMap<String, f64>,
    placement: Option<PlacementJoints>,
    #[serde(default)]
    balance: std::collections::BTreeMap<String, f64>,
    #[serde(default)]
    line: std::collections::BTreeMap<String, f64>,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct PlacementJoints {
    swing: String,
    stance: String,
}

#[derive(Debug, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct SwingHeight {
    joint: String,
    lift: f64,
    #[serde(default)]
    companions: std::collections::BTreeMap<String, f64>,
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
        Self::load_with(path, |urdf| {
            pdac_codegen::load_urdf(urdf).map_err(|e| e.to_string())
        })
    }

    /// [`SpatialRobot::load`] with the tree made from the file's URDF path by `tree` (e.g. a
    /// variant of the URDF, edited in memory).
    pub fn load_with(
        path: &std::path::Path,
        tree: impl FnOnce(&std::path::Path) -> Result<Robot, String>,
    ) -> Result<SpatialRobot, SpatialFileError> {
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
        let tree = tree(&urdf).map_err(invalid)?;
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
        let mut arena = pdac_codegen::sym::Arena::new();
        let mut model =
            pdac_codegen::dynamics::Dynamics::derive(&mut arena, &tree, &options).evaluator(&arena);

        let mut views = Views {
            sagittal_map,
            sagittal_passive: index(&file.views.sagittal_passive)?,
            lateral_joint,
            lateral_rest: 0.0,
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
        let swing_height = match &file.servos.swing_height {
            Some(h) if h.lift.is_finite() && h.lift > 0.0 && h.lift < 0.5 => {
                Some((index(&h.joint)?, h.lift))
            }
            Some(h) => {
                return Err(invalid(format!(
                    "the swing foot's lift {} is not in (0, 0.5) m",
                    h.lift
                )));
            }
            None => None,
        };
        let mut companions = [None; 2];
        if let Some(h) = &file.servos.swing_height {
            if h.companions.len() > 2 {
                return Err(invalid("at most two companions of the swing height".into()));
            }
            for (slot, (j, c)) in companions.iter_mut().zip(&h.companions) {
                if !(c.is_finite() && c.abs() <= 2.0) {
                    return Err(invalid(format!(
                        "the companion factor {c} is not in [-2, 2]"
                    )));
                }
                *slot = Some((index(j)?, *c));
            }
        }
        let mut offsets = vec![0.0; n];
        for (joint, b) in &file.servos.offsets {
            if !(b.is_finite() && b.abs() <= 1.5) {
                return Err(invalid(format!(
                    "the offset {b} of '{joint}' is not in [-1.5, 1.5] rad"
                )));
            }
            offsets[index(joint)?] = *b;
        }
        // The balance: the named joints turned together by kⱼ δ so that, at s = 0, the offset
        // robot's centre of mass is where the plain one has it (the passive pitch joint's
        // gravity term, −m g x_c, equal), by the secant method.
        if !file.servos.balance.is_empty() {
            let turned = file
                .servos
                .balance
                .iter()
                .map(|(j, k)| Ok((index(j)?, *k)))
                .collect::<Result<Vec<_>, SpatialFileError>>()?;
            let p = index(&file.views.sagittal_passive)?;
            let zero = vec![0.0; n];
            let mut g_at = |d: f64, with_offsets: bool| -> Result<f64, SpatialFileError> {
                let mut q = if with_offsets {
                    offsets.clone()
                } else {
                    zero.clone()
                };
                for &(j, k) in &turned {
                    q[j] += k * d;
                }
                model
                    .eval(&q, &zero)
                    .map(|s| s.gravity[p])
                    .map_err(|e| invalid(e.to_string()))
            };
            let goal = g_at(0.0, false)?;
            let (mut a, mut b) = (0.0, 0.01);
            let (mut fa, mut fb) = (g_at(a, true)? - goal, g_at(b, true)? - goal);
            for _ in 0..50 {
                if fb.abs() < 1e-12 || (fb - fa).abs() < 1e-300 {
                    break;
                }
                let c = b - fb * (b - a) / (fb - fa);
                (a, fa) = (b, fb);
                b = c;
                fb = g_at(b, true)? - goal;
            }
            if !(fb.abs() < 1e-9 && b.abs() < 0.5) {
                return Err(invalid(
                    "no turn of the balance joints below 0.5 rad balances the offsets".into(),
                ));
            }
            for &(j, k) in &turned {
                offsets[j] += k * b;
            }
        }
        // The lateral pendulum of the robot in its offset pose.
        let view =
            crate::separation::lateral_view_at(&mut model, &offsets, lateral_joint, mass, 9.81)
                .map_err(|e| invalid(e.to_string()))?;
        views.lateral_rest = view.rest;
        let placement = match &file.servos.placement {
            Some(p) => Some((index(&p.swing)?, index(&p.stance)?)),
            None => None,
        };
        let line = file
            .servos
            .line
            .iter()
            .map(|(j, c)| {
                if c.is_finite() && c.abs() <= 2.0 {
                    Ok((index(j)?, *c))
                } else {
                    Err(invalid(format!(
                        "the line factor {c} of '{j}' is not in [-2, 2]"
                    )))
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(SpatialRobot {
            line,
            placement,
            cipm: view,
            mass,
            tree,
            views,
            legs,
            options,
            clearance,
            swing_height,
            companions,
            offsets,
        })
    }
}

impl SpatialRobot {
    /// The 3-D walk's lateral options for this robot: the feet as far apart as its CIPM puts
    /// them, 2 l₀ sin φᵣ (the unopened legs), the rest the defaults.
    pub fn lateral_options(&self) -> Walk3dOptions {
        Walk3dOptions {
            foot_width: 2.0 * self.cipm.l0 * self.cipm.rest.sin(),
            ..Walk3dOptions::default()
        }
    }
}

/// The CIPM of a lateral robot as its parameters: the `(name, value)` settings that give a
/// lateral robot in the CIPM form (`pdac_runtime::LateralWalker`) the mass, the inertia about
/// the lateral axis and the nominal length `l0` of `cipm` (e.g. [`SpatialRobot::cipm`] with
/// [`SpatialRobot::mass`]), named as the compiler names a URDF's numbers (`m_LINK`,
/// `Ixx_LINK`, …) from the lateral robot's own tree `lateral`: its one link with mass (the
/// pendulum's body, whose centre of mass is the whole robot's) and the inertia about the axis
/// of its first joint (the angle φ). A tree of another form (no or several massive links, a
/// turned inertial frame or joint, an axis off the link's axes) is refused with why.
pub fn cipm_settings(
    lateral: &Robot,
    cipm: &crate::separation::LateralView,
    mass: f64,
) -> Result<Vec<(String, f64)>, String> {
    let massive: Vec<_> = lateral
        .bodies
        .iter()
        .flat_map(|b| &b.parts)
        .filter(|p| p.inertial.mass > 0.0)
        .collect();
    let [body] = massive.as_slice() else {
        return Err(format!(
            "the lateral robot '{}' has {} links with mass; its CIPM form has one (the whole \
             robot's body)",
            lateral.name,
            massive.len()
        ));
    };
    let turned = |r: [f64; 3]| r.iter().any(|a| *a != 0.0);
    let joint = lateral
        .joints()
        .next()
        .ok_or_else(|| format!("the lateral robot '{}' has no joint", lateral.name))?;
    let straight = !turned(body.inertial.origin.rpy)
        && !body.chain.iter().any(|c| turned(c.pose.rpy))
        && lateral
            .joints()
            .all(|j| !turned(j.origin.rpy) && !j.parent_chain.iter().any(|c| turned(c.pose.rpy)));
    let axis = joint
        .axis
        .iter()
        .position(|a| (a.abs() - 1.0).abs() < 1e-12)
        .filter(|_| straight)
        .ok_or_else(|| {
            format!(
                "the lateral robot '{}': the axis of '{}' is not one of its body's inertial \
                 axes; its CIPM's inertia cannot be set as one parameter",
                lateral.name, joint.name
            )
        })?;
    let link = &body.link;
    Ok(vec![
        (format!("m_{link}"), mass),
        (
            format!("{}_{link}", ["Ixx", "Iyy", "Izz"][axis]),
            cipm.inertia,
        ),
        (
            pdac_codegen::walker::LATERAL_PARAMETERS[5].to_string(),
            cipm.l0,
        ),
    ])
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
    /// The landing foot's lateral displacement δw the placement chose, one per step (m).
    pub openings: Vec<f64>,
    /// The placement's decisions, one per step (NaN where it found none).
    pub placements: Vec<PlacementRecord>,
    /// The θ⁻ each step was planned to end at (rad).
    pub planned_theta_minus: Vec<f64>,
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

/// The lateral plane's controller on the spatial plant: a lateral robot (the CIPM, its
/// parameters those of the spatial robot's [`SpatialRobot::cipm`]) and the 3-D walk's lateral
/// options (foot width, gain, coupling).
#[derive(Debug, Clone, Copy)]
pub struct SpatialLateral<'a, L> {
    /// The lateral robot.
    pub robot: &'a L,
    /// Its options.
    pub options: &'a Walk3dOptions,
}

/// One decision of the spatial walk's lateral placement (`placement_rule`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacementRecord {
    /// The opening ε of Eq. (77) (rad).
    pub eps: f64,
    /// The step's remaining time predicted at the decision (s).
    pub remaining: f64,
    /// The next step's period the lateral plane is aimed at (s).
    pub next_period: f64,
    /// The lateral angle predicted at the contact (rad).
    pub phi1: f64,
    /// The interval to the next contact predicted with ε, Eq. (76)'s left side (s).
    pub period: f64,
    /// The rest angle of the phase B after the contact, predicted (rad, in the new foot's
    /// frame: negative).
    pub phi3: f64,
    /// The time of that phase B, predicted (s).
    pub t_b: f64,
    /// φ̇₂ after the contact, predicted (rad/s).
    pub phi2_dot: f64,
    /// The factor on the predicted φ̇₁ learnt from the last contact's rest angle.
    pub energy_factor: f64,
}

/// The lateral foot placement of the spatial walk (Sec. 3.2.4, Fig. 9, on the 3-D joints),
/// chosen late in the step (at [`Placement::at`]) for the contact that ends it:
///
/// - the step's remaining time t_r from the sagittal model, ∫_θ^θ⁻ dθ/F(θ) at the measured
///   constant (Eq. 49); the interval after the contact is aimed at the next step's period T_s
///   as the sagittal controller will plan it (`next_period` of the step's θ⁻);
/// - the lateral pendulum's phase A at its measured constant C_A = ½(Mφ̇)² − D(φ) (the leg at
///   l₀: the 3-D robot does not realise the CIPM's Δl, a fraction of a millimetre) gives the
///   angle φ₁ it reaches in t_r (through its rest angle first if it still rises) where the
///   swing foot's height is a task that lands it at θ⁻ (`by_height`), or else the pendulum's
///   contact angle for the unopened feet, where the legs' geometry puts the foot down; and φ̇₁
///   there, times the factor k the last contact's observed rest angle implies;
/// - Eq. (77) at that predicted contact gives the opening ε for which phase B and the next
///   phase A last T_s, and the landing foot's lateral displacement δw against the unopened leg
///   ([`pdac_runtime::coupling::open_swing_leg`]).
///
/// Each decision's ε is logged (NaN where none was found and the leg stays unopened).
fn placement_rule<R, L, const N: usize>(
    planner: R,
    lateral: L,
    copts: CouplingOptions,
    exact: bool,
    next_period: impl Fn(f64) -> Option<f64> + 'static,
    by_height: bool,
    eps_log: std::rc::Rc<std::cell::RefCell<Vec<PlacementRecord>>>,
) -> impl FnMut(LateralNow) -> Option<f64>
where
    R: ReducedModel<N> + 'static,
    L: LateralWalker + 'static,
{
    // The lateral energy the contacts actually leave, against the pendulum's prediction: the
    // factor k on φ̇₁ for which the predicted φ̇₂ is the one the observed rest angle implies.
    let mut k_lat = 1.0f64;
    let mut predicted: Option<f64> = None;
    move |now: LateralNow| {
        let make = |s: &LateralStep| lateral_planners(&lateral, s);
        if let Some(pred) = predicted.take() {
            let flat = LateralStep {
                dl: 0.0,
                ..lateral.step()
            };
            let (_, b) = make(&flat);
            let (phi2, phi3) = (-now.start.0, -now.lowest);
            let lift = b.d(phi2) - b.d(phi3);
            if now.phi_dot > 0.0 && phi2 < phi3 && phi3 < 0.0 && lift > 0.0 {
                let effective = (2.0 * lift).sqrt() / b.m(phi2);
                let k = k_lat * effective / pred;
                if k.is_finite() && k > 0.5 && k < 2.0 {
                    k_lat = k;
                }
            }
        }
        let choice = (|| {
            let c_now = planner.pdac_constant(now.theta, now.theta_dot);
            let t_rest = sagittal::period(&planner, c_now, now.theta, now.theta_minus).ok()?;
            let t_s = next_period(now.theta_minus)?;
            let flat = LateralStep {
                dl: 0.0,
                ..lateral.step()
            };
            let (a, _) = make(&flat);
            let c_a = a.pdac_constant(now.phi, now.phi_dot);
            let phi1 = if by_height {
                // Still rising toward the stance foot: the time up to the rest angle and back.
                let (from, t_back) = if now.phi_dot >= 0.0 {
                    (now.phi, 0.0)
                } else {
                    if a.d(1e-9) + c_a >= 0.0 {
                        return None;
                    }
                    let rest =
                        pdac_runtime::roots::brent(|x| Some(a.d(x) + c_a), 1e-9, now.phi, 1e-14)
                            .ok()?;
                    (rest, phase_time(&a, c_a, rest, now.phi).ok()?)
                };
                let t_fall = t_rest - t_back;
                if t_fall.is_nan() || t_fall <= 0.0 {
                    return None;
                }
                pdac_runtime::roots::brent(
                    |x| phase_time(&a, c_a, from, x).ok().map(|t| t - t_fall),
                    from + 1e-9,
                    0.6,
                    1e-12,
                )
                .ok()?
            } else {
                // The swing foot lands where the legs' geometry puts it down: the pendulum's
                // contact angle for the unopened feet.
                contact_angles(copts.l0, 0.0, copts.width)?.0.max(now.phi)
            };
            let pre = PreContact {
                phi1,
                phi1_dot: k_lat * a.f(phi1, c_a)?,
                l_a: copts.l0,
                a1: 0.0,
            };
            let adj = foot_width_adjustment(&make, &pre, t_s, &copts, exact).ok();
            Some((adj, t_rest, t_s, phi1))
        })();
        let (adj, t_rest, t_s, phi1) = choice.unwrap_or((None, f64::NAN, f64::NAN, f64::NAN));
        predicted = adj.map(|a| a.phase_b.phi2_dot);
        eps_log.borrow_mut().push(PlacementRecord {
            eps: adj.map_or(f64::NAN, |a| a.eps),
            remaining: t_rest,
            next_period: t_s,
            phi1,
            period: adj.map_or(f64::NAN, |a| a.period),
            phi3: adj.map_or(f64::NAN, |a| a.phase_b.step.phi3),
            t_b: adj.map_or(f64::NAN, |a| a.phase_b.t_b),
            phi2_dot: adj.map_or(f64::NAN, |a| a.phase_b.phi2_dot),
            energy_factor: k_lat,
        });
        adj.map(|a| a.phase_b.opening.width - copts.width)
    }
}

/// Walk `robot`'s designed gait on the spatial plant of `spatial`, starting at the separatrix
/// of the first step, or on the designed gait at θ⁺ with `opts.start_on_gait`, with the
/// lateral joint at `roll` = (angle, rate) (rad, rad/s).
///
/// With `lateral`, the lateral plane is controlled (`placement_rule`) and, without a given
/// `roll`, the walk starts at rest at the release angle of the lateral design
/// ([`crate::walk3d::lateral_design`]); without it the lateral plane rocks freely with the legs
/// unopened.
#[allow(clippy::too_many_arguments)]
pub fn walk_spatial<R, L, const N: usize>(
    robot: &R,
    spatial: &SpatialRobot,
    lateral: Option<SpatialLateral<'_, L>>,
    cmd: &Command,
    opts: &WalkOptions,
    settings: SpatialSettings,
    roll: Option<(f64, f64)>,
    progress: impl FnMut(usize),
) -> Result<SpatialWalk<N>, SpatialWalkError>
where
    R: Walker<N> + 'static,
    R::Planner: 'static,
    L: LateralWalker + 'static,
{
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
    let planner = robot.planner();
    let eps_log = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let mut plant = SpatialPlant::new(
        robot.clone(),
        &spatial.tree,
        spatial.views.clone(),
        spatial.legs.clone(),
        &spatial.offsets,
        &spatial.options,
        theta0,
        theta_dot0,
        roll.unwrap_or((0.0, 0.0)),
    )?;
    plant.settings = SpatialSettings {
        clearance: settings.clearance.or(spatial.clearance),
        swing_height: settings.swing_height.or(spatial.swing_height),
        companions: if settings.swing_height.is_some() {
            settings.companions
        } else {
            spatial.companions
        },
        ..settings
    };
    plant.line = spatial.line.clone();
    use crate::plant::Plant;
    let mut ctl = controller(&robot, cmd, &design, opts)?;
    let first = ctl.on_contact(plant.measured_constant());
    let shadow = std::rc::Rc::new(std::cell::RefCell::new(ctl.clone()));
    let achieved = std::rc::Rc::new(std::cell::Cell::new(1.0));
    let aimed = std::rc::Rc::new(std::cell::Cell::new(
        first.map_or(design.c_desired, |p| p.c_target),
    ));
    if let Some(lat) = lateral {
        let lo = lat.options;
        // The first step as the controller will plan it, from the plant's constant.
        let c0 = plant.measured_constant();
        let first_period = controller(&robot, cmd, &design, opts)?
            .on_contact(c0)
            .and_then(|p| sagittal::period(&planner, c0, theta0, p.theta_minus).ok())
            .unwrap_or(cmd.period);
        let ld = lateral_design(lat.robot, cmd.period, first_period, lo)?;
        if roll.is_none() {
            plant.set_lateral(ld.start.phi0 - spatial.views.lateral_rest, 0.0);
        }
        let copts = CouplingOptions {
            lateral: lateral_options(lat.robot, lo.lateral_gain, lo.foot_width),
            l0: lat.robot.nominal_length(),
            width: lo.foot_width,
            phi0_d: ld.phi0_d,
            exact_dl: lo.exact_dl,
            eps_max: lo.eps_max,
        };
        // The next step as the controller will plan it: a copy kept in step with it (the same
        // constants at the same contacts) plans from the constant the contact is aimed at.
        // The contact's constant is predicted as the aimed one times what the last contact
        // achieved of its aim (the 3-D impact is not the planar model's).
        let (shadow, aimed, achieved) = (shadow.clone(), aimed.clone(), achieved.clone());
        let next_planner = robot.planner();
        let next_period = move |theta_minus: f64| -> Option<f64> {
            let c = aimed.get() * achieved.get();
            let plan = shadow.borrow().clone().on_contact(c)?;
            sagittal::period(&next_planner, c, -theta_minus, plan.theta_minus).ok()
        };
        if let (Some((swing, stance)), true) = (spatial.placement, lo.coupling) {
            plant.placement = Some(Placement {
                swing,
                stance,
                at: 0.7,
                choose: Box::new(placement_rule(
                    robot.planner(),
                    lat.robot.clone(),
                    copts,
                    lo.exact_coupling,
                    next_period,
                    spatial.swing_height.is_some(),
                    eps_log.clone(),
                )),
            });
        }
    }
    let mut trace = vec![plant.sample(1)];
    let (records, fell) = step_loop(
        &mut plant,
        &mut ctl,
        first,
        cmd.steps,
        &mut trace,
        |contact, ctl| {
            let planner = ctl.robot().planner();
            // The impact gain the contact showed: the k for which the model's prediction,
            // θ̇⁺ = k H(θ⁻) F(θ⁻, C⁻), lands on the measured constant after it.
            if settings.adapt_gain {
                let (tp, h) = ctl.options().gain.at(ctl.robot(), contact.theta_minus);
                let before = planner.f(contact.theta_minus, contact.c_before);
                let after = planner.f(tp, contact.c_after);
                if let (Some(v), Some(w)) = (before, after) {
                    ctl.set_gain_scale(w / (h * v));
                }
            }
            shadow.borrow_mut().on_contact(contact.c_after);
            ctl.on_contact(contact.c_after)
        },
        |_, contact, _, next| {
            let ratio = contact.c_after / aimed.get();
            if ratio.is_finite() && ratio > 0.0 {
                achieved.set(ratio.clamp(0.25, 4.0));
            }
            if let Some(p) = next {
                aimed.set(p.c_target);
            }
            Ok(())
        },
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
        openings: plant.openings.clone(),
        planned_theta_minus: plant.planned.clone(),
        placements: eps_log.borrow().clone(),
    })
}
