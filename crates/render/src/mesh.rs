//! Triangle meshes of the unit primitives, generated on the CPU.
//!
//! Every mesh is closed, wound counter-clockwise seen from outside (wgpu's default front face),
//! and carries outward unit normals per vertex. Conventions (chosen so that a URDF geometry maps
//! to a transform without arithmetic):
//!
//! | shape | extent | scale it by |
//! |---|---|---|
//! | [`Shape::Box`] | cube `[-0.5, 0.5]³` | the box's full size |
//! | [`Shape::Cylinder`] | radius 1, `z ∈ [-0.5, 0.5]` | `(radius, radius, length)` |
//! | [`Shape::Sphere`] | radius 1 | the radius |
//! | [`Shape::Capsule`] | the given radius and half length, along z | nothing (keep it rigid) |

use std::f32::consts::TAU;

use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3};

use crate::scene::Shape;

/// Segments around the z axis for the curved shapes.
pub const SEGMENTS: u32 = 32;
/// Latitude rings of a sphere, pole to pole (a capsule uses the same count for its two caps).
pub const RINGS: u32 = 16;

/// One mesh vertex as the GPU reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Vertex {
    /// Position in the shape's local frame.
    pub position: [f32; 3],
    /// Outward unit normal.
    pub normal: [f32; 3],
}

