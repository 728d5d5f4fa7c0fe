//! Animation time: the frame loop's timestamps turned into steps a [`Driver`](crate::Driver)
//! plays, at a speed, with pause.
//!
//! The clock has no time source of its own: whoever runs the frame loop passes its timestamps
//! (`requestAnimationFrame`'s on the web, any monotonic milliseconds elsewhere) to
//! [`Playground::update`](crate::Playground::update), which ticks the clock only while the
//! driver animates. When the loop goes idle the clock [rests](Clock::rest), so the first step
//! after a pause or an idle page is zero, not the time spent idle.

use crate::PlaygroundError;

/// One step of animation time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tick {
    /// The frame's timestamp (milliseconds, as given to [`Clock::tick`]).
    pub now_ms: f64,
    /// Animation time since the previous tick: real time times the speed, capped at
    /// [`Clock::MAX_STEP_MS`] of real time; 0 on the first tick after a rest and while paused.
    pub dt_ms: f64,
}

/// Turns frame timestamps into animation steps (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// The previous tick's timestamp; `None` after a rest.
    last_ms: Option<f64>,
    speed: f64,
    paused: bool,
}

impl Default for Clock {
    /// Real speed, playing.
    fn default() -> Self {
        Self {
            last_ms: None,
            speed: 1.0,
            paused: false,
        }
    }
}

impl Clock {
    /// The longest real-time step a tick plays: a frame after a long stall (a background tab,
    /// a debugger) moves the animation on by this much, not by the whole stall.
    pub const MAX_STEP_MS: f64 = 100.0;

    /// The step from the previous tick to `now_ms`. Timestamps that are not finite or go
    /// backwards give a zero step (the clock keeps the later one).
    pub fn tick(&mut self, now_ms: f64) -> Tick {
        if !now_ms.is_finite() {
            return Tick { now_ms, dt_ms: 0.0 };
        }
        let real = self
            .last_ms
            .map_or(0.0, |last| (now_ms - last).clamp(0.0, Self::MAX_STEP_MS));
        self.last_ms = Some(self.last_ms.map_or(now_ms, |last| last.max(now_ms)));
        let dt_ms = if self.paused { 0.0 } else { real * self.speed };
        Tick { now_ms, dt_ms }
    }

    /// Forgets the previous tick: the next one is a zero step. For when the frame loop stops.
    pub fn rest(&mut self) {
        self.last_ms = None;
    }

    /// Animation time per real time (1: real time).
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Sets the speed.
    ///
    /// # Errors
    /// [`PlaygroundError::InvalidSpeed`] unless `speed` is finite and positive (pause with
    /// [`set_paused`](Self::set_paused) instead of a zero speed); the speed stays.
    pub fn set_speed(&mut self, speed: f64) -> Result<(), PlaygroundError> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(PlaygroundError::InvalidSpeed { speed });
        }
        self.speed = speed;
        Ok(())
    }

    /// Whether animation time stands still.
    pub fn is_paused(&self) -> bool {
        self.paused
    }

    /// Pauses (`true`) or plays (`false`); resuming starts with a zero step.
    pub fn set_paused(&mut self, paused: bool) {
        if self.paused && !paused {
            self.rest();
        }
        self.paused = paused;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_real_time_times_speed_starting_from_zero() {
        let mut clock = Clock::default();
        assert_eq!(clock.tick(1000.0).dt_ms, 0.0);
        assert_eq!(clock.tick(1016.0).dt_ms, 16.0);
        clock.set_speed(0.5).unwrap();
        assert_eq!(clock.tick(1036.0).dt_ms, 10.0);
        assert_eq!(clock.speed(), 0.5);
        clock.rest();
        assert_eq!(clock.tick(5000.0).dt_ms, 0.0, "no jump after a rest");
    }

    #[test]
    fn stalls_are_capped_and_backward_or_broken_timestamps_give_zero_steps() {
        let mut clock = Clock::default();
        clock.tick(0.0);
        assert_eq!(clock.tick(10_000.0).dt_ms, Clock::MAX_STEP_MS);
        assert_eq!(clock.tick(9_000.0).dt_ms, 0.0);
        assert_eq!(
            clock.tick(10_010.0).dt_ms,
            10.0,
            "measured from the later stamp"
        );
        assert_eq!(clock.tick(f64::NAN).dt_ms, 0.0);
        assert_eq!(clock.tick(10_020.0).dt_ms, 10.0);
    }

    #[test]
    fn pause_stops_time_and_resuming_does_not_jump() {
        let mut clock = Clock::default();
        clock.tick(0.0);
        clock.set_paused(true);
        assert!(clock.is_paused());
        assert_eq!(clock.tick(16.0).dt_ms, 0.0);
        clock.set_paused(false);
        assert_eq!(clock.tick(5_000.0).dt_ms, 0.0);
        assert_eq!(clock.tick(5_016.0).dt_ms, 16.0);
    }

    #[test]
    fn speeds_must_be_finite_and_positive() {
        let mut clock = Clock::default();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                clock.set_speed(bad),
                Err(PlaygroundError::InvalidSpeed { .. })
            ));
        }
        assert_eq!(clock.speed(), 1.0);
    }
}
