use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::{relu, tanh};
use burn::tensor::{Device, Tensor, TensorData};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// Lower clamp of the Gaussian actor's `log σ` (Stable-Baselines3's `LOG_STD_MIN`).
pub const LOG_STD_MIN: f32 = -20.0;
/// Upper clamp of the Gaussian actor's `log σ` (Stable-Baselines3's `LOG_STD_MAX`).
pub const LOG_STD_MAX: f32 = 2.0;

/// A linear layer `d_in → d_out` initialised like PyTorch's `nn.Linear`: weight and bias
/// uniform in `±1/√d_in`, drawn from `rng` on the host.
pub fn init_linear(d_in: usize, d_out: usize, device: &Device, rng: &mut impl Rng) -> Linear {
    let bound = 1.0 / (d_in as f32).sqrt();
    let mut draw =
        |n: usize| -> Vec<f32> { (0..n).map(|_| rng.random_range(-bound..bound)).collect() };
    let weight = Tensor::<2>::from_data(TensorData::new(draw(d_in * d_out), [d_in, d_out]), device);
    let bias = Tensor::<1>::from_data(TensorData::new(draw(d_out), [d_out]), device);
    Linear {
        weight: Param::from_tensor(weight),
        bias: Some(Param::from_tensor(bias)),
    }
}

/// Sizes of a multi-layer perceptron.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MlpConfig {
    /// Inputs.
    pub d_input: usize,
    /// Hidden layer widths (the paper: `[256, 256, 256]`).
    pub hidden: Vec<usize>,
    /// Outputs.
    pub d_output: usize,
}

impl MlpConfig {
    /// A new configuration.
    pub fn new(d_input: usize, hidden: &[usize], d_output: usize) -> Self {
        Self {
            d_input,
            hidden: hidden.to_vec(),
            d_output,
        }
    }

    /// Builds the network on `device`, weights drawn from `rng`.
    pub fn init(&self, device: &Device, rng: &mut impl Rng) -> Mlp {
        let mut widths = vec![self.d_input];
        widths.extend(&self.hidden);
        widths.push(self.d_output);
        let layers = widths
            .windows(2)
            .map(|w| init_linear(w[0], w[1], device, rng))
            .collect();
        Mlp { layers }
    }
}

/// Linear layers with ReLU between them (none after the last).
#[derive(Module, Debug)]
pub struct Mlp {
    /// The layers, input first.
    pub layers: Vec<Linear>,
}

impl Mlp {
    /// `[batch, d_input] → [batch, d_output]`.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len().saturating_sub(1);
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        x
    }
}

/// `a = tanh(MLP(x))`: a deterministic policy with actions in `[-1, 1]` (TD3, DDPG).
#[derive(Module, Debug)]
pub struct DeterministicActor {
    /// The network.
    pub net: Mlp,
}

impl DeterministicActor {
    /// A new actor `input → hidden… → actions`.
    pub fn new(
        input: usize,
        actions: usize,
        hidden: &[usize],
        device: &Device,
        rng: &mut impl Rng,
    ) -> Self {
        Self {
            net: MlpConfig::new(input, hidden, actions).init(device, rng),
        }
    }

    /// `[batch, input] → [batch, actions]` in `[-1, 1]`.
    pub fn forward(&self, obs: Tensor<2>) -> Tensor<2> {
        tanh(self.net.forward(obs))
    }
}

/// A tanh-squashed diagonal Gaussian policy (SAC): `u ~ N(μ(x), σ(x))`, `a = tanh(u)`.
#[derive(Module, Debug)]
pub struct GaussianActor {
    /// The shared trunk (ReLU after every layer).
    pub latent: Mlp,
    /// Mean head.
    pub mu: Linear,
    /// `log σ` head (clamped to `[LOG_STD_MIN, LOG_STD_MAX]`).
    pub log_std: Linear,
}

impl GaussianActor {
    /// A new actor `input → hidden… → (μ, log σ)`.
    pub fn new(
        input: usize,
        actions: usize,
        hidden: &[usize],
        device: &Device,
        rng: &mut impl Rng,
    ) -> Self {
        let (last, trunk) = match hidden.split_last() {
            Some((last, trunk)) => (*last, trunk),
            None => (input, &[][..]),
        };
        let latent = if hidden.is_empty() {
            Mlp { layers: Vec::new() }
        } else {
            MlpConfig::new(input, trunk, last).init(device, rng)
        };
        Self {
            latent,
            mu: init_linear(last, actions, device, rng),
            log_std: init_linear(last, actions, device, rng),
        }
    }

    /// `(μ, log σ)`, each `[batch, actions]`.
    pub fn distribution(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let h = if self.latent.layers.is_empty() {
            obs
        } else {
            relu(self.latent.forward(obs))
        };
        let mean = self.mu.forward(h.clone());
        let log_std = self.log_std.forward(h).clamp(LOG_STD_MIN, LOG_STD_MAX);
        (mean, log_std)
    }

    /// The deterministic action `tanh(μ)`.
    pub fn forward(&self, obs: Tensor<2>) -> Tensor<2> {
        tanh(self.distribution(obs).0)
    }

    /// A reparameterised sample and its log-probability, given standard normal noise `eps`
    /// (`[batch, actions]`, drawn by the caller so that runs are reproducible):
    /// `a = tanh(μ + σ ε)`, `log π(a) = Σ [log N(u; μ, σ) − log(1 − a² + 1e-6)]` (`[batch, 1]`).
    pub fn sample(&self, obs: Tensor<2>, eps: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let (mean, log_std) = self.distribution(obs);
        let u = mean + log_std.clone().exp() * eps.clone();
        let action = tanh(u);
        let half_log_two_pi = 0.5 * (2.0 * std::f32::consts::PI).ln();
        let gaussian = (eps.powi_scalar(2) * (-0.5) - log_std).sub_scalar(half_log_two_pi);
        let squash = (action.clone().powi_scalar(2).neg().add_scalar(1.0 + 1e-6)).log();
        let log_prob = (gaussian - squash).sum_dim(1);
        (action, log_prob)
    }
}

/// Sizes of a Q network.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CriticConfig {
    /// Observation inputs.
    pub obs_dim: usize,
    /// Action inputs.
    pub action_dim: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
}

/// `Q(x, a) = MLP(x ‖ a)`.
#[derive(Module, Debug)]
pub struct Critic {
    /// The network.
    pub net: Mlp,
}

impl Critic {
    /// A new critic.
    pub fn new(config: &CriticConfig, device: &Device, rng: &mut impl Rng) -> Self {
        Self {
            net: MlpConfig::new(config.obs_dim + config.action_dim, &config.hidden, 1)
                .init(device, rng),
        }
    }

    /// `[batch, obs] × [batch, actions] → [batch, 1]`.
    pub fn forward(&self, obs: Tensor<2>, action: Tensor<2>) -> Tensor<2> {
        self.net.forward(Tensor::cat(vec![obs, action], 1))
    }
}
