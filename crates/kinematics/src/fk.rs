//! Forward kinematics and the geometric Jacobian.

use glam::{DAffine3, DMat3, DVec3};

use crate::robot::{Axis, JointKind};
use crate::{FrameRef, KinematicsError, MAX_DOF, Robot};

/// World poses of a configuration: every joint frame (after its joint moved) and the tool.
#[derive(Debug, Clone, PartialEq)]
pub struct Frames {
    /// `joints[k]` = world pose of the frame after joint `k` (modified-DH frame `k + 1`).
    pub joints: Vec<DAffine3>,
    /// World pose of the tool (the last joint frame times the tool transform).
    pub ee: DAffine3,
    /// World pose of the base.
    pub base: DAffine3,
}

impl Frames {
    /// World pose of a frame reference; `None` for [`FrameRef::Joint`] past the joint frames held
    /// (a frame of another robot).
    pub fn get(&self, frame: FrameRef) -> Option<DAffine3> {
        match frame {
            FrameRef::World => Some(DAffine3::IDENTITY),
            FrameRef::Base => Some(self.base),
            FrameRef::Joint(k) => self.joints.get(k).copied(),
        }
    }
}

/// The 6 × n geometric Jacobian: column `k` = `[∂p/∂q_k ; ω_k]`, linear rows first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jacobian {
    pub(crate) dof: usize,
    pub(crate) cols: [[f64; 6]; MAX_DOF],
}

impl Jacobian {
    /// Number of columns (joints).
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Column `k`: `[v_x, v_y, v_z, ω_x, ω_y, ω_z]` per unit of joint `k`; `None` unless
    /// `k < dof`.
    pub fn column(&self, k: usize) -> Option<[f64; 6]> {
        self.columns().get(k).copied()
    }
    /// Entry at `row` (0..6) and `col` (0..dof); `None` outside.
    pub fn get(&self, row: usize, col: usize) -> Option<f64> {
        self.columns().get(col)?.get(row).copied()
    }
    /// The columns in use.
    pub fn columns(&self) -> &[[f64; 6]] {
        &self.cols[..self.dof]
    }
    /// Linear velocity of the tool for joint velocities `qd` (`J_P · q̇`).
    pub fn linear_velocity(&self, qd: &[f64]) -> DVec3 {
        let mut v = DVec3::ZERO;
        for (col, &w) in self.columns().iter().zip(qd) {
            v += DVec3::new(col[0], col[1], col[2]) * w;
        }
        v
    }
}

/// `m · R(axis, angle)`, exact for the ±z and ±x cases.
#[inline]
fn rotate(m: DMat3, axis: &Axis, angle: f64) -> DMat3 {
    match *axis {
        Axis::Z(sign) => {
            let (s, c) = crate::math::sin_cos(sign * angle);
            DMat3::from_cols(
                m.x_axis * c + m.y_axis * s,
                m.y_axis * c - m.x_axis * s,
                m.z_axis,
            )
        }
        Axis::X(sign) => {
            let (s, c) = crate::math::sin_cos(sign * angle);
            DMat3::from_cols(
                m.x_axis,
                m.y_axis * c + m.z_axis * s,
                m.z_axis * c - m.y_axis * s,
            )
        }
        Axis::General(a) => m * crate::math::axis_angle(a, angle),
    }
}

