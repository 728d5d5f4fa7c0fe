//! A training run and its directory:
//!
//! ```text
//! runs/<robot>__<env>__<algo>__<seed>/
//!   run.toml          the settings and the fully resolved hyperparameters
//!   progress.csv      a row every 10 episodes (SB3's progress.csv columns)
//!   checkpoint-<N>/   the latest checkpoint (written to a temporary name, then renamed)
//!   latest            the name of the latest checkpoint (replaced atomically)
//!   model/            the trained actor: policy.json + actor.bpk
//!   summary.json      wall time, throughput, time to the success threshold
//! ```

use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use burn::tensor::Device;
use env::ReachEnv;
use indicatif::{ProgressBar, ProgressStyle};
use rl::{AlgoConfig, Checkpoint, Losses, RlError, RolloutStats, Trainer};
use serde::{Deserialize, Serialize};

use crate::metrics;
use crate::settings::RunSettings;

/// Episodes between log rows (SB3's `log_interval`).
pub const LOG_INTERVAL: u64 = 10;

/// What `run.toml` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    /// The settings as given.
    pub settings: RunSettings,
    /// The hyperparameters they resolve to.
    pub resolved: AlgoConfig,
    /// reachlab's version.
    pub version: String,
    /// Git commit of the code (as `git rev-parse HEAD` said, `unknown` outside a checkout).
    pub git_commit: String,
}

/// Options of a training run that do not change what is learned.
#[derive(Debug, Clone)]
pub struct TrainOptions {
    /// Continue from the latest checkpoint.
    pub resume: bool,
    /// Resume even though the settings changed, or overwrite an existing run.
    pub force: bool,
    /// Steps between checkpoints (taken at the next episode boundary).
    pub checkpoint_every: u64,
    /// No progress bar.
    pub quiet: bool,
    /// A robot that is not built in (kept in the run's `robot/` folder; a resumed run reads it
    /// from there when this is `None`).
    pub robot: Option<crate::custom::CustomRobot>,
}

/// The outcome of a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunSummary {
    /// Environment steps.
    pub timesteps: u64,
    /// Episodes.
    pub episodes: u64,
    /// Wall time of this invocation (s).
    pub wall_time_s: f64,
    /// Steps per second of this invocation.
    pub steps_per_second: f64,
    /// The success threshold of the environment.
    pub threshold: f64,
    /// Steps when the 100-episode success rate first reached the threshold.
    pub timesteps_to_threshold: Option<u64>,
    /// Wall time from the start of this invocation to that moment (s).
    pub wall_time_to_threshold_s: Option<f64>,
    /// Final rollout statistics.
    pub final_success_rate: f32,
    /// Final mean return.
    pub final_ep_rew_mean: f32,
    /// Final mean length.
    pub final_ep_len_mean: f32,
}

/// The git commit of the working tree, or `unknown`.
pub fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".into())
}

/// The most bytes a file of a checkpoint may have (the replay buffer is the big one: a million
/// transitions of the widest environment take about 300 MB).
pub const MAX_CHECKPOINT_FILE_BYTES: u64 = 4 << 30;

/// The most files a checkpoint directory may hold (a SAC checkpoint has 9).
pub const MAX_CHECKPOINT_FILES: usize = 32;

/// The most bytes of the small text files of a run: `run.toml`, `latest`.
pub const MAX_RUN_FILE_BYTES: u64 = 1 << 20;

/// Why a file of a run could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum RunFileError {
    /// The file is larger than its cap; nothing of it was read.
    #[error("{}: {bytes} bytes, more than the {max} this file may have", .path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Its size.
        bytes: u64,
        /// The cap.
        max: u64,
    },
    /// A checkpoint directory holds more files than a checkpoint has.
    #[error("{}: more than {max} files, not a checkpoint", .path.display())]
    TooManyFiles {
        /// The directory.
        path: PathBuf,
        /// The cap.
        max: usize,
    },
    /// `latest` does not name a checkpoint of this run.
    #[error("{}: `{found}` is not the name of a checkpoint (checkpoint-<8 digits>)", .path.display())]
    BadLatest {
        /// The `latest` file.
        path: PathBuf,
        /// What it holds (at most 80 characters of it).
        found: String,
    },
}

