//! A training run as a value, for callers that drive it in slices: the page's training worker
//! (a Web Worker that steps it between messages) and `train bench` (which times it).
//!
//! - [`SessionSpec`]: what a run is (the environment's [`EnvDescriptor`], algorithm, HER,
//!   preset, overrides with SB3's names, seed), as JSON the page sends;
//! - [`Session::run`]: at least `n` environment steps, then on to the next episode boundary, so
//!   that every return is a point where the run can be paused, checkpointed or exported;
//! - the success-rate curve, a [`CurvePoint`] every [`CURVE_EVERY`] episodes (the rows of
//!   `train`'s `progress.csv`, the paper's Figures 6–7);
//! - [`Session::evaluate`]: the paper's Tables 5–6 test on the policy as exported (greedy
//!   actions, seeded targets), through the same `eval` code as `train eval` and the page;
//! - [`Session::policy_files`]: `policy.json` and `actor.bpk`, the files of a `pretrained/`
//!   folder, which `train eval` and the page load;
//! - [`Session::to_bytes`] / [`Session::from_bytes`]: the whole run (networks, optimisers,
//!   replay buffer, generator, curve) as one blob, so a tab can keep it in IndexedDB and resume
//!   it after a reload, bit for bit.
//!
//! Target-agnostic: no clock, no files, no threads. The caller picks burn's backend.

use burn::tensor::Device;
use env::{EnvDescriptor, EnvError, ReachEnv};
use eval::{EvalError, PolicyMetrics};
use policy::PolicyError;
use rl::{Algo, AlgoConfig, Checkpoint, ConfigError, RlError, Trainer};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Format tag of [`Session::to_bytes`].
pub const SESSION_FORMAT: &str = "reachlab-session/1";
/// A curve point every this many episodes (as `train` writes its log).
pub const CURVE_EVERY: u64 = 10;
/// The largest blob [`Session::from_bytes`] reads (a full paper-code replay buffer of 10^6
/// transitions is about 150 MB).
pub const MAX_SESSION_BYTES: usize = 1 << 30;
/// The most files a blob may hold.
const MAX_FILES: usize = 64;
const MAGIC: &[u8; 8] = b"RLSESS1\n";

/// Why a session could not be made, run, exported or restored.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SessionError {
    /// The algorithm, preset or an override is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The environment could not be built.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The learner failed (a non-finite loss, a checkpoint that does not fit, …).
    #[error(transparent)]
    Rl(#[from] RlError),
    /// The evaluation failed.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// The exported policy did not load again.
    #[error(transparent)]
    Policy(#[from] PolicyError),
    /// A blob that is not a session, is truncated, or is too large.
    #[error("not a training session: {reason}")]
    Blob {
        /// What is wrong.
        reason: String,
    },
}

/// What a run is. Serialised as JSON by the page:
/// `{"env": {"robot": "ur3", "env": "e1"}, "algo": "td3", "her": false, "preset": "fast",
/// "overrides": {"learning_rate": 0.001}, "seed": 0}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SessionSpec {
    /// Robot, environment and options.
    pub env: EnvDescriptor,
    /// `td3`, `ddpg` or `sac`.
    pub algo: String,
    /// Hindsight Experience Replay.
    #[serde(default)]
    pub her: bool,
    /// `fast`, `paper-code` or `paper-table-a1`.
    pub preset: String,
    /// Hyperparameters over the preset's, with SB3's names (`total_timesteps` among them).
    #[serde(default)]
    pub overrides: toml::Table,
    /// Seed of the whole run.
    #[serde(default)]
    pub seed: u64,
}

impl SessionSpec {
    /// The resolved hyperparameters.
    ///
    /// # Errors
    /// An unknown algorithm or preset, an unknown key or impossible value in the overrides.
    pub fn config(&self) -> Result<AlgoConfig, SessionError> {
        let algo: Algo = self.algo.parse()?;
        Ok(AlgoConfig::resolve(
            rl::config::preset_text(&self.preset)?,
            algo,
            self.her,
            &self.overrides,
        )?)
    }

