use env::{EnvDescriptor, EnvError, ReachEnv, ReachInfo};
use gym::GoalObs;

use crate::BindError;

/// One environment's part of a batch step.
#[derive(Debug, Clone, PartialEq)]
pub struct Slot {
    /// Observation after the step (after the reset, for an environment reset in this step).
    pub obs: GoalObs,
    /// Reward (0 for an environment reset in this step).
    pub reward: f32,
    /// The task ended on its own.
    pub terminated: bool,
    /// The episode was cut short.
    pub truncated: bool,
    /// The step's info (the reset's, for an environment reset in this step).
    pub info: ReachInfo,
    /// The environment's previous step ended its episode, so this step reset it and ignored its
    /// action (gymnasium's `NEXT_STEP` autoreset).
    pub reset: bool,
    /// `SAME_STEP` autoreset: this step ended the episode, whose last observation and info are
    /// these; `obs` and `info` above are the reset's that followed in the same step.
    pub final_step: Option<(GoalObs, ReachInfo)>,
}

/// When an environment whose episode ended is reset (gymnasium 1.x's `AutoresetMode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Autoreset {
    /// By the next `step`, which ignores its action (gymnasium's default).
    #[default]
    NextStep,
    /// In the step that ended it: the slot reports the step's reward and flags, the reset's
    /// observation and info, and the episode's last ones in [`Slot::final_step`].
    SameStep,
}

/// N environments of one description, stepped together. By default gymnasium 1.x's
/// `NEXT_STEP` autoreset (an environment whose episode ended is reset by the next `step`, which
/// ignores its action and reports reward 0, neither terminated nor truncated, and the reset's
/// observation and info); [`Autoreset::SameStep`] on request.
#[derive(Debug, Clone)]
pub struct EnvBatch {
    envs: Vec<ReachEnv>,
    autoreset: Vec<bool>,
    started: bool,
    threads: usize,
    mode: Autoreset,
}

impl EnvBatch {
    /// `n` environments built from `descriptor`, stepped on one thread.
    ///
    /// # Errors
    /// [`BindError::Empty`] for `n == 0`; the description's errors.
    pub fn new(descriptor: &EnvDescriptor, n: usize) -> Result<Self, BindError> {
        if n == 0 {
            return Err(BindError::Empty);
        }
        let envs = (0..n)
            .map(|_| descriptor.build())
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            envs,
            autoreset: vec![false; n],
            started: false,
            threads: 1,
            mode: Autoreset::NextStep,
        })
    }

    /// Resets ended episodes as `mode` says.
    pub fn with_autoreset(mut self, mode: Autoreset) -> Self {
        self.mode = mode;
        self
    }

    /// The autoreset mode.
    pub fn autoreset(&self) -> Autoreset {
        self.mode
    }

    /// Steps on up to `threads` threads (each a slice of the environments; at least one).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.clamp(1, self.envs.len());
        self
    }

    /// The number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Never: a batch has at least one environment.
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> &[ReachEnv] {
        &self.envs
    }

    /// Resets every environment, `seeds[i]` seeding environment `i` (`None` continues its
    /// stream); clears pending autoresets.
    ///
    /// # Errors
    /// [`BindError::Lengths`] unless there is one seed per environment (then nothing is reset).
    pub fn reset(&mut self, seeds: &[Option<u64>]) -> Result<Vec<(GoalObs, ReachInfo)>, BindError> {
        if seeds.len() != self.envs.len() {
            return Err(BindError::Lengths {
                what: "seeds",
                expected: self.envs.len(),
                got: seeds.len(),
            });
        }
        let out = self
            .envs
            .iter_mut()
            .zip(seeds)
            .map(|(env, seed)| env.reset(*seed))
            .collect::<Result<Vec<_>, _>>()?;
        self.autoreset.fill(false);
        self.started = true;
        Ok(out)
    }

    /// Steps every environment with its action (3 values each, back to back), resetting those
    /// whose previous step ended their episode.
    ///
    /// # Errors
    /// [`BindError::NotReset`] before the first reset, [`BindError::Lengths`] for the wrong
    /// number of values, [`BindError::InBatch`] for a non-finite action of an environment that
    /// steps: all checked before any environment moves.
    pub fn step(&mut self, actions: &[f32]) -> Result<Vec<Slot>, BindError> {
        if !self.started {
            return Err(BindError::NotReset);
        }
        let n = self.envs.len();
        if actions.len() != 3 * n {
            return Err(BindError::Lengths {
                what: "actions",
                expected: 3 * n,
                got: actions.len(),
            });
        }
        for (index, (a, &reset)) in actions.chunks_exact(3).zip(&self.autoreset).enumerate() {
            if let Some(v) = a.iter().find(|v| !v.is_finite()).filter(|_| !reset) {
                return Err(BindError::InBatch {
                    index,
                    source: EnvError::InvalidAction {
                        reason: format!("{v} is not finite"),
                    },
                });
            }
        }
        let mode = self.mode;
        let slots = if self.threads <= 1 {
            step_slice(&mut self.envs, &mut self.autoreset, actions, 0, mode)
        } else {
            let chunk = n.div_ceil(self.threads);
            std::thread::scope(|scope| {
                let handles: Vec<_> = self
                    .envs
                    .chunks_mut(chunk)
                    .zip(self.autoreset.chunks_mut(chunk))
                    .zip(actions.chunks(3 * chunk))
                    .enumerate()
                    .map(|(k, ((envs, flags), a))| {
                        scope.spawn(move || step_slice(envs, flags, a, k * chunk, mode))
                    })
                    .collect();
                handles
                    .into_iter()
                    .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                    .collect()
            })
        };
        slots.into_iter().collect()
    }
}

