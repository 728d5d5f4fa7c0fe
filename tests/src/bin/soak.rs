//! `cargo xtask soak [--steps N] [--seed S]`: the soak of every robot × E1/E2/E3 × the paper's and
//! the safe configuration, N steps each (default 10^7 in all), with the figures it prints.

use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mut total, mut seed) = (10_000_000u64, 1u64);
    while let Some(a) = args.next() {
        let value = args
            .next()
            .and_then(|v| v.replace('_', "").parse::<u64>().ok());
        match (a.as_str(), value) {
            ("--steps", Some(v)) => total = v,
            ("--seed", Some(v)) => seed = v,
            _ => {
                eprintln!("usage: soak [--steps N] [--seed S]");
                return ExitCode::from(2);
            }
        }
    }
    let combos = 6 * 3 * 2;
    let each = total.div_ceil(combos);
    let start = Instant::now();
    let results = match reachlab_tests::soak::soak_all(each, seed) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("soak: {e}");
            return ExitCode::FAILURE;
        }
    };
    let mut all = reachlab_tests::soak::SoakReport::default();
    println!("| env | steps | refused actions | resets | setter calls | violations |");
    println!("|---|---|---|---|---|---|");
    for (name, r) in results {
        println!(
            "| {name} | {} | {} | {} | {} | {} |",
            r.steps, r.refused_actions, r.resets, r.setter_calls, r.violations
        );
        all.absorb(r);
    }
    let secs = start.elapsed().as_secs_f64();
    println!(
        "\nsoak (seed {seed}): {} steps, {} refused actions, {} resets, {} setter calls in {secs:.0} s \
         ({:.0} steps/s with the checks); {} violated invariants, 0 panics (a panic aborts this command)",
        all.steps,
        all.refused_actions,
        all.resets,
        all.setter_calls,
        all.steps as f64 / secs,
        all.violations
    );
    for m in &all.messages {
        println!("  violation: {m}");
    }
    if all.violations == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
