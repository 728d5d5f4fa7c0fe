//! One point of the search for the `fast` preset: trains UR3 E1 with a preset and overrides,
//! evaluates the exported policy greedily on the paper's 100 seeded targets (seeds 1000–1099)
//! every `--every` steps, and prints when it first reaches a success rate of 0.98, with the
//! wall time of training alone (evaluations excluded).
//!
//! ```text
//! cargo run -p session --release --example fast_search -- [--algo td3] [--her] [--preset fast]
//!     [--robot ur3] [--env e1] [--seed 0] [--every 500] [--all] [key=value]...
//! ```
//!
//! `--all` goes on to `total_timesteps` (evaluating every `--every` steps) and prints the last
//! evaluation too.

use std::time::Instant;

use burn::tensor::Device;
use session::{Session, SessionSpec};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let mut all = false;
    let (mut algo, mut her, mut preset, mut robot, mut env, mut seed, mut every) = (
        "td3".to_owned(),
        false,
        "fast".to_owned(),
        "ur3".to_owned(),
        "e1".to_owned(),
        0u64,
        500u64,
    );
    let mut overrides = toml::Table::new();
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "--algo" => algo = value()?,
            "--her" => her = true,
            "--all" => all = true,
            "--preset" => preset = value()?,
            "--robot" => robot = value()?,
            "--env" => env = value()?,
            "--seed" => seed = value()?.parse()?,
            "--every" => every = value()?.parse()?,
            kv => {
                let (k, v) = kv.split_once('=').ok_or(format!("not key=value: {kv}"))?;
                let doc: toml::Table = toml::from_str(&format!("v = {v}"))?;
                overrides.insert(k.to_owned(), doc["v"].clone());
            }
        }
    }
    let spec = SessionSpec {
        env: env::EnvDescriptor::paper(&robot, env.parse()?),
        algo,
        her,
        preset,
        overrides,
        seed,
    };
    let label = spec.command();
    let device = Device::flex();
    let mut session = Session::new(spec, &device.clone().autodiff())?;
    let mut training = 0.0f64;
    let mut reached = false;
    loop {
        let t = Instant::now();
        session.run(every)?;
        training += t.elapsed().as_secs_f64();
        let e = session.evaluate(100, 1000, &device)?;
        let p = session.progress();
        println!(
            "{:>6} steps {:>6.1} s  greedy {:.2}  {:.2} mm  rollout {:.2}",
            p.timesteps,
            training,
            e.metrics.success_rate,
            1000.0 * e.metrics.mean_abs_position_error,
            p.success_rate.unwrap_or(f32::NAN)
        );
        if e.metrics.success_rate >= 0.98 && !std::mem::replace(&mut reached, true) {
            println!(
                "REACHED {} steps {:.1} s {:.0} steps/s | {label}",
                p.timesteps,
                training,
                p.timesteps as f64 / training
            );
            if !all {
                return Ok(());
            }
        }
        if p.finished {
            if !reached {
                println!("MISSED {} steps {training:.1} s | {label}", p.timesteps);
            }
            println!(
                "FINAL {} steps greedy {:.2} {:.2} mm",
                p.timesteps,
                e.metrics.success_rate,
                1000.0 * e.metrics.mean_abs_position_error
            );
            return Ok(());
        }
    }
}
