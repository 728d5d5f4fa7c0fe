//! The `train` binary end to end: a 200-step smoke run of every algorithm (with and without
//! HER), resume rules, bad configurations, the paper's evaluation recipe on its own logs, and
//! every policy committed in `pretrained/`.

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn train() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_train"));
    c.env("RUST_BACKTRACE", "0");
    c
}

fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("reachlab-train-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn run(args: &[&str]) -> (bool, String) {
    let out = train().args(args).output().expect("run train");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

#[test]
fn a_200_step_smoke_run_of_every_algorithm() {
    for (algo, her) in [
        ("td3", false),
        ("ddpg", false),
        ("sac", false),
        ("td3", true),
        ("ddpg", true),
        ("sac", true),
    ] {
        let dir = scratch(&format!("{algo}-{her}"));
        let d = dir.to_string_lossy().into_owned();
        let mut args = vec![
            "--robot",
            "ur3",
            "--env",
            "e2",
            "--algo",
            algo,
            "--total-timesteps",
            "200",
            "--run-dir",
            &d,
            "--quiet",
        ];
        if her {
            args.push("--her");
        }
        let (ok, text) = run(&args);
        assert!(ok, "{algo} her={her}: {text}");
        for file in [
            "run.toml",
            "progress.csv",
            "summary.json",
            "latest",
            "model/policy.json",
            "model/actor.bpk",
        ] {
            assert!(dir.join(file).exists(), "{algo}: {file} missing");
        }
        let (ok, text) = run(&["eval", &d, "--episodes", "2", "--json"]);
        assert!(
            ok && text.contains("success_rate") && text.contains("percentage_successful_targets"),
            "{text}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn resuming_checks_the_settings() {
    let dir = scratch("resume");
    let d = dir.to_string_lossy().into_owned();
    let base = [
        "--robot",
        "epson_ls3_b401s",
        "--env",
        "e1",
        "--algo",
        "td3",
        "--run-dir",
        &d,
        "--quiet",
        "--checkpoint-every",
        "100",
    ];
    let (ok, text) = run(&[&base[..], &["--total-timesteps", "300"]].concat());
    assert!(ok, "{text}");
    // The same directory again without --resume: refused.
    let (ok, text) = run(&[&base[..], &["--total-timesteps", "300"]].concat());
    assert!(!ok && text.contains("--resume"), "{text}");
    // Another learning rate: refused unless forced.
    let (ok, text) = run(&[
        &base[..],
        &[
            "--total-timesteps",
            "400",
            "--resume",
            "--set",
            "learning_rate=0.002",
        ],
    ]
    .concat());
    assert!(!ok && text.contains("differ"), "{text}");
    // Training longer is a resume.
    let (ok, text) = run(&[&base[..], &["--total-timesteps", "400", "--resume"]].concat());
    assert!(ok && text.contains("\"timesteps\": 400"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_configurations_name_the_problem() {
    let dir = scratch("bad");
    let d = dir.to_string_lossy().into_owned();
    let cases: [(&[&str], &str); 5] = [
        (
            &[
                "--robot",
                "ur3",
                "--env",
                "e1",
                "--algo",
                "td3",
                "--set",
                "learning_rat=0.1",
            ],
            "learning_rat",
        ),
        (
            &[
                "--robot",
                "ur3",
                "--env",
                "e1",
                "--algo",
                "td3",
                "--set",
                "gamma=1.5",
            ],
            "gamma",
        ),
        (&["--robot", "kuka", "--env", "e1", "--algo", "td3"], "kuka"),
        (&["--robot", "ur3", "--env", "e7", "--algo", "td3"], "e7"),
        (&["--robot", "ur3", "--env", "e1", "--algo", "ppo"], "ppo"),
    ];
    for (args, needle) in cases {
        let (ok, text) = run(&[args, &["--run-dir", &d, "--quiet"]].concat());
        assert!(!ok && text.contains(needle), "{args:?}: {text}");
    }
    let file = std::env::temp_dir().join(format!("reachlab-bad-{}.toml", std::process::id()));
    std::fs::write(
        &file,
        "robot = \"ur3\"\nenv = \"e1\"\nalgo = \"td3\"\nsurprise = 1\n",
    )
    .expect("write");
    let (ok, text) = run(&["--config", &file.to_string_lossy(), "--run-dir", &d]);
    assert!(!ok && text.contains("surprise"), "{text}");
    assert!(!dir.exists(), "a refused run must not create its directory");
}

#[test]
fn the_evaluation_recipe_reproduces_the_papers_tables_from_its_logs() {
    let Some(reference) = train::reference_dir() else {
        assert!(
            std::env::var("REACHLAB_REQUIRE_REFERENCE").as_deref() != Ok("1"),
            "reference folder missing"
        );
        println!("SKIPPED: no reference folder");
        return;
    };
    let mut checked = 0;
    for env in ["e1", "e2"] {
        for algo in ["ddpg", "ddpg_her", "sac", "sac_her", "td3", "td3_her"] {
            let Some(paper) = train::paper::tables_1_4(env, algo, "ur3") else {
                continue;
            };
            let path = reference
                .join("seed_curves")
                .join(format!("{env}__{algo}__ur3.csv"));
            if !path.is_file() {
                continue;
            }
            let rows = train::metrics::read_log(&path).expect("log");
            let m = train::metrics::log_metrics(&rows, train::metrics::threshold(env));
            // The paper truncates; the recomputation agrees in the third decimal.
            assert!(
                (m.percentage_successful_targets - paper[0]).abs() < 0.02,
                "{env} {algo}: {m:?} vs {paper:?}"
            );
            assert!(
                (m.mean_reward.expect("reward") - paper[1]).abs() < 0.0015,
                "{env} {algo}: {m:?}"
            );
            assert!(
                (m.mean_episode_length.expect("length") - paper[2]).abs() < 0.0015,
                "{env} {algo}: {m:?}"
            );
            checked += 1;
        }
    }
    assert!(checked > 0);
}

fn policies(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            policies(&p, out);
        } else if p.file_name().is_some_and(|n| n == "policy.json") {
            out.push(dir.to_path_buf());
        }
    }
}

#[test]
fn every_pretrained_policy_loads_and_reaches_its_targets() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../pretrained");
    let mut found = Vec::new();
    policies(&root, &mut found);
    // The policies this project ships (issue: UR3 E1 TD3 and UR3 E2 DDPG); more may follow.
    for shipped in ["ur3/e1/td3", "ur3/e2/ddpg"] {
        assert!(
            found.iter().any(|d| d.ends_with(shipped)),
            "pretrained/{shipped} is missing (found {found:?})"
        );
    }
    for dir in &found {
        let (policy, mut env, settings) =
            train::evaluate::load(dir).unwrap_or_else(|e| panic!("{}: {e:#}", dir.display()));
        let (m, _) = train::evaluate::evaluate(&policy, &mut env, 20, 7).expect("evaluate");
        println!(
            "{}: {} {} success {:.2} on 20 seeded targets",
            dir.display(),
            settings.robot,
            settings.algo_name(),
            m.success_rate
        );
        assert!(
            m.success_rate >= 0.95,
            "{}: success {}",
            dir.display(),
            m.success_rate
        );
    }
    println!("{} pretrained policies checked", found.len());
}

/// `train pairs`: straight-line IK and the shipped UR3 policies on the same E3 pairs; the blind
/// E2 policies and IK all hit some of the obstacles, the E3 policies fewer.
#[test]
fn pairs_judges_ik_and_policies_on_the_same_obstacles() {
    let (ok, out) = run(&["pairs", "--robot", "ur3", "--episodes", "30", "--json"]);
    assert!(ok, "{out}");
    let start = out.find('{').expect("json");
    let v: serde_json::Value = serde_json::from_str(&out[start..]).expect("json");
    let rows = v["rows"].as_array().expect("rows");
    assert!(rows.len() >= 2, "{out}");
    assert_eq!(rows[0]["planner"], "straight-line IK");
    assert!(rows.iter().any(|r| {
        r["planner"]
            .as_str()
            .is_some_and(|p| p.starts_with("E2 DDPG"))
    }));
    let ik = rows[0]["metrics"]["collision_rate"].as_f64().expect("rate");
    for r in rows {
        let m = &r["metrics"];
        assert_eq!(m["episodes"], 30);
        let collisions = m["collision_rate"].as_f64().expect("rate");
        if r["planner"].as_str().is_some_and(|p| p.starts_with("E3")) {
            // A policy that sees the obstacle hits fewer of them.
            assert!(collisions < ik, "{r}");
        } else {
            assert!(collisions > 0.0, "{r}");
        }
    }
    let (ok, out) = run(&["pairs", "--robot", "kuka"]);
    assert!(!ok && out.contains("kuka"), "{out}");
}

/// `train onnx`: every pretrained actor as ONNX, each run with tract and checked against burn
/// to 1e-6 by the command itself; the files land under `--out` in the pretrained tree's shape,
/// the cases file holds burn's actions for other runtimes, and a folder without a policy is a
/// clear error.
#[test]
fn every_pretrained_actor_exports_to_onnx_that_tract_runs_as_burn_does() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../pretrained");
    let mut found = Vec::new();
    policies(&root, &mut found);
    let out = scratch("onnx");
    let cases = out.join("cases.json");
    let (ok, text) = run(&[
        "onnx",
        "--out",
        out.to_str().expect("utf-8"),
        "--cases",
        cases.to_str().expect("utf-8"),
    ]);
    assert!(ok, "{text}");
    assert_eq!(
        text.matches("largest difference to burn").count(),
        found.len(),
        "{text}"
    );
    for dir in &found {
        let rel = dir.strip_prefix(&root).expect("under pretrained");
        let file = out.join(rel).join("actor.onnx");
        assert!(file.is_file(), "{} missing\n{text}", file.display());
        let weights = std::fs::metadata(dir.join("actor.bpk"))
            .expect("weights")
            .len();
        let onnx = std::fs::metadata(&file).expect("onnx").len();
        // Same floats (the ONNX file skips log σ for SAC), plus the graph and metadata.
        assert!(onnx > weights / 2, "{}: {onnx} bytes", file.display());
    }
    let cases: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cases).expect("cases")).expect("json");
    let cases = cases.as_array().expect("array");
    assert_eq!(cases.len(), found.len());
    for c in cases {
        let rows = c["inputs"].as_array().expect("inputs").len()
            / c["input_dim"].as_u64().expect("dim") as usize;
        assert_eq!(rows, 64);
        assert_eq!(
            c["action"].as_array().expect("action").len(),
            rows * c["action_dim"].as_u64().expect("dim") as usize
        );
    }

    let empty = scratch("onnx-empty");
    std::fs::create_dir_all(&empty).expect("mkdir");
    let (ok, text) = run(&["onnx", empty.to_str().expect("utf-8")]);
    assert!(!ok);
    assert!(text.contains("loading the policy in"), "{text}");
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&empty);
}

