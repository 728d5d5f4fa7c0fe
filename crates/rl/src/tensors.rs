//! Host ↔ tensor helpers. Random numbers are drawn on the host from the learner's own seeded
//! generator and uploaded, so runs are reproducible whatever the backend does with its RNG.

use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::RlError;

/// A `[rows, cols]` tensor from row-major values.
pub fn matrix(values: &[f32], rows: usize, cols: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values.to_vec(), [rows, cols]), device)
}

/// A `[rows, cols]` tensor of standard normal draws.
pub fn standard_normal(rows: usize, cols: usize, rng: &mut impl Rng, device: &Device) -> Tensor<2> {
    let values: Vec<f32> = (0..rows * cols)
        .map(|_| StandardNormal.sample(rng))
        .collect();
    matrix(&values, rows, cols, device)
}

/// The scalar value of a one-element tensor, checked finite.
pub fn scalar(t: Tensor<1>, what: &'static str) -> Result<f32, RlError> {
    let v = t.into_scalar::<f32>();
    if v.is_finite() {
        Ok(v)
    } else {
        Err(RlError::NonFiniteLoss {
            loss: what,
            value: v,
        })
    }
}

/// The values of a tensor.
pub fn values<const D: usize>(t: Tensor<D>) -> Result<Vec<f32>, RlError> {
    t.into_data()
        .try_to_vec::<f32>()
        .map_err(|e| RlError::Backend {
            message: format!("{e:?}"),
        })
}
