//! The soak: random and adversarial actions on an environment, targets and obstacles set through
//! the public setters, and the env's invariants checked after every call. `cargo xtask soak`
//! runs it long (release); `tests/tests/soak.rs` runs a short version natively and in wasm.

use collision::Placement;
use env::{Cause, EnvError, ReachConfig, ReachEnv};
use gym::GoalEnv;
use kinematics::glam::DVec3;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use robots::EnvId;

/// What a soak did and found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SoakReport {
    /// Steps taken (accepted or refused by the env's rules, not by input checks).
    pub steps: u64,
    /// Actions refused as invalid (NaN, infinities, wrong length), as they must be.
    pub refused_actions: u64,
    /// Episodes started.
    pub resets: u64,
    /// Setter calls (targets and obstacles, valid and not).
    pub setter_calls: u64,
    /// Broken invariants (the first [`MAX_MESSAGES`] are kept in `messages`).
    pub violations: u64,
    /// What broke, first ones.
    pub messages: Vec<String>,
}

/// Messages kept per soak.
pub const MAX_MESSAGES: usize = 20;

impl SoakReport {
    fn violation(&mut self, what: String) {
        self.violations += 1;
        if self.messages.len() < MAX_MESSAGES {
            self.messages.push(what);
        }
    }

    /// Adds another report's counts.
    pub fn absorb(&mut self, other: SoakReport) {
        self.steps += other.steps;
        self.refused_actions += other.refused_actions;
        self.resets += other.resets;
        self.setter_calls += other.setter_calls;
        self.violations += other.violations;
        for m in other.messages {
            if self.messages.len() < MAX_MESSAGES {
                self.messages.push(m);
            }
        }
    }
}

/// The configurations soaked: the paper's and the one with every safety option on.
pub fn configs(env: EnvId) -> [ReachConfig; 2] {
    [ReachConfig::paper(env), ReachConfig::safe(env)]
}

/// An action: mostly random in and beyond `[-1, 1]`, sometimes adversarial.
fn action(rng: &mut Xoshiro256PlusPlus, t: u64) -> Vec<f32> {
    let pick = |rng: &mut Xoshiro256PlusPlus| -> f32 {
        match rng.random_range(0..12u32) {
            0 => f32::NAN,
            1 => f32::INFINITY,
            2 => f32::NEG_INFINITY,
            3 => f32::MAX,
            4 => f32::MIN_POSITIVE / 4.0, // denormal
            5 => -f32::MIN_POSITIVE / 4.0,
            6 => 1e30,
            _ => rng.random_range(-1.5..1.5f32),
        }
    };
    match rng.random_range(0..20u32) {
        // Alternating extremes.
        0 => {
            let s = if t.is_multiple_of(2) { 1.0 } else { -1.0 };
            vec![s, -s, s]
        }
        // Wrong lengths.
        1 => vec![0.1; rng.random_range(0..6usize)],
        2..=5 => (0..3).map(|_| pick(rng)).collect(),
        _ => (0..3).map(|_| rng.random_range(-1.0..1.0f32)).collect(),
    }
}

/// A point in and around `[lo, hi]` (a tenth of the size beyond each side), or a bad one.
fn point(rng: &mut Xoshiro256PlusPlus, lo: DVec3, hi: DVec3) -> [f64; 3] {
    if rng.random_range(0..10u32) == 0 {
        return [f64::NAN, 0.0, f64::INFINITY];
    }
    let size = hi - lo;
    core::array::from_fn(|i| lo[i] - 0.1 * size[i] + 1.2 * size[i] * rng.random::<f64>())
}

