//! `train sweep`: the runs of a manifest (`pretrained/zoo.toml`), trained and exported.
//!
//! - `train sweep M --jobs N` runs the entries that are not finished, N at a time, each in a
//!   child process of its own (one thread each: burn's flex backend runs single-threaded here);
//! - `train sweep M --index I` runs entry I and nothing else: the contract a scheduler drives
//!   (Slurm arrays, Kubernetes Indexed Jobs, Ray). A finished entry is a no-op; an interrupted
//!   one resumes from its last checkpoint, so a stop loses at most a checkpoint interval;
//! - `train sweep M --slurm` writes a Slurm job-array script whose task `i` runs `--index i`.
//!
//! Entry `i` trains `runs/zoo/<robot>__<env>__<folder>__<seed>/` and exports it: a shipped
//! entry to `pretrained/<robot>/<env>/<folder>/` (the whole policy folder), a `spread` entry
//! (a second seed of a row, for the seed-to-seed spread) to
//! `pretrained/<robot>/<env>/<folder>/seeds/<seed>.json` (its figures only). `<folder>` is the
//! algorithm's name (`td3`, `td3_her`) with `-<variant>` for a recipe of our own.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use crate::metrics;
use crate::run::{TrainOptions, write_atomic};
use crate::settings::{EnvOptions, RunSettings};

