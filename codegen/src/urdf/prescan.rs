//! The pre-scan: reads the raw XML before urdf-rs does, strict about what the dynamics reads and
//! tolerant about the rest, and hands urdf-rs only the dynamics.
//!
//! What the dynamics reads is the robot's name, each link's name and its (first) `<inertial>`
//! (origin, mass, inertia), and each joint's name, type, origin, parent, child, axis, limit,
//! dynamics and mimic (the first of each, as urdfdom reads them). In those elements a number
//! that is not a number, an `xyz`/`rpy` that is not three numbers, a `quat_xyzw` in a document
//! older than URDF 1.1, a revolute or prismatic joint without `<limit>` and an unknown joint
//! type are errors, at their line and column. So is XML the scan cannot read: an unclosed
//! element, a mismatched end tag, a second document element, nesting deeper than
//! [`MAX_NESTING`] (urdf-rs's recursive descent would overflow its stack).
//!
//! Everything else is not the dynamics' business: `<visual>` and `<collision>` (checked, and
//! what urdfdom would misread is a warning: a mesh `scale` that is not three numbers, an unknown
//! geometry), materials, `<gazebo>`, `<transmission>`, a second `<axis>` or `<inertial>`,
//! attributes URDF does not have, namespaces (`xmlns`, prefixed names). It is left out of the
//! document urdf-rs reads, with a warning naming the element and its line where urdfdom would
//! ignore or misread it (silently for the standard extensions). The document urdf-rs reads is
//! rebuilt from the kept tags, so no namespace or unknown markup reaches the XML reader beneath
//! it (which panicked on some, found by cargo-fuzz).

use super::UrdfError;
use super::xml_tags::{Tags, Token, line_col};

/// Elements nested deeper than this are refused before urdf-rs, whose recursive descent
/// would overflow the stack on deep enough nesting. URDF needs about 6 levels.
pub const MAX_NESTING: usize = 100;

/// The outcome of a scan without errors: the document urdf-rs reads and the warnings.
pub(super) struct Scanned {
    /// The robot's dynamics as XML: the kept elements and attributes only.
    pub(super) xml: String,
    /// What was left out or would be misread, one line each, with its place.
    pub(super) warnings: Vec<String>,
}

/// What an element is to the scan.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Role {
    /// `<robot>`.
    Robot,
    /// `<link>`.
    Link,
    /// `<joint>`.
    Joint,
    /// A link's `<inertial>`.
    Inertial,
    /// An element the dynamics reads that holds only attributes (`<mass>`, `<limit>`, …).
    Leaf,
    /// `<visual>` or `<collision>`: checked for warnings, left out.
    Shape,
    /// A shape's `<geometry>`.
    Geometry,
    /// Left out without looking inside.
    Skipped,
}

/// An open element.
struct Open<'a> {
    name: &'a str,
    role: Role,
    /// Where its start tag is.
    at: usize,
    /// Its `name` attribute (a link's or joint's name).
    ident: &'a str,
    joint_type: &'a str,
    /// The names of the children kept so far (the first of each is kept).
    kept: Vec<&'a str>,
}

fn attr<'a>(attrs: &[(&'a str, &'a str)], name: &str) -> Option<&'a str> {
    attrs.iter().find(|(a, _)| *a == name).map(|(_, v)| *v)
}

/// `(major, minor)` of the `version` attribute, 1.0 if absent or malformed (as urdf-rs).
fn version(v: Option<&str>) -> (u32, u32) {
    v.and_then(|v| {
        let (major, minor) = v.trim().split_once('.')?;
        Some((major.parse().ok()?, minor.parse().ok()?))
    })
    .unwrap_or((1, 0))
}