    /// `td3`, `td3_her`, …: the algorithm as `policy.json` and `pretrained/` name it.
    pub fn algo_name(&self) -> String {
        let algo = self.algo.to_ascii_lowercase();
        if self.her {
            format!("{algo}_her")
        } else {
            algo
        }
    }

    /// The native command that trains the same run (`train` reads the same preset, overrides
    /// and seed, and gives the same actor bits on the same target). A robot that is not built
    /// in is named by the URDF the download carries, `robot/robot.urdf` (run it from the
    /// unpacked download's folder).
    pub fn command(&self) -> String {
        let robot = if robots::builtin_files(&self.env.robot).is_some() {
            RobotArg::Builtin(&self.env.robot)
        } else {
            RobotArg::Urdf("robot/robot.urdf")
        };
        train_command(
            robot,
            &self.env.env,
            &self.algo,
            self.her,
            &self.preset,
            self.seed,
            &self.overrides,
        )
    }
}

/// How a command line names the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotArg<'a> {
    /// A built-in robot, by id: `--robot ur3`.
    Builtin(&'a str),
    /// A robot of your own, by the path of its URDF (its `reach.toml` beside it): `--urdf`.
    Urdf(&'a str),
}

/// `text` single-quoted for a POSIX shell (a quote inside becomes `'\''`), as the commands
/// this crate writes quote their values.
pub fn shell_quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// The native `train` command line for a run: robot, environment, algorithm (`--her`), preset,
/// seed, and every override as `--set` in TOML's own spelling (`[64, 64]`, `"future"`), quoted
/// for the shell.
pub fn train_command(
    robot: RobotArg<'_>,
    env: &dyn std::fmt::Display,
    algo: &dyn std::fmt::Display,
    her: bool,
    preset: &str,
    seed: u64,
    overrides: &toml::Table,
) -> String {
    let robot = match robot {
        RobotArg::Builtin(id) => format!("--robot {id}"),
        RobotArg::Urdf(path) => format!("--urdf {}", shell_quote(path)),
    };
    let mut c = format!(
        "cargo run -p train --release -- {robot} --env {env} --algo {algo}{} --preset {preset} --seed {seed}",
        if her { " --her" } else { "" },
    );
    for (k, v) in overrides {
        c.push_str(&format!(" --set {}", shell_quote(&format!("{k}={v}"))));
    }
    c
}

/// One point of the success-rate curve: the means over the last 100 episodes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Environment steps so far.
    pub timesteps: u64,
    /// Episodes so far.
    pub episodes: u64,
    /// Share of the last 100 episodes that reached the target (exploration noise included).
    pub success_rate: f32,
    /// Their mean return.
    pub ep_rew_mean: f32,
    /// Their mean length.
    pub ep_len_mean: f32,
}

/// Where a run stands.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Progress {
    /// Environment steps so far.
    pub timesteps: u64,
    /// The run's length.
    pub total_timesteps: u64,
    /// Episodes so far.
    pub episodes: u64,
    /// Means over the last 100 episodes (`None` before the first episode ends).
    pub success_rate: Option<f32>,
    /// Mean return over the last 100 episodes.
    pub ep_rew_mean: Option<f32>,
    /// Mean length over the last 100 episodes.
    pub ep_len_mean: Option<f32>,
    /// Gradient steps taken.
    pub n_updates: u64,
    /// The run has taken all its steps.
    pub finished: bool,
}

/// A greedy evaluation of the policy as exported (the paper's Tables 5–6 test).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// Environment steps of training when it was taken.
    pub timesteps: u64,
    /// Seed of the first target (`first_seed + k` for episode `k`).
    pub first_seed: u64,
    /// The figures.
    pub metrics: PolicyMetrics,
}

