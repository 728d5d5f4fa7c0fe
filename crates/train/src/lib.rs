//! reachlab's trainer, as a library behind the `train` binary: run settings, the training loop
//! with its run directory, the paper's evaluation recipe, export to `pretrained/`, plots.

pub mod bench;
pub mod compare;
pub mod custom;
pub mod evaluate;
pub mod metrics;
pub mod obstacles;
pub mod onnx;
pub mod paper;
pub mod plot;
pub mod run;
pub mod settings;
pub mod sweep;
pub mod tables;

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::metrics::{LogMetrics, PolicyMetrics};
use crate::run::write_atomic;

/// The reference folder (`REACHLAB_REFERENCE_DIR`, default `../shared/reference` beside the
/// repository), if it exists.
pub fn reference_dir() -> Option<PathBuf> {
    let dir = std::env::var("REACHLAB_REFERENCE_DIR").map_or_else(
        |_| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/reference"),
        PathBuf::from,
    );
    dir.is_dir().then_some(dir)
}

/// The paper's training curve for a run, if the reference folder has it.
pub fn paper_curve(env: &str, algo_name: &str, robot: &str) -> Option<PathBuf> {
    let path = reference_dir()?
        .join("seed_curves")
        .join(format!("{env}__{algo_name}__{robot}.csv"));
    path.is_file().then_some(path)
}

/// The success-rate plot of a run (and the paper's curve when available).
///
/// # Errors
/// An unreadable log.
pub fn plot_run(run_dir: &Path) -> Result<String> {
    let record = run::read_record(&run_dir.join("run.toml"))?;
    let s = &record.settings;
    let mut curves = vec![plot::Curve {
        label: format!("reachlab {}", s.algo_name()),
        rows: metrics::read_log(&run_dir.join("progress.csv"))?,
        color: "#1f6feb".into(),
        dashed: false,
    }];
    if let Some(paper) = paper_curve(&s.env, &s.algo_name(), &s.robot) {
        curves.push(plot::Curve {
            label: "the paper's run".into(),
            rows: metrics::read_log(&paper)?,
            color: "#888".into(),
            dashed: true,
        });
    }
    Ok(plot::success_svg(
        &format!(
            "{} {} {}",
            s.robot,
            s.env.to_uppercase(),
            s.algo_name().to_uppercase()
        ),
        &curves,
    ))
}

/// First target seed of the export's wider evaluation (disjoint from the default 1000…1099).
pub const WIDE_EVAL_FIRST_SEED: u64 = 100_000;

