//! The replay buffer, with Hindsight Experience Replay as a way of sampling it.
//!
//! Transitions are stored as flat network inputs (`achieved_goal ‖ desired_goal ‖ observation`),
//! so relabelling a goal is overwriting the `desired_goal` slice of both the observation and
//! the next observation. `terminated` and `truncated` are kept apart: the TD target bootstraps
//! through a truncation (a time limit, a refused move) and stops only at a termination.
//!
//! With HER ([`ReplayBuffer::with_her`]) a batch is `her_ratio = 1 − 1/(k+1)` relabelled samples
//! and the rest real ones, drawn only from finished episodes, as Stable-Baselines3's
//! `HerReplayBuffer` does. A relabelled sample keeps its stored `terminated` flag (SB3 does not
//! recompute it either) and gets its reward recomputed by the environment's pure
//! `compute_reward(next achieved goal, new goal)`.

use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

use crate::RlError;
use crate::config::{GoalSelection, HerConfig};

/// One transition, as network inputs.
#[derive(Debug, Clone, Copy)]
pub struct Transition<'a> {
    /// Flat observation before the step.
    pub obs: &'a [f32],
    /// Action taken, in `[-1, 1]`.
    pub action: &'a [f32],
    /// Reward received.
    pub reward: f32,
    /// Flat observation after the step (the final one, before any reset).
    pub next_obs: &'a [f32],
    /// The task ended: do not bootstrap.
    pub terminated: bool,
    /// The episode was cut short: bootstrap through it.
    pub truncated: bool,
}

/// A minibatch, row-major.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Batch {
    /// `[size, obs_dim]`.
    pub obs: Vec<f32>,
    /// `[size, action_dim]`.
    pub actions: Vec<f32>,
    /// `[size]`.
    pub rewards: Vec<f32>,
    /// `[size, obs_dim]`.
    pub next_obs: Vec<f32>,
    /// `[size]`: `1 − terminated` (truncation does not stop the bootstrap).
    pub not_done: Vec<f32>,
    /// Rows.
    pub size: usize,
}

impl Batch {
    fn clear(&mut self) {
        self.obs.clear();
        self.actions.clear();
        self.rewards.clear();
        self.next_obs.clear();
        self.not_done.clear();
        self.size = 0;
    }
}

/// A ring buffer of transitions.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ReplayBuffer {
    capacity: usize,
    obs_dim: usize,
    action_dim: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    rewards: Vec<f32>,
    next_obs: Vec<f32>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    /// Next slot to write.
    pos: usize,
    /// Slots written (≤ capacity).
    len: usize,
    her: Option<HerState>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct HerState {
    config: HerConfig,
    goal_dim: usize,
    /// Slot of the first transition of each slot's episode.
    ep_start: Vec<usize>,
    /// Length of each slot's episode; 0 while the episode runs or after it was overwritten.
    ep_length: Vec<usize>,
    /// Slot where the running episode started.
    current_start: usize,
    /// Transitions of the running episode.
    current_len: usize,
    /// Transitions that belong to finished, intact episodes (the sampleable ones).
    valid: usize,
}

