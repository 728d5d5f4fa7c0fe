//! Levenberg–Marquardt inverse kinematics, as the paper's code (RoLE
//! `Inverse_Kinematics_Numerical`, method `'Levenberg-Marquardt'`) runs it.
//!
//! The path from the current tool pose to the target is split into waypoints (`t = 0, ¼, ½, ¾,
//! 1` by default: position by linear interpolation, orientation by slerp). At each waypoint the
//! solver iterates Sugihara's damped update
//!
//! ```text
//! e  = [p_d − p ; α(R_d R_cᵀ)]      E = ½ eᵀe
//! Δθ = (JᵀJ + (E + 1e-4)·I)⁻¹ Jᵀ e
//! ```
//!
//! until `E < 1e-30` (round-off in f64), at most 100 times; a joint that leaves its limits after
//! an update goes back to its previous value. A waypoint that does not converge ends the solve:
//! the result is then the iterate after the last update, reported with `converged == false`.
//! After the loop the last Jacobian is tested for a near singularity (a singular value within
//! `1e-10` of zero).

use glam::{DAffine3, DVec3};

use crate::linalg::{NormalEquations, min_singular_value_at_most};
use crate::rotation::{self, Quat};
use crate::{KinematicsError, MAX_DOF, Robot};

/// How waypoint orientations are interpolated (serialised as `paper` / `shortest`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SlerpMode {
    /// The paper's `(q1 q0⁻¹)^t q0` with no hemisphere check. When the start and target
    /// quaternions (as RoLE's Shepperd method signs them) have a negative dot product, the
    /// waypoints go the long way round and the solve usually fails at the second waypoint: most
    /// UR3 failures in the paper's IK are of this kind. The default, for fidelity.
    #[default]
    Paper,
    /// Flip the start quaternion into the target's hemisphere first: the short way round.
    #[serde(rename = "shortest")]
    ShortestPath,
}

/// Solver settings. [`IkConfig::default`] is the paper's: 5 waypoints, 100 iterations each,
/// tolerance 1e-30 on `½|e|²`, damping bias 1e-4, paper slerp, singular-value threshold 1e-10.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkConfig {
    /// Number of interpolation waypoints (`int(1 / delta_time)` in the paper's code; 1 means
    /// "solve for the target directly").
    pub waypoints: usize,
    /// Updates allowed per waypoint.
    pub max_iterations: usize,
    /// A waypoint is reached when `½|e|² <` this.
    pub tolerance: f64,
    /// γ in `W_n = (E + γ)·I`.
    pub damping_bias: f64,
    /// Orientation interpolation.
    pub slerp: SlerpMode,
    /// A singular value at or below this marks the result as near-singular.
    pub singular_threshold: f64,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            waypoints: 5,
            max_iterations: 100,
            tolerance: 1e-30,
            damping_bias: 1e-4,
            slerp: SlerpMode::Paper,
            singular_threshold: 1e-10,
        }
    }
}

