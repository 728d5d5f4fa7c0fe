//! The GPU side of the renderer's data (uniform, instance and vertex layouts, mirroring the
//! WGSL) and the pipelines that read them.

use std::mem::size_of;

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4};

use super::DEPTH_FORMAT;
use crate::mesh;
use crate::scene::{Color, color_to_linear};
use crate::shaders;

/// Per-frame uniform block; mirrors `Frame` in `common.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(super) struct FrameUniform {
    pub(super) view_proj: [[f32; 4]; 4],
    pub(super) eye: [f32; 4],
    pub(super) light_dir: [f32; 4],
    pub(super) lighting: [f32; 4],
    pub(super) output: [f32; 4],
}

/// One mesh instance as the vertex shader reads it (locations 2–9 of `mesh.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(super) struct InstanceRaw {
    model: [[f32; 4]; 4],
    normal: [[f32; 4]; 3],
    color: [f32; 4],
}

impl InstanceRaw {
    pub(super) fn new(transform: &Mat4, color: Color) -> Self {
        let linear = Mat3::from_mat4(*transform);
        // Normals transform with the inverse transpose; a singular matrix (a zero scale) has
        // no meaningful normals, keep the linear part so that the shader normalises something.
        let normal = if linear.determinant().abs() > f32::MIN_POSITIVE {
            linear.inverse().transpose()
        } else {
            linear
        };
        Self {
            model: transform.to_cols_array_2d(),
            normal: [
                normal.x_axis.extend(0.0).to_array(),
                normal.y_axis.extend(0.0).to_array(),
                normal.z_axis.extend(0.0).to_array(),
            ],
            color: color_to_linear(color),
        }
    }
}

/// One line vertex (`lines.wgsl`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(super) struct LineVertex {
    pub(super) position: [f32; 3],
    pub(super) color: [f32; 4],
}

/// The render pipelines and the per-frame uniform they share.
#[derive(Debug)]
pub(super) struct Pipelines {
    /// Opaque meshes: depth tested and written, no blending.
    pub(super) mesh_opaque: wgpu::RenderPipeline,
    /// Translucent meshes: blended, tested against the opaque depth, not written.
    pub(super) mesh_translucent: wgpu::RenderPipeline,
    /// Overlay meshes: on top of the scene (depth squeezed toward the eye), blended.
    pub(super) mesh_overlay: wgpu::RenderPipeline,
    /// Line lists: grid, wire boxes, segments.
    pub(super) lines: wgpu::RenderPipeline,
    /// The [`FrameUniform`] buffer.
    pub(super) frame_buffer: wgpu::Buffer,
    /// Binds `frame_buffer` at group 0.
    pub(super) frame_bind_group: wgpu::BindGroup,
}

impl Pipelines {
    /// Builds every pipeline for `target_format` at `sample_count` samples (both checked by
    /// the caller).
    pub(super) fn new(
        device: &wgpu::Device,
        target_format: wgpu::TextureFormat,
        sample_count: u32,
    ) -> Self {
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("render::frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(size_of::<FrameUniform>() as u64),
                },
                count: None,
            }],
        });
        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("render::frame"),
            size: size_of::<FrameUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("render::frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("render"),
            bind_group_layouts: &[Some(&frame_layout)],
            immediate_size: 0,
        });

        let mesh_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render::mesh.wgsl"),
            source: wgpu::ShaderSource::Wgsl(shaders::MESH.into()),
        });
        let lines_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("render::lines.wgsl"),
            source: wgpu::ShaderSource::Wgsl(shaders::LINES.into()),
        });

        let multisample = wgpu::MultisampleState {
            count: sample_count,
            mask: !0,
            alpha_to_coverage_enabled: false,
        };
        let mesh_vertex_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x4,
            6 => Float32x4, 7 => Float32x4, 8 => Float32x4,
            9 => Float32x4,
        ];
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: size_of::<mesh::Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &mesh_vertex_attributes,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: size_of::<InstanceRaw>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &instance_attributes,
            }),
        ];
        // `translucent`: blend, test against the opaque depth, write none; `overlay`: the
        // depth-squeezing vertex stage (see `vs_overlay`), blend, write depth.
        let mesh_pipeline = |label: &str, translucent: bool, overlay: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &mesh_module,
                    entry_point: Some(if overlay { "vs_overlay" } else { "vs_main" }),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &mesh_buffers,
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: Some(wgpu::Face::Back),
                    ..wgpu::PrimitiveState::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    // Translucent surfaces test against the opaque depth but do not occlude
                    // each other (they are sorted back to front instead).
                    depth_write_enabled: Some(!translucent),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                multisample,
                fragment: Some(wgpu::FragmentState {
                    module: &mesh_module,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: target_format,
                        blend: Some(if translucent || overlay {
                            wgpu::BlendState::ALPHA_BLENDING
                        } else {
                            wgpu::BlendState::REPLACE
                        }),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let mesh_opaque = mesh_pipeline("render::mesh opaque", false, false);
        let mesh_translucent = mesh_pipeline("render::mesh translucent", true, false);
        let mesh_overlay = mesh_pipeline("render::mesh overlay", false, true);

        let line_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let lines = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("render::lines"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &lines_module,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: size_of::<LineVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &line_attributes,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..wgpu::PrimitiveState::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: &lines_module,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: target_format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });

        Self {
            mesh_opaque,
            mesh_translucent,
            mesh_overlay,
            lines,
            frame_buffer,
            frame_bind_group,
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    #[test]
    fn gpu_layouts_match_the_shaders() {
        assert_eq!(size_of::<FrameUniform>(), 64 + 4 * 16);
        assert_eq!(size_of::<InstanceRaw>(), (16 + 12 + 4) * 4);
        assert_eq!(size_of::<LineVertex>(), 7 * 4);
        assert_eq!(size_of::<mesh::Vertex>(), 6 * 4);
    }

    #[test]
    fn normal_matrix_handles_scale() {
        let t = Mat4::from_scale(Vec3::new(2.0, 1.0, 0.5));
        let raw = InstanceRaw::new(&t, [1.0; 4]);
        // A normal (1, 1, 0) / √2 on the unscaled shape: the inverse transpose keeps it
        // perpendicular to the scaled surface.
        let n = Mat3::from_cols_array_2d(&raw.normal.map(|c| [c[0], c[1], c[2]]));
        let tangent = Mat3::from_mat4(t) * Vec3::new(1.0, -1.0, 0.0);
        assert!((n * Vec3::new(1.0, 1.0, 0.0)).dot(tangent).abs() < 1e-6);
    }
}