/// Exports a run's trained actor to `out` (by default `pretrained/<robot>/<env>/<algo>/`):
/// weights, a `policy.json` with everything inference needs and the evaluation figures, the
/// run's settings and log, its success-rate plot and a README with the provenance.
///
/// # Errors
/// A run without a model, I/O failures.
pub fn export(
    run_dir: &Path,
    out: &Path,
    episodes: usize,
    seed: u64,
) -> Result<(PolicyMetrics, LogMetrics)> {
    let record = run::read_record(&run_dir.join("run.toml"))?;
    let (policy, mut env, settings) = evaluate::load(run_dir)?;
    let (figures, runs) = evaluate::evaluate(&policy, &mut env, episodes, seed)?;
    // The paper's 100 targets leave the position error a standard error of about 0.25 mm; ten
    // times as many, on other seeds, show how much of a difference to the paper is sampling.
    let (wide_episodes, wide_seed) = (10 * episodes, WIDE_EVAL_FIRST_SEED);
    let (wide, wide_runs) = evaluate::evaluate(&policy, &mut env, wide_episodes, wide_seed)?;
    let rows = metrics::read_log(&run_dir.join("progress.csv"))?;
    let log = metrics::log_metrics(&rows, metrics::threshold(&settings.env));
    fs::create_dir_all(out)?;
    // A custom robot travels with its policy: its URDF and spec in `robot/`.
    if let Some(robot) = custom::from_dir(run_dir)? {
        robot.save(out)?;
    }
    let algo = settings.algo_name();
    let mut meta = policy.meta().clone();
    // The command from the run's settings (models written before it carried the overrides, a
    // longer `total_timesteps` among them, named only the defaults' command).
    // A robot of your own is named by the URDF exported beside the policy.
    let urdf = custom::command_path(out)?;
    meta.recipe["command"] = record.settings.command_with_urdf(urdf.as_deref()).into();
    meta.evaluation = serde_json::json!({
        "random_targets": {
            "episodes": episodes,
            "first_seed": seed,
            "metrics": figures,
            "interval95": eval::intervals95(&runs),
            "recipe": "paper Tables 5-6: success rate; reward, length and position error summed over successful episodes / episodes",
            "paper": paper::tables_5_6(&settings.env, &algo, &settings.robot),
        },
        "random_targets_wide": {
            "episodes": wide_episodes,
            "first_seed": wide_seed,
            "metrics": wide,
            "interval95": eval::intervals95(&wide_runs),
        },
        "training_log": {
            "metrics": log,
            "recipe": "paper Tables 1-4: share of log rows (every 10 episodes, last-100 means) at or above 0.98 (E1) / 0.80 (E2); means from the first such row on",
            "paper": paper::tables_1_4(&settings.env, &algo, &settings.robot),
        },
    });
    let weights_path = evaluate::policy_dir(run_dir)
        .context("model")?
        .join(&meta.weights);
    let weights = run::read_capped(&weights_path, evaluate::MAX_POLICY_FILE_BYTES)?;
    // (Models written before policy.json recorded it get their digest here.)
    meta.weights_sha256 = Some(policy::weights_sha256(&weights));
    write_atomic(&out.join(&meta.weights), &weights)?;
    write_atomic(
        &out.join("policy.json"),
        serde_json::to_string_pretty(&meta)?.as_bytes(),
    )?;
    fs::copy(run_dir.join("run.toml"), out.join("run.toml"))?;
    fs::copy(run_dir.join("progress.csv"), out.join("progress.csv"))?;
    if let Ok(svg) = plot_run(run_dir) {
        write_atomic(&out.join("success_rate.svg"), svg.as_bytes())?;
    }
    let paper56 = paper::tables_5_6(&settings.env, &algo, &settings.robot);
    let paper14 = paper::tables_1_4(&settings.env, &algo, &settings.robot);
    let fmt = |v: Option<f64>, p: usize| v.map_or("–".to_owned(), |x| format!("{x:.p$}"));
    let readme = format!(
        "# {robot} {env} {algo}\n\n\
         Trained by reachlab `{version}` at commit `{commit}` with\n\n\
         ```sh\n{command}\n```\n\n\
         (preset `{preset}`, seed {seed}, {steps} environment steps; the full settings are in\n\
         `run.toml`, the training log in `progress.csv`, the curve in `success_rate.svg`).\n\n\
         ## Evaluation ({episodes} random targets, seeds {seed0}…)\n\n\
         | metric | reachlab | the paper | reachlab, {wide_episodes} other targets (seeds {wide_seed}…) |\n|---|---|---|---|\n\
         | success rate | {sr:.3} | {psr} | {wsr:.3} |\n\
         | mean reward | {rew:.3} | {prew} | {wrew:.3} |\n\
         | mean episode length | {len:.2} | {plen} | {wlen:.2} |\n\
         | mean abs. position error | {ape:.4} m | {pape} | {wape:.4} m |\n\n\
         ## Training log (the paper's Tables 1–4 recipe)\n\n\
         | metric | reachlab | the paper |\n|---|---|---|\n\
         | % successful targets (rows ≥ {thr}) | {pst:.2} | {ppst} |\n\
         | mean reward from the first such row | {lrew} | {plrew} |\n\
         | mean episode length from the first such row | {llen} | {pllen} |\n\
         | first timestep at the threshold | {first} | |\n\n\
         Regenerate: `cargo run -p train --release -- export <run dir> --out <this folder>`.\n",
        robot = settings.robot,
        env = settings.env.to_uppercase(),
        algo = algo.to_uppercase(),
        version = record.version,
        commit = record.git_commit,
        command = meta.recipe["command"].as_str().unwrap_or(""),
        preset = settings.preset,
        seed = record.settings.seed,
        steps = meta.recipe["timesteps"],
        episodes = episodes,
        seed0 = seed,
        sr = figures.success_rate,
        rew = figures.mean_reward,
        len = figures.mean_episode_length,
        ape = figures.mean_abs_position_error,
        wsr = wide.success_rate,
        wrew = wide.mean_reward,
        wlen = wide.mean_episode_length,
        wape = wide.mean_abs_position_error,
        psr = fmt(paper56.map(|p| p[0]), 3),
        prew = fmt(paper56.map(|p| p[1]), 3),
        plen = fmt(paper56.map(|p| p[2]), 2),
        pape = paper56.map_or("–".into(), |p| format!("{:.4} m", p[3])),
        thr = log.threshold,
        pst = log.percentage_successful_targets,
        ppst = fmt(paper14.map(|p| p[0]), 2),
        lrew = fmt(log.mean_reward, 3),
        plrew = fmt(paper14.map(|p| p[1]), 3),
        llen = fmt(log.mean_episode_length, 3),
        pllen = fmt(paper14.map(|p| p[2]), 3),
        first = log
            .first_timestep_at_threshold
            .map_or("–".into(), |t| t.to_string()),
    );
    write_atomic(&out.join("README.md"), readme.as_bytes())?;
    Ok((figures, log))
}
