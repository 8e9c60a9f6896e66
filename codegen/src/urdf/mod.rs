//! The URDF front end: takes the text of a URDF robot description and yields a validated
//! [`Robot`] tree, or refuses it with a [`UrdfError`] naming the offending link or joint.
//!
//! Reading is in stages. [`prescan`] reads the raw XML first: strict about what the dynamics
//! reads (a number that is not a number, an `xyz`/`rpy` that is not three numbers, a
//! revolute or prismatic joint without `<limit>`, which urdf-rs would silently read as 0, 0, a
//! `quat_xyzw` before URDF 1.1, an unknown joint type, unclosed or mismatched elements, nesting
//! deeper than 100), and tolerant about everything else: malformed `<visual>` and
//! `<collision>` content, materials, namespaces, a second `<axis>`, attributes URDF does not
//! have and unknown elements are left out with a warning in [`Robot::warnings`] naming the
//! element and its line (urdfdom's reading: the first of each element). urdf-rs then reads a
//! document rebuilt from the kept tags only. The [`InertiaPolicy`] of [`UrdfOptions`] decides
//! what happens to inertia tensors no rigid body has ([`inertia`]: refused, kept or balanced).
//! After parsing this module refuses unsupported joint types, dangling or duplicate names,
//! anything but a single tree, non-finite numbers, negative masses and mimic tags that cannot
//! be resolved (naming an unknown or fixed joint, or in a cycle), collecting every problem it
//! finds rather than stopping at the first; limits that mean nothing (lower above upper,
//! negative effort or velocity) are warnings, refused only where the spec's range check uses
//! them. The fold refuses chains of more than [`MAX_FIXED_CHAIN`] fixed joints.
//! [`check_for_dynamics`] is the further check of the commands that derive M(q): at most
//! [`MAX_DOF`] degrees of freedom, and no joint that moves no mass. A file that only xacro can
//! read is refused first, at its first xacro construct.
//!
//! Mimic joints (`<mimic joint="leader" multiplier="k" offset="c"/>` on a revolute, continuous or
//! prismatic joint) are bodies of the tree like other DOF joints; their couplings
//! q = k·q_leader + c, chains resolved to an independent leader, are listed in
//! [`Robot::mimics`] for the dynamics stage to apply or not. A `<mimic>` on a fixed joint means
//! nothing: it is ignored, with a note in [`Robot::warnings`].
//!
//! Revolute, continuous and prismatic joints are degrees of freedom; a fixed joint merges its
//! child link into the parent's [`Body`] as a further [`LinkPart`]. Bodies come in depth-first
//! order from the root link, children in the order their joints appear in the file, a fixed
//! child's subtree being visited in place (so q follows the file's depth-first joint order).
//! Pinocchio (through urdfdom) instead orders a link's children by joint name; the two orders
//! agree on serial chains, such as all of the golden models.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use crate::model::{Body, Inertial, Joint, JointKind, LinkPart, NamedPose, Pose, Robot};

pub mod inertia;
mod locate;
pub mod prescan;
mod xml_tags;

use inertia::Defect;
pub use inertia::{InertiaPolicy, UrdfOptions};

/// What a refusal of an inertia tensor says about loading it anyway.
const INERTIA_HINT: &str = "; to load it anyway, choose the inertia policy as-given (evaluated \
                            as Pinocchio does) or balance (repaired as MuJoCo's balanceinertia)";

