//! Same inputs, same bits — natively and under wasm-bindgen-test. The golden fingerprints below
//! were computed natively; a wasm run must reproduce them exactly (reachlab uses the pure-Rust
//! libm for every transcendental function so that the targets agree). If a deliberate change
//! alters the numbers, update the constants from the failure message.

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used)]

use kinematics::glam::{DAffine3, DVec3};
use kinematics::{IkConfig, ik};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use reachlab_tests::Fingerprint;
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

/// A seeded walk of env-like IK solves on every robot, fingerprinted.
fn ik_walk() -> u64 {
    let mut print = Fingerprint::default();
    let config = IkConfig::default();
    for id in robots::BUILTIN {
        let package = robots::builtin(id).expect("builtin");
        let env = package.spec.env(EnvId::E1).expect("e1");
        let home_pose = package.robot.ee_pose(&env.home).expect("fk");
        let mut rng = StdRng::seed_from_u64(99);
        let mut q = env.home.clone();
        let mut p = home_pose.translation;
        for _ in 0..200 {
            let step = DVec3::new(
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
            );
            let target_p = env.search_box.clamp(p + step);
            let target = DAffine3 {
                matrix3: home_pose.matrix3,
                translation: target_p,
            };
            let s = ik::solve(&package.robot, &target, &q, &config).expect("solve");
            print.extend(&s.theta);
            print.add(f64::from(s.iterations));
            if s.converged {
                q = s.theta;
                p = target_p;
            }
        }
    }
    print.0
}

const IK_WALK: u64 = 0x97c9_f973_e96a_5181;

#[wasm_bindgen_test(unsupported = test)]
fn ik_walk_is_bit_identical_across_runs_and_targets() {
    let first = ik_walk();
    assert_eq!(first, ik_walk(), "two runs in one process differ");
    assert_eq!(
        first, IK_WALK,
        "IK walk fingerprint {first:#018x} differs from the golden value"
    );
}

/// Seeded random-action rollouts of every robot × env, fingerprinted step by step.
fn env_rollouts() -> u64 {
    use env::{ReachConfig, ReachEnv};
    use rand::rngs::Xoshiro256PlusPlus;
    let mut print = Fingerprint::default();
    for id in robots::BUILTIN {
        for env_id in [EnvId::E1, EnvId::E2] {
            let mut env = ReachEnv::builtin(id, ReachConfig::paper(env_id)).expect("env");
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(7);
            let (obs, _) = env.reset(Some(11)).expect("reset");
            print.extend(
                &obs.desired_goal
                    .iter()
                    .map(|&v| f64::from(v))
                    .collect::<Vec<_>>(),
            );
            for _ in 0..1000 {
                // Half steered toward the target, half random, so episodes also succeed.
                let p = env.achieved();
                let d = env.desired();
                let steer = rng.random_bool(0.5);
                let a: [f32; 3] = core::array::from_fn(|i| {
                    if steer {
                        ((d[i] - p[i]) / 0.04).clamp(-1.0, 1.0)
                    } else {
                        rng.random_range(-1.0..=1.0f32)
                    }
                });
                let step = env.step(&a).expect("step");
                let o = &step.obs;
                for v in o.observation.iter().chain(&o.desired_goal) {
                    print.add(f64::from(*v));
                }
                print.add(f64::from(step.reward));
                print.add(f64::from(
                    u8::from(step.terminated) + 2 * u8::from(step.truncated),
                ));
                print.extend(env.joints());
                if step.done() {
                    env.reset(None).expect("reset");
                }
            }
        }
    }
    print.0
}

const ENV_ROLLOUTS: u64 = 0xcb3b_8536_94ff_dd87;

#[wasm_bindgen_test(unsupported = test)]
fn env_rollouts_are_bit_identical_across_runs_and_targets() {
    let first = env_rollouts();
    assert_eq!(first, env_rollouts(), "two runs in one process differ");
    assert_eq!(
        first, ENV_ROLLOUTS,
        "env rollout fingerprint {first:#018x} differs from the golden value"
    );
}
