//! `train`: reachlab's trainer.
//!
//! ```text
//! cargo run -p train --release -- --robot ur3 --env e1 --algo td3 [--her] [--preset paper-code]
//!     [--seed 0] [--config run.toml] [--set key=value]... [--env-option key=value]...
//!     [--run-dir DIR] [--resume] [--force]
//! cargo run -p train --release -- eval <run or policy dir> [--episodes 100] [--seed 1000] [--json]
//! cargo run -p train --release -- eval --log progress.csv --env e1 [--json]
//! cargo run -p train --release -- export <run dir> [--out pretrained/<robot>/<env>/<algo>]
//! cargo run -p train --release -- plot <run dir> [--out curve.svg]
//! cargo run -p train --release -- bench [--quick | --fast]
//! cargo run -p train --release -- sweep pretrained/zoo.toml [--jobs N | --index I | --slurm | --status]
//! cargo run -p train --release -- tables [--out docs/paper-tables.md]
//! ```

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use train::metrics;
use train::run::{TrainOptions, default_dir, train};
use train::settings::RunSettings;
use train::sweep::{self, Manifest, SweepDirs};

#[derive(Parser)]
#[command(
    name = "train",
    version,
    about = "Train, evaluate and export reachlab policies"
)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    train: TrainArgs,
}

