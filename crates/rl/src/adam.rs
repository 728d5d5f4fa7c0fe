//! Adam in one pass over each parameter (Kingma & Ba 2015, PyTorch's defaults for β₁, β₂).
//!
//! burn's `Adam` runs the update as a dozen tensor operations per parameter, each a pass over
//! memory with its own allocation; for the paper's 3 × 256 networks that was a tenth of a TD3
//! update on the CPU. This optimiser does the same arithmetic, in the same order and in f32, in
//! one loop over host slices: the results are bit-identical to burn's (see the test) except that
//! subnormal moments are flushed to zero (see [`FusedAdam::step`]'s loop for why). Its state is
//! burn's [`AdamState`], so checkpoints keep the same records.
//!
//! Anything that is not a plain f32 tensor falls back to burn's own `Adam`.

use burn::optim::{
    Adam, AdamConfig, AdamState, AdaptiveMomentumState, LearningRate, ModuleOptimizer, Optimizer,
};
use burn::tensor::{DType, Device, Tensor, TensorData};

/// Adam whose step is a single fused loop on the host.
#[derive(Clone)]
pub struct FusedAdam {
    beta_1: f32,
    beta_2: f32,
    epsilon: f32,
    fallback: Adam,
}

impl FusedAdam {
    /// β₁ = 0.9, β₂ = 0.999 and the given ε (Stable-Baselines3 and PyTorch use 1e-8).
    pub fn new(epsilon: f32) -> Self {
        Self {
            beta_1: 0.9,
            beta_2: 0.999,
            epsilon,
            fallback: AdamConfig::new().with_epsilon(epsilon).build(),
        }
    }

    /// The whole-module optimiser.
    pub fn init(self) -> ModuleOptimizer {
        ModuleOptimizer::from(self)
    }
}

/// `x`, or 0 when `x` is subnormal.
#[inline]
fn flush(x: f32) -> f32 {
    if x.abs() < f32::MIN_POSITIVE { 0.0 } else { x }
}

impl Optimizer for FusedAdam {
    type State<const D: usize> = AdamState<D>;

