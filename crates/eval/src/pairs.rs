//! Planners judged on seeded (target, obstacle) pairs: the E3 comparison of issue 12. The pairs
//! come from an environment with a random obstacle (E3: seed `s` gives target and obstacle);
//! every planner moves in an environment with that target and obstacle and swept collision
//! checks, so all are judged by the same check.

use env::{Cause, EnvDescriptor, ReachEnv};
use policy::Policy;
use serde::Serialize;

use crate::EvalError;

/// What chooses the actions.
#[derive(Debug, Clone, Copy)]
pub enum Planner<'a> {
    /// A trained policy acting deterministically on its environment's observation (an E2 policy
    /// does not see the obstacle; an E3 policy does).
    Policy(&'a Policy),
    /// Inverse kinematics straight to the target: each step commands the largest displacement
    /// toward it (the action `(target − tool) / step factor`, clipped to `[-1, 1]`).
    StraightIk,
}

/// One judged episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairEpisode {
    /// The pair's seed.
    pub seed: u64,
    /// The tool reached the target without a collision on the way (the paper's env may end a
    /// step both at the target and in collision: it moves to a refused result).
    pub success: bool,
    /// The episode ended on a collision with the obstacle.
    pub obstacle_collision: bool,
    /// The episode ended on a self-collision.
    pub self_collision: bool,
    /// Steps taken.
    pub length: u32,
    /// `|p − p_d|` at the end (m).
    pub position_error: f64,
    /// The smallest robot–obstacle distance over every trajectory sample (m; 0 on contact).
    pub min_clearance: f64,
    /// Joint-space length of the motion (the sum of each step's joint displacement's Euclidean
    /// norm; radians, metres for prismatic joints).
    pub joint_path_length: f64,
    /// The tool's path length (the sum of each step's tool displacement, m).
    pub tool_path_length: f64,
}

/// Figures over the pairs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairMetrics {
    /// Pairs judged.
    pub episodes: usize,
    /// Share of pairs where the tool reached the target.
    pub success_rate: f64,
    /// Share of pairs that ended on an obstacle collision.
    pub collision_rate: f64,
    /// Share of pairs that ended on a self-collision.
    pub self_collision_rate: f64,
    /// Mean steps over all pairs.
    pub mean_episode_length: f64,
    /// Mean final position error over all pairs (m).
    pub mean_abs_position_error: f64,
    /// Mean over the pairs of each episode's smallest clearance (m).
    pub mean_min_clearance: f64,
    /// The smallest clearance of any pair (m).
    pub min_clearance: f64,
    /// Mean joint-space path length of the successful pairs.
    pub mean_joint_path_length: f64,
    /// Mean tool path length of the successful pairs (m).
    pub mean_tool_path_length: f64,
}

/// The figures of `episodes`.
pub fn pair_metrics(episodes: &[PairEpisode]) -> PairMetrics {
    let n = episodes.len().max(1) as f64;
    let share =
        |f: &dyn Fn(&PairEpisode) -> bool| episodes.iter().filter(|e| f(e)).count() as f64 / n;
    let mean = |f: &dyn Fn(&PairEpisode) -> f64| episodes.iter().map(f).sum::<f64>() / n;
    PairMetrics {
        episodes: episodes.len(),
        success_rate: share(&|e| e.success),
        collision_rate: share(&|e| e.obstacle_collision),
        self_collision_rate: share(&|e| e.self_collision),
        mean_episode_length: mean(&|e| f64::from(e.length)),
        mean_abs_position_error: mean(&|e| e.position_error),
        mean_min_clearance: mean(&|e| e.min_clearance),
        min_clearance: episodes
            .iter()
            .map(|e| e.min_clearance)
            .fold(f64::INFINITY, f64::min),
        mean_joint_path_length: mean_of_successes(episodes, |e| e.joint_path_length),
        mean_tool_path_length: mean_of_successes(episodes, |e| e.tool_path_length),
    }
}

