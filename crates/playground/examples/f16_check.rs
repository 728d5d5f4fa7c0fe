//! Would f16 weights change what the shipped policies do? Rounds every weight of a policy to
//! f16 (and back to f32, as a page decoding f16 weights would), then compares the two actors
//! over the paper's evaluation (1,000 seeded targets) and action by action.
//!
//! ```sh
//! cargo run --release -p playground --example f16_check [robot/env/algo …]
//! ```
//!
//! (docs/benchmarks.md records the answer beside the page's policy transfer sizes.)

use std::error::Error;

use burn::module::{Module as _, ModuleMapper, Param};
use burn::tensor::{Device, Tensor, TensorData, f16};
use policy::ActorNet;

/// Rounds every float parameter to the nearest f16.
struct Half;

impl ModuleMapper for Half {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let t = param.val();
        let shape = t.shape();
        let device = t.device();
        let Ok(data) = t.into_data().try_into_vec::<f32>() else {
            return param;
        };
        let rounded: Vec<f32> = data.iter().map(|&v| f16::from_f32(v).to_f32()).collect();
        Param::from_tensor(Tensor::from_data(TensorData::new(rounded, shape), &device))
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ids = if args.is_empty() {
        vec!["ur3/e1/td3".to_owned(), "ur3/e2/ddpg".to_owned()]
    } else {
        args
    };
    let device = Device::flex();
    for id in ids {
        let root = format!("{}/../../pretrained/{id}", env!("CARGO_MANIFEST_DIR"));
        let json = std::fs::read_to_string(format!("{root}/policy.json"))?;
        let weights = std::fs::read(format!("{root}/actor.bpk"))?;
        let (full, mut env) = eval::load_policy(&json, &weights, &device)?;
        let half = match full.actor() {
            ActorNet::Deterministic(a) => ActorNet::Deterministic(a.clone().map(&mut Half)),
            ActorNet::Gaussian(a) => ActorNet::Gaussian(a.clone().map(&mut Half)),
        };
        // Other weights than the file's: their own digest in the metadata.
        let half_bytes = half.to_bytes()?;
        let mut half_meta = full.meta().clone();
        half_meta.weights_sha256 = Some(policy::weights_sha256(&half_bytes));
        let half_json = serde_json::to_string(&half_meta)?;
        let (half, mut half_env) = eval::load_policy(&half_json, &half_bytes, &device)?;
        let (m_full, eps_full) = eval::evaluate(&full, &mut env, 1000, 100_000)?;
        let (m_half, eps_half) = eval::evaluate(&half, &mut half_env, 1000, 100_000)?;
        let changed = eps_full
            .iter()
            .zip(&eps_half)
            .filter(|(a, b)| a.success != b.success || a.length != b.length)
            .count();
        // The largest action difference along the full-precision actor's own episodes.
        let (mut max_diff, mut steps) = (0f32, 0);
        for seed in 0..200u64 {
            env.reset(Some(100_000 + seed))?;
            for step in &eval::rollout(&full, &mut env)?.steps {
                let a = half.act(&step.obs)?;
                for (x, y) in step.action.iter().zip(&a) {
                    max_diff = max_diff.max((x - y).abs());
                }
                steps += 1;
            }
        }
        println!(
            "{id}: f32 {m_full:?}\n  f16-rounded {m_half:?}\n  episodes with another outcome or \
             length: {changed}/1000; max |action difference| over {steps} steps: {max_diff:e}"
        );
    }
    Ok(())
}
