//! The playground's Compare control: the policy's plan beside RRT-Connect's path on the scene
//! shown (see [`crate::compare`]), and playing either.

use planner::RrtConfig;

use super::Playground;
use crate::PlaygroundError;
use crate::compare::{CompareKey, Comparison, Side};

impl Playground {
    /// Compares the policy's current plan with RRT-Connect's path on the same scene (start
    /// joints, target, the obstacle shown), the planner seeded with [`seed`](Self::seed); `now`
    /// times both (ms: `performance.now()` in the page). The comparison is shown, and either
    /// side can be played, until the scene changes.
    ///
    /// # Errors
    /// [`PlaygroundError::NoPolicy`] outside Policy mode; [`PlaygroundError::NoPlan`] when the
    /// joints were set by hand after the last plan; what [`Comparison::run`] refuses. A planner
    /// that finds no path is not an error: the comparison says why.
    pub fn compare(&mut self, now: &dyn Fn() -> f64) -> Result<&Comparison, PlaygroundError> {
        if !self.policy_active() {
            return Err(self.no_policy());
        }
        let (Some(policy), Some(plan)) = (self.policy.as_ref(), self.plan()) else {
            return Err(PlaygroundError::NoPlan);
        };
        let comparison = Comparison::run(
            policy.planner(),
            plan,
            &self.package,
            self.env.id,
            self.env.obstacle,
            self.seed,
            &RrtConfig::default(),
            now,
        )?;
        Ok(self.comparison.insert(comparison))
    }

    /// The scene a comparison made now would be of (`None` without a plan).
    fn compare_key(&self) -> Option<CompareKey> {
        let policy = self.policy.as_ref()?;
        let plan = self.plan()?;
        Some(CompareKey {
            policy: policy.planner().id().to_owned(),
            start: plan.start.joints.clone(),
            target: plan.target,
            obstacle: self.env.obstacle,
        })
    }

    /// The comparison of the scene shown (`None` before [`compare`](Self::compare), or once the
    /// target, the obstacle, the policy or its plan changed).
    pub fn comparison(&self) -> Option<&Comparison> {
        let comparison = self.comparison.as_ref()?;
        (Some(&comparison.key) == self.compare_key().as_ref()).then_some(comparison)
    }

    /// Plays one side of the comparison from the plan's start: the policy's plan again, or the
    /// planner's path (on the animation clock, at its speed and pause).
    ///
    /// # Errors
    /// [`PlaygroundError::NoComparison`] when there is none for the scene shown;
    /// [`PlaygroundError::NoPlannerPath`] for the planner's side when it found no path;
    /// [`PlaygroundError::Kinematics`] (a bug).
    pub fn play_compared(&mut self, side: Side) -> Result<(), PlaygroundError> {
        let comparison = self.comparison().ok_or(PlaygroundError::NoComparison)?;
        let start = comparison.key.start.clone();
        let playback = match side {
            Side::Policy => None,
            Side::Planner => Some(comparison.planner_playback().ok_or_else(|| {
                PlaygroundError::NoPlannerPath {
                    reason: comparison
                        .planner
                        .as_ref()
                        .err()
                        .map(|f| f.error.to_string())
                        .unwrap_or_default(),
                }
            })?),
        };
        let frames = self.package.robot.forward_kinematics(&start)?;
        let Some(policy) = self.policy.as_mut() else {
            return Err(PlaygroundError::NoComparison);
        };
        match side {
            Side::Policy => policy.replay(),
            Side::Planner => policy.stop_playing(),
        }
        self.playback = playback;
        self.frames = frames;
        self.joints = start;
        self.manual = false;
        self.clock.rest();
        Ok(())
    }

    /// Which side of the comparison is playing: the planner's path, or the policy's plan
    /// (`None` when neither plays or no comparison is shown).
    pub fn compared_playing(&self) -> Option<Side> {
        if self.playback.is_some() {
            return Some(Side::Planner);
        }
        let animating = self
            .policy
            .as_ref()
            .is_some_and(crate::Driver::is_animating);
        (self.comparison().is_some() && animating).then_some(Side::Policy)
    }

    /// How far the planner's path has played (0 ..= 1; `None` when it is not playing).
    pub fn planner_played(&self) -> Option<f64> {
        self.playback.as_ref().map(|p| p.fraction())
    }
}

#[cfg(test)]
mod tests {
    use robots::EnvId;

    use super::*;
    use crate::Mode;
    use crate::compare::tests::ticking;

    fn e2_policy_mode() -> Playground {
        let mut p = Playground::with_env("ur3", EnvId::E2).unwrap();
        p.set_policy(crate::plan::tests::ur3_e2()).unwrap();
        p.set_mode(Mode::Policy).unwrap();
        p.set_target(p.env().target_box.max).unwrap();
        p
    }

