//! The reach environment replays the paper's own episodes (`env_traces.json`) step for step.
//!
//! - Closed loop (the env carries its own state from step to step) for the robots the paper's
//!   simulator tracks exactly (largest tracking error ≤ 1e-5 m: UR3, IRB 14000 left and right,
//!   Epson): every step's command, box test, IK verdict, achieved goal, observation velocity,
//!   reward, flags and cause.
//! - Open loop (each step starts from the recorded joints and tool position) for every robot,
//!   including the dynamics-affected ones: the command exactly in float32, the box test, the IK
//!   verdict and target joints; positions, velocity and reward where the recorded tracking error
//!   is below 1e-5 m.
//!
//! Runs natively and under wasm-bindgen-test.

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used)]

use env::{Cause, EnvState, ReachConfig, ReachEnv};
use gym::Step;
use reachlab_tests::{entries, f64s, note, reference};
use robots::EnvId;
use serde_json::Value;
use wasm_bindgen_test::wasm_bindgen_test;

const POSITION_TOL: f64 = 1e-6;
const VELOCITY_TOL: f64 = 1e-4;
const REWARD_TOL: f64 = 1e-6;
/// IK result from the recorded joints (open loop).
const THETA_TOL: f64 = 1e-6;
/// IK result in closed loop: starts differ by the simulator's ~1e-7 tracking error and the
/// redundant arms drift along their self-motion (the tool position still agrees to 1e-6 m).
const THETA_TOL_CLOSED_LOOP: f64 = 1e-4;
const TRACKING_EXACT: f64 = 1e-5;

fn f32s(v: &Value) -> Vec<f32> {
    f64s(v).into_iter().map(|x| x as f32).collect()
}

fn f32x3(v: &Value) -> [f32; 3] {
    let x = f32s(v);
    [x[0], x[1], x[2]]
}

fn max_abs_diff(a: &[f32], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (f64::from(*x) - y).abs())
        .fold(0.0, f64::max)
}

/// The cause the recording implies for a step.
fn recorded_cause(step: &Value, max_steps: u32) -> Option<Cause> {
    let t = step["t"].as_u64().expect("t") as u32;
    if !step["inside_search_box"].as_bool().expect("inside") {
        return Some(Cause::OutOfSearchBox);
    }
    let ik = &step["ik"];
    let flag = |k: &str| ik[k].as_bool().unwrap_or_else(|| panic!("ik.{k}"));
    if !flag("ok") {
        return Some(if !flag("converged") {
            Cause::IkNotConverged
        } else if flag("is_close_singularity") {
            Cause::NearSingular
        } else if flag("is_self_collision") {
            Cause::SelfCollision
        } else {
            Cause::ObstacleCollision
        });
    }
    (t + 1 >= max_steps).then_some(Cause::TimeLimit)
}

/// Checks the IK verdict of a step against the recording.
fn check_ik(label: &str, step: &Value, ours: &Step<env::ReachInfo>, theta: &[f64], theta_tol: f64) {
    let inside = step["inside_search_box"].as_bool().expect("inside");
    assert_eq!(
        ours.info.inside_search_box, inside,
        "{label}: search-box test"
    );
    match (&ours.info.ik, inside) {
        (None, false) => {}
        (Some(v), true) => {
            let ik = &step["ik"];
            let flag = |k: &str| ik[k].as_bool().unwrap_or_else(|| panic!("ik.{k}"));
            assert_eq!(v.converged, flag("converged"), "{label}: converged");
            assert_eq!(
                v.near_singular,
                flag("is_close_singularity"),
                "{label}: singular"
            );
            assert_eq!(
                v.self_collision,
                flag("is_self_collision"),
                "{label}: self-collision"
            );
            assert_eq!(
                v.obstacle_collision,
                flag("is_external_collision"),
                "{label}: obstacle"
            );
            assert_eq!(v.accepted, flag("ok"), "{label}: accepted");
            if v.converged {
                let target = f64s(&ik["theta_target"]);
                let d = theta
                    .iter()
                    .zip(&target)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(d <= theta_tol, "{label}: IK result differs by {d:e}");
            }
        }
        (v, _) => panic!(
            "{label}: IK called {} but the recording says inside = {inside}",
            v.is_some()
        ),
    }
}

fn episodes(trace: &Value) -> Vec<&Value> {
    let mut all: Vec<&Value> = trace["episodes"]
        .as_array()
        .expect("episodes")
        .iter()
        .collect();
    if let Some(extra) = trace.get("extra_episodes").and_then(Value::as_array) {
        all.extend(extra);
    }
    all
}

