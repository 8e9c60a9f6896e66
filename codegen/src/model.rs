//! The validated kinematic tree: what the URDF front end yields and every later stage reads.
//!
//! Fixed joints are already folded away: each [`Body`] is a rigid set of URDF links moved by one
//! degree-of-freedom joint (or the fixed root), carrying the inertial parts of all of its links.
//! Values are plain numbers here; the dynamics stage decides which of them become named symbols.
//!
//! Mimic joints (URDF `<mimic joint="leader" multiplier="k" offset="c"/>`) stay bodies of the
//! tree like any other degree-of-freedom joint; the coupling q_mimic = k·q_leader + c is recorded
//! beside the tree in [`Robot::mimics`], already resolved to a leader that is itself independent,
//! and the dynamics stage decides whether to apply it ([`Robot::coupling`]).

/// A pose: translation `xyz` then fixed-axis roll-pitch-yaw `rpy` (URDF convention,
/// R = Rz(yaw) · Ry(pitch) · Rx(roll)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Translation (m).
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw (rad).
    pub rpy: [f64; 3],
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        xyz: [0.0; 3],
        rpy: [0.0; 3],
    };
}

/// A step of a chain of fixed transforms, named by the URDF joint (or link) it comes from so
/// that symbolic parameters can be named after it.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPose {
    /// Name of the URDF fixed joint whose origin this is.
    pub name: String,
    /// The pose.
    pub pose: Pose,
}

/// The inertial data of one URDF link, as written there.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    /// Pose of the centre-of-mass frame in the link frame.
    pub origin: Pose,
    /// Mass (kg), finite and non-negative.
    pub mass: f64,
    /// Inertia about the centre of mass in the COM frame: ixx, ixy, ixz, iyy, iyz, izz (kg m²),
    /// positive semi-definite and satisfying the triangle inequality (unless read with
    /// [`crate::urdf::InertiaPolicy::AsGiven`], which keeps them as the file gives them).
    pub inertia: [f64; 6],
}

/// One URDF link merged into a [`Body`]: its inertial data and where its frame sits.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkPart {
    /// The URDF link name.
    pub link: String,
    /// Fixed joints from the body frame to this link's frame, outermost first (empty for the
    /// body's own link).
    pub chain: Vec<NamedPose>,
    /// The link's inertial data.
    pub inertial: Inertial,
}

/// What a degree-of-freedom joint does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Rotation about the axis, with limits (rad).
    Revolute {
        /// Lower limit (rad).
        lower: f64,
        /// Upper limit (rad).
        upper: f64,
    },
    /// Rotation about the axis without limits.
    Continuous,
    /// Translation along the axis, with limits (m).
    Prismatic {
        /// Lower limit (m).
        lower: f64,
        /// Upper limit (m).
        upper: f64,
    },
}

/// A degree-of-freedom joint: moves its body relative to the parent body.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// The URDF joint name.
    pub name: String,
    /// Revolute, continuous or prismatic.
    pub kind: JointKind,
    /// Fixed joints from the parent body's frame to the URDF parent link's frame (for a joint
    /// whose parent link was merged into its body by fixed joints), outermost first.
    pub parent_chain: Vec<NamedPose>,
    /// The joint origin in the parent link's frame.
    pub origin: Pose,
    /// The unit axis in the joint frame.
    pub axis: [f64; 3],
}

/// A rigid body of the tree: the root (index 0, fixed to the world) or the child side of one
/// degree-of-freedom joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Name of the URDF link whose frame is the body frame.
    pub name: String,
    /// Index of the parent body (`None` for the root).
    pub parent: Option<usize>,
    /// The joint that moves this body (`None` for the root). Body `k` is moved by the
    /// degree of freedom `k - 1`.
    pub joint: Option<Joint>,
    /// The links rigidly attached to this body, its own link first.
    pub parts: Vec<LinkPart>,
}

/// A mimic coupling of one degree-of-freedom joint to another: q_joint = multiplier · q_leader +
/// offset. Chains of mimics are resolved: `leader` is never itself a mimic joint, and
/// `multiplier` and `offset` are those of the composed map.
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    /// The mimicking joint.
    pub joint: String,
    /// The independent joint it follows (at the end of the chain of mimics).
    pub leader: String,
    /// The factor k of q_joint = k · q_leader + c.
    pub multiplier: f64,
    /// The offset c of q_joint = k · q_leader + c (rad or m).
    pub offset: f64,
}

/// One row of the coupling q_full = S q + s0 ([`Robot::coupling`]): full coordinate i is
/// `multiplier · q[independent] + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledCoordinate {
    /// Index of the independent coordinate it follows, in the order of
    /// [`Robot::independent_joint_names`].
    pub independent: usize,
    /// The entry of S in that column.
    pub multiplier: f64,
    /// The entry of s0.
    pub offset: f64,
}

