//! Evaluating a trained policy from its files (the recipe itself lives in the `eval` crate, which
//! the page and the tests call too).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use burn::tensor::Device;
use env::ReachEnv;
use policy::Policy;

pub use eval::evaluate;

use crate::run::{read_capped, read_text_capped};
use crate::settings::RunSettings;

/// The most bytes a `policy.json` or a weights file may have (the page's cap,
/// `playground::catalog::MAX_POLICY_FILE_BYTES`); the paper's actors take under 1 MB.
pub const MAX_POLICY_FILE_BYTES: u64 = 16 << 20;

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

/// Whether `path` is a policy's zip (what the page's Train panel downloads: `policy.json` and
/// its weights).
pub fn is_policy_zip(path: &Path) -> bool {
    path.is_file()
        && path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("zip"))
}

/// `policy.json` and the weights it names from a zip, each within [`MAX_POLICY_FILE_BYTES`],
/// and the robot of `robot/` (a URDF and its reach.toml) when the policy is for a robot that is
/// not built in.
fn read_zip(path: &Path) -> Result<(String, Vec<u8>, Option<robots::RobotPackage>)> {
    use std::io::Read as _;
    let file = std::fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file)
        .with_context(|| format!("{}: not a zip archive", path.display()))?;
    // A robot that is not built in travels in `robot/`: its reach.toml and its one URDF.
    let urdf_name: Option<String> = zip
        .file_names()
        .filter_map(|n| n.ok().map(std::borrow::Cow::into_owned))
        .find(|n| {
            n.strip_prefix("robot/")
                .is_some_and(|rest| rest.ends_with(".urdf") && !rest.contains('/'))
        });
    let mut read = |name: &str| -> Result<Vec<u8>> {
        let entry = zip
            .by_name(name)
            .with_context(|| format!("{}: no `{name}` in the archive", path.display()))?;
        if entry.size() > MAX_POLICY_FILE_BYTES {
            anyhow::bail!(
                "{}: `{name}` has {} bytes, more than {MAX_POLICY_FILE_BYTES}",
                path.display(),
                entry.size()
            );
        }
        let mut out = Vec::new();
        entry
            .take(MAX_POLICY_FILE_BYTES + 1)
            .read_to_end(&mut out)
            .with_context(|| format!("{}: reading `{name}`", path.display()))?;
        Ok(out)
    };
    let json = String::from_utf8(read("policy.json")?)
        .with_context(|| format!("{}: `policy.json` is not UTF-8", path.display()))?;
    let meta: policy::PolicyMeta = serde_json::from_str(&json)
        .map_err(|e| anyhow::anyhow!("{}: policy.json: {e}", path.display()))?;
    let weights = read(&meta.weights)?;
    let package = match urdf_name {
        Some(urdf_name) => {
            let text = |bytes: Vec<u8>, name: &str| {
                String::from_utf8(bytes)
                    .with_context(|| format!("{}: `{name}` is not UTF-8", path.display()))
            };
            let urdf = text(read(&urdf_name)?, &urdf_name)?;
            let spec = text(read("robot/reach.toml")?, "robot/reach.toml")?;
            Some(
                robots::RobotPackage::from_strs(&urdf, &spec)
                    .with_context(|| format!("{}: the robot in robot/", path.display()))?,
            )
        }
        None => None,
    };
    Ok((json, weights, package))
}

/// Loads a policy and the environment it was trained in (rebuilt from the policy's own
/// description of it), from a policy folder, a run directory, or a policy's zip.
///
/// # Errors
/// Missing or malformed files, weights that do not fit.
pub fn load(dir: &Path) -> Result<(Policy, ReachEnv, RunSettings)> {
    if is_policy_zip(dir) {
        let (json, weights, package) = read_zip(dir)?;
        let (policy, env) = eval::load_policy_with(&json, &weights, &Device::flex(), package)
            .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
        let descriptor = eval::descriptor_of(&policy)?;
        let settings = RunSettings::from_descriptor(&descriptor, &policy.meta().algo);
        return Ok((policy, env, settings));
    }
    let pdir = policy_dir(dir)
        .with_context(|| format!("no policy.json in {} or its model/", dir.display()))?;
    let json_path = pdir.join("policy.json");
    let json = read_text_capped(&json_path, MAX_POLICY_FILE_BYTES)?;
    let meta: policy::PolicyMeta = serde_json::from_str(&json).map_err(|e| {
        let problem = match e.classify() {
            serde_json::error::Category::Eof => "truncated",
            serde_json::error::Category::Data => "not a policy description",
            _ => "not valid JSON",
        };
        anyhow::anyhow!("{}: {problem} ({e})", json_path.display())
    })?;
    // A file beside the description: `export` writes it under the same name.
    let mut parts = Path::new(&meta.weights).components();
    if !matches!(
        (parts.next(), parts.next()),
        (Some(std::path::Component::Normal(_)), None)
    ) {
        anyhow::bail!(
            "{}: `weights` must name a file beside it, not `{}`",
            json_path.display(),
            meta.weights.chars().take(80).collect::<String>()
        );
    }
    let weights_path = pdir.join(&meta.weights);
    let weights = read_capped(&weights_path, MAX_POLICY_FILE_BYTES)?;
    let custom = crate::custom::from_dir(&pdir)?.map(|r| r.package);
    let (policy, env) =
        eval::load_policy_with(&json, &weights, &Device::flex(), custom).map_err(|e| {
            // Name the file the problem is in: the weights, or the description.
            let file = match &e {
                eval::EvalError::Policy(policy::PolicyError::Weights { .. }) => &weights_path,
                _ => &json_path,
            };
            anyhow::anyhow!("{}: {e}", file.display())
        })?;
    let descriptor = eval::descriptor_of(&policy)?;
    let settings = RunSettings::from_descriptor(&descriptor, &policy.meta().algo);
    Ok((policy, env, settings))
}
