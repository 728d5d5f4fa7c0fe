//! The off-policy loop (Stable-Baselines3's `OffPolicyAlgorithm.learn`, one environment).

use std::collections::VecDeque;

use burn::tensor::Device;
use gym::{GoalEnv, GoalObs, StepInfo};
use policy::ObservationLayout;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use rand_distr::{Distribution, Normal};

use crate::buffer::{Batch, ReplayBuffer, Transition};
use crate::config::{Algo, AlgoConfig, ConfigError};
use crate::{Agent, Losses, RlError, layout_for};

/// Episodes the rollout statistics average over (SB3's `stats_window_size`).
pub const STATS_WINDOW: usize = 100;

/// An episode that just ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeEnd {
    /// Episodes finished so far (this one included).
    pub count: u64,
    /// Sum of its rewards.
    pub reward: f32,
    /// Its steps.
    pub length: u32,
    /// Whether its last step succeeded.
    pub success: bool,
}

/// What one call of [`Trainer::step`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutcome {
    /// The episode that ended with this step.
    pub episode: Option<EpisodeEnd>,
    /// The losses of the last gradient step taken after it.
    pub losses: Option<Losses>,
}

/// Means over the last [`STATS_WINDOW`] episodes (SB3's `rollout/*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RolloutStats {
    /// Environment steps taken.
    pub timesteps: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Share of successful episodes.
    pub success_rate: f32,
    /// Mean episode return.
    pub ep_rew_mean: f32,
    /// Mean episode length.
    pub ep_len_mean: f32,
}

/// The episode seed `k` of a run with seed `seed` (SplitMix64): every episode resets the
/// environment with its own seed, so a run is reproducible and can resume at any episode.
pub fn episode_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// A learner, its replay buffer and its environment, stepping together.
pub struct Trainer<E: GoalEnv> {
    pub(crate) env: E,
    pub(crate) agent: Agent,
    pub(crate) buffer: ReplayBuffer,
    pub(crate) config: AlgoConfig,
    pub(crate) layout: ObservationLayout,
    pub(crate) rng: Xoshiro256PlusPlus,
    pub(crate) seed: u64,
    obs: GoalObs,
    flat_obs: Vec<f32>,
    pub(crate) num_timesteps: u64,
    pub(crate) episodes: u64,
    ep_reward: f32,
    ep_length: u32,
    pub(crate) history: VecDeque<(bool, f32, u32)>,
    batch: Batch,
    action_dim: usize,
    noise: Option<Normal<f32>>,
}

impl<E: GoalEnv> std::fmt::Debug for Trainer<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer")
            .field("algo", &self.config.algo)
            .field("num_timesteps", &self.num_timesteps)
            .field("episodes", &self.episodes)
            .finish_non_exhaustive()
    }
}