/// What an entry's result is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// Exported as a policy folder.
    #[default]
    Ship,
    /// Another seed of a shipped row: only its figures are kept.
    Spread,
    /// Trained to be measured beside the shipped policies (E3's DDPG against its TD3): its
    /// run directory's exported model is the result; nothing goes to `pretrained/`.
    Measure,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Defaults {
    preset: Option<String>,
    seed: Option<u64>,
    steps: Option<u64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEntry {
    robot: String,
    env: String,
    algo: String,
    #[serde(default)]
    her: bool,
    preset: Option<String>,
    seed: Option<u64>,
    steps: Option<u64>,
    /// A recipe of our own: the folder becomes `<algo>-<variant>`.
    variant: Option<String>,
    #[serde(default)]
    role: Role,
    /// Why the entry exists (printed in the tables).
    note: Option<String>,
    /// Continue another entry's finished run (its folder name, same robot, env and seed) to this
    /// entry's longer step budget, instead of training from scratch.
    from: Option<String>,
    #[serde(default)]
    env_options: Option<EnvOptions>,
    #[serde(default)]
    overrides: toml::Table,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawManifest {
    #[serde(default)]
    defaults: Defaults,
    run: Vec<RawEntry>,
}

/// One run of a manifest, resolved.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Position in the manifest.
    pub index: usize,
    /// The run's settings (step budget included).
    pub settings: RunSettings,
    /// Steps to train.
    pub steps: u64,
    /// The export folder's last component (`td3`, `td3_her`, `td3-tuned`).
    pub folder: String,
    /// Ship or spread.
    pub role: Role,
    /// The variant name, if a recipe of our own.
    pub variant: Option<String>,
    /// Why the entry exists.
    pub note: Option<String>,
    /// The run this one continues (its run name), if any.
    pub from: Option<String>,
}

impl Entry {
    /// `<robot>__<env>__<folder>__<seed>`.
    pub fn run_name(&self) -> String {
        format!(
            "{}__{}__{}__{}",
            self.settings.robot, self.settings.env, self.folder, self.settings.seed
        )
    }
    /// `pretrained/<robot>/<env>/<folder>` under `pretrained`.
    pub fn policy_dir(&self, pretrained: &Path) -> PathBuf {
        pretrained
            .join(&self.settings.robot)
            .join(&self.settings.env)
            .join(&self.folder)
    }
    /// Where a spread entry's figures go.
    pub fn spread_file(&self, pretrained: &Path) -> PathBuf {
        self.policy_dir(pretrained)
            .join("seeds")
            .join(format!("{}.json", self.settings.seed))
    }
}

/// A parsed, validated manifest.
#[derive(Debug, Clone)]
pub struct Manifest {
    /// Its entries, in order.
    pub entries: Vec<Entry>,
}

impl Manifest {
    /// Parses a manifest and checks every entry's settings.
    ///
    /// # Errors
    /// Unknown keys, bad values, an entry whose settings do not resolve, two entries with the
    /// same run.
    pub fn parse(text: &str) -> Result<Self> {
        let raw: RawManifest = toml::from_str(text).context("invalid sweep manifest")?;
        let mut entries = Vec::with_capacity(raw.run.len());
        for (index, e) in raw.run.into_iter().enumerate() {
            let mut settings = RunSettings::new(&e.robot, &e.env, &e.algo);
            settings.her = e.her;
            if let Some(p) = e.preset.or_else(|| raw.defaults.preset.clone()) {
                settings.preset = p;
            }
            settings.seed = e.seed.or(raw.defaults.seed).unwrap_or(0);
            if let Some(o) = e.env_options {
                settings.env_options = o;
            }
            settings.overrides = e.overrides;
            let steps = e.steps.or(raw.defaults.steps).unwrap_or(100_000);
            settings.overrides.insert(
                "total_timesteps".into(),
                toml::Value::Integer(i64::try_from(steps)?),
            );
            if robots::builtin_files(&settings.robot).is_none() {
                bail!(
                    "run {index}: unknown robot `{}` (known: {})",
                    settings.robot,
                    robots::BUILTIN.join(", ")
                );
            }
            settings
                .algo_config()
                .with_context(|| format!("run {index}"))?;
            settings
                .reach_config()
                .with_context(|| format!("run {index}"))?;
            if let Some(v) = &e.variant
                && (v.is_empty()
                    || !v
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_'))
            {
                bail!("run {index}: variant `{v}` must be letters, digits, - or _");
            }
            let folder = match &e.variant {
                Some(v) => format!("{}-{v}", settings.algo_name()),
                None => settings.algo_name(),
            };
            entries.push(Entry {
                index,
                settings,
                steps,
                folder,
                role: e.role,
                variant: e.variant,
                note: e.note,
                from: e.from,
            });
        }
        // `from` names an earlier entry of the same robot, env and seed with fewer steps and the
        // same learning settings.
        for i in 0..entries.len() {
            let Some(folder) = entries[i].from.clone() else {
                continue;
            };
            let me = &entries[i];
            let base = entries[..i].iter().find(|b| {
                b.folder == folder
                    && b.settings.robot == me.settings.robot
                    && b.settings.env == me.settings.env
                    && b.settings.seed == me.settings.seed
            });
            let Some(base) = base else {
                bail!(
                    "run {i}: from = `{folder}` names no earlier run of {} {} seed {}",
                    me.settings.robot,
                    me.settings.env,
                    me.settings.seed
                );
            };
            let strip = |s: &RunSettings| {
                let mut s = s.clone();
                s.overrides.remove("total_timesteps");
                s
            };
            if strip(&base.settings) != strip(&me.settings) || base.steps >= me.steps {
                bail!(
                    "run {i}: continuing run {} needs the same settings and more steps",
                    base.index
                );
            }
            let name = base.run_name();
            entries[i].from = Some(name);
        }
        for (i, a) in entries.iter().enumerate() {
            if let Some(b) = entries[..i].iter().find(|b| b.run_name() == a.run_name()) {
                bail!(
                    "runs {} and {} are the same run `{}`",
                    b.index,
                    a.index,
                    a.run_name()
                );
            }
        }
        Ok(Self { entries })
    }

    /// Reads and parses a manifest file.
    ///
    /// # Errors
    /// As [`Manifest::parse`], or an unreadable file.
    pub fn read(path: &Path) -> Result<Self> {
        let text =
            fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        Self::parse(&text).with_context(|| format!("in {}", path.display()))
    }
}

/// Where a sweep reads and writes.
#[derive(Debug, Clone)]
pub struct SweepDirs {
    /// Run directories (`runs/zoo`).
    pub runs: PathBuf,
    /// Policy folders (`pretrained`).
    pub pretrained: PathBuf,
}

/// Where an entry stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Not started.
    New,
    /// Started: resumes from its last checkpoint.
    Partial,
    /// Trained, not exported yet.
    Trained,
    /// Trained and exported: nothing to do.
    Done,
}

fn json_file(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_str(&fs::read_to_string(path).ok()?).ok()
}

/// Whether an exported policy folder holds this entry's run (same algorithm, preset, seed and
/// step budget).
fn exported_matches(entry: &Entry, dir: &Path) -> bool {
    let Some(meta) = json_file(&dir.join("policy.json")) else {
        return false;
    };
    let r = &meta["recipe"];
    meta["algo"] == entry.settings.algo_name()
        && r["preset"] == entry.settings.preset
        && r["seed"] == entry.settings.seed
        && r["timesteps"].as_u64().is_some_and(|t| t >= entry.steps)
}

/// Whether the run directory `dir` holds `entry`'s finished training and its exported model.
fn trained(entry: &Entry, dir: &Path) -> bool {
    json_file(&dir.join("summary.json"))
        .and_then(|s| s["timesteps"].as_u64())
        .is_some_and(|t| t >= entry.steps)
        && dir.join("model").join("policy.json").is_file()
}

/// The status of `entry`.
pub fn status(entry: &Entry, dirs: &SweepDirs) -> Status {
    let done = match entry.role {
        Role::Ship => exported_matches(entry, &entry.policy_dir(&dirs.pretrained)),
        Role::Spread => entry.spread_file(&dirs.pretrained).is_file(),
        Role::Measure => trained(entry, &dirs.runs.join(entry.run_name())),
    };
    if done {
        return Status::Done;
    }
    let dir = dirs.runs.join(entry.run_name());
    if trained(entry, &dir) {
        Status::Trained
    } else if dir.join("latest").is_file() || dir.join("run.toml").is_file() {
        Status::Partial
    } else {
        Status::New
    }
}

/// Who holds a run directory's `.sweep-lock`: host, pid, and the process's start time where
/// `/proc` gives one, so that a pid the system has since given to another process does not pass
/// for the trainer. (A lock of the first format holds only a pid.)
#[derive(Debug, Clone, PartialEq, Eq)]
struct Holder {
    host: String,
    pid: u32,
    start: Option<u64>,
}

/// Whether a lock's holder still runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Liveness {
    Alive,
    Dead,
    /// Another host's process, or no `/proc` to look in: it may be running.
    Unknown,
}

