//! Soft Actor-Critic (Haarnoja et al. 2018) with automatic entropy tuning, as Stable-Baselines3
//! implements it.

use burn::module::{Module, Param};
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use policy::{Critic, CriticConfig, GaussianActor};
use rand::Rng;

use crate::buffer::Batch;
use crate::config::{AlgoConfig, EntCoef};
use crate::tensors::{matrix, scalar, standard_normal, values};
use crate::{Losses, RlError, soft};

/// `log α`, a module of its own so that Adam can train it.
#[derive(Module, Debug)]
pub struct LogEntCoef {
    /// `[1]`.
    pub value: Param<Tensor<1>>,
}

/// A SAC learner.
#[derive(Clone)]
pub struct Sac {
    pub(crate) actor: GaussianActor,
    pub(crate) critics: Vec<Critic>,
    pub(crate) critics_target: Vec<Critic>,
    pub(crate) log_ent_coef: LogEntCoef,
    pub(crate) actor_optimizer: ModuleOptimizer,
    pub(crate) critic_optimizer: ModuleOptimizer,
    pub(crate) ent_optimizer: ModuleOptimizer,
    pub(crate) actor_inference: GaussianActor,
    pub(crate) n_updates: u64,
    /// Adam's step size now: `config.learning_rate`, or the trainer's schedule's value.
    learning_rate: f64,
    target_entropy: f32,
    obs_dim: usize,
    action_dim: usize,
    config: AlgoConfig,
    device: Device,
    inference_device: Device,
}

impl std::fmt::Debug for Sac {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sac")
            .field("algo", &self.config.algo)
            .field("obs_dim", &self.obs_dim)
            .field("action_dim", &self.action_dim)
            .field("n_updates", &self.n_updates)
            .finish_non_exhaustive()
    }
}

impl Sac {
    /// A new learner. `device` must have autodiff enabled.
    pub fn new(
        config: &AlgoConfig,
        obs_dim: usize,
        action_dim: usize,
        device: &Device,
        rng: &mut impl Rng,
    ) -> Self {
        let actor = GaussianActor::new(obs_dim, action_dim, &config.net_arch, device, rng);
        let critic_config = CriticConfig {
            obs_dim,
            action_dim,
            hidden: config.net_arch.clone(),
        };
        let critics: Vec<Critic> = (0..config.n_critics)
            .map(|_| Critic::new(&critic_config, device, rng))
            .collect();
        let init = match config.ent_coef {
            EntCoef::Auto { init } | EntCoef::Fixed(init) => init,
        };
        let log_ent_coef = LogEntCoef {
            value: Param::from_tensor(Tensor::from_data(
                TensorData::new(vec![init.ln()], [1]),
                device,
            )),
        };
        let adam = crate::adam::FusedAdam::new(config.adam_epsilon);
        Self {
            actor_inference: actor.valid(),
            actor,
            // Targets on the inner device (see `soft`).
            critics_target: critics.valid(),
            critics,
            log_ent_coef,
            actor_optimizer: adam.clone().init(),
            critic_optimizer: adam.clone().init(),
            ent_optimizer: adam.clone().init(),
            n_updates: 0,
            learning_rate: config.learning_rate,
            // SB3's "auto": −dim(A).
            target_entropy: config.target_entropy.unwrap_or(-(action_dim as f32)),
            obs_dim,
            action_dim,
            config: config.clone(),
            device: device.clone(),
            inference_device: device.clone().inner(),
        }
    }

    /// An action for one flat input: `tanh(μ)` when `deterministic`, else a sample.
    ///
    /// # Errors
    /// A backend failure.
    pub fn act(
        &self,
        obs: &[f32],
        deterministic: bool,
        rng: &mut impl Rng,
    ) -> Result<Vec<f32>, RlError> {
        let x = matrix(obs, 1, self.obs_dim, &self.inference_device);
        if deterministic {
            values(self.actor_inference.forward(x))
        } else {
            let eps = standard_normal(1, self.action_dim, rng, &self.inference_device);
            values(self.actor_inference.sample(x, eps).0)
        }
    }

    /// The entropy coefficient α.
    pub fn ent_coef(&self) -> f32 {
        match self.config.ent_coef {
            EntCoef::Fixed(a) => a,
            EntCoef::Auto { .. } => self
                .log_ent_coef
                .value
                .val()
                .into_data()
                .try_to_vec::<f32>()
                .ok()
                .and_then(|v| v.first().copied())
                .map_or(f32::NAN, f32::exp),
        }
    }

