//! The playground's state and everything that changes it.
//!
//! A [`Playground`] holds one robot in its E1 environment: joints, target, the last IK
//! verdict, the [`Driver`] that moves the robot and its [`Clock`], the camera, what is shown and
//! what the pointer is doing. It is plain data with methods — no time source, no DOM, no GPU —
//! so the web page, a native window and the tests drive the same code:
//! - pointer input (in `input.rs`): [`pointer_down`](Playground::pointer_down),
//!   [`pointer_move`](Playground::pointer_move), [`pointer_up`](Playground::pointer_up),
//!   [`wheel`](Playground::wheel), in pixels of the viewport (origin top-left, y down); a
//!   grabbed handle moves its subject ([`move_subject`](Playground::move_subject));
//! - controls and scripts: [`set_robot`](Playground::set_robot),
//!   [`set_target`](Playground::set_target), [`set_joints`](Playground::set_joints),
//!   [`set_options`](Playground::set_options), [`reset`](Playground::reset);
//! - time: [`update`](Playground::update) once per animation frame, before drawing, and
//!   [`wants_frames`](Playground::wants_frames) to know whether to keep the frame loop running;
//! - output: [`scene`](Playground::scene) for the renderer,
//!   [`status_line`](Playground::status_line) and the getters for the page.
//!
//! The pointer methods and `update` return whether a redraw is needed; the setters that move
//! the target return the driver's [`FollowReport`]; every fallible call leaves the state
//! unchanged on error.

mod compare_mode;
mod input;
mod policy_mode;

use std::f32::consts::FRAC_PI_4;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

use glam::{DVec3, Vec2};
use kinematics::{Frames, Robot, SlerpMode};
use render::camera::OrbitCamera;
use render::mesh::MeshData;
use render::{Grid, MeshId, Scene};
use robots::{Aabb, EnvId, EnvSpec, Obstacle, RobotPackage};

pub use policy_mode::Mode;

use crate::PlaygroundError;
use crate::clock::Clock;
use crate::compare::{Comparison, PathPlayback};
use crate::drag::{Drag, Handle};
use crate::driver::{Driver, Rig};
use crate::follow::{FollowReport, FollowVerdict, Follower, IkFollow};
use crate::map::SuccessMap;
use crate::play::PolicyDriver;
use crate::scene::{self, PlanMarks, PlannerMarks, SceneView, ViewOptions};

/// The next [`MeshId`] of a link mesh (unique in the process: the renderer caches meshes by
/// id).
static NEXT_MESH_ID: AtomicU32 = AtomicU32::new(0);

/// The robot shown when none (or an unknown one) is asked for.
pub const DEFAULT_ROBOT: &str = "ur3";

/// The target sphere's radius as a fraction of the view's half height (about 11 pixels in an
/// 800-pixel-tall canvas).
pub const HANDLE_SIZE: f32 = 0.028;

/// The robot to load for a requested id (`?robot=` in the page's URL): the id when it names an
/// embedded robot, else [`DEFAULT_ROBOT`] together with the error to show.
pub fn resolve_robot_id(requested: Option<&str>) -> (&'static str, Option<PlaygroundError>) {
    let Some(requested) = requested.filter(|id| !id.is_empty()) else {
        return (DEFAULT_ROBOT, None);
    };
    match robots::BUILTIN.iter().find(|id| **id == requested) {
        Some(id) => (id, None),
        None => (
            DEFAULT_ROBOT,
            Some(PlaygroundError::UnknownRobot {
                id: requested.to_owned(),
            }),
        ),
    }
}

/// The display name of embedded robot `id` (`"Universal Robots UR3"`), read from the `name` key
/// of its reach spec without parsing its URDF, which takes milliseconds per robot in wasm: for
/// a robot picker that lists all six before the first frame. `None` for an id that is not
/// embedded.
pub fn robot_display_name(id: &str) -> Option<String> {
    let (_, spec) = robots::builtin_files(id)?;
    let table: toml::Table = toml::from_str(spec).ok()?;
    table.get("name")?.as_str().map(str::to_owned)
}

/// The largest obstacle radius the page accepts (m): a sphere of a metre across already hides
/// any of the six robots' work spaces.
pub const MAX_OBSTACLE_RADIUS: f64 = 0.5;

