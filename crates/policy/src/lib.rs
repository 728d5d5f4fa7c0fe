//! The networks reachlab's learners train and its playground runs, as [burn] modules.
//!
//! - [`Mlp`]: a stack of linear layers with ReLU between them (the paper's 3 × 256 by default).
//! - [`DeterministicActor`]: `tanh(MLP(x))`, actions in `[-1, 1]` (TD3, DDPG).
//! - [`GaussianActor`]: a tanh-squashed diagonal Gaussian (SAC), `log σ` clamped to `[-20, 2]`
//!   as Stable-Baselines3 does.
//! - [`Critic`]: `Q(x, a) = MLP(x ‖ a)`.
//! - [`ObservationLayout`]: how a goal observation becomes the network input
//!   (`achieved_goal ‖ desired_goal ‖ observation`, 12 values for the reach task).
//! - [`Policy`]: a trained actor loaded from a `pretrained/` folder ([`PolicyMeta`] JSON +
//!   burnpack weights) and [`Policy::act`].
//!
//! Weights are initialised from the caller's seeded generator on the host (PyTorch's default
//! `U(±1/√fan_in)`), so the same seed gives the same network on every backend and target; burn's
//! own random state is never used.
//!
//! # Shapes
//! Every network takes `[batch, features]` and returns `[batch, outputs]`.
//!
//! The backend is chosen by the caller through the [`burn::tensor::Device`] it passes (this crate
//! enables no backend feature).

mod layout;
mod nets;
mod pretrained;

pub use layout::ObservationLayout;
pub use nets::{
    Critic, CriticConfig, DeterministicActor, GaussianActor, LOG_STD_MAX, LOG_STD_MIN, Mlp,
    MlpConfig, init_linear,
};
pub use pretrained::{
    ActorKind, ActorNet, MAX_ACTOR_PARAMETERS, NetworkConfig, POLICY_FORMAT, Policy, PolicyError,
    PolicyMeta, weights_sha256,
};

pub use burn;
