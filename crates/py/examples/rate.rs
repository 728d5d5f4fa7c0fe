//! Steps per second of the Rust env alone, with the actions `bench.py` gives the Python env
//! (uniform in [-1, 1], a reset whenever an episode ends): the baseline of the Python figures.
//!
//! `cargo run --release -p reachlab-py --example rate -- [ROBOT] [ENV] [STEPS]`

use std::error::Error;
use std::time::Instant;

use env::EnvDescriptor;
use reachlab_py::SplitMix64;
use robots::EnvId;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let robot = args.next().unwrap_or_else(|| "ur3".into());
    let env_id = EnvId::new(&args.next().unwrap_or_else(|| "e1".into()))?;
    let steps: usize = args.next().map_or(Ok(200_000), |s| s.parse())?;
    let mut env = EnvDescriptor::paper(&robot, env_id).build()?;
    let mut rng = SplitMix64(1);
    env.reset(Some(0))?;
    let start = Instant::now();
    for _ in 0..steps {
        let a: [f32; 3] = core::array::from_fn(|_| rng.uniform());
        if env.step(&a)?.done() {
            env.reset(None)?;
        }
    }
    let rate = steps as f64 / start.elapsed().as_secs_f64();
    println!("rust {robot} {env_id}: {rate:.0} steps/s");
    Ok(())
}
