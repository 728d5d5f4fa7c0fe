//! Planning with a trained policy: the policy rolled out in a copy of the environment it was
//! trained in, from where the robot is, to the target — exactly as `train eval` steps it
//! ([`eval::rollout`]: step size, episode length, thresholds, collision checks, outcomes).
//!
//! A [`Planner`] holds a policy and its environment, rebuilt from the policy file's own
//! description ([`eval::load_policy`]); [`Planner::plan`] gives a [`Plan`]: every step's
//! observation, action, reward, tool position, joints and joint motion, and the
//! [`Outcome`]. Nothing here keeps time: playing a plan is [`crate::play`]'s job.
//!
//! # Where a plan starts ([`StartState`])
//! The environment's state is joints, tool position and the observed tool velocity. A robot at
//! rest starts with zero velocity, as `reset` gives; a robot in the middle of a plan starts
//! from the end of the step it is playing, with that step's observed velocity. Every plan is a
//! new episode (step count 0).

use burn::tensor::Device;
use env::{EnvState, ReachEnv};
use eval::{EvalEpisode, Outcome, PolicyMetrics, Rollout};
use glam::DVec3;
use kinematics::Robot;
use policy::{ObservationLayout, Policy};
use robots::{EnvId, Obstacle};

use crate::PlaygroundError;

/// The most episodes [`Planner::evaluate`] runs in one call (the page stays responsive).
pub const MAX_EPISODES: usize = 10_000;

/// Where a plan starts: the environment's state at a step boundary.
#[derive(Clone, Debug, PartialEq)]
pub struct StartState {
    /// Joint values (radians; metres for prismatic joints).
    pub joints: Vec<f64>,
    /// The tool position as the environment observes it (float32).
    pub achieved: [f32; 3],
    /// The observed tool velocity (float32; zero for a robot at rest).
    pub velocity: [f32; 3],
}

impl StartState {
    /// The robot at rest at `joints` (what `reset` gives at the home joints).
    ///
    /// # Errors
    /// [`PlaygroundError::Kinematics`] for joints the robot refuses.
    pub fn at_rest(robot: &Robot, joints: &[f64]) -> Result<Self, PlaygroundError> {
        let p = robot.ee_pose(joints)?.translation;
        Ok(Self {
            joints: joints.to_vec(),
            achieved: f32x3(p),
            velocity: [0.0; 3],
        })
    }
}

/// `f64` → the environment's float32 triple.
pub fn f32x3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// The environment's float32 triple → `f64`.
pub fn f64x3(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

/// A planned episode: where it started, what it aimed at, and the policy's rollout.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Where it started.
    pub start: StartState,
    /// The target (float32, as the environment holds it).
    pub target: [f32; 3],
    /// The obstacle centre it was planned with (E2, E3).
    pub obstacle: Option<[f64; 3]>,
    /// The obstacle radius it was planned with (m).
    pub obstacle_radius: Option<f64>,
    /// Every step and the outcome.
    pub rollout: Rollout,
}

impl Plan {
    /// How the episode ends.
    pub fn outcome(&self) -> Outcome {
        self.rollout.outcome
    }

    /// Steps in the episode.
    pub fn len(&self) -> usize {
        self.rollout.steps.len()
    }

    /// Whether the plan has no steps (never: a rollout takes at least one).
    pub fn is_empty(&self) -> bool {
        self.rollout.steps.is_empty()
    }

    /// Sum of the rewards.
    pub fn reward(&self) -> f64 {
        self.rollout.total_reward
    }

    /// The tool positions from the start through every step (the planned path).
    pub fn path(&self) -> Vec<[f32; 3]> {
        self.rollout.path()
    }

    /// The distance to the target after each step (m, float32 as the reward uses it).
    pub fn distances(&self) -> Vec<f32> {
        self.rollout
            .steps
            .iter()
            .map(|s| s.info.position_error)
            .collect()
    }

    /// The reward of each step.
    pub fn rewards(&self) -> Vec<f32> {
        self.rollout.steps.iter().map(|s| s.reward).collect()
    }