/// The attributes of a kept element that the dynamics reads.
fn known_attributes(role: Role, name: &str, parent: Role) -> &'static [&'static str] {
    match (role, name, parent) {
        (Role::Robot, _, _) => &["name", "version"],
        (Role::Link, _, _) => &["name"],
        (Role::Joint, _, _) => &["name", "type"],
        (Role::Leaf, "origin", _) => &["xyz", "rpy", "quat_xyzw"],
        (Role::Leaf, "mass", _) => &["value"],
        (Role::Leaf, "inertia", _) => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        (Role::Leaf, "parent" | "child", _) => &["link"],
        (Role::Leaf, "axis", _) => &["xyz"],
        (Role::Leaf, "limit", _) => &["lower", "upper", "effort", "velocity"],
        (Role::Leaf, "dynamics", _) => &["damping", "friction"],
        (Role::Leaf, "mimic", _) => &["joint", "multiplier", "offset"],
        _ => &[],
    }
}

/// The attributes an element the dynamics reads must have (urdfdom refuses it without them;
/// urdf-rs would say only "missing field").
fn required_attributes(role: Role, name: &str) -> &'static [&'static str] {
    match (role, name) {
        (Role::Link | Role::Joint, _) => &["name"],
        (Role::Leaf, "mass") => &["value"],
        (Role::Leaf, "inertia") => &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"],
        (Role::Leaf, "parent" | "child") => &["link"],
        (Role::Leaf, "limit") => &["effort", "velocity"],
        (Role::Leaf, "mimic") => &["joint"],
        _ => &[],
    }
}

/// Whether attribute `attr` of element `element` holds one number.
fn is_numeric(element: &str, attr: &str) -> bool {
    match element {
        "mass" => attr == "value",
        "inertia" => matches!(attr, "ixx" | "ixy" | "ixz" | "iyy" | "iyz" | "izz"),
        "limit" => matches!(attr, "lower" | "upper" | "effort" | "velocity"),
        "dynamics" => matches!(attr, "damping" | "friction"),
        "mimic" => matches!(attr, "multiplier" | "offset"),
        "cylinder" | "capsule" => matches!(attr, "radius" | "length"),
        "sphere" => attr == "radius",
        _ => false,
    }
}

/// Whether attribute `attr` of element `element` holds three numbers.
fn is_triple(element: &str, attr: &str) -> bool {
    matches!(
        (element, attr),
        (_, "xyz" | "rpy") | ("box", "size") | ("mesh", "scale")
    )
}

fn numbers(value: &str) -> Option<usize> {
    let value = decoded(value)?;
    let mut count = 0;
    for token in value.split_whitespace() {
        token.parse::<f64>().ok()?;
        count += 1;
    }
    Some(count)
}

/// An attribute value with XML's character and entity references replaced (`&#53;` is `5`,
/// `&amp;` is `&`), as the XML reader will read it; `None` if a reference is malformed.
fn decoded(raw: &str) -> Option<String> {
    let mut out = String::with_capacity(raw.len());
    let mut rest = raw;
    while let Some(k) = rest.find('&') {
        out.push_str(&rest[..k]);
        let after = &rest[k + 1..];
        let end = after.find(';')?;
        let entity = &after[..end];
        let c = match entity {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ => {
                let code = if let Some(hex) = entity.strip_prefix("#x") {
                    u32::from_str_radix(hex, 16).ok()?
                } else {
                    entity.strip_prefix('#')?.parse().ok()?
                };
                char::from_u32(code)?
            }
        };
        out.push(c);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    Some(out)
}

/// The attributes that hold names (of the robot, a link, a joint), which are printed.
fn is_name_attribute(element: &str, attr: &str) -> bool {
    matches!(
        (element, attr),
        ("robot" | "link" | "joint", "name") | ("parent" | "child", "link") | ("mimic", "joint")
    )
}

/// A namespace declaration or a prefixed name: XML's business, not URDF's.
fn is_namespaced(attr: &str) -> bool {
    attr == "xmlns" || attr.contains(':')
}

/// Writes an attribute value as a double-quoted XML attribute (the raw value is already
/// escaped, except for the quote of the other kind and `<`, which XML forbids there).
fn push_attribute(out: &mut String, name: &str, value: &str) {
    out.push(' ');
    out.push_str(name);
    out.push_str("=\"");
    for c in value.chars() {
        match c {
            '"' => out.push_str("&quot;"),
            '<' => out.push_str("&lt;"),
            c => out.push(c),
        }
    }
    out.push('"');
}

/// The state of a scan.
struct Scan<'a> {
    xml: &'a str,
    errors: Vec<UrdfError>,
    warnings: Vec<String>,
    out: String,
    stack: Vec<Open<'a>>,
    urdf_version: (u32, u32),
}

