//! The task: where targets (and obstacles) come from, what is observed, the reward, and when an
//! episode ends. It knows nothing of joints or IK; the arm reports where the tool is.

use geometry::{Aabb, Obstacle};
use gym::GoalObs;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use robots::{EnvSpec, RandomObstacle};

use crate::arm::{f32x3, f64x3};
use crate::{Cause, EnvError};

/// Length of the reach task's goals (tool positions).
pub const GOAL_DIM: usize = 3;

/// Where an episode's obstacle comes from. "Which environment" is data: E1 has no rule, E2 a
/// fixed obstacle, E3 a random one per episode; new rules are new variants of this, not new
/// branches in the step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum ObstacleRule {
    /// The same obstacle every episode (the paper's E2).
    Fixed(Obstacle),
    /// A new obstacle every episode (E3), redrawn while it overlaps the target or the robot at
    /// home.
    Random(RandomObstacle),
}

/// The most steps an episode may have (the paper's robots take 30 to 100): a description or a
/// spec asking for more is refused, not run for hours a step at a time.
pub const MAX_EPISODE_STEPS: u32 = 10_000;

/// Draws tried for one episode's random obstacle before giving up.
pub const MAX_OBSTACLE_DRAWS: u32 = 1000;

impl ObstacleRule {
    /// Whether the policy observes the obstacle (its centre and radius follow the observation).
    pub fn observed(&self) -> bool {
        match self {
            ObstacleRule::Fixed(_) => false,
            ObstacleRule::Random(r) => r.observed,
        }
    }

    /// The obstacle of a new episode: `clear(o)` says whether `o` is acceptable (clear of the
    /// target, of the tool at home and of the robot at home).
    fn draw(
        &self,
        rng: &mut Xoshiro256PlusPlus,
        clear: &mut dyn FnMut(&Obstacle) -> bool,
    ) -> Result<Obstacle, EnvError> {
        match self {
            ObstacleRule::Fixed(o) => Ok(*o),
            ObstacleRule::Random(rule) => {
                for _ in 0..MAX_OBSTACLE_DRAWS {
                    let (lo, hi) = (rule.region.min, rule.region.max);
                    let c: [f64; 3] =
                        core::array::from_fn(|i| lo[i] + (hi[i] - lo[i]) * rng.random::<f64>());
                    let [r_lo, r_hi] = rule.radius;
                    let radius = r_lo + (r_hi - r_lo) * rng.random::<f64>();
                    let o = Obstacle::sphere(kinematics::glam::DVec3::from_array(c), radius);
                    if clear(&o) {
                        return Ok(o);
                    }
                }
                Err(EnvError::ObstaclePlacement {
                    draws: MAX_OBSTACLE_DRAWS,
                })
            }
        }
    }
}

/// Whether the sphere `o` keeps a margin of `margin` from the point `p`.
pub(crate) fn sphere_clear_of(o: &Obstacle, p: kinematics::glam::DVec3, margin: f64) -> bool {
    o.centre.distance(p) >= o.radius + margin
}

/// `|a − b|` in float32, summed in numpy's order.
pub(crate) fn distance_f32(a: &[f32], b: &[f32]) -> f32 {
    let d: [f32; 3] = core::array::from_fn(|i| a[i] - b[i]);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

fn check_goal(which: &'static str, goal: &[f32]) -> Result<(), EnvError> {
    if goal.len() == GOAL_DIM {
        Ok(())
    } else {
        Err(EnvError::GoalLength {
            which,
            expected: GOAL_DIM,
            got: goal.len(),
        })
    }
}

/// The paper's reward (float32) for achieving `achieved` when `desired` was asked, with the
/// episode's obstacle: E1 `−|a − d|`, E2 `−(|a − d| + τ / (1 + |a − p_O|))` with τ the distance
/// threshold and `p_O` the obstacle centre. Pure: a stored transition gets its reward back from
/// its goals and the obstacle it had.
///
/// # Errors
/// [`EnvError::GoalLength`] for a goal that is not 3 values.
pub fn reach_reward(
    achieved: &[f32],
    desired: &[f32],
    obstacle: Option<&Obstacle>,
    threshold: f32,
) -> Result<f32, EnvError> {
    check_goal("achieved", achieved)?;
    check_goal("desired", desired)?;
    let d = distance_f32(achieved, desired);
    Ok(match obstacle {
        None => -d,
        Some(o) => {
            let centre = f32x3(o.centre);
            let penalty = 1.0 / (1.0 + distance_f32(achieved, &centre));
            -(d + penalty * threshold)
        }
    })
}

/// How a step ended, as the task judges it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEnd {
    /// The tool is at the target.
    pub terminated: bool,
    /// The episode was cut short (a refused or outside command, the step limit).
    pub truncated: bool,
    /// Why it was cut short (a failure takes precedence over the time limit).
    pub cause: Option<Cause>,
    /// `|p − p_d|` (float32).
    pub position_error: f32,
}