fn this_host() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())
        .map(|h| h.trim().to_owned())
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "localhost".into())
}

/// The start time of process `pid` (clock ticks after boot, `/proc/<pid>/stat`'s 22nd field).
fn process_start(pid: u32) -> Option<u64> {
    let stat = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces: count after it.
    let after = &stat[stat.rfind(')')? + 1..];
    after.split_whitespace().nth(19)?.parse().ok()
}

impl Holder {
    fn me() -> Self {
        let pid = std::process::id();
        Self {
            host: this_host(),
            pid,
            start: process_start(pid),
        }
    }

    fn text(&self) -> String {
        let start = self.start.map_or("-".into(), |s| s.to_string());
        format!("{} {} {start}\n", self.host, self.pid)
    }

    fn parse(text: &str) -> Option<Self> {
        let words: Vec<&str> = text.split_whitespace().collect();
        match words[..] {
            [pid] => Some(Self {
                host: this_host(),
                pid: pid.parse().ok()?,
                start: None,
            }),
            [host, pid, start] => Some(Self {
                host: host.to_owned(),
                pid: pid.parse().ok()?,
                start: start.parse().ok(),
            }),
            _ => None,
        }
    }

    fn liveness(&self) -> Liveness {
        if self.host != this_host() || !Path::new("/proc/self").exists() {
            return Liveness::Unknown;
        }
        match (process_start(self.pid), self.start) {
            (None, _) => Liveness::Dead,
            (Some(now), Some(then)) if now != then => Liveness::Dead,
            _ => Liveness::Alive,
        }
    }
}

