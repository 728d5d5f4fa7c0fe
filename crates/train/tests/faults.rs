//! Faults of a run's files, put to the `train` binary: a run directory it cannot write (read-only,
//! a checkpoint path blocked), and every file of a checkpoint and of the exported policy
//! truncated, emptied, garbled or of the wrong shape. Each must end the command with a message
//! that names the file and the problem, never a panic, and leave the last good checkpoint
//! readable.

#![cfg(unix)]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::os::unix::fs::PermissionsExt as _;
use std::os::unix::process::CommandExt as _;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("reachlab-faults-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// A tiny run (Epson LS3 E1 TD3, a checkpoint every 50 steps) of `steps` steps in `dir`.
fn train(dir: &Path, steps: u64, resume: bool) -> Command {
    train_with(Path::new(env!("CARGO_BIN_EXE_train")), dir, steps, resume)
}

/// [`train`] with the binary at `exe`.
fn train_with(exe: &Path, dir: &Path, steps: u64, resume: bool) -> Command {
    let mut c = Command::new(exe);
    c.args([
        "--robot",
        "epson_ls3_b401s",
        "--env",
        "e1",
        "--algo",
        "td3",
        "--total-timesteps",
        &steps.to_string(),
        "--checkpoint-every",
        "50",
        "--quiet",
        "--run-dir",
    ])
    .arg(dir)
    .env("REACHLAB_REQUIRE_REFERENCE", "0")
    .env("RUST_BACKTRACE", "0");
    if resume {
        c.arg("--resume");
    }
    c
}

/// Runs `c`: whether it succeeded, and its stdout and stderr.
fn output(c: &mut Command) -> (bool, String) {
    let out = c.output().expect("run train");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

/// The command failed cleanly: non-zero, no panic, and the message holds every one of `needles`
/// (case-insensitive).
fn assert_refused(what: &str, (ok, text): (bool, String), needles: &[&str]) {
    // What the user sees (shown with `--nocapture`).
    eprintln!("--- {what}:\n{}", text.trim_end());
    assert!(!ok, "{what}: the command succeeded:\n{text}");
    assert!(
        !text.contains("panicked"),
        "{what}: a panic instead of an error:\n{text}"
    );
    let lower = text.to_lowercase();
    for n in needles {
        assert!(
            lower.contains(&n.to_lowercase()),
            "{what}: the message does not say `{n}`:\n{text}"
        );
    }
}

/// A run of `steps` steps (a checkpoint every 50, the model exported).
fn first_run(name: &str, steps: u64) -> PathBuf {
    let dir = scratch(name);
    let (ok, text) = output(&mut train(&dir, steps, false));
    assert!(ok, "the first run failed:\n{text}");
    assert_eq!(latest(&dir), format!("checkpoint-{steps:08}"));
    dir
}

fn latest(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("latest"))
        .unwrap()
        .trim()
        .to_owned()
}

/// Every file under `dir` with its bytes, sorted.
fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((p.clone(), std::fs::read(&p).unwrap()));
            }
        }
    }
    out.sort();
    out
}

fn copy_dir(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    for (path, bytes) in files(from) {
        let target = to.join(path.strip_prefix(from).unwrap());
        std::fs::create_dir_all(target.parent().unwrap()).unwrap();
        std::fs::write(target, bytes).unwrap();
    }
}

fn set_mode(dir: &Path, dir_mode: u32, file_mode: u32) {
    let mut dirs = vec![dir.to_path_buf()];
    for (path, _) in files(dir) {
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(file_mode)).unwrap();
        let parent = path.parent().unwrap().to_path_buf();
        if !dirs.contains(&parent) {
            dirs.push(parent);
        }
    }
    for d in dirs {
        std::fs::set_permissions(&d, std::fs::Permissions::from_mode(dir_mode)).unwrap();
    }
}