/// The task part of the reach environment.
#[derive(Debug, Clone)]
pub struct ReachTask {
    search_box: Aabb,
    target_low: [f32; 3],
    target_high: [f32; 3],
    threshold: f32,
    max_steps: u32,
    factor: f32,
    /// Subtracted from a failed step's reward (0 in the paper's environments).
    failure_penalty: f32,
    /// Axes commands do not move along (a planar arm's plane normal).
    fixed_axes: [bool; 3],
    obstacle_rule: Option<ObstacleRule>,
    /// The target generator: xoshiro256++ (portable, reproducible on every target).
    rng: Xoshiro256PlusPlus,
    target: [f32; 3],
    obstacle: Option<Obstacle>,
    steps: u32,
    done: bool,
}

impl ReachTask {
    /// The task of an environment spec with `factor` metres per unit action and a step limit.
    pub fn new(spec: &EnvSpec, factor: f32, max_steps: u32) -> Self {
        let obstacle_rule = match (spec.obstacle, spec.random_obstacle) {
            (Some(o), _) => Some(ObstacleRule::Fixed(o)),
            (None, Some(r)) => Some(ObstacleRule::Random(r)),
            (None, None) => None,
        };
        // A random rule's first obstacle: the middle of its region and range, until a reset.
        let obstacle = spec.obstacle.or(spec
            .random_obstacle
            .map(|r| Obstacle::sphere(r.region.centre(), 0.5 * (r.radius[0] + r.radius[1]))));
        Self {
            search_box: spec.search_box,
            target_low: f32x3(spec.target_box.min),
            target_high: f32x3(spec.target_box.max),
            threshold: spec.distance_threshold as f32,
            max_steps,
            factor,
            failure_penalty: spec.failure_penalty as f32,
            fixed_axes: spec.fixed_axes,
            obstacle,
            obstacle_rule,
            rng: Xoshiro256PlusPlus::seed_from_u64(0),
            target: f32x3(spec.target_box.centre()),
            steps: 0,
            done: false,
        }
    }

