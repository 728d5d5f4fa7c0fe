//! Files dropped onto the page, anywhere (the canvas included). `web/main.js` hears the drop,
//! walks dropped folders and calls `reachlab.dropFiles`, which lands in [`drop_files`]: a
//! robot's files (a URDF or a zip among them, or files completing a robot dropped before) go to
//! [`super::robot_drop`]; a `policy.json` and its weights, as `train export` writes them, play
//! for the robot and environment shown. The policy's files are checked by name and size before
//! they are read ([`crate::dropped::pick`]: at most
//! [`MAX_DROPPED_FILES`](crate::dropped::MAX_DROPPED_FILES) files of at most
//! [`MAX_POLICY_FILE_BYTES`] bytes), loaded as shipped policies are (for a dropped robot, rebuilt
//! for it), and refused with a message naming the file when they do not load or were trained
//! for another robot or environment; the page then goes on as it was.

use std::rc::Rc;

use burn::tensor::Device;
use js_sys::Uint8Array;
use wasm_bindgen::prelude::JsValue;
use wasm_bindgen_futures::JsFuture;
use web_sys::{DragEvent, File, Window};

use super::events::listen;
use super::frame::Shared;
use super::js_error;
use super::messages::{Level, hide_message, show_message};
use super::policies::Status;
use crate::catalog::MAX_POLICY_FILE_BYTES;
use crate::dropped::robot::{RobotFiles, is_robot_drop};
use crate::dropped::{DropError, DroppedFile, MAX_DROPPED_FILES, dropped_id, pick};
use crate::{Mode, Planner};

/// Listens for files dragged over the page (a drop never opens the file in the tab instead).
pub(super) fn wire(window: &Window) -> Result<(), JsValue> {
    listen(window, "dragover", false, |e: DragEvent| {
        e.prevent_default();
        if let Some(transfer) = e.data_transfer() {
            transfer.set_drop_effect("copy");
        }
    })?;
    // The drop itself is heard by `web/main.js`, which walks dropped folders
    // (`webkitGetAsEntry`) and hands every file with its path to `reachlab.dropFiles`
    // ([`drop_files`]).
    Ok(())
}

/// Files dropped onto the page (path, file; not read yet): a robot's (a URDF or a zip among
/// them, or files completing a robot dropped before) go to [`super::robot_drop`], a policy's
/// two files to the robot shown. Resolves to `loadRobotFiles`' outcome for a robot, `null`
/// for a policy.
///
/// # Errors
/// The message shown (the page goes on as it was).
pub(super) async fn drop_files(
    shared: &Rc<Shared>,
    entries: Vec<(String, File)>,
) -> Result<JsValue, String> {
    let described: Vec<DroppedFile> = entries
        .iter()
        .map(|(path, f)| DroppedFile {
            name: path.clone(),
            // File sizes are whole numbers below 2^53; `as` saturates anything else.
            bytes: f.size() as u64,
        })
        .collect();
    // A policy's zip (the Train panel's download) plays like its two files.
    if let [(path, file)] = entries.as_slice()
        && path.to_ascii_lowercase().ends_with(".zip")
        && file.size() as u64 <= 2 * MAX_POLICY_FILE_BYTES
    {
        let bytes = read_bytes(file).await?;
        let refused = |e: String| {
            show_message(
                Level::Warning,
                &format!("The dropped files were refused: {e}. The page goes on as it was."),
            );
            e
        };
        if let Some((json, weights)) =
            crate::dropped::policy_zip(path, &bytes).map_err(|e| refused(e.to_string()))?
        {
            let id = dropped_id(path, "");
            install(
                shared,
                &id,
                &json,
                &weights,
                &format!("{path}: policy.json"),
                path,
            )
            .map_err(refused)?;
            return Ok(JsValue::NULL);
        }
    }
    let gathering = shared.app.borrow().robots.files.is_some();
    let robot = is_robot_drop(described.iter().map(|f| f.name.as_str()))
        || (gathering && pick(&described).is_err());
    if robot {
        let check = {
            let app = shared.app.borrow();
            let base = match is_robot_drop(described.iter().map(|f| f.name.as_str())) {
                true => RobotFiles::new(),
                false => app.robots.files.clone().unwrap_or_default(),
            };
            base.check(&described)
        };
        if let Err(e) = check {
            let text = e.to_string();
            show_message(
                Level::Warning,
                &format!("The dropped robot was refused: {text}. The robot shown stays."),
            );
            return Err(text);
        }
        let mut files = Vec::with_capacity(entries.len());
        for (path, file) in &entries {
            files.push((path.clone(), read_bytes(file).await?));
        }
        let outcome = super::robot_drop::load(shared, files, None).await?;
        return outcome.to_js().map_err(js_error);
    }
    let files: Vec<File> = entries.into_iter().map(|(_, f)| f).collect();
    match files.len() {
        n if n > MAX_DROPPED_FILES => Err(DropError::Count { count: n }.to_string()),
        _ => load(shared, &files).await,
    }
    .map(|()| JsValue::NULL)
    .inspect_err(|e| {
        show_message(
            Level::Warning,
            &format!("The dropped files were refused: {e}. The page goes on as it was."),
        );
    })
}