/// Why a URDF was refused. Every message names the offending link or joint.
#[derive(Debug, thiserror::Error)]
pub enum UrdfError {
    /// The file could not be read.
    #[error("cannot read URDF file '{}': {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        error: std::io::Error,
    },
    /// A problem with a URDF file; every line of the message is prefixed with the path.
    #[error("{}", prefix_lines(path, error))]
    InFile {
        /// The file.
        path: PathBuf,
        /// The problem (possibly [`UrdfError::Many`]).
        error: Box<UrdfError>,
    },
    /// The document is not well-formed XML or not a URDF robot (message from urdf-rs or the
    /// pre-scan).
    #[error("malformed URDF: {0}")]
    Xml(String),
    /// A file that only xacro can read (`${…}`, `$(find …)`, `<xacro:…>`).
    #[error("this is a xacro file: run xacro first (line {line}, column {column}: {snippet})")]
    Xacro {
        /// The line of the first xacro construct (1-based).
        line: usize,
        /// Its column (1-based, in characters).
        column: usize,
        /// The construct and a little after it.
        snippet: String,
    },
    /// An `xyz` or `rpy` attribute that is not exactly three numbers.
    #[error("{owner}: {element} {attr}=\"{value}\" is not three numbers separated by spaces")]
    BadNumbers {
        /// The link or joint, e.g. `joint 'knee'`.
        owner: String,
        /// The element path inside it, e.g. `inertial/origin`.
        element: String,
        /// The attribute, `xyz` or `rpy`.
        attr: String,
        /// The attribute's text.
        value: String,
    },
    /// A numeric attribute (a mass, an inertia entry, a limit, …) that is not a number.
    #[error("{owner}: {element} {attr}=\"{value}\" is not a number")]
    NotANumber {
        /// The link or joint, e.g. `link 'shin'`.
        owner: String,
        /// The element path inside it, e.g. `inertial/mass`.
        element: String,
        /// The attribute.
        attr: String,
        /// The attribute's text.
        value: String,
    },
    /// A `quat_xyzw` orientation in a document older than URDF 1.1, where it is ignored.
    #[error(
        "{owner}: {element} has quat_xyzw, which URDF before 1.1 ignores; declare \
         <robot version=\"1.1\"> or give the orientation as rpy"
    )]
    IgnoredQuaternion {
        /// The link or joint, e.g. `joint 'knee'`.
        owner: String,
        /// The element path inside it, e.g. `origin`.
        element: String,
    },
    /// A revolute or prismatic joint without a `<limit>` element.
    #[error(
        "joint '{joint}' is {kind} but has no <limit lower upper>: revolute and prismatic joints \
         need limits (use a continuous joint for unlimited rotation)"
    )]
    MissingLimit {
        /// The joint.
        joint: String,
        /// `revolute` or `prismatic`.
        kind: String,
    },
    /// The URDF defines no links.
    #[error("the URDF defines no links")]
    NoLinks,
    /// Two links share a name.
    #[error("link '{0}' is defined more than once")]
    DuplicateLink(String),
    /// Two joints share a name.
    #[error("joint '{0}' is defined more than once")]
    DuplicateJoint(String),
    /// A floating or planar joint.
    #[error("joint '{joint}' is {kind}: floating and planar joints are not supported yet")]
    FloatingOrPlanar {
        /// The joint.
        joint: String,
        /// `floating` or `planar`.
        kind: String,
    },
    /// Any other joint type that is not revolute, continuous, prismatic or fixed.
    #[error(
        "joint '{joint}' is {kind}: {kind} joints are not supported (only revolute, continuous, \
         prismatic and fixed)"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// The URDF joint type.
        kind: String,
    },
    /// A mimic joint whose leader is not a joint of the URDF.
    #[error(
        "joint '{joint}' mimics '{leader}', which is not a joint of the URDF (with independent \
         mimic joints, the tag is ignored)"
    )]
    MimicOfUnknownJoint {
        /// The mimicking joint.
        joint: String,
        /// The joint it names.
        leader: String,
    },
    /// A mimic joint whose leader is a fixed joint, which has no coordinate to follow.
    #[error(
        "joint '{joint}' mimics '{leader}', which is a fixed joint: a mimic joint must follow a \
         revolute, continuous or prismatic joint"
    )]
    MimicOfFixedJoint {
        /// The mimicking joint.
        joint: String,
        /// The fixed joint it names.
        leader: String,
    },
    /// Mimic joints that follow each other in a cycle, so that none of them is independent.
    #[error(
        "joints {} mimic each other in a cycle ({}): one of them must be independent",
        quoted(joints),
        mimic_cycle(joints)
    )]
    MimicCycle {
        /// The joints of the cycle, each mimicking the next and the last the first.
        joints: Vec<String>,
    },
    /// A mimic with a non-finite multiplier or offset.
    #[error(
        "joint '{joint}' mimics '{leader}' with multiplier {multiplier} and offset {offset}: \
         both must be finite"
    )]
    MimicNotFinite {
        /// The mimicking joint.
        joint: String,
        /// The joint it mimics.
        leader: String,
        /// The multiplier.
        multiplier: f64,
        /// The offset.
        offset: f64,
    },
    /// A joint names a parent or child link that is not defined.
    #[error("joint '{joint}' has {role} link '{link}', which is not defined")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A joint whose parent and child are the same link.
    #[error("joint '{joint}' has link '{link}' as both parent and child")]
    SelfJoint {
        /// The joint.
        joint: String,
        /// The link.
        link: String,
    },
    /// A link that is the child of several joints (a kinematic loop).
    #[error(
        "link '{link}' is the child of several joints ({}): kinematic loops are not supported",
        quoted(joints)
    )]
    SeveralParents {
        /// The link.
        link: String,
        /// The joints having it as child, in file order.
        joints: Vec<String>,
    },
    /// Several links are not the child of any joint.
    #[error("several root links ({}): a URDF must be a single tree", quoted(.0))]
    SeveralRoots(Vec<String>),
    /// A closed chain of joints, cut off from the root.
    #[error(
        "joints {} form a closed loop through links {}: kinematic loops are not supported",
        quoted(joints),
        quoted(links)
    )]
    Loop {
        /// The joints of the loop, parent to child.
        joints: Vec<String>,
        /// The links of the loop, each the child of the joint before it.
        links: Vec<String>,
    },
    /// A negative or non-finite mass.
    #[error("link '{link}' has mass {mass}: a mass must be finite and non-negative")]
    BadMass {
        /// The link.
        link: String,
        /// The mass given.
        mass: f64,
    },
    /// An inertia tensor with a non-finite entry.
    #[error(
        "link '{link}' has a non-finite inertia entry (ixx, ixy, ixz, iyy, iyz, izz = {})",
        list(inertia)
    )]
    NonFiniteInertia {
        /// The link.
        link: String,
        /// ixx, ixy, ixz, iyy, iyz, izz as given.
        inertia: [f64; 6],
    },
    /// An inertia tensor that is not positive semi-definite.
    #[error(
        "link '{link}' has an inertia tensor that is not positive semi-definite (principal \
         moments {}){INERTIA_HINT}",
        list(moments)
    )]
    NotPositiveSemiDefinite {
        /// The link.
        link: String,
        /// The eigenvalues of the tensor, ascending.
        moments: [f64; 3],
    },
    /// Principal moments of inertia that break the triangle inequality.
    #[error(
        "link '{link}' has principal moments of inertia {} that break the triangle inequality \
         (no moment may exceed the sum of the other two){INERTIA_HINT}",
        list(moments)
    )]
    TriangleInequality {
        /// The link.
        link: String,
        /// The eigenvalues of the tensor, ascending.
        moments: [f64; 3],
    },
    /// An origin with a non-finite `xyz` or `rpy` value.
    #[error(
        "{owner} has a non-finite origin (xyz {}, rpy {})",
        list(xyz),
        list(rpy)
    )]
    NonFiniteOrigin {
        /// Whose origin, e.g. `joint 'knee'` or `link 'shin' inertial`.
        owner: String,
        /// The translation given.
        xyz: [f64; 3],
        /// The orientation given.
        rpy: [f64; 3],
    },
    /// A zero-length or non-finite joint axis.
    #[error(
        "joint '{joint}' has axis ({}): an axis must be finite and non-zero",
        list(axis)
    )]
    BadAxis {
        /// The joint.
        joint: String,
        /// The axis given.
        axis: [f64; 3],
    },
    /// Non-finite limits on a revolute or prismatic joint.
    #[error(
        "joint '{joint}' has non-finite limits (lower {lower}, upper {upper}): revolute and \
         prismatic joints need finite limits (use a continuous joint for unlimited rotation)"
    )]
    NonFiniteLimits {
        /// The joint.
        joint: String,
        /// The lower limit given.
        lower: f64,
        /// The upper limit given.
        upper: f64,
    },
    /// A lower limit above the upper limit.
    #[error("joint '{joint}' has lower limit {lower} above its upper limit {upper}")]
    InvertedLimits {
        /// The joint.
        joint: String,
        /// The lower limit given.
        lower: f64,
        /// The upper limit given.
        upper: f64,
    },
    /// A degree-of-freedom joint that moves no mass (a missing `<inertial>` reads as mass 0):
    /// its column of M(q) is zero, M is singular.
    #[error(
        "joint '{joint}' moves link{} {} with no mass{} (a missing <inertial>?): M(q) would be \
         singular",
        if links.len() > 1 { "s" } else { "" },
        quoted(links),
        if *prismatic { "" } else { " and no inertia" }
    )]
    MovesNoMass {
        /// The joint.
        joint: String,
        /// The links it moves (its child body and everything below it).
        links: Vec<String>,
        /// Whether the joint is prismatic (then inertia alone does not help).
        prismatic: bool,
    },
    /// More degrees of freedom than the symbolic derivation handles in reasonable time.
    #[error(
        "the robot '{robot}' has {dof} degrees of freedom; pdac derives symbolic dynamics for at \
         most {max}"
    )]
    TooManyDof {
        /// The robot's name.
        robot: String,
        /// Its degrees of freedom.
        dof: usize,
        /// [`MAX_DOF`].
        max: usize,
    },
    /// A link at the end of a very long chain of fixed joints (each merged link keeps its
    /// chain, so such chains cost quadratic time and memory).
    #[error(
        "link '{link}' hangs from a chain of more than {max} fixed joints (from link '{body}')"
    )]
    FixedChainTooLong {
        /// The link.
        link: String,
        /// The body the chain starts at.
        body: String,
        /// [`MAX_FIXED_CHAIN`].
        max: usize,
    },
    /// Several of the above, one per line.
    #[error("{}", join_lines(.0))]
    Many(Vec<UrdfError>),
}

