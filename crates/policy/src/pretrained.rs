//! Pretrained policy files: a JSON of everything inference needs and a burnpack of the actor's
//! weights, as `train export` writes them to `pretrained/<robot>/<env>/<algo>/`.

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::{Bytes, Device, Tensor, TensorData};
use gym::GoalObs;
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::{DeterministicActor, GaussianActor, ObservationLayout};

/// The `format` field of a policy JSON this crate reads.
pub const POLICY_FORMAT: &str = "reachlab-policy/1";

/// The most parameters an actor read from a policy file may have: as many `f32` as fit in the
/// 16 MiB a weights file may have (the paper's actors have about 130,000). Checked before any
/// tensor is allocated, so a `policy.json` asking for a huge network is refused, not an
/// allocation failure.
pub const MAX_ACTOR_PARAMETERS: usize = 1 << 22;

/// Why a policy could not be loaded or run.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PolicyError {
    /// The metadata JSON does not parse or has unknown fields.
    #[error("policy metadata is not valid: {message}")]
    Meta {
        /// What the parser said.
        message: String,
    },
    /// The metadata is of another format version.
    #[error("policy format `{found}` is not `{POLICY_FORMAT}`")]
    Format {
        /// The format found.
        found: String,
    },
    /// The network description is unusable.
    #[error("invalid network description: {reason}")]
    Network {
        /// What is wrong.
        reason: String,
    },
    /// The network described has more parameters than [`MAX_ACTOR_PARAMETERS`] (`None`: more
    /// than a `usize` counts).
    #[error("the network described has {} parameters, more than the {max} an actor may have", .parameters.map_or("too many".to_owned(), |p| p.to_string()))]
    TooLarge {
        /// Its parameter count.
        parameters: Option<usize>,
        /// [`MAX_ACTOR_PARAMETERS`].
        max: usize,
    },
    /// The weights do not fit the network described (wrong shapes, missing or extra tensors,
    /// not a burnpack).
    #[error("the weights do not fit the network: {reason}")]
    Weights {
        /// What burn reported.
        reason: String,
    },
    /// The weights are not the ones `policy.json` names: their SHA-256 differs from its
    /// `weights_sha256` (a file corrupted on the way, or the weights of another export).
    #[error(
        "the weights' SHA-256 is {actual}, not the {expected} that policy.json records: the file is corrupt or belongs to another export"
    )]
    WeightsDigest {
        /// The digest `policy.json` records.
        expected: String,
        /// The digest of the weights given.
        actual: String,
    },
    /// An observation of the wrong shape.
    #[error("observation does not fit the layout (goal {goal_dim}, observation {observation_dim})")]
    Observation {
        /// Expected goal length.
        goal_dim: usize,
        /// Expected observation length.
        observation_dim: usize,
    },
    /// A file could not be read (native).
    #[error("cannot read {path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The reason.
        message: String,
    },
    /// The network produced a non-finite action.
    #[error("the network produced a non-finite action")]
    NonFiniteAction,
}

/// Which actor a policy file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActorKind {
    /// TD3, DDPG: `tanh(MLP(x))`.
    Deterministic,
    /// SAC: `tanh(μ(x))` at inference.
    Gaussian,
}

/// The actor's architecture.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetworkConfig {
    /// `deterministic` or `gaussian`.
    pub kind: ActorKind,
    /// Network inputs.
    pub input_dim: usize,
    /// Actions.
    pub action_dim: usize,
    /// Hidden widths.
    pub hidden: Vec<usize>,
}

impl NetworkConfig {
    /// Weights and biases of the actor (`None` when they overflow a `usize`).
    pub fn parameters(&self) -> Option<usize> {
        let heads = match self.kind {
            ActorKind::Deterministic => 1,
            // μ and log σ.
            ActorKind::Gaussian => 2,
        };
        let mut total = 0usize;
        let mut width = self.input_dim;
        for &h in &self.hidden {
            total = total.checked_add(width.checked_add(1)?.checked_mul(h)?)?;
            width = h;
        }
        let head = width.checked_add(1)?.checked_mul(self.action_dim)?;
        total.checked_add(head.checked_mul(heads)?)
    }
}

