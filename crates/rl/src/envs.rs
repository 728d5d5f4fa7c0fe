//! Two tiny goal environments for tests and teaching, in the spirit of Stable-Baselines3's
//! `common/envs`: a dense point-reaching task every algorithm should learn in a few thousand
//! steps, and the bit-flipping task whose sparse reward only hindsight relabelling overcomes.

use gym::{BoxSpace, GoalEnv, GoalObs, GoalSpaces, GymError, Step, StepInfo};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// Step information of the test environments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimpleInfo {
    /// The goal was reached.
    pub is_success: bool,
}

impl StepInfo for SimpleInfo {
    fn is_success(&self) -> bool {
        self.is_success
    }
}

fn check_action(action: &[f32], dim: usize) -> Result<(), GymError> {
    if action.len() != dim || action.iter().any(|a| !a.is_finite()) {
        return Err(GymError::InvalidAction {
            reason: format!("expected {dim} finite values, got {action:?}"),
        });
    }
    Ok(())
}

/// A point in the plane moving `0.1 · a` per step towards a goal: reward `−|p − g|`, success
/// within 0.05, at most 30 steps.
#[derive(Debug, Clone)]
pub struct PointReach {
    rng: Xoshiro256PlusPlus,
    p: [f32; 2],
    g: [f32; 2],
    steps: u32,
    done: bool,
}

impl Default for PointReach {
    fn default() -> Self {
        Self::new()
    }
}

impl PointReach {
    /// Success radius.
    pub const THRESHOLD: f32 = 0.05;
    /// Episode length.
    pub const MAX_STEPS: u32 = 30;

    /// A new environment.
    pub fn new() -> Self {
        Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(0),
            p: [0.0; 2],
            g: [0.0; 2],
            steps: 0,
            done: true,
        }
    }

    fn obs(&self) -> GoalObs {
        GoalObs {
            observation: self.p.to_vec(),
            achieved_goal: self.p.to_vec(),
            desired_goal: self.g.to_vec(),
        }
    }

    fn distance(a: &[f32], b: &[f32]) -> f32 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f32>()
            .sqrt()
    }
}

impl GoalEnv for PointReach {
    type Info = SimpleInfo;

    fn spaces(&self) -> GoalSpaces {
        GoalSpaces {
            action: BoxSpace::uniform(2, -1.0, 1.0),
            observation: BoxSpace::uniform(2, -1.0, 1.0),
            goal: BoxSpace::uniform(2, -1.0, 1.0),
        }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, SimpleInfo), GymError> {
        if let Some(seed) = seed {
            self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        }
        self.p = [
            self.rng.random_range(-0.8..0.8),
            self.rng.random_range(-0.8..0.8),
        ];
        self.g = [
            self.rng.random_range(-0.8..0.8),
            self.rng.random_range(-0.8..0.8),
        ];
        self.steps = 0;
        self.done = false;
        let is_success = Self::distance(&self.p, &self.g) < Self::THRESHOLD;
        Ok((self.obs(), SimpleInfo { is_success }))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step<SimpleInfo>, GymError> {
        if self.done {
            return Err(GymError::NeedsReset);
        }
        check_action(action, 2)?;
        for (p, a) in self.p.iter_mut().zip(action) {
            *p = (*p + 0.1 * a.clamp(-1.0, 1.0)).clamp(-1.0, 1.0);
        }
        self.steps += 1;
        let d = Self::distance(&self.p, &self.g);
        let terminated = d < Self::THRESHOLD;
        let truncated = self.steps >= Self::MAX_STEPS;
        self.done = terminated || truncated;
        Ok(Step {
            obs: self.obs(),
            reward: -d,
            terminated,
            truncated,
            info: SimpleInfo {
                is_success: terminated,
            },
        })
    }

    fn compute_reward(
        &self,
        achieved: &[f32],
        desired: &[f32],
        _info: Option<&SimpleInfo>,
    ) -> Result<f32, GymError> {
        Ok(-Self::distance(achieved, desired))
    }
}

/// Bit flipping (Andrychowicz et al. 2017), continuous actions as SB3's `BitFlippingEnv` with
/// `continuous=True`: every bit whose action is positive flips. Reward 0 at the goal, −1
/// elsewhere; at most `n` steps.
#[derive(Debug, Clone)]
pub struct BitFlipping {
    n: usize,
    rng: Xoshiro256PlusPlus,
    state: Vec<f32>,
    goal: Vec<f32>,
    steps: usize,
    done: bool,
}

impl BitFlipping {
    /// `n` bits.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            rng: Xoshiro256PlusPlus::seed_from_u64(0),
            state: vec![0.0; n],
            goal: vec![0.0; n],
            steps: 0,
            done: true,
        }
    }

    fn obs(&self) -> GoalObs {
        GoalObs {
            observation: self.state.clone(),
            achieved_goal: self.state.clone(),
            desired_goal: self.goal.clone(),
        }
    }
}

impl GoalEnv for BitFlipping {
    type Info = SimpleInfo;

    fn spaces(&self) -> GoalSpaces {
        GoalSpaces {
            action: BoxSpace::uniform(self.n, -1.0, 1.0),
            observation: BoxSpace::uniform(self.n, 0.0, 1.0),
            goal: BoxSpace::uniform(self.n, 0.0, 1.0),
        }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, SimpleInfo), GymError> {
        if let Some(seed) = seed {
            self.rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        }
        loop {
            self.state = (0..self.n)
                .map(|_| f32::from(u8::from(self.rng.random_bool(0.5))))
                .collect();
            self.goal = (0..self.n)
                .map(|_| f32::from(u8::from(self.rng.random_bool(0.5))))
                .collect();
            if self.state != self.goal {
                break;
            }
        }
        self.steps = 0;
        self.done = false;
        Ok((self.obs(), SimpleInfo { is_success: false }))
    }

    fn step(&mut self, action: &[f32]) -> Result<Step<SimpleInfo>, GymError> {
        if self.done {
            return Err(GymError::NeedsReset);
        }
        check_action(action, self.n)?;
        for (s, a) in self.state.iter_mut().zip(action) {
            if *a > 0.0 {
                *s = 1.0 - *s;
            }
        }
        self.steps += 1;
        let terminated = self.state == self.goal;
        let truncated = self.steps >= self.n;
        self.done = terminated || truncated;
        Ok(Step {
            obs: self.obs(),
            reward: if terminated { 0.0 } else { -1.0 },
            terminated,
            truncated,
            info: SimpleInfo {
                is_success: terminated,
            },
        })
    }

    fn compute_reward(
        &self,
        achieved: &[f32],
        desired: &[f32],
        _info: Option<&SimpleInfo>,
    ) -> Result<f32, GymError> {
        Ok(if achieved == desired { 0.0 } else { -1.0 })
    }
}