/// The longest chain of fixed joints the front end merges into one body.
pub const MAX_FIXED_CHAIN: usize = 1000;

/// The most degrees of freedom [`check_for_dynamics`] lets through to the symbolic derivation.
pub const MAX_DOF: usize = 64;

/// The check of the commands that only evaluate M(q), G(q) and C (`eval`, `derive --urdf`): at
/// most [`MAX_DOF`] degrees of freedom, as [`check_for_dynamics`], but a joint that moves no mass
/// is a warning, not a refusal: M(q) is then singular (that joint's row and column are zero), as
/// Pinocchio gives it, which is a fact about the robot to report. What needs M⁻¹ (a spec's
/// compile, a walk) refuses it.
pub fn check_for_evaluation(robot: &Robot) -> Result<Vec<String>, UrdfError> {
    let warn = |e: &UrdfError| format!("{e}; evaluated anyway: its row and column of M are zero");
    match check_for_dynamics(robot) {
        Ok(()) => Ok(Vec::new()),
        Err(e @ UrdfError::TooManyDof { .. }) => Err(e),
        Err(UrdfError::Many(errors)) => Ok(errors.iter().map(warn).collect()),
        Err(e) => Ok(vec![warn(&e)]),
    }
}

/// Checks that the dynamics of a validated tree can be derived: at most [`MAX_DOF`] degrees of
/// freedom, and every degree-of-freedom joint moves some mass (a revolute or continuous joint
/// may also move a massless body with inertia). [`parse_urdf`] does not check this, so that
/// kinematic trees load; the commands that derive M(q) do.
pub fn check_for_dynamics(robot: &Robot) -> Result<(), UrdfError> {
    let dof = robot.dof();
    if dof > MAX_DOF {
        return Err(UrdfError::TooManyDof {
            robot: robot.name.clone(),
            dof,
            max: MAX_DOF,
        });
    }
    let n = robot.bodies.len();
    // Bodies are in depth-first order: children after parents, so a backward sweep sums subtrees.
    let mut mass = vec![false; n];
    let mut inertia = vec![false; n];
    for (k, body) in robot.bodies.iter().enumerate() {
        mass[k] = body.parts.iter().any(|p| p.inertial.mass > 0.0);
        inertia[k] = body
            .parts
            .iter()
            .any(|p| p.inertial.inertia.iter().any(|&v| v != 0.0));
    }
    for k in (1..n).rev() {
        if let Some(p) = robot.bodies[k].parent {
            mass[p] |= mass[k];
            inertia[p] |= inertia[k];
        }
    }
    let mut errors = Vec::new();
    for (k, body) in robot.bodies.iter().enumerate() {
        let Some(joint) = &body.joint else { continue };
        let prismatic = matches!(joint.kind, JointKind::Prismatic { .. });
        if mass[k] || (!prismatic && inertia[k]) {
            continue;
        }
        let mut in_subtree = vec![false; n];
        in_subtree[k] = true;
        let mut links = Vec::new();
        for (i, b) in robot.bodies.iter().enumerate().skip(k) {
            if i > k && !b.parent.is_some_and(|p| in_subtree[p]) {
                continue;
            }
            in_subtree[i] = true;
            links.extend(b.parts.iter().map(|p| p.link.clone()));
        }
        errors.push(UrdfError::MovesNoMass {
            joint: joint.name.clone(),
            links,
            prismatic,
        });
    }
    gather(errors)
}

