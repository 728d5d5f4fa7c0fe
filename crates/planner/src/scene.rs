//! The reach task's scene for the planner: validity is what the environment refuses (a tool
//! position outside the search box, a self-collision pair, the robot overlapping the obstacle's
//! box), and the goal configuration comes from IK at the target with the home orientation.

use collision::{CollisionModel, Placement};
use geometry::{Aabb, Obstacle};
use kinematics::glam::{DAffine3, DVec3};
use kinematics::{FrameRef, Geometry, IkConfig, JointKind, MAX_DOF, Robot, ik};
use robots::{EnvId, RobotPackage};
use thiserror::Error;

use crate::{Plan, PlanError, RrtConfig, Validity, motion_valid, rrt_connect};

/// Sampling range of a continuous joint (its limits are infinite).
const CONTINUOUS: [f64; 2] = [-std::f64::consts::PI, std::f64::consts::PI];

/// Certified steps shorter than this share of a motion count as blocked (a motion that grazes
/// a collider at a distance below what doubles can tell).
const MIN_ADVANCE: f64 = 1e-7;

/// Why a scene or a plan could not be made.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SceneError {
    /// The robot package has no such environment, or its colliders are unusable.
    #[error("{0}")]
    Setup(String),
    /// A joint vector of the wrong length or with non-finite values.
    #[error("bad joint vector: {0}")]
    Joints(String),
    /// IK did not reach the target (from the start and from home).
    #[error("IK found no configuration at the target {target:?}")]
    Unreachable {
        /// The target.
        target: [f64; 3],
    },
    /// The planner failed.
    #[error(transparent)]
    Plan(#[from] PlanError),
}

/// A robot, its collision model, the search box and an optional obstacle.
#[derive(Debug, Clone)]
pub struct ReachScene {
    robot: Robot,
    model: CollisionModel,
    search_box: Aabb,
    obstacle: Option<Obstacle>,
    home: Vec<f64>,
    orientation: DAffine3,
    bounds: Vec<[f64; 2]>,
    frames: [DAffine3; MAX_DOF],
    placement: Placement,
    /// How far things can move per unit of each joint's motion (conservative advancement's
    /// bounds); `None` when a collider has no finite extent (then motions are sampled).
    sweep: Option<Sweep>,
    /// The tool position of the last state [`ReachScene::is_valid`] placed.
    tool_at_last_check: DVec3,
}

/// Per unit of each joint's motion, an upper bound on how far (m) a point can move: for each
/// collider (against the obstacle), for each self-collision pair (one collider relative to the
/// other: only the joints between them count, those before move both rigidly), and for the tool
/// point (against the search box's faces). A revolute joint moves a point by at most its
/// distance from the joint's centre, bounded by the offsets of the joints after it, prismatic
/// travel, and the collider's offset and extent; a prismatic joint moves it by 1 m per metre.
#[derive(Debug, Clone)]
struct Sweep {
    /// `[collider][joint]`.
    colliders: Vec<Vec<f64>>,
    /// `[pair][joint]`, in the model's pair order.
    pairs: Vec<Vec<f64>>,
    /// `[joint]`.
    tool: Vec<f64>,
}

