//! The web page (wasm32 only): a canvas drawn with wgpu (WebGPU where the browser offers it,
//! else WebGL2), plain HTML controls, and the `window.reachlab` API.
//!
//! `web/main.js` calls [`start`] once; it finds the page's elements by the ids in [`ids`],
//! loads the robot named by `?robot=<id>` (the UR3 and a message for an unknown id), sets up
//! the GPU, wires the canvas's pointer and wheel events and the controls to the
//! [`Playground`], and resolves to the [`WebHandle`] that `main.js` publishes as
//! `window.reachlab`.
//!
//! The page draws on demand — after input, a scripted call or a resize — in a
//! `requestAnimationFrame` callback, at most once per display frame;
//! [`WebHandle::set_continuous`] redraws every frame instead, for benchmarks.
//!
//! # Failures
//! - a panic shows its message on the page (and in the console, with a stack trace) and stops
//!   drawing and input: after a panic the module aborts, nothing inside it can be trusted;
//! - a lost GPU context or device (WebGL `webglcontextlost`, the WebGPU device's lost promise,
//!   a lost surface) shows a message instead of leaving a frozen canvas;
//! - errors from controls and scripts are shown on the page (and thrown to the script).
//!
//! # URL parameters
//! `?robot=<id>` (one of [`robots::BUILTIN`]); `?backend=webgl2` or `?backend=webgpu` forces a
//! backend (default: WebGPU when an adapter exists, else WebGL2).

use std::cell::{Cell, OnceCell, RefCell};
use std::rc::{Rc, Weak};
use std::sync::atomic::{AtomicBool, Ordering};

use glam::DVec3;
use js_sys::{Array, Object, Reflect};
use render::{Renderer, pick_sample_count, wgpu};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::{Closure, JsError, JsValue, wasm_bindgen};
use web_sys::{
    AddEventListenerOptions, Document, Event, HtmlCanvasElement, HtmlElement, HtmlInputElement,
    HtmlOptionElement, HtmlSelectElement, MouseEvent, PointerEvent, WheelEvent, Window,
};

use crate::stats::FrameStats;
use crate::{
    Playground, PlaygroundError, PointerButton, ViewOptions, resolve_robot_id, robot_display_name,
};

/// The element ids `web/index.html` provides.
pub mod ids {
    /// The `<canvas>` the scene is drawn into.
    pub const CANVAS: &str = "playground-canvas";
    /// The robot `<select>`.
    pub const ROBOT: &str = "robot";
    /// The container the joint sliders are created in.
    pub const JOINTS: &str = "joints";
    /// The "show colliders" checkbox.
    pub const SHOW_COLLIDERS: &str = "show-colliders";
    /// The "show robot" checkbox.
    pub const SHOW_ROBOT: &str = "show-robot";
    /// The "reset" button.
    pub const RESET: &str = "reset";
    /// The status line.
    pub const STATUS: &str = "status";
    /// The message box over the canvas (warnings and errors).
    pub const MESSAGE: &str = "message";
}

/// Set by a panic or a lost GPU: stop drawing and handling input.
static STOPPED: AtomicBool = AtomicBool::new(false);

fn stopped() -> bool {
    STOPPED.load(Ordering::Relaxed)
}

/// How serious a message on the page is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Level {
    /// Something was refused or replaced; the page goes on.
    Warning,
    /// The page stopped (panic, lost GPU) or could not start.
    Error,
}

/// Shows `text` in the page's message box and logs it to the console. Works from anywhere
/// (panic hook, GPU callbacks): it looks the element up afresh.
fn show_message(level: Level, text: &str) {
    match level {
        Level::Warning => web_sys::console::warn_1(&JsValue::from_str(text)),
        Level::Error => web_sys::console::error_1(&JsValue::from_str(text)),
    }
    let Some(element) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(ids::MESSAGE))
    else {
        return;
    };
    element.set_text_content(Some(text));
    element.set_class_name(match level {
        Level::Warning => "message warning",
        Level::Error => "message error",
    });
    if let Some(element) = element.dyn_ref::<HtmlElement>() {
        element.set_hidden(false);
    }
}

