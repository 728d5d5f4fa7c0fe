//! The site's policies: every `pretrained/<robot>/<env>/<algo>/` folder, found by walking
//! `pretrained/` (a new folder appears in the page with no code change), copied into
//! `<site>/policies/<robot>/<env>/<algo>/` (`policy.json`, the weights it names, its README)
//! with `<site>/policies/manifest.json` listing them: robot, environment, algorithm, HER, the
//! evaluation figures `train export` recorded, file sizes raw and gzipped. The page reads the
//! manifest (crates/playground/src/catalog.rs) and fetches a policy when it is chosen.
//!
//! Also the native figures the end-to-end test compares the page with: `train eval` of every
//! shipped policy ([`expected_figures`]).

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context as _, Result, bail};
use serde_json::{Value, json};

/// The manifest's `format` (crates/playground/src/catalog.rs reads it).
pub const MANIFEST_FORMAT: &str = "reachlab-policies/1";

/// One policy folder of `pretrained/`.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyDir {
    /// `<robot>/<env>/<algo>`.
    pub id: String,
    /// The folder.
    pub dir: PathBuf,
}

/// Every `pretrained/<robot>/<env>/<algo>/` holding a `policy.json`, sorted by id.
pub fn find(root: &Path) -> Result<Vec<PolicyDir>> {
    let pretrained = root.join("pretrained");
    let mut found = Vec::new();
    let dirs = |path: &Path| -> Result<Vec<PathBuf>> {
        let mut out = Vec::new();
        for entry in
            std::fs::read_dir(path).with_context(|| format!("reading {}", path.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                out.push(path);
            }
        }
        Ok(out)
    };
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned());
    for robot in dirs(&pretrained)? {
        for env in dirs(&robot)? {
            for algo in dirs(&env)? {
                if !algo.join("policy.json").is_file() {
                    continue;
                }
                let (Some(r), Some(e), Some(a)) = (name(&robot), name(&env), name(&algo)) else {
                    continue;
                };
                found.push(PolicyDir {
                    id: format!("{r}/{e}/{a}"),
                    dir: algo,
                });
            }
        }
    }
    found.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(found)
}

/// The evaluation figures of a policy file (`evaluation.random_targets.metrics`), if any.
fn figures(meta: &Value) -> Value {
    let m = &meta["evaluation"]["random_targets"]["metrics"];
    let keys = [
        "episodes",
        "success_rate",
        "mean_reward",
        "mean_episode_length",
        "mean_abs_position_error",
    ];
    if keys.iter().all(|k| m[k].is_number()) {
        json!({
            "episodes": m["episodes"], "success_rate": m["success_rate"],
            "mean_reward": m["mean_reward"], "mean_episode_length": m["mean_episode_length"],
            "mean_abs_position_error": m["mean_abs_position_error"],
        })
    } else {
        Value::Null
    }
}

/// The most points of a shipped curve in the site.
const CURVE_POINTS: usize = 200;

/// `{ "points": [[timesteps, success rate], ...] }` from a `progress.csv` (its first and fifth
/// columns, `time/total_timesteps` and `rollout/success_rate`), thinned to at most
/// [`CURVE_POINTS`] rows evenly spaced, the last row kept.
fn curve(progress_csv: &str) -> Value {
    let rows: Vec<(u64, f64)> = progress_csv
        .lines()
        .skip(1)
        .filter_map(|line| {
            let mut cols = line.split(',');
            let t = cols.next()?.parse().ok()?;
            let s: f64 = cols.nth(3)?.parse().ok()?;
            s.is_finite().then_some((t, s))
        })
        .collect();
    let stride = rows.len().div_ceil(CURVE_POINTS).max(1);
    let mut points: Vec<(u64, f64)> = rows.iter().copied().step_by(stride).collect();
    if let (Some(&last), Some(&kept)) = (rows.last(), points.last())
        && last != kept
    {
        points.push(last);
    }
    json!({ "points": points.iter().map(|&(t, s)| json!([t, s])).collect::<Vec<_>>() })
}

