use glam::{DAffine3, DVec3};

/// The most movable joints a [`Robot`] may have (solver buffers live on the stack).
pub const MAX_DOF: usize = 16;

/// What a joint does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the joint axis (URDF `revolute` or `continuous`).
    Revolute,
    /// Translation along the joint axis (URDF `prismatic`).
    Prismatic,
}

/// Closed joint range `[lower, upper]` (radians or metres). A `continuous` joint has infinite
/// bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Lowest allowed value.
    pub lower: f64,
    /// Highest allowed value.
    pub upper: f64,
}

impl Limits {
    /// Whether `value` lies in the closed range.
    #[inline]
    pub fn contains(&self, value: f64) -> bool {
        self.lower <= value && value <= self.upper
    }

    /// `value` clamped into the range.
    #[inline]
    pub fn clamp(&self, value: f64) -> f64 {
        value.clamp(self.lower, self.upper)
    }
}

/// Axis of a joint in its own frame, with the two common cases kept exact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Axis {
    /// `+z` or `-z` (sign ±1), the modified-DH case.
    Z(f64),
    /// `+x` or `-x` (sign ±1).
    X(f64),
    /// Any other unit vector.
    General(DVec3),
}

impl Axis {
    pub(crate) fn from_unit(v: DVec3) -> Self {
        if v.x == 0.0 && v.y == 0.0 && v.z.abs() == 1.0 {
            Axis::Z(v.z)
        } else if v.y == 0.0 && v.z == 0.0 && v.x.abs() == 1.0 {
            Axis::X(v.x)
        } else {
            Axis::General(v)
        }
    }

    pub(crate) fn vector(&self) -> DVec3 {
        match *self {
            Axis::Z(s) => DVec3::new(0.0, 0.0, s),
            Axis::X(s) => DVec3::new(s, 0.0, 0.0),
            Axis::General(v) => v,
        }
    }
}

/// A movable joint of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub(crate) name: String,
    pub(crate) kind: JointKind,
    pub(crate) origin: DAffine3,
    pub(crate) axis: Axis,
    pub(crate) limits: Limits,
    pub(crate) max_velocity: f64,
    pub(crate) effort: f64,
    pub(crate) child_link: String,
}

impl Joint {
    /// URDF joint name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Revolute or prismatic.
    pub fn kind(&self) -> JointKind {
        self.kind
    }
    /// Pose of the joint frame (at zero joint value) in the previous joint frame (or the base
    /// frame for the first joint), fixed joints in between folded in.
    pub fn origin(&self) -> DAffine3 {
        self.origin
    }
    /// Unit axis in the joint frame.
    pub fn axis(&self) -> DVec3 {
        self.axis.vector()
    }
    /// Joint range.
    pub fn limits(&self) -> Limits {
        self.limits
    }
    /// URDF velocity limit (stored, not enforced by this crate).
    pub fn max_velocity(&self) -> f64 {
        self.max_velocity
    }
    /// URDF effort limit (stored, unused).
    pub fn effort(&self) -> f64 {
        self.effort
    }
    /// The link this joint moves.
    pub fn child_link(&self) -> &str {
        &self.child_link
    }
}

/// The frame a piece of geometry rides on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FrameRef {
    /// The world: never moves (e.g. the IRB 14000 torso).
    World,
    /// The robot base (the parent link of the first movable joint).
    Base,
    /// The frame after movable joint `k` (0-based), i.e. modified-DH frame `k + 1`.
    Joint(usize),
}

/// Simple shapes of collision and visual geometry.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Box with full edge lengths along the local axes.
    Box {
        /// Full size (x, y, z).
        size: DVec3,
    },
    /// Cylinder along local z, centred.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length along z.
        length: f64,
    },
    /// Capsule along local z, centred (length of the cylindrical part).
    Capsule {
        /// Radius.
        radius: f64,
        /// Length of the straight part along z.
        length: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A mesh file, kept by name only (nothing here loads meshes).
    Mesh {
        /// File name as written in the URDF.
        filename: String,
        /// Scale.
        scale: DVec3,
    },
}

/// A collision shape attached to a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Collider {
    /// URDF `<collision name>` (the link name with an index if unnamed).
    pub name: String,
    /// The link that holds it.
    pub link: String,
    /// The frame it rides on.
    pub frame: FrameRef,
    /// Its pose in that frame.
    pub offset: DAffine3,
    /// Its shape.
    pub geometry: Geometry,
}

