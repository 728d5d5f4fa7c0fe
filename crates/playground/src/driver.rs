//! Drivers: what moves the robot over time.
//!
//! The [`Playground`](crate::Playground) owns the joints and commits them (forward kinematics,
//! verdict); a [`Driver`] decides where they go:
//! - when the target moves ([`Driver::retarget`]): [`IkFollow`](crate::follow::IkFollow), the
//!   default, solves IK at once and hands back the joints; a planner would plan its path here
//!   and hand back none;
//! - on each animation frame while it [animates](Driver::is_animating) ([`Driver::advance`]),
//!   with a step of the playground's [`Clock`](crate::clock::Clock): a planner plays its path
//!   sample by sample, at the clock's speed, standing still while it is paused;
//! - when the joints are set by hand ([`Driver::interrupt`]): it drops what it was playing.
//!
//! The frame loop calls [`Playground::update`](crate::Playground::update) every frame and keeps
//! going while [`Playground::wants_frames`](crate::Playground::wants_frames): neither knows
//! which driver runs.

use std::fmt;

use glam::DVec3;
use kinematics::Robot;
use robots::EnvSpec;

use crate::PlaygroundError;
use crate::clock::Tick;
use crate::follow::FollowReport;

/// What a driver sees of the playground: the robot, its environment and where it is now.
#[derive(Clone, Copy, Debug)]
pub struct Rig<'a> {
    /// The kinematic model.
    pub robot: &'a Robot,
    /// The environment shown (search box, target box, obstacle).
    pub env: &'a EnvSpec,
    /// The joints the robot is at (on [`Driver::retarget`] from [`reset`](crate::Playground::reset):
    /// the home joints it starts from).
    pub joints: &'a [f64],
}

/// A driver's answer to a new target.
#[derive(Clone, Debug, PartialEq)]
pub struct Retarget {
    /// The target as requested and as aimed at, and the outcome the user is told.
    pub report: FollowReport,
    /// The joints to show now; `None` keeps the robot where it is (a planner moves it later,
    /// in [`Driver::advance`]).
    pub joints: Option<Vec<f64>>,
}

/// Moves the robot over time (see the [module docs](self)).
pub trait Driver: fmt::Debug {
    /// The target was moved to `requested` (not yet clamped); replaces whatever was playing.
    ///
    /// # Errors
    /// [`PlaygroundError::NonFiniteTarget`] and whatever the driver's maths refuses; the
    /// playground then changes nothing.
    fn retarget(&mut self, rig: &Rig<'_>, requested: DVec3) -> Result<Retarget, PlaygroundError>;

    /// One animation frame, `tick.dt_ms` of animation time after the last: the joints to show,
    /// `None` when the robot stays. Called only while [`is_animating`](Self::is_animating).
    ///
    /// # Errors
    /// Whatever the driver's maths refuses; the playground then interrupts the driver.
    fn advance(&mut self, rig: &Rig<'_>, tick: Tick) -> Result<Option<Vec<f64>>, PlaygroundError> {
        let _ = (rig, tick);
        Ok(None)
    }

    /// Whether [`advance`](Self::advance) has motion left to play.
    fn is_animating(&self) -> bool {
        false
    }

    /// The joints were set by hand: stop playing.
    fn interrupt(&mut self) {}
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;
    use std::rc::Rc;

    use super::*;
    use crate::{Playground, PointerButton};

    /// Animates for `frames` frames after each retarget, turning joint 0 a little per frame
    /// and adding up the animation time it was given.
    #[derive(Debug)]
    struct Fake {
        frames: usize,
        left: usize,
        played_ms: Rc<Cell<f64>>,
    }

    impl Driver for Fake {
        fn retarget(&mut self, _: &Rig<'_>, requested: DVec3) -> Result<Retarget, PlaygroundError> {
            self.left = self.frames;
            Ok(Retarget {
                report: FollowReport {
                    requested,
                    target: requested,
                    clamped: false,
                    converged: true,
                },
                joints: None,
            })
        }

        fn advance(
            &mut self,
            rig: &Rig<'_>,
            tick: Tick,
        ) -> Result<Option<Vec<f64>>, PlaygroundError> {
            self.left = self.left.saturating_sub(1);
            self.played_ms.set(self.played_ms.get() + tick.dt_ms);
            let mut joints = rig.joints.to_vec();
            joints[0] += 0.01;
            Ok(Some(joints))
        }

        fn is_animating(&self) -> bool {
            self.left > 0
        }

        fn interrupt(&mut self) {
            self.left = 0;
        }
    }

    fn with_fake(frames: usize) -> (Playground, Rc<Cell<f64>>) {
        let mut p = Playground::new("ur3").unwrap();
        let played_ms = Rc::new(Cell::new(0.0));
        p.set_driver(Box::new(Fake {
            frames,
            left: 0,
            played_ms: Rc::clone(&played_ms),
        }));
        (p, played_ms)
    }

    #[test]
    fn the_ik_follow_driver_never_animates() {
        let mut p = Playground::new("ur3").unwrap();
        p.set_target(p.target() + DVec3::new(0.0, 0.02, 0.0))
            .unwrap();
        assert!(!p.wants_frames());
        assert!(!p.update(16.0).unwrap(), "nothing to redraw");
    }

    #[test]
    fn an_animating_driver_asks_for_redraws_until_it_is_done() {
        let (mut p, played_ms) = with_fake(3);
        let q0 = p.joints()[0];
        p.set_target(p.target()).unwrap();
        assert_eq!(
            p.joints()[0],
            q0,
            "a planner moves the robot in update, not at once"
        );
        let mut redraws = 0;
        for frame in 0..10 {
            let animating = p.wants_frames();
            let changed = p.update(1000.0 + 16.0 * f64::from(frame)).unwrap();
            assert_eq!(changed, animating, "frame {frame}");
            redraws += usize::from(changed);
        }
        assert_eq!(redraws, 3);
        assert!(!p.wants_frames());
        assert!((p.joints()[0] - (q0 + 0.03)).abs() < 1e-12);
        assert_eq!(
            played_ms.get(),
            32.0,
            "the first frame is a zero step, then 16 ms each"
        );
    }

    #[test]
    fn pause_and_speed_act_on_the_animation_time() {
        let (mut p, played_ms) = with_fake(4);
        p.set_target(p.target()).unwrap();
        p.clock_mut().set_speed(2.0).unwrap();
        p.update(0.0).unwrap();
        p.update(10.0).unwrap();
        assert_eq!(played_ms.get(), 20.0);
        p.clock_mut().set_paused(true);
        assert!(!p.wants_frames(), "paused: the frame loop may sleep");
        assert!(!p.update(5_000.0).unwrap());
        p.clock_mut().set_paused(false);
        assert!(p.wants_frames());
        p.update(6_000.0).unwrap();
        p.update(6_010.0).unwrap();
        assert_eq!(played_ms.get(), 40.0, "no jump over the pause");
        assert!(!p.wants_frames());
    }

    #[test]
    fn joints_set_by_hand_interrupt_the_driver_and_drags_want_frames() {
        let (mut p, _) = with_fake(100);
        p.set_target(p.target()).unwrap();
        assert!(p.wants_frames());
        p.set_joint(1, -1.0).unwrap();
        assert!(!p.wants_frames());
        assert!(!p.update(0.0).unwrap());
        p.pointer_down(PointerButton::Primary, 2.0, 2.0, (800.0, 600.0));
        assert!(p.wants_frames(), "an orbit is in progress");
        p.pointer_up();
        assert!(!p.wants_frames());
    }
}
