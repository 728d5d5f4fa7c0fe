//! The snapshots `window.reachlab` returns (`state()`, `plan()`, metrics, the success map) and
//! their TypeScript types, appended to `playground.d.ts`.

use eval::PolicyMetrics;
use glam::DVec3;
use js_sys::{Array, Object, Reflect};
use wasm_bindgen::prelude::{JsValue, wasm_bindgen};

use super::WebApp;
use super::messages::stopped;
use crate::Plan;
use crate::catalog::PolicyEntry;
use crate::compare::{Comparison, Figures, Side};
use crate::map::SuccessMap;

#[wasm_bindgen(typescript_custom_section)]
const TYPES: &str = r#"
/** `[x, y, z]` in metres, world frame, z up. */
export type Vec3 = [number, number, number];
/** How an episode ends (`eval::Outcome`). */
export type Outcome = "reached" | "obstacle_collision" | "self_collision" | "left_search_box"
  | "ik_failed" | "near_singular" | "out_of_steps";
/** The plan the robot plays (Policy mode). */
export interface PlanInfo {
  /** Tool positions from the start through every step. */
  path: Vec3[]; steps: number; outcome: Outcome; reward: number;
  /** "reached in 5 steps", "obstacle collision at step 3", … */
  summary: string; positionError: number; target: Vec3; obstacle: Vec3 | null;
  obstacleRadius: number | null;
  /** Distance to the target (m) and reward after each step. */
  distances: number[]; rewards: number[];
  /** The smallest distance between the robot and the obstacle's test box over each step's
   * move (m; 0 in contact; null without an obstacle), and over the whole plan. */
  clearances: (number | null)[]; minClearance: number | null;
  /** The network input (achieved ‖ desired ‖ observation) and action of each step. */
  observations: number[][]; actions: number[][];
}
/** One side of a comparison, measured alike: joint-space and tool path length (rad, m), the
 * smallest clearance to the obstacle's box (m; null without an obstacle), planning time (ms),
 * and the tool's path (every trajectory sample; the planner's at most 0.01 rad apart). */
export interface CompareFigures {
  jointLength: number; toolLength: number; minClearance: number | null; planMs: number;
  path: Vec3[];
}
/** The policy's plan beside RRT-Connect's path on the scene shown (`compare()`). */
export interface ComparisonInfo {
  /** The planner's seed (the page's seed). */
  seed: number;
  policy: CompareFigures & { id: string; outcome: Outcome; steps: number };
  /** `found: false` with `error` when it gave no path ("no path within 5000 samples", a goal
   * inside the obstacle, …); then only `planMs` of the figures is set. */
  planner: Partial<CompareFigures> & { name: string; found: boolean; error: string | null;
    waypoints: number[][]; samples: number | null; planMs: number };
  /** The side playing now ("policy" | "planner"), or null. */
  playing: "policy" | "planner" | null;
  /** A sentence per side. */
  summary: [string, string];
}
/** The paper's Tables 5–6 figures (`eval::PolicyMetrics`). */
export interface Metrics {
  episodes: number; successRate: number; meanReward: number; meanEpisodeLength: number;
  meanAbsPositionError: number; policy?: string; seed?: number;
}
/** A shipped policy (`policies/manifest.json`). */
export interface PolicyInfo {
  id: string; robot: string; env: "e1" | "e2" | "e3"; algo: string; her: boolean; label: string;
  path: string; transferBytes: number; transferGzipBytes: number; evaluation: Metrics | null;
}
/** The success map as far as it is computed. */
export interface SuccessMapInfo {
  shown: boolean; z: number; total: number; done: number; reached: number;
  points: { target: Vec3; outcome: Outcome; steps: number }[];
}
/** `reachlab.state()`. */
export interface State {
  robot: string; robotName: string; droppedRobot: boolean; env: "e1" | "e2" | "e3";
  backend: "webgpu" | "webgl2";
  frames: number; firstFrameMs: number | null; firstMotionMs: number | null;
  joints: number[]; jointNames: string[]; ee: Vec3; target: Vec3; requestedTarget: Vec3;
  distance: number; ik: "reached" | "unreachable" | "manual"; converged: boolean;
  clamped: boolean; showColliders: boolean; showRobot: boolean;
  targetScreen: [number, number] | null; eeScreen: [number, number] | null;
  obstacle: Vec3 | null; obstacleRadius: number | null;
  /** Where the tool may go (targets are clamped into it) and where the paper draws targets. */
  searchBox: { min: Vec3; max: Vec3 }; targetBox: { min: Vec3; max: Vec3 };
  /** The IK follow's orientation slerp: "shortest" (default) or "paper" (`setIkSlerp`). */
  ikSlerp: "shortest" | "paper";
  /** E3: the environment draws its obstacle every episode and its policies see it. */
  obstacleRandom: boolean;
  obstacleScreen: [number, number] | null; obstacleMoved: boolean;
  /** The camera's viewing direction (world). */
  cameraForward: Vec3;
  policyBlindToObstacle: boolean; canvasSize: [number, number]; status: string;
  stopped: boolean;
  /** GPU devices or contexts lost so far (each replaced, up to the page's cap). */
  gpuLosses: number; mode: "policy" | "ik"; policyActive: boolean; policy: string | null;
  policyStatus: "starting" | "none" | "loading" | "ready" | "error";
  policyMessage: string; policies: string[];
  plan: { steps: number; outcome: Outcome; reward: number; summary: string;
          minClearance: number | null } | null;
  playing: boolean; paused: boolean; speed: number; stepsPlayed: number;
  demo: { running: boolean; episodes: number; successRate: number;
          meanAbsPositionError: number } | null;
  seed: number; successMap: { shown: boolean; z: number; done: number; total: number } ;
}
/** What `loadRobotFiles` (and a robot dropped onto the page) came to. */
export interface RobotLoad {
  status: "loaded" | "missing"; robot: string | null; robotName: string | null; urdf: string;
  /** The files the URDF names that were not dropped (as it names them). */
  missing: string[]; files: number; bytes: number; deriveMs: number; derived: boolean;
  /** Link meshes read and drawn (URDF visuals). */
  meshesDrawn: number;
  report: string | null; toml: string | null; policy: string | null; policyError: string | null;
}
"#;