impl<E: GoalEnv> Trainer<E> {
    /// A trainer for `env` with `config`, seeded. `device` must have autodiff enabled.
    ///
    /// # Errors
    /// Spaces that do not fit (actions must be `[-1, 1]`), or the first reset failing.
    pub fn new(
        mut env: E,
        config: AlgoConfig,
        seed: u64,
        device: &Device,
    ) -> Result<Self, RlError> {
        config.validate()?;
        let spaces = env.spaces();
        let action_dim = spaces.action.dim();
        if action_dim == 0
            || spaces.action.low.iter().any(|&l| l != -1.0)
            || spaces.action.high.iter().any(|&h| h != 1.0)
        {
            return Err(RlError::Spaces {
                reason: "actions must be a non-empty box [-1, 1]^n (rescale in the environment)"
                    .into(),
            });
        }
        let layout = layout_for(&config, spaces.goal.dim(), spaces.observation.dim());
        let input_dim = layout.input_dim();
        // Refuse a network the policy loader would refuse, before training it for hours: every
        // trained actor must load again (`train eval`, the page).
        let actor = policy::NetworkConfig {
            kind: match config.algo {
                Algo::Sac => policy::ActorKind::Gaussian,
                Algo::Td3 | Algo::Ddpg => policy::ActorKind::Deterministic,
            },
            input_dim,
            action_dim,
            hidden: config.net_arch.clone(),
        };
        let parameters = actor.parameters();
        if parameters.is_none_or(|p| p > policy::MAX_ACTOR_PARAMETERS) {
            return Err(ConfigError::Invalid {
                key: "net_arch",
                value: format!(
                    "{:?} ({} actor parameters for {input_dim} inputs)",
                    config.net_arch,
                    parameters.map_or("too many".to_owned(), |p| p.to_string())
                ),
                reason: "the actor may have at most policy::MAX_ACTOR_PARAMETERS = 4,194,304 parameters",
            }
            .into());
        }
        let rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut net_rng = Xoshiro256PlusPlus::seed_from_u64(episode_seed(seed, u64::MAX));
        let agent = Agent::new(&config, input_dim, action_dim, device, &mut net_rng);
        let buffer = match config.her {
            Some(her) => ReplayBuffer::with_her(
                config.buffer_size,
                input_dim,
                action_dim,
                layout.goal_dim,
                her,
            ),
            None => ReplayBuffer::new(config.buffer_size, input_dim, action_dim),
        };
        let (obs, _) = env.reset(Some(episode_seed(seed, 0)))?;
        let mut flat_obs = Vec::with_capacity(input_dim);
        layout.write(&obs, &mut flat_obs);
        // Constant noise is built once; a schedule builds it per step (`noise_now`).
        let noise = (config.action_noise_std > 0.0)
            .then(|| Normal::new(0.0, config.action_noise_std).ok())
            .flatten();
        Ok(Self {
            env,
            agent,
            buffer,
            config,
            layout,
            rng,
            seed,
            obs,
            flat_obs,
            num_timesteps: 0,
            episodes: 0,
            ep_reward: 0.0,
            ep_length: 0,
            history: VecDeque::with_capacity(STATS_WINDOW),
            batch: Batch::default(),
            action_dim,
            noise,
        })
    }

    /// The exploration action for the current observation (SB3's `_sample_action`): uniform for
    /// the first `learning_starts` steps, else the policy's; then Gaussian noise and clipping;
    /// then (Table A1 only) a uniformly random action with probability `random_eps`.
    fn exploration_action(&mut self) -> Result<Vec<f32>, RlError> {
        let mut action = if self.num_timesteps < self.config.learning_starts {
            (0..self.action_dim)
                .map(|_| self.rng.random_range(-1.0..=1.0f32))
                .collect()
        } else {
            self.agent.act(&self.flat_obs, false, &mut self.rng)?
        };
        if let Some(noise) = self.noise_now() {
            for a in &mut action {
                *a = (*a + noise.sample(&mut self.rng)).clamp(-1.0, 1.0);
            }
        }
        if self.config.random_eps > 0.0 && self.rng.random::<f32>() < self.config.random_eps {
            for a in &mut action {
                *a = self.rng.random_range(-1.0..=1.0f32);
            }
        }
        Ok(action)
    }

    /// The exploration noise of the current step: constant (SB3's), or, with
    /// `action_noise_final_std`, falling linearly from `action_noise_std` at step 0 to that at
    /// `total_timesteps` (and held there after).
    fn noise_now(&self) -> Option<Normal<f32>> {
        let Some(last) = self.config.action_noise_final_std else {
            return self.noise;
        };
        let first = self.config.action_noise_std;
        let progress =
            (self.num_timesteps as f64 / self.config.total_timesteps as f64).min(1.0) as f32;
        let std = first + (last - first) * progress;
        (std > 0.0).then(|| Normal::new(0.0, std).ok()).flatten()
    }