impl<'a> Scan<'a> {
    fn place(&self, at: usize) -> String {
        let (line, col) = line_col(self.xml, at);
        format!("line {line}, column {col}")
    }

    fn warn(&mut self, at: usize, what: String) {
        let place = self.place(at);
        self.warnings.push(format!("{place}: {what}"));
    }

    /// `link 'x'` or `joint 'y'`, the owner of what is open now, or `the robot`.
    fn owner(&self) -> String {
        match self.stack.get(1) {
            Some(o) if matches!(o.role, Role::Link | Role::Joint) => {
                format!("{} '{}'", o.name, o.ident)
            }
            _ => "the robot".to_string(),
        }
    }

    /// The path of element `name` inside the link or joint, e.g. `inertial/origin`.
    fn path(&self, name: &str) -> String {
        let mut path: Vec<&str> = self.stack.iter().skip(2).map(|o| o.name).collect();
        path.push(name);
        path.join("/")
    }

    /// The role of a new element `name` under the innermost open one, with a warning if urdfdom
    /// would ignore it for a reason the user may not expect.
    fn role(&mut self, name: &'a str, at: usize) -> Role {
        let Some(parent) = self.stack.last() else {
            return Role::Robot;
        };
        let (prole, pname) = (parent.role, parent.name);
        let first = !parent.kept.contains(&name);
        let owner = self.owner();
        let role = match (prole, name) {
            (Role::Robot, "link") => Role::Link,
            (Role::Robot, "joint") => Role::Joint,
            // The standard extensions, and namespaced ones (`drake:…`), left out silently.
            (Role::Robot, "material" | "gazebo" | "transmission" | "ros2_control" | "mujoco") => {
                return Role::Skipped;
            }
            (_, n) if n.contains(':') => return Role::Skipped,
            (Role::Link, "inertial") => Role::Inertial,
            (Role::Link, "visual" | "collision") => return Role::Shape,
            (Role::Inertial, "origin" | "mass" | "inertia") => Role::Leaf,
            (
                Role::Joint,
                "origin" | "parent" | "child" | "axis" | "limit" | "dynamics" | "mimic",
            ) => Role::Leaf,
            (Role::Joint, "calibration" | "safety_controller") => return Role::Skipped,
            (Role::Shape, "origin" | "geometry") => {
                if first {
                    if let Some(p) = self.stack.last_mut() {
                        p.kept.push(name);
                    }
                    return if name == "geometry" {
                        Role::Geometry
                    } else {
                        Role::Leaf
                    };
                }
                return Role::Skipped;
            }
            (Role::Shape, _) => return Role::Skipped,
            (Role::Geometry, "box" | "cylinder" | "sphere" | "mesh" | "capsule") => {
                return Role::Leaf;
            }
            (Role::Geometry, _) => {
                let path = self.path(name);
                self.warn(
                    at,
                    format!(
                        "{owner}: {path} is not a geometry URDF knows (box, cylinder, sphere, \
                         mesh); ignored: the dynamics does not read visual or collision content"
                    ),
                );
                return Role::Skipped;
            }
            (Role::Skipped, _) => return Role::Skipped,
            (Role::Robot, _) => {
                self.warn(
                    at,
                    format!("<{name}> is not part of a URDF robot model; ignored"),
                );
                return Role::Skipped;
            }
            _ => {
                let path = self.path(name);
                self.warn(
                    at,
                    format!("{owner}: <{path}> is not part of URDF's <{pname}>; ignored"),
                );
                return Role::Skipped;
            }
        };
        // A robot has many links and joints; a link, an inertial or a joint one of each child.
        if !first && prole != Role::Robot {
            let path = self.path(name);
            self.warn(
                at,
                format!(
                    "{owner}: a second <{path}>; ignored: urdfdom reads the first, and so does pdac"
                ),
            );
            return Role::Skipped;
        }
        if prole != Role::Robot
            && let Some(p) = self.stack.last_mut()
        {
            p.kept.push(name);
        }
        role
    }

