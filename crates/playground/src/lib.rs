//! The reachlab playground: one of the paper's six robots in the paper's scene (E1, E2, or E3
//! with an obstacle the policy sees), a target and an obstacle to drag with the mouse, the robot
//! following the target by inverse kinematics or by a trained policy's plan.
//!
//! # Layout
//! Everything but the `web` module (wasm32 only) is target-agnostic and tested natively:
//! - [`app`]: the [`Playground`] — the robot, its joints, the target, the IK verdict, the camera,
//!   what is shown — and its input methods (pointer, wheel, sliders, scripted calls) and its
//!   per-frame [`update`](Playground::update);
//! - [`driver`]: the [`Driver`] seam — what moves the robot when the target moves and over time;
//! - [`clock`]: animation time from the frame loop's timestamps, with speed and pause;
//! - [`follow`]: clamping the target to the search box and following it with
//!   [`kinematics::ik::solve`] at the home orientation; [`IkFollow`], the default driver;
//! - [`drag`]: handles that name their [`Subject`] (a sphere for a camera-facing plane drag,
//!   three axis arrows for a constrained drag) and the pointer state machine (drag a handle,
//!   orbit, pan);
//! - [`scene`]: the [`render::Scene`] of a frame — robot visuals placed by forward kinematics,
//!   the search box (yellow) and target box (green) as in the paper's Figure 5, the target, the
//!   colliders' boxes on demand;
//! - [`compare`]: the policy's plan beside RRT-Connect's path on the same scene, both measured
//!   alike (joint and tool path length, clearance, planning time), either played;
//! - [`stats`]: frame-time statistics for benchmarks;
//! - [`share`]: the URL parameters (the scene a link restores; unknown ones noticed);
//! - [`dropped`]: a policy's two files dropped onto the page, checked before they are read;
//!   [`dropped::robot`]: a robot of one's own (a URDF with its meshes, a folder, a zip) gathered
//!   within caps, the files it still needs listed, derived ([`robots::derive`]) or read with its
//!   `reach.toml`, shown by [`Playground::set_package`];
//! - `web` (wasm32 only): the page — canvas, plain HTML controls, the `window.reachlab` API
//!   (see `web/index.html` and the README for the page, `cargo xtask serve` to run it).
//!
//! A native window can reuse [`Playground`] as it is: feed it pointer events in window pixels,
//! call [`Playground::update`] each frame (keep redrawing while
//! [`Playground::wants_frames`]) and draw [`Playground::scene`] with [`render::Renderer`].
//!
//! # Numbers
//! Kinematics in `f64` (metres, radians); `f32` only where the renderer and the picking maths
//! need it (scene transforms, camera rays, pixel coordinates).
//!
//! # Limitations
//! - URDF `<mesh>` visuals are not drawn (the six robots have none: boxes and cylinders only; a
//!   dropped robot's meshes give its derived boxes, drawn with the procedural look around its
//!   chain); non-box colliders are shown by their bounding boxes.
//! - No collision checks while dragging: the IK verdict says only whether the tool reached the
//!   target.

pub mod app;
pub mod bench;
pub mod catalog;
pub mod clock;
pub mod compare;
pub mod drag;
pub mod driver;
pub mod dropped;
mod error;
pub mod follow;
pub mod look;
pub mod map;
pub mod plan;
pub mod play;
pub mod readout;
pub mod scene;
pub mod share;
pub mod stats;
#[cfg(target_arch = "wasm32")]
pub mod web;

pub use app::{
    DEFAULT_ROBOT, MAX_OBSTACLE_RADIUS, Mode, Playground, resolve_robot_id, robot_display_name,
};
pub use catalog::{Manifest, PolicyEntry};
pub use clock::{Clock, Tick};
pub use compare::{Comparison, Side};
pub use drag::{Cursor, Handle, Part, PointerButton, Subject};
pub use driver::{Driver, Retarget, Rig};
pub use error::PlaygroundError;
pub use follow::{FollowReport, FollowVerdict, IkFollow};
pub use map::SuccessMap;
pub use plan::{Plan, Planner, StartState};
pub use play::PolicyDriver;
pub use scene::ViewOptions;
