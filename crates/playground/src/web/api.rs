//! The page's JavaScript API: [`WebHandle`], published as `window.reachlab`, and the state
//! snapshot it returns.

use std::rc::Rc;

use glam::DVec3;
use js_sys::{Array, Object, Reflect};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::{JsError, JsValue, wasm_bindgen};
use web_sys::HtmlOptionElement;

use super::frame::Shared;
use super::messages::stopped;
use super::{WebApp, js_error};
use crate::{PlaygroundError, ViewOptions};

/// The playground's JavaScript API, published as `window.reachlab` by `web/main.js`: for
/// tests, and for teaching labs that script the page from the console.
///
/// Positions are `[x, y, z]` arrays in metres (world frame, z up), joints are radians (metres
/// for prismatic joints), in the robot's joint order. Every setter redraws, keeps the page's
/// controls in step, and throws an `Error` for bad input (the page also shows it).
#[wasm_bindgen]
pub struct WebHandle {
    shared: Rc<Shared>,
}

impl WebHandle {
    /// The API of the page that `shared` runs.
    pub(super) fn new(shared: Rc<Shared>) -> Self {
        Self { shared }
    }
}

#[wasm_bindgen]
impl WebHandle {
    /// A snapshot of the page: `{ robot, robotName, backend ("webgpu" | "webgl2"), frames
    /// (frames drawn so far), firstFrameMs (performance.now() when the first frame was
    /// presented), joints, jointNames, ee (tool position), target (the clamped target IK aims
    /// at), requestedTarget, distance (tool to target, m), ik ("reached" | "unreachable" |
    /// "manual"), converged, clamped, showColliders, showRobot, targetScreen and eeScreen (CSS
    /// pixels in the canvas, or null), canvasSize, status (the status line), stopped (after a
    /// panic or a lost GPU) }`.
    pub fn state(&self) -> Result<JsValue, JsError> {
        self.shared
            .app
            .borrow()
            .state()
            .map_err(|e| JsError::new(&js_error(e)))
    }

    /// Ids and display names of the robots: `[{ id, name }, …]`.
    pub fn robots(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let list = Array::new();
        for option in (0..app.dom.robot.length()).filter_map(|i| app.dom.robot.item(i)) {
            let Ok(option) = option.dyn_into::<HtmlOptionElement>() else {
                continue;
            };
            let entry = Object::new();
            Reflect::set(&entry, &"id".into(), &option.value().into())
                .and_then(|_| Reflect::set(&entry, &"name".into(), &option.text().into()))
                .map_err(|e| JsError::new(&js_error(e)))?;
            list.push(&entry);
        }
        Ok(list.into())
    }

    /// Switches to robot `id` (see `robots()`), at its home with the target at the centre of
    /// its target box; returns the new state. Throws for an unknown id (the robot stays).
    #[wasm_bindgen(js_name = setRobot)]
    pub fn set_robot(&self, id: &str) -> Result<JsValue, JsError> {
        self.apply(|app| app.set_robot(id))
    }

    /// Moves the target to `[x, y, z]` (clamped into the search box) and lets the robot follow
    /// by IK; returns the new state (see `ik`, `clamped`, `converged`).
    #[wasm_bindgen(js_name = setTarget)]
    pub fn set_target(&self, xyz: Vec<f64>) -> Result<JsValue, JsError> {
        let [x, y, z] = xyz[..] else {
            return Err(JsError::new(&format!(
                "setTarget takes [x, y, z], got {} numbers",
                xyz.len()
            )));
        };
        self.apply(|app| app.playground.set_target(DVec3::new(x, y, z)).map(drop))
    }