    /// One environment step, stored, then the gradient steps that are due.
    ///
    /// # Errors
    /// An environment failure, an observation or action of the wrong length
    /// ([`RlError::TransitionLength`]), or a non-finite loss (the update is then not applied).
    pub fn step(&mut self) -> Result<StepOutcome, RlError> {
        let action = self.exploration_action()?;
        let step = self.env.step(&action)?;
        let mut next_flat = Vec::with_capacity(self.layout.input_dim());
        // The next observation of the last step is the final one, not the first of the next
        // episode (SB3 stores `terminal_observation`).
        self.layout.write(&step.obs, &mut next_flat);
        self.buffer.add(Transition {
            obs: &self.flat_obs,
            action: &action,
            reward: step.reward,
            next_obs: &next_flat,
            terminated: step.terminated,
            truncated: step.truncated,
        })?;
        self.num_timesteps += 1;
        self.ep_reward += step.reward;
        self.ep_length += 1;

        let mut outcome = StepOutcome::default();
        if step.done() {
            self.episodes += 1;
            let end = EpisodeEnd {
                count: self.episodes,
                reward: self.ep_reward,
                length: self.ep_length,
                success: step.info.is_success(),
            };
            if self.history.len() == STATS_WINDOW {
                self.history.pop_front();
            }
            self.history
                .push_back((end.success, end.reward, end.length));
            outcome.episode = Some(end);
            self.ep_reward = 0.0;
            self.ep_length = 0;
            let (obs, _) = self
                .env
                .reset(Some(episode_seed(self.seed, self.episodes)))?;
            self.obs = obs;
        } else {
            // The classic slip: carry the new observation forward.
            self.obs = step.obs;
        }
        self.flat_obs.clear();
        self.layout.write(&self.obs, &mut self.flat_obs);

        if self.num_timesteps > self.config.learning_starts
            && self.num_timesteps.is_multiple_of(self.config.train_freq)
        {
            if self.config.learning_rate_final.is_some() {
                let lr = self.config.learning_rate_at(self.num_timesteps);
                self.agent.set_learning_rate(lr);
            }
            for _ in 0..self.config.gradient_steps {
                let env = &self.env;
                let reward = |observation: &[f32], achieved: &[f32], desired: &[f32]| {
                    env.compute_reward_observed(observation, achieved, desired)
                };
                if !self.buffer.try_sample(
                    self.config.batch_size,
                    &mut self.rng,
                    &reward,
                    &mut self.batch,
                )? {
                    break;
                }
                outcome.losses = Some(self.agent.update(&self.batch, &mut self.rng)?);
            }
        }
        Ok(outcome)
    }

    /// Rollout statistics over the last [`STATS_WINDOW`] episodes.
    pub fn stats(&self) -> RolloutStats {
        let n = self.history.len().max(1) as f32;
        let (mut s, mut r, mut l) = (0.0, 0.0, 0.0);
        for &(success, reward, length) in &self.history {
            s += f32::from(u8::from(success));
            r += reward;
            l += length as f32;
        }
        let empty = self.history.is_empty();
        RolloutStats {
            timesteps: self.num_timesteps,
            episodes: self.episodes,
            success_rate: if empty { f32::NAN } else { s / n },
            ep_rew_mean: if empty { f32::NAN } else { r / n },
            ep_len_mean: if empty { f32::NAN } else { l / n },
        }
    }

    /// Environment steps taken.
    pub fn num_timesteps(&self) -> u64 {
        self.num_timesteps
    }

    /// Whether the current step is the first of an episode (a clean point to checkpoint).
    pub fn at_episode_start(&self) -> bool {
        self.ep_length == 0
    }

    /// The learner.
    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    /// The environment.
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The environment, mutably (e.g. to evaluate between training phases; reset it after).
    pub fn env_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The configuration.
    pub fn config(&self) -> &AlgoConfig {
        &self.config
    }

    /// The observation layout.
    pub fn layout(&self) -> &ObservationLayout {
        &self.layout
    }

    /// The replay buffer.
    pub fn buffer(&self) -> &ReplayBuffer {
        &self.buffer
    }

    /// Steps until `total` timesteps (or until `callback` returns `false` after a step).
    ///
    /// # Errors
    /// As [`Trainer::step`].
    pub fn learn(
        &mut self,
        total: u64,
        mut callback: impl FnMut(&Self, &StepOutcome) -> bool,
    ) -> Result<(), RlError> {
        while self.num_timesteps < total {
            let outcome = self.step()?;
            if !callback(self, &outcome) {
                break;
            }
        }
        Ok(())
    }

