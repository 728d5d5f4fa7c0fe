use geometry::Obstacle;
use gym::{BoxSpace, GoalEnv, GoalObs, GoalSpaces, GymError, Step};
use kinematics::Robot;
use kinematics::glam::DVec3;
use robots::{EnvSpec, RobotPackage};

use crate::arm::{Arm, Move, f64x3};
use crate::task::{GOAL_DIM, MAX_EPISODE_STEPS, ReachTask};
use crate::{
    Cause, CommandVerdict, EnvDescriptor, EnvError, EnvOptions, EnvState, ReachConfig, ReachInfo,
};

/// The reach environment: an [`Arm`] and a [`ReachTask`], composed as the paper's code steps.
#[derive(Debug, Clone)]
pub struct ReachEnv {
    package: RobotPackage,
    spec: EnvSpec,
    config: ReachConfig,
    arm: Arm,
    task: ReachTask,
}

impl ReachEnv {
    /// A reach environment for `package` (any robot with a reach spec).
    ///
    /// # Errors
    /// The spec lacks the environment, the colliders are unsupported, or a setting is unusable.
    pub fn new(package: RobotPackage, mut config: ReachConfig) -> Result<Self, EnvError> {
        let mut spec = package.spec.env(config.env)?.clone();
        // A random obstacle comes with swept checks (documented clamp): a step must not jump
        // through it between two trajectory samples.
        if spec.random_obstacle.is_some() {
            config.swept_collision_check = true;
        }
        if !(config.action_step_factor.is_finite() && config.action_step_factor > 0.0) {
            return Err(EnvError::InvalidConfig {
                field: "action_step_factor",
                reason: "must be finite and positive",
            });
        }
        let arm = Arm::new(
            package.robot.clone(),
            &package.spec.self_pairs,
            &config,
            &spec.home,
        )?
        .with_fixed_axes(spec.fixed_axes)?;
        let max_steps = config.max_episode_steps.unwrap_or(spec.max_episode_steps);
        if !(1..=MAX_EPISODE_STEPS).contains(&max_steps) {
            return Err(EnvError::InvalidConfig {
                field: "max_episode_steps",
                reason: "must be 1 to 10000 (MAX_EPISODE_STEPS)",
            });
        }
        if let Some(penalty) = config.failure_penalty {
            if !(penalty.is_finite() && penalty >= 0.0) {
                return Err(EnvError::InvalidConfig {
                    field: "failure_penalty",
                    reason: "must be finite and not negative",
                });
            }
            // The configured penalty replaces the spec's ([`ReachEnv::spec`] reports it).
            spec.failure_penalty = f64::from(penalty);
        }
        let task = ReachTask::new(&spec, config.action_step_factor, max_steps);
        Ok(Self {
            package,
            spec,
            config,
            arm,
            task,
        })
    }

    /// A reach environment for one of the six built-in robots.
    ///
    /// # Errors
    /// An unknown id, else as [`ReachEnv::new`].
    pub fn builtin(id: &str, config: ReachConfig) -> Result<Self, EnvError> {
        Self::new(robots::builtin(id)?, config)
    }

    /// The description that rebuilds this environment ([`EnvDescriptor::build`]).
    pub fn descriptor(&self) -> EnvDescriptor {
        EnvDescriptor {
            robot: self.package.spec.id.clone(),
            env: self.config.env,
            options: EnvOptions::from_config(&self.config),
        }
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.package.robot
    }
    /// The robot package.
    pub fn package(&self) -> &RobotPackage {
        &self.package
    }
    /// This environment's part of the reach spec (with the obstacle as configured at start).
    pub fn spec(&self) -> &EnvSpec {
        &self.spec
    }
    /// The settings.
    pub fn config(&self) -> &ReachConfig {
        &self.config
    }
    /// The arm part: joints, IK command, the last move's trajectory, collision checks.
    pub fn arm(&self) -> &Arm {
        &self.arm
    }
    /// The task part: target, obstacle, reward, episode.
    pub fn task(&self) -> &ReachTask {
        &self.task
    }
    /// The collision model.
    pub fn collision_model(&self) -> &collision::CollisionModel {
        self.arm.collision_model()
    }
    /// The step limit in use.
    pub fn max_episode_steps(&self) -> u32 {
        self.task.max_episode_steps()
    }
    /// The obstacle as it is now.
    pub fn obstacle(&self) -> Option<&Obstacle> {
        self.task.obstacle()
    }
    /// Current joint values.
    pub fn joints(&self) -> &[f64] {
        self.arm.joints()
    }
    /// Current tool position (float32).
    pub fn achieved(&self) -> [f32; 3] {
        self.arm.achieved()
    }
    /// Current target.
    pub fn desired(&self) -> [f32; 3] {
        self.task.target()
    }
    /// Steps taken in this episode.
    pub fn elapsed_steps(&self) -> u32 {
        self.task.elapsed_steps()
    }
    /// Whether the episode has ended.
    pub fn is_done(&self) -> bool {
        self.task.is_done()
    }
    /// The joint motion of the last step, if it moved (see [`Arm::last_move`]).
    pub fn last_move(&self) -> Option<&Move> {
        self.arm.last_move()
    }

