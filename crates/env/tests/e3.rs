//! E3, beyond the paper: an obstacle drawn every episode, observed by the policy, checked along
//! every trajectory sample. Natively and in wasm.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use env::{Cause, EnvError, ReachConfig, ReachEnv, reach_reward};
use gym::GoalEnv;
use kinematics::glam::DVec3;
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

fn e3(robot: &str) -> ReachEnv {
    ReachEnv::builtin(robot, ReachConfig::paper(EnvId::E3)).unwrap()
}

#[wasm_bindgen_test(unsupported = test)]
fn every_draw_lies_in_its_region_clear_of_the_target_and_the_robot_at_home_and_at_the_goal() {
    for id in robots::BUILTIN {
        let mut env = e3(id);
        let rule = env
            .spec()
            .random_obstacle
            .expect("e3 has a random obstacle");
        let home = env.spec().home.clone();
        let tool = env.robot().ee_pose(&home).unwrap().translation;
        let margin = 2.0 * env.spec().distance_threshold;
        let mut centres = Vec::new();
        for seed in 0..60 {
            env.reset(Some(seed)).unwrap();
            let o = *env.obstacle().unwrap();
            assert!(rule.region.contains(o.centre), "{id} seed {seed}: {o:?}");
            assert!((rule.radius[0]..=rule.radius[1]).contains(&o.radius));
            let target = DVec3::from_array(env.desired().map(f64::from));
            assert!(
                o.centre.distance(target) >= o.radius + margin,
                "{id}: on the target"
            );
            assert!(
                o.centre.distance(tool) >= o.radius + margin,
                "{id}: on the tool"
            );
            let mut arm = env.arm().clone();
            assert!(
                !arm.overlaps(&home, &o.aabb()).unwrap(),
                "{id}: on the robot"
            );
            // Nor on the robot reaching the target: the episode can be solved.
            let (goal, verdict) = env.evaluate_command(&home, env.desired()).unwrap();
            assert!(verdict.converged, "{id} seed {seed}");
            assert!(
                !arm.overlaps(&goal, &o.aabb()).unwrap(),
                "{id} seed {seed}: on the robot at its goal pose"
            );
            centres.push(o.centre);
        }
        // Random, not one place.
        assert!(centres.windows(2).any(|w| w[0] != w[1]), "{id}");
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_same_seed_gives_the_same_episode_and_the_observation_carries_the_obstacle() {
    let (mut a, mut b) = (e3("ur3"), e3("ur3"));
    assert_eq!(a.spaces().observation.dim(), 10);
    assert!(a.config().swept_collision_check, "E3 checks every sample");
    for seed in [0, 7, 123] {
        let (oa, _) = a.reset(Some(seed)).unwrap();
        let (ob, _) = b.reset(Some(seed)).unwrap();
        assert_eq!(oa, ob);
        let o = a.obstacle().unwrap();
        assert_eq!(oa.observation.len(), 10);
        let c = o.centre.to_array().map(|v| v as f32);
        assert_eq!(oa.observation[6..9], c);
        assert_eq!(oa.observation[9], o.radius as f32);
        for _ in 0..5 {
            let sa = a.step(&[0.3, -0.2, 0.1]).unwrap();
            let sb = b.step(&[0.3, -0.2, 0.1]).unwrap();
            assert_eq!(sa.obs, sb.obs);
            assert_eq!(sa.reward.to_bits(), sb.reward.to_bits());
            if sa.terminated || sa.truncated {
                break;
            }
        }
    }
    // E1 and E2 observe what the paper's env observes.
    let e2 = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E2)).unwrap();
    assert_eq!(e2.spaces().observation.dim(), 6);
    assert_eq!(e2.observation().observation.len(), 6);
}

/// HER relabels the goals of a stored transition; its reward keeps the obstacle it observed.
#[wasm_bindgen_test(unsupported = test)]
fn a_relabelled_reward_uses_the_observed_obstacle() {
    let mut env = e3("ur3");
    let (obs, _) = env.reset(Some(4)).unwrap();
    let (achieved, desired) = (obs.achieved_goal.clone(), obs.desired_goal.clone());
    let here = env
        .compute_reward_observed(&obs.observation, &achieved, &desired)
        .unwrap();
    assert_eq!(here, env.reward(&achieved, &desired).unwrap());
    // Another episode's obstacle, as stored in another transition.
    let mut other = obs.observation.clone();
    other[6] += 0.05;
    other[9] = 0.02;
    let there = env
        .compute_reward_observed(&other, &achieved, &desired)
        .unwrap();
    let o = env.obstacle().unwrap();
    let mut moved = o.at(o.centre + DVec3::new(f64::from(0.05f32), 0.0, 0.0));
    moved.centre.x = f64::from(other[6]);
    assert_eq!(
        there,
        reach_reward(&achieved, &desired, Some(&moved), env.task().threshold()).unwrap()
    );
    assert_ne!(here, there);
    assert!(
        env.compute_reward_observed(&other[..6], &achieved, &desired)
            .is_err()
    );
}