/// Where the page puts the obstacle of an environment that draws one every episode (E3) until
/// the user moves it: where the paper's E2 obstacle stands (inside E3's region by its
/// construction, between the home pose and the target box), else the region's centre; the
/// smallest radius of the range.
fn first_random_obstacle(spec: &robots::ReachSpec, rule: &robots::RandomObstacle) -> Obstacle {
    let centre = spec
        .env(EnvId::E2)
        .ok()
        .and_then(|e2| e2.obstacle)
        .map(|o| o.centre)
        .filter(|&c| rule.region.contains(c))
        .unwrap_or_else(|| rule.region.centre());
    Obstacle::sphere(centre, rule.radius[0])
}

/// One robot in the paper's scene, a draggable target and the camera (see the
/// [module docs](self)).
#[derive(Debug)]
pub struct Playground {
    id: String,
    package: RobotPackage,
    /// The robot came from [`set_package`](Self::set_package), not [`robots::BUILTIN`].
    dropped_robot: bool,
    /// Its link meshes, per URDF visual ([`set_visual_meshes`](Self::set_visual_meshes)).
    visual_meshes: Vec<scene::VisualMesh>,
    /// The environment shown; its obstacle is where the user put it.
    env: EnvSpec,
    /// What moves the robot in IK mode (and a custom driver, see [`set_driver`](Self::set_driver)).
    driver: Box<dyn Driver>,
    /// The policy for this robot and environment, once loaded.
    policy: Option<PolicyDriver>,
    /// IK or Policy (Policy acts only once a policy is loaded).
    mode: Mode,
    /// The IK follow's orientation slerp (shortest path by default; the paper's on demand).
    ik_slerp: SlerpMode,
    /// The first seed of the demo loop and of random targets.
    seed: u64,
    /// Random targets drawn so far (the next uses seed `seed + random_draws`).
    random_draws: u64,
    /// Show the success map (it is computed while a policy is active).
    map_on: bool,
    /// The success map as far as it is computed.
    map: Option<SuccessMap>,
    /// The height of the success map's slice (m).
    map_z: f64,
    /// The last comparison with RRT-Connect (shown while its scene is the one shown).
    comparison: Option<Comparison>,
    /// The planner's path playing (Compare's "play RRT-Connect").
    playback: Option<PathPlayback>,
    clock: Clock,
    joints: Vec<f64>,
    frames: Frames,
    report: FollowReport,
    /// The joints were set by hand after `report`.
    manual: bool,
    grid: Grid,
    camera: OrbitCamera,
    drag: Drag,
    hovered: Option<Handle>,
    options: ViewOptions,
}

impl Playground {
    /// Loads embedded robot `id` (one of [`robots::BUILTIN`]) at its E1 home, with the target at
    /// the centre of its target box and the robot following it by IK ([`IkFollow`]).
    ///
    /// # Errors
    /// [`PlaygroundError::UnknownRobot`] for an id that is not embedded;
    /// [`PlaygroundError::Robot`] / [`PlaygroundError::Kinematics`] if the robot fails to load
    /// (a bug: every embedded robot is tested).
    pub fn new(id: &str) -> Result<Self, PlaygroundError> {
        Self::with_env(id, EnvId::E1)
    }

