//! The [`Renderer`]: GPU pipelines and per-frame buffers for drawing a [`Scene`].
//!
//! # Colour targets, sRGB and MSAA
//! - **Pass an sRGB format.** The shaders compute in linear light; an `*Srgb` target encodes in
//!   hardware and blends and resolves in linear light, which is correct. For a surface whose
//!   format is not sRGB (WebGPU canvases prefer `Bgra8Unorm`/`Rgba8Unorm`; WebGL2 canvases offer
//!   `Rgba8UnormSrgb`) configure it with `view_formats: vec![format.add_srgb_suffix()]`, create
//!   the frame's view with `format: Some(format.add_srgb_suffix())` and give the renderer
//!   `format.add_srgb_suffix()`. Pixels then match on every backend.
//! - A non-sRGB target still looks right: the renderer notices and encodes in the fragment
//!   shader instead. Blending and the MSAA resolve then happen on encoded values (translucent
//!   objects and edges come out slightly darker than on an sRGB target).
//! - **MSAA**: [`pick_sample_count`] returns 4 where the adapter supports 4× multisampling and
//!   resolving for the colour format and for [`DEPTH_FORMAT`], else 1. With 4 the renderer draws
//!   into its own multisampled colour texture and resolves into the caller's view; with 1 it
//!   draws into the caller's view directly. WebGPU guarantees 4× for the formats above, WebGL2
//!   supports it almost everywhere (SwiftShader included).
//! - Depth: [`DEPTH_FORMAT`] (`Depth32Float`, available on every backend), cleared to 1 and
//!   tested `Less` (meshes) / `LessEqual` (lines); the renderer owns the depth texture.

mod mesh_cache;
mod pipelines;

use std::ops::Range;

use glam::Vec3;

use crate::error::RenderError;
use crate::mesh;
use crate::scene::{Color, Grid, MeshInstance, Scene, color_to_linear};
use mesh_cache::{MeshCache, MeshKey};
use pipelines::{FrameUniform, InstanceRaw, LineVertex, Pipelines};

/// Depth buffer format used by every pipeline.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// Sample count the renderer asks for when the adapter allows it.
pub const PREFERRED_SAMPLE_COUNT: u32 = 4;

/// Lines move this fraction of their distance toward the eye (see `lines.wgsl`).
const LINE_LIFT: f32 = 0.0015;

/// Ambient, diffuse, specular strength and exponent.
const LIGHTING: [f32; 4] = [0.32, 0.68, 0.18, 48.0];

/// The MSAA sample count to use for `format` on `adapter`: [`PREFERRED_SAMPLE_COUNT`] (4) if
/// the adapter can multisample and resolve `format` and multisample [`DEPTH_FORMAT`] at 4×,
/// else 1.
pub fn pick_sample_count(adapter: &wgpu::Adapter, format: wgpu::TextureFormat) -> u32 {
    let color = adapter.get_texture_format_features(format).flags;
    let depth = adapter.get_texture_format_features(DEPTH_FORMAT).flags;
    let n = PREFERRED_SAMPLE_COUNT;
    if color.sample_count_supported(n)
        && color.contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE)
        && depth.sample_count_supported(n)
    {
        n
    } else {
        1
    }
}

/// A buffer that grows (to the next power of two) when a frame needs more room.
#[derive(Debug)]
struct DynamicBuffer {
    label: &'static str,
    usage: wgpu::BufferUsages,
    buffer: wgpu::Buffer,
}

impl DynamicBuffer {
    const MIN_SIZE: u64 = 1024;

    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Self {
            label,
            usage,
            buffer: Self::create(device, label, usage, Self::MIN_SIZE),
        }
    }

    fn create(
        device: &wgpu::Device,
        label: &'static str,
        usage: wgpu::BufferUsages,
        size: u64,
    ) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8]) {
        let needed = bytes.len() as u64;
        if needed > self.buffer.size() {
            let size = needed.next_power_of_two().max(Self::MIN_SIZE);
            self.buffer = Self::create(device, self.label, self.usage, size);
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
    }
}

/// The renderer's own attachments, sized to the target.
#[derive(Debug)]
struct Targets {
    size: (u32, u32),
    depth: wgpu::TextureView,
    /// Present when `sample_count > 1`.
    msaa: Option<wgpu::TextureView>,
}

/// A run of instances drawn with one mesh.
#[derive(Clone, Debug)]
struct Draw {
    mesh: MeshKey,
    instances: Range<u32>,
}

