//! Off-policy deep reinforcement learning for goal environments, in [burn].
//!
//! - [`Td3`] (DDPG is its preset) and [`Sac`], one `update` each that reads like the papers;
//! - [`ReplayBuffer`]: transitions with `terminated` and `truncated` kept apart, and Hindsight
//!   Experience Replay as a way of sampling it ([`ReplayBuffer::with_her`]);
//! - [`Trainer`]: the off-policy loop of Stable-Baselines3 (random actions for `learning_starts`
//!   steps, Gaussian exploration noise, `train_freq` / `gradient_steps`), rollout statistics over
//!   the last 100 episodes, checkpoints;
//! - [`AlgoConfig`]: hyperparameters with SB3's names, from the presets `paper-code` (what the
//!   paper's code ran; the default) and `paper-table-a1` (the paper's Table A1).
//!
//! The crate knows [`gym::GoalEnv`], never a concrete environment. The burn backend is the
//! [`burn::tensor::Device`] the caller passes (with autodiff): `Device::flex().autodiff()` on the
//! CPU. Every random number is drawn from the learner's seeded generator on the host, so the same
//! seed gives the same actions and losses.
//!
//! The classic pitfalls, and where they are handled: bootstrap on `terminated` only, never on
//! `truncated` ([`buffer`]); HER relabels the goal of both the observation and the next
//! observation ([`buffer`]); the next observation of the last step is the final one, not the
//! first of the next episode ([`Trainer::step`]); target networks never enter an autodiff graph
//! ([`soft`]).

pub mod adam;
pub mod buffer;
mod checkpoint;
pub mod config;
pub mod envs;
mod sac;
pub mod soft;
mod td3;
mod tensors;
mod trainer;

pub use buffer::{Batch, ReplayBuffer, Transition};
pub use checkpoint::Checkpoint;
pub use config::{Algo, AlgoConfig, ConfigError, EntCoef, GoalSelection, HerConfig};
pub use sac::{LogEntCoef, Sac};
pub use td3::Td3;
pub use trainer::{EpisodeEnd, RolloutStats, StepOutcome, Trainer};

use burn::tensor::Device;
use policy::{ActorNet, NetworkConfig, ObservationLayout};
use rand::Rng;
use thiserror::Error;

/// Why learning stopped.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RlError {
    /// A loss became NaN or infinite; nothing was updated with it.
    #[error("the {loss} loss is not finite ({value}); the update was not applied")]
    NonFiniteLoss {
        /// Which loss.
        loss: &'static str,
        /// Its value.
        value: f32,
    },
    /// The environment failed.
    #[error("environment: {0}")]
    Env(#[from] gym::GymError),
    /// The backend failed.
    #[error("backend: {message}")]
    Backend {
        /// What it said.
        message: String,
    },
    /// The configuration is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The environment's spaces do not fit.
    #[error("the environment's spaces do not fit: {reason}")]
    Spaces {
        /// What is wrong.
        reason: String,
    },
    /// A checkpoint could not be written or read, or does not fit this learner.
    #[error("checkpoint: {reason}")]
    Checkpoint {
        /// What is wrong.
        reason: String,
    },
    /// One file of a checkpoint is truncated, not valid, or does not fit this learner.
    #[error("checkpoint file `{file}`: {reason}")]
    CheckpointFile {
        /// The file's name inside the checkpoint (`buffer.bin`, `actor.bpk`, …).
        file: String,
        /// What is wrong.
        reason: String,
    },
    /// A transition given to [`ReplayBuffer::add`] has a field of the wrong length; nothing was
    /// stored.
    #[error("the transition's `{field}` has {got} values; the replay buffer stores {expected}")]
    TransitionLength {
        /// The field: `"obs"`, `"next_obs"` or `"action"`.
        field: &'static str,
        /// The length the buffer was made for.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A learner without critics (a defect of the configuration checks).
    #[error("no critic configured")]
    NoCritic,
}

/// The losses of one gradient step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Losses {
    /// Critic loss.
    pub critic: f32,
    /// Actor loss (TD3/DDPG: only on delayed steps).
    pub actor: Option<f32>,
    /// SAC: the entropy coefficient used.
    pub ent_coef: Option<f32>,
    /// SAC: the entropy coefficient's loss.
    pub ent_coef_loss: Option<f32>,
}