impl Sweep {
    fn new(robot: &Robot, pairs: &[(usize, usize)]) -> Option<Self> {
        let joints = robot.joints();
        let n = joints.len();
        // `link[i]`: the longest the rigid link after joint `i` can be, centre to next centre.
        let offset = |i: usize| -> f64 {
            let j = &joints[i];
            let travel = if j.kind() == JointKind::Prismatic {
                let l = j.limits();
                l.lower.abs().max(l.upper.abs())
            } else {
                0.0
            };
            j.origin().translation.length() + travel
        };
        // Distance bound from joint `j`'s centre to a point at `extent` from frame `k`'s origin.
        let reach = |j: usize, k: usize, extent: f64| -> f64 {
            ((j + 1)..=k).map(offset).sum::<f64>() + extent
        };
        let weight = |j: usize, k: usize, extent: f64| -> f64 {
            match joints[j].kind() {
                JointKind::Revolute => reach(j, k, extent),
                JointKind::Prismatic => 1.0,
            }
        };
        let mut depth = Vec::new();
        let mut colliders = Vec::new();
        for c in robot.colliders() {
            let extent = match &c.geometry {
                Geometry::Box { size } => 0.5 * size.length(),
                Geometry::Cylinder { radius, length } => radius.hypot(0.5 * length),
                Geometry::Capsule { radius, length } => radius + 0.5 * length,
                Geometry::Sphere { radius } => *radius,
                Geometry::Mesh { .. } => return None,
            } + c.offset.translation.length();
            let d = match c.frame {
                FrameRef::World | FrameRef::Base => None,
                FrameRef::Joint(k) => Some(k.min(n.saturating_sub(1))),
            };
            depth.push((d, extent));
            colliders.push(
                (0..n)
                    .map(|j| match d {
                        Some(k) if j <= k => weight(j, k, extent),
                        _ => 0.0,
                    })
                    .collect::<Vec<f64>>(),
            );
        }
        let pairs = pairs
            .iter()
            .map(|&(a, b)| {
                let (da, db) = (depth.get(a)?.0, depth.get(b)?.0);
                // The deeper collider moves relative to the other by the joints between them.
                let (shallow, (deep, extent)) =
                    if da.map_or(-1, |k| k as i64) <= db.map_or(-1, |k| k as i64) {
                        (da, depth[b])
                    } else {
                        (db, depth[a])
                    };
                Some(
                    (0..n)
                        .map(|j| match deep {
                            Some(k) if j <= k && shallow.is_none_or(|s| j > s) => {
                                weight(j, k, extent)
                            }
                            _ => 0.0,
                        })
                        .collect(),
                )
            })
            .collect::<Option<Vec<Vec<f64>>>>()?;
        let tool_extent = robot.tool().translation.length();
        let tool = (0..n).map(|j| weight(j, n - 1, tool_extent)).collect();
        let all_finite = colliders
            .iter()
            .chain(&pairs)
            .flatten()
            .all(|w| w.is_finite());
        all_finite.then_some(Self {
            colliders,
            pairs,
            tool,
        })
    }
}

/// `Σ w_j |u_j|`: how far a point moves along the motion `u` (per unit of its parameter).
fn rate(weights: &[f64], u: &[f64]) -> f64 {
    weights.iter().zip(u).map(|(w, d)| w * d.abs()).sum()
}

impl ReachScene {
    /// The scene of `package`'s environment `env` (its fixed obstacle, if any).
    ///
    /// # Errors
    /// [`SceneError::Setup`] for an unknown environment or unusable colliders.
    pub fn new(package: &RobotPackage, env: EnvId) -> Result<Self, SceneError> {
        let spec = package
            .spec
            .env(env)
            .map_err(|e| SceneError::Setup(e.to_string()))?;
        let robot = package.robot.clone();
        let model = CollisionModel::new(&robot, &package.spec.self_pairs)
            .map_err(|e| SceneError::Setup(e.to_string()))?;
        let home_pose = robot
            .ee_pose(&spec.home)
            .map_err(|e| SceneError::Setup(e.to_string()))?;
        let bounds = robot
            .limits()
            .map(|l| {
                if l.lower.is_finite() && l.upper.is_finite() {
                    [l.lower, l.upper]
                } else {
                    CONTINUOUS
                }
            })
            .collect();
        let sweep = Sweep::new(&robot, model.self_pairs());
        Ok(Self {
            sweep,
            tool_at_last_check: home_pose.translation,
            model,
            search_box: spec.search_box,
            obstacle: spec.obstacle,
            home: spec.home.clone(),
            orientation: DAffine3::from_mat3(home_pose.matrix3),
            bounds,
            frames: [DAffine3::IDENTITY; MAX_DOF],
            placement: Placement::default(),
            robot,
        })
    }

