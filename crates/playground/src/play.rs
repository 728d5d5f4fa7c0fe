//! Playing plans over time: [`PolicyDriver`], the [`Driver`] of the playground's Policy mode.
//!
//! On every target change the driver plans ([`Planner::plan`]) and then plays the plan step
//! by step in real time: each step is the environment's joint motion (LSPB, 0.1 s at 1×),
//! sampled as the environment samples it ([`env::Arm::sample_of`]) at the animation clock's
//! time, so speed and pause come from the [`Clock`](crate::Clock).
//!
//! A new target while a step is playing does not cut it short: the robot finishes that step
//! (a *lead-in*) and the new plan starts from its end, moving, with its observed velocity
//! ([`Plan::state_before`]). From rest a plan starts with zero velocity.
//!
//! The **demo loop** is the paper's Tables 5–6 test, running live: episode `k` starts at the
//! home joints with the target that seed `seed + k` draws from the target box
//! ([`Planner::episode_start`]); the robot returns home (a joint-space move, not part of any
//! episode), plays the plan, rests a moment and goes on. Its running figures are
//! [`eval::policy_metrics`] of the episodes played, so after `n` episodes they equal
//! `runEpisodes(n, seed)` and `train eval --episodes n --seed seed` (with the obstacle where it
//! was trained).

use env::Move;
use eval::{EvalEpisode, PolicyMetrics};
use glam::DVec3;

use crate::PlaygroundError;
use crate::clock::Tick;
use crate::driver::{Driver, Retarget, Rig};
use crate::follow::FollowReport;
use crate::plan::{Plan, Planner, StartState};

/// How long the return to the home joints between demo episodes takes at 1× (ms).
pub const HOME_MS: f64 = 600.0;
/// How long the robot rests after a demo episode at 1× (ms).
pub const DWELL_MS: f64 = 400.0;

/// What the robot is doing.
#[derive(Clone, Debug, PartialEq)]
enum Phase {
    /// Nothing to play.
    Idle,
    /// Finishing the step of an earlier plan that was playing when the plan changed.
    Lead {
        /// That step's motion (`None`: it did not move).
        motion: Option<Move>,
        /// Animation time into it (ms).
        t_ms: f64,
        /// The state at its end: where the plan starts.
        end: StartState,
    },
    /// Playing step `index` of the plan.
    Step {
        /// The step.
        index: usize,
        /// Animation time into it (ms).
        t_ms: f64,
    },
    /// Demo: back to the home joints before the episode's plan.
    Home {
        /// The joints it left from.
        from: Vec<f64>,
        /// Animation time into the move (ms).
        t_ms: f64,
    },
    /// Demo: resting after an episode.
    Dwell {
        /// Animation time into the rest (ms).
        t_ms: f64,
    },
}

/// Where playback is in the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Playhead {
    /// Steps of the plan completed (0 ..= its length).
    pub done: usize,
    /// How far into the next step (0 ..= 1).
    pub fraction: f64,
}

/// The demo loop's seeds and the episodes it has played.
#[derive(Clone, Debug, PartialEq)]
struct Demo {
    seed: u64,
    running: bool,
    episodes: Vec<EvalEpisode>,
}

/// The Policy mode's driver (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct PolicyDriver {
    planner: Planner,
    plan: Option<Plan>,
    phase: Phase,
    demo: Option<Demo>,
    /// Playback waits (a handle is being dragged: the plan is a preview).
    held: bool,
    /// A target the driver chose itself (the demo loop), for the playground to show.
    chosen_target: Option<DVec3>,
    step_ms: f64,
}

impl PolicyDriver {
    /// A driver that plans with `planner`; nothing is planned until the first target.
    pub fn new(planner: Planner) -> Self {
        let step_ms = 1000.0 * planner.env().arm().timing().duration;
        Self {
            planner,
            plan: None,
            phase: Phase::Idle,
            demo: None,
            held: false,
            chosen_target: None,
            step_ms,
        }
    }

    /// The planner.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// The current plan (`None` before the first target, or after the joints were set by
    /// hand).
    pub fn plan(&self) -> Option<&Plan> {
        self.plan.as_ref()
    }

