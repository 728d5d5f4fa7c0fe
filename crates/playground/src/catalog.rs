//! The policies the site ships: `policies/manifest.json`, written by `cargo xtask build-web`
//! from every `pretrained/<robot>/<env>/<algo>/` folder, and the choice of a policy for a
//! robot and environment.

use robots::EnvId;
use serde::Deserialize;

use crate::PlaygroundError;

/// The `format` of a manifest this crate reads.
pub const MANIFEST_FORMAT: &str = "reachlab-policies/1";

/// The largest policy file the page reads (bytes): the manifest, a `policy.json` or a weights
/// file, fetched or dropped. The shipped weights are about 0.55 MB; a larger fetched file is
/// refused before it is read where the server says its length (else once read), a larger
/// dropped file before it is read.
pub const MAX_POLICY_FILE_BYTES: u64 = 16 << 20;

/// One file of a policy folder, as shipped.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PolicyFile {
    /// File name (`policy.json`, `actor.bpk`).
    pub name: String,
    /// Size in bytes.
    pub bytes: u64,
    /// Size gzipped (`gzip -9`, what a static host would send), bytes.
    pub gzip_bytes: u64,
}

/// The paper's Tables 5–6 figures of a policy, as `train export` recorded them.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct Figures {
    /// Episodes.
    pub episodes: usize,
    /// Share that succeeded.
    pub success_rate: f64,
    /// Σ reward over successful episodes / episodes.
    pub mean_reward: f64,
    /// Σ length over successful episodes / episodes.
    pub mean_episode_length: f64,
    /// Σ final distance over successful episodes / episodes (m).
    pub mean_abs_position_error: f64,
}

/// One shipped policy.
#[derive(Clone, Debug, PartialEq, Deserialize)]
pub struct PolicyEntry {
    /// `<robot>/<env>/<algo>` (its folder under `pretrained/`).
    pub id: String,
    /// Robot id.
    pub robot: String,
    /// `e1`, `e2` or `e3`.
    pub env: String,
    /// The algorithm folder (`td3`, `ddpg`, `sac`, `td3_her`, …).
    pub algo: String,
    /// Trained with Hindsight Experience Replay.
    pub her: bool,
    /// The folder in the site, relative to the page (`policies/ur3/e1/td3`).
    pub path: String,
    /// The weights' file name in it.
    pub weights: String,
    /// Every file copied.
    pub files: Vec<PolicyFile>,
    /// Evaluation figures, when the policy file has them.
    #[serde(default)]
    pub evaluation: Option<Figures>,
}

impl PolicyEntry {
    /// The URL of `policy.json`, relative to the page.
    pub fn json_url(&self) -> String {
        format!("{}/policy.json", self.path)
    }

    /// The URL of the weights, relative to the page.
    pub fn weights_url(&self) -> String {
        format!("{}/{}", self.path, self.weights)
    }

    /// What the page downloads for it: `policy.json` and the weights (bytes, gzip bytes).
    pub fn transfer_size(&self) -> (u64, u64) {
        self.files
            .iter()
            .filter(|f| f.name == "policy.json" || f.name == self.weights)
            .fold((0, 0), |(raw, gz), f| (raw + f.bytes, gz + f.gzip_bytes))
    }

    /// The folder name's parts: `<algo>[_her][-<variant>]` → (algorithm, HER, variant).
    pub fn algo_parts(&self) -> (&str, bool, Option<&str>) {
        let (base, variant) = match self.algo.split_once('-') {
            Some((base, variant)) => (base, Some(variant)),
            None => (self.algo.as_str(), None),
        };
        match base.strip_suffix("_her") {
            Some(algo) => (algo, true, variant),
            None => (base, self.her, variant),
        }
    }

    /// A label for the policy picker: `TD3`, `TD3 + HER`, `DDPG (200k)`.
    pub fn label(&self) -> String {
        let (algo, her, variant) = self.algo_parts();
        let mut label = algo.to_ascii_uppercase();
        if her {
            label.push_str(" + HER");
        }
        if let Some(variant) = variant {
            label.push_str(&format!(" ({variant})"));
        }
        label
    }
}

/// The shipped policies.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct Manifest {
    /// [`MANIFEST_FORMAT`].
    pub format: String,
    /// Every policy, sorted by id.
    pub policies: Vec<PolicyEntry>,
}

