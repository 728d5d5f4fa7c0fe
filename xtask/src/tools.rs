//! Installing what the tests and the web build need, skipping what is already there. Everything
//! comes from the registries this machine kind reaches (rustup, crates.io, Debian, npm): no step
//! downloads a binary from anywhere else.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context, Result, bail};

/// Runs a command, echoing it and, when it ends, how long it took (CI has a time budget);
/// fails with its status.
pub fn run(cmd: &mut Command) -> Result<()> {
    eprintln!("+ {}", describe(cmd));
    let start = std::time::Instant::now();
    let status = cmd
        .status()
        .with_context(|| format!("cannot start {}", describe(cmd)))?;
    let elapsed = start.elapsed().as_secs_f64();
    if !status.success() {
        bail!(
            "`{}` failed with {status} after {elapsed:.0} s",
            describe(cmd)
        );
    }
    let short: String = describe(cmd).chars().take(60).collect();
    eprintln!("  ({elapsed:.0} s: {short}…)");
    Ok(())
}

fn describe(cmd: &Command) -> String {
    let mut s = cmd.get_program().to_string_lossy().into_owned();
    for a in cmd.get_args() {
        s.push(' ');
        s.push_str(&a.to_string_lossy());
    }
    s
}

/// Output of a command, or `None` if it cannot run or fails.
pub fn output(program: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(program).args(args).output().ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The exact `wasm-bindgen` crate version in the lock file (the CLI must match it).
pub fn wasm_bindgen_version(root: &Path) -> Result<String> {
    let lock = std::fs::read_to_string(root.join("Cargo.lock")).context("reading Cargo.lock")?;
    let mut lines = lock.lines();
    while let Some(line) = lines.next() {
        if line == "name = \"wasm-bindgen\""
            && let Some(v) = lines.next().and_then(|l| l.strip_prefix("version = \""))
        {
            return Ok(v.trim_end_matches('"').to_owned());
        }
    }
    bail!("Cargo.lock has no wasm-bindgen package")
}

/// `rustup component add clippy rustfmt` unless both answer `--version`.
pub fn lint_components() -> Result<()> {
    let present = |tool: &str| {
        Command::new("cargo")
            .args([tool, "--version"])
            .output()
            .is_ok_and(|o| o.status.success())
    };
    if present("clippy") && present("fmt") {
        return Ok(());
    }
    run(Command::new("rustup").args(["component", "add", "clippy", "rustfmt"]))
}

/// `rustup target add wasm32-unknown-unknown` unless installed.
pub fn wasm_target() -> Result<()> {
    let installed = output("rustup", &["target", "list", "--installed"]).unwrap_or_default();
    if installed
        .lines()
        .any(|l| l.trim() == "wasm32-unknown-unknown")
    {
        return Ok(());
    }
    run(Command::new("rustup").args(["target", "add", "wasm32-unknown-unknown"]))
}

/// `wasm-bindgen` and `wasm-bindgen-test-runner` at exactly `version`, from crates.io.
pub fn wasm_bindgen_cli(version: &str) -> Result<()> {
    let have = output("wasm-bindgen", &["--version"]).unwrap_or_default();
    let runner = output("wasm-bindgen-test-runner", &["--version"]).is_some()
        || Command::new("wasm-bindgen-test-runner")
            .arg("--help")
            .output()
            .is_ok();
    if have.split_whitespace().nth(1) == Some(version) && runner {
        return Ok(());
    }
    // Without --locked: with it, resolution fails on a dependency version the registry lacks.
    run(Command::new("cargo").args(["install", "wasm-bindgen-cli", "--version", version]))
}

/// The wasm-pack version `cargo xtask setup` installs.
pub const WASM_PACK_VERSION: &str = "0.15.1";

/// `wasm-pack` at [`WASM_PACK_VERSION`], from crates.io (it is always run with
/// `--mode no-install --no-opt`, so it never downloads a tool itself).
pub fn wasm_pack() -> Result<()> {
    let have = output("wasm-pack", &["--version"]).unwrap_or_default();
    if have.split_whitespace().nth(1) == Some(WASM_PACK_VERSION) {
        return Ok(());
    }
    run(Command::new("cargo").args(["install", "wasm-pack", "--version", WASM_PACK_VERSION]))
}

/// The Debian packages the browser and GPU tests use: Chromium and its WebDriver, and Mesa's
/// Vulkan drivers (lavapipe) for native offscreen rendering without a GPU.
pub const BROWSER_PACKAGES: &[&str] = &[
    "chromium",
    "chromium-driver",
    "mesa-vulkan-drivers",
    "libvulkan1",
];

/// A one-node Slurm for `crates/train/tests/slurm.rs` (the test configures and starts it).
pub const SLURM_PACKAGES: &[&str] = &["slurm-wlm", "munge"];

/// Debian's Chromium WebDriver (wasm-bindgen-test-runner's `CHROMEDRIVER`).
pub const CHROMEDRIVER: &str = "/usr/bin/chromedriver";

/// A private `XDG_RUNTIME_DIR` for Mesa (it warns when the variable is unset or shared).
pub fn private_runtime_dir() -> Result<PathBuf> {
    let dir = std::env::temp_dir().join(format!("reachlab-xdg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700))
            .with_context(|| format!("restricting {}", dir.display()))?;
    }
    Ok(dir)
}

fn is_root() -> bool {
    output("id", &["-u"]).is_some_and(|s| s.trim() == "0")
}

/// Debian packages, installed with apt-get when missing (needs root).
pub fn debian(packages: &[&str]) -> Result<()> {
    let missing: Vec<&str> = packages
        .iter()
        .copied()
        .filter(|p| {
            output("dpkg-query", &["-W", "-f=${Status}", p])
                .is_none_or(|s| !s.contains("install ok installed"))
        })
        .collect();
    if missing.is_empty() {
        return Ok(());
    }
    if !is_root() {
        bail!(
            "missing Debian packages {missing:?}: run `sudo apt-get install -y {}`",
            missing.join(" ")
        );
    }
    run(Command::new("apt-get").arg("update").arg("-qq"))?;
    run(Command::new("apt-get")
        .args(["install", "-y", "-qq", "--no-install-recommends"])
        .args(&missing)
        .env("DEBIAN_FRONTEND", "noninteractive"))
}

/// `npm ci` (or `npm install` without a lock) in `dir` unless `node_modules` is current.
pub fn npm(dir: &Path) -> Result<()> {
    let stamp = dir.join("node_modules/.package-lock.json");
    let lock = dir.join("package-lock.json");
    let current = match (std::fs::metadata(&stamp), std::fs::metadata(&lock)) {
        (Ok(s), Ok(l)) => s.modified().ok() >= l.modified().ok(),
        _ => false,
    };
    if current {
        return Ok(());
    }
    let verb = if lock.exists() { "ci" } else { "install" };
    run(Command::new("npm")
        .arg(verb)
        .arg("--no-audit")
        .arg("--no-fund")
        .current_dir(dir))
}

/// Builds the workspace's binaries and examples as `cargo test --workspace` builds them (every
/// member's features unified, dev-dependencies' included) and returns the folder they are in
/// (`<target>/debug`). Run after the tests it rebuilds nothing; `cargo run -p train` instead
/// resolves train's features alone and rebuilds burn, tract and all above them (689 s of a
/// cold CI run).
///
/// # Errors
/// A failed build.
pub fn workspace_binaries(root: &Path) -> Result<PathBuf> {
    run(Command::new("cargo")
        .args(["build", "-q", "--workspace", "--bins", "--examples"])
        .current_dir(root))?;
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .filter(|v| !v.is_empty())
        .map_or_else(|| root.join("target"), |dir| root.join(dir));
    Ok(target.join("debug"))
}
