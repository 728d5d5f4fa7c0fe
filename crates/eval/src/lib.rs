//! The paper's evaluation recipe and policy rollouts, target-agnostic, so that `train eval`, the
//! tests and the page compute the same figures with the same code:
//!
//! - [`metrics`]: Tables 1–4 from a training log, Tables 5–6 over evaluation episodes;
//! - [`evaluate`]: a policy on seeded random targets (the paper's Tables 5–6 test);
//! - [`rollout`]: one episode from the environment's current state, step by step, with its
//!   [`Outcome`] (what the page draws as a plan);
//! - [`load_policy`]: a policy from its files' bytes and the environment it was trained in;
//! - [`pairs`]: planners (policies, straight-line IK) judged on seeded (target, obstacle) pairs
//!   with swept collision checks (E3 beside E2 and IK).

pub mod metrics;
pub mod pairs;
mod rollout;

pub use metrics::{
    EvalEpisode, Intervals95, LogError, LogMetrics, LogRow, PolicyMetrics, intervals95,
    log_metrics, parse_log, policy_metrics, threshold,
};
pub use pairs::{PairEpisode, PairMetrics, Planner, evaluate_pairs, judging_env, pair_metrics};
pub use rollout::{Outcome, Rollout, RolloutStep, rollout};

use burn::tensor::Device;
use env::{EnvDescriptor, EnvError, ReachEnv};
use policy::{Policy, PolicyError};
use thiserror::Error;

/// Why an evaluation could not run.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum EvalError {
    /// The environment refused a call or could not be built.
    #[error(transparent)]
    Env(#[from] EnvError),
    /// The policy could not be loaded or run.
    #[error(transparent)]
    Policy(#[from] PolicyError),
    /// The policy's network does not fit the environment's observation or action.
    #[error(
        "the policy takes {policy_input} inputs and gives {policy_actions} actions; the environment observes {env_input} and takes {env_actions}"
    )]
    Mismatch {
        /// Network inputs.
        policy_input: usize,
        /// Network outputs.
        policy_actions: usize,
        /// The environment's flat observation length.
        env_input: usize,
        /// The environment's action length.
        env_actions: usize,
    },
}

/// The environment a policy was trained in, from its metadata.
///
/// # Errors
/// [`EvalError::Env`] when the `env` section does not describe an environment.
pub fn descriptor_of(policy: &Policy) -> Result<EnvDescriptor, EvalError> {
    Ok(EnvDescriptor::from_json(&policy.meta().env)?)
}

/// Checks that `policy` can act in `env` (observation and action lengths).
///
/// # Errors
/// [`EvalError::Mismatch`].
pub fn check_fits(policy: &Policy, env: &ReachEnv) -> Result<(), EvalError> {
    use gym::GoalEnv as _;
    let spaces = env.spaces();
    let (net, layout) = (&policy.meta().network, &policy.meta().observation_layout);
    if net.input_dim != spaces.flat_dim()
        || net.action_dim != spaces.action.dim()
        || layout.goal_dim != spaces.goal.dim()
        || layout.observation_dim != spaces.observation.dim()
    {
        return Err(EvalError::Mismatch {
            policy_input: net.input_dim,
            policy_actions: net.action_dim,
            env_input: spaces.flat_dim(),
            env_actions: spaces.action.dim(),
        });
    }
    Ok(())
}

/// A policy from the bytes of its `policy.json` and weights, and the environment it was trained
/// in (a built-in robot), rebuilt from the policy's [`EnvDescriptor`].
///
/// # Errors
/// Malformed files, weights that do not fit, an environment that cannot be built or does not fit
/// the network.
pub fn load_policy(
    json: &str,
    weights: &[u8],
    device: &Device,
) -> Result<(Policy, ReachEnv), EvalError> {
    load_policy_with(json, weights, device, None)
}