    /// One gradient step on a batch.
    ///
    /// # Errors
    /// [`RlError::NonFiniteLoss`] before any parameter changes, when a loss is NaN or infinite.
    pub fn update(&mut self, batch: &Batch, rng: &mut impl Rng) -> Result<Losses, RlError> {
        let c = &self.config;
        let (n, device, inner) = (batch.size, &self.device, &self.inference_device);
        let obs = matrix(&batch.obs, n, self.obs_dim, device);
        let actions = matrix(&batch.actions, n, self.action_dim, device);
        // The TD target is computed without autodiff, on the inner device.
        let rewards = matrix(&batch.rewards, n, 1, inner);
        let next_obs = matrix(&batch.next_obs, n, self.obs_dim, inner);
        let not_done = matrix(&batch.not_done, n, 1, inner);

        // π(s) with the reparameterisation trick.
        let eps = standard_normal(n, self.action_dim, rng, device);
        let (actions_pi, log_prob) = self.actor.sample(obs.clone(), eps);

        // Entropy coefficient: minimise −log α · (log π + H_target), with log π detached.
        let (alpha, ent_coef_loss) = match c.ent_coef {
            EntCoef::Fixed(a) => (a, None),
            EntCoef::Auto { .. } => {
                let log_alpha = self.log_ent_coef.value.val();
                let alpha = scalar(log_alpha.clone().detach().exp(), "ent_coef")?;
                let loss = (log_alpha.unsqueeze_dim::<2>(0)
                    * log_prob.clone().detach().add_scalar(self.target_entropy))
                .mean()
                .neg();
                let value = scalar(loss.clone(), "ent_coef")?;
                let grads = GradientsParams::from_grads(loss.backward(), &self.log_ent_coef);
                self.log_ent_coef =
                    self.ent_optimizer
                        .step(self.learning_rate, self.log_ent_coef.clone(), grads);
                (alpha, Some(value))
            }
        };

        // Target: r + γ (1 − terminated) (min_i Q'_i(s', a') − α log π(a'|s')), a' ~ π(s'), with
        // the current actor (its no-autodiff copy).
        let next_eps = standard_normal(n, self.action_dim, rng, inner);
        let (next_actions, next_log_prob) = self.actor_inference.sample(next_obs.clone(), next_eps);
        let next_q = self
            .critics_target
            .iter()
            .map(|q| q.forward(next_obs.clone(), next_actions.clone()))
            .reduce(|a, b| a.min_pair(b))
            .ok_or(RlError::NoCritic)?
            - next_log_prob.mul_scalar(alpha);
        let target_q = Tensor::from_inner(rewards + not_done * next_q.mul_scalar(c.gamma));

        // Critics: ½ Σ_i MSE(Q_i(s, a), target).
        let critic_loss = self
            .critics
            .iter()
            .map(|q| {
                (q.forward(obs.clone(), actions.clone()) - target_q.clone())
                    .powi_scalar(2)
                    .mean()
            })
            .reduce(|a, b| a + b)
            .ok_or(RlError::NoCritic)?
            .mul_scalar(0.5);
        let critic_value = scalar(critic_loss.clone(), "critic")?;
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.critics);
        // Taken, not cloned: the optimiser then owns the only reference and updates in place.
        self.critics = self.critic_optimizer.step(
            self.learning_rate,
            std::mem::take(&mut self.critics),
            grads,
        );

        // Actor: minimise α log π(a|s) − min_i Q_i(s, a), a ~ π(s) (with the updated critics,
        // held fixed: `no_grad` keeps their weight gradients out of the actor's backward pass).
        let q_pi = self
            .critics
            .iter()
            .map(|q| q.clone().no_grad().forward(obs.clone(), actions_pi.clone()))
            .reduce(|a, b| a.min_pair(b))
            .ok_or(RlError::NoCritic)?;
        let mut actor_loss = (log_prob.mul_scalar(alpha) - q_pi).mean();
        if c.action_l2 > 0.0 {
            actor_loss = actor_loss + actions_pi.powi_scalar(2).mean().mul_scalar(c.action_l2);
        }
        let actor_value = scalar(actor_loss.clone(), "actor")?;
        let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
        self.actor = self
            .actor_optimizer
            .step(self.learning_rate, self.actor.clone(), grads);
        self.actor_inference = self.actor.valid();

        self.n_updates += 1;
        if self.n_updates.is_multiple_of(c.target_update_interval) {
            self.critics_target = soft::critics(
                std::mem::take(&mut self.critics_target),
                &self.critics,
                c.tau,
            );
        }
        Ok(Losses {
            critic: critic_value,
            actor: Some(actor_value),
            ent_coef: Some(alpha),
            ent_coef_loss,
        })
    }

    /// Gradient steps taken.
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    /// The online actor.
    pub fn actor(&self) -> &GaussianActor {
        &self.actor
    }

    /// The critics.
    pub fn critics(&self) -> &[Critic] {
        &self.critics
    }

    /// The target critics.
    pub fn critics_target(&self) -> &[Critic] {
        &self.critics_target
    }

    /// Sets Adam's step size for the updates that follow (a learning-rate schedule).
    pub fn set_learning_rate(&mut self, learning_rate: f64) {
        self.learning_rate = learning_rate;
    }

    /// Adam's step size of the next update.
    pub fn learning_rate(&self) -> f64 {
        self.learning_rate
    }

    /// Inputs and actions.
    pub fn dims(&self) -> (usize, usize) {
        (self.obs_dim, self.action_dim)
    }

    /// Replaces networks and optimiser states (a checkpoint).
    pub(crate) fn restore(
        &mut self,
        nets: (GaussianActor, Vec<Critic>, Vec<Critic>, LogEntCoef),
        optimizers: (ModuleOptimizer, ModuleOptimizer, ModuleOptimizer),
        n_updates: u64,
    ) {
        let (actor, critics, critics_target, log_ent_coef) = nets;
        self.actor_inference = actor.valid();
        self.actor = actor;
        self.critics = critics;
        self.critics_target = critics_target;
        self.log_ent_coef = log_ent_coef;
        self.actor_optimizer = optimizers.0;
        self.critic_optimizer = optimizers.1;
        self.ent_optimizer = optimizers.2;
        self.n_updates = n_updates;
    }
}
