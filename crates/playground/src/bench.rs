//! Timing the policy in the page (`reachlab.benchmark`, run by `cargo xtask bench-web`): the
//! clock is passed in (`performance.now()` on the web), so the same code times natively too.

use crate::PlaygroundError;
use crate::plan::Planner;

/// Steps per batch in [`Timings::batch_ms`] (`performance.now()` is coarse: a batch's mean is
/// finer than one step's reading).
pub const BATCH: usize = 10;
/// Steps per timed run in [`Timings::plan_ms`]: the work of a 100-step plan.
pub const PLAN_STEPS: usize = 100;

/// What [`run`] measured (milliseconds).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timings {
    /// Each environment step with the policy: forward pass, IK, collision checks.
    pub step_ms: Vec<f64>,
    /// Each batch of [`BATCH`] consecutive steps, divided by [`BATCH`].
    pub batch_ms: Vec<f64>,
    /// Each run of [`PLAN_STEPS`] steps (episodes restarted as they end, as a 100-step plan
    /// would run on).
    pub plan_ms: Vec<f64>,
}

/// Times `steps` single steps and `plans` runs of [`PLAN_STEPS`] steps of `planner`'s policy
/// in its environment, on episodes seeded 0, 1, …
///
/// # Errors
/// [`PlaygroundError::Plan`] when a step fails (a bug).
pub fn run(
    planner: &Planner,
    steps: usize,
    plans: usize,
    now: &dyn Fn() -> f64,
) -> Result<Timings, PlaygroundError> {
    let mut env = planner.env().clone();
    let policy = planner.policy();
    let mut seed = 0;
    let plan_error = |e: eval::EvalError| PlaygroundError::Plan(e);
    let mut obs = env.reset(Some(seed)).map_err(|e| plan_error(e.into()))?.0;
    let mut step =
        |env: &mut env::ReachEnv, obs: &mut gym::GoalObs| -> Result<(), PlaygroundError> {
            let action = policy.act(obs).map_err(|e| plan_error(e.into()))?;
            let out = env.step(&action).map_err(|e| plan_error(e.into()))?;
            *obs = if out.done() {
                seed += 1;
                env.reset(Some(seed)).map_err(|e| plan_error(e.into()))?.0
            } else {
                out.obs
            };
            Ok(())
        };
    let mut timings = Timings::default();
    let mut batch_start = now();
    for k in 0..steps {
        let start = now();
        step(&mut env, &mut obs)?;
        let end = now();
        timings.step_ms.push(end - start);
        if (k + 1) % BATCH == 0 {
            timings.batch_ms.push((end - batch_start) / BATCH as f64);
            batch_start = now();
        }
    }
    for _ in 0..plans {
        let start = now();
        for _ in 0..PLAN_STEPS {
            step(&mut env, &mut obs)?;
        }
        timings.plan_ms.push(now() - start);
    }
    Ok(timings)
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::plan::tests::ur3_e1;

    #[test]
    fn every_step_and_run_is_timed() {
        let ticks = Cell::new(0.0);
        let now = || {
            ticks.set(ticks.get() + 1.0);
            ticks.get()
        };
        let t = run(&ur3_e1(), 25, 2, &now).unwrap();
        assert_eq!(t.step_ms.len(), 25);
        assert!(t.step_ms.iter().all(|&ms| ms == 1.0), "one tick per step");
        assert_eq!(t.batch_ms.len(), 2);
        assert_eq!(t.plan_ms.len(), 2);
    }
}
