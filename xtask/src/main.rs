//! reachlab's developer commands. Run `cargo xtask help`.

mod arrows;
mod policies;
mod python;
mod robots;
mod test;
mod tools;
mod web;

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result, bail};

const HELP: &str = "\
cargo xtask <command>

  test [--no-install]
                  run every test (the dependency arrows, native, wasm in Node, wasm in headless
                  Chromium, the playground end to end on WebGL2 and WebGPU); installs missing
                  tools first
  arrows          check that every crate depends only on the crates of ours that
                  ARCHITECTURE.md (\"Allowed dependency arrows\") allows it
  setup           install what the tests need (wasm32 target, wasm-bindgen-cli, wasm-pack,
                  Chromium, lavapipe, npm packages)
  serve [--port N] [--no-install]
                  build the playground and serve it on http://127.0.0.1:8080
  build-web [--no-install]
                  build the playground site into web/dist (with every pretrained/ policy
                  and its manifest) and print its weight
  e2e [--no-install] [--update-screenshot]
                  run the end-to-end suite on the built site (WebGL2, then WebGPU), after
                  `train eval` of every shipped policy (the page must give the same figures);
                  --update-screenshot writes docs/screenshot.png from the WebGL2 run
  bench-web [--no-install]
                  build the site and print its budgets: weight, first frame, frame times
  python [--bench | --bench-sb3]
                  the Python package: a venv under the target dir (pinned maturin, numpy,
                  gymnasium, onnxruntime), the wheel built and installed, its tests (check_env
                  on every robot x env, bit equality with the Rust env, the vector env, bad
                  input, every pretrained actor's ONNX export through onnxruntime);
                  --bench builds a release wheel and prints steps/s instead; --bench-sb3
                  installs Stable-Baselines3 and PyTorch (~5 GB, a venv of their own) and
                  prints SB3 TD3's training steps/s on reachlab's env beside reachlab's trainer
  soak [--steps N] [--seed S]
                  random and adversarial actions and setters on every robot x E1/E2/E3 x the
                  paper's and the safe configuration, invariants checked after every call
                  (default 10^7 steps in all; release build)
  fuzz [--execs N] [--seed S] [--target NAME]
                  seeded structure-aware mutants of the real files and the bad-input corpora
                  through every loader (URDF, reach spec, env description + steps,
                  policy.json + weights, replay buffer, training config, run settings, run
                  record, sweep manifest); N per target (default 2 x 10^6), or per target
                  whose name contains NAME; each input timed and its allocations counted
  robots [--from FILE] [--out DIR]
                  write robots/<id>/{<id>.urdf, reach.toml} from the paper's robot numbers
                  (default: ../shared/reference/robots.json beside the repository)
  robots --derive URDF [--out FILE] [--tip LINK] [--seed S] [--force]
                  derive a reach spec from a URDF alone (chain, colliders, self-collision
                  pairs, home, boxes, E2 obstacle): writes reach.toml beside it (or FILE) and
                  prints the report (runs `cargo run -p train -- derive`)
  help            this text
";

/// The repository root (the parent of this crate).
/// The repository root: the parent of xtask's manifest directory. `cargo run` (the `cargo
/// xtask` alias) sets `CARGO_MANIFEST_DIR` for the process to the checkout it runs in; the
/// compile-time value is the fallback. Two checkouts sharing one `CARGO_TARGET_DIR` share one
/// xtask binary (cargo hashes path packages relative to the workspace, so the binary built in
/// one counts as fresh in the other), and the compile-time value would name the other one.
fn root() -> PathBuf {
    let dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
    dir.parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn has_flag(args: &[String], flag: &str) -> bool {
    args.iter().skip(1).any(|a| a == flag)
}

/// Runs a command-line program of the tests crate (`soak`, `fuzz`) in release, with `args`.
fn tests_bin(bin: &str, args: &[String]) -> Result<()> {
    tools::run(
        std::process::Command::new("cargo")
            .args([
                "run",
                "-q",
                "-p",
                "reachlab-tests",
                "--release",
                "--bin",
                bin,
                "--",
            ])
            .args(args)
            .current_dir(root()),
    )
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = args.first() else {
        print!("{HELP}");
        return Ok(());
    };
    match command.as_str() {
        "robots" if args.iter().any(|a| a == "--derive") => {
            // Derivation lives in the robots crate; xtask stays free of our crates and asks
            // the trainer's CLI, which has it.
            let rest: Vec<&String> = args[1..].iter().filter(|a| *a != "--derive").collect();
            // Paths stay relative to where the command was run.
            let manifest = root().join("Cargo.toml");
            let status = std::process::Command::new("cargo")
                .arg("run")
                .arg("--manifest-path")
                .arg(&manifest)
                .args(["-q", "-p", "train", "--", "derive"])
                .args(rest)
                .status()
                .context("running cargo")?;
            if !status.success() {
                bail!("deriving failed ({status})");
            }
            Ok(())
        }
        "robots" => {
            let mut from = root().join("../shared/reference/robots.json");
            let mut out = root().join("robots");
            let mut rest = args[1..].iter();
            while let Some(flag) = rest.next() {
                match (flag.as_str(), rest.next()) {
                    ("--from", Some(v)) => from = PathBuf::from(v),
                    ("--out", Some(v)) => out = PathBuf::from(v),
                    _ => bail!("unknown or incomplete flag {flag}\n\n{HELP}"),
                }
            }
            robots::generate(&from, &out)
        }
        "test" => test::run(&root(), &args[1..]),
        "arrows" => arrows::run(&root()),
        "serve" => {
            let mut port = web::DEFAULT_PORT;
            let mut rest = args[1..].iter();
            while let Some(flag) = rest.next() {
                match flag.as_str() {
                    "--port" => match rest.next().map(|v| v.parse()) {
                        Some(Ok(v)) => port = v,
                        _ => bail!("--port needs a port number\n\n{HELP}"),
                    },
                    "--no-install" => {}
                    _ => bail!("unknown flag {flag}\n\n{HELP}"),
                }
            }
            web::serve(&root(), port, !has_flag(&args, "--no-install"))
        }
        "build-web" => web::build(&root(), !has_flag(&args, "--no-install")).map(drop),
        "e2e" => web::e2e(
            &root(),
            !has_flag(&args, "--no-install"),
            has_flag(&args, "--update-screenshot"),
        ),
        "bench-web" => web::bench(&root(), !has_flag(&args, "--no-install")),
        "setup" => test::setup(&root()),
        "python" => python::run(
            &root(),
            if has_flag(&args, "--bench-sb3") {
                python::Mode::BenchSb3
            } else if has_flag(&args, "--bench") {
                python::Mode::Bench
            } else {
                python::Mode::Test
            },
        ),
        "fuzz" | "soak" => tests_bin(command, &args[1..]),
        "help" | "--help" | "-h" => {
            print!("{HELP}");
            Ok(())
        }
        other => bail!("unknown command `{other}`\n\n{HELP}"),
    }
}
