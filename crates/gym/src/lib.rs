//! The goal-conditioned environment interface (Gymnasium-Robotics' `GoalEnv`, in Rust).
//!
//! An episode starts with [`GoalEnv::reset`] and advances with [`GoalEnv::step`]. Observations
//! are split as goal-conditioned learners need them ([`GoalObs`]): the `observation` proper, the
//! `achieved_goal` (what the agent currently achieves) and the `desired_goal`. The reward is a
//! pure function of achieved and desired goals ([`GoalEnv::compute_reward`]), so hindsight
//! experience replay can relabel stored transitions with other goals and recompute rewards in
//! batches.
//!
//! [`Step`] keeps `terminated` (the task's own end: bootstrap with zero value) apart from
//! `truncated` (the episode was cut short — time limit, a refused move — so the learner should
//! bootstrap through it).
//!
//! Values are `f32`, the neural-network boundary. Learners depend on this crate only, never on a
//! concrete environment.

use thiserror::Error;

/// A box of `f32` values: `low[i] ≤ x[i] ≤ high[i]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f32>,
    /// Upper bounds.
    pub high: Vec<f32>,
}

impl BoxSpace {
    /// The box `[low, high]^dim`.
    pub fn uniform(dim: usize, low: f32, high: f32) -> Self {
        Self {
            low: vec![low; dim],
            high: vec![high; dim],
        }
    }
    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.low.len()
    }
    /// Whether `x` has the right length, is finite and lies in the box.
    pub fn contains(&self, x: &[f32]) -> bool {
        x.len() == self.dim()
            && x.iter()
                .zip(self.low.iter().zip(&self.high))
                .all(|(v, (lo, hi))| v.is_finite() && lo <= v && v <= hi)
    }
    /// `x` clipped into the box, in place.
    pub fn clip(&self, x: &mut [f32]) {
        for (v, (lo, hi)) in x.iter_mut().zip(self.low.iter().zip(&self.high)) {
            *v = v.clamp(*lo, *hi);
        }
    }
}

/// The spaces of a goal environment.
#[derive(Debug, Clone, PartialEq)]
pub struct GoalSpaces {
    /// Actions.
    pub action: BoxSpace,
    /// `observation` (declared bounds; the environment documents whether values can leave them).
    pub observation: BoxSpace,
    /// `achieved_goal` and `desired_goal`.
    pub goal: BoxSpace,
}

impl GoalSpaces {
    /// Length of the flat network input `achieved_goal ‖ desired_goal ‖ observation`.
    pub fn flat_dim(&self) -> usize {
        2 * self.goal.dim() + self.observation.dim()
    }
}

/// A goal-conditioned observation.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GoalObs {
    /// The observation proper.
    pub observation: Vec<f32>,
    /// The goal the agent achieves now.
    pub achieved_goal: Vec<f32>,
    /// The goal it should achieve.
    pub desired_goal: Vec<f32>,
}

impl GoalObs {
    /// The flat vector `achieved_goal ‖ desired_goal ‖ observation` (the order SB3's
    /// `MultiInputPolicy` gets from Gymnasium's sorted dictionary keys).
    pub fn flatten(&self) -> Vec<f32> {
        let mut v = Vec::with_capacity(self.achieved_goal.len() * 2 + self.observation.len());
        self.flatten_into(&mut v);
        v
    }

    /// Appends the flat vector to `out`.
    pub fn flatten_into(&self, out: &mut Vec<f32>) {
        out.extend_from_slice(&self.achieved_goal);
        out.extend_from_slice(&self.desired_goal);
        out.extend_from_slice(&self.observation);
    }
}

/// What an environment reports besides the observation and reward.
pub trait StepInfo {
    /// Whether the task was achieved at this step.
    fn is_success(&self) -> bool;
}

/// The result of one step.
#[derive(Debug, Clone, PartialEq)]
pub struct Step<I> {
    /// Observation after the step.
    pub obs: GoalObs,
    /// Reward for the step.
    pub reward: f32,
    /// The task ended on its own (success): the value of the next state is zero.
    pub terminated: bool,
    /// The episode was cut short (time limit, a refused move): bootstrap through it.
    pub truncated: bool,
    /// Extra information.
    pub info: I,
}