/// Everything inference needs, plus provenance (`pretrained/…/policy.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyMeta {
    /// [`POLICY_FORMAT`].
    pub format: String,
    /// Algorithm that trained it (`td3`, `ddpg`, `sac`, with `_her` when HER was used).
    pub algo: String,
    /// The actor's architecture.
    pub network: NetworkConfig,
    /// How observations become the input.
    pub observation_layout: ObservationLayout,
    /// File name of the burnpack weights, beside the JSON.
    pub weights: String,
    /// SHA-256 of the weights file, 64 lowercase hex digits ([`weights_sha256`]). When present
    /// the weights must match it ([`PolicyError::WeightsDigest`]); files exported before it
    /// existed have none and are checked by shape and length only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weights_sha256: Option<String>,
    /// The environment it was trained in (robot, env, preset, step factor…), as the trainer
    /// wrote it.
    pub env: serde_json::Value,
    /// The training recipe (hyperparameters, steps, seed), as the trainer wrote it.
    pub recipe: serde_json::Value,
    /// Git commit of the code that trained it.
    pub git_commit: String,
    /// Evaluation figures, as the trainer wrote them.
    pub evaluation: serde_json::Value,
}

/// A trained actor.
// One per policy, built once and never moved in a loop: boxing would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum ActorNet {
    /// TD3 / DDPG.
    Deterministic(DeterministicActor),
    /// SAC.
    Gaussian(GaussianActor),
}

impl ActorNet {
    /// A freshly initialised actor of the given architecture (weights from `seed`).
    ///
    /// # Errors
    /// [`PolicyError::Network`] for zero sizes, [`PolicyError::TooLarge`] over
    /// [`MAX_ACTOR_PARAMETERS`].
    pub fn new(config: &NetworkConfig, device: &Device, seed: u64) -> Result<Self, PolicyError> {
        if config.input_dim == 0 || config.action_dim == 0 || config.hidden.contains(&0) {
            return Err(PolicyError::Network {
                reason: format!("sizes must be positive: {config:?}"),
            });
        }
        let parameters = config.parameters();
        if parameters.is_none_or(|p| p > MAX_ACTOR_PARAMETERS) {
            return Err(PolicyError::TooLarge {
                parameters,
                max: MAX_ACTOR_PARAMETERS,
            });
        }
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        match config.kind {
            ActorKind::Deterministic => Ok(Self::Deterministic(DeterministicActor::new(
                config.input_dim,
                config.action_dim,
                &config.hidden,
                device,
                &mut rng,
            ))),
            ActorKind::Gaussian => Ok(Self::Gaussian(GaussianActor::new(
                config.input_dim,
                config.action_dim,
                &config.hidden,
                device,
                &mut rng,
            ))),
        }
    }

    /// The deterministic action for a batch of inputs.
    pub fn act(&self, x: Tensor<2>) -> Tensor<2> {
        match self {
            Self::Deterministic(a) => a.forward(x),
            Self::Gaussian(a) => a.forward(x),
        }
    }

    /// The weights as burnpack bytes.
    ///
    /// # Errors
    /// [`PolicyError::Weights`] if burn cannot serialise them.
    pub fn to_bytes(&self) -> Result<Vec<u8>, PolicyError> {
        let record = match self {
            Self::Deterministic(a) => a.clone().into_record(),
            Self::Gaussian(a) => a.clone().into_record(),
        };
        record
            .into_bytes()
            .map(|b| b.to_vec())
            .map_err(|e| PolicyError::Weights {
                reason: e.to_string(),
            })
    }