/// Whether this process can create a file in `dir` (root can, whatever the mode says).
fn can_write(dir: &Path) -> bool {
    let probe = dir.join(".probe");
    let ok = std::fs::write(&probe, b"").is_ok();
    let _ = std::fs::remove_file(&probe);
    ok
}

/// `nobody`, for running the binary without root's privilege to write anywhere.
const NOBODY: u32 = 65534;

#[test]
fn a_read_only_run_directory_is_refused_and_its_checkpoint_survives() {
    let dir = first_run("read-only", 100);
    let before = files(&dir);
    set_mode(&dir, 0o555, 0o444);
    let mut resume = train(&dir, 300, true);
    let mut immutable = false;
    if can_write(&dir) {
        // Root writes through any mode: run the binary as `nobody` (a real EACCES), or, where
        // this process may not switch users, make the directory immutable (EPERM). `nobody`
        // may not reach the binary where it was built (under root's 0700 home, as in CI), so it
        // runs a copy in a directory anyone may enter.
        let bin = scratch("read-only-bin");
        std::fs::create_dir_all(&bin).unwrap();
        let exe = bin.join("train");
        std::fs::copy(env!("CARGO_BIN_EXE_train"), &exe).unwrap();
        set_mode(&bin, 0o755, 0o755);
        let mut probe = Command::new(&exe);
        probe.arg("--version").uid(NOBODY).gid(NOBODY);
        // (A spawn that fails, not only a run, says `nobody` cannot be used.)
        if probe.output().is_ok_and(|o| o.status.success()) {
            resume = train_with(&exe, &dir, 300, true);
            resume.uid(NOBODY).gid(NOBODY);
        } else {
            let status = Command::new("chattr").arg("+i").arg(&dir).status();
            immutable = status.is_ok_and(|s| s.success()) && !can_write(&dir);
            assert!(
                immutable,
                "running as root, and neither `nobody` nor `chattr +i` can make {} read-only",
                dir.display()
            );
        }
    }
    let refused = output(&mut resume);
    if immutable {
        let _ = Command::new("chattr").arg("-i").arg(&dir).status();
    }
    let problem = if immutable {
        "operation not permitted"
    } else {
        "permission denied"
    };
    assert_refused(
        "read-only run directory",
        refused,
        &[
            // (`run.toml`, or the log first where resuming shortens it.)
            &format!("cannot write {}", dir.display()),
            problem,
        ],
    );
    set_mode(&dir, 0o755, 0o644);
    // Nothing was changed or left behind, and the checkpoint continues once it may be written.
    assert_eq!(files(&dir), before, "the run directory changed");
    let (ok, text) = output(&mut train(&dir, 300, true));
    assert!(ok, "the resumed run failed:\n{text}");
    assert_eq!(latest(&dir), "checkpoint-00000300");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = scratch("read-only-bin");
}

