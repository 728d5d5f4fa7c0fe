//! Learning tests on tiny goal environments (SB3's way of testing its algorithms): each algorithm
//! learns a dense point-reaching task in a few thousand steps; HER solves bit flipping, which the
//! plain algorithm cannot; same seed, same run; checkpoints restore exactly; NaN losses stop
//! without updating; Polyak averaging moves the targets.
//!
//! Every test runs natively and as wasm in Node, except the two that train for 18,000 and 40,000
//! steps: as wasm, at several milliseconds per training step, they would take minutes (the
//! others take about 20 s there together).

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used)]

use burn::tensor::Device;
#[cfg(not(target_arch = "wasm32"))]
use rl::envs::BitFlipping;
use rl::envs::PointReach;
use rl::{Agent, Algo, AlgoConfig, Batch, RlError, Trainer};
use toml::{Table, Value};
use wasm_bindgen_test::wasm_bindgen_test;

fn device() -> Device {
    Device::flex().autodiff()
}

fn small(algo: Algo, her: bool, steps: u64) -> AlgoConfig {
    let mut o = Table::new();
    o.insert(
        "net_arch".into(),
        Value::Array(vec![Value::Integer(64), Value::Integer(64)]),
    );
    o.insert("batch_size".into(), Value::Integer(64));
    o.insert("learning_starts".into(), Value::Integer(200));
    o.insert("total_timesteps".into(), Value::Integer(steps as i64));
    o.insert("buffer_size".into(), Value::Integer(100_000));
    AlgoConfig::resolve(rl::config::PAPER_CODE, algo, her, &o).expect("config")
}

#[cfg(not(target_arch = "wasm32"))]
fn success_after<E: gym::GoalEnv>(env: E, config: AlgoConfig, seed: u64) -> f32 {
    let steps = config.total_timesteps;
    let mut trainer = Trainer::new(env, config, seed, &device()).expect("trainer");
    trainer.learn(steps, |_, _| true).expect("learn");
    trainer.stats().success_rate
}

// Native only: 18,000 training steps (see the module's doc).
#[cfg(not(target_arch = "wasm32"))]
#[test]
fn every_algorithm_learns_point_reach() {
    let rates: Vec<(Algo, f32)> = [Algo::Td3, Algo::Ddpg, Algo::Sac]
        .into_iter()
        .map(|algo| {
            (
                algo,
                success_after(PointReach::new(), small(algo, false, 6000), 1),
            )
        })
        .collect();
    for (algo, rate) in &rates {
        println!("{algo}: success over the last 100 episodes after 6000 steps: {rate:.2}");
    }
    for (algo, rate) in rates {
        assert!(rate >= 0.8, "{algo} reached only {rate}");
    }
}

/// Share of `episodes` greedy episodes (deterministic actions, no noise) that succeed.
#[cfg(not(target_arch = "wasm32"))]
fn greedy_success<E: gym::GoalEnv>(trainer: &Trainer<E>, mut env: E, episodes: u64) -> f32 {
    let layout = trainer.layout().clone();
    let mut rng = rand::rngs::Xoshiro256PlusPlus::from_seed_u64(0);
    let mut successes = 0;
    for e in 0..episodes {
        let (mut obs, _) = env.reset(Some(10_000 + e)).expect("reset");
        loop {
            let mut x = Vec::new();
            layout.write(&obs, &mut x);
            let step = env
                .step(&trainer.agent().act(&x, true, &mut rng).expect("act"))
                .expect("step");
            if step.done() {
                successes += u32::from(step.terminated);
                break;
            }
            obs = step.obs;
        }
    }
    successes as f32 / episodes as f32
}

