//! reachlab's developer commands. Run `cargo xtask help`.

mod robots;
mod test;
mod tools;

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

const HELP: &str = "\
cargo xtask <command>

  test [--no-install]
                  run every test (native, wasm in Node); installs missing tools first
  setup           install what the tests need (wasm32 target, wasm-bindgen-cli, ...)
  robots [--from FILE] [--out DIR]
                  write robots/<id>/{<id>.urdf, reach.toml} from the paper's robot numbers
                  (default: ../shared/reference/robots.json beside the repository)
  help            this text
";

/// The repository root (the parent of this crate).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(command) = args.first() else {
        print!("{HELP}");
        return Ok(());
    };
    match command.as_str() {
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
        "setup" => test::setup(&root()),
        "help" | "--help" | "-h" => {
            print!("{HELP}");
            Ok(())
        }
        other => bail!("unknown command `{other}`\n\n{HELP}"),
    }
}
