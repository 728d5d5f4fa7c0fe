//! Forward kinematics and the Jacobian of the six robots against `fk_cases.json` (computed by the
//! paper's own code), plus seeded property loops. Runs natively and under wasm-bindgen-test.

use kinematics::glam::{DAffine3, DMat3, DVec3};
use kinematics::rotation;
use rand::{RngExt, SeedableRng, rngs::StdRng};
use reachlab_tests::{affine, affine_diff, entries, f64s, matrix, note, reference, urdf_robot};
use wasm_bindgen_test::wasm_bindgen_test;

/// Frames and Jacobian: the bound (the reference README observed bit-identical results
/// with the same operation order; ours composes URDF origins, so round-off differs slightly).
const FRAME_TOL: f64 = 1e-9;
/// The paper's env FK is a symbolic expansion with float32-rounded constants.
const EE_FAST_TOL: f64 = 5e-8;

fn mat3(rows: &[Vec<f64>]) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(rows[0][0], rows[1][0], rows[2][0]),
        DVec3::new(rows[0][1], rows[1][1], rows[2][1]),
        DVec3::new(rows[0][2], rows[1][2], rows[2][2]),
    )
}

#[wasm_bindgen_test(unsupported = test)]
fn fk_and_jacobian_match_the_paper_for_every_robot_and_case() {
    let Some(doc) = reference("fk_cases.json") else {
        return;
    };
    let mut total = 0;
    for (id, entry) in entries(&doc["robots"]) {
        let package = robots::builtin(id).unwrap_or_else(|e| panic!("robot {id}: {e}"));
        let robot = &package.robot;
        let (mut frame_err, mut jac_err, mut ee_fast_err, mut ee_last_err, mut q_err) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let cases = entry["cases"].as_array().expect("cases");
        assert!(!cases.is_empty(), "{id}: no cases");
        for (n, case) in cases.iter().enumerate() {
            let theta = f64s(&case["theta"]);
            let frames = robot.forward_kinematics(&theta).expect("fk");
            let reference_frames = case["frames"].as_array().expect("frames");
            assert_eq!(
                reference_frames.len(),
                robot.dof(),
                "{id} case {n}: frame count"
            );
            for (k, f) in reference_frames.iter().enumerate() {
                let d = affine_diff(&frames.joints[k], &affine(f));
                frame_err = frame_err.max(d);
                assert!(d <= FRAME_TOL, "{id} case {n} frame {}: {d:e}", k + 1);
            }
            // The tool against the last frame (T_ee is the identity for these robots) and
            // against the env's float32-constant FK.
            let last = affine(reference_frames.last().expect("a frame"));
            let d = affine_diff(&frames.ee, &last);
            ee_last_err = ee_last_err.max(d);
            assert!(d <= FRAME_TOL, "{id} case {n}: ee vs last frame {d:e}");
            let p_fast = DVec3::from_slice(&f64s(&case["ee"]["p"]));
            let d = (frames.ee.translation - p_fast).length();
            ee_fast_err = ee_fast_err.max(d);
            assert!(d <= EE_FAST_TOL, "{id} case {n}: ee.p {d:e}");
            let r_fast = mat3(&matrix(&case["ee"]["R"]));
            let d = (frames.ee.matrix3 - r_fast)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max);
            assert!(d <= FRAME_TOL, "{id} case {n}: ee.R {d:e}");
            // RoLE's quaternion, sign included (Shepperd branch choice).
            let q = rotation::quat_from_matrix(&frames.ee.matrix3);
            let q_ref = f64s(&case["ee"]["q_wxyz"]);
            let d = q
                .iter()
                .zip(&q_ref)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            q_err = q_err.max(d);
            assert!(d <= 1e-9, "{id} case {n}: quaternion {q:?} vs {q_ref:?}");

            let jac = robot.jacobian(&theta).expect("jacobian");
            let reference_jac = matrix(&case["jacobian"]);
            assert_eq!(reference_jac.len(), 6);
            for (row, values) in reference_jac.iter().enumerate() {
                assert_eq!(values.len(), robot.dof());
                for (col, &v) in values.iter().enumerate() {
                    let d = (jac.get(row, col).expect("entry") - v).abs();
                    jac_err = jac_err.max(d);
                    assert!(d <= FRAME_TOL, "{id} case {n}: J[{row}][{col}] {d:e}");
                }
            }
            total += 1;
        }
        note(&format!(
            "{id}: {} cases; max |Δ| frames {frame_err:.1e}, jacobian {jac_err:.1e}, ee vs last \
             frame {ee_last_err:.1e}, ee vs float32-constant FK {ee_fast_err:.1e} m, quaternion {q_err:.1e}",
            cases.len()
        ));
    }
    assert!(total > 0, "fk_cases.json holds no cases");
}

fn random_q(robot: &kinematics::Robot, rng: &mut StdRng) -> Vec<f64> {
    robot
        .joints()
        .iter()
        .map(|j| {
            let l = j.limits();
            let (lo, hi) = (
                l.lower.max(-std::f64::consts::PI),
                l.upper.min(std::f64::consts::PI),
            );
            rng.random_range(lo..=hi)
        })
        .collect()
}

/// Uses the URDF alone (a proper rotation as base): the paper's IRB 14000 mount matrices are
/// rounded to four decimals, so finite differences of orientation would differ from ω by 1e-4.
#[wasm_bindgen_test(unsupported = test)]
fn jacobian_equals_finite_differences() {
    let mut rng = StdRng::seed_from_u64(11);
    for id in robots::BUILTIN {
        let robot = urdf_robot(id);
        for _ in 0..50 {
            let q = random_q(&robot, &mut rng);
            let jac = robot.jacobian(&q).expect("jacobian");
            let h = 1e-6;
            for k in 0..robot.dof() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let (tp, tm) = (
                    robot.ee_pose(&qp).expect("fk"),
                    robot.ee_pose(&qm).expect("fk"),
                );
                let v = (tp.translation - tm.translation) / (2.0 * h);
                // ω from R(q+h) R(q−h)ᵀ ≈ exp([2h ω]×).
                let w = rotation::angle_axis_error(&tp.matrix3, &tm.matrix3) / (2.0 * h);
                let col = jac.column(k).expect("column");
                let numeric = [v.x, v.y, v.z, w.x, w.y, w.z];
                for (a, b) in col.iter().zip(numeric) {
                    assert!(
                        (a - b).abs() < 1e-6,
                        "{id} joint {k}: {col:?} vs {numeric:?}"
                    );
                }
            }
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn fk_rejects_bad_joint_vectors() {
    let robot = robots::builtin("ur3").expect("ur3").robot;
    assert!(matches!(
        robot.forward_kinematics(&[0.0; 5]),
        Err(kinematics::KinematicsError::DimensionMismatch {
            expected: 6,
            got: 5
        })
    ));
    assert!(matches!(
        robot.jacobian(&[0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0]),
        Err(kinematics::KinematicsError::NonFiniteJoint { index: 1, .. })
    ));
}

#[wasm_bindgen_test(unsupported = test)]
fn frames_into_agrees_with_forward_kinematics() {
    let mut rng = StdRng::seed_from_u64(12);
    for id in robots::BUILTIN {
        let robot = robots::builtin(id).expect("builtin").robot;
        let q = random_q(&robot, &mut rng);
        let frames = robot.forward_kinematics(&q).expect("fk");
        let mut out = vec![DAffine3::IDENTITY; robot.dof()];
        let ee = robot.frames_into(&q, &mut out).expect("frames_into");
        assert_eq!(ee, frames.ee);
        assert_eq!(out, frames.joints);
    }
}
