//! The web page (wasm32 only): a canvas drawn with wgpu (WebGPU where the browser offers it,
//! else WebGL2), plain HTML controls, and the `window.reachlab` API.
//!
//! `web/main.js` calls [`start`] once; it finds the page's elements by the ids in [`ids`],
//! loads the robot named by `?robot=<id>` (the UR3 and a message for an unknown id), sets up
//! the GPU, wires the canvas's pointer and wheel events and the controls to the
//! [`Playground`], and resolves to the [`WebHandle`] that `main.js` publishes as
//! `window.reachlab`.
//!
//! # Frame loop
//! Each `requestAnimationFrame` callback advances the playground's driver
//! ([`Playground::update`]), then draws if anything changed: input, a scripted call, a resize
//! or the driver's animation. The loop keeps requesting frames while something moves (the
//! driver animates, a drag is in progress, or [`WebHandle::set_continuous`] is on, for
//! benchmarks) and goes idle otherwise; input wakes it.
//!
//! # Layout
//! | file | what |
//! |---|---|
//! | `gpu.rs` | adapter, device, canvas surface, renderer; drawing one frame |
//! | `dom.rs` | the page's elements, the robot picker and sliders, keeping them in step |
//! | `events.rs` | pointer, wheel, control and window listeners |
//! | `frame.rs` | the `requestAnimationFrame` loop and the state the callbacks share |
//! | `api.rs` | [`WebHandle`], the `window.reachlab` API |
//! | `messages.rs` | warnings and errors on the page, the panic hook, the stop switch |
//! | `panel.rs` | the Policy mode's controls and readouts (chart, outcome, vectors, map) |
//! | `policies.rs` | the manifest, fetching and loading policies, their status |
//! | `dropped.rs` | files dropped onto the page: a policy's, or a robot's (routed) |
//! | `robot_drop.rs` | a robot of one's own dropped (URDF, meshes, folder, zip): derived and shown |
//! | `recover.rs` | a lost GPU: a new device, or WebGL2, and the episode goes on |
//!
//! # Failures
//! - a panic shows its message on the page (and in the console, with a stack trace) and a
//!   reload button, and stops drawing and input: after a panic the module aborts, nothing
//!   inside it can be trusted (`web/main.js` answers later API calls with an error);
//! - a lost GPU context or device (WebGL `webglcontextlost`, the WebGPU device's lost promise,
//!   a frame that fails to draw) is replaced by a new one, else by WebGL2, and the page says
//!   so ([`recover`]); the playground, and an episode in flight, go on meanwhile;
//! - errors from controls and scripts are shown on the page (and thrown to the script);
//! - policy files that are missing, too large, garbled or for another robot are refused with
//!   a message naming the file ([`policies`], [`dropped`]).
//!
//! # Policies
//! At start the page reads `policies/manifest.json` and fetches the scene's policy (the one
//! `?algo=` names, else the default): `policy.json` and its weights, relative URLs, never part
//! of the wasm. The panel says when it is loading, loaded, missing for the robot and
//! environment, or broken (the page then stays in IK mode). See `policies.rs`.
//!
//! # URL parameters
//! `?robot=<id>` (one of [`robots::BUILTIN`]), `&env=e1|e2`, `&algo=<policy folder>`,
//! `&mode=policy|ik`, `&target=x,y,z`, `&obstacle=x,y,z`, `&seed=<n>` ([`crate::share`]; an
//! unknown value shows a message and falls back); `?backend=webgl2` or `?backend=webgpu`
//! forces a backend (default: WebGPU when an adapter exists, else WebGL2). Unknown or repeated
//! parameters are ignored with a message ([`crate::share::unknown_params`]).

mod api;
mod controls;
mod dom;
mod dropped;
mod events;
mod frame;
mod gpu;
mod messages;
mod panel;
mod policies;
mod recover;
mod robot_drop;
mod state;

use render::wgpu;
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::{JsError, JsValue, wasm_bindgen};

pub use api::WebHandle;
use dom::Dom;
pub use dom::ids;
use frame::Shared;
use gpu::Gpu;
use messages::{Level, hide_message, install_panic_hook, show_message, stop};

use crate::share::Scene;
use crate::stats::FrameStats;
use crate::{Mode, Playground, PlaygroundError, robot_display_name};
use panel::Panel;
use policies::Policies;

/// Everything the page's callbacks share.
struct WebApp {
    playground: Playground,
    gpu: Gpu,
    dom: Dom,
    panel: Panel,
    policies: Policies,
    frames: u64,
    first_frame_ms: Option<f64>,
    /// `performance.now()` when the policy first moved the robot along a plan.
    first_motion_ms: Option<f64>,
    stats: FrameStats,
    /// Robots dropped onto the page.
    robots: robot_drop::DroppedRobots,
}

