//! Fuzzing on the stable toolchain: a seeded, structure-aware mutation loop over everything
//! reachlab reads from strangers (URDFs, reach specs, `policy.json` and its weights, replay
//! buffers, env descriptions and the steps they run). Every input must give a value or a typed
//! error: a panic is a finding. `cargo xtask fuzz` runs it long; `tests/tests/fuzz.rs` a short
//! version, natively and in wasm.

use std::panic::{AssertUnwindSafe, catch_unwind};

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// Tokens a structure-aware mutation splices in: numbers at the edges, XML and TOML and JSON
/// structure, entity expansion, deep nesting.
const TOKENS: &[&str] = &[
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-320",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "18446744073709551616",
    "99999999999999999999999",
    "\"",
    "'",
    "<",
    ">",
    "/>",
    "</robot>",
    "<link name=\"x\"/>",
    "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>",
    "<!DOCTYPE r [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;&a;\">]>",
    "&b;",
    "&a;",
    "[[[[[[[[[[[[[[[[[[[[",
    "{{{{{{{{{{",
    "]]]]",
    "}}}}",
    "[",
    "]",
    "{",
    "}",
    ",",
    "=",
    "\n",
    "[e1]",
    "[e3.random_obstacle]",
    "radius = [0.0, -1.0]",
    "\"weights\": \"../../x\"",
    "\"net_arch\": [100000000]",
    "null",
    "true",
    "[]",
    "{}",
    "\u{0}",
    "\u{feff}",
    "é",
];

/// One mutation of `input`.
fn mutate_once(rng: &mut Xoshiro256PlusPlus, input: &mut Vec<u8>) {
    let n = input.len();
    let at = |rng: &mut Xoshiro256PlusPlus| if n == 0 { 0 } else { rng.random_range(0..=n) };
    match rng.random_range(0..12u32) {
        // Value-level mutations keep the syntax, so the input reaches the checks behind the
        // parser: a number for another, a quoted string for another of the same file.
        8 | 9 => replace_number(rng, input),
        10 => swap_string(rng, input),
        0 if n > 0 => {
            let i = rng.random_range(0..n);
            input[i] ^= 1 << rng.random_range(0..8u32);
        }
        1 if n > 0 => {
            let i = rng.random_range(0..n);
            input[i] = rng.random();
        }
        2 => input.truncate(at(rng)),
        3 if n > 1 => {
            let a = rng.random_range(0..n);
            let b = (a + rng.random_range(1..64usize)).min(n);
            input.drain(a..b);
        }
        4 if n > 1 => {
            let a = rng.random_range(0..n);
            let b = (a + rng.random_range(1..256usize)).min(n);
            let copy = input[a..b].to_vec();
            let i = at(rng);
            input.splice(i..i, copy);
        }
        5 => {
            let i = at(rng);
            let count = rng.random_range(1..16usize);
            let bytes: Vec<u8> = (0..count).map(|_| rng.random()).collect();
            input.splice(i..i, bytes);
        }
        _ => {
            let i = at(rng);
            let t = TOKENS[rng.random_range(0..TOKENS.len())]
                .as_bytes()
                .to_vec();
            // Now and then a token many times over (huge counts, deep nesting).
            let times = if rng.random_range(0..20u32) == 0 {
                rng.random_range(100..2000usize)
            } else {
                1
            };
            let t: Vec<u8> = t.iter().copied().cycle().take(t.len() * times).collect();
            input.splice(i..i, t);
        }
    }
}

/// Numbers a value-level mutation writes: edges of every range a loader checks.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "0.5",
    "-0.5",
    "1e-9",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "3.14159",
    "100000",
    "4294967296",
    "18446744073709551615",
    "1e10",
    "7",
    "-3",
];

/// Replaces the number nearest after a random position (a run of digits, signs, points and
/// exponents) by one of [`NUMBERS`].
fn replace_number(rng: &mut Xoshiro256PlusPlus, input: &mut Vec<u8>) {
    let n = input.len();
    if n == 0 {
        return;
    }
    let from = rng.random_range(0..n);
    let Some(start) = (from..n).find(|&i| input[i].is_ascii_digit()) else {
        return;
    };
    let numeric =
        |b: u8| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-' | b'_');
    let mut a = start;
    while a > 0 && numeric(input[a - 1]) {
        a -= 1;
    }
    let mut b = start;
    while b < n && numeric(input[b]) {
        b += 1;
    }
    let with = NUMBERS[rng.random_range(0..NUMBERS.len())]
        .as_bytes()
        .to_vec();
    input.splice(a..b, with);
}