/// A lock on a run directory, released on drop.
struct Lock(PathBuf);

/// Why a lock was not taken: the holder, as a message.
struct Held(String);

impl Lock {
    /// Takes the lock, or says who holds it. A lock whose holder has died (on this host) is
    /// taken over; one held on another host, or where there is no `/proc` to tell, is not.
    fn try_take(dir: &Path) -> Result<std::result::Result<Self, Held>> {
        fs::create_dir_all(dir)?;
        let path = dir.join(".sweep-lock");
        let me = Holder::me();
        // Written whole, then linked into place: the lock never exists without its holder
        // (a link fails where the name exists, on NFS too).
        let tmp = dir.join(format!(".sweep-lock.{}.tmp", me.pid));
        fs::write(&tmp, me.text())?;
        let taken = Self::link(&tmp, &path, dir);
        let _ = fs::remove_file(&tmp);
        taken
    }

    fn link(tmp: &Path, path: &Path, dir: &Path) -> Result<std::result::Result<Self, Held>> {
        for _ in 0..2 {
            match fs::hard_link(tmp, path) {
                Ok(()) => return Ok(Ok(Self(path.to_path_buf()))),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let text = fs::read_to_string(path).unwrap_or_default();
                    if let Some(h) = Holder::parse(&text) {
                        let why = match h.liveness() {
                            Liveness::Dead => None,
                            Liveness::Alive => Some(format!(
                                "{} is being trained by process {}",
                                dir.display(),
                                h.pid
                            )),
                            Liveness::Unknown => Some(format!(
                                "{} is locked by process {} on {} (remove {} if it no longer runs)",
                                dir.display(),
                                h.pid,
                                h.host,
                                path.display()
                            )),
                        };
                        if let Some(why) = why {
                            return Ok(Err(Held(why)));
                        }
                    }
                    // A lock left by a process that died (or an unreadable one): take it over.
                    fs::remove_file(path)?;
                }
                Err(e) => return Err(e.into()),
            }
        }
        bail!("cannot lock {}", dir.display())
    }

    /// Takes the lock, or fails naming its holder.
    fn take(dir: &Path) -> Result<Self> {
        match Self::try_take(dir)? {
            Ok(lock) => Ok(lock),
            Err(Held(why)) => bail!("{why}; not starting it twice"),
        }
    }

    /// Takes the lock, waiting (polling every `poll`) while another process holds it: two
    /// continuations of one base, on one machine or two nodes of a cluster, train it once.
    fn wait(dir: &Path, poll: std::time::Duration, quiet: bool) -> Result<Self> {
        let mut told = false;
        loop {
            match Self::try_take(dir)? {
                Ok(lock) => return Ok(lock),
                Err(Held(why)) => {
                    if !quiet && !told {
                        println!("{why}: waiting for it");
                        told = true;
                    }
                    std::thread::sleep(poll);
                }
            }
        }
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.0);
    }
}

/// Wall time of a run over all its invocations, from its log (each resumed invocation restarts
/// `time/time_elapsed` from zero).
pub fn total_wall_time(rows_csv: &str) -> f64 {
    let mut lines = rows_csv.lines();
    let Some(header) = lines.next() else {
        return 0.0;
    };
    let Some(col) = header
        .split(',')
        .position(|h| h.trim() == "time/time_elapsed")
    else {
        return 0.0;
    };
    let (mut total, mut last) = (0.0, 0.0);
    for line in lines {
        let Some(t) = line
            .split(',')
            .nth(col)
            .and_then(|c| c.trim().parse::<f64>().ok())
        else {
            continue;
        };
        if t < last {
            total += last;
        }
        last = t;
    }
    total + last
}