/// A validated robot: bodies in depth-first order from the root, so that parents precede
/// children and body `k ≥ 1` carries the `k - 1`-th coordinate of q.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The URDF robot name.
    pub name: String,
    /// The bodies, root first, depth-first, children in the order the URDF lists their joints.
    pub bodies: Vec<Body>,
    /// The mimic couplings among the DOF joints, in the order of the mimicking joints in q
    /// (empty for a robot without mimic joints).
    pub mimics: Vec<Mimic>,
    /// Notes about the URDF that did not stop it from being read (for example a `<mimic>` on a
    /// fixed joint, which means nothing and is ignored); the commands print them on stderr.
    pub warnings: Vec<String>,
}

impl Robot {
    /// Number of degrees of freedom (length of q).
    pub fn dof(&self) -> usize {
        self.bodies.len() - 1
    }

    /// The DOF joints in q order.
    pub fn joints(&self) -> impl Iterator<Item = &Joint> {
        self.bodies.iter().filter_map(|b| b.joint.as_ref())
    }

    /// Names of the DOF joints in q order.
    pub fn joint_names(&self) -> Vec<String> {
        self.joints().map(|j| j.name.clone()).collect()
    }

    /// The mimic coupling of a DOF joint, if it mimics another.
    pub fn mimic(&self, joint: &str) -> Option<&Mimic> {
        self.mimics.iter().find(|m| m.joint == joint)
    }

    /// Names of the independent DOF joints (those that mimic no other), in q order: the
    /// coordinates of the coupled model.
    pub fn independent_joint_names(&self) -> Vec<String> {
        let mimics = self.mimics_by_joint();
        self.joints()
            .filter(|j| !mimics.contains_key(j.name.as_str()))
            .map(|j| j.name.clone())
            .collect()
    }

    fn mimics_by_joint(&self) -> std::collections::HashMap<&str, &Mimic> {
        self.mimics.iter().map(|m| (m.joint.as_str(), m)).collect()
    }

    /// The coupling q_full = S q + s0 from the independent coordinates q (in the order of
    /// [`Robot::independent_joint_names`]) to all DOF coordinates q_full (in q order): one row
    /// per DOF joint, an independent joint being its own row with multiplier 1 and offset 0.
    /// S has one non-zero entry per row, so the rows describe it whole.
    pub fn coupling(&self) -> Vec<CoupledCoordinate> {
        let independent: std::collections::HashMap<String, usize> = self
            .independent_joint_names()
            .into_iter()
            .enumerate()
            .map(|(k, n)| (n, k))
            .collect();
        let index = |name: &str| independent.get(name).copied();
        let mimics = self.mimics_by_joint();
        self.joints()
            .map(|j| match mimics.get(j.name.as_str()) {
                Some(m) => CoupledCoordinate {
                    independent: index(&m.leader)
                        .expect("a resolved mimic's leader is an independent DOF joint"),
                    multiplier: m.multiplier,
                    offset: m.offset,
                },
                None => CoupledCoordinate {
                    independent: index(&j.name).expect("an independent joint is listed"),
                    multiplier: 1.0,
                    offset: 0.0,
                },
            })
            .collect()
    }

    /// The body holding a URDF link and the fixed chain from the body frame to the link frame.
    pub fn find_link(&self, link: &str) -> Option<(usize, &[NamedPose])> {
        self.bodies.iter().enumerate().find_map(|(k, b)| {
            b.parts
                .iter()
                .find(|p| p.link == link)
                .map(|p| (k, p.chain.as_slice()))
        })
    }

    /// The same robot on a free-floating base that can translate (but not turn) along the
    /// world's x, y and z axes: three massless prismatic joints `base_x`, `base_y`, `base_z`
    /// inserted between the root and the rest, so that q_e = (p_x, p_y, p_z, q). This is the
    /// extended model of a rigid impact, in which the old stance foot is not pinned.
    pub fn with_floating_translation(&self) -> Robot {
        let unlimited = JointKind::Prismatic {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
        };
        let mut bodies = vec![Body {
            name: self.bodies[0].name.clone(),
            parent: None,
            joint: None,
            parts: Vec::new(),
        }];
        for (k, (name, axis)) in [
            ("base_x", [1.0, 0.0, 0.0]),
            ("base_y", [0.0, 1.0, 0.0]),
            ("base_z", [0.0, 0.0, 1.0]),
        ]
        .into_iter()
        .enumerate()
        {
            bodies.push(Body {
                name: name.to_string(),
                parent: Some(k),
                joint: Some(Joint {
                    name: name.to_string(),
                    kind: unlimited,
                    parent_chain: Vec::new(),
                    origin: Pose::IDENTITY,
                    axis,
                }),
                parts: Vec::new(),
            });
        }
        // The old root's links ride on the last base body.
        bodies[3].parts = self.bodies[0].parts.clone();
        for b in &self.bodies[1..] {
            let mut b = b.clone();
            b.parent = b.parent.map(|p| p + 3);
            bodies.push(b);
        }
        Robot {
            name: self.name.clone(),
            bodies,
            mimics: self.mimics.clone(),
            warnings: self.warnings.clone(),
        }
    }
}
