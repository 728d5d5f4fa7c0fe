//! Compare: the scene's policy plan beside a classical planner's, on the same start, target,
//! obstacle and collision model.
//!
//! [`Comparison::run`] takes the plan the policy made for the scene shown and asks
//! RRT-Connect ([`planner::ReachScene`], the reach task's validity: joint limits, the search box
//! as a constraint on the tool, the self-collision pairs and the obstacle's test box) the same
//! question: from the plan's start joints to its target. Both sides are then measured the same
//! way, on joint states at most [`MEASURE_RESOLUTION`] apart: the policy's along every LSPB
//! sample of its steps (the motion the environment checks), the planner's along its straight
//! joint-space segments (the motions it certified):
//! - the joint-space path length and the tool's path length (m);
//! - the smallest clearance between the robot's colliders and the obstacle's box (m);
//! - the planning time (ms, on the clock the caller passes: `performance.now()` in the page):
//!   the policy's rollout planned again (the same plan: planning is deterministic) and
//!   RRT-Connect's search with its shortcutting.
//!
//! [`PathPlayback`] plays the planner's path on the animation clock: one LSPB profile over the
//! path's joint-space length at [`PLANNER_SPEED`] on average, so every state shown lies on a
//! certified segment.
//!
//! The comparison is of one scene: [`Comparison::key`] says which, and the playground shows it
//! only while the scene is still that one.

use eval::Outcome;
use kinematics::trajectory::Profile;
use planner::{ReachScene, RrtConfig, SceneError};
use robots::{EnvId, Obstacle, RobotPackage};

use crate::PlaygroundError;
use crate::plan::{Plan, Planner, f64x3};

/// The classical planner's name, as the page shows it.
pub const PLANNER_NAME: &str = "RRT-Connect";

/// Joint states are measured at most this far apart in joint space (rad; m for prismatic
/// joints), as `train compare` measures its paths.
pub const MEASURE_RESOLUTION: f64 = 0.01;

/// The planner's path plays at this mean joint-space speed at 1× (rad/s, along the path).
pub const PLANNER_SPEED: f64 = 1.5;

/// The shortest playback of a planner's path at 1× (ms).
pub const MIN_PLAYBACK_MS: f64 = 300.0;

/// One side of the comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The trained policy's plan.
    Policy,
    /// RRT-Connect's path.
    Planner,
}

impl Side {
    /// `"policy"` or `"planner"` (the names `playCompared` takes).
    pub fn as_str(&self) -> &'static str {
        match self {
            Side::Policy => "policy",
            Side::Planner => "planner",
        }
    }

    /// The side named `name`.
    ///
    /// # Errors
    /// [`PlaygroundError::UnknownSide`].
    pub fn parse(name: &str) -> Result<Self, PlaygroundError> {
        match name {
            "policy" => Ok(Side::Policy),
            "planner" => Ok(Side::Planner),
            _ => Err(PlaygroundError::UnknownSide {
                side: name.to_owned(),
            }),
        }
    }
}

/// What both sides are measured by.
#[derive(Clone, Debug, PartialEq)]
pub struct Figures {
    /// Joint-space path length (rad; metres of prismatic joints count as they are).
    pub joint_length: f64,
    /// The tool's path length (m).
    pub tool_length: f64,
    /// The smallest distance between the robot and the obstacle's box along the path (m; 0 in
    /// contact; `None` without an obstacle).
    pub min_clearance: Option<f64>,
    /// Planning time (ms on the caller's clock).
    pub plan_ms: f64,
}

/// The policy's side: its plan, measured.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicySide {
    /// The policy (`ur3/e3/td3`).
    pub id: String,
    /// How its episode ends.
    pub outcome: Outcome,
    /// Steps of the episode.
    pub steps: usize,
    /// Its figures.
    pub figures: Figures,
    /// The tool's positions along every sample of its motion (for drawing).
    pub tool_path: Vec<[f32; 3]>,
}

/// The planner's side when it found a path.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerSide {
    /// The path's waypoints in joint space, start first, goal last.
    pub waypoints: Vec<Vec<f64>>,
    /// Samples RRT-Connect drew until its trees met.
    pub samples: usize,
    /// Its figures.
    pub figures: Figures,
    /// The tool's positions along the path, at most [`MEASURE_RESOLUTION`] apart in joint
    /// space (for drawing).
    pub tool_path: Vec<[f32; 3]>,
    /// The tool at each waypoint.
    pub waypoint_tools: Vec<[f32; 3]>,
}

/// Why the planner gave no path, with how long it tried.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerFailure {
    /// What it said.
    pub error: SceneError,
    /// Time until it gave up (ms).
    pub plan_ms: f64,
}