/// Runs entry `index` to the end: trains (or resumes) unless trained, then exports.
///
/// # Errors
/// An index beyond the manifest, a run in use by another process, training or export failures.
pub fn run_index(manifest: &Manifest, index: usize, dirs: &SweepDirs, quiet: bool) -> Result<()> {
    let entry = manifest.entries.get(index).with_context(|| {
        format!(
            "index {index}: the manifest has {} runs",
            manifest.entries.len()
        )
    })?;
    let dir = dirs.runs.join(entry.run_name());
    let status0 = status(entry, dirs);
    if status0 == Status::Done {
        println!("run {index} ({}) is done", entry.run_name());
        return Ok(());
    }
    let _lock = Lock::take(&dir)?;
    if let Some(from) = &entry.from
        && !dir.join("run.toml").is_file()
    {
        let base_dir = dirs.runs.join(from);
        if !base_dir.join("summary.json").is_file() {
            // The run to continue was exported elsewhere (or is unfinished here): train it in
            // its own directory first (the trainer is deterministic by seed).
            let base = manifest
                .entries
                .iter()
                .find(|b| &b.run_name() == from)
                .with_context(|| format!("run {index}: no entry `{from}` to continue"))?;
            let _base_lock = Lock::wait(&base_dir, std::time::Duration::from_secs(10), quiet)?;
            // (Another entry's task may have trained it while this one waited.)
            if !base_dir.join("summary.json").is_file() {
                let resume = base_dir.join("latest").is_file();
                println!("run {index}: first training {from}, which it continues");
                crate::run::train(
                    &base.settings,
                    &base_dir,
                    &TrainOptions {
                        resume,
                        force: !resume && base_dir.join("run.toml").is_file(),
                        checkpoint_every: 10_000,
                        quiet,
                        robot: None,
                    },
                )?;
            }
        }
        continue_from(&base_dir, &dir)?;
    }
    let status1 = status(entry, dirs);
    if matches!(status1, Status::New | Status::Partial) {
        let resume = dir.join("latest").is_file();
        // (A continued run's copied run.toml holds the shorter budget; resuming records ours.)
        println!(
            "run {index} ({}): {}",
            entry.run_name(),
            if resume { "resuming" } else { "training" }
        );
        crate::run::train(
            &entry.settings,
            &dir,
            &TrainOptions {
                resume,
                // A run.toml without a checkpoint is a run that died before its first one.
                force: !resume && dir.join("run.toml").is_file(),
                checkpoint_every: 10_000,
                quiet,
                robot: None,
            },
        )?;
    }
    match entry.role {
        Role::Ship => {
            let out = entry.policy_dir(&dirs.pretrained);
            crate::export(&dir, &out, 100, 1000)?;
            record_sweep(&out, entry)?;
            println!("run {index}: exported to {}", out.display());
        }
        Role::Spread => {
            let figures = spread_figures(&dir, entry)?;
            let path = entry.spread_file(&dirs.pretrained);
            if let Some(parent) = path.parent() {
                fs::create_dir_all(parent)?;
            }
            write_atomic(&path, serde_json::to_string_pretty(&figures)?.as_bytes())?;
            println!("run {index}: figures in {}", path.display());
        }
        Role::Measure => {
            println!(
                "run {index}: measured only, in {}",
                dir.join("model").display()
            );
        }
    }
    write_aggregate(manifest, dirs)?;
    Ok(())
}

/// Records in an exported `policy.json` which sweep entry made it (the command that reproduces
/// it, a continued run's base included).
/// The heading of a shipped folder's README section that [`readme_section`] writes.
pub const README_SECTION: &str = "## In the zoo";