/// Checks the invariants of `env` now; `what` says after which call.
fn check_state(env: &ReachEnv, report: &mut SoakReport, what: &str) {
    let q = env.joints().to_vec();
    if !env.robot().within_limits(&q) || q.iter().any(|v| !v.is_finite()) {
        report.violation(format!("{what}: joints {q:?} outside the limits"));
    }
    let obs = env.observation();
    let spaces = env.spaces();
    let lengths_ok = obs.observation.len() == spaces.observation.dim()
        && obs.achieved_goal.len() == spaces.goal.dim()
        && obs.desired_goal.len() == spaces.goal.dim();
    if !lengths_ok {
        report.violation(format!("{what}: observation of the wrong shape"));
    }
    let values = obs
        .observation
        .iter()
        .chain(&obs.achieved_goal)
        .chain(&obs.desired_goal);
    if values.clone().any(|v| !v.is_finite()) {
        report.violation(format!("{what}: non-finite observation {obs:?}"));
    }
    // The observed tool position is the robot's (float32 of the forward kinematics).
    match env.robot().ee_pose(&q) {
        Ok(pose) => {
            let p = pose.translation;
            let a = env.achieved();
            let off = (0..3).any(|i| (f64::from(a[i]) - p[i]).abs() > 1e-6);
            if off {
                report.violation(format!("{what}: achieved {a:?} is not the tool at {p:?}"));
            }
        }
        Err(e) => report.violation(format!("{what}: forward kinematics refused: {e}")),
    }
    if let Some(o) = env.obstacle()
        && !o.is_valid()
    {
        report.violation(format!("{what}: invalid obstacle {o:?}"));
    }
}