/// The scene a comparison is of.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareKey {
    /// The policy.
    pub policy: String,
    /// The plan's start joints.
    pub start: Vec<f64>,
    /// The plan's target (float32, as the environment holds it).
    pub target: [f32; 3],
    /// The obstacle shown.
    pub obstacle: Option<Obstacle>,
}

/// The policy's plan and RRT-Connect's path on one scene (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// The scene it is of.
    pub key: CompareKey,
    /// The planner's seed.
    pub seed: u64,
    /// The policy's side.
    pub policy: PolicySide,
    /// The planner's side, or why it found no path.
    pub planner: Result<PlannerSide, PlannerFailure>,
    /// The playback profile (the policy's environment's).
    profile: Profile,
}

impl Comparison {
    /// Compares `plan` (made by `policy` for the scene of `package`'s environment `env` with
    /// `obstacle`) with RRT-Connect's path on the same scene, seeded with `seed`; `now` is the
    /// clock that times both (ms).
    ///
    /// # Errors
    /// [`PlaygroundError::Plan`] when the policy cannot plan again (a bug);
    /// [`PlaygroundError::CompareSetup`] when the planner's scene cannot be built (a robot
    /// without usable colliders).
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        policy: &Planner,
        plan: &Plan,
        package: &RobotPackage,
        env: EnvId,
        obstacle: Option<Obstacle>,
        seed: u64,
        config: &RrtConfig,
        now: &dyn Fn() -> f64,
    ) -> Result<Self, PlaygroundError> {
        let target = f64x3(plan.target);
        let t0 = now();
        let replanned = policy.plan(&plan.start, target, obstacle.as_ref())?;
        let policy_ms = now() - t0;

        let mut scene = ReachScene::new(package, env)
            .map_err(PlaygroundError::CompareSetup)?
            .with_obstacle(obstacle);
        let states = policy_states(policy, &replanned);
        let (tool_path, tool_length, min_clearance) = measure(&mut scene, &states);
        let policy_side = PolicySide {
            id: policy.id().to_owned(),
            outcome: replanned.outcome(),
            steps: replanned.len(),
            figures: Figures {
                joint_length: planner::path_length(&states),
                tool_length,
                min_clearance,
                plan_ms: policy_ms,
            },
            tool_path,
        };

        let t0 = now();
        let found = scene.plan(&plan.start.joints, target, config, seed);
        let planner_ms = now() - t0;
        let planner_side = match found {
            Ok(path) => {
                let states = densify(&path.path, MEASURE_RESOLUTION);
                let (tool_path, tool_length, min_clearance) = measure(&mut scene, &states);
                Ok(PlannerSide {
                    waypoint_tools: path
                        .path
                        .iter()
                        .filter_map(|q| scene.tool(q).ok())
                        .map(crate::plan::f32x3)
                        .collect(),
                    samples: path.samples,
                    figures: Figures {
                        joint_length: planner::path_length(&path.path),
                        tool_length,
                        min_clearance,
                        plan_ms: planner_ms,
                    },
                    tool_path,
                    waypoints: path.path,
                })
            }
            Err(error) => Err(PlannerFailure {
                error,
                plan_ms: planner_ms,
            }),
        };
        Ok(Self {
            key: CompareKey {
                policy: policy.id().to_owned(),
                start: plan.start.joints.clone(),
                target: plan.target,
                obstacle,
            },
            seed,
            policy: policy_side,
            planner: planner_side,
            profile: policy.env().arm().profile(),
        })
    }

    /// The planner's path, when it found one.
    pub fn planner_path(&self) -> Option<&PlannerSide> {
        self.planner.as_ref().ok()
    }

    /// A playback of the planner's path from its start (`None` when it found none).
    pub fn planner_playback(&self) -> Option<PathPlayback> {
        self.planner_path()
            .map(|p| PathPlayback::new(p.waypoints.clone(), self.profile))
    }

    /// Both sides in a sentence each, for people.
    pub fn summary(&self) -> [String; 2] {
        let p = &self.policy;
        let policy = format!(
            "Policy {}: {} · {}",
            p.id,
            crate::plan::describe(p.outcome, p.steps),
            figures_text(&p.figures)
        );
        let planner = match &self.planner {
            Ok(side) => format!(
                "{PLANNER_NAME}: {} waypoints after {} samples · {}",
                side.waypoints.len(),
                side.samples,
                figures_text(&side.figures)
            ),
            Err(failure) => format!(
                "{PLANNER_NAME}: {} (after {:.0} ms)",
                failure.error, failure.plan_ms
            ),
        };
        [policy, planner]
    }
}

