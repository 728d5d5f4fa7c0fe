//! The playground site: `cargo xtask build-web`, `serve`, `e2e` and `bench-web`.
//!
//! Building the site:
//! 1. `wasm-pack build crates/playground --target web --profile web --mode no-install --no-opt`
//!    — the workspace's size profile (`opt-level = "s"`, fat LTO, one codegen unit, panic
//!    abort); `--mode no-install` uses the `wasm-bindgen` CLI on PATH (installed at the exact
//!    version of the crate) and never downloads anything;
//! 2. `wasm-opt -Oz` from npm's `binaryen` (`web/package.json`; Debian's wasm-opt 108 breaks
//!    modules from Rust 1.95), with the wasm features Rust 1.95 emits;
//! 3. the module, its JS glue and `web/{index.html, main.js, style.css}` into `web/dist/`, every
//!    URL relative, so the folder works from any static host (GitHub Pages included);
//! 4. every policy of `pretrained/` into `web/dist/policies/` with a manifest (`policies.rs`):
//!    the page fetches the one chosen, it is not part of the wasm;
//! 5. `web/sw.js`, the service worker that keeps the page working offline, with the build's
//!    hash in its cache name ([`build_hash`]): a new build's worker drops older caches.
//!
//! The wasm is found under cargo's target directory: `CARGO_TARGET_DIR` when set (relative to
//! the repository root if relative), else `<repo>/target`.

use std::io::{BufRead as _, BufReader, Write as _};
use std::net::{TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::process::Command;

use anyhow::{Context as _, Result, bail};

use crate::{policies, tools};

/// The page's static files, copied from `web/` into the site.
/// The training worker's files, fetched only when a run starts (not part of the page weight).
const TRAINER_FILES: &[&str] = &["trainer_bg.wasm", "trainer.js", "train-worker.js"];

const STATIC_FILES: &[&str] = &[
    "index.html",
    "main.js",
    "style.css",
    "train.js",
    "train-worker.js",
];

/// The files the page loads (its weight): the wasm module, its JS glue and the static files.
const PAGE_FILES: &[&str] = &[
    "playground_bg.wasm",
    "playground.js",
    "index.html",
    "main.js",
    "style.css",
    "train.js",
    "sw.js",
];

/// The service worker, copied with [`BUILD_PLACEHOLDER`] replaced by the build's hash.
const SERVICE_WORKER: &str = "sw.js";

/// What `web/sw.js` says where the build's hash goes.
const BUILD_PLACEHOLDER: &str = "__REACHLAB_BUILD__";

/// `wasm-opt` settings: smallest size, and the wasm features Rust 1.95's output uses
/// (`../shared/toolchain.md`).
const WASM_OPT_ARGS: &[&str] = &[
    "-Oz",
    "--enable-bulk-memory",
    "--enable-nontrapping-float-to-int",
    "--enable-sign-ext",
    "--enable-mutable-globals",
    "--enable-reference-types",
    "--enable-multivalue",
];

/// The port `cargo xtask serve` listens on by default.
pub const DEFAULT_PORT: u16 = 8080;

/// Cargo's target directory: `CARGO_TARGET_DIR` (relative to `root` if relative), else
/// `<root>/target`.
pub fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR").filter(|v| !v.is_empty()) {
        Some(dir) => root.join(dir),
        None => root.join("target"),
    }
}

/// Where the built site goes.
pub fn site_dir(root: &Path) -> PathBuf {
    root.join("web/dist")
}

/// Installs what the site build needs (skipping what is there): the wasm32 target, the
/// `wasm-bindgen` CLI at the crate's exact version, wasm-pack, npm's binaryen.
pub fn setup(root: &Path) -> Result<()> {
    tools::wasm_target()?;
    tools::wasm_bindgen_cli(&tools::wasm_bindgen_version(root)?)?;
    tools::wasm_pack()?;
    tools::npm(&root.join("web"))
}

