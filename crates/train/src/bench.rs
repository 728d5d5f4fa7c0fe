//! `train bench`: the learning side's figures (a benchmark: it prints, it asserts nothing).
//!
//! - milliseconds per gradient update of TD3, DDPG and SAC (the paper's 3 × 256 networks, batch
//!   256) on burn's flex CPU backend, next to the same machine's matmul throughput measured in the
//!   same run (so the figure can be read against the hardware of the day);
//! - whole-training throughput (environment steps per second, updates included);
//! - the wall time until the 100-episode success rate first reaches 0.98 (UR3, E1, TD3);
//! - `--fast`: the `fast` preset (training in the tab) on every robot in E1 and E2, through
//!   the same `session` code the page's worker runs: steps per second, and the steps and wall
//!   time until the greedy success rate on the paper's 100 seeded targets first reaches 0.98.

use std::time::Instant;

use anyhow::Result;
use burn::tensor::{Device, Tensor, TensorData};
use env::ReachEnv;
use rl::{Agent, Algo, AlgoConfig, Batch, Trainer};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// GFLOP/s of an `n × n · n × n` matmul on flex (median of repeats).
fn matmul_gflops(n: usize) -> f64 {
    let device = Device::flex();
    let a = Tensor::<2>::from_data(TensorData::new(vec![0.5f32; n * n], [n, n]), &device);
    let b = Tensor::<2>::from_data(TensorData::new(vec![0.25f32; n * n], [n, n]), &device);
    let reps = (2_000_000_000 / (2 * n * n * n)).clamp(5, 2000);
    let mut times = Vec::new();
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..reps {
            let c = a.clone().matmul(b.clone());
            let _ = c.into_data();
        }
        times.push(t.elapsed().as_secs_f64() / reps as f64);
    }
    2.0 * (n * n * n) as f64 / median(times) / 1e9
}

/// Floating-point operations of one update (multiply-adds × 2), for the paper's networks: a
/// forward pass costs one unit, a backward pass two (weight and input gradients) or one (input
/// gradients only, through a critic held fixed in the actor loss).
fn update_flops(algo: Algo, batch: usize) -> f64 {
    let mlp =
        |inp: usize, out: usize| -> f64 { (inp * 256 + 256 * 256 * 2 + 256 * out) as f64 * 2.0 };
    let (actor, critic) = (mlp(12, 3), mlp(15, 1));
    let b = batch as f64;
    // The actor step: actor forward + backward, critic forward + input-gradient backward.
    let actor_step = 3.0 * actor + 2.0 * critic;
    match algo {
        // target actor + 2 target critics + 2 critics (forward + backward), half an actor step.
        Algo::Td3 => b * (actor + 2.0 * critic + 2.0 * 3.0 * critic + 0.5 * actor_step),
        Algo::Ddpg => b * (actor + critic + 3.0 * critic + actor_step),
        // actor sample (forward + backward) + next actor + 2 target critics + 2 critics
        // (forward + backward) + 2 critics on π (forward + input-gradient backward).
        Algo::Sac => {
            b * (3.0 * actor + actor + 2.0 * critic + 2.0 * 3.0 * critic + 2.0 * 2.0 * critic)
        }
    }
}

fn update_ms(algo: Algo) -> Result<(f64, f64)> {
    let config = AlgoConfig::preset("paper-code", algo, false)?;
    let device = Device::flex().autodiff();
    let mut rng: rand::rngs::Xoshiro256PlusPlus = rand::SeedableRng::seed_from_u64(0);
    let mut agent = Agent::new(&config, 12, 3, &device, &mut rng);
    let n = config.batch_size;
    let batch = Batch {
        obs: (0..12 * n).map(|j| ((j * 31) % 17) as f32 * 0.05).collect(),
        actions: (0..3 * n)
            .map(|j| ((j * 7) % 11) as f32 * 0.1 - 0.5)
            .collect(),
        rewards: vec![-0.3; n],
        next_obs: (0..12 * n).map(|j| ((j * 13) % 19) as f32 * 0.05).collect(),
        not_done: vec![1.0; n],
        size: n,
    };
    for _ in 0..10 {
        agent.update(&batch, &mut rng)?;
    }
    let mut times = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..20 {
            agent.update(&batch, &mut rng)?;
        }
        times.push(t.elapsed().as_secs_f64() * 1e3 / 20.0);
    }
    let ms = median(times);
    Ok((ms, update_flops(algo, n) / (ms / 1e3) / 1e9))
}

