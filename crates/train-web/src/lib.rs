//! Training in the browser tab. The page (`web/train.js`) starts a module Web Worker
//! (`web/train-worker.js`) that loads this crate's wasm, a bundle of its own beside the
//! playground's, fetched only when a run starts, so the page itself stays as light as before.
//! The worker steps a [`session::Session`] in slices and posts progress, the curve and the
//! current actor; the page plans with that actor (`reachlab.loadTrainedPolicy`).
//!
//! - [`zip`]: the download, `policy.json` and the weights in a zip, named after the run, which
//!   `train eval` and a drop onto the page both read;
//! - `worker` (wasm32 only): [`TrainWorker`](worker::TrainWorker), what the worker drives.

#[cfg(target_arch = "wasm32")]
pub mod worker;
pub mod zip;

pub use zip::{EVAL_EPISODES, EVAL_FIRST_SEED, GIT_COMMIT, ZipError, download_name, policy_zip};
