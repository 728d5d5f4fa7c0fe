//! Polyak averaging of target networks: `θ' ← (1 − τ) θ' + τ θ`, parameter by parameter.
//!
//! Target networks live on the inner (non-autodiff) device: they are only ever evaluated under
//! "no grad", so keeping them off the autodiff backend saves its bookkeeping on every forward
//! pass, and averaging reads the online parameters' inner tensors (no graph is ever built).

use burn::module::Param;
use burn::nn::Linear;
use burn::tensor::{DType, Tensor};
use policy::{Critic, DeterministicActor, Mlp};

fn mix<const D: usize>(
    target: Param<Tensor<D>>,
    online: &Param<Tensor<D>>,
    tau: f32,
) -> Param<Tensor<D>> {
    // The online tensor's inner value: computed on autodiff tensors, each update would hang a
    // node on the last one and the chain would grow with every step (measured: a TD3 update went
    // from 0.4 ms to over a second within 800 updates).
    let online = online.val().inner();
    // `t·(1 − τ) + o·τ` as tensor operations: the fallback for anything but plain f32 buffers.
    let expression = |t: Tensor<D>| t.mul_scalar(1.0 - tau) + online.clone().mul_scalar(tau);
    target.map(|t| {
        // One pass on the host, rounded as the two-op tensor expression rounds it.
        if t.dtype() != DType::F32 || online.dtype() != DType::F32 || t.shape() != online.shape() {
            return expression(t);
        }
        let device = t.device();
        let mut data = t.into_data();
        let o = online.clone().into_data();
        if let (Ok(ts), Ok(os)) = (data.as_mut_slice::<f32>(), o.as_slice::<f32>()) {
            for (t, &o) in ts.iter_mut().zip(os) {
                *t = *t * (1.0 - tau) + o * tau;
            }
            return Tensor::from_data(data, &device);
        }
        // Unreadable host buffers (never seen on flex): the input, unchanged, to the expression.
        expression(Tensor::from_data(data, &device))
    })
}

/// Polyak update of one linear layer.
pub fn linear(target: Linear, online: &Linear, tau: f32) -> Linear {
    let bias = match (target.bias, &online.bias) {
        (Some(t), Some(o)) => Some(mix(t, o, tau)),
        (t, _) => t,
    };
    Linear {
        weight: mix(target.weight, &online.weight, tau),
        bias,
    }
}

/// Polyak update of an MLP.
pub fn mlp(target: Mlp, online: &Mlp, tau: f32) -> Mlp {
    Mlp {
        layers: target
            .layers
            .into_iter()
            .zip(&online.layers)
            .map(|(t, o)| linear(t, o, tau))
            .collect(),
    }
}

/// Polyak update of a set of critics.
pub fn critics(targets: Vec<Critic>, online: &[Critic], tau: f32) -> Vec<Critic> {
    targets
        .into_iter()
        .zip(online)
        .map(|(t, o)| Critic {
            net: mlp(t.net, &o.net, tau),
        })
        .collect()
}

/// Polyak update of a deterministic actor.
pub fn actor(
    target: DeterministicActor,
    online: &DeterministicActor,
    tau: f32,
) -> DeterministicActor {
    DeterministicActor {
        net: mlp(target.net, &online.net, tau),
    }
}