    /// Checks the attributes of an element in a shape (warnings) or read by the dynamics
    /// (errors), and writes the kept start tag.
    fn start(&mut self, name: &'a str, attrs: &[(&'a str, &'a str)], role: Role, at: usize) {
        let in_shape = self
            .stack
            .iter()
            .any(|o| matches!(o.role, Role::Shape | Role::Geometry));
        let owner = self.owner();
        if matches!(role, Role::Leaf) || (in_shape && role != Role::Skipped) {
            for &(a, value) in attrs {
                let bad = if is_triple(name, a) {
                    numbers(value) != Some(3)
                } else if is_numeric(name, a) {
                    numbers(value) != Some(1)
                } else {
                    false
                };
                if !bad {
                    continue;
                }
                if in_shape {
                    let (path, what) = if is_triple(name, a) {
                        (self.path(name), "three numbers")
                    } else {
                        (self.path(name), "a number")
                    };
                    self.warn(
                        at,
                        format!(
                            "{owner}: {path} {a}=\"{value}\" is not {what}; ignored: the \
                             dynamics does not read visual or collision content"
                        ),
                    );
                } else if is_triple(name, a) {
                    self.errors.push(UrdfError::BadNumbers {
                        owner: owner.clone(),
                        element: self.path(name),
                        attr: a.to_owned(),
                        value: value.to_owned(),
                    });
                } else {
                    self.errors.push(UrdfError::NotANumber {
                        owner: owner.clone(),
                        element: self.path(name),
                        attr: a.to_owned(),
                        value: value.to_owned(),
                    });
                }
            }
            if name == "mesh" && in_shape && attr(attrs, "filename").is_none() {
                let path = self.path(name);
                self.warn(
                    at,
                    format!(
                        "{owner}: {path} has no filename; ignored: the dynamics does not read \
                         visual or collision content"
                    ),
                );
            }
        }
        if in_shape || matches!(role, Role::Shape | Role::Geometry | Role::Skipped) {
            return;
        }
        if role == Role::Leaf && attr(attrs, "quat_xyzw").is_some() && self.urdf_version < (1, 1) {
            self.errors.push(UrdfError::IgnoredQuaternion {
                owner: owner.clone(),
                element: self.path(name),
            });
        }
        let missing: Vec<&str> = required_attributes(role, name)
            .iter()
            .copied()
            .filter(|r| attr(attrs, r).is_none())
            .collect();
        if !missing.is_empty() {
            let place = self.place(at);
            let element = match role {
                Role::Link | Role::Joint => format!("a <{name}>"),
                _ => format!("{owner}: <{}>", self.path(name)),
            };
            self.errors.push(UrdfError::Xml(format!(
                "{place}: {element} has no {} attribute{}",
                missing.join(", "),
                if missing.len() > 1 { "s" } else { "" }
            )));
        }
        for &(a, value) in attrs {
            if !is_name_attribute(name, a) {
                continue;
            }
            let text = decoded(value).unwrap_or_else(|| value.to_string());
            if let Some(c) = text.chars().find(|&c| crate::input::is_hidden(c)) {
                let place = self.place(at);
                self.errors.push(UrdfError::Xml(format!(
                    "{place}: <{name}> {a}=\"{}\" has the character U+{:04X}, which a terminal \
                     does not show as itself (a control or text-direction character): names \
                     must be printable",
                    text.escape_debug(),
                    u32::from(c)
                )));
            }
        }
        // A quaternion (URDF 1.1): four numbers, not all zero, and not beside an rpy; written
        // normalised into the document urdf-rs reads (which would take it as given).
        let mut quaternion = None;
        if role == Role::Leaf
            && name == "origin"
            && let Some(raw) = attr(attrs, "quat_xyzw")
        {
            let place = self.place(at);
            let values: Option<Vec<f64>> = decoded(raw).and_then(|v| {
                v.split_whitespace()
                    .map(|t| t.parse::<f64>().ok())
                    .collect()
            });
            let norm = values
                .as_ref()
                .map(|v| v.iter().fold(0.0f64, |m, x| m.max(x.abs())))
                .filter(|m| m.is_finite() && *m > 0.0);
            match (values, norm) {
                _ if attr(attrs, "rpy").is_some() => self.errors.push(UrdfError::Xml(format!(
                    "{place}: {owner}: <{}> has both rpy and quat_xyzw: give one orientation",
                    self.path(name)
                ))),
                (Some(v), Some(scale)) if v.len() == 4 && v.iter().all(|x| x.is_finite()) => {
                    let u: Vec<f64> = v.iter().map(|x| x / scale).collect();
                    let n = u.iter().map(|x| x * x).sum::<f64>().sqrt();
                    quaternion = Some(
                        u.iter()
                            .map(|x| format!("{:?}", x / n))
                            .collect::<Vec<_>>()
                            .join(" "),
                    );
                }
                _ => self.errors.push(UrdfError::Xml(format!(
                    "{place}: {owner}: <{}> quat_xyzw=\"{raw}\" is not four finite numbers \
                     x y z w, not all zero",
                    self.path(name)
                ))),
            }
        }
        let parent = self.stack.last().map_or(Role::Robot, |o| o.role);
        let known = known_attributes(role, name, parent);
        self.out.push('<');
        self.out.push_str(name);
        for &(a, value) in attrs {
            if a == "quat_xyzw"
                && let Some(q) = &quaternion
            {
                push_attribute(&mut self.out, a, q);
            } else if known.contains(&a) {
                push_attribute(&mut self.out, a, value);
            } else if !is_namespaced(a) {
                let element = if matches!(role, Role::Leaf | Role::Inertial) {
                    format!("{owner}: <{}>", self.path(name))
                } else {
                    format!("<{name}>")
                };
                self.warn(
                    at,
                    format!("{element}: attribute '{a}' is not URDF's; ignored"),
                );
            }
        }
        self.out.push('>');
    }