impl IkConfig {
    /// The paper's settings with shortest-path slerp.
    pub fn shortest_path() -> Self {
        Self {
            slerp: SlerpMode::ShortestPath,
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<(), KinematicsError> {
        let reason = if self.waypoints == 0 {
            "waypoints must be at least 1"
        } else if self.max_iterations == 0 {
            "max_iterations must be at least 1"
        } else if !(self.tolerance >= 0.0 && self.tolerance.is_finite()) {
            "tolerance must be finite and non-negative"
        } else if !(self.damping_bias > 0.0 && self.damping_bias.is_finite()) {
            "damping_bias must be finite and positive"
        } else if !(self.singular_threshold >= 0.0 && self.singular_threshold.is_finite()) {
            "singular_threshold must be finite and non-negative"
        } else {
            return Ok(());
        };
        Err(KinematicsError::InvalidConfig { reason })
    }
}

/// The result of a solve: the final iterate and its verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Final joint values (the iterate after the last update when not converged).
    pub theta: Vec<f64>,
    /// World pose of the tool at `theta`.
    pub ee: DAffine3,
    /// Every waypoint reached the tolerance (RoLE's `successful`). Says nothing about
    /// singularity or collisions.
    pub converged: bool,
    /// RoLE's `iteration`: per waypoint tried, the loop index at exit (k updates → k; a waypoint
    /// that fails adds `max_iterations − 1`).
    pub iterations: u32,
    /// Error evaluations (= Jacobians computed).
    pub evaluations: u32,
    /// Waypoints that reached the tolerance.
    pub waypoints_reached: usize,
    /// The last `E = ½|e|²` evaluated.
    pub quadratic_error: f64,
    /// `|p_target − p(θ)|`.
    pub position_error: f64,
    /// Quaternion distance `min(|q_t − q|, |q_t + q|)` between target and result.
    pub orientation_error: f64,
    /// The smallest singular value of the last Jacobian is at most `singular_threshold` (the
    /// paper's `np.isclose(S, 0, atol=1e-10)` on the SVD of `J`).
    pub near_singular: bool,
}

/// Solves for joint values that put the tool at `target`, starting from `theta0`.
///
/// # Errors
/// A refused call: wrong length or non-finite `theta0`, `theta0` outside the limits, a
/// non-finite target, or unusable settings. Non-convergence is *not* an error.
pub fn solve(
    robot: &Robot,
    target: &DAffine3,
    theta0: &[f64],
    config: &IkConfig,
) -> Result<IkSolution, KinematicsError> {
    let mut frames = [DAffine3::IDENTITY; MAX_DOF];
    solve_with_frames(robot, target, theta0, config, &mut frames)
}

/// [`solve`], also writing the world poses of the joint frames at the result into
/// `frames[..dof]` (the solver has them anyway; callers that place colliders or need the Jacobian
/// at the result save a forward-kinematics pass).
///
/// # Errors
/// As [`solve`], and [`KinematicsError::DimensionMismatch`] when `frames` is shorter than the
/// robot's dof.
pub fn solve_with_frames(
    robot: &Robot,
    target: &DAffine3,
    theta0: &[f64],
    config: &IkConfig,
    frames: &mut [DAffine3],
) -> Result<IkSolution, KinematicsError> {
    if frames.len() < robot.dof() {
        return Err(KinematicsError::DimensionMismatch {
            expected: robot.dof(),
            got: frames.len(),
        });
    }
    config.validate()?;
    robot.check_joint_vector(theta0)?;
    for (joint, &value) in robot.joints().iter().zip(theta0) {
        if !joint.limits().contains(value) {
            return Err(KinematicsError::StartOutOfLimits {
                joint: joint.name().to_owned(),
                value,
                lower: joint.limits().lower,
                upper: joint.limits().upper,
            });
        }
    }
    let target_values = target.matrix3.to_cols_array();
    if !target_values.iter().all(|v| v.is_finite()) || !target.translation.is_finite() {
        return Err(KinematicsError::NonFiniteTarget);
    }

    let n = robot.dof();
    let limits: [_; MAX_DOF] = core::array::from_fn(|i| robot.joints.get(i).map(|j| j.limits));
    let mut q = [0.0; MAX_DOF];
    q[..n].copy_from_slice(theta0);
    let mut q_prev = q;
    let mut ee = robot.frames_unchecked(&q[..n], frames);

    let p0 = ee.translation;
    let p1 = target.translation;
    let q0: Quat = rotation::quat_from_matrix(&ee.matrix3);
    let q1: Quat = rotation::quat_from_matrix(&target.matrix3);

    let mut jacobian = robot.jacobian_from_frames(&frames[..n], &ee)?;
    // Whether `jacobian` belongs to the current iterate.
    let mut jacobian_current = true;
    let mut converged = true;
    let mut iterations = 0u32;
    let mut evaluations = 0u32;
    let mut waypoints_reached = 0usize;
    let mut quadratic_error = f64::INFINITY;
    let mut dq = [0.0; MAX_DOF];
    let mut normal = NormalEquations::new();

    'waypoints: for w in 0..config.waypoints {
        // numpy.linspace(0, 1, n): i · (1 / (n − 1)), the last one exactly 1.
        let t = if config.waypoints == 1 || w + 1 == config.waypoints {
            1.0
        } else {
            w as f64 * (1.0 / (config.waypoints - 1) as f64)
        };
        let p_t: DVec3 = p0 * (1.0 - t) + p1 * t;
        let q_t = match config.slerp {
            SlerpMode::Paper => rotation::slerp_paper(&q0, &q1, t),
            SlerpMode::ShortestPath => rotation::slerp_shortest(&q0, &q1, t),
        };
        let r_t = rotation::matrix_from_quat(&q_t);

        let mut reached = false;
        let mut exit_index = 0;
        for it in 0..config.max_iterations {
            exit_index = it;
            let dp = p_t - ee.translation;
            let dr = rotation::angle_axis_error(&r_t, &ee.matrix3);
            let e = [dp.x, dp.y, dp.z, dr.x, dr.y, dr.z];
            quadratic_error = 0.5 * e.iter().map(|v| v * v).sum::<f64>();
            evaluations += 1;
            if quadratic_error < config.tolerance {
                reached = true;
                jacobian_current = false;
                break;
            }
            // The paper's code computes J at every evaluation; only the ones used by an update
            // (and the last one, for the singularity test) matter, so J is computed here.
            robot.jacobian_into(&frames[..n], &ee, &mut jacobian);
            jacobian_current = true;
            let lambda = quadratic_error + config.damping_bias;
            if normal
                .solve(jacobian.columns(), &e, lambda, &mut dq)
                .is_none()
            {
                break;
            }
            for i in 0..n {
                let candidate = q[i] + dq[i];
                // A joint that leaves its range reverts to its last valid value.
                if limits[i].is_some_and(|l| l.contains(candidate)) {
                    q[i] = candidate;
                    q_prev[i] = candidate;
                } else {
                    q[i] = q_prev[i];
                }
            }
            ee = robot.frames_unchecked(&q[..n], frames);
        }
        iterations += exit_index as u32;
        if !reached {
            converged = false;
            break 'waypoints;
        }
        waypoints_reached += 1;
    }

    // The singularity test uses the Jacobian of the last evaluation, as the paper's code does:
    // at the final iterate when it converged, before the last update when it failed.
    if !jacobian_current {
        robot.jacobian_into(&frames[..n], &ee, &mut jacobian);
    }
    let near_singular = min_singular_value_at_most(jacobian.columns(), config.singular_threshold);
    Ok(IkSolution {
        theta: q[..n].to_vec(),
        ee,
        converged,
        iterations,
        evaluations,
        waypoints_reached,
        quadratic_error,
        position_error: (target.translation - ee.translation).length(),
        orientation_error: rotation::distance(&q1, &rotation::quat_from_matrix(&ee.matrix3)),
        near_singular,
    })
}