    /// Sets every joint (clamped to its limits), as the sliders do; returns the new state.
    #[wasm_bindgen(js_name = setJoints)]
    pub fn set_joints(&self, joints: Vec<f64>) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.set_joints(&joints))
    }

    /// Shows or hides the colliders' oriented boxes; returns the new state.
    #[wasm_bindgen(js_name = showColliders)]
    pub fn show_colliders(&self, show: bool) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.set_options(ViewOptions {
                colliders: show,
                ..app.playground.options()
            });
            Ok(())
        })
    }

    /// Shows or hides the robot's visual geometry; returns the new state.
    #[wasm_bindgen(js_name = showRobot)]
    pub fn show_robot(&self, show: bool) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.set_options(ViewOptions {
                robot: show,
                ..app.playground.options()
            });
            Ok(())
        })
    }

    /// Home joints, target at the centre of the target box; returns the new state.
    pub fn reset(&self) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.reset().map(drop))
    }

    /// Redraw every animation frame (`true`, for benchmarks) or only after changes (`false`,
    /// the default). Clears the frame statistics.
    #[wasm_bindgen(js_name = setContinuous)]
    pub fn set_continuous(&self, continuous: bool) {
        self.shared.set_continuous(continuous);
    }

    /// Timing of the last (up to) 120 frames: `{ frames, cpuMeanMs, cpuP95Ms, cpuMaxMs,
    /// intervalMeanMs, fps }` (CPU time: scene, upload, encoding, submit, present; interval:
    /// between frame starts), or `null` before the first frame.
    #[wasm_bindgen(js_name = frameStats)]
    pub fn frame_stats(&self) -> Result<JsValue, JsError> {
        let Some(s) = self.shared.app.borrow().stats.summary() else {
            return Ok(JsValue::NULL);
        };
        let out = Object::new();
        for (key, value) in [
            ("frames", s.frames as f64),
            ("cpuMeanMs", s.cpu_mean_ms),
            ("cpuP95Ms", s.cpu_p95_ms),
            ("cpuMaxMs", s.cpu_max_ms),
            ("intervalMeanMs", s.interval_mean_ms),
            ("fps", s.fps),
        ] {
            Reflect::set(&out, &key.into(), &value.into())
                .map_err(|e| JsError::new(&js_error(e)))?;
        }
        Ok(out.into())
    }

    /// Test hook: loses the GPU on purpose (WebGL: `WEBGL_lose_context`; WebGPU: destroys the
    /// device), to check that the page says so.
    #[wasm_bindgen(js_name = simulateGpuLoss)]
    pub fn simulate_gpu_loss(&self) -> Result<(), JsError> {
        let app = self.shared.app.borrow();
        app.gpu
            .lose(&app.dom.canvas)
            .map_err(|e| JsError::new(&js_error(e)))
    }

    /// Test hook: panics inside the module, to check that the page shows the panic. The
    /// module is unusable afterwards (reload the page).
    #[wasm_bindgen(js_name = testPanic)]
    pub fn test_panic(&self) {
        panic!("testPanic() was called");
    }

    fn apply(
        &self,
        change: impl FnOnce(&mut WebApp) -> Result<(), PlaygroundError>,
    ) -> Result<JsValue, JsError> {
        if stopped() {
            return Err(JsError::new("the playground has stopped; reload the page"));
        }
        self.shared
            .change(change)
            .map_err(|e| JsError::new(&e.to_string()))?;
        self.state()
    }
}

impl WebApp {
    /// `window.reachlab.state()`.
    fn state(&self) -> Result<JsValue, JsValue> {
        let p = &self.playground;
        let viewport = self.viewport();
        let screen = |world: DVec3| -> JsValue {
            p.screen_position(world, viewport)
                .map_or(JsValue::NULL, |s| {
                    numbers(&[f64::from(s.x), f64::from(s.y)])
                })
        };
        let report = p.report();
        let options = p.options();
        let state = Object::new();
        let set = |key: &str, value: JsValue| Reflect::set(&state, &key.into(), &value).map(drop);
        set("robot", p.robot_id().into())?;
        set("robotName", p.robot_name().into())?;
        set("backend", self.gpu.backend.id().into())?;
        set("frames", (self.frames as f64).into())?;
        set(
            "firstFrameMs",
            self.first_frame_ms.map_or(JsValue::NULL, JsValue::from),
        )?;
        set("joints", numbers(p.joints()))?;
        set(
            "jointNames",
            p.robot()
                .joints()
                .iter()
                .map(|j| JsValue::from_str(j.name()))
                .collect::<Array>()
                .into(),
        )?;
        set("ee", numbers(&p.ee_position().to_array()))?;
        set("target", numbers(&p.target().to_array()))?;
        set("requestedTarget", numbers(&report.requested.to_array()))?;
        set("distance", p.distance_to_target().into())?;
        set("ik", p.verdict().as_str().into())?;
        set("converged", report.converged.into())?;
        set("clamped", report.clamped.into())?;
        set("showColliders", options.colliders.into())?;
        set("showRobot", options.robot.into())?;
        set("targetScreen", screen(p.target()))?;
        set("eeScreen", screen(p.ee_position()))?;
        set(
            "canvasSize",
            numbers(&[f64::from(viewport.0), f64::from(viewport.1)]),
        )?;
        set("status", p.status_line(self.gpu.backend.label()).into())?;
        set("stopped", stopped().into())?;
        Ok(state.into())
    }
}

fn numbers(values: &[f64]) -> JsValue {
    values
        .iter()
        .map(|&v| JsValue::from_f64(v))
        .collect::<Array>()
        .into()
}