    /// Closes an element: writes its end tag if it was kept, and checks a joint once all of it
    /// has been seen.
    fn end(&mut self, open: &Open<'_>) {
        if !matches!(open.role, Role::Shape | Role::Geometry | Role::Skipped)
            && !self
                .stack
                .iter()
                .any(|o| matches!(o.role, Role::Shape | Role::Geometry))
        {
            self.out.push_str("</");
            self.out.push_str(open.name);
            self.out.push('>');
        }
        if open.role != Role::Joint {
            return;
        }
        let joint = open.ident;
        for role in ["parent", "child"] {
            if !open.kept.contains(&role) {
                self.errors.push(UrdfError::Xml(format!(
                    "joint '{joint}' has no <{role}> element"
                )));
            }
        }
        match open.joint_type {
            "revolute" | "continuous" | "prismatic" | "fixed" | "floating" | "planar"
            | "spherical" => {}
            "" => self.errors.push(UrdfError::Xml(format!(
                "joint '{joint}' has no type attribute"
            ))),
            kind => self.errors.push(UrdfError::UnsupportedJoint {
                joint: joint.to_owned(),
                kind: kind.to_owned(),
            }),
        }
        if matches!(open.joint_type, "revolute" | "prismatic") && !open.kept.contains(&"limit") {
            self.errors.push(UrdfError::MissingLimit {
                joint: joint.to_owned(),
                kind: open.joint_type.to_owned(),
            });
        }
    }
}