/// The files of a `pretrained/<robot>/<env>/<algo>/` folder.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyFiles {
    /// `policy.json`.
    pub json: String,
    /// `actor.bpk` (the name `policy.json` gives).
    pub weights: Vec<u8>,
}

/// The blob's metadata file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Meta {
    format: String,
    spec: SessionSpec,
    curve: Vec<CurvePoint>,
    evaluations: Vec<Evaluation>,
}

/// A training run.
pub struct Session {
    spec: SessionSpec,
    trainer: Trainer<ReachEnv>,
    /// A copy of the environment for evaluations, so the trainer's episode is never disturbed.
    judge: ReachEnv,
    curve: Vec<CurvePoint>,
    evaluations: Vec<Evaluation>,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("spec", &self.spec)
            .field("trainer", &self.trainer)
            .finish_non_exhaustive()
    }
}

impl Session {
    /// A new run of a built-in robot. `device` must have autodiff enabled.
    ///
    /// # Errors
    /// A spec that does not resolve, an environment that cannot be built, spaces the learner
    /// refuses.
    pub fn new(spec: SessionSpec, device: &Device) -> Result<Self, SessionError> {
        Self::new_with(spec, None, device)
    }

    /// [`Session::new`] for a robot that is not built in (`package` must be the robot the
    /// spec names); `None` is [`Session::new`].
    ///
    /// # Errors
    /// As [`Session::new`].
    pub fn new_with(
        spec: SessionSpec,
        package: Option<robots::RobotPackage>,
        device: &Device,
    ) -> Result<Self, SessionError> {
        let config = spec.config()?;
        let build = || match &package {
            Some(p) => spec.env.build_with(p.clone()),
            None => spec.env.build(),
        };
        let (env, judge) = (build()?, build()?);
        let trainer = Trainer::new(env, config, spec.seed, device)?;
        Ok(Self {
            spec,
            trainer,
            judge,
            curve: Vec::new(),
            evaluations: Vec::new(),
        })
    }

    /// The run's spec.
    pub fn spec(&self) -> &SessionSpec {
        &self.spec
    }

    /// The resolved hyperparameters.
    pub fn config(&self) -> &AlgoConfig {
        self.trainer.config()
    }

    /// The trainer.
    pub fn trainer(&self) -> &Trainer<ReachEnv> {
        &self.trainer
    }

    /// The success-rate curve so far.
    pub fn curve(&self) -> &[CurvePoint] {
        &self.curve
    }

    /// The evaluations taken so far.
    pub fn evaluations(&self) -> &[Evaluation] {
        &self.evaluations
    }

    /// Whether the run has taken all its steps.
    pub fn finished(&self) -> bool {
        self.trainer.num_timesteps() >= self.trainer.config().total_timesteps
    }

    /// Where the run stands.
    pub fn progress(&self) -> Progress {
        let s = self.trainer.stats();
        let some = |v: f32| v.is_finite().then_some(v);
        Progress {
            timesteps: s.timesteps,
            total_timesteps: self.trainer.config().total_timesteps,
            episodes: s.episodes,
            success_rate: some(s.success_rate),
            ep_rew_mean: some(s.ep_rew_mean),
            ep_len_mean: some(s.ep_len_mean),
            n_updates: self.trainer.agent().n_updates(),
            finished: self.finished(),
        }
    }

    /// Trains at least `min_steps` environment steps (fewer if the run ends first), then on to
    /// the end of the current episode, so that the run can be checkpointed when this returns.
    /// Returns the steps taken.
    ///
    /// # Errors
    /// As [`Trainer::step`]; after a non-finite loss nothing was updated with it, and the last
    /// blob taken stays the last good state.
    pub fn run(&mut self, min_steps: u64) -> Result<u64, SessionError> {
        let total = self.trainer.config().total_timesteps;
        let start = self.trainer.num_timesteps();
        while self.trainer.num_timesteps() < total
            && (self.trainer.num_timesteps() - start < min_steps
                || !self.trainer.at_episode_start())
        {
            let outcome = self.trainer.step()?;
            if let Some(end) = outcome.episode
                && end.count.is_multiple_of(CURVE_EVERY)
            {
                let s = self.trainer.stats();
                self.curve.push(CurvePoint {
                    timesteps: s.timesteps,
                    episodes: s.episodes,
                    success_rate: s.success_rate,
                    ep_rew_mean: s.ep_rew_mean,
                    ep_len_mean: s.ep_len_mean,
                });
            }
        }
        Ok(self.trainer.num_timesteps() - start)
    }

