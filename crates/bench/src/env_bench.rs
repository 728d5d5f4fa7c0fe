//! Environment speed on one core, for every robot × env: (a) uniform random actions, as the
//! paper's baseline was measured; (b) actions steered at the target (IK on almost every step).
//! Then the cost of one step split into its parts, timed separately on the same recorded
//! commands: IK, collision checks, trajectory/velocity, and the rest (bookkeeping, FK, reward).

use std::hint::black_box;
use std::time::Instant;

use anyhow::Result;
use collision::Placement;
use env::{ReachConfig, ReachEnv};
use kinematics::glam::{DAffine3, DVec3};
use kinematics::{ik, rotation};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use robots::EnvId;

use crate::median;

#[derive(Clone, Copy)]
enum Policy {
    Random,
    Steered,
}

fn action(policy: Policy, env: &ReachEnv, rng: &mut Xoshiro256PlusPlus) -> [f32; 3] {
    match policy {
        Policy::Random => core::array::from_fn(|_| rng.random_range(-1.0..=1.0f32)),
        Policy::Steered => {
            let (p, d) = (env.achieved(), env.desired());
            core::array::from_fn(|i| {
                ((d[i] - p[i]) / 0.04 + rng.random_range(-0.3..0.3f32)).clamp(-1.0, 1.0)
            })
        }
    }
}

/// Steps per second, median of `repeats` runs of `steps` steps (resets included, as a training
/// loop would do them).
fn steps_per_second(
    id: &str,
    env_id: EnvId,
    policy: Policy,
    steps: usize,
    repeats: usize,
) -> Result<(f64, f64)> {
    let mut rates = Vec::new();
    let mut ik_share = 0.0;
    for r in 0..repeats {
        let mut env = ReachEnv::builtin(id, ReachConfig::paper(env_id))?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(r as u64);
        env.reset(Some(r as u64))?;
        let actions: Vec<[f32; 3]> = Vec::new();
        drop(actions);
        let mut with_ik = 0usize;
        let t = Instant::now();
        for _ in 0..steps {
            let a = action(policy, &env, &mut rng);
            let step = env.step(&a)?;
            with_ik += usize::from(step.info.ik.is_some());
            if step.done() {
                env.reset(None)?;
            }
            black_box(&step);
        }
        rates.push(steps as f64 / t.elapsed().as_secs_f64());
        ik_share = with_ik as f64 / steps as f64;
    }
    Ok((median(&mut rates), ik_share))
}

/// Per-part cost (µs per step) on commands recorded from a steered rollout.
fn breakdown(id: &str, env_id: EnvId) -> Result<[f64; 4]> {
    let mut env = ReachEnv::builtin(id, ReachConfig::paper(env_id))?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(1);
    env.reset(Some(1))?;
    // Record (joints before, command) of steps that called the IK.
    let mut records: Vec<(Vec<f64>, [f32; 3], [f32; 3])> = Vec::new();
    let steps = 20_000;
    let t = Instant::now();
    for _ in 0..steps {
        let before = env.joints().to_vec();
        let a = action(Policy::Steered, &env, &mut rng);
        let step = env.step(&a)?;
        if let (Some(c), Some(_)) = (step.info.command, step.info.ik) {
            records.push((before, c, a));
        }
        if step.done() {
            env.reset(None)?;
        }
    }
    let total = t.elapsed().as_secs_f64() * 1e6 / steps as f64;
    let package = env.package().clone();
    let robot = &package.robot;
    let spec = env.spec().clone();
    let home = robot.ee_pose(&spec.home)?;
    let q0 = rotation::quat_from_matrix(&home.matrix3).map(|v| v as f32);
    let rot = env::paper_target_rotation(q0);
    let config = env.config().ik;
    let model = env.collision_model().clone();

    let t = Instant::now();
    let mut solutions = Vec::with_capacity(records.len());
    for (q, c, _) in &records {
        let target = DAffine3 {
            matrix3: rot,
            translation: DVec3::new(c[0].into(), c[1].into(), c[2].into()),
        };
        solutions.push(ik::solve(robot, &target, q, &config)?.theta);
    }
    let ik_us = t.elapsed().as_secs_f64() * 1e6 / steps as f64;

    let mut frames = vec![DAffine3::IDENTITY; robot.dof()];
    let mut placement = Placement::default();
    let t = Instant::now();
    for theta in &solutions {
        robot.frames_into(theta, &mut frames)?;
        model.place_frames(&robot.base(), &frames, &mut placement)?;
        black_box(model.self_collision(&placement)?);
        if let Some(o) = &spec.obstacle {
            black_box(model.obstacle_collision(&placement, &o.aabb())?);
        }
    }
    let collision_us = t.elapsed().as_secs_f64() * 1e6 / steps as f64;

    let t = Instant::now();
    for ((q, _, _), theta) in records.iter().zip(&solutions) {
        let ee = robot.frames_into(theta, &mut frames)?;
        let jac = robot.jacobian_from_frames(&frames, &ee)?;
        let qd: Vec<f64> = theta.iter().zip(q).map(|(a, b)| 0.225 * (a - b)).collect();
        black_box(jac.linear_velocity(&qd));
    }
    let trajectory_us = t.elapsed().as_secs_f64() * 1e6 / steps as f64;
    Ok([
        ik_us,
        collision_us,
        trajectory_us,
        (total - ik_us - collision_us - trajectory_us).max(0.0),
    ])
}

pub fn run(args: &[String]) -> Result<()> {
    let quick = args.iter().any(|a| a == "--quick");
    let (steps, repeats) = if quick { (20_000, 1) } else { (200_000, 3) };
    println!(
        "| robot | env | (a) random actions, steps/s | share of steps calling IK | (b) steered at the target, steps/s | share calling IK | µs/step (b): IK | collision | trajectory + velocity | rest |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for id in robots::BUILTIN {
        for env_id in [EnvId::E1, EnvId::E2] {
            let (random, random_ik) = steps_per_second(id, env_id, Policy::Random, steps, repeats)?;
            let (steered, steered_ik) =
                steps_per_second(id, env_id, Policy::Steered, steps, repeats)?;
            let [ik_us, col_us, traj_us, rest_us] = breakdown(id, env_id)?;
            println!(
                "| {id} | {env_id} | {random:.0} | {:.0} % | {steered:.0} | {:.0} % | {ik_us:.2} | {col_us:.2} | {traj_us:.2} | {rest_us:.2} |",
                random_ik * 100.0,
                steered_ik * 100.0
            );
        }
    }
    Ok(())
}