    /// Animation time of one step (ms at 1×).
    pub fn step_ms(&self) -> f64 {
        self.step_ms
    }

    /// Where playback is in the plan.
    pub fn playhead(&self) -> Playhead {
        let len = self.plan.as_ref().map_or(0, Plan::len);
        match &self.phase {
            Phase::Step { index, t_ms } => Playhead {
                done: *index,
                fraction: (t_ms / self.step_ms).clamp(0.0, 1.0),
            },
            Phase::Lead { .. } | Phase::Home { .. } => Playhead {
                done: 0,
                fraction: 0.0,
            },
            Phase::Idle | Phase::Dwell { .. } => Playhead {
                done: len,
                fraction: 0.0,
            },
        }
    }

    /// Holds playback (`true` while a handle is dragged: plans are previews) or lets it go on.
    pub fn set_held(&mut self, held: bool) {
        self.held = held;
    }

    /// Whether playback is held.
    pub fn is_held(&self) -> bool {
        self.held
    }

    /// The target the demo loop chose since the last call, for the playground to show.
    pub fn take_chosen_target(&mut self) -> Option<DVec3> {
        self.chosen_target.take()
    }

    /// Whether the demo loop runs.
    pub fn demo_running(&self) -> bool {
        self.demo.as_ref().is_some_and(|d| d.running)
    }

    /// The demo loop's episodes so far (kept after it stops, until it starts again).
    pub fn demo_episodes(&self) -> &[EvalEpisode] {
        self.demo.as_ref().map_or(&[], |d| &d.episodes)
    }

    /// The paper's figures over the demo's episodes (`None` before the first).
    pub fn demo_metrics(&self) -> Option<PolicyMetrics> {
        let episodes = self.demo_episodes();
        (!episodes.is_empty()).then(|| eval::policy_metrics(episodes))
    }

    /// Starts the demo loop with seeds `seed, seed + 1, …` (forgetting earlier demo episodes):
    /// the first episode is planned at once and the robot heads home.
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub fn start_demo(&mut self, rig: &Rig<'_>, seed: u64) -> Result<(), PlaygroundError> {
        let demo = Demo {
            seed,
            running: true,
            episodes: Vec::new(),
        };
        self.begin_episode(rig, &demo, rig.joints)?;
        self.demo = Some(demo);
        Ok(())
    }

    /// Plays the plan again from its start (the demo loop stops); nothing without a plan.
    pub fn replay(&mut self) {
        if self.plan.is_none() {
            return;
        }
        self.stop_demo();
        self.phase = Phase::Step {
            index: 0,
            t_ms: 0.0,
        };
    }

    /// Stops playing and keeps the plan (another path is about to play: the comparison's).
    pub fn stop_playing(&mut self) {
        self.stop_demo();
        self.phase = Phase::Idle;
    }

    /// Stops the demo loop after nothing more: the robot stops where it is (its figures stay).
    pub fn stop_demo(&mut self) {
        if let Some(demo) = &mut self.demo {
            demo.running = false;
            if matches!(self.phase, Phase::Home { .. } | Phase::Dwell { .. }) {
                self.phase = Phase::Idle;
            }
        }
    }

    /// Plans the demo's next episode from the home joints and heads there from `joints`.
    fn begin_episode(
        &mut self,
        rig: &Rig<'_>,
        demo: &Demo,
        joints: &[f64],
    ) -> Result<(), PlaygroundError> {
        let seed = demo.seed + demo.episodes.len() as u64;
        let (start, target) = self.planner.episode_start(seed)?;
        let plan = self.planner.plan(&start, target, obstacle_of(rig))?;
        self.phase = if joints == start.joints.as_slice() {
            Phase::Step {
                index: 0,
                t_ms: 0.0,
            }
        } else {
            Phase::Home {
                from: joints.to_vec(),
                t_ms: 0.0,
            }
        };
        self.plan = Some(plan);
        self.chosen_target = Some(target);
        Ok(())
    }

