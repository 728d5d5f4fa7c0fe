//! TD3 (Fujimoto et al. 2018), with DDPG as its preset (one critic, no target smoothing, no
//! delay), as Stable-Baselines3 implements them.

use burn::module::Module;
use burn::optim::{GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor};
use policy::{Critic, CriticConfig, DeterministicActor};
use rand::Rng;

use crate::buffer::Batch;
use crate::config::AlgoConfig;
use crate::tensors::{matrix, scalar, standard_normal, values};
use crate::{Losses, RlError, soft};

/// A TD3 (or DDPG) learner: actor, critics and their targets, one Adam optimiser each.
#[derive(Clone)]
pub struct Td3 {
    pub(crate) actor: DeterministicActor,
    pub(crate) actor_target: DeterministicActor,
    pub(crate) critics: Vec<Critic>,
    pub(crate) critics_target: Vec<Critic>,
    pub(crate) actor_optimizer: ModuleOptimizer,
    pub(crate) critic_optimizer: ModuleOptimizer,
    /// The actor without autodiff, for acting (refreshed after each actor update).
    pub(crate) actor_inference: DeterministicActor,
    pub(crate) n_updates: u64,
    /// Adam's step size now: `config.learning_rate`, or the trainer's schedule's value.
    learning_rate: f64,
    obs_dim: usize,
    action_dim: usize,
    config: AlgoConfig,
    device: Device,
    inference_device: Device,
}

impl std::fmt::Debug for Td3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Td3")
            .field("algo", &self.config.algo)
            .field("obs_dim", &self.obs_dim)
            .field("action_dim", &self.action_dim)
            .field("n_updates", &self.n_updates)
            .finish_non_exhaustive()
    }
}

impl Td3 {
    /// A new learner. `device` must have autodiff enabled (`Device::flex().autodiff()`).
    pub fn new(
        config: &AlgoConfig,
        obs_dim: usize,
        action_dim: usize,
        device: &Device,
        rng: &mut impl Rng,
    ) -> Self {
        let actor = DeterministicActor::new(obs_dim, action_dim, &config.net_arch, device, rng);
        let critic_config = CriticConfig {
            obs_dim,
            action_dim,
            hidden: config.net_arch.clone(),
        };
        let critics: Vec<Critic> = (0..config.n_critics)
            .map(|_| Critic::new(&critic_config, device, rng))
            .collect();
        let adam = crate::adam::FusedAdam::new(config.adam_epsilon);
        Self {
            // Targets on the inner device (see `soft`).
            actor_target: actor.valid(),
            critics_target: critics.valid(),
            actor_inference: actor.valid(),
            actor,
            critics,
            actor_optimizer: adam.clone().init(),
            critic_optimizer: adam.clone().init(),
            n_updates: 0,
            learning_rate: config.learning_rate,
            obs_dim,
            action_dim,
            config: config.clone(),
            device: device.clone(),
            inference_device: device.clone().inner(),
        }
    }

    /// The deterministic action for one flat input.
    ///
    /// # Errors
    /// A backend failure.
    pub fn act(&self, obs: &[f32]) -> Result<Vec<f32>, RlError> {
        let x = matrix(obs, 1, self.obs_dim, &self.inference_device);
        values(self.actor_inference.forward(x))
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
        // Bootstrap on `terminated` only: a truncated step (time limit, refused move) still has
        // a future, so its not_done is 1.
        let not_done = matrix(&batch.not_done, n, 1, inner);

        // Target: r + γ (1 − terminated) min_i Q'_i(s', clip(π'(s') + clip(ε, −c, c), −1, 1)).
        let next_actions = {
            let a = self.actor_target.forward(next_obs.clone());
            let a = if c.target_policy_noise > 0.0 {
                let noise = standard_normal(n, self.action_dim, rng, inner)
                    .mul_scalar(c.target_policy_noise)
                    .clamp(-c.target_noise_clip, c.target_noise_clip);
                a + noise
            } else {
                a
            };
            a.clamp(-1.0, 1.0)
        };
        let next_q = self
            .critics_target
            .iter()
            .map(|q| q.forward(next_obs.clone(), next_actions.clone()))
            .reduce(|a, b| a.min_pair(b))
            .ok_or(RlError::NoCritic)?;
        let target_q = Tensor::from_inner(rewards + not_done * next_q.mul_scalar(c.gamma));

        // Critics: Σ_i MSE(Q_i(s, a), target).
        let critic_loss = self
            .critics
            .iter()
            .map(|q| {
                (q.forward(obs.clone(), actions.clone()) - target_q.clone())
                    .powi_scalar(2)
                    .mean()
            })
            .reduce(|a, b| a + b)
            .ok_or(RlError::NoCritic)?;
        let critic_value = scalar(critic_loss.clone(), "critic")?;
        let grads = GradientsParams::from_grads(critic_loss.backward(), &self.critics);
        // Taken, not cloned: the optimiser then owns the only reference and updates in place.
        self.critics = self.critic_optimizer.step(
            self.learning_rate,
            std::mem::take(&mut self.critics),
            grads,
        );

        // Delayed policy update: the actor maximises Q_1(s, π(s)); then the targets move.
        self.n_updates += 1;
        let mut actor_value = None;
        if self.n_updates.is_multiple_of(c.policy_delay) {
            let pi = self.actor.forward(obs.clone());
            // The critic is held fixed here: its parameters leave the graph (`no_grad`), so the
            // backward pass computes ∂Q/∂a for the actor and skips the critic's weight gradients
            // that the actor step would throw away.
            let q1 = self.critics[0].clone().no_grad();
            let mut actor_loss = q1.forward(obs, pi.clone()).mean().neg();
            if c.action_l2 > 0.0 {
                actor_loss = actor_loss + pi.powi_scalar(2).mean().mul_scalar(c.action_l2);
            }
            actor_value = Some(scalar(actor_loss.clone(), "actor")?);
            let grads = GradientsParams::from_grads(actor_loss.backward(), &self.actor);
            self.actor = self
                .actor_optimizer
                .step(self.learning_rate, self.actor.clone(), grads);
            self.actor_inference = self.actor.valid();
            self.critics_target = soft::critics(
                std::mem::take(&mut self.critics_target),
                &self.critics,
                c.tau,
            );
            self.actor_target = soft::actor(self.actor_target.clone(), &self.actor, c.tau);
        }
        Ok(Losses {
            critic: critic_value,
            actor: actor_value,
            ent_coef: None,
            ent_coef_loss: None,
        })
    }

    /// Gradient steps taken.
    pub fn n_updates(&self) -> u64 {
        self.n_updates
    }

    /// The online actor.
    pub fn actor(&self) -> &DeterministicActor {
        &self.actor
    }

    /// The critics.
    pub fn critics(&self) -> &[Critic] {
        &self.critics
    }

    /// The target actor.
    pub fn actor_target(&self) -> &DeterministicActor {
        &self.actor_target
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

    /// Replaces the networks and optimiser states (a checkpoint).
    pub(crate) fn restore(
        &mut self,
        nets: (
            DeterministicActor,
            DeterministicActor,
            Vec<Critic>,
            Vec<Critic>,
        ),
        optimizers: (ModuleOptimizer, ModuleOptimizer),
        n_updates: u64,
    ) {
        let (actor, actor_target, critics, critics_target) = nets;
        self.actor_inference = actor.valid();
        self.actor = actor;
        self.actor_target = actor_target;
        self.critics = critics;
        self.critics_target = critics_target;
        self.actor_optimizer = optimizers.0;
        self.critic_optimizer = optimizers.1;
        self.n_updates = n_updates;
    }
}
