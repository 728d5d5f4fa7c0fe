use env::EnvError;
use thiserror::Error;

/// Why the binding refused a call (the Python module maps each to a `ValueError` or a
/// `RuntimeError` with this message). Every refusal leaves the environments untouched.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum BindError {
    /// The environment refused (unknown robot or environment, bad options or action, …).
    #[error(transparent)]
    Env(#[from] EnvError),
    /// A batch of the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Lengths {
        /// What the batch holds.
        what: &'static str,
        /// The length that fits.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A cause name that no step reports.
    #[error(
        "unknown cause `{0}` (known: out_of_search_box, ik_not_converged, near_singular, self_collision, obstacle_collision, time_limit)"
    )]
    UnknownCause(String),
    /// `step` before the first `reset`.
    #[error("call reset before step")]
    NotReset,
    /// A batch of no environments.
    #[error("a vector env needs at least one environment")]
    Empty,
    /// The invalid action of one environment of a batch.
    #[error("environment {index}: {source}")]
    InBatch {
        /// The environment's index in the batch.
        index: usize,
        /// What it refused.
        source: EnvError,
    },
}