// Native only: 40,000 training steps (see the module's doc).
#[cfg(not(target_arch = "wasm32"))]
#[test]
fn her_solves_bit_flipping_that_plain_td3_cannot() {
    // 7 bits, 10,000 steps: relabelling makes the sparse reward dense enough; without it a
    // random policy meets the goal in about 5 % of episodes and learns little from them.
    let bits = 7;
    for seed in [2, 3] {
        let mut rates = Vec::new();
        for her in [true, false] {
            let mut trainer = Trainer::new(
                BitFlipping::new(bits),
                small(Algo::Td3, her, 10_000),
                seed,
                &device(),
            )
            .expect("trainer");
            trainer.learn(10_000, |_, _| true).expect("learn");
            rates.push(greedy_success(&trainer, BitFlipping::new(bits), 200));
        }
        println!(
            "{bits}-bit flipping, seed {seed}, greedy success after 10000 steps: TD3+HER {:.2}, TD3 {:.2}",
            rates[0], rates[1]
        );
        assert!(
            rates[0] >= 0.9,
            "seed {seed}: HER reached only {}",
            rates[0]
        );
        assert!(
            rates[1] <= 0.3,
            "seed {seed}: plain TD3 reached {}",
            rates[1]
        );
    }
}

/// Actions and losses of the first `steps` steps.
fn trace(algo: Algo, her: bool, seed: u64, steps: u64) -> Vec<f32> {
    let mut trainer =
        Trainer::new(PointReach::new(), small(algo, her, steps), seed, &device()).expect("trainer");
    let mut out = Vec::new();
    trainer
        .learn(steps, |t, o| {
            if let Some(l) = o.losses {
                out.push(l.critic);
                out.extend(l.actor);
            }
            out.push(t.stats().ep_rew_mean);
            true
        })
        .expect("learn");
    let obs = vec![0.1; trainer.layout().input_dim()];
    out.extend(
        trainer
            .agent()
            .act(
                &obs,
                true,
                &mut rand::rngs::Xoshiro256PlusPlus::from_seed_u64(0),
            )
            .expect("act"),
    );
    out
}

trait FromSeedU64 {
    fn from_seed_u64(seed: u64) -> Self;
}

