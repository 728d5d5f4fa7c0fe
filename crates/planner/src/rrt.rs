//! RRT-Connect in a box of joint space, with seeded shortcutting.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt as _, SeedableRng as _};
use thiserror::Error;

/// Settings of [`rrt_connect`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtConfig {
    /// Random samples drawn before giving up.
    pub max_samples: usize,
    /// Longest edge a tree grows by (joint-space Euclidean, radians or metres).
    pub step: f64,
    /// Motions are checked at states this far apart (at most).
    pub resolution: f64,
    /// Random shortcut attempts on the found path.
    pub shortcut_attempts: usize,
}

impl Default for RrtConfig {
    fn default() -> Self {
        Self {
            max_samples: 5_000,
            step: 0.2,
            resolution: 0.02,
            shortcut_attempts: 200,
        }
    }
}

/// Why no path came back.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// Start, goal and bounds disagree in dimension, or a value is not finite.
    #[error("bad planning problem: {reason}")]
    Problem {
        /// What is wrong.
        reason: String,
    },
    /// The start state is invalid (in collision, out of bounds or out of the search box).
    #[error("the start configuration is invalid")]
    InvalidStart,
    /// The goal state is invalid.
    #[error("the goal configuration is invalid")]
    InvalidGoal,
    /// The trees did not meet.
    #[error("no path within {samples} samples")]
    NoPath {
        /// Samples drawn.
        samples: usize,
    },
}

/// A collision-free joint path from start to goal.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Waypoints, start first and goal last; every straight motion between two consecutive
    /// ones is valid at the configured resolution.
    pub path: Vec<Vec<f64>>,
    /// Samples drawn until the trees met.
    pub samples: usize,
    /// Waypoints before shortcutting.
    pub raw_waypoints: usize,
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

/// What the planner asks of a state space: whether a state is valid, and whether the straight
/// motion between two valid states is.
pub trait Validity {
    /// Whether the robot may stand at `q`.
    fn is_valid(&mut self, q: &[f64]) -> bool;

    /// Whether every state of the straight motion from `a` (valid) to `b` is valid. The default
    /// checks `b` and states at most `resolution` apart ([`motion_valid`]): it can miss a
    /// collision between two checked states; a space that knows its distances can certify the
    /// whole motion instead (as [`crate::ReachScene`] does).
    fn motion_valid(&mut self, a: &[f64], b: &[f64], resolution: f64) -> bool {
        motion_valid(a, b, resolution, &mut |q| self.is_valid(q))
    }
}

/// A validity closure, its motions checked at the planner's resolution.
pub struct Sampled<F>(pub F);

impl<F: FnMut(&[f64]) -> bool> Validity for Sampled<F> {
    fn is_valid(&mut self, q: &[f64]) -> bool {
        (self.0)(q)
    }
}

/// Joint-space length of a path (sum of the Euclidean lengths of its segments).
pub fn path_length(path: &[Vec<f64>]) -> f64 {
    path.windows(2).map(|w| distance(&w[0], &w[1])).sum()
}

/// Whether the straight motion from `a` to `b` is valid: `valid` at `b` and at states at most
/// `resolution` apart along it (`a` itself is assumed valid).
pub fn motion_valid(
    a: &[f64],
    b: &[f64],
    resolution: f64,
    valid: &mut dyn FnMut(&[f64]) -> bool,
) -> bool {
    let steps = (distance(a, b) / resolution).ceil().max(1.0) as usize;
    let mut q = vec![0.0; a.len()];
    (1..=steps).all(|k| {
        let t = k as f64 / steps as f64;
        for ((q, x), y) in q.iter_mut().zip(a).zip(b) {
            *q = x + (y - x) * t;
        }
        valid(&q)
    })
}

/// One tree: states and parent indices.
struct Tree {
    nodes: Vec<Vec<f64>>,
    parents: Vec<usize>,
}

enum Extend {
    Reached(usize),
    Advanced(usize),
    Trapped,
}

impl Tree {
    fn new(root: &[f64]) -> Self {
        Self {
            nodes: vec![root.to_vec()],
            parents: vec![0],
        }
    }

