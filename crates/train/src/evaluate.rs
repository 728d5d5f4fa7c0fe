//! Evaluating a trained policy from its files (the recipe itself lives in the `eval` crate, which
//! the page and the tests call too).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use burn::tensor::Device;
use env::ReachEnv;
use policy::Policy;

pub use eval::evaluate;

use crate::settings::RunSettings;

/// Where the policy files of a directory are: `dir/policy.json` (a `pretrained/` folder) or
/// `dir/model/policy.json` (a run directory).
pub fn policy_dir(dir: &Path) -> Option<PathBuf> {
    if dir.join("policy.json").is_file() {
        Some(dir.to_path_buf())
    } else if dir.join("model").join("policy.json").is_file() {
        Some(dir.join("model"))
    } else {
        None
    }
}

/// Loads a policy and the environment it was trained in (rebuilt from the policy's own
/// description of it).
///
/// # Errors
/// Missing or malformed files, weights that do not fit.
pub fn load(dir: &Path) -> Result<(Policy, ReachEnv, RunSettings)> {
    let pdir = policy_dir(dir)
        .with_context(|| format!("no policy.json in {} or its model/", dir.display()))?;
    let json_path = pdir.join("policy.json");
    let json = std::fs::read_to_string(&json_path)
        .with_context(|| format!("reading {}", json_path.display()))?;
    let meta: policy::PolicyMeta =
        serde_json::from_str(&json).with_context(|| format!("parsing {}", json_path.display()))?;
    let weights_path = pdir.join(&meta.weights);
    let weights = std::fs::read(&weights_path)
        .with_context(|| format!("reading {}", weights_path.display()))?;
    let (policy, env) = eval::load_policy(&json, &weights, &Device::flex())
        .with_context(|| format!("loading the policy in {}", pdir.display()))?;
    let descriptor = eval::descriptor_of(&policy)?;
    let settings = RunSettings::from_descriptor(&descriptor, &policy.meta().algo);
    Ok((policy, env, settings))
}
