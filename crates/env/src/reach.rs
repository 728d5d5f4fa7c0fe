use collision::{CollisionError, CollisionModel, Placement};
use gym::{BoxSpace, GoalEnv, GoalObs, GoalSpaces, GymError, Step, StepInfo};
use kinematics::glam::{DAffine3, DMat3, DVec3};
use kinematics::{KinematicsError, MAX_DOF, Robot, ik, rotation};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use robots::{EnvSpec, Obstacle, RobotPackage, SpecError};
use thiserror::Error;

use crate::{Cause, ReachConfig};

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
    /// The action has the wrong length or is not finite.
    #[error("invalid action: {reason}")]
    InvalidAction {
        /// What is wrong.
        reason: String,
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

/// The IK verdict of a step whose command was inside the search box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct IkVerdict {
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

impl IkVerdict {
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
    /// The IK verdict when it was called.
    pub ik: Option<IkVerdict>,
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
    /// The obstacle centre (E2).
    pub obstacle_centre: Option<[f64; 3]>,
    /// Steps taken in this episode.
    pub elapsed_steps: u32,
    /// The episode has ended.
    pub done: bool,
}

/// The IK target orientation exactly as the paper's env builds it each step: the home
/// quaternion `q_0` held in float32, turned into a matrix in float32 arithmetic (RoLE's
/// unnormalised "homogeneous" form), stored as float32.
pub fn paper_target_rotation(q: [f32; 4]) -> DMat3 {
    let [w, x, y, z] = q;
    let (w2, x2, y2, z2) = (w * w, x * x, y * y, z * z);
    let c = |v: f32| f64::from(v);
    DMat3::from_cols(
        DVec3::new(
            c(w2 + x2 - y2 - z2),
            c(2.0 * w * z + 2.0 * x * y),
            c(-2.0 * w * y + 2.0 * x * z),
        ),
        DVec3::new(
            c(-2.0 * w * z + 2.0 * x * y),
            c(w2 - x2 + y2 - z2),
            c(2.0 * w * x + 2.0 * y * z),
        ),
        DVec3::new(
            c(2.0 * w * y + 2.0 * x * z),
            c(-2.0 * w * x + 2.0 * y * z),
            c(w2 - x2 - y2 + z2),
        ),
    )
}

fn f32x3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

fn f64x3(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

/// `|a − b|` in float32, summed in numpy's order.
fn distance_f32(a: &[f32], b: &[f32]) -> f32 {
    let d: [f32; 3] = core::array::from_fn(|i| a[i] - b[i]);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// The reach environment.
#[derive(Debug, Clone)]
pub struct ReachEnv {
    package: RobotPackage,
    spec: EnvSpec,
    model: CollisionModel,
    config: ReachConfig,
    max_steps: u32,
    factor: f32,
    threshold: f32,
    target_rotation: DMat3,
    /// `(s[N−1] − s[N−2]) / dt` of the profile for a unit move.
    velocity_gain: f64,
    target_low: [f32; 3],
    target_high: [f32; 3],
    obstacle: Option<Obstacle>,
    /// The target generator: xoshiro256++ (portable, reproducible on every target).
    rng: Xoshiro256PlusPlus,
    q: Vec<f64>,
    p: [f32; 3],
    v: [f32; 3],
    target: [f32; 3],
    steps: u32,
    done: bool,
    frames: Vec<DAffine3>,
    placement: Placement,
}

impl ReachEnv {
    /// A reach environment for `package` (any robot with a reach spec).
    ///
    /// # Errors
    /// The spec lacks the environment, the colliders are unsupported, or a setting is unusable.
    pub fn new(package: RobotPackage, config: ReachConfig) -> Result<Self, EnvError> {
        let spec = package.spec.env(config.env)?.clone();
        let model = CollisionModel::from_package(&package)?;
        if !(config.action_step_factor.is_finite() && config.action_step_factor > 0.0) {
            return Err(EnvError::InvalidConfig {
                field: "action_step_factor",
                reason: "must be finite and positive",
            });
        }
        let timing = config.timing;
        if !(timing.duration.is_finite() && timing.duration > 0.0 && timing.rate_hz.is_finite())
            || timing.samples() < 2
        {
            return Err(EnvError::InvalidConfig {
                field: "timing",
                reason: "needs a positive duration and at least two samples",
            });
        }
        let max_steps = config.max_episode_steps.unwrap_or(spec.max_episode_steps);
        if max_steps == 0 {
            return Err(EnvError::InvalidConfig {
                field: "max_episode_steps",
                reason: "must be at least 1",
            });
        }
        let home_pose = package.robot.ee_pose(&spec.home)?;
        let q0 = rotation::quat_from_matrix(&home_pose.matrix3).map(|v| v as f32);
        let n = timing.samples();
        let (t_last, t_prev) = (timing.time(n - 1), timing.time(n - 2));
        let velocity_gain = (config.profile.position(0.0, 1.0, t_last, timing.duration)
            - config.profile.position(0.0, 1.0, t_prev, timing.duration))
            / timing.dt();
        let dof = package.robot.dof();
        let mut env = Self {
            factor: config.action_step_factor,
            threshold: spec.distance_threshold as f32,
            target_rotation: paper_target_rotation(q0),
            velocity_gain,
            target_low: f32x3(spec.target_box.min),
            target_high: f32x3(spec.target_box.max),
            obstacle: spec.obstacle,
            rng: Xoshiro256PlusPlus::seed_from_u64(0),
            q: spec.home.clone(),
            p: f32x3(home_pose.translation),
            v: [0.0; 3],
            target: f32x3(spec.target_box.centre()),
            steps: 0,
            done: false,
            frames: vec![DAffine3::IDENTITY; dof],
            placement: Placement::default(),
            max_steps,
            package,
            spec,
            model,
            config,
        };
        env.reset_to_home()?;
        Ok(env)
    }

    /// A reach environment for one of the six built-in robots.
    ///
    /// # Errors
    /// An unknown id, else as [`ReachEnv::new`].
    pub fn builtin(id: &str, config: ReachConfig) -> Result<Self, EnvError> {
        Self::new(robots::builtin(id)?, config)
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
    /// The collision model.
    pub fn collision_model(&self) -> &CollisionModel {
        &self.model
    }
    /// The step limit in use.
    pub fn max_episode_steps(&self) -> u32 {
        self.max_steps
    }
    /// The obstacle as it is now.
    pub fn obstacle(&self) -> Option<&Obstacle> {
        self.obstacle.as_ref()
    }
    /// Current joint values.
    pub fn joints(&self) -> &[f64] {
        &self.q
    }
    /// Current tool position (float32).
    pub fn achieved(&self) -> [f32; 3] {
        self.p
    }
    /// Current target.
    pub fn desired(&self) -> [f32; 3] {
        self.target
    }
    /// Steps taken in this episode.
    pub fn elapsed_steps(&self) -> u32 {
        self.steps
    }
    /// Whether the episode has ended.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// The observation now.
    pub fn observation(&self) -> GoalObs {
        GoalObs {
            observation: vec![
                self.p[0], self.p[1], self.p[2], self.v[0], self.v[1], self.v[2],
            ],
            achieved_goal: self.p.to_vec(),
            desired_goal: self.target.to_vec(),
        }
    }

    /// A snapshot of everything that evolves during an episode.
    pub fn state(&self) -> EnvState {
        EnvState {
            joints: self.q.clone(),
            achieved: self.p,
            velocity: self.v,
            desired: self.target,
            obstacle_centre: self.obstacle.map(|o| o.centre.to_array()),
            elapsed_steps: self.steps,
            done: self.done,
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
        let obstacle = match (self.obstacle, state.obstacle_centre) {
            (Some(o), Some(c)) => Some(Obstacle {
                centre: DVec3::from_array(c),
                ..o
            }),
            (None, None) => None,
            _ => {
                return Err(EnvError::InvalidState {
                    reason: "the obstacle does not match the environment".into(),
                });
            }
        };
        self.q.clone_from(&state.joints);
        self.p = state.achieved;
        self.v = state.velocity;
        self.target = state.desired;
        self.obstacle = obstacle;
        self.steps = state.elapsed_steps;
        self.done = state.done;
        Ok(())
    }

    /// Sets the target of the current episode (the paper's static-target mode requires it inside
    /// the search box too).
    ///
    /// # Errors
    /// [`EnvError::OutsideAllowedRegion`] outside the search box or non-finite; the target is then
    /// unchanged.
    pub fn set_target(&mut self, target: [f32; 3]) -> Result<(), EnvError> {
        let p = f64x3(target);
        if !p.is_finite() || !self.spec.search_box.contains(p) {
            return Err(EnvError::OutsideAllowedRegion {
                what: "target",
                point: p.to_array(),
            });
        }
        self.target = target;
        Ok(())
    }

    /// Moves the obstacle (E2). Its centre must lie inside the search box.
    ///
    /// # Errors
    /// [`EnvError::NoObstacle`] in E1, [`EnvError::OutsideAllowedRegion`] outside the box.
    pub fn set_obstacle_centre(&mut self, centre: [f64; 3]) -> Result<(), EnvError> {
        let Some(obstacle) = self.obstacle.as_mut() else {
            return Err(EnvError::NoObstacle);
        };
        let c = DVec3::from_array(centre);
        if !c.is_finite() || !self.spec.search_box.contains(c) {
            return Err(EnvError::OutsideAllowedRegion {
                what: "obstacle",
                point: centre,
            });
        }
        obstacle.centre = c;
        Ok(())
    }

    fn reset_to_home(&mut self) -> Result<(), EnvError> {
        self.q.clone_from(&self.spec.home);
        let ee = self.robot().ee_pose(&self.q)?;
        self.p = f32x3(ee.translation);
        self.v = [0.0; 3];
        self.steps = 0;
        self.done = false;
        Ok(())
    }

    /// Starts an episode at the home joints with a target drawn uniformly from the target box.
    /// `Some(seed)` reseeds the generator first; `None` continues its stream.
    ///
    /// # Errors
    /// Only on a defect of the robot model.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, ReachInfo), EnvError> {
        if let Some(seed) = seed {
            self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        }
        self.reset_to_home()?;
        self.target = core::array::from_fn(|i| {
            let (lo, hi) = (
                f64::from(self.target_low[i]),
                f64::from(self.target_high[i]),
            );
            (lo + (hi - lo) * self.rng.random::<f64>()) as f32
        });
        let d = distance_f32(&self.p, &self.target);
        Ok((
            self.observation(),
            ReachInfo {
                is_success: d < self.threshold,
                cause: None,
                position_error: d,
                command: None,
                inside_search_box: true,
                ik: None,
            },
        ))
    }

    /// The paper's reward (float32): E1 `−|a − d|`, E2 `−(|a − d| + τ / (1 + |a − p_O|))` with τ
    /// the distance threshold (0.01) and `p_O` the obstacle centre.
    pub fn reward(&self, achieved: &[f32], desired: &[f32]) -> f32 {
        let d = distance_f32(achieved, desired);
        match &self.obstacle {
            None => -d,
            Some(o) => {
                let centre = f32x3(o.centre);
                let penalty = 1.0 / (1.0 + distance_f32(achieved, &centre));
                -(d + penalty * self.threshold)
            }
        }
    }

    /// Solves and checks one command from joints `q` (what a step does when `p_cmd` lies inside
    /// the search box), without changing the episode. Returns the IK result and its verdict.
    ///
    /// # Errors
    /// `q` unusable for the robot.
    pub fn evaluate_command(
        &mut self,
        q: &[f64],
        command: [f32; 3],
    ) -> Result<(Vec<f64>, IkVerdict), EnvError> {
        let (solution, verdict) = self.solve_command(q, command)?;
        Ok((solution.theta, verdict))
    }

    /// [`ReachEnv::evaluate_command`], keeping the solver's result (its tool pose) and leaving
    /// the joint frames at the result in `self.frames`.
    fn solve_command(
        &mut self,
        q: &[f64],
        command: [f32; 3],
    ) -> Result<(ik::IkSolution, IkVerdict), EnvError> {
        let target = DAffine3 {
            matrix3: self.target_rotation,
            translation: f64x3(command),
        };
        let solution = ik::solve_with_frames(
            &self.package.robot,
            &target,
            q,
            &self.config.ik,
            &mut self.frames,
        )?;
        self.model.place_frames(
            &self.package.robot.base(),
            &self.frames,
            &mut self.placement,
        );
        let self_collision = self.model.self_collision(&self.placement)?;
        let passed = solution.converged && !solution.near_singular && !self_collision;
        let obstacle_collision = match (&self.obstacle, passed) {
            (Some(o), true) => self.model.obstacle_collision(&self.placement, &o.aabb())?,
            _ => false,
        };
        let verdict = IkVerdict {
            converged: solution.converged,
            near_singular: solution.near_singular,
            self_collision,
            obstacle_collision,
            swept_collision: None,
            accepted: passed && !obstacle_collision,
            iterations: solution.iterations,
        };
        Ok((solution, verdict))
    }

    /// The first collision along the joint trajectory from `from` to `to`, if any.
    fn swept_collision(&mut self, from: &[f64], to: &[f64]) -> Result<Option<Cause>, EnvError> {
        let timing = self.config.timing;
        let mut q = [0.0; MAX_DOF];
        let n = from.len();
        for i in 1..timing.samples() {
            let t = timing.time(i);
            for j in 0..n {
                q[j] = self
                    .config
                    .profile
                    .position(from[j], to[j], t, timing.duration);
            }
            self.package.robot.frames_into(&q[..n], &mut self.frames)?;
            self.model.place_frames(
                &self.package.robot.base(),
                &self.frames,
                &mut self.placement,
            );
            if self.model.self_collision(&self.placement)? {
                return Ok(Some(Cause::SelfCollision));
            }
            if let Some(o) = &self.obstacle
                && self.model.obstacle_collision(&self.placement, &o.aabb())?
            {
                return Ok(Some(Cause::ObstacleCollision));
            }
        }
        Ok(None)
    }

    /// Applies an action (see the crate docs for the exact semantics).
    ///
    /// # Errors
    /// [`EnvError::InvalidAction`] (wrong length, NaN or infinity) and [`EnvError::NeedsReset`]
    /// leave the state untouched.
    pub fn step(&mut self, action: &[f32]) -> Result<Step<ReachInfo>, EnvError> {
        if self.done {
            return Err(EnvError::NeedsReset);
        }
        if action.len() != 3 {
            return Err(EnvError::InvalidAction {
                reason: format!("expected 3 values, got {}", action.len()),
            });
        }
        if let Some(v) = action.iter().find(|v| !v.is_finite()) {
            return Err(EnvError::InvalidAction {
                reason: format!("{v} is not finite"),
            });
        }
        let a: [f32; 3] = core::array::from_fn(|i| action[i].clamp(-1.0, 1.0));
        let command: [f32; 3] = core::array::from_fn(|i| self.p[i] + a[i] * self.factor);
        let inside = self.spec.search_box.contains(f64x3(command));

        let mut verdict = None;
        let mut cause = if inside {
            let before = self.q.clone();
            let (solution, mut v) = self.solve_command(&before, command)?;
            if v.accepted && self.config.swept_collision_check {
                v.swept_collision = self.swept_collision(&before, &solution.theta)?;
                v.accepted = v.swept_collision.is_none();
                // The swept check used the frame buffer; restore the result's frames.
                self.package
                    .robot
                    .frames_into(&solution.theta, &mut self.frames)?;
            }
            verdict = Some(v);
            if v.accepted || !self.config.keep_state_on_rejection {
                // The paper's code drives to the IK result even when it refused it. The solver
                // left the result's joint frames in `self.frames`.
                let jacobian = self
                    .package
                    .robot
                    .jacobian_from_frames(&self.frames, &solution.ee)?;
                let mut qd = [0.0; MAX_DOF];
                for ((d, t), b) in qd.iter_mut().zip(&solution.theta).zip(&before) {
                    *d = self.velocity_gain * (t - b);
                }
                self.v = f32x3(jacobian.linear_velocity(&qd[..before.len()]));
                self.p = f32x3(solution.ee.translation);
                self.q = solution.theta;
            } else {
                self.v = [0.0; 3];
            }
            v.cause()
        } else {
            // No motion; the simulator is not stepped, so its reported velocity stays.
            Some(Cause::OutOfSearchBox)
        };

        self.steps += 1;
        let d = distance_f32(&self.p, &self.target);
        let terminated = d < self.threshold;
        let mut truncated = cause.is_some();
        if self.steps >= self.max_steps {
            truncated = true;
            cause = cause.or(Some(Cause::TimeLimit));
        }
        self.done = terminated || truncated;
        let reward = self.reward(&self.p, &self.target);
        Ok(Step {
            obs: self.observation(),
            reward,
            terminated,
            truncated,
            info: ReachInfo {
                is_success: terminated,
                cause,
                position_error: d,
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
            observation: BoxSpace::uniform(6, -1.0, 1.0),
            goal: BoxSpace::uniform(3, -1.0, 1.0),
        }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, ReachInfo), GymError> {
        Ok(ReachEnv::reset(self, seed)?)
    }

    fn step(&mut self, action: &[f32]) -> Result<Step<ReachInfo>, GymError> {
        Ok(ReachEnv::step(self, action)?)
    }

    fn compute_reward(&self, achieved: &[f32], desired: &[f32], _info: Option<&ReachInfo>) -> f32 {
        self.reward(achieved, desired)
    }
}