/// Scans a document: the dynamics document and the warnings, or the errors in document order
/// (a structural error stops the scan).
pub(super) fn scan(xml: &str) -> Result<Scanned, Vec<UrdfError>> {
    let mut s = Scan {
        xml,
        errors: Vec::new(),
        warnings: Vec::new(),
        out: String::with_capacity(xml.len() / 2),
        stack: Vec::new(),
        urdf_version: (1, 0),
    };
    let mut seen_root = false;
    let mut tags = Tags::new(xml);
    let fail = |mut s: Scan<'_>, at: usize, what: String| {
        let place = s.place(at);
        s.errors.push(UrdfError::Xml(format!("{place}: {what}")));
        Err(s.errors)
    };
    while let Some(token) = tags.next() {
        match token {
            Token::Start { name, attrs, empty } => {
                let at = tags.start;
                let twice = (0..attrs.len())
                    .find(|&k| attrs[..k].iter().any(|(b, _)| *b == attrs[k].0))
                    .map(|k| attrs[k].0);
                if let Some(a) = twice {
                    return fail(s, at, format!("<{name}> has the attribute '{a}' twice"));
                }
                let depth = s.stack.len();
                if depth >= MAX_NESTING {
                    return fail(
                        s,
                        at,
                        format!("<{name}> is nested more than {MAX_NESTING} elements deep"),
                    );
                }
                if depth == 0 {
                    if seen_root {
                        return fail(
                            s,
                            at,
                            format!(
                                "a second document element <{name}> after </robot>: a URDF has \
                                 one"
                            ),
                        );
                    }
                    seen_root = true;
                    if name != "robot" {
                        s.errors.push(UrdfError::Xml(format!(
                            "the document element is <{name}>, not <robot>"
                        )));
                        return Err(s.errors);
                    }
                    s.urdf_version = version(attr(&attrs, "version"));
                }
                let role = s.role(name, at);
                s.start(name, &attrs, role, at);
                let open = Open {
                    name,
                    role,
                    at,
                    ident: attr(&attrs, "name").unwrap_or(""),
                    joint_type: attr(&attrs, "type").unwrap_or(""),
                    kept: Vec::new(),
                };
                if empty {
                    s.end(&open);
                } else {
                    s.stack.push(open);
                }
            }
            Token::End(name) => {
                if let Some(open) = s.stack.last()
                    && open.name != name
                {
                    let (l, c) = line_col(xml, open.at);
                    let what = format!(
                        "</{name}> does not close <{}> (opened at line {l}, column {c})",
                        open.name
                    );
                    return fail(s, tags.start, what);
                }
                if let Some(open) = s.stack.pop() {
                    s.end(&open);
                }
            }
        }
    }
    if tags.stuck.is_none()
        && let Some(open) = s.stack.last()
    {
        let (at, what) = (open.at, format!("<{}> is never closed", open.name));
        return fail(s, at, what);
    }
    if let Some(at) = tags.stuck {
        // Markup the scan cannot read is not well-formed XML; saying so here also keeps
        // whatever follows it (e.g. deep nesting) from urdf-rs.
        let excerpt: String = xml[at..].chars().take(24).collect();
        let what = format!("not well-formed XML at '{}'", excerpt.escape_debug());
        return fail(s, at, what);
    }
    if s.errors.is_empty() {
        Ok(Scanned {
            xml: s.out,
            warnings: s.warnings,
        })
    } else {
        Err(s.errors)
    }
}