/// [`load_policy`] for a robot that is not built in: the environment is rebuilt for `package`
/// (which must be the robot the policy names); `None` is [`load_policy`].
///
/// # Errors
/// As [`load_policy`], and a package of another robot.
pub fn load_policy_with(
    json: &str,
    weights: &[u8],
    device: &Device,
    package: Option<robots::RobotPackage>,
) -> Result<(Policy, ReachEnv), EvalError> {
    let policy = Policy::from_parts(json, weights, device)?;
    let descriptor = descriptor_of(&policy)?;
    let env = match package {
        Some(package) => descriptor.build_with(package)?,
        None => descriptor.build()?,
    };
    check_fits(&policy, &env)?;
    Ok((policy, env))
}

/// Runs `episodes` episodes with targets from seeds `seed, seed + 1, …`, acting
/// deterministically (the paper's Tables 5–6 test); returns the metrics and every episode.
///
/// # Errors
/// An environment or policy failure.
pub fn evaluate(
    policy: &Policy,
    env: &mut ReachEnv,
    episodes: usize,
    seed: u64,
) -> Result<(PolicyMetrics, Vec<EvalEpisode>), EvalError> {
    let mut out = Vec::with_capacity(episodes);
    for k in 0..episodes {
        let s = seed + k as u64;
        let (mut obs, _) = env.reset(Some(s))?;
        let (mut reward, mut length) = (0.0f64, 0u32);
        loop {
            let action = policy.act(&obs)?;
            let step = env.step(&action)?;
            reward += f64::from(step.reward);
            length += 1;
            let done = step.done();
            let (success, error) = (step.terminated, f64::from(step.info.position_error));
            obs = step.obs;
            if done {
                out.push(EvalEpisode {
                    seed: s,
                    success,
                    reward,
                    length,
                    position_error: error,
                });
                break;
            }
        }
    }
    Ok((policy_metrics(&out), out))
}

/// A failed evaluation episode, replayed to tell how it failed: what a short Table 5–6 row needs
/// to be understood (a collision near the obstacle, a target the policy never closes on, …).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Failure {
    /// The episode's seed.
    pub seed: u64,
    /// How it ended.
    pub outcome: Outcome,
    /// Steps.
    pub length: u32,
    /// Final distance to the target (m).
    pub position_error: f64,
    /// The target.
    pub target: Vec<f32>,
    /// The smallest clearance to the obstacle along the episode (m; `None` without one).
    pub min_clearance: Option<f64>,
}

