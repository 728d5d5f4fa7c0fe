//! Checkpoints: everything a run needs to continue exactly where it stopped — networks, optimiser
//! states, the replay buffer, the generator and the counters — as named byte blobs that a caller
//! writes wherever it likes (the `train` binary writes them atomically into a run directory).
//!
//! Checkpoints are taken at episode boundaries: every episode resets the environment with its
//! own seed ([`crate::trainer::episode_seed`]), so the environment's state needs no saving.

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;
use gym::GoalEnv;
use serde::{Deserialize, Serialize};

use crate::buffer::ReplayBuffer;
use crate::config::AlgoConfig;
use crate::{Agent, RlError, Trainer};

/// Format tag of the checkpoint metadata.
pub const CHECKPOINT_FORMAT: &str = "reachlab-checkpoint/1";

/// A checkpoint: named blobs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Checkpoint {
    /// `(file name, bytes)` pairs.
    pub files: Vec<(String, Vec<u8>)>,
}

impl Checkpoint {
    /// The blob called `name`.
    ///
    /// # Errors
    /// [`RlError::CheckpointFile`] when it is missing.
    pub fn get(&self, name: &str) -> Result<&[u8], RlError> {
        self.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| b.as_slice())
            .ok_or_else(|| file_err(name, "is missing"))
    }
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Meta {
    format: String,
    config: AlgoConfig,
    seed: u64,
    num_timesteps: u64,
    episodes: u64,
    n_updates: u64,
    history: Vec<(bool, f32, u32)>,
    rng: rand::rngs::Xoshiro256PlusPlus,
}

fn err(reason: impl ToString) -> RlError {
    RlError::Checkpoint {
        reason: reason.to_string(),
    }
}

fn file_err(file: &str, reason: impl ToString) -> RlError {
    RlError::CheckpointFile {
        file: file.to_owned(),
        reason: reason.to_string(),
    }
}

/// What is wrong with a JSON file, in words: cut short, not JSON, or JSON of another shape.
fn json_problem(e: &serde_json::Error) -> String {
    use serde_json::error::Category;
    match e.classify() {
        Category::Eof => format!("truncated ({e})"),
        Category::Syntax => format!("not valid JSON ({e})"),
        Category::Data => format!("not a trainer state ({e})"),
        Category::Io => e.to_string(),
    }
}

fn module_bytes<M: Module>(m: &M) -> Result<Vec<u8>, RlError> {
    Ok(m.clone().into_record().into_bytes().map_err(err)?.to_vec())
}

/// Loads the module record stored as `file` into `m` (errors name the file).
fn load_module<M: Module>(m: M, checkpoint: &Checkpoint, file: &str) -> Result<M, RlError> {
    let bytes = checkpoint.get(file)?;
    let record = ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| file_err(file, format!("not valid network weights ({e})")))?;
    m.try_load_record(record)
        .map_err(|e| file_err(file, format!("does not fit the network ({e})")))
}

fn optimizer_bytes(o: &ModuleOptimizer) -> Result<Vec<u8>, RlError> {
    Ok(o.into_bytes().map_err(err)?.to_vec())
}

/// Loads the optimiser state stored as `file` into `o` (errors name the file).
fn load_optimizer(
    o: ModuleOptimizer,
    checkpoint: &Checkpoint,
    file: &str,
) -> Result<ModuleOptimizer, RlError> {
    let bytes = checkpoint.get(file)?;
    o.from_bytes(Bytes::from_bytes_vec(bytes.to_vec()))
        .map_err(|e| file_err(file, format!("not a valid optimiser state ({e})")))
}

