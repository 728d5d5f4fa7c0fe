//! Joint trajectories: LSPB (linear segment with parabolic blends, "trapezoidal") and quintic
//! polynomial profiles from rest to rest, sampled at a fixed rate.
//!
//! The paper's environment moves every joint from its current value to the IK result along one
//! of these profiles, 0.1 s long and sampled at 1 kHz (101 samples, both ends included). Its
//! published runs used the quintic; its text and its later code the LSPB.

/// A rest-to-rest profile `s(t)` from `s0` to `s1` over `[0, duration]` (serialised as
/// `lspb` / `quintic`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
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
        let (t_last, t_prev) = (
            self.timing.time(n - 1),
            self.timing.time(n.saturating_sub(2)),
        );
        let d = self.timing.duration;
        for ((o, &a), &b) in out.iter_mut().zip(&self.start).zip(&self.end) {
            let last = self.profile.position(a, b, t_last, d);
            let prev = self.profile.position(a, b, t_prev, d);
            *o = (last - prev) / self.timing.dt();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn end_points_and_zero_end_velocities_for_random_moves() {
        let mut rng = StdRng::seed_from_u64(3);
        for _ in 0..1000 {
            let (s0, s1) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let tf = rng.random_range(0.05..2.0);
            for p in [Profile::Lspb, Profile::Quintic] {
                assert!((p.position(s0, s1, 0.0, tf) - s0).abs() < 1e-12);
                assert!((p.position(s0, s1, tf, tf) - s1).abs() < 1e-12);
                assert!(p.velocity(s0, s1, 0.0, tf).abs() < 1e-12);
                assert!(p.velocity(s0, s1, tf, tf).abs() < 1e-9);
                // Monotone between the end points.
                let mut last = s0;
                for i in 1..=100 {
                    let s = p.position(s0, s1, tf * i as f64 / 100.0, tf);
                    assert!((s - last) * (s1 - s0) >= -1e-12);
                    last = s;
                }
            }
            // Position is continuous at the LSPB blend boundaries.
            let eps = 1e-9;
            for tb in [tf / 3.0, 2.0 * tf / 3.0] {
                let a = Profile::Lspb.position(s0, s1, tb - eps, tf);
                let b = Profile::Lspb.position(s0, s1, tb + eps, tf);
                assert!((a - b).abs() < 1e-6);
            }
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn lspb_peak_velocity_is_one_and_a_half_times_the_mean() {
        let mut rng = StdRng::seed_from_u64(4);
        for _ in 0..1000 {
            let (s0, s1) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let tf = rng.random_range(0.05..2.0);
            let peak = (0..=1000)
                .map(|i| {
                    Profile::Lspb
                        .velocity(s0, s1, tf * i as f64 / 1000.0, tf)
                        .abs()
                })
                .fold(0.0, f64::max);
            let expected = 1.5 * (s1 - s0).abs() / tf;
            assert!((peak - expected).abs() <= 1e-9 * expected.max(1.0));
            // Velocity is the derivative of position.
            let t = rng.random_range(0.0..tf);
            let h = 1e-6 * tf;
            for p in [Profile::Lspb, Profile::Quintic] {
                let fd =
                    (p.position(s0, s1, t + h, tf) - p.position(s0, s1, t - h, tf)) / (2.0 * h);
                assert!((fd - p.velocity(s0, s1, t, tf)).abs() < 1e-4 * (1.0 + expected));
            }
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn sampled_move_matches_the_paper_timing() {
        let timing = Timing::default();
        assert_eq!(timing.samples(), 101);
        let start = [0.0, 1.0];
        let end = [1.0, -1.0];
        let traj = JointTrajectory::new(Profile::Lspb, timing, &start, &end);
        let samples: Vec<Vec<f64>> = traj.samples().collect();
        assert_eq!(samples.len(), 101);
        assert_eq!(samples[0], start.to_vec());
        assert!((samples[100][0] - 1.0).abs() < 1e-15 && (samples[100][1] + 1.0).abs() < 1e-15);
        // The paper's measured facts: s[1] = 0.000225 Δ, s[50] = 0.5 Δ.
        assert!((samples[1][0] - 0.000225).abs() < 1e-12);
        assert!((samples[50][0] - 0.5).abs() < 1e-12);
        let mut v = [0.0; 2];
        traj.final_velocity_into(&mut v);
        assert!(
            (v[0] - 0.225).abs() < 1e-9 && (v[1] + 0.45).abs() < 1e-9,
            "{v:?}"
        );
        let quintic = JointTrajectory::new(Profile::Quintic, timing, &start, &end);
        quintic.final_velocity_into(&mut v);
        assert!((v[0] - 0.009_850_6).abs() < 1e-6, "{v:?}");
    }
}