/// The algorithm the paper ships for an environment (E1: TD3, E2: DDPG), the default choice
/// (other environments have none: their policies come by name).
fn paper_algo(env: EnvId) -> Option<&'static str> {
    if env == EnvId::E1 {
        Some("td3")
    } else if env == EnvId::E2 {
        Some("ddpg")
    } else {
        None
    }
}

impl Manifest {
    /// Parses `manifest.json`.
    ///
    /// # Errors
    /// [`PlaygroundError::Manifest`] when it is not JSON of this shape or of another format.
    pub fn parse(json: &str) -> Result<Self, PlaygroundError> {
        let manifest: Self = serde_json::from_str(json).map_err(|e| PlaygroundError::Manifest {
            reason: e.to_string(),
        })?;
        if manifest.format != MANIFEST_FORMAT {
            return Err(PlaygroundError::Manifest {
                reason: format!("format `{}` is not `{MANIFEST_FORMAT}`", manifest.format),
            });
        }
        Ok(manifest)
    }

    /// The policies for `robot` in `env`. In the paper's environments the paper's algorithm
    /// without HER comes first (its own recipe, then variants such as `ddpg-200k`), then the
    /// others by name. Elsewhere (E3) the policy that measured best comes first: the highest
    /// success rate its evaluation recorded, then the smallest position error, then the name
    /// (a policy without figures comes last).
    pub fn for_scene(&self, robot: &str, env: EnvId) -> Vec<&PolicyEntry> {
        let mut list: Vec<&PolicyEntry> = self
            .policies
            .iter()
            .filter(|p| p.robot == robot && p.env == env.as_str())
            .collect();
        match paper_algo(env) {
            Some(paper) => list.sort_by_key(|p| {
                let (algo, her, _) = p.algo_parts();
                (algo != paper || her, p.algo.clone())
            }),
            None => list.sort_by(|a, b| {
                let figures = |p: &PolicyEntry| {
                    p.evaluation
                        .as_ref()
                        .map(|f| (f.success_rate, f.mean_abs_position_error))
                };
                match (figures(a), figures(b)) {
                    (Some(fa), Some(fb)) => {
                        fb.0.total_cmp(&fa.0)
                            .then(fa.1.total_cmp(&fb.1))
                            .then_with(|| a.algo.cmp(&b.algo))
                    }
                    (Some(_), None) => std::cmp::Ordering::Less,
                    (None, Some(_)) => std::cmp::Ordering::Greater,
                    (None, None) => a.algo.cmp(&b.algo),
                }
            }),
        }
        list
    }

    /// The policy `algo` for `robot` in `env` (`None`: the default, the first of
    /// [`for_scene`](Self::for_scene)).
    ///
    /// # Errors
    /// [`PlaygroundError::UnknownPolicy`] naming the policies there are, when `algo` is not one
    /// of them.
    pub fn choose(
        &self,
        robot: &str,
        env: EnvId,
        algo: Option<&str>,
    ) -> Result<Option<&PolicyEntry>, PlaygroundError> {
        let list = self.for_scene(robot, env);
        match algo {
            None => Ok(list.first().copied()),
            Some(algo) => list
                .iter()
                .find(|p| p.algo == algo)
                .copied()
                .map(Some)
                .ok_or_else(|| PlaygroundError::UnknownPolicy {
                    algo: algo.to_owned(),
                    robot: robot.to_owned(),
                    env,
                    available: list.iter().map(|p| p.algo.clone()).collect(),
                }),
        }
    }