/// `|a − b|` in float32, summed in the env's (numpy's) order.
fn distance_f32(a: &[f32], b: &[f32]) -> f32 {
    let d: [f32; 3] = core::array::from_fn(|i| a[i] - b[i]);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Whether the robot at its current joints overlaps the episode's obstacle box, and whether two
/// listed colliders overlap (what the collision model says, independently of the env's verdict).
fn collisions_now(env: &ReachEnv, placement: &mut Placement) -> Option<(bool, bool)> {
    let robot = env.robot();
    let mut frames = vec![kinematics::glam::DAffine3::IDENTITY; robot.dof()];
    robot.frames_into(env.joints(), &mut frames).ok()?;
    let model = env.collision_model();
    model.place_frames(&robot.base(), &frames, placement).ok()?;
    let self_hit = model.self_collision(placement).ok()?;
    let obstacle_hit = match env.obstacle() {
        Some(o) => model.obstacle_collision(placement, &o.aabb()).ok()?,
        None => false,
    };
    Some((self_hit, obstacle_hit))
}

/// Soaks `robot` × `env_id` under `config` for `steps` steps from `seed`.
///
/// # Errors
/// The environment cannot be built.
pub fn soak(
    robot: &str,
    config: ReachConfig,
    steps: u64,
    seed: u64,
) -> Result<SoakReport, EnvError> {
    let mut env = ReachEnv::builtin(robot, config)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut report = SoakReport::default();
    let mut placement = Placement::default();
    let sb = env.spec().search_box;
    let threshold = env.task().threshold();
    env.reset(Some(seed))?;
    report.resets += 1;
    check_state(&env, &mut report, "reset");
    let mut t = 0u64;
    while report.steps < steps {
        t += 1;
        // Now and then, the public setters, valid and not; a refusal changes nothing.
        if rng.random_range(0..25u32) == 0 {
            report.setter_calls += 1;
            let before = env.state();
            let result = if rng.random::<bool>() {
                let p = point(&mut rng, sb.min, sb.max);
                env.set_target(p.map(|v| v as f32))
            } else {
                let p = point(&mut rng, sb.min, sb.max);
                let r = match rng.random_range(0..6u32) {
                    0 => Some(-0.01),
                    1 => Some(f64::NAN),
                    2 => None,
                    _ => Some(rng.random_range(0.002..0.05f64)),
                };
                env.set_obstacle(p, r)
            };
            if result.is_err() && env.state() != before {
                report.violation(format!("a refused setter changed the state: {result:?}"));
            }
            check_state(&env, &mut report, "setter");
            continue;
        }
        let a = action(&mut rng, t);
        let before = env.state();
        match env.step(&a) {
            Err(EnvError::InvalidAction { .. }) => {
                report.refused_actions += 1;
                let valid = a.len() == 3 && a.iter().all(|v| v.is_finite());
                if valid {
                    report.violation(format!("a valid action {a:?} was refused"));
                }
                if env.state() != before {
                    report.violation(format!("the refused action {a:?} changed the state"));
                }
            }
            Err(e) => report.violation(format!("step {a:?} failed: {e}")),
            Ok(step) => {
                report.steps += 1;
                if a.len() != 3 || a.iter().any(|v| !v.is_finite()) {
                    report.violation(format!("an invalid action {a:?} was taken"));
                }
                check_state(&env, &mut report, "step");
                let obs = &step.obs;
                // The reward is the pure function's given the step's info, and the goal's part
                // (from the observation alone) less the failure penalty of a failed step (E3;
                // none in E1 and E2, where the two agree bit for bit).
                let r = env.compute_reward(&obs.achieved_goal, &obs.desired_goal, Some(&step.info));
                let penalty = match step.info.cause {
                    Some(c) if c != Cause::TimeLimit => env.spec().failure_penalty as f32,
                    _ => 0.0,
                };
                let ro = env
                    .compute_reward_observed(
                        &obs.observation,
                        &obs.achieved_goal,
                        &obs.desired_goal,
                    )
                    .map(|r| r - penalty);
                if r.as_ref().map(|r| r.to_bits()) != Ok(step.reward.to_bits())
                    || ro.as_ref().map(|r| r.to_bits()) != Ok(step.reward.to_bits())
                {
                    report.violation(format!(
                        "reward {} but compute_reward gives {r:?} / {ro:?}",
                        step.reward
                    ));
                }
                // Success is the distance under the threshold.
                let d = distance_f32(&obs.achieved_goal, &obs.desired_goal);
                if step.terminated != (d < threshold) || step.info.position_error != d {
                    report.violation(format!(
                        "terminated {} with distance {d} (threshold {threshold})",
                        step.terminated
                    ));
                }
                // Outcomes against an independent collision query at the joints the env holds.
                if let (Some(v), Some((self_hit, obstacle_hit))) =
                    (step.info.ik, collisions_now(&env, &mut placement))
                {
                    let moved = env.last_move().is_some();
                    if v.accepted && (self_hit || obstacle_hit) {
                        report.violation(format!(
                            "an accepted step ends in collision (self {self_hit}, obstacle {obstacle_hit})"
                        ));
                    }
                    if moved && v.self_collision != self_hit {
                        report.violation(format!(
                            "self-collision verdict {} but the model says {self_hit}",
                            v.self_collision
                        ));
                    }
                    if moved && v.obstacle_collision && !obstacle_hit {
                        report.violation("obstacle verdict without an overlap".into());
                    }
                    let refused = v.cause();
                    if !v.accepted && step.info.cause.is_none() {
                        report.violation(format!("a refused step ({refused:?}) did not end"));
                    }
                }
                if !step.info.inside_search_box && step.info.cause != Some(Cause::OutOfSearchBox) {
                    report.violation("a command outside the box did not end the episode".into());
                }
                if step.terminated || step.truncated {
                    let seed = if rng.random::<bool>() {
                        Some(rng.random::<u64>())
                    } else {
                        None
                    };
                    env.reset(seed)?;
                    report.resets += 1;
                    let home_ok = env.joints() == env.spec().home.as_slice()
                        && env.elapsed_steps() == 0
                        && !env.is_done();
                    if !home_ok {
                        report.violation("reset did not restore the home state".into());
                    }
                    check_state(&env, &mut report, "reset");
                }
            }
        }
    }
    Ok(report)
}

/// Soaks every built-in robot × E1, E2, E3 × the paper's and the safe configuration, `steps`
/// steps each.
///
/// # Errors
/// An environment cannot be built.
pub fn soak_all(steps: u64, seed: u64) -> Result<Vec<(String, SoakReport)>, EnvError> {
    let mut out = Vec::new();
    for robot in robots::BUILTIN {
        for env_id in [EnvId::E1, EnvId::E2, EnvId::E3] {
            for (k, config) in configs(env_id).into_iter().enumerate() {
                let name = format!("{robot} {env_id} {}", if k == 0 { "paper" } else { "safe" });
                out.push((name, soak(robot, config, steps, seed)?));
            }
        }
    }
    Ok(out)
}
