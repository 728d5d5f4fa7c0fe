//! A small wgpu renderer for plain scene data, plus the camera and picking maths around it.
//!
//! It knows nothing about robots: each frame is a [`Scene`] of
//! - shaded **meshes** ([`MeshInstance`]): unit primitives ([`Shape::Box`], [`Shape::Cylinder`],
//!   [`Shape::Sphere`], [`Shape::Capsule`]) or triangle meshes the scene brings
//!   ([`Shape::Custom`], [`Scene::custom_meshes`]) under any affine transform, lit by one directional
//!   light (Lambert + ambient + a Blinn–Phong highlight), opaque or translucent;
//! - **wireframe boxes** ([`WireBox`]): the 12 edges of a transformed unit cube (search and target
//!   regions, collider OBBs);
//! - **line segments** ([`Line`]) and an optional ground **grid** ([`Grid`]) on `z = 0`;
//! - **overlays**: meshes drawn on top of everything else (handles, gizmos;
//!   [`Scene::overlays`]);
//! - a camera ([`CameraMatrices`]), a light direction and a clear colour.
//!
//! The [`Renderer`] draws it into whatever [`wgpu::TextureView`] it is given: a surface texture,
//! a canvas, or an offscreen texture ([`offscreen`]). The world is right-handed and z-up.
//!
//! # Backends
//! One wasm build serves **WebGPU and WebGL2** (wgpu's `webgpu` + `webgl` features; the backend
//! is chosen at run time by the instance the caller creates). Natively: Vulkan (Mesa's lavapipe
//! without a GPU), GL, Metal, DX12. The renderer needs nothing beyond
//! `Limits::downlevel_webgl2_defaults()` and no optional features; its WGSL is validated with
//! naga and translated to GLSL ES 3.00 in the unit tests.
//!
//! # Frame loop
//! ```no_run
//! # fn frame(device: &wgpu::Device, queue: &wgpu::Queue, adapter: &wgpu::Adapter,
//! #          surface_format: wgpu::TextureFormat, frame_texture: &wgpu::Texture)
//! #          -> Result<(), render::RenderError> {
//! use render::{camera::OrbitCamera, Grid, MeshInstance, Renderer, Scene, Shape};
//!
//! // Once: render through the sRGB variant of the surface format (add it to the surface
//! // configuration's `view_formats`).
//! let format = surface_format.add_srgb_suffix();
//! let mut renderer = Renderer::new(device, format, render::pick_sample_count(adapter, format))?;
//! let camera = OrbitCamera::default(); // move it with rotate / pan / zoom from pointer events
//!
//! // Every frame:
//! let (width, height) = (frame_texture.width(), frame_texture.height());
//! let mut scene = Scene::new(camera.matrices(width as f32 / height as f32));
//! scene.grid = Some(Grid::default());
//! scene.meshes.push(MeshInstance {
//!     shape: Shape::Box,
//!     transform: glam::Mat4::from_scale(glam::Vec3::splat(0.2)),
//!     color: [0.8, 0.2, 0.2, 1.0],
//! });
//! renderer.prepare(device, queue, &scene, (width, height));
//! let view = frame_texture.create_view(&wgpu::TextureViewDescriptor {
//!     format: Some(format),
//!     ..Default::default()
//! });
//! let mut encoder = device.create_command_encoder(&Default::default());
//! renderer.render(&mut encoder, &view)?;
//! queue.submit([encoder.finish()]);
//! # Ok(()) }
//! ```
//!
//! Picking: [`OrbitCamera::ray`](camera::OrbitCamera::ray) gives the ray under the cursor, and
//! [`picking`] intersects it with planes, spheres, boxes and axis lines for dragging targets.
//! Tests and tools without a window use [`headless::Headless`] (native) or
//! [`offscreen::render_offscreen`] + [`offscreen::PendingReadback::read`] (everywhere, `async`).
//!
//! # sRGB and MSAA
//! Pass an **sRGB target format** (the shaders work in linear light; scene colours are
//! sRGB-encoded like CSS colours and converted on upload). A non-sRGB target is handled by
//! encoding in the shader instead, at the price of blending in encoded space. MSAA is 4× where
//! [`pick_sample_count`] finds support, else 1; the renderer owns the multisampled colour and
//! the depth textures and resolves into the caller's view. Details in the [`renderer`] module.
//!
//! # What it does not do
//! No textures, shadows, arbitrary triangle meshes (URDF `<mesh>` files), text, or wide lines
//! (lines are one pixel: WebGPU has no line width); no surface or window management (the
//! caller owns the surface, configures it and presents); no picking on the GPU (picking is
//! ray maths on the CPU). Translucent meshes are sorted per object, not per triangle, and a
//! transform with a negative determinant turns a mesh inside out.

pub mod camera;
mod error;
#[cfg(not(target_arch = "wasm32"))]
pub mod headless;
pub mod mesh;
pub mod offscreen;
pub mod picking;
pub mod renderer;
mod scene;
pub mod shaders;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use camera::{CameraMatrices, OrbitCamera};
#[cfg(not(target_arch = "wasm32"))]
pub use error::HeadlessError;
pub use error::RenderError;
pub use offscreen::{Image, OFFSCREEN_FORMAT};
pub use picking::Ray;
pub use renderer::{DEPTH_FORMAT, Renderer, pick_sample_count};
pub use scene::{
    Color, Grid, Line, MeshId, MeshInstance, Scene, Shape, WireBox, color_to_linear,
    linear_to_srgb, srgb_to_linear,
};

pub use glam;
pub use wgpu;
