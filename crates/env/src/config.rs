use std::fmt;

use kinematics::IkConfig;
use kinematics::trajectory::{Profile, Timing};
use robots::EnvId;

/// Settings of a reach environment. [`ReachConfig::paper`] is the paper's code as its published
/// runs used it (step factor 0.04); the options beyond the paper are off there.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachConfig {
    /// E1 (no obstacle) or E2 (obstacle).
    pub env: EnvId,
    /// Metres of commanded tool displacement per unit action and axis (0.04 in the paper's runs;
    /// 0.01 in its repository's last commit).
    pub action_step_factor: f32,
    /// Joint profile of each move: LSPB (the paper's text and later code; default) or quintic
    /// (the paper's published runs).
    pub profile: Profile,
    /// Duration and sampling of each move (0.1 s at 1 kHz).
    pub timing: Timing,
    /// The IK solver (paper mode: no hemisphere check in the orientation slerp).
    pub ik: IkConfig,
    /// Check collisions at every trajectory sample, not only at the IK result.
    pub swept_collision_check: bool,
    /// A refused step leaves the joints where they were (the paper moves to the refused result).
    pub keep_state_on_rejection: bool,
    /// Episode length limit; `None` uses the reach spec's (100).
    pub max_episode_steps: Option<u32>,
    /// Subtracted from the reward of a step that fails (a collision, an IK failure, a command
    /// outside the search box); `None` uses the reach spec's (0 in the paper's E1 and E2, 1 in
    /// E3). A training recipe: the failed step still truncates the episode, so the Tables 5–6
    /// figures, which count only episodes that reach their target, are measured as in E2.
    pub failure_penalty: Option<f32>,
}

impl ReachConfig {
    /// The paper's environment.
    pub fn paper(env: EnvId) -> Self {
        Self {
            env,
            action_step_factor: 0.04,
            profile: Profile::Lspb,
            timing: Timing::default(),
            ik: IkConfig::default(),
            swept_collision_check: false,
            keep_state_on_rejection: false,
            max_episode_steps: None,
            failure_penalty: None,
        }
    }

    /// The paper's environment with every safety option on: swept collision checks, refused
    /// steps keep the robot in place, shortest-path slerp.
    pub fn safe(env: EnvId) -> Self {
        Self {
            ik: IkConfig::shortest_path(),
            swept_collision_check: true,
            keep_state_on_rejection: true,
            ..Self::paper(env)
        }
    }
}

/// Why an episode was cut short.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Cause {
    /// The commanded point left the search box (no motion).
    OutOfSearchBox,
    /// The IK did not converge.
    IkNotConverged,
    /// The IK result is near a singularity.
    NearSingular,
    /// Two listed colliders overlap.
    SelfCollision,
    /// A collider overlaps the obstacle.
    ObstacleCollision,
    /// The step limit was reached.
    TimeLimit,
}

impl Cause {
    /// Snake-case name (`out_of_search_box`, …).
    pub fn as_str(&self) -> &'static str {
        match self {
            Cause::OutOfSearchBox => "out_of_search_box",
            Cause::IkNotConverged => "ik_not_converged",
            Cause::NearSingular => "near_singular",
            Cause::SelfCollision => "self_collision",
            Cause::ObstacleCollision => "obstacle_collision",
            Cause::TimeLimit => "time_limit",
        }
    }
}

impl fmt::Display for Cause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}
