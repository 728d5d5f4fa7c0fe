//! The arm: joints, the IK command, the joint trajectory of each move, and collision checks
//! against a set of obstacle boxes. It knows nothing of targets, rewards or episodes.

use collision::{CollisionModel, Placement};
use geometry::Aabb;
use kinematics::glam::{DAffine3, DMat3, DVec3};
use kinematics::trajectory::{Profile, Timing};
use kinematics::{IkConfig, MAX_DOF, Robot, ik, rotation};

use crate::{Cause, CommandVerdict, EnvError, ReachConfig};

/// The joint motion of the last step: from where to where (the trajectory between them is the
/// arm's profile and timing; [`Arm::move_sample`] evaluates it).
#[derive(Debug, Clone, PartialEq)]
pub struct Move {
    /// Joints before the move.
    pub from: Vec<f64>,
    /// Joints after it (the IK result).
    pub to: Vec<f64>,
}

/// The arm part of the reach environment.
#[derive(Debug, Clone)]
pub struct Arm {
    robot: Robot,
    model: CollisionModel,
    ik: IkConfig,
    profile: Profile,
    timing: Timing,
    swept_check: bool,
    keep_state_on_rejection: bool,
    /// The IK target orientation (the home orientation, as the paper builds it).
    target_rotation: DMat3,
    /// The home tool coordinate (f64) on each axis commands hold fixed (a planar arm's plane).
    fixed: [Option<f64>; 3],
    /// `(s[N−1] − s[N−2]) / dt` of the profile for a unit move.
    velocity_gain: f64,
    q: Vec<f64>,
    p: [f32; 3],
    v: [f32; 3],
    frames: Vec<DAffine3>,
    placement: Placement,
    last_move: Option<Move>,
}

/// The IK target orientation exactly as the paper's env builds it each step: the home
/// quaternion `q_0` held in float32, turned into a matrix in float32 arithmetic (RoLE's
/// unnormalised "homogeneous" form), stored as float32.
pub fn paper_target_rotation(q: [f32; 4]) -> DMat3 {
    let [w, x, y, z] = q;
    let (w2, x2, y2, z2) = (w * w, x * x, y * y, z * z);
    let c = |v: f32| f64::from(v);
    DMat3::from_cols(
        DVec3::new(
            c(w2 + x2 - y2 - z2),
            c(2.0 * w * z + 2.0 * x * y),
            c(-2.0 * w * y + 2.0 * x * z),
        ),
        DVec3::new(
            c(-2.0 * w * z + 2.0 * x * y),
            c(w2 - x2 + y2 - z2),
            c(2.0 * w * x + 2.0 * y * z),
        ),
        DVec3::new(
            c(2.0 * w * y + 2.0 * x * z),
            c(-2.0 * w * x + 2.0 * y * z),
            c(w2 - x2 - y2 + z2),
        ),
    )
}

pub(crate) fn f32x3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

pub(crate) fn f64x3(v: [f32; 3]) -> DVec3 {
    DVec3::new(f64::from(v[0]), f64::from(v[1]), f64::from(v[2]))
}