#[wasm_bindgen_test(unsupported = test)]
fn closed_loop_replay_matches_the_exactly_tracked_robots() {
    let Some(doc) = reference("env_traces.json") else {
        return;
    };
    let mut replayed = 0;
    for (key, trace) in entries(&doc["traces"]) {
        let tracking = trace["tracking"]["max_error_m"].as_f64().expect("tracking");
        if trace["dynamics_affected"].as_bool() == Some(true) || tracking > TRACKING_EXACT {
            continue;
        }
        let robot = trace["robot"].as_str().expect("robot");
        let env_id: EnvId = trace["env"].as_str().expect("env").parse().expect("env id");
        let mut env = ReachEnv::builtin(robot, ReachConfig::paper(env_id)).expect("env");
        let (mut steps, mut worst_p, mut worst_v, mut worst_r) = (0, 0.0f64, 0.0f64, 0.0f64);
        let mut worst_drift = 0.0f64;
        for (e, episode) in episodes(trace).into_iter().enumerate() {
            env.reset(None).expect("reset");
            env.set_target(f32x3(&episode["desired_goal"]))
                .expect("target");
            let initial = &episode["initial"];
            let d = max_abs_diff(
                &env.observation().observation,
                &f64s(&initial["observation"]),
            );
            assert!(
                d <= POSITION_TOL,
                "{key} episode {e}: initial observation off by {d:e}"
            );
            let recorded = episode["steps"].as_array().expect("steps");
            // The simulator missed each commanded point by `tracking_error` (≤ 1.4e-7 m for
            // these robots), and the next command starts from where it landed: in closed loop
            // the recorded positions drift from ours by at most the sum of those misses.
            let mut drift = 0.0;
            for (t, step) in recorded.iter().enumerate() {
                let label = format!("{key} episode {e} step {t}");
                let previous_drift = drift;
                drift += step["tracking_error"].as_f64().unwrap_or(0.0);
                let action = f32s(&step["action"]);
                let ours = env.step(&action).expect("step");
                let p_cmd = ours.info.command.expect("command");
                let d = max_abs_diff(&p_cmd, &f64s(&step["p_cmd"]));
                assert!(
                    d <= POSITION_TOL + previous_drift,
                    "{label}: command off by {d:e}"
                );
                check_ik(&label, step, &ours, env.joints(), THETA_TOL_CLOSED_LOOP);
                let d = max_abs_diff(&ours.obs.achieved_goal, &f64s(&step["achieved_goal"]));
                worst_p = worst_p.max(d);
                worst_drift = worst_drift.max(drift);
                assert!(
                    d <= POSITION_TOL + drift,
                    "{label}: achieved goal off by {d:e} (drift bound {drift:e})"
                );
                let v_ref = &f64s(&step["observation"])[3..];
                let d = max_abs_diff(&ours.obs.observation[3..], v_ref);
                worst_v = worst_v.max(d);
                assert!(
                    d <= VELOCITY_TOL,
                    "{label}: observation velocity off by {d:e}"
                );
                let d = (f64::from(ours.reward) - step["reward"].as_f64().expect("reward")).abs();
                worst_r = worst_r.max(d);
                // The reward is 1-Lipschitz in the position (2-Lipschitz in E2).
                assert!(
                    d <= REWARD_TOL + 2.0 * drift,
                    "{label}: reward off by {d:e}"
                );
                assert_eq!(
                    ours.terminated,
                    step["terminated"].as_bool().expect("terminated"),
                    "{label}: terminated"
                );
                assert_eq!(
                    ours.truncated,
                    step["truncated"].as_bool().expect("truncated"),
                    "{label}: truncated"
                );
                assert_eq!(
                    ours.info.cause,
                    recorded_cause(step, env.max_episode_steps()),
                    "{label}: cause"
                );
                assert_eq!(
                    ours.info.is_success,
                    step["info"]["is_success"].as_bool().expect("is_success")
                );
                assert_eq!(ours.done(), t + 1 == recorded.len(), "{label}: episode end");
                steps += 1;
            }
        }
        replayed += 1;
        note(&format!(
            "{key} (closed loop): {steps} steps identical in logic; max |Δ| achieved {worst_p:.1e} m \
             (recorded drift up to {worst_drift:.1e} m), velocity {worst_v:.1e} m/s, reward {worst_r:.1e}"
        ));
    }
    assert!(replayed > 0, "no exactly tracked trace to replay");
}