/// Replaces the contents of one quoted string by those of another of the same input (a link
/// named where a joint is, a robot id where an algorithm is, …).
fn swap_string(rng: &mut Xoshiro256PlusPlus, input: &mut Vec<u8>) {
    let quotes: Vec<usize> = (0..input.len()).filter(|&i| input[i] == b'"').collect();
    let strings: Vec<(usize, usize)> = quotes
        .chunks_exact(2)
        .map(|q| (q[0] + 1, q[1]))
        .filter(|(a, b)| b - a < 200)
        .collect();
    if strings.len() < 2 {
        return;
    }
    let (a, b) = strings[rng.random_range(0..strings.len())];
    let (c, d) = strings[rng.random_range(0..strings.len())];
    let with = input[c..d].to_vec();
    input.splice(a..b, with);
}

/// A mutant of one of `seeds`: one mutation half the time (so that more mutants parse and reach
/// the checks behind the parser), else two to four.
pub fn mutant(rng: &mut Xoshiro256PlusPlus, seeds: &[Vec<u8>]) -> Vec<u8> {
    let mut input = seeds[rng.random_range(0..seeds.len())].clone();
    let count = if rng.random_bool(0.5) {
        1
    } else {
        rng.random_range(2..=4u32)
    };
    for _ in 0..count {
        mutate_once(rng, &mut input);
    }
    input
}