impl<I> Step<I> {
    /// The episode is over (terminated or truncated).
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// Errors any goal environment can report.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum GymError {
    /// The action has the wrong length or holds NaN / infinity; the state is unchanged.
    #[error("invalid action: {reason}")]
    InvalidAction {
        /// What is wrong.
        reason: String,
    },
    /// `step` after the episode ended; call `reset` first.
    #[error("the episode is over: call reset before stepping again")]
    NeedsReset,
    /// Anything environment-specific.
    #[error("{0}")]
    Env(String),
    /// [`GoalEnv::compute_rewards`] got goal batches that do not fit together: `achieved` and
    /// `desired` must have the same length, a positive whole number of values (the goal
    /// dimension) per reward in `out`, and no goals at all when `out` is empty.
    #[error(
        "goal batches do not fit: {achieved} achieved and {desired} desired values for {out} rewards (equal lengths, the same positive number of values per reward)"
    )]
    GoalLengths {
        /// Length of `achieved`.
        achieved: usize,
        /// Length of `desired`.
        desired: usize,
        /// Length of `out` (rewards asked for).
        out: usize,
    },
}

/// A goal-conditioned environment.
pub trait GoalEnv {
    /// Per-step information.
    type Info: StepInfo + Clone;

    /// The spaces.
    fn spaces(&self) -> GoalSpaces;

    /// Starts an episode. `Some(seed)` reseeds the environment's random generator first; `None`
    /// continues its stream (so a seeded first reset makes every later episode reproducible).
    ///
    /// # Errors
    /// Environment-specific failures.
    fn reset(&mut self, seed: Option<u64>) -> Result<(GoalObs, Self::Info), GymError>;

    /// Applies an action.
    ///
    /// # Errors
    /// [`GymError::InvalidAction`] (the state is then unchanged), [`GymError::NeedsReset`].
    fn step(&mut self, action: &[f32]) -> Result<Step<Self::Info>, GymError>;

    /// The reward for achieving `achieved` when `desired` was asked: a pure function of its
    /// arguments and the task's constants (never of the episode's state), so that HER can
    /// relabel. `info` is the step's info where the caller has it (relabelled samples pass
    /// `None`).
    ///
    /// # Errors
    /// Goals of the wrong length (an environment-specific error).
    fn compute_reward(
        &self,
        achieved: &[f32],
        desired: &[f32],
        info: Option<&Self::Info>,
    ) -> Result<f32, GymError>;

    /// The reward of a stored transition whose next observation's `observation` part is
    /// `observation`, for achieving `achieved` when `desired` was asked. Tasks whose reward
    /// depends on episode state the agent observes (an obstacle drawn per episode) read that
    /// state from `observation`, so that HER, relabelling the goals, keeps the transition's own
    /// obstacle. The default ignores `observation`.
    ///
    /// # Errors
    /// As [`GoalEnv::compute_reward`], or an observation too short for the task.
    fn compute_reward_observed(
        &self,
        observation: &[f32],
        achieved: &[f32],
        desired: &[f32],
    ) -> Result<f32, GymError> {
        let _ = observation;
        self.compute_reward(achieved, desired, None)
    }

    /// [`GoalEnv::compute_reward`] over a batch of goals laid out back to back
    /// (`achieved.len() == desired.len() == out.len() * goal_dim`, `goal_dim ≥ 1`); the goal
    /// dimension is inferred from the lengths.
    ///
    /// # Errors
    /// [`GymError::GoalLengths`] when the lengths do not fit (a goal dimension of zero
    /// included); `out` is then unchanged.
    fn compute_rewards(
        &self,
        achieved: &[f32],
        desired: &[f32],
        out: &mut [f32],
    ) -> Result<(), GymError> {
        let goal_dim =
            goal_dim_of(achieved.len(), desired.len(), out.len()).ok_or(GymError::GoalLengths {
                achieved: achieved.len(),
                desired: desired.len(),
                out: out.len(),
            })?;
        if goal_dim == 0 {
            // No rewards asked for, no goals given.
            return Ok(());
        }
        for ((a, d), r) in achieved
            .chunks_exact(goal_dim)
            .zip(desired.chunks_exact(goal_dim))
            .zip(out.iter_mut())
        {
            *r = self.compute_reward(a, d, None)?;
        }
        Ok(())
    }
}

