//! Every shipped E3 policy (`pretrained/<robot>/e3/*`, found at build time) plans around the
//! obstacle it sees: on 100 seeded (target, obstacle) pairs drawn as E3 draws them, judged with
//! swept collision checks, it reaches at least 95 % of the targets — and does better than IK
//! straight to the target on the same pairs, which collides wherever the obstacle blocks the
//! way. Natively and in wasm (the pairs and the judging are the page's).

use burn::tensor::Device;
use eval::{Planner, evaluate_pairs, judging_env};
use reachlab_tests::shipped_policies;
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

/// Pairs per policy.
const PAIRS: usize = 100;
/// Seed of the first pair (not the seeds `train obstacles` tables, nor training's).
const FIRST_SEED: u64 = 300_000;
/// The least success each shipped E3 policy must reach (issue 12).
const MIN_SUCCESS: f64 = 0.95;
/// The robots whose E3 policies have shipped; the index must always hold them.
const REQUIRED: &[&str] = &[
    "ur3",
    "abb_irb_120",
    "abb_irb_120_linear_axis",
    "abb_irb_14000_left",
    "abb_irb_14000_right",
    "epson_ls3_b401s",
];

#[wasm_bindgen_test(unsupported = test)]
fn shipped_e3_policies_plan_around_the_obstacle() {
    let device = Device::flex();
    let mut checked = 0;
    for s in shipped_policies().iter().filter(|s| s.dir.contains("/e3/")) {
        let (policy, _) = eval::load_policy(s.json, s.weights, &device)
            .unwrap_or_else(|e| panic!("{}: {e}", s.dir));
        let descriptor = eval::descriptor_of(&policy).expect("descriptor");
        assert_eq!(descriptor.env, EnvId::E3, "{}", s.dir);
        assert!(
            policy.meta().observation_layout.observation_dim > 6,
            "{}: an E3 policy observes the obstacle",
            s.dir
        );
        let pairs_descriptor = env::EnvDescriptor::paper(&descriptor.robot, EnvId::E3);
        let mut pairs = pairs_descriptor.build().expect("pairs");
        let mut env = judging_env(&descriptor).expect("env");
        let (m, _) = evaluate_pairs(
            Planner::Policy(&policy),
            &mut env,
            &mut pairs,
            PAIRS,
            FIRST_SEED,
        )
        .expect("pairs");
        let mut ik_env = judging_env(&pairs_descriptor).expect("env");
        let (ik, _) = evaluate_pairs(
            Planner::StraightIk,
            &mut ik_env,
            &mut pairs,
            PAIRS,
            FIRST_SEED,
        )
        .expect("pairs");
        assert!(
            m.success_rate >= MIN_SUCCESS,
            "{}: success {} on {PAIRS} pairs (IK straight: {})",
            s.dir,
            m.success_rate,
            ik.success_rate
        );
        assert!(
            m.success_rate > ik.success_rate && m.collision_rate < ik.collision_rate,
            "{}: no better than IK straight to the target ({m:?} vs {ik:?})",
            s.dir
        );
        checked += 1;
    }
    for robot in REQUIRED {
        assert!(
            shipped_policies()
                .iter()
                .any(|s| s.dir.starts_with(&format!("{robot}/e3/"))),
            "{robot} has no E3 policy"
        );
    }
    assert!(checked >= REQUIRED.len());
}
