//! `cargo xtask fuzz [--execs N] [--seed S] [--target NAME]`: N mutants per target (default
//! 2 × 10^6: 1.8 × 10^7 in all), or of the targets whose name contains NAME; every input is timed and its peak allocation counted. An input that panics, takes
//! longer than `MAX_INPUT_SECONDS` or holds more than `MAX_INPUT_BYTES` is written to
//! `tests/fuzz_findings/<target>-<k>.bin` and fails the run.

// The counting allocator below is the one use of `unsafe`: `GlobalAlloc` is an unsafe trait.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::process::ExitCode;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::time::Instant;

use reachlab_tests::fuzz::{MAX_INPUT_BYTES, MAX_INPUT_SECONDS, Meter};

/// The system allocator, counting the bytes allocated now and their peak.
struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

fn grew(by: usize) {
    let now = CURRENT.fetch_add(by, Relaxed) + by;
    PEAK.fetch_max(now, Relaxed);
}

// SAFETY: every call is forwarded to `System` with the same arguments; only counters change.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract is `System::alloc`'s.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as `alloc`.
        let p = unsafe { System.alloc_zeroed(layout) };
        if !p.is_null() {
            grew(layout.size());
        }
        p
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by this allocator (so by `System`) with `layout`.
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Relaxed);
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: as `dealloc`, and `new_size` is the caller's to check.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                grew(new_size - layout.size());
            } else {
                CURRENT.fetch_sub(layout.size() - new_size, Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let (mut execs, mut seed, mut only) = (2_000_000u64, 1u64, None::<String>);
    let mut replay = None::<String>;
    while let Some(a) = args.next() {
        let raw = args.next();
        let value = raw
            .as_deref()
            .and_then(|v| v.replace('_', "").parse::<u64>().ok());
        match (a.as_str(), value, raw) {
            ("--execs", Some(v), _) => execs = v,
            ("--seed", Some(v), _) => seed = v,
            ("--target", _, Some(name)) => only = Some(name),
            ("--replay", _, Some(file)) => replay = Some(file),
            _ => {
                eprintln!(
                    "usage: fuzz [--execs N] [--seed S] [--target NAME] [--replay FILE (with --target)]"
                );
                return ExitCode::from(2);
            }
        }
    }
    std::panic::set_hook(Box::new(|_| {}));
    let t0 = Instant::now();
    let meter = Meter {
        clock: || {
            static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
            START.get_or_init(Instant::now).elapsed().as_secs_f64()
        },
        reset_peak: || {
            let now = CURRENT.load(Relaxed);
            PEAK.store(now, Relaxed);
            now
        },
        peak: || PEAK.load(Relaxed),
    };
    let (mut total, mut findings_count) = (0u64, 0usize);
    let findings = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz_findings");
    println!(
        "budget per input: {MAX_INPUT_SECONDS} s, {} MiB allocated at once\n",
        MAX_INPUT_BYTES >> 20
    );
    println!(
        "| target | executions | accepted | crashes | over budget | slowest input, ms | largest input peak, MiB | s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    if let Some(file) = replay {
        // One input again (a finding), on the target named: its time, peak and verdict.
        let Some(target) = reachlab_tests::fuzz::targets()
            .into_iter()
            .find(|t| only.as_deref().is_some_and(|n| t.name.contains(n)))
        else {
            eprintln!("--replay needs --target NAME of one target");
            return ExitCode::from(2);
        };
        let Ok(input) = std::fs::read(&file) else {
            eprintln!("cannot read {file}");
            return ExitCode::from(2);
        };
        let name = target.name;
        let r = reachlab_tests::fuzz::fuzz(
            &reachlab_tests::fuzz::Target {
                seeds: vec![input],
                ..target
            },
            1,
            seed,
            Some(meter),
        );
        println!(
            "{file} on {name}: {} (accepted: {}), {:.1} ms, {:.1} MiB at most",
            if !r.crashes.is_empty() {
                "panicked"
            } else if !r.over_budget.is_empty() {
                "over budget"
            } else {
                "within budget"
            },
            r.accepted == 1,
            1e3 * r.slowest_s,
            r.largest_bytes as f64 / f64::from(1 << 20)
        );
        return ExitCode::SUCCESS;
    }
    let targets = reachlab_tests::fuzz::targets()
        .into_iter()
        .filter(|t| only.as_deref().is_none_or(|n| t.name.contains(n)));
    for target in targets {
        let start = Instant::now();
        let r = reachlab_tests::fuzz::fuzz(&target, execs, seed, Some(meter));
        println!(
            "| {} | {} | {:.1} % | {} | {} | {:.1} | {:.1} | {:.0} |",
            target.name,
            r.executions,
            100.0 * r.accepted as f64 / r.executions.max(1) as f64,
            r.crashes.len(),
            r.over_budget.len(),
            1e3 * r.slowest_s,
            r.largest_bytes as f64 / f64::from(1 << 20),
            start.elapsed().as_secs_f64()
        );
        let name = target.name.replace([' ', '.', '+'], "_");
        let kept = r
            .crashes
            .iter()
            .map(|input| (input, "panic".to_owned()))
            .chain(
                r.over_budget
                    .iter()
                    .map(|(input, took)| (input, took.clone())),
            );
        for (k, (input, why)) in kept.enumerate().take(20) {
            let _ = std::fs::create_dir_all(&findings);
            let _ = std::fs::write(findings.join(format!("{name}-{k}.bin")), input);
            println!("  finding {name}-{k}.bin: {why}");
        }
        total += r.executions;
        findings_count += r.crashes.len() + r.over_budget.len();
    }
    println!(
        "\nfuzz (seed {seed}): {total} executions, {findings_count} findings in {:.0} s",
        t0.elapsed().as_secs_f64()
    );
    if findings_count == 0 {
        ExitCode::SUCCESS
    } else {
        println!("findings in {}", findings.display());
        ExitCode::FAILURE
    }
}