/// A target: what it reads, from bytes, and the inputs to start from.
pub struct Target {
    /// Name.
    pub name: &'static str,
    /// The real files and the bad-input corpus.
    pub seeds: Vec<Vec<u8>>,
    /// Reads one input: whether it was accepted (a value, run as far as it goes) rather than
    /// refused with a typed error. Both pass; only a panic (or the budget) fails.
    pub run: fn(&[u8]) -> bool,
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn urdf_target(bytes: &[u8]) -> bool {
    kinematics::Robot::from_urdf_str(&text(bytes)).is_ok()
}

fn spec_target(bytes: &[u8]) -> bool {
    robots::builtin_files("ur3")
        .is_some_and(|(urdf, _)| robots::RobotPackage::from_strs(urdf, &text(bytes)).is_ok())
}

fn descriptor_target(bytes: &[u8]) -> bool {
    let Ok(v) = serde_json::from_slice::<serde_json::Value>(bytes) else {
        return false;
    };
    let Ok(d) = env::EnvDescriptor::from_json(&v) else {
        return false;
    };
    let Ok(mut e) = d.build() else {
        return false;
    };
    if e.reset(Some(1)).is_err() {
        return false;
    }
    for a in [[1.0, 0.0, 0.0], [0.0, -1.0, 0.5], [f32::NAN, 0.0, 0.0]] {
        if e.step(&a).is_ok_and(|s| s.done()) {
            break;
        }
    }
    true
}

/// The built-in robots' files (and for URDFs the test robots of our own) and the bad-input
/// corpus, as seeds.
fn robot_seeds(urdf: bool) -> Vec<Vec<u8>> {
    let mut seeds: Vec<Vec<u8>> = robots::BUILTIN
        .iter()
        .filter_map(|id| robots::builtin_files(id))
        .map(|(u, s)| if urdf { u } else { s }.as_bytes().to_vec())
        .collect();
    if urdf {
        seeds.extend(crate::TEST_ROBOTS.iter().map(|r| r.1.as_bytes().to_vec()));
    }
    for (name, body) in crate::BAD_ROBOTS {
        if name.ends_with(if urdf { ".urdf" } else { ".toml" }) {
            seeds.push(body.as_bytes().to_vec());
        }
    }
    seeds
}

fn policy_target(bytes: &[u8]) -> bool {
    // The input is `policy.json`, a NUL, then the weights (a mutation may move the split).
    let (json, weights) = match bytes.iter().position(|&b| b == 0) {
        Some(i) => (&bytes[..i], &bytes[i + 1..]),
        None => (bytes, &[][..]),
    };
    let device = burn::tensor::Device::flex();
    if let Ok((policy, mut env)) = eval::load_policy(&text(json), weights, &device)
        && env.reset(Some(3)).is_ok()
    {
        let _ = eval::rollout(&policy, &mut env);
        return true;
    }
    false
}

fn buffer_target(bytes: &[u8]) -> bool {
    let Ok(b) = rl::ReplayBuffer::from_bytes(bytes) else {
        return false;
    };
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    let mut batch = rl::Batch::default();
    let _ = b.sample(8, &mut rng, &|_, _| 0.0, &mut batch);
    true
}

/// Pair samples of a fuzzed derivation (MoveIt's 10,000 take ≈ 0.2 s a robot; the checks behind
/// the sampling are the same with fewer).
const DERIVE_PAIR_SAMPLES: usize = 100;

fn derive_target(bytes: &[u8]) -> bool {
    // The input is a URDF, a NUL, then the tip to name (empty: the deepest leaf); meshes are
    // the mesh arm's, so a mutated file name misses them.
    let (urdf, tip) = match bytes.iter().position(|&b| b == 0) {
        Some(i) => (&bytes[..i], Some(text(&bytes[i + 1..]))),
        None => (bytes, None),
    };
    let options = robots::derive::DeriveOptions {
        tip: tip.filter(|t| !t.is_empty()),
        pair_samples: DERIVE_PAIR_SAMPLES,
        ..robots::derive::DeriveOptions::default()
    };
    let mut meshes = |name: &str| {
        let file = name.rsplit('/').next().unwrap_or(name);
        crate::MESH_ARM_MESHES
            .iter()
            .find(|(n, _)| *n == file)
            .map(|(_, b)| b.to_vec())
    };
    robots::derive::derive(&text(urdf), &mut meshes, &options).is_ok()
}

/// Every robot that derives (the six and the test robots) and the bad-input corpus, as seeds.
fn derive_seeds() -> Vec<Vec<u8>> {
    let mut seeds = robot_seeds(true);
    for (_, urdf, tip) in crate::TEST_ROBOTS {
        if let Some(tip) = tip {
            let mut v = urdf.as_bytes().to_vec();
            v.push(0);
            v.extend_from_slice(tip.as_bytes());
            seeds.push(v);
        }
    }
    seeds
}

fn mesh_target(bytes: &[u8]) -> bool {
    // The input is a file name (its extension picks the format), a NUL, then the bytes.
    let (name, body) = match bytes.iter().position(|&b| b == 0) {
        Some(i) => (text(&bytes[..i]), &bytes[i + 1..]),
        None => ("mesh.stl".to_owned(), bytes),
    };
    robots::derive::mesh_vertices(&name, body).is_ok()
}

/// The mesh arm's meshes (binary and ASCII STL, OBJ) and the corpus's bad meshes, as seeds.
fn mesh_seeds() -> Vec<Vec<u8>> {
    let named = |name: &str, body: &[u8]| {
        let mut v = name.as_bytes().to_vec();
        v.push(0);
        v.extend_from_slice(body);
        v
    };
    let mut seeds: Vec<Vec<u8>> = crate::MESH_ARM_MESHES
        .iter()
        .map(|(n, b)| named(n, b))
        .collect();
    seeds.push(named("png_named.stl", crate::BAD_MESHES[0]));
    seeds.push(named("truncated.stl", crate::BAD_MESHES[1]));
    seeds
}

fn training_config_target(bytes: &[u8]) -> bool {
    // The input is a preset file, a NUL, then a table of overrides (as `--set` and a run's
    // `[overrides]` give them), resolved for every algorithm, with and without HER.
    let (preset, overrides) = match bytes.iter().position(|&b| b == 0) {
        Some(i) => (&bytes[..i], &bytes[i + 1..]),
        None => (bytes, &[][..]),
    };
    let preset = text(preset);
    let overrides = toml::from_str::<toml::Table>(&text(overrides)).unwrap_or_default();
    let mut accepted = false;
    for algo in [rl::Algo::Td3, rl::Algo::Ddpg, rl::Algo::Sac] {
        for her in [false, true] {
            accepted |= rl::AlgoConfig::resolve(&preset, algo, her, &overrides).is_ok();
        }
    }
    accepted
}

/// The presets, each with a table of overrides, as seeds.
fn training_config_seeds() -> Vec<Vec<u8>> {
    let overrides = [
        "",
        "learning_rate = 0.0003\nbatch_size = 64\nnet_arch = [64, 64]\ntotal_timesteps = 500\n",
        "buffer_size = 10000000\ngamma = 0.99\ntau = 0.02\nn_sampled_goal = 8\n",
        "goal_selection_strategy = \"final\"\nent_coef = \"auto\"\npolicy_delay = 3\n",
    ];
    [rl::config::PAPER_CODE, rl::config::PAPER_TABLE_A1]
        .iter()
        .flat_map(|p| {
            overrides.iter().map(move |o| {
                let mut v = p.as_bytes().to_vec();
                v.push(0);
                v.extend_from_slice(o.as_bytes());
                v
            })
        })
        .collect()
}

/// `train`'s own files (natively: the trainer is no library of the page): a run's settings file
/// (`--config`), a run's record (`run.toml`, read on every resume), and a sweep's manifest.
#[cfg(not(target_arch = "wasm32"))]
mod trainer_files {
    use super::text;