/// Reads `path` whole, refusing a file over `max` bytes before reading it.
///
/// # Errors
/// [`RunFileError::TooLarge`], or the I/O error, with the path.
pub fn read_capped(path: &Path, max: u64) -> Result<Vec<u8>> {
    let mut f = fs::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let bytes = f
        .metadata()
        .with_context(|| format!("reading {}", path.display()))?
        .len();
    if bytes > max {
        return Err(RunFileError::TooLarge {
            path: path.to_owned(),
            bytes,
            max,
        }
        .into());
    }
    let mut out = Vec::with_capacity(usize::try_from(bytes).unwrap_or(0));
    // `take`: a file that grows while it is read still stops at the cap.
    std::io::Read::read_to_end(&mut std::io::Read::take(&mut f, max + 1), &mut out)
        .with_context(|| format!("reading {}", path.display()))?;
    if out.len() as u64 > max {
        return Err(RunFileError::TooLarge {
            path: path.to_owned(),
            bytes: out.len() as u64,
            max,
        }
        .into());
    }
    Ok(out)
}

/// [`read_capped`] for a text file.
///
/// # Errors
/// As [`read_capped`], and bytes that are not UTF-8.
pub fn read_text_capped(path: &Path, max: u64) -> Result<String> {
    String::from_utf8(read_capped(path, max)?)
        .with_context(|| format!("{}: not UTF-8 text", path.display()))
}

/// Creates `path`, writes `bytes` and syncs them to the disk; every error names the file.
fn write_synced(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut f = fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    f.write_all(bytes)
        .with_context(|| format!("writing {} bytes to {}", bytes.len(), path.display()))?;
    f.sync_all()
        .with_context(|| format!("syncing {}", path.display()))
}

/// Writes `bytes` to `path` atomically (a temporary file, then a rename): the file is either
/// the old one or the new one, never a part of either. A failed write (a full disk, a read-only
/// directory) removes the temporary and leaves the old file as it was.
///
/// # Errors
/// I/O failures, naming `path` and the step that failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    // A name of this process's own, so that two processes writing the same file (array tasks
    // refreshing an aggregate) never share the temporary.
    let tmp = temporary(path);
    let written = write_synced(&tmp, bytes).and_then(|()| {
        fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    });
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written.with_context(|| format!("cannot write {}", path.display()))
}

/// The temporary name [`write_atomic`] writes `path` under first.
fn temporary(path: &Path) -> PathBuf {
    path.with_extension(format!("tmp-{}", std::process::id()))
}

/// Whether `name` is what [`write_checkpoint`] names a checkpoint (`checkpoint-` and 8 digits).
fn is_checkpoint_name(name: &str) -> bool {
    name.strip_prefix("checkpoint-")
        .is_some_and(|d| d.len() == 8 && d.bytes().all(|b| b.is_ascii_digit()))
}

fn write_checkpoint(dir: &Path, checkpoint: &Checkpoint, steps: u64) -> Result<()> {
    let name = format!("checkpoint-{steps:08}");
    let tmp = dir.join(format!("{name}.tmp"));
    let written = write_checkpoint_dir(dir, &tmp, &name, checkpoint);
    if written.is_err() {
        // A half-written checkpoint is never left behind; `latest` still names the last good
        // one.
        let _ = fs::remove_dir_all(&tmp);
    }
    written.with_context(|| {
        format!(
            "cannot write the checkpoint at step {steps} in {}; the last good checkpoint is kept",
            dir.display()
        )
    })
}

