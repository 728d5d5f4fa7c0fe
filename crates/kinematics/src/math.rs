//! Transcendental functions from the pure-Rust `libm`, so that every target computes the same
//! bits: `std`'s `sin`/`cos` call the platform's libm natively and a different implementation in
//! wasm, which would make native and browser trajectories drift apart at round-off and then
//! diverge (an IK solve is a chaotic map). Everything in reachlab that must be reproducible
//! across targets uses these.

use glam::{DMat3, DVec3};

/// `(sin x, cos x)`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// Rotation matrix about a unit `axis` by `angle` (Rodrigues).
pub fn axis_angle(axis: DVec3, angle: f64) -> DMat3 {
    let (s, c) = sin_cos(angle);
    let t = 1.0 - c;
    let DVec3 { x, y, z } = axis;
    DMat3::from_cols(
        DVec3::new(t * x * x + c, t * x * y + s * z, t * x * z - s * y),
        DVec3::new(t * x * y - s * z, t * y * y + c, t * y * z + s * x),
        DVec3::new(t * x * z + s * y, t * y * z - s * x, t * z * z + c),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn axis_angle_agrees_with_glam() {
        let axis = DVec3::new(1.0, -2.0, 0.5).normalize();
        for i in 0..100 {
            let angle = -3.0 + 0.06 * f64::from(i);
            let ours = axis_angle(axis, angle);
            let glam = DMat3::from_axis_angle(axis, angle);
            let d = (ours - glam)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max);
            assert!(d < 1e-15);
        }
    }
}
