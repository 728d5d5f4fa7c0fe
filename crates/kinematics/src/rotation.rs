//! Rotation helpers with the paper's (RoLE's) exact conventions.
//!
//! Quaternions here are `[w, x, y, z]` arrays and are *not* assumed to be unit: the paper's code
//! converts quaternions to matrices without normalising them, and its orientation interpolation
//! has no hemisphere check. Both matter for reproducing its IK verdicts (see
//! [`crate::SlerpMode`]).

use glam::{DMat3, DVec3};

/// A quaternion `[w, x, y, z]`.
pub type Quat = [f64; 4];

/// Smallest norm below which RoLE leaves a vector or quaternion unnormalised (`np.finfo(f64).eps`).
pub const EPS: f64 = f64::EPSILON;

#[inline]
fn at(m: &DMat3, row: usize, col: usize) -> f64 {
    m.col(col)[row]
}

/// Euclidean norm of a quaternion.
#[inline]
pub fn norm(q: &Quat) -> f64 {
    (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt()
}

/// `q / |q|`, or `q` itself when `|q| < EPS` (RoLE's guard).
#[inline]
pub fn normalize(q: &Quat) -> Quat {
    let n = norm(q);
    if n < EPS {
        *q
    } else {
        [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
    }
}

/// Hamilton product `a · b`.
#[inline]
pub fn mul(a: &Quat, b: &Quat) -> Quat {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// `q⁻¹ = q* / |q|²`.
#[inline]
pub fn inverse(q: &Quat) -> Quat {
    let n2 = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    [q[0] / n2, -q[1] / n2, -q[2] / n2, -q[3] / n2]
}

/// Dot product.
#[inline]
pub fn dot(a: &Quat, b: &Quat) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// `q^x = |q|^x (cos xθ, v̂ sin xθ)` with `θ = acos(w / |q|)`, as RoLE defines it.
pub fn pow(q: &Quat, x: f64) -> Quat {
    let n = norm(q);
    let theta = libm::acos((q[0] / n).clamp(-1.0, 1.0));
    let v = DVec3::new(q[1], q[2], q[3]);
    let v_len = v.length();
    let v_hat = if v_len < EPS { v } else { v / v_len };
    let scale = libm::pow(n, x);
    let (s, c) = crate::math::sin_cos(x * theta);
    [
        scale * c,
        scale * v_hat.x * s,
        scale * v_hat.y * s,
        scale * v_hat.z * s,
    ]
}

/// Quaternion of a rotation matrix by Shepperd's method exactly as RoLE computes it: the branch
/// is the largest of `(trace, R00, R11, R22)` (the first one on ties), then the result is
/// normalised. The sign is whatever that branch gives — it is *not* canonicalised.
pub fn quat_from_matrix(m: &DMat3) -> Quat {
    let (r00, r11, r22) = (at(m, 0, 0), at(m, 1, 1), at(m, 2, 2));
    // RoLE compares `trace(T) - 1` of the 4 × 4 matrix, summed in this order.
    let candidates = [(r00 + r11 + r22 + 1.0) - 1.0, r00, r11, r22];
    let mut branch = 0;
    for (i, &c) in candidates.iter().enumerate().skip(1) {
        if c > candidates[branch] {
            branch = i;
        }
    }
    let q = match branch {
        0 => {
            let t = (1.0 + r00 + r11 + r22).sqrt();
            [
                t,
                (at(m, 2, 1) - at(m, 1, 2)) / t,
                (at(m, 0, 2) - at(m, 2, 0)) / t,
                (at(m, 1, 0) - at(m, 0, 1)) / t,
            ]
        }
        1 => {
            let t = (1.0 + r00 - r11 - r22).sqrt();
            [
                (at(m, 2, 1) - at(m, 1, 2)) / t,
                t,
                (at(m, 0, 1) + at(m, 1, 0)) / t,
                (at(m, 2, 0) + at(m, 0, 2)) / t,
            ]
        }
        2 => {
            let t = (1.0 - r00 + r11 - r22).sqrt();
            [
                (at(m, 0, 2) - at(m, 2, 0)) / t,
                (at(m, 0, 1) + at(m, 1, 0)) / t,
                t,
                (at(m, 1, 2) + at(m, 2, 1)) / t,
            ]
        }
        _ => {
            let t = (1.0 - r00 - r11 + r22).sqrt();
            [
                (at(m, 1, 0) - at(m, 0, 1)) / t,
                (at(m, 2, 0) + at(m, 0, 2)) / t,
                (at(m, 2, 1) + at(m, 1, 2)) / t,
                t,
            ]
        }
    };
    normalize(&[q[0] * 0.5, q[1] * 0.5, q[2] * 0.5, q[3] * 0.5])
}

/// Rotation matrix of a quaternion *without* normalising it (RoLE's "homogeneous" form:
/// diagonal `w² + x² − y² − z²`, …). For a unit quaternion this is the usual rotation.
pub fn matrix_from_quat(q: &Quat) -> DMat3 {
    let [w, x, y, z] = *q;
    DMat3::from_cols(
        DVec3::new(
            w * w + x * x - y * y - z * z,
            2.0 * w * z + 2.0 * x * y,
            -2.0 * w * y + 2.0 * x * z,
        ),
        DVec3::new(
            -2.0 * w * z + 2.0 * x * y,
            w * w - x * x + y * y - z * z,
            2.0 * w * x + 2.0 * y * z,
        ),
        DVec3::new(
            2.0 * w * y + 2.0 * x * z,
            -2.0 * w * x + 2.0 * y * z,
            w * w - x * x - y * y + z * z,
        ),
    )
}

/// The paper's orientation interpolation: `(q1 · q0⁻¹)^t · q0` on normalised inputs, with no
/// hemisphere check — when `q0 · q1 < 0` it takes the long way round.
pub fn slerp_paper(q0: &Quat, q1: &Quat, t: f64) -> Quat {
    let t = t.clamp(0.0, 1.0);
    let q0 = normalize(q0);
    let q1 = normalize(q1);
    mul(&pow(&mul(&q1, &inverse(&q0)), t), &q0)
}

/// Shortest-path slerp: as [`slerp_paper`] after flipping `q0` into `q1`'s hemisphere.
pub fn slerp_shortest(q0: &Quat, q1: &Quat, t: f64) -> Quat {
    let q0n = normalize(q0);
    let q0h = if dot(&q0n, &normalize(q1)) < 0.0 {
        [-q0n[0], -q0n[1], -q0n[2], -q0n[3]]
    } else {
        q0n
    };
    slerp_paper(&q0h, q1, t)
}

/// Orientation error as an angle-axis vector (Sugihara): the rotation that takes `current` to
/// `desired`, `α(R_d · R_cᵀ)`. Uses `atan2(|l|, tr R − 1) · l̂` with `l` the skew part, and
/// RoLE's fallback `(π/2)(diag R + 1)` for a half turn.
pub fn angle_axis_error(desired: &DMat3, current: &DMat3) -> DVec3 {
    let r = *desired * current.transpose();
    let tr = at(&r, 0, 0) + at(&r, 1, 1) + at(&r, 2, 2);
    let l = DVec3::new(
        at(&r, 2, 1) - at(&r, 1, 2),
        at(&r, 0, 2) - at(&r, 2, 0),
        at(&r, 1, 0) - at(&r, 0, 1),
    );
    let l_norm = l.length();
    if l_norm > EPS {
        l * (libm::atan2(l_norm, tr - 1.0) / l_norm)
    } else if tr <= 0.0 {
        DVec3::new(at(&r, 0, 0) + 1.0, at(&r, 1, 1) + 1.0, at(&r, 2, 2) + 1.0)
            * std::f64::consts::FRAC_PI_2
    } else {
        DVec3::ZERO
    }
}

/// `min(|a − b|, |a + b|)` of the normalised quaternions (RoLE's Euclidean quaternion distance).
pub fn distance(a: &Quat, b: &Quat) -> f64 {
    let a = normalize(a);
    let b = normalize(b);
    let minus = norm(&[a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]);
    let plus = norm(&[a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]]);
    minus.min(plus)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use wasm_bindgen_test::wasm_bindgen_test;

    fn random_unit(rng: &mut StdRng) -> Quat {
        normalize(&[
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ])
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn matrix_quaternion_round_trip_up_to_sign() {
        let mut rng = StdRng::seed_from_u64(7);
        for _ in 0..1000 {
            let q = random_unit(&mut rng);
            let back = quat_from_matrix(&matrix_from_quat(&q));
            assert!(distance(&q, &back) < 1e-12, "{q:?} {back:?}");
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn slerp_end_points_and_hemispheres() {
        let mut rng = StdRng::seed_from_u64(8);
        for _ in 0..500 {
            let a = random_unit(&mut rng);
            let b = random_unit(&mut rng);
            for f in [slerp_paper, slerp_shortest] {
                assert!(distance(&f(&a, &b, 0.0), &a) < 1e-12);
                assert!(distance(&f(&a, &b, 1.0), &b) < 1e-12);
            }
            // The shortest path never turns by more than the direct angle between them.
            let mid = slerp_shortest(&a, &b, 0.5);
            let half = 2.0 * dot(&a, &b).abs().min(1.0).acos() / 2.0;
            let turned = 2.0 * dot(&a, &mid).abs().min(1.0).acos();
            assert!((turned - half).abs() < 1e-9, "{turned} vs {half}");
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn angle_axis_error_recovers_small_rotations() {
        let mut rng = StdRng::seed_from_u64(9);
        for _ in 0..500 {
            let axis = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let angle = rng.random_range(0.0..3.0);
            let current = matrix_from_quat(&random_unit(&mut rng));
            let desired = DMat3::from_axis_angle(axis, angle) * current;
            let e = angle_axis_error(&desired, &current);
            assert!(
                (e - axis * angle).length() < 1e-9,
                "{e:?} vs {:?}",
                axis * angle
            );
        }
    }
}