impl<E: GoalEnv> Trainer<E> {
    /// A checkpoint of the run. Take it when [`Trainer::at_episode_start`] holds.
    ///
    /// # Errors
    /// [`RlError::Checkpoint`] mid-episode or when serialisation fails.
    pub fn checkpoint(&self) -> Result<Checkpoint, RlError> {
        if !self.at_episode_start() {
            return Err(err("checkpoints are taken at episode boundaries"));
        }
        let meta = Meta {
            format: CHECKPOINT_FORMAT.into(),
            config: self.config.clone(),
            seed: self.seed,
            num_timesteps: self.num_timesteps,
            episodes: self.episodes,
            n_updates: self.agent.n_updates(),
            history: self.history.iter().copied().collect(),
            rng: self.rng.clone(),
        };
        let mut files = vec![
            (
                "trainer.json".to_owned(),
                serde_json::to_vec_pretty(&meta).map_err(err)?,
            ),
            ("buffer.bin".to_owned(), self.buffer.to_bytes()?),
        ];
        match &self.agent {
            Agent::Td3(a) => {
                files.push(("actor.bpk".into(), module_bytes(&a.actor)?));
                files.push(("actor_target.bpk".into(), module_bytes(&a.actor_target)?));
                files.push(("critics.bpk".into(), module_bytes(&a.critics)?));
                files.push((
                    "critics_target.bpk".into(),
                    module_bytes(&a.critics_target)?,
                ));
                files.push((
                    "actor_optimizer.bin".into(),
                    optimizer_bytes(&a.actor_optimizer)?,
                ));
                files.push((
                    "critic_optimizer.bin".into(),
                    optimizer_bytes(&a.critic_optimizer)?,
                ));
            }
            Agent::Sac(a) => {
                files.push(("actor.bpk".into(), module_bytes(&a.actor)?));
                files.push(("critics.bpk".into(), module_bytes(&a.critics)?));
                files.push((
                    "critics_target.bpk".into(),
                    module_bytes(&a.critics_target)?,
                ));
                files.push(("log_ent_coef.bpk".into(), module_bytes(&a.log_ent_coef)?));
                files.push((
                    "actor_optimizer.bin".into(),
                    optimizer_bytes(&a.actor_optimizer)?,
                ));
                files.push((
                    "critic_optimizer.bin".into(),
                    optimizer_bytes(&a.critic_optimizer)?,
                ));
                files.push((
                    "ent_optimizer.bin".into(),
                    optimizer_bytes(&a.ent_optimizer)?,
                ));
            }
        }
        Ok(Checkpoint { files })
    }

    /// Continues from a checkpoint of a run with the same configuration and seed.
    ///
    /// # Errors
    /// [`RlError::Checkpoint`] when it is of another run or does not fit.
    pub fn restore(&mut self, checkpoint: &Checkpoint) -> Result<(), RlError> {
        let meta: Meta = serde_json::from_slice(checkpoint.get("trainer.json")?)
            .map_err(|e| file_err("trainer.json", json_problem(&e)))?;
        if meta.format != CHECKPOINT_FORMAT {
            return Err(file_err(
                "trainer.json",
                format!("format `{}` is not `{CHECKPOINT_FORMAT}`", meta.format),
            ));
        }
        if !meta.config.same_learning(&self.config) || meta.seed != self.seed {
            return Err(err(
                "the checkpoint belongs to a run with another configuration or seed",
            ));
        }
        let buffer =
            ReplayBuffer::from_bytes(checkpoint.get("buffer.bin")?).map_err(|e| match e {
                RlError::Checkpoint { reason } => file_err("buffer.bin", reason),
                e => e,
            })?;
        if !buffer.same_shape(&self.buffer) {
            return Err(file_err(
                "buffer.bin",
                "holds a buffer of another capacity, transition size or HER setting than the run's",
            ));
        }
        match &mut self.agent {
            Agent::Td3(a) => {
                let nets = (
                    load_module(a.actor.clone(), checkpoint, "actor.bpk")?,
                    load_module(a.actor_target.clone(), checkpoint, "actor_target.bpk")?,
                    load_module(a.critics.clone(), checkpoint, "critics.bpk")?,
                    load_module(a.critics_target.clone(), checkpoint, "critics_target.bpk")?,
                );
                let optimizers = (
                    load_optimizer(a.actor_optimizer.clone(), checkpoint, "actor_optimizer.bin")?,
                    load_optimizer(
                        a.critic_optimizer.clone(),
                        checkpoint,
                        "critic_optimizer.bin",
                    )?,
                );
                a.restore(nets, optimizers, meta.n_updates);
            }
            Agent::Sac(a) => {
                let nets = (
                    load_module(a.actor.clone(), checkpoint, "actor.bpk")?,
                    load_module(a.critics.clone(), checkpoint, "critics.bpk")?,
                    load_module(a.critics_target.clone(), checkpoint, "critics_target.bpk")?,
                    load_module(a.log_ent_coef.clone(), checkpoint, "log_ent_coef.bpk")?,
                );
                let optimizers = (
                    load_optimizer(a.actor_optimizer.clone(), checkpoint, "actor_optimizer.bin")?,
                    load_optimizer(
                        a.critic_optimizer.clone(),
                        checkpoint,
                        "critic_optimizer.bin",
                    )?,
                    load_optimizer(a.ent_optimizer.clone(), checkpoint, "ent_optimizer.bin")?,
                );
                a.restore(nets, optimizers, meta.n_updates);
            }
        }
        self.buffer = buffer;
        self.rng = meta.rng;
        self.num_timesteps = meta.num_timesteps;
        self.episodes = meta.episodes;
        self.history = meta.history.into_iter().collect();
        self.restart_episode()
    }
}

