use thiserror::Error;

/// Why a URDF document could not become a [`crate::Robot`].
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The text is not a URDF document urdf-rs can read (not XML, a missing required attribute,
    /// an unknown joint type string, a number that does not parse, …).
    #[error("not a readable URDF document: {message}")]
    Urdf {
        /// What the URDF parser said.
        message: String,
    },
    /// A file could not be read (native only).
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path that was asked for.
        path: String,
        /// What the operating system said.
        message: String,
    },
    /// The document has no `<link>`.
    #[error("the URDF has no links")]
    NoLinks,
    /// Two links or two joints share a name.
    #[error("duplicate {what} name `{name}`")]
    DuplicateName {
        /// `"link"` or `"joint"`.
        what: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint names a parent or child link that does not exist.
    #[error("joint `{joint}` names {role} link `{link}`, which does not exist")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link.
        link: String,
    },
    /// A link is the child of two joints.
    #[error("link `{link}` is the child of two joints (`{first}` and `{second}`)")]
    MultipleParents {
        /// The link.
        link: String,
        /// One parent joint.
        first: String,
        /// Another parent joint.
        second: String,
    },
    /// The joints form a cycle: no link is the root of the tree.
    #[error("the joints form a loop through link `{link}`")]
    Loop {
        /// A link on the loop.
        link: String,
    },
    /// More than one link has no parent joint.
    #[error("the URDF has several roots (`{first}` and `{second}`): links are not connected")]
    SeveralRoots {
        /// One root link.
        first: String,
        /// Another root link.
        second: String,
    },
    /// A link has two child joints: the robot is a tree, not a serial chain.
    #[error(
        "link `{link}` has several child joints ({joints:?}): only serial chains are supported"
    )]
    Branching {
        /// The link where the chain branches.
        link: String,
        /// Its child joints.
        joints: Vec<String>,
    },
    /// A joint type that this crate does not model.
    #[error(
        "joint `{joint}` has type `{kind}`, which is not supported (use revolute, continuous, prismatic or fixed)"
    )]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A number in the document is NaN or infinite.
    #[error("{element} holds a non-finite number ({value})")]
    NonFinite {
        /// Where the number sits, e.g. `joint joint_2 origin xyz`.
        element: String,
        /// The value.
        value: f64,
    },
    /// A joint's lower limit is above its upper limit.
    #[error("joint `{joint}` has lower limit {lower} above upper limit {upper}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A movable joint's axis has zero length.
    #[error("joint `{joint}` has a zero axis")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A shape has a negative or zero size.
    #[error("{element} has a non-positive size")]
    InvalidGeometry {
        /// Where the shape sits.
        element: String,
    },
    /// The tip link asked for does not exist.
    #[error("the tip link `{link}` does not exist")]
    UnknownTip {
        /// The link asked for.
        link: String,
    },
    /// The tree has several equally deep leaves: which is the tool must be said.
    #[error(
        "the robot branches into several equally deep tips ({candidates:?}): name the tip link"
    )]
    AmbiguousTip {
        /// The candidate tip links.
        candidates: Vec<String>,
    },
    /// The document exceeds a size limit (refused before it is parsed).
    #[error("the URDF has {found} {what}; at most {max} are read")]
    TooLarge {
        /// What was counted.
        what: &'static str,
        /// How many.
        found: usize,
        /// The limit.
        max: usize,
    },
    /// The document uses a construct that is refused before parsing.
    #[error("the URDF is refused: {reason}")]
    Refused {
        /// Why.
        reason: &'static str,
    },
    /// The chain has no movable joint.
    #[error("the robot has no movable joint")]
    NoMovableJoints,
    /// The chain has more movable joints than [`crate::MAX_DOF`].
    #[error("the robot has {dof} movable joints; at most {max} are supported")]
    TooManyJoints {
        /// Movable joints found.
        dof: usize,
        /// The limit.
        max: usize,
    },
}

/// Why a kinematics call (FK, Jacobian, IK) was refused. An IK solve that simply does not
/// converge is not an error: it returns an [`crate::IkSolution`] with `converged == false`.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// The joint vector has the wrong length.
    #[error("the joint vector has {got} values; the robot has {expected} joints")]
    DimensionMismatch {
        /// Joints of the robot.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {index} is not finite ({value})")]
    NonFiniteJoint {
        /// Joint index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A start joint value lies outside its limits (the solver's limit revert needs a valid start).
    #[error("start joint `{joint}` = {value} lies outside its limits [{lower}, {upper}]")]
    StartOutOfLimits {
        /// The joint.
        joint: String,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// The target pose holds NaN or infinity.
    #[error("the target pose is not finite")]
    NonFiniteTarget,
    /// The solver settings are unusable.
    #[error("invalid IK settings: {reason}")]
    InvalidConfig {
        /// What is wrong.
        reason: &'static str,
    },
}