/// A JS object from key–value pairs.
pub(super) fn object(pairs: &[(&str, JsValue)]) -> Result<JsValue, JsValue> {
    let out = Object::new();
    for (key, value) in pairs {
        Reflect::set(&out, &JsValue::from_str(key), value)?;
    }
    Ok(out.into())
}

/// A JS array of numbers.
pub(super) fn numbers(values: &[f64]) -> JsValue {
    values
        .iter()
        .map(|&v| JsValue::from_f64(v))
        .collect::<Array>()
        .into()
}

fn numbers32(values: &[f32]) -> JsValue {
    values
        .iter()
        .map(|&v| JsValue::from_f64(f64::from(v)))
        .collect::<Array>()
        .into()
}

fn point(p: DVec3) -> JsValue {
    numbers(&p.to_array())
}

/// `plan()`.
pub(super) fn plan_info(plan: &Plan) -> Result<JsValue, JsValue> {
    let steps = &plan.rollout.steps;
    let path: Array = plan.path().iter().map(|p| numbers32(p)).collect();
    let observations: Array = steps.iter().map(|s| numbers32(&s.obs.flatten())).collect();
    let actions: Array = steps.iter().map(|s| numbers32(&s.action)).collect();
    object(&[
        ("path", path.into()),
        ("steps", (plan.len() as f64).into()),
        ("outcome", plan.outcome().as_str().into()),
        ("reward", plan.reward().into()),
        ("summary", plan.summary().into()),
        (
            "positionError",
            f64::from(plan.rollout.position_error).into(),
        ),
        ("target", numbers32(&plan.target)),
        (
            "obstacle",
            plan.obstacle.map_or(JsValue::NULL, |o| numbers(&o)),
        ),
        (
            "obstacleRadius",
            plan.obstacle_radius.map_or(JsValue::NULL, JsValue::from),
        ),
        ("distances", numbers32(&plan.distances())),
        ("rewards", numbers32(&plan.rewards())),
        (
            "clearances",
            plan.clearances()
                .iter()
                .map(|c| c.map_or(JsValue::NULL, JsValue::from))
                .collect::<Array>()
                .into(),
        ),
        (
            "minClearance",
            plan.min_clearance().map_or(JsValue::NULL, JsValue::from),
        ),
        ("observations", observations.into()),
        ("actions", actions.into()),
    ])
}

/// Figures and path of one side of a comparison.
fn figures(f: &Figures, path: &[[f32; 3]]) -> Vec<(&'static str, JsValue)> {
    vec![
        ("jointLength", f.joint_length.into()),
        ("toolLength", f.tool_length.into()),
        (
            "minClearance",
            f.min_clearance.map_or(JsValue::NULL, JsValue::from),
        ),
        ("planMs", f.plan_ms.into()),
        (
            "path",
            path.iter().map(|p| numbers32(p)).collect::<Array>().into(),
        ),
    ]
}

/// A box as `{ min, max }`.
fn region(b: &robots::Aabb) -> Result<JsValue, JsValue> {
    object(&[("min", point(b.min)), ("max", point(b.max))])
}

