//! The policies shipped in `pretrained/` (every folder, found at build time and compiled into the
//! test binary) run where the playground runs them: natively and as wasm (wasm-bindgen-test in
//! Node, burn's flex backend). Each must load from its bytes, rebuild the environment it was
//! trained in from its own description, and reach seeded random targets with the deterministic
//! actor. (`crates/train/tests/cli.rs` checks every folder from the files, natively, with the
//! paper's evaluation.)

use burn::tensor::Device;
use reachlab_tests::shipped_policies;
use wasm_bindgen_test::wasm_bindgen_test;

/// The paper's 22 trainings (Tables 1-6); the index must always hold them.
const REQUIRED: [&str; 22] = [
    // Tables 3 and 5: TD3 in E1, every robot.
    "ur3/e1/td3",
    "abb_irb_120/e1/td3",
    "abb_irb_120_linear_axis/e1/td3",
    "abb_irb_14000_left/e1/td3",
    "abb_irb_14000_right/e1/td3",
    "epson_ls3_b401s/e1/td3",
    // Tables 4 and 6: DDPG in E2, every robot.
    "ur3/e2/ddpg",
    "abb_irb_120/e2/ddpg",
    "abb_irb_120_linear_axis/e2/ddpg",
    "abb_irb_14000_left/e2/ddpg",
    "abb_irb_14000_right/e2/ddpg",
    "epson_ls3_b401s/e2/ddpg",
    // Tables 1 and 2: the UR3's other algorithms, with and without HER, in E1 and E2.
    "ur3/e1/ddpg",
    "ur3/e1/ddpg_her",
    "ur3/e1/sac",
    "ur3/e1/sac_her",
    "ur3/e1/td3_her",
    "ur3/e2/ddpg_her",
    "ur3/e2/sac",
    "ur3/e2/sac_her",
    "ur3/e2/td3",
    "ur3/e2/td3_her",
];

#[wasm_bindgen_test(unsupported = test)]
fn shipped_policies_load_and_reach_seeded_targets_on_this_target() {
    let device = Device::flex();
    let shipped = shipped_policies();
    for required in REQUIRED {
        assert!(
            shipped.iter().any(|s| s.dir == required),
            "pretrained/{required} is missing"
        );
    }
    for s in shipped {
        let (policy, mut env) = eval::load_policy(s.json, s.weights, &device)
            .unwrap_or_else(|e| panic!("{}: {e}", s.dir));
        let descriptor = eval::descriptor_of(&policy).expect("descriptor");
        // The folder names the robot, environment and algorithm the policy file records.
        let parts: Vec<&str> = s.dir.split('/').collect();
        assert_eq!(parts.len(), 3, "{}: not <robot>/<env>/<algo>", s.dir);
        assert_eq!(descriptor.robot, parts[0], "{}", s.dir);
        assert_eq!(descriptor.env.as_str(), parts[1], "{}", s.dir);
        // `<algo>` or `<algo>-<variant>` (a recipe of our own beside the faithful one).
        let algo = parts[2].split_once('-').map_or(parts[2], |(a, _)| a);
        assert_eq!(policy.meta().algo, algo, "{}", s.dir);
        assert_eq!(env.descriptor(), descriptor, "{}", s.dir);
        let (episodes, mut successes) = (10u32, 0u32);
        for k in 0..episodes {
            env.reset(Some(7_000 + u64::from(k))).expect("reset");
            let r = eval::rollout(&policy, &mut env).expect("rollout");
            for step in &r.steps {
                assert!(
                    step.action
                        .iter()
                        .all(|a| a.is_finite() && (-1.0..=1.0).contains(a))
                );
            }
            successes += u32::from(r.outcome == eval::Outcome::Reached);
        }
        // As good as its shipped evaluation says (100 seeded targets), less a binomial slack: a
        // faithful replica of a weak paper row (UR3 E2 SAC) ships weak, every other one reaches
        // at least 9 of 10.
        let meta: serde_json::Value = serde_json::from_str(s.json).expect("policy.json");
        let recorded = meta["evaluation"]["random_targets"]["metrics"]["success_rate"]
            .as_f64()
            .unwrap_or(1.0);
        let floor = (f64::from(episodes) * recorded - 3.0).clamp(0.0, 9.0);
        assert!(
            f64::from(successes) >= floor,
            "{}: {successes}/{episodes} targets reached, the shipped evaluation says {recorded}",
            s.dir
        );
    }
}

/// Every shipped `policy.json` records its weights' SHA-256, and a weights file altered in any
/// way is refused: one weight changed (the digest), bytes inserted inside a tensor's data (the
/// long fuzz's finding: 174 bytes at 459,819 of `abb_irb_120/e1/td3`'s `actor.bpk` loaded, the
/// later tensors shifted) or appended (the length), with the digest and without it.
#[wasm_bindgen_test(unsupported = test)]
fn altered_weights_of_a_shipped_policy_are_refused() {
    let device = Device::flex();
    for s in shipped_policies() {
        let meta: serde_json::Value = serde_json::from_str(s.json).expect("policy.json");
        assert_eq!(
            meta["weights_sha256"].as_str(),
            Some(policy::weights_sha256(s.weights).as_str()),
            "pretrained/{}: policy.json must record its weights' SHA-256",
            s.dir
        );
    }
    let s = shipped_policies()
        .iter()
        .find(|s| s.dir == "abb_irb_120/e1/td3")
        .expect("abb_irb_120/e1/td3 ships");
    let mut undigested: serde_json::Value = serde_json::from_str(s.json).expect("policy.json");
    undigested
        .as_object_mut()
        .expect("an object")
        .remove("weights_sha256");
    let undigested = undigested.to_string();
    let at = 459_819;
    assert!(at < s.weights.len());
    let mut inserted = s.weights[..at].to_vec();
    inserted.extend((0..174u8).map(|i| i.wrapping_mul(37)));
    inserted.extend_from_slice(&s.weights[at..]);
    let mut appended = s.weights.to_vec();
    appended.extend_from_slice(&[0; 256]);
    let mut changed = s.weights.to_vec();
    changed[at] ^= 1;
    for json in [s.json, undigested.as_str()] {
        assert!(eval::load_policy(json, s.weights, &device).is_ok());
        for (what, bytes) in [("inserted", &inserted), ("appended", &appended)] {
            let e = eval::load_policy(json, bytes, &device).expect_err(what);
            let message = e.to_string();
            assert!(
                message.contains("inserted or appended") || message.contains("SHA-256"),
                "{what}: {message}"
            );
        }
    }
    let e = eval::load_policy(s.json, &changed, &device).expect_err("one weight changed");
    assert!(e.to_string().contains("SHA-256"), "{e}");
    // Without a digest a changed weight is a valid network: only the digest tells.
    assert!(eval::load_policy(&undigested, &changed, &device).is_ok());
}