    /// The policy with id `id`.
    pub fn get(&self, id: &str) -> Option<&PolicyEntry> {
        self.policies.iter().find(|p| p.id == id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(robot: &str, env: &str, algo: &str) -> serde_json::Value {
        serde_json::json!({
            "id": format!("{robot}/{env}/{algo}"), "robot": robot, "env": env, "algo": algo,
            "her": algo.contains("_her"), "path": format!("policies/{robot}/{env}/{algo}"),
            "weights": "actor.bpk",
            "files": [{"name": "policy.json", "bytes": 3000, "gzip_bytes": 1000},
                      {"name": "actor.bpk", "bytes": 543500, "gzip_bytes": 500000},
                      {"name": "README.md", "bytes": 1000, "gzip_bytes": 500}],
            "evaluation": {"episodes": 100, "success_rate": 1.0, "mean_reward": -0.35,
                           "mean_episode_length": 4.9, "mean_abs_position_error": 0.003},
            "future_field": true
        })
    }

    fn manifest() -> Manifest {
        let json = serde_json::json!({
            "format": MANIFEST_FORMAT,
            "policies": [entry("ur3", "e1", "sac"), entry("ur3", "e1", "td3"),
                         entry("ur3", "e1", "td3_her"), entry("ur3", "e2", "ddpg_her"),
                         entry("ur3", "e2", "ddpg-200k"), entry("ur3", "e2", "ddpg_her-200k"),
                         entry("abb_irb_120", "e1", "td3")]
        });
        Manifest::parse(&json.to_string()).unwrap()
    }

    #[test]
    fn policies_are_chosen_per_robot_and_environment() {
        let m = manifest();
        let algos: Vec<&str> = m
            .for_scene("ur3", EnvId::E1)
            .iter()
            .map(|p| p.algo.as_str())
            .collect();
        assert_eq!(algos, ["td3", "sac", "td3_her"], "the paper's first");
        assert_eq!(
            m.choose("ur3", EnvId::E1, None).unwrap().unwrap().algo,
            "td3"
        );
        let e2: Vec<&str> = m
            .for_scene("ur3", EnvId::E2)
            .iter()
            .map(|p| p.algo.as_str())
            .collect();
        assert_eq!(
            e2,
            ["ddpg-200k", "ddpg_her", "ddpg_her-200k"],
            "a variant of the paper's first"
        );
        assert_eq!(
            m.choose("ur3", EnvId::E2, None).unwrap().unwrap().algo,
            "ddpg-200k"
        );
        assert_eq!(
            m.choose("ur3", EnvId::E1, Some("sac")).unwrap().unwrap().id,
            "ur3/e1/sac"
        );
        assert_eq!(m.choose("epson_ls3_b401s", EnvId::E1, None).unwrap(), None);
        let error = m.choose("ur3", EnvId::E1, Some("ppo")).unwrap_err();
        assert!(matches!(error, PlaygroundError::UnknownPolicy { .. }));
        assert!(error.to_string().contains("td3, sac, td3_her"), "{error}");
        let td3 = m.get("ur3/e1/td3").unwrap();
        assert_eq!(td3.json_url(), "policies/ur3/e1/td3/policy.json");
        assert_eq!(td3.weights_url(), "policies/ur3/e1/td3/actor.bpk");
        assert_eq!(td3.transfer_size(), (546_500, 501_000));
        assert_eq!(td3.label(), "TD3");
        assert_eq!(m.get("ur3/e1/td3_her").unwrap().label(), "TD3 + HER");
        assert_eq!(m.get("ur3/e2/ddpg-200k").unwrap().label(), "DDPG (200k)");
        assert_eq!(
            m.get("ur3/e2/ddpg_her-200k").unwrap().label(),
            "DDPG + HER (200k)"
        );
        assert_eq!(
            m.get("ur3/e2/ddpg_her-200k").unwrap().algo_parts(),
            ("ddpg", true, Some("200k"))
        );
    }

    #[test]
    fn without_a_paper_algorithm_the_best_measured_policy_comes_first() {
        let scored = |algo: &str, success: f64, error: f64| {
            let mut e = entry("ur3", "e3", algo);
            e["evaluation"]["success_rate"] = success.into();
            e["evaluation"]["mean_abs_position_error"] = error.into();
            e
        };
        let mut bare = entry("ur3", "e3", "sac");
        bare["evaluation"] = serde_json::Value::Null;
        let json = serde_json::json!({
            "format": MANIFEST_FORMAT,
            "policies": [bare, scored("ddpg", 0.93, 0.004), scored("td3", 0.97, 0.005),
                         scored("td3_her", 0.97, 0.003)]
        });
        let m = Manifest::parse(&json.to_string()).unwrap();
        let order: Vec<&str> = m
            .for_scene("ur3", EnvId::E3)
            .iter()
            .map(|p| p.algo.as_str())
            .collect();
        assert_eq!(order, ["td3_her", "td3", "ddpg", "sac"]);
        assert_eq!(
            m.choose("ur3", EnvId::E3, None).unwrap().unwrap().algo,
            "td3_her"
        );
    }

    #[test]
    fn bad_manifests_are_refused() {
        assert!(matches!(
            Manifest::parse("not json"),
            Err(PlaygroundError::Manifest { .. })
        ));
        assert!(matches!(
            Manifest::parse(r#"{"format": "other/9", "policies": []}"#),
            Err(PlaygroundError::Manifest { .. })
        ));
    }
}
