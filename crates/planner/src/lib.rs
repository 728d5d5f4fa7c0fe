//! A classical planner beside the learned policy: RRT-Connect in joint space (Kuffner and
//! LaValle 2000) with seeded shortcutting, and [`ReachScene`], the reach task's validity check
//! (the robot's self-collision pairs, the obstacle, the search box as a constraint on the tool
//! position) with IK for the goal configuration.
//!
//! Why not openrr's `rrt` crate (0.7, whose `dual_rrt_connect` is the same algorithm): its
//! `smooth_path` draws from `rand::thread_rng`, so shortcutting cannot be seeded (and in wasm
//! needs getrandom 0.2's `js` feature); it depends on rand 0.8 beside this workspace's 0.10; its
//! sampler is an `Fn`, so a seeded generator would sit in a `RefCell`; its tree unwraps (a NaN
//! sample panics) and it fails with a `String`. It checks only the states it adds, not the
//! motion between them. What is left to write is small: two trees, a nearest-neighbour scan (a
//! few thousand nodes in ≤ 7 dimensions), extend and connect. [`ReachScene`] certifies each
//! motion by conservative advancement (Schwarzer, Saha and Latombe 2005): from the distances to
//! the obstacle, between the self-collision pairs and to the search box's faces, and a bound on
//! how far any point of the robot moves per unit of joint motion, it steps along the motion by
//! what is provably free, so no state between two checks can collide.
//!
//! Everything is deterministic: the same seed gives the same path, natively and in wasm.

mod rrt;
mod scene;

pub use rrt::{
    Plan, PlanError, RrtConfig, Sampled, Validity, motion_valid, path_length, rrt_connect,
};
pub use scene::{ReachScene, SceneError};
