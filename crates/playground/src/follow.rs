//! Following the target with inverse kinematics.
//!
//! Each time the target moves, [`Follower::follow`]
//! 1. clamps the requested point into the search box (the region the paper's environment lets
//!    the tool move in; a point outside it is moved to the nearest point of its boundary and
//!    reported as [`clamped`](FollowReport::clamped));
//! 2. solves [`kinematics::ik::solve`] from the **current** joints (so the arm moves
//!    continuously while dragging) to the clamped point at the **home orientation** of the tool
//!    (the orientation at the E1 home, which the paper's environment also keeps);
//! 3. takes the solution only when the solve converged; otherwise the robot keeps its last good
//!    joints.
//!
//! The verdict ([`FollowVerdict`]) is *unreachable* when IK did not converge or when the target had
//! to be clamped: the robot cannot be at the point the user asked for in either case.
//!
//! [`IkFollow`] is the playground's default [`Driver`]: a follower that moves the robot at once.

use glam::{DAffine3, DMat3, DVec3};
use kinematics::{IkConfig, Robot, ik};
use robots::Aabb;

use crate::PlaygroundError;
use crate::driver::{Driver, Retarget, Rig};

/// What the user is told about the robot and the target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FollowVerdict {
    /// The target lies in the search box and IK converged there: the tool is at the target.
    Reached,
    /// IK did not converge (the robot kept its last good joints), or the target was outside
    /// the search box and was clamped to its boundary.
    Unreachable,
    /// The joints were set by hand (sliders, `setJoints`) since the last solve.
    Manual,
}

impl FollowVerdict {
    /// `"reached"`, `"unreachable"` or `"manual"` (the names `window.reachlab.state()` uses).
    pub fn as_str(&self) -> &'static str {
        match self {
            FollowVerdict::Reached => "reached",
            FollowVerdict::Unreachable => "unreachable",
            FollowVerdict::Manual => "manual",
        }
    }
}

/// The outcome of one [`Follower::follow`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowReport {
    /// The target as asked for, before clamping.
    pub requested: DVec3,
    /// The point IK aimed at: `requested` clamped into the search box.
    pub target: DVec3,
    /// `requested` lay outside the search box and was moved onto its boundary.
    pub clamped: bool,
    /// IK converged (every waypoint reached the solver's tolerance); the joints were updated.
    pub converged: bool,
}

impl FollowReport {
    /// [`FollowVerdict::Reached`] when IK converged on an unclamped target, else
    /// [`FollowVerdict::Unreachable`].
    pub fn verdict(&self) -> FollowVerdict {
        if self.converged && !self.clamped {
            FollowVerdict::Reached
        } else {
            FollowVerdict::Unreachable
        }
    }
}

/// Follows targets inside one search box at one tool orientation.
#[derive(Clone, Debug, PartialEq)]
pub struct Follower {
    search_box: Aabb,
    orientation: DMat3,
    config: IkConfig,
}

impl Follower {
    /// A follower for targets in `search_box`, holding the tool at `orientation` (world frame),
    /// with [`Follower::ik_config`]'s settings.
    pub fn new(search_box: Aabb, orientation: DMat3) -> Self {
        Self {
            search_box,
            orientation,
            config: Self::ik_config(),
        }
    }

    /// The solver settings for interactive following: the paper's Levenberg–Marquardt settings
    /// (5 waypoints, 100 updates each, tolerance 1e-30 on `½|e|²`) with **shortest-path slerp**
    /// ([`IkConfig::shortest_path`]).
    ///
    /// The paper's own slerp ([`kinematics::SlerpMode::Paper`]) interpolates the orientation
    /// without a hemisphere check: when the start and target quaternions have a negative dot
    /// product, the waypoints go the long way round and the solve usually fails at the second
    /// waypoint. That is faithful to the paper's code, and most of the UR3's IK failures in the
    /// paper are of this kind — but here it would make a target the arm can plainly reach
    /// "unreachable" depending on how the quaternions happen to be signed. The playground wants
    /// the honest geometric answer, so it interpolates the short way round.
    pub fn ik_config() -> IkConfig {
        IkConfig::shortest_path()
    }

    /// The search box targets are clamped into.
    pub fn search_box(&self) -> &Aabb {
        &self.search_box
    }

    /// The same follower with the orientation slerp `slerp` (the page's default is
    /// [`SlerpMode::ShortestPath`](kinematics::SlerpMode::ShortestPath); the paper's is
    /// [`SlerpMode::Paper`](kinematics::SlerpMode::Paper), see [`ik_config`](Self::ik_config)).
    pub fn with_slerp(mut self, slerp: kinematics::SlerpMode) -> Self {
        self.config.slerp = slerp;
        self
    }

    /// The orientation slerp IK uses.
    pub fn slerp(&self) -> kinematics::SlerpMode {
        self.config.slerp
    }

    /// The tool orientation IK holds (world frame).
    pub fn orientation(&self) -> DMat3 {
        self.orientation
    }

