//! Kinematics of serial-chain robots, in `f64`, with [glam] types.
//!
//! A [`Robot`] is built once from a URDF document ([`Robot::from_urdf_str`], or
//! `Robot::from_urdf_file` natively) and never changes afterwards: the movable joints in chain
//! order, their limits, the fixed base and tool transforms, and the collision and visual geometry
//! of every link, each attached to a [`FrameRef`]. Everything else is a pure function of a robot
//! and a joint vector:
//!
//! - [`Robot::forward_kinematics`] / [`Robot::frames_into`]: the world pose of every joint frame
//!   and of the tool;
//! - [`Robot::jacobian`]: the 6 × n geometric Jacobian, rows `[v; ω]`;
//! - [`ik::solve`]: Levenberg–Marquardt inverse kinematics as the paper's code (RoLE) runs it —
//!   5 waypoints, at most 100 updates each, `W_n = (E + 1e-4)·I`, joints that leave their limits
//!   revert, convergence to `½|e|² < 1e-30` — returning the final iterate with its verdict;
//! - [`trajectory`]: LSPB (trapezoidal) and quintic joint profiles, 0.1 s at 1 kHz by default.
//!
//! # Conventions
//! Metres, radians, seconds; prismatic joint values are metres. Poses are [`glam::DAffine3`]
//! (a general 3 × 3 linear part, so a base matrix that is not exactly orthonormal — the
//! paper's IRB 14000 mounts are rounded to four decimals — is kept verbatim). Quaternions are
//! `[w, x, y, z]` arrays ([`rotation`]), as the paper's code writes them.
//!
//! # URDF support and limitations
//! - Joint types: `revolute`, `continuous` (a revolute joint with no limits) and `prismatic`
//!   become movable joints; `fixed` joints are folded into the neighbouring transforms.
//!   `floating`, `planar` and `spherical` are refused with [`RobotError::UnsupportedJointType`].
//! - The chain must be serial: one root link, no link with two child joints
//!   ([`RobotError::Branching`]), no loops ([`RobotError::Loop`]). [`Robot::from_urdf_str_with`]
//!   reads a tree instead: the chain from the root to a named tip or the deepest leaf, links off
//!   it dropped, `mimic` joints on it held fixed ([`ChainReport`] says what was chosen).
//! - Documents over [`MAX_URDF_BYTES`], [`MAX_URDF_LINKS`] or [`MAX_XML_DEPTH`], or with a DTD,
//!   are refused before parsing ([`check_document_size`]).
//! - `<collision>` and `<visual>` geometry (box, cylinder, capsule, sphere; meshes are kept by
//!   file name only) is attached to the frame of the link that holds it.
//! - Ignored: `<inertial>`, `<dynamics>`, `<mimic>`, `<calibration>`, `<safety_controller>`,
//!   joint `effort` beyond storing it, textures, `<transmission>` and Gazebo extensions.
//! - Every number must be finite ([`RobotError::NonFinite`]); limits need `lower ≤ upper`.
//!
//! # Fidelity
//! The reference data in `../shared/reference` (computed by the paper's own code) is matched by
//! the workspace's `tests/` crate: frames and Jacobian to round-off, IK verdicts case for case.
//! The Jacobian columns are derivatives with respect to the joint values themselves; for the six
//! paper robots they equal RoLE's columns (its prismatic joints with direction −1 happen to give
//! the same sign).

mod error;
mod fk;
pub mod ik;
mod linalg;
pub mod math;
mod robot;
pub mod rotation;
pub mod trajectory;
mod urdf;

pub use error::{KinematicsError, RobotError};
pub use fk::{Frames, Jacobian};
pub use ik::{IkConfig, IkSolution, SlerpMode};
pub use linalg::{min_singular_value_at_most, singular_values};
pub use robot::{
    Collider, FrameRef, Geometry, Joint, JointKind, Limits, Link, MAX_DOF, Robot, Visual,
};
pub use urdf::{
    ChainOptions, ChainReport, MAX_URDF_BYTES, MAX_URDF_LINKS, MAX_XML_DEPTH, Tip,
    check_document_size,
};

pub use glam;