    /// The observation now.
    pub fn observation(&self) -> GoalObs {
        self.task.observe(self.arm.achieved(), self.arm.velocity())
    }

    /// A snapshot of everything that evolves during an episode.
    pub fn state(&self) -> EnvState {
        EnvState {
            joints: self.arm.joints().to_vec(),
            achieved: self.arm.achieved(),
            velocity: self.arm.velocity(),
            desired: self.task.target(),
            obstacle_centre: self.task.obstacle().map(|o| o.centre.to_array()),
            obstacle_radius: self.task.obstacle().map(|o| o.radius),
            elapsed_steps: self.task.elapsed_steps(),
            done: self.task.is_done(),
        }
    }

    /// Restores a snapshot (for replaying a recorded state, or undo).
    ///
    /// # Errors
    /// [`EnvError::InvalidState`] for joints of the wrong length, non-finite or outside their
    /// limits, or an obstacle where the environment has none; the state is then unchanged.
    pub fn set_state(&mut self, state: &EnvState) -> Result<(), EnvError> {
        if !self.robot().within_limits(&state.joints) || state.joints.iter().any(|v| !v.is_finite())
        {
            return Err(EnvError::InvalidState {
                reason: format!("joints {:?} do not fit the robot's limits", state.joints),
            });
        }
        let values = state
            .achieved
            .iter()
            .chain(&state.velocity)
            .chain(&state.desired);
        if values.clone().any(|v| !v.is_finite()) {
            return Err(EnvError::InvalidState {
                reason: "non-finite position, velocity or target".into(),
            });
        }
        let radius_ok = state
            .obstacle_radius
            .is_none_or(|r| r.is_finite() && r > 0.0);
        let obstacle = match (self.task.obstacle(), state.obstacle_centre) {
            (Some(o), Some(c)) if c.iter().all(|v| v.is_finite()) && radius_ok => {
                let c = DVec3::from_array(c);
                Some(match state.obstacle_radius {
                    Some(r) => Obstacle::sphere(c, r),
                    None => o.at(c),
                })
            }
            (None, None) => None,
            _ => {
                return Err(EnvError::InvalidState {
                    reason: "the obstacle does not match the environment".into(),
                });
            }
        };
        self.arm
            .restore(&state.joints, state.achieved, state.velocity);
        self.task
            .restore(state.desired, obstacle, state.elapsed_steps, state.done);
        Ok(())
    }

    /// Sets the target of the current episode (the paper's static-target mode requires it inside
    /// the search box too).
    ///
    /// # Errors
    /// [`EnvError::OutsideAllowedRegion`] outside the search box or non-finite; the target is then
    /// unchanged.
    pub fn set_target(&mut self, target: [f32; 3]) -> Result<(), EnvError> {
        self.task.set_target(target)
    }

    /// Moves the obstacle (E2, E3), keeping its radius. See [`ReachEnv::set_obstacle`].
    ///
    /// # Errors
    /// As [`ReachEnv::set_obstacle`].
    pub fn set_obstacle_centre(&mut self, centre: [f64; 3]) -> Result<(), EnvError> {
        self.set_obstacle(centre, None)
    }