/// Draws [`Scene`]s into a texture view (see the [crate docs](crate) for the frame loop).
///
/// Owns its pipelines, the mesh cache, the per-frame buffers and the depth (and, with MSAA, the
/// multisampled colour) texture; borrows the device, queue, encoder and target view per call.
#[derive(Debug)]
pub struct Renderer {
    target_format: wgpu::TextureFormat,
    sample_count: u32,
    pipelines: Pipelines,
    meshes: MeshCache,
    instance_buffer: DynamicBuffer,
    line_buffer: DynamicBuffer,
    /// Number of [`prepare`](Self::prepare) calls so far.
    frame: u64,
    // Filled by `prepare`, read by `render`.
    targets: Option<Targets>,
    opaque_draws: Vec<Draw>,
    translucent_draws: Vec<Draw>,
    overlay_draws: Vec<Draw>,
    line_vertex_count: u32,
    clear_color: wgpu::Color,
    // Scratch, kept for its capacity.
    instance_scratch: Vec<InstanceRaw>,
    line_scratch: Vec<LineVertex>,
}

impl Renderer {
    /// Builds the pipelines for drawing into views of `target_format` (pass an sRGB format, see
    /// the [module docs](self)) with `sample_count` samples per pixel (1, or
    /// [`pick_sample_count`]'s answer).
    ///
    /// # Errors
    /// [`RenderError::InvalidSampleCount`] unless `sample_count` is 1, 2, 4, 8 or 16 (the device
    /// must also support it: use [`pick_sample_count`]);
    /// [`RenderError::UnsupportedTargetFormat`] for depth, stencil and compressed formats.
    pub fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Result<Self, RenderError> {
        if !(sample_count.is_power_of_two() && sample_count <= 16) {
            return Err(RenderError::InvalidSampleCount(sample_count));
        }
        if !target_format.has_color_aspect() || target_format.is_compressed() {
            return Err(RenderError::UnsupportedTargetFormat(target_format));
        }

        let pipelines = Pipelines::new(device, target_format, sample_count);

        Ok(Self {
            target_format,
            sample_count,
            pipelines,
            meshes: MeshCache::default(),
            instance_buffer: DynamicBuffer::new(
                device,
                "render::instances",
                wgpu::BufferUsages::VERTEX,
            ),
            line_buffer: DynamicBuffer::new(device, "render::lines", wgpu::BufferUsages::VERTEX),
            frame: 0,
            targets: None,
            opaque_draws: Vec::new(),
            translucent_draws: Vec::new(),
            overlay_draws: Vec::new(),
            line_vertex_count: 0,
            clear_color: wgpu::Color::BLACK,
            instance_scratch: Vec::new(),
            line_scratch: Vec::new(),
        })
    }

    /// The colour format the pipelines were built for.
    pub fn target_format(&self) -> wgpu::TextureFormat {
        self.target_format
    }

    /// Samples per pixel.
    pub fn sample_count(&self) -> u32 {
        self.sample_count
    }

    /// The target size given to the last [`prepare`](Self::prepare), `None` before the first.
    pub fn target_size(&self) -> Option<(u32, u32)> {
        self.targets.as_ref().map(|t| t.size)
    }

    /// Number of meshes in the cache (the unit shapes used so far plus recent capsules).
    pub fn cached_mesh_count(&self) -> usize {
        self.meshes.len()
    }

