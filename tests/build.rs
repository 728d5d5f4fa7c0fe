//! Locates the reference folder. Native tests read it at run time (`REACHLAB_REFERENCE_DIR`,
//! default `../shared/reference` beside the repository); wasm tests cannot open files, so for
//! `wasm32` the files present at build time are embedded.

use std::path::PathBuf;
use std::{env, fs};

const FILES: [&str; 5] = [
    "robots.json",
    "fk_cases.json",
    "ik_cases.json",
    "collision_cases.json",
    "env_traces.json",
];

fn main() {
    println!("cargo::rerun-if-env-changed=REACHLAB_REFERENCE_DIR");
    println!("cargo::rerun-if-env-changed=REACHLAB_REQUIRE_REFERENCE");
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").unwrap_or_default());
    let repo = manifest.parent().map(PathBuf::from).unwrap_or_default();
    let default_dir = repo.join("..").join("shared").join("reference");
    let out = PathBuf::from(env::var("OUT_DIR").unwrap_or_default());
    let wasm = env::var("CARGO_CFG_TARGET_ARCH").is_ok_and(|a| a == "wasm32");

    let mut code = format!(
        "/// The default reference folder: `../shared/reference` beside the repository.\n\
         pub const DEFAULT_DIR: &str = {:?};\n",
        default_dir.display().to_string()
    );
    if wasm {
        let dir = env::var("REACHLAB_REFERENCE_DIR")
            .map(PathBuf::from)
            .unwrap_or(default_dir);
        let require = env::var("REACHLAB_REQUIRE_REFERENCE").is_ok_and(|v| v == "1");
        code.push_str(&format!(
            "/// The folder embedded at build time.\npub const EMBEDDED_DIR: &str = {:?};\n\
             /// `REACHLAB_REQUIRE_REFERENCE=1` at build time.\npub const REQUIRE: bool = {require};\n\
             /// The embedded files.\npub static FILES: &[(&str, &str)] = &[\n",
            dir.display().to_string()
        ));
        println!("cargo::rerun-if-changed={}", dir.display());
        for name in FILES {
            let path = dir.join(name);
            println!("cargo::rerun-if-changed={}", path.display());
            if path.is_file() {
                let copy = out.join(name);
                if fs::copy(&path, &copy).is_ok() {
                    code.push_str(&format!(
                        "    ({name:?}, include_str!({:?})),\n",
                        copy.display().to_string()
                    ));
                }
            }
        }
        code.push_str("];\n");
    }
    if let Err(e) = fs::write(out.join("reference_paths.rs"), code) {
        panic!("cannot write the generated reference module: {e}");
    }
    if let Err(e) = fs::write(
        out.join("pretrained_index.rs"),
        pretrained_index(&repo.join("pretrained")),
    ) {
        panic!("cannot write the generated pretrained index: {e}");
    }
}

/// Every `pretrained/<robot>/<env>/<algo>/policy.json` with its weights, embedded, so that the
/// shipped policies are tested on both targets without a list to keep up to date.
fn pretrained_index(root: &std::path::Path) -> String {
    println!("cargo::rerun-if-changed={}", root.display());
    let mut found = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        println!("cargo::rerun-if-changed={}", dir.display());
        let Ok(entries) = fs::read_dir(&dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n == "policy.json") {
                found.push(path);
            }
        }
    }
    found.sort();
    let mut code = String::from(
        "/// The policies of `pretrained/`, embedded.\npub static SHIPPED: &[ShippedPolicy] = &[\n",
    );
    for json_path in found {
        println!("cargo::rerun-if-changed={}", json_path.display());
        let Some(dir) = json_path.parent() else {
            continue;
        };
        let text = fs::read_to_string(&json_path).unwrap_or_default();
        let weights = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v["weights"].as_str().map(str::to_owned))
            .unwrap_or_else(|| "actor.bpk".into());
        let weights_path = dir.join(&weights);
        println!("cargo::rerun-if-changed={}", weights_path.display());
        let name = dir
            .strip_prefix(root)
            .map(|p| p.to_string_lossy().replace('\\', "/"))
            .unwrap_or_default();
        code.push_str(&format!(
            "    ShippedPolicy {{ dir: {name:?}, json: include_str!({:?}), weights: include_bytes!({:?}) }},\n",
            json_path.display().to_string(),
            weights_path.display().to_string()
        ));
    }
    code.push_str("];\n");
    code
}
