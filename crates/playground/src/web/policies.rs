//! The page's policies: the manifest (`policies/manifest.json`), fetching a policy's files when
//! it is chosen (relative URLs, never embedded in the wasm), the policies loaded so far, and
//! what the page says while loading or after a failure.

use std::collections::HashMap;
use std::rc::Rc;

use burn::tensor::Device;
use js_sys::Uint8Array;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::JsValue;
use wasm_bindgen_futures::JsFuture;
use web_sys::Response;

use super::frame::Shared;
use super::js_error;
use super::messages::{Level, show_message};
use crate::catalog::{MAX_POLICY_FILE_BYTES, Manifest, PolicyEntry};
use crate::{Mode, Planner};

/// Where the manifest is, relative to the page.
pub(super) const MANIFEST_URL: &str = "policies/manifest.json";

/// What the page knows about the policy of the scene shown.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Status {
    /// The manifest is not read yet.
    Starting,
    /// No policy is shipped for this robot and environment.
    NoneForScene,
    /// Fetching this policy's files.
    Loading(String),
    /// This policy is loaded.
    Ready(String),
    /// This policy failed to load; the message says why.
    Failed(String, String),
    /// The manifest could not be read: no policies at all.
    NoManifest(String),
}

impl Status {
    /// The name `state().policyStatus` reports.
    pub(super) fn id(&self) -> &'static str {
        match self {
            Status::Starting => "starting",
            Status::NoneForScene => "none",
            Status::Loading(_) => "loading",
            Status::Ready(_) => "ready",
            Status::Failed(..) | Status::NoManifest(_) => "error",
        }
    }
}

/// The manifest, the policies loaded so far and the status of the scene's policy.
pub(super) struct Policies {
    pub(super) manifest: Option<Manifest>,
    loaded: HashMap<String, Planner>,
    pub(super) status: Status,
    /// The policy the user chose for the scene (`None`: the default).
    pub(super) wanted: Option<String>,
    /// The id of a policy dropped onto the page for the scene shown (`web::dropped`): it stays
    /// the scene's until another is chosen or the scene changes.
    pub(super) dropped: Option<String>,
}

impl Policies {
    pub(super) fn new() -> Self {
        Self {
            manifest: None,
            loaded: HashMap::new(),
            status: Status::Starting,
            wanted: None,
            dropped: None,
        }
    }

    /// The entries for the scene shown.
    pub(super) fn for_scene(&self, robot: &str, env: robots::EnvId) -> Vec<PolicyEntry> {
        self.manifest
            .as_ref()
            .map(|m| m.for_scene(robot, env).into_iter().cloned().collect())
            .unwrap_or_default()
    }

    /// A loaded policy.
    pub(super) fn loaded(&self, id: &str) -> Option<&Planner> {
        self.loaded.get(id)
    }
}

/// The message for a file at `url` of `bytes` bytes, over [`MAX_POLICY_FILE_BYTES`].
fn too_large(url: &str, bytes: u64) -> String {
    format!("{url}: {bytes} bytes, more than the {MAX_POLICY_FILE_BYTES} a policy file may have")
}

/// `fetch(url)` → the response, failing on HTTP errors and on a `Content-Length` over
/// [`MAX_POLICY_FILE_BYTES`] (before the body is read).
async fn fetch(url: &str) -> Result<Response, String> {
    let window = web_sys::window().ok_or("no window")?;
    let response: Response = JsFuture::from(window.fetch_with_str(url))
        .await
        .map_err(|e| format!("{url}: {}", js_error(e)))?
        .dyn_into()
        .map_err(|_| format!("{url}: not a response"))?;
    if !response.ok() {
        return Err(format!("{url}: HTTP {}", response.status()));
    }
    let length = response
        .headers()
        .get("content-length")
        .ok()
        .flatten()
        .and_then(|v| v.trim().parse::<u64>().ok());
    if let Some(bytes) = length.filter(|&b| b > MAX_POLICY_FILE_BYTES) {
        return Err(too_large(url, bytes));
    }
    Ok(response)
}

/// The text at `url` (at most [`MAX_POLICY_FILE_BYTES`]).
pub(super) async fn fetch_text(url: &str) -> Result<String, String> {
    let response = fetch(url).await?;
    let text = JsFuture::from(response.text().map_err(js_error)?)
        .await
        .map_err(|e| format!("{url}: {}", js_error(e)))?
        .as_string()
        .ok_or_else(|| format!("{url}: not text"))?;
    match text.len() as u64 {
        bytes if bytes > MAX_POLICY_FILE_BYTES => Err(too_large(url, bytes)),
        _ => Ok(text),
    }
}

/// The bytes at `url` (at most [`MAX_POLICY_FILE_BYTES`]).
async fn fetch_bytes(url: &str) -> Result<Vec<u8>, String> {
    let response = fetch(url).await?;
    let buffer = JsFuture::from(response.array_buffer().map_err(js_error)?)
        .await
        .map_err(|e| format!("{url}: {}", js_error(e)))?;
    let bytes = Uint8Array::new(&buffer);
    match u64::from(bytes.length()) {
        n if n > MAX_POLICY_FILE_BYTES => Err(too_large(url, n)),
        _ => Ok(bytes.to_vec()),
    }
}

/// Fetches and loads `entry`'s policy; an error names the file at fault.
async fn fetch_policy(entry: &PolicyEntry) -> Result<Planner, String> {
    let (json_url, weights_url) = (entry.json_url(), entry.weights_url());
    let json = fetch_text(&json_url).await?;
    let weights = fetch_bytes(&weights_url).await?;
    Planner::from_bytes(&entry.id, &json, &weights, &Device::flex()).map_err(|e| {
        match e.policy_file(&json_url, &weights_url) {
            Some(file) => format!("{file}: {e}"),
            None => e.to_string(),
        }
    })
}