impl HerState {
    /// What sampling and overwriting rely on, for a state read from a file: every stored slot
    /// belongs to an episode whose slots all say so, `valid` counts them, the running episode
    /// ends at the last slot written. Checked so that a garbled buffer file is refused instead
    /// of indexing out of bounds, underflowing `valid` or sampling for ever.
    fn check(&self, capacity: usize, obs_dim: usize, len: usize) -> Result<(), &'static str> {
        if self.goal_dim == 0 || self.goal_dim.checked_mul(2).is_none_or(|g| g > obs_dim) {
            return Err("HER goal size");
        }
        if self.ep_start.len() != len || self.ep_length.len() != len {
            return Err("HER episode arrays");
        }
        let mut valid = 0;
        for s in 0..len {
            let (start, length) = (self.ep_start[s], self.ep_length[s]);
            if start >= len {
                return Err("HER episode start");
            }
            if length == 0 {
                continue;
            }
            valid += 1;
            let index_in_episode = (s + capacity - start) % capacity;
            if length > len || index_in_episode >= length {
                return Err("HER episode length");
            }
            // Each episode's slots are walked once, from its first slot; every other slot
            // points at a first slot that is walked.
            let walk = if s == start { length } else { 1 };
            for k in 0..walk {
                let t = if s == start {
                    (start + k) % capacity
                } else {
                    start
                };
                if t >= len || self.ep_start[t] != start || self.ep_length[t] != length {
                    return Err("HER episode slots");
                }
            }
        }
        if valid != self.valid {
            return Err("HER valid count");
        }
        let running_fits = if len < capacity {
            self.current_len == 0 || self.current_start.checked_add(self.current_len) == Some(len)
        } else {
            self.current_start < capacity
        };
        if !running_fits {
            return Err("HER running episode");
        }
        Ok(())
    }
}

impl ReplayBuffer {
    /// A buffer of `capacity` transitions.
    pub fn new(capacity: usize, obs_dim: usize, action_dim: usize) -> Self {
        Self {
            capacity: capacity.max(1),
            obs_dim,
            action_dim,
            obs: Vec::new(),
            actions: Vec::new(),
            rewards: Vec::new(),
            next_obs: Vec::new(),
            terminated: Vec::new(),
            truncated: Vec::new(),
            pos: 0,
            len: 0,
            her: None,
        }
    }

    /// A buffer sampled with HER; the goals are `obs[0..goal_dim]` (achieved) and
    /// `obs[goal_dim..2·goal_dim]` (desired).
    pub fn with_her(
        capacity: usize,
        obs_dim: usize,
        action_dim: usize,
        goal_dim: usize,
        config: HerConfig,
    ) -> Self {
        let mut b = Self::new(capacity, obs_dim, action_dim);
        b.her = Some(HerState {
            config,
            goal_dim,
            ep_start: Vec::new(),
            ep_length: Vec::new(),
            current_start: 0,
            current_len: 0,
            valid: 0,
        });
        b
    }