impl ReplayBuffer {
    /// The buffer as bytes: a JSON header (sizes, positions, HER bookkeeping) and the arrays in
    /// little-endian binary.
    ///
    /// # Errors
    /// Only if serialisation fails (a defect).
    pub fn to_bytes(&self) -> Result<Vec<u8>, RlError> {
        bincode_like::encode(self)
    }

    /// The inverse of [`ReplayBuffer::to_bytes`].
    ///
    /// # Errors
    /// [`RlError::Checkpoint`] for bytes that are not a buffer.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, RlError> {
        bincode_like::decode(bytes)
    }
}

/// A compact, dependency-free encoding for the buffer: serde_json for the small fields, raw
/// little-endian arrays for the large ones.
mod bincode_like {
    use super::{RlError, err};
    use crate::buffer::ReplayBuffer;

    pub fn encode(buffer: &ReplayBuffer) -> Result<Vec<u8>, RlError> {
        let (header, arrays) = buffer.split_for_encoding();
        let header = serde_json::to_vec(&header).map_err(err)?;
        let mut out = Vec::with_capacity(
            header.len() + arrays.iter().map(|a| a.len() * 4 + 8).sum::<usize>() + 8,
        );
        out.extend_from_slice(&(header.len() as u64).to_le_bytes());
        out.extend_from_slice(&header);
        for a in arrays {
            out.extend_from_slice(&(a.len() as u64).to_le_bytes());
            for v in a {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Ok(out)
    }

    /// The next `n` bytes. A length prefix past the end (a cut file, or a garbled prefix) is
    /// refused before anything of that length is allocated.
    fn take<'a>(bytes: &mut &'a [u8], n: usize) -> Result<&'a [u8], RlError> {
        if bytes.len() < n {
            return Err(err(format!(
                "truncated: {n} bytes expected, {} left (a cut file or a garbled length)",
                bytes.len()
            )));
        }
        let (head, rest) = bytes.split_at(n);
        *bytes = rest;
        Ok(head)
    }

    fn take_u64(bytes: &mut &[u8]) -> Result<usize, RlError> {
        let mut b = [0u8; 8];
        b.copy_from_slice(take(bytes, 8)?);
        usize::try_from(u64::from_le_bytes(b)).map_err(err)
    }

    pub fn decode(mut bytes: &[u8]) -> Result<ReplayBuffer, RlError> {
        let n = take_u64(&mut bytes)?;
        let header = serde_json::from_slice(take(&mut bytes, n)?)
            .map_err(|e| err(format!("not a valid buffer header ({e})")))?;
        let mut arrays = Vec::new();
        for _ in 0..4 {
            let len = take_u64(&mut bytes)?;
            let raw = take(
                &mut bytes,
                len.checked_mul(4)
                    .ok_or_else(|| err("an array length overflows"))?,
            )?;
            arrays.push(
                raw.chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect(),
            );
        }
        if !bytes.is_empty() {
            return Err(err(format!("{} bytes after the last array", bytes.len())));
        }
        ReplayBuffer::join_from_encoding(header, arrays)
    }
}
