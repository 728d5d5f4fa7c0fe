//! The reach task of Parák et al. (2024) for any robot with a reach spec: bring the tool to a
//! random target inside a box, without (E1) or with (E2) a static obstacle, never colliding.
//!
//! # One step (the paper's code, `Industrial_Robotics_Gym_Env_Cls.step`)
//! 1. The action (3 values) is clipped to `[-1, 1]` and scaled by the step factor (0.04 m in the
//!    paper's runs): `p_cmd = p + a · 0.04`, in float32 as the original computes it.
//! 2. A command outside the search box (inclusive test) ends the episode: `truncated`, no motion.
//! 3. Otherwise Levenberg–Marquardt IK (paper mode) solves for the home orientation at `p_cmd`,
//!    from the current joints; the result is refused when the solver did not converge, the
//!    Jacobian is near-singular, two listed colliders overlap, or (E2) any collider overlaps the
//!    obstacle box.
//! 4. The joints move to the IK result along an LSPB profile (0.1 s at 1 kHz) — **even when it
//!    was refused**, as in the original — and a refused step is `truncated`.
//! 5. `terminated` when `|p − p_d| < 0.01`; `truncated` after 100 steps. Rewards: E1 `−|p − p_d|`,
//!    E2 `−(|p − p_d| + 0.01 / (1 + |p − p_O|))`, float32.
//!
//! The observation is `[p, v]` with `v` the tool velocity the original's simulator reports after
//! the move: the last finite difference of the commanded joint profile (`0.225 · Δθ` per second
//! for the LSPB) through the Jacobian, `v = J_P(θ*) · 0.225 · (θ* − θ_before)`. A command outside
//! the box leaves it unchanged (the simulator is not stepped).
//!
//! # Options beyond the paper ([`ReachConfig`]), off by default
//! Collisions checked at every sample of the joint trajectory (`swept_collision_check`); a refused
//! step leaves the robot where it was (`keep_state_on_rejection`); the quintic profile of the
//! paper's published runs; shortest-path slerp in the IK; targets and the obstacle set from
//! outside ([`ReachEnv::set_target`], [`ReachEnv::set_obstacle_centre`]).
//!
//! # Deviations from the original, documented
//! - Motion is kinematic: the joints reach the commanded trajectory exactly. The original's
//!   PyBullet tracks it to ≤ 1.4e-7 m for the UR3, both IRB 14000 arms and the Epson, to ≤ 3.3 mm
//!   for the IRB 120, and **not at all for the IRB 120 on its linear axis** (the carriage and the
//!   shoulder lag by centimetres under the 100 N motor force). For that robot reachlab's positions
//!   and rewards differ from the paper's recordings by millimetres to centimetres; the discrete
//!   logic (commands, box test, IK verdicts) is the same when started from the same joints.
//! - FK is the modified-DH product in float64, 1e-8–3e-8 m from the original's float32-constant
//!   closed form.
//! - Targets come from the environment's own seeded generator (the original reseeds from OS
//!   entropy at every reset); `reset(Some(seed))` makes an episode reproducible.
//! - A step after the episode ended is an error ([`EnvError::NeedsReset`]), not undefined.

//!
//! # Structure
//! [`ReachEnv`] composes an [`Arm`] (joints, the IK command, the trajectory of each move,
//! collision checks against a set of obstacle boxes) and a [`ReachTask`] (target and obstacle
//! sampling, observation, reward, episode end). Which environment it is, is data: the reach
//! spec's section and its obstacle rule ([`ObstacleRule`]). An [`EnvDescriptor`] (robot,
//! environment, [`EnvOptions`]) is what a policy file records and what rebuilds the identical
//! environment anywhere.

mod arm;
mod config;
mod descriptor;
mod error;
mod info;
mod reach;
mod task;

pub use arm::{Arm, Move, paper_target_rotation};
pub use config::{Cause, ReachConfig};
pub use descriptor::{EnvDescriptor, EnvOptions};
pub use error::EnvError;
pub use info::{CommandVerdict, EnvState, ReachInfo};
pub use reach::ReachEnv;
pub use task::{
    GOAL_DIM, MAX_EPISODE_STEPS, MAX_OBSTACLE_DRAWS, ObstacleRule, ReachTask, StepEnd, reach_reward,
};