/// `200000` as `200,000`.
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The README section of a shipped entry's folder: its manifest entry and the command that
/// trains it again, and for a recipe of our own what it changes and where the faithful one is.
pub fn readme_section(entry: &Entry) -> String {
    let i = entry.index;
    let mut s = format!(
        "{README_SECTION}\n\nEntry {i} of [`pretrained/zoo.toml`](../../../zoo.toml): \
         `cargo run -p train --release -- sweep pretrained/zoo.toml --index {i}` trains and exports \
         it again.\n"
    );
    if let Some(v) = &entry.variant {
        let what = match (&entry.note, &entry.from) {
            (Some(note), _) => note.clone(),
            (None, Some(_)) => format!(
                "the paper's recipe trained on to {} steps",
                thousands(entry.steps)
            ),
            (None, None) => format!("{} steps", thousands(entry.steps)),
        };
        let faithful = entry.settings.algo_name();
        s.push_str(&format!(
            "\n**A recipe of our own, beyond the paper** (`{v}`): {what}. The paper's recipe for \
             this row is in [`../{faithful}/`](../{faithful}/); \
             [`docs/paper-tables.md`](../../../../docs/paper-tables.md) puts both beside the paper.\n"
        ));
    }
    if let Some(from) = &entry.from {
        s.push_str(&format!(
            "\nIt continues run `{from}` from its last checkpoint: its log holds that run's rows \
             first.\n"
        ));
    }
    s
}

/// `README.md` with its zoo section replaced by `section` (appended where it has none).
fn with_section(readme: &str, section: &str) -> String {
    let head = readme
        .split(&format!("\n{README_SECTION}\n"))
        .next()
        .unwrap_or(readme);
    format!("{}\n\n{section}", head.trim_end())
}

/// Writes the zoo's provenance into an exported folder: `recipe.sweep` in `policy.json` and the
/// README's zoo section.
///
/// # Errors
/// An unreadable or unwritable folder.
pub fn record_sweep(out: &Path, entry: &Entry) -> Result<()> {
    let readme = out.join("README.md");
    let text =
        fs::read_to_string(&readme).with_context(|| format!("reading {}", readme.display()))?;
    write_atomic(
        &readme,
        with_section(&text, &readme_section(entry)).as_bytes(),
    )?;
    let path = out.join("policy.json");
    let mut meta: serde_json::Value = serde_json::from_str(&fs::read_to_string(&path)?)?;
    meta["recipe"]["sweep"] = serde_json::json!({
        "manifest": "pretrained/zoo.toml",
        "index": entry.index,
        "run": entry.run_name(),
        "continues": entry.from,
        "variant": entry.variant,
        "note": entry.note,
        "command": format!(
            "cargo run -p train --release -- sweep pretrained/zoo.toml --index {}",
            entry.index
        ),
    });
    write_atomic(&path, serde_json::to_string_pretty(&meta)?.as_bytes())
}

/// Starts `dir` as a copy of the finished run `from` (its settings, log and last checkpoint), to
/// be resumed with a longer step budget.
fn continue_from(from: &Path, dir: &Path) -> Result<()> {
    if !from.join("summary.json").is_file() {
        bail!(
            "{} is not finished yet: the run that continues it must wait",
            from.display()
        );
    }
    let latest = fs::read_to_string(from.join("latest"))
        .with_context(|| format!("{} has no checkpoint", from.display()))?;
    let checkpoint = latest.trim();
    fs::create_dir_all(dir.join(checkpoint))?;
    for entry in fs::read_dir(from.join(checkpoint))? {
        let entry = entry?;
        fs::copy(entry.path(), dir.join(checkpoint).join(entry.file_name()))?;
    }
    for file in ["progress.csv", "latest", "run.toml"] {
        fs::copy(from.join(file), dir.join(file))
            .with_context(|| format!("copying {file} of {}", from.display()))?;
    }
    Ok(())
}

