//! Cameras: the matrices a frame is drawn with ([`CameraMatrices`]) and an orbit camera driven
//! by pointer input the way three.js's `OrbitControls` is ([`OrbitCamera`]).
//!
//! # Pixels
//! Pixel coordinates are continuous, with the origin at the **top-left** corner of the viewport
//! and y pointing down (as DOM mouse events and window systems report them); the centre of the
//! top-left pixel is `(0.5, 0.5)`, the centre of a `w × h` viewport is `(w / 2, h / 2)`.
//!
//! # Depth
//! Projections map depth to `[0, 1]` (wgpu's clip space, which glam calls `directx`: z in
//! `[0, 1]`, y up), right-handed view space looking down `-z`.

use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};

use glam::camera::rh::{proj::directx::perspective, view::look_at_mat4};
use glam::{Mat4, Vec2, Vec3, Vec3Swizzles as _, Vec4Swizzles as _};

use crate::picking::Ray;

/// The matrices a frame is drawn with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraMatrices {
    /// World → view (right-handed, looking down `-z`).
    pub view: Mat4,
    /// View → clip, depth in `[0, 1]`.
    pub proj: Mat4,
    /// The eye position in world coordinates.
    pub eye: Vec3,
}

impl CameraMatrices {
    /// A perspective camera at `eye` looking at `target`, with `up` as the world's up direction.
    /// `fov_y` in radians, `aspect` = width / height.
    pub fn look_at(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y: f32,
        aspect: f32,
        near: f32,
        far: f32,
    ) -> Self {
        Self {
            view: look_at_mat4(eye, target, up),
            proj: perspective(fov_y, aspect, near, far),
            eye,
        }
    }

    /// World → clip.
    pub fn view_proj(&self) -> Mat4 {
        self.proj * self.view
    }

    /// The unit direction the camera looks along, in world coordinates.
    pub fn forward(&self) -> Vec3 {
        // The third row of the view rotation is the view-space z axis (pointing backwards).
        -self.view.inverse().z_axis.xyz().normalize_or_zero()
    }

    /// Continuous pixel `(x, y)` of a `width × height` viewport → normalised device coordinates.
    pub fn pixel_to_ndc(x: f32, y: f32, width: f32, height: f32) -> Vec2 {
        Vec2::new(2.0 * x / width - 1.0, 1.0 - 2.0 * y / height)
    }

    /// Normalised device coordinates → continuous pixel of a `width × height` viewport.
    pub fn ndc_to_pixel(ndc: Vec2, width: f32, height: f32) -> Vec2 {
        Vec2::new((ndc.x + 1.0) * 0.5 * width, (1.0 - ndc.y) * 0.5 * height)
    }

    /// The picking ray through continuous pixel `(x, y)` of a `width × height` viewport: it
    /// starts at the eye (for a perspective camera) and its direction is unit length.
    ///
    /// The viewport's aspect ratio must be the one `proj` was built with.
    pub fn ray(&self, x: f32, y: f32, width: f32, height: f32) -> Ray {
        let ndc = Self::pixel_to_ndc(x, y, width, height);
        let inverse = self.view_proj().inverse();
        let near = inverse.project_point3(ndc.extend(0.0));
        let far = inverse.project_point3(ndc.extend(1.0));
        let is_perspective = self.proj.w_axis.w == 0.0;
        let origin = if is_perspective { self.eye } else { near };
        Ray::new(origin, far - near)
    }

    /// The continuous pixel where `world` appears in a `width × height` viewport, and its depth
    /// in `[0, 1]`; `None` if the point is behind the eye (or exactly on the eye plane).
    /// Points outside the frustum's sides or beyond `far` still get coordinates.
    pub fn project(&self, world: Vec3, width: f32, height: f32) -> Option<(Vec2, f32)> {
        let clip = self.view_proj() * world.extend(1.0);
        if clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.xyz() / clip.w;
        Some((Self::ndc_to_pixel(ndc.xy(), width, height), ndc.z))
    }

    /// Inverse of [`project`](Self::project): the world point at continuous pixel `(x, y)` and
    /// depth `depth ∈ [0, 1]`.
    pub fn unproject(&self, pixel: Vec2, depth: f32, width: f32, height: f32) -> Vec3 {
        let ndc = Self::pixel_to_ndc(pixel.x, pixel.y, width, height);
        self.view_proj().inverse().project_point3(ndc.extend(depth))
    }
}