/// The text of `file`.
async fn read_text(file: &File) -> Result<String, String> {
    JsFuture::from(file.text())
        .await
        .map_err(|e| format!("`{}` could not be read: {}", file.name(), js_error(e)))?
        .as_string()
        .ok_or_else(|| format!("`{}` is not text", file.name()))
}

/// The bytes of `file`.
async fn read_bytes(file: &File) -> Result<Vec<u8>, String> {
    let buffer = JsFuture::from(file.array_buffer())
        .await
        .map_err(|e| format!("`{}` could not be read: {}", file.name(), js_error(e)))?;
    Ok(Uint8Array::new(&buffer).to_vec())
}

/// Checks, reads and loads the dropped files, and plays the policy for the scene shown.
async fn load(shared: &Rc<Shared>, files: &[File]) -> Result<(), String> {
    let described: Vec<DroppedFile> = files
        .iter()
        .map(|f| DroppedFile {
            name: f.name(),
            // File sizes are whole numbers below 2^53; `as` saturates anything else.
            bytes: f.size() as u64,
        })
        .collect();
    let (j, w) = pick(&described).map_err(|e| e.to_string())?;
    let (json_name, weights_name) = (&described[j].name, &described[w].name);
    let json = read_text(&files[j]).await?;
    let weights = read_bytes(&files[w]).await?;
    // A file may have grown since it was described.
    for (name, bytes) in [(json_name, json.len()), (weights_name, weights.len())] {
        if bytes as u64 > MAX_POLICY_FILE_BYTES {
            return Err(DropError::TooLarge {
                name: name.clone(),
                bytes: bytes as u64,
                max: MAX_POLICY_FILE_BYTES,
            }
            .to_string());
        }
    }
    let id = dropped_id(json_name, weights_name);
    install(shared, &id, &json, &weights, json_name, weights_name)
}

/// Plays the policy of `json` and `weights` (named `json_name`, `weights_name` in messages)
/// for the scene shown, as `id`: a dropped policy, or the actor of a run training in the tab.
///
/// # Errors
/// Files that do not load, or a policy for another robot or environment than the one shown.
pub(super) fn install(
    shared: &Rc<Shared>,
    id: &str,
    json: &str,
    weights: &[u8],
    json_name: &str,
    weights_name: &str,
) -> Result<(), String> {
    let id = id.to_owned();
    // A dropped robot's policy is rebuilt for that robot.
    let package = {
        let app = shared.app.borrow();
        app.playground
            .is_dropped_robot()
            .then(|| app.playground.package().clone())
    };
    let planner = Planner::from_bytes_for(&id, json, weights, &Device::flex(), package).map_err(
        |e| match e.policy_file(json_name, weights_name) {
            Some(file) => format!("`{file}`: {e}"),
            None => e.to_string(),
        },
    )?;
    {
        let mut app = shared.app.borrow_mut();
        app.playground
            .set_policy(planner)
            .map_err(|e| e.to_string())?;
        if app.playground.mode() != Mode::Policy {
            app.playground
                .set_mode(Mode::Policy)
                .map_err(|e| e.to_string())?;
        }
        app.policies.wanted = None;
        app.policies.dropped = Some(id.clone());
        app.policies.status = Status::Ready(id);
        app.sync();
    }
    // A policy of the manifest still loading for the scene is not installed when it arrives
    // (`policies::ensure` installs only what is still the scene's `Loading` status).
    hide_message();
    shared.request_redraw();
    Ok(())
}