    /// Commanded tool positions outside this box end the episode.
    pub fn search_box(&self) -> &Aabb {
        &self.search_box
    }
    /// The success distance (float32).
    pub fn threshold(&self) -> f32 {
        self.threshold
    }
    /// The step limit.
    pub fn max_episode_steps(&self) -> u32 {
        self.max_steps
    }
    /// Where this episode's obstacle comes from.
    pub fn obstacle_rule(&self) -> Option<&ObstacleRule> {
        self.obstacle_rule.as_ref()
    }
    /// The episode's obstacle.
    pub fn obstacle(&self) -> Option<&Obstacle> {
        self.obstacle.as_ref()
    }
    /// The episode's obstacle boxes (what the arm checks against).
    pub fn obstacle_boxes(&self) -> Option<Aabb> {
        self.obstacle.map(|o| o.aabb())
    }
    /// The target.
    pub fn target(&self) -> [f32; 3] {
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

    /// Starts an episode: the step count at zero, the target drawn uniformly from the target
    /// box, the obstacle from its rule (`clear` judges a random obstacle against the robot; the
    /// task itself keeps it off the target). `Some(seed)` reseeds the generator first.
    ///
    /// # Errors
    /// [`EnvError::ObstaclePlacement`] when no acceptable random obstacle was drawn.
    pub fn reset(
        &mut self,
        seed: Option<u64>,
        clear: &mut dyn FnMut(&Obstacle, [f32; 3]) -> bool,
    ) -> Result<(), EnvError> {
        if let Some(seed) = seed {
            self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        }
        self.steps = 0;
        self.done = false;
        self.target = core::array::from_fn(|i| {
            let (lo, hi) = (
                f64::from(self.target_low[i]),
                f64::from(self.target_high[i]),
            );
            (lo + (hi - lo) * self.rng.random::<f64>()) as f32
        });
        if let Some(rule) = &self.obstacle_rule {
            let (target32, target) = (self.target, f64x3(self.target));
            let margin = 2.0 * f64::from(self.threshold);
            self.obstacle = Some(rule.draw(&mut self.rng, &mut |o| {
                sphere_clear_of(o, target, margin) && clear(o, target32)
            })?);
        }
        Ok(())
    }

    /// Length of the observation: 6, plus the obstacle's centre and radius where it is observed.
    pub fn observation_dim(&self) -> usize {
        if self.observes_obstacle() { 10 } else { 6 }
    }

    /// Whether the observation carries the obstacle.
    pub fn observes_obstacle(&self) -> bool {
        self.obstacle_rule
            .as_ref()
            .is_some_and(ObstacleRule::observed)
    }

    /// The obstacle an observation carries (its centre and radius at `[6..10]`), for a task that
    /// observes it.
    pub fn observed_obstacle(&self, observation: &[f32]) -> Option<Obstacle> {
        if !self.observes_obstacle() {
            return None;
        }
        let v = observation.get(6..10)?;
        Some(Obstacle::sphere(f64x3([v[0], v[1], v[2]]), f64::from(v[3])))
    }

    /// The tool position an action commands from `p`: the action clipped to `[-1, 1]` and
    /// scaled by the step factor, in float32 as the original computes it. On a fixed axis
    /// (the spec's `fixed_axes`) the command keeps `p`'s coordinate, whatever the action says
    /// (and the arm's IK holds the exact home coordinate there: [`crate::Arm::with_fixed_axes`]).
    pub fn command_for(&self, p: [f32; 3], action: &[f32; 3]) -> [f32; 3] {
        let a: [f32; 3] = core::array::from_fn(|i| action[i].clamp(-1.0, 1.0));
        core::array::from_fn(|i| {
            if self.fixed_axes[i] {
                p[i]
            } else {
                p[i] + a[i] * self.factor
            }
        })
    }

    /// Whether a commanded tool position lies in the search box (inclusive).
    pub fn allows(&self, command: [f32; 3]) -> bool {
        self.search_box.contains(f64x3(command))
    }

    /// Counts a step that left the tool at `p`, with `failure` the reason it was refused (if
    /// it was); ends the episode on success, failure or the step limit.
    pub fn end_step(&mut self, p: [f32; 3], failure: Option<Cause>) -> StepEnd {
        self.steps += 1;
        let d = distance_f32(&p, &self.target);
        let terminated = d < self.threshold;
        let mut truncated = failure.is_some();
        let mut cause = failure;
        if self.steps >= self.max_steps {
            truncated = true;
            cause = cause.or(Some(Cause::TimeLimit));
        }
        self.done = terminated || truncated;
        StepEnd {
            terminated,
            truncated,
            cause,
            position_error: d,
        }
    }

    /// The reward for `achieved` and `desired` with this episode's obstacle.
    ///
    /// # Errors
    /// [`EnvError::GoalLength`].
    pub fn reward(&self, achieved: &[f32], desired: &[f32]) -> Result<f32, EnvError> {
        reach_reward(achieved, desired, self.obstacle.as_ref(), self.threshold)
    }

    /// What a step that ended with `cause` loses beside [`reward`](Self::reward): the
    /// environment's failure penalty for a failure (a collision, an IK failure, a command
    /// outside the search box), nothing for success or the step limit. It does not depend on
    /// the goal, so hindsight relabelling keeps it.
    pub fn penalty(&self, cause: Option<Cause>) -> f32 {
        match cause {
            Some(c) if c != Cause::TimeLimit => self.failure_penalty,
            _ => 0.0,
        }
    }

    /// The observation for a tool at `p` moving at `v`: `observation = [p, v]` (then the
    /// obstacle's centre and radius where the task observes it), `achieved_goal = p`,
    /// `desired_goal` = the target.
    pub fn observe(&self, p: [f32; 3], v: [f32; 3]) -> GoalObs {
        let mut observation = Vec::with_capacity(self.observation_dim());
        observation.extend_from_slice(&[p[0], p[1], p[2], v[0], v[1], v[2]]);
        if self.observes_obstacle()
            && let Some(o) = &self.obstacle
        {
            let c = f32x3(o.centre);
            observation.extend_from_slice(&[c[0], c[1], c[2], o.radius as f32]);
        }
        GoalObs {
            observation,
            achieved_goal: p.to_vec(),
            desired_goal: self.target.to_vec(),
        }
    }

    /// Sets the target (inside the search box).
    ///
    /// # Errors
    /// [`EnvError::OutsideAllowedRegion`]; the target is then unchanged.
    pub fn set_target(&mut self, target: [f32; 3]) -> Result<(), EnvError> {
        let p = f64x3(target);
        if !p.is_finite() || !self.search_box.contains(p) {
            return Err(EnvError::OutsideAllowedRegion {
                what: "target",
                point: p.to_array(),
            });
        }
        self.target = target;
        Ok(())
    }

    /// Checks an obstacle a caller wants to place: its centre finite and inside the search box,
    /// its radius finite and positive.
    ///
    /// # Errors
    /// [`EnvError::NoObstacle`] without one, [`EnvError::OutsideAllowedRegion`],
    /// [`EnvError::InvalidObstacle`].
    pub fn checked_obstacle(
        &self,
        centre: [f64; 3],
        radius: Option<f64>,
    ) -> Result<Obstacle, EnvError> {
        let Some(current) = self.obstacle else {
            return Err(EnvError::NoObstacle);
        };
        let c = kinematics::glam::DVec3::from_array(centre);
        if !c.is_finite() || !self.search_box.contains(c) {
            return Err(EnvError::OutsideAllowedRegion {
                what: "obstacle",
                point: centre,
            });
        }
        match radius {
            None => Ok(current.at(c)),
            Some(r) if r.is_finite() && r > 0.0 => Ok(Obstacle::sphere(c, r)),
            Some(r) => Err(EnvError::InvalidObstacle {
                reason: format!("radius {r} is not a positive finite number"),
            }),
        }
    }

    /// Places the episode's obstacle (checked by [`ReachTask::checked_obstacle`]). A fixed
    /// obstacle stays where it was put in later episodes too; a random one is redrawn at reset.
    pub(crate) fn place_obstacle(&mut self, o: Obstacle) {
        self.obstacle = Some(o);
        if let Some(ObstacleRule::Fixed(fixed)) = self.obstacle_rule.as_mut() {
            *fixed = o;
        }
    }

    /// Restores the episode's counters, target and obstacle (already checked by the caller).
    pub(crate) fn restore(
        &mut self,
        target: [f32; 3],
        obstacle: Option<Obstacle>,
        steps: u32,
        done: bool,
    ) {
        self.target = target;
        if let (Some(ObstacleRule::Fixed(fixed)), Some(o)) = (self.obstacle_rule.as_mut(), obstacle)
        {
            *fixed = o;
        }
        self.obstacle = obstacle;
        self.steps = steps;
        self.done = done;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{ReachConfig, ReachEnv};
    use robots::EnvId;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn rewards_refuse_short_goals_with_a_typed_error() {
        let env = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E2)).unwrap();
        assert!(matches!(
            env.reward(&[0.0, 0.0], &[0.0; 3]),
            Err(EnvError::GoalLength {
                which: "achieved",
                expected: 3,
                got: 2
            })
        ));
        assert!(matches!(
            reach_reward(&[0.0; 3], &[], None, 0.01),
            Err(EnvError::GoalLength {
                which: "desired",
                ..
            })
        ));
        use gym::GoalEnv as _;
        assert!(matches!(
            env.compute_reward(&[0.0; 4], &[0.0; 3], None),
            Err(gym::GymError::Env(_))
        ));
        // The reward is the episode obstacle's: recomputed with another obstacle it differs.
        let a = [0.3, 0.0, 0.2];
        let d = [0.3, 0.1, 0.1];
        let here = env.reward(&a, &d).unwrap();
        let o = env.obstacle().copied().unwrap();
        assert_eq!(reach_reward(&a, &d, Some(&o), 0.01).unwrap(), here);
        let far = o.at(o.centre + kinematics::glam::DVec3::splat(1.0));
        assert!(reach_reward(&a, &d, Some(&far), 0.01).unwrap() > here);
        assert_eq!(
            reach_reward(&a, &d, None, 0.01).unwrap(),
            -distance_f32(&a, &d)
        );
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_moved_fixed_obstacle_stays_moved_across_episodes() {
        let mut env = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E2)).unwrap();
        let c = env.spec().search_box.centre().to_array();
        env.set_obstacle_centre(c).unwrap();
        env.reset(Some(3)).unwrap();
        assert_eq!(env.obstacle().unwrap().centre.to_array(), c);
        assert!(matches!(
            env.task().obstacle_rule(),
            Some(ObstacleRule::Fixed(o)) if o.centre.to_array() == c
        ));
        let mut e1 = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E1)).unwrap();
        e1.reset(Some(3)).unwrap();
        assert!(e1.obstacle().is_none() && e1.task().obstacle_rule().is_none());
    }

    /// A fixed axis (a planar arm's plane normal) ignores the action's component on it: the
    /// command keeps the tool's coordinate there exactly, and a step that would have left the
    /// search box along it moves in the others. Bad lists are refused with the field named.
    #[wasm_bindgen_test(unsupported = test)]
    fn a_fixed_axis_ignores_the_action_along_it() {
        let (urdf, spec) = robots::builtin_files("ur3").unwrap();
        let with =
            |axes: &str| spec.replacen("\n[e1]\n", &format!("\n[e1]\nfixed_axes = {axes}\n"), 1);
        let package = robots::RobotPackage::from_strs(urdf, &with(r#"["z"]"#)).unwrap();
        assert_eq!(
            package.spec.env(EnvId::E1).unwrap().fixed_axes,
            [false, false, true]
        );
        let mut env = ReachEnv::new(package, ReachConfig::paper(EnvId::E1)).unwrap();
        env.reset(Some(5)).unwrap();
        let p = env.achieved();
        let c = env.task().command_for(p, &[0.5, -0.25, 1.0]);
        assert_eq!(c[2], p[2]);
        assert_ne!(c[0], p[0]);
        assert_ne!(c[1], p[1]);
        // Full speed up along z for the whole episode: with z fixed, the tool never leaves
        // the search box and never rises.
        let mut env_free = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E1)).unwrap();
        env_free.reset(Some(5)).unwrap();
        let mut left = false;
        while !env_free.is_done() {
            let s = env_free.step(&[0.0, 0.0, 1.0]).unwrap();
            left |= !s.info.inside_search_box;
        }
        assert!(left, "the free UR3 leaves the box going up");
        let z0 = env.achieved()[2];
        while !env.is_done() {
            let s = env.step(&[0.0, 0.0, 1.0]).unwrap();
            assert!(s.info.inside_search_box);
            assert!((env.achieved()[2] - z0).abs() < 1e-3);
        }
        for bad in [r#"["w"]"#, r#"["x", "x"]"#, r#"["x", "y", "z"]"#] {
            let e = robots::RobotPackage::from_strs(urdf, &with(bad)).unwrap_err();
            assert!(e.to_string().contains("e1.fixed_axes"), "{bad}: {e}");
        }
    }

    /// A third environment is a table of the robot's spec: the env takes its obstacle and
    /// episode length from that data, with no code naming it.
    #[wasm_bindgen_test(unsupported = test)]
    fn an_environment_defined_only_in_the_spec_runs() {
        let (urdf, spec) = robots::builtin_files("ur3").unwrap();
        // A copy of E2's tables (those before `[e3]`) as `[e7]`.
        let upto_e3 = spec.split("\n[e3]").next().unwrap();
        let extra = upto_e3
            .split("[e2")
            .skip(1)
            .map(|part| format!("[e7{part}"))
            .collect::<String>()
            .replace("max_episode_steps = 100", "max_episode_steps = 3");
        let package = robots::RobotPackage::from_strs(urdf, &format!("{spec}\n{extra}")).unwrap();
        let id: EnvId = "e7".parse().unwrap();
        let mut env = ReachEnv::new(package, ReachConfig::paper(id)).unwrap();
        assert_eq!(env.max_episode_steps(), 3);
        env.reset(Some(1)).unwrap();
        assert!(env.obstacle().is_some());
        assert_eq!(env.descriptor().env, id);
        let mut steps = 0;
        while !env.is_done() {
            env.step(&[0.0, 0.0, 0.0]).unwrap();
            steps += 1;
        }
        assert_eq!(steps, 3);
    }
}