    fn nearest(&self, q: &[f64]) -> usize {
        let mut best = (0, f64::INFINITY);
        for (i, n) in self.nodes.iter().enumerate() {
            let d = distance(n, q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// One step of at most `config.step` from the nearest node towards `q`.
    fn extend(&mut self, q: &[f64], config: &RrtConfig, space: &mut dyn Validity) -> Extend {
        let near = self.nearest(q);
        let from = &self.nodes[near];
        let d = distance(from, q);
        let reached = d <= config.step;
        let new: Vec<f64> = if reached {
            q.to_vec()
        } else {
            from.iter()
                .zip(q)
                .map(|(a, b)| a + (b - a) * config.step / d)
                .collect()
        };
        if !space.motion_valid(from, &new, config.resolution) {
            return Extend::Trapped;
        }
        self.nodes.push(new);
        self.parents.push(near);
        let i = self.nodes.len() - 1;
        if reached {
            Extend::Reached(i)
        } else {
            Extend::Advanced(i)
        }
    }

    /// Extends towards `q` until it is reached or the tree is trapped.
    fn connect(
        &mut self,
        q: &[f64],
        config: &RrtConfig,
        space: &mut dyn Validity,
    ) -> Option<usize> {
        loop {
            match self.extend(q, config, space) {
                Extend::Reached(i) => return Some(i),
                Extend::Advanced(_) => {}
                Extend::Trapped => return None,
            }
        }
    }

    /// Root to node `i`.
    fn path_to(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.nodes[i].clone()];
        while i != 0 {
            i = self.parents[i];
            out.push(self.nodes[i].clone());
        }
        out.reverse();
        out
    }
}

/// A valid path from `start` to `goal` inside `bounds` (`[lower, upper]` per joint), by
/// RRT-Connect, then shortened by `config.shortcut_attempts` random shortcuts; all draws from
/// `seed`. Every motion on the way is checked with `space.motion_valid`.
///
/// # Errors
/// [`PlanError::Problem`] for mismatched or non-finite input, [`PlanError::InvalidStart`] /
/// [`PlanError::InvalidGoal`], [`PlanError::NoPath`] when the trees do not meet.
pub fn rrt_connect(
    start: &[f64],
    goal: &[f64],
    bounds: &[[f64; 2]],
    space: &mut dyn Validity,
    config: &RrtConfig,
    seed: u64,
) -> Result<Plan, PlanError> {
    let problem = |reason: String| Err(PlanError::Problem { reason });
    if start.len() != bounds.len() || goal.len() != bounds.len() || bounds.is_empty() {
        return problem(format!(
            "start {}, goal {} and bounds {} must have one positive length",
            start.len(),
            goal.len(),
            bounds.len()
        ));
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    if !finite(start)
        || !finite(goal)
        || bounds
            .iter()
            .any(|[lo, hi]| !(lo.is_finite() && hi.is_finite() && lo <= hi))
    {
        return problem("values and bounds must be finite, bounds ordered".into());
    }
    if !(config.step > 0.0 && config.resolution > 0.0 && config.step.is_finite()) {
        return problem("step and resolution must be positive".into());
    }
    let inside = |q: &[f64]| q.iter().zip(bounds).all(|(x, [lo, hi])| lo <= x && x <= hi);
    if !inside(start) || !space.is_valid(start) {
        return Err(PlanError::InvalidStart);
    }
    if !inside(goal) || !space.is_valid(goal) {
        return Err(PlanError::InvalidGoal);
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let raw = if space.motion_valid(start, goal, config.resolution) {
        Some((vec![start.to_vec(), goal.to_vec()], 0))
    } else {
        let mut a = Tree::new(start);
        let mut b = Tree::new(goal);
        // `a` grows towards the sample; `b` tries to connect to what `a` added; then they swap.
        let mut a_is_start = true;
        let mut found = None;
        for sample in 1..=config.max_samples {
            let q: Vec<f64> = bounds
                .iter()
                .map(|[lo, hi]| {
                    if lo == hi {
                        *lo
                    } else {
                        rng.random_range(*lo..=*hi)
                    }
                })
                .collect();
            if let Extend::Reached(i) | Extend::Advanced(i) = a.extend(&q, config, space) {
                let new = a.nodes[i].clone();
                if let Some(j) = b.connect(&new, config, space) {
                    let mut path = a.path_to(i);
                    let mut back = b.path_to(j);
                    back.reverse();
                    // `back` starts at the node equal to `new`.
                    path.extend(back.into_iter().skip(1));
                    if !a_is_start {
                        path.reverse();
                    }
                    found = Some((path, sample));
                    break;
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
        found
    };
    let Some((mut path, samples)) = raw else {
        return Err(PlanError::NoPath {
            samples: config.max_samples,
        });
    };
    let raw_waypoints = path.len();
    for _ in 0..config.shortcut_attempts {
        if path.len() < 3 {
            break;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if space.motion_valid(&path[i], &path[j], config.resolution) {
            path.drain(i + 1..j);
        }
    }
    Ok(Plan {
        path,
        samples,
        raw_waypoints,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    /// A 2-D world with a wall at x ∈ [0.4, 0.6] open only at y > 0.8.
    fn wall(q: &[f64]) -> bool {
        !((0.4..=0.6).contains(&q[0]) && q[1] < 0.8)
    }

    /// The wall world with its motions certified by the distance to the wall (a point moves
    /// as far as the state does).
    struct Wall;

    impl Validity for Wall {
        fn is_valid(&mut self, q: &[f64]) -> bool {
            wall(q)
        }
        fn motion_valid(&mut self, a: &[f64], b: &[f64], _: f64) -> bool {
            let gap = |q: &[f64]| {
                let dx = (0.4 - q[0]).max(q[0] - 0.6).max(0.0);
                let dy = (q[1] - 0.8).max(0.0);
                dx.hypot(dy)
            };
            let length = distance(a, b);
            let mut t = 0.0;
            while t < 1.0 {
                let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + (y - x) * t).collect();
                let d = gap(&q);
                if d < 1e-9 {
                    return false;
                }
                t += d / length;
            }
            wall(b)
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn finds_a_valid_path_around_a_wall_and_repeats_it_from_the_seed() {
        let bounds = [[0.0, 1.0], [0.0, 1.0]];
        let config = RrtConfig {
            step: 0.05,
            resolution: 0.005,
            ..RrtConfig::default()
        };
        for seed in 0..20 {
            let plan =
                rrt_connect(&[0.1, 0.1], &[0.9, 0.1], &bounds, &mut Wall, &config, seed).unwrap();
            assert_eq!(plan.path.first().unwrap(), &vec![0.1, 0.1]);
            assert_eq!(plan.path.last().unwrap(), &vec![0.9, 0.1]);
            // Checked ten times finer than planned.
            for w in plan.path.windows(2) {
                assert!(motion_valid(&w[0], &w[1], 0.0005, &mut wall), "seed {seed}");
            }
            // Up to y > 0.8 at the wall, across it and down again: longer than 2 × √(0.3² + 0.7²).
            assert!(path_length(&plan.path) > 1.5, "seed {seed}");
            assert!(plan.path.len() <= plan.raw_waypoints);
            let again =
                rrt_connect(&[0.1, 0.1], &[0.9, 0.1], &bounds, &mut Wall, &config, seed).unwrap();
            assert_eq!(plan, again);
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_free_straight_line_is_the_path() {
        let plan = rrt_connect(
            &[0.1, 0.9],
            &[0.9, 0.9],
            &[[0.0, 1.0], [0.0, 1.0]],
            &mut Sampled(wall),
            &RrtConfig::default(),
            1,
        )
        .unwrap();
        assert_eq!(plan.path, vec![vec![0.1, 0.9], vec![0.9, 0.9]]);
        assert_eq!(plan.samples, 0);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn fails_cleanly() {
        let bounds = [[0.0, 1.0], [0.0, 1.0]];
        let config = RrtConfig {
            max_samples: 300,
            ..RrtConfig::default()
        };
        let mut closed = Sampled(|q: &[f64]| !(0.4..=0.6).contains(&q[0]));
        assert_eq!(
            rrt_connect(&[0.1, 0.1], &[0.9, 0.1], &bounds, &mut closed, &config, 0),
            Err(PlanError::NoPath { samples: 300 })
        );
        assert_eq!(
            rrt_connect(
                &[0.5, 0.1],
                &[0.9, 0.1],
                &bounds,
                &mut Sampled(wall),
                &config,
                0
            ),
            Err(PlanError::InvalidStart)
        );
        assert_eq!(
            rrt_connect(
                &[0.1, 0.1],
                &[0.5, 0.5],
                &bounds,
                &mut Sampled(wall),
                &config,
                0
            ),
            Err(PlanError::InvalidGoal)
        );
        assert_eq!(
            rrt_connect(
                &[0.1, 0.1],
                &[1.5, 0.5],
                &bounds,
                &mut Sampled(wall),
                &config,
                0
            ),
            Err(PlanError::InvalidGoal)
        );
        assert!(matches!(
            rrt_connect(
                &[0.1, f64::NAN],
                &[0.9, 0.1],
                &bounds,
                &mut Sampled(wall),
                &config,
                0
            ),
            Err(PlanError::Problem { .. })
        ));
        assert!(matches!(
            rrt_connect(&[0.1], &[0.9, 0.1], &bounds, &mut Sampled(wall), &config, 0),
            Err(PlanError::Problem { .. })
        ));
    }
}
