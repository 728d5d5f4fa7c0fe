//! What `web/train-worker.js`, a module Web Worker, drives: a [`TrainWorker`] stepped in
//! slices (a few hundred steps each, then the worker reads its messages), so the page keeps
//! drawing while a policy trains. No threads, no SharedArrayBuffer: the worker's own wasm
//! instance, burn's flex backend, synchronous tensors.

use burn::tensor::Device;
use js_sys::{Object, Reflect, Uint8Array};
use wasm_bindgen::prelude::{JsError, JsValue, wasm_bindgen};

use crate::zip as training;
use crate::{EVAL_EPISODES, EVAL_FIRST_SEED};
use session::{Session, SessionSpec};

/// Shows a panic's message in the worker's console (the page sees the worker's error event).
#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// A run trained in the worker.
#[wasm_bindgen]
pub struct TrainWorker {
    session: Session,
    /// A robot dropped onto the page: its URDF and reach-spec texts (`None`: built in).
    robot: Option<(String, String)>,
}

/// The package of a robot dropped onto the page, from its texts.
fn package(robot: &Option<(String, String)>) -> Result<Option<robots::RobotPackage>, JsError> {
    robot
        .as_ref()
        .map(|(urdf, toml)| {
            robots::RobotPackage::from_strs(urdf, toml)
                .map_err(|e| js(format!("the dropped robot: {e}")))
        })
        .transpose()
}

/// Both texts, or neither.
fn texts(urdf: Option<String>, toml: Option<String>) -> Result<Option<(String, String)>, JsError> {
    match (urdf, toml) {
        (Some(u), Some(t)) => Ok(Some((u, t))),
        (None, None) => Ok(None),
        _ => Err(js("a dropped robot needs both its URDF and its reach.toml")),
    }
}