/// Copies every policy into `<site>/policies/` and writes the manifest; returns it.
pub fn copy_into_site(root: &Path, site: &Path) -> Result<Value> {
    let out_root = site.join("policies");
    let mut entries = Vec::new();
    for policy in find(root)? {
        let json_path = policy.dir.join("policy.json");
        let meta: Value = serde_json::from_str(
            &std::fs::read_to_string(&json_path)
                .with_context(|| format!("reading {}", json_path.display()))?,
        )
        .with_context(|| format!("{} is not JSON", json_path.display()))?;
        let parts: Vec<&str> = policy.id.split('/').collect();
        let [robot, env, algo] = parts[..] else {
            bail!("{}: not <robot>/<env>/<algo>", policy.id);
        };
        // The folder must say what the file says (the page trusts the folder names).
        for (field, folder) in [(&meta["env"]["robot"], robot), (&meta["env"]["env"], env)] {
            if field.as_str().is_some_and(|v| v != folder) {
                bail!(
                    "{}: policy.json says {field}, the folder says {folder}",
                    json_path.display()
                );
            }
        }
        let weights = meta["weights"]
            .as_str()
            .with_context(|| format!("{}: no `weights` file name", json_path.display()))?;
        // `<algo>[_her][-<variant>]`, or the recipe's own HER settings.
        let base = algo.split_once('-').map_or(algo, |(base, _)| base);
        let her = base.ends_with("_her") || !meta["recipe"]["hyperparameters"]["her"].is_null();
        let dest = out_root.join(robot).join(env).join(algo);
        std::fs::create_dir_all(&dest).with_context(|| format!("creating {}", dest.display()))?;
        let mut files = Vec::new();
        for name in ["policy.json", weights, "README.md"] {
            let from = policy.dir.join(name);
            if !from.is_file() {
                if name == "README.md" {
                    continue;
                }
                bail!("{} is missing", from.display());
            }
            let to = dest.join(name);
            std::fs::copy(&from, &to).with_context(|| format!("copying {}", from.display()))?;
            let bytes = std::fs::metadata(&to)?.len();
            files.push(json!({
                "name": name, "bytes": bytes, "gzip_bytes": crate::web::gzip_size(&to)?,
            }));
        }
        // The run's success-rate curve, thinned, for the Train panel to draw beside a run of the
        // same robot, environment and algorithm.
        let log = policy.dir.join("progress.csv");
        if log.is_file() {
            let to = dest.join("curve.json");
            let text = std::fs::read_to_string(&log)
                .with_context(|| format!("reading {}", log.display()))?;
            std::fs::write(&to, serde_json::to_string(&curve(&text))?)
                .with_context(|| format!("writing {}", to.display()))?;
            files.push(json!({
                "name": "curve.json", "bytes": std::fs::metadata(&to)?.len(),
                "gzip_bytes": crate::web::gzip_size(&to)?,
            }));
        }
        entries.push(json!({
            "id": policy.id, "robot": robot, "env": env, "algo": algo, "her": her,
            "path": format!("policies/{robot}/{env}/{algo}"), "weights": weights,
            "files": files, "evaluation": figures(&meta),
        }));
    }
    let manifest = json!({ "format": MANIFEST_FORMAT, "policies": entries });
    std::fs::create_dir_all(&out_root)?;
    let path = out_root.join("manifest.json");
    std::fs::write(&path, serde_json::to_string_pretty(&manifest)?)
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(manifest)
}

/// Prints each policy's transfer size (what the page fetches when it is chosen).
pub fn print_sizes(manifest: &Value) {
    let Some(list) = manifest["policies"].as_array() else {
        return;
    };
    eprintln!("policies (fetched when chosen, not part of the page weight):");
    for p in list {
        let (mut raw, mut gzip) = (0, 0);
        for f in p["files"].as_array().into_iter().flatten() {
            let name = f["name"].as_str().unwrap_or("");
            if name == "policy.json" || Some(name) == p["weights"].as_str() {
                raw += f["bytes"].as_u64().unwrap_or(0);
                gzip += f["gzip_bytes"].as_u64().unwrap_or(0);
            }
        }
        eprintln!(
            "  {:<34} {raw:>9} B  {gzip:>8} B gzip",
            p["id"].as_str().unwrap_or("?")
        );
    }
}