/// A step whose both end poses are clear of a small sphere, but whose trajectory passes through
/// it: the end-pose check accepts it, the swept check refuses it.
#[wasm_bindgen_test(unsupported = test)]
fn swept_checks_catch_a_move_through_the_obstacle() {
    let mut env = e3("ur3");
    env.reset(Some(2)).unwrap();
    // Out of the way first, in the far corner of the search box.
    let sb = env.spec().search_box;
    env.set_obstacle([sb.max.x, sb.max.y, sb.max.z], Some(0.004))
        .unwrap();
    let start = env.state();
    let action = [0.0, -1.0, 0.0];
    let step = env.step(&action).unwrap();
    assert!(step.info.ik.unwrap().accepted, "{:?}", step.info);
    let command = step.info.command.unwrap();
    // A 4 mm sphere that the robot halfway along the move overlaps, but neither end pose: near
    // the tool's mid-path position, off to a side.
    let m = env.last_move().unwrap().clone();
    let mut q = vec![0.0; m.from.len()];
    let n = env.config().timing.samples();
    assert!(env.arm().move_sample(n / 2, &mut q));
    let mid = env.robot().ee_pose(&q).unwrap().translation;
    let mut arm = env.arm().clone();

    let mut spot = None;
    'search: for dir in [
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Z,
        DVec3::NEG_Z,
        DVec3::Y,
        DVec3::NEG_Y,
    ] {
        for k in 0..150 {
            let c = mid + dir * (0.001 * f64::from(k));
            let b = geometry::Obstacle::sphere(c, 0.004).aabb();
            if arm.overlaps(&q, &b).unwrap()
                && !arm.overlaps(&m.from, &b).unwrap()
                && !arm.overlaps(&m.to, &b).unwrap()
            {
                spot = Some(c);
                break 'search;
            }
        }
    }
    let spot = spot.expect("a spot the move sweeps through");
    // Back to the start, the sphere on the way.
    env.set_state(&start).unwrap();
    env.set_obstacle(spot.to_array(), Some(0.004)).unwrap();
    let (_, end_check) = env.evaluate_command(&start.joints, command).unwrap();
    assert!(end_check.accepted, "the end pose is clear: {end_check:?}");
    let step = env.step(&action).unwrap();
    let verdict = step.info.ik.unwrap();
    assert_eq!(verdict.swept_collision, Some(Cause::ObstacleCollision));
    assert!(!verdict.accepted && step.truncated);
    assert_eq!(step.info.cause, Some(Cause::ObstacleCollision));
    // The failed step pays E3's failure penalty beside E2's reward; compute_reward keeps it
    // with the step's info.
    let penalty = env.spec().failure_penalty as f32;
    assert!(penalty > 0.0, "E3 charges failures");
    let (a, d) = (&step.obs.achieved_goal, &step.obs.desired_goal);
    assert_eq!(step.reward, env.reward(a, d).unwrap() - penalty);
    assert_eq!(
        env.compute_reward(a, d, Some(&step.info)).unwrap(),
        step.reward
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn only_e3_charges_a_failed_step() {
    for robot in robots::BUILTIN {
        let package = robots::builtin(robot).unwrap();
        for (id, charged) in [(EnvId::E1, false), (EnvId::E2, false), (EnvId::E3, true)] {
            let penalty = package.spec.env(id).unwrap().failure_penalty;
            assert_eq!(penalty > 0.0, charged, "{robot} {id}");
        }
    }
    // A command outside the search box fails: E1 pays nothing for it, E3 its penalty.
    for (id, charged) in [(EnvId::E1, false), (EnvId::E3, true)] {
        let mut env = ReachEnv::builtin("ur3", ReachConfig::paper(id)).unwrap();
        env.reset(Some(5)).unwrap();
        if id == EnvId::E3 {
            // Out of the way: a small sphere in the search box's top corner.
            let top = env.spec().search_box.max;
            env.set_obstacle(top.to_array(), Some(0.004)).unwrap();
        }
        let mut step = env.step(&[0.0, 0.0, -1.0]).unwrap();
        while step.info.cause != Some(Cause::OutOfSearchBox) {
            assert!(!step.done(), "{id}: {:?}", step.info);
            step = env.step(&[0.0, 0.0, -1.0]).unwrap();
        }
        let (a, d) = (&step.obs.achieved_goal, &step.obs.desired_goal);
        let goal_part = env.reward(a, d).unwrap();
        let expected = if charged {
            goal_part - env.spec().failure_penalty as f32
        } else {
            goal_part
        };
        assert_eq!(step.reward.to_bits(), expected.to_bits(), "{id}");
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_bad_obstacle_is_a_typed_error_and_changes_nothing() {
    let mut env = e3("ur3");
    env.reset(Some(9)).unwrap();
    let before = env.state();
    let c = env.obstacle().unwrap().centre.to_array();
    for r in [-0.01, 0.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            env.set_obstacle(c, Some(r)),
            Err(EnvError::InvalidObstacle { .. })
        ));
    }
    assert!(matches!(
        env.set_obstacle([f64::NAN, 0.0, 0.0], None),
        Err(EnvError::OutsideAllowedRegion { .. })
    ));
    // On the tool: inside the robot.
    let tool = env.achieved().map(f64::from);
    assert!(matches!(
        env.set_obstacle(tool, Some(0.02)),
        Err(EnvError::InvalidObstacle { .. })
    ));
    assert_eq!(env.state(), before);
    // E1 has none to place.
    let mut e1 = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E1)).unwrap();
    assert!(matches!(
        e1.set_obstacle(c, None),
        Err(EnvError::NoObstacle)
    ));
}