    /// The same scene with `obstacle` (E3's drawn sphere, a dragged one) or none.
    pub fn with_obstacle(mut self, obstacle: Option<Obstacle>) -> Self {
        self.obstacle = obstacle;
        self
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The environment's home configuration.
    pub fn home(&self) -> &[f64] {
        &self.home
    }

    /// The joint box the planner samples (the limits; ±π for continuous joints).
    pub fn bounds(&self) -> &[[f64; 2]] {
        &self.bounds
    }

    /// Whether the robot may stand at `q`: joints within limits, the tool inside the search box,
    /// no self-collision pair touching, no collider overlapping the obstacle's box. Bad input
    /// (wrong length, NaN) is invalid.
    pub fn is_valid(&mut self, q: &[f64]) -> bool {
        if !self.robot.within_limits(q) {
            return false;
        }
        let Ok(ee) = self.robot.frames_into(q, &mut self.frames) else {
            return false;
        };
        self.tool_at_last_check = ee.translation;
        if !self.search_box.contains(ee.translation) {
            return false;
        }
        let dof = self.robot.dof();
        if self
            .model
            .place_frames(&self.robot.base(), &self.frames[..dof], &mut self.placement)
            .is_err()
        {
            return false;
        }
        if self.model.self_collision(&self.placement).unwrap_or(true) {
            return false;
        }
        match &self.obstacle {
            Some(o) => !self
                .model
                .obstacle_collision(&self.placement, &o.aabb())
                .unwrap_or(true),
            None => true,
        }
    }

    /// How far along the motion `u` (a joint displacement per unit of the motion's parameter)
    /// the robot may go from `q` with nothing becoming invalid: the smallest, over every collider
    /// against the obstacle's box, every self-collision pair and the tool against the search
    /// box's faces, of that gap divided by how fast it can close ([`Sweep`]). `None` where `q`
    /// is invalid.
    fn safe_advance(&mut self, q: &[f64], u: &[f64], sweep: &Sweep) -> Option<f64> {
        if !self.is_valid(q) {
            return None;
        }
        let mut advance = f64::INFINITY;
        let mut limit = |gap: f64, weights: &[f64]| {
            let r = rate(weights, u);
            if r > 0.0 {
                advance = advance.min(gap / r);
            }
        };
        let tool = self.tool_at_last_check;
        let (lo, hi) = (self.search_box.min, self.search_box.max);
        limit(
            (tool - lo).min_element().min((hi - tool).min_element()),
            &sweep.tool,
        );
        for (k, &(i, j)) in self.model.self_pairs().iter().enumerate() {
            limit(
                self.model.signed_gap(&self.placement, i, j)?,
                &sweep.pairs[k],
            );
        }
        if let Some(o) = &self.obstacle {
            let aabb = o.aabb();
            for (i, weights) in sweep.colliders.iter().enumerate() {
                limit(self.model.obstacle_gap(&self.placement, i, &aabb)?, weights);
            }
        }
        (advance > 0.0).then_some(advance)
    }

    /// The smallest distance from the robot at `q` to the obstacle's box (0 on contact; `None`
    /// without an obstacle or for bad joints).
    pub fn clearance(&mut self, q: &[f64]) -> Option<f64> {
        let o = self.obstacle?;
        self.robot.frames_into(q, &mut self.frames).ok()?;
        let dof = self.robot.dof();
        self.model
            .place_frames(&self.robot.base(), &self.frames[..dof], &mut self.placement)
            .ok()?;
        Some(self.model.clearance(&self.placement, &o.aabb()).ok()??.0)
    }

    /// Along `path` at states at most `resolution` apart: the tool's path length (m) and the
    /// smallest clearance to the obstacle (`INFINITY` without one).
    ///
    /// # Errors
    /// [`SceneError::Joints`] for a bad joint vector.
    pub fn measure(
        &mut self,
        path: &[Vec<f64>],
        resolution: f64,
    ) -> Result<(f64, f64), SceneError> {
        let mut length = 0.0;
        let mut clearance = f64::INFINITY;
        let Some(first) = path.first() else {
            return Ok((0.0, clearance));
        };
        let mut tool = self.tool(first)?;
        clearance = clearance.min(self.clearance(first).unwrap_or(f64::INFINITY));
        for w in path.windows(2) {
            let d: f64 = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt();
            let steps = (d / resolution).ceil().max(1.0) as usize;
            for k in 1..=steps {
                let t = k as f64 / steps as f64;
                let q: Vec<f64> = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|(a, b)| a + (b - a) * t)
                    .collect();
                let p = self.tool(&q)?;
                length += (p - tool).length();
                tool = p;
                clearance = clearance.min(self.clearance(&q).unwrap_or(f64::INFINITY));
            }
        }
        Ok((length, clearance))
    }

    /// The tool position at `q`.
    ///
    /// # Errors
    /// [`SceneError::Joints`] for a bad joint vector.
    pub fn tool(&self, q: &[f64]) -> Result<DVec3, SceneError> {
        Ok(self
            .robot
            .ee_pose(q)
            .map_err(|e| SceneError::Joints(e.to_string()))?
            .translation)
    }