/// An indexed triangle list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// The vertices.
    pub vertices: Vec<Vertex>,
    /// Three indices per triangle, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl MeshData {
    /// The mesh of one unit primitive (see the module docs for the conventions).
    pub fn for_shape(shape: Shape) -> Self {
        match shape {
            Shape::Box => unit_box(),
            Shape::Cylinder => unit_cylinder(SEGMENTS),
            Shape::Sphere => capsule(1.0, 0.0, SEGMENTS, RINGS),
            Shape::Capsule {
                radius,
                half_length,
            } => capsule(radius.max(0.0), half_length.max(0.0), SEGMENTS, RINGS),
            // Its data comes with the scene.
            Shape::Custom(_) => Self::default(),
        }
    }

    /// A mesh of `triangles` (counter-clockwise seen from outside) with flat normals: three
    /// vertices of its own per triangle.
    pub fn from_triangles(triangles: &[[Vec3; 3]]) -> Self {
        let mut mesh = Self::default();
        for t in triangles {
            let normal = (t[1] - t[0]).cross(t[2] - t[0]);
            let base = mesh.vertices.len() as u32;
            for &p in t {
                mesh.push_vertex(p, normal);
            }
            mesh.indices.extend_from_slice(&[base, base + 1, base + 2]);
        }
        mesh
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds `(min, max)` of the vertex positions, `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let mut it = self.vertices.iter().map(|v| Vec3::from(v.position));
        let first = it.next()?;
        Some(it.fold((first, first), |(lo, hi), p| (lo.min(p), hi.max(p))))
    }

    fn push_vertex(&mut self, position: Vec3, normal: Vec3) -> u32 {
        let index = self.vertices.len() as u32;
        self.vertices.push(Vertex {
            position: position.to_array(),
            normal: normal.normalize_or_zero().to_array(),
        });
        index
    }
}

/// The unit cube `[-0.5, 0.5]³`: 24 vertices (four per face, for flat normals), 12 triangles.
fn unit_box() -> MeshData {
    let mut mesh = MeshData::default();
    for axis in 0..3 {
        for sign in [1.0_f32, -1.0] {
            let normal = Vec3::AXES[axis] * sign;
            // Two tangents with u × v = normal, so (u, v) corners run counter-clockwise.
            let u = Vec3::AXES[(axis + 1) % 3] * sign;
            let v = normal.cross(u);
            let base = mesh.vertices.len() as u32;
            for (du, dv) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                mesh.push_vertex(0.5 * (normal + du * u + dv * v), normal);
            }
            mesh.indices
                .extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    mesh
}

/// One point of a profile curve in the (r, z) half-plane, revolved around z by [`lathe`].
#[derive(Clone, Copy)]
struct ProfilePoint {
    /// Distance from the z axis (0 gives a single pole vertex).
    r: f32,
    z: f32,
    /// Normal in the (r, z) half-plane.
    normal: Vec2,
}

impl ProfilePoint {
    fn new(r: f32, z: f32, normal: Vec2) -> Self {
        Self { r, z, normal }
    }
}

/// Revolves each smooth profile `piece` (a polyline running from +z to -z) around the z axis and
/// joins consecutive points with bands of triangles. Pieces share no vertices, which gives
/// creases between them (a cylinder's rims).
fn lathe(pieces: &[&[ProfilePoint]], segments: u32) -> MeshData {
    let mut mesh = MeshData::default();
    let directions: Vec<Vec3> = (0..segments)
        .map(|i| {
            let (sin, cos) = (TAU * i as f32 / segments as f32).sin_cos();
            Vec3::new(cos, sin, 0.0)
        })
        .collect();

    for piece in pieces {
        // For each profile point: the index of its first vertex and whether it is a pole.
        let mut rings: Vec<(u32, bool)> = Vec::with_capacity(piece.len());
        for p in piece.iter() {
            let pole = p.r <= 0.0;
            let first = mesh.vertices.len() as u32;
            if pole {
                mesh.push_vertex(Vec3::new(0.0, 0.0, p.z), Vec3::new(0.0, 0.0, p.normal.y));
            } else {
                for d in &directions {
                    mesh.push_vertex(
                        *d * p.r + Vec3::Z * p.z,
                        *d * p.normal.x + Vec3::Z * p.normal.y,
                    );
                }
            }
            rings.push((first, pole));
        }
        for pair in rings.windows(2) {
            let [(upper, upper_pole), (lower, lower_pole)] = [pair[0], pair[1]];
            for i in 0..segments {
                let j = (i + 1) % segments;
                // Going down the profile, counter-clockwise from outside is
                // (upper i) → (lower i) → (lower j) → (upper j).
                match (upper_pole, lower_pole) {
                    (true, true) => {}
                    (true, false) => mesh
                        .indices
                        .extend_from_slice(&[upper, lower + i, lower + j]),
                    (false, true) => mesh
                        .indices
                        .extend_from_slice(&[upper + i, lower, upper + j]),
                    (false, false) => mesh.indices.extend_from_slice(&[
                        upper + i,
                        lower + i,
                        lower + j,
                        upper + i,
                        lower + j,
                        upper + j,
                    ]),
                }
            }
        }
    }
    mesh
}

/// Radius 1, `z ∈ [-0.5, 0.5]`, flat caps with sharp rims.
fn unit_cylinder(segments: u32) -> MeshData {
    let up = Vec2::new(0.0, 1.0);
    let out = Vec2::new(1.0, 0.0);
    let down = Vec2::new(0.0, -1.0);
    lathe(
        &[
            &[
                ProfilePoint::new(0.0, 0.5, up),
                ProfilePoint::new(1.0, 0.5, up),
            ],
            &[
                ProfilePoint::new(1.0, 0.5, out),
                ProfilePoint::new(1.0, -0.5, out),
            ],
            &[
                ProfilePoint::new(1.0, -0.5, down),
                ProfilePoint::new(0.0, -0.5, down),
            ],
        ],
        segments,
    )
}

/// A capsule along z: two hemispheres of `radius` centred at `z = ±half_length`, joined by a
/// cylinder. With `half_length == 0` it is a UV sphere (the equator is not doubled).
fn capsule(radius: f32, half_length: f32, segments: u32, rings: u32) -> MeshData {
    let rings = rings.max(2) & !1; // even, so that the equator is a ring
    let mut profile = Vec::with_capacity(rings as usize + 2);
    for k in 0..=rings {
        let polar = std::f32::consts::PI * k as f32 / rings as f32;
        let normal = Vec2::new(polar.sin(), polar.cos());
        // Exact zeros at the poles, so that they become single vertices.
        let r = if k == 0 || k == rings {
            0.0
        } else {
            radius * normal.x
        };
        let z = radius * normal.y;
        if 2 * k == rings && half_length > 0.0 {
            profile.push(ProfilePoint::new(r, half_length, normal));
            profile.push(ProfilePoint::new(r, -half_length, normal));
        } else {
            let offset = if 2 * k < rings {
                half_length
            } else {
                -half_length
            };
            profile.push(ProfilePoint::new(r, z + offset, normal));
        }
    }
    lathe(&[&profile], segments)
}

/// The 12 edges of the unit cube `[-0.5, 0.5]³`, as pairs of corners.
pub fn unit_cube_edges() -> [(Vec3, Vec3); 12] {
    let corner = |i: usize| {
        Vec3::new(
            if i & 1 == 0 { -0.5 } else { 0.5 },
            if i & 2 == 0 { -0.5 } else { 0.5 },
            if i & 4 == 0 { -0.5 } else { 0.5 },
        )
    };
    // Corners i and i ^ bit differ along one axis: each such pair with bit clear in i is an edge.
    let mut edges = [(Vec3::ZERO, Vec3::ZERO); 12];
    let mut n = 0;
    for bit in [1, 2, 4] {
        for i in (0..8).filter(|i| i & bit == 0) {
            edges[n] = (corner(i), corner(i | bit));
            n += 1;
        }
    }
    edges
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    #[test]
    fn triangles_get_flat_outward_normals() {
        let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let mesh = MeshData::from_triangles(&[t, [Vec3::ZERO, Vec3::Y, Vec3::X]]);
        assert_eq!(mesh.triangle_count(), 2);
        assert_eq!(mesh.vertices.len(), 6);
        assert_eq!(
            mesh.vertices[0].normal,
            [0.0, 0.0, 1.0],
            "counter-clockwise from +z"
        );
        assert_eq!(mesh.vertices[3].normal, [0.0, 0.0, -1.0]);
        assert_eq!(mesh.indices, [0, 1, 2, 3, 4, 5]);
        assert_eq!(mesh.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0))));
    }

    fn all_shapes() -> Vec<Shape> {
        vec![
            Shape::Box,
            Shape::Cylinder,
            Shape::Sphere,
            Shape::Capsule {
                radius: 0.05,
                half_length: 0.2,
            },
            Shape::Capsule {
                radius: 0.3,
                half_length: 0.0,
            },
        ]
    }

    /// Quantised position, so that coincident vertices of different faces weld.
    fn key(p: [f32; 3]) -> [i64; 3] {
        p.map(|c| (c * 1e5).round() as i64)
    }

    #[test]
    fn counts() {
        let b = MeshData::for_shape(Shape::Box);
        assert_eq!((b.vertices.len(), b.indices.len()), (24, 36));

        let s = SEGMENTS as usize;
        let r = RINGS as usize;
        let c = MeshData::for_shape(Shape::Cylinder);
        // Cap: centre + rim; side: two rims; cap: rim + centre.
        assert_eq!(c.vertices.len(), 2 * (1 + s) + 2 * s);
        assert_eq!(c.triangle_count(), s + 2 * s + s);

        let sphere = MeshData::for_shape(Shape::Sphere);
        assert_eq!(sphere.vertices.len(), 2 + (r - 1) * s);
        assert_eq!(sphere.triangle_count(), 2 * s + 2 * s * (r - 2));

        let capsule = MeshData::for_shape(Shape::Capsule {
            radius: 0.1,
            half_length: 0.5,
        });
        assert_eq!(capsule.vertices.len(), 2 + r * s);
        assert_eq!(capsule.triangle_count(), 2 * s + 2 * s * (r - 1));
    }

    #[test]
    fn indices_in_range_and_normals_unit() {
        for shape in all_shapes() {
            let m = MeshData::for_shape(shape);
            assert_eq!(m.indices.len() % 3, 0);
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
            for v in &m.vertices {
                let n = Vec3::from(v.normal);
                assert!((n.length() - 1.0).abs() < 1e-5, "{shape:?}: normal {n}");
            }
        }
    }

    #[test]
    fn bounds() {
        let cases = [
            (Shape::Box, Vec3::splat(0.5)),
            (Shape::Cylinder, Vec3::new(1.0, 1.0, 0.5)),
            (Shape::Sphere, Vec3::splat(1.0)),
            (
                Shape::Capsule {
                    radius: 0.1,
                    half_length: 0.4,
                },
                Vec3::new(0.1, 0.1, 0.5),
            ),
        ];
        for (shape, half) in cases {
            let (lo, hi) = MeshData::for_shape(shape).bounds().unwrap();
            assert!(lo.abs_diff_eq(-half, 1e-5), "{shape:?}: {lo}");
            assert!(hi.abs_diff_eq(half, 1e-5), "{shape:?}: {hi}");
        }
    }

    /// Closed and consistently oriented: with coincident positions welded, every directed edge
    /// appears exactly once and its reverse exactly once.
    #[test]
    fn closed_and_oriented() {
        for shape in all_shapes() {
            let m = MeshData::for_shape(shape);
            let mut directed: HashMap<([i64; 3], [i64; 3]), u32> = HashMap::new();
            for t in m.indices.chunks_exact(3) {
                let k = [0, 1, 2].map(|i| key(m.vertices[t[i] as usize].position));
                for (a, b) in [(k[0], k[1]), (k[1], k[2]), (k[2], k[0])] {
                    assert_ne!(a, b, "{shape:?}: degenerate triangle");
                    *directed.entry((a, b)).or_default() += 1;
                }
            }
            for (&(a, b), &count) in &directed {
                assert_eq!(count, 1, "{shape:?}: edge used twice in one direction");
                assert_eq!(directed.get(&(b, a)), Some(&1), "{shape:?}: open edge");
            }
        }
    }

    /// Faces are counter-clockwise seen from outside, and vertex normals agree with them.
    #[test]
    fn winding_matches_normals() {
        for shape in all_shapes() {
            let m = MeshData::for_shape(shape);
            let mut volume = 0.0;
            for t in m.indices.chunks_exact(3) {
                let v = [0, 1, 2].map(|i| m.vertices[t[i] as usize]);
                let p = v.map(|v| Vec3::from(v.position));
                let face = (p[1] - p[0]).cross(p[2] - p[0]);
                let normals = v.iter().map(|v| Vec3::from(v.normal)).sum::<Vec3>();
                assert!(
                    face.dot(normals) > 0.0,
                    "{shape:?}: face against its normals"
                );
                volume += p[0].dot(p[1].cross(p[2])) / 6.0;
            }
            assert!(volume > 0.0, "{shape:?}: inside out");
        }
        let unit_box_volume = {
            let m = MeshData::for_shape(Shape::Box);
            m.indices
                .chunks_exact(3)
                .map(|t| {
                    let p = [0, 1, 2].map(|i| Vec3::from(m.vertices[t[i] as usize].position));
                    p[0].dot(p[1].cross(p[2])) / 6.0
                })
                .sum::<f32>()
        };
        assert!((unit_box_volume - 1.0).abs() < 1e-5);
    }

    #[test]
    fn cube_edges_are_unit_and_distinct() {
        let edges = unit_cube_edges();
        for (i, (a, b)) in edges.iter().enumerate() {
            assert!(((*b - *a).length() - 1.0).abs() < 1e-6);
            for (c, d) in &edges[i + 1..] {
                assert!(!(a == c && b == d));
            }
        }
    }
}
