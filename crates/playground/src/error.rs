//! Error types.

use kinematics::KinematicsError;
use robots::SpecError;

/// Why a playground call was refused. The state is unchanged after every error.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlaygroundError {
    /// No embedded robot has this id.
    #[error("unknown robot `{id}`; the robots are {}", robots::BUILTIN.join(", "))]
    UnknownRobot {
        /// The id asked for.
        id: String,
    },
    /// An embedded robot failed to load (a bug: the embedded robots are tested).
    #[error("robot `{id}` failed to load: {source}")]
    Robot {
        /// The robot.
        id: String,
        /// What went wrong.
        #[source]
        source: SpecError,
    },
    /// A target coordinate is NaN or infinite.
    #[error("the target must be three finite numbers (metres), got {0:?}")]
    NonFiniteTarget([f64; 3]),
    /// A joint vector of the wrong length.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// Joints of the robot.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A joint index beyond the robot's joints.
    #[error("joint {index} does not exist; the robot has {count} joints")]
    NoSuchJoint {
        /// The index given.
        index: usize,
        /// Joints of the robot.
        count: usize,
    },
    /// A joint value is NaN or infinite.
    #[error("joint {index} must be a finite number, got {value}")]
    NonFiniteJoint {
        /// Joint index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// An animation speed that is not a finite positive number.
    #[error("the speed must be a finite number above 0, got {speed}")]
    InvalidSpeed {
        /// The speed given.
        speed: f64,
    },
    /// Forward or inverse kinematics refused the call (a bug: the playground keeps its joints
    /// inside the limits).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}

impl PlaygroundError {
    /// The loading error of robot `id`: [`UnknownRobot`](Self::UnknownRobot) for an id that is
    /// not embedded, [`Robot`](Self::Robot) otherwise.
    pub(crate) fn loading(id: &str, source: SpecError) -> Self {
        match source {
            SpecError::UnknownRobot { id } => Self::UnknownRobot { id },
            source => Self::Robot {
                id: id.to_owned(),
                source,
            },
        }
    }
}
