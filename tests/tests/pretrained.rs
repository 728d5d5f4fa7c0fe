//! The policies shipped in `pretrained/`, compiled into the test binary, run where the playground
//! will run them: natively and as wasm (wasm-bindgen-test in Node, burn's flex backend). Each
//! must load from its bytes, describe the environment it was trained in, and reach seeded random
//! targets with the deterministic actor. (`crates/train/tests/cli.rs` checks every folder of
//! `pretrained/` from the files, natively, with the paper's evaluation.)

use burn::tensor::Device;
use env::{ReachConfig, ReachEnv};
use policy::Policy;
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

struct Shipped {
    dir: &'static str,
    json: &'static str,
    weights: &'static [u8],
    robot: &'static str,
    env: EnvId,
    algo: &'static str,
}

const SHIPPED: &[Shipped] = &[
    Shipped {
        dir: "ur3/e1/td3",
        json: include_str!("../../pretrained/ur3/e1/td3/policy.json"),
        weights: include_bytes!("../../pretrained/ur3/e1/td3/actor.bpk"),
        robot: "ur3",
        env: EnvId::E1,
        algo: "td3",
    },
    Shipped {
        dir: "ur3/e2/ddpg",
        json: include_str!("../../pretrained/ur3/e2/ddpg/policy.json"),
        weights: include_bytes!("../../pretrained/ur3/e2/ddpg/actor.bpk"),
        robot: "ur3",
        env: EnvId::E2,
        algo: "ddpg",
    },
];

#[wasm_bindgen_test(unsupported = test)]
fn shipped_policies_load_and_reach_seeded_targets_on_this_target() {
    let device = Device::flex();
    for s in SHIPPED {
        let policy = Policy::from_parts(s.json, s.weights, &device)
            .unwrap_or_else(|e| panic!("{}: {e}", s.dir));
        let meta = policy.meta();
        assert_eq!(meta.algo, s.algo, "{}", s.dir);
        assert_eq!(meta.env["robot"], s.robot, "{}", s.dir);
        assert_eq!(meta.env["env"], s.env.to_string(), "{}", s.dir);
        assert_eq!(
            meta.env["options"]["slerp"], "paper",
            "{}: trained in the paper's env",
            s.dir
        );
        let mut env = ReachEnv::builtin(s.robot, ReachConfig::paper(s.env)).expect("env");
        let (episodes, mut successes) = (10u32, 0u32);
        for k in 0..episodes {
            let (mut obs, _) = env.reset(Some(7_000 + u64::from(k))).expect("reset");
            loop {
                let action = policy.act(&obs).expect("act");
                assert!(
                    action
                        .iter()
                        .all(|a| a.is_finite() && (-1.0..=1.0).contains(a))
                );
                let step = env.step(&action).expect("step");
                if step.done() {
                    successes += u32::from(step.terminated && step.info.is_success);
                    break;
                }
                obs = step.obs;
            }
        }
        assert!(
            successes >= 9,
            "{}: {successes}/{episodes} targets reached",
            s.dir
        );
    }
}