    /// The joints at `t_ms` into `motion` (its end when `None` or past the end).
    fn sample(&self, motion: Option<&Move>, t_ms: f64, end: &[f64]) -> Vec<f64> {
        let arm = self.planner.env().arm();
        let mut out = end.to_vec();
        if let Some(m) = motion {
            let timing = arm.timing();
            let i = ((t_ms / 1000.0) / timing.dt()).round().max(0.0) as usize;
            if !arm.sample_of(m, i.min(timing.samples() - 1), &mut out) {
                out.copy_from_slice(end);
            }
        }
        out
    }

    /// The joints `t_ms` into the return home from `from`.
    fn home_sample(&self, from: &[f64], t_ms: f64) -> Vec<f64> {
        let home = &self.planner.env().spec().home;
        let profile = self.planner.env().arm().profile();
        let (t, duration) = (t_ms.min(HOME_MS) / 1000.0, HOME_MS / 1000.0);
        from.iter()
            .zip(home)
            .map(|(&a, &b)| profile.position(a, b, t, duration))
            .collect()
    }

    /// The plan's episode ended: count it in the demo and rest, or stop.
    fn finish_episode(&mut self) {
        match (&mut self.demo, &self.plan) {
            (Some(demo), Some(plan)) if demo.running => {
                let seed = demo.seed + demo.episodes.len() as u64;
                demo.episodes.push(plan.episode(seed));
                self.phase = Phase::Dwell { t_ms: 0.0 };
            }
            _ => self.phase = Phase::Idle,
        }
    }

    /// Plays up to one step at once (the **step** control): the rest of the current step, the
    /// lead-in or the return home; after a demo episode, the next episode's plan. Returns the
    /// joints to show (`None`: nothing moved).
    ///
    /// # Errors
    /// As [`Planner::plan`] (the demo's next episode).
    pub fn step_once(&mut self, rig: &Rig<'_>) -> Result<Option<Vec<f64>>, PlaygroundError> {
        let joints = match std::mem::replace(&mut self.phase, Phase::Idle) {
            Phase::Idle => return Ok(None),
            Phase::Lead { end, .. } => {
                self.phase = Phase::Step {
                    index: 0,
                    t_ms: 0.0,
                };
                end.joints
            }
            Phase::Home { .. } => {
                self.phase = Phase::Step {
                    index: 0,
                    t_ms: 0.0,
                };
                self.planner.env().spec().home.clone()
            }
            Phase::Step { index, .. } => {
                let Some(plan) = &self.plan else {
                    return Ok(None);
                };
                let joints = plan.rollout.steps[index].joints.clone();
                if index + 1 < plan.len() {
                    self.phase = Phase::Step {
                        index: index + 1,
                        t_ms: 0.0,
                    };
                } else {
                    self.finish_episode();
                }
                joints
            }
            Phase::Dwell { .. } => {
                self.next_demo_episode(rig)?;
                return Ok(None);
            }
        };
        Ok(Some(joints))
    }

    /// Demo: the episode after the one just played.
    fn next_demo_episode(&mut self, rig: &Rig<'_>) -> Result<(), PlaygroundError> {
        match self.demo.clone() {
            Some(demo) if demo.running => self.begin_episode(rig, &demo, rig.joints),
            _ => {
                self.phase = Phase::Idle;
                Ok(())
            }
        }
    }
}

/// The obstacle the playground shows (E2, E3).
fn obstacle_of<'a>(rig: &Rig<'a>) -> Option<&'a robots::Obstacle> {
    rig.env.obstacle.as_ref()
}