impl WebApp {
    /// `performance.now()`, milliseconds.
    fn now(&self) -> f64 {
        self.dom.window.performance().map_or(0.0, |p| p.now())
    }

    /// Compare: the policy's plan and RRT-Connect's path on the scene shown, timed with
    /// `performance.now()`.
    pub(super) fn compare(&mut self) -> Result<(), PlaygroundError> {
        let performance = self.dom.window.performance();
        let now = move || performance.as_ref().map_or(0.0, web_sys::Performance::now);
        self.playground.compare(&now).map(drop)
    }

    /// Draws a frame; `Ok(false)`: no surface texture this time. `start`: when the frame's
    /// work began (its CPU time is counted from there).
    fn draw(&mut self, start: f64) -> Result<bool, String> {
        let (css, device) = self.dom.canvas_size();
        if (self.dom.canvas.width(), self.dom.canvas.height()) != device {
            self.dom.canvas.set_width(device.0);
            self.dom.canvas.set_height(device.1);
        }
        self.gpu.resize(device.0, device.1);
        if !self.gpu.draw(&self.playground, css.0 / css.1)? {
            return Ok(false);
        }
        let end = self.now();
        self.frames += 1;
        self.first_frame_ms.get_or_insert(end);
        self.stats.record(start, end - start);
        Ok(true)
    }

    /// Puts the controls, the panel and the status line in line with the playground.
    fn sync(&self) {
        self.dom.sync(&self.playground, self.gpu.backend);
        self.panel.sync(&self.playground, &self.policies);
    }

    /// The link that restores the scene.
    fn link(&self) -> Result<String, JsValue> {
        let location = self.dom.window.location();
        Ok(format!(
            "{}{}{}",
            location.origin()?,
            location.pathname()?,
            self.scene().query()
        ))
    }

    /// The scene as a link would restore it.
    fn scene(&self) -> Scene {
        let p = &self.playground;
        Scene {
            robot: p.robot_id().to_owned(),
            env: p.env_id(),
            // Only a shipped policy: a dropped one cannot be linked to.
            algo: p
                .policy()
                .and_then(|d| self.policies.manifest.as_ref()?.get(d.planner().id()))
                .map(|entry| entry.algo.clone()),
            mode: Some(p.mode()),
            target: Some(p.requested_target()),
            obstacle: p.obstacle().filter(|_| p.obstacle_moved()),
            seed: p.seed(),
        }
    }

    /// The canvas's CSS size: the viewport of pointer events.
    fn viewport(&self) -> (f32, f32) {
        self.dom.canvas_size().0
    }

    /// Switches robot and rebuilds the sliders; keeps `?robot=` in the URL in step (other
    /// parameters stay).
    fn set_robot(&mut self, id: &str) -> Result<(), PlaygroundError> {
        // The picker's entry for a dropped robot (an id no embedded robot has).
        match self.robots.shown.clone() {
            Some((package, meshes)) if package.spec.id == id && !robots::BUILTIN.contains(&id) => {
                self.playground.set_package(package)?;
                self.playground.set_visual_meshes(meshes);
                self.scene_changed();
                return Ok(());
            }
            _ => self.playground.set_robot(id)?,
        }
        self.scene_changed();
        if let Err(e) = self.dom.set_query("robot", id) {
            web_sys::console::warn_2(&"could not update the URL:".into(), &e);
        }
        Ok(())
    }

    /// Switches environment; keeps `?env=` in the URL in step.
    fn set_env(&mut self, env: robots::EnvId) -> Result<(), PlaygroundError> {
        self.playground.set_env(env)?;
        self.scene_changed();
        if let Err(e) = self.dom.set_query("env", env.as_str()) {
            web_sys::console::warn_2(&"could not update the URL:".into(), &e);
        }
        Ok(())
    }

    /// After a robot or environment switch: new sliders, the default policy, no message.
    fn scene_changed(&mut self) {
        if let Err(e) = self.dom.build_sliders(&self.playground) {
            web_sys::console::error_2(&"rebuilding the joint sliders failed:".into(), &e);
        }
        self.policies.wanted = None;
        self.policies.dropped = None;
        if self.policies.manifest.is_some() {
            self.policies.status = policies::Status::NoneForScene;
        }
        hide_message();
    }
}