    /// Frames of 16 ms until nothing animates; returns the frames drawn.
    fn play_out(p: &mut Playground) -> usize {
        let mut now = 1000.0;
        let mut frames = 0;
        p.update(now).unwrap();
        while p.wants_frames() {
            now += 16.0;
            p.update(now).unwrap();
            frames += 1;
            assert!(frames < 10_000, "still playing");
        }
        frames
    }

    #[test]
    fn compare_needs_a_plan_and_lasts_while_the_scene_does() {
        let mut ik = Playground::with_env("ur3", EnvId::E2).unwrap();
        assert!(matches!(
            ik.compare(&ticking()),
            Err(PlaygroundError::NoPolicy { .. })
        ));
        let mut p = e2_policy_mode();
        assert!(p.comparison().is_none());
        assert!(matches!(
            p.play_compared(Side::Planner),
            Err(PlaygroundError::NoComparison)
        ));
        let made = p.compare(&ticking()).unwrap().clone();
        assert_eq!(p.comparison(), Some(&made));
        assert_eq!(made.policy.outcome, p.plan().unwrap().outcome());
        assert!(made.planner_path().is_some());
        // The planner's path is drawn in its own colour beside the policy's.
        let scene = p.scene(1.5);
        let planner_lines = scene
            .lines
            .iter()
            .filter(|l| l.color == crate::scene::PATH_PLANNER)
            .count();
        assert_eq!(
            planner_lines,
            made.planner_path().unwrap().tool_path.len() - 1
        );
        // Moving the target replans: the comparison is of another scene now.
        p.set_target(p.env().target_box.min).unwrap();
        assert!(p.comparison().is_none());
        assert!(
            !p.scene(1.5)
                .lines
                .iter()
                .any(|l| l.color == crate::scene::PATH_PLANNER)
        );
        assert!(matches!(
            p.play_compared(Side::Policy),
            Err(PlaygroundError::NoComparison)
        ));
        // So does moving the obstacle.
        p.compare(&ticking()).unwrap();
        let moved = p.obstacle().unwrap() + glam::DVec3::new(0.0, 0.05, 0.0);
        p.set_obstacle(moved).unwrap();
        assert!(p.comparison().is_none());
        // Joints set by hand leave no plan to compare.
        p.set_joint(0, 0.1).unwrap();
        assert!(matches!(
            p.compare(&ticking()),
            Err(PlaygroundError::NoPlan)
        ));
    }

    #[test]
    fn either_side_plays_from_the_start_to_its_end() {
        let mut p = e2_policy_mode();
        play_out(&mut p);
        let c = p.compare(&ticking()).unwrap().clone();
        let planner = c.planner_path().unwrap().clone();

        p.play_compared(Side::Planner).unwrap();
        assert_eq!(p.joints(), c.key.start.as_slice());
        assert_eq!(p.compared_playing(), Some(Side::Planner));
        assert_eq!(p.planner_played(), Some(0.0));
        let frames = play_out(&mut p);
        let expected = (c.planner_playback().unwrap().duration_ms() / 16.0).ceil() as usize;
        assert!(
            frames.abs_diff(expected) <= 1,
            "{frames} frames, {expected}"
        );
        assert_eq!(p.joints(), planner.waypoints.last().unwrap().as_slice());
        assert!(p.distance_to_target() < 1e-3, "{}", p.distance_to_target());
        assert_eq!(p.compared_playing(), None);
        assert_eq!(p.comparison(), Some(&c), "playing keeps the comparison");

        p.play_compared(Side::Policy).unwrap();
        assert_eq!(p.joints(), c.key.start.as_slice());
        assert_eq!(p.compared_playing(), Some(Side::Policy));
        play_out(&mut p);
        let plan = p.plan().unwrap().clone();
        assert_eq!(
            p.joints(),
            plan.rollout.steps.last().unwrap().joints.as_slice()
        );
        assert_eq!(p.comparison(), Some(&c));

        // A paused clock holds the planner's path where it is; setting joints ends it.
        p.play_compared(Side::Planner).unwrap();
        p.update(0.0).unwrap();
        p.update(100.0).unwrap();
        let at = p.joints().to_vec();
        p.clock_mut().set_paused(true);
        assert!(!p.wants_frames());
        p.update(500.0).unwrap();
        assert_eq!(p.joints(), at.as_slice());
        p.clock_mut().set_paused(false);
        p.set_joints(&at).unwrap();
        assert_eq!(p.compared_playing(), None);
    }

    #[test]
    fn a_failed_planner_side_cannot_be_played() {
        let mut p = e2_policy_mode();
        let inside = p.obstacle().unwrap();
        p.set_target(inside).unwrap();
        let c = p.compare(&ticking()).unwrap();
        assert!(c.planner.is_err());
        assert!(matches!(
            p.play_compared(Side::Planner),
            Err(PlaygroundError::NoPlannerPath { .. })
        ));
        p.play_compared(Side::Policy).unwrap();
    }
}
