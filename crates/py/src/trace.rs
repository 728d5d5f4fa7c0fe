use env::{EnvDescriptor, ReachEnv};
use gym::GoalObs;
use serde_json::{Value, json};

use crate::BindError;

/// SplitMix64: the trace's action generator (a few lines, so Python could regenerate it too).
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A value in `[-1, 1)`.
    pub fn uniform(&mut self) -> f32 {
        // 24 random bits: every value is an exact f32.
        (self.next_u64() >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }
}

/// `observation ‖ achieved_goal ‖ desired_goal` as f32 bit patterns.
fn bits(obs: &GoalObs) -> Vec<u32> {
    obs.observation
        .iter()
        .chain(&obs.achieved_goal)
        .chain(&obs.desired_goal)
        .map(|v| v.to_bits())
        .collect()
}

/// `steps` steps of the environment `descriptor` describes, reset with `seed` and then, after
/// each episode, with no seed (continuing the stream), written down bit for bit: every action,
/// observation (`observation ‖ achieved_goal ‖ desired_goal`) and reward as f32 bit patterns,
/// the flags, the cause, and the observation of each reset. Half the steps steer toward the
/// target, so episodes also succeed.
///
/// # Errors
/// The description's errors.
pub fn trace(descriptor: &EnvDescriptor, seed: u64, steps: usize) -> Result<Value, BindError> {
    let mut env: ReachEnv = descriptor.build()?;
    let mut rng = SplitMix64(seed ^ 0x5eed);
    let (obs, _) = env.reset(Some(seed))?;
    let first = bits(&obs);
    let mut records = Vec::with_capacity(steps);
    for _ in 0..steps {
        let steer = rng.next_u64() & 1 == 0;
        let (p, d) = (env.achieved(), env.desired());
        let factor = env.config().action_step_factor;
        let action: [f32; 3] = core::array::from_fn(|i| {
            if steer {
                ((d[i] - p[i]) / factor).clamp(-1.0, 1.0)
            } else {
                rng.uniform()
            }
        });
        let s = env.step(&action)?;
        let reset = if s.done() {
            Some(bits(&env.reset(None)?.0))
        } else {
            None
        };
        records.push(json!({
            "action": action.map(f32::to_bits),
            "obs": bits(&s.obs),
            "reward": s.reward.to_bits(),
            "terminated": s.terminated,
            "truncated": s.truncated,
            "is_success": s.info.is_success,
            "cause": s.info.cause.map(|c| c.as_str()),
            "reset": reset,
        }));
    }
    Ok(json!({
        "env": descriptor.to_json(),
        "seed": seed,
        "reset": first,
        "steps": records,
    }))
}