    /// The state before step `step` (`step == len()` gives the state after the last step, at
    /// rest). The velocity after step `k` is what the observation of step `k + 1` holds.
    pub fn state_before(&self, step: usize) -> StartState {
        let steps = &self.rollout.steps;
        match step.checked_sub(1).and_then(|k| steps.get(k)) {
            None => self.start.clone(),
            Some(done) => StartState {
                joints: done.joints.clone(),
                achieved: done.achieved,
                velocity: steps
                    .get(step)
                    .and_then(|next| next.obs.observation.get(3..6))
                    .and_then(|v| <[f32; 3]>::try_from(v).ok())
                    .unwrap_or([0.0; 3]),
            },
        }
    }

    /// The episode as the paper's evaluation counts it.
    pub fn episode(&self, seed: u64) -> EvalEpisode {
        EvalEpisode {
            seed,
            success: self.outcome() == Outcome::Reached,
            reward: self.reward(),
            length: self.len() as u32,
            position_error: f64::from(self.rollout.position_error),
        }
    }

    /// The clearance to the obstacle after each step: the smallest distance between the robot
    /// and the obstacle over every trajectory sample of the step's move (m; 0 in contact;
    /// `None` without an obstacle).
    pub fn clearances(&self) -> Vec<Option<f64>> {
        self.rollout.steps.iter().map(|s| s.clearance).collect()
    }

    /// The smallest clearance along the whole plan (m; `None` without an obstacle).
    pub fn min_clearance(&self) -> Option<f64> {
        self.rollout.min_clearance()
    }

    /// The outcome for people: "reached in 5 steps", "obstacle collision at step 3", …
    pub fn summary(&self) -> String {
        describe(self.outcome(), self.len())
    }
}

/// An outcome after `steps` steps, for people.
pub fn describe(outcome: Outcome, steps: usize) -> String {
    let plural = if steps == 1 { "" } else { "s" };
    match outcome {
        Outcome::Reached => format!("reached in {steps} step{plural}"),
        Outcome::ObstacleCollision => format!("obstacle collision at step {steps}"),
        Outcome::SelfCollision => format!("self-collision at step {steps}"),
        Outcome::LeftSearchBox => format!("left the search box at step {steps}"),
        Outcome::IkFailed => format!("IK failed at step {steps}"),
        Outcome::NearSingular => format!("near a singularity at step {steps}"),
        Outcome::OutOfSteps => format!("out of steps ({steps})"),
    }
}

/// A trained policy and the environment it was trained in (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct Planner {
    id: String,
    policy: Policy,
    /// As the policy file describes it: the obstacle where it was trained.
    env: ReachEnv,
}

impl Planner {
    /// A planner from the bytes of a policy's `policy.json` and weights; `id` names it in
    /// messages (`ur3/e1/td3`).
    ///
    /// # Errors
    /// [`PlaygroundError::PolicyLoad`]: not JSON, another format, weights that are truncated or
    /// do not fit the network, an environment that cannot be rebuilt or does not fit.
    pub fn from_bytes(
        id: &str,
        json: &str,
        weights: &[u8],
        device: &Device,
    ) -> Result<Self, PlaygroundError> {
        Self::from_bytes_for(id, json, weights, device, None)
    }

    /// [`from_bytes`](Self::from_bytes) for a robot that is not built in: the environment is
    /// rebuilt for `package` (the robot the policy names; `None`: a built-in robot).
    ///
    /// # Errors
    /// As [`from_bytes`](Self::from_bytes), and a package of another robot than the policy's.
    pub fn from_bytes_for(
        id: &str,
        json: &str,
        weights: &[u8],
        device: &Device,
        package: Option<robots::RobotPackage>,
    ) -> Result<Self, PlaygroundError> {
        let (policy, env) =
            eval::load_policy_with(json, weights, device, package).map_err(|source| {
                PlaygroundError::PolicyLoad {
                    id: id.to_owned(),
                    source,
                }
            })?;
        Ok(Self {
            id: id.to_owned(),
            policy,
            env,
        })
    }

    /// The policy's name (`ur3/e1/td3`).
    pub fn id(&self) -> &str {
        &self.id
    }

    /// The policy.
    pub fn policy(&self) -> &Policy {
        &self.policy
    }