    /// A configuration with the tool at `target` and the home orientation, by IK from `from`
    /// (then from home, if that fails).
    ///
    /// # Errors
    /// [`SceneError::Unreachable`] when neither start converges.
    pub fn goal_for(&self, target: DVec3, from: &[f64]) -> Result<Vec<f64>, SceneError> {
        let pose = DAffine3 {
            matrix3: self.orientation.matrix3,
            translation: target,
        };
        for start in [from, &self.home] {
            if let Ok(s) = ik::solve(&self.robot, &pose, start, &IkConfig::default())
                && s.converged
                && self.robot.within_limits(&s.theta)
            {
                return Ok(s.theta);
            }
        }
        Err(SceneError::Unreachable {
            target: target.to_array(),
        })
    }

    /// Plans from `start` to a configuration with the tool at `target`.
    ///
    /// # Errors
    /// [`SceneError::Unreachable`] from IK, [`SceneError::Plan`] from the planner (an invalid
    /// goal, e.g. inside the obstacle, or no path within the samples).
    pub fn plan(
        &mut self,
        start: &[f64],
        target: DVec3,
        config: &RrtConfig,
        seed: u64,
    ) -> Result<Plan, SceneError> {
        if start.len() != self.robot.dof() || start.iter().any(|v| !v.is_finite()) {
            return Err(SceneError::Joints(format!(
                "{} values for {} joints, all finite",
                start.len(),
                self.robot.dof()
            )));
        }
        let goal = self.goal_for(target, start)?;
        let bounds = self.bounds.clone();
        Ok(rrt_connect(start, &goal, &bounds, self, config, seed)?)
    }
}

impl Validity for ReachScene {
    fn is_valid(&mut self, q: &[f64]) -> bool {
        ReachScene::is_valid(self, q)
    }

    /// Conservative advancement: at each state every gap (collider to obstacle, self pair, tool
    /// to the search box's faces) closes at most as fast as its [`Sweep`] bound says, so the
    /// motion may advance by the smallest gap over its rate without a check in between.
    /// Certified for the whole motion, not only at sampled states; a robot with mesh colliders
    /// falls back to sampling.
    fn motion_valid(&mut self, a: &[f64], b: &[f64], resolution: f64) -> bool {
        let Some(sweep) = self.sweep.take() else {
            return motion_valid(a, b, resolution, &mut |q| ReachScene::is_valid(self, q));
        };
        let valid = self.certified(a, b, &sweep);
        self.sweep = Some(sweep);
        valid
    }
}