    /// Loads burnpack bytes into this architecture, checking every tensor's presence and shape,
    /// and the file's length.
    ///
    /// burn's reader checks that a file is at least as long as its tensors need, not exactly:
    /// bytes inserted inside the data shift the later tensors and still load (a fuzz finding,
    /// docs/reliability.md). So the loaded network is written again and must come to the same
    /// length (what `to_bytes` writes reads back to the same bytes).
    ///
    /// # Errors
    /// [`PolicyError::Weights`] when they do not fit.
    pub fn load_bytes(self, bytes: &[u8]) -> Result<Self, PolicyError> {
        let weights = |reason: String| PolicyError::Weights { reason };
        let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
            .map_err(|e| weights(format!("not a valid burnpack ({e})")))?;
        let loaded = match self {
            Self::Deterministic(a) => Self::Deterministic(
                a.try_load_record(record)
                    .map_err(|e| weights(e.to_string()))?,
            ),
            Self::Gaussian(a) => Self::Gaussian(
                a.try_load_record(record)
                    .map_err(|e| weights(e.to_string()))?,
            ),
        };
        let expected = loaded.to_bytes()?.len();
        if bytes.len() != expected {
            return Err(weights(format!(
                "{} bytes, but this network's burnpack has {expected} (bytes inserted or appended)",
                bytes.len()
            )));
        }
        Ok(loaded)
    }
}

