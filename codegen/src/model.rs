//! The validated kinematic tree: what the URDF front end yields and every later stage reads.
//!
//! Fixed joints are already folded away: each [`Body`] is a rigid set of URDF links moved by one
//! degree-of-freedom joint (or the fixed root), carrying the inertial parts of all of its links.
//! Values are plain numbers here; the dynamics stage decides which of them become named symbols.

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
    /// positive semi-definite and satisfying the triangle inequality.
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

/// A validated robot: bodies in depth-first order from the root, so that parents precede
/// children and body `k ≥ 1` carries the `k - 1`-th coordinate of q.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    /// The URDF robot name.
    pub name: String,
    /// The bodies, root first, depth-first, children in the order the URDF lists their joints.
    pub bodies: Vec<Body>,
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
        }
    }
}