/// What a spread entry keeps: the figures of both recipes of the paper.
fn spread_figures(dir: &Path, entry: &Entry) -> Result<serde_json::Value> {
    let (policy, mut env, _) = crate::evaluate::load(dir)?;
    let (figures, runs) = eval::evaluate(&policy, &mut env, 100, 1000)?;
    let (wide, wide_runs) = eval::evaluate(&policy, &mut env, 1000, crate::WIDE_EVAL_FIRST_SEED)?;
    let rows = metrics::read_log(&dir.join("progress.csv"))?;
    let log = metrics::log_metrics(&rows, metrics::threshold(&entry.settings.env));
    Ok(serde_json::json!({
        "run": entry.run_name(),
        "seed": entry.settings.seed,
        "preset": entry.settings.preset,
        "timesteps": entry.steps,
        "git_commit": crate::run::git_commit(),
        "random_targets": {"episodes": 100, "first_seed": 1000, "metrics": figures,
            "interval95": eval::intervals95(&runs)},
        "random_targets_wide": {"episodes": 1000, "first_seed": crate::WIDE_EVAL_FIRST_SEED,
            "metrics": wide, "interval95": eval::intervals95(&wide_runs)},
        "training_log": {"metrics": log},
    }))
}

/// One line of the aggregate.
#[derive(Debug, Clone, Serialize)]
pub struct EntryReport {
    /// Manifest index.
    pub index: usize,
    /// Run name.
    pub run: String,
    /// Algorithm name.
    pub algo: String,
    /// Where it stands.
    pub status: Status,
    /// Steps trained so far.
    pub timesteps: Option<u64>,
    /// Wall time over all invocations (s).
    pub wall_time_s: Option<f64>,
    /// Steps per second over all invocations.
    pub steps_per_second: Option<f64>,
}

/// Where every entry stands, with wall times and throughput from the run directories.
pub fn report(manifest: &Manifest, dirs: &SweepDirs) -> Vec<EntryReport> {
    manifest
        .entries
        .iter()
        .map(|e| {
            let dir = dirs.runs.join(e.run_name());
            let log = fs::read_to_string(dir.join("progress.csv")).ok();
            let timesteps = log.as_deref().and_then(|l| {
                l.lines()
                    .last()
                    .and_then(|r| r.split(',').next())
                    .and_then(|c| c.parse().ok())
            });
            let wall = log.as_deref().map(total_wall_time).filter(|w| *w > 0.0);
            EntryReport {
                index: e.index,
                run: e.run_name(),
                algo: e.settings.algo_name(),
                status: status(e, dirs),
                timesteps,
                wall_time_s: wall,
                steps_per_second: match (timesteps, wall) {
                    (Some(t), Some(w)) => Some(t as f64 / w),
                    _ => None,
                },
            }
        })
        .collect()
}

/// Writes `<runs>/sweep.json`: the report of every entry.
///
/// # Errors
/// I/O failures.
pub fn write_aggregate(manifest: &Manifest, dirs: &SweepDirs) -> Result<PathBuf> {
    fs::create_dir_all(&dirs.runs)?;
    let path = dirs.runs.join("sweep.json");
    let reports = report(manifest, dirs);
    let done = reports.iter().filter(|r| r.status == Status::Done).count();
    let value = serde_json::json!({
        "entries": reports,
        "done": done,
        "total": manifest.entries.len(),
    });
    write_atomic(&path, serde_json::to_string_pretty(&value)?.as_bytes())?;
    Ok(path)
}

