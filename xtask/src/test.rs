//! `cargo xtask test`: every test of the project, in one command, in this order:
//!
//! 0. the dependency arrows against ARCHITECTURE.md (`cargo xtask arrows`, before installing
//!    anything), then `cargo fmt --all --check` and
//!    `cargo clippy --workspace --all-targets -- -D warnings`;
//! 1. native: `cargo test --workspace` (unit tests, cross-crate tests in `tests/`, doc tests,
//!    the offscreen GPU tests on Mesa's lavapipe), then the Python package: the `reachlab`
//!    wheel (maturin, in a venv under the target dir with pinned maturin, numpy and gymnasium)
//!    against gymnasium's `check_env` and a trace of the Rust env, bit for bit
//!    (`cargo xtask python`, see `python.rs`);
//! 2. wasm in Node: the same test bodies of the target-agnostic crates under
//!    wasm-bindgen-test (`cargo test --target wasm32-unknown-unknown --release -p …`);
//! 3. wasm in headless Chromium: the renderer's and the playground's `tests/browser.rs`
//!    (WebGL2 and WebGPU through wgpu, read back from a texture), with Debian's chromedriver;
//! 4. the playground site (`cargo xtask build-web`) and its end-to-end suite (playwright-core
//!    driving Debian's Chromium under `node --test`), once on WebGL2 and once on WebGPU.
//!
//! Missing tools are installed first (see `tools.rs`), so it runs on a fresh machine of this
//! kind. Unless already set, `REACHLAB_REQUIRE_ADAPTER=1` and `REACHLAB_REQUIRE_WEBGPU=1` make
//! the GPU tests fail instead of printing SKIPPED when lavapipe or WebGPU is missing (set them
//! to `0` to allow skipping).

use std::path::Path;
use std::process::Command;

use anyhow::Result;

use crate::{arrows, python, tools, web};

/// Crates whose tests also run as wasm in Node.
pub const WASM_NODE_PACKAGES: &[&str] = &[
    "kinematics",
    "geometry",
    "robots",
    "collision",
    "gym",
    "env",
    "policy",
    "eval",
    "rl",
    "session",
    "train-web",
    "planner",
    "reachlab-tests",
    // Not `playground`: its drop logic runs natively here and as wasm in Chromium (the e2e
    // suite's `urdf.test.mjs`); building it for this Node step too took a cold CI ≈ 15 min more
    // (its dependencies again, with this step's features).
];

/// Crates with a `tests/browser.rs` run in headless Chromium.
pub const BROWSER_PACKAGES: &[&str] = &["render", "playground"];

/// Installs what the tests need.
pub fn setup(root: &Path) -> Result<()> {
    tools::debian(tools::BROWSER_PACKAGES)?;
    tools::debian(tools::SLURM_PACKAGES)?;
    tools::lint_components()?;
    web::setup(root)?;
    tools::npm(&root.join("tests/e2e"))
}

/// Sets `name=1` on `cmd` unless the caller's environment sets it.
fn require(cmd: &mut Command, name: &str) {
    if std::env::var_os(name).is_none() {
        cmd.env(name, "1");
    }
}

/// Runs every test.
pub fn run(root: &Path, args: &[String]) -> Result<()> {
    // The dependency arrows first: a second, and nothing to install.
    arrows::run(root)?;
    if !args.iter().any(|a| a == "--no-install") {
        setup(root)?;
    }
    let runtime_dir = tools::private_runtime_dir()?;

    // Formatting and lints first: seconds, and they fail fast.
    tools::run(
        Command::new("cargo")
            .args(["fmt", "--all", "--check"])
            .current_dir(root),
    )?;
    tools::run(
        Command::new("cargo")
            .args([
                "clippy",
                "--workspace",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ])
            .current_dir(root),
    )?;

    let mut native = Command::new("cargo");
    native
        .args(["test", "--workspace"])
        .env("XDG_RUNTIME_DIR", &runtime_dir);
    require(&mut native, "REACHLAB_REQUIRE_ADAPTER");
    require(&mut native, "REACHLAB_REQUIRE_SLURM");
    tools::run(native.current_dir(root))?;

    // After the native tests, whose build of the env crates the wheel and the trace reuse.
    python::run(root, python::Mode::Test)?;

    let mut wasm = Command::new("cargo");
    wasm.args(["test", "--target", "wasm32-unknown-unknown", "--release"]);
    for p in WASM_NODE_PACKAGES {
        wasm.args(["-p", p]);
    }
    tools::run(wasm.current_dir(root))?;

    let mut browser = Command::new("cargo");
    browser.args(["test", "--target", "wasm32-unknown-unknown", "--release"]);
    for p in BROWSER_PACKAGES {
        browser.args(["-p", p]);
    }
    browser
        .args(["--test", "browser"])
        .env("CHROMEDRIVER", tools::CHROMEDRIVER)
        .env("XDG_RUNTIME_DIR", &runtime_dir);
    require(&mut browser, "REACHLAB_REQUIRE_WEBGPU");
    tools::run(browser.current_dir(root))?;

    web::build(root, false)?;
    web::e2e(root, false, false)?;
    eprintln!("all tests passed");
    Ok(())
}
