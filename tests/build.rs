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
}