    /// The environment as trained (plans run in copies of it).
    pub fn env(&self) -> &ReachEnv {
        &self.env
    }

    /// The robot it was trained for.
    pub fn robot_id(&self) -> &str {
        &self.env.package().spec.id
    }

    /// The environment it was trained in.
    pub fn env_id(&self) -> EnvId {
        self.env.config().env
    }

    /// Whether the policy observes the obstacle. The paper's observation (position and
    /// velocity of the tool, 6 numbers, beside the goals) does not: such a policy plans as if
    /// the obstacle were where it was trained.
    pub fn sees_obstacle(&self) -> bool {
        self.policy.meta().observation_layout.observation_dim
            > ObservationLayout::reach().observation_dim
    }

    /// Where the obstacle was during training (E2; E3 draws it every episode: `None`).
    pub fn trained_obstacle(&self) -> Option<DVec3> {
        self.env.spec().obstacle.map(|o| o.centre)
    }

    /// Whether the environment draws its obstacle every episode (E3): its policy was trained
    /// with obstacles of many places and sizes, so a plan takes the obstacle's radius too.
    pub fn random_obstacle(&self) -> bool {
        self.env.spec().random_obstacle.is_some()
    }

    /// Rolls the policy out from `start` to `target` with `obstacle` (ignored in E1; `None`
    /// keeps the environment's own). In E2 only the centre is taken (the paper's obstacle keeps
    /// its size and test box); in E3 centre and radius.
    ///
    /// # Errors
    /// [`PlaygroundError::Plan`] when the environment refuses the start (joints outside their
    /// limits, non-finite values, a radius that is not positive) or the policy fails.
    pub fn plan(
        &self,
        start: &StartState,
        target: DVec3,
        obstacle: Option<&Obstacle>,
    ) -> Result<Plan, PlaygroundError> {
        let mut env = self.env.clone();
        let (obstacle_centre, obstacle_radius) = match (env.obstacle(), obstacle) {
            (None, _) => (None, None),
            (Some(own), None) => (Some(own.centre), Some(own.radius)),
            (Some(own), Some(given)) if !self.random_obstacle() => {
                (Some(given.centre), Some(own.radius))
            }
            (Some(_), Some(given)) => (Some(given.centre), Some(given.radius)),
        };
        let radius_to_set = obstacle_radius.filter(|_| self.random_obstacle());
        let obstacle_centre = obstacle_centre.map(|c: DVec3| c.to_array());
        let target = f32x3(target);
        env.set_state(&EnvState {
            joints: start.joints.clone(),
            achieved: start.achieved,
            velocity: start.velocity,
            desired: target,
            obstacle_centre,
            obstacle_radius: radius_to_set,
            elapsed_steps: 0,
            done: false,
        })
        .map_err(|e| PlaygroundError::Plan(e.into()))?;
        let rollout = eval::rollout(&self.policy, &mut env).map_err(PlaygroundError::Plan)?;
        Ok(Plan {
            start: start.clone(),
            target,
            obstacle: obstacle_centre,
            obstacle_radius,
            rollout,
        })
    }

    /// Episode `seed` of the paper's test: the home joints (at rest) and the target its seed
    /// draws from the target box, as `reset(Some(seed))` gives them.
    ///
    /// # Errors
    /// [`PlaygroundError::Plan`] on a defect of the robot model.
    pub fn episode_start(&self, seed: u64) -> Result<(StartState, DVec3), PlaygroundError> {
        let mut env = self.env.clone();
        env.reset(Some(seed))
            .map_err(|e| PlaygroundError::Plan(e.into()))?;
        let start = StartState {
            joints: env.joints().to_vec(),
            achieved: env.achieved(),
            velocity: [0.0; 3],
        };
        Ok((start, f64x3(env.desired())))
    }