/// `text` with `&`, `<`, `>` and `"` escaped for HTML.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The comparison as the page's table: a row per side (outcome, joint and tool path length,
/// clearance, planning time), each named in its path's colour.
pub fn table_html(c: &Comparison) -> String {
    let cells = |f: &Figures| {
        let clearance = f
            .min_clearance
            .map_or("–".to_owned(), |m| format!("{:.1}", 1000.0 * m));
        format!(
            "<td>{:.2}</td><td>{:.1}</td><td>{clearance}</td><td>{:.1}</td>",
            f.joint_length,
            100.0 * f.tool_length,
            f.plan_ms
        )
    };
    let p = &c.policy;
    let mut html = String::from(
        "<table class=\"compare\"><thead><tr><th></th><th>outcome</th><th>joints, rad</th>\
         <th>tool, cm</th><th>clearance, mm</th><th>planning, ms</th></tr></thead><tbody>",
    );
    html.push_str(&format!(
        "<tr><th class=\"cyan\">policy {}</th><td>{}</td>{}</tr>",
        escape(&p.id),
        escape(&crate::plan::describe(p.outcome, p.steps)),
        cells(&p.figures)
    ));
    match &c.planner {
        Ok(side) => html.push_str(&format!(
            "<tr><th class=\"violet\">{PLANNER_NAME}</th><td>{} waypoints, {} samples</td>{}</tr>",
            side.waypoints.len(),
            side.samples,
            cells(&side.figures)
        )),
        Err(failure) => html.push_str(&format!(
            "<tr><th class=\"violet\">{PLANNER_NAME}</th><td colspan=\"4\">{}</td><td>{:.1}</td></tr>",
            escape(&failure.error.to_string()),
            failure.plan_ms
        )),
    }
    html.push_str("</tbody></table>");
    html
}

/// Path lengths, clearance and planning time, for people.
fn figures_text(f: &Figures) -> String {
    let clearance = f.min_clearance.map_or(String::new(), |c| {
        format!(" · clearance {:.1} mm", 1000.0 * c)
    });
    format!(
        "joints {:.2} rad · tool {:.1} cm{clearance} · planned in {:.1} ms",
        f.joint_length,
        100.0 * f.tool_length,
        f.plan_ms
    )
}

/// The joint states of a policy's plan: its start and every trajectory sample of each step's
/// motion (a step that did not move adds its end state).
fn policy_states(policy: &Planner, plan: &Plan) -> Vec<Vec<f64>> {
    let arm = policy.env().arm();
    let samples = arm.timing().samples();
    let mut states = vec![plan.start.joints.clone()];
    for step in &plan.rollout.steps {
        match &step.motion {
            Some(m) => {
                for i in 1..samples {
                    let mut q = step.joints.clone();
                    if arm.sample_of(m, i, &mut q) {
                        states.push(q);
                    }
                }
            }
            None => states.push(step.joints.clone()),
        }
    }
    states
}

/// `path` with states inserted so that consecutive ones are at most `resolution` apart.
pub fn densify(path: &[Vec<f64>], resolution: f64) -> Vec<Vec<f64>> {
    let Some(first) = path.first() else {
        return Vec::new();
    };
    let mut out = vec![first.clone()];
    for w in path.windows(2) {
        let d = planner::path_length(w);
        let n = ((d / resolution).ceil() as usize).max(1);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            out.push(
                w[0].iter()
                    .zip(&w[1])
                    .map(|(a, b)| a + (b - a) * t)
                    .collect(),
            );
        }
    }
    out
}

/// The tool's positions, its path length and the smallest clearance over `states`.
fn measure(scene: &mut ReachScene, states: &[Vec<f64>]) -> (Vec<[f32; 3]>, f64, Option<f64>) {
    let tools: Vec<_> = states.iter().filter_map(|q| scene.tool(q).ok()).collect();
    let length = tools.windows(2).map(|w| w[0].distance(w[1])).sum();
    let clearance = states
        .iter()
        .filter_map(|q| scene.clearance(q))
        .reduce(f64::min);
    (
        tools.into_iter().map(crate::plan::f32x3).collect(),
        length,
        clearance,
    )
}

/// The planner's path played over time (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct PathPlayback {
    waypoints: Vec<Vec<f64>>,
    /// Joint-space length at each waypoint, from the start.
    along: Vec<f64>,
    duration_ms: f64,
    profile: Profile,
    t_ms: f64,
}