impl Default for CameraMatrices {
    /// [`OrbitCamera::default`]'s matrices at aspect 1.
    fn default() -> Self {
        OrbitCamera::default().matrices(1.0)
    }
}

/// An orbit camera around a target point, in a z-up world.
///
/// The eye sits at `target + distance · (cos pitch · cos yaw, cos pitch · sin yaw, sin pitch)`:
/// yaw is the azimuth around +z measured from +x, pitch the elevation above the xy plane.
///
/// Input follows three.js `OrbitControls` (with `screenSpacePanning`): left drag →
/// [`rotate`](Self::rotate), right drag → [`pan`](Self::pan), wheel → [`zoom`](Self::zoom).
/// The fields are public; the input methods keep pitch and distance inside their limits, call
/// [`clamp`](Self::clamp) after editing fields by hand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point the camera orbits and looks at.
    pub target: Vec3,
    /// Distance from the target to the eye.
    pub distance: f32,
    /// Azimuth around +z, from +x, radians.
    pub yaw: f32,
    /// Elevation above the xy plane, radians.
    pub pitch: f32,
    /// Vertical field of view, radians.
    pub fov_y: f32,
    /// Near clipping distance (> 0).
    pub near: f32,
    /// Far clipping distance.
    pub far: f32,
    /// Smallest distance [`zoom`](Self::zoom) allows.
    pub min_distance: f32,
    /// Largest distance [`zoom`](Self::zoom) allows.
    pub max_distance: f32,
    /// Pitch limit, radians: pitch stays in `[-max_pitch, max_pitch]`, away from the poles where
    /// the view direction would be parallel to up.
    pub max_pitch: f32,
    /// Multiplies rotation (three.js `rotateSpeed`): a drag over the viewport's full height turns
    /// by `2π · rotate_speed`.
    pub rotate_speed: f32,
    /// Multiplies zoom (three.js `zoomSpeed`).
    pub zoom_speed: f32,
}

impl Default for OrbitCamera {
    /// Looking at a point 0.3 m above the origin from 2 m away, from the front right, slightly
    /// above; 45° field of view.
    fn default() -> Self {
        Self {
            target: Vec3::new(0.0, 0.0, 0.3),
            distance: 2.0,
            yaw: FRAC_PI_4,
            pitch: 0.4,
            fov_y: FRAC_PI_4,
            near: 0.01,
            far: 100.0,
            min_distance: 0.05,
            max_distance: 50.0,
            max_pitch: FRAC_PI_2 - 0.01,
            rotate_speed: 1.0,
            zoom_speed: 1.0,
        }
    }
}

impl OrbitCamera {
    /// The world's up direction.
    pub const UP: Vec3 = Vec3::Z;

    /// Unit vector from the target towards the eye.
    pub fn offset_direction(&self) -> Vec3 {
        let (sin_yaw, cos_yaw) = self.yaw.sin_cos();
        let (sin_pitch, cos_pitch) = self.pitch.sin_cos();
        Vec3::new(cos_pitch * cos_yaw, cos_pitch * sin_yaw, sin_pitch)
    }

    /// The eye position.
    pub fn eye(&self) -> Vec3 {
        self.target + self.distance * self.offset_direction()
    }

    /// Unit view direction (from the eye to the target).
    pub fn forward(&self) -> Vec3 {
        -self.offset_direction()
    }

    /// Unit vector pointing right on screen.
    pub fn right(&self) -> Vec3 {
        let (sin_yaw, cos_yaw) = self.yaw.sin_cos();
        Vec3::new(-sin_yaw, cos_yaw, 0.0)
    }

    /// Unit vector pointing up on screen (perpendicular to forward and right).
    pub fn screen_up(&self) -> Vec3 {
        self.right().cross(self.forward())
    }

    /// View and projection for a viewport of the given aspect ratio (width / height).
    pub fn matrices(&self, aspect: f32) -> CameraMatrices {
        let eye = self.eye();
        CameraMatrices {
            view: look_at_mat4(eye, self.target, Self::UP),
            proj: perspective(self.fov_y, aspect.max(1e-6), self.near, self.far),
            eye,
        }
    }

    /// Orbits after a drag of `(dx, dy)` pixels in a viewport `viewport_height` pixels tall
    /// (three.js: left button). Dragging right turns the scene right (the eye moves left),
    /// dragging down tilts the scene towards the viewer (the eye rises). Pitch is clamped.
    pub fn rotate(&mut self, dx: f32, dy: f32, viewport_height: f32) {
        let per_px = std::f32::consts::TAU * self.rotate_speed / viewport_height.max(1.0);
        self.yaw = wrap_angle(self.yaw - dx * per_px);
        self.pitch += dy * per_px;
        self.clamp();
    }

