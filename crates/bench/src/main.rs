//! reachlab benchmarks: commands that measure and print figures (never assertions on time).
//!
//! ```text
//! cargo run --release -p bench -- kinematics [--reference DIR]
//! cargo run --release -p bench -- env [--quick]
//! ```

mod env_bench;
mod kinematics_bench;

use anyhow::{Result, bail};

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("kinematics") => kinematics_bench::run(&args[1..]),
        Some("svd") => kinematics_bench::svd_cost(),
        Some("env") => env_bench::run(&args[1..]),
        _ => bail!("usage: bench kinematics [--reference DIR] | env [--quick] | svd"),
    }
}

/// Median of a sample (sorts it).
pub(crate) fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    if values.is_empty() {
        f64::NAN
    } else {
        values[values.len() / 2]
    }
}

/// The reference folder: `--reference DIR`, else `REACHLAB_REFERENCE_DIR`, else
/// `../shared/reference` beside the repository.
pub(crate) fn reference_dir(args: &[String]) -> std::path::PathBuf {
    if let Some(i) = args.iter().position(|a| a == "--reference")
        && let Some(dir) = args.get(i + 1)
    {
        return dir.into();
    }
    std::env::var("REACHLAB_REFERENCE_DIR").map_or_else(
        |_| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/reference"),
        Into::into,
    )
}