impl PathPlayback {
    /// A playback of `waypoints` from the first, with `profile` over the whole length.
    pub fn new(waypoints: Vec<Vec<f64>>, profile: Profile) -> Self {
        let mut along = vec![0.0];
        for w in waypoints.windows(2) {
            let last = along.last().copied().unwrap_or(0.0);
            along.push(last + planner::path_length(w));
        }
        let length = along.last().copied().unwrap_or(0.0);
        Self {
            duration_ms: (1000.0 * length / PLANNER_SPEED).max(MIN_PLAYBACK_MS),
            waypoints,
            along,
            profile,
            t_ms: 0.0,
        }
    }

    /// How long it plays at 1× (ms).
    pub fn duration_ms(&self) -> f64 {
        self.duration_ms
    }

    /// How far it has played (0 ..= 1 of its time).
    pub fn fraction(&self) -> f64 {
        (self.t_ms / self.duration_ms).clamp(0.0, 1.0)
    }

    /// Whether it has played to the end.
    pub fn is_done(&self) -> bool {
        self.t_ms >= self.duration_ms
    }

    /// The joints where it is now.
    pub fn joints(&self) -> Vec<f64> {
        if self.is_done() {
            // Exactly the goal (the profile's end is within round-off of it).
            return self.waypoints.last().cloned().unwrap_or_default();
        }
        let length = self.along.last().copied().unwrap_or(0.0);
        let s = self
            .profile
            .position(0.0, length, self.t_ms / 1000.0, self.duration_ms / 1000.0);
        // The segment holding arc length `s` (`along[0]` is 0 and `s` is not negative).
        let k = self.along.partition_point(|&a| a <= s).max(1);
        if k >= self.along.len() {
            return self.waypoints.last().cloned().unwrap_or_default();
        }
        let (a, b) = (self.along[k - 1], self.along[k]);
        let t = if b > a { (s - a) / (b - a) } else { 1.0 };
        self.waypoints[k - 1]
            .iter()
            .zip(&self.waypoints[k])
            .map(|(x, y)| x + (y - x) * t)
            .collect()
    }