    pub(super) fn settings_target(bytes: &[u8]) -> bool {
        let Ok(s) = train::settings::RunSettings::from_toml(&text(bytes)) else {
            return false;
        };
        let _ = s.algo_config();
        if let Ok(d) = s.descriptor()
            && let Ok(mut e) = d.build()
        {
            return e.reset(Some(1)).is_ok();
        }
        false
    }

    pub(super) fn record_target(bytes: &[u8]) -> bool {
        let Ok(r) = toml::from_str::<train::run::RunRecord>(&text(bytes)) else {
            return false;
        };
        let _ = r.settings.descriptor();
        r.resolved.validate().is_ok() && r.settings.algo_config().is_ok()
    }

    pub(super) fn manifest_target(bytes: &[u8]) -> bool {
        let Ok(m) = train::sweep::Manifest::parse(&text(bytes)) else {
            return false;
        };
        for e in &m.entries {
            let _ = e.run_name();
        }
        true
    }

    /// The shipped policies' `run.toml` (every algorithm, every env) and settings files.
    pub(super) fn record_seeds() -> Vec<Vec<u8>> {
        crate::RUN_RECORDS
            .iter()
            .map(|r| r.as_bytes().to_vec())
            .collect()
    }

    pub(super) fn settings_seeds() -> Vec<Vec<u8>> {
        record_seeds()
            .iter()
            .filter_map(|r| {
                let record: train::run::RunRecord =
                    toml::from_str(&String::from_utf8_lossy(r)).ok()?;
                toml::to_string(&record.settings)
                    .ok()
                    .map(String::into_bytes)
            })
            .collect()
    }

    pub(super) fn manifest_seeds() -> Vec<Vec<u8>> {
        vec![
            crate::ZOO_MANIFEST.as_bytes().to_vec(),
            b"[defaults]\nsteps = 300\n\n[[run]]\nrobot = \"ur3\"\nenv = \"e3\"\nalgo = \"td3\"\nvariant = \"200k\"\nfrom = \"td3\"\nrole = \"measure\"\n".to_vec(),
        ]
    }
}

/// The shipped policies as seeds: `policy.json`, NUL, weights.
fn policy_seeds() -> Vec<Vec<u8>> {
    let mut seeds = Vec::new();
    for s in crate::shipped_policies().iter().take(4) {
        // As shipped, and without the weights' digest: a mutated weights file that parses fails
        // the digest of the first, so only the second's mutants reach a rollout.
        let mut undigested: serde_json::Value =
            serde_json::from_str(s.json).unwrap_or(serde_json::Value::Null);
        if let Some(meta) = undigested.as_object_mut() {
            meta.remove("weights_sha256");
        }
        for json in [s.json.to_owned(), undigested.to_string()] {
            let mut v = json.into_bytes();
            v.push(0);
            v.extend_from_slice(s.weights);
            seeds.push(v);
        }
    }
    seeds
}

/// Small replay buffers (with and without HER) as seeds.
fn buffer_seeds() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for her in [false, true] {
        let mut b = if her {
            rl::ReplayBuffer::with_her(
                64,
                5,
                1,
                2,
                rl::HerConfig {
                    n_sampled_goal: 4,
                    goal_selection_strategy: rl::GoalSelection::Future,
                },
            )
        } else {
            rl::ReplayBuffer::new(64, 5, 1)
        };
        for t in 0..12 {
            let obs = [t as f32, 0.5, 1.0, 2.0, 3.0];
            let _ = b.add(rl::Transition {
                obs: &obs,
                action: &[0.1],
                reward: -1.0,
                next_obs: &obs,
                terminated: t == 5,
                truncated: t == 11,
            });
        }
        if let Ok(bytes) = b.to_bytes() {
            out.push(bytes);
        }
    }
    out
}