/// Steps (or autoresets) `envs`, the first of which is environment `first` of the batch.
fn step_slice(
    envs: &mut [ReachEnv],
    autoreset: &mut [bool],
    actions: &[f32],
    first: usize,
    mode: Autoreset,
) -> Vec<Result<Slot, BindError>> {
    envs.iter_mut()
        .zip(autoreset)
        .zip(actions.chunks_exact(3))
        .enumerate()
        .map(|(i, ((env, reset), action))| {
            step_one(env, reset, action, mode).map_err(|source| BindError::InBatch {
                index: first + i,
                source,
            })
        })
        .collect()
}

fn step_one(
    env: &mut ReachEnv,
    autoreset: &mut bool,
    action: &[f32],
    mode: Autoreset,
) -> Result<Slot, EnvError> {
    if *autoreset {
        let (obs, info) = env.reset(None)?;
        *autoreset = false;
        return Ok(Slot {
            obs,
            reward: 0.0,
            terminated: false,
            truncated: false,
            info,
            reset: true,
            final_step: None,
        });
    }
    let s = env.step(action)?;
    if mode == Autoreset::SameStep && s.done() {
        let (obs, info) = env.reset(None)?;
        return Ok(Slot {
            obs,
            reward: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
            info,
            reset: false,
            final_step: Some((s.obs, s.info)),
        });
    }
    *autoreset = s.done();
    Ok(Slot {
        obs: s.obs,
        reward: s.reward,
        terminated: s.terminated,
        truncated: s.truncated,
        info: s.info,
        reset: false,
        final_step: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SplitMix64;
    use robots::EnvId;

    /// A batch is N single environments with next-step autoreset, on one thread or several.
    #[test]
    fn a_batch_steps_as_single_envs_do() {
        let d = EnvDescriptor::paper("abb_irb_120", EnvId::new("e3").unwrap());
        let n = 5;
        for threads in [1, 2, 3] {
            let mut batch = EnvBatch::new(&d, n).unwrap().with_threads(threads);
            let mut singles: Vec<_> = (0..n).map(|_| d.build().unwrap()).collect();
            let seeds: Vec<_> = (0..n as u64).map(|i| Some(40 + i)).collect();
            let first = batch.reset(&seeds).unwrap();
            for ((env, seed), (obs, _)) in singles.iter_mut().zip(&seeds).zip(&first) {
                assert_eq!(&env.reset(*seed).unwrap().0, obs);
            }
            let mut ended = vec![false; n];
            let mut rng = SplitMix64(9);
            let mut resets = 0;
            for _ in 0..150 {
                let actions: Vec<f32> = (0..3 * n).map(|_| rng.uniform()).collect();
                let slots = batch.step(&actions).unwrap();
                for (i, slot) in slots.iter().enumerate() {
                    let env = &mut singles[i];
                    if ended[i] {
                        let (obs, info) = env.reset(None).unwrap();
                        assert!(slot.reset && slot.reward == 0.0 && !slot.terminated);
                        assert_eq!((&slot.obs, &slot.info), (&obs, &info));
                        ended[i] = false;
                        resets += 1;
                    } else {
                        let s = env.step(&actions[3 * i..3 * i + 3]).unwrap();
                        assert_eq!(slot.obs, s.obs);
                        assert_eq!(slot.reward.to_bits(), s.reward.to_bits());
                        assert_eq!(
                            (slot.terminated, slot.truncated),
                            (s.terminated, s.truncated)
                        );
                        ended[i] = s.done();
                    }
                }
            }
            assert!(resets > 0, "no episode ended in 150 steps");
        }
    }

    /// Same-step autoreset: the step that ends an episode reports its reward and flags, the
    /// reset's observation and info, and the episode's last ones beside them.
    #[test]
    fn same_step_autoreset_resets_in_the_ending_step() {
        let d = EnvDescriptor::paper("ur3", EnvId::E1);
        let n = 4;
        for threads in [1, 2] {
            let mut batch = EnvBatch::new(&d, n)
                .unwrap()
                .with_threads(threads)
                .with_autoreset(Autoreset::SameStep);
            assert_eq!(batch.autoreset(), Autoreset::SameStep);
            let mut singles: Vec<_> = (0..n).map(|_| d.build().unwrap()).collect();
            let seeds: Vec<_> = (0..n as u64).map(|i| Some(70 + i)).collect();
            batch.reset(&seeds).unwrap();
            for (env, seed) in singles.iter_mut().zip(&seeds) {
                env.reset(*seed).unwrap();
            }
            let mut rng = SplitMix64(5);
            let mut ends = 0;
            for _ in 0..300 {
                let actions: Vec<f32> = (0..3 * n).map(|_| rng.uniform()).collect();
                let slots = batch.step(&actions).unwrap();
                for (i, slot) in slots.iter().enumerate() {
                    let s = singles[i].step(&actions[3 * i..3 * i + 3]).unwrap();
                    assert!(!slot.reset);
                    assert_eq!(slot.reward.to_bits(), s.reward.to_bits());
                    assert_eq!(
                        (slot.terminated, slot.truncated),
                        (s.terminated, s.truncated)
                    );
                    if s.done() {
                        let (obs, info) = singles[i].reset(None).unwrap();
                        assert_eq!((&slot.obs, &slot.info), (&obs, &info));
                        assert_eq!(slot.final_step, Some((s.obs, s.info)));
                        ends += 1;
                    } else {
                        assert_eq!((&slot.obs, &slot.info), (&s.obs, &s.info));
                        assert_eq!(slot.final_step, None);
                    }
                }
            }
            assert!(ends > 0, "no episode ended in 300 steps");
        }
    }

    #[test]
    fn bad_batches_are_refused_before_any_env_moves() {
        let d = EnvDescriptor::paper("ur3", EnvId::E1);
        let mut batch = EnvBatch::new(&d, 3).unwrap();
        assert_eq!(batch.step(&[0.0; 9]), Err(BindError::NotReset));
        assert!(matches!(
            batch.reset(&[None]),
            Err(BindError::Lengths { what: "seeds", .. })
        ));
        batch.reset(&[Some(1), Some(2), Some(3)]).unwrap();
        let before: Vec<_> = batch.envs().iter().map(ReachEnv::state).collect();
        assert!(matches!(
            batch.step(&[0.0; 8]),
            Err(BindError::Lengths {
                what: "actions",
                expected: 9,
                got: 8
            })
        ));
        let mut nan = [0.5; 9];
        nan[7] = f32::NAN;
        let err = batch.step(&nan).unwrap_err();
        assert!(matches!(err, BindError::InBatch { index: 2, .. }), "{err}");
        let after: Vec<_> = batch.envs().iter().map(ReachEnv::state).collect();
        assert_eq!(before, after);
        assert_eq!(EnvBatch::new(&d, 0).unwrap_err(), BindError::Empty);
    }
}