/// A visual shape attached to a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// URDF `<visual name>`, if any.
    pub name: Option<String>,
    /// The link that holds it.
    pub link: String,
    /// The frame it rides on.
    pub frame: FrameRef,
    /// Its pose in that frame.
    pub offset: DAffine3,
    /// Its shape.
    pub geometry: Geometry,
    /// RGBA colour from its material (resolved through the robot's named materials).
    pub rgba: Option<[f64; 4]>,
}

/// A link of the chain and where it sits.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF link name.
    pub name: String,
    /// The frame it rides on.
    pub frame: FrameRef,
    /// Its pose in that frame (fixed joints folded in).
    pub offset: DAffine3,
}

/// An immutable serial-chain robot. Build it with [`Robot::from_urdf_str`].
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) joints: Vec<Joint>,
    pub(crate) base: DAffine3,
    pub(crate) tool: DAffine3,
    pub(crate) links: Vec<Link>,
    pub(crate) colliders: Vec<Collider>,
    pub(crate) visuals: Vec<Visual>,
}

impl Robot {
    /// URDF robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }
    /// Movable joints in chain order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// Index of a movable joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    /// World pose of the base frame.
    pub fn base(&self) -> DAffine3 {
        self.base
    }
    /// Tool (end-effector) pose in the last joint frame.
    pub fn tool(&self) -> DAffine3 {
        self.tool
    }
    /// Links in chain order (root first).
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// Collision shapes, links in chain order, each link's shapes in document order.
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }
    /// Index of a collider by name.
    pub fn collider_index(&self, name: &str) -> Option<usize> {
        self.colliders.iter().position(|c| c.name == name)
    }
    /// Visual shapes.
    pub fn visuals(&self) -> &[Visual] {
        &self.visuals
    }
    /// Joint limits in chain order.
    pub fn limits(&self) -> impl Iterator<Item = Limits> + '_ {
        self.joints.iter().map(|j| j.limits)
    }
    /// Whether every value of `q` lies within its joint's limits (and `q` has the right length).
    pub fn within_limits(&self, q: &[f64]) -> bool {
        q.len() == self.dof()
            && self
                .joints
                .iter()
                .zip(q)
                .all(|(j, &v)| j.limits.contains(v))
    }

    /// The same robot with another world pose of its base.
    ///
    /// URDF `rpy` can only express rotations; a robot description whose base matrix is not
    /// exactly orthonormal (the paper's IRB 14000 arm mounts are rounded to four decimals) keeps
    /// it verbatim this way. Geometry attached to [`FrameRef::World`] does not move.
    pub fn with_base(mut self, base: DAffine3) -> Result<Self, crate::RobotError> {
        let values = base.matrix3.to_cols_array();
        if let Some(&value) = values
            .iter()
            .chain(base.translation.as_ref())
            .find(|v| !v.is_finite())
        {
            return Err(crate::RobotError::NonFinite {
                element: "base transform".into(),
                value,
            });
        }
        self.base = base;
        Ok(self)
    }

    /// The same robot with joint `index`'s range replaced (a bounded range for a `continuous`
    /// joint, say).
    ///
    /// # Errors
    /// [`crate::RobotError::InvalidLimits`] for a non-finite or inverted range, or an index
    /// beyond the joints (named `#index`).
    pub fn with_limits(mut self, index: usize, limits: Limits) -> Result<Self, crate::RobotError> {
        let Some(joint) = self.joints.get_mut(index) else {
            return Err(crate::RobotError::InvalidLimits {
                joint: format!("#{index}"),
                lower: limits.lower,
                upper: limits.upper,
            });
        };
        if !(limits.lower.is_finite() && limits.upper.is_finite() && limits.lower <= limits.upper) {
            return Err(crate::RobotError::InvalidLimits {
                joint: joint.name.clone(),
                lower: limits.lower,
                upper: limits.upper,
            });
        }
        joint.limits = limits;
        Ok(self)
    }

    /// The same robot with other colliders (boxes fitted to meshes, say), in place of the
    /// URDF's.
    pub fn with_colliders(mut self, colliders: Vec<Collider>) -> Self {
        self.colliders = colliders;
        self
    }
}
