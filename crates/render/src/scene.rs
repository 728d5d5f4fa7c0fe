//! Plain data describing one frame. Build a [`Scene`] each frame (or keep one and edit it) and
//! hand it to [`Renderer::prepare`](crate::Renderer::prepare).
//!
//! # Colours
//! Every colour is `[r, g, b, a]` with `r, g, b` **sRGB-encoded** in `0..=1` (what a colour picker
//! or a CSS hex code gives: `#ffcc00` is `[1.0, 0.8, 0.0, 1.0]`) and `a` linear coverage, not
//! premultiplied. The renderer converts to linear light before shading and blending, so an
//! unlit line of colour `c` comes out of an 8-bit sRGB target as `round(255 · c)`.
//!
//! # World frame
//! Right-handed, z up, metres (nothing in the renderer depends on the unit).

use std::sync::Arc;

use glam::{Mat4, Vec3};

use crate::camera::CameraMatrices;
use crate::mesh::MeshData;

/// `[r, g, b, a]`, sRGB-encoded colour with linear, non-premultiplied alpha (see the module docs).
pub type Color = [f32; 4];

/// The id of a triangle mesh the scene brings ([`Scene::custom_meshes`]), for
/// [`Shape::Custom`]: the renderer uploads it once and keeps it while the same data (the same
/// `Arc`) comes with that id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MeshId(pub u32);

/// A unit primitive, drawn as a lit, shaded triangle mesh. Scale it with the instance transform.
///
/// | shape | extent | scale it by |
/// |---|---|---|
/// | `Box` | cube `[-0.5, 0.5]³` | the box's full size |
/// | `Cylinder` | radius 1, `z ∈ [-0.5, 0.5]` | `(radius, radius, length)` |
/// | `Sphere` | radius 1 | the radius |
/// | `Capsule` | as given, along z | nothing: a capsule is meshed at its size, keep it rigid |
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// The unit cube `[-0.5, 0.5]³`.
    Box,
    /// Radius 1, axis along local z, `z ∈ [-0.5, 0.5]`, flat caps.
    Cylinder,
    /// Radius 1, centred at the origin.
    Sphere,
    /// Two hemispheres of `radius` centred at `z = ±half_length`, joined by a cylinder.
    ///
    /// Its mesh is generated for these exact parameters (a non-uniform scale would flatten the
    /// caps) and cached by the renderer; a capsule unused for a while is evicted again.
    Capsule {
        /// Radius of the caps and the cylinder.
        radius: f32,
        /// Half the length of the cylindrical part (0 gives a sphere).
        half_length: f32,
    },
    /// A triangle mesh of the scene's own, in its own coordinates: [`Scene::custom_meshes`]
    /// holds its data (an instance whose id is not there is not drawn).
    Custom(MeshId),
}

/// One shaded mesh in the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshInstance {
    /// Which unit primitive.
    pub shape: Shape,
    /// Local → world. Any affine matrix with a positive determinant; a mirroring transform
    /// (negative determinant) turns the mesh inside out and back-face culling hides its front.
    pub transform: Mat4,
    /// sRGB colour; alpha below 1 makes it translucent (drawn after all opaque geometry, sorted
    /// back to front by the distance of its origin from the eye); alpha 0 is not drawn.
    pub color: Color,
}

impl MeshInstance {
    /// Whether the renderer draws this instance in the translucent pass.
    pub fn is_translucent(&self) -> bool {
        self.color[3] < 1.0
    }
}

/// The 12 edges of the unit cube `[-0.5, 0.5]³` under `transform`: a search region, a target
/// box, a collider's oriented bounding box (`translation · rotation · scale(full size)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WireBox {
    /// Local → world.
    pub transform: Mat4,
    /// sRGB colour (alpha blends).
    pub color: Color,
}

/// A world-space line segment, one pixel wide (hardware lines; WebGPU has no wide lines).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// One end.
    pub a: Vec3,
    /// The other end.
    pub b: Vec3,
    /// sRGB colour (alpha blends).
    pub color: Color,
}