/// A TD3/DDPG or SAC learner.
// One per run, built once and never moved in a loop: boxing would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum Agent {
    /// TD3 or DDPG.
    Td3(Td3),
    /// SAC.
    Sac(Sac),
}

impl Agent {
    /// A learner for `config` (TD3 and DDPG share an implementation).
    pub fn new(
        config: &AlgoConfig,
        obs_dim: usize,
        action_dim: usize,
        device: &Device,
        rng: &mut impl Rng,
    ) -> Self {
        match config.algo {
            Algo::Td3 | Algo::Ddpg => {
                Agent::Td3(Td3::new(config, obs_dim, action_dim, device, rng))
            }
            Algo::Sac => Agent::Sac(Sac::new(config, obs_dim, action_dim, device, rng)),
        }
    }

    /// The policy's action (TD3: deterministic; SAC: a sample unless `deterministic`).
    ///
    /// # Errors
    /// A backend failure.
    pub fn act(
        &self,
        obs: &[f32],
        deterministic: bool,
        rng: &mut impl Rng,
    ) -> Result<Vec<f32>, RlError> {
        match self {
            Agent::Td3(a) => a.act(obs),
            Agent::Sac(a) => a.act(obs, deterministic, rng),
        }
    }

    /// One gradient step.
    ///
    /// # Errors
    /// [`RlError::NonFiniteLoss`].
    pub fn update(&mut self, batch: &Batch, rng: &mut impl Rng) -> Result<Losses, RlError> {
        match self {
            Agent::Td3(a) => a.update(batch, rng),
            Agent::Sac(a) => a.update(batch, rng),
        }
    }

    /// Sets Adam's step size of every optimiser for the updates that follow (the trainer's
    /// learning-rate schedule; the configuration's `learning_rate` until called).
    pub fn set_learning_rate(&mut self, learning_rate: f64) {
        match self {
            Agent::Td3(a) => a.set_learning_rate(learning_rate),
            Agent::Sac(a) => a.set_learning_rate(learning_rate),
        }
    }

    /// Adam's step size of the next update.
    pub fn learning_rate(&self) -> f64 {
        match self {
            Agent::Td3(a) => a.learning_rate(),
            Agent::Sac(a) => a.learning_rate(),
        }
    }

    /// Gradient steps taken.
    pub fn n_updates(&self) -> u64 {
        match self {
            Agent::Td3(a) => a.n_updates(),
            Agent::Sac(a) => a.n_updates(),
        }
    }

    /// The trained actor as a [`policy::ActorNet`] on the inference device, with the
    /// [`NetworkConfig`] that describes it (for `train export`).
    pub fn export_actor(&self, hidden: &[usize]) -> (ActorNet, NetworkConfig) {
        match self {
            Agent::Td3(a) => {
                let (input_dim, action_dim) = a.dims();
                (
                    ActorNet::Deterministic(a.actor_inference.clone()),
                    NetworkConfig {
                        kind: policy::ActorKind::Deterministic,
                        input_dim,
                        action_dim,
                        hidden: hidden.to_vec(),
                    },
                )
            }
            Agent::Sac(a) => {
                let (input_dim, action_dim) = a.dims();
                (
                    ActorNet::Gaussian(a.actor_inference.clone()),
                    NetworkConfig {
                        kind: policy::ActorKind::Gaussian,
                        input_dim,
                        action_dim,
                        hidden: hidden.to_vec(),
                    },
                )
            }
        }
    }
}

/// The observation layout a learner with `config` uses for `goal_dim`/`observation_dim`.
pub fn layout_for(
    config: &AlgoConfig,
    goal_dim: usize,
    observation_dim: usize,
) -> ObservationLayout {
    ObservationLayout {
        goal_dim,
        observation_dim,
        clip: config.obs_clip,
    }
}