impl ReachScene {
    /// Conservative advancement along `a → b` (see [`Validity::motion_valid`]).
    fn certified(&mut self, a: &[f64], b: &[f64], sweep: &Sweep) -> bool {
        let u: Vec<f64> = a.iter().zip(b).map(|(x, y)| y - x).collect();
        let mut q = a.to_vec();
        let mut t = 0.0;
        loop {
            for ((q, x), d) in q.iter_mut().zip(a).zip(&u) {
                *q = x + d * t;
            }
            let Some(advance) = self.safe_advance(&q, &u, sweep) else {
                return false;
            };
            if t >= 1.0 {
                return true;
            }
            if advance < MIN_ADVANCE {
                return false;
            }
            t = (t + advance).min(1.0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::Xoshiro256PlusPlus;
    use rand::{RngExt as _, SeedableRng as _};
    use wasm_bindgen_test::wasm_bindgen_test;

    fn random_in(b: &Aabb, rng: &mut Xoshiro256PlusPlus) -> DVec3 {
        DVec3::new(
            rng.random_range(b.min.x..=b.max.x),
            rng.random_range(b.min.y..=b.max.y),
            rng.random_range(b.min.z..=b.max.z),
        )
    }

    /// Every robot: paths in free space (E1) to seeded targets, whose interpolated states are
    /// all valid at a resolution ten times finer than planned.
    #[wasm_bindgen_test(unsupported = test)]
    fn plans_valid_paths_for_every_robot_in_free_space() {
        let config = RrtConfig::default();
        for id in robots::BUILTIN {
            let package = robots::builtin(id).unwrap();
            let spec = package.spec.env(EnvId::E1).unwrap().clone();
            let mut scene = ReachScene::new(&package, EnvId::E1).unwrap();
            assert!(scene.is_valid(&spec.home), "{id}: home invalid");
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
            let mut planned = 0;
            for k in 0..8 {
                let target = random_in(&spec.target_box, &mut rng);
                let home = spec.home.clone();
                let plan = match scene.plan(&home, target, &config, k) {
                    Ok(p) => p,
                    // A target IK cannot reach with the home orientation, or whose solution
                    // leaves the search box: the policy's env would not reach it either.
                    Err(
                        SceneError::Unreachable { .. } | SceneError::Plan(PlanError::InvalidGoal),
                    ) => continue,
                    Err(e) => panic!("{id} target {k}: {e}"),
                };
                planned += 1;
                let last = plan.path.last().unwrap();
                assert!((scene.tool(last).unwrap() - target).length() < 1e-3, "{id}");
                for w in plan.path.windows(2) {
                    let mut check = |q: &[f64]| scene.is_valid(q);
                    assert!(
                        motion_valid(&w[0], &w[1], config.resolution / 10.0, &mut check),
                        "{id} target {k}: an interpolated state collides"
                    );
                }
            }
            assert!(planned >= 6, "{id}: only {planned} of 8 targets planned");
        }
    }

    /// With the E2 obstacle: a target inside it has no valid goal (a typed error), others plan
    /// around it, and the same seed gives the same path.
    #[wasm_bindgen_test(unsupported = test)]
    fn the_obstacle_is_avoided_and_a_goal_inside_it_fails_cleanly() {
        let package = robots::builtin("ur3").unwrap();
        let spec = package.spec.env(EnvId::E2).unwrap().clone();
        let obstacle = spec.obstacle.unwrap();
        let mut scene = ReachScene::new(&package, EnvId::E2).unwrap();
        let inside = scene.plan(&spec.home, obstacle.centre, &RrtConfig::default(), 0);
        assert!(
            matches!(
                inside,
                Err(SceneError::Plan(PlanError::InvalidGoal) | SceneError::Unreachable { .. })
            ),
            "{inside:?}"
        );
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(8);
        let mut planned = 0;
        for k in 0..6 {
            let target = random_in(&spec.target_box, &mut rng);
            if let Ok(plan) = scene.plan(&spec.home, target, &RrtConfig::default(), k) {
                planned += 1;
                let again = scene
                    .plan(&spec.home, target, &RrtConfig::default(), k)
                    .unwrap();
                assert_eq!(plan, again, "same seed, same path");
                // Every interpolated state, ten times finer than planned, clears the obstacle.
                for w in plan.path.windows(2) {
                    let mut check = |q: &[f64]| scene.is_valid(q);
                    assert!(motion_valid(&w[0], &w[1], 0.002, &mut check));
                }
            }
        }
        assert!(planned >= 4, "only {planned} of 6 planned");
        assert!(matches!(
            scene.plan(&[0.0; 2], obstacle.centre, &RrtConfig::default(), 0),
            Err(SceneError::Joints(_))
        ));
    }

    /// The same seed gives the same path on every target: a fingerprint of one E2 plan's bits,
    /// recorded natively, checked natively and in wasm (libm's transcendentals and IEEE
    /// arithmetic give the same bits).
    #[wasm_bindgen_test(unsupported = test)]
    fn the_same_seed_gives_the_same_path_bits_on_every_target() {
        let package = robots::builtin("ur3").unwrap();
        let spec = package.spec.env(EnvId::E2).unwrap().clone();
        let mut scene = ReachScene::new(&package, EnvId::E2).unwrap();
        // Low and to the side: the straight motion from home meets the obstacle, RRT goes round.
        let target = DVec3::new(0.387, 0.056, 0.050);
        let plan = scene
            .plan(&spec.home, target, &RrtConfig::default(), 5)
            .unwrap();
        assert!(plan.samples > 0, "{plan:?}");
        // FNV-1a over every waypoint's f64 bits.
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in plan.path.iter().flatten() {
            for b in v.to_bits().to_le_bytes() {
                h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
            }
        }
        assert_eq!(
            (plan.path.len(), plan.samples, h),
            (3, 4, 13_240_032_694_312_581_609),
            "fingerprint"
        );
    }
}