    /// Places the obstacle: its centre inside the search box, a new radius where given. A fixed
    /// obstacle (E2) stays there in later episodes; a random one (E3) is redrawn at the next
    /// reset. An observed obstacle shows in the next observation ([`ReachEnv::observation`]).
    ///
    /// # Errors
    /// [`EnvError::NoObstacle`] in E1, [`EnvError::OutsideAllowedRegion`] outside the box or
    /// not finite, [`EnvError::InvalidObstacle`] for a radius that is not positive and finite or
    /// an obstacle that would overlap the robot where it stands; the state is then unchanged.
    pub fn set_obstacle(&mut self, centre: [f64; 3], radius: Option<f64>) -> Result<(), EnvError> {
        let o = self.task.checked_obstacle(centre, radius)?;
        let q = self.arm.joints().to_vec();
        if self.arm.overlaps(&q, &o.aabb())? {
            return Err(EnvError::InvalidObstacle {
                reason: format!(
                    "an obstacle of radius {} at {centre:?} overlaps the robot",
                    o.radius
                ),
            });
        }
        self.task.place_obstacle(o);
        Ok(())
    }

    /// The smallest distance between the robot and the episode's obstacle along the last step:
    /// over every trajectory sample of its move, or at the current joints when it did not move.
    /// `None` without an obstacle.
    ///
    /// # Errors
    /// Only on a defect of the robot model.
    pub fn last_step_clearance(&mut self) -> Result<Option<f64>, EnvError> {
        let Some(boxed) = self.task.obstacle_boxes() else {
            return Ok(None);
        };
        let mut best: Option<f64> = None;
        let mut consider = |d: Option<f64>| {
            if let Some(d) = d {
                best = Some(best.map_or(d, |b: f64| b.min(d)));
            }
        };
        if self.arm.last_move().is_some() {
            let n = self.config.timing.samples();
            let mut q = vec![0.0; self.robot().dof()];
            for i in 0..n {
                if self.arm.move_sample(i, &mut q) {
                    consider(self.arm.clearance(&q, &boxed)?);
                }
            }
        } else {
            let q = self.arm.joints().to_vec();
            consider(self.arm.clearance(&q, &boxed)?);
        }
        Ok(best)
    }

    fn info_after_reset(&self) -> ReachInfo {
        let d = crate::task::distance_f32(&self.arm.achieved(), &self.task.target());
        ReachInfo {
            is_success: d < self.task.threshold(),
            cause: None,
            position_error: d,
            command: None,
            inside_search_box: true,
            ik: None,
        }
    }