fn hide_message() {
    if let Some(element) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(ids::MESSAGE))
        .and_then(|e| e.dyn_into::<HtmlElement>().ok())
    {
        element.set_hidden(true);
    }
}

/// Stops the page and says why.
fn stop(text: &str) {
    STOPPED.store(true, Ordering::Relaxed);
    show_message(Level::Error, text);
}

/// Panics show on the page as well as in the console (with `console_error_panic_hook`'s stack).
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        console_error_panic_hook::hook(info);
        stop(&format!(
            "The playground crashed: {info}. Reload the page to start again."
        ));
    }));
}

/// Which graphics API the page draws with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Backend {
    WebGpu,
    WebGl2,
}

impl Backend {
    fn from_info(info: &wgpu::AdapterInfo) -> Option<Self> {
        match info.backend {
            wgpu::Backend::BrowserWebGpu => Some(Self::WebGpu),
            wgpu::Backend::Gl => Some(Self::WebGl2),
            _ => None,
        }
    }
    /// The name `state().backend` reports.
    fn id(self) -> &'static str {
        match self {
            Self::WebGpu => "webgpu",
            Self::WebGl2 => "webgl2",
        }
    }
    /// The name the status line shows.
    fn label(self) -> &'static str {
        match self {
            Self::WebGpu => "WebGPU",
            Self::WebGl2 => "WebGL2",
        }
    }
}

/// The GPU side: surface, device and renderer.
struct Gpu {
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    /// The sRGB format the renderer draws in.
    view_format: wgpu::TextureFormat,
    renderer: Renderer,
    backend: Backend,
    /// Draw into a texture of our own and copy it into the canvas (see [`Gpu::new`]).
    via_copy: bool,
    /// That texture, sized like the canvas (made on first use and on resize).
    staging: Option<wgpu::Texture>,
}