/// A comparison as `compare()` and `comparison()` return it.
pub(super) fn comparison_info(c: &Comparison, playing: Option<Side>) -> Result<JsValue, JsValue> {
    let p = &c.policy;
    let mut policy = vec![
        ("id", JsValue::from_str(&p.id)),
        ("outcome", p.outcome.as_str().into()),
        ("steps", (p.steps as f64).into()),
    ];
    policy.extend(figures(&p.figures, &p.tool_path));
    let mut planner = vec![("name", JsValue::from_str(crate::compare::PLANNER_NAME))];
    match &c.planner {
        Ok(side) => {
            planner.extend([
                ("found", JsValue::TRUE),
                ("error", JsValue::NULL),
                (
                    "waypoints",
                    side.waypoints
                        .iter()
                        .map(|q| numbers(q))
                        .collect::<Array>()
                        .into(),
                ),
                ("samples", (side.samples as f64).into()),
            ]);
            planner.extend(figures(&side.figures, &side.tool_path));
        }
        Err(failure) => planner.extend([
            ("found", JsValue::FALSE),
            ("error", failure.error.to_string().into()),
            ("waypoints", Array::new().into()),
            ("samples", JsValue::NULL),
            ("planMs", failure.plan_ms.into()),
        ]),
    }
    let [a, b] = c.summary();
    object(&[
        ("seed", (c.seed as f64).into()),
        ("policy", object(&policy)?),
        ("planner", object(&planner)?),
        (
            "playing",
            playing.map_or(JsValue::NULL, |s| s.as_str().into()),
        ),
        (
            "summary",
            [JsValue::from_str(&a), JsValue::from_str(&b)]
                .iter()
                .collect::<Array>()
                .into(),
        ),
    ])
}

/// Metrics as `runEpisodes` returns them.
pub(super) fn metrics(m: &PolicyMetrics, extra: &[(&str, JsValue)]) -> Result<JsValue, JsValue> {
    let mut pairs = vec![
        ("episodes", JsValue::from_f64(m.episodes as f64)),
        ("successRate", m.success_rate.into()),
        ("meanReward", m.mean_reward.into()),
        ("meanEpisodeLength", m.mean_episode_length.into()),
        ("meanAbsPositionError", m.mean_abs_position_error.into()),
    ];
    pairs.extend(extra.iter().cloned());
    object(&pairs)
}

/// A manifest entry for `policies()`.
pub(super) fn policy_info(entry: &PolicyEntry) -> Result<JsValue, JsValue> {
    let (raw, gzip) = entry.transfer_size();
    let evaluation = match &entry.evaluation {
        Some(f) => object(&[
            ("episodes", (f.episodes as f64).into()),
            ("successRate", f.success_rate.into()),
            ("meanReward", f.mean_reward.into()),
            ("meanEpisodeLength", f.mean_episode_length.into()),
            ("meanAbsPositionError", f.mean_abs_position_error.into()),
        ])?,
        None => JsValue::NULL,
    };
    object(&[
        ("id", entry.id.as_str().into()),
        ("robot", entry.robot.as_str().into()),
        ("env", entry.env.as_str().into()),
        ("algo", entry.algo.as_str().into()),
        ("her", entry.her.into()),
        ("label", entry.label().into()),
        ("path", entry.path.as_str().into()),
        ("transferBytes", (raw as f64).into()),
        ("transferGzipBytes", (gzip as f64).into()),
        ("evaluation", evaluation),
    ])
}

/// `successMap()`.
pub(super) fn map_info(shown: bool, z: f64, map: Option<&SuccessMap>) -> Result<JsValue, JsValue> {
    let points: Array = Array::new();
    for p in map.map(SuccessMap::points).unwrap_or_default() {
        points.push(&object(&[
            ("target", point(p.target)),
            ("outcome", p.outcome.as_str().into()),
            ("steps", (p.steps as f64).into()),
        ])?);
    }
    object(&[
        ("shown", shown.into()),
        ("z", z.into()),
        ("total", (map.map_or(0, SuccessMap::total) as f64).into()),
        ("done", (map.map_or(0, |m| m.points().len()) as f64).into()),
        (
            "reached",
            (map.map_or(0, SuccessMap::reached) as f64).into(),
        ),
        ("points", points.into()),
    ])
}

