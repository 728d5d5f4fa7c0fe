//! Ray queries for picking and dragging with the mouse.
//!
//! Typical uses, with `ray = camera.ray(x, y, width, height)`:
//! - pick a spherical handle: [`ray_sphere`];
//! - pick a box (target, collider): [`ray_box`];
//! - drag a point in a camera-facing plane: [`ray_plane`] with the plane through the point at
//!   grab time and normal `-camera.forward()`; move the point by the difference of two hits;
//! - drag along an axis handle: [`ray_axis`] gives the axis parameter of the point on the axis
//!   closest to the ray; move by the difference of two parameters.
//!
//! Every function returns distances along the ray (`t`, in units of `ray.dir`, which [`Ray::new`]
//! normalises) and ignores hits behind the origin.

use glam::{Mat4, Vec3};

/// A half-line `origin + t · dir`, `t ≥ 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the ray starts.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// A ray from `origin` along `dir` (normalised; a zero `dir` stays zero and hits nothing).
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Self {
            origin,
            dir: dir.normalize_or_zero(),
        }
    }

    /// The point at parameter `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.dir
    }
}

/// A ray and an axis whose angle has `sin² < PARALLEL_EPS` (about 0.06°) count as parallel:
/// `f32` cannot tell them apart reliably, and the closest point would jump anyway.
const PARALLEL_EPS: f32 = 1e-6;

/// Where `ray` meets the plane through `point` with normal `normal` (either orientation):
/// `Some(t)` with `t ≥ 0`, or `None` when the ray is parallel to the plane or points away from it.
pub fn ray_plane(ray: &Ray, point: Vec3, normal: Vec3) -> Option<f32> {
    let denom = ray.dir.dot(normal);
    if denom.abs() <= f32::EPSILON * normal.length() {
        return None;
    }
    let t = (point - ray.origin).dot(normal) / denom;
    (t >= 0.0).then_some(t)
}

/// The first hit of `ray` on the surface of the sphere of `radius` around `center`: `Some(t)`
/// with `t ≥ 0`, or `None` on a miss.
///
/// From inside the sphere the hit is the exit point, so a handle stays grabbable when the eye
/// is inside it.
pub fn ray_sphere(ray: &Ray, center: Vec3, radius: f32) -> Option<f32> {
    let oc = ray.origin - center;
    let b = oc.dot(ray.dir);
    let c = oc.length_squared() - radius * radius;
    let discriminant = b * b - c;
    if discriminant < 0.0 || ray.dir == Vec3::ZERO {
        return None;
    }
    let root = discriminant.sqrt();
    let (near, far) = (-b - root, -b + root);
    if near >= 0.0 {
        Some(near)
    } else if far >= 0.0 {
        Some(far)
    } else {
        None
    }
}

/// The entry distance of `ray` into the box `transform · [-0.5, 0.5]³` (the unit cube of
/// [`Shape::Box`](crate::Shape::Box) and [`WireBox`](crate::WireBox)), `0` when the origin is
/// inside, `None` on a miss or when `transform` is singular.
pub fn ray_box(ray: &Ray, transform: &Mat4) -> Option<f32> {
    if transform.determinant().abs() <= f32::MIN_POSITIVE {
        return None;
    }
    let inverse = transform.inverse();
    // In the box frame the ray is not unit length, but the parameter t is the same.
    let origin = inverse.transform_point3(ray.origin);
    let dir = inverse.transform_vector3(ray.dir);
    let (mut t_min, mut t_max) = (0.0_f32, f32::INFINITY);
    for axis in 0..3 {
        let (o, d) = (origin[axis], dir[axis]);
        if d.abs() < f32::EPSILON {
            if o.abs() > 0.5 {
                return None;
            }
            continue;
        }
        let (t0, t1) = ((-0.5 - o) / d, (0.5 - o) / d);
        t_min = t_min.max(t0.min(t1));
        t_max = t_max.min(t0.max(t1));
        if t_min > t_max {
            return None;
        }
    }
    Some(t_min)
}

/// The closest points between `ray` (as a full line) and the line `axis_origin + s · axis_dir`:
/// returns `(s, t)`, the axis parameter (in units of `axis_dir`, which need not be normalised)
/// and the ray parameter, or `None` when the two are parallel.
///
/// For dragging along an axis handle: remember `s` at grab time and move the object by
/// `(s_now − s_grab) · axis_dir`. The ray parameter may be negative when the closest point is
/// behind the eye (pointing away from the axis); callers usually ignore `t`.
pub fn ray_axis(ray: &Ray, axis_origin: Vec3, axis_dir: Vec3) -> Option<(f32, f32)> {
    // Minimise |axis_origin + s·u − (o + t·d)|² over s, t.
    let (u, d) = (axis_dir, ray.dir);
    let w = axis_origin - ray.origin;
    let (a, b, c) = (u.dot(u), u.dot(d), d.dot(d));
    let (e, f) = (u.dot(w), d.dot(w));
    let denom = a * c - b * b;
    if denom <= PARALLEL_EPS * a * c || a == 0.0 || c == 0.0 {
        return None;
    }
    let s = (b * f - c * e) / denom;
    let t = (a * f - b * e) / denom;
    Some((s, t))
}

