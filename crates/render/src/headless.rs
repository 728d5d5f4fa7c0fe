//! A window-less GPU context for tests and screenshot tools (native only).
//!
//! ```no_run
//! use render::{headless::Headless, CameraMatrices, Scene};
//!
//! let mut gpu = Headless::new()?;
//! println!("{:?}", gpu.adapter_info());
//! let image = gpu.render(&Scene::new(CameraMatrices::default()), 256, 256)?;
//! assert_eq!(image.rgba.len(), 256 * 256 * 4);
//! # Ok::<(), render::HeadlessError>(())
//! ```
//!
//! Backends and adapter follow wgpu's environment variables (`WGPU_BACKEND=vulkan|gl`,
//! `WGPU_ADAPTER_NAME`, `WGPU_POWER_PREF`). Without a GPU, Mesa's lavapipe (Vulkan, package
//! `mesa-vulkan-drivers`) or llvmpipe (GL) serve; set `XDG_RUNTIME_DIR` to a private directory
//! to silence a harmless Mesa warning.

use crate::error::HeadlessError;
use crate::offscreen::{Image, OFFSCREEN_FORMAT, render_offscreen};
use crate::renderer::{Renderer, pick_sample_count};
use crate::scene::Scene;

/// An instance, adapter, device and queue without a window, plus a [`Renderer`] drawing into
/// [`OFFSCREEN_FORMAT`] textures.
#[derive(Debug)]
pub struct Headless {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter the device came from.
    pub adapter: wgpu::Adapter,
    /// The device (created with WebGL2's limits, so what works here works on the web).
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// The renderer, with [`pick_sample_count`]'s sample count.
    pub renderer: Renderer,
}

impl Headless {
    /// Creates the context, blocking (see [`new_async`](Self::new_async)).
    ///
    /// # Errors
    /// [`HeadlessError::NoAdapter`] when no adapter exists (no driver, no software renderer),
    /// [`HeadlessError::RequestDevice`], [`HeadlessError::Render`].
    pub fn new() -> Result<Self, HeadlessError> {
        pollster::block_on(Self::new_async())
    }

    /// Creates the context: every backend wgpu was built with (or `WGPU_BACKEND`), the default
    /// adapter (or `WGPU_ADAPTER_NAME`), a device with
    /// `Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits())`.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub async fn new_async() -> Result<Self, HeadlessError> {
        let instance = wgpu::Instance::new(
            wgpu::InstanceDescriptor {
                backends: wgpu::Backends::all(),
                ..wgpu::InstanceDescriptor::new_without_display_handle()
            }
            .with_env(),
        );
        let adapter = wgpu::util::initialize_adapter_from_env_or_default(&instance, None).await?;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("render::headless"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..wgpu::DeviceDescriptor::default()
            })
            .await?;
        let renderer = Renderer::new(
            &device,
            OFFSCREEN_FORMAT,
            pick_sample_count(&adapter, OFFSCREEN_FORMAT),
        )?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            renderer,
        })
    }

    /// Which adapter and backend the context runs on.
    pub fn adapter_info(&self) -> wgpu::AdapterInfo {
        self.adapter.get_info()
    }

    /// Renders `scene` at `width × height` and reads it back (sRGB-encoded RGBA8, rows top to
    /// bottom).
    ///
    /// # Errors
    /// [`RenderError`](crate::RenderError)s from rendering or readback, wrapped in
    /// [`HeadlessError::Render`].
    pub fn render(
        &mut self,
        scene: &Scene,
        width: u32,
        height: u32,
    ) -> Result<Image, HeadlessError> {
        let pending = render_offscreen(
            &self.device,
            &self.queue,
            &mut self.renderer,
            scene,
            width,
            height,
        )?;
        Ok(pending.wait(&self.device)?)
    }
}
