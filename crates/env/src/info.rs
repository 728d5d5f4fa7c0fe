use gym::StepInfo;

use crate::Cause;

/// The verdict on a commanded tool position inside the search box: what the IK and the
/// collision checks said (named apart from the playground's IK-follow verdict).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CommandVerdict {
    /// The solver reached the tolerance at every waypoint.
    pub converged: bool,
    /// The result is near a singularity.
    pub near_singular: bool,
    /// Two listed colliders overlap at the result.
    pub self_collision: bool,
    /// A collider overlaps the obstacle at the result (tested, as in the paper's code, only when
    /// the result passed the three checks before).
    pub obstacle_collision: bool,
    /// Collisions along the trajectory (only with `swept_collision_check`).
    pub swept_collision: Option<Cause>,
    /// The step was accepted.
    pub accepted: bool,
    /// The solver's iteration count (RoLE's convention).
    pub iterations: u32,
}

impl CommandVerdict {
    /// Why the step was refused, in the paper's order of checks.
    pub fn cause(&self) -> Option<Cause> {
        if !self.converged {
            Some(Cause::IkNotConverged)
        } else if self.near_singular {
            Some(Cause::NearSingular)
        } else if self.self_collision {
            Some(Cause::SelfCollision)
        } else if self.obstacle_collision {
            Some(Cause::ObstacleCollision)
        } else {
            self.swept_collision
        }
    }
}

/// What a step reports besides observation and reward.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReachInfo {
    /// `|p − p_d| < threshold` (equals `terminated`).
    pub is_success: bool,
    /// Why the episode was cut short, if it was (a failure takes precedence over the time limit).
    pub cause: Option<Cause>,
    /// `|p − p_d|` (float32, as the reward uses it).
    pub position_error: f32,
    /// The commanded tool position (`None` after a reset).
    pub command: Option<[f32; 3]>,
    /// The command lay inside the search box (the IK was called).
    pub inside_search_box: bool,
    /// The verdict on the command when the IK was called.
    pub ik: Option<CommandVerdict>,
}

impl StepInfo for ReachInfo {
    fn is_success(&self) -> bool {
        self.is_success
    }
}

/// Everything that evolves during an episode: enough to save and restore it exactly.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvState {
    /// Joint values.
    pub joints: Vec<f64>,
    /// Tool position (float32, as observed).
    pub achieved: [f32; 3],
    /// Tool velocity as observed.
    pub velocity: [f32; 3],
    /// The target.
    pub desired: [f32; 3],
    /// The episode's obstacle centre (environments with an obstacle).
    pub obstacle_centre: Option<[f64; 3]>,
    /// The episode's obstacle radius (it varies by episode in E3); `None` keeps the current one.
    pub obstacle_radius: Option<f64>,
    /// Steps taken in this episode.
    pub elapsed_steps: u32,
    /// The episode has ended.
    pub done: bool,
}
