//! The Python package (`crates/py`): a venv under the target dir with pinned maturin, numpy and
//! gymnasium (from PyPI, skipped when the pins are installed), the wheel built with maturin and
//! installed into it, and `crates/py/tests/test_python.py` run against a trace the Rust env writes
//! (`cargo run -p reachlab-py --example trace`) and against the ONNX exports of every pretrained
//! actor with burn's actions (`cargo run -p train -- onnx --out … --cases …`). `--bench` builds
//! a release wheel and runs `crates/py/bench.py` instead.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context as _, Result, bail};

use crate::tools;

/// Exact versions installed into the venv (the three the package needs and theirs).
pub const PINS: &[&str] = &[
    "maturin==1.16.0",
    "numpy==2.4.6",
    "gymnasium==1.4.0",
    "cloudpickle==3.1.3",
    "farama-notifications==0.0.6",
    "typing-extensions==4.16.0",
    // The ONNX round trip (reachlab.onnx, the tests): onnxruntime and what it pulls.
    "onnxruntime==1.32.0",
    "flatbuffers==26.12.11",
    "packaging==26.4",
    "protobuf==7.37.0",
];

/// Exact versions of the SB3 benchmark's venv (`--bench-sb3`) beside [`PINS`]: SB3 and the
/// PyTorch it was measured with (pip resolves PyTorch's own CUDA wheels; the benchmark runs on
/// the CPU).
pub const SB3_PINS: &[&str] = &["stable-baselines3==2.9.2", "torch==2.15.0"];

/// What `cargo xtask python` does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The tests.
    Test,
    /// The env's steps/s (`crates/py/bench.py`).
    Bench,
    /// SB3's training steps/s on the env (`crates/py/bench_sb3.py`).
    BenchSb3,
}

/// Where cargo builds (`CARGO_TARGET_DIR`, else `target/`).
fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from)
}

/// The venv's interpreter, the venv created and the pins installed first where missing.
fn venv(root: &Path) -> Result<PathBuf> {
    venv_with(&target_dir(root).join("py-venv"), PINS)
}

/// The interpreter of the venv `venv`, created with `pins` installed where its stamp differs.
fn venv_with(venv: &Path, pins: &[&str]) -> Result<PathBuf> {
    let python = venv.join("bin/python");
    if !python.exists() {
        tools::run(Command::new("python3").arg("-m").arg("venv").arg(venv))?;
    }
    let stamp = venv.join("reachlab-pins.txt");
    let want = pins.join("\n");
    if std::fs::read_to_string(&stamp).ok().as_deref() != Some(want.as_str()) {
        tools::run(
            Command::new(&python)
                .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
                .args(pins),
        )?;
        std::fs::write(&stamp, want).context("writing the venv's pin stamp")?;
    }
    Ok(python)
}

/// Builds the wheel (release or the dev profile) into a fresh folder, installs it into the venv.
fn install_wheel(root: &Path, python: &Path, release: bool) -> Result<()> {
    let out = target_dir(root).join("reachlab-wheels");
    if out.exists() {
        std::fs::remove_dir_all(&out).context("clearing the old wheels")?;
    }
    let maturin = python.with_file_name("maturin");
    let mut build = Command::new(&maturin);
    build
        .args([
            "build",
            "--quiet",
            "--manifest-path",
            "crates/py/Cargo.toml",
            "--out",
        ])
        .arg(&out)
        .arg("--interpreter")
        .arg(python)
        .current_dir(root);
    if release {
        build.arg("--release");
    }
    tools::run(&mut build)?;
    let wheel = std::fs::read_dir(&out)
        .context("reading the wheel folder")?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "whl"));
    let Some(wheel) = wheel else {
        bail!("maturin wrote no wheel into {}", out.display());
    };
    tools::run(
        Command::new(python)
            .args(["-m", "pip", "install", "-q", "--disable-pip-version-check"])
            .args(["--force-reinstall", "--no-deps"])
            .arg(&wheel),
    )
}

/// The Python tests (a step of `cargo xtask test`), or one of the benchmarks.
pub fn run(root: &Path, mode: Mode) -> Result<()> {
    match mode {
        Mode::Test => {}
        Mode::Bench => {
            let python = venv(root)?;
            install_wheel(root, &python, true)?;
            return tools::run(
                Command::new(&python)
                    .arg("crates/py/bench.py")
                    .current_dir(root),
            );
        }
        Mode::BenchSb3 => {
            let pins: Vec<&str> = PINS.iter().chain(SB3_PINS).copied().collect();
            let python = venv_with(&target_dir(root).join("sb3-venv"), &pins)?;
            install_wheel(root, &python, true)?;
            tools::run(
                Command::new("cargo")
                    .args(["build", "-q", "--release", "-p", "train"])
                    .current_dir(root),
            )?;
            return tools::run(
                Command::new(&python)
                    .arg("crates/py/bench_sb3.py")
                    .arg(target_dir(root).join("release/train"))
                    .current_dir(root),
            );
        }
    }
    let python = venv(root)?;
    // The workspace's clippy builds the crate without its PyO3 module; lint that too.
    tools::run(
        Command::new("cargo")
            .args(["clippy", "-q", "-p", "reachlab-py", "--features", "python"])
            .args(["--all-targets", "--", "-D", "warnings"])
            .env("PYO3_PYTHON", &python)
            .current_dir(root),
    )?;
    install_wheel(root, &python, false)?;
    let trace = target_dir(root).join("reachlab-trace.json");
    let bins = tools::workspace_binaries(root)?;
    tools::run(
        Command::new(bins.join("examples/trace"))
            .arg(&trace)
            .current_dir(root),
    )?;
    // Every pretrained actor as ONNX (checked against burn with tract by the command itself),
    // with seeded inputs and burn's actions for onnxruntime.
    let onnx = target_dir(root).join("reachlab-onnx");
    let cases = onnx.join("cases.json");
    tools::run(
        Command::new(bins.join("train"))
            .args(["onnx", "--out"])
            .arg(&onnx)
            .arg("--cases")
            .arg(&cases)
            .current_dir(root),
    )?;
    tools::run(
        Command::new(&python)
            .arg("crates/py/tests/test_python.py")
            .arg(&trace)
            .arg(&cases)
            .current_dir(root),
    )
}