/// Replays the episodes of [`evaluate`] that did not reach their target, from their seeds, and
/// reports how each ended.
///
/// # Errors
/// An environment or policy failure.
pub fn failures(
    policy: &Policy,
    env: &mut ReachEnv,
    episodes: &[EvalEpisode],
) -> Result<Vec<Failure>, EvalError> {
    let mut out = Vec::new();
    for e in episodes.iter().filter(|e| !e.success) {
        let (obs, _) = env.reset(Some(e.seed))?;
        let r = rollout(policy, env)?;
        out.push(Failure {
            seed: e.seed,
            outcome: r.outcome,
            length: r.steps.len() as u32,
            position_error: f64::from(r.position_error),
            target: obs.desired_goal,
            min_clearance: r.min_clearance(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    const E1_JSON: &str = include_str!("../../../pretrained/ur3/e1/td3/policy.json");
    const E1_WEIGHTS: &[u8] = include_bytes!("../../../pretrained/ur3/e1/td3/actor.bpk");

    fn e1() -> (Policy, ReachEnv) {
        load_policy(E1_JSON, E1_WEIGHTS, &Device::flex()).unwrap()
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn evaluate_is_a_rollout_per_seed() {
        let (policy, mut env) = e1();
        let (m, episodes) = evaluate(&policy, &mut env, 6, 1000).unwrap();
        assert_eq!(m.episodes, 6);
        for e in &episodes {
            env.reset(Some(e.seed)).unwrap();
            let r = rollout(&policy, &mut env).unwrap();
            assert_eq!(r.steps.len() as u32, e.length);
            assert_eq!(r.outcome == Outcome::Reached, e.success);
            assert_eq!(r.total_reward, e.reward);
            assert_eq!(f64::from(r.position_error), e.position_error);
            assert_eq!(r.path().len(), r.steps.len() + 1);
        }
        assert!(m.success_rate >= 5.0 / 6.0, "{m:?}");
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn failures_replay_exactly_the_failed_episodes() {
        let (policy, mut env) = e1();
        let (_, all) = evaluate(&policy, &mut env, 6, 1000).unwrap();
        let mut episodes: Vec<EvalEpisode> = all.into_iter().filter(|e| e.success).collect();
        assert!(episodes.len() >= 4, "{episodes:?}");
        assert!(failures(&policy, &mut env, &episodes).unwrap().is_empty());
        // Mark two episodes failed: their replays are the same episodes, with the outcome the
        // environment gave (these reached their targets) and their own targets.
        episodes[1].success = false;
        episodes[3].success = false;
        let replayed = failures(&policy, &mut env, &episodes).unwrap();
        assert_eq!(replayed.len(), 2);
        for (f, e) in replayed.iter().zip([episodes[1], episodes[3]]) {
            assert_eq!(f.seed, e.seed);
            assert_eq!(f.length, e.length);
            assert_eq!(f.position_error, e.position_error);
            assert_eq!(f.outcome, Outcome::Reached);
            assert_eq!(f.min_clearance, None, "E1 has no obstacle");
            let (obs, _) = env.reset(Some(e.seed)).unwrap();
            assert_eq!(f.target, obs.desired_goal);
        }
        assert_ne!(replayed[0].target, replayed[1].target);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_rollout_is_deterministic_and_resumes_mid_episode() {
        let (policy, mut env) = e1();
        env.reset(Some(42)).unwrap();
        let mut copy = env.clone();
        let full = rollout(&policy, &mut env).unwrap();
        assert_eq!(rollout(&policy, &mut copy).unwrap(), full);
        assert!(full.steps.len() >= 2, "{}", full.steps.len());
        // Replan after two steps: the continuation is the same plan.
        env.reset(Some(42)).unwrap();
        for s in &full.steps[..2] {
            env.step(&s.action).unwrap();
        }
        let rest = rollout(&policy, &mut env).unwrap();
        assert_eq!(rest.steps[..], full.steps[2..]);
        assert_eq!(rest.outcome, full.outcome);
        // Every step that moved has its joint motion, ending at the step's joints.
        for s in &full.steps {
            if let Some(m) = &s.motion {
                assert_eq!(m.to, s.joints);
            }
        }
        // A finished episode cannot be rolled out.
        assert!(matches!(
            rollout(&policy, &mut env),
            Err(EvalError::Env(EnvError::NeedsReset))
        ));
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn outcomes_name_the_cause() {
        use env::Cause;
        assert_eq!(Outcome::of(true, Some(Cause::TimeLimit)), Outcome::Reached);
        assert_eq!(
            Outcome::of(false, Some(Cause::ObstacleCollision)).as_str(),
            "obstacle_collision"
        );
        assert_eq!(
            Outcome::of(false, Some(Cause::TimeLimit)),
            Outcome::OutOfSteps
        );
        assert_eq!(
            Outcome::of(false, Some(Cause::OutOfSearchBox)),
            Outcome::LeftSearchBox
        );
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_policy_that_does_not_fit_its_environment_is_refused() {
        let device = Device::flex();
        let mut meta: policy::PolicyMeta = serde_json::from_str(E1_JSON).unwrap();
        meta.network.input_dim = 10;
        meta.observation_layout.observation_dim = 4;
        let actor = policy::ActorNet::new(&meta.network, &device, 1).unwrap();
        let bytes = actor.to_bytes().unwrap();
        // (New weights: the shipped file's digest no longer names them.)
        meta.weights_sha256 = Some(policy::weights_sha256(&bytes));
        let json = serde_json::to_string(&meta).unwrap();
        assert!(matches!(
            load_policy(&json, &bytes, &device),
            Err(EvalError::Mismatch {
                policy_input: 10,
                env_input: 12,
                ..
            })
        ));
        meta.env = serde_json::json!({"robot": "kuka", "env": "e1"});
        let json = serde_json::to_string(&meta).unwrap();
        assert!(matches!(
            load_policy(&json, &bytes, &device),
            Err(EvalError::Env(_))
        ));
    }
}