    /// Restarts the current episode from a fresh reset (after evaluating in the environment).
    ///
    /// # Errors
    /// The reset failing.
    pub fn restart_episode(&mut self) -> Result<(), RlError> {
        let (obs, _) = self
            .env
            .reset(Some(episode_seed(self.seed, self.episodes)))?;
        self.obs = obs;
        self.ep_reward = 0.0;
        self.ep_length = 0;
        self.flat_obs.clear();
        self.layout.write(&self.obs, &mut self.flat_obs);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::Device;
    use toml::{Table, Value};
    use wasm_bindgen_test::wasm_bindgen_test;

    use super::Trainer;
    use crate::config::{Algo, AlgoConfig, PAPER_CODE};
    use crate::envs::PointReach;

    fn trainer(final_std: Option<f64>) -> Trainer<PointReach> {
        with(final_std.map(|f| ("action_noise_final_std", f)))
    }

    fn with(key: Option<(&str, f64)>) -> Trainer<PointReach> {
        let mut o = Table::new();
        o.insert("total_timesteps".into(), Value::Integer(1000));
        o.insert("net_arch".into(), Value::Array(vec![Value::Integer(8)]));
        if let Some((k, f)) = key {
            o.insert(k.into(), Value::Float(f));
        }
        let config = AlgoConfig::resolve(PAPER_CODE, Algo::Ddpg, false, &o).unwrap();
        Trainer::new(PointReach::new(), config, 1, &Device::flex().autodiff()).unwrap()
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn the_noise_schedule_falls_linearly_and_constant_noise_is_untouched() {
        let std_at = |t: &mut Trainer<PointReach>, step: u64| {
            t.num_timesteps = step;
            t.noise_now().map(|n| n.std_dev())
        };
        let mut constant = trainer(None);
        for step in [0, 500, 1000, 5000] {
            assert_eq!(std_at(&mut constant, step), Some(0.1));
        }
        let mut falling = trainer(Some(0.02));
        let expected = [
            (0, 0.1),
            (250, 0.08),
            (500, 0.06),
            (1000, 0.02),
            (3000, 0.02),
        ];
        for (step, std) in expected {
            let got = std_at(&mut falling, step).unwrap();
            assert!((got - std).abs() < 1e-6, "step {step}: {got} against {std}");
        }
        // Down to zero: no noise at the end, and no random draws for it.
        let mut to_zero = trainer(Some(0.0));
        assert_eq!(std_at(&mut to_zero, 1000), None);
        assert!(std_at(&mut to_zero, 999).is_some());
        // The run directory's resolved configuration carries the schedule, and only when set
        // (the TOML of every earlier run is unchanged).
        assert!(!constant.config().to_toml().unwrap().contains("final"));
        let text = falling.config().to_toml().unwrap();
        assert!(text.contains("action_noise_final_std = 0.02"), "{text}");
        let back: AlgoConfig = toml::from_str(&text).unwrap();
        assert_eq!(&back, falling.config());
        let mut o = Table::new();
        o.insert("action_noise_final_std".into(), Value::Float(-0.1));
        assert!(AlgoConfig::resolve(PAPER_CODE, Algo::Td3, false, &o).is_err());
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn the_learning_rate_schedule_falls_linearly_and_reaches_the_optimisers() {
        let constant = with(None);
        for step in [0, 500, 1000, 5000] {
            assert_eq!(constant.config().learning_rate_at(step), 1e-3);
        }
        let mut falling = with(Some(("learning_rate_final", 1e-4)));
        let c = falling.config().clone();
        let expected = [
            (0, 1e-3),
            (250, 7.75e-4),
            (500, 5.5e-4),
            (1000, 1e-4),
            (3000, 1e-4),
        ];
        for (step, lr) in expected {
            let got = c.learning_rate_at(step);
            assert!((got - lr).abs() < 1e-12, "step {step}: {got} against {lr}");
        }
        // Training sets the agent's step size from the schedule at each training phase; without
        // a schedule it stays the configuration's.
        let mut fixed = with(None);
        for _ in 0..600 {
            falling.step().unwrap();
            fixed.step().unwrap();
        }
        let lr = falling.agent().learning_rate();
        assert!((lr - c.learning_rate_at(600)).abs() < 1e-12, "{lr}");
        assert_eq!(fixed.agent().learning_rate(), 1e-3);
        // The run directory's resolved configuration carries it, and only when set.
        let constant_toml = constant.config().to_toml().unwrap();
        assert!(!constant_toml.contains("learning_rate_final"));
        let text = c.to_toml().unwrap();
        assert!(text.contains("learning_rate_final = 0.0001"), "{text}");
        let back: AlgoConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
        for bad in [0.0, -1e-4, f64::NAN] {
            let mut o = Table::new();
            o.insert("learning_rate_final".into(), Value::Float(bad));
            assert!(
                AlgoConfig::resolve(PAPER_CODE, Algo::Sac, false, &o).is_err(),
                "{bad}"
            );
        }
    }
}