impl Driver for PolicyDriver {
    fn retarget(&mut self, rig: &Rig<'_>, requested: DVec3) -> Result<Retarget, PlaygroundError> {
        if !requested.is_finite() {
            return Err(PlaygroundError::NonFiniteTarget(requested.to_array()));
        }
        let target = rig.env.search_box.clamp(requested);
        let plan = self.plan.as_ref();
        let (start, lead) = match &self.phase {
            Phase::Step { index, t_ms } if *t_ms > 0.0 => match plan {
                Some(plan) => (
                    plan.state_before(index + 1),
                    Some(plan.rollout.steps[*index].motion.clone()),
                ),
                None => (StartState::at_rest(rig.robot, rig.joints)?, None),
            },
            Phase::Step { index, .. } => match plan {
                Some(plan) => (plan.state_before(*index), None),
                None => (StartState::at_rest(rig.robot, rig.joints)?, None),
            },
            Phase::Lead { end, .. } => (end.clone(), None),
            Phase::Idle | Phase::Home { .. } | Phase::Dwell { .. } => {
                (StartState::at_rest(rig.robot, rig.joints)?, None)
            }
        };
        let next = self.planner.plan(&start, target, obstacle_of(rig))?;
        let report = FollowReport {
            requested,
            target,
            clamped: target != requested,
            converged: next.outcome() == eval::Outcome::Reached,
        };
        self.phase = match (lead, std::mem::replace(&mut self.phase, Phase::Idle)) {
            (Some(motion), Phase::Step { t_ms, .. }) => Phase::Lead {
                motion,
                t_ms,
                end: start,
            },
            (_, lead @ Phase::Lead { .. }) => lead,
            _ => Phase::Step {
                index: 0,
                t_ms: 0.0,
            },
        };
        self.plan = Some(next);
        Ok(Retarget {
            report,
            joints: None,
        })
    }

    fn advance(&mut self, rig: &Rig<'_>, tick: Tick) -> Result<Option<Vec<f64>>, PlaygroundError> {
        if self.held {
            return Ok(None);
        }
        let mut dt = tick.dt_ms;
        let mut joints = None;
        loop {
            match std::mem::replace(&mut self.phase, Phase::Idle) {
                Phase::Idle => break,
                Phase::Lead { motion, t_ms, end } => {
                    let t_ms = t_ms + std::mem::take(&mut dt);
                    if t_ms < self.step_ms {
                        joints = Some(self.sample(motion.as_ref(), t_ms, &end.joints));
                        self.phase = Phase::Lead { motion, t_ms, end };
                        break;
                    }
                    dt = t_ms - self.step_ms;
                    joints = Some(end.joints);
                    self.phase = Phase::Step {
                        index: 0,
                        t_ms: 0.0,
                    };
                }
                Phase::Step { index, t_ms } => {
                    let Some(plan) = &self.plan else { break };
                    let Some(step) = plan.rollout.steps.get(index) else {
                        break;
                    };
                    let t_ms = t_ms + std::mem::take(&mut dt);
                    if t_ms < self.step_ms {
                        joints = Some(self.sample(step.motion.as_ref(), t_ms, &step.joints));
                        self.phase = Phase::Step { index, t_ms };
                        break;
                    }
                    dt = t_ms - self.step_ms;
                    joints = Some(step.joints.clone());
                    if index + 1 < plan.len() {
                        self.phase = Phase::Step {
                            index: index + 1,
                            t_ms: 0.0,
                        };
                    } else {
                        self.finish_episode();
                    }
                }
                Phase::Home { from, t_ms } => {
                    let t_ms = t_ms + std::mem::take(&mut dt);
                    joints = Some(self.home_sample(&from, t_ms));
                    if t_ms < HOME_MS {
                        self.phase = Phase::Home { from, t_ms };
                        break;
                    }
                    dt = t_ms - HOME_MS;
                    self.phase = Phase::Step {
                        index: 0,
                        t_ms: 0.0,
                    };
                }
                Phase::Dwell { t_ms } => {
                    let t_ms = t_ms + std::mem::take(&mut dt);
                    if t_ms < DWELL_MS {
                        self.phase = Phase::Dwell { t_ms };
                        break;
                    }
                    dt = t_ms - DWELL_MS;
                    let from = joints.clone().unwrap_or_else(|| rig.joints.to_vec());
                    let next = Rig {
                        joints: &from,
                        ..*rig
                    };
                    self.next_demo_episode(&next)?;
                }
            }
        }
        Ok(joints)
    }

    fn is_animating(&self) -> bool {
        self.phase != Phase::Idle
    }

