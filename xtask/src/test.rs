//! `cargo xtask test`: every test of the project, in one command.
//!
//! 1. native: `cargo test --workspace` (unit tests, cross-crate tests in `tests/`, doc tests);
//! 2. wasm in Node: the same test bodies of the target-agnostic crates under
//!    wasm-bindgen-test (`cargo test --target wasm32-unknown-unknown --release -p …`).
//!
//! Missing tools are installed first (see `tools.rs`), so it runs on a fresh machine of this kind.

use std::path::Path;
use std::process::Command;

use anyhow::Result;

use crate::tools;

/// Crates whose tests also run as wasm in Node.
pub const WASM_NODE_PACKAGES: &[&str] = &["kinematics", "robots", "collision", "gym", "env", "reachlab-tests"];

/// Installs what the tests need.
pub fn setup(root: &Path) -> Result<()> {
    tools::wasm_target()?;
    tools::wasm_bindgen_cli(&tools::wasm_bindgen_version(root)?)?;
    Ok(())
}

/// Runs every test.
pub fn run(root: &Path, args: &[String]) -> Result<()> {
    if !args.iter().any(|a| a == "--no-install") {
        setup(root)?;
    }
    tools::run(Command::new("cargo").args(["test", "--workspace"]).current_dir(root))?;

    let mut wasm = Command::new("cargo");
    wasm.args(["test", "--target", "wasm32-unknown-unknown", "--release"]);
    for p in WASM_NODE_PACKAGES {
        wasm.args(["-p", p]);
    }
    tools::run(wasm.current_dir(root))?;
    eprintln!("all tests passed");
    Ok(())
}