    fn step<const D: usize>(
        &self,
        lr: LearningRate,
        tensor: Tensor<D>,
        grad: Tensor<D>,
        state: Option<Self::State<D>>,
    ) -> (Tensor<D>, Option<Self::State<D>>) {
        let f32s = |t: &Tensor<D>| t.dtype() == DType::F32;
        let plain = f32s(&tensor)
            && f32s(&grad)
            && state.as_ref().is_none_or(|s| {
                s.momentum.max_moment_2.is_none()
                    && f32s(&s.momentum.moment_1)
                    && f32s(&s.momentum.moment_2)
            });
        if !plain {
            return self.fallback.step(lr, tensor, grad, state);
        }
        let device: Device = tensor.device();
        // Moving (not cloning) the tensors lets the backend hand over its buffers without a copy.
        let mut theta = tensor.into_data();
        let g = grad.into_data();
        let shape = theta.shape().clone();
        // A missing state is burn's first step: zero moments give exactly its m = (1 − β₁)·g and
        // v = (1 − β₂)·g² (0·β + x = x in IEEE arithmetic).
        let (time, mut m, mut v) = match state {
            Some(s) => (
                s.momentum.time + 1,
                s.momentum.moment_1.into_data(),
                s.momentum.moment_2.into_data(),
            ),
            None => (
                1,
                TensorData::zeros::<f32, _>(shape.clone()),
                TensorData::zeros::<f32, _>(shape.clone()),
            ),
        };
        let (b1, b2) = (self.beta_1, self.beta_2);
        let (f1, f2) = (1.0 - b1, 1.0 - b2);
        // burn's bias correction, folded into one factor and into ε.
        let bc2_sqrt = (1.0 - b2.powi(time as i32)).sqrt();
        let combined = bc2_sqrt / (1.0 - b1.powi(time as i32));
        let eps = self.epsilon * bc2_sqrt;
        let lr32 = lr as f32;
        let fused = (|| -> Option<()> {
            let g = g.as_slice::<f32>().ok()?;
            let theta = theta.as_mut_slice::<f32>().ok()?;
            let m = m.as_mut_slice::<f32>().ok()?;
            let v = v.as_mut_slice::<f32>().ok()?;
            if g.len() != theta.len() || m.len() != theta.len() || v.len() != theta.len() {
                return None;
            }
            // Same operations, same order, same rounding as burn's `AdaptiveMomentum`, except
            // that moments below f32's smallest normal number are flushed to zero. Without the
            // flush, a parameter whose gradient stays 0 (a dead ReLU unit) has its first moment
            // decay by β₁ every step through the subnormal range, where x86 arithmetic is about a
            // hundred times slower: measured in a UR3 TD3 run, Adam took 43 % of the time, as long
            // as every matrix product of the update together. A subnormal moment is below 1.2e-38;
            // its contribution to any step is nil.
            for (((t, &gi), mi), vi) in theta.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut())
            {
                *mi = flush(*mi * b1 + gi * f1);
                *vi = flush(*vi * b2 + gi * gi * f2);
                let update = *mi * combined / (vi.sqrt() + eps);
                *t -= update * lr32;
            }
            Some(())
        })();
        let theta = Tensor::from_data(theta, &device);
        let moment_1 = Tensor::from_data(m, &device);
        let moment_2 = Tensor::from_data(v, &device);
        if fused.is_none() {
            // Unreadable host buffers (never seen on flex): nothing was written, let burn do it.
            let state = (time > 1)
                .then(|| AdamState::new(AdaptiveMomentumState::new(time - 1, moment_1, moment_2)));
            return self
                .fallback
                .step(lr, theta, Tensor::from_data(g, &device), state);
        }
        let state = AdamState::new(AdaptiveMomentumState::new(time, moment_1, moment_2));
        (theta, Some(state))
    }

    fn to_device<const D: usize>(mut state: Self::State<D>, device: &Device) -> Self::State<D> {
        state.momentum = state.momentum.to_device(device);
        state
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::Param;
    use burn::nn::Linear;
    use burn::optim::GradientsParams;
    use wasm_bindgen_test::wasm_bindgen_test;

    fn layer(device: &Device) -> Linear {
        let w: Vec<f32> = (0..12).map(|i| (i as f32 * 0.37).sin()).collect();
        Linear {
            weight: Param::from_tensor(Tensor::<2>::from_data(TensorData::new(w, [4, 3]), device)),
            bias: Some(Param::from_tensor(Tensor::<1>::from_data(
                TensorData::new(vec![0.1f32, -0.2, 0.3], [3]),
                device,
            ))),
        }
    }

    /// Weight and bias values of a layer.
    fn params(l: &Linear) -> (Vec<f32>, Vec<f32>) {
        let host = |t: Tensor<2>| t.into_data().try_to_vec::<f32>().unwrap();
        let bias = l.bias.as_ref().unwrap().val().unsqueeze::<2>();
        (host(l.weight.val()), host(bias))
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn fused_adam_is_bit_identical_to_burns_adam() {
        let device = Device::flex().autodiff();
        let (mut a, mut b) = (layer(&device), layer(&device));
        let mut burn_adam = AdamConfig::new().with_epsilon(1e-8).init();
        let mut fused = FusedAdam::new(1e-8).init();
        for step in 0..25 {
            let x: Vec<f32> = (0..8).map(|i| ((i + step) as f32 * 0.71).cos()).collect();
            let x = Tensor::<2>::from_data(TensorData::new(x, [2, 4]), &device);
            let loss_a = a.forward(x.clone()).powi_scalar(2).mean();
            let loss_b = b.forward(x).powi_scalar(2).mean();
            let ga = GradientsParams::from_grads(loss_a.backward(), &a);
            let gb = GradientsParams::from_grads(loss_b.backward(), &b);
            a = burn_adam.step(1e-2, a, ga);
            b = fused.step(1e-2, b, gb);
            assert_eq!(
                params(&a),
                params(&b),
                "parameters differ after step {step}"
            );
        }
    }
}