/// The point of the plane hit by the ray, for dragging in a camera-facing plane: the plane
/// passes through `point` with normal `-view_forward` (pass
/// [`CameraMatrices::forward`](crate::CameraMatrices::forward)).
pub fn ray_view_plane(ray: &Ray, point: Vec3, view_forward: Vec3) -> Option<Vec3> {
    ray_plane(ray, point, -view_forward).map(|t| ray.at(t))
}

#[cfg(test)]
mod tests {
    use glam::Quat;

    use super::*;

    #[test]
    fn plane_hit_and_miss() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, 2.0), Vec3::new(0.0, 0.0, -3.0));
        assert_eq!(ray.dir, Vec3::NEG_Z);
        let t = ray_plane(&ray, Vec3::new(5.0, -1.0, 0.5), Vec3::Z).unwrap();
        assert!((t - 1.5).abs() < 1e-6);
        // Either normal orientation.
        assert_eq!(ray_plane(&ray, Vec3::ZERO, -Vec3::Z), Some(2.0));
        // Parallel.
        assert_eq!(ray_plane(&ray, Vec3::ZERO, Vec3::X), None);
        // Behind.
        assert_eq!(ray_plane(&ray, Vec3::new(0.0, 0.0, 3.0), Vec3::Z), None);
        // Oblique.
        let ray = Ray::new(Vec3::new(1.0, 1.0, 1.0), Vec3::new(1.0, 0.0, -1.0));
        let hit = ray.at(ray_plane(&ray, Vec3::ZERO, Vec3::Z).unwrap());
        assert!(hit.abs_diff_eq(Vec3::new(2.0, 1.0, 0.0), 1e-5));
        let view_hit = ray_view_plane(&ray, Vec3::ZERO, Vec3::NEG_Z).unwrap();
        assert!(view_hit.abs_diff_eq(hit, 1e-5));
    }

    #[test]
    fn sphere_hit_miss_inside_behind() {
        let center = Vec3::new(0.0, 5.0, 0.0);
        let ray = Ray::new(Vec3::ZERO, Vec3::Y);
        assert!((ray_sphere(&ray, center, 1.0).unwrap() - 4.0).abs() < 1e-5);
        // Grazing miss.
        let off = Ray::new(Vec3::new(1.01, 0.0, 0.0), Vec3::Y);
        assert_eq!(ray_sphere(&off, center, 1.0), None);
        // Inside: the exit point.
        let inside = Ray::new(center, Vec3::X);
        assert!((ray_sphere(&inside, center, 1.0).unwrap() - 1.0).abs() < 1e-5);
        // Behind.
        let away = Ray::new(Vec3::ZERO, -Vec3::Y);
        assert_eq!(ray_sphere(&away, center, 1.0), None);
    }

    #[test]
    fn box_hit_miss_rotated() {
        let transform = Mat4::from_scale_rotation_translation(
            Vec3::new(2.0, 1.0, 0.5),
            Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            Vec3::new(5.0, 0.0, 0.0),
        );
        // Rotated 90° about z: the 2 m side now runs along y, the 1 m side along x.
        let ray = Ray::new(Vec3::ZERO, Vec3::X);
        assert!((ray_box(&ray, &transform).unwrap() - 4.5).abs() < 1e-5);
        let along_y = Ray::new(Vec3::new(5.0, -3.0, 0.0), Vec3::Y);
        assert!((ray_box(&along_y, &transform).unwrap() - 2.0).abs() < 1e-5);
        let miss = Ray::new(Vec3::new(0.0, 0.0, 0.3), Vec3::X);
        assert_eq!(ray_box(&miss, &transform), None);
        let inside = Ray::new(Vec3::new(5.0, 0.0, 0.0), Vec3::Z);
        assert_eq!(ray_box(&inside, &transform), Some(0.0));
        assert_eq!(ray_box(&Ray::new(Vec3::ZERO, -Vec3::X), &transform), None);
        assert_eq!(ray_box(&ray, &Mat4::ZERO), None);
    }

    #[test]
    fn axis_closest_point() {
        // The x axis through (0, 0, 1); a ray going down along -z through x = 0.7.
        let ray = Ray::new(Vec3::new(0.7, 0.0, 5.0), Vec3::NEG_Z);
        let (s, t) = ray_axis(&ray, Vec3::new(0.0, 0.0, 1.0), Vec3::X).unwrap();
        assert!((s - 0.7).abs() < 1e-5 && (t - 4.0).abs() < 1e-5);
        // A skew ray: the closest points' connecting segment is perpendicular to both lines.
        let axis_origin = Vec3::new(0.2, -0.1, 0.3);
        let axis_dir = Vec3::new(0.0, 2.0, 0.0);
        let ray = Ray::new(Vec3::new(1.0, 1.0, 1.0), Vec3::new(-1.0, 0.3, -0.2));
        let (s, t) = ray_axis(&ray, axis_origin, axis_dir).unwrap();
        let gap = axis_origin + s * axis_dir - ray.at(t);
        assert!(gap.dot(axis_dir).abs() < 1e-5 && gap.dot(ray.dir).abs() < 1e-5);
        // Parallel.
        assert_eq!(ray_axis(&ray, axis_origin, ray.dir * 3.0), None);
        assert_eq!(ray_axis(&ray, axis_origin, Vec3::ZERO), None);
    }
}
