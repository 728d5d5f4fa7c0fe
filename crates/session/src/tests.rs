use super::*;
use wasm_bindgen_test::wasm_bindgen_test;

fn spec(overrides: &str) -> SessionSpec {
    SessionSpec {
        env: EnvDescriptor::paper("ur3", robots::EnvId::E1),
        algo: "td3".into(),
        her: false,
        preset: "fast".into(),
        overrides: toml::from_str(overrides).unwrap(),
        seed: 7,
    }
}

fn device() -> Device {
    Device::flex().autodiff()
}

/// The exported actor's actions on 64 seeded observations: equal bits for equal weights (the
/// weights file's header also holds burn's parameter ids, which differ between two networks
/// with the same values).
fn actions(session: &Session) -> Vec<u32> {
    let files = session.policy_files(serde_json::Value::Null, "").unwrap();
    let (policy, mut env) =
        eval::load_policy(&files.json, &files.weights, &Device::flex()).unwrap();
    (0..64)
        .flat_map(|seed| {
            let (obs, _) = env.reset(Some(seed)).unwrap();
            policy.act(&obs).unwrap()
        })
        .map(f32::to_bits)
        .collect()
}

#[wasm_bindgen_test(unsupported = test)]
fn run_returns_at_episode_boundaries_and_draws_the_curve() {
    let mut s = Session::new(spec("total_timesteps = 400"), &device()).unwrap();
    let mut last = 0;
    while !s.finished() {
        let taken = s.run(50).unwrap();
        assert!(taken >= 50 || s.finished(), "{taken}");
        let p = s.progress();
        assert_eq!(p.timesteps, last + taken);
        last = p.timesteps;
        if !p.finished {
            assert!(s.trainer().at_episode_start());
        }
    }
    let p = s.progress();
    assert_eq!(p.timesteps, 400);
    assert!(p.n_updates > 0, "{p:?}");
    // A point every ten episodes, in order.
    assert_eq!(s.curve().len() as u64, p.episodes / CURVE_EVERY);
    for (k, c) in s.curve().iter().enumerate() {
        assert_eq!(c.episodes, (k as u64 + 1) * CURVE_EVERY);
        assert!((0.0..=1.0).contains(&c.success_rate), "{c:?}");
    }
    assert!(
        s.curve()
            .windows(2)
            .all(|w| w[0].timesteps < w[1].timesteps)
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn a_run_restored_from_its_blob_continues_bit_for_bit() {
    let mut straight = Session::new(spec("total_timesteps = 500"), &device()).unwrap();
    straight.run(500).unwrap();

    let mut first = Session::new(spec("total_timesteps = 500"), &device()).unwrap();
    first.run(230).unwrap();
    let blob = first.to_bytes().unwrap();
    drop(first);
    let mut resumed = Session::from_bytes(&blob, &device()).unwrap();
    assert_eq!(resumed.spec(), straight.spec());
    resumed.run(500).unwrap();

    assert_eq!(resumed.progress(), straight.progress());
    assert_eq!(resumed.curve(), straight.curve());
    assert_eq!(actions(&resumed), actions(&straight));
}

#[wasm_bindgen_test(unsupported = test)]
fn the_exported_files_load_and_evaluate_as_train_eval_would() {
    let mut s = Session::new(spec("total_timesteps = 300"), &device()).unwrap();
    s.run(300).unwrap();
    let e = s.evaluate(5, 1000, &Device::flex()).unwrap();
    assert_eq!(e.metrics.episodes, 5);
    assert_eq!(e.timesteps, 300);
    assert_eq!(s.evaluations(), std::slice::from_ref(&e));

    let evaluation = serde_json::json!({ "random_targets": e });
    let files = s.policy_files(evaluation, "abc123").unwrap();
    let (policy, mut env) =
        eval::load_policy(&files.json, &files.weights, &Device::flex()).unwrap();
    let meta = policy.meta();
    assert_eq!(meta.algo, "td3");
    assert_eq!(meta.git_commit, "abc123");
    assert_eq!(meta.recipe["preset"], "fast");
    assert_eq!(meta.recipe["timesteps"], 300);
    assert!(
        meta.recipe["command"]
            .as_str()
            .unwrap()
            .contains("--preset fast --seed 7 --set 'total_timesteps=300'")
    );
    // The same policy, judged again on the same targets, gives the same figures.
    let (again, _) = eval::evaluate(&policy, &mut env, 5, 1000).unwrap();
    assert_eq!(again, e.metrics);
}

#[wasm_bindgen_test(unsupported = test)]
fn overrides_that_cannot_train_are_refused_with_the_key() {
    for (overrides, key) in [
        ("learning_rate = 0.0", "learning_rate"),
        ("batch_size = -5", "batch_size"),
        ("net_arch = []", "net_arch"),
        ("no_such_key = 1", "no_such_key"),
    ] {
        let e = Session::new(spec(overrides), &device()).unwrap_err();
        assert!(e.to_string().contains(key), "{overrides}: {e}");
    }
    let mut bad = spec("");
    bad.preset = "faster".into();
    let e = Session::new(bad, &device()).unwrap_err();
    assert!(e.to_string().contains("unknown preset `faster`"), "{e}");
    let mut bad = spec("");
    bad.algo = "ppo".into();
    assert!(Session::new(bad, &device()).is_err());
}

#[wasm_bindgen_test(unsupported = test)]
fn a_non_finite_loss_stops_the_run_and_the_last_blob_still_resumes() {
    // A learning rate this large sends the critic's weights, and its loss, to infinity.
    let mut s = Session::new(
        spec("total_timesteps = 5000\nlearning_starts = 200\nlearning_rate = 1e30"),
        &device(),
    )
    .unwrap();
    s.run(100).unwrap();
    let good = s.to_bytes().unwrap();
    let mut failed = None;
    while !s.finished() {
        if let Err(e) = s.run(100) {
            failed = Some(e);
            break;
        }
    }
    let e = failed.expect("the loss stayed finite");
    assert!(
        matches!(e, SessionError::Rl(RlError::NonFiniteLoss { .. })),
        "{e}"
    );
    let resumed = Session::from_bytes(&good, &device()).unwrap();
    assert!(resumed.progress().timesteps >= 100);
}

#[wasm_bindgen_test(unsupported = test)]
fn blobs_that_are_not_sessions_are_refused() {
    let mut s = Session::new(spec("total_timesteps = 200"), &device()).unwrap();
    s.run(120).unwrap();
    let blob = s.to_bytes().unwrap();
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (b"not a session".to_vec(), "header"),
        (blob[..blob.len() / 2].to_vec(), "truncated"),
        ([blob.as_slice(), b"x"].concat(), "after the last file"),
        (
            [MAGIC.as_slice(), &u32::MAX.to_le_bytes()].concat(),
            "more than 64",
        ),
        (
            [
                MAGIC.as_slice(),
                &1u32.to_le_bytes(),
                &1u32.to_le_bytes(),
                b"a",
                &u64::MAX.to_le_bytes(),
            ]
            .concat(),
            "truncated in file `a`",
        ),
        (pack(&[("rl.bin".into(), vec![1])]), "session.json"),
    ];
    for (bytes, says) in cases {
        let e = Session::from_bytes(&bytes, &device()).unwrap_err();
        assert!(e.to_string().contains(says), "{says}: {e}");
    }
    // A blob whose trainer state was altered names the file.
    let mut files = unpack(&blob).unwrap();
    let at = files.iter().position(|(n, _)| n == "buffer.bin").unwrap();
    files[at].1.truncate(10);
    let e = Session::from_bytes(&pack(&files), &device()).unwrap_err();
    assert!(e.to_string().contains("buffer.bin"), "{e}");
}

/// FNV-1a over `bits`.
fn fingerprint(bits: &[u32]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bits {
        for byte in b.to_le_bytes() {
            h ^= u64::from(byte);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// The same run natively and as wasm (the tab's worker): the fingerprints of the actor's
/// actions (64 seeded observations) untrained, after the first gradient steps, and after 600
/// steps. Each target is deterministic, and has its own golden values: the two differ from the
/// untrained actor's first forward pass on (its weights come from the same seeded generator on
/// the host, but flex's matmul kernels round differently: SIMD with FMA natively, scalar in
/// wasm), so the tab's run and the native run of the same spec agree in their evaluation
/// figures, not in their bits (docs/benchmarks.md, "Training in the tab").
#[wasm_bindgen_test(unsupported = test)]
fn the_fast_preset_is_deterministic_on_each_target() {
    let mut s = Session::new(spec("total_timesteps = 600"), &device()).unwrap();
    let mut prints = vec![fingerprint(&actions(&s))];
    s.run(1).unwrap();
    while s.progress().n_updates == 0 {
        s.run(1).unwrap();
    }
    prints.push(fingerprint(&actions(&s)));
    s.run(600).unwrap();
    prints.push(fingerprint(&actions(&s)));
    let golden = if cfg!(target_arch = "wasm32") {
        GOLDEN_WASM
    } else {
        GOLDEN_NATIVE
    };
    assert_eq!(prints, golden, "{prints:#x?}");
}

/// The fingerprints natively (flex with `simd` and `x86-v4`).
const GOLDEN_NATIVE: [u64; 3] = [
    0x156d_f110_cc81_fd4e,
    0x21f5_65c2_cabc_36d1,
    0xfbdd_3750_0ad7_fb6b,
];
/// The fingerprints as wasm (flex's scalar kernels).
const GOLDEN_WASM: [u64; 3] = [
    0x4d42_ecc6_cb2a_6a12,
    0x32d8_e444_1a74_dece,
    0x2eff_554d_fb4a_b9ce,
];

#[wasm_bindgen_test(unsupported = test)]
fn the_command_names_a_built_in_robot_by_id_and_one_of_your_own_by_its_urdf() {
    let built_in = spec("total_timesteps = 5000");
    assert_eq!(
        built_in.command(),
        "cargo run -p train --release -- --robot ur3 --env e1 --algo td3 --preset fast --seed 7 \
         --set 'total_timesteps=5000'"
    );
    // A dropped robot: the download carries it as robot/robot.urdf beside robot/reach.toml.
    let mut own = spec("");
    own.env.robot = "my_arm".into();
    let c = own.command();
    assert!(c.contains(" --urdf 'robot/robot.urdf' --env e1 "), "{c}");
    assert!(!c.contains("--robot"), "{c}");
}
