//! Quick timing of one TD3 update (diagnostic).
use burn::tensor::Device;
use rl::{Agent, Algo, AlgoConfig, Batch};
use std::time::Instant;

fn main() {
    let device = Device::flex().autodiff();
    for (arch, batch) in [(vec![64usize, 64], 64usize), (vec![256, 256, 256], 256)] {
        let mut o = toml::Table::new();
        o.insert(
            "net_arch".into(),
            toml::Value::Array(
                arch.iter()
                    .map(|&w| toml::Value::Integer(w as i64))
                    .collect(),
            ),
        );
        o.insert("batch_size".into(), toml::Value::Integer(batch as i64));
        for algo in [Algo::Td3, Algo::Sac] {
            let config = AlgoConfig::resolve(rl::config::PAPER_CODE, algo, false, &o).unwrap();
            let mut rng: rand::rngs::Xoshiro256PlusPlus = rand::SeedableRng::seed_from_u64(0);
            let mut agent = Agent::new(&config, 12, 3, &device, &mut rng);
            let b = Batch {
                obs: (0..12 * batch).map(|i| (i % 7) as f32 * 0.1).collect(),
                actions: vec![0.3; 3 * batch],
                rewards: vec![-1.0; batch],
                next_obs: (0..12 * batch).map(|i| (i % 5) as f32 * 0.1).collect(),
                not_done: vec![1.0; batch],
                size: batch,
            };
            for _ in 0..5 {
                agent.update(&b, &mut rng).unwrap();
            }
            let n = 40;
            let t = Instant::now();
            for _ in 0..n {
                agent.update(&b, &mut rng).unwrap();
            }
            let ms = t.elapsed().as_secs_f64() * 1e3 / n as f64;
            let t = Instant::now();
            for _ in 0..200 {
                agent.act(&[0.1; 12], false, &mut rng).unwrap();
            }
            let act_us = t.elapsed().as_secs_f64() * 1e6 / 200.0;
            println!("{algo} net {arch:?} batch {batch}: {ms:.2} ms/update, act {act_us:.0} us");
        }
    }
}
