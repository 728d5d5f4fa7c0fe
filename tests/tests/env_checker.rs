//! An environment checker in the spirit of Gymnasium's `env_checker`, for every robot × env:
//! spaces and bounds, `compute_reward` equal to the reward `step` returned, reset
//! reproducibility, bad input refused with the state untouched, and 10^5 random steps with no
//! NaN and every invariant holding. Runs natively and under wasm-bindgen-test.

use env::{Cause, EnvError, ReachConfig, ReachEnv};
use gym::GoalEnv;
use kinematics::glam::DVec3;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use reachlab_tests::note;
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

const STEPS_PER_ENV: usize = 100_000;

fn all_envs() -> impl Iterator<Item = (&'static str, EnvId)> {
    robots::BUILTIN
        .into_iter()
        .flat_map(|id| [(id, EnvId::E1), (id, EnvId::E2)])
}

#[wasm_bindgen_test(unsupported = test)]
fn spaces_and_reset_observations_are_consistent() {
    for (id, env_id) in all_envs() {
        let mut env = ReachEnv::builtin(id, ReachConfig::paper(env_id)).expect("env");
        let spaces = env.spaces();
        assert_eq!(spaces.action.dim(), 3);
        assert_eq!(spaces.observation.dim(), 6);
        assert_eq!(spaces.goal.dim(), 3);
        assert_eq!(spaces.flat_dim(), 12);
        let (obs, info) = GoalEnv::reset(&mut env, Some(3)).expect("reset");
        assert_eq!(obs.observation.len(), 6);
        assert_eq!(obs.achieved_goal, obs.observation[..3].to_vec());
        assert_eq!(
            &obs.observation[3..],
            &[0.0; 3],
            "velocity is zero after reset"
        );
        // The declared bounds hold for this task (positions below 1 m).
        assert!(
            spaces.goal.contains(&obs.achieved_goal) && spaces.goal.contains(&obs.desired_goal)
        );
        let spec = env.spec();
        let desired = DVec3::new(
            obs.desired_goal[0].into(),
            obs.desired_goal[1].into(),
            obs.desired_goal[2].into(),
        );
        assert!(
            spec.target_box.contains(desired),
            "{id} {env_id}: target outside the target box"
        );
        assert_eq!(info.is_success, info.position_error < 0.01);
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn reset_is_reproducible_and_seeds_differ() {
    for (id, env_id) in all_envs() {
        let mut a = ReachEnv::builtin(id, ReachConfig::paper(env_id)).expect("env");
        let mut b = ReachEnv::builtin(id, ReachConfig::paper(env_id)).expect("env");
        let (oa, _) = a.reset(Some(42)).expect("reset");
        let (ob, _) = b.reset(Some(42)).expect("reset");
        assert_eq!(oa, ob);
        // Unseeded resets continue the stream identically too.
        assert_eq!(
            a.reset(None).expect("reset").0,
            b.reset(None).expect("reset").0
        );
        let (oc, _) = b.reset(Some(43)).expect("reset");
        assert_ne!(oa.desired_goal, oc.desired_goal);
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn bad_input_is_refused_and_leaves_the_state_untouched() {
    let mut env = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E2)).expect("env");
    env.reset(Some(1)).expect("reset");
    let before = env.state();
    for bad in [
        &[f32::NAN, 0.0, 0.0][..],
        &[0.0, f32::INFINITY, 0.0],
        &[0.0, 0.0],
        &[0.0; 4],
    ] {
        assert!(
            matches!(env.step(bad), Err(EnvError::InvalidAction { .. })),
            "{bad:?}"
        );
        assert_eq!(env.state(), before);
    }
    assert!(matches!(
        GoalEnv::step(&mut env, &[f32::NAN, 0.0, 0.0]),
        Err(gym::GymError::InvalidAction { .. })
    ));
    assert!(matches!(
        env.set_target([5.0, 0.0, 0.0]),
        Err(EnvError::OutsideAllowedRegion { what: "target", .. })
    ));
    assert!(matches!(
        env.set_target([f32::NAN, 0.0, 0.0]),
        Err(EnvError::OutsideAllowedRegion { .. })
    ));
    assert!(matches!(
        env.set_obstacle_centre([0.0, 0.0, -1.0]),
        Err(EnvError::OutsideAllowedRegion {
            what: "obstacle",
            ..
        })
    ));
    assert_eq!(env.state(), before);
    let mut e1 = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E1)).expect("env");
    assert!(matches!(
        e1.set_obstacle_centre([0.3, 0.0, 0.1]),
        Err(EnvError::NoObstacle)
    ));
    // Actions beyond [-1, 1] are clipped, not refused.
    let mut clipped = env.clone();
    let big = clipped.step(&[5.0, -7.0, 0.0]).expect("step");
    let mut unit = env.clone();
    let one = unit.step(&[1.0, -1.0, 0.0]).expect("step");
    assert_eq!(big.info.command, one.info.command);
    // Stepping after the end is refused.
    while !env.is_done() {
        env.step(&[1.0, 1.0, 1.0]).expect("step");
    }
    let ended = env.state();
    assert!(matches!(env.step(&[0.0; 3]), Err(EnvError::NeedsReset)));
    assert_eq!(env.state(), ended);
    // Bad settings at construction.
    let bad = ReachConfig {
        action_step_factor: f32::NAN,
        ..ReachConfig::paper(EnvId::E1)
    };
    assert!(matches!(
        ReachEnv::builtin("ur3", bad),
        Err(EnvError::InvalidConfig { .. })
    ));
    assert!(matches!(
        ReachEnv::builtin("kuka", ReachConfig::paper(EnvId::E1)),
        Err(EnvError::Spec(_))
    ));
}