/// The SHA-256 of `bytes` as 64 lowercase hex digits, as `policy.json`'s `weights_sha256`.
pub fn weights_sha256(bytes: &[u8]) -> String {
    use sha2::Digest;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A trained policy ready to act.
#[derive(Debug, Clone)]
pub struct Policy {
    meta: PolicyMeta,
    actor: ActorNet,
    device: Device,
}

impl Policy {
    /// Builds a policy from its metadata JSON and weights.
    ///
    /// # Errors
    /// A [`PolicyError`] naming what does not fit.
    pub fn from_parts(
        meta_json: &str,
        weights: &[u8],
        device: &Device,
    ) -> Result<Self, PolicyError> {
        let meta: PolicyMeta = serde_json::from_str(meta_json).map_err(|e| PolicyError::Meta {
            message: e.to_string(),
        })?;
        if meta.format != POLICY_FORMAT {
            return Err(PolicyError::Format { found: meta.format });
        }
        if meta.network.input_dim != meta.observation_layout.input_dim() {
            return Err(PolicyError::Network {
                reason: format!(
                    "input_dim {} but the observation layout gives {}",
                    meta.network.input_dim,
                    meta.observation_layout.input_dim()
                ),
            });
        }
        let actor = ActorNet::new(&meta.network, device, 0)?.load_bytes(weights)?;
        // Last, so that weights of the wrong shape or not a burnpack at all say so; whatever
        // passes those checks but is not the file exported is refused here.
        if let Some(expected) = &meta.weights_sha256 {
            if expected.len() != 64 || !expected.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(PolicyError::Meta {
                    message: format!("`weights_sha256` must be 64 hex digits, not `{expected}`"),
                });
            }
            let actual = weights_sha256(weights);
            if !actual.eq_ignore_ascii_case(expected) {
                return Err(PolicyError::WeightsDigest {
                    expected: expected.clone(),
                    actual,
                });
            }
        }
        Ok(Self {
            meta,
            actor,
            device: device.clone(),
        })
    }

    /// Loads `dir/policy.json` and the weights it names (native).
    ///
    /// # Errors
    /// [`PolicyError::Io`] or as [`Policy::from_parts`].
    #[cfg(not(target_family = "wasm"))]
    pub fn load_dir(
        dir: impl AsRef<std::path::Path>,
        device: &Device,
    ) -> Result<Self, PolicyError> {
        let dir = dir.as_ref();
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read(&path).map_err(|e| PolicyError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })
        };
        let meta_bytes = read("policy.json")?;
        let meta_json = String::from_utf8_lossy(&meta_bytes).into_owned();
        let meta: PolicyMeta = serde_json::from_str(&meta_json).map_err(|e| PolicyError::Meta {
            message: e.to_string(),
        })?;
        let weights = read(&meta.weights)?;
        Self::from_parts(&meta_json, &weights, device)
    }

    /// The metadata.
    pub fn meta(&self) -> &PolicyMeta {
        &self.meta
    }

    /// The network.
    pub fn actor(&self) -> &ActorNet {
        &self.actor
    }

    /// The deterministic action for one goal observation, in `[-1, 1]`.
    ///
    /// # Errors
    /// [`PolicyError::Observation`] for a wrong shape, [`PolicyError::NonFiniteAction`].
    pub fn act(&self, obs: &GoalObs) -> Result<Vec<f32>, PolicyError> {
        let layout = &self.meta.observation_layout;
        if !layout.fits(obs) {
            return Err(PolicyError::Observation {
                goal_dim: layout.goal_dim,
                observation_dim: layout.observation_dim,
            });
        }
        let mut input = Vec::with_capacity(layout.input_dim());
        layout.write(obs, &mut input);
        let x = Tensor::<2>::from_data(
            TensorData::new(input, [1, layout.input_dim()]),
            &self.device,
        );
        let action: Vec<f32> = self
            .actor
            .act(x)
            .into_data()
            .try_to_vec::<f32>()
            .map_err(|_| PolicyError::NonFiniteAction)?;
        if action.iter().all(|v| v.is_finite()) {
            Ok(action)
        } else {
            Err(PolicyError::NonFiniteAction)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    fn meta(kind: &str, hidden: Vec<usize>) -> PolicyMeta {
        let kind = match kind {
            "gaussian" => ActorKind::Gaussian,
            _ => ActorKind::Deterministic,
        };
        PolicyMeta {
            format: POLICY_FORMAT.into(),
            algo: "td3".into(),
            network: NetworkConfig {
                kind,
                input_dim: 12,
                action_dim: 3,
                hidden,
            },
            observation_layout: ObservationLayout::reach(),
            weights: "actor.bpk".into(),
            weights_sha256: None,
            env: serde_json::json!({}),
            recipe: serde_json::json!({}),
            git_commit: "test".into(),
            evaluation: serde_json::json!({}),
        }
    }

    fn obs() -> GoalObs {
        GoalObs {
            observation: vec![0.3, 0.0, 0.2, 0.0, 0.0, 0.0],
            achieved_goal: vec![0.3, 0.0, 0.2],
            desired_goal: vec![0.35, 0.05, 0.1],
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn save_then_load_gives_identical_actions() {
        let device = Device::flex();
        for kind in ["deterministic", "gaussian"] {
            let m = meta(kind, vec![32, 32]);
            let actor = ActorNet::new(&m.network, &device, 7).unwrap();
            let bytes = actor.to_bytes().unwrap();
            let json = serde_json::to_string(&m).unwrap();
            let policy = Policy::from_parts(&json, &bytes, &device).unwrap();
            let x = Tensor::<2>::from_data(TensorData::new(obs().flatten(), [1, 12]), &device);
            let direct: Vec<f32> = actor.act(x).into_data().try_to_vec::<f32>().unwrap();
            let loaded = policy.act(&obs()).unwrap();
            assert_eq!(direct, loaded, "{kind}");
            assert!(loaded.iter().all(|a| (-1.0..=1.0).contains(a)));
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn weights_that_do_not_fit_are_refused() {
        let device = Device::flex();
        let small = ActorNet::new(&meta("deterministic", vec![16]).network, &device, 1).unwrap();
        let bytes = small.to_bytes().unwrap();
        let json = serde_json::to_string(&meta("deterministic", vec![32, 32])).unwrap();
        assert!(matches!(
            Policy::from_parts(&json, &bytes, &device),
            Err(PolicyError::Weights { .. })
        ));
        let json16 = serde_json::to_string(&meta("deterministic", vec![16])).unwrap();
        assert!(matches!(
            Policy::from_parts(&json16, b"not a burnpack", &device),
            Err(PolicyError::Weights { .. })
        ));
        // The other kind's weights do not fit either.
        let json_g = serde_json::to_string(&meta("gaussian", vec![16])).unwrap();
        assert!(matches!(
            Policy::from_parts(&json_g, &bytes, &device),
            Err(PolicyError::Weights { .. })
        ));
        let bad = json16.replace("reachlab-policy/1", "reachlab-policy/9");
        assert!(matches!(
            Policy::from_parts(&bad, &bytes, &device),
            Err(PolicyError::Format { .. })
        ));
        // A description asking for a network too large to allocate is refused before it is.
        // (16.8 M parameters: over the cap, and countable in a 32-bit usize, as in wasm.)
        let mut huge = meta("deterministic", vec![1 << 12, 1 << 12]);
        assert!(matches!(
            Policy::from_parts(&serde_json::to_string(&huge).unwrap(), &bytes, &device),
            Err(PolicyError::TooLarge {
                parameters: Some(_),
                max: MAX_ACTOR_PARAMETERS
            })
        ));
        huge.network.hidden = vec![usize::MAX, usize::MAX];
        assert!(matches!(
            Policy::from_parts(&serde_json::to_string(&huge).unwrap(), &bytes, &device),
            Err(PolicyError::TooLarge {
                parameters: None,
                ..
            })
        ));
        let unknown = json16.replacen("{", "{\"surprise\": 1, ", 1);
        assert!(matches!(
            Policy::from_parts(&unknown, &bytes, &device),
            Err(PolicyError::Meta { .. })
        ));
        let policy = Policy::from_parts(&json16, &bytes, &device).unwrap();
        let mut wrong = obs();
        wrong.observation.pop();
        assert!(matches!(
            policy.act(&wrong),
            Err(PolicyError::Observation { .. })
        ));
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn altered_weights_are_refused_by_length_and_by_digest() {
        let device = Device::flex();
        let mut m = meta("deterministic", vec![32, 32]);
        let bytes = ActorNet::new(&m.network, &device, 5)
            .unwrap()
            .to_bytes()
            .unwrap();
        let json = serde_json::to_string(&m).unwrap();
        // Bytes inserted inside the last tensor's data (the long fuzz's finding: 174 bytes at
        // 85 % of a shipped actor.bpk), or appended: burn's reader takes both.
        let at = bytes.len() * 85 / 100;
        let mut inserted = bytes[..at].to_vec();
        inserted.extend_from_slice(&[0x5a; 174]);
        inserted.extend_from_slice(&bytes[at..]);
        let mut appended = bytes.clone();
        appended.extend_from_slice(b"trailing");
        for altered in [&inserted, &appended] {
            match Policy::from_parts(&json, altered, &device) {
                Err(PolicyError::Weights { reason }) => {
                    assert!(reason.contains("bytes inserted or appended"), "{reason}");
                }
                other => panic!("{} bytes loaded: {other:?}", altered.len()),
            }
        }
        // One weight changed: the length is right; only the digest tells.
        let mut flipped = bytes.clone();
        flipped[at] ^= 0x40;
        assert!(Policy::from_parts(&json, &flipped, &device).is_ok());
        m.weights_sha256 = Some(weights_sha256(&bytes));
        let json = serde_json::to_string(&m).unwrap();
        assert!(json.contains(&weights_sha256(&bytes)));
        assert!(Policy::from_parts(&json, &bytes, &device).is_ok());
        // Hex digits in either case.
        let upper = m.clone();
        let upper = PolicyMeta {
            weights_sha256: Some(weights_sha256(&bytes).to_uppercase()),
            ..upper
        };
        let upper = serde_json::to_string(&upper).unwrap();
        assert!(Policy::from_parts(&upper, &bytes, &device).is_ok());
        match Policy::from_parts(&json, &flipped, &device) {
            Err(e @ PolicyError::WeightsDigest { .. }) => {
                assert!(e.to_string().contains("corrupt"), "{e}");
            }
            other => panic!("a changed weight loaded: {other:?}"),
        }
        for bad in ["abc", &"g".repeat(64)] {
            m.weights_sha256 = Some(bad.to_owned());
            let json = serde_json::to_string(&m).unwrap();
            assert!(matches!(
                Policy::from_parts(&json, &bytes, &device),
                Err(PolicyError::Meta { .. })
            ));
        }
        // A well-known vector: SHA-256 of "abc".
        assert_eq!(
            weights_sha256(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn the_same_seed_gives_the_same_network() {
        let device = Device::flex();
        let m = meta("deterministic", vec![8]);
        // (The burnpack bytes also hold random parameter ids; compare what the networks compute.)
        let act = |seed: u64| -> Vec<f32> {
            let x = Tensor::<2>::from_data(TensorData::new(obs().flatten(), [1, 12]), &device);
            let net = ActorNet::new(&m.network, &device, seed).unwrap();
            net.act(x).into_data().try_to_vec::<f32>().unwrap()
        };
        assert!(act(3) == act(3), "same seed, different networks");
        assert!(act(3) != act(4), "different seeds, same network");
    }
}