    fn interrupt(&mut self) {
        self.phase = Phase::Idle;
        self.plan = None;
        self.stop_demo();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::clock::Tick;
    use crate::plan::tests::{ur3_e1, ur3_e2};

    /// Advances `driver` in ticks of `ms`, `frames` times, applying the joints it gives; returns
    /// every joint vector shown.
    fn play(
        driver: &mut PolicyDriver,
        rig_joints: &mut Vec<f64>,
        spec: &robots::EnvSpec,
        ms: f64,
        frames: usize,
    ) -> Vec<Vec<f64>> {
        let robot = driver.planner().env().robot().clone();
        let mut shown = Vec::new();
        for _ in 0..frames {
            let rig = Rig {
                robot: &robot,
                env: spec,
                joints: rig_joints,
            };
            let tick = Tick {
                now_ms: 0.0,
                dt_ms: ms,
            };
            if let Some(q) = driver.advance(&rig, tick).unwrap() {
                *rig_joints = q.clone();
                shown.push(q);
            }
        }
        shown
    }

    fn setup() -> (PolicyDriver, robots::EnvSpec, Vec<f64>) {
        let planner = ur3_e1();
        let spec = planner.env().spec().clone();
        let home = spec.home.clone();
        (PolicyDriver::new(planner), spec, home)
    }

    #[test]
    fn a_plan_plays_each_steps_lspb_samples_in_real_time() {
        let (mut driver, spec, mut joints) = setup();
        let robot = driver.planner().env().robot().clone();
        let target = spec.target_box.max;
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        let retarget = driver.retarget(&rig, target).unwrap();
        assert!(retarget.joints.is_none(), "the robot moves over time");
        assert!(retarget.report.converged);
        assert!(driver.is_animating());
        let plan = driver.plan().unwrap().clone();
        // 1 ms ticks: every sample of every step, in order, as the environment samples them.
        let samples = driver.planner().env().arm().timing().samples();
        let shown = play(&mut driver, &mut joints, &spec, 1.0, 2_000);
        assert_eq!(shown.len(), plan.len() * (samples - 1));
        let arm = driver.planner().env().arm();
        let mut expected = vec![0.0; 6];
        for (k, step) in plan.rollout.steps.iter().enumerate() {
            let motion = step.motion.as_ref().unwrap();
            for i in 1..samples {
                assert!(arm.sample_of(motion, i, &mut expected));
                assert_eq!(
                    shown[k * (samples - 1) + i - 1],
                    expected,
                    "step {k} sample {i}"
                );
            }
        }
        assert_eq!(joints, plan.rollout.steps.last().unwrap().joints);
        assert!(!driver.is_animating());
        assert_eq!(driver.playhead().done, plan.len());
    }

    #[test]
    fn a_step_lasts_a_tenth_of_a_second_of_animation_time() {
        let (mut driver, spec, mut joints) = setup();
        let robot = driver.planner().env().robot().clone();
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        driver.retarget(&rig, spec.target_box.min).unwrap();
        assert_eq!(driver.step_ms(), 100.0);
        play(&mut driver, &mut joints, &spec, 50.0, 3);
        let head = driver.playhead();
        assert_eq!((head.done, head.fraction), (1, 0.5));
        driver.set_held(true);
        assert!(
            play(&mut driver, &mut joints, &spec, 50.0, 5).is_empty(),
            "held"
        );
        driver.set_held(false);
        play(&mut driver, &mut joints, &spec, 25.0, 1);
        assert_eq!(driver.playhead().fraction, 0.75);
    }

    #[test]
    fn a_new_target_mid_step_finishes_the_step_then_plays_the_new_plan() {
        let (mut driver, spec, mut joints) = setup();
        let robot = driver.planner().env().robot().clone();
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        driver.retarget(&rig, spec.target_box.max).unwrap();
        let first = driver.plan().unwrap().clone();
        play(&mut driver, &mut joints, &spec, 40.0, 1);
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        let other = spec.target_box.min;
        driver.retarget(&rig, other).unwrap();
        let second = driver.plan().unwrap().clone();
        assert_eq!(
            second.start,
            first.state_before(1),
            "from the end of step 1, moving"
        );
        assert_ne!(second.start.velocity, [0.0; 3]);
        // The rest of step 1, then the new plan.
        play(&mut driver, &mut joints, &spec, 60.0, 1);
        assert_eq!(joints, first.rollout.steps[0].joints);
        play(&mut driver, &mut joints, &spec, 20.0, 200);
        assert_eq!(joints, second.rollout.steps.last().unwrap().joints);
        // From rest, a plan starts with zero velocity.
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        driver.retarget(&rig, spec.target_box.centre()).unwrap();
        assert_eq!(driver.plan().unwrap().start.velocity, [0.0; 3]);
        assert_eq!(driver.plan().unwrap().start.joints, joints);
    }

    #[test]
    fn step_once_plays_one_step_at_a_time() {
        let (mut driver, spec, joints) = setup();
        let robot = driver.planner().env().robot().clone();
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        driver.retarget(&rig, spec.target_box.max).unwrap();
        let plan = driver.plan().unwrap().clone();
        for k in 0..plan.len() {
            let q = driver.step_once(&rig).unwrap().unwrap();
            assert_eq!(q, plan.rollout.steps[k].joints);
            assert_eq!(driver.playhead().done, k + 1);
        }
        assert!(!driver.is_animating());
        assert_eq!(driver.step_once(&rig).unwrap(), None);
    }

    #[test]
    fn the_demo_loop_is_the_papers_test_running_live() {
        let (mut driver, spec, mut joints) = setup();
        let robot = driver.planner().env().robot().clone();
        // Start away from home: the robot returns home first.
        joints[0] += 0.3;
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &joints,
        };
        driver.start_demo(&rig, 1000).unwrap();
        assert!(driver.demo_running());
        let first_target = driver.take_chosen_target().unwrap();
        assert_eq!(driver.plan().unwrap().start.joints, spec.home);
        let mut targets = vec![first_target];
        for _ in 0..4_000 {
            play(&mut driver, &mut joints, &spec, 16.0, 1);
            if let Some(t) = driver.take_chosen_target() {
                targets.push(t);
            }
            if driver.demo_episodes().len() == 5 {
                break;
            }
        }
        assert_eq!(driver.demo_episodes().len(), 5);
        let (expected, episodes) = driver.planner().evaluate(5, 1000).unwrap();
        assert_eq!(driver.demo_episodes(), &episodes[..]);
        assert_eq!(driver.demo_metrics().unwrap(), expected);
        let (_, t0) = driver.planner().episode_start(1000).unwrap();
        assert_eq!(targets[0], t0);
        driver.stop_demo();
        assert!(!driver.demo_running());
        assert_eq!(driver.demo_episodes().len(), 5, "the figures stay");
        play(&mut driver, &mut joints, &spec, 16.0, 200);
        assert!(
            !driver.is_animating(),
            "stopped after the episode in flight"
        );
    }