#[wasm_bindgen_test(unsupported = test)]
fn random_steps_keep_every_invariant() {
    let mut totals = Vec::new();
    for (id, env_id) in all_envs() {
        let mut env = ReachEnv::builtin(id, ReachConfig::paper(env_id)).expect("env");
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(17);
        let search = env.spec().search_box;
        env.reset(Some(5)).expect("reset");
        let (mut episodes, mut successes) = (0, 0);
        let mut causes = std::collections::BTreeMap::<&str, usize>::new();
        let mut steps_in_episode = 0;
        for _ in 0..STEPS_PER_ENV {
            let a = [
                rng.random_range(-1.0..=1.0f32),
                rng.random_range(-1.0..=1.0f32),
                rng.random_range(-1.0..=1.0f32),
            ];
            let step = env.step(&a).expect("step");
            steps_in_episode += 1;
            let o = &step.obs;
            assert!(
                o.observation
                    .iter()
                    .chain(&o.achieved_goal)
                    .chain(&o.desired_goal)
                    .all(|v| v.is_finite())
            );
            assert!(step.reward.is_finite() && step.reward <= 0.0);
            assert!(
                env.robot().within_limits(env.joints()),
                "{id} {env_id}: joints beyond limits"
            );
            // compute_reward is the reward step returned.
            assert_eq!(
                env.compute_reward(&o.achieved_goal, &o.desired_goal, Some(&step.info))
                    .expect("reward"),
                step.reward
            );
            assert_eq!(step.info.is_success, step.terminated);
            assert_eq!(step.truncated, step.info.cause.is_some());
            let p = DVec3::new(
                o.achieved_goal[0].into(),
                o.achieved_goal[1].into(),
                o.achieved_goal[2].into(),
            );
            if !step.truncated {
                assert!(
                    search.contains(p),
                    "{id} {env_id}: tool left the search box without truncation"
                );
            }
            if step.info.cause == Some(Cause::OutOfSearchBox) {
                assert!(!step.info.inside_search_box && step.info.ik.is_none());
            }
            assert!(steps_in_episode <= env.max_episode_steps());
            if step.done() {
                episodes += 1;
                successes += usize::from(step.terminated);
                if let Some(c) = step.info.cause {
                    *causes.entry(c.as_str()).or_default() += 1;
                }
                env.reset(None).expect("reset");
                steps_in_episode = 0;
            }
        }
        totals.push(format!(
            "{id} {env_id}: {episodes} episodes, {successes} successes, ends {causes:?}"
        ));
    }
    for t in &totals {
        note(t);
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn options_beyond_the_paper_behave() {
    // A refused step with keep_state_on_rejection leaves the joints where they were.
    let config = ReachConfig {
        keep_state_on_rejection: true,
        ..ReachConfig::paper(EnvId::E2)
    };
    let mut env = ReachEnv::builtin("ur3", config).expect("env");
    env.reset(Some(0)).expect("reset");
    // Steer straight at the obstacle (it is 0.08 m below the E2 home) until a step is refused.
    let mut refused = None;
    for _ in 0..20 {
        let before = env.joints().to_vec();
        let p = env.achieved();
        let o = env.obstacle().expect("obstacle").centre;
        let a: [f32; 3] = core::array::from_fn(|i| ((o[i] as f32 - p[i]) / 0.04).clamp(-1.0, 1.0));
        let step = env.step(&a).expect("step");
        if matches!(
            step.info.cause,
            Some(Cause::ObstacleCollision | Cause::SelfCollision)
        ) {
            refused = Some((before, step));
            break;
        }
        if step.done() {
            break;
        }
    }
    let (before, step) = refused.expect("the obstacle is reached");
    assert_eq!(env.joints(), &before[..]);
    assert_eq!(&step.obs.observation[3..], &[0.0; 3]);

    // Swept checks refuse at least what the end-point check refuses, on the same commands.
    let mut paper = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E2)).expect("env");
    let mut swept = ReachEnv::builtin(
        "ur3",
        ReachConfig {
            swept_collision_check: true,
            ..ReachConfig::paper(EnvId::E2)
        },
    )
    .expect("env");
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    for _ in 0..300 {
        paper.reset(Some(9)).expect("reset");
        let state = paper.state();
        swept.set_state(&state).expect("state");
        let a = [
            rng.random_range(-1.0..=1.0f32),
            rng.random_range(-1.0..=1.0f32),
            rng.random_range(-1.0..=1.0f32),
        ];
        let (p, s) = (paper.step(&a).expect("step"), swept.step(&a).expect("step"));
        if p.info.ik.is_some_and(|v| !v.accepted) {
            assert!(s.info.ik.is_some_and(|v| !v.accepted));
        }
    }

    // The quintic profile: same positions, the paper-era residual velocity ≈ 0.00985 Δθ/s.
    let mut lspb =
        ReachEnv::builtin("epson_ls3_b401s", ReachConfig::paper(EnvId::E1)).expect("env");
    let mut quintic = ReachEnv::builtin(
        "epson_ls3_b401s",
        ReachConfig {
            profile: kinematics::trajectory::Profile::Quintic,
            ..ReachConfig::paper(EnvId::E1)
        },
    )
    .expect("env");
    lspb.reset(Some(2)).expect("reset");
    quintic.reset(Some(2)).expect("reset");
    let (a, b) = (
        lspb.step(&[0.5, 0.5, -0.5]).expect("step"),
        quintic.step(&[0.5, 0.5, -0.5]).expect("step"),
    );
    assert_eq!(a.obs.achieved_goal, b.obs.achieved_goal);
    let ratio = b.obs.observation[3] / a.obs.observation[3];
    assert!((ratio - 0.009_850_6 / 0.225).abs() < 1e-3, "{ratio}");
}