    /// Clamps `requested` into the search box and solves IK from `joints` to it; on convergence
    /// `joints` is replaced by the solution, otherwise left as it was.
    ///
    /// # Errors
    /// [`PlaygroundError::NonFiniteTarget`] (nothing changes);
    /// [`PlaygroundError::Kinematics`] when the solver refuses `joints` (wrong length, outside
    /// the limits).
    pub fn follow(
        &self,
        robot: &Robot,
        joints: &mut [f64],
        requested: DVec3,
    ) -> Result<FollowReport, PlaygroundError> {
        if !requested.is_finite() {
            return Err(PlaygroundError::NonFiniteTarget(requested.to_array()));
        }
        let target = self.search_box.clamp(requested);
        let pose = DAffine3::from_mat3_translation(self.orientation, target);
        let solution = ik::solve(robot, &pose, joints, &self.config)?;
        if solution.converged {
            joints.copy_from_slice(&solution.theta);
        }
        Ok(FollowReport {
            requested,
            target,
            clamped: target != requested,
            converged: solution.converged,
        })
    }
}

/// The IK-follow driver: the robot follows each new target at once, by [`Follower::follow`]
/// from its current joints; nothing animates.
#[derive(Clone, Debug, PartialEq)]
pub struct IkFollow {
    follower: Follower,
}

impl IkFollow {
    /// A driver that follows with `follower`.
    pub fn new(follower: Follower) -> Self {
        Self { follower }
    }

    /// The follower.
    pub fn follower(&self) -> &Follower {
        &self.follower
    }
}

impl Driver for IkFollow {
    fn retarget(&mut self, rig: &Rig<'_>, requested: DVec3) -> Result<Retarget, PlaygroundError> {
        let mut joints = rig.joints.to_vec();
        let report = self.follower.follow(rig.robot, &mut joints, requested)?;
        Ok(Retarget {
            report,
            joints: Some(joints),
        })
    }
}

#[cfg(test)]
mod tests {
    use robots::EnvId;

    use super::*;

    fn ur3() -> (Robot, Follower, Vec<f64>) {
        let package = robots::builtin("ur3").unwrap();
        let env = package.spec.env(EnvId::E1).unwrap().clone();
        let home_pose = package.robot.ee_pose(&env.home).unwrap();
        let follower = Follower::new(env.search_box, home_pose.matrix3);
        (package.robot, follower, env.home)
    }

    #[test]
    fn reaches_a_target_inside_the_box_at_the_home_orientation() {
        let (robot, follower, mut q) = ur3();
        let target = follower.search_box().centre() + DVec3::new(0.03, -0.05, 0.02);
        let report = follower.follow(&robot, &mut q, target).unwrap();
        assert!(report.converged && !report.clamped);
        assert_eq!(report.verdict(), FollowVerdict::Reached);
        let pose = robot.ee_pose(&q).unwrap();
        assert!(pose.translation.distance(target) < 1e-9);
        assert!(pose.matrix3.abs_diff_eq(follower.orientation(), 1e-9));
        assert!(robot.within_limits(&q));
    }

    #[test]
    fn clamps_a_target_outside_the_box_and_says_unreachable() {
        let (robot, follower, mut q) = ur3();
        let b = *follower.search_box();
        let requested = DVec3::new(b.max.x + 0.5, b.centre().y, b.min.z - 1.0);
        let report = follower.follow(&robot, &mut q, requested).unwrap();
        assert!(report.clamped);
        assert_eq!(report.requested, requested);
        assert_eq!(report.target, DVec3::new(b.max.x, b.centre().y, b.min.z));
        assert!(b.contains(report.target));
        assert_eq!(report.verdict(), FollowVerdict::Unreachable);
    }

    #[test]
    fn keeps_the_last_good_joints_when_ik_fails() {
        let (robot, _, mut q) = ur3();
        // A box far beyond the UR3's reach (0.5 m): the target is inside it, IK cannot converge.
        let far = Aabb {
            min: DVec3::new(2.0, 2.0, 2.0),
            max: DVec3::new(3.0, 3.0, 3.0),
        };
        let home_orientation = robot.ee_pose(&q).unwrap().matrix3;
        let follower = Follower::new(far, home_orientation);
        let before = q.clone();
        let report = follower.follow(&robot, &mut q, DVec3::splat(2.5)).unwrap();
        assert!(!report.converged && !report.clamped);
        assert_eq!(report.verdict(), FollowVerdict::Unreachable);
        assert_eq!(q, before);
    }

    #[test]
    fn refuses_non_finite_targets() {
        let (robot, follower, mut q) = ur3();
        let before = q.clone();
        let err = follower
            .follow(&robot, &mut q, DVec3::new(0.3, f64::NAN, 0.1))
            .unwrap_err();
        assert!(matches!(err, PlaygroundError::NonFiniteTarget(_)));
        assert_eq!(q, before);
    }

    /// Every robot reaches the centre of its own target box from its E1 home.
    #[test]
    fn every_robot_reaches_its_target_box_centre() {
        for id in robots::BUILTIN {
            let package = robots::builtin(id).unwrap();
            let env = package.spec.env(EnvId::E1).unwrap();
            let orientation = package.robot.ee_pose(&env.home).unwrap().matrix3;
            let follower = Follower::new(env.search_box, orientation);
            let mut q = env.home.clone();
            let report = follower
                .follow(&package.robot, &mut q, env.target_box.centre())
                .unwrap();
            assert_eq!(report.verdict(), FollowVerdict::Reached, "{id}");
        }
    }
}