#[wasm_bindgen_test(unsupported = test)]
fn open_loop_replay_matches_every_robot() {
    let Some(doc) = reference("env_traces.json") else {
        return;
    };
    for (key, trace) in entries(&doc["traces"]) {
        let robot = trace["robot"].as_str().expect("robot");
        let env_id: EnvId = trace["env"].as_str().expect("env").parse().expect("env id");
        let mut env = ReachEnv::builtin(robot, ReachConfig::paper(env_id)).expect("env");
        let dynamics_affected = trace["dynamics_affected"].as_bool() == Some(true);
        let (mut steps, mut compared) = (0, 0);
        for (e, episode) in episodes(trace).into_iter().enumerate() {
            let desired = f32x3(&episode["desired_goal"]);
            let initial = &episode["initial"];
            let mut previous = (
                f64s(&initial["theta"]),
                f32x3(&initial["achieved_goal"]),
                [0.0f32; 3],
            );
            for (t, step) in episode["steps"]
                .as_array()
                .expect("steps")
                .iter()
                .enumerate()
            {
                let label = format!("{key} episode {e} step {t} (open loop)");
                env.set_state(&EnvState {
                    joints: previous.0.clone(),
                    achieved: previous.1,
                    velocity: previous.2,
                    desired,
                    obstacle_centre: env.obstacle().map(|o| o.centre.to_array()),
                    obstacle_radius: env.obstacle().map(|o| o.radius),
                    elapsed_steps: t as u32,
                    done: false,
                })
                .expect("state");
                let ours = env.step(&f32s(&step["action"])).expect("step");
                // The command, exactly in float32.
                let p_cmd = ours.info.command.expect("command");
                assert_eq!(p_cmd, f32x3(&step["p_cmd"]), "{label}: command");
                check_ik(&label, step, &ours, env.joints(), THETA_TOL);
                // The reward formula on the recorded positions.
                let achieved = f32x3(&step["achieved_goal"]);
                let r = env.reward(&achieved, &desired).expect("reward");
                let d = (f64::from(r) - step["reward"].as_f64().expect("reward")).abs();
                assert!(d <= REWARD_TOL, "{label}: reward formula off by {d:e}");
                // Positions and velocity where the simulator tracked the move exactly.
                let tracking = step["tracking_error"].as_f64().unwrap_or(0.0);
                if !dynamics_affected && tracking < TRACKING_EXACT {
                    let d = max_abs_diff(&ours.obs.achieved_goal, &f64s(&step["achieved_goal"]));
                    assert!(d <= POSITION_TOL, "{label}: achieved goal off by {d:e}");
                    let d =
                        max_abs_diff(&ours.obs.observation[3..], &f64s(&step["observation"])[3..]);
                    assert!(d <= VELOCITY_TOL, "{label}: velocity off by {d:e}");
                    assert_eq!(
                        ours.terminated,
                        step["terminated"].as_bool().expect("terminated"),
                        "{label}"
                    );
                    assert_eq!(
                        ours.truncated,
                        step["truncated"].as_bool().expect("truncated"),
                        "{label}"
                    );
                    assert_eq!(
                        ours.info.cause,
                        recorded_cause(step, env.max_episode_steps()),
                        "{label}"
                    );
                    compared += 1;
                }
                let obs = f64s(&step["observation"]);
                previous = (
                    f64s(&step["theta"]),
                    achieved,
                    [obs[3] as f32, obs[4] as f32, obs[5] as f32],
                );
                steps += 1;
            }
        }
        note(&format!(
            "{key} (open loop): {steps} steps: commands exact, box tests and IK verdicts identical; positions compared on {compared}{}",
            if dynamics_affected {
                " (dynamics-affected: logic only)"
            } else {
                ""
            }
        ));
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn ik_targets_are_built_exactly_as_the_paper_builds_them() {
    let Some(doc) = reference("ik_cases.json") else {
        return;
    };
    for (id, entry) in entries(&doc["robots"]) {
        for case in entry["cases"].as_array().expect("cases") {
            let q = f64s(&case["target"]["q_wxyz_f32"]);
            let ours =
                env::paper_target_rotation([q[0] as f32, q[1] as f32, q[2] as f32, q[3] as f32]);
            let t = reachlab_tests::affine(&case["target"]["T_as_passed"]);
            assert_eq!(ours, t.matrix3, "{id}: target rotation");
        }
        // And the env's home orientation is the spec's.
        let package = robots::builtin(id).expect("robot");
        let home = &package.spec.env(EnvId::E1).expect("e1").home;
        let q0 = kinematics::rotation::quat_from_matrix(
            &package.robot.ee_pose(home).expect("fk").matrix3,
        );
        let q_ref = f64s(&entry["q_0_wxyz_f32"]);
        for (a, b) in q0.iter().zip(&q_ref) {
            assert!((a - b).abs() < 1e-7, "{id}: q_0 {q0:?} vs {q_ref:?}");
        }
    }
}