impl Gpu {
    /// WebGL makes adapters only for a surface, so the surface comes first; WebGPU is dropped
    /// from the instance when the browser has no adapter for it.
    ///
    /// Colour: the renderer always draws into an sRGB format. WebGL2 canvases are sRGB. WebGPU
    /// canvases are not (`Bgra8Unorm`); drawing through an sRGB *view* of the canvas texture
    /// works for plain passes, but Chromium (148, on SwiftShader's Vulkan) writes the MSAA
    /// resolve into such a view without encoding, and the frame comes out far too dark. So with
    /// MSAA on WebGPU the frame is drawn into an sRGB texture of our own and copied into the
    /// canvas texture (a copy between formats that differ only in sRGB-ness moves the encoded
    /// bytes as they are): the canvas shows the same pixels as on WebGL2.
    async fn new(canvas: &HtmlCanvasElement, backends: wgpu::Backends) -> Result<Self, String> {
        let instance = wgpu::util::new_instance_with_webgpu_detection(wgpu::InstanceDescriptor {
            backends,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        })
        .await;
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas.clone()))
            .map_err(|e| format!("cannot draw into the canvas: {e}"))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                compatible_surface: Some(&surface),
                ..Default::default()
            })
            .await
            .map_err(|e| format!("no WebGPU or WebGL2 adapter: {e}"))?;
        let info = adapter.get_info();
        let backend = Backend::from_info(&info)
            .ok_or_else(|| format!("unexpected backend {:?}", info.backend))?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("playground"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| format!("the GPU refused a device: {e}"))?;
        device.set_device_lost_callback(|reason, message| {
            stop(&format!(
                "The GPU device was lost ({reason:?}{}{message}). Reload the page.",
                if message.is_empty() { "" } else { ": " }
            ));
        });
        let (width, height) = (canvas.width().max(1), canvas.height().max(1));
        let mut config = surface
            .get_default_config(&adapter, width, height)
            .ok_or("the canvas cannot be drawn into with this adapter")?;
        let view_format = config.format.add_srgb_suffix();
        let sample_count = pick_sample_count(&adapter, view_format);
        let via_copy =
            backend == Backend::WebGpu && view_format != config.format && sample_count > 1;
        if via_copy {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        } else if view_format != config.format {
            config.view_formats.push(view_format);
        }
        surface.configure(&device, &config);
        let renderer =
            Renderer::new(&device, view_format, sample_count).map_err(|e| e.to_string())?;
        web_sys::console::info_1(&JsValue::from_str(&format!(
            "reachlab playground: {} on {:?} ({}), canvas {:?}, drawn in {view_format:?}{}, {}× MSAA",
            backend.label(),
            info.name,
            info.driver,
            config.format,
            if via_copy { " and copied" } else { "" },
            renderer.sample_count()
        )));
        Ok(Self {
            surface,
            device,
            queue,
            config,
            view_format,
            renderer,
            backend,
            via_copy,
            staging: None,
        })
    }

    /// The staging texture for [`via_copy`](Self::via_copy), at the surface's size.
    fn staging(&mut self) -> &wgpu::Texture {
        let size = wgpu::Extent3d {
            width: self.config.width,
            height: self.config.height,
            depth_or_array_layers: 1,
        };
        let stale = self
            .staging
            .as_ref()
            .is_none_or(|t| (t.width(), t.height()) != (size.width, size.height));
        if stale {
            self.staging = None;
        }
        self.staging.get_or_insert_with(|| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("playground frame (sRGB)"),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: self.view_format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        })
    }

    /// Matches the surface to `(width, height)` device pixels.
    fn resize(&mut self, width: u32, height: u32) {
        let max = self.device.limits().max_texture_dimension_2d;
        let (width, height) = (width.clamp(1, max), height.clamp(1, max));
        if (self.config.width, self.config.height) != (width, height) {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.device, &self.config);
        }
    }

    /// Draws `playground` into the next surface texture. `Ok(false)`: no texture this time
    /// (try again next frame).
    fn draw(&mut self, playground: &Playground, aspect: f32) -> Result<bool, String> {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(frame)
            | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => {
                return Ok(false);
            }
            wgpu::CurrentSurfaceTexture::Outdated => {
                self.surface.configure(&self.device, &self.config);
                return Ok(false);
            }
            wgpu::CurrentSurfaceTexture::Lost => {
                return Err("the canvas's GPU surface was lost".into());
            }
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err("the GPU reported a validation error acquiring the canvas".into());
            }
        };
        let staging = self.via_copy.then(|| self.staging().clone());
        let view =
            staging
                .as_ref()
                .unwrap_or(&frame.texture)
                .create_view(&wgpu::TextureViewDescriptor {
                    format: Some(self.view_format),
                    ..Default::default()
                });
        let scene = playground.scene(aspect);
        let size = (self.config.width, self.config.height);
        self.renderer
            .prepare(&self.device, &self.queue, &scene, size);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("playground frame"),
            });
        self.renderer
            .render(&mut encoder, &view)
            .map_err(|e| e.to_string())?;
        if let Some(staging) = &staging {
            encoder.copy_texture_to_texture(
                staging.as_image_copy(),
                frame.texture.as_image_copy(),
                staging.size(),
            );
        }
        self.queue.submit([encoder.finish()]);
        self.queue.present(frame);
        Ok(true)
    }

    /// Loses the GPU on purpose (a test hook): WebGL's `WEBGL_lose_context`, or destroying the
    /// WebGPU device. The page's loss handling then takes over.
    fn lose(&self, canvas: &HtmlCanvasElement) -> Result<(), JsValue> {
        match self.backend {
            Backend::WebGpu => {
                self.device.destroy();
                Ok(())
            }
            Backend::WebGl2 => {
                // The canvas already has a webgl2 context (wgpu's): this returns that one.
                let context = canvas
                    .get_context("webgl2")?
                    .ok_or_else(|| JsValue::from_str("the canvas has no webgl2 context"))?;
                let get_extension: js_sys::Function =
                    Reflect::get(&context, &"getExtension".into())?.dyn_into()?;
                let extension = get_extension.call1(&context, &"WEBGL_lose_context".into())?;
                let lose: js_sys::Function =
                    Reflect::get(&extension, &"loseContext".into())?.dyn_into()?;
                lose.call0(&extension).map(drop)
            }
        }
    }
}

/// One joint's slider and the text beside it.
struct Slider {
    input: HtmlInputElement,
    value: HtmlElement,
    prismatic: bool,
}