/// Seed and episodes of the page-against-native comparison.
pub const E2E_SEED: u64 = 7000;
/// Episodes per policy in that comparison (the e2e suite stays quick).
pub const E2E_EPISODES: usize = 20;

/// `train eval <dir> --episodes 20 --seed 7000 --json` of every shipped policy, natively (the
/// trainer's own evaluation), written to `out` as
/// `{ seed, episodes, policies: { "<id>": { success_rate, mean_reward, … } } }`.
pub fn expected_figures(root: &Path, out: &Path) -> Result<()> {
    let mut policies = serde_json::Map::new();
    let train = crate::tools::workspace_binaries(root)?.join("train");
    for policy in find(root)? {
        let mut cmd = Command::new(&train);
        cmd.arg("eval")
            .arg(&policy.dir)
            .args(["--episodes", &E2E_EPISODES.to_string()])
            .args(["--seed", &E2E_SEED.to_string(), "--json"])
            .current_dir(root);
        eprintln!("+ train eval {} (native)", policy.id);
        let output = cmd.output().context("running train eval")?;
        if !output.status.success() {
            bail!(
                "train eval {} failed: {}",
                policy.id,
                String::from_utf8_lossy(&output.stderr)
            );
        }
        let figures: Value = serde_json::from_slice(&output.stdout)
            .with_context(|| format!("train eval {} did not print JSON", policy.id))?;
        policies.insert(policy.id, figures);
    }
    let expected = json!({ "seed": E2E_SEED, "episodes": E2E_EPISODES, "policies": policies });
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(out, serde_json::to_string_pretty(&expected)?)
        .with_context(|| format!("writing {}", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pretrained_folder_is_found_and_shipped_with_a_manifest() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let found = find(&root).unwrap();
        let ids: Vec<&str> = found.iter().map(|p| p.id.as_str()).collect();
        assert!(
            ids.contains(&"ur3/e1/td3") && ids.contains(&"ur3/e2/ddpg"),
            "{ids:?}"
        );
        let site = std::env::temp_dir().join(format!("reachlab-policies-{}", std::process::id()));
        let manifest = copy_into_site(&root, &site).unwrap();
        let list = manifest["policies"].as_array().unwrap();
        assert_eq!(list.len(), found.len());
        let td3 = list.iter().find(|p| p["id"] == "ur3/e1/td3").unwrap();
        assert_eq!(td3["robot"], "ur3");
        assert_eq!(td3["env"], "e1");
        assert_eq!(td3["her"], false);
        assert_eq!(td3["evaluation"]["episodes"], 100);
        assert!(site.join("policies/ur3/e1/td3/actor.bpk").is_file());
        // The shipped run's curve, thinned, for the Train panel.
        let curve: Value = serde_json::from_str(
            &std::fs::read_to_string(site.join("policies/ur3/e1/td3/curve.json")).unwrap(),
        )
        .unwrap();
        let points = curve["points"].as_array().unwrap();
        assert!(
            (2..=CURVE_POINTS + 1).contains(&points.len()),
            "{}",
            points.len()
        );
        assert!(
            points
                .windows(2)
                .all(|w| w[0][0].as_u64() < w[1][0].as_u64())
        );
        assert!(
            points.last().unwrap()[0].as_u64() > Some(99_000),
            "{points:?}"
        );
        assert!(site.join("policies/manifest.json").is_file());
        let weights = td3["files"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["name"] == "actor.bpk")
            .unwrap();
        assert!(weights["gzip_bytes"].as_u64().unwrap() < weights["bytes"].as_u64().unwrap());
        std::fs::remove_dir_all(&site).unwrap();
    }
}