    /// Uploads `scene` for the next [`render`](Self::render) into a target of
    /// `size = (width, height)` pixels: the frame uniform, the instance and line buffers, any
    /// mesh not cached yet; (re)creates the depth and MSAA textures when the size changed.
    /// Zero sizes are treated as 1.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        size: (u32, u32),
    ) {
        self.frame += 1;
        let size = (size.0.max(1), size.1.max(1));
        if self.targets.as_ref().map(|t| t.size) != Some(size) {
            self.targets = Some(self.create_targets(device, size));
        }

        let light = scene.light_direction.normalize_or_zero();
        let light = if light == Vec3::ZERO {
            Scene::DEFAULT_LIGHT_DIRECTION.normalize()
        } else {
            light
        };
        let encode_in_shader = !self.target_format.is_srgb();
        let uniform = FrameUniform {
            view_proj: scene.camera.view_proj().to_cols_array_2d(),
            eye: scene.camera.eye.extend(1.0).to_array(),
            light_dir: light.extend(0.0).to_array(),
            lighting: LIGHTING,
            output: [f32::from(u8::from(encode_in_shader)), LINE_LIFT, 0.0, 0.0],
        };
        queue.write_buffer(
            &self.pipelines.frame_buffer,
            0,
            bytemuck::bytes_of(&uniform),
        );
        self.clear_color = clear_color(scene.clear_color, encode_in_shader);

        self.prepare_meshes(device, queue, scene);
        self.prepare_lines(device, queue, scene);
    }

    fn create_targets(&self, device: &wgpu::Device, size: (u32, u32)) -> Targets {
        let extent = wgpu::Extent3d {
            width: size.0,
            height: size.1,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format: wgpu::TextureFormat| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: extent,
                    mip_level_count: 1,
                    sample_count: self.sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&wgpu::TextureViewDescriptor::default())
        };
        Targets {
            size,
            depth: texture("render::depth", DEPTH_FORMAT),
            msaa: (self.sample_count > 1).then(|| texture("render::msaa", self.target_format)),
        }
    }

    fn prepare_meshes(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, scene: &Scene) {
        let eye = scene.camera.eye;
        let mut opaque: Vec<(MeshKey, &MeshInstance)> = Vec::new();
        let mut translucent: Vec<(f32, MeshKey, &MeshInstance)> = Vec::new();
        for m in &scene.meshes {
            if m.color[3] <= 0.0 {
                continue;
            }
            let key = MeshKey::new(m.shape);
            if m.is_translucent() {
                let distance = (m.transform.w_axis.truncate() - eye).length_squared();
                translucent.push((distance, key, m));
            } else {
                opaque.push((key, m));
            }
        }
        // Opaque: grouped by mesh (stable, so equal meshes keep scene order).
        opaque.sort_by_key(|(key, _)| *key);
        // Translucent: back to front.
        translucent.sort_by(|a, b| b.0.total_cmp(&a.0));
        // Overlays: grouped by mesh; depth orders them.
        let mut overlays: Vec<(MeshKey, &MeshInstance)> = scene
            .overlays
            .iter()
            .filter(|m| m.color[3] > 0.0)
            .map(|m| (MeshKey::new(m.shape), m))
            .collect();
        overlays.sort_by_key(|(key, _)| *key);

        self.instance_scratch.clear();
        self.opaque_draws.clear();
        self.translucent_draws.clear();
        self.overlay_draws.clear();
        let frame = self.frame;
        let mut push = |draws: &mut Vec<Draw>, key: MeshKey, instance: &MeshInstance| {
            let index = self.instance_scratch.len() as u32;
            self.instance_scratch
                .push(InstanceRaw::new(&instance.transform, instance.color));
            match draws.last_mut() {
                Some(last) if last.mesh == key => last.instances.end = index + 1,
                _ => draws.push(Draw {
                    mesh: key,
                    instances: index..index + 1,
                }),
            }
            self.meshes
                .use_mesh(device, key, frame, &scene.custom_meshes);
        };
        for (key, m) in opaque {
            push(&mut self.opaque_draws, key, m);
        }
        for (_, key, m) in translucent {
            push(&mut self.translucent_draws, key, m);
        }
        for (key, m) in overlays {
            push(&mut self.overlay_draws, key, m);
        }
        self.meshes.evict(frame);
        self.instance_buffer
            .write(device, queue, bytemuck::cast_slice(&self.instance_scratch));
    }

    fn prepare_lines(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, scene: &Scene) {
        let out = &mut self.line_scratch;
        out.clear();
        let mut segment = |a: Vec3, b: Vec3, color: [f32; 4]| {
            out.push(LineVertex {
                position: a.to_array(),
                color,
            });
            out.push(LineVertex {
                position: b.to_array(),
                color,
            });
        };
        if let Some(grid) = &scene.grid {
            grid_lines(grid, &mut segment);
        }
        let edges = mesh::unit_cube_edges();
        for wire in &scene.wire_boxes {
            let color = color_to_linear(wire.color);
            for (a, b) in edges {
                segment(
                    wire.transform.transform_point3(a),
                    wire.transform.transform_point3(b),
                    color,
                );
            }
        }
        for line in &scene.lines {
            segment(line.a, line.b, color_to_linear(line.color));
        }
        self.line_vertex_count = self.line_scratch.len() as u32;
        self.line_buffer
            .write(device, queue, bytemuck::cast_slice(&self.line_scratch));
    }

    /// Records the frame prepared by the last [`prepare`](Self::prepare) as one render pass
    /// into `target`: clear, opaque meshes, lines (grid, wire boxes, segments), translucent
    /// meshes back to front, then overlays on top. `target` must be a view of [`target_format`](Self::target_format)
    /// with the size given to `prepare`, of a texture with `RENDER_ATTACHMENT` usage.
    ///
    /// # Errors
    /// [`RenderError::NotPrepared`] before the first `prepare`;
    /// [`RenderError::TargetSizeMismatch`] when `target`'s texture has another size.
    pub fn render(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
    ) -> Result<(), RenderError> {
        let targets = self.targets.as_ref().ok_or(RenderError::NotPrepared)?;
        let texture = target.texture();
        let actual = (texture.width(), texture.height());
        if actual != targets.size {
            return Err(RenderError::TargetSizeMismatch {
                prepared: targets.size,
                target: actual,
            });
        }
        let ops = wgpu::Operations {
            load: wgpu::LoadOp::Clear(self.clear_color),
            store: wgpu::StoreOp::Store,
        };
        let color = match &targets.msaa {
            Some(msaa) => wgpu::RenderPassColorAttachment {
                view: msaa,
                depth_slice: None,
                resolve_target: Some(target),
                // Only the resolved image is kept.
                ops: wgpu::Operations {
                    store: wgpu::StoreOp::Discard,
                    ..ops
                },
            },
            None => wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops,
            },
        };
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("render::scene"),
            color_attachments: &[Some(color)],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let pipelines = &self.pipelines;
        pass.set_bind_group(0, &pipelines.frame_bind_group, &[]);

        self.draw_meshes(&mut pass, &pipelines.mesh_opaque, &self.opaque_draws);
        if self.line_vertex_count > 0 {
            pass.set_pipeline(&pipelines.lines);
            pass.set_vertex_buffer(0, self.line_buffer.buffer.slice(..));
            pass.draw(0..self.line_vertex_count, 0..1);
        }
        self.draw_meshes(
            &mut pass,
            &pipelines.mesh_translucent,
            &self.translucent_draws,
        );
        self.draw_meshes(&mut pass, &pipelines.mesh_overlay, &self.overlay_draws);
        Ok(())
    }

    fn draw_meshes(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        pipeline: &wgpu::RenderPipeline,
        draws: &[Draw],
    ) {
        if draws.is_empty() {
            return;
        }
        pass.set_pipeline(pipeline);
        pass.set_vertex_buffer(1, self.instance_buffer.buffer.slice(..));
        for draw in draws {
            // `prepare` inserts every mesh it schedules; the cache only drops meshes it did not.
            let Some(mesh) = self.meshes.get(&draw.mesh) else {
                continue;
            };
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, draw.instances.clone());
        }
    }
}