/// `train compare`: RRT-Connect and the shipped UR3 policies on the same seeded E3 cases; the
/// planner's paths never collide, and it reaches the targets the blind E2 policies hit the
/// obstacle on.
#[test]
fn compare_puts_the_planner_beside_the_policies() {
    let (ok, text) = run(&["compare", "--robot", "ur3", "--episodes", "12"]);
    assert!(ok, "{text}");
    let rrt = text
        .lines()
        .find(|l| l.starts_with("| RRT-Connect"))
        .unwrap_or_else(|| panic!("no planner row:\n{text}"));
    let cells: Vec<&str> = rrt.split('|').map(str::trim).collect();
    let success: f64 = cells[2].parse().expect("success");
    let collisions: f64 = cells[3].parse().expect("collisions");
    assert!(success >= 0.9, "{rrt}");
    assert_eq!(collisions, 0.0, "{rrt}");
    for policy in ["pretrained/ur3/e2/ddpg", "pretrained/ur3/e3/td3"] {
        assert!(text.contains(policy), "{policy} missing:\n{text}");
    }
    let (ok, text) = run(&["compare", "--robot", "r2d2", "--episodes", "1"]);
    assert!(!ok && text.contains("r2d2"), "{text}");
}

/// Splits a command line the way a POSIX shell does for the quoting `train_command` writes:
/// words separated by spaces, `'…'` quoted, `'\''` a quote inside one.
fn shell_words(line: &str) -> Vec<String> {
    let (mut words, mut word, mut quoted, mut any) = (Vec::new(), String::new(), false, false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\'' => {
                quoted = !quoted;
                any = true;
            }
            '\\' if !quoted => {
                if let Some(n) = chars.next() {
                    word.push(n);
                }
            }
            ' ' if !quoted => {
                if any || !word.is_empty() {
                    words.push(std::mem::take(&mut word));
                }
                any = false;
            }
            c => word.push(c),
        }
    }
    if any || !word.is_empty() {
        words.push(word);
    }
    words
}