#[wasm_bindgen_test(unsupported = test)]
fn a_failure_penalty_charges_the_failed_step_and_nothing_else() {
    // The same commands in the paper's E2 and in E2 with a failure penalty: the same episode,
    // the same rewards, but for the failed step's, which costs exactly the penalty more.
    let mut paper = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E2)).expect("env");
    let penalised_config = ReachConfig {
        failure_penalty: Some(1.0),
        ..ReachConfig::paper(EnvId::E2)
    };
    let mut penalised = ReachEnv::builtin("ur3", penalised_config).expect("env");
    assert_eq!(paper.spec().failure_penalty, 0.0);
    assert_eq!(penalised.spec().failure_penalty, 1.0);
    paper.reset(Some(0)).expect("reset");
    penalised.reset(Some(0)).expect("reset");
    let mut failed = None;
    for _ in 0..20 {
        let p = paper.achieved();
        let o = paper.obstacle().expect("obstacle").centre;
        let a: [f32; 3] = core::array::from_fn(|i| ((o[i] as f32 - p[i]) / 0.04).clamp(-1.0, 1.0));
        let (x, y) = (
            paper.step(&a).expect("step"),
            penalised.step(&a).expect("step"),
        );
        assert_eq!(x.obs, y.obs);
        assert_eq!((x.terminated, x.truncated), (y.terminated, y.truncated));
        assert_eq!(x.info.cause, y.info.cause);
        // `compute_reward` with the step's info charges the same.
        let relabelled = penalised
            .compute_reward(&y.obs.achieved_goal, &y.obs.desired_goal, Some(&y.info))
            .expect("reward");
        assert_eq!(relabelled, y.reward);
        if x.done() {
            failed = Some((x, y));
            break;
        }
        assert_eq!(x.reward, y.reward);
    }
    let (x, y) = failed.expect("the obstacle is reached");
    assert!(
        matches!(
            x.info.cause,
            Some(Cause::ObstacleCollision | Cause::SelfCollision)
        ),
        "{:?}",
        x.info.cause
    );
    assert_eq!(y.reward, x.reward - 1.0);
}