/// The page's elements.
struct Dom {
    window: Window,
    document: Document,
    canvas: HtmlCanvasElement,
    robot: HtmlSelectElement,
    joints: HtmlElement,
    sliders: Vec<Slider>,
    show_colliders: HtmlInputElement,
    show_robot: HtmlInputElement,
    reset: HtmlElement,
    status: HtmlElement,
}

fn element<T: wasm_bindgen::JsCast>(document: &Document, id: &str) -> Result<T, String> {
    document
        .get_element_by_id(id)
        .ok_or_else(|| format!("the page has no element #{id}"))?
        .dyn_into::<T>()
        .map_err(|_| format!("#{id} is not the expected kind of element"))
}

impl Dom {
    fn find(window: Window) -> Result<Self, String> {
        let document = window.document().ok_or("no document")?;
        Ok(Self {
            canvas: element(&document, ids::CANVAS)?,
            robot: element(&document, ids::ROBOT)?,
            joints: element(&document, ids::JOINTS)?,
            sliders: Vec::new(),
            show_colliders: element(&document, ids::SHOW_COLLIDERS)?,
            show_robot: element(&document, ids::SHOW_ROBOT)?,
            reset: element(&document, ids::RESET)?,
            status: element(&document, ids::STATUS)?,
            document,
            window,
        })
    }

    fn query(&self, name: &str) -> Option<String> {
        let search = self.window.location().search().ok()?;
        web_sys::UrlSearchParams::new_with_str(&search)
            .ok()?
            .get(name)
    }

    /// Sets URL parameter `name` (without reloading or adding a history entry).
    fn set_query(&self, name: &str, value: &str) -> Result<(), JsValue> {
        let params = web_sys::UrlSearchParams::new_with_str(&self.window.location().search()?)?;
        params.set(name, value);
        let query = format!("?{}", String::from(params.to_string()));
        self.window
            .history()?
            .replace_state_with_url(&JsValue::NULL, "", Some(&query))
    }

    /// The canvas's CSS size and its size in device pixels (device pixel ratio capped at 2).
    fn canvas_size(&self) -> ((f32, f32), (u32, u32)) {
        let css = (
            self.canvas.client_width().max(1) as f32,
            self.canvas.client_height().max(1) as f32,
        );
        let ratio = self.window.device_pixel_ratio().clamp(1.0, 2.0) as f32;
        let device = (
            (css.0 * ratio).round() as u32,
            (css.1 * ratio).round() as u32,
        );
        (css, device)
    }

