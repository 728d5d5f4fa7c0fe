//! The success map: where does the policy work? From one start, the policy plans to every
//! point of a grid over a horizontal slice of the target box; each point is coloured by its
//! outcome and step count. Plans are computed a few at a time ([`SuccessMap::fill`]) so the
//! page fills the map in over frames without freezing.

use eval::Outcome;
use glam::DVec3;
use render::Color;
use robots::Aabb;

use crate::PlaygroundError;
use crate::plan::{Planner, StartState};

/// Grid points along the target box's longer horizontal side.
pub const RESOLUTION: usize = 13;

/// What a map is planned from; a change of any part starts it afresh.
#[derive(Clone, Debug, PartialEq)]
pub struct MapKey {
    /// The policy (`ur3/e1/td3`).
    pub policy: String,
    /// Where every plan starts.
    pub start: StartState,
    /// The obstacle (E2, E3).
    pub obstacle: Option<robots::Obstacle>,
    /// The slice's height (m).
    pub z: f64,
}

/// One planned grid point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapPoint {
    /// The target.
    pub target: DVec3,
    /// How its plan ended.
    pub outcome: Outcome,
    /// Its plan's steps.
    pub steps: usize,
}

impl MapPoint {
    /// Its colour: reached in green (bright for few steps, darker for many); obstacle
    /// collisions red, self-collisions orange, leaving the search box purple, IK failures and
    /// singularities yellow, running out of steps grey.
    pub fn color(&self) -> Color {
        match self.outcome {
            Outcome::Reached => {
                let t = ((self.steps as f32 - 1.0) / 24.0).clamp(0.0, 1.0);
                [0.35 - 0.25 * t, 0.95 - 0.4 * t, 0.35 - 0.05 * t, 0.8]
            }
            Outcome::ObstacleCollision => [0.95, 0.15, 0.15, 0.8],
            Outcome::SelfCollision => [1.0, 0.55, 0.1, 0.8],
            Outcome::LeftSearchBox => [0.65, 0.35, 0.95, 0.8],
            Outcome::IkFailed | Outcome::NearSingular => [0.95, 0.85, 0.2, 0.8],
            Outcome::OutOfSteps => [0.55, 0.57, 0.6, 0.8],
        }
    }
}

/// A success map being filled in (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct SuccessMap {
    key: MapKey,
    targets: Vec<DVec3>,
    points: Vec<MapPoint>,
    /// Grid spacing in x and y (m).
    spacing: (f64, f64),
}

impl SuccessMap {
    /// An empty map over `target_box` at the key's height: [`RESOLUTION`] points along the
    /// longer side, as many along the shorter side as keep the cells about square, corners
    /// included.
    pub fn new(target_box: &Aabb, key: MapKey) -> Self {
        let size = target_box.size();
        let long = size.x.max(size.y);
        let count = |side: f64| -> usize {
            if long <= 0.0 {
                1
            } else {
                (((RESOLUTION - 1) as f64 * side / long).round() as usize).max(1) + 1
            }
        };
        let (nx, ny) = (count(size.x), count(size.y));
        let step = |side: f64, n: usize| if n > 1 { side / (n - 1) as f64 } else { 0.0 };
        let spacing = (step(size.x, nx), step(size.y, ny));
        let targets = (0..ny)
            .flat_map(|j| {
                (0..nx).map(move |i| {
                    DVec3::new(
                        target_box.min.x + spacing.0 * i as f64,
                        target_box.min.y + spacing.1 * j as f64,
                        key.z,
                    )
                })
            })
            .collect();
        Self {
            key,
            targets,
            points: Vec::new(),
            spacing,
        }
    }

    /// What it is planned from.
    pub fn key(&self) -> &MapKey {
        &self.key
    }

    /// The points planned so far, in grid order (x fastest).
    pub fn points(&self) -> &[MapPoint] {
        &self.points
    }

    /// Grid points in all.
    pub fn total(&self) -> usize {
        self.targets.len()
    }

    /// Whether every point is planned.
    pub fn is_done(&self) -> bool {
        self.points.len() == self.targets.len()
    }

    /// The grid spacing in x and y (m).
    pub fn spacing(&self) -> (f64, f64) {
        self.spacing
    }

    /// Points planned so far that reached their target.
    pub fn reached(&self) -> usize {
        self.points
            .iter()
            .filter(|p| p.outcome == Outcome::Reached)
            .count()
    }

    /// Plans up to `count` more points with `planner`; returns how many it planned.
    ///
    /// # Errors
    /// What planning refuses (a bug).
    pub fn fill(&mut self, planner: &Planner, count: usize) -> Result<usize, PlaygroundError> {
        let mut planned = 0;
        while planned < count {
            let Some(&target) = self.targets.get(self.points.len()) else {
                break;
            };
            let plan = planner.plan(&self.key.start, target, self.key.obstacle.as_ref())?;
            self.points.push(MapPoint {
                target,
                outcome: plan.outcome(),
                steps: plan.len(),
            });
            planned += 1;
        }
        Ok(planned)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::tests::ur3_e1;

    #[test]
    fn the_map_fills_in_progressively_over_the_slice() {
        let planner = ur3_e1();
        let spec = planner.env().spec().clone();
        let start = StartState::at_rest(planner.env().robot(), &spec.home).unwrap();
        let key = MapKey {
            policy: planner.id().to_owned(),
            start: start.clone(),
            obstacle: None,
            z: spec.target_box.centre().z,
        };
        let mut map = SuccessMap::new(&spec.target_box, key.clone());
        // The UR3's target box is 0.125 × 0.25 m: 13 points along y, 7 along x.
        assert_eq!(map.total(), 7 * 13);
        assert_eq!(map.points().len(), 0);
        assert_eq!(map.fill(&planner, 10).unwrap(), 10);
        assert_eq!(map.points().len(), 10);
        assert!(!map.is_done());
        while map.fill(&planner, 16).unwrap() > 0 {}
        assert!(map.is_done());
        let first = map.points()[0];
        assert_eq!(
            first.target,
            DVec3::new(spec.target_box.min.x, spec.target_box.min.y, key.z)
        );
        let last = map.points()[map.total() - 1];
        assert!(last.target.abs_diff_eq(
            DVec3::new(spec.target_box.max.x, spec.target_box.max.y, key.z),
            1e-12
        ));
        // Each point is the plan to it.
        let plan = planner.plan(&start, first.target, None).unwrap();
        assert_eq!((first.outcome, first.steps), (plan.outcome(), plan.len()));
        // The shipped E1 policy reaches nearly all of its target box.
        assert!(map.reached() * 10 >= map.total() * 9, "{}", map.reached());
        assert_eq!(map.fill(&planner, 5).unwrap(), 0);
    }

    #[test]
    fn colours_tell_outcomes_and_step_counts_apart() {
        let at = |outcome, steps| {
            MapPoint {
                target: DVec3::ZERO,
                outcome,
                steps,
            }
            .color()
        };
        assert_ne!(at(Outcome::Reached, 2), at(Outcome::Reached, 20));
        assert!(at(Outcome::Reached, 2)[1] > at(Outcome::Reached, 20)[1]);
        assert_eq!(at(Outcome::ObstacleCollision, 3)[0], 0.95);
        assert_ne!(at(Outcome::OutOfSteps, 100), at(Outcome::LeftSearchBox, 4));
    }
}
