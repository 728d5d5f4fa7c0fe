use gym::GoalObs;
use serde::{Deserialize, Serialize};

/// How a goal observation becomes the network input: `achieved_goal ‖ desired_goal ‖
/// observation` (Gymnasium sorts dictionary keys; SB3's `CombinedExtractor` concatenates them in
/// that order), optionally clipped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationLayout {
    /// Length of `achieved_goal` and of `desired_goal`.
    pub goal_dim: usize,
    /// Length of `observation`.
    pub observation_dim: usize,
    /// Clip every input value to `[-c, c]` (the paper's Table A1 lists clipping to 1; its code ran
    /// without). `None`: no clipping.
    #[serde(default)]
    pub clip: Option<f32>,
}

impl ObservationLayout {
    /// The reach task's layout: goals of 3, observation of 6 (position, velocity), no clipping.
    pub fn reach() -> Self {
        Self {
            goal_dim: 3,
            observation_dim: 6,
            clip: None,
        }
    }

    /// Length of the network input.
    pub fn input_dim(&self) -> usize {
        2 * self.goal_dim + self.observation_dim
    }

    /// Whether an observation has the expected lengths.
    pub fn fits(&self, obs: &GoalObs) -> bool {
        obs.achieved_goal.len() == self.goal_dim
            && obs.desired_goal.len() == self.goal_dim
            && obs.observation.len() == self.observation_dim
    }

    /// Appends the network input for `obs` to `out` (clipped if the layout says so).
    pub fn write(&self, obs: &GoalObs, out: &mut Vec<f32>) {
        let start = out.len();
        obs.flatten_into(out);
        self.clip_in_place(&mut out[start..]);
    }

    /// Applies the layout's clipping to already flattened inputs.
    pub fn clip_in_place(&self, values: &mut [f32]) {
        if let Some(c) = self.clip {
            for v in values {
                *v = v.clamp(-c, c);
            }
        }
    }
}