    fn fill_robots(&self, names: &[(&'static str, String)]) -> Result<(), JsValue> {
        for (id, name) in names {
            let option = HtmlOptionElement::new_with_text_and_value(name, id)?;
            self.robot.add_with_html_option_element(&option)?;
        }
        Ok(())
    }

    /// One slider per joint of the playground's robot.
    fn build_sliders(&mut self, playground: &Playground) -> Result<(), JsValue> {
        self.joints.set_inner_html("");
        self.sliders.clear();
        for joint in playground.robot().joints() {
            let prismatic = joint.kind() == kinematics::JointKind::Prismatic;
            let limits = joint.limits();
            let span = if prismatic {
                1.0
            } else {
                std::f64::consts::TAU
            };
            let (lower, upper) = (
                if limits.lower.is_finite() {
                    limits.lower
                } else {
                    -span
                },
                if limits.upper.is_finite() {
                    limits.upper
                } else {
                    span
                },
            );
            let row: HtmlElement = self.document.create_element("label")?.dyn_into()?;
            row.set_class_name("joint");
            let name = self.document.create_element("span")?;
            name.set_class_name("joint-name");
            name.set_text_content(Some(joint.name()));
            let input: HtmlInputElement = self.document.create_element("input")?.dyn_into()?;
            input.set_type("range");
            input.set_min(&lower.to_string());
            input.set_max(&upper.to_string());
            input.set_step(if prismatic { "0.0005" } else { "0.001" });
            input.set_name(joint.name());
            let value: HtmlElement = self.document.create_element("output")?.dyn_into()?;
            value.set_class_name("joint-value");
            row.append_child(&name)?;
            row.append_child(&input)?;
            row.append_child(&value)?;
            self.joints.append_child(&row)?;
            self.sliders.push(Slider {
                input,
                value,
                prismatic,
            });
        }
        Ok(())
    }

    /// Puts the controls and the status line in line with `playground`.
    fn sync(&self, playground: &Playground, backend: Backend) {
        self.robot.set_value(playground.robot_id());
        for (slider, &q) in self.sliders.iter().zip(playground.joints()) {
            slider.input.set_value_as_number(q);
            let text = if slider.prismatic {
                format!("{q:.3} m")
            } else {
                format!("{:.1}°", q.to_degrees())
            };
            slider.value.set_text_content(Some(&text));
        }
        let options = playground.options();
        self.show_colliders.set_checked(options.colliders);
        self.show_robot.set_checked(options.robot);
        self.status
            .set_text_content(Some(&playground.status_line(backend.label())));
        self.canvas
            .style()
            .set_property("cursor", playground.cursor().css())
            .ok();
    }
}

/// Everything the page's callbacks share.
struct WebApp {
    playground: Playground,
    gpu: Gpu,
    dom: Dom,
    frames: u64,
    first_frame_ms: Option<f64>,
    stats: FrameStats,
}

impl WebApp {
    fn now(&self) -> f64 {
        self.dom.window.performance().map_or(0.0, |p| p.now())
    }

    fn draw(&mut self) -> Result<bool, String> {
        let start = self.now();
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

    fn sync(&self) {
        self.dom.sync(&self.playground, self.gpu.backend);
    }

    fn viewport(&self) -> (f32, f32) {
        self.dom.canvas_size().0
    }

    /// Switches robot and rebuilds the sliders; keeps `?robot=` in the URL in step (other
    /// parameters stay).
    fn set_robot(&mut self, id: &str) -> Result<(), PlaygroundError> {
        self.playground.set_robot(id)?;
        if let Err(e) = self.dom.build_sliders(&self.playground) {
            web_sys::console::error_2(&"rebuilding the joint sliders failed:".into(), &e);
        }
        if let Err(e) = self.dom.set_query("robot", id) {
            web_sys::console::warn_2(&"could not update the URL:".into(), &e);
        }
        hide_message();
        Ok(())
    }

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

/// The `requestAnimationFrame` callback.
type FrameCallback = Closure<dyn FnMut(f64)>;

/// The shared state plus the redraw machinery.
struct Shared {
    window: Window,
    app: RefCell<WebApp>,
    /// The `requestAnimationFrame` callback (set once, right after `Shared` is made: it
    /// holds a weak reference to it).
    raf: OnceCell<FrameCallback>,
    /// A frame is already requested.
    pending: Cell<bool>,
    /// Redraw every animation frame (benchmarks).
    continuous: Cell<bool>,
}

impl Shared {
    /// Asks for a frame (at most one outstanding).
    fn request_redraw(&self) {
        if self.pending.get() || stopped() {
            return;
        }
        let Some(callback) = self.raf.get() else {
            return;
        };
        if self
            .window
            .request_animation_frame(callback.as_ref().unchecked_ref())
            .is_ok()
        {
            self.pending.set(true);
        }
    }

    /// The animation-frame callback: draw, then keep going if needed.
    fn on_frame(&self) {
        self.pending.set(false);
        if stopped() {
            return;
        }
        let drawn = self.app.borrow_mut().draw();
        match drawn {
            Ok(true) => {
                if self.continuous.get() {
                    self.request_redraw();
                }
            }
            // No surface texture this frame: try the next one.
            Ok(false) => self.request_redraw(),
            Err(e) => stop(&format!("Drawing failed: {e}. Reload the page.")),
        }
    }

    /// Runs pointer input on the app, syncs the controls (cursor, sliders, status line) and
    /// redraws when `input` says the view changed.
    fn input(&self, input: impl FnOnce(&mut WebApp) -> bool) {
        let redraw = {
            let mut app = self.app.borrow_mut();
            let redraw = input(&mut app);
            app.sync();
            redraw
        };
        if redraw {
            self.request_redraw();
        }
    }

    /// Runs `change` on the app; on success syncs the controls and redraws, on error shows it.
    fn update<T>(
        &self,
        change: impl FnOnce(&mut WebApp) -> Result<T, PlaygroundError>,
    ) -> Result<T, PlaygroundError> {
        let result = {
            let mut app = self.app.borrow_mut();
            let result = change(&mut app);
            app.sync();
            result
        };
        match &result {
            Ok(_) => self.request_redraw(),
            Err(e) => show_message(Level::Warning, &e.to_string()),
        }
        result
    }
}

/// Adds a listener that lives as long as the page.
fn listen<E: wasm_bindgen::convert::FromWasmAbi + 'static>(
    target: &web_sys::EventTarget,
    event: &str,
    passive: bool,
    handler: impl FnMut(E) + 'static,
) -> Result<(), JsValue> {
    let closure = Closure::<dyn FnMut(E)>::new(handler);
    let options = AddEventListenerOptions::new();
    options.set_passive(passive);
    target.add_event_listener_with_callback_and_add_event_listener_options(
        event,
        closure.as_ref().unchecked_ref(),
        &options,
    )?;
    // The page never removes its listeners.
    closure.forget();
    Ok(())
}

/// Wires the canvas's pointer and wheel events, the controls and the window.
fn wire(shared: &Rc<Shared>) -> Result<(), JsValue> {
    let weak = Rc::downgrade(shared);
    let with = move |f: &dyn Fn(&Rc<Shared>)| {
        if let Some(shared) = weak.upgrade().filter(|_| !stopped()) {
            f(&shared);
        }
    };
    let (canvas, window, robot, show_colliders, show_robot, reset) = {
        let app = shared.app.borrow();
        let dom = &app.dom;
        (
            dom.canvas.clone(),
            dom.window.clone(),
            dom.robot.clone(),
            dom.show_colliders.clone(),
            dom.show_robot.clone(),
            dom.reset.clone(),
        )
    };

    let w = with.clone();
    let target = canvas.clone();
    listen(&canvas, "pointerdown", false, move |e: PointerEvent| {
        let Some(button) = PointerButton::from_dom(e.button()) else {
            return;
        };
        e.prevent_default();
        target.set_pointer_capture(e.pointer_id()).ok();
        let (x, y) = (e.offset_x() as f32, e.offset_y() as f32);
        w(&|s| {
            s.input(|app| {
                let viewport = app.viewport();
                app.playground.pointer_down(button, x, y, viewport)
            });
        });
    })?;

    let w = with.clone();
    listen(&canvas, "pointermove", true, move |e: PointerEvent| {
        let (x, y) = (e.offset_x() as f32, e.offset_y() as f32);
        w(&|s| {
            s.input(|app| {
                let viewport = app.viewport();
                app.playground
                    .pointer_move(x, y, viewport)
                    .unwrap_or_else(|e| {
                        show_message(Level::Warning, &e.to_string());
                        false
                    })
            });
        });
    })?;

    for event in ["pointerup", "pointercancel", "lostpointercapture"] {
        let w = with.clone();
        listen(&canvas, event, true, move |_: PointerEvent| {
            w(&|s| s.input(|app| app.playground.pointer_up()));
        })?;
    }

    let w = with.clone();
    listen(&canvas, "wheel", false, move |e: WheelEvent| {
        e.prevent_default();
        // deltaMode: 0 pixels, 1 lines, 2 pages.
        let scale = match e.delta_mode() {
            1 => 16.0,
            2 => 400.0,
            _ => 1.0,
        };
        let delta = (e.delta_y() * scale) as f32;
        w(&|s| s.input(|app| app.playground.wheel(delta)));
    })?;

    listen(&canvas, "contextmenu", false, |e: MouseEvent| {
        e.prevent_default()
    })?;

    // A lost WebGL context: say so rather than leave a frozen canvas.
    listen(&canvas, "webglcontextlost", false, |e: Event| {
        e.prevent_default();
        stop(
            "The WebGL context was lost (the GPU was reset or is busy elsewhere). Reload the page.",
        );
    })?;

    let w = with.clone();
    let select = robot.clone();
    listen(&robot, "change", true, move |_: Event| {
        let id = select.value();
        w(&|s| {
            s.update(|app| app.set_robot(&id)).ok();
        });
    })?;

    for (checkbox, is_colliders) in [(show_colliders, true), (show_robot, false)] {
        let w = with.clone();
        let input = checkbox.clone();
        listen(&checkbox, "change", true, move |_: Event| {
            let checked = input.checked();
            w(&|s| {
                s.update(|app| {
                    let mut options = app.playground.options();
                    if is_colliders {
                        options.colliders = checked;
                    } else {
                        options.robot = checked;
                    }
                    app.playground.set_options(options);
                    Ok(())
                })
                .ok();
            });
        })?;
    }

    let w = with.clone();
    listen(&reset, "click", true, move |_: Event| {
        w(&|s| {
            s.update(|app| app.playground.reset().map(drop)).ok();
        });
    })?;

    // Sliders are rebuilt per robot: listen on their container.
    let w = with.clone();
    let joints = shared.app.borrow().dom.joints.clone();
    listen(&joints, "input", true, move |e: Event| {
        let Some(input) = e
            .target()
            .and_then(|t| t.dyn_into::<HtmlInputElement>().ok())
        else {
            return;
        };
        let value = input.value_as_number();
        w(&|s| {
            s.update(|app| {
                let index = app
                    .dom
                    .sliders
                    .iter()
                    .position(|slider| slider.input == input);
                match index {
                    Some(index) => app.playground.set_joint(index, value),
                    None => Ok(()),
                }
            })
            .ok();
        });
    })?;

    let w = with;
    listen(&window, "resize", true, move |_: Event| {
        w(&|s| s.request_redraw());
    })?;
    Ok(())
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
    let (id, unknown) = resolve_robot_id(dom.query("robot").as_deref());
    let playground = Playground::new(id).map_err(|e| e.to_string())?;
    let names: Vec<(&'static str, String)> = robots::BUILTIN
        .iter()
        .map(|&id| (id, robot_display_name(id).unwrap_or_else(|| id.to_owned())))
        .collect();
    let robot_loaded = now();
    dom.fill_robots(&names).map_err(js_error)?;
    dom.build_sliders(&playground).map_err(js_error)?;

    let backends = match dom.query("backend").as_deref() {
        Some("webgl2") => wgpu::Backends::GL,
        Some("webgpu") => wgpu::Backends::BROWSER_WEBGPU,
        _ => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
    };
    let (_, device_size) = dom.canvas_size();
    dom.canvas.set_width(device_size.0);
    dom.canvas.set_height(device_size.1);
    let gpu = Gpu::new(&dom.canvas, backends).await?;
    web_sys::console::info_1(&JsValue::from_str(&format!(
        "reachlab playground: start at {started:.0} ms; robot loaded in {:.1} ms, GPU ready in {:.1} ms",
        robot_loaded - started,
        now() - robot_loaded
    )));

    let app = WebApp {
        playground,
        gpu,
        dom,
        frames: 0,
        first_frame_ms: None,
        stats: FrameStats::default(),
    };
    app.sync();
    let shared = Rc::new(Shared {
        window: app.dom.window.clone(),
        app: RefCell::new(app),
        raf: OnceCell::new(),
        pending: Cell::new(false),
        continuous: Cell::new(false),
    });
    let weak: Weak<Shared> = Rc::downgrade(&shared);
    let callback: FrameCallback = Closure::new(move |_time: f64| {
        if let Some(shared) = weak.upgrade() {
            shared.on_frame();
        }
    });
    shared.raf.set(callback).ok();
    wire(&shared).map_err(js_error)?;
    if let Some(error) = unknown {
        show_message(
            Level::Warning,
            &format!(
                "{error}. Showing the {} instead.",
                shared.app.borrow().playground.robot_name()
            ),
        );
    }
    shared.request_redraw();
    Ok(WebHandle { shared })
}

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
        self.shared.continuous.set(continuous);
        self.shared.app.borrow_mut().stats.clear();
        self.shared.request_redraw();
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
            .update(change)
            .map_err(|e| JsError::new(&e.to_string()))?;
        self.state()
    }
}
