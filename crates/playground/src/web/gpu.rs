//! The GPU side of the page: adapter, device, canvas surface and the renderer, and drawing a
//! frame into the canvas.

use js_sys::Reflect;
use render::{Renderer, pick_sample_count, wgpu};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::JsValue;
use web_sys::HtmlCanvasElement;

use crate::Playground;

/// Which graphics API the page draws with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Backend {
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
    pub(super) fn id(self) -> &'static str {
        match self {
            Self::WebGpu => "webgpu",
            Self::WebGl2 => "webgl2",
        }
    }
    /// The name the status line shows.
    pub(super) fn label(self) -> &'static str {
        match self {
            Self::WebGpu => "WebGPU",
            Self::WebGl2 => "WebGL2",
        }
    }
}

/// The GPU side: surface, device and renderer.
pub(super) struct Gpu {
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    /// The sRGB format the renderer draws in.
    view_format: wgpu::TextureFormat,
    renderer: Renderer,
    pub(super) backend: Backend,
    /// Draw into a texture of our own and copy it into the canvas (see [`Gpu::new`]).
    via_copy: bool,
    /// That texture, sized like the canvas (made on first use and on resize).
    staging: Option<wgpu::Texture>,
    /// Which GPU of the page's this is ([`super::recover`]).
    pub(super) generation: u64,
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
    ///
    /// A lost device is reported to [`super::recover::lost`] under `generation`.
    pub(super) async fn new(
        canvas: &HtmlCanvasElement,
        backends: wgpu::Backends,
        generation: u64,
    ) -> Result<Self, String> {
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
        device.set_device_lost_callback(move |reason, message| {
            super::recover::lost(
                generation,
                &format!(
                    "The GPU device was lost ({reason:?}{}{message})",
                    if message.is_empty() { "" } else { ": " }
                ),
            );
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
            generation,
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
    pub(super) fn resize(&mut self, width: u32, height: u32) {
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
    pub(super) fn draw(&mut self, playground: &Playground, aspect: f32) -> Result<bool, String> {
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
    pub(super) fn lose(&self, canvas: &HtmlCanvasElement) -> Result<(), JsValue> {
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
