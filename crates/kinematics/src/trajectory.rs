//! Joint trajectories: LSPB (linear segment with parabolic blends, "trapezoidal") and quintic
//! polynomial profiles from rest to rest, sampled at a fixed rate.
//!
//! The paper's environment moves every joint from its current value to the IK result along one
//! of these profiles, 0.1 s long and sampled at 1 kHz (101 samples, both ends included). Its
//! published runs used the quintic; its text and its later code the LSPB.

/// A rest-to-rest profile `s(t)` from `s0` to `s1` over `[0, duration]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Profile {
    /// Constant acceleration for the first third, constant velocity `1.5 Δ / t_f`, constant
    /// deceleration for the last third (blend time `t_f / 3`, acceleration `4.5 Δ / t_f²`).
    #[default]
    Lspb,
    /// `s0 + Δ (10τ³ − 15τ⁴ + 6τ⁵)`, `τ = t / t_f`: zero velocity and acceleration at both ends.
    Quintic,
}

impl Profile {
    /// Position at time `t` (clamped to `[0, duration]`).
    pub fn position(&self, s0: f64, s1: f64, t: f64, duration: f64) -> f64 {
        let d = s1 - s0;
        let t = t.clamp(0.0, duration);
        match self {
            Profile::Lspb => {
                let v = 1.5 * d / duration;
                let blend = duration / 3.0;
                let a = 4.5 * d / (duration * duration);
                if t <= blend {
                    s0 + 0.5 * a * t * t
                } else if t <= duration - blend {
                    s0 - 0.5 * v * blend + v * t
                } else {
                    s1 - 0.5 * a * duration * duration + a * duration * t - 0.5 * a * t * t
                }
            }
            Profile::Quintic => {
                let tau = t / duration;
                let tau3 = tau * tau * tau;
                s0 + d * (10.0 * tau3 - 15.0 * tau3 * tau + 6.0 * tau3 * tau * tau)
            }
        }
    }

    /// Velocity at time `t` (clamped to `[0, duration]`).
    pub fn velocity(&self, s0: f64, s1: f64, t: f64, duration: f64) -> f64 {
        let d = s1 - s0;
        let t = t.clamp(0.0, duration);
        match self {
            Profile::Lspb => {
                let blend = duration / 3.0;
                let a = 4.5 * d / (duration * duration);
                if t <= blend {
                    a * t
                } else if t <= duration - blend {
                    1.5 * d / duration
                } else {
                    a * (duration - t)
                }
            }
            Profile::Quintic => {
                let tau = t / duration;
                d / duration * (30.0 * tau * tau - 60.0 * tau * tau * tau + 30.0 * tau.powi(4))
            }
        }
    }

    /// Acceleration at time `t` (clamped to `[0, duration]`).
    pub fn acceleration(&self, s0: f64, s1: f64, t: f64, duration: f64) -> f64 {
        let d = s1 - s0;
        let t = t.clamp(0.0, duration);
        match self {
            Profile::Lspb => {
                let blend = duration / 3.0;
                let a = 4.5 * d / (duration * duration);
                if t < blend {
                    a
                } else if t <= duration - blend {
                    0.0
                } else {
                    -a
                }
            }
            Profile::Quintic => {
                let tau = t / duration;
                d / (duration * duration) * (60.0 * tau - 180.0 * tau * tau + 120.0 * tau.powi(3))
            }
        }
    }
}

/// Timing of a sampled move: `duration` seconds at `rate_hz`, both ends sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timing {
    /// Length of the move in seconds (the paper: 0.1).
    pub duration: f64,
    /// Samples per second (the paper: 1000).
    pub rate_hz: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Self {
            duration: 0.1,
            rate_hz: 1000.0,
        }
    }
}

impl Timing {
    /// Sample period.
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Number of samples, both ends included (`round(duration · rate) + 1`; 101 by default).
    pub fn samples(&self) -> usize {
        (self.duration * self.rate_hz).round() as usize + 1
    }

    /// Time of sample `i` (`i · dt`, as `numpy.arange` gives it).
    pub fn time(&self, i: usize) -> f64 {
        i as f64 * self.dt()
    }
}

/// A sampled joint-space move from `start` to `end`, every joint on the same profile.
#[derive(Debug, Clone, PartialEq)]
pub struct JointTrajectory {
    /// Profile.
    pub profile: Profile,
    /// Timing.
    pub timing: Timing,
    /// Start joint values.
    pub start: Vec<f64>,
    /// End joint values.
    pub end: Vec<f64>,
}

impl JointTrajectory {
    /// A move from `start` to `end` (same length).
    pub fn new(profile: Profile, timing: Timing, start: &[f64], end: &[f64]) -> Self {
        Self {
            profile,
            timing,
            start: start.to_vec(),
            end: end.to_vec(),
        }
    }

    /// Joint values at sample `i` into `out`.
    pub fn sample_into(&self, i: usize, out: &mut [f64]) {
        let t = self.timing.time(i);
        for ((o, &a), &b) in out.iter_mut().zip(&self.start).zip(&self.end) {
            *o = self.profile.position(a, b, t, self.timing.duration);
        }
    }

    /// Every sample, in order.
    pub fn samples(&self) -> impl Iterator<Item = Vec<f64>> + '_ {
        (0..self.timing.samples()).map(|i| {
            let mut q = vec![0.0; self.start.len()];
            self.sample_into(i, &mut q);
            q
        })
    }

    /// The joint velocity a position-controlled simulator reports after the move: the finite
    /// difference of the last two samples, `(s[N−1] − s[N−2]) / dt`. For the default timing this
    /// is `0.225 · Δ` per second for the LSPB and `≈ 0.00985 · Δ` for the quintic. The paper's
    /// observation velocity is built from it.
    pub fn final_velocity_into(&self, out: &mut [f64]) {
        let n = self.timing.samples();
        let (t_last, t_prev) = (self.timing.time(n - 1), self.timing.time(n.saturating_sub(2)));
        let d = self.timing.duration;
        for ((o, &a), &b) in out.iter_mut().zip(&self.start).zip(&self.end) {
            let last = self.profile.position(a, b, t_last, d);
            let prev = self.profile.position(a, b, t_prev, d);
            *o = (last - prev) / self.timing.dt();
        }
    }
}
