//! Levenberg–Marquardt IK against `ik_cases.json` (the paper's own solver on env-step-like
//! problems), and seeded FK∘IK round trips. Runs natively and under wasm-bindgen-test.

use kinematics::glam::DVec3;
use kinematics::{IkConfig, ik, rotation};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use reachlab_tests::{affine, entries, f64s, note, reference, urdf_robot};
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn ik_reproduces_the_paper_verdicts_case_for_case() {
    let Some(doc) = reference("ik_cases.json") else {
        return;
    };
    let config = IkConfig::default();
    let mut total = 0;
    for (id, entry) in entries(&doc["robots"]) {
        let robot = robots::builtin(id)
            .unwrap_or_else(|e| panic!("{id}: {e}"))
            .robot;
        let cases = entry["cases"].as_array().expect("cases");
        assert!(!cases.is_empty());
        let (mut converged, mut theta_err, mut iteration_equal, mut sign_flips) = (0, 0.0f64, 0, 0);
        for (n, case) in cases.iter().enumerate() {
            let start = f64s(&case["theta_start"]);
            let target = affine(&case["target"]["T_as_passed"]);
            // The hemisphere of RoLE's quaternions decides the paper-mode slerp path.
            let q_start = rotation::quat_from_matrix(&robot.ee_pose(&start).expect("fk").matrix3);
            let q_target = rotation::quat_from_matrix(&target.matrix3);
            let dot = rotation::dot(&q_start, &q_target);
            let dot_ref = case["q_start_dot_q_target"].as_f64().expect("dot");
            assert_eq!(
                dot < 0.0,
                dot_ref < 0.0,
                "{id} case {n}: quaternion hemisphere"
            );
            if dot < 0.0 {
                sign_flips += 1;
            }

            let solution = ik::solve(&robot, &target, &start, &config).expect("solve");
            let expected = case["converged"].as_bool().expect("converged");
            assert_eq!(
                solution.converged, expected,
                "{id} case {n}: converged {} (paper: {expected}), {} waypoints reached",
                solution.converged, solution.waypoints_reached
            );
            let singular = case["is_close_singularity"].as_bool().expect("singular");
            assert_eq!(
                solution.near_singular, singular,
                "{id} case {n}: singularity flag"
            );
            if expected {
                converged += 1;
                let theta_ref = f64s(&case["theta"]);
                let d = solution
                    .theta
                    .iter()
                    .zip(&theta_ref)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                theta_err = theta_err.max(d);
                assert!(d <= 1e-6, "{id} case {n}: θ differs by {d:e}");
                // Converged to round-off against our own FK.
                let p = robot.ee_pose(&solution.theta).expect("fk").translation;
                assert!(
                    (p - target.translation).length() <= 1e-9,
                    "{id} case {n}: position"
                );
            }
            if case["iteration"].as_f64() == Some(f64::from(solution.iterations)) {
                iteration_equal += 1;
            }
            total += 1;
        }
        note(&format!(
            "{id}: {} cases, {converged} converged (same verdict on all), {sign_flips} with opposite \
             quaternion hemispheres, max |Δθ| {theta_err:.1e}, iteration count equal on {iteration_equal}",
            cases.len()
        ));
    }
    assert!(total > 0);
}

#[wasm_bindgen_test(unsupported = test)]
fn fk_of_ik_round_trips_in_shortest_path_mode() {
    let mut rng = StdRng::seed_from_u64(21);
    let config = IkConfig::shortest_path();
    for id in robots::BUILTIN {
        let package = robots::builtin(id).expect("builtin");
        // The URDF's proper-rotation base (see `urdf_robot`), so that orientations compare.
        let robot = &urdf_robot(id);
        let home = &package.spec.envs()[0].home;
        let (mut tried, mut solved) = (0, 0);
        for _ in 0..100 {
            // Start near the home, aim at the pose of another configuration nearby.
            let jitter = |rng: &mut StdRng, q: &[f64], s: f64| -> Vec<f64> {
                q.iter()
                    .zip(robot.joints())
                    .map(|(&v, j)| {
                        let step = if j.kind() == kinematics::JointKind::Prismatic {
                            s / 6.0
                        } else {
                            s
                        };
                        j.limits().clamp(v + rng.random_range(-step..=step))
                    })
                    .collect()
            };
            let start = jitter(&mut rng, home, 0.2);
            let goal = jitter(&mut rng, &start, 0.15);
            let target = robot.ee_pose(&goal).expect("fk");
            let solution = ik::solve(robot, &target, &start, &config).expect("solve");
            tried += 1;
            if solution.converged {
                solved += 1;
                let reached = robot.ee_pose(&solution.theta).expect("fk");
                assert!((reached.translation - target.translation).length() < 1e-9);
                let q_reached = rotation::quat_from_matrix(&reached.matrix3);
                let q_target = rotation::quat_from_matrix(&target.matrix3);
                assert!(rotation::distance(&q_reached, &q_target) < 1e-9);
                assert!(robot.within_limits(&solution.theta));
            }
        }
        note(&format!("{id}: FK∘IK round trip solved {solved}/{tried}"));
        assert!(
            solved * 10 >= tried * 9,
            "{id}: only {solved}/{tried} reachable targets solved"
        );
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn ik_refuses_bad_calls_and_keeps_limits() {
    let package = robots::builtin("epson_ls3_b401s").expect("epson");
    let robot = &package.robot;
    let home = package.spec.envs()[0].home.clone();
    let pose = robot.ee_pose(&home).expect("fk");
    let config = IkConfig::default();
    assert!(matches!(
        ik::solve(robot, &pose, &home[..3], &config),
        Err(kinematics::KinematicsError::DimensionMismatch { .. })
    ));
    let mut outside = home.clone();
    outside[2] = 0.5; // the prismatic joint's range is [0, 0.15] m
    assert!(matches!(
        ik::solve(robot, &pose, &outside, &config),
        Err(kinematics::KinematicsError::StartOutOfLimits { .. })
    ));
    let mut nan_target = pose;
    nan_target.translation.x = f64::NAN;
    assert!(matches!(
        ik::solve(robot, &nan_target, &home, &config),
        Err(kinematics::KinematicsError::NonFiniteTarget)
    ));
    // A target far out of reach: no convergence, the result still within the limits.
    let mut far = pose;
    far.translation += DVec3::new(0.0, 0.0, 1.0);
    let solution = ik::solve(robot, &far, &home, &config).expect("solve");
    assert!(!solution.converged);
    assert!(robot.within_limits(&solution.theta));
    let bad = IkConfig {
        waypoints: 0,
        ..IkConfig::default()
    };
    assert!(matches!(
        ik::solve(robot, &pose, &home, &bad),
        Err(kinematics::KinematicsError::InvalidConfig { .. })
    ));
}
