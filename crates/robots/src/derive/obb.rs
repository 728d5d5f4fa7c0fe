//! Oriented bounding boxes of point sets: the smaller of the axis-aligned box in the given frame
//! and the box along the points' principal axes.

use kinematics::glam::{DAffine3, DMat3, DVec3};

/// An oriented box: `pose` places its centre and axes, `size` is its full edge lengths.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obb {
    /// Centre and axes in the frame of the points.
    pub pose: DAffine3,
    /// Full edge lengths along the box axes.
    pub size: DVec3,
}

/// The smallest edge a fitted box gets (a flat mesh still gets a thin box).
pub const MIN_EDGE: f64 = 1e-3;

fn fit_along(points: &[DVec3], axes: DMat3) -> Obb {
    let inv = axes.transpose();
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    for p in points {
        let local = inv * *p;
        lo = lo.min(local);
        hi = hi.max(local);
    }
    let centre_local = (lo + hi) * 0.5;
    Obb {
        pose: DAffine3 {
            matrix3: axes,
            translation: axes * centre_local,
        },
        size: (hi - lo).max(DVec3::splat(MIN_EDGE)),
    }
}

/// The box of `points` (at least one): the smaller by volume of the box along the frame's axes
/// and the box along the principal axes of the points.
pub fn fit(points: &[DVec3]) -> Obb {
    let aligned = fit_along(points, DMat3::IDENTITY);
    let n = points.len().max(1) as f64;
    let mean = points.iter().copied().sum::<DVec3>() / n;
    let mut cov = [[0.0f64; 3]; 3];
    for p in points {
        let d = (*p - mean).to_array();
        for (i, row) in cov.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c += d[i] * d[j] / n;
            }
        }
    }
    let axes = eigenvectors(cov);
    let principal = fit_along(points, axes);
    let volume = |b: &Obb| b.size.x * b.size.y * b.size.z;
    // The aligned box wins ties (and near-ties: it reads better in a spec file).
    if volume(&principal) < 0.98 * volume(&aligned) {
        principal
    } else {
        aligned
    }
}

/// Eigenvectors (as the columns of a rotation) of a symmetric 3 × 3 matrix, by Jacobi sweeps.
fn eigenvectors(mut a: [[f64; 3]; 3]) -> DMat3 {
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        if off < 1e-18 {
            break;
        }
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            if a[p][q].abs() < 1e-300 {
                continue;
            }
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = 1.0 / (t * t + 1.0).sqrt();
            let s = t * c;
            for row in &mut a {
                let (akp, akq) = (row[p], row[q]);
                row[p] = c * akp - s * akq;
                row[q] = s * akp + c * akq;
            }
            let (row_p, row_q) = (a[p], a[q]);
            for k in 0..3 {
                a[p][k] = c * row_p[k] - s * row_q[k];
                a[q][k] = s * row_p[k] + c * row_q[k];
            }
            for row in &mut v {
                let (vkp, vkq) = (row[p], row[q]);
                row[p] = c * vkp - s * vkq;
                row[q] = s * vkp + c * vkq;
            }
        }
    }
    let x = DVec3::new(v[0][0], v[1][0], v[2][0]).normalize_or(DVec3::X);
    let y0 = DVec3::new(v[0][1], v[1][1], v[2][1]);
    let y = (y0 - x * x.dot(y0)).normalize_or(x.any_orthonormal_vector());
    DMat3::from_cols(x, y, x.cross(y))
}

/// The eight corners of a box `size` placed by `pose`.
pub fn corners(pose: &DAffine3, size: DVec3) -> [DVec3; 8] {
    let h = size * 0.5;
    core::array::from_fn(|i| {
        let s = DVec3::new(
            if i & 1 == 0 { -h.x } else { h.x },
            if i & 2 == 0 { -h.y } else { h.y },
            if i & 4 == 0 { -h.z } else { h.z },
        );
        pose.transform_point3(s)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rotated_box_is_found_along_its_axes() {
        let rot = DMat3::from_rotation_z(0.6) * DMat3::from_rotation_x(0.3);
        let pose = DAffine3 {
            matrix3: rot,
            translation: DVec3::new(0.1, -0.2, 0.3),
        };
        let size = DVec3::new(0.4, 0.1, 0.05);
        let mut points: Vec<DVec3> = corners(&pose, size).to_vec();
        // Points inside do not change the box.
        points.push(pose.translation);
        let obb = fit(&points);
        let volume = obb.size.x * obb.size.y * obb.size.z;
        assert!((volume - 0.4 * 0.1 * 0.05).abs() < 1e-9, "{obb:?}");
        assert!((obb.pose.translation - pose.translation).length() < 1e-9);
    }

    #[test]
    fn an_axis_aligned_set_keeps_the_frame() {
        let size = DVec3::new(1.0, 2.0, 3.0);
        let points = corners(&DAffine3::from_translation(size * 0.5), size);
        let obb = fit(&points);
        assert_eq!(obb.pose.matrix3, DMat3::IDENTITY);
        assert_eq!(obb.size, DVec3::new(1.0, 2.0, 3.0));
    }
}