/// A square grid of lines on the `z = 0` plane, centred at the origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The grid spans `[-half_size, half_size]` in x and y.
    pub half_size: f32,
    /// Distance between neighbouring lines (lines sit at integer multiples of it).
    pub spacing: f32,
    /// sRGB colour (alpha blends).
    pub color: Color,
}

impl Grid {
    /// At most this many lines per direction are drawn; a finer grid is thinned to fit.
    pub const MAX_LINES_PER_AXIS: u32 = 1001;
}

impl Default for Grid {
    /// 2 m × 2 m at 0.1 m, mid grey.
    fn default() -> Self {
        Self {
            half_size: 1.0,
            spacing: 0.1,
            color: [0.45, 0.45, 0.45, 1.0],
        }
    }
}

/// Everything drawn in one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Where the scene is seen from.
    pub camera: CameraMatrices,
    /// sRGB background colour (alpha is written as is).
    pub clear_color: Color,
    /// Direction from the scene **towards** the light (a directional light; normalised by the
    /// renderer, a zero vector falls back to [`Scene::DEFAULT_LIGHT_DIRECTION`]).
    pub light_direction: Vec3,
    /// Shaded meshes.
    pub meshes: Vec<MeshInstance>,
    /// Wireframe boxes.
    pub wire_boxes: Vec<WireBox>,
    /// Free line segments (axes, handles, paths).
    pub lines: Vec<Line>,
    /// An optional ground grid on `z = 0`.
    pub grid: Option<Grid>,
    /// The data of the [`Shape::Custom`] meshes, by id (a URDF's link meshes).
    pub custom_meshes: Vec<(MeshId, Arc<MeshData>)>,
    /// Shaded meshes drawn **on top** of everything else: never hidden by the rest of the
    /// scene, still hiding each other by depth (handles and gizmos that must stay grabbable
    /// inside other geometry). Alpha blends over what is beneath; no sorting among them.
    pub overlays: Vec<MeshInstance>,
}

impl Scene {
    /// From above, in front and to the right, as a studio key light would be.
    pub const DEFAULT_LIGHT_DIRECTION: Vec3 = Vec3::new(0.4, 0.3, 0.87);
    /// A light grey-blue background.
    pub const DEFAULT_CLEAR_COLOR: Color = [0.93, 0.94, 0.96, 1.0];

    /// An empty scene seen through `camera`, with the default light and background.
    pub fn new(camera: CameraMatrices) -> Self {
        Self {
            camera,
            clear_color: Self::DEFAULT_CLEAR_COLOR,
            light_direction: Self::DEFAULT_LIGHT_DIRECTION,
            meshes: Vec::new(),
            wire_boxes: Vec::new(),
            lines: Vec::new(),
            grid: None,
            custom_meshes: Vec::new(),
            overlays: Vec::new(),
        }
    }

    /// Removes every object (meshes, boxes, lines, grid, overlays) and keeps the camera, light,
    /// background and the vectors' capacity.
    pub fn clear_objects(&mut self) {
        self.meshes.clear();
        self.wire_boxes.clear();
        self.lines.clear();
        self.grid = None;
        self.overlays.clear();
    }
}

/// sRGB-encoded component → linear light (the exact piecewise sRGB curve).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light → sRGB-encoded component (the exact piecewise sRGB curve).
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// An sRGB [`Color`] with its colour channels converted to linear light (alpha unchanged).
pub fn color_to_linear(c: Color) -> [f32; 4] {
    [
        srgb_to_linear(c[0]),
        srgb_to_linear(c[1]),
        srgb_to_linear(c[2]),
        c[3],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip() {
        for i in 0..=255 {
            let c = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
        assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-5);
    }

    #[test]
    fn translucency() {
        let mut m = MeshInstance {
            shape: Shape::Box,
            transform: Mat4::IDENTITY,
            color: [1.0, 0.0, 0.0, 1.0],
        };
        assert!(!m.is_translucent());
        m.color[3] = 0.5;
        assert!(m.is_translucent());
    }
}
