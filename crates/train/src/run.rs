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

/// Writes `bytes` to `path` atomically (a temporary file, then a rename).
///
/// # Errors
/// I/O failures.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    // A name of this process's own, so that two processes writing the same file (array tasks
    // refreshing an aggregate) never share the temporary.
    let tmp = path.with_extension(format!("tmp-{}", std::process::id()));
    {
        let mut f =
            fs::File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

fn write_checkpoint(dir: &Path, checkpoint: &Checkpoint, steps: u64) -> Result<()> {
    let name = format!("checkpoint-{steps:08}");
    let tmp = dir.join(format!("{name}.tmp"));
    if tmp.exists() {
        fs::remove_dir_all(&tmp)?;
    }
    fs::create_dir_all(&tmp)?;
    for (file, bytes) in &checkpoint.files {
        let mut f = fs::File::create(tmp.join(file))?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    let final_dir = dir.join(&name);
    if final_dir.exists() {
        fs::remove_dir_all(&final_dir)?;
    }
    fs::rename(&tmp, &final_dir)?;
    let previous = fs::read_to_string(dir.join("latest")).ok();
    write_atomic(&dir.join("latest"), name.as_bytes())?;
    // Only after `latest` points at the new one is the old one removed.
    if let Some(previous) = previous.map(|p| p.trim().to_owned())
        && previous != name
    {
        let old = dir.join(previous);
        if old.starts_with(dir) && old.exists() {
            fs::remove_dir_all(old)?;
        }
    }
    Ok(())
}

fn read_checkpoint(dir: &Path) -> Result<Checkpoint> {
    let name = fs::read_to_string(dir.join("latest"))
        .context("the run has no checkpoint to resume from")?;
    let cdir = dir.join(name.trim());
    let mut files = Vec::new();
    for entry in fs::read_dir(&cdir).with_context(|| format!("reading {}", cdir.display()))? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        files.push((name, fs::read(entry.path())?));
    }
    Ok(Checkpoint { files })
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
    fs::create_dir_all(dir)?;
    let (actor, network) = trainer.agent().export_actor(&record.resolved.net_arch);
    let weights = actor.to_bytes()?;
    write_atomic(&dir.join("actor.bpk"), &weights)?;
    let meta = policy::PolicyMeta {
        format: policy::POLICY_FORMAT.into(),
        algo: record.settings.algo_name(),
        network,
        observation_layout: trainer.layout().clone(),
        weights: "actor.bpk".into(),
        env: record.settings.descriptor()?.to_json(),
        recipe: serde_json::json!({
            "preset": record.settings.preset,
            "seed": record.settings.seed,
            "timesteps": trainer.num_timesteps(),
            "hyperparameters": record.resolved,
            "reachlab_version": record.version,
            "command": format!(
                "cargo run -p train --release -- --robot {} --env {} --algo {}{} --preset {} --seed {}",
                record.settings.robot, record.settings.env, record.settings.algo,
                if record.settings.her { " --her" } else { "" }, record.settings.preset, record.settings.seed
            ),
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
    let env = ReachEnv::builtin(&settings.robot, reach_config)?;
    debug_assert_eq!(env.descriptor(), settings.descriptor()?);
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
        let text = fs::read_to_string(&record_path)
            .with_context(|| format!("reading {}", record_path.display()))?;
        let previous: RunRecord = toml::from_str(&text).context("parsing run.toml")?;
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
        trainer.restore(&read_checkpoint(dir)?)?;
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
        fs::create_dir_all(dir)?;
        write_atomic(&record_path, toml::to_string_pretty(&record)?.as_bytes())?;
        write_atomic(
            &dir.join("progress.csv"),
            format!("{}\n", csv_header()).as_bytes(),
        )?;
    }
    let mut csv = fs::OpenOptions::new()
        .append(true)
        .open(dir.join("progress.csv"))?;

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
                        algo_config.learning_rate
                    )
                )?;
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

/// The run directory for `settings` under `root` (default `runs/`).
pub fn default_dir(root: &Path, settings: &RunSettings) -> PathBuf {
    root.join(settings.run_name())
}