    /// Moves the target (and the eye with it) in the view plane after a drag of `(dx, dy)`
    /// pixels in a viewport of `viewport = (width, height)` pixels (three.js: right button, with
    /// screen-space panning): the point at the target's depth under the cursor stays under it.
    pub fn pan(&mut self, dx: f32, dy: f32, viewport: (f32, f32)) {
        let height = viewport.1.max(1.0);
        let world_per_px = 2.0 * self.distance * (0.5 * self.fov_y).tan() / height;
        self.target += (-self.right() * dx + self.screen_up() * dy) * world_per_px;
    }

    /// Zooms after a wheel event (`WheelEvent.deltaY`, pixels; positive = scroll down = zoom
    /// out, as three.js does): the distance is multiplied by `0.95^(-zoom_speed · delta / 100)`
    /// and clamped to `[min_distance, max_distance]`.
    pub fn zoom(&mut self, wheel_delta: f32) {
        self.distance *= 0.95_f32.powf(-self.zoom_speed * wheel_delta * 0.01);
        self.clamp();
    }

    /// Puts pitch and distance back inside their limits (and wraps yaw to `(-π, π]`).
    pub fn clamp(&mut self) {
        let max_pitch = self.max_pitch.clamp(0.0, FRAC_PI_2 - 1e-4);
        self.pitch = self.pitch.clamp(-max_pitch, max_pitch);
        let lo = self.min_distance.max(1e-6);
        self.distance = self.distance.clamp(lo, self.max_distance.max(lo));
        self.yaw = wrap_angle(self.yaw);
    }

    /// The picking ray through continuous pixel `(x, y)` of a `width × height` viewport.
    pub fn ray(&self, x: f32, y: f32, width: f32, height: f32) -> Ray {
        self.matrices(width / height.max(1.0))
            .ray(x, y, width, height)
    }

    /// Where `world` appears in a `width × height` viewport (continuous pixel), `None` behind
    /// the eye.
    pub fn project(&self, world: Vec3, width: f32, height: f32) -> Option<Vec2> {
        self.matrices(width / height.max(1.0))
            .project(world, width, height)
            .map(|(pixel, _)| pixel)
    }
}

