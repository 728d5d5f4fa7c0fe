//! The paper's evaluation recipe lives in the `eval` crate; this module adds reading a log file.

use std::path::Path;

use anyhow::{Context, Result};
pub use eval::metrics::*;

/// Reads a training log (see [`eval::parse_log`]).
///
/// # Errors
/// A missing file or column, an unparsable number.
pub fn read_log(path: &Path) -> Result<Vec<LogRow>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    parse_log(&text).with_context(|| format!("parsing {}", path.display()))
}