/// Builds the site into `web/dist` and prints its weight.
pub fn build(root: &Path, install: bool) -> Result<PathBuf> {
    if install {
        setup(root)?;
    }
    let pkg = target_dir(root).join("playground-pkg");
    wasm_pack(root, "crates/playground", "playground", &pkg, &[])?;
    // The training worker's module (fetched only when a run starts), with the commit a policy
    // trained in the tab records as its provenance.
    let trainer_pkg = target_dir(root).join("train-web-pkg");
    let commit = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(root)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned());
    wasm_pack(
        root,
        "crates/train-web",
        "trainer",
        &trainer_pkg,
        &[("REACHLAB_GIT_COMMIT", &commit)],
    )?;

    let site = site_dir(root);
    if site.exists() {
        std::fs::remove_dir_all(&site).with_context(|| format!("removing {}", site.display()))?;
    }
    std::fs::create_dir_all(&site).with_context(|| format!("creating {}", site.display()))?;
    let wasm_opt = root.join("web/node_modules/.bin/wasm-opt");
    if !wasm_opt.exists() {
        bail!(
            "{} is missing: run `cargo xtask setup` (npm ci in web/)",
            wasm_opt.display()
        );
    }
    for (dir, name) in [
        (&pkg, "playground_bg.wasm"),
        (&trainer_pkg, "trainer_bg.wasm"),
    ] {
        tools::run(
            Command::new(&wasm_opt)
                .args(WASM_OPT_ARGS)
                .arg(dir.join(name))
                .arg("-o")
                .arg(site.join(name)),
        )?;
    }
    for (from, name) in [
        (pkg.join("playground.js"), "playground.js"),
        (pkg.join("playground.d.ts"), "playground.d.ts"),
        (trainer_pkg.join("trainer.js"), "trainer.js"),
    ]
    .into_iter()
    .chain(STATIC_FILES.iter().map(|f| (root.join("web").join(f), *f)))
    {
        std::fs::copy(&from, site.join(name))
            .with_context(|| format!("copying {} into the site", from.display()))?;
    }
    let manifest = policies::copy_into_site(root, &site)?;
    let worker = std::fs::read_to_string(root.join("web").join(SERVICE_WORKER))
        .with_context(|| format!("reading web/{SERVICE_WORKER}"))?;
    if !worker.contains(BUILD_PLACEHOLDER) {
        bail!("web/{SERVICE_WORKER} has no {BUILD_PLACEHOLDER} for the build's hash");
    }
    let hash = build_hash(&site)?;
    std::fs::write(
        site.join(SERVICE_WORKER),
        worker.replace(BUILD_PLACEHOLDER, &hash),
    )
    .with_context(|| format!("writing {SERVICE_WORKER} into the site"))?;
    print_weight(&site)?;
    policies::print_sizes(&manifest);
    Ok(site)
}

/// `wasm-pack build <krate>` into `out_dir` as `<out_name>.js` and `<out_name>_bg.wasm` (the
/// workspace's `web` profile, the `wasm-bindgen` CLI on PATH, no wasm-opt: the caller runs it).
fn wasm_pack(
    root: &Path,
    krate: &str,
    out_name: &str,
    out_dir: &Path,
    env: &[(&str, &str)],
) -> Result<()> {
    let mut command = Command::new("wasm-pack");
    for (k, v) in env {
        command.env(k, v);
    }
    tools::run(
        command
            .args(["build", krate, "--target", "web"])
            .args([
                "--profile",
                "web",
                "--mode",
                "no-install",
                "--no-opt",
                "--no-pack",
            ])
            .args(["--out-name", out_name, "--out-dir"])
            .arg(out_dir)
            .current_dir(root),
    )
}

/// A hash of the site's page files and policy manifest (FNV-1a, 64 bits, hex): the service
/// worker's cache name, so that each build caches apart.
fn build_hash(site: &Path) -> Result<String> {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let files = PAGE_FILES
        .iter()
        .filter(|f| **f != SERVICE_WORKER)
        .copied()
        .chain(["policies/manifest.json"]);
    for name in files {
        let path = site.join(name);
        let bytes = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
        for byte in name.bytes().chain(bytes) {
            hash ^= u64::from(byte);
            hash = hash.wrapping_mul(0x0100_0000_01b3);
        }
    }
    Ok(format!("{hash:016x}"))
}

/// Prints each page file's size, raw and gzipped (`gzip -9`, as a static host would serve it),
/// then the training worker's files.
fn print_weight(site: &Path) -> Result<()> {
    eprintln!("page weight ({}):", site.display());
    let (_, gzip_total) = print_sizes(site, PAGE_FILES, "total")?;
    eprintln!(
        "  {:<20} ({:.2} MB gzip; budget 1.5 MB)",
        "",
        gzip_total as f64 / 1e6
    );
    eprintln!("training worker (fetched when a run starts, not part of the page weight):");
    print_sizes(site, TRAINER_FILES, "total")?;
    Ok(())
}

