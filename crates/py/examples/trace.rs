//! Writes seeded episodes of the Rust env, bit for bit, for every built-in robot × environment:
//! the Python tests replay them through the wheel and require the same bits.
//!
//! `cargo run -p reachlab-py --example trace -- OUT.json [STEPS]`

use std::error::Error;

use env::EnvDescriptor;
use robots::EnvId;

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().ok_or("usage: trace OUT.json [STEPS]")?;
    let steps: usize = args.next().map_or(Ok(300), |s| s.parse())?;
    let mut traces = Vec::new();
    for robot in robots::BUILTIN {
        for env in robots::builtin(robot)?.spec.envs() {
            let d = EnvDescriptor::paper(robot, env.id);
            traces.push(reachlab_py::trace(&d, 11, steps)?);
        }
    }
    // The safe options too (swept checks, refused steps stay), on one robot.
    let mut safe = EnvDescriptor::paper("ur3", EnvId::new("e2")?);
    safe.options.swept_collision_check = true;
    safe.options.keep_state_on_rejection = true;
    traces.push(reachlab_py::trace(&safe, 12, steps)?);
    std::fs::write(&out, serde_json::to_string(&traces)?)?;
    eprintln!("{} traces of {steps} steps in {out}", traces.len());
    Ok(())
}