impl Robot {
    pub(crate) fn check_joint_vector(&self, q: &[f64]) -> Result<(), KinematicsError> {
        if q.len() != self.dof() {
            return Err(KinematicsError::DimensionMismatch {
                expected: self.dof(),
                got: q.len(),
            });
        }
        if let Some((index, &value)) = q.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(KinematicsError::NonFiniteJoint { index, value });
        }
        Ok(())
    }

    /// Joint frames into `out[..dof]`; returns the tool pose. No checks: `q.len() == dof`.
    #[inline]
    pub(crate) fn frames_unchecked(&self, q: &[f64], out: &mut [DAffine3]) -> DAffine3 {
        let mut t = self.base;
        for ((joint, &value), slot) in self.joints.iter().zip(q).zip(out.iter_mut()) {
            t *= joint.origin;
            match joint.kind {
                JointKind::Revolute => t.matrix3 = rotate(t.matrix3, &joint.axis, value),
                JointKind::Prismatic => {
                    t.translation += t.matrix3 * (joint.axis.vector() * value);
                }
            }
            *slot = t;
        }
        t * self.tool
    }

    /// The geometric Jacobian from joint frames and tool pose already computed (e.g. by
    /// [`Robot::frames_into`]), without recomputing FK.
    ///
    /// # Errors
    /// [`KinematicsError::DimensionMismatch`] when `frames` is shorter than the robot's dof.
    pub fn jacobian_from_frames(
        &self,
        frames: &[DAffine3],
        ee: &DAffine3,
    ) -> Result<Jacobian, KinematicsError> {
        if frames.len() < self.dof() {
            return Err(KinematicsError::DimensionMismatch {
                expected: self.dof(),
                got: frames.len(),
            });
        }
        let mut jacobian = Jacobian {
            dof: self.dof(),
            cols: [[0.0; 6]; MAX_DOF],
        };
        self.jacobian_into(&frames[..self.dof()], ee, &mut jacobian);
        Ok(jacobian)
    }

    /// Jacobian from frames already computed, written in place. No checks.
    #[inline]
    pub(crate) fn jacobian_into(
        &self,
        frames: &[DAffine3],
        ee: &DAffine3,
        jacobian: &mut Jacobian,
    ) {
        let p_ee = ee.translation;
        for ((joint, frame), col) in self.joints.iter().zip(frames).zip(jacobian.cols.iter_mut()) {
            let a = frame.matrix3 * joint.axis.vector();
            match joint.kind {
                JointKind::Revolute => {
                    let v = a.cross(p_ee - frame.translation);
                    *col = [v.x, v.y, v.z, a.x, a.y, a.z];
                }
                JointKind::Prismatic => {
                    *col = [a.x, a.y, a.z, 0.0, 0.0, 0.0];
                }
            }
        }
        jacobian.dof = self.dof();
    }

    /// World poses of every joint frame and of the tool for joint values `q`.
    ///
    /// # Errors
    /// [`KinematicsError::DimensionMismatch`] or [`KinematicsError::NonFiniteJoint`].
    pub fn forward_kinematics(&self, q: &[f64]) -> Result<Frames, KinematicsError> {
        self.check_joint_vector(q)?;
        let mut joints = vec![DAffine3::IDENTITY; self.dof()];
        let ee = self.frames_unchecked(q, &mut joints);
        Ok(Frames {
            joints,
            ee,
            base: self.base,
        })
    }

    /// Writes the joint frames into `out` (length ≥ dof) and returns the tool pose, without
    /// allocating.
    ///
    /// # Errors
    /// As [`Robot::forward_kinematics`], and [`KinematicsError::DimensionMismatch`] when `out`
    /// is too short.
    pub fn frames_into(
        &self,
        q: &[f64],
        out: &mut [DAffine3],
    ) -> Result<DAffine3, KinematicsError> {
        self.check_joint_vector(q)?;
        if out.len() < self.dof() {
            return Err(KinematicsError::DimensionMismatch {
                expected: self.dof(),
                got: out.len(),
            });
        }
        Ok(self.frames_unchecked(q, out))
    }

    /// World pose of the tool.
    ///
    /// # Errors
    /// As [`Robot::forward_kinematics`].
    pub fn ee_pose(&self, q: &[f64]) -> Result<DAffine3, KinematicsError> {
        self.check_joint_vector(q)?;
        let mut frames = [DAffine3::IDENTITY; MAX_DOF];
        Ok(self.frames_unchecked(q, &mut frames))
    }

    /// The geometric Jacobian at `q` (tool point, world axes).
    ///
    /// # Errors
    /// As [`Robot::forward_kinematics`].
    pub fn jacobian(&self, q: &[f64]) -> Result<Jacobian, KinematicsError> {
        self.check_joint_vector(q)?;
        let mut frames = [DAffine3::IDENTITY; MAX_DOF];
        let ee = self.frames_unchecked(q, &mut frames);
        self.jacobian_from_frames(&frames[..self.dof()], &ee)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    /// Two revolute joints about z, 1 m apart along x.
    const TWO_JOINTS: &str = r#"<robot name="two">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>"#;

    #[wasm_bindgen_test(unsupported = test)]
    fn frames_get_is_none_past_the_joint_frames() {
        let robot = Robot::from_urdf_str(TWO_JOINTS).unwrap();
        let frames = robot.forward_kinematics(&[0.0, 0.0]).unwrap();
        assert_eq!(frames.get(FrameRef::World), Some(DAffine3::IDENTITY));
        assert_eq!(frames.get(FrameRef::Base), Some(frames.base));
        assert_eq!(frames.get(FrameRef::Joint(1)), Some(frames.joints[1]));
        assert_eq!(frames.get(FrameRef::Joint(2)), None);
        assert_eq!(frames.get(FrameRef::Joint(usize::MAX)), None);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn jacobian_entries_and_columns_are_none_out_of_range() {
        let robot = Robot::from_urdf_str(TWO_JOINTS).unwrap();
        let jacobian = robot.jacobian(&[0.0, 0.0]).unwrap();
        // Joint 1 at the origin, the tool 1 m along x: ∂p/∂q₁ = ẑ × x̂ = ŷ.
        assert_eq!(jacobian.column(0), Some([0.0, 1.0, 0.0, 0.0, 0.0, 1.0]));
        assert_eq!(jacobian.get(1, 0), Some(1.0));
        assert_eq!(jacobian.get(5, 1), Some(1.0));
        // Past the robot's joints (but inside the fixed storage), past MAX_DOF, past row 5.
        assert_eq!(jacobian.column(2), None);
        assert_eq!(jacobian.column(MAX_DOF), None);
        assert_eq!(jacobian.get(0, 2), None);
        assert_eq!(jacobian.get(0, MAX_DOF), None);
        assert_eq!(jacobian.get(6, 0), None);
    }
}
