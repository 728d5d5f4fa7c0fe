//! The playground's Policy mode: the mode switch, the policy, the obstacle, playback controls,
//! the demo loop, random targets and the success map.

use std::fmt;

use env::ReachTask;
use glam::DVec3;

use robots::Obstacle;

use super::{MAX_OBSTACLE_RADIUS, Playground};
use crate::PlaygroundError;
use crate::driver::Rig;
use crate::follow::FollowReport;
use crate::map::{MapKey, SuccessMap};
use crate::plan::{Plan, Planner, StartState, f64x3};
use crate::play::PolicyDriver;

/// Who moves the robot when the target moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Mode {
    /// Inverse kinematics follows the target at once (no policy, no collision checks).
    #[default]
    Ik,
    /// The trained policy plans an episode to the target and the robot plays it.
    Policy,
}

impl Mode {
    /// `"ik"` or `"policy"` (the names of `?mode=` and `setMode`).
    pub fn as_str(&self) -> &'static str {
        match self {
            Mode::Ik => "ik",
            Mode::Policy => "policy",
        }
    }

    /// The mode named `name`.
    ///
    /// # Errors
    /// [`PlaygroundError::UnknownMode`].
    pub fn parse(name: &str) -> Result<Self, PlaygroundError> {
        match name {
            "ik" => Ok(Mode::Ik),
            "policy" => Ok(Mode::Policy),
            _ => Err(PlaygroundError::UnknownMode {
                mode: name.to_owned(),
            }),
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Playground {
    /// The mode asked for (Policy acts once a policy is loaded; until then IK follows).
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// Whether the policy moves the robot now (Policy mode with a policy loaded).
    pub fn policy_active(&self) -> bool {
        self.mode == Mode::Policy && self.policy.is_some()
    }

    /// Switches mode. Into Policy (with a policy loaded) the policy plans to the target at
    /// once; into IK the plan stops and IK follows the target from where the robot is.
    ///
    /// # Errors
    /// What planning or IK refuses (a bug); the mode is switched all the same.
    pub fn set_mode(&mut self, mode: Mode) -> Result<(), PlaygroundError> {
        if mode == self.mode {
            return Ok(());
        }
        self.driver_mut().interrupt();
        self.mode = mode;
        self.clock.rest();
        self.follow_from(self.joints.clone(), self.report.requested)
            .map(drop)
    }

    /// The loaded policy's driver, if any.
    pub fn policy(&self) -> Option<&PolicyDriver> {
        self.policy.as_ref()
    }

    /// Loads `planner` as this robot and environment's policy; in Policy mode it plans to the
    /// target at once.
    ///
    /// # Errors
    /// [`PlaygroundError::PolicyMismatch`] for a policy of another robot or environment
    /// (nothing changes); what planning refuses.
    pub fn set_policy(&mut self, planner: Planner) -> Result<(), PlaygroundError> {
        if planner.robot_id() != self.id || planner.env_id() != self.env.id {
            return Err(PlaygroundError::PolicyMismatch {
                id: planner.id().to_owned(),
                robot: planner.robot_id().to_owned(),
                env: planner.env_id(),
                shown_robot: self.id.clone(),
                shown_env: self.env.id,
            });
        }
        self.driver_mut().interrupt();
        self.policy = Some(PolicyDriver::new(planner));
        self.map = None;
        self.clock.rest();
        if self.mode == Mode::Policy {
            self.follow_from(self.joints.clone(), self.report.requested)?;
        }
        Ok(())
    }

    /// Drops the policy (IK follows again in either mode).
    pub fn clear_policy(&mut self) {
        self.policy = None;
        self.map = None;
    }

    /// The plan the robot plays (Policy mode with a policy).
    pub fn plan(&self) -> Option<&Plan> {
        match (&self.policy, self.mode) {
            (Some(policy), Mode::Policy) => policy.plan(),
            _ => None,
        }
    }

    /// The obstacle's centre (E2, E3).
    pub fn obstacle(&self) -> Option<DVec3> {
        self.env.obstacle.map(|o| o.centre)
    }

    /// The obstacle's radius (m; E2, E3).
    pub fn obstacle_radius(&self) -> Option<f64> {
        self.env.obstacle.map(|o| o.radius)
    }

    /// Whether the environment shown draws its obstacle every episode (E3): its policies see
    /// the obstacle and were trained with many places and sizes of it.
    pub fn obstacle_is_random(&self) -> bool {
        self.env.random_obstacle.is_some()
    }

    /// Where the obstacle stands in the robot's spec: where the paper's policies were trained.
    pub fn trained_obstacle(&self) -> Option<DVec3> {
        self.package
            .spec
            .env(self.env.id)
            .ok()
            .and_then(|spec| spec.obstacle)
            .map(|o| o.centre)
    }

    /// Whether the obstacle was moved more than a millimetre from where it was trained.
    pub fn obstacle_moved(&self) -> bool {
        match (self.obstacle(), self.trained_obstacle()) {
            (Some(now), Some(trained)) => now.distance(trained) > 1e-3,
            _ => false,
        }
    }

    /// Whether to say that the policy cannot see the obstacle: a policy that does not observe
    /// it plans in Policy mode while the obstacle is away from where it was trained.
    pub fn policy_blind_to_obstacle(&self) -> bool {
        self.policy_active()
            && self.obstacle_moved()
            && self
                .policy
                .as_ref()
                .is_some_and(|p| !p.planner().sees_obstacle())
    }

    /// Moves the obstacle (E2, E3) to `centre`, clamped into the search box (the environment
    /// allows it nowhere else); in Policy mode the policy replans. Ends the demo loop. Returns
    /// whether it moved.
    ///
    /// # Errors
    /// As [`place_obstacle`](Self::place_obstacle).
    pub fn set_obstacle(&mut self, centre: DVec3) -> Result<bool, PlaygroundError> {
        self.place_obstacle(centre, None)
    }

    /// Resizes the obstacle (E3 only: the paper's E2 obstacle has the size its policies were
    /// trained with); in Policy mode the policy replans. Ends the demo loop. Returns whether it
    /// changed.
    ///
    /// # Errors
    /// As [`place_obstacle`](Self::place_obstacle); [`PlaygroundError::NoObstacle`] in E1.
    pub fn set_obstacle_radius(&mut self, radius: f64) -> Result<bool, PlaygroundError> {
        let env = self.env.id;
        let centre = self.obstacle().ok_or(PlaygroundError::NoObstacle { env })?;
        self.place_obstacle(centre, Some(radius))
    }

    /// Moves the obstacle to `centre` (clamped into the search box) and, when `radius` is
    /// given, resizes it (E3 only), replanning once in Policy mode. Ends the demo loop. Returns
    /// whether anything changed.
    ///
    /// # Errors
    /// Nothing changes on any of them: [`PlaygroundError::NonFiniteObstacle`];
    /// [`PlaygroundError::ObstacleRadius`] for a radius that is not finite or outside
    /// `(0, MAX_OBSTACLE_RADIUS]`; [`PlaygroundError::NoObstacle`] in E1;
    /// [`PlaygroundError::FixedObstacleSize`] for a radius in E2; what planning refuses.
    pub fn place_obstacle(
        &mut self,
        centre: DVec3,
        radius: Option<f64>,
    ) -> Result<bool, PlaygroundError> {
        if !centre.is_finite() {
            return Err(PlaygroundError::NonFiniteObstacle(centre.to_array()));
        }
        if let Some(radius) = radius
            && !(radius.is_finite() && radius > 0.0 && radius <= MAX_OBSTACLE_RADIUS)
        {
            return Err(PlaygroundError::ObstacleRadius {
                radius,
                max: MAX_OBSTACLE_RADIUS,
            });
        }
        let clamped = self.env.search_box.clamp(centre);
        let env = self.env.id;
        let random = self.obstacle_is_random();
        let Some(obstacle) = self.env.obstacle.as_mut() else {
            return Err(PlaygroundError::NoObstacle { env });
        };
        let next = match radius {
            None => obstacle.at(clamped),
            Some(_) if !random => return Err(PlaygroundError::FixedObstacleSize { env }),
            Some(r) => Obstacle::sphere(clamped, r),
        };
        if *obstacle == next {
            return Ok(false);
        }
        *obstacle = next;
        if let Some(policy) = &mut self.policy {
            policy.stop_demo();
        }
        if self.policy_active() {
            self.follow_from(self.joints.clone(), self.report.requested)?;
        }
        Ok(true)
    }

    /// Plays one step of the plan at once (the **step** control; meant for a paused clock).
    /// Returns whether the robot moved.
    ///
    /// # Errors
    /// [`PlaygroundError::NoPolicy`] outside Policy mode; what planning refuses (the demo's
    /// next episode).
    pub fn step_once(&mut self) -> Result<bool, PlaygroundError> {
        if !self.policy_active() {
            return Err(self.no_policy());
        }
        let robot = &self.package.robot;
        let rig = Rig {
            robot,
            env: &self.env,
            joints: &self.joints,
        };
        let Some(policy) = self.policy.as_mut() else {
            return Ok(false);
        };
        self.playback = None;
        let moved = match policy.step_once(&rig)? {
            Some(joints) => {
                self.frames = robot.forward_kinematics(&joints)?;
                self.joints = joints;
                true
            }
            None => false,
        };
        self.take_chosen_target();
        Ok(moved)
    }

    /// The error for a call that needs an active policy.
    pub(crate) fn no_policy(&self) -> PlaygroundError {
        PlaygroundError::NoPolicy {
            robot: self.id.clone(),
            env: self.env.id,
        }
    }

    /// The first seed of the demo loop and of random targets.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Sets the first seed of the demo loop and of random targets (the next random target
    /// uses it).
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
        self.random_draws = 0;
    }

    /// Moves the target to a random point of the target box: the target the paper's
    /// environment draws for seed `seed + k` on the `k`-th call. In Policy mode the policy
    /// plans to it.
    ///
    /// # Errors
    /// As [`set_target`](Self::set_target).
    pub fn random_target(&mut self) -> Result<FollowReport, PlaygroundError> {
        let mut task = ReachTask::new(&self.env, 0.04, self.env.max_episode_steps);
        // Only the target is used: any obstacle the rule draws is accepted.
        task.reset(
            Some(self.seed.wrapping_add(self.random_draws)),
            &mut |_, _| true,
        )
        .map_err(|e| PlaygroundError::Plan(e.into()))?;
        self.random_draws += 1;
        self.set_target(f64x3(task.target()))
    }

    /// Starts the demo loop (the paper's Tables 5–6 test, live, from [`seed`](Self::seed)).
    ///
    /// # Errors
    /// [`PlaygroundError::NoPolicy`] outside Policy mode; what planning refuses.
    pub fn start_demo(&mut self) -> Result<(), PlaygroundError> {
        if !self.policy_active() {
            return Err(self.no_policy());
        }
        let rig = Rig {
            robot: &self.package.robot,
            env: &self.env,
            joints: &self.joints,
        };
        let Some(policy) = self.policy.as_mut() else {
            return Ok(());
        };
        policy.start_demo(&rig, self.seed)?;
        self.playback = None;
        self.manual = false;
        self.clock.rest();
        self.take_chosen_target();
        Ok(())
    }

    /// Stops the demo loop after the episode in flight.
    pub fn stop_demo(&mut self) {
        if let Some(policy) = &mut self.policy {
            policy.stop_demo();
        }
    }

    /// Shows the target the driver chose itself (the demo loop's next episode).
    pub(super) fn take_chosen_target(&mut self) {
        let Some(policy) = &mut self.policy else {
            return;
        };
        if let Some(target) = policy.take_chosen_target() {
            let converged = policy
                .plan()
                .is_some_and(|p| p.outcome() == eval::Outcome::Reached);
            self.report = FollowReport {
                requested: target,
                target,
                clamped: false,
                converged,
            };
            self.manual = false;
        }
    }

    /// Shows or hides the success map (computed while a policy is active, a few plans per
    /// frame: see [`fill_success_map`](Self::fill_success_map)).
    pub fn show_success_map(&mut self, on: bool) {
        self.map_on = on;
        if !on {
            self.map = None;
        }
    }

    /// Whether the success map is shown.
    pub fn success_map_shown(&self) -> bool {
        self.map_on
    }

    /// The success map as far as it is computed.
    pub fn success_map(&self) -> Option<&SuccessMap> {
        self.map.as_ref()
    }

    /// The height of the success map's slice (m).
    pub fn success_map_z(&self) -> f64 {
        self.map_z
    }

    /// Moves the success map's slice to height `z` (inside the target box); the map is
    /// computed afresh.
    ///
    /// # Errors
    /// [`PlaygroundError::SliceOutsideTargetBox`] (nothing changes).
    pub fn set_success_map_z(&mut self, z: f64) -> Result<(), PlaygroundError> {
        let b = self.env.target_box;
        if !(z.is_finite() && (b.min.z..=b.max.z).contains(&z)) {
            return Err(PlaygroundError::SliceOutsideTargetBox {
                z,
                min: b.min.z,
                max: b.max.z,
            });
        }
        self.map_z = z;
        Ok(())
    }

    /// What the success map is planned from now: the current plan's start (or the robot at
    /// rest), the obstacle, the policy and the slice.
    fn map_key(&self) -> Option<MapKey> {
        let policy = self.policy.as_ref().filter(|_| self.mode == Mode::Policy)?;
        let start = match policy.plan() {
            Some(plan) => plan.start.clone(),
            None => StartState::at_rest(&self.package.robot, &self.joints).ok()?,
        };
        Some(MapKey {
            policy: policy.planner().id().to_owned(),
            start,
            obstacle: self.env.obstacle,
            z: self.map_z,
        })
    }

    /// Whether the success map has plans left to compute.
    pub(super) fn map_pending(&self) -> bool {
        if !self.map_on {
            return false;
        }
        match (self.map_key(), &self.map) {
            (None, _) => false,
            (Some(key), Some(map)) => map.key() != &key || !map.is_done(),
            (Some(_), None) => true,
        }
    }

    /// Computes up to `count` more points of the success map (starting it afresh when what it
    /// is planned from changed). Returns how many it planned (0: nothing left to do); the
    /// frame loop calls it within a time budget per frame, so the page never freezes.
    ///
    /// # Errors
    /// What planning refuses (a bug).
    pub fn fill_success_map(&mut self, count: usize) -> Result<usize, PlaygroundError> {
        if !self.map_on {
            return Ok(0);
        }
        let Some(key) = self.map_key() else {
            self.map = None;
            return Ok(0);
        };
        if self.map.as_ref().is_none_or(|m| m.key() != &key) {
            self.map = Some(SuccessMap::new(&self.env.target_box, key));
        }
        let (Some(map), Some(policy)) = (self.map.as_mut(), self.policy.as_ref()) else {
            return Ok(0);
        };
        map.fill(policy.planner(), count)
    }
}

#[cfg(test)]
mod tests {
    use robots::EnvId;

    use super::*;

    #[test]
    fn e3_shows_a_movable_resizable_obstacle_and_e1_e2_refuse_what_they_lack() {
        let mut p = Playground::with_env("ur3", EnvId::E3).unwrap();
        assert!(p.obstacle_is_random());
        let first = p.env().obstacle.unwrap();
        assert_eq!(p.obstacle_radius(), Some(first.radius));
        assert!(p.set_obstacle_radius(0.08).unwrap());
        assert!(!p.set_obstacle_radius(0.08).unwrap(), "unchanged");
        assert_eq!(p.obstacle_radius(), Some(0.08));
        assert_eq!(p.obstacle(), Some(first.centre), "the centre stays");
        let test_box = p.env().obstacle.unwrap().aabb();
        assert!((test_box.max.x - test_box.min.x - 2.0 * (0.08 + Obstacle::MARGIN)).abs() < 1e-12);
        for bad in [
            0.0,
            -0.1,
            f64::NAN,
            f64::INFINITY,
            MAX_OBSTACLE_RADIUS + 1e-9,
        ] {
            let error = p.set_obstacle_radius(bad).unwrap_err();
            assert!(
                matches!(error, PlaygroundError::ObstacleRadius { .. }),
                "{bad}: {error}"
            );
            assert_eq!(p.obstacle_radius(), Some(0.08), "{bad}: unchanged");
        }
        let mut e2 = Playground::with_env("ur3", EnvId::E2).unwrap();
        let before = e2.env().obstacle;
        assert!(matches!(
            e2.set_obstacle_radius(0.05),
            Err(PlaygroundError::FixedObstacleSize { .. })
        ));
        assert_eq!(e2.env().obstacle, before);
        assert!(!e2.obstacle_is_random());
        let mut e1 = Playground::with_env("ur3", EnvId::E1).unwrap();
        assert!(matches!(
            e1.set_obstacle_radius(0.05),
            Err(PlaygroundError::NoObstacle { .. })
        ));
    }

    #[test]
    fn moving_the_obstacle_replans_and_the_plan_reports_its_clearance() {
        let mut p = Playground::with_env("ur3", EnvId::E2).unwrap();
        p.set_policy(crate::plan::tests::ur3_e2()).unwrap();
        p.set_mode(Mode::Policy).unwrap();
        // A far corner of the target box (its centre is a step from home).
        p.set_target(p.env().target_box.max).unwrap();
        let plan = p.plan().unwrap().clone();
        assert!(plan.len() >= 3, "{}", plan.summary());
        assert_eq!(plan.obstacle, p.obstacle().map(|c| c.to_array()));
        assert_eq!(plan.obstacle_radius, p.obstacle_radius());
        let clearances = plan.clearances();
        assert_eq!(clearances.len(), plan.len());
        assert!(clearances.iter().all(|c| c.is_some_and(|c| c >= 0.0)));
        let min = plan.min_clearance().unwrap();
        assert!(clearances.iter().all(|c| c.unwrap() >= min));
        if plan.outcome() == eval::Outcome::Reached {
            assert!(min > 0.0, "a plan that reaches the target keeps clear");
        }
        // The obstacle moved onto the planned path: the blind E2 policy plans the same actions
        // into it, and the clearance falls to zero.
        let path = plan.path();
        let middle = f64x3(path[path.len() / 2]);
        assert!(p.set_obstacle(middle).unwrap());
        let moved = p.plan().unwrap();
        assert_eq!(moved.obstacle, Some(middle.to_array()));
        assert_eq!(moved.outcome(), eval::Outcome::ObstacleCollision);
        assert_eq!(moved.min_clearance(), Some(0.0));
    }
}