/// The goal dimension of a batch of `out` rewards over `achieved` and `desired` values laid out
/// back to back: `Some(0)` for an empty batch, `None` when the lengths do not fit.
fn goal_dim_of(achieved: usize, desired: usize, out: usize) -> Option<usize> {
    if achieved != desired {
        return None;
    }
    if out == 0 {
        return (achieved == 0).then_some(0);
    }
    (achieved > 0 && achieved.is_multiple_of(out)).then_some(achieved / out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn box_space_contains_and_clips() {
        let s = BoxSpace::uniform(3, -1.0, 1.0);
        assert!(s.contains(&[0.0, 1.0, -1.0]));
        assert!(!s.contains(&[0.0, 1.1, 0.0]));
        assert!(!s.contains(&[0.0, f32::NAN, 0.0]));
        assert!(!s.contains(&[0.0, 0.0]));
        let mut x = [2.0, -3.0, 0.5];
        s.clip(&mut x);
        assert_eq!(x, [1.0, -1.0, 0.5]);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn flatten_is_achieved_desired_observation() {
        let o = GoalObs {
            observation: vec![1.0, 2.0],
            achieved_goal: vec![3.0],
            desired_goal: vec![4.0],
        };
        assert_eq!(o.flatten(), vec![3.0, 4.0, 1.0, 2.0]);
    }

    /// A goal environment whose reward is minus the L1 distance between the goals.
    struct L1Goals;

    #[derive(Debug, Clone)]
    struct NoInfo;

    impl StepInfo for NoInfo {
        fn is_success(&self) -> bool {
            false
        }
    }

    impl GoalEnv for L1Goals {
        type Info = NoInfo;
        fn spaces(&self) -> GoalSpaces {
            GoalSpaces {
                action: BoxSpace::uniform(1, -1.0, 1.0),
                observation: BoxSpace::uniform(1, -1.0, 1.0),
                goal: BoxSpace::uniform(2, -1.0, 1.0),
            }
        }
        fn reset(&mut self, _seed: Option<u64>) -> Result<(GoalObs, NoInfo), GymError> {
            Ok((GoalObs::default(), NoInfo))
        }
        fn step(&mut self, _action: &[f32]) -> Result<Step<NoInfo>, GymError> {
            Err(GymError::NeedsReset)
        }
        fn compute_reward(
            &self,
            achieved: &[f32],
            desired: &[f32],
            _info: Option<&NoInfo>,
        ) -> Result<f32, GymError> {
            Ok(-achieved
                .iter()
                .zip(desired)
                .map(|(a, d)| (a - d).abs())
                .sum::<f32>())
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn compute_rewards_goes_goal_by_goal() {
        let mut out = [0.0; 2];
        L1Goals
            .compute_rewards(&[0.0, 0.0, 1.0, 1.0], &[1.0, 0.0, 1.0, 3.0], &mut out)
            .unwrap();
        assert_eq!(out, [-1.0, -2.0]);
        // An empty batch is no work, not an error.
        L1Goals.compute_rewards(&[], &[], &mut []).unwrap();
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn compute_rewards_refuses_lengths_that_do_not_fit() {
        // (achieved, desired, out): a goal dimension of zero; achieved and desired of different
        // lengths; lengths that are not a multiple of out; goals for no rewards.
        for (achieved, desired, out) in [(0, 0, 2), (4, 2, 2), (4, 6, 2), (5, 5, 2), (2, 2, 0)] {
            let mut rewards = vec![7.0; out];
            let result =
                L1Goals.compute_rewards(&vec![0.0; achieved], &vec![0.0; desired], &mut rewards);
            assert_eq!(
                result,
                Err(GymError::GoalLengths {
                    achieved,
                    desired,
                    out
                })
            );
            assert!(rewards.iter().all(|&r| r == 7.0), "out was written");
        }
    }
}