impl FromSeedU64 for rand::rngs::Xoshiro256PlusPlus {
    fn from_seed_u64(seed: u64) -> Self {
        rand::SeedableRng::seed_from_u64(seed)
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_same_seed_gives_identical_actions_and_losses() {
    for (algo, her) in [(Algo::Td3, false), (Algo::Sac, true), (Algo::Ddpg, false)] {
        let a = trace(algo, her, 5, 400);
        let b = trace(algo, her, 5, 400);
        let c = trace(algo, her, 6, 400);
        assert!(
            a.iter()
                .zip(&b)
                .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())),
            "{algo}: runs differ"
        );
        assert_eq!(a.len(), b.len());
        assert!(a != c, "{algo}: different seeds gave the same run");
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_checkpoint_restores_the_run_exactly() {
    for (algo, her) in [(Algo::Td3, true), (Algo::Sac, false)] {
        let config = small(algo, her, 900);
        let mut original =
            Trainer::new(PointReach::new(), config.clone(), 3, &device()).expect("trainer");
        // Run to an episode boundary past learning_starts.
        while original.num_timesteps() < 500 || !original.at_episode_start() {
            original.step().expect("step");
        }
        let checkpoint = original.checkpoint().expect("checkpoint");
        let mut restored =
            Trainer::new(PointReach::new(), config.clone(), 3, &device()).expect("trainer");
        restored.restore(&checkpoint).expect("restore");
        for _ in 0..100 {
            let (x, y) = (
                original.step().expect("step"),
                restored.step().expect("step"),
            );
            assert_eq!(x, y, "{algo}: the restored run diverged");
        }
        // A buffer of another shape than the run's (a tampered `buffer.bin` that decodes) is
        // refused, naming the file: it made the next `add` fail, or kept the file's capacity.
        let mut tampered = checkpoint.clone();
        for (name, bytes) in &mut tampered.files {
            if name == "buffer.bin" {
                *bytes = rl::ReplayBuffer::new(7, 1, 1).to_bytes().expect("bytes");
            }
        }
        let mut fresh =
            Trainer::new(PointReach::new(), config.clone(), 3, &device()).expect("trainer");
        assert!(matches!(
            fresh.restore(&tampered),
            Err(RlError::CheckpointFile { ref file, .. }) if file == "buffer.bin"
        ));
        // A checkpoint of another configuration is refused.
        let mut other =
            Trainer::new(PointReach::new(), small(algo, !her, 900), 3, &device()).expect("trainer");
        assert!(matches!(
            other.restore(&checkpoint),
            Err(RlError::Checkpoint { .. })
        ));
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn a_nan_loss_stops_before_any_update() {
    let config = small(Algo::Td3, false, 1000);
    let mut rng = rand::rngs::Xoshiro256PlusPlus::from_seed_u64(1);
    let mut agent = Agent::new(&config, 6, 2, &device(), &mut rng);
    let batch = Batch {
        obs: vec![0.1; 6 * 4],
        actions: vec![0.0; 2 * 4],
        rewards: vec![f32::NAN, 0.0, 0.0, 0.0],
        next_obs: vec![0.1; 6 * 4],
        not_done: vec![1.0; 4],
        size: 4,
    };
    let before = agent.act(&[0.1; 6], true, &mut rng).expect("act");
    assert!(matches!(
        agent.update(&batch, &mut rng),
        Err(RlError::NonFiniteLoss { loss: "critic", .. })
    ));
    assert_eq!(agent.n_updates(), 0);
    assert_eq!(agent.act(&[0.1; 6], true, &mut rng).expect("act"), before);
}

#[wasm_bindgen_test(unsupported = test)]
fn an_actor_too_large_to_load_again_is_refused_before_training() {
    // 3 × 4096 wide: every layer within MAX_NET_WIDTH, but 33.6 M actor parameters, past the
    // 4.2 M a policy file may hold. Refused before any network is allocated, not after training.
    let mut config = small(Algo::Td3, false, 1000);
    config.net_arch = vec![4096; 3];
    config.validate().expect("each layer is within the caps");
    match Trainer::new(PointReach::new(), config, 0, &device()) {
        Err(RlError::Config(rl::ConfigError::Invalid { key, value, reason })) => {
            assert_eq!(key, "net_arch");
            assert!(value.contains("actor parameters"), "{value}");
            assert!(reason.contains("MAX_ACTOR_PARAMETERS"), "{reason}");
        }
        Err(e) => panic!("another error: {e}"),
        Ok(_) => panic!("a network too large to export was accepted"),
    }
    // The widest the loader takes is still trained.
    let mut config = small(Algo::Sac, false, 1000);
    config.net_arch = vec![1024, 1024, 1024];
    assert!(Trainer::new(PointReach::new(), config, 0, &device()).is_ok());
}

#[wasm_bindgen_test(unsupported = test)]
fn polyak_moves_the_targets_toward_the_online_networks() {
    use burn::module::Module;
    let config = small(Algo::Td3, false, 1000);
    let mut rng = rand::rngs::Xoshiro256PlusPlus::from_seed_u64(2);
    let Agent::Td3(mut td3) = Agent::new(&config, 6, 2, &device(), &mut rng) else {
        unreachable!("td3")
    };
    let flat = |m: &policy::DeterministicActor| -> Vec<f32> {
        let mut v = Vec::new();
        for l in &m.net.layers {
            v.extend(
                l.weight
                    .val()
                    .into_data()
                    .try_to_vec::<f32>()
                    .expect("weights"),
            );
        }
        v
    };
    let target0 = flat(td3.actor_target());
    assert_eq!(target0, flat(td3.actor()), "targets start as copies");
    let batch = Batch {
        obs: (0..6 * 32).map(|i| (i % 7) as f32 * 0.1).collect(),
        actions: vec![0.3; 2 * 32],
        rewards: vec![-1.0; 32],
        next_obs: (0..6 * 32).map(|i| (i % 5) as f32 * 0.1).collect(),
        not_done: vec![1.0; 32],
        size: 32,
    };
    // Two updates: the policy delay of 2 makes the second one move actor and targets.
    td3.update(&batch, &mut rng).expect("update");
    assert_eq!(
        flat(td3.actor_target()),
        target0,
        "no target update before the delay"
    );
    td3.update(&batch, &mut rng).expect("update");
    let (online, target) = (flat(td3.actor()), flat(td3.actor_target()));
    let moved = target
        .iter()
        .zip(&target0)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max);
    assert!(moved > 0.0, "the target did not move");
    // θ' = (1 − τ) θ'_0 + τ θ exactly (up to f32 rounding).
    for ((t, t0), o) in target.iter().zip(&target0).zip(&online) {
        assert!((t - (0.995 * t0 + 0.005 * o)).abs() < 1e-6);
    }
    assert!(td3.actor().num_params() > 0);
}
