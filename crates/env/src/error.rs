use collision::CollisionError;
use gym::GymError;
use kinematics::KinematicsError;
use robots::SpecError;
use thiserror::Error;

/// Why the environment refused a call. Every refusal leaves the state untouched.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EnvError {
    /// The robot package or its spec is unusable.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The collision model could not be built.
    #[error(transparent)]
    Collision(#[from] CollisionError),
    /// A kinematics call was refused (a defect if it happens inside a step).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A configuration value is unusable.
    #[error("invalid configuration: {field} {reason}")]
    InvalidConfig {
        /// The setting.
        field: &'static str,
        /// What is wrong.
        reason: &'static str,
    },
    /// An environment description that does not parse or names something unknown.
    #[error("invalid environment description: {reason}")]
    InvalidDescriptor {
        /// What is wrong.
        reason: String,
    },
    /// The action has the wrong length or is not finite.
    #[error("invalid action: {reason}")]
    InvalidAction {
        /// What is wrong.
        reason: String,
    },
    /// A goal of the wrong length given to the reward.
    #[error("{which} has {got} values; goals have {expected}")]
    GoalLength {
        /// `"achieved"` or `"desired"`.
        which: &'static str,
        /// The goal length.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// `step` after the episode ended.
    #[error("the episode is over: call reset before stepping again")]
    NeedsReset,
    /// A target or obstacle position outside the region the task allows.
    #[error("{what} at {point:?} lies outside the search box")]
    OutsideAllowedRegion {
        /// `"target"` or `"obstacle"`.
        what: &'static str,
        /// The refused point.
        point: [f64; 3],
    },
    /// The environment has no obstacle to move (E1).
    #[error("this environment has no obstacle")]
    NoObstacle,
    /// An obstacle a caller wants to place is unusable (a radius that is not positive and
    /// finite, or a box that overlaps the robot where it stands).
    #[error("invalid obstacle: {reason}")]
    InvalidObstacle {
        /// What is wrong.
        reason: String,
    },
    /// No random obstacle clear of the target and the robot at home was drawn.
    #[error("no obstacle clear of the target and the robot at home in {draws} draws")]
    ObstaclePlacement {
        /// Draws tried.
        draws: u32,
    },
    /// A state to restore is inconsistent with the robot.
    #[error("invalid state: {reason}")]
    InvalidState {
        /// What is wrong.
        reason: String,
    },
}

impl From<EnvError> for GymError {
    fn from(e: EnvError) -> Self {
        match e {
            EnvError::InvalidAction { reason } => GymError::InvalidAction { reason },
            EnvError::NeedsReset => GymError::NeedsReset,
            other => GymError::Env(other.to_string()),
        }
    }
}
