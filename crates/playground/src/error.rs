//! Error types.

use eval::EvalError;
use kinematics::KinematicsError;
use policy::PolicyError;
use robots::{EnvId, SpecError};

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
    /// An environment id other than `e1`, `e2` or `e3`.
    #[error("unknown environment `{id}`; the environments are e1, e2 and e3")]
    UnknownEnv {
        /// The id asked for.
        id: String,
    },
    /// An obstacle coordinate is NaN or infinite.
    #[error("the obstacle must be three finite numbers (metres), got {0:?}")]
    NonFiniteObstacle([f64; 3]),
    /// The environment shown has no obstacle to move (E1).
    #[error("{env} has no obstacle (switch to e2 or e3)")]
    NoObstacle {
        /// The environment shown.
        env: EnvId,
    },
    /// An obstacle radius that is not a finite number in `(0, max]` metres.
    #[error("the obstacle radius must be a number above 0 and at most {max} m, got {radius}")]
    ObstacleRadius {
        /// The radius given.
        radius: f64,
        /// [`MAX_OBSTACLE_RADIUS`](crate::MAX_OBSTACLE_RADIUS).
        max: f64,
    },
    /// The paper's E2 obstacle has one size: its policies were trained with it.
    #[error(
        "the obstacle of {env} has a fixed size (its policies were trained with it); e3 draws sizes"
    )]
    FixedObstacleSize {
        /// The environment shown.
        env: EnvId,
    },
    /// A policy file that cannot be loaded: not JSON, weights that are truncated or do not fit
    /// the network, an environment that cannot be rebuilt.
    #[error("policy `{id}` cannot be loaded: {source}")]
    PolicyLoad {
        /// The policy (`ur3/e1/td3`).
        id: String,
        /// What went wrong.
        #[source]
        source: EvalError,
    },
    /// A policy trained for another robot or environment than the one shown.
    #[error("policy `{id}` was trained for {robot} in {env}, not for {shown_robot} in {shown_env}")]
    PolicyMismatch {
        /// The policy.
        id: String,
        /// The robot it was trained for.
        robot: String,
        /// The environment it was trained in.
        env: EnvId,
        /// The robot shown.
        shown_robot: String,
        /// The environment shown.
        shown_env: EnvId,
    },
    /// No shipped policy of this algorithm for the robot and environment.
    #[error("no policy `{algo}` for {robot} in {env}; {}", listed(.available))]
    UnknownPolicy {
        /// The algorithm asked for.
        algo: String,
        /// The robot shown.
        robot: String,
        /// The environment shown.
        env: EnvId,
        /// The algorithms there are.
        available: Vec<String>,
    },
    /// A call that needs a policy while none is loaded (IK mode, or none for this robot and
    /// environment).
    #[error("no policy is loaded for {robot} in {env}")]
    NoPolicy {
        /// The robot shown.
        robot: String,
        /// The environment shown.
        env: EnvId,
    },
    /// The policy or the environment refused a step while planning (a bug: planning starts
    /// from states the environment accepts).
    #[error("planning failed: {0}")]
    Plan(#[source] EvalError),
    /// The policy manifest (`policies/manifest.json`) does not parse.
    #[error("the policy manifest is not valid: {reason}")]
    Manifest {
        /// What the parser said.
        reason: String,
    },
    /// A mode other than `policy` or `ik`.
    #[error("unknown mode `{mode}`; the modes are policy and ik")]
    UnknownMode {
        /// The mode asked for.
        mode: String,
    },
    /// A success-map slice height outside the target box.
    #[error("the success map's slice z = {z} lies outside the target box ({min} to {max} m)")]
    SliceOutsideTargetBox {
        /// The height asked for.
        z: f64,
        /// The target box's lowest z.
        min: f64,
        /// The target box's highest z.
        max: f64,
    },
    /// A comparison side other than `policy` or `planner`.
    #[error("unknown side `{side}`; the sides are policy and planner")]
    UnknownSide {
        /// The side asked for.
        side: String,
    },
    /// The classical planner's scene cannot be built for this robot (colliders it cannot use).
    #[error("the planner cannot take this robot: {0}")]
    CompareSetup(#[source] planner::SceneError),
    /// A call that needs the policy's plan while there is none (the joints were set by hand).
    #[error("there is no plan to compare: move the target to let the policy plan")]
    NoPlan,
    /// Playing a comparison that was not made for the scene shown (or was made before the
    /// target, the obstacle or the plan changed).
    #[error("no comparison of this scene: press Compare first")]
    NoComparison,
    /// Playing the planner's path when it found none.
    #[error("RRT-Connect found no path here: {reason}")]
    NoPlannerPath {
        /// What the planner said.
        reason: String,
    },
    /// An episode count of zero or beyond [`MAX_EPISODES`](crate::plan::MAX_EPISODES).
    #[error("the number of episodes must be 1 to {max}, got {episodes}")]
    EpisodeCount {
        /// Episodes asked for.
        episodes: usize,
        /// The most allowed.
        max: usize,
    },
}

/// "there are: td3, sac" or "there are none".
fn listed(available: &[String]) -> String {
    if available.is_empty() {
        "there are none".to_owned()
    } else {
        format!("there are: {}", available.join(", "))
    }
}

impl PlaygroundError {
    /// For a [`PolicyLoad`](Self::PolicyLoad) error, the file it is about, for messages: the
    /// weights (`weights`) when they do not fit the network (truncated, garbled, other shapes
    /// than `policy.json` describes) or are not the file it records (their SHA-256), else the metadata (`json`: not JSON, another format, a
    /// network or environment that cannot be built or does not fit). `None` for other errors.
    pub fn policy_file<'a>(&self, json: &'a str, weights: &'a str) -> Option<&'a str> {
        match self {
            Self::PolicyLoad {
                source:
                    EvalError::Policy(PolicyError::Weights { .. } | PolicyError::WeightsDigest { .. }),
                ..
            } => Some(weights),
            Self::PolicyLoad { .. } => Some(json),
            _ => None,
        }
    }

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