    /// Loads embedded robot `id` in environment `env` (E1, or E2 with its obstacle), at that
    /// environment's home, in IK mode.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn with_env(id: &str, env: EnvId) -> Result<Self, PlaygroundError> {
        let package = robots::builtin(id).map_err(|e| PlaygroundError::loading(id, e))?;
        Self::from_package_env(package, env)
    }

    /// A playground for any robot package with an E1 environment.
    ///
    /// # Errors
    /// [`PlaygroundError::Robot`] when the spec has no E1; [`PlaygroundError::Kinematics`] when
    /// its home is refused by forward kinematics.
    pub fn from_package(package: RobotPackage) -> Result<Self, PlaygroundError> {
        Self::from_package_env(package, EnvId::E1)
    }

    /// A playground for any robot package in environment `env_id`.
    ///
    /// # Errors
    /// [`PlaygroundError::Robot`] when the spec lacks the environment;
    /// [`PlaygroundError::Kinematics`] when its home is refused by forward kinematics.
    pub fn from_package_env(package: RobotPackage, env_id: EnvId) -> Result<Self, PlaygroundError> {
        let id = package.spec.id.clone();
        let mut env = package
            .spec
            .env(env_id)
            .map_err(|e| PlaygroundError::loading(&id, e))?
            .clone();
        if env.obstacle.is_none() {
            env.obstacle = env
                .random_obstacle
                .map(|rule| first_random_obstacle(&package.spec, &rule));
        }
        let home = package.robot.forward_kinematics(&env.home)?;
        let driver = Box::new(IkFollow::new(Follower::new(
            env.search_box,
            home.ee.matrix3,
        )));
        let bounds = scene::robot_bounds(&package.robot, &home).map_or(env.search_box, |b| Aabb {
            min: b.min.min(env.search_box.min),
            max: b.max.max(env.search_box.max),
        });
        let mut playground = Self {
            id,
            dropped_robot: false,
            visual_meshes: Vec::new(),
            joints: env.home.clone(),
            report: FollowReport {
                requested: home.ee.translation,
                target: home.ee.translation,
                clamped: false,
                converged: true,
            },
            frames: home,
            driver,
            policy: None,
            mode: Mode::Ik,
            ik_slerp: Follower::ik_config().slerp,
            seed: 0,
            random_draws: 0,
            map_on: false,
            map: None,
            map_z: env.target_box.centre().z,
            comparison: None,
            playback: None,
            clock: Clock::default(),
            env,
            package,
            manual: false,
            grid: grid_for(&bounds),
            camera: camera_for(&bounds),
            drag: Drag::Idle,
            hovered: None,
            options: ViewOptions::default(),
        };
        playground.set_target(playground.env.target_box.centre())?;
        Ok(playground)
    }

    /// Switches to embedded robot `id` (see [`new`](Self::new)), keeping the view options and
    /// the clock's speed and pause; the camera is framed on the new robot and the driver is the
    /// IK follow again (drivers are made for one robot). On error nothing changes.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn set_robot(&mut self, id: &str) -> Result<(), PlaygroundError> {
        let package = robots::builtin(id).map_err(|e| PlaygroundError::loading(id, e))?;
        self.rebuild(package, self.env.id, false)
    }

    /// Switches to a robot that is not embedded (a dropped URDF with its derived or dropped
    /// spec), in E1, keeping what [`set_robot`](Self::set_robot) keeps; the policy is
    /// dropped. On error nothing changes.
    ///
    /// # Errors
    /// As [`from_package`](Self::from_package).
    pub fn set_package(&mut self, package: RobotPackage) -> Result<(), PlaygroundError> {
        self.rebuild(package, EnvId::E1, true)
    }

    /// Draws the robot from its URDF visuals with these triangle meshes, one per visual of
    /// [`robot`](Self::robot) (`None`: a primitive, drawn as it is, or a mesh not read); without
    /// any the procedural look is drawn. Kept across [`set_env`](Self::set_env), dropped with
    /// the robot.
    pub fn set_visual_meshes(&mut self, meshes: Vec<Option<Arc<MeshData>>>) {
        self.visual_meshes = meshes
            .into_iter()
            .map(|m| m.map(|data| (MeshId(NEXT_MESH_ID.fetch_add(1, Ordering::Relaxed)), data)))
            .collect();
    }

    /// Whether the robot is drawn from its URDF's meshes.
    pub fn draws_meshes(&self) -> bool {
        self.visual_meshes.iter().any(Option::is_some)
    }

    /// Whether the robot shown came from [`set_package`](Self::set_package) (a dropped robot)
    /// rather than [`robots::BUILTIN`]: the shipped policies are not for it.
    pub fn is_dropped_robot(&self) -> bool {
        self.dropped_robot
    }

    /// The robot's package (URDF model and reach spec).
    pub fn package(&self) -> &RobotPackage {
        &self.package
    }

    /// Switches to environment `env` of the robot shown (its home, its boxes, E2's obstacle),
    /// keeping what [`set_robot`](Self::set_robot) keeps; the policy is dropped (policies are
    /// trained per robot and environment). On error nothing changes.
    ///
    /// # Errors
    /// [`PlaygroundError::Robot`] when the robot's spec lacks the environment.
    pub fn set_env(&mut self, env: EnvId) -> Result<(), PlaygroundError> {
        self.rebuild(self.package.clone(), env, self.dropped_robot)
    }

    /// A fresh playground for `package` in `env` with this one's view options, clock, mode and
    /// seed.
    fn rebuild(
        &mut self,
        package: RobotPackage,
        env: EnvId,
        dropped: bool,
    ) -> Result<(), PlaygroundError> {
        let id = package.spec.id.clone();
        let mut next = Self::from_package_env(package, env)?;
        next.dropped_robot = dropped;
        if dropped && self.dropped_robot && self.id == id {
            next.visual_meshes = self.visual_meshes.clone();
        }
        next.options = self.options;
        next.clock = self.clock;
        next.clock.rest();
        next.mode = self.mode;
        next.seed = self.seed;
        next.set_ik_slerp(self.ik_slerp)?;
        next.map_on = self.map_on;
        if (self.id.as_str(), self.env.id) == (id.as_str(), env) {
            next.map_z = self.map_z;
        }
        *self = next;
        Ok(())
    }

    /// The IK follow's orientation slerp.
    pub fn ik_slerp(&self) -> SlerpMode {
        self.ik_slerp
    }

    /// Sets the IK follow's orientation slerp: [`SlerpMode::ShortestPath`] (the default: the
    /// honest geometric answer) or [`SlerpMode::Paper`] (the paper's code, which goes the long
    /// way round when the start and target quaternions have opposite signs; see
    /// [`Follower::ik_config`]). The IK follow is made afresh (a driver given to
    /// [`set_driver`](Self::set_driver) is replaced); the robot stays where it is.
    ///
    /// # Errors
    /// [`PlaygroundError::Kinematics`] when the home joints are refused (a bug).
    pub fn set_ik_slerp(&mut self, slerp: SlerpMode) -> Result<(), PlaygroundError> {
        let home = self.package.robot.ee_pose(&self.env.home)?;
        self.driver = Box::new(IkFollow::new(
            Follower::new(self.env.search_box, home.matrix3).with_slerp(slerp),
        ));
        self.ik_slerp = slerp;
        Ok(())
    }

    /// Hands the robot to `driver` from the next target move on (the robot stays where it is
    /// until then); the mode becomes IK (the driver stands in for the IK follow).
    pub fn set_driver(&mut self, driver: Box<dyn Driver>) {
        self.driver = driver;
        self.mode = Mode::Ik;
        self.clock.rest();
    }

    /// What moves the robot now: the policy driver in Policy mode once a policy is loaded,
    /// else the IK follow (or the driver given to [`set_driver`](Self::set_driver)).
    pub fn driver(&self) -> &dyn Driver {
        match (&self.policy, self.mode) {
            (Some(policy), Mode::Policy) => policy,
            _ => self.driver.as_ref(),
        }
    }

    /// [`driver`](Self::driver), to drive it.
    fn driver_mut(&mut self) -> &mut dyn Driver {
        match (&mut self.policy, self.mode) {
            (Some(policy), Mode::Policy) => policy,
            _ => self.driver.as_mut(),
        }
    }

    /// The animation clock (speed, pause).
    pub fn clock(&self) -> &Clock {
        &self.clock
    }

    /// The animation clock, to set its speed or pause it.
    pub fn clock_mut(&mut self) -> &mut Clock {
        &mut self.clock
    }

    /// The robot's id (`"ur3"`, …).
    pub fn robot_id(&self) -> &str {
        &self.id
    }

    /// The robot's display name.
    pub fn robot_name(&self) -> &str {
        &self.package.spec.name
    }

    /// The kinematic model.
    pub fn robot(&self) -> &Robot {
        &self.package.robot
    }

    /// The environment shown: search box, target box, home and (E2) the obstacle where it is
    /// now.
    pub fn env(&self) -> &EnvSpec {
        &self.env
    }

    /// Which environment is shown.
    pub fn env_id(&self) -> EnvId {
        self.env.id
    }

    /// The joint values, in the robot's joint order (radians; metres for prismatic joints).
    pub fn joints(&self) -> &[f64] {
        &self.joints
    }

    /// Every frame at the current joints.
    pub fn frames(&self) -> &Frames {
        &self.frames
    }

    /// The tool position (world, metres).
    pub fn ee_position(&self) -> DVec3 {
        self.frames.ee.translation
    }

    /// The target IK aims at: the requested target clamped into the search box.
    pub fn target(&self) -> DVec3 {
        self.report.target
    }

    /// The target as last requested (may lie outside the search box).
    pub fn requested_target(&self) -> DVec3 {
        self.report.requested
    }

    /// The last IK follow.
    pub fn report(&self) -> &FollowReport {
        &self.report
    }

    /// What to tell the user: reached, unreachable, or joints set by hand.
    pub fn verdict(&self) -> FollowVerdict {
        if self.manual {
            FollowVerdict::Manual
        } else {
            self.report.verdict()
        }
    }

    /// Distance from the tool to the (clamped) target, metres.
    pub fn distance_to_target(&self) -> f64 {
        self.ee_position().distance(self.target())
    }

    /// What is shown.
    pub fn options(&self) -> ViewOptions {
        self.options
    }

    /// Changes what is shown; returns whether anything changed (redraw).
    pub fn set_options(&mut self, options: ViewOptions) -> bool {
        let changed = options != self.options;
        self.options = options;
        changed
    }

    /// The camera.
    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    /// The camera, to move it by hand.
    pub fn camera_mut(&mut self) -> &mut OrbitCamera {
        &mut self.camera
    }

    /// Moves the target to `requested` (clamped into the search box) and hands it to the
    /// driver: the IK follow solves from the current joints at once and, when IK fails, the
    /// robot keeps its joints.
    ///
    /// # Errors
    /// [`PlaygroundError::NonFiniteTarget`] (nothing changes); [`PlaygroundError::Kinematics`]
    /// if the solver refuses the current joints (a bug).
    pub fn set_target(&mut self, requested: DVec3) -> Result<FollowReport, PlaygroundError> {
        let report = self.follow_from(self.joints.clone(), requested)?;
        // A target the user chose ends the demo loop.
        if let Some(policy) = &mut self.policy {
            policy.stop_demo();
        }
        Ok(report)
    }

    /// Retargets the driver from `joints` and commits joints, frames and report together.
    fn follow_from(
        &mut self,
        joints: Vec<f64>,
        requested: DVec3,
    ) -> Result<FollowReport, PlaygroundError> {
        self.playback = None;
        let robot = &self.package.robot;
        let rig = Rig {
            robot,
            env: &self.env,
            joints: &joints,
        };
        let driver: &mut dyn Driver = match (&mut self.policy, self.mode) {
            (Some(policy), Mode::Policy) => policy,
            _ => self.driver.as_mut(),
        };
        let retarget = driver.retarget(&rig, requested)?;
        let joints = retarget.joints.unwrap_or(joints);
        self.frames = robot.forward_kinematics(&joints)?;
        self.joints = joints;
        self.report = retarget.report;
        self.manual = false;
        Ok(retarget.report)
    }

    /// Advances the driver to `now_ms` (the frame loop's timestamp, in milliseconds of any
    /// monotonic clock); call it every animation frame before drawing. Returns whether the
    /// robot moved (redraw). While the driver does not animate, or the clock is paused, it
    /// does nothing and the clock rests.
    ///
    /// # Errors
    /// What the driver or forward kinematics refuses (a bug); the driver is interrupted and the
    /// robot stays where it was.
    pub fn update(&mut self, now_ms: f64) -> Result<bool, PlaygroundError> {
        // While a handle is dragged a plan is a preview: playback waits for the release.
        let held = self.drag.active_handle().is_some();
        if let Some(policy) = &mut self.policy {
            policy.set_held(held);
        }
        if let Some(playback) = &mut self.playback {
            // The comparison's planner path plays instead of the driver.
            if self.clock.is_paused() || held {
                self.clock.rest();
                return Ok(false);
            }
            let joints = playback.advance(self.clock.tick(now_ms).dt_ms);
            if playback.is_done() {
                self.playback = None;
                self.clock.rest();
            }
            self.frames = self.package.robot.forward_kinematics(&joints)?;
            self.joints = joints;
            return Ok(true);
        }
        if !self.driver().is_animating() || self.clock.is_paused() || held {
            self.clock.rest();
            return Ok(false);
        }
        let tick = self.clock.tick(now_ms);
        let robot = &self.package.robot;
        let rig = Rig {
            robot,
            env: &self.env,
            joints: &self.joints,
        };
        let driver: &mut dyn Driver = match (&mut self.policy, self.mode) {
            (Some(policy), Mode::Policy) => policy,
            _ => self.driver.as_mut(),
        };
        let moved = driver.advance(&rig, tick).and_then(|joints| {
            let Some(joints) = joints else {
                return Ok(false);
            };
            self.frames = robot.forward_kinematics(&joints)?;
            self.joints = joints;
            Ok(true)
        });
        if moved.is_err() {
            self.driver_mut().interrupt();
        }
        self.take_chosen_target();
        if !self.driver().is_animating() {
            self.clock.rest();
        }
        moved
    }

    /// Whether the robot is moving on the clock: the driver animates, or the comparison's
    /// planner path plays, and the clock is not paused.
    pub fn is_playing(&self) -> bool {
        (self.driver().is_animating() || self.playback.is_some()) && !self.clock.is_paused()
    }

    /// Whether the frame loop should keep running without input: the driver is animating (and
    /// the clock not paused), a drag is in progress, or the success map is filling in.
    pub fn wants_frames(&self) -> bool {
        self.is_playing() || self.is_dragging() || self.map_pending()
    }

    /// Sets every joint (clamped to its limits); the verdict becomes [`FollowVerdict::Manual`],
    /// the target stays where it is and the driver stops animating.
    ///
    /// # Errors
    /// [`PlaygroundError::JointCount`], [`PlaygroundError::NonFiniteJoint`] (nothing changes).
    pub fn set_joints(&mut self, joints: &[f64]) -> Result<(), PlaygroundError> {
        let robot = &self.package.robot;
        if joints.len() != robot.dof() {
            return Err(PlaygroundError::JointCount {
                expected: robot.dof(),
                got: joints.len(),
            });
        }
        if let Some((index, &value)) = joints.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(PlaygroundError::NonFiniteJoint { index, value });
        }
        let clamped: Vec<f64> = robot
            .limits()
            .zip(joints)
            .map(|(limits, &value)| limits.clamp(value))
            .collect();
        self.frames = robot.forward_kinematics(&clamped)?;
        self.joints = clamped;
        self.manual = true;
        self.playback = None;
        self.driver_mut().interrupt();
        Ok(())
    }

    /// Sets joint `index` (clamped to its limits), as a slider does.
    ///
    /// # Errors
    /// [`PlaygroundError::NoSuchJoint`], [`PlaygroundError::NonFiniteJoint`].
    pub fn set_joint(&mut self, index: usize, value: f64) -> Result<(), PlaygroundError> {
        let count = self.joints.len();
        let mut joints = self.joints.clone();
        *joints
            .get_mut(index)
            .ok_or(PlaygroundError::NoSuchJoint { index, count })? = value;
        self.set_joints(&joints)
    }

    /// Back to the home joints with the target at the centre of the target box.
    ///
    /// # Errors
    /// As [`set_target`](Self::set_target) (a bug if it fails).
    pub fn reset(&mut self) -> Result<FollowReport, PlaygroundError> {
        self.driver_mut().interrupt();
        self.follow_from(self.env.home.clone(), self.env.target_box.centre())
    }

    /// Where a world point appears in a `viewport = (width, height)` viewport (pixels, origin
    /// top-left), `None` behind the camera.
    pub fn screen_position(&self, world: DVec3, viewport: (f32, f32)) -> Option<Vec2> {
        self.camera.project(world.as_vec3(), viewport.0, viewport.1)
    }

    /// The scene to draw in a viewport of `aspect` = width / height.
    pub fn scene(&self, aspect: f32) -> Scene {
        let plan = self.plan().map(|plan| PlanMarks {
            path: plan.path(),
            outcome: plan.outcome(),
            done: self.policy.as_ref().map_or(0, |p| p.playhead().done),
        });
        scene::build(&SceneView {
            robot: &self.package.robot,
            robot_id: &self.id,
            frames: &self.frames,
            env: &self.env,
            handles: self.handles(),
            obstacle_handles: self.obstacle_handles(),
            requested: self.requested_target(),
            verdict: self.verdict(),
            highlighted: self.drag.active_handle().or(self.hovered),
            options: self.options,
            grid: self.grid,
            camera: self.camera.matrices(aspect),
            plan,
            planner: self
                .comparison()
                .and_then(|c| c.planner_path())
                .map(|p| PlannerMarks {
                    path: p.tool_path.clone(),
                    waypoints: p.waypoint_tools.clone(),
                    played: self.planner_played(),
                }),
            map: self.map.as_ref(),
            visual_meshes: &self.visual_meshes,
        })
    }

    /// One line for the page's status bar: robot, backend, tool position, distance to the
    /// target and the IK verdict.
    pub fn status_line(&self, backend: &str) -> String {
        let ee = self.ee_position();
        let position = format!(
            "{} · {backend} · EE ({:.3}, {:.3}, {:.3}) m · {} to target",
            self.robot_name(),
            ee.x,
            ee.y,
            ee.z,
            format_distance(self.distance_to_target()),
        );
        if let (Some(policy), Mode::Policy) = (&self.policy, self.mode) {
            let plan = match (self.plan(), self.manual) {
                (_, true) => "manual (joints set by hand)".to_owned(),
                (Some(plan), false) => plan.summary(),
                (None, false) => "no plan".to_owned(),
            };
            return format!("{position} · policy {}: {plan}", policy.planner().id());
        }
        let verdict = match self.verdict() {
            FollowVerdict::Reached => "reached",
            FollowVerdict::Manual => "manual (joints set by hand)",
            FollowVerdict::Unreachable if self.report.clamped => {
                "unreachable (target clamped to the search box)"
            }
            FollowVerdict::Unreachable => {
                "unreachable (IK did not converge; last good joints kept)"
            }
        };
        format!("{position} · IK {verdict}")
    }
}