/// The clear value for `color`: linear for an sRGB target (the hardware encodes it), encoded
/// as given when the target stores encoded values.
fn clear_color(color: Color, target_stores_encoded: bool) -> wgpu::Color {
    let c = if target_stores_encoded {
        color
    } else {
        color_to_linear(color)
    };
    wgpu::Color {
        r: f64::from(c[0]),
        g: f64::from(c[1]),
        b: f64::from(c[2]),
        a: f64::from(c[3]),
    }
}

/// Calls `segment(a, b, linear_color)` for each line of `grid`.
fn grid_lines(grid: &Grid, segment: &mut impl FnMut(Vec3, Vec3, [f32; 4])) {
    let half = grid.half_size;
    if !(half.is_finite() && half > 0.0 && grid.spacing.is_finite() && grid.spacing > 0.0) {
        return;
    }
    // Lines at integer multiples of the spacing, thinned to at most MAX_LINES_PER_AXIS.
    let mut spacing = grid.spacing;
    let max_half_count = (Grid::MAX_LINES_PER_AXIS - 1) / 2;
    while (half / spacing).floor() > max_half_count as f32 {
        spacing *= 2.0;
    }
    let n = (half / spacing + 1e-4).floor() as i32;
    let color = color_to_linear(grid.color);
    for i in -n..=n {
        let c = i as f32 * spacing;
        segment(Vec3::new(c, -half, 0.0), Vec3::new(c, half, 0.0), color);
        segment(Vec3::new(-half, c, 0.0), Vec3::new(half, c, 0.0), color);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::srgb_to_linear;

    #[test]
    fn grid_line_counts() {
        let mut count = 0;
        let grid = Grid {
            half_size: 1.0,
            spacing: 0.1,
            color: [1.0; 4],
        };
        grid_lines(&grid, &mut |_, _, _| count += 1);
        assert_eq!(count, 2 * 21);
        let mut count = 0;
        let fine = Grid {
            spacing: 1e-6,
            ..grid
        };
        grid_lines(&fine, &mut |_, _, _| count += 1);
        assert!(count <= 2 * Grid::MAX_LINES_PER_AXIS as usize && count > 100);
        let mut count = 0;
        let broken = Grid {
            spacing: 0.0,
            ..grid
        };
        grid_lines(&broken, &mut |_, _, _| count += 1);
        assert_eq!(count, 0);
    }

    #[test]
    fn clear_colour_encoding() {
        let c = clear_color([0.5, 0.0, 1.0, 1.0], false);
        assert!((c.r - f64::from(srgb_to_linear(0.5))).abs() < 1e-6);
        assert_eq!((c.g, c.b, c.a), (0.0, 1.0, 1.0));
        assert_eq!(clear_color([0.5, 0.0, 1.0, 1.0], true).r, 0.5);
    }
}