    /// `policy.json` and the weights of the actor as it is now, with `evaluation` (figures as
    /// `train` writes them, or anything that describes how it was judged) and `git_commit` (of
    /// the code that trained it) as provenance.
    ///
    /// # Errors
    /// Serialisation failures.
    pub fn policy_files(
        &self,
        evaluation: serde_json::Value,
        git_commit: &str,
    ) -> Result<PolicyFiles, SessionError> {
        let config = self.trainer.config();
        let (actor, network) = self.trainer.agent().export_actor(&config.net_arch);
        let weights = actor.to_bytes()?;
        let meta = policy::PolicyMeta {
            format: policy::POLICY_FORMAT.into(),
            algo: self.spec.algo_name(),
            network,
            observation_layout: self.trainer.layout().clone(),
            weights: "actor.bpk".into(),
            weights_sha256: Some(policy::weights_sha256(&weights)),
            env: self.trainer.env().descriptor().to_json(),
            recipe: serde_json::json!({
                "preset": self.spec.preset,
                "seed": self.spec.seed,
                "timesteps": self.trainer.num_timesteps(),
                "hyperparameters": config,
                "overrides": self.spec.overrides,
                "reachlab_version": env!("CARGO_PKG_VERSION"),
                "command": self.spec.command(),
            }),
            git_commit: git_commit.to_owned(),
            evaluation,
        };
        let json = serde_json::to_string_pretty(&meta).map_err(|e| SessionError::Blob {
            reason: format!("policy.json: {e}"),
        })?;
        Ok(PolicyFiles { json, weights })
    }

    /// The paper's Tables 5–6 test on the policy as exported: `episodes` targets from seeds
    /// `first_seed, first_seed + 1, …`, greedy actions. Recorded in [`Session::evaluations`].
    /// `device` is the inference device (no autodiff).
    ///
    /// # Errors
    /// The exported policy failing to load, or the rollout failing.
    pub fn evaluate(
        &mut self,
        episodes: usize,
        first_seed: u64,
        device: &Device,
    ) -> Result<Evaluation, SessionError> {
        let files = self.policy_files(serde_json::Value::Null, "")?;
        let policy = policy::Policy::from_parts(&files.json, &files.weights, device)?;
        eval::check_fits(&policy, &self.judge)?;
        let (metrics, _) = eval::evaluate(&policy, &mut self.judge, episodes, first_seed)?;
        let evaluation = Evaluation {
            timesteps: self.trainer.num_timesteps(),
            first_seed,
            metrics,
        };
        self.evaluations.push(evaluation.clone());
        Ok(evaluation)
    }

    /// The whole run as one blob (at an episode boundary, which [`Session::run`] always
    /// returns at): [`SESSION_FORMAT`] metadata, then the trainer's checkpoint files.
    ///
    /// # Errors
    /// Mid-episode (a run that ended mid-episode has nothing left to resume), or serialisation
    /// failures.
    pub fn to_bytes(&self) -> Result<Vec<u8>, SessionError> {
        let checkpoint = self.trainer.checkpoint()?;
        let meta = Meta {
            format: SESSION_FORMAT.into(),
            spec: self.spec.clone(),
            curve: self.curve.clone(),
            evaluations: self.evaluations.clone(),
        };
        let meta = serde_json::to_vec(&meta).map_err(|e| SessionError::Blob {
            reason: format!("session.json: {e}"),
        })?;
        let mut files = vec![("session.json".to_owned(), meta)];
        files.extend(checkpoint.files);
        Ok(pack(&files))
    }