/// A write that fails mid-run (here a file where the final checkpoint's directory goes, which
/// stops root as well; a full disk fails at the same step) ends the run with the path and the
/// reason; `latest` still names the last checkpoint written, which resumes to the same run as
/// one never interrupted.
#[test]
fn a_checkpoint_that_cannot_be_written_keeps_the_last_good_one() {
    let reference = first_run("blocked-reference", 100);
    let (ok, text) = output(&mut train(&reference, 300, true));
    assert!(ok, "{text}");

    let dir = first_run("blocked", 100);
    let blocked = dir.join("checkpoint-00000300");
    std::fs::write(&blocked, b"in the way").unwrap();
    assert_refused(
        "blocked checkpoint",
        output(&mut train(&dir, 300, true)),
        &[
            &format!(
                "cannot write the checkpoint at step 300 in {}; the last good checkpoint is kept",
                dir.display()
            ),
            &blocked.display().to_string(),
            "not a directory",
        ],
    );
    let kept = latest(&dir);
    assert!(kept.as_str() < "checkpoint-00000300", "{kept}");
    assert!(dir.join(&kept).join("trainer.json").is_file());
    assert!(
        !dir.join("checkpoint-00000300.tmp").exists(),
        "a half-written checkpoint was left"
    );
    std::fs::remove_file(&blocked).unwrap();
    let (ok, text) = output(&mut train(&dir, 300, true));
    assert!(ok, "the resumed run failed:\n{text}");
    // The weights and the buffer of the finished run are the reference's (burn's random
    // parameter ids aside, as in kill.rs: compare lengths for `.bpk` files, bytes for the rest).
    let ours = dir.join("checkpoint-00000300");
    let theirs = reference.join("checkpoint-00000300");
    for file in ["buffer.bin", "trainer.json"] {
        assert!(
            std::fs::read(ours.join(file)).unwrap() == std::fs::read(theirs.join(file)).unwrap(),
            "{file} differs from the uninterrupted run's"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&reference);
}

/// Ways to spoil a file.
fn spoil(bytes: &[u8], how: &str) -> Vec<u8> {
    match how {
        "truncated" => bytes[..bytes.len() / 2].to_vec(),
        "empty" => Vec::new(),
        // The head of the file (its header, its magic number) overwritten with printable noise.
        "garbled" => {
            let mut b = bytes.to_vec();
            for (i, x) in b.iter_mut().take(64).enumerate() {
                *x = b'!' + (i as u8).wrapping_mul(37) % 90;
            }
            b
        }
        _ => unreachable!(),
    }
}

/// The words a message may use for each way of spoiling a file.
fn problem_words(how: &str) -> &'static [&'static str] {
    match how {
        "truncated" | "empty" => &["truncated", "eof", "not valid", "not a", "unexpected end"],
        _ => &[
            "not valid",
            "not a",
            "not utf-8",
            "does not fit",
            "inconsistent",
            "truncated",
        ],
    }
}

fn assert_names_problem(what: &str, result: (bool, String), path: &Path, how: &str) {
    let text = result.1.clone();
    assert_refused(what, result, &[&path.display().to_string()]);
    let lower = text.to_lowercase();
    assert!(
        problem_words(how).iter().any(|w| lower.contains(w)),
        "{what}: the message does not say what is wrong:\n{text}"
    );
}