    /// The paper's Tables 5–6 test, as `train eval --episodes n --seed s` runs it:
    /// [`eval::evaluate`] in a fresh copy of the environment as trained (the obstacle where it
    /// was trained, whatever the page shows).
    ///
    /// # Errors
    /// [`PlaygroundError::EpisodeCount`] for 0 or more than [`MAX_EPISODES`];
    /// [`PlaygroundError::Plan`] when a step fails (a bug).
    pub fn evaluate(
        &self,
        episodes: usize,
        seed: u64,
    ) -> Result<(PolicyMetrics, Vec<EvalEpisode>), PlaygroundError> {
        if !(1..=MAX_EPISODES).contains(&episodes) {
            return Err(PlaygroundError::EpisodeCount {
                episodes,
                max: MAX_EPISODES,
            });
        }
        let mut env = self.env.clone();
        eval::evaluate(&self.policy, &mut env, episodes, seed).map_err(PlaygroundError::Plan)
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    const E1_JSON: &str = include_str!("../../../pretrained/ur3/e1/td3/policy.json");
    const E1_WEIGHTS: &[u8] = include_bytes!("../../../pretrained/ur3/e1/td3/actor.bpk");
    const E2_JSON: &str = include_str!("../../../pretrained/ur3/e2/ddpg/policy.json");
    const E2_WEIGHTS: &[u8] = include_bytes!("../../../pretrained/ur3/e2/ddpg/actor.bpk");

    /// The shipped UR3 E1 TD3 policy.
    pub(crate) fn ur3_e1() -> Planner {
        Planner::from_bytes("ur3/e1/td3", E1_JSON, E1_WEIGHTS, &Device::flex()).unwrap()
    }

    /// The shipped UR3 E2 DDPG policy.
    pub(crate) fn ur3_e2() -> Planner {
        Planner::from_bytes("ur3/e2/ddpg", E2_JSON, E2_WEIGHTS, &Device::flex()).unwrap()
    }

    fn home(planner: &Planner) -> StartState {
        let env = planner.env();
        StartState::at_rest(env.robot(), &env.spec().home).unwrap()
    }

    #[test]
    fn a_plan_is_the_rollout_train_eval_steps() {
        let planner = ur3_e1();
        let (start, target) = planner.episode_start(1000).unwrap();
        assert_eq!(start, home(&planner));
        let plan = planner.plan(&start, target, None).unwrap();
        // The same episode through eval::evaluate (what `train eval` calls).
        let (_, episodes) = planner.evaluate(1, 1000).unwrap();
        assert_eq!(plan.episode(1000), episodes[0]);
        assert_eq!(plan.outcome(), Outcome::Reached);
        assert_eq!(plan.path().len(), plan.len() + 1);
        assert_eq!(plan.path()[0], start.achieved);
        assert!(plan.distances().last().unwrap() < &0.01);
        assert_eq!(plan.summary(), format!("reached in {} steps", plan.len()));
        assert_eq!(
            plan.rewards().iter().map(|&r| f64::from(r)).sum::<f64>(),
            plan.reward()
        );
    }

    #[test]
    fn plans_are_deterministic_and_resume_from_any_step() {
        let planner = ur3_e1();
        let start = home(&planner);
        let target = planner.env().spec().target_box.max;
        let plan = planner.plan(&start, target, None).unwrap();
        assert_eq!(planner.plan(&start, target, None).unwrap(), plan);
        assert!(plan.len() >= 3, "{}", plan.len());
        // Replanning from the state before step 2 (mid-episode: the robot moving) continues
        // the same plan.
        let rest = planner.plan(&plan.state_before(2), target, None).unwrap();
        assert_eq!(rest.rollout.steps[..], plan.rollout.steps[2..]);
        assert_eq!(rest.outcome(), plan.outcome());
        assert_ne!(plan.state_before(2).velocity, [0.0; 3], "a moving robot");
        assert_eq!(plan.state_before(0), start);
        let after = plan.state_before(plan.len());
        assert_eq!(after.joints, plan.rollout.steps.last().unwrap().joints);
        assert_eq!(after.velocity, [0.0; 3], "at rest after the last step");
    }

    #[test]
    fn outcomes_are_told_for_people() {
        assert_eq!(describe(Outcome::Reached, 1), "reached in 1 step");
        assert_eq!(
            describe(Outcome::ObstacleCollision, 3),
            "obstacle collision at step 3"
        );
        assert_eq!(
            describe(Outcome::LeftSearchBox, 2),
            "left the search box at step 2"
        );
        assert_eq!(describe(Outcome::OutOfSteps, 100), "out of steps (100)");
        assert_eq!(
            describe(Outcome::SelfCollision, 4),
            "self-collision at step 4"
        );
    }

    #[test]
    fn the_e2_policy_does_not_see_the_obstacle_and_collides_where_it_was_moved() {
        let planner = ur3_e2();
        assert!(!planner.sees_obstacle());
        let trained = planner.trained_obstacle().unwrap();
        let start = home(&planner);
        let target = planner.env().spec().target_box.centre();
        let plan = planner.plan(&start, target, None).unwrap();
        assert_eq!(plan.outcome(), Outcome::Reached);
        assert_eq!(plan.obstacle, Some(trained.to_array()));
        // Put the obstacle on the path's middle: the policy cannot see it, so it plans the
        // same actions and the environment ends the episode with a collision.
        let path = plan.path();
        let middle = f64x3(path[path.len() / 2]);
        let obstacle = planner.env().obstacle().unwrap().at(middle);
        let moved = planner.plan(&start, target, Some(&obstacle)).unwrap();
        assert_eq!(
            moved.outcome(),
            Outcome::ObstacleCollision,
            "{}",
            moved.summary()
        );
        assert_eq!(
            moved.rollout.steps[0].action, plan.rollout.steps[0].action,
            "the same first action: the obstacle is not observed"
        );
    }

    #[test]
    fn bad_starts_and_episode_counts_are_refused() {
        let planner = ur3_e1();
        let mut start = home(&planner);
        start.joints[0] = 100.0;
        assert!(matches!(
            planner.plan(&start, DVec3::new(0.3, 0.0, 0.1), None),
            Err(PlaygroundError::Plan(_))
        ));
        assert!(matches!(
            planner.evaluate(0, 1),
            Err(PlaygroundError::EpisodeCount { .. })
        ));
        let error = Planner::from_bytes("x/e1/td3", "{", E1_WEIGHTS, &Device::flex()).unwrap_err();
        assert!(matches!(error, PlaygroundError::PolicyLoad { .. }));
        assert!(error.to_string().contains("x/e1/td3"), "{error}");
        assert_eq!(
            error.policy_file("policy.json", "actor.bpk"),
            Some("policy.json")
        );
        let truncated = &E1_WEIGHTS[..E1_WEIGHTS.len() / 2];
        let error =
            Planner::from_bytes("ur3/e1/td3", E1_JSON, truncated, &Device::flex()).unwrap_err();
        assert!(matches!(error, PlaygroundError::PolicyLoad { .. }));
        assert_eq!(
            error.policy_file("policy.json", "actor.bpk"),
            Some("actor.bpk")
        );
        // Garbled weights of the right length, and a network of other shapes than the weights'.
        let garbled: Vec<u8> = E1_WEIGHTS
            .iter()
            .map(|b| b.wrapping_mul(31) ^ 0x5a)
            .collect();
        let error =
            Planner::from_bytes("ur3/e1/td3", E1_JSON, &garbled, &Device::flex()).unwrap_err();
        assert_eq!(
            error.policy_file("policy.json", "actor.bpk"),
            Some("actor.bpk"),
            "{error}"
        );
        let other = E1_JSON.replacen("256", "64", 1);
        let error =
            Planner::from_bytes("ur3/e1/td3", &other, E1_WEIGHTS, &Device::flex()).unwrap_err();
        assert_eq!(
            error.policy_file("policy.json", "actor.bpk"),
            Some("actor.bpk"),
            "{error}"
        );
        let robot = E1_JSON.replace("\"robot\": \"ur3\"", "\"robot\": \"r2d2\"");
        assert_ne!(robot, E1_JSON);
        let error =
            Planner::from_bytes("ur3/e1/td3", &robot, E1_WEIGHTS, &Device::flex()).unwrap_err();
        assert_eq!(
            error.policy_file("policy.json", "actor.bpk"),
            Some("policy.json"),
            "{error}"
        );
        assert_eq!(
            PlaygroundError::NoObstacle { env: EnvId::E1 }.policy_file("a", "b"),
            None
        );
    }
}