    /// A run from [`Session::to_bytes`], continuing exactly where it was taken.
    ///
    /// # Errors
    /// [`SessionError::Blob`] for bytes that are not a session; a checkpoint that does not fit
    /// names its file.
    pub fn from_bytes(bytes: &[u8], device: &Device) -> Result<Self, SessionError> {
        Self::from_bytes_with(bytes, None, device)
    }

    /// [`Session::from_bytes`] for a robot that is not built in.
    ///
    /// # Errors
    /// As [`Session::from_bytes`].
    pub fn from_bytes_with(
        bytes: &[u8],
        package: Option<robots::RobotPackage>,
        device: &Device,
    ) -> Result<Self, SessionError> {
        let mut files = unpack(bytes)?;
        if files.first().is_none_or(|(n, _)| n != "session.json") {
            return Err(blob("the first file is not session.json"));
        }
        let (_, meta) = files.remove(0);
        let meta: Meta =
            serde_json::from_slice(&meta).map_err(|e| blob(format!("session.json: {e}")))?;
        if meta.format != SESSION_FORMAT {
            return Err(blob(format!(
                "format `{}`, expected `{SESSION_FORMAT}`",
                meta.format
            )));
        }
        let mut session = Self::new_with(meta.spec, package, device)?;
        session.trainer.restore(&Checkpoint { files })?;
        session.curve = meta.curve;
        session.evaluations = meta.evaluations;
        Ok(session)
    }
}

fn blob(reason: impl Into<String>) -> SessionError {
    SessionError::Blob {
        reason: reason.into(),
    }
}

/// `MAGIC`, a `u32` count, then per file a `u32` name length, the name, a `u64` length and the
/// bytes (little-endian).
fn pack(files: &[(String, Vec<u8>)]) -> Vec<u8> {
    let size: usize = files.iter().map(|(n, b)| 12 + n.len() + b.len()).sum();
    let mut out = Vec::with_capacity(12 + size);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&(files.len() as u32).to_le_bytes());
    for (name, bytes) in files {
        out.extend_from_slice(&(name.len() as u32).to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
        out.extend_from_slice(bytes);
    }
    out
}

fn unpack(bytes: &[u8]) -> Result<Vec<(String, Vec<u8>)>, SessionError> {
    if bytes.len() > MAX_SESSION_BYTES {
        return Err(blob(format!(
            "{} bytes, more than the {MAX_SESSION_BYTES} allowed",
            bytes.len()
        )));
    }
    let mut rest = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or_else(|| blob("it does not start with the session header"))?;
    let mut take = |n: usize, what: &str| -> Result<&[u8], SessionError> {
        if rest.len() < n {
            return Err(blob(format!("truncated in {what}")));
        }
        let (head, tail) = rest.split_at(n);
        rest = tail;
        Ok(head)
    };
    let u32_at = |b: &[u8]| b.try_into().map(u32::from_le_bytes).unwrap_or(0) as usize;
    let count = u32_at(take(4, "the file count")?);
    if count > MAX_FILES {
        return Err(blob(format!("{count} files, more than {MAX_FILES}")));
    }
    let mut files = Vec::with_capacity(count);
    for _ in 0..count {
        let len = u32_at(take(4, "a name's length")?);
        let name = std::str::from_utf8(take(len, "a name")?)
            .map_err(|_| blob("a file name is not UTF-8"))?
            .to_owned();
        let size = take(8, "a file's length")?
            .try_into()
            .map(u64::from_le_bytes)
            .unwrap_or(u64::MAX);
        let size = usize::try_from(size).unwrap_or(usize::MAX);
        let data = take(size, &format!("file `{name}`"))?.to_vec();
        files.push((name, data));
    }
    if !rest.is_empty() {
        return Err(blob(format!("{} bytes after the last file", rest.len())));
    }
    Ok(files)
}

#[cfg(test)]
mod tests;