fn js(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

fn json(value: &impl serde::Serialize) -> Result<String, JsError> {
    serde_json::to_string(value).map_err(js)
}

#[wasm_bindgen]
impl TrainWorker {
    /// A new run from its spec's JSON (`session::SessionSpec`: `{ env: { robot, env },
    /// algo, her, preset, overrides, seed }`), for a robot dropped onto the page when `urdf`
    /// and `toml` give its texts. Throws for an unknown robot, algorithm or preset, and for
    /// overrides that cannot train (naming the key).
    #[wasm_bindgen(constructor)]
    pub fn new(
        spec: &str,
        urdf: Option<String>,
        toml: Option<String>,
    ) -> Result<TrainWorker, JsError> {
        let spec: SessionSpec =
            serde_json::from_str(spec).map_err(|e| js(format!("the run's settings: {e}")))?;
        let robot = texts(urdf, toml)?;
        let session =
            Session::new_with(spec, package(&robot)?, &Device::flex().autodiff()).map_err(js)?;
        Ok(Self { session, robot })
    }

    /// A run from the blob [`TrainWorker::to_bytes`] wrote, continuing where it was (with the
    /// dropped robot's texts when it was trained for one).
    #[wasm_bindgen(js_name = fromBytes)]
    pub fn from_bytes(
        bytes: &[u8],
        urdf: Option<String>,
        toml: Option<String>,
    ) -> Result<TrainWorker, JsError> {
        let robot = texts(urdf, toml)?;
        let session = Session::from_bytes_with(bytes, package(&robot)?, &Device::flex().autodiff())
            .map_err(js)?;
        Ok(Self { session, robot })
    }

    /// Trains at least `min_steps` steps, then to the episode's end; returns the steps taken.
    /// Throws after a non-finite loss (nothing was updated with it).
    pub fn run(&mut self, min_steps: u32) -> Result<u32, JsError> {
        let taken = self.session.run(u64::from(min_steps)).map_err(js)?;
        Ok(u32::try_from(taken).unwrap_or(u32::MAX))
    }

    /// `session::Progress` as JSON.
    pub fn progress(&self) -> Result<String, JsError> {
        json(&self.session.progress())
    }

    /// The curve's points from index `from` on, as JSON.
    pub fn curve(&self, from: usize) -> Result<String, JsError> {
        json(&self.session.curve().get(from..).unwrap_or_default())
    }

    /// The spec as JSON.
    pub fn spec(&self) -> Result<String, JsError> {
        json(self.session.spec())
    }

    /// The whole run as one blob (for IndexedDB).
    #[wasm_bindgen(js_name = toBytes)]
    pub fn to_bytes(&self) -> Result<Vec<u8>, JsError> {
        self.session.to_bytes().map_err(js)
    }

    /// The paper's Tables 5–6 test on the policy as it is now (seeds 1000–1099, greedy), as
    /// JSON (`session::Evaluation`).
    pub fn evaluate(&mut self) -> Result<String, JsError> {
        let e = self
            .session
            .evaluate(EVAL_EPISODES, EVAL_FIRST_SEED, &Device::flex())
            .map_err(js)?;
        json(&e)
    }

    /// `{ json, weights }`: the policy's files now (what the page plans with), its
    /// evaluation the last one taken.
    #[wasm_bindgen(js_name = policyFiles)]
    pub fn policy_files(&self) -> Result<JsValue, JsError> {
        let files = self.files()?;
        let out = Object::new();
        let set = |k: &str, v: &JsValue| Reflect::set(&out, &k.into(), v).map(drop);
        set("json", &files.json.as_str().into())
            .and_then(|()| {
                set(
                    "weights",
                    &Uint8Array::from(files.weights.as_slice()).into(),
                )
            })
            .map_err(|_| js("could not build the policy's files"))?;
        Ok(out.into())
    }

    /// The download: a zip of `policy.json` and the weights (and, for a dropped robot, its
    /// URDF and reach.toml under `robot/`).
    #[wasm_bindgen(js_name = policyZip)]
    pub fn policy_zip(&self) -> Result<Vec<u8>, JsError> {
        let robot = self.robot.as_ref().map(|(u, t)| (u.as_str(), t.as_str()));
        training::policy_zip(&self.files()?, robot).map_err(js)
    }

    /// The download's file name.
    #[wasm_bindgen(js_name = downloadName)]
    pub fn download_name(&self) -> String {
        training::download_name(self.session.spec(), self.session.progress().timesteps)
    }
}

impl TrainWorker {
    fn files(&self) -> Result<session::PolicyFiles, JsError> {
        let evaluation = match self.session.evaluations().last() {
            Some(e) => serde_json::json!({
                "trained_in": "browser tab",
                "random_targets": { "episodes": e.metrics.episodes, "first_seed": e.first_seed,
                    "at_timesteps": e.timesteps, "metrics": e.metrics },
            }),
            None => serde_json::json!({ "trained_in": "browser tab" }),
        };
        self.session
            .policy_files(evaluation, training::GIT_COMMIT)
            .map_err(js)
    }
}

/// The download of a policy kept without its run (a finished run restored from IndexedDB): a
/// zip of `policy.json` and the weights.
#[wasm_bindgen(js_name = policyZipOf)]
pub fn policy_zip_of(
    json: String,
    weights: Vec<u8>,
    urdf: Option<String>,
    toml: Option<String>,
) -> Result<Vec<u8>, JsError> {
    let robot = texts(urdf, toml)?;
    let robot = robot.as_ref().map(|(u, t)| (u.as_str(), t.as_str()));
    training::policy_zip(&session::PolicyFiles { json, weights }, robot).map_err(js)
}

/// The download's file name for a run's spec (JSON) after `timesteps` steps.
#[wasm_bindgen(js_name = downloadNameOf)]
pub fn download_name_of(spec: &str, timesteps: f64) -> Result<String, JsError> {
    let spec: SessionSpec = serde_json::from_str(spec).map_err(js)?;
    // Step counts are whole numbers below 2^53; `as` saturates anything else.
    Ok(training::download_name(&spec, timesteps as u64))
}