#[test]
fn a_corrupt_checkpoint_file_is_named_with_its_problem() {
    // Past `learning_starts` (100): the optimisers hold state (before it their files are an
    // empty record and padding, which a cut leaves whole).
    let base = first_run("corrupt-base", 150);
    let checkpoint = base.join("checkpoint-00000150");
    let names: Vec<String> = std::fs::read_dir(&checkpoint)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.len() >= 8, "{names:?}");
    let dir = scratch("corrupt");
    for name in &names {
        for how in ["truncated", "empty", "garbled"] {
            copy_dir(&base, &dir);
            let path = dir.join("checkpoint-00000150").join(name);
            std::fs::write(&path, spoil(&std::fs::read(&path).unwrap(), how)).unwrap();
            assert_names_problem(
                &format!("{name} {how}"),
                output(&mut train(&dir, 200, true)),
                &path,
                how,
            );
        }
        // Missing.
        copy_dir(&base, &dir);
        let path = dir.join("checkpoint-00000150").join(name);
        std::fs::remove_file(&path).unwrap();
        assert_refused(
            &format!("{name} missing"),
            output(&mut train(&dir, 200, true)),
            &[&path.display().to_string(), "is missing"],
        );
    }
    // Wrong shapes: one network's weights in place of another's; a trainer state of other
    // types; a buffer of another size.
    copy_dir(&base, &dir);
    let cdir = dir.join("checkpoint-00000150");
    std::fs::copy(cdir.join("critics.bpk"), cdir.join("actor.bpk")).unwrap();
    assert_refused(
        "critics in place of the actor",
        output(&mut train(&dir, 200, true)),
        &[
            &cdir.join("actor.bpk").display().to_string(),
            "does not fit",
        ],
    );
    copy_dir(&base, &dir);
    let state = std::fs::read_to_string(cdir.join("trainer.json")).unwrap();
    let state = state.replacen("\"num_timesteps\": 150", "\"num_timesteps\": \"150\"", 1);
    std::fs::write(cdir.join("trainer.json"), state).unwrap();
    assert_refused(
        "a string for a count",
        output(&mut train(&dir, 200, true)),
        &[
            &cdir.join("trainer.json").display().to_string(),
            "not a trainer state",
        ],
    );
    // `latest` naming something else than a checkpoint, `run.toml` spoiled.
    copy_dir(&base, &dir);
    std::fs::write(dir.join("latest"), "../../etc").unwrap();
    assert_refused(
        "latest outside the run",
        output(&mut train(&dir, 200, true)),
        &[
            &dir.join("latest").display().to_string(),
            "is not the name of a checkpoint",
        ],
    );
    for how in ["truncated", "garbled"] {
        copy_dir(&base, &dir);
        let path = dir.join("run.toml");
        std::fs::write(&path, spoil(&std::fs::read(&path).unwrap(), how)).unwrap();
        assert_refused(
            &format!("run.toml {how}"),
            output(&mut train(&dir, 200, true)),
            &[&path.display().to_string(), "not"],
        );
    }
    // The base run's own checkpoint still resumes.
    let (ok, text) = output(&mut train(&base, 200, true));
    assert!(ok, "{text}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn a_corrupt_policy_file_is_named_with_its_problem() {
    let base = first_run("policy-base", 100);
    let dir = scratch("policy");
    let eval = |d: &Path| {
        output(
            Command::new(env!("CARGO_BIN_EXE_train"))
                .args(["eval"])
                .arg(d)
                .args(["--episodes", "1"])
                .env("RUST_BACKTRACE", "0"),
        )
    };
    let (ok, text) = eval(&base);
    assert!(ok, "{text}");
    for name in ["policy.json", "actor.bpk"] {
        for how in ["truncated", "empty", "garbled"] {
            copy_dir(&base, &dir);
            let path = dir.join("model").join(name);
            std::fs::write(&path, spoil(&std::fs::read(&path).unwrap(), how)).unwrap();
            assert_names_problem(&format!("{name} {how}"), eval(&dir), &path, how);
        }
    }
    // A description of another network than the weights, and of one too large to allocate.
    let json_path = dir.join("model/policy.json");
    for (hidden, words) in [
        ("[32, 32]", "do not fit the network"),
        (
            "[1048576, 1048576]",
            "more than the 4194304 an actor may have",
        ),
    ] {
        copy_dir(&base, &dir);
        let mut meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
        meta["network"]["hidden"] = serde_json::from_str(hidden).unwrap();
        std::fs::write(&json_path, serde_json::to_vec(&meta).unwrap()).unwrap();
        let path = if words.starts_with("do not fit") {
            dir.join("model/actor.bpk")
        } else {
            json_path.clone()
        };
        assert_refused(
            &format!("hidden {hidden}"),
            eval(&dir),
            &[&path.display().to_string(), words],
        );
    }
    // Weights named outside the policy's folder (which `export` would also write there).
    for weights in ["../run.toml", "/etc/hostname", ""] {
        copy_dir(&base, &dir);
        let mut meta: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
        meta["weights"] = weights.into();
        std::fs::write(&json_path, serde_json::to_vec(&meta).unwrap()).unwrap();
        assert_refused(
            &format!("weights {weights}"),
            eval(&dir),
            &[
                &json_path.display().to_string(),
                "`weights` must name a file beside it",
            ],
        );
    }
    // A corrupt run record is named too (`eval` reads it for the log's environment).
    copy_dir(&base, &dir);
    std::fs::write(dir.join("run.toml"), "robot = [").unwrap();
    assert_refused(
        "run.toml garbled",
        eval(&dir),
        &[
            &dir.join("run.toml").display().to_string(),
            "not a valid run record",
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&base);
}