/// Starts the playground in the page (see the [module docs](self)); `web/main.js` publishes the
/// handle as `window.reachlab`.
///
/// # Errors
/// When the page lacks an element of [`ids`], or no WebGPU/WebGL2 adapter or device can be
/// had; the message is also shown on the page.
#[wasm_bindgen]
pub async fn start() -> Result<WebHandle, JsError> {
    install_panic_hook();
    start_inner().await.map_err(|e| {
        stop(&format!("The playground could not start: {e}"));
        JsError::new(&e)
    })
}

async fn start_inner() -> Result<WebHandle, String> {
    let window = web_sys::window().ok_or("no window")?;
    let mut dom = Dom::find(window)?;

    let performance = dom.window.performance();
    let now = || performance.as_ref().map_or(0.0, |p| p.now());
    let started = now();
    let (scene, mut notes) = Scene::parse(|name| dom.query(name));
    notes.extend(crate::share::unknown_params(
        dom.query_names().iter().map(String::as_str),
    ));
    let mut playground =
        Playground::with_env(&scene.robot, scene.env).map_err(|e| e.to_string())?;
    playground.set_seed(scene.seed);
    playground
        .set_mode(scene.mode.unwrap_or(Mode::Policy))
        .map_err(|e| e.to_string())?;
    if let Some(obstacle) = scene.obstacle
        && let Err(e) = playground.set_obstacle(obstacle)
    {
        notes.push(format!("`obstacle=`: {e}; ignored"));
    }
    if let Some(target) = scene.target {
        playground.set_target(target).map_err(|e| e.to_string())?;
    }
    let names: Vec<(&'static str, String)> = robots::BUILTIN
        .iter()
        .map(|&id| (id, robot_display_name(id).unwrap_or_else(|| id.to_owned())))
        .collect();
    let robot_loaded = now();
    dom.fill_robots(&names).map_err(js_error)?;
    dom.build_sliders(&playground).map_err(js_error)?;

    let any = wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL;
    let backends = match dom.query("backend").as_deref() {
        Some("webgl2") => wgpu::Backends::GL,
        Some("webgpu") => wgpu::Backends::BROWSER_WEBGPU,
        None | Some("") => any,
        Some(other) => {
            let shown: String = other.chars().take(crate::share::MAX_PARAM_CHARS).collect();
            notes.push(format!(
                "unknown backend `{shown}` (use webgl2 or webgpu); using WebGPU where there is an adapter, else WebGL2"
            ));
            any
        }
    };
    let (_, device_size) = dom.canvas_size();
    dom.canvas.set_width(device_size.0);
    dom.canvas.set_height(device_size.1);
    let generation = recover::next_generation();
    let gpu = Gpu::new(&dom.canvas, backends, generation).await?;
    web_sys::console::info_1(&JsValue::from_str(&format!(
        "reachlab playground: start at {started:.0} ms; robot loaded in {:.1} ms, GPU ready in {:.1} ms",
        robot_loaded - started,
        now() - robot_loaded
    )));

    let panel = Panel::find(&dom.document)?;
    let mut policies = Policies::new();
    policies.wanted = scene.algo.clone();
    let app = WebApp {
        playground,
        gpu,
        dom,
        panel,
        policies,
        frames: 0,
        first_frame_ms: None,
        first_motion_ms: None,
        stats: FrameStats::default(),
        robots: robot_drop::DroppedRobots::default(),
    };
    app.sync();
    let shared = Shared::new(app);
    recover::register(&shared, backends, generation);
    events::wire(&shared).map_err(js_error)?;
    if !notes.is_empty() {
        show_message(Level::Warning, &notes.join("\n"));
    }
    shared.request_redraw();
    // The policy comes after the first frame: the page is usable (IK) while it loads. Without
    // a target in the URL, the first plan goes to the demo's first random target (at home the
    // tool already sits at the target box's centre: nothing would move).
    let loader = std::rc::Rc::clone(&shared);
    let random_first = scene.target.is_none();
    wasm_bindgen_futures::spawn_local(async move {
        policies::load_manifest(&loader).await;
        match policies::ensure(&loader).await {
            Ok(Some(_)) if random_first => {
                loader
                    .change(|app| match app.playground.policy_active() {
                        true => app.playground.random_target().map(drop),
                        false => Ok(()),
                    })
                    .ok();
            }
            Ok(_) => {}
            Err(e) => web_sys::console::warn_1(&JsValue::from_str(&e)),
        }
    });
    Ok(WebHandle::new(shared))
}

/// The message of a JavaScript error value.
fn js_error(value: JsValue) -> String {
    value
        .as_string()
        .or_else(|| {
            value
                .dyn_ref::<js_sys::Error>()
                .map(|e| String::from(e.message()))
        })
        .unwrap_or_else(|| format!("{value:?}"))
}