fn prefix_lines(path: &Path, error: &UrdfError) -> String {
    let path = path.display();
    error
        .to_string()
        .lines()
        .map(|line| format!("{path}: {line}"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn join_lines(errors: &[UrdfError]) -> String {
    errors
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

/// `'a' mimics 'b' mimics 'a'` for the cycle `[a, b]`.
fn mimic_cycle(joints: &[String]) -> String {
    joints
        .iter()
        .chain(joints.first())
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(" mimics ")
}

fn quoted(names: &[String]) -> String {
    names
        .iter()
        .map(|n| format!("'{n}'"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| number(v))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A number as it reads best: in full between 10⁻⁴ and 10⁶ (as the file gives it), in
/// scientific notation otherwise (0.0000000000000000000002220446049250313 is 2.220446049250313e-22).
fn number(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-4..1e6).contains(&v.abs()) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// `Ok` if there are no errors, the error itself if there is one, [`UrdfError::Many`] otherwise.
fn gather(mut errors: Vec<UrdfError>) -> Result<(), UrdfError> {
    match errors.len() {
        0 => Ok(()),
        1 => Err(errors.pop().unwrap_or(UrdfError::NoLinks)),
        _ => Err(UrdfError::Many(errors)),
    }
}

/// Reads and validates a URDF file with the default [`UrdfOptions`]; errors name the path.
pub fn load_urdf(path: &Path) -> Result<Robot, UrdfError> {
    load_urdf_with(path, &UrdfOptions::default())
}

/// Reads and validates a URDF file; errors name the path.
pub fn load_urdf_with(path: &Path, options: &UrdfOptions) -> Result<Robot, UrdfError> {
    let xml = crate::input::read_input(path).map_err(|error| UrdfError::Io {
        path: path.to_owned(),
        error,
    })?;
    parse_urdf_with(&xml, options).map_err(|error| UrdfError::InFile {
        path: path.to_owned(),
        error: Box::new(error),
    })
}

/// Parses and validates the text of a URDF with the default [`UrdfOptions`].
pub fn parse_urdf(xml: &str) -> Result<Robot, UrdfError> {
    parse_urdf_with(xml, &UrdfOptions::default())
}

/// Parses and validates the text of a URDF: the pre-scan (strict about what the dynamics reads,
/// warnings for the rest), urdf-rs on the dynamics' part of the document, the inertia policy,
/// then the checks and the fold into a tree.
pub fn parse_urdf_with(xml: &str, options: &UrdfOptions) -> Result<Robot, UrdfError> {
    if let Some(e) = xacro_place(xml) {
        return Err(e);
    }
    let scanned = prescan::scan(xml).map_err(|errors| match gather(errors) {
        Err(e) => e,
        Ok(()) => UrdfError::NoLinks,
    })?;
    let mut urdf = urdf_rs::read_from_string(&scanned.xml)
        .map_err(|e| UrdfError::Xml(without_position(&e.to_string())))?;
    let mut warnings = scanned.warnings;
    apply_inertia_policy(&mut urdf, options.inertia, &mut warnings);
    let mut robot = build(&urdf, options)?;
    robot.warnings.splice(0..0, warnings);
    Ok(robot)
}

/// A message of the XML reader beneath urdf-rs without its "Line: 1, Column: 154" (a place in
/// the document the pre-scan rebuilt, not in the user's file; the pre-scan reports places).
fn without_position(message: &str) -> String {
    let mut out = message.to_string();
    if let Some(k) = out.find("Line: ")
        && let Some(e) = out[k..].find("Reason: ")
    {
        out.replace_range(k..k + e + "Reason: ".len(), "");
    }
    out
}

/// The first xacro construct outside comments (`${`, `$(`, or an element or attribute in the
/// `xacro:` namespace), if any: such a file is a template, not a URDF.
fn xacro_place(xml: &str) -> Option<UrdfError> {
    let mut i = 0;
    while i < xml.len() {
        let rest = &xml[i..];
        if rest.starts_with("<!--") {
            i += rest.find("-->").map_or(rest.len(), |e| e + 3);
            continue;
        }
        if rest.starts_with("${") || rest.starts_with("$(") || rest.starts_with("<xacro:") {
            let before = &xml[..i];
            let line = before.matches('\n').count() + 1;
            let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            // The construct up to the end of its attribute value or tag, 40 characters at most.
            let snippet: String = rest
                .chars()
                .skip(1)
                .take_while(|c| !matches!(c, '"' | '\'' | '<' | '>') && !c.is_control())
                .take(39)
                .collect();
            let snippet = format!("{}{snippet}", &rest[..1]);
            return Some(UrdfError::Xacro {
                line,
                column,
                snippet,
            });
        }
        i += rest.chars().next().map_or(1, char::len_utf8);
    }
    None
}

/// What a joint that passed its own checks contributes to the tree.
#[derive(Clone, Copy)]
enum Connection {
    Fixed,
    Dof(JointKind, [f64; 3]),
}

fn pose(p: &urdf_rs::Pose) -> Pose {
    Pose {
        xyz: p.xyz.0,
        rpy: p.rpy.0,
    }
}

fn check_origin(owner: impl FnOnce() -> String, p: &urdf_rs::Pose, errors: &mut Vec<UrdfError>) {
    if p.xyz.iter().chain(p.rpy.iter()).any(|v| !v.is_finite()) {
        errors.push(UrdfError::NonFiniteOrigin {
            owner: owner(),
            xyz: p.xyz.0,
            rpy: p.rpy.0,
        });
    }
}

/// Checks a link's inertial data (mass, inertia tensor, origin). A tensor no rigid body has
/// is an error under [`InertiaPolicy::Strict`] and a warning otherwise (under
/// [`InertiaPolicy::Balance`] it was repaired before, by [`apply_inertia_policy`], where it
/// could be).
fn check_inertial(
    link: &urdf_rs::Link,
    policy: InertiaPolicy,
    never_moves: bool,
    errors: &mut Vec<UrdfError>,
    warnings: &mut Vec<String>,
) {
    let name = &link.name;
    let inertial = &link.inertial;
    check_origin(
        || format!("link '{name}' inertial"),
        &inertial.origin,
        errors,
    );
    let mass = inertial.mass.value;
    if !(mass.is_finite() && mass >= 0.0) {
        errors.push(UrdfError::BadMass {
            link: name.clone(),
            mass,
        });
    }
    let i = &inertial.inertia;
    let inertia = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    if inertia.iter().any(|v| !v.is_finite()) {
        errors.push(UrdfError::NonFiniteInertia {
            link: name.clone(),
            inertia,
        });
        return;
    }
    let (moments, tol) = inertia::principal_moments(inertia).unwrap_or(([f64::NAN; 3], 0.0));
    let error = match inertia::defect(moments, tol) {
        None => return,
        Some(Defect::NotPositiveSemiDefinite) => UrdfError::NotPositiveSemiDefinite {
            link: name.clone(),
            moments,
        },
        Some(Defect::Triangle) => UrdfError::TriangleInequality {
            link: name.clone(),
            moments,
        },
    };
    let text = error.to_string();
    let text = text.strip_suffix(INERTIA_HINT).unwrap_or(&text);
    if never_moves {
        warnings.push(format!(
            "{text}; ignored: the link never moves (it is the root or welded to it), so its \
             inertia enters no entry of M, G or C"
        ));
    } else if policy == InertiaPolicy::AsGiven && moments.iter().all(|m| m.is_finite()) {
        warnings.push(format!(
            "{text}; evaluated as given (inertia policy as-given)"
        ));
    } else {
        errors.push(error);
    }
}

/// Under [`InertiaPolicy::Balance`], replaces every inertia tensor that no rigid body has by
/// MuJoCo's balance of it (the mean of its principal moments on the diagonal), with a warning
/// naming the link, the tensor before and after. Other policies change nothing.
fn apply_inertia_policy(
    urdf: &mut urdf_rs::Robot,
    policy: InertiaPolicy,
    warnings: &mut Vec<String>,
) {
    if policy != InertiaPolicy::Balance {
        return;
    }
    for link in &mut urdf.links {
        let i = &mut link.inertial.inertia;
        let inertia = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
        if inertia.iter().any(|v| !v.is_finite()) {
            continue;
        }
        let Some((moments, tol)) = inertia::principal_moments(inertia) else {
            continue;
        };
        if inertia::defect(moments, tol).is_none() {
            continue;
        }
        if let Some(b) = inertia::balanced(inertia) {
            warnings.push(format!(
                "link '{}' has principal moments of inertia {} that no rigid body has; balanced \
                 to {} on the diagonal (inertia policy balance, as MuJoCo's balanceinertia): \
                 ixx, ixy, ixz, iyy, iyz, izz were {}",
                link.name,
                list(&moments),
                b[0],
                list(&inertia)
            ));
            [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz] = b;
        }
    }
}

/// The links that never move in the fixed-base model: the root (the one link that is no joint's
/// child, if there is exactly one) and every link joined to it by fixed joints only.
fn welded_to_root(urdf: &urdf_rs::Robot) -> HashSet<&str> {
    let children: HashSet<&str> = urdf.joints.iter().map(|j| j.child.link.as_str()).collect();
    let roots: Vec<&str> = urdf
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !children.contains(n))
        .collect();
    let mut welded = HashSet::new();
    let [root] = roots[..] else {
        return welded;
    };
    welded.insert(root);
    let mut grew = true;
    while grew {
        grew = false;
        for j in &urdf.joints {
            if j.joint_type == urdf_rs::JointType::Fixed
                && welded.contains(j.parent.link.as_str())
                && welded.insert(j.child.link.as_str())
            {
                grew = true;
            }
        }
    }
    welded
}

/// Checks one joint by itself; `Some` if it can be part of the tree.
fn check_joint(
    joint: &urdf_rs::Joint,
    errors: &mut Vec<UrdfError>,
    warnings: &mut Vec<String>,
) -> Option<Connection> {
    use urdf_rs::JointType as T;
    let name = &joint.name;
    let before = errors.len();
    for (what, v) in [
        ("effort", joint.limit.effort),
        ("velocity", joint.limit.velocity),
    ] {
        if v < 0.0 || !v.is_finite() {
            // urdfdom reads them; nothing in pdac uses them.
            warnings.push(format!(
                "joint '{name}' has {what} limit {v}: a limit on the magnitude of the {what} is \
                 not negative; ignored (pdac does not use it)"
            ));
        }
    }
    check_origin(|| format!("joint '{name}'"), &joint.origin, errors);
    let kind = match joint.joint_type {
        T::Fixed => None,
        T::Continuous => Some(JointKind::Continuous),
        T::Revolute | T::Prismatic => {
            let (lower, upper) = (joint.limit.lower, joint.limit.upper);
            if !(lower.is_finite() && upper.is_finite()) {
                errors.push(UrdfError::NonFiniteLimits {
                    joint: name.clone(),
                    lower,
                    upper,
                });
            } else if lower > upper {
                // Irrelevant to M, G and C; refused where limits are used (the spec's range
                // check, `ReduceError::InvertedLimits`).
                warnings.push(
                    UrdfError::InvertedLimits {
                        joint: name.clone(),
                        lower,
                        upper,
                    }
                    .to_string(),
                );
            }
            Some(if joint.joint_type == T::Revolute {
                JointKind::Revolute { lower, upper }
            } else {
                JointKind::Prismatic { lower, upper }
            })
        }
        T::Floating | T::Planar => {
            let kind = type_name(&joint.joint_type).to_owned();
            errors.push(UrdfError::FloatingOrPlanar {
                joint: name.clone(),
                kind,
            });
            return None;
        }
        T::Spherical => {
            let kind = type_name(&joint.joint_type).to_owned();
            errors.push(UrdfError::UnsupportedJoint {
                joint: name.clone(),
                kind,
            });
            return None;
        }
    };
    let connection = match kind {
        None => Connection::Fixed,
        Some(kind) => {
            let axis = joint.axis.xyz.0;
            match unit(axis) {
                Some(unit) => Connection::Dof(kind, unit),
                None => {
                    errors.push(UrdfError::BadAxis {
                        joint: name.clone(),
                        axis,
                    });
                    return None;
                }
            }
        }
    };
    (errors.len() == before).then_some(connection)
}

fn type_name(t: &urdf_rs::JointType) -> &'static str {
    use urdf_rs::JointType as T;
    match t {
        T::Revolute => "revolute",
        T::Continuous => "continuous",
        T::Prismatic => "prismatic",
        T::Fixed => "fixed",
        T::Floating => "floating",
        T::Planar => "planar",
        T::Spherical => "spherical",
    }
}

/// The unit vector along `v`, if `v` is finite and non-zero (scaled first, so that neither
/// tiny nor huge components underflow or overflow).
fn unit(v: [f64; 3]) -> Option<[f64; 3]> {
    if v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let scale = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if scale == 0.0 {
        return None;
    }
    let s = v.map(|x| x / scale);
    let norm = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    Some(s.map(|x| x / norm))
}

/// Validates the parsed URDF and folds it into the body tree.
fn build(urdf: &urdf_rs::Robot, options: &UrdfOptions) -> Result<Robot, UrdfError> {
    let (policy, ignore_mimics) = (options.inertia, options.ignore_mimics);
    if urdf.links.is_empty() {
        return Err(UrdfError::NoLinks);
    }
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    // Structural errors make the tree meaningless; value errors do not.
    let mut broken_references = false;

    let welded_to_root = welded_to_root(urdf);
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    let mut reported: HashSet<&str> = HashSet::new();
    for (k, link) in urdf.links.iter().enumerate() {
        let name = link.name.as_str();
        if link_index.contains_key(name) {
            broken_references = true;
            if reported.insert(name) {
                errors.push(UrdfError::DuplicateLink(name.to_owned()));
            }
        } else {
            link_index.insert(name, k);
        }
        // The root link and what is welded to it never move: their inertia enters no entry of
        // M, G or C of the fixed-base model, so a tensor no body has is only a warning there.
        let still = welded_to_root.contains(name);
        check_inertial(link, policy, still, &mut errors, &mut warnings);
    }

    let mut joint_names: HashSet<&str> = HashSet::new();
    let mut reported: HashSet<&str> = HashSet::new();
    // Per joint: (parent link, child link) indices, if both exist.
    let mut ends: Vec<Option<(usize, usize)>> = Vec::with_capacity(urdf.joints.len());
    let mut connections = Vec::with_capacity(urdf.joints.len());
    for joint in &urdf.joints {
        let name = joint.name.as_str();
        if !joint_names.insert(name) {
            broken_references = true;
            if reported.insert(name) {
                errors.push(UrdfError::DuplicateJoint(name.to_owned()));
            }
        }
        connections.push(check_joint(joint, &mut errors, &mut warnings));
        let mut lookup = |role: &'static str, link: &str| {
            let found = link_index.get(link).copied();
            if found.is_none() {
                broken_references = true;
                errors.push(UrdfError::UnknownLink {
                    joint: name.to_owned(),
                    role,
                    link: link.to_owned(),
                });
            }
            found
        };
        let parent = lookup("parent", &joint.parent.link);
        let child = lookup("child", &joint.child.link);
        ends.push(match (parent, child) {
            (Some(p), Some(c)) if p == c => {
                broken_references = true;
                errors.push(UrdfError::SelfJoint {
                    joint: name.to_owned(),
                    link: joint.parent.link.clone(),
                });
                None
            }
            (Some(p), Some(c)) => Some((p, c)),
            _ => None,
        });
    }

    if broken_references {
        // Always an error: every broken reference pushed one.
        return gather(errors).and(Err(UrdfError::NoLinks));
    }
    let (mut mimics, mimic_warnings) = if ignore_mimics {
        let tags = urdf.joints.iter().filter(|j| j.mimic.is_some()).count();
        if tags > 0 {
            warnings.push(format!(
                "{tags} <mimic> tag{} ignored: the mimic joints are independent",
                if tags == 1 { "" } else { "s" }
            ));
        }
        (HashMap::new(), Vec::new())
    } else {
        resolve_mimics(urdf, &mut errors)
    };
    warnings.extend(mimic_warnings);

    // Every joint now has both ends; find each link's parent joints and child joints.
    let n = urdf.links.len();
    let mut parents: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (j, e) in ends.iter().enumerate() {
        if let Some((p, c)) = *e {
            parents[c].push(j);
            children[p].push(j);
        }
    }
    let joint_name = |j: usize| {
        urdf.joints
            .get(j)
            .map(|x| x.name.clone())
            .unwrap_or_default()
    };
    let link_name = |k: usize| {
        urdf.links
            .get(k)
            .map(|x| x.name.clone())
            .unwrap_or_default()
    };

    let mut several_parents = false;
    for (k, ps) in parents.iter().enumerate() {
        if ps.len() > 1 {
            several_parents = true;
            errors.push(UrdfError::SeveralParents {
                link: link_name(k),
                joints: ps.iter().map(|&j| joint_name(j)).collect(),
            });
        }
    }
    let roots: Vec<usize> = (0..n).filter(|&k| parents[k].is_empty()).collect();
    if roots.len() > 1 {
        errors.push(UrdfError::SeveralRoots(
            roots.iter().map(|&k| link_name(k)).collect(),
        ));
    }
    if !several_parents {
        // Each link has at most one parent: links not reachable from a root lie on, or hang
        // from, a cycle of parent pointers.
        let mut reached = vec![false; n];
        let mut stack = roots.clone();
        while let Some(k) = stack.pop() {
            if !std::mem::replace(&mut reached[k], true) {
                stack.extend(children[k].iter().filter_map(|&j| ends[j].map(|(_, c)| c)));
            }
        }
        // Walk up parent pointers from each unreached link; `walk[k]` marks the walk that
        // first visited link k.
        let mut walk: Vec<Option<usize>> = vec![None; n];
        for start in 0..n {
            if reached[start] || walk[start].is_some() {
                continue;
            }
            let mut k = start;
            loop {
                if let Some(w) = walk[k] {
                    if w == start {
                        errors.push(cycle_error(k, &parents, &ends, &joint_name, &link_name));
                    }
                    break;
                }
                walk[k] = Some(start);
                match parents[k].first().and_then(|&j| ends[j]) {
                    Some((p, _)) if !reached[p] => k = p,
                    _ => break,
                }
            }
        }
    }
    gather(errors)?;

    // Exactly one root now: no root at all means every link lies on or below a loop.
    let [root] = roots[..] else {
        return Err(UrdfError::SeveralRoots(
            roots.iter().map(|&k| link_name(k)).collect(),
        ));
    };
    let mut robot = fold(urdf, root, &children, &ends, &connections)?;
    robot.mimics = robot
        .joints()
        .filter_map(|j| mimics.remove(&j.name))
        .collect();
    robot.warnings = warnings;
    Ok(robot)
}

/// Checks the `<mimic>` tags and resolves chains of them; returns the coupling of every
/// mimicking DOF joint, by joint name, and the warnings about tags that mean nothing.
///
/// A tag on a fixed joint is ignored with a warning (a fixed joint has no coordinate to
/// couple). On a revolute, continuous or prismatic joint it must name a joint of the URDF that
/// is not fixed, with finite multiplier (default 1) and offset (default 0); a tag on a floating,
/// planar or spherical joint, or naming one, is left to that joint's own refusal. Mimics must not
/// form a cycle. A chain (j3 mimics j2 mimics j1) composes: q3 = k3 (k2 q1 + c2) + c3, so every
/// resolved [`crate::model::Mimic`] names an independent leader. Runs in time linear in the
/// number of joints (chains are resolved once, memoised).
fn resolve_mimics(
    urdf: &urdf_rs::Robot,
    errors: &mut Vec<UrdfError>,
) -> (HashMap<String, crate::model::Mimic>, Vec<String>) {
    use urdf_rs::JointType as T;
    let is_dof = |t: &T| matches!(t, T::Revolute | T::Continuous | T::Prismatic);
    let index: HashMap<&str, usize> = urdf
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| (j.name.as_str(), k))
        .collect();
    let mut warnings = Vec::new();
    let before = errors.len();
    // The direct edge of each valid tag: (leader index, multiplier, offset).
    let mut edge: Vec<Option<(usize, f64, f64)>> = vec![None; urdf.joints.len()];
    for (k, joint) in urdf.joints.iter().enumerate() {
        let Some(mimic) = &joint.mimic else { continue };
        let (name, leader) = (&joint.name, &mimic.joint);
        if joint.joint_type == T::Fixed {
            warnings.push(format!(
                "joint '{name}' is fixed: its <mimic joint=\"{leader}\"> means nothing and is \
                 ignored"
            ));
            continue;
        }
        if !is_dof(&joint.joint_type) {
            continue;
        }
        let (multiplier, offset) = (mimic.multiplier.unwrap_or(1.0), mimic.offset.unwrap_or(0.0));
        if !(multiplier.is_finite() && offset.is_finite()) {
            errors.push(UrdfError::MimicNotFinite {
                joint: name.clone(),
                leader: leader.clone(),
                multiplier,
                offset,
            });
            continue;
        }
        match index.get(leader.as_str()) {
            None => errors.push(UrdfError::MimicOfUnknownJoint {
                joint: name.clone(),
                leader: leader.clone(),
            }),
            Some(&l) if urdf.joints[l].joint_type == T::Fixed => {
                errors.push(UrdfError::MimicOfFixedJoint {
                    joint: name.clone(),
                    leader: leader.clone(),
                })
            }
            Some(&l) if is_dof(&urdf.joints[l].joint_type) => {
                edge[k] = Some((l, multiplier, offset));
            }
            // A floating, planar or spherical leader is refused as such.
            Some(_) => {}
        }
    }
    // Cycles: each joint has at most one edge, so walking edges from every joint finds each
    // cycle exactly once, on the walk that first enters it (0: unseen, 1: on the current walk,
    // 2: done).
    let mut state = vec![0u8; urdf.joints.len()];
    for start in 0..urdf.joints.len() {
        let mut path = Vec::new();
        let mut k = start;
        while state[k] == 0 {
            state[k] = 1;
            path.push(k);
            match edge[k] {
                Some((l, _, _)) => k = l,
                None => break,
            }
        }
        if state[k] == 1 && edge[k].is_some() {
            let from = path.iter().position(|&p| p == k).unwrap_or(0);
            errors.push(UrdfError::MimicCycle {
                joints: path[from..]
                    .iter()
                    .map(|&p| urdf.joints[p].name.clone())
                    .collect(),
            });
        }
        for p in path {
            state[p] = 2;
        }
    }
    if errors.len() > before {
        return (HashMap::new(), warnings);
    }
    // Compose chains: resolved[k] = (independent leader, multiplier, offset) of joint k.
    let mut resolved: Vec<Option<(usize, f64, f64)>> = vec![None; urdf.joints.len()];
    let mut mimics = HashMap::new();
    for start in 0..urdf.joints.len() {
        let mut path = Vec::new();
        let mut k = start;
        while resolved[k].is_none() {
            match edge[k] {
                Some((l, _, _)) => {
                    path.push(k);
                    k = l;
                }
                None => {
                    resolved[k] = Some((k, 1.0, 0.0));
                    break;
                }
            }
        }
        // Unwind from the leader's end: q_p = m (M q_root + C) + c.
        for &p in path.iter().rev() {
            let (l, m, c) = edge[p].unwrap_or((p, 1.0, 0.0));
            let (root, big_m, big_c) = resolved[l].unwrap_or((l, 1.0, 0.0));
            resolved[p] = Some((root, m * big_m, m * big_c + c));
        }
        if edge[start].is_some()
            && let Some((root, multiplier, offset)) = resolved[start]
        {
            mimics.insert(
                urdf.joints[start].name.clone(),
                crate::model::Mimic {
                    joint: urdf.joints[start].name.clone(),
                    leader: urdf.joints[root].name.clone(),
                    multiplier,
                    offset,
                },
            );
        }
    }
    (mimics, warnings)
}

/// The error for the cycle of parent pointers through link `on`.
fn cycle_error(
    on: usize,
    parents: &[Vec<usize>],
    ends: &[Option<(usize, usize)>],
    joint_name: &dyn Fn(usize) -> String,
    link_name: &dyn Fn(usize) -> String,
) -> UrdfError {
    let (mut joints, mut links) = (Vec::new(), Vec::new());
    let mut k = on;
    // Bounded by the number of links, in case of an inconsistency.
    for _ in 0..parents.len() {
        let Some(&j) = parents[k].first() else { break };
        joints.push(joint_name(j));
        links.push(link_name(k));
        let Some((p, _)) = ends[j] else { break };
        k = p;
        if k == on {
            break;
        }
    }
    joints.reverse();
    links.reverse();
    UrdfError::Loop { joints, links }
}

/// Folds the validated link tree into bodies, depth-first from `root`.
fn fold(
    urdf: &urdf_rs::Robot,
    root: usize,
    children: &[Vec<usize>],
    ends: &[Option<(usize, usize)>],
    connections: &[Option<Connection>],
) -> Result<Robot, UrdfError> {
    let part = |k: usize, chain: Vec<NamedPose>| {
        let link = &urdf.links[k];
        let i = &link.inertial;
        LinkPart {
            link: link.name.clone(),
            chain,
            inertial: Inertial {
                origin: pose(&i.origin),
                mass: i.mass.value,
                inertia: [
                    i.inertia.ixx,
                    i.inertia.ixy,
                    i.inertia.ixz,
                    i.inertia.iyy,
                    i.inertia.iyz,
                    i.inertia.izz,
                ],
            },
        }
    };
    let mut bodies = vec![Body {
        name: urdf.links[root].name.clone(),
        parent: None,
        joint: None,
        parts: vec![part(root, Vec::new())],
    }];
    // Work items: a joint, the body its parent link belongs to and that link's fixed chain.
    // Pushing a link's child joints in reverse makes this a pre-order depth-first walk with
    // children in file order.
    let mut stack: Vec<(usize, usize, Vec<NamedPose>)> = Vec::new();
    let push_children = |stack: &mut Vec<_>, k: usize, body: usize, chain: &Vec<NamedPose>| {
        for &j in children[k].iter().rev() {
            stack.push((j, body, chain.clone()));
        }
    };
    push_children(&mut stack, root, 0, &Vec::new());
    while let Some((j, body, chain)) = stack.pop() {
        let joint = &urdf.joints[j];
        let (Some((_, child)), Some(connection)) = (ends[j], connections[j]) else {
            continue;
        };
        match connection {
            Connection::Fixed => {
                if chain.len() >= MAX_FIXED_CHAIN {
                    return Err(UrdfError::FixedChainTooLong {
                        link: urdf.links[child].name.clone(),
                        body: bodies[body].name.clone(),
                        max: MAX_FIXED_CHAIN,
                    });
                }
                let mut chain = chain;
                chain.push(NamedPose {
                    name: joint.name.clone(),
                    pose: pose(&joint.origin),
                });
                bodies[body].parts.push(part(child, chain.clone()));
                push_children(&mut stack, child, body, &chain);
            }
            Connection::Dof(kind, axis) => {
                bodies.push(Body {
                    name: urdf.links[child].name.clone(),
                    parent: Some(body),
                    joint: Some(Joint {
                        name: joint.name.clone(),
                        kind,
                        parent_chain: chain,
                        origin: pose(&joint.origin),
                        axis,
                    }),
                    parts: vec![part(child, Vec::new())],
                });
                push_children(&mut stack, child, bodies.len() - 1, &Vec::new());
            }
        }
    }
    Ok(Robot {
        name: urdf.name.clone(),
        bodies,
        mimics: Vec::new(),
        warnings: Vec::new(),
    })
}