impl WebApp {
    /// `window.reachlab.state()`.
    pub(super) fn state(&self) -> Result<JsValue, JsValue> {
        let p = &self.playground;
        let viewport = self.viewport();
        let screen = |world: DVec3| -> JsValue {
            p.screen_position(world, viewport)
                .map_or(JsValue::NULL, |s| {
                    numbers(&[f64::from(s.x), f64::from(s.y)])
                })
        };
        let report = p.report();
        let options = p.options();
        let driver = p.policy();
        let plan = match p.plan() {
            Some(plan) => object(&[
                ("steps", (plan.len() as f64).into()),
                ("outcome", plan.outcome().as_str().into()),
                ("reward", plan.reward().into()),
                ("summary", plan.summary().into()),
                (
                    "minClearance",
                    plan.min_clearance().map_or(JsValue::NULL, JsValue::from),
                ),
            ])?,
            None => JsValue::NULL,
        };
        let demo = match driver.and_then(|d| d.demo_metrics().map(|m| (d, m))) {
            Some((d, m)) => object(&[
                ("running", d.demo_running().into()),
                ("episodes", (m.episodes as f64).into()),
                ("successRate", m.success_rate.into()),
                ("meanAbsPositionError", m.mean_abs_position_error.into()),
            ])?,
            None => match driver.filter(|d| d.demo_running()) {
                Some(_) => object(&[
                    ("running", true.into()),
                    ("episodes", 0.0.into()),
                    ("successRate", f64::NAN.into()),
                    ("meanAbsPositionError", f64::NAN.into()),
                ])?,
                None => JsValue::NULL,
            },
        };
        let policies: Array = self
            .policies
            .for_scene(p.robot_id(), p.env_id())
            .iter()
            .map(|e| JsValue::from_str(&e.algo))
            .collect();
        let message = match &self.policies.status {
            super::policies::Status::Failed(_, text)
            | super::policies::Status::NoManifest(text) => text.clone(),
            _ => String::new(),
        };
        let clock = p.clock();
        let map = p.success_map();
        let pairs = [
            ("robot", p.robot_id().into()),
            ("robotName", p.robot_name().into()),
            ("droppedRobot", p.is_dropped_robot().into()),
            ("env", p.env_id().as_str().into()),
            ("backend", self.gpu.backend.id().into()),
            ("frames", (self.frames as f64).into()),
            (
                "firstFrameMs",
                self.first_frame_ms.map_or(JsValue::NULL, JsValue::from),
            ),
            (
                "firstMotionMs",
                self.first_motion_ms.map_or(JsValue::NULL, JsValue::from),
            ),
            ("joints", numbers(p.joints())),
            (
                "jointNames",
                p.robot()
                    .joints()
                    .iter()
                    .map(|j| JsValue::from_str(j.name()))
                    .collect::<Array>()
                    .into(),
            ),
            ("ee", point(p.ee_position())),
            ("target", point(p.target())),
            ("requestedTarget", point(report.requested)),
            ("distance", p.distance_to_target().into()),
            ("ik", p.verdict().as_str().into()),
            ("converged", report.converged.into()),
            ("clamped", report.clamped.into()),
            ("showColliders", options.colliders.into()),
            ("showRobot", options.robot.into()),
            ("targetScreen", screen(p.target())),
            ("eeScreen", screen(p.ee_position())),
            ("obstacle", p.obstacle().map_or(JsValue::NULL, point)),
            ("searchBox", region(&p.env().search_box)?),
            (
                "ikSlerp",
                match p.ik_slerp() {
                    kinematics::SlerpMode::Paper => "paper",
                    kinematics::SlerpMode::ShortestPath => "shortest",
                }
                .into(),
            ),
            ("targetBox", region(&p.env().target_box)?),
            (
                "obstacleRadius",
                p.obstacle_radius().map_or(JsValue::NULL, JsValue::from),
            ),
            ("obstacleRandom", p.obstacle_is_random().into()),
            (
                "obstacleScreen",
                p.obstacle().map_or(JsValue::NULL, &screen),
            ),
            ("obstacleMoved", p.obstacle_moved().into()),
            (
                "cameraForward",
                numbers(&p.camera().forward().as_dvec3().to_array()),
            ),
            ("policyBlindToObstacle", p.policy_blind_to_obstacle().into()),
            (
                "canvasSize",
                numbers(&[f64::from(viewport.0), f64::from(viewport.1)]),
            ),
            ("status", p.status_line(self.gpu.backend.label()).into()),
            ("stopped", stopped().into()),
            ("gpuLosses", super::recover::losses().into()),
            ("mode", p.mode().as_str().into()),
            ("policyActive", p.policy_active().into()),
            (
                "policy",
                driver.map_or(JsValue::NULL, |d| d.planner().id().into()),
            ),
            ("policyStatus", self.policies.status.id().into()),
            ("policyMessage", message.into()),
            ("policies", policies.into()),
            ("plan", plan),
            ("playing", p.is_playing().into()),
            ("paused", clock.is_paused().into()),
            ("speed", clock.speed().into()),
            (
                "stepsPlayed",
                (driver.map_or(0, |d| d.playhead().done) as f64).into(),
            ),
            ("demo", demo),
            ("seed", (p.seed() as f64).into()),
            (
                "successMap",
                object(&[
                    ("shown", p.success_map_shown().into()),
                    ("z", p.success_map_z().into()),
                    ("done", (map.map_or(0, |m| m.points().len()) as f64).into()),
                    ("total", (map.map_or(0, SuccessMap::total) as f64).into()),
                ])?,
            ),
        ];
        object(&pairs)
    }
}