/// The mean of `f` over the successful episodes (0 when none succeeded).
fn mean_of_successes(episodes: &[PairEpisode], f: impl Fn(&PairEpisode) -> f64) -> f64 {
    let (sum, n) = episodes
        .iter()
        .filter(|e| e.success)
        .fold((0.0, 0usize), |(s, n), e| (s + f(e), n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// The environment a planner is judged in: `descriptor`'s, with swept collision checks on.
///
/// # Errors
/// The descriptor does not build.
pub fn judging_env(descriptor: &EnvDescriptor) -> Result<ReachEnv, EvalError> {
    let mut d = descriptor.clone();
    d.options.swept_collision_check = true;
    Ok(d.build()?)
}

/// Runs `planner` in `env` (an environment with an obstacle, see [`judging_env`]) on the pairs
/// that `pairs` (an environment with a random obstacle) draws for seeds `seed, seed + 1, …`.
///
/// # Errors
/// An environment without an obstacle, a pair it cannot host, a policy failure.
pub fn evaluate_pairs(
    planner: Planner<'_>,
    env: &mut ReachEnv,
    pairs: &mut ReachEnv,
    episodes: usize,
    seed: u64,
) -> Result<(PairMetrics, Vec<PairEpisode>), EvalError> {
    if let Planner::Policy(p) = planner {
        crate::check_fits(p, env)?;
    }
    let factor = f64::from(env.config().action_step_factor);
    let mut out = Vec::with_capacity(episodes);
    for k in 0..episodes {
        let s = seed + k as u64;
        pairs.reset(Some(s))?;
        let target = pairs.desired();
        let obstacle = *pairs
            .obstacle()
            .ok_or(EvalError::Env(env::EnvError::NoObstacle))?;
        env.reset(Some(s))?;
        env.set_target(target)?;
        env.set_obstacle(obstacle.centre.to_array(), Some(obstacle.radius))?;
        let mut obs = env.observation();
        let mut min_clearance = env.last_step_clearance()?.unwrap_or(f64::INFINITY);
        let mut length = 0u32;
        let (mut joint_path_length, mut tool_path_length) = (0.0, 0.0);
        loop {
            let (q0, p0) = (env.joints().to_vec(), env.achieved());
            let action = match planner {
                Planner::Policy(p) => p.act(&obs)?,
                Planner::StraightIk => {
                    let (p, d) = (env.achieved(), env.desired());
                    (0..3)
                        .map(|i| {
                            ((f64::from(d[i]) - f64::from(p[i])) / factor).clamp(-1.0, 1.0) as f32
                        })
                        .collect()
                }
            };
            let step = env.step(&action)?;
            length += 1;
            joint_path_length += q0
                .iter()
                .zip(env.joints())
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt();
            let p1 = env.achieved();
            tool_path_length += (0..3)
                .map(|i| (f64::from(p1[i]) - f64::from(p0[i])).powi(2))
                .sum::<f64>()
                .sqrt();
            if let Some(c) = env.last_step_clearance()? {
                min_clearance = min_clearance.min(c);
            }
            if step.done() {
                let cause = step.info.cause;
                let obstacle_collision = cause == Some(Cause::ObstacleCollision);
                let self_collision = cause == Some(Cause::SelfCollision);
                out.push(PairEpisode {
                    seed: s,
                    success: step.terminated && !obstacle_collision && !self_collision,
                    obstacle_collision,
                    self_collision,
                    length,
                    position_error: f64::from(step.info.position_error),
                    min_clearance,
                    joint_path_length,
                    tool_path_length,
                });
                break;
            }
            obs = step.obs;
        }
    }
    Ok((pair_metrics(&out), out))
}

#[cfg(test)]
mod tests {
    use super::*;
    use env::ReachConfig;
    use robots::EnvId;
    use wasm_bindgen_test::wasm_bindgen_test;

    fn e3() -> ReachEnv {
        ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E3)).unwrap()
    }

    /// Straight-line IK in E3: deterministic, and the obstacle drawn between home and targets
    /// stops some of its moves; a collision leaves no clearance.
    #[wasm_bindgen_test(unsupported = test)]
    fn straight_ik_is_judged_on_the_same_pairs_every_time() {
        let (mut env, mut pairs) = (e3(), e3());
        let (m, eps) = evaluate_pairs(Planner::StraightIk, &mut env, &mut pairs, 40, 0).unwrap();
        let (m2, eps2) = evaluate_pairs(Planner::StraightIk, &mut e3(), &mut e3(), 40, 0).unwrap();
        assert_eq!((m, eps.clone()), (m2, eps2));
        eprintln!("straight IK on 40 UR3 E3 pairs: {m:?}");
        assert_eq!(m.episodes, 40);
        assert!(m.success_rate > 0.2, "{m:?}");
        assert!(m.success_rate + m.collision_rate <= 1.0, "{m:?}");
        assert!(
            m.collision_rate > 0.0,
            "the obstacles block some straight paths: {m:?}"
        );
        for e in &eps {
            assert!(e.min_clearance >= 0.0);
            if e.obstacle_collision {
                assert!(!e.success && e.min_clearance == 0.0, "{e:?}");
            }
        }
        assert!(m.min_clearance == 0.0);
    }

    /// A blind E2 environment hosts E3's pairs: the same target and obstacle, swept checks.
    #[wasm_bindgen_test(unsupported = test)]
    fn an_e2_environment_hosts_the_e3_pairs() {
        let mut e2 = judging_env(&EnvDescriptor::paper("ur3", EnvId::E2)).unwrap();
        assert!(e2.config().swept_collision_check);
        let mut pairs = e3();
        let (_, on_e2) = evaluate_pairs(Planner::StraightIk, &mut e2, &mut pairs, 20, 5).unwrap();
        let (_, on_e3) = evaluate_pairs(Planner::StraightIk, &mut e3(), &mut e3(), 20, 5).unwrap();
        // Straight IK ignores observations: the same pairs give the same episodes.
        assert_eq!(on_e2, on_e3);
        // E1 has no obstacle to place.
        let mut e1 = judging_env(&EnvDescriptor::paper("ur3", EnvId::E1)).unwrap();
        assert!(evaluate_pairs(Planner::StraightIk, &mut e1, &mut e3(), 1, 0).is_err());
    }
}
