//! A robot of one's own dropped onto the page (or handed to `reachlab.loadRobotFiles`): the
//! files are gathered by [`crate::dropped::robot::RobotFiles`] (caps checked before reading,
//! zips unpacked), and the robot is shown with its derived boxes once every file its URDF
//! names is there; until then the page lists the files it still needs. A `policy.json` and its
//! weights among the files (an exported policy folder, with its `robot/`) are loaded for it.
//! A bad robot is refused with a message; the robot shown stays.

use std::rc::Rc;
use std::sync::Arc;

use burn::tensor::Device;
use js_sys::{Array, Promise};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::{Closure, JsValue};
use wasm_bindgen_futures::JsFuture;

use super::frame::Shared;
use super::messages::{Level, hide_message, show_message};
use super::policies::Status;
use super::state::object;
use render::mesh::MeshData;

use crate::catalog::MAX_POLICY_FILE_BYTES;
use crate::dropped::robot::{LoadedRobot, RobotFiles, RobotLoad};
use crate::{Mode, Planner};

/// What the page keeps of dropped robots.
#[derive(Default)]
pub(super) struct DroppedRobots {
    /// The files of a robot still being gathered (its URDF names files not dropped yet): a
    /// later drop without a URDF adds to them.
    pub(super) files: Option<RobotFiles>,
    /// The dropped robot last shown (the picker's entry for it) and its link meshes.
    pub(super) shown: Option<(robots::RobotPackage, Vec<Option<Arc<MeshData>>>)>,
    /// That robot's URDF and reach-spec texts (what the training worker rebuilds it from).
    pub(super) texts: Option<(String, String)>,
}

/// What a drop came to, for `loadRobotFiles`' promise.
pub(super) struct Outcome {
    /// `"loaded"` or `"missing"`.
    status: &'static str,
    urdf: String,
    missing: Vec<String>,
    files: usize,
    bytes: u64,
    derive_ms: f64,
    loaded: Option<LoadedRobot>,
    policy: Option<String>,
    policy_error: Option<String>,
}

impl Outcome {
    /// `{ status, robot, robotName, urdf, missing, files, bytes, deriveMs, derived,
    /// meshesDrawn, report, toml, policy, policyError }`.
    pub(super) fn to_js(&self) -> Result<JsValue, JsValue> {
        let missing: Array = self.missing.iter().map(|f| JsValue::from_str(f)).collect();
        let opt = |s: &Option<String>| s.as_deref().map_or(JsValue::NULL, JsValue::from_str);
        let robot = self.loaded.as_ref();
        object(&[
            ("status", self.status.into()),
            (
                "robot",
                robot.map_or(JsValue::NULL, |r| r.package.spec.id.as_str().into()),
            ),
            (
                "robotName",
                robot.map_or(JsValue::NULL, |r| r.package.spec.name.as_str().into()),
            ),
            ("urdf", self.urdf.as_str().into()),
            ("missing", missing.into()),
            ("files", (self.files as f64).into()),
            ("bytes", (self.bytes as f64).into()),
            ("deriveMs", self.derive_ms.into()),
            ("derived", robot.is_some_and(|r| r.report.is_some()).into()),
            (
                "meshesDrawn",
                (robot.map_or(0, |r| r.visual_meshes.iter().flatten().count()) as f64).into(),
            ),
            (
                "report",
                robot
                    .and_then(|r| r.report.as_ref())
                    .map_or(JsValue::NULL, |r| r.to_string().into()),
            ),
            (
                "toml",
                robot.map_or(JsValue::NULL, |r| r.toml.as_str().into()),
            ),
            ("policy", opt(&self.policy)),
            ("policyError", opt(&self.policy_error)),
        ])
    }
}

/// Resolves after the next animation frame has been painted (a message shown before a long
/// computation appears first).
async fn next_paint() {
    let promise = Promise::new(&mut |resolve, _| {
        let Some(window) = web_sys::window() else {
            resolve.call0(&JsValue::NULL).ok();
            return;
        };
        let inner = window.clone();
        let after_frame = Closure::once_into_js(move || {
            inner
                .set_timeout_with_callback_and_timeout_and_arguments_0(resolve.unchecked_ref(), 0)
                .ok();
        });
        window
            .request_animation_frame(after_frame.unchecked_ref())
            .ok();
    });
    JsFuture::from(promise).await.ok();
}

/// Adds `files` (path, bytes) to the robot being gathered (a drop with a URDF starts a new
/// one), then shows the robot, or lists what it still needs. `tip`: the tip link to derive for.
///
/// # Errors
/// The message shown (the robot shown stays).
pub(super) async fn load(
    shared: &Rc<Shared>,
    files: Vec<(String, Vec<u8>)>,
    tip: Option<String>,
) -> Result<Outcome, String> {
    let result = load_inner(shared, files, tip).await;
    if let Err(e) = &result {
        // In place of "Reading the robot…" (or the list of missing files).
        hide_message();
        show_message(
            Level::Warning,
            &format!("The dropped robot was refused: {e}. The robot shown stays."),
        );
    }
    result
}