    /// Plays `dt_ms` more of animation time; returns the joints to show.
    pub fn advance(&mut self, dt_ms: f64) -> Vec<f64> {
        self.t_ms = (self.t_ms + dt_ms.max(0.0)).min(self.duration_ms);
        self.joints()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use std::cell::Cell;

    use super::*;
    use crate::plan::StartState;
    use crate::plan::tests::ur3_e2;

    /// A clock that moves 1 ms per reading.
    pub(crate) fn ticking() -> impl Fn() -> f64 {
        let t = Cell::new(0.0);
        move || {
            t.set(t.get() + 1.0);
            t.get()
        }
    }

    /// The UR3's E2 policy from home to the far corner of its target box, compared.
    fn e2_comparison(seed: u64) -> (Comparison, Plan) {
        let policy = ur3_e2();
        let target = policy.env().spec().target_box.max;
        e2_comparison_to(target, seed)
    }

    /// The UR3's E2 policy from home to `target`, with E2's obstacle, compared.
    fn e2_comparison_to(target: glam::DVec3, seed: u64) -> (Comparison, Plan) {
        let policy = ur3_e2();
        let env = policy.env();
        let start = StartState::at_rest(env.robot(), &env.spec().home).unwrap();
        let obstacle = env.obstacle().copied();
        let plan = policy.plan(&start, target, obstacle.as_ref()).unwrap();
        let package = robots::builtin("ur3").unwrap();
        let c = Comparison::run(
            &policy,
            &plan,
            &package,
            EnvId::E2,
            obstacle,
            seed,
            &RrtConfig::default(),
            &ticking(),
        )
        .unwrap();
        (c, plan)
    }

    #[test]
    fn both_sides_answer_the_same_question_and_are_measured_alike() {
        let (c, plan) = e2_comparison(3);
        assert_eq!(c.policy.outcome, plan.outcome());
        assert_eq!(c.policy.steps, plan.len());
        assert_eq!(c.key.start, plan.start.joints);
        assert_eq!(
            c.policy.figures.plan_ms, 1.0,
            "one tick between two readings"
        );
        let p = c
            .planner_path()
            .expect("RRT-Connect finds the UR3's E2 path");
        assert_eq!(p.waypoints.first(), Some(&plan.start.joints));
        assert_eq!(p.figures.plan_ms, 1.0);
        // The planner's goal puts the tool at the target.
        let goal_tool = *p.waypoint_tools.last().unwrap();
        let error = f64x3(goal_tool).distance(f64x3(plan.target));
        assert!(error < 1e-3, "goal {error} m from the target");
        // Every state of its path, at a finer resolution than it was measured, is valid.
        let package = robots::builtin("ur3").unwrap();
        let mut scene = ReachScene::new(&package, EnvId::E2)
            .unwrap()
            .with_obstacle(c.key.obstacle);
        for q in densify(&p.waypoints, 0.002) {
            assert!(scene.is_valid(&q), "{q:?}");
        }
        // Figures: positive lengths, a clearance above zero for the planner, the tool path at
        // least as long as the straight line.
        let straight = f64x3(plan.start.achieved).distance(f64x3(plan.target));
        assert!(c.policy.figures.joint_length > 0.0);
        assert!(p.figures.joint_length > 0.0 && p.figures.tool_length >= straight - 1e-3);
        if plan.outcome() == Outcome::Reached {
            assert!(c.policy.figures.tool_length >= straight - 0.01);
        }
        assert!(p.figures.min_clearance.unwrap() > 0.0);
        assert_eq!(
            p.tool_path.len(),
            densify(&p.waypoints, MEASURE_RESOLUTION).len()
        );
        // The policy's tool path runs through every step's tool position.
        let samples = ur3_e2().env().arm().timing().samples() - 1;
        let mut at = 0;
        for step in &plan.rollout.steps {
            at += if step.motion.is_some() { samples } else { 1 };
            let drawn = c.policy.tool_path[at];
            assert!(f64x3(drawn).distance(f64x3(step.achieved)) < 1e-5);
        }
        assert_eq!(at + 1, c.policy.tool_path.len());
        let html = table_html(&c);
        assert!(
            html.starts_with("<table") && html.ends_with("</table>"),
            "{html}"
        );
        assert_eq!(html.matches("<tr>").count(), 3, "a head and a row per side");
        assert!(html.contains("policy ur3/e2/ddpg") && html.contains("RRT-Connect"));
        let [a, b] = c.summary();
        assert!(
            a.starts_with("Policy ur3/e2/ddpg: ") && a.contains("planned in"),
            "{a}"
        );
        assert!(
            b.starts_with("RRT-Connect: ") && b.contains("clearance"),
            "{b}"
        );
    }

    #[test]
    fn same_seed_same_path() {
        let (a, _) = e2_comparison(3);
        let (b, _) = e2_comparison(3);
        assert_eq!(a.planner_path(), b.planner_path());
        assert_eq!((a.seed, b.seed), (3, 3));
    }

    #[test]
    fn a_target_inside_the_obstacle_is_a_typed_failure() {
        let centre = ur3_e2().env().obstacle().unwrap().centre;
        let (c, _) = e2_comparison_to(centre, 0);
        let failure = c.planner.as_ref().unwrap_err();
        assert!(
            matches!(
                failure.error,
                SceneError::Plan(planner::PlanError::InvalidGoal) | SceneError::Unreachable { .. }
            ),
            "{failure:?}"
        );
        assert!(c.planner_playback().is_none());
        let html = table_html(&c);
        assert!(html.contains("colspan=\"4\""), "{html}");
        assert_eq!(escape("<a & \"b\">"), "&lt;a &amp; &quot;b&quot;&gt;");
        assert!(c.summary()[1].starts_with("RRT-Connect: "));
    }

    #[test]
    fn playback_runs_the_path_from_start_to_goal_on_its_segments() {
        let (c, _) = e2_comparison(3);
        let p = c.planner_path().unwrap();
        let mut play = c.planner_playback().unwrap();
        assert_eq!(play.joints(), p.waypoints[0]);
        let expected = (1000.0 * p.figures.joint_length / PLANNER_SPEED).max(MIN_PLAYBACK_MS);
        assert!((play.duration_ms() - expected).abs() < 1e-9);
        let package = robots::builtin("ur3").unwrap();
        let mut scene = ReachScene::new(&package, EnvId::E2)
            .unwrap()
            .with_obstacle(c.key.obstacle);
        let mut frames = 0;
        while !play.is_done() {
            let q = play.advance(16.0);
            assert!(scene.is_valid(&q), "frame {frames}: {q:?}");
            frames += 1;
            assert!(frames < 100_000);
        }
        assert_eq!(play.joints(), *p.waypoints.last().unwrap());
        assert_eq!(play.fraction(), 1.0);
        assert_eq!(Side::parse("planner").unwrap(), Side::Planner);
        assert_eq!(Side::parse(Side::Policy.as_str()).unwrap(), Side::Policy);
        assert!(matches!(
            Side::parse("rrt"),
            Err(PlaygroundError::UnknownSide { .. })
        ));
    }
}