fn write_checkpoint_dir(dir: &Path, tmp: &Path, name: &str, checkpoint: &Checkpoint) -> Result<()> {
    if tmp.exists() {
        fs::remove_dir_all(tmp).with_context(|| format!("removing {}", tmp.display()))?;
    }
    fs::create_dir_all(tmp).with_context(|| format!("creating {}", tmp.display()))?;
    for (file, bytes) in &checkpoint.files {
        write_synced(&tmp.join(file), bytes)?;
    }
    let final_dir = dir.join(name);
    if final_dir.exists() {
        fs::remove_dir_all(&final_dir)
            .with_context(|| format!("removing {}", final_dir.display()))?;
    }
    fs::rename(tmp, &final_dir)
        .with_context(|| format!("renaming {} to {}", tmp.display(), final_dir.display()))?;
    let latest = dir.join("latest");
    let previous = fs::read_to_string(&latest).ok();
    write_atomic(&latest, name.as_bytes())?;
    // Only after `latest` points at the new one is the old one removed.
    if let Some(previous) = previous.map(|p| p.trim().to_owned())
        && previous != name
        && is_checkpoint_name(&previous)
    {
        let old = dir.join(previous);
        if old.exists() {
            fs::remove_dir_all(&old).with_context(|| format!("removing {}", old.display()))?;
        }
    }
    Ok(())
}

/// Keeps the header and the rows of `log` up to `timesteps` (the first column); a missing log
/// becomes a header only.
fn truncate_log(log: &Path, timesteps: u64) -> Result<()> {
    // Only a missing log is an empty one: an unreadable one is an error, not a log to drop.
    let text = match fs::read(log) {
        Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(e).with_context(|| format!("reading {}", log.display())),
    };
    let mut out = format!("{}\n", csv_header());
    for line in text.lines().skip(1) {
        let steps = line.split(',').next().and_then(|c| c.parse::<u64>().ok());
        match steps {
            Some(t) if t <= timesteps => {
                out.push_str(line);
                out.push('\n');
            }
            // A row past the checkpoint, or a torn last line of a killed run.
            _ => break,
        }
    }
    if out != text {
        write_atomic(log, out.as_bytes())?;
    }
    Ok(())
}

/// The latest checkpoint of the run in `dir`: its directory and its files.
fn read_checkpoint(dir: &Path) -> Result<(PathBuf, Checkpoint)> {
    let latest = dir.join("latest");
    let name = read_text_capped(&latest, MAX_RUN_FILE_BYTES)?;
    let name = name.trim();
    if !is_checkpoint_name(name) {
        return Err(RunFileError::BadLatest {
            path: latest,
            found: name.chars().take(80).collect(),
        }
        .into());
    }
    let cdir = dir.join(name);
    let mut files = Vec::new();
    for entry in fs::read_dir(&cdir).with_context(|| format!("reading {}", cdir.display()))? {
        let entry = entry.with_context(|| format!("reading {}", cdir.display()))?;
        if files.len() == MAX_CHECKPOINT_FILES {
            return Err(RunFileError::TooManyFiles {
                path: cdir,
                max: MAX_CHECKPOINT_FILES,
            }
            .into());
        }
        let name = entry.file_name().to_string_lossy().into_owned();
        files.push((name, read_capped(&entry.path(), MAX_CHECKPOINT_FILE_BYTES)?));
    }
    Ok((cdir, Checkpoint { files }))
}

/// Continues `trainer` from the latest checkpoint in `dir`; an error names the checkpoint file
/// and what is wrong with it.
fn restore(trainer: &mut Trainer<ReachEnv>, dir: &Path) -> Result<()> {
    let (cdir, checkpoint) = read_checkpoint(dir)?;
    trainer.restore(&checkpoint).map_err(|e| match e {
        RlError::CheckpointFile { file, reason } => {
            anyhow::anyhow!("{}: {reason}", cdir.join(file).display())
        }
        e => anyhow::Error::new(e).context(format!("restoring {}", cdir.display())),
    })
}