/// Reads the manifest (once, at start).
pub(super) async fn load_manifest(shared: &Rc<Shared>) {
    let result = fetch_text(MANIFEST_URL)
        .await
        .and_then(|json| Manifest::parse(&json).map_err(|e| e.to_string()));
    let mut app = shared.app.borrow_mut();
    match result {
        Ok(manifest) => {
            app.policies.manifest = Some(manifest);
            app.policies.status = Status::NoneForScene;
        }
        Err(e) => {
            let text = format!("No policies: the manifest could not be read ({e}). IK mode.");
            show_message(Level::Warning, &text);
            app.policies.status = Status::NoManifest(text);
        }
    }
    app.sync();
}

/// Makes the scene's policy (the one wanted, else the default) the playground's, fetching it
/// if needed. Returns its id, `Ok(None)` when the scene has none; an error when the wanted
/// policy does not exist or fails to load (shown on the page, and the page stays in IK mode).
pub(super) async fn ensure(shared: &Rc<Shared>) -> Result<Option<String>, String> {
    let (entry, robot, env) = {
        let mut app = shared.app.borrow_mut();
        let robot = app.playground.robot_id().to_owned();
        let env = app.playground.env_id();
        let Some(manifest) = app.policies.manifest.clone() else {
            return match &app.policies.status {
                Status::NoManifest(text) => Err(text.clone()),
                _ => Ok(None),
            };
        };
        let wanted = app.policies.wanted.clone();
        if let Some(dropped) = app.policies.dropped.clone()
            && wanted.is_none()
            && current_policy(&app) == Some(dropped.as_str())
        {
            app.policies.status = Status::Ready(dropped.clone());
            return Ok(Some(dropped));
        }
        // The shipped policies are for the embedded robots, not for a dropped one (even of
        // the same id): it plays only a policy dropped for it.
        if app.playground.is_dropped_robot() {
            app.policies.status = Status::NoneForScene;
            app.playground.clear_policy();
            app.sync();
            return Ok(None);
        }
        let entry = match manifest.choose(&robot, env, wanted.as_deref()) {
            Ok(entry) => entry.cloned(),
            Err(e) => {
                app.policies.wanted = None;
                let text = format!("{e}; using the default");
                show_message(Level::Warning, &text);
                manifest.choose(&robot, env, None).ok().flatten().cloned()
            }
        };
        let Some(entry) = entry else {
            app.policies.status = Status::NoneForScene;
            app.playground.clear_policy();
            app.sync();
            return Ok(None);
        };
        if current_policy(&app) == Some(entry.id.as_str()) {
            app.policies.status = Status::Ready(entry.id.clone());
            return Ok(Some(entry.id));
        }
        if let Some(planner) = app.policies.loaded(&entry.id).cloned() {
            return install(&mut app, &entry.id, planner).map(Some);
        }
        app.policies.status = Status::Loading(entry.id.clone());
        app.sync();
        (entry, robot, env)
    };
    shared.request_redraw();
    let result = fetch_policy(&entry).await;
    let mut app = shared.app.borrow_mut();
    let outcome = match result {
        Ok(planner) => {
            app.policies
                .loaded
                .insert(entry.id.clone(), planner.clone());
            // The user may have switched robot, environment or policy meanwhile, or another
            // load of the same policy may have installed it.
            let scene = (app.playground.robot_id(), app.playground.env_id());
            if current_policy(&app) == Some(entry.id.as_str()) {
                return Ok(Some(entry.id));
            }
            if scene != (robot.as_str(), env)
                || app.policies.status != Status::Loading(entry.id.clone())
            {
                return Ok(None);
            }
            // A policy file that loads but was trained for another robot or environment than
            // its folder says is refused here, like any other broken policy.
            match install(&mut app, &entry.id, planner) {
                Ok(id) => Ok(Some(id)),
                Err(e) => Err(failed(&mut app, &entry.id, &e)),
            }
        }
        Err(e) => Err(failed(&mut app, &entry.id, &e)),
    };
    app.sync();
    drop(app);
    shared.request_redraw();
    outcome
}

/// `id` could not be loaded (`e` says why): says so on the page, and the page goes on in IK
/// mode. Returns the message.
fn failed(app: &mut super::WebApp, id: &str, e: &str) -> String {
    let text = format!("The policy {id} could not be loaded: {e}. The page stays in IK mode.");
    show_message(Level::Error, &text);
    app.policies.status = Status::Failed(id.to_owned(), text.clone());
    app.playground.clear_policy();
    app.playground.set_mode(Mode::Ik).ok();
    text
}

/// The id of the policy the playground has.
fn current_policy(app: &super::WebApp) -> Option<&str> {
    app.playground.policy().map(|d| d.planner().id())
}

/// Hands a loaded policy to the playground.
fn install(app: &mut super::WebApp, id: &str, planner: Planner) -> Result<String, String> {
    app.playground
        .set_policy(planner)
        .map_err(|e| e.to_string())?;
    app.policies.status = Status::Ready(id.to_owned());
    app.sync();
    Ok(id.to_owned())
}

/// Starts [`ensure`] without waiting for it (controls, robot switches).
pub(super) fn ensure_in_background(shared: &Rc<Shared>) {
    let shared = Rc::clone(shared);
    wasm_bindgen_futures::spawn_local(async move {
        if let Err(e) = ensure(&shared).await {
            web_sys::console::warn_1(&JsValue::from_str(&e));
        }
    });
}