    /// Whether `other` was made for the same capacity, transition sizes and HER settings (a
    /// buffer read from a checkpoint must fit the learner that continues with it).
    pub(crate) fn same_shape(&self, other: &ReplayBuffer) -> bool {
        self.capacity == other.capacity
            && self.obs_dim == other.obs_dim
            && self.action_dim == other.action_dim
            && match (&self.her, &other.her) {
                (None, None) => true,
                (Some(a), Some(b)) => a.config == b.config && a.goal_dim == b.goal_dim,
                _ => false,
            }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether a batch can be sampled (with HER: a finished episode exists).
    pub fn can_sample(&self) -> bool {
        match &self.her {
            Some(h) => h.valid > 0,
            None => self.len > 0,
        }
    }

    fn write_slice(store: &mut Vec<f32>, slot: usize, dim: usize, values: &[f32]) {
        let start = slot * dim;
        if start == store.len() {
            store.extend_from_slice(values);
        } else {
            store[start..start + dim].copy_from_slice(values);
        }
    }

    /// Stores a transition (overwriting the oldest when full).
    ///
    /// # Errors
    /// [`RlError::TransitionLength`] when `obs`, `next_obs` or `action` does not have the length
    /// the buffer was made for; the buffer is then unchanged.
    pub fn add(&mut self, t: Transition<'_>) -> Result<(), RlError> {
        for (field, expected, got) in [
            ("obs", self.obs_dim, t.obs.len()),
            ("next_obs", self.obs_dim, t.next_obs.len()),
            ("action", self.action_dim, t.action.len()),
        ] {
            if got != expected {
                return Err(RlError::TransitionLength {
                    field,
                    expected,
                    got,
                });
            }
        }
        let slot = self.pos;
        if let Some(h) = &mut self.her {
            // Overwriting a slot of an old episode deletes that whole episode (SB3's rule).
            if slot < h.ep_length.len() && h.ep_length[slot] > 0 {
                let (start, length) = (h.ep_start[slot], h.ep_length[slot]);
                for k in 0..length {
                    let s = (start + k) % self.capacity;
                    if h.ep_length[s] > 0 {
                        h.ep_length[s] = 0;
                        h.valid -= 1;
                    }
                }
            }
            if h.current_len == 0 {
                h.current_start = slot;
            }
            if slot == h.ep_start.len() {
                h.ep_start.push(h.current_start);
                h.ep_length.push(0);
            } else {
                h.ep_start[slot] = h.current_start;
                h.ep_length[slot] = 0;
            }
            h.current_len += 1;
        }
        Self::write_slice(&mut self.obs, slot, self.obs_dim, t.obs);
        Self::write_slice(&mut self.next_obs, slot, self.obs_dim, t.next_obs);
        Self::write_slice(&mut self.actions, slot, self.action_dim, t.action);
        if slot == self.rewards.len() {
            self.rewards.push(t.reward);
            self.terminated.push(t.terminated);
            self.truncated.push(t.truncated);
        } else {
            self.rewards[slot] = t.reward;
            self.terminated[slot] = t.terminated;
            self.truncated[slot] = t.truncated;
        }
        self.pos = (self.pos + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
        if let Some(h) = &mut self.her
            && (t.terminated || t.truncated)
        {
            let length = h.current_len.min(self.capacity);
            for k in 0..length {
                let s = (h.current_start + k) % self.capacity;
                h.ep_length[s] = length;
            }
            h.valid += length;
            h.current_len = 0;
        }
        Ok(())
    }

    fn push_row(&self, slot: usize, batch: &mut Batch) {
        let (o, a) = (self.obs_dim, self.action_dim);
        batch
            .obs
            .extend_from_slice(&self.obs[slot * o..(slot + 1) * o]);
        batch
            .next_obs
            .extend_from_slice(&self.next_obs[slot * o..(slot + 1) * o]);
        batch
            .actions
            .extend_from_slice(&self.actions[slot * a..(slot + 1) * a]);
        batch.rewards.push(self.rewards[slot]);
        batch
            .not_done
            .push(if self.terminated[slot] { 0.0 } else { 1.0 });
        batch.size += 1;
    }

    /// A uniformly drawn slot of a finished, intact episode (HER) or any stored slot.
    fn draw_slot(&self, rng: &mut impl Rng) -> usize {
        match &self.her {
            None => rng.random_range(0..self.len),
            Some(h) => loop {
                // Rejection sampling: uniform over the valid slots, as SB3 draws from its list
                // of valid indices. Only the running episode (and overwritten ones) is rejected.
                let s = rng.random_range(0..self.len);
                if h.ep_length[s] > 0 {
                    return s;
                }
            },
        }
    }

    /// Draws a batch of `size` transitions into `batch` (cleared first). With HER, the first
    /// `⌊her_ratio · size⌋` rows are relabelled and their rewards recomputed with
    /// `reward(next_achieved_goal, new_desired_goal)`. See [`ReplayBuffer::try_sample`] for a
    /// reward that also reads the observation.
    ///
    /// Returns `false` (and an empty batch) when nothing can be sampled yet.
    pub fn sample(
        &self,
        size: usize,
        rng: &mut impl Rng,
        reward: &dyn Fn(&[f32], &[f32]) -> f32,
        batch: &mut Batch,
    ) -> bool {
        match self.try_sample(
            size,
            rng,
            &|_, a, d| Ok::<f32, core::convert::Infallible>(reward(a, d)),
            batch,
        ) {
            Ok(sampled) => sampled,
            Err(never) => match never {},
        }
    }

    /// [`ReplayBuffer::sample`] with a reward that can refuse (an environment's
    /// `compute_reward_observed`), called as `reward(next_observation, next_achieved_goal,
    /// new_desired_goal)` with the `observation` part of the stored next observation (the
    /// episode state the task observes, an obstacle, stays the transition's own); its first error
    /// stops the batch and is returned.
    ///
    /// # Errors
    /// The reward's error.
    pub fn try_sample<E>(
        &self,
        size: usize,
        rng: &mut impl Rng,
        reward: &impl Fn(&[f32], &[f32], &[f32]) -> Result<f32, E>,
        batch: &mut Batch,
    ) -> Result<bool, E> {
        batch.clear();
        if !self.can_sample() {
            return Ok(false);
        }
        let Some(h) = &self.her else {
            for _ in 0..size {
                let s = self.draw_slot(rng);
                self.push_row(s, batch);
            }
            return Ok(true);
        };
        let virtual_rows = (h.config.her_ratio() * size as f64) as usize;
        let (g, o) = (h.goal_dim, self.obs_dim);
        for row in 0..size {
            let s = self.draw_slot(rng);
            self.push_row(s, batch);
            if row >= virtual_rows {
                continue;
            }
            // A new goal achieved in the same episode.
            let (start, length) = (h.ep_start[s], h.ep_length[s]);
            let index_in_episode = (s + self.capacity - start) % self.capacity;
            let pick = match h.config.goal_selection_strategy {
                GoalSelection::Future => rng.random_range(index_in_episode..length),
                GoalSelection::Final => length - 1,
                GoalSelection::Episode => rng.random_range(0..length),
            };
            let goal_slot = (start + pick) % self.capacity;
            let goal = &self.next_obs[goal_slot * o..goal_slot * o + g];
            let base = row * o;
            // What the stored reward holds beside the goal's part (a failure penalty, which
            // SB3 would recompute from `info`): the stored reward minus the reward recomputed
            // for the stored goal. Exactly 0 where the reward is all goal (E1, E2).
            let stored_goal = &self.next_obs[s * o + g..s * o + 2 * g];
            let next_achieved = &self.next_obs[s * o..s * o + g];
            let next_observation = &self.next_obs[s * o + 2 * g..(s + 1) * o];
            let residual = self.rewards[s] - reward(next_observation, next_achieved, stored_goal)?;
            // HER relabels the desired goal of BOTH the observation and the next observation.
            batch.obs[base + g..base + 2 * g].copy_from_slice(goal);
            batch.next_obs[base + g..base + 2 * g].copy_from_slice(goal);
            // The goals change; the rest of the observation (an observed obstacle) does not.
            let relabelled = reward(next_observation, next_achieved, goal)?;
            batch.rewards[row] = if residual == 0.0 {
                relabelled
            } else {
                relabelled + residual
            };
        }
        Ok(true)
    }
}

/// The small fields of a buffer, for [`ReplayBuffer::to_bytes`].
#[derive(Debug, Serialize, Deserialize)]
pub(crate) struct BufferHeader {
    capacity: usize,
    obs_dim: usize,
    action_dim: usize,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    pos: usize,
    len: usize,
    her: Option<HerState>,
}

impl ReplayBuffer {
    pub(crate) fn split_for_encoding(&self) -> (BufferHeader, [&[f32]; 4]) {
        (
            BufferHeader {
                capacity: self.capacity,
                obs_dim: self.obs_dim,
                action_dim: self.action_dim,
                terminated: self.terminated.clone(),
                truncated: self.truncated.clone(),
                pos: self.pos,
                len: self.len,
                her: self.her.clone(),
            },
            [&self.obs, &self.actions, &self.rewards, &self.next_obs],
        )
    }

    pub(crate) fn join_from_encoding(
        h: BufferHeader,
        arrays: Vec<Vec<f32>>,
    ) -> Result<Self, RlError> {
        let bad = |what: &str| RlError::Checkpoint {
            reason: format!("the buffer file is inconsistent ({what})"),
        };
        let mut it = arrays.into_iter();
        let (obs, actions, rewards, next_obs) = match (it.next(), it.next(), it.next(), it.next()) {
            (Some(a), Some(b), Some(c), Some(d)) => (a, b, c, d),
            _ => return Err(bad("arrays")),
        };
        let n = h.len;
        let times = |a: usize, b: usize| a.checked_mul(b);
        let ok = h.capacity >= 1
            && n <= h.capacity
            && h.pos < h.capacity
            // The ring fills slot after slot before it wraps.
            && (n == h.capacity || h.pos == n)
            && times(n, h.obs_dim) == Some(obs.len())
            && times(n, h.obs_dim) == Some(next_obs.len())
            && times(n, h.action_dim) == Some(actions.len())
            && rewards.len() == n
            && h.terminated.len() == n
            && h.truncated.len() == n;
        if !ok {
            return Err(bad("sizes"));
        }
        if let Some(her) = &h.her
            && let Err(what) = her.check(h.capacity, h.obs_dim, n)
        {
            return Err(bad(what));
        }
        Ok(Self {
            capacity: h.capacity,
            obs_dim: h.obs_dim,
            action_dim: h.action_dim,
            obs,
            actions,
            rewards,
            next_obs,
            terminated: h.terminated,
            truncated: h.truncated,
            pos: h.pos,
            len: h.len,
            her: h.her,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::Xoshiro256PlusPlus;
    use wasm_bindgen_test::wasm_bindgen_test;

    /// Transitions of a 1-D goal task: obs = [achieved, desired], episode `e` step `t` achieves
    /// `10e + t + 1`.
    fn fill(buffer: &mut ReplayBuffer, episodes: usize, length: usize) {
        fill_from(buffer, 0, episodes, length);
    }

    fn fill_from(buffer: &mut ReplayBuffer, first: usize, episodes: usize, length: usize) {
        for e in first..first + episodes {
            for t in 0..length {
                let achieved = (10 * e + t) as f32;
                let obs = [achieved, -1.0];
                let next = [achieved + 1.0, -1.0];
                buffer
                    .add(Transition {
                        obs: &obs,
                        action: &[0.0],
                        // The reward of the tests' goal task, −|achieved − desired|.
                        reward: -(next[0] - next[1]).abs(),
                        next_obs: &next,
                        terminated: false,
                        truncated: t + 1 == length,
                    })
                    .unwrap();
            }
        }
    }

    fn her(strategy: GoalSelection) -> HerConfig {
        HerConfig {
            n_sampled_goal: 4,
            goal_selection_strategy: strategy,
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn bytes_round_trip() {
        let mut b = ReplayBuffer::with_her(50, 2, 1, 1, her(GoalSelection::Future));
        fill(&mut b, 4, 7);
        let back = ReplayBuffer::from_bytes(&b.to_bytes().unwrap()).unwrap();
        let mut r1 = Xoshiro256PlusPlus::seed_from_u64(9);
        let mut r2 = Xoshiro256PlusPlus::seed_from_u64(9);
        let (mut x, mut y) = (Batch::default(), Batch::default());
        b.sample(64, &mut r1, &|_, _| 0.5, &mut x);
        back.sample(64, &mut r2, &|_, _| 0.5, &mut y);
        assert_eq!(x, y);
        assert!(ReplayBuffer::from_bytes(&[1, 2, 3]).is_err());
    }

    /// The bytes of `b` with its JSON header edited by `edit`.
    fn with_header(b: &ReplayBuffer, edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
        let bytes = b.to_bytes().unwrap();
        let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
        let mut header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
        edit(&mut header);
        let header = serde_json::to_vec(&header).unwrap();
        let mut out = (header.len() as u64).to_le_bytes().to_vec();
        out.extend_from_slice(&header);
        out.extend_from_slice(&bytes[8 + n..]);
        out
    }

    /// A garbled header that still parses is refused with a typed error: each of these made
    /// sampling or adding index out of bounds, divide by zero, underflow `valid` or loop for
    /// ever before the checks.
    #[wasm_bindgen_test(unsupported = test)]
    fn an_inconsistent_buffer_file_is_refused_not_sampled() {
        use serde_json::json;
        let mut b = ReplayBuffer::with_her(50, 2, 1, 1, her(GoalSelection::Future));
        fill(&mut b, 4, 7);
        type Edit = fn(&mut serde_json::Value);
        let edits: [(&str, Edit); 12] = [
            ("capacity 0", |h| h["capacity"] = json!(0)),
            ("pos past len", |h| h["pos"] = json!(40)),
            ("len past the arrays", |h| h["len"] = json!(29)),
            ("huge dims", |h| h["obs_dim"] = json!(usize::MAX / 2)),
            ("goal wider than obs", |h| h["her"]["goal_dim"] = json!(2)),
            ("no goal", |h| h["her"]["goal_dim"] = json!(0)),
            ("start out of range", |h| {
                h["her"]["ep_start"][3] = json!(99)
            }),
            ("length past the buffer", |h| {
                h["her"]["ep_length"][3] = json!(1000)
            }),
            ("slot outside its episode", |h| {
                h["her"]["ep_start"][3] = json!(7)
            }),
            ("valid without episodes", |h| {
                h["her"]["ep_length"] = json!(vec![0; 28]);
            }),
            ("valid miscounted", |h| h["her"]["valid"] = json!(29)),
            ("running episode elsewhere", |h| {
                h["her"]["current_len"] = json!(3);
                h["her"]["current_start"] = json!(2);
            }),
        ];
        for (what, edit) in edits {
            let bytes = with_header(&b, edit);
            assert!(
                matches!(
                    ReplayBuffer::from_bytes(&bytes),
                    Err(RlError::Checkpoint { .. })
                ),
                "{what}: accepted"
            );
        }
        // The unedited header still loads; trailing bytes do not.
        assert!(ReplayBuffer::from_bytes(&with_header(&b, |_| {})).is_ok());
        let mut long = b.to_bytes().unwrap();
        long.push(0);
        assert!(ReplayBuffer::from_bytes(&long).is_err());
        // Every truncation is refused.
        let bytes = b.to_bytes().unwrap();
        for cut in [0, 7, 8, 20, bytes.len() / 2, bytes.len() - 1] {
            assert!(
                ReplayBuffer::from_bytes(&bytes[..cut]).is_err(),
                "cut {cut}"
            );
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_transition_of_the_wrong_length_is_refused_and_nothing_is_stored() {
        let mut b = ReplayBuffer::with_her(10, 2, 1, 1, her(GoalSelection::Future));
        let (good, long, short) = ([0.0, 0.0], [0.0; 3], [0.0; 0]);
        // (obs, action, next_obs) and the error they give.
        type Case<'a> = (&'a [f32], &'a [f32], &'a [f32], &'static str, usize, usize);
        let cases: [Case<'_>; 3] = [
            (&long, &[0.0], &good, "obs", 2, 3),
            (&good, &[0.0], &short, "next_obs", 2, 0),
            (&good, &[0.0, 0.0], &good, "action", 1, 2),
        ];
        for (obs, action, next_obs, field, expected, got) in cases {
            let result = b.add(Transition {
                obs,
                action,
                reward: 0.0,
                next_obs,
                terminated: false,
                truncated: true,
            });
            assert_eq!(
                result,
                Err(RlError::TransitionLength {
                    field,
                    expected,
                    got
                })
            );
            assert!(
                b.is_empty() && !b.can_sample(),
                "{field}: something was stored"
            );
        }
        // The buffer still takes a transition that fits, as its first.
        b.add(Transition {
            obs: &good,
            action: &[0.0],
            reward: 0.0,
            next_obs: &good,
            terminated: false,
            truncated: true,
        })
        .unwrap();
        assert_eq!(b.len(), 1);
        assert!(b.can_sample());
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn truncation_bootstraps_and_termination_does_not() {
        let mut b = ReplayBuffer::new(10, 2, 1);
        for (terminated, truncated) in [(false, true), (true, false)] {
            b.add(Transition {
                obs: &[0.0, 0.0],
                action: &[0.0],
                reward: 0.0,
                next_obs: &[0.0, 0.0],
                terminated,
                truncated,
            })
            .unwrap();
        }
        let mut batch = Batch::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(0);
        assert!(b.sample(200, &mut rng, &|_, _| 0.0, &mut batch));
        // Row values 1.0 come from the truncated slot, 0.0 from the terminated one.
        assert!(batch.not_done.contains(&1.0) && batch.not_done.contains(&0.0));
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_reward_that_refuses_stops_the_batch_with_its_error() {
        let mut b = ReplayBuffer::with_her(1000, 2, 1, 1, her(GoalSelection::Future));
        fill(&mut b, 5, 6);
        let mut batch = Batch::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let refuse = |_: &[f32], _: &[f32], _: &[f32]| Err::<f32, &str>("bad goal");
        assert_eq!(
            b.try_sample(64, &mut rng, &refuse, &mut batch),
            Err("bad goal")
        );
    }

    /// An observed obstacle (here: the episode number in the `observation` part) reaches the
    /// relabelled reward unchanged: HER changes the goals, never the rest of the observation.
    #[wasm_bindgen_test(unsupported = test)]
    fn a_relabelled_reward_reads_the_transitions_own_observation() {
        // Rows: achieved (1), desired (1), observation (2: episode, 7).
        let mut b = ReplayBuffer::with_her(1000, 4, 1, 1, her(GoalSelection::Future));
        for e in 0..5 {
            for t in 0..6 {
                let achieved = (10 * e + t) as f32;
                let obs = [achieved, -1.0, e as f32, 7.0];
                let next = [achieved + 1.0, -1.0, e as f32, 7.0];
                b.add(Transition {
                    obs: &obs,
                    action: &[0.0],
                    reward: e as f32,
                    next_obs: &next,
                    terminated: false,
                    truncated: t == 5,
                })
                .unwrap();
            }
        }
        let mut batch = Batch::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        // The reward is the episode read from the observation; the achieved goal names it too.
        let reward = |observation: &[f32], achieved: &[f32], _: &[f32]| {
            assert_eq!(observation.len(), 2);
            assert_eq!(observation[1], 7.0);
            assert_eq!(observation[0], ((achieved[0] - 1.0) / 10.0).floor());
            Ok::<f32, &str>(observation[0])
        };
        assert_eq!(b.try_sample(100, &mut rng, &reward, &mut batch), Ok(true));
        for row in 0..80 {
            assert_eq!(batch.rewards[row], batch.next_obs[4 * row + 2]);
        }
    }

    /// A stored reward that holds more than the goal's part (E3's failure penalty) keeps that
    /// part when HER relabels the goal: the relabelled reward is the new goal's plus what the
    /// stored reward held beside the stored goal's.
    #[wasm_bindgen_test(unsupported = test)]
    fn relabelling_keeps_the_part_of_the_reward_that_is_not_the_goals() {
        let mut b = ReplayBuffer::with_her(1000, 2, 1, 1, her(GoalSelection::Future));
        let goal_reward = |a: &[f32], d: &[f32]| -((a[0] - d[0]).abs());
        for t in 0..6 {
            let achieved = t as f32;
            let (obs, next) = ([achieved, -1.0], [achieved + 1.0, -1.0]);
            // Step 3 failed: it also paid a penalty of 10.
            let penalty = if t == 3 { 10.0 } else { 0.0 };
            b.add(Transition {
                obs: &obs,
                action: &[0.0],
                reward: goal_reward(&next[..1], &next[1..]) - penalty,
                next_obs: &next,
                terminated: false,
                truncated: t == 5,
            })
            .unwrap();
        }
        let mut batch = Batch::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
        assert!(b.sample(400, &mut rng, &goal_reward, &mut batch));
        let mut penalised = 0;
        for row in 0..320 {
            let (next_achieved, goal) = (batch.next_obs[2 * row], batch.next_obs[2 * row + 1]);
            let expected = goal_reward(&[next_achieved], &[goal]);
            if next_achieved == 4.0 {
                penalised += 1;
                assert_eq!(batch.rewards[row], expected - 10.0, "the failed step");
            } else {
                assert_eq!(batch.rewards[row], expected, "row {row}");
            }
        }
        assert!(penalised > 0);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn her_relabels_obs_and_next_obs_with_future_goals_of_the_same_episode() {
        let mut b = ReplayBuffer::with_her(1000, 2, 1, 1, her(GoalSelection::Future));
        fill(&mut b, 5, 6);
        let mut batch = Batch::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
        let reward = |a: &[f32], d: &[f32]| -((a[0] - d[0]).abs());
        assert!(b.sample(1000, &mut rng, &reward, &mut batch));
        let virtual_rows = 800;
        for row in 0..batch.size {
            let (achieved, desired) = (batch.obs[2 * row], batch.obs[2 * row + 1]);
            let (next_achieved, next_desired) =
                (batch.next_obs[2 * row], batch.next_obs[2 * row + 1]);
            assert_eq!(
                desired, next_desired,
                "obs and next obs carry the same goal"
            );
            if row < virtual_rows {
                let episode = (achieved as usize) / 10;
                // A goal achieved at or after this step, in this episode.
                assert!(
                    desired >= next_achieved && (desired as usize) / 10 == episode,
                    "{achieved} {desired}"
                );
                assert!((desired - 10.0 * episode as f32) <= 6.0);
                assert_eq!(batch.rewards[row], reward(&[next_achieved], &[desired]));
            } else {
                assert_eq!(desired, -1.0);
                assert_eq!(batch.rewards[row], reward(&[next_achieved], &[-1.0]));
            }
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn her_final_and_episode_strategies() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(2);
        for strategy in [GoalSelection::Final, GoalSelection::Episode] {
            let mut b = ReplayBuffer::with_her(1000, 2, 1, 1, her(strategy));
            fill(&mut b, 3, 5);
            let mut batch = Batch::default();
            assert!(b.sample(500, &mut rng, &|_, _| 0.0, &mut batch));
            for row in 0..400 {
                let (achieved, desired) = (batch.obs[2 * row], batch.obs[2 * row + 1]);
                let episode = (achieved as usize) / 10;
                let step = desired - 10.0 * episode as f32;
                match strategy {
                    GoalSelection::Final => assert_eq!(step, 5.0),
                    _ => assert!((1.0..=5.0).contains(&step)),
                }
            }
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn her_samples_only_finished_episodes_and_forgets_overwritten_ones() {
        let mut b = ReplayBuffer::with_her(12, 2, 1, 1, her(GoalSelection::Future));
        let mut batch = Batch::default();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
        // Half an episode: nothing to sample yet.
        let obs = [0.0, 0.0];
        b.add(Transition {
            obs: &obs,
            action: &[0.0],
            reward: 0.0,
            next_obs: &obs,
            terminated: false,
            truncated: false,
        })
        .unwrap();
        assert!(!b.sample(4, &mut rng, &|_, _| 0.0, &mut batch));
        assert_eq!(batch.size, 0);
        let mut b = ReplayBuffer::with_her(12, 2, 1, 1, her(GoalSelection::Future));
        fill(&mut b, 2, 5); // slots 0..10: episodes 0 and 1
        fill_from(&mut b, 5, 1, 5); // episode 5 in slots 10, 11, 0, 1, 2: overwrites episode 0
        assert!(b.sample(2000, &mut rng, &|_, _| 0.0, &mut batch));
        for row in 0..batch.size {
            let achieved = batch.obs[2 * row];
            // Only episode 1 (achieved 10..14) and episode 5 remain; episode 0's slots 3 and 4
            // survived the overwrite but their episode is gone.
            assert!(
                (10.0..15.0).contains(&achieved) || (50.0..55.0).contains(&achieved),
                "{achieved}"
            );
        }
        let newest = (0..batch.size)
            .filter(|&r| batch.obs[2 * r] >= 50.0)
            .count();
        assert!(newest > 0);
    }
}