/// Writes the trained actor as a policy folder (`policy.json` + `actor.bpk`).
///
/// # Errors
/// I/O or serialisation failures.
pub fn write_model(
    dir: &Path,
    trainer: &Trainer<ReachEnv>,
    record: &RunRecord,
    evaluation: serde_json::Value,
) -> Result<()> {
    fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let (actor, network) = trainer.agent().export_actor(&record.resolved.net_arch);
    let weights = actor.to_bytes()?;
    write_atomic(&dir.join("actor.bpk"), &weights)?;
    let meta = policy::PolicyMeta {
        format: policy::POLICY_FORMAT.into(),
        algo: record.settings.algo_name(),
        network,
        observation_layout: trainer.layout().clone(),
        weights: "actor.bpk".into(),
        weights_sha256: Some(policy::weights_sha256(&weights)),
        // The environment as it runs (E3 forces swept checks whatever the settings asked).
        env: trainer.env().descriptor().to_json(),
        recipe: serde_json::json!({
            "preset": record.settings.preset,
            "seed": record.settings.seed,
            "timesteps": trainer.num_timesteps(),
            "hyperparameters": record.resolved,
            "reachlab_version": record.version,
            "command": record.settings.command_with_urdf(crate::custom::command_path(dir)?.as_deref()),
        }),
        git_commit: record.git_commit.clone(),
        evaluation,
    };
    write_atomic(
        &dir.join("policy.json"),
        serde_json::to_string_pretty(&meta)?.as_bytes(),
    )
}

fn csv_header() -> &'static str {
    "time/total_timesteps,time/episodes,time/time_elapsed,time/fps,rollout/success_rate,rollout/ep_rew_mean,rollout/ep_len_mean,train/n_updates,train/critic_loss,train/actor_loss,train/ent_coef,train/learning_rate"
}

fn csv_row(
    s: &RolloutStats,
    elapsed: f64,
    fps: f64,
    n_updates: u64,
    losses: &Option<Losses>,
    lr: f64,
) -> String {
    let opt = |v: Option<f32>| v.map(|x| x.to_string()).unwrap_or_default();
    format!(
        "{},{},{:.3},{:.1},{},{},{},{},{},{},{},{}",
        s.timesteps,
        s.episodes,
        elapsed,
        fps,
        s.success_rate,
        s.ep_rew_mean,
        s.ep_len_mean,
        n_updates,
        opt(losses.map(|l| l.critic)),
        opt(losses.and_then(|l| l.actor)),
        opt(losses.and_then(|l| l.ent_coef)),
        lr
    )
}