/// A distance for people: millimetres below a metre.
fn format_distance(metres: f64) -> String {
    if metres < 1.0 {
        format!("{:.1} mm", metres * 1000.0)
    } else {
        format!("{metres:.3} m")
    }
}

/// A ground grid covering `bounds` (robot and search box) with some margin.
fn grid_for(bounds: &Aabb) -> Grid {
    let extent = bounds
        .min
        .abs()
        .max(bounds.max.abs())
        .truncate()
        .max_element() as f32;
    let half_size = ((1.3 * extent) / 0.25).ceil().max(2.0) * 0.25;
    Grid {
        half_size,
        spacing: if half_size <= 1.0 { 0.05 } else { 0.1 },
        color: scene::GRID,
    }
}

/// An orbit camera that shows all of `bounds`, from the front right and above.
fn camera_for(bounds: &Aabb) -> OrbitCamera {
    let defaults = OrbitCamera::default();
    let radius = (0.5 * bounds.size().length()) as f32;
    let distance = 1.1 * radius / (0.5 * defaults.fov_y).sin();
    OrbitCamera {
        target: bounds.centre().as_vec3(),
        distance: distance.max(defaults.min_distance),
        yaw: -FRAC_PI_4,
        pitch: 0.45,
        ..defaults
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    const VIEW: (f32, f32) = (800.0, 600.0);

    fn ur3() -> Playground {
        Playground::new("ur3").unwrap()
    }

    fn pixel_of(p: &Playground, world: Vec3) -> Vec2 {
        p.camera().project(world, VIEW.0, VIEW.1).unwrap()
    }

    #[test]
    fn starts_at_home_reaching_the_target_box_centre() {
        for id in robots::BUILTIN {
            let p = Playground::new(id).unwrap();
            assert_eq!(p.robot_id(), id);
            assert_eq!(p.target(), p.env().target_box.centre());
            assert_eq!(p.verdict(), FollowVerdict::Reached, "{id}");
            assert!(p.distance_to_target() < 1e-9, "{id}");
            // The camera sees the target.
            let seen = pixel_of(&p, p.target().as_vec3());
            assert!(seen.cmpge(Vec2::ZERO).all() && seen.cmple(Vec2::from(VIEW)).all());
        }
    }

    #[test]
    fn unknown_robots_fall_back_to_the_ur3_with_an_error() {
        assert_eq!(resolve_robot_id(None), (DEFAULT_ROBOT, None));
        assert_eq!(resolve_robot_id(Some("")), (DEFAULT_ROBOT, None));
        assert_eq!(resolve_robot_id(Some("abb_irb_120")), ("abb_irb_120", None));
        let (id, error) = resolve_robot_id(Some("r2d2"));
        assert_eq!(id, "ur3");
        let message = error.unwrap().to_string();
        assert!(
            message.contains("r2d2") && message.contains("epson_ls3_b401s"),
            "{message}"
        );
        assert!(matches!(
            Playground::new("r2d2"),
            Err(PlaygroundError::UnknownRobot { .. })
        ));
        let mut p = ur3();
        assert!(p.set_robot("nope").is_err());
        assert_eq!(p.robot_id(), "ur3");
    }

    #[test]
    fn display_names_match_the_loaded_specs() {
        for id in robots::BUILTIN {
            let name = robot_display_name(id);
            assert_eq!(
                name,
                Some(Playground::new(id).unwrap().robot_name().to_owned())
            );
        }
        assert_eq!(robot_display_name("r2d2"), None);
    }

    #[test]
    fn switching_robots_keeps_the_view_options() {
        let mut p = ur3();
        p.set_options(ViewOptions {
            robot: true,
            colliders: true,
        });
        p.set_robot("epson_ls3_b401s").unwrap();
        assert_eq!(p.robot_id(), "epson_ls3_b401s");
        assert_eq!(p.robot_name(), "Epson LS3-B401S (SCARA)");
        assert!(p.options().colliders);
        assert_eq!(p.joints().len(), p.robot().dof());
    }

    #[test]
    fn sliders_set_joints_within_limits_and_the_verdict_turns_manual() {
        let mut p = ur3();
        let target = p.target();
        p.set_joint(0, 100.0).unwrap();
        assert_eq!(p.joints()[0], p.robot().joints()[0].limits().upper);
        assert_eq!(p.verdict(), FollowVerdict::Manual);
        assert_eq!(p.target(), target);
        assert!(p.status_line("WebGPU").contains("manual"));
        assert!(matches!(
            p.set_joint(9, 0.0),
            Err(PlaygroundError::NoSuchJoint { index: 9, count: 6 })
        ));
        assert!(matches!(
            p.set_joints(&[0.0; 3]),
            Err(PlaygroundError::JointCount {
                expected: 6,
                got: 3
            })
        ));
        assert!(p.set_joint(1, f64::NAN).is_err());
        // From a nearby hand-set pose IK follows a new target again.
        p.set_joint(0, p.env().home[0] + 0.2).unwrap();
        assert_eq!(p.verdict(), FollowVerdict::Manual);
        let report = p.set_target(target + DVec3::new(0.0, 0.03, 0.0)).unwrap();
        assert!(report.converged);
        assert_eq!(p.verdict(), FollowVerdict::Reached);
        p.reset().unwrap();
        assert_eq!(p.target(), p.env().target_box.centre());
    }

    #[test]
    fn the_papers_slerp_goes_the_long_way_round_from_a_hand_set_wrist() {
        // From home the start orientation is the target's: both slerps agree.
        let mut p = ur3();
        assert_eq!(p.ik_slerp(), SlerpMode::ShortestPath);
        let target = p.target() + DVec3::new(0.02, 0.02, 0.0);
        assert!(p.set_target(target).unwrap().converged);
        // The wrist turned back by hand by 1 rad: the UR3's home quaternion has w ≈ 0, so the
        // turned tool's quaternion (as RoLE signs it) has a negative dot product with it.
        let mut turned = p.env().home.clone();
        turned[5] -= 1.0;
        let mut failed_paper = 0;
        for slerp in [SlerpMode::Paper, SlerpMode::ShortestPath] {
            p.set_ik_slerp(slerp).unwrap();
            assert_eq!(p.ik_slerp(), slerp);
            p.set_joints(&turned).unwrap();
            let report = p.set_target(target).unwrap();
            if slerp == SlerpMode::Paper && !report.converged {
                failed_paper += 1;
            }
            if slerp == SlerpMode::ShortestPath {
                assert!(report.converged, "the short way round converges");
            }
        }
        assert_eq!(
            failed_paper, 1,
            "the paper's slerp fails from the turned wrist"
        );
        // A robot switch keeps the choice.
        p.set_ik_slerp(SlerpMode::Paper).unwrap();
        p.set_robot("abb_irb_120").unwrap();
        assert_eq!(p.ik_slerp(), SlerpMode::Paper);
    }

    #[test]
    fn scripted_targets_are_validated() {
        let mut p = ur3();
        let joints = p.joints().to_vec();
        assert!(matches!(
            p.set_target(DVec3::new(f64::INFINITY, 0.0, 0.0)),
            Err(PlaygroundError::NonFiniteTarget(_))
        ));
        assert_eq!(p.joints(), joints);
        let report = p.set_target(DVec3::new(10.0, 10.0, 10.0)).unwrap();
        assert!(report.clamped);
        assert_eq!(p.target(), p.env().search_box.max);
    }

    #[test]
    fn status_line_names_robot_backend_position_distance_and_verdict() {
        let p = ur3();
        let line = p.status_line("WebGPU");
        assert!(
            line.starts_with("Universal Robots UR3 · WebGPU · EE (0.325, 0.000, 0.095) m"),
            "{line}"
        );
        assert!(
            line.contains("0.0 mm to target") && line.ends_with("IK reached"),
            "{line}"
        );
        assert_eq!(format_distance(1.5), "1.500 m");
    }

    #[test]
    fn grid_and_camera_cover_the_scene() {
        for id in robots::BUILTIN {
            let p = Playground::new(id).unwrap();
            let b = p.env().search_box;
            let half = p.grid.half_size as f64;
            assert!(b.max.x.abs() < half && b.min.y.abs() < half, "{id}");
            for corner in [b.min, b.max] {
                let seen = pixel_of(&p, corner.as_vec3());
                assert!(
                    seen.cmpge(Vec2::ZERO).all() && seen.cmple(Vec2::from(VIEW)).all(),
                    "{id}: search box corner at {seen}"
                );
            }
        }
    }
}