/// Runs the benchmark and prints a markdown table.
///
/// # Errors
/// Environment or learner failures.
pub fn run(quick: bool) -> Result<()> {
    println!("## Learning (burn 0.22.1, flex CPU backend, simd + x86-v4, one thread)\n");
    // The machine's speed drifts (a shared VM): the matmul rates are measured before and after
    // the updates, and the update is read against the larger-matrix rate (the kernel's best).
    let (g256, g1024) = (matmul_gflops(256), matmul_gflops(1024));
    let mut rows = Vec::new();
    for algo in [Algo::Td3, Algo::Ddpg, Algo::Sac] {
        rows.push((algo, update_ms(algo)?));
    }
    let (g256b, g1024b) = (matmul_gflops(256), matmul_gflops(1024));
    let peak = 0.5 * (g1024 + g1024b);
    println!(
        "matmul on flex in this run (before / after the updates): 256³ {g256:.1} / {g256b:.1} GFLOP/s, \
         1024³ {g1024:.1} / {g1024b:.1} GFLOP/s\n"
    );
    println!(
        "| algorithm | ms per update (paper nets, batch 256) | GFLOP/s in the update | share of the 1024³ matmul rate |"
    );
    println!("|---|---|---|---|");
    for (algo, (ms, gflops)) in rows {
        println!(
            "| {algo} | {ms:.2} | {gflops:.1} | {:.0} % |",
            100.0 * gflops / peak
        );
    }

    // Whole training: steps per second, and the wall time to a 0.98 success rate.
    let budget = if quick { 3_000 } else { 40_000 };
    let mut overrides = toml::Table::new();
    overrides.insert("total_timesteps".into(), toml::Value::Integer(budget));
    let config = AlgoConfig::resolve(rl::config::PAPER_CODE, Algo::Td3, false, &overrides)?;
    let env = ReachEnv::builtin("ur3", env::ReachConfig::paper(robots::EnvId::E1))?;
    let mut trainer = Trainer::new(env, config, 0, &Device::flex().autodiff())?;
    let start = Instant::now();
    let mut reached = None;
    while trainer.num_timesteps() < budget as u64 {
        let outcome = trainer.step()?;
        if outcome.episode.is_some() {
            let s = trainer.stats();
            if reached.is_none() && s.episodes >= 100 && s.success_rate >= 0.98 {
                reached = Some((s.timesteps, start.elapsed().as_secs_f64()));
                if !quick {
                    break;
                }
            }
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    println!(
        "\nUR3 E1 TD3 (paper-code, seed 0): {:.1} environment steps/s over {} steps (updates included)",
        trainer.num_timesteps() as f64 / elapsed,
        trainer.num_timesteps()
    );
    match reached {
        Some((steps, secs)) => println!(
            "first 100-episode success rate ≥ 0.98 after {steps} steps, {secs:.1} s of wall time"
        ),
        None => println!("the success rate did not reach 0.98 within {budget} steps"),
    }
    Ok(())
}

/// The `fast` preset on every robot in E1 and E2 (TD3, seed 0): steps/s of training alone, the
/// first evaluation (every 1,000 steps, greedy, seeds 1000–1099) at a success rate ≥ 0.98, and
/// the last one.
///
/// `only` (`ur3/e1`) picks one robot and environment; `json` prints a JSON line per run.
///
/// # Errors
/// An unknown `only`, or a run that fails.
pub fn fast(only: Option<&str>, json: bool) -> Result<()> {
    if !json {
        println!(
            "## The `fast` preset (TD3, seed 0, 12,000 steps; greedy evaluation every 1,000 steps on seeds 1000-1099)\n"
        );
        println!(
            "| robot | env | steps/s (training) | first at ≥ 0.98: steps, wall time | at 12,000: success, error mm |"
        );
        println!("|---|---|---|---|---|");
    }
    let device = Device::flex();
    let mut ran = 0;
    for env_id in [robots::EnvId::E1, robots::EnvId::E2] {
        for robot in robots::BUILTIN {
            if only.is_some_and(|o| o != format!("{robot}/{env_id}")) {
                continue;
            }
            ran += 1;
            let spec = session::SessionSpec {
                env: env::EnvDescriptor::paper(robot, env_id),
                algo: "td3".into(),
                her: false,
                preset: "fast".into(),
                overrides: toml::Table::new(),
                seed: 0,
            };
            let mut s = session::Session::new(spec, &device.clone().autodiff())?;
            let (mut training, mut first, mut last) = (0.0f64, None, None);
            while !s.finished() {
                let t = Instant::now();
                s.run(1000)?;
                training += t.elapsed().as_secs_f64();
                let e = s.evaluate(100, 1000, &device)?;
                if first.is_none() && e.metrics.success_rate >= 0.98 {
                    first = Some((e.timesteps, training));
                }
                last = Some(e);
            }
            let steps = s.progress().timesteps;
            if json {
                let line = serde_json::json!({
                    "robot": robot, "env": env_id.as_str(), "steps_per_s": steps as f64 / training,
                    "first_steps": first.map(|f| f.0), "first_s": first.map(|f| f.1),
                    "success_rate": last.as_ref().map(|e| e.metrics.success_rate),
                    "mean_abs_position_error": last.as_ref().map(|e| e.metrics.mean_abs_position_error),
                });
                println!("{line}");
                continue;
            }
            let first = first.map_or("not reached".to_owned(), |(t, secs)| {
                format!("{t}, {secs:.1} s")
            });
            let last = last.map_or("-".to_owned(), |e| {
                format!(
                    "{:.2}, {:.2}",
                    e.metrics.success_rate,
                    1000.0 * e.metrics.mean_abs_position_error
                )
            });
            println!(
                "| {robot} | {env_id} | {:.0} | {first} | {last} |",
                steps as f64 / training
            );
        }
    }
    if ran == 0 {
        anyhow::bail!(
            "--only {}: not a built-in robot and environment (e.g. ur3/e1)",
            only.unwrap_or_default()
        );
    }
    Ok(())
}