    /// Starts an episode at the home joints with a target drawn uniformly from the target box.
    /// `Some(seed)` reseeds the generator first; `None` continues its stream.
    ///
    /// # Errors
    /// Only on a defect of the robot model.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, ReachInfo), EnvError> {
        self.arm.go_to(&self.spec.home)?;
        // A random obstacle keeps clear of the tool and the whole robot at home, and of the
        // robot at its goal pose (inverse kinematics from home to the target at the home
        // orientation): an obstacle on the arm that reaches the target would make the episode
        // unsolvable (a quarter to a third of the UR3's and ABB's draws did).
        let (arm, home) = (&mut self.arm, &self.spec.home);
        let tool = f64x3(arm.achieved());
        let margin = 2.0 * self.spec.distance_threshold;
        let mut failure = None;
        let mut goal_pose: Option<Option<Vec<f64>>> = None;
        let mut clear = |o: &Obstacle, target: [f32; 3]| {
            if !crate::task::sphere_clear_of(o, tool, margin) {
                return false;
            }
            let goal = goal_pose.get_or_insert_with(|| {
                arm.evaluate_command(home, target, &[])
                    .ok()
                    .filter(|(_, verdict)| verdict.converged)
                    .map(|(q, _)| q)
            });
            let b = o.aabb();
            let poses = std::iter::once(home.as_slice()).chain(goal.as_deref());
            for q in poses {
                match arm.overlaps(q, &b) {
                    Ok(false) => {}
                    Ok(true) => return false,
                    Err(e) => {
                        failure.get_or_insert(e);
                        return true;
                    }
                }
            }
            true
        };
        self.task.reset(seed, &mut clear)?;
        if let Some(e) = failure {
            return Err(e);
        }
        Ok((self.observation(), self.info_after_reset()))
    }

    /// The paper's reward (float32) with the episode's obstacle (see [`crate::reach_reward`]).
    ///
    /// # Errors
    /// [`EnvError::GoalLength`] for a goal that is not 3 values.
    pub fn reward(&self, achieved: &[f32], desired: &[f32]) -> Result<f32, EnvError> {
        self.task.reward(achieved, desired)
    }

    /// Solves and checks one command from joints `q` (what a step does when `p_cmd` lies inside
    /// the search box) against the episode's obstacle, without changing the episode. Returns the
    /// IK result and its verdict.
    ///
    /// # Errors
    /// `q` unusable for the robot.
    pub fn evaluate_command(
        &mut self,
        q: &[f64],
        command: [f32; 3],
    ) -> Result<(Vec<f64>, CommandVerdict), EnvError> {
        let boxes = self.task.obstacle_boxes();
        self.arm.evaluate_command(q, command, boxes.as_slice())
    }

    /// Applies an action (see the crate docs for the exact semantics).
    ///
    /// # Errors
    /// [`EnvError::InvalidAction`] (wrong length, NaN or infinity) and [`EnvError::NeedsReset`]
    /// leave the state untouched.
    pub fn step(&mut self, action: &[f32]) -> Result<Step<ReachInfo>, EnvError> {
        if self.task.is_done() {
            return Err(EnvError::NeedsReset);
        }
        let Ok(action) = <&[f32; 3]>::try_from(action) else {
            return Err(EnvError::InvalidAction {
                reason: format!("expected 3 values, got {}", action.len()),
            });
        };
        if let Some(v) = action.iter().find(|v| !v.is_finite()) {
            return Err(EnvError::InvalidAction {
                reason: format!("{v} is not finite"),
            });
        }
        let command = self.task.command_for(self.arm.achieved(), action);
        let inside = self.task.allows(command);
        let (verdict, failure) = if inside {
            let boxes = self.task.obstacle_boxes();
            let v = self.arm.command(command, boxes.as_slice())?;
            (Some(v), v.cause())
        } else {
            self.arm.stay();
            (None, Some(Cause::OutOfSearchBox))
        };
        let p = self.arm.achieved();
        let end = self.task.end_step(p, failure);
        // The paper's reward; E3 also charges a failed step (E1 and E2 charge nothing).
        let reward = self.task.reward(&p, &self.task.target())? - self.task.penalty(end.cause);
        Ok(Step {
            obs: self.observation(),
            reward,
            terminated: end.terminated,
            truncated: end.truncated,
            info: ReachInfo {
                is_success: end.terminated,
                cause: end.cause,
                position_error: end.position_error,
                command: Some(command),
                inside_search_box: inside,
                ik: verdict,
            },
        })
    }
}

impl GoalEnv for ReachEnv {
    type Info = ReachInfo;

    fn spaces(&self) -> GoalSpaces {
        GoalSpaces {
            action: BoxSpace::uniform(3, -1.0, 1.0),
            // Declared as the paper's env declares them; values are not clipped (positions are
            // below 1 m, velocities far below 1 m/s).
            observation: BoxSpace::uniform(self.task.observation_dim(), -1.0, 1.0),
            goal: BoxSpace::uniform(GOAL_DIM, -1.0, 1.0),
        }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, ReachInfo), GymError> {
        Ok(ReachEnv::reset(self, seed)?)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step<ReachInfo>, GymError> {
        Ok(ReachEnv::step(self, action)?)
    }

    /// The step's reward for other goals; with the step's `info`, a failed step keeps its
    /// failure penalty (E3).
    fn compute_reward(
        &self,
        achieved: &[f32],
        desired: &[f32],
        info: Option<&ReachInfo>,
    ) -> Result<f32, GymError> {
        let penalty = self.task.penalty(info.and_then(|i| i.cause));
        Ok(self.reward(achieved, desired)? - penalty)
    }

    fn compute_reward_observed(
        &self,
        observation: &[f32],
        achieved: &[f32],
        desired: &[f32],
    ) -> Result<f32, GymError> {
        if !self.task.observes_obstacle() {
            return Ok(self.reward(achieved, desired)?);
        }
        // The transition's own obstacle, as it was observed.
        let obstacle = self.task.observed_obstacle(observation).ok_or_else(|| {
            GymError::Env(format!(
                "an observation of {} values carries no obstacle (expected {})",
                observation.len(),
                self.task.observation_dim()
            ))
        })?;
        Ok(crate::reach_reward(
            achieved,
            desired,
            Some(&obstacle),
            self.task.threshold(),
        )?)
    }
}
