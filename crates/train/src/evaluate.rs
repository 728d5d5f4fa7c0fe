//! Evaluating a trained policy on seeded random targets (the paper's Tables 5–6 recipe).

use std::path::Path;

use anyhow::{Context, Result};
use burn::tensor::Device;
use env::ReachEnv;
use policy::Policy;

use crate::metrics::{EvalEpisode, PolicyMetrics, policy_metrics};
use crate::settings::RunSettings;

/// Where the policy files of a directory are: `dir/policy.json` (a `pretrained/` folder) or
/// `dir/model/policy.json` (a run directory).
pub fn policy_dir(dir: &Path) -> Option<std::path::PathBuf> {
    if dir.join("policy.json").is_file() {
        Some(dir.to_path_buf())
    } else if dir.join("model").join("policy.json").is_file() {
        Some(dir.join("model"))
    } else {
        None
    }
}

/// Loads a policy and the environment it was trained in.
///
/// # Errors
/// Missing or malformed files, weights that do not fit.
pub fn load(dir: &Path) -> Result<(Policy, ReachEnv, RunSettings)> {
    let pdir = policy_dir(dir)
        .with_context(|| format!("no policy.json in {} or its model/", dir.display()))?;
    let policy = Policy::load_dir(&pdir, &Device::flex())?;
    let settings = RunSettings::from_env_json(&policy.meta().env, &policy.meta().algo)?;
    let env = ReachEnv::builtin(&settings.robot, settings.reach_config()?)?;
    Ok((policy, env, settings))
}

/// Runs `episodes` episodes with targets from seeds `seed, seed + 1, …`, acting
/// deterministically.
///
/// # Errors
/// An environment or policy failure.
pub fn evaluate(
    policy: &Policy,
    env: &mut ReachEnv,
    episodes: usize,
    seed: u64,
) -> Result<(PolicyMetrics, Vec<EvalEpisode>)> {
    let mut out = Vec::with_capacity(episodes);
    for k in 0..episodes {
        let s = seed + k as u64;
        let (mut obs, _) = env.reset(Some(s))?;
        let (mut reward, mut length) = (0.0f64, 0u32);
        loop {
            let action = policy.act(&obs)?;
            let step = env.step(&action)?;
            reward += f64::from(step.reward);
            length += 1;
            let done = step.done();
            let (success, error) = (step.terminated, f64::from(step.info.position_error));
            obs = step.obs;
            if done {
                out.push(EvalEpisode {
                    seed: s,
                    success,
                    reward,
                    length,
                    position_error: error,
                });
                break;
            }
        }
    }
    Ok((policy_metrics(&out), out))
}