impl Arm {
    /// An arm at `home`, holding the home tool orientation in every IK command.
    ///
    /// # Errors
    /// Unsupported colliders, a bad pair, an unusable timing, `home` unusable for the robot.
    pub fn new(
        robot: Robot,
        self_pairs: &[(usize, usize)],
        config: &ReachConfig,
        home: &[f64],
    ) -> Result<Self, EnvError> {
        let model = CollisionModel::new(&robot, self_pairs)?;
        let timing = config.timing;
        if !(timing.duration.is_finite() && timing.duration > 0.0 && timing.rate_hz.is_finite())
            || timing.samples() < 2
        {
            return Err(EnvError::InvalidConfig {
                field: "timing",
                reason: "needs a positive duration and at least two samples",
            });
        }
        let home_pose = robot.ee_pose(home)?;
        let q0 = rotation::quat_from_matrix(&home_pose.matrix3).map(|v| v as f32);
        let n = timing.samples();
        let (t_last, t_prev) = (timing.time(n - 1), timing.time(n - 2));
        let velocity_gain = (config.profile.position(0.0, 1.0, t_last, timing.duration)
            - config.profile.position(0.0, 1.0, t_prev, timing.duration))
            / timing.dt();
        let dof = robot.dof();
        let mut arm = Self {
            model,
            ik: config.ik,
            profile: config.profile,
            timing,
            swept_check: config.swept_collision_check,
            keep_state_on_rejection: config.keep_state_on_rejection,
            target_rotation: paper_target_rotation(q0),
            fixed: [None; 3],
            velocity_gain,
            q: home.to_vec(),
            p: f32x3(home_pose.translation),
            v: [0.0; 3],
            frames: vec![DAffine3::IDENTITY; dof],
            placement: Placement::default(),
            last_move: None,
            robot,
        };
        arm.go_to(home)?;
        Ok(arm)
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The collision model.
    pub fn collision_model(&self) -> &CollisionModel {
        &self.model
    }
    /// Current joint values.
    pub fn joints(&self) -> &[f64] {
        &self.q
    }
    /// Current tool position (float32, as observed).
    pub fn achieved(&self) -> [f32; 3] {
        self.p
    }
    /// Current tool velocity (float32, as observed).
    pub fn velocity(&self) -> [f32; 3] {
        self.v
    }
    /// The profile of every move.
    pub fn profile(&self) -> Profile {
        self.profile
    }
    /// Duration and sampling of every move.
    pub fn timing(&self) -> Timing {
        self.timing
    }
    /// The joint motion of the last step (`None` after a reset, a restored state, or a step
    /// that did not move: a command outside the search box, a refusal that kept the state).
    pub fn last_move(&self) -> Option<&Move> {
        self.last_move.as_ref()
    }

    /// The joints at sample `i` (0 ..= samples − 1) of the last move, written to `out`;
    /// `false` when there is no last move, `i` is past the end or `out` has the wrong length.
    pub fn move_sample(&self, i: usize, out: &mut [f64]) -> bool {
        self.last_move
            .as_ref()
            .is_some_and(|m| self.sample_of(m, i, out))
    }

    /// The joints at sample `i` of move `m` (a recorded step's [`Move`], say, replayed later)
    /// under this arm's profile and timing, written to `out`; `false` when `i` is past the end
    /// or `out` has the wrong length.
    pub fn sample_of(&self, m: &Move, i: usize, out: &mut [f64]) -> bool {
        if i >= self.timing.samples() || out.len() != m.from.len() || m.to.len() != m.from.len() {
            return false;
        }
        if i + 1 == self.timing.samples() {
            // The move ends exactly at the IK result (the profile's last sample is within
            // round-off of it).
            out.copy_from_slice(&m.to);
            return true;
        }
        let t = self.timing.time(i);
        for ((o, a), b) in out.iter_mut().zip(&m.from).zip(&m.to) {
            *o = self.profile.position(*a, *b, t, self.timing.duration);
        }
        true
    }

    /// Puts the arm at rest at `q` (reset).
    ///
    /// # Errors
    /// `q` unusable for the robot.
    pub fn go_to(&mut self, q: &[f64]) -> Result<(), EnvError> {
        let ee = self.robot.ee_pose(q)?;
        self.q.clear();
        self.q.extend_from_slice(q);
        self.p = f32x3(ee.translation);
        self.v = [0.0; 3];
        self.last_move = None;
        Ok(())
    }

    /// Restores joints and the observed position and velocity as they were recorded (the
    /// caller has checked them).
    pub(crate) fn restore(&mut self, q: &[f64], p: [f32; 3], v: [f32; 3]) {
        self.q.clear();
        self.q.extend_from_slice(q);
        self.p = p;
        self.v = v;
        self.last_move = None;
    }

    /// Whether the robot at joints `q` overlaps `obstacle` (its colliders against the box).
    ///
    /// # Errors
    /// `q` unusable for the robot.
    pub fn overlaps(&mut self, q: &[f64], obstacle: &Aabb) -> Result<bool, EnvError> {
        self.robot.frames_into(q, &mut self.frames)?;
        self.model
            .place_frames(&self.robot.base(), &self.frames, &mut self.placement)?;
        Ok(self.model.obstacle_collision(&self.placement, obstacle)?)
    }

    /// The smallest distance from the robot at joints `q` to `obstacle` (0 when touching or
    /// overlapping); `None` for a robot without colliders.
    ///
    /// # Errors
    /// `q` unusable for the robot.
    pub fn clearance(&mut self, q: &[f64], obstacle: &Aabb) -> Result<Option<f64>, EnvError> {
        self.robot.frames_into(q, &mut self.frames)?;
        self.model
            .place_frames(&self.robot.base(), &self.frames, &mut self.placement)?;
        Ok(self
            .model
            .clearance(&self.placement, obstacle)?
            .map(|(d, _)| d))
    }

    /// A step that commands nothing (the command left the search box): no motion, and the
    /// simulator is not stepped, so its reported velocity stays.
    pub fn stay(&mut self) {
        self.last_move = None;
    }

    /// Solves and checks one command from joints `q`, without moving. Returns the IK result and
    /// its verdict.
    ///
    /// # Errors
    /// `q` unusable for the robot.
    pub fn evaluate_command(
        &mut self,
        q: &[f64],
        command: [f32; 3],
        obstacles: &[Aabb],
    ) -> Result<(Vec<f64>, CommandVerdict), EnvError> {
        let (solution, verdict) = self.solve_command(q, command, obstacles)?;
        Ok((solution.theta, verdict))
    }

    /// [`Arm::evaluate_command`], keeping the solver's result (its tool pose) and leaving the
    /// joint frames at the result in `self.frames`.
    /// Holds the tool on `axes` at its home coordinate in every IK command (the spec's
    /// `fixed_axes`; call it on an arm at home, as [`Arm::new`] leaves it). The target is the
    /// home coordinate in f64, not the float32 command's: a planar arm's tool cannot leave its
    /// plane, and the float32 rounding of the plane's coordinate (≈ 1e-9 m) is a residual its
    /// IK could never remove under the paper's tolerance (`½|e|² < 1e-30`).
    ///
    /// # Errors
    /// The home pose cannot be computed.
    pub fn with_fixed_axes(mut self, axes: [bool; 3]) -> Result<Self, EnvError> {
        let home_tool = self.robot.ee_pose(&self.q)?.translation;
        self.fixed = core::array::from_fn(|a| axes[a].then_some(home_tool[a]));
        Ok(self)
    }

    fn solve_command(
        &mut self,
        q: &[f64],
        command: [f32; 3],
        obstacles: &[Aabb],
    ) -> Result<(ik::IkSolution, CommandVerdict), EnvError> {
        let mut translation = f64x3(command);
        for (a, fixed) in self.fixed.iter().enumerate() {
            if let Some(c) = fixed {
                translation[a] = *c;
            }
        }
        let target = DAffine3 {
            matrix3: self.target_rotation,
            translation,
        };
        let solution = ik::solve_with_frames(&self.robot, &target, q, &self.ik, &mut self.frames)?;
        self.model
            .place_frames(&self.robot.base(), &self.frames, &mut self.placement)?;
        let self_collision = self.model.self_collision(&self.placement)?;
        let passed = solution.converged && !solution.near_singular && !self_collision;
        let mut obstacle_collision = false;
        if passed {
            for o in obstacles {
                if self.model.obstacle_collision(&self.placement, o)? {
                    obstacle_collision = true;
                    break;
                }
            }
        }
        let verdict = CommandVerdict {
            converged: solution.converged,
            near_singular: solution.near_singular,
            self_collision,
            obstacle_collision,
            swept_collision: None,
            accepted: passed && !obstacle_collision,
            iterations: solution.iterations,
        };
        Ok((solution, verdict))
    }

    /// The first collision along the joint trajectory from `from` to `to`, if any.
    fn swept_collision(
        &mut self,
        from: &[f64],
        to: &[f64],
        obstacles: &[Aabb],
    ) -> Result<Option<Cause>, EnvError> {
        let timing = self.timing;
        let mut q = [0.0; MAX_DOF];
        let n = from.len();
        for i in 1..timing.samples() {
            let t = timing.time(i);
            for j in 0..n {
                q[j] = self.profile.position(from[j], to[j], t, timing.duration);
            }
            self.robot.frames_into(&q[..n], &mut self.frames)?;
            self.model
                .place_frames(&self.robot.base(), &self.frames, &mut self.placement)?;
            if self.model.self_collision(&self.placement)? {
                return Ok(Some(Cause::SelfCollision));
            }
            for o in obstacles {
                if self.model.obstacle_collision(&self.placement, o)? {
                    return Ok(Some(Cause::ObstacleCollision));
                }
            }
        }
        Ok(None)
    }

    /// Solves for `command` (a tool position inside the search box) from the current joints,
    /// checks the result (and, with the swept option, the trajectory) against self-collision
    /// and `obstacles`, and moves: to the IK result even when it was refused, as the paper's
    /// code does, unless `keep_state_on_rejection` is set.
    ///
    /// # Errors
    /// Only on a defect of the robot model.
    pub fn command(
        &mut self,
        command: [f32; 3],
        obstacles: &[Aabb],
    ) -> Result<CommandVerdict, EnvError> {
        let before = self.q.clone();
        let (solution, mut v) = self.solve_command(&before, command, obstacles)?;
        if v.accepted && self.swept_check {
            v.swept_collision = self.swept_collision(&before, &solution.theta, obstacles)?;
            v.accepted = v.swept_collision.is_none();
            // The swept check used the frame buffer; restore the result's frames.
            self.robot.frames_into(&solution.theta, &mut self.frames)?;
        }
        if v.accepted || !self.keep_state_on_rejection {
            // The solver left the result's joint frames in `self.frames`.
            let jacobian = self
                .robot
                .jacobian_from_frames(&self.frames, &solution.ee)?;
            let mut qd = [0.0; MAX_DOF];
            for ((d, t), b) in qd.iter_mut().zip(&solution.theta).zip(&before) {
                *d = self.velocity_gain * (t - b);
            }
            self.v = f32x3(jacobian.linear_velocity(&qd[..before.len()]));
            self.p = f32x3(solution.ee.translation);
            self.q.clone_from(&solution.theta);
            self.last_move = Some(Move {
                from: before,
                to: solution.theta,
            });
        } else {
            self.v = [0.0; 3];
            self.last_move = None;
        }
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use crate::{ReachConfig, ReachEnv};
    use robots::EnvId;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn the_last_move_is_readable_sample_by_sample() {
        let mut env = ReachEnv::builtin("ur3", ReachConfig::paper(EnvId::E1)).unwrap();
        env.reset(Some(1)).unwrap();
        assert!(env.last_move().is_none());
        let before = env.joints().to_vec();
        env.step(&[0.5, 0.0, 0.0]).unwrap();
        let m = env.last_move().cloned().unwrap();
        assert_eq!(m.from, before);
        assert_eq!(m.to, env.joints());
        let arm = env.arm();
        let n = arm.timing().samples();
        let mut q = vec![0.0; before.len()];
        assert!(arm.move_sample(0, &mut q));
        assert_eq!(q, m.from);
        assert!(arm.move_sample(n - 1, &mut q));
        assert_eq!(q, m.to);
        assert!(arm.move_sample(n / 2, &mut q));
        assert!(q.iter().zip(&m.from).any(|(a, b)| a != b));
        assert!(!arm.move_sample(n, &mut q));
        assert!(!arm.move_sample(0, &mut q[..1]));
        // A recorded move replays with the same samples.
        let mut replayed = vec![0.0; before.len()];
        for i in [0, 1, n / 2, n - 1] {
            assert!(arm.move_sample(i, &mut q) && arm.sample_of(&m, i, &mut replayed));
            assert_eq!(q, replayed);
        }
        assert!(!arm.sample_of(&m, n, &mut replayed));
        // A command outside the search box does not move.
        env.reset(Some(1)).unwrap();
        env.step(&[0.5, 0.0, 0.0]).unwrap();
        let mut out = env.clone();
        let mut k = 0;
        while !out.is_done() && k < 200 {
            out.step(&[0.0, 0.0, 1.0]).unwrap();
            k += 1;
        }
        assert!(out.last_move().is_none(), "left the box: no motion");
    }
}