/// Runs every unfinished entry, `jobs` at a time, each as `train sweep M --index I` in a child
/// process (its output in `<runs>/<run>.log`). Returns the indices that failed.
///
/// # Errors
/// The binary cannot be started, I/O failures.
pub fn run_local(
    manifest_path: &Path,
    manifest: &Manifest,
    dirs: &SweepDirs,
    jobs: usize,
) -> Result<Vec<usize>> {
    let exe = std::env::current_exe().context("locating the train binary")?;
    let mut pending: Vec<&Entry> = manifest
        .entries
        .iter()
        .filter(|e| status(e, dirs) != Status::Done)
        .collect();
    pending.reverse();
    println!(
        "{} of {} runs to do, {} at a time",
        pending.len(),
        manifest.entries.len(),
        jobs.max(1)
    );
    fs::create_dir_all(&dirs.runs)?;
    // The children read a frozen copy: editing the manifest (or rebuilding the binary with new
    // manifest features) while a sweep runs must not change what its later children do.
    let frozen = dirs
        .runs
        .join(format!(".sweep-manifest-{}.toml", std::process::id()));
    fs::copy(manifest_path, &frozen)
        .with_context(|| format!("freezing {} for the sweep", manifest_path.display()))?;
    let start = Instant::now();
    let mut running: Vec<(usize, std::process::Child)> = Vec::new();
    let mut failed = Vec::new();
    loop {
        while running.len() < jobs.max(1)
            && let Some(e) = pending.pop()
        {
            let log = fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(dirs.runs.join(format!("{}.log", e.run_name())))?;
            let child = Command::new(&exe)
                .arg("sweep")
                .arg(&frozen)
                .args(["--index", &e.index.to_string(), "--quiet"])
                .arg("--runs-dir")
                .arg(&dirs.runs)
                .arg("--pretrained-dir")
                .arg(&dirs.pretrained)
                .stdout(log.try_clone()?)
                .stderr(log)
                .spawn()
                .context("starting a sweep child")?;
            println!("started run {} ({})", e.index, e.run_name());
            running.push((e.index, child));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(500));
        let mut still = Vec::new();
        for (index, mut child) in running {
            match child.try_wait()? {
                Some(code) => {
                    let ok = code.success();
                    println!(
                        "run {index} {} after {:.0} s of the sweep",
                        if ok { "finished" } else { "FAILED" },
                        start.elapsed().as_secs_f64()
                    );
                    if !ok {
                        failed.push(index);
                    }
                }
                None => still.push((index, child)),
            }
        }
        running = still;
    }
    let _ = fs::remove_file(&frozen);
    write_aggregate(manifest, dirs)?;
    Ok(failed)
}

/// A Slurm job array for the manifest: task `i` runs `train sweep M --index i`. (`#SBATCH`
/// lines are not shell-quoted: the runs directory must not contain whitespace.)
pub fn slurm_script(
    exe: &Path,
    manifest_path: &Path,
    manifest: &Manifest,
    dirs: &SweepDirs,
    max_parallel: usize,
) -> String {
    let n = manifest.entries.len();
    format!(
        "#!/bin/bash\n\
         # Written by `train sweep --slurm`: one array task per manifest entry; each runs\n\
         # `train sweep <manifest> --index $SLURM_ARRAY_TASK_ID` (idempotent: a finished entry\n\
         # is a no-op, an interrupted one resumes). Submit with `sbatch {script}`.\n\
         #SBATCH --job-name=reachlab-sweep\n\
         #SBATCH --array=0-{last}%{max_parallel}\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --ntasks=1\n\
         #SBATCH --output={runs_raw}/slurm-%A_%a.out\n\
         set -euo pipefail\n\
         exec {exe} sweep {manifest} --index \"$SLURM_ARRAY_TASK_ID\" --quiet \\\n    \
         --runs-dir {runs} --pretrained-dir {pretrained}\n",
        script = dirs.runs.join("sweep.sbatch").display(),
        last = n.saturating_sub(1),
        max_parallel = max_parallel.max(1),
        runs = shell_quote(&dirs.runs),
        runs_raw = dirs.runs.display(),
        exe = shell_quote(exe),
        manifest = shell_quote(manifest_path),
        pretrained = shell_quote(&dirs.pretrained),
    )
}

fn shell_quote(p: &Path) -> String {
    let s = p.display().to_string();
    if s.chars()
        .all(|c| c.is_ascii_alphanumeric() || "/._-+".contains(c))
    {
        s
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests;
