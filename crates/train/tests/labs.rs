//! The lab sheets' commands (`docs/labs/*.md`): every `cargo run -p train --release -- …` line
//! of their `sh` blocks parses, subcommand and flags, with the `train` binary of this build (run
//! with `--help` appended: clap checks every argument before it prints the help). A renamed
//! subcommand or flag fails here instead of in a class. The page steps of the same sheets run
//! in the e2e suite (`tests/e2e/labs.test.mjs`).

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used)]

use std::path::Path;
use std::process::Command;

const PREFIX: &str = "cargo run -p train --release --";

/// Every command line of the sheets' `sh` blocks, with its sheet.
fn commands() -> Vec<(String, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/labs");
    let mut sheets: Vec<_> = std::fs::read_dir(&dir)
        .expect("docs/labs")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "md"))
        .collect();
    sheets.sort();
    let mut out = Vec::new();
    for sheet in sheets {
        let text = std::fs::read_to_string(&sheet).expect("read sheet");
        let name = sheet
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut in_sh = false;
        for line in text.lines() {
            let trimmed = line.trim();
            if trimmed.starts_with("```") {
                in_sh = trimmed == "```sh";
                continue;
            }
            if in_sh {
                out.push((name.clone(), trimmed.to_owned()));
            }
        }
    }
    out
}

#[test]
fn every_train_command_of_the_lab_sheets_parses() {
    let commands = commands();
    let train: Vec<_> = commands
        .iter()
        .filter(|(_, c)| c.starts_with(PREFIX))
        .collect();
    assert!(
        train.len() >= 8,
        "the sheets name {} train commands",
        train.len()
    );
    for (sheet, line) in &commands {
        assert!(
            line.is_empty() || line.starts_with(PREFIX),
            "{sheet}: a command this test cannot check: {line}"
        );
    }
    for (sheet, line) in train {
        let args: Vec<&str> = line[PREFIX.len()..].split_whitespace().collect();
        let out = Command::new(env!("CARGO_BIN_EXE_train"))
            .args(&args)
            .arg("--help")
            .output()
            .expect("run train");
        assert!(
            out.status.success(),
            "{sheet}: `{line}` does not parse:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn a_bad_flag_is_caught_by_the_same_check() {
    let out = Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["plot", "runs/x", "--no-such-flag", "--help"])
        .output()
        .expect("run train");
    assert!(!out.status.success(), "clap checks flags before --help");
}
