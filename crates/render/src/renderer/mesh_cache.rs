//! The mesh cache: one GPU mesh per shape in use, made on first use; parametrised shapes
//! ([`Shape::Capsule`]) are dropped when unused for a while.

use std::collections::HashMap;

use wgpu::util::DeviceExt as _;

use crate::mesh::MeshData;
use crate::scene::Shape;

/// A mesh unused for this many [`Renderer::prepare`](super::Renderer::prepare) calls is dropped
/// from the cache (only parametrised shapes, [`Shape::Capsule`]; the unit shapes stay).
const MESH_CACHE_FRAMES: u64 = 120;

/// Cache key of a mesh: a [`Shape`] with its parameters as bit patterns (so it is `Eq + Ord`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) enum MeshKey {
    Box,
    Cylinder,
    Sphere,
    Capsule { radius: u32, half_length: u32 },
}

impl MeshKey {
    pub(super) fn new(shape: Shape) -> Self {
        // Non-finite or negative sizes become 0; -0.0 becomes +0.0 (one key per value).
        let clean = |x: f32| if x.is_finite() && x > 0.0 { x } else { 0.0 };
        match shape {
            Shape::Box => Self::Box,
            Shape::Cylinder => Self::Cylinder,
            Shape::Sphere => Self::Sphere,
            Shape::Capsule {
                radius,
                half_length,
            } => Self::Capsule {
                radius: clean(radius).to_bits(),
                half_length: clean(half_length).to_bits(),
            },
        }
    }

    fn shape(self) -> Shape {
        match self {
            Self::Box => Shape::Box,
            Self::Cylinder => Shape::Cylinder,
            Self::Sphere => Shape::Sphere,
            Self::Capsule {
                radius,
                half_length,
            } => Shape::Capsule {
                radius: f32::from_bits(radius),
                half_length: f32::from_bits(half_length),
            },
        }
    }
}

/// A mesh on the GPU.
#[derive(Debug)]
pub(super) struct GpuMesh {
    pub(super) vertices: wgpu::Buffer,
    pub(super) indices: wgpu::Buffer,
    pub(super) index_count: u32,
    /// The frame (count of [`Renderer::prepare`](super::Renderer::prepare) calls) that last
    /// drew it.
    last_used: u64,
}

impl GpuMesh {
    fn new(device: &wgpu::Device, key: MeshKey, frame: u64) -> Self {
        let data = MeshData::for_shape(key.shape());
        let label = format!("render::mesh {key:?}");
        Self {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&label),
                contents: bytemuck::cast_slice(&data.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&label),
                contents: bytemuck::cast_slice(&data.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: data.indices.len() as u32,
            last_used: frame,
        }
    }
}

/// The meshes on the GPU, by key.
#[derive(Debug, Default)]
pub(super) struct MeshCache {
    meshes: HashMap<MeshKey, GpuMesh>,
}

impl MeshCache {
    /// Marks `key`'s mesh used in `frame`, uploading it first if it is not cached.
    pub(super) fn use_mesh(&mut self, device: &wgpu::Device, key: MeshKey, frame: u64) {
        self.meshes
            .entry(key)
            .or_insert_with(|| GpuMesh::new(device, key, frame))
            .last_used = frame;
    }

    /// Drops the parametrised meshes not used for [`MESH_CACHE_FRAMES`] frames before `frame`.
    pub(super) fn evict(&mut self, frame: u64) {
        self.meshes.retain(|key, mesh| {
            !matches!(key, MeshKey::Capsule { .. }) || mesh.last_used + MESH_CACHE_FRAMES > frame
        });
    }

    /// The mesh of `key`, if cached.
    pub(super) fn get(&self, key: &MeshKey) -> Option<&GpuMesh> {
        self.meshes.get(key)
    }

    /// Number of meshes cached.
    pub(super) fn len(&self) -> usize {
        self.meshes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_keys() {
        let capsule = |radius, half_length| {
            MeshKey::new(Shape::Capsule {
                radius,
                half_length,
            })
        };
        assert_eq!(capsule(0.1, 0.2), capsule(0.1, 0.2));
        assert_ne!(capsule(0.1, 0.2), capsule(0.1, 0.25));
        assert_eq!(capsule(-0.0, f32::NAN), capsule(0.0, 0.0));
        assert_eq!(
            capsule(0.1, 0.2).shape(),
            Shape::Capsule {
                radius: 0.1,
                half_length: 0.2
            }
        );
        assert_eq!(MeshKey::new(Shape::Box).shape(), Shape::Box);
    }
}