#[test]
fn a_robot_of_your_own_trains_exports_and_its_recorded_command_reproduces_the_actor() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let urdf = root.join("tests/robots/planar3/planar3.urdf");
    let (run_a, run_b, out) = (scratch("urdf-a"), scratch("urdf-b"), scratch("urdf-out"));
    let (a, o) = (run_a.to_string_lossy(), out.to_string_lossy());
    let (ok, text) = run(&[
        "--urdf",
        &urdf.to_string_lossy(),
        "--env",
        "e1",
        "--algo",
        "td3",
        "--preset",
        "fast",
        "--total-timesteps",
        "800",
        // An environment option travels in the command too.
        "--env-option",
        "failure_penalty=0.5",
        "--run-dir",
        &a,
        "--quiet",
    ]);
    assert!(ok, "{text}");
    assert!(
        run_a.join("robot/reach.toml").is_file(),
        "the run keeps its robot"
    );
    let (ok, text) = run(&["export", &a, "--out", &o, "--episodes", "3"]);
    assert!(ok, "{text}");
    for file in [
        "robot/planar3.urdf",
        "robot/reach.toml",
        "policy.json",
        "actor.bpk",
    ] {
        assert!(out.join(file).is_file(), "export: {file} missing");
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("policy.json")).expect("read"))
            .expect("policy.json");
    let command = meta["recipe"]["command"].as_str().expect("recipe.command");
    let exported = out.join("robot/planar3.urdf").canonicalize().expect("path");
    assert!(
        command.contains(&format!("--urdf '{}'", exported.display()))
            && !command.contains("--robot"),
        "the command names the exported URDF, not a robot id: {command}"
    );
    assert!(
        command.contains(" --env-option 'failure_penalty=0.5'"),
        "{command}"
    );
    assert_eq!(meta["env"]["options"]["failure_penalty"], 0.5);
    // The command, run as written (from the exported URDF and its reach.toml), trains the same
    // run: the same losses in every log row, the same greedy episodes. (The weights files differ
    // in burn's random parameter ids.)
    let words = shell_words(command);
    let dashes = words
        .iter()
        .position(|w| w == "--")
        .expect("cargo run -- …");
    let b = run_b.to_string_lossy().into_owned();
    let mut args: Vec<&str> = words[dashes + 1..].iter().map(String::as_str).collect();
    args.extend(["--run-dir", &b, "--quiet"]);
    let (ok, text) = run(&args);
    assert!(ok, "{command}: {text}");
    let log = |d: &Path| -> Vec<Vec<String>> {
        let text = std::fs::read_to_string(d.join("progress.csv")).expect("progress.csv");
        text.lines()
            .map(|l| {
                let cells: Vec<String> = l.split(',').map(str::to_owned).collect();
                // Without time/time_elapsed and time/fps, the wall clock's.
                [&cells[..2], &cells[4..]].concat()
            })
            .collect()
    };
    let (log_a, log_b) = (log(&run_a), log(&run_b));
    assert!(
        log_a.len() >= 3,
        "a header and two rows at least: {log_a:?}"
    );
    assert_eq!(log_a, log_b, "{command} trains another run");
    let eval = |d: &Path| run(&["eval", &d.to_string_lossy(), "--episodes", "5", "--json"]);
    let (ok, eval_a) = eval(&run_a);
    assert!(ok && eval_a.contains("success_rate"), "{eval_a}");
    assert_eq!(eval_a, eval(&run_b).1, "the two actors act alike");
    for d in [run_a, run_b, out] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn shell_words_undoes_the_commands_quoting() {
    assert_eq!(
        shell_words(r"a --set 'k=[1, 2]' --urdf '/x/it'\''s.urdf'"),
        ["a", "--set", "k=[1, 2]", "--urdf", "/x/it's.urdf"]
    );
}