/// Trains.
///
/// # Errors
/// Bad settings, a run directory in the way, a changed configuration on resume, I/O failures,
/// a non-finite loss (the last good checkpoint stays).
pub fn train(settings: &RunSettings, dir: &Path, options: &TrainOptions) -> Result<RunSummary> {
    let algo_config = settings.algo_config()?;
    let reach_config = settings.reach_config()?;
    let custom = match &options.robot {
        Some(robot) => Some(robot.clone()),
        None => crate::custom::from_dir(dir)?,
    };
    let env = match &custom {
        Some(robot) => ReachEnv::new(robot.package.clone(), reach_config)?,
        None => ReachEnv::builtin(&settings.robot, reach_config)?,
    };
    debug_assert_eq!(env.descriptor().robot, settings.descriptor()?.robot);
    let record = RunRecord {
        settings: settings.clone(),
        resolved: algo_config.clone(),
        version: env!("CARGO_PKG_VERSION").into(),
        git_commit: git_commit(),
    };
    let device = Device::flex().autodiff();
    let mut trainer = Trainer::new(env, algo_config.clone(), settings.seed, &device)?;

    let record_path = dir.join("run.toml");
    if options.resume {
        let previous = read_record(&record_path)?;
        // Everything must match but the step budget (resuming to train longer is fine).
        let mut same = previous.settings.clone();
        same.overrides.clone_from(&record.settings.overrides);
        let settings_equal = same == record.settings
            && previous
                .settings
                .overrides
                .iter()
                .filter(|(k, _)| *k != "total_timesteps")
                .eq(record
                    .settings
                    .overrides
                    .iter()
                    .filter(|(k, _)| *k != "total_timesteps"));
        let same = settings_equal && previous.resolved.same_learning(&record.resolved);
        if !same && !options.force {
            bail!(
                "the settings differ from the run's ({}): resuming would mix two experiments; pass --force to resume anyway",
                record_path.display()
            );
        }
        if dir.join("latest").is_file() {
            restore(&mut trainer, dir)?;
        }
        // Else the run was stopped before its first checkpoint: it continues from step 0 (the
        // trainer is deterministic by seed, so this is the same run).
        // Log rows written after the checkpoint (a run killed between two) are dropped: the
        // resumed run writes them again.
        truncate_log(&dir.join("progress.csv"), trainer.num_timesteps())?;
        // Record the new step budget.
        write_atomic(&record_path, toml::to_string_pretty(&record)?.as_bytes())?;
    } else {
        if record_path.exists() && !options.force {
            bail!(
                "{} already holds a run: pass --resume to continue it or --force to start over",
                dir.display()
            );
        }
        // Only ever clear a directory that holds a run.
        if options.force && record_path.exists() {
            fs::remove_dir_all(dir).with_context(|| format!("clearing {}", dir.display()))?;
        }
        fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        if let Some(robot) = &custom {
            robot.save(dir)?;
        }
        write_atomic(&record_path, toml::to_string_pretty(&record)?.as_bytes())?;
        write_atomic(
            &dir.join("progress.csv"),
            format!("{}\n", csv_header()).as_bytes(),
        )?;
    }
    let log_path = dir.join("progress.csv");
    let mut csv = fs::OpenOptions::new()
        .append(true)
        .open(&log_path)
        .with_context(|| format!("opening {}", log_path.display()))?;

    let total = algo_config.total_timesteps;
    let threshold = metrics::threshold(&settings.env);
    let pb = if options.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(total)
    };
    pb.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {per_sec}  ETA {eta}  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.set_position(trainer.num_timesteps());
    let start = Instant::now();
    let start_steps = trainer.num_timesteps();
    let mut last_losses = None;
    let mut next_checkpoint = trainer.num_timesteps() + options.checkpoint_every;
    let mut reached: Option<(u64, f64)> = None;

    while trainer.num_timesteps() < total {
        let outcome = match trainer.step() {
            Ok(o) => o,
            Err(RlError::NonFiniteLoss { loss, value }) => {
                pb.abandon();
                bail!(
                    "the {loss} loss became {value} at step {}: training stopped; the last good checkpoint in {} is kept",
                    trainer.num_timesteps(),
                    dir.display()
                );
            }
            Err(e) => return Err(e.into()),
        };
        if outcome.losses.is_some() {
            last_losses = outcome.losses;
        }
        if let Some(end) = outcome.episode {
            let stats = trainer.stats();
            if reached.is_none() && stats.success_rate as f64 >= threshold && stats.episodes >= 100
            {
                reached = Some((stats.timesteps, start.elapsed().as_secs_f64()));
            }
            if end.count % LOG_INTERVAL == 0 {
                let elapsed = start.elapsed().as_secs_f64();
                let fps = (stats.timesteps - start_steps) as f64 / elapsed.max(1e-9);
                writeln!(
                    csv,
                    "{}",
                    csv_row(
                        &stats,
                        elapsed,
                        fps,
                        trainer.agent().n_updates(),
                        &last_losses,
                        trainer.agent().learning_rate()
                    )
                )
                .with_context(|| format!("writing {}", log_path.display()))?;
                pb.set_message(format!(
                    "success {:.2}  reward {:.3}  length {:.1}",
                    stats.success_rate, stats.ep_rew_mean, stats.ep_len_mean
                ));
            }
        }
        if trainer.num_timesteps() >= next_checkpoint && trainer.at_episode_start() {
            write_checkpoint(dir, &trainer.checkpoint()?, trainer.num_timesteps())?;
            next_checkpoint = trainer.num_timesteps() + options.checkpoint_every;
        }
        if trainer.num_timesteps() % 100 == 0 {
            pb.set_position(trainer.num_timesteps());
        }
    }
    pb.finish();
    // A final checkpoint at an episode boundary (an unfinished last episode is dropped; its
    // transitions are in the buffer already), then the model.
    if !trainer.at_episode_start() {
        trainer.restart_episode()?;
    }
    write_checkpoint(dir, &trainer.checkpoint()?, trainer.num_timesteps())?;
    write_model(&dir.join("model"), &trainer, &record, serde_json::json!({}))?;

    let elapsed = start.elapsed().as_secs_f64();
    let stats = trainer.stats();
    let summary = RunSummary {
        timesteps: stats.timesteps,
        episodes: stats.episodes,
        wall_time_s: elapsed,
        steps_per_second: (stats.timesteps - start_steps) as f64 / elapsed.max(1e-9),
        threshold,
        timesteps_to_threshold: reached.map(|r| r.0),
        wall_time_to_threshold_s: reached.map(|r| r.1),
        final_success_rate: stats.success_rate,
        final_ep_rew_mean: stats.ep_rew_mean,
        final_ep_len_mean: stats.ep_len_mean,
    };
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    Ok(summary)
}