/// Prints the raw and gzipped size of each of `names` in `site` and their total; returns the
/// totals.
fn print_sizes(site: &Path, names: &[&str], total: &str) -> Result<(u64, u64)> {
    let (mut raw_total, mut gzip_total) = (0, 0);
    for name in names {
        let path = site.join(name);
        let raw = std::fs::metadata(&path)
            .with_context(|| format!("reading {}", path.display()))?
            .len();
        let gzip = gzip_size(&path)?;
        eprintln!("  {name:<20} {raw:>9} B  {gzip:>8} B gzip");
        raw_total += raw;
        gzip_total += gzip;
    }
    eprintln!("  {total:<20} {raw_total:>9} B  {gzip_total:>8} B gzip");
    Ok((raw_total, gzip_total))
}

/// The size of `path` gzipped with `gzip -9`.
pub fn gzip_size(path: &Path) -> Result<u64> {
    let out = Command::new("gzip")
        .args(["-9", "-c"])
        .arg(path)
        .output()
        .context("running gzip")?;
    if !out.status.success() {
        bail!("gzip failed on {}", path.display());
    }
    Ok(out.stdout.len() as u64)
}

/// Builds the site and serves it on `http://127.0.0.1:<port>` until interrupted.
pub fn serve(root: &Path, port: u16, install: bool) -> Result<()> {
    let site = build(root, install)?;
    let listener = TcpListener::bind(("127.0.0.1", port))
        .with_context(|| format!("cannot listen on 127.0.0.1:{port} (is it in use? try --port)"))?;
    eprintln!(
        "serving {} on http://127.0.0.1:{port}/ (Ctrl-C stops)",
        site.display()
    );
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        let site = site.clone();
        std::thread::spawn(move || {
            if let Err(e) = respond(stream, &site) {
                eprintln!("request failed: {e:#}");
            }
        });
    }
    Ok(())
}

/// Answers one HTTP/1.1 request (GET or HEAD of a file in `site`; the connection closes).
fn respond(stream: TcpStream, site: &Path) -> Result<()> {
    let mut reader = BufReader::new(&stream);
    let mut request = String::new();
    reader.read_line(&mut request)?;
    // Skip the headers.
    let mut line = String::new();
    while reader.read_line(&mut line)? > 2 {
        line.clear();
    }
    let mut parts = request.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    let (status, content_type, body) = match (method, resolve(site, target)) {
        ("GET" | "HEAD", Some(path)) => match std::fs::read(&path) {
            Ok(body) => ("200 OK", content_type(&path), body),
            Err(_) => ("404 Not Found", "text/plain", b"not found\n".to_vec()),
        },
        ("GET" | "HEAD", None) => ("404 Not Found", "text/plain", b"not found\n".to_vec()),
        _ => (
            "405 Method Not Allowed",
            "text/plain",
            b"only GET and HEAD\n".to_vec(),
        ),
    };
    let mut out = &stream;
    write!(
        out,
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\n\
         Cache-Control: no-cache\r\nConnection: close\r\n\r\n",
        body.len()
    )?;
    if method != "HEAD" {
        out.write_all(&body)?;
    }
    Ok(())
}

/// The file a request target names inside `site` (`/` is `index.html`; the query is ignored;
/// `..` and other escapes are refused).
fn resolve(site: &Path, target: &str) -> Option<PathBuf> {
    let path = target.split(['?', '#']).next().unwrap_or("/");
    let relative = Path::new(path.trim_start_matches('/'));
    if !relative
        .components()
        .all(|c| matches!(c, Component::Normal(_)))
    {
        return None;
    }
    let file = site.join(relative);
    let file = if file.is_dir() {
        file.join("index.html")
    } else {
        file
    };
    file.is_file().then_some(file)
}

fn content_type(path: &Path) -> &'static str {
    match path.extension().and_then(|e| e.to_str()) {
        Some("html") => "text/html; charset=utf-8",
        Some("js" | "mjs") => "text/javascript; charset=utf-8",
        Some("css") => "text/css; charset=utf-8",
        Some("wasm") => "application/wasm",
        Some("json") => "application/json",
        Some("png") => "image/png",
        Some("ts") => "text/plain; charset=utf-8",
        _ => "application/octet-stream",
    }
}

