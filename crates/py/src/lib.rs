//! reachlab's reach environments for Python: the Rust half of the `reachlab` wheel.
//!
//! The Python package (`python/reachlab/`) is a thin `gymnasium.Env` subclass over
//! [`env::ReachEnv`] (SB3 checks `isinstance`, and a PyO3 class cannot inherit a Python class)
//! and a `gymnasium.vector.VectorEnv` over [`EnvBatch`]. This crate holds what the binding needs
//! beyond the env itself, in plain Rust so that it is tested without Python:
//!
//! - [`EnvBatch`]: N environments stepped together, with gymnasium 1.x's *next-step* autoreset,
//!   the whole batch checked before any environment moves, optionally on several threads;
//! - [`compute_rewards`]: the reward of a batch of goals (what SB3's HER asks), bit for bit the
//!   reward a step gave, from the causes and (E3) the obstacles the steps' infos carry;
//! - [`trace`]: a seeded episode of the Rust env written down bit for bit, which the Python tests
//!   replay through the wheel (`examples/trace.rs` writes it).
//!
//! The PyO3 module itself (`python.rs`) is compiled only with the `python` feature, which
//! maturin enables (`pyproject.toml`); `cargo build --workspace` neither needs nor links
//! libpython.
//!
//! # Limitations
//! - Built-in robots only (the six of [`robots::BUILTIN`]); no `render` (the playground draws).
//! - One autoreset mode, gymnasium's default `NEXT_STEP`.

mod batch;
mod error;
#[cfg(feature = "python")]
// PyO3's macros expand to `unsafe` FFI glue; the module's own code has none.
#[allow(unsafe_code)]
mod python;
mod trace;

pub use batch::{Autoreset, EnvBatch, Slot};
pub use error::BindError;
pub use trace::{SplitMix64, trace};

use env::{Cause, ReachEnv};
use geometry::Obstacle;
use glam::DVec3;

/// Every [`Cause`], in the order of their codes (`1 + index`; `0` is no cause).
pub const CAUSES: [Cause; 6] = [
    Cause::OutOfSearchBox,
    Cause::IkNotConverged,
    Cause::NearSingular,
    Cause::SelfCollision,
    Cause::ObstacleCollision,
    Cause::TimeLimit,
];

/// The cause named `name` (as [`Cause::as_str`] writes it).
///
/// # Errors
/// [`BindError::UnknownCause`] for any other name.
pub fn parse_cause(name: &str) -> Result<Cause, BindError> {
    CAUSES
        .into_iter()
        .find(|c| c.as_str() == name)
        .ok_or_else(|| BindError::UnknownCause(name.to_owned()))
}

/// The rewards of `achieved` against `desired` goals (3 values each, back to back), as `env`'s
/// steps compute them: the task's reward, minus its failure penalty where `causes` gives a
/// failure. `obstacles` (4 values per goal: centre, radius) are the transitions' own obstacles
/// for a task that observes its obstacle (E3); without them, or for other tasks, the reward uses
/// `env`'s obstacle (E2's is fixed).
///
/// # Errors
/// [`BindError::Lengths`] for batches that do not fit together.
pub fn compute_rewards(
    env: &ReachEnv,
    achieved: &[f32],
    desired: &[f32],
    causes: Option<&[Option<Cause>]>,
    obstacles: Option<&[f32]>,
) -> Result<Vec<f32>, BindError> {
    let n = achieved.len() / env::GOAL_DIM;
    let fits = |what: &'static str, got: usize, per: usize| {
        if got == n * per {
            Ok(())
        } else {
            Err(BindError::Lengths {
                what,
                expected: n * per,
                got,
            })
        }
    };
    fits("achieved goals", achieved.len(), env::GOAL_DIM)?;
    fits("desired goals", desired.len(), env::GOAL_DIM)?;
    if let Some(c) = causes {
        fits("infos", c.len(), 1)?;
    }
    let obstacles = obstacles.filter(|_| env.task().observes_obstacle());
    if let Some(o) = obstacles {
        fits("obstacles", o.len(), 4)?;
    }
    let task = env.task();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let own = obstacles.map(|o| {
            let v = &o[4 * i..4 * i + 4];
            let centre = DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]));
            Obstacle::sphere(centre, f64::from(v[3]))
        });
        let obstacle = own.as_ref().or(env.obstacle());
        let g = 3 * i..3 * i + 3;
        let reward = env::reach_reward(
            &achieved[g.clone()],
            &desired[g],
            obstacle,
            task.threshold(),
        )?;
        let cause = causes.and_then(|c| c[i]);
        out.push(reward - task.penalty(cause));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use env::{EnvDescriptor, ReachConfig};
    use gym::GoalEnv as _;
    use robots::EnvId;

    #[test]
    fn causes_round_trip_by_name() {
        for c in CAUSES {
            assert_eq!(parse_cause(c.as_str()).unwrap(), c);
        }
        let err = parse_cause("meteor").unwrap_err();
        assert!(err.to_string().contains("meteor"), "{err}");
    }

    /// The batched reward of each step's goals, cause and obstacle is the step's reward, bit
    /// for bit, in every environment (E3 charges failures and moves its obstacle).
    #[test]
    fn batched_rewards_are_the_steps_rewards() {
        for env_id in ["e1", "e2", "e3"] {
            let env_id = EnvId::new(env_id).unwrap();
            let mut env = ReachEnv::builtin("ur3", ReachConfig::paper(env_id)).unwrap();
            let mut rng = SplitMix64(3);
            let (mut achieved, mut desired, mut causes, mut obstacles, mut rewards) =
                (vec![], vec![], vec![], vec![], vec![]);
            env.reset(Some(5)).unwrap();
            for _ in 0..300 {
                let a: [f32; 3] = core::array::from_fn(|_| rng.uniform());
                let s = env.step(&a).unwrap();
                achieved.extend_from_slice(&s.obs.achieved_goal);
                desired.extend_from_slice(&s.obs.desired_goal);
                causes.push(s.info.cause);
                obstacles.extend_from_slice(s.obs.observation.get(6..10).unwrap_or(&[0.0; 4]));
                rewards.push(s.reward);
                if s.done() {
                    env.reset(None).unwrap();
                }
            }
            let got = compute_rewards(&env, &achieved, &desired, Some(&causes), Some(&obstacles))
                .unwrap();
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&rewards), "{env_id}");
            // Without infos, the penalty is not charged: gym's compute_reward without info.
            let plain = compute_rewards(&env, &achieved[..3], &desired[..3], None, None).unwrap();
            let one = env
                .compute_reward(&achieved[..3], &desired[..3], None)
                .unwrap();
            if env_id.as_str() != "e3" {
                assert_eq!(plain[0].to_bits(), one.to_bits());
            }
        }
    }

    #[test]
    fn batches_that_do_not_fit_are_refused() {
        let env = EnvDescriptor::paper("ur3", EnvId::E1).build().unwrap();
        for (a, d, c) in [(6, 3, 2), (6, 6, 1), (4, 4, 0)] {
            let causes = vec![None; c];
            let causes = (c > 0).then_some(causes.as_slice());
            let r = compute_rewards(&env, &vec![0.0; a], &vec![0.0; d], causes, None);
            assert!(matches!(r, Err(BindError::Lengths { .. })), "{a} {d} {c}");
        }
    }
}