/// Reads and parses a run's `run.toml`; errors name the file.
///
/// # Errors
/// A missing, oversized or unreadable file, or one that is not a run record.
pub fn read_record(path: &Path) -> Result<RunRecord> {
    let text = read_text_capped(path, MAX_RUN_FILE_BYTES)?;
    toml::from_str(&text).with_context(|| format!("{}: not a valid run record", path.display()))
}

/// The run directory for `settings` under `root` (default `runs/`).
pub fn default_dir(root: &Path, settings: &RunSettings) -> PathBuf {
    root.join(settings.run_name())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("reachlab-run-unit-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// A real ENOSPC: the temporary `write_atomic` writes first is `/dev/full`. The error names
    /// the file and says the disk is full; the old file is untouched, the temporary is gone.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_full_disk_leaves_the_old_file_and_no_temporary() {
        let dir = scratch("full");
        let path = dir.join("run.toml");
        fs::write(&path, b"the good one").unwrap();
        let tmp = temporary(&path);
        std::os::unix::fs::symlink("/dev/full", &tmp).unwrap();
        let e = write_atomic(&path, &[7; 10_000]).unwrap_err();
        let text = format!("{e:#}");
        assert!(
            text.contains(&format!("cannot write {}", path.display())),
            "{text}"
        );
        assert!(text.contains("No space left on device"), "{text}");
        assert_eq!(fs::read(&path).unwrap(), b"the good one");
        assert!(
            fs::symlink_metadata(&tmp).is_err(),
            "the temporary was left"
        );
        let _ = fs::remove_dir_all(&dir);
    }

    /// A checkpoint whose writing fails after some of its files (here the second cannot be
    /// created) leaves `latest` and the checkpoint it names as they were, and no temporary.
    #[test]
    fn a_checkpoint_failing_midway_keeps_the_last_good_one() {
        let dir = scratch("midway");
        let good = Checkpoint {
            files: vec![
                ("a.bin".into(), vec![1; 100]),
                ("b.bin".into(), vec![2; 100]),
            ],
        };
        write_checkpoint(&dir, &good, 50).unwrap();
        let bad = Checkpoint {
            files: vec![
                ("a.bin".into(), vec![3; 100]),
                ("no-such-dir/b.bin".into(), vec![4; 100]),
            ],
        };
        let e = write_checkpoint(&dir, &bad, 100).unwrap_err();
        let text = format!("{e:#}");
        assert!(
            text.contains("cannot write the checkpoint at step 100")
                && text.contains("no-such-dir/b.bin"),
            "{text}"
        );
        assert_eq!(
            fs::read_to_string(dir.join("latest")).unwrap(),
            "checkpoint-00000050"
        );
        let (cdir, back) = read_checkpoint(&dir).unwrap();
        assert_eq!(cdir, dir.join("checkpoint-00000050"));
        let mut files = back.files;
        files.sort();
        assert_eq!(files, good.files);
        assert!(!dir.join("checkpoint-00000100.tmp").exists());
        assert!(!dir.join("checkpoint-00000100").exists());
        let _ = fs::remove_dir_all(&dir);
    }

    /// `latest` is read back to find the checkpoint to remove once a new one is written: one
    /// naming `../<dir>` removed that directory outside the run (`Path::starts_with` compares
    /// components, and `run/../x` starts with `run`). Only a checkpoint's name is removed now.
    #[test]
    fn a_latest_outside_the_run_never_has_its_target_removed() {
        let root = scratch("outside");
        let (run, precious) = (root.join("run"), root.join("precious"));
        fs::create_dir_all(&run).unwrap();
        fs::create_dir_all(&precious).unwrap();
        fs::write(precious.join("keep"), b"keep").unwrap();
        fs::write(run.join("latest"), "../precious").unwrap();
        let c = Checkpoint {
            files: vec![("a.bin".into(), vec![1; 10])],
        };
        write_checkpoint(&run, &c, 50).unwrap();
        assert_eq!(fs::read(precious.join("keep")).unwrap(), b"keep");
        assert_eq!(
            fs::read_to_string(run.join("latest")).unwrap(),
            "checkpoint-00000050"
        );
        let _ = fs::remove_dir_all(&root);
    }

    #[test]
    fn files_over_their_caps_and_a_foreign_latest_are_refused() {
        let dir = scratch("caps");
        let path = dir.join("f");
        fs::write(&path, [0u8; 11]).unwrap();
        assert_eq!(read_capped(&path, 11).unwrap().len(), 11);
        let e = read_capped(&path, 10).unwrap_err();
        assert_eq!(
            e.downcast_ref::<RunFileError>(),
            Some(&RunFileError::TooLarge {
                path: path.clone(),
                bytes: 11,
                max: 10
            })
        );
        for name in ["../../etc", "checkpoint-1", "checkpoint-0000010x", ""] {
            fs::write(dir.join("latest"), name).unwrap();
            let e = read_checkpoint(&dir).unwrap_err();
            assert!(
                matches!(
                    e.downcast_ref::<RunFileError>(),
                    Some(RunFileError::BadLatest { .. })
                ),
                "{name}: {e:#}"
            );
        }
        fs::write(dir.join("latest"), "checkpoint-00000001").unwrap();
        fs::create_dir_all(dir.join("checkpoint-00000001")).unwrap();
        for k in 0..=MAX_CHECKPOINT_FILES {
            fs::write(dir.join("checkpoint-00000001").join(k.to_string()), b"").unwrap();
        }
        let e = read_checkpoint(&dir).unwrap_err();
        assert!(
            matches!(
                e.downcast_ref::<RunFileError>(),
                Some(RunFileError::TooManyFiles { .. })
            ),
            "{e:#}"
        );
        let _ = fs::remove_dir_all(&dir);
    }

    /// A log with a byte that is not UTF-8 kept its rows (it was read as empty and replaced by
    /// its header, losing the whole log).
    #[test]
    fn a_log_with_a_garbled_byte_keeps_its_rows() {
        let dir = scratch("log");
        let log = dir.join("progress.csv");
        let row = |t: u64| format!("{t},1,0.1,10.0,0,-1,30,0,,,,0.001\n");
        let mut bytes = format!("{}\n{}{}", csv_header(), row(10), row(20)).into_bytes();
        bytes.extend_from_slice(b"30,3,0.3,\xff\n");
        fs::write(&log, &bytes).unwrap();
        truncate_log(&log, 25).unwrap();
        assert_eq!(
            fs::read_to_string(&log).unwrap(),
            format!("{}\n{}{}", csv_header(), row(10), row(20))
        );
        let _ = fs::remove_dir_all(&dir);
    }
}