/// The e2e suite's files: IK mode and the page itself, Policy mode, then the faults the page
/// survives (GPU loss, panics, bad files and URLs, drops, same origin, offline), E3, Compare
/// (RRT-Connect beside the policy), the lab sheets' page steps, a robot of one's own dropped
/// onto the page, and training in the tab.
pub const E2E_FILES: [&str; 8] = [
    "playground.test.mjs",
    "policy.test.mjs",
    "faults.test.mjs",
    "e3.test.mjs",
    "compare.test.mjs",
    "labs.test.mjs",
    "urdf.test.mjs",
    "train.test.mjs",
];

/// The two e2e runs: the Chromium flags each uses live in `tests/e2e/browser.mjs`.
pub const E2E_BACKENDS: [&str; 2] = ["webgl2", "webgpu"];

/// Runs the end-to-end suite (`node --test`) against the built site, once per backend.
/// `update_screenshot` lets the WebGL2 run write `docs/screenshot.png`.
///
/// First `train eval` runs natively on every shipped policy (`policies::expected_figures`):
/// the suite checks that `runEpisodes` in the page gives the same figures.
pub fn e2e(root: &Path, install: bool, update_screenshot: bool) -> Result<()> {
    let e2e = root.join("tests/e2e");
    if install {
        tools::npm(&e2e)?;
    }
    let expected = e2e.join("artifacts/expected.json");
    policies::expected_figures(root, &expected)?;
    // `train.test.mjs` checks the policy a tab trained with `train eval`.
    let train = tools::workspace_binaries(root)?.join("train");
    for backend in E2E_BACKENDS {
        let mut cmd = Command::new("node");
        cmd.args(["--test", "--test-concurrency=1"])
            .args(E2E_FILES)
            .env("REACHLAB_E2E_BACKEND", backend)
            .env("REACHLAB_SITE_DIR", site_dir(root))
            .env("REACHLAB_E2E_EXPECTED", &expected)
            .env("REACHLAB_TRAIN_BIN", &train)
            .current_dir(&e2e);
        if update_screenshot && backend == "webgl2" {
            cmd.env(
                "REACHLAB_UPDATE_SCREENSHOT",
                root.join("docs/screenshot.png"),
            );
        }
        tools::run(&mut cmd)?;
    }
    Ok(())
}

/// Prints the page's budgets: weight, first-frame time and frame times on both backends.
pub fn bench(root: &Path, install: bool) -> Result<()> {
    let site = build(root, install)?;
    let e2e = root.join("tests/e2e");
    if install {
        tools::npm(&e2e)?;
    }
    // The native run of the tab's training benchmark, in the same run (a release build: the
    // figure is a speed).
    tools::run(
        Command::new("cargo")
            .args(["build", "-q", "--release", "-p", "train"])
            .current_dir(root),
    )?;
    let train = target_dir(root).join("release/train");
    tools::run(
        Command::new("node")
            .arg("bench.mjs")
            .env("REACHLAB_SITE_DIR", site)
            .env("REACHLAB_TRAIN_BIN", train)
            .current_dir(e2e),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_resolve_inside_the_site_only() {
        let site = std::env::temp_dir().join(format!("reachlab-site-{}", std::process::id()));
        std::fs::create_dir_all(&site).unwrap();
        std::fs::write(site.join("index.html"), "<!doctype html>").unwrap();
        std::fs::write(site.join("playground_bg.wasm"), b"\0asm").unwrap();
        assert_eq!(resolve(&site, "/"), Some(site.join("index.html")));
        assert_eq!(resolve(&site, "/?robot=ur3"), Some(site.join("index.html")));
        assert_eq!(
            resolve(&site, "/playground_bg.wasm"),
            Some(site.join("playground_bg.wasm"))
        );
        assert_eq!(resolve(&site, "/../Cargo.toml"), None);
        assert_eq!(resolve(&site, "/missing.js"), None);
        assert_eq!(
            content_type(&site.join("playground_bg.wasm")),
            "application/wasm"
        );
        std::fs::remove_dir_all(&site).unwrap();
    }

    #[test]
    fn target_dir_defaults_under_the_root() {
        let root = Path::new("/repo");
        let dir = target_dir(root);
        match std::env::var_os("CARGO_TARGET_DIR") {
            Some(v) if !v.is_empty() => assert_eq!(dir, root.join(v)),
            _ => assert_eq!(dir, root.join("target")),
        }
    }
}