/// Wraps an angle to `(-π, π]`.
fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let wrapped = (a + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const W: f32 = 640.0;
    const H: f32 = 480.0;

    fn cameras() -> Vec<OrbitCamera> {
        let mut out = Vec::new();
        for (yaw, pitch, distance) in [(0.0, 0.0, 2.0), (1.0, 0.7, 0.5), (-2.5, -0.3, 7.0)] {
            out.push(OrbitCamera {
                yaw,
                pitch,
                distance,
                target: Vec3::new(0.1, -0.2, 0.4),
                ..OrbitCamera::default()
            });
        }
        out
    }

    #[test]
    fn eye_is_at_distance_and_looks_at_target() {
        for cam in cameras() {
            let m = cam.matrices(W / H);
            assert!(((m.eye - cam.target).length() - cam.distance).abs() < 1e-5);
            assert!(m.forward().abs_diff_eq(cam.forward(), 1e-5));
            // The target is in front of the camera, on the view axis.
            let view_target = m.view.transform_point3(cam.target);
            assert!(view_target.x.abs() < 1e-5 && view_target.y.abs() < 1e-5);
            assert!((view_target.z + cam.distance).abs() < 1e-4);
            // Right and up are orthonormal and right-handed with forward.
            assert!(
                cam.right()
                    .cross(cam.screen_up())
                    .abs_diff_eq(-cam.forward(), 1e-5)
            );
            assert!(cam.screen_up().z > 0.0);
        }
    }

    #[test]
    fn centre_ray_points_at_target() {
        for cam in cameras() {
            let ray = cam.ray(W / 2.0, H / 2.0, W, H);
            assert!(ray.origin.abs_diff_eq(cam.eye(), 1e-5));
            assert!((ray.dir.length() - 1.0).abs() < 1e-5);
            assert!(ray.dir.abs_diff_eq(cam.forward(), 1e-4), "{}", ray.dir);
            let target_pixel = cam.project(cam.target, W, H).unwrap();
            assert!(target_pixel.abs_diff_eq(Vec2::new(W / 2.0, H / 2.0), 1e-2));
        }
    }

    #[test]
    fn project_unproject_round_trip() {
        for cam in cameras() {
            let m = cam.matrices(W / H);
            for (px, py, depth) in [(0.5, 0.5, 0.3), (600.0, 20.0, 0.9), (320.0, 479.0, 0.99)] {
                let world = m.unproject(Vec2::new(px, py), depth, W, H);
                let (pixel, d) = m.project(world, W, H).unwrap();
                // f32 through an inverse with near = 0.01, far = 100: a few hundredths of a pixel.
                assert!(pixel.abs_diff_eq(Vec2::new(px, py), 0.05), "{pixel}");
                assert!((d - depth).abs() < 1e-4);
                // And the ray through that pixel passes through the point.
                let ray = m.ray(px, py, W, H);
                let t = (world - ray.origin).dot(ray.dir);
                assert!((ray.at(t) - world).length() < 1e-3 * t.max(1.0));
            }
            // Behind the eye: no pixel.
            assert!(m.project(m.eye - 3.0 * m.forward(), W, H).is_none());
        }
    }

    #[test]
    fn pixel_axes() {
        let cam = OrbitCamera::default();
        let c = cam.project(cam.target, W, H).unwrap();
        let right = cam.project(cam.target + 0.1 * cam.right(), W, H).unwrap();
        let up = cam
            .project(cam.target + 0.1 * cam.screen_up(), W, H)
            .unwrap();
        assert!(right.x > c.x && (right.y - c.y).abs() < 1e-2);
        assert!(up.y < c.y && (up.x - c.x).abs() < 1e-2);
    }

    #[test]
    fn rotate_keeps_target_and_distance_and_clamps_pitch() {
        let mut cam = OrbitCamera::default();
        let before = cam;
        cam.rotate(37.0, -12.0, H);
        assert_eq!(cam.target, before.target);
        assert!((cam.distance - before.distance).abs() < 1e-6);
        // Dragging right moves the eye to its left (yaw decreases), like OrbitControls.
        assert!(cam.yaw < before.yaw);
        assert!(cam.pitch < before.pitch);
        // A drag over the full height turns a full circle.
        let mut full = before;
        full.rotate(H, 0.0, H);
        assert!((wrap_angle(full.yaw - before.yaw)).abs() < 1e-4);
        // Pitch never reaches the poles.
        cam.rotate(0.0, 1e5, H);
        assert!(cam.pitch <= cam.max_pitch && cam.pitch < FRAC_PI_2);
        let ray = cam.ray(W / 2.0, H / 2.0, W, H);
        assert!(ray.dir.is_finite());
        cam.rotate(0.0, -1e5, H);
        assert!(cam.pitch >= -cam.max_pitch);
        assert!(cam.matrices(1.0).view.is_finite());
    }

    #[test]
    fn pan_moves_target_and_eye_together_and_follows_the_cursor() {
        let mut cam = OrbitCamera::default();
        let before = cam;
        let target_pixel = cam.project(cam.target, W, H).unwrap();
        cam.pan(40.0, -25.0, (W, H));
        assert!((cam.distance - before.distance).abs() < 1e-6);
        assert_eq!((cam.yaw, cam.pitch), (before.yaw, before.pitch));
        assert!(((cam.eye() - cam.target) - (before.eye() - before.target)).length() < 1e-5);
        // The old target now appears where the cursor went.
        let moved = cam.project(before.target, W, H).unwrap();
        assert!(
            moved.abs_diff_eq(target_pixel + Vec2::new(40.0, -25.0), 0.05),
            "{moved}"
        );
    }

    #[test]
    fn zoom_scales_distance_and_clamps() {
        let mut cam = OrbitCamera::default();
        let d = cam.distance;
        cam.zoom(100.0);
        assert!(
            (cam.distance - d / 0.95).abs() < 1e-5,
            "scroll down zooms out"
        );
        cam.zoom(-100.0);
        assert!((cam.distance - d).abs() < 1e-5);
        cam.zoom(1e6);
        assert_eq!(cam.distance, cam.max_distance);
        cam.zoom(-1e6);
        assert_eq!(cam.distance, cam.min_distance);
        assert_eq!(cam.target, OrbitCamera::default().target);
    }

    #[test]
    fn wrap() {
        use std::f32::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-6);
    }
}