async fn load_inner(
    shared: &Rc<Shared>,
    files: Vec<(String, Vec<u8>)>,
    tip: Option<String>,
) -> Result<Outcome, String> {
    let previous = shared.app.borrow().robots.files.clone();
    let set = RobotFiles::after_drop(previous.as_ref(), files).map_err(|e| e.to_string())?;
    let (urdf, _) = set.urdf().map_err(|e| e.to_string())?;
    show_message(
        Level::Warning,
        &format!("Reading the robot of `{urdf}` ({} files)…", set.len()),
    );
    next_paint().await;
    let now = || {
        web_sys::window()
            .and_then(|w| w.performance())
            .map_or(0.0, |p| p.now())
    };
    let started = now();
    let load = set.load(tip.as_deref());
    let derive_ms = now() - started;
    let load = match load {
        Ok(load) => load,
        Err(e) => {
            // Nothing of this drop is kept: a fixed file comes with a new drop of the robot.
            return Err(e.to_string());
        }
    };
    let (files, bytes) = (set.len(), set.bytes());
    let robot = match load {
        RobotLoad::Missing {
            urdf,
            files: missing,
        } => {
            show_message(
                Level::Warning,
                &format!(
                    "`{urdf}` names {} file{} that {} not dropped: {}. Drop {} (or the robot's whole folder) to complete it; the robot shown stays.",
                    missing.len(),
                    if missing.len() == 1 { "" } else { "s" },
                    if missing.len() == 1 { "was" } else { "were" },
                    missing
                        .iter()
                        .map(|f| format!("`{f}`"))
                        .collect::<Vec<_>>()
                        .join(", "),
                    if missing.len() == 1 { "it" } else { "them" },
                ),
            );
            shared.app.borrow_mut().robots.files = Some(set);
            return Ok(Outcome {
                status: "missing",
                urdf,
                missing,
                files,
                bytes,
                derive_ms,
                loaded: None,
                policy: None,
                policy_error: None,
            });
        }
        RobotLoad::Ready(robot) => *robot,
    };
    let package = robot.package.clone();
    let urdf_text = set.urdf().ok().map(|(_, text)| text.to_owned());
    shared
        .change(|app| {
            app.playground.set_package(package.clone())?;
            app.playground
                .set_visual_meshes(robot.visual_meshes.clone());
            app.playground.set_mode(Mode::Ik)?;
            // The derived boxes are what the robot is made of here: show them.
            let options = app.playground.options();
            app.playground.set_options(crate::ViewOptions {
                colliders: true,
                ..options
            });
            app.robots.shown = Some((package.clone(), robot.visual_meshes.clone()));
            app.robots.texts = urdf_text.clone().map(|u| (u, robot.toml.clone()));
            app.scene_changed();
            if let Err(e) = app
                .dom
                .show_dropped_robot(&package.spec.id, &package.spec.name)
            {
                web_sys::console::warn_2(&"the robot picker was not updated:".into(), &e);
            }
            Ok(())
        })
        .map_err(|e| e.to_string())?;
    // Complete: a later drop without a URDF is a policy for it, not more of its files.
    shared.app.borrow_mut().robots.files = None;
    hide_message();
    let (policy, policy_error) = match &robot.policy {
        Some((json, weights)) => match load_policy(shared, &set, json, weights, &robot) {
            Ok(id) => (Some(id), None),
            Err(e) => {
                show_message(
                    Level::Warning,
                    &format!("The robot is shown, but its policy was refused: {e}"),
                );
                (None, Some(e))
            }
        },
        None => (None, None),
    };
    shared.request_redraw();
    Ok(Outcome {
        status: "loaded",
        urdf: robot.urdf.clone(),
        missing: Vec::new(),
        files,
        bytes,
        derive_ms,
        loaded: Some(robot),
        policy,
        policy_error,
    })
}

/// Loads the policy dropped with the robot and plays it; returns its id.
fn load_policy(
    shared: &Rc<Shared>,
    set: &RobotFiles,
    json: &str,
    weights: &str,
    robot: &LoadedRobot,
) -> Result<String, String> {
    let (json_bytes, weights_bytes) = (
        set.get(json).unwrap_or_default(),
        set.get(weights).unwrap_or_default(),
    );
    for (name, bytes) in [(json, json_bytes), (weights, weights_bytes)] {
        if bytes.len() as u64 > MAX_POLICY_FILE_BYTES {
            return Err(crate::dropped::DropError::TooLarge {
                name: name.to_owned(),
                bytes: bytes.len() as u64,
                max: MAX_POLICY_FILE_BYTES,
            }
            .to_string());
        }
    }
    let text = std::str::from_utf8(json_bytes).map_err(|_| format!("`{json}` is not UTF-8"))?;
    let id = crate::dropped::dropped_id(json, weights);
    let planner = Planner::from_bytes_for(
        &id,
        text,
        weights_bytes,
        &Device::flex(),
        Some(robot.package.clone()),
    )
    .map_err(|e| match e.policy_file(json, weights) {
        Some(file) => format!("`{file}`: {e}"),
        None => e.to_string(),
    })?;
    let mut app = shared.app.borrow_mut();
    app.playground
        .set_policy(planner)
        .map_err(|e| e.to_string())?;
    app.playground
        .set_mode(Mode::Policy)
        .map_err(|e| e.to_string())?;
    app.policies.wanted = None;
    app.policies.dropped = Some(id.clone());
    app.policies.status = Status::Ready(id.clone());
    app.sync();
    Ok(id)
}