    #[test]
    fn a_moved_obstacle_is_planned_with_and_interrupt_drops_the_plan() {
        let planner = ur3_e2();
        let mut spec = planner.env().spec().clone();
        let robot = planner.env().robot().clone();
        let home = spec.home.clone();
        let mut driver = PolicyDriver::new(planner);
        let target = spec.target_box.centre();
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &home,
        };
        driver.retarget(&rig, target).unwrap();
        let plan = driver.plan().unwrap().clone();
        assert_eq!(plan.outcome(), eval::Outcome::Reached);
        let path = plan.path();
        let on_path = crate::plan::f64x3(path[path.len() / 2]);
        if let Some(o) = spec.obstacle.as_mut() {
            o.centre = on_path;
        }
        let rig = Rig {
            robot: &robot,
            env: &spec,
            joints: &home,
        };
        let report = driver.retarget(&rig, target).unwrap().report;
        assert!(!report.converged);
        assert_eq!(
            driver.plan().unwrap().outcome(),
            eval::Outcome::ObstacleCollision
        );
        driver.interrupt();
        assert!(driver.plan().is_none() && !driver.is_animating());
        assert!(matches!(
            driver.retarget(&rig, DVec3::new(f64::NAN, 0.0, 0.0)),
            Err(PlaygroundError::NonFiniteTarget(_))
        ));
    }
}