/// Every fuzz target.
pub fn targets() -> Vec<Target> {
    let descriptors = ["e1", "e2", "e3"]
        .iter()
        .flat_map(|e| {
            robots::BUILTIN.iter().map(move |r| {
                format!(
                    "{{\"robot\": \"{r}\", \"env\": \"{e}\", \"options\": {{\"profile\": \"quintic\", \"slerp\": \"shortest\", \"swept_collision_check\": true, \"max_episode_steps\": 5}}}}"
                )
                .into_bytes()
            })
        })
        .collect();
    // (Extended natively below.)
    #[allow(unused_mut)]
    let mut targets = vec![
        Target {
            name: "urdf",
            seeds: robot_seeds(true),
            run: urdf_target,
        },
        Target {
            name: "reach spec",
            seeds: robot_seeds(false),
            run: spec_target,
        },
        Target {
            name: "URDF derivation",
            seeds: derive_seeds(),
            run: derive_target,
        },
        Target {
            name: "mesh",
            seeds: mesh_seeds(),
            run: mesh_target,
        },
        Target {
            name: "env description + steps",
            seeds: descriptors,
            run: descriptor_target,
        },
        Target {
            name: "policy.json + weights",
            seeds: policy_seeds(),
            run: policy_target,
        },
        Target {
            name: "replay buffer",
            seeds: buffer_seeds(),
            run: buffer_target,
        },
        Target {
            name: "training config",
            seeds: training_config_seeds(),
            run: training_config_target,
        },
    ];
    #[cfg(not(target_arch = "wasm32"))]
    targets.extend([
        Target {
            name: "run settings",
            seeds: trainer_files::settings_seeds(),
            run: trainer_files::settings_target,
        },
        Target {
            name: "run record",
            seeds: trainer_files::record_seeds(),
            run: trainer_files::record_target,
        },
        Target {
            name: "sweep manifest",
            seeds: trainer_files::manifest_seeds(),
            run: trainer_files::manifest_target,
        },
    ]);
    targets
}

/// The longest one input may take (a release build): a slower one is a finding, as a hang is.
pub const MAX_INPUT_SECONDS: f64 = 1.0;
/// The most memory one input may hold allocated at once, beyond what was allocated before it: a
/// larger peak is a finding (an allocation driven by a count in the input rather than by its
/// size). Measured by the fuzz command's counting allocator.
pub const MAX_INPUT_BYTES: usize = 256 << 20;

/// What the long fuzz measures of every input: time, and the peak of allocated bytes.
#[derive(Debug, Clone, Copy)]
pub struct Meter {
    /// Seconds since some fixed moment.
    pub clock: fn() -> f64,
    /// Starts a new peak at the bytes allocated now, and returns them.
    pub reset_peak: fn() -> usize,
    /// The most bytes allocated at once since the last reset.
    pub peak: fn() -> usize,
}

/// What a fuzzing run found.
#[derive(Debug, Clone, Default)]
pub struct FuzzReport {
    /// Inputs run.
    pub executions: u64,
    /// Inputs accepted (a value, not a typed error): how deep the mutants reach.
    pub accepted: u64,
    /// Inputs that panicked, each kept.
    pub crashes: Vec<Vec<u8>>,
    /// Inputs that took longer than [`MAX_INPUT_SECONDS`] or allocated more than
    /// [`MAX_INPUT_BYTES`], each kept with what it took.
    pub over_budget: Vec<(Vec<u8>, String)>,
    /// The slowest input's time (s), where a meter is given.
    pub slowest_s: f64,
    /// The largest peak allocation of one input (bytes), where a meter is given.
    pub largest_bytes: usize,
}

/// Runs `target` on `executions` mutants from `seed` (and on every seed itself first); with a
/// `meter`, inputs past [`MAX_INPUT_SECONDS`] or [`MAX_INPUT_BYTES`] are findings too.
pub fn fuzz(target: &Target, executions: u64, seed: u64, meter: Option<Meter>) -> FuzzReport {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut report = FuzzReport::default();
    let one = |input: Vec<u8>, report: &mut FuzzReport| {
        let start = meter.map(|m| ((m.clock)(), (m.reset_peak)()));
        let result = catch_unwind(AssertUnwindSafe(|| (target.run)(&input)));
        let ok = result.is_ok();
        report.executions += 1;
        report.accepted += u64::from(result.unwrap_or(false));
        if let (Some(m), Some((t0, base))) = (meter, start) {
            let seconds = (m.clock)() - t0;
            let bytes = (m.peak)().saturating_sub(base);
            report.slowest_s = report.slowest_s.max(seconds);
            report.largest_bytes = report.largest_bytes.max(bytes);
            if ok && (seconds > MAX_INPUT_SECONDS || bytes > MAX_INPUT_BYTES) {
                let took = format!("{seconds:.3} s, {bytes} bytes at most");
                report.over_budget.push((input.clone(), took));
            }
        }
        if !ok {
            report.crashes.push(input);
        }
    };
    for s in &target.seeds {
        one(s.clone(), &mut report);
    }
    while report.executions < executions {
        let input = mutant(&mut rng, &target.seeds);
        one(input, &mut report);
    }
    report
}
