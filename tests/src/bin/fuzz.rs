//! `cargo xtask fuzz [--execs N] [--seed S]`: N mutants per target (default 2 × 10^6, 10^7 in
//! all); a panicking input is written to `tests/fuzz_findings/<target>-<k>.bin` and fails the run.

use std::process::ExitCode;
use std::time::Instant;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mut execs, mut seed) = (2_000_000u64, 1u64);
    while let Some(a) = args.next() {
        let value = args
            .next()
            .and_then(|v| v.replace('_', "").parse::<u64>().ok());
        match (a.as_str(), value) {
            ("--execs", Some(v)) => execs = v,
            ("--seed", Some(v)) => seed = v,
            _ => {
                eprintln!("usage: fuzz [--execs N] [--seed S]");
                return ExitCode::from(2);
            }
        }
    }
    std::panic::set_hook(Box::new(|_| {}));
    let t0 = Instant::now();
    let clock: fn() -> f64 = || {
        static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
        START.get_or_init(Instant::now).elapsed().as_secs_f64()
    };
    let (mut total, mut crashes) = (0u64, 0usize);
    let findings = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz_findings");
    println!("| target | executions | crashes | slowest input, ms | s |");
    println!("|---|---|---|---|---|");
    for target in reachlab_tests::fuzz::targets() {
        let start = Instant::now();
        let r = reachlab_tests::fuzz::fuzz(&target, execs, seed, Some(clock));
        println!(
            "| {} | {} | {} | {:.1} | {:.0} |",
            target.name,
            r.executions,
            r.crashes.len(),
            1e3 * r.slowest_s,
            start.elapsed().as_secs_f64()
        );
        for (k, input) in r.crashes.iter().enumerate().take(20) {
            let _ = std::fs::create_dir_all(&findings);
            let name = target.name.replace([' ', '.', '+'], "_");
            let _ = std::fs::write(findings.join(format!("{name}-{k}.bin")), input);
        }
        total += r.executions;
        crashes += r.crashes.len();
    }
    println!(
        "\nfuzz (seed {seed}): {total} executions, {crashes} crashes in {:.0} s",
        t0.elapsed().as_secs_f64()
    );
    if crashes == 0 {
        ExitCode::SUCCESS
    } else {
        println!("findings in {}", findings.display());
        ExitCode::FAILURE
    }
}
