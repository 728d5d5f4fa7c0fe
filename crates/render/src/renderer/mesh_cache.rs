//! The mesh cache: one GPU mesh per shape in use, made on first use; parametrised shapes
//! ([`Shape::Capsule`]) and the scene's own meshes ([`Shape::Custom`]) are dropped when unused
//! for a while.

use std::collections::HashMap;
use std::sync::Arc;

use wgpu::util::DeviceExt as _;

use crate::mesh::MeshData;
use crate::scene::{MeshId, Shape};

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
    Custom(MeshId),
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
            Shape::Custom(id) => Self::Custom(id),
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
            Self::Custom(id) => Shape::Custom(id),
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
    /// A custom mesh's data (the same `Arc` keeps it; other data under its id replaces it).
    source: Option<Arc<MeshData>>,
}

impl GpuMesh {
    fn new(
        device: &wgpu::Device,
        key: MeshKey,
        frame: u64,
        custom: Option<&Arc<MeshData>>,
    ) -> Self {
        let generated;
        let data = match custom {
            Some(data) => data.as_ref(),
            None => {
                generated = MeshData::for_shape(key.shape());
                &generated
            }
        };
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
            source: custom.cloned(),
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
    /// A [`MeshKey::Custom`] mesh is uploaded from `custom` (the scene's data), again when its
    /// data changed; without data under its id it is not drawn.
    pub(super) fn use_mesh(
        &mut self,
        device: &wgpu::Device,
        key: MeshKey,
        frame: u64,
        custom: &[(MeshId, Arc<MeshData>)],
    ) {
        if let MeshKey::Custom(id) = key {
            let Some((_, data)) = custom.iter().find(|(i, _)| *i == id) else {
                self.meshes.remove(&key);
                return;
            };
            let fresh = self
                .meshes
                .get(&key)
                .and_then(|m| m.source.as_ref())
                .is_some_and(|s| Arc::ptr_eq(s, data));
            if !fresh {
                self.meshes
                    .insert(key, GpuMesh::new(device, key, frame, Some(data)));
            }
        }
        self.meshes
            .entry(key)
            .or_insert_with(|| GpuMesh::new(device, key, frame, None))
            .last_used = frame;
    }

    /// Drops the parametrised meshes not used for [`MESH_CACHE_FRAMES`] frames before `frame`.
    pub(super) fn evict(&mut self, frame: u64) {
        self.meshes.retain(|key, mesh| {
            !matches!(key, MeshKey::Capsule { .. } | MeshKey::Custom(_))
                || mesh.last_used + MESH_CACHE_FRAMES > frame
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
        let custom = Shape::Custom(MeshId(7));
        assert_eq!(MeshKey::new(custom).shape(), custom);
        assert_ne!(MeshKey::new(custom), MeshKey::new(Shape::Custom(MeshId(8))));
        assert_eq!(
            MeshData::for_shape(custom).triangle_count(),
            0,
            "its data comes with the scene"
        );
    }
}