#[derive(Args, Default)]
struct TrainArgs {
    /// Robot id: ur3, abb_irb_120, abb_irb_120_linear_axis, abb_irb_14000_left,
    /// abb_irb_14000_right, epson_ls3_b401s.
    #[arg(long)]
    robot: Option<String>,
    /// A robot of your own: its URDF (with a reach.toml beside it, or one is derived; the run
    /// keeps both in its robot/ folder). Replaces --robot.
    #[arg(long, conflicts_with = "robot")]
    urdf: Option<PathBuf>,
    /// With --urdf: the tip link, for a URDF tree (default: the deepest leaf).
    #[arg(long, requires = "urdf")]
    tip: Option<String>,
    /// e1 (no obstacle), e2 (a fixed obstacle, unobserved) or e3 (an observed obstacle drawn per episode).
    #[arg(long)]
    env: Option<String>,
    /// td3, ddpg or sac.
    #[arg(long)]
    algo: Option<String>,
    /// Use Hindsight Experience Replay.
    #[arg(long)]
    her: bool,
    /// paper-code (what the paper's code ran; default), paper-table-a1, or fast (small networks
    /// for training in a browser tab).
    #[arg(long)]
    preset: Option<String>,
    /// Seed of the whole run.
    #[arg(long)]
    seed: Option<u64>,
    /// Shorthand for `--set total_timesteps=N`.
    #[arg(long)]
    total_timesteps: Option<u64>,
    /// A run-settings TOML file (robot, env, algo, her, preset, seed, [env_options], [overrides]);
    /// flags override it.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Hyperparameter override `key=value` (SB3 names), repeatable.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Environment option `key=value` (a run-settings file's [env_options]: failure_penalty,
    /// profile, slerp, swept_collision_check, keep_state_on_rejection, max_episode_steps,
    /// action_step_factor), repeatable.
    #[arg(long = "env-option", value_name = "KEY=VALUE")]
    env_option: Vec<String>,
    /// Run directory (default runs/<robot>__<env>__<algo>__<seed>).
    #[arg(long)]
    run_dir: Option<PathBuf>,
    /// Continue the run in the run directory from its latest checkpoint.
    #[arg(long)]
    resume: bool,
    /// Overwrite an existing run, or resume although the settings changed.
    #[arg(long)]
    force: bool,
    /// Steps between checkpoints.
    #[arg(long, default_value_t = 10_000)]
    checkpoint_every: u64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Command {
    /// The paper's metrics: Tables 1–4 from a training log, Tables 5–6 over seeded random targets
    /// (each episode that fails is replayed and listed with how it ended: `failures`).
    Eval {
        /// A run directory, a policy directory (pretrained/<robot>/<env>/<algo>), or a policy's
        /// zip (the page's Train panel downloads one).
        dir: Option<PathBuf>,
        /// A training log to evaluate instead (reachlab's progress.csv or the paper's curves).
        #[arg(long)]
        log: Option<PathBuf>,
        /// The environment of --log (its success threshold: 0.98 in e1, 0.80 in e2).
        #[arg(long)]
        env: Option<String>,
        /// Random-target episodes.
        #[arg(long, default_value_t = 100)]
        episodes: usize,
        /// Seed of the first target.
        #[arg(long, default_value_t = 1000)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// E3 beside E2 and IK: planners judged on seeded (target, obstacle) pairs drawn by E3, all
    /// with swept collision checks (success, collisions, length, position error, clearance).
    Pairs {
        /// Robot id.
        #[arg(long)]
        robot: String,
        /// Policy directories to judge (E2 and E3 policies; default: every one under
        /// pretrained/<robot>/e2 and pretrained/<robot>/e3).
        #[arg(long)]
        policy: Vec<PathBuf>,
        /// Pairs.
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// Seed of the first pair.
        #[arg(long, default_value_t = 200_000)]
        seed: u64,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Write a run's actor with its provenance to pretrained/<robot>/<env>/<algo>/.
    Export {
        /// The run directory.
        run_dir: PathBuf,
        /// Output folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Random-target episodes for the evaluation figures.
        #[arg(long, default_value_t = 100)]
        episodes: usize,
        /// Seed of the first target.
        #[arg(long, default_value_t = 1000)]
        seed: u64,
        /// Also write the actor as ONNX (`actor.onnx`, checked against burn with tract).
        #[arg(long)]
        onnx: bool,
    },
    /// Write policies' actors as ONNX (`actor.onnx` beside each policy.json: Gemm/Relu/Tanh, the
    /// action scaling and the observation layout inside), each run with tract and checked
    /// against burn to 1e-6.
    Onnx {
        /// Policy folders (default: every folder under pretrained/ holding a policy.json).
        dirs: Vec<PathBuf>,
        /// Write the files under this folder instead (`<out>/<robot>/<env>/<algo>/actor.onnx`
        /// for pretrained policies, `<out>/<folder name>/actor.onnx` for others).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Also write seeded inputs and burn's actions for every export (JSON), for other
        /// runtimes to compare against (the Python tests' onnxruntime).
        #[arg(long)]
        cases: Option<PathBuf>,
    },
    /// Benchmark figures of the learning side (ms per update next to this machine's matmul
    /// throughput, training throughput, wall time to a 0.98 success rate).
    Bench {
        /// A short run (3,000 steps) instead of training until the threshold.
        #[arg(long)]
        quick: bool,
        /// The `fast` preset (training in the tab) on every robot in E1 and E2 instead.
        #[arg(long, conflicts_with = "quick")]
        fast: bool,
        /// With --fast: one robot and environment only (`ur3/e1`).
        #[arg(long, requires = "fast")]
        only: Option<String>,
        /// With --fast: a JSON line per run instead of the table.
        #[arg(long, requires = "fast")]
        json: bool,
    },
    /// Train and export the runs of a manifest (pretrained/zoo.toml): locally N at a time, one
    /// entry (`--index`, for schedulers), or as a Slurm job array (`--slurm`).
    Sweep {
        /// The manifest.
        manifest: PathBuf,
        /// Runs at a time (local mode).
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Run entry I only (idempotent: a finished entry is a no-op).
        #[arg(long)]
        index: Option<usize>,
        /// Write a Slurm job-array script (`<runs dir>/sweep.sbatch`) instead of running.
        #[arg(long)]
        slurm: bool,
        /// Array tasks at a time (`#SBATCH --array=0-N%M`).
        #[arg(long, default_value_t = 4)]
        max_parallel: usize,
        /// Print where every entry stands and write the aggregate.
        #[arg(long)]
        status: bool,
        /// Rewrite the manifest's provenance into every shipped folder there is (`policy.json`'s
        /// `recipe.sweep`, the README's zoo section), as an export would, training nothing.
        #[arg(long)]
        provenance: bool,
        /// Run directories (default runs/zoo).
        #[arg(long)]
        runs_dir: Option<PathBuf>,
        /// Policy folders (default pretrained).
        #[arg(long)]
        pretrained_dir: Option<PathBuf>,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// The paper's Tables 1-6, ours beside the paper's, from the policy folders.
    Tables {
        /// Policy folders (default pretrained).
        #[arg(long)]
        pretrained_dir: Option<PathBuf>,
        /// Output (default docs/paper-tables.md).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the check of the recipe on the paper's own curves and fail if a row disagrees.
        #[arg(long)]
        check_paper_curves: bool,
    },
    /// Learned vs classical: every shipped E2/E3 policy and RRT-Connect on the same seeded E3
    /// cases per robot (success, path lengths, clearance, time), into
    /// docs/planner-comparison.md.
    Compare {
        /// One robot only (printed, no document).
        #[arg(long)]
        robot: Option<String>,
        /// Cases per robot.
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// Seed of the first case.
        #[arg(long, default_value_t = 200_000)]
        seed: u64,
        /// RRT-Connect's sample budget per case.
        #[arg(long, default_value_t = 5000)]
        max_samples: usize,
        /// Output (default docs/planner-comparison.md).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Every robot's E3 table (IK, the paper's E2 policy and every E3 policy on the same
    /// seeded pairs) into docs/e3-evaluation.md.
    Obstacles {
        /// Pairs per robot.
        #[arg(long, default_value_t = 1000)]
        episodes: usize,
        /// Seed of the first pair.
        #[arg(long, default_value_t = 200_000)]
        seed: u64,
        /// Output (default docs/e3-evaluation.md).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Derive a reach spec from a URDF (chain, colliders, self-collision pairs, home, boxes, E2
    /// obstacle): writes reach.toml beside it (or to --out) and prints the report.
    Derive {
        /// The URDF (meshes are read relative to its folder; `package://` too).
        urdf: PathBuf,
        /// Output file (default: reach.toml beside the URDF).
        #[arg(long)]
        out: Option<PathBuf>,
        /// The tip link (default: the deepest leaf).
        #[arg(long)]
        tip: Option<String>,
        /// Seed of the samples.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Overwrite an existing file.
        #[arg(long)]
        force: bool,
    },
    /// Success-rate curve of a run as SVG (the paper's curve overlaid when available).
    Plot {
        /// The run directory.
        run_dir: PathBuf,
        /// Output file (default <run dir>/success_rate.svg).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn settings_from(args: &TrainArgs) -> Result<RunSettings> {
    let mut s = match &args.config {
        Some(path) => RunSettings::from_toml(
            &std::fs::read_to_string(path)
                .with_context(|| format!("reading {}", path.display()))?,
        )
        .with_context(|| format!("in {}", path.display()))?,
        None => {
            let robot = args
                .robot
                .clone()
                .or_else(|| args.urdf.as_ref().map(|_| String::new()));
            let (Some(robot), Some(env), Some(algo)) = (&robot, &args.env, &args.algo) else {
                bail!("give --robot, --env and --algo (or --config FILE); see --help");
            };
            RunSettings::new(robot, env, algo)
        }
    };
    if let Some(v) = &args.robot {
        s.robot.clone_from(v);
    }
    if let Some(v) = &args.env {
        s.env.clone_from(v);
    }
    if let Some(v) = &args.algo {
        s.algo.clone_from(v);
    }
    s.her |= args.her;
    if let Some(v) = &args.preset {
        s.preset.clone_from(v);
    }
    if let Some(v) = args.seed {
        s.seed = v;
    }
    if let Some(v) = args.total_timesteps {
        s.overrides.insert(
            "total_timesteps".into(),
            toml::Value::Integer(i64::try_from(v)?),
        );
    }
    // `key=value`, the value in TOML's spelling (a bare word is a string).
    let key_value = |flag: &str, kv: &str| -> Result<(String, toml::Value)> {
        let (key, value) = kv
            .split_once('=')
            .with_context(|| format!("{flag} {kv}: expected key=value"))?;
        let value: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}"))
            .ok()
            .and_then(|t| t.get("v").cloned())
            .unwrap_or_else(|| toml::Value::String(value.to_owned()));
        Ok((key.trim().to_owned(), value))
    };
    for kv in &args.set {
        let (key, value) = key_value("--set", kv)?;
        s.overrides.insert(key, value);
    }
    for kv in &args.env_option {
        let (key, value) = key_value("--env-option", kv)?;
        s.set_env_option(&key, value)
            .with_context(|| format!("--env-option {kv}"))?;
    }
    if args.urdf.is_none() && robots::builtin_files(&s.robot).is_none() {
        bail!(
            "unknown robot `{}` (known: {})",
            s.robot,
            robots::BUILTIN.join(", ")
        );
    }
    // Validate everything before touching the disk.
    if args.urdf.is_some() {
        // The robot's own spec is checked when it is loaded (the id comes from it).
        s.algo_config()?;
        return Ok(s);
    }
    s.algo_config()?;
    s.reach_config()?;
    Ok(s)
}

fn absolute(p: PathBuf) -> Result<PathBuf> {
    if p.is_absolute() {
        Ok(p)
    } else {
        Ok(std::env::current_dir()?.join(p))
    }
}

#[allow(clippy::too_many_arguments)]
fn sweep(
    manifest_path: &Path,
    jobs: usize,
    index: Option<usize>,
    slurm: bool,
    max_parallel: usize,
    (status, provenance): (bool, bool),
    dirs: SweepDirs,
    quiet: bool,
) -> Result<()> {
    let manifest_path = absolute(manifest_path.to_path_buf())?;
    let manifest = Manifest::read(&manifest_path)?;
    if provenance {
        let mut n = 0;
        // Only folders the entry did train (its algorithm, preset, seed and steps).
        for e in manifest
            .entries
            .iter()
            .filter(|e| e.role == sweep::Role::Ship)
        {
            let dir = e.policy_dir(&dirs.pretrained);
            if sweep::status(e, &dirs) == sweep::Status::Done {
                sweep::record_sweep(&dir, e)?;
                n += 1;
            }
        }
        println!("rewrote the provenance of {n} shipped folders");
        return Ok(());
    }
    if status {
        for r in sweep::report(&manifest, &dirs) {
            println!(
                "{:3} {:48} {:8} {:>7} steps {:>8} s {:>6} steps/s",
                r.index,
                r.run,
                format!("{:?}", r.status).to_lowercase(),
                r.timesteps.map_or("-".into(), |t| t.to_string()),
                r.wall_time_s.map_or("-".into(), |w| format!("{w:.0}")),
                r.steps_per_second.map_or("-".into(), |v| format!("{v:.1}")),
            );
        }
        let path = sweep::write_aggregate(&manifest, &dirs)?;
        println!("aggregate: {}", path.display());
        return Ok(());
    }
    if slurm {
        if dirs
            .runs
            .display()
            .to_string()
            .contains(char::is_whitespace)
        {
            bail!("the runs directory must not contain whitespace for #SBATCH --output");
        }
        std::fs::create_dir_all(&dirs.runs)?;
        let exe = std::env::current_exe()?;
        let script = sweep::slurm_script(&exe, &manifest_path, &manifest, &dirs, max_parallel);
        let path = dirs.runs.join("sweep.sbatch");
        train::run::write_atomic(&path, script.as_bytes())?;
        println!(
            "wrote {}; submit it with: sbatch {}",
            path.display(),
            path.display()
        );
        return Ok(());
    }
    if let Some(i) = index {
        return sweep::run_index(&manifest, i, &dirs, quiet);
    }
    let failed = sweep::run_local(&manifest_path, &manifest, &dirs, jobs)?;
    if !failed.is_empty() {
        bail!(
            "runs {failed:?} failed: see their logs in {}",
            dirs.runs.display()
        );
    }
    Ok(())
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        None => {
            let mut settings = settings_from(&cli.train)?;
            let robot = match &cli.train.urdf {
                Some(urdf) => {
                    let robot =
                        train::custom::from_urdf(urdf, cli.train.tip.clone(), cli.train.quiet)?;
                    settings.robot.clone_from(&robot.package.spec.id);
                    settings.reach_config()?;
                    Some(robot)
                }
                None => None,
            };
            let dir = cli
                .train
                .run_dir
                .clone()
                .unwrap_or_else(|| default_dir(&repo_root().join("runs"), &settings));
            let summary = train(
                &settings,
                &dir,
                &TrainOptions {
                    robot,
                    resume: cli.train.resume,
                    force: cli.train.force,
                    checkpoint_every: cli.train.checkpoint_every.max(1),
                    quiet: cli.train.quiet,
                },
            )?;
            println!("{}", serde_json::to_string_pretty(&summary)?);
            println!("run directory: {}", dir.display());
        }
        Some(Command::Eval {
            dir,
            log,
            env,
            episodes,
            seed,
            json,
        }) => {
            let mut out = serde_json::Map::new();
            let mut failed = Vec::new();
            let log_path = log.clone().or_else(|| {
                dir.as_ref()
                    .map(|d| d.join("progress.csv"))
                    .filter(|p| p.is_file())
            });
            if let Some(path) = log_path {
                let env = match (&env, &dir) {
                    (Some(e), _) => e.clone(),
                    (None, Some(d)) if d.join("run.toml").is_file() => {
                        train::run::read_record(&d.join("run.toml"))?.settings.env
                    }
                    _ => bail!("--env e1|e2 is needed to evaluate {}", path.display()),
                };
                let m = metrics::log_metrics(&metrics::read_log(&path)?, metrics::threshold(&env));
                out.insert(
                    "percentage_successful_targets".into(),
                    m.percentage_successful_targets.into(),
                );
                out.insert("training_log".into(), serde_json::to_value(&m)?);
            }
            if let Some(d) = &dir
                && (train::evaluate::policy_dir(d).is_some() || train::evaluate::is_policy_zip(d))
            {
                let (policy, mut env, _) = train::evaluate::load(d)?;
                let (m, all) = train::evaluate::evaluate(&policy, &mut env, episodes, seed)?;
                // How each failed episode ended, replayed from its seed.
                failed = eval::failures(&policy, &mut env, &all)?;
                out.insert("success_rate".into(), m.success_rate.into());
                out.insert("mean_reward".into(), m.mean_reward.into());
                out.insert("mean_episode_length".into(), m.mean_episode_length.into());
                out.insert(
                    "mean_abs_position_error".into(),
                    m.mean_abs_position_error.into(),
                );
                out.insert("episodes".into(), m.episodes.into());
                out.insert("failures".into(), serde_json::to_value(&failed)?);
            }
            if out.is_empty() {
                bail!("nothing to evaluate: give a run or policy directory, or --log");
            }
            if json {
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                for (k, v) in out.iter().filter(|(k, _)| *k != "failures") {
                    println!("{k}: {v}");
                }
                for f in &failed {
                    let clearance = f
                        .min_clearance
                        .map(|c| format!(", closest {:.1} mm to the obstacle", c * 1e3))
                        .unwrap_or_default();
                    println!(
                        "failed: seed {} {}, {} steps, {:.1} mm from {:.3?}{clearance}",
                        f.seed,
                        f.outcome.as_str(),
                        f.length,
                        f.position_error * 1e3,
                        f.target,
                    );
                }
            }
        }
        Some(Command::Export {
            run_dir,
            out,
            episodes,
            seed,
            onnx,
        }) => {
            let record = train::run::read_record(&run_dir.join("run.toml"))?;
            let s = &record.settings;
            let out = out.unwrap_or_else(|| {
                repo_root()
                    .join("pretrained")
                    .join(&s.robot)
                    .join(&s.env)
                    .join(s.algo_name())
            });
            let (figures, log) = train::export(&run_dir, &out, episodes, seed)?;
            println!("exported to {}", out.display());
            if onnx {
                let check = train::onnx::write_beside(&out)?;
                println!(
                    "wrote {} (largest difference to burn: {:e})",
                    out.join(train::onnx::ONNX_FILE).display(),
                    check.max_action_error
                );
            }
            println!(
                "{}",
                serde_json::to_string_pretty(
                    &serde_json::json!({"random_targets": figures, "training_log": log})
                )?
            );
        }
        Some(Command::Onnx { dirs, out, cases }) => {
            let pretrained = repo_root()
                .join("pretrained")
                .canonicalize()
                .context("finding pretrained/")?;
            let dirs = if dirs.is_empty() {
                train::onnx::policy_dirs(&pretrained)?
            } else {
                dirs
            };
            if dirs.is_empty() {
                bail!("no policy folders to export");
            }
            let mut all = Vec::new();
            for dir in &dirs {
                let dest = match &out {
                    None => dir.join(train::onnx::ONNX_FILE),
                    Some(out) => {
                        let full = dir.canonicalize().unwrap_or_else(|_| dir.clone());
                        let rel = full.strip_prefix(&pretrained).map_or_else(
                            |_| PathBuf::from(full.file_name().unwrap_or_default()),
                            Path::to_path_buf,
                        );
                        out.join(rel).join(train::onnx::ONNX_FILE)
                    }
                };
                let check = train::onnx::write(dir, &dest)?;
                println!(
                    "{}: {} rows, largest difference to burn {:.1e} (action), {:.1e} m (displacement)",
                    dest.display(),
                    check.rows,
                    check.max_action_error,
                    check.max_displacement_error
                );
                if cases.is_some() {
                    all.push(train::onnx::case(dir, &dest)?);
                }
            }
            if let Some(path) = cases {
                train::run::write_atomic(&path, serde_json::to_string(&all)?.as_bytes())?;
                println!("wrote {} cases to {}", all.len(), path.display());
            }
        }
        Some(Command::Bench {
            quick,
            fast,
            only,
            json,
        }) => {
            if fast {
                train::bench::fast(only.as_deref(), json)?;
            } else {
                train::bench::run(quick)?;
            }
        }
        Some(Command::Derive {
            urdf,
            out,
            tip,
            seed,
            force,
        }) => {
            let out = out.unwrap_or_else(|| urdf.with_file_name("reach.toml"));
            if out.exists() && !force {
                bail!("{} exists: pass --force to overwrite it", out.display());
            }
            let start = std::time::Instant::now();
            let derived = robots::derive::from_urdf_file(
                &urdf,
                &robots::derive::DeriveOptions {
                    tip,
                    seed,
                    ..robots::derive::DeriveOptions::default()
                },
            )
            .with_context(|| format!("deriving a reach spec for {}", urdf.display()))?;
            let seconds = start.elapsed().as_secs_f64();
            std::fs::write(&out, &derived.toml)
                .with_context(|| format!("writing {}", out.display()))?;
            print!("{}", derived.report);
            println!("derived in {seconds:.2} s; wrote {}", out.display());
        }
        Some(Command::Sweep {
            manifest,
            jobs,
            index,
            slurm,
            max_parallel,
            status,
            provenance,
            runs_dir,
            pretrained_dir,
            quiet,
        }) => sweep(
            &manifest,
            jobs,
            index,
            slurm,
            max_parallel,
            (status, provenance),
            SweepDirs {
                runs: absolute(runs_dir.unwrap_or_else(|| repo_root().join("runs/zoo")))?,
                pretrained: absolute(
                    pretrained_dir.unwrap_or_else(|| repo_root().join("pretrained")),
                )?,
            },
            quiet,
        )?,
        Some(Command::Pairs {
            robot,
            policy,
            episodes,
            seed,
            json,
        }) => pairs(&robot, policy, episodes, seed, json)?,
        Some(Command::Compare {
            robot,
            episodes,
            seed,
            max_samples,
            out,
        }) => {
            let config = planner::RrtConfig {
                max_samples,
                ..planner::RrtConfig::default()
            };
            let root = repo_root()
                .canonicalize()
                .context("finding the repository")?;
            let pretrained = root.join("pretrained");
            let robots: Vec<String> = match &robot {
                Some(r) => vec![r.clone()],
                None => robots::BUILTIN.iter().map(|r| (*r).to_owned()).collect(),
            };
            // One robot per core (two here): each robot's cases are independent and seeded.
            let next = std::sync::atomic::AtomicUsize::new(0);
            let workers =
                std::thread::available_parallelism().map_or(1, |n| n.get().min(robots.len()));
            let mut done: Vec<(usize, Result<String>)> = std::thread::scope(|scope| {
                let handles: Vec<_> = (0..workers)
                    .map(|_| {
                        scope.spawn(|| {
                            let mut out = Vec::new();
                            loop {
                                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                                let Some(r) = robots.get(i) else { break };
                                let table = (|| -> Result<String> {
                                    let mut rows =
                                        vec![train::compare::rrt_row(r, episodes, seed, &config)?];
                                    for dir in train::compare::policy_dirs(&pretrained, r) {
                                        rows.push(train::compare::policy_row(
                                            r, &dir, episodes, seed, &root,
                                        )?);
                                    }
                                    Ok(train::compare::table(r, &rows))
                                })();
                                if let Ok(t) = &table {
                                    println!("{t}");
                                }
                                out.push((i, table));
                            }
                            out
                        })
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                    .collect()
            });
            done.sort_by_key(|(i, _)| *i);
            let tables = done
                .into_iter()
                .map(|(_, t)| t)
                .collect::<Result<Vec<String>>>()?;
            if robot.is_none() {
                let out = out.unwrap_or_else(|| root.join("docs/planner-comparison.md"));
                std::fs::write(
                    &out,
                    train::compare::document(&tables, episodes, seed, &config),
                )
                .with_context(|| format!("writing {}", out.display()))?;
                println!("wrote {}", out.display());
            }
        }
        Some(Command::Obstacles {
            episodes,
            seed,
            out,
        }) => obstacles_doc(episodes, seed, out)?,
        Some(Command::Tables {
            pretrained_dir,
            out,
            check_paper_curves,
        }) => {
            let pretrained = pretrained_dir.unwrap_or_else(|| repo_root().join("pretrained"));
            let reference = train::reference_dir().map(|d| d.join("seed_curves"));
            if check_paper_curves {
                let dir = reference
                    .as_ref()
                    .context("no reference folder with seed_curves/")?;
                let checks = train::tables::check_paper_curves(dir)?;
                let bad: Vec<_> = checks.iter().filter(|c| !c.agrees).collect();
                for c in &checks {
                    println!(
                        "{:32} {}",
                        c.key,
                        if c.exact {
                            "exact"
                        } else if c.agrees {
                            "within one digit"
                        } else {
                            "DISAGREES"
                        }
                    );
                }
                if !bad.is_empty() {
                    bail!(
                        "{} of {} rows disagree with the paper",
                        bad.len(),
                        checks.len()
                    );
                }
            }
            let (md, summary) = train::tables::render(&pretrained, reference.as_deref())?;
            let out = out.unwrap_or_else(|| repo_root().join("docs/paper-tables.md"));
            train::run::write_atomic(&out, md.as_bytes())?;
            println!(
                "wrote {} ({} of {} rows with a policy; short of the paper with its recipe: {}; \
                 beaten by a recipe of our own: {}; still short: {})",
                out.display(),
                summary.rows_filled,
                summary.rows,
                summary.short.len(),
                summary.closed.len(),
                if summary.still_short().is_empty() {
                    "none".into()
                } else {
                    summary
                        .still_short()
                        .iter()
                        .map(|s| s.as_str())
                        .collect::<Vec<_>>()
                        .join("; ")
                }
            );
        }
        Some(Command::Plot { run_dir, out }) => {
            let svg = train::plot_run(&run_dir)?;
            let out = out.unwrap_or_else(|| run_dir.join("success_rate.svg"));
            train::run::write_atomic(&out, svg.as_bytes())?;
            println!("wrote {}", out.display());
        }
    }
    Ok(())
}

/// `train pairs`: straight-line IK and every given policy on the same E3 pairs.
fn pairs(robot: &str, dirs: Vec<PathBuf>, episodes: usize, seed: u64, json: bool) -> Result<()> {
    use train::obstacles;
    let root = repo_root();
    let dirs = if dirs.is_empty() {
        obstacles::default_dirs(&root.join("pretrained"), &root.join("runs/zoo"), robot)
    } else {
        dirs
    };
    let rows = obstacles::judge(robot, &dirs, episodes, seed, &root)?;
    if json {
        let v: Vec<serde_json::Value> = rows
            .iter()
            .map(|r| serde_json::json!({ "planner": r.label, "dir": r.dir, "metrics": r.metrics }))
            .collect();
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "robot": robot, "episodes": episodes, "first_seed": seed, "rows": v
            }))?
        );
        return Ok(());
    }
    println!(
        "{robot}: {episodes} E3 pairs (seeds {seed}…), swept collision checks for every planner\n"
    );
    print!("{}", obstacles::robot_table(&rows));
    Ok(())
}

/// `train obstacles`: every robot's E3 table into one document.
fn obstacles_doc(episodes: usize, seed: u64, out: Option<PathBuf>) -> Result<()> {
    use train::obstacles;
    let root = repo_root();
    let mut tables = Vec::new();
    for id in robots::BUILTIN {
        let name = robots::builtin(id)
            .map(|p| p.spec.name.clone())
            .unwrap_or_else(|_| id.to_owned());
        let dirs = obstacles::default_dirs(&root.join("pretrained"), &root.join("runs/zoo"), id);
        let started = std::time::Instant::now();
        let rows = obstacles::judge(id, &dirs, episodes, seed, &root)?;
        eprintln!(
            "{id}: {} planners on {episodes} pairs in {:.1} s",
            rows.len(),
            started.elapsed().as_secs_f64()
        );
        tables.push((id.to_owned(), name, rows));
    }
    let out = out.unwrap_or_else(|| root.join("docs/e3-evaluation.md"));
    train::run::write_atomic(
        &out,
        obstacles::document(&tables, episodes, seed).as_bytes(),
    )?;
    println!("wrote {}", out.display());
    Ok(())
}
