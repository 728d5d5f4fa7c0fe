//! One episode of a policy from the environment's current state, step by step: what the page
//! draws as a plan and then plays.

use env::{Cause, Move, ReachEnv, ReachInfo};
use gym::GoalObs;
use policy::Policy;
use serde::Serialize;

use crate::EvalError;

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The tool reached the target.
    Reached,
    /// A collider hit the obstacle.
    ObstacleCollision,
    /// Two listed colliders overlapped.
    SelfCollision,
    /// A commanded position left the search box.
    LeftSearchBox,
    /// The IK did not converge.
    IkFailed,
    /// The IK result was near a singularity.
    NearSingular,
    /// The step limit came first.
    OutOfSteps,
}

impl Outcome {
    /// The outcome of a finished step: `terminated` wins, else the cause of the truncation.
    pub fn of(terminated: bool, cause: Option<Cause>) -> Self {
        if terminated {
            return Outcome::Reached;
        }
        match cause {
            Some(Cause::ObstacleCollision) => Outcome::ObstacleCollision,
            Some(Cause::SelfCollision) => Outcome::SelfCollision,
            Some(Cause::OutOfSearchBox) => Outcome::LeftSearchBox,
            Some(Cause::IkNotConverged) => Outcome::IkFailed,
            Some(Cause::NearSingular) => Outcome::NearSingular,
            Some(Cause::TimeLimit) | None => Outcome::OutOfSteps,
        }
    }

    /// Snake-case name (`reached`, `obstacle_collision`, …).
    pub fn as_str(&self) -> &'static str {
        match self {
            Outcome::Reached => "reached",
            Outcome::ObstacleCollision => "obstacle_collision",
            Outcome::SelfCollision => "self_collision",
            Outcome::LeftSearchBox => "left_search_box",
            Outcome::IkFailed => "ik_failed",
            Outcome::NearSingular => "near_singular",
            Outcome::OutOfSteps => "out_of_steps",
        }
    }
}

/// One step of a rollout.
#[derive(Debug, Clone, PartialEq)]
pub struct RolloutStep {
    /// The observation the policy acted on.
    pub obs: GoalObs,
    /// The action (in `[-1, 1]`).
    pub action: Vec<f32>,
    /// The reward.
    pub reward: f32,
    /// The tool position after the step.
    pub achieved: [f32; 3],
    /// The joints after the step.
    pub joints: Vec<f64>,
    /// The joint motion of the step (`None` when it did not move).
    pub motion: Option<Move>,
    /// The environment's report.
    pub info: ReachInfo,
    /// The smallest distance between the robot and the obstacle along the step, over every
    /// trajectory sample of its move (m; 0 in contact; `None` without an obstacle).
    pub clearance: Option<f64>,
}

/// A finished episode.
#[derive(Debug, Clone, PartialEq)]
pub struct Rollout {
    /// The tool position and joints before the first step.
    pub start: ([f32; 3], Vec<f64>),
    /// Every step, in order.
    pub steps: Vec<RolloutStep>,
    /// How it ended.
    pub outcome: Outcome,
    /// Sum of rewards.
    pub total_reward: f64,
    /// Distance to the target after the last step (m).
    pub position_error: f32,
}

impl Rollout {
    /// Tool positions from the start through every step (the planned path).
    pub fn path(&self) -> Vec<[f32; 3]> {
        std::iter::once(self.start.0)
            .chain(self.steps.iter().map(|s| s.achieved))
            .collect()
    }

    /// The smallest clearance to the obstacle along the whole episode (m; `None` without an
    /// obstacle).
    pub fn min_clearance(&self) -> Option<f64> {
        self.steps
            .iter()
            .filter_map(|s| s.clearance)
            .reduce(f64::min)
    }
}

/// Rolls `policy` out in `env` from its current state until the episode ends, acting
/// deterministically (the environment's own step limit bounds it).
///
/// # Errors
/// [`env::EnvError::NeedsReset`] when the episode is already over; a policy failure.
pub fn rollout(policy: &Policy, env: &mut ReachEnv) -> Result<Rollout, EvalError> {
    if env.is_done() {
        return Err(env::EnvError::NeedsReset.into());
    }
    let start = (env.achieved(), env.joints().to_vec());
    let mut obs = env.observation();
    let mut steps = Vec::new();
    let mut total_reward = 0.0f64;
    loop {
        let action = policy.act(&obs)?;
        let step = env.step(&action)?;
        total_reward += f64::from(step.reward);
        let done = step.done();
        let outcome = Outcome::of(step.terminated, step.info.cause);
        let position_error = step.info.position_error;
        let clearance = env.last_step_clearance()?;
        steps.push(RolloutStep {
            obs: std::mem::replace(&mut obs, step.obs),
            action,
            reward: step.reward,
            achieved: env.achieved(),
            joints: env.joints().to_vec(),
            motion: env.last_move().cloned(),
            info: step.info,
            clearance,
        });
        if done {
            return Ok(Rollout {
                start,
                steps,
                outcome,
                total_reward,
                position_error,
            });
        }
    }
}
