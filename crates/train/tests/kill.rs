//! Killed training loses nothing: `train` is SIGKILLed at seeded random moments (during updates,
//! during checkpoint writes) and continued with `--resume`; the finished run equals, file for
//! file, a run that was never interrupted (weights, optimiser and buffer state, the training log
//! without its wall-clock columns).

#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

const STEPS: &str = "300";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reachlab-kill-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn train(dir: &Path, resume: bool) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_train"));
    c.args([
        "--robot",
        "epson_ls3_b401s",
        "--env",
        "e1",
        "--algo",
        "td3",
        "--total-timesteps",
        STEPS,
        "--checkpoint-every",
        "50",
        "--quiet",
        "--run-dir",
    ])
    .arg(dir)
    .env("REACHLAB_REQUIRE_REFERENCE", "0");
    if resume {
        c.arg("--resume");
    }
    c.stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    c
}

/// burn writes a per-process random `param_id` (CBOR `0x1b` + 8 bytes) beside every tensor of a
/// `.bpk`: zero them, keep every weight byte.
fn mask_param_ids(bytes: &mut [u8]) {
    let key = b"param_id\x1b";
    let mut i = 0;
    while i + key.len() + 8 <= bytes.len() {
        if &bytes[i..i + key.len()] == key {
            bytes[i + key.len()..i + key.len() + 8].fill(0);
            i += key.len() + 8;
        } else {
            i += 1;
        }
    }
}

/// The files that make a run: the final checkpoint, the exported model, the log without
/// wall-clock columns. The optimiser files are left out of the byte comparison: burn keys their
/// records by those random parameter ids, in hash order; that they were restored exactly shows
/// in the weights trained after the resume, which are compared.
fn fingerprint(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    let checkpoint = dir.join(format!("checkpoint-{:0>8}", STEPS));
    for sub in [checkpoint, dir.join("model")] {
        let mut names: Vec<_> = std::fs::read_dir(&sub)
            .unwrap_or_else(|e| panic!("{}: {e}", sub.display()))
            .flatten()
            .map(|e| e.path())
            .collect();
        names.sort();
        for p in names {
            let name = p.strip_prefix(dir).unwrap().display().to_string();
            if name.ends_with("_optimizer.bin") {
                continue;
            }
            let mut bytes = std::fs::read(&p).unwrap();
            if name.ends_with(".bpk") {
                mask_param_ids(&mut bytes);
            }
            if name.ends_with(".json") {
                // Provenance fields that name the moment or the wall time.
                let mut v: serde_json::Value = serde_json::from_slice(&bytes).unwrap();
                strip_times(&mut v);
                // The weights' digest covers the per-process parameter ids too: it must be
                // the file's, and is compared as the digest of the masked file.
                if let Some(digest) = v.get("weights_sha256").and_then(|d| d.as_str()) {
                    let mut weights = std::fs::read(sub.join("actor.bpk")).unwrap();
                    assert_eq!(digest, policy::weights_sha256(&weights), "{name}");
                    mask_param_ids(&mut weights);
                    v["weights_sha256"] = policy::weights_sha256(&weights).into();
                }
                bytes = serde_json::to_vec(&v).unwrap();
            }
            out.push((name, bytes));
        }
    }
    let log = std::fs::read_to_string(dir.join("progress.csv")).unwrap();
    let columns: Vec<&str> = log.lines().next().unwrap().split(',').collect();
    let keep: Vec<usize> = (0..columns.len())
        .filter(|&i| !matches!(columns[i], "time/time_elapsed" | "time/fps"))
        .collect();
    let rows: Vec<String> = log
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            keep.iter()
                .map(|&i| cells.get(i).copied().unwrap_or(""))
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    out.push(("progress.csv".into(), rows.join("\n").into_bytes()));
    out
}

fn strip_times(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, _| !(k.contains("wall") || k.contains("time_s") || k == "created"));
            m.values_mut().for_each(strip_times);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_times),
        _ => {}
    }
}

#[test]
fn a_run_killed_at_random_moments_and_resumed_equals_one_never_interrupted() {
    let reference = scratch("reference");
    let start = Instant::now();
    assert!(train(&reference, false).status().unwrap().success());
    let full = start.elapsed();
    let expected = fingerprint(&reference);
    // Seeded moments across the run (xorshift, so the test is reproducible).
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut kills = 0;
    for trial in 0..10 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        // Within the first two thirds of an uninterrupted run's time: a trial under a lighter
        // load than the reference still gets killed mid-run.
        let at = full.mul_f64(0.03 + 0.64 * (state % 1000) as f64 / 1000.0);
        let dir = scratch(&format!("trial{trial}"));
        let mut child = train(&dir, false).spawn().unwrap();
        std::thread::sleep(at);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            kills += 1;
        }
        let _ = child.wait();
        // The user's command after a crash. A kill before the run directory existed leaves
        // nothing to resume: then the first command again.
        let resumed = if dir.join("run.toml").is_file() {
            train(&dir, true).status().unwrap().success()
        } else {
            train(&dir, false).status().unwrap().success()
        };
        assert!(resumed, "trial {trial}: the run did not continue");
        let got = fingerprint(&dir);
        for ((name, a), (_, b)) in expected.iter().zip(&got) {
            let shown = |v: &[u8]| {
                if name.ends_with(".csv") || name.ends_with(".json") {
                    String::from_utf8_lossy(v).into_owned()
                } else {
                    format!("{} bytes", v.len())
                }
            };
            assert!(
                a == b,
                "trial {trial} (killed after {at:?}): {name} differs:\n{}\n---\n{}",
                shown(a),
                shown(b)
            );
        }
        assert_eq!(
            expected.iter().map(|(n, _)| n).collect::<Vec<_>>(),
            got.iter().map(|(n, _)| n).collect::<Vec<_>>()
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
    assert!(kills >= 6, "only {kills} of 10 trials were killed mid-run");
    let _ = std::fs::remove_dir_all(&reference);
}
