//! Collision checks for serial robots, with [parry3d-f64](https://parry.rs)'s queries.
//!
//! A [`CollisionModel`] holds a robot's colliders (from the URDF's `<collision>` shapes) and the
//! self-collision pairs to test. Placing it at a configuration ([`CollisionModel::place`]) puts
//! every collider where forward kinematics says — base shapes by the base transform, world shapes
//! (e.g. the IRB 14000 torso) nowhere, link shapes in their joint frames — and then:
//!
//! - [`CollisionModel::self_collision`]: any listed pair overlaps (nothing else is tested);
//! - [`CollisionModel::obstacle_collision`]: any collider overlaps an axis-aligned obstacle box;
//! - [`CollisionModel::clearance`]: the distance from the robot to an obstacle (0 when touching).
//!
//! # Semantics (the paper's)
//! Boxes are oriented boxes; touching counts as overlap (parry's separating-axis test reports a
//! separation ≤ 0 as an intersection). Everything is f64: some of the paper's reference cases lie
//! microns from touching. A frame whose matrix is not exactly orthonormal (the paper's IRB 14000
//! mounts, rounded to four decimals) places its shapes with the normalised quaternion of that
//! matrix, as the paper's code places box vertices; this moves vertices by ≤ 1.3e-5 m.
//!
//! # Shapes
//! Boxes take parry's cuboid–cuboid fast path. Spheres, cylinders and capsules (URDF: along local
//! z) use parry's generic queries. Meshes are refused ([`CollisionError::UnsupportedGeometry`]).

use geometry::Aabb;
use kinematics::glam::{DAffine3, DQuat, DVec3};
use kinematics::{FrameRef, Geometry, KinematicsError, Robot, rotation};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{self, details};
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, Shape};
use thiserror::Error;

/// Why a collision model could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum CollisionError {
    /// A collider has a shape this crate does not test.
    #[error("collider `{collider}` is a {kind}, which collision checks do not support")]
    UnsupportedGeometry {
        /// The collider.
        collider: String,
        /// Its shape kind.
        kind: &'static str,
    },
    /// A pair refers to a collider index that does not exist.
    #[error(
        "self-collision pair ({first}, {second}) refers to a collider beyond the {count} the robot has"
    )]
    PairOutOfRange {
        /// First index.
        first: usize,
        /// Second index.
        second: usize,
        /// Number of colliders.
        count: usize,
    },
    /// Colliders hang on joint frames that were not given.
    #[error("the colliders need {needed} joint frames; {got} were given")]
    TooFewFrames {
        /// Joint frames the colliders hang on (the highest frame index + 1).
        needed: usize,
        /// Joint frames given.
        got: usize,
    },
    /// A kinematics call was refused (a bad joint vector).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The placement was made for another model.
    #[error("the placement holds {got} poses; the model has {expected} colliders")]
    PlacementMismatch {
        /// Colliders of the model.
        expected: usize,
        /// Poses in the placement.
        got: usize,
    },
}

#[derive(Debug, Clone)]
enum PartShape {
    Cuboid(Cuboid),
    Ball(Ball),
    Cylinder(Cylinder),
    Capsule(Capsule),
}

impl PartShape {
    fn as_shape(&self) -> &dyn Shape {
        match self {
            PartShape::Cuboid(s) => s,
            PartShape::Ball(s) => s,
            PartShape::Cylinder(s) => s,
            PartShape::Capsule(s) => s,
        }
    }
}

#[derive(Debug, Clone)]
struct Part {
    name: String,
    frame: FrameRef,
    /// Pose of the shape in its frame (parry's shapes are centred; cylinders and capsules are
    /// turned from URDF's z axis to parry's y axis here).
    offset: Pose,
    shape: PartShape,
}

/// A robot's colliders and the pairs tested for self-collision.
#[derive(Debug, Clone)]
pub struct CollisionModel {
    parts: Vec<Part>,
    self_pairs: Vec<(usize, usize)>,
    /// Joint frames the parts need (highest `FrameRef::Joint` index + 1).
    frames_needed: usize,
}

/// World poses of every collider at one configuration; reuse it across calls to avoid
/// allocating.
#[derive(Debug, Clone, Default)]
pub struct Placement {
    poses: Vec<Pose>,
}

impl Placement {
    /// World pose of collider `i`.
    pub fn pose(&self, i: usize) -> Option<&Pose> {
        self.poses.get(i)
    }
    /// Number of placed colliders.
    pub fn len(&self) -> usize {
        self.poses.len()
    }
    /// Whether nothing is placed.
    pub fn is_empty(&self) -> bool {
        self.poses.is_empty()
    }
}

/// A unit quaternion for a frame's linear part: the paper's normalised Shepperd quaternion.
fn frame_rotation(m: &kinematics::glam::DMat3) -> DQuat {
    let [w, x, y, z] = rotation::quat_from_matrix(m);
    DQuat::from_xyzw(x, y, z, w)
}

fn pose_of(a: &DAffine3) -> Pose {
    Pose::from_parts(a.translation, frame_rotation(&a.matrix3))
}

fn obstacle_shape(obstacle: &Aabb) -> (Pose, Cuboid) {
    (
        Pose::from_parts(obstacle.centre(), DQuat::IDENTITY),
        Cuboid::new(obstacle.size() * 0.5),
    )
}

impl CollisionModel {
    /// Builds the model of `robot`'s colliders; `self_pairs` index [`Robot::colliders`].
    ///
    /// # Errors
    /// [`CollisionError::UnsupportedGeometry`] for a mesh collider,
    /// [`CollisionError::PairOutOfRange`] for a bad pair.
    pub fn new(robot: &Robot, self_pairs: &[(usize, usize)]) -> Result<Self, CollisionError> {
        let to_y = DQuat::from_rotation_arc(DVec3::Y, DVec3::Z);
        let mut parts = Vec::with_capacity(robot.colliders().len());
        for c in robot.colliders() {
            let base = pose_of(&c.offset);
            let (shape, offset) = match &c.geometry {
                Geometry::Box { size } => (PartShape::Cuboid(Cuboid::new(*size * 0.5)), base),
                Geometry::Sphere { radius } => (PartShape::Ball(Ball::new(*radius)), base),
                Geometry::Cylinder { radius, length } => (
                    PartShape::Cylinder(Cylinder::new(length * 0.5, *radius)),
                    base * Pose::from_parts(DVec3::ZERO, to_y),
                ),
                Geometry::Capsule { radius, length } => (
                    PartShape::Capsule(Capsule::new_y(length * 0.5, *radius)),
                    base * Pose::from_parts(DVec3::ZERO, to_y),
                ),
                Geometry::Mesh { .. } => {
                    return Err(CollisionError::UnsupportedGeometry {
                        collider: c.name.clone(),
                        kind: "mesh",
                    });
                }
            };
            parts.push(Part {
                name: c.name.clone(),
                frame: c.frame,
                offset,
                shape,
            });
        }
        for &(first, second) in self_pairs {
            if first >= parts.len() || second >= parts.len() {
                return Err(CollisionError::PairOutOfRange {
                    first,
                    second,
                    count: parts.len(),
                });
            }
        }
        let frames_needed = parts
            .iter()
            .filter_map(|p| match p.frame {
                FrameRef::Joint(k) => Some(k + 1),
                _ => None,
            })
            .max()
            .unwrap_or(0);
        Ok(Self {
            parts,
            self_pairs: self_pairs.to_vec(),
            frames_needed,
        })
    }

    /// Number of colliders.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// Whether the robot has no collider.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }

    /// Collider names, in [`Robot::colliders`] order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.parts.iter().map(|p| p.name.as_str())
    }

    /// The self-collision pairs tested.
    pub fn self_pairs(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }

    /// Places the colliders from frames computed elsewhere (`base` and the joint frames).
    ///
    /// # Errors
    /// [`CollisionError::TooFewFrames`] when a collider hangs on a joint frame beyond `joints`
    /// (the placement is then empty).
    pub fn place_frames(
        &self,
        base: &DAffine3,
        joints: &[DAffine3],
        placement: &mut Placement,
    ) -> Result<(), CollisionError> {
        placement.poses.clear();
        if joints.len() < self.frames_needed {
            return Err(CollisionError::TooFewFrames {
                needed: self.frames_needed,
                got: joints.len(),
            });
        }
        let base_pose = pose_of(base);
        for part in &self.parts {
            let frame = match part.frame {
                FrameRef::World => Pose::IDENTITY,
                FrameRef::Base => base_pose,
                FrameRef::Joint(k) => pose_of(&joints[k]),
            };
            placement.poses.push(frame * part.offset);
        }
        Ok(())
    }

    /// Places the colliders at joint values `q` of `robot`.
    ///
    /// # Errors
    /// A bad joint vector ([`CollisionError::Kinematics`]), a model of another robot
    /// ([`CollisionError::TooFewFrames`]).
    pub fn place(
        &self,
        robot: &Robot,
        q: &[f64],
        placement: &mut Placement,
    ) -> Result<(), CollisionError> {
        let frames = robot.forward_kinematics(q)?;
        self.place_frames(&frames.base, &frames.joints, placement)
    }

    fn check(&self, placement: &Placement) -> Result<(), CollisionError> {
        if placement.poses.len() == self.parts.len() {
            Ok(())
        } else {
            Err(CollisionError::PlacementMismatch {
                expected: self.parts.len(),
                got: placement.poses.len(),
            })
        }
    }

    fn overlap(&self, placement: &Placement, i: usize, j: usize) -> bool {
        let (a, b) = (&self.parts[i], &self.parts[j]);
        let pos12 = placement.poses[i].inv_mul(&placement.poses[j]);
        match (&a.shape, &b.shape) {
            (PartShape::Cuboid(c1), PartShape::Cuboid(c2)) => {
                details::intersection_test_cuboid_cuboid(&pos12, c1, c2)
            }
            (s1, s2) => query::intersection_test(
                &placement.poses[i],
                s1.as_shape(),
                &placement.poses[j],
                s2.as_shape(),
            )
            .is_ok_and(|r| r.intersecting),
        }
    }

    fn overlaps_box(&self, placement: &Placement, i: usize, obstacle: &(Pose, Cuboid)) -> bool {
        let part = &self.parts[i];
        match &part.shape {
            PartShape::Cuboid(c) => {
                let pos12 = placement.poses[i].inv_mul(&obstacle.0);
                details::intersection_test_cuboid_cuboid(&pos12, c, &obstacle.1)
            }
            s => query::intersection_test(
                &placement.poses[i],
                s.as_shape(),
                &obstacle.0,
                &obstacle.1,
            )
            .is_ok_and(|r| r.intersecting),
        }
    }

    /// Whether any listed pair overlaps (stops at the first).
    ///
    /// # Errors
    /// [`CollisionError::PlacementMismatch`].
    pub fn self_collision(&self, placement: &Placement) -> Result<bool, CollisionError> {
        self.check(placement)?;
        Ok(self
            .self_pairs
            .iter()
            .any(|&(i, j)| self.overlap(placement, i, j)))
    }

    /// The listed pairs that overlap.
    ///
    /// # Errors
    /// [`CollisionError::PlacementMismatch`].
    pub fn colliding_pairs(
        &self,
        placement: &Placement,
    ) -> Result<Vec<(usize, usize)>, CollisionError> {
        self.check(placement)?;
        Ok(self
            .self_pairs
            .iter()
            .copied()
            .filter(|&(i, j)| self.overlap(placement, i, j))
            .collect())
    }

    /// Whether any collider overlaps the obstacle box (stops at the first).
    ///
    /// # Errors
    /// [`CollisionError::PlacementMismatch`].
    pub fn obstacle_collision(
        &self,
        placement: &Placement,
        obstacle: &Aabb,
    ) -> Result<bool, CollisionError> {
        self.check(placement)?;
        let ob = obstacle_shape(obstacle);
        Ok((0..self.parts.len()).any(|i| self.overlaps_box(placement, i, &ob)))
    }

    /// Per collider: whether it overlaps the obstacle box.
    ///
    /// # Errors
    /// [`CollisionError::PlacementMismatch`].
    pub fn obstacle_contacts(
        &self,
        placement: &Placement,
        obstacle: &Aabb,
    ) -> Result<Vec<bool>, CollisionError> {
        self.check(placement)?;
        let ob = obstacle_shape(obstacle);
        Ok((0..self.parts.len())
            .map(|i| self.overlaps_box(placement, i, &ob))
            .collect())
    }

    /// Smallest distance between any collider and the obstacle box (0 when touching or
    /// overlapping), with the index of the nearest collider.
    ///
    /// # Errors
    /// [`CollisionError::PlacementMismatch`].
    pub fn clearance(
        &self,
        placement: &Placement,
        obstacle: &Aabb,
    ) -> Result<Option<(f64, usize)>, CollisionError> {
        self.check(placement)?;
        let (ob_pose, ob_shape) = obstacle_shape(obstacle);
        let mut best: Option<(f64, usize)> = None;
        for (i, part) in self.parts.iter().enumerate() {
            let d = match &part.shape {
                PartShape::Cuboid(c) => {
                    let pos12 = placement.poses[i].inv_mul(&ob_pose);
                    details::distance_cuboid_cuboid(&pos12, c, &ob_shape)
                }
                s => {
                    match query::distance(&placement.poses[i], s.as_shape(), &ob_pose, &ob_shape) {
                        Ok(d) => d.distance,
                        Err(_) => continue,
                    }
                }
            };
            if best.is_none_or(|(b, _)| d < b) {
                best = Some((d, i));
            }
        }
        Ok(best)
    }

    /// Signed gap between collider `i` and an obstacle box (see [`CollisionModel::signed_gap`]).
    pub fn obstacle_gap(&self, placement: &Placement, i: usize, obstacle: &Aabb) -> Option<f64> {
        let part = self.parts.get(i)?;
        let pose = placement.poses.get(i)?;
        let (ob_pose, ob_shape) = obstacle_shape(obstacle);
        let d = query::distance(pose, part.shape.as_shape(), &ob_pose, &ob_shape)
            .ok()?
            .distance;
        if d > 0.0 {
            return Some(d);
        }
        let contact = query::contact(pose, part.shape.as_shape(), &ob_pose, &ob_shape, 0.0).ok()?;
        Some(contact.map_or(0.0, |c| c.dist.min(0.0)))
    }

    /// Signed gap between colliders `i` and `j`: their distance when apart, minus the penetration
    /// depth when they overlap (0 when touching). `None` for an index out of range.
    pub fn signed_gap(&self, placement: &Placement, i: usize, j: usize) -> Option<f64> {
        let (a, b) = (self.parts.get(i)?, self.parts.get(j)?);
        let (pi, pj) = (placement.poses.get(i)?, placement.poses.get(j)?);
        let (sa, sb) = (a.shape.as_shape(), b.shape.as_shape());
        let d = query::distance(pi, sa, pj, sb).ok()?.distance;
        if d > 0.0 {
            return Some(d);
        }
        let contact = query::contact(pi, sa, pj, sb, 0.0).ok()?;
        Some(contact.map_or(0.0, |c| c.dist.min(0.0)))
    }

    /// The 8 world vertices of a box collider in the paper's order (`(±½)` patterns
    /// `[+,−,−],[+,+,−],[−,+,−],[−,−,−],[+,−,+],[+,+,+],[−,+,+],[−,−,+]` times its size), or
    /// `None` for a non-box collider.
    pub fn box_vertices(&self, placement: &Placement, i: usize) -> Option<[DVec3; 8]> {
        let PartShape::Cuboid(c) = &self.parts.get(i)?.shape else {
            return None;
        };
        let pose = placement.poses.get(i)?;
        let h = c.half_extents;
        let signs = [
            [1.0, -1.0, -1.0],
            [1.0, 1.0, -1.0],
            [-1.0, 1.0, -1.0],
            [-1.0, -1.0, -1.0],
            [1.0, -1.0, 1.0],
            [1.0, 1.0, 1.0],
            [-1.0, 1.0, 1.0],
            [-1.0, -1.0, 1.0],
        ];
        Some(signs.map(|s| *pose * (DVec3::from_array(s) * h)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use wasm_bindgen_test::wasm_bindgen_test;

    /// Two unit-ish boxes on a one-joint arm.
    fn two_boxes() -> (Robot, CollisionModel) {
        let urdf = r#"<robot name="t">
          <link name="base_link"><collision name="a"><geometry><box size="1 1 1"/></geometry></collision></link>
          <link name="l1"><collision name="b"><origin xyz="2 0 0"/><geometry><box size="1 1 1"/></geometry></collision></link>
          <joint name="j" type="prismatic"><parent link="base_link"/><child link="l1"/><axis xyz="-1 0 0"/>
            <limit lower="-5" upper="5" velocity="1" effort="1"/></joint>
        </robot>"#;
        let robot = Robot::from_urdf_str(urdf).unwrap();
        let model = CollisionModel::new(&robot, &[(0, 1)]).unwrap();
        (robot, model)
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn touching_counts_as_overlap() {
        let (robot, model) = two_boxes();
        let mut p = Placement::default();
        // Box b centred at x = 2 − q: touching when q = 1, apart when q < 1.
        model.place(&robot, &[1.0], &mut p).unwrap();
        assert!(model.self_collision(&p).unwrap());
        model.place(&robot, &[0.999_999], &mut p).unwrap();
        assert!(!model.self_collision(&p).unwrap());
        model.place(&robot, &[1.5], &mut p).unwrap();
        assert!(model.self_collision(&p).unwrap());
        assert_eq!(model.colliding_pairs(&p).unwrap(), vec![(0, 1)]);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn clearance_is_the_gap_to_the_obstacle() {
        let (robot, model) = two_boxes();
        let mut p = Placement::default();
        model.place(&robot, &[0.0], &mut p).unwrap();
        let obstacle = Aabb {
            min: DVec3::new(3.0, -0.5, -0.5),
            max: DVec3::new(4.0, 0.5, 0.5),
        };
        let (d, nearest) = model.clearance(&p, &obstacle).unwrap().unwrap();
        assert!((d - 0.5).abs() < 1e-12 && nearest == 1, "{d} {nearest}");
        assert!(!model.obstacle_collision(&p, &obstacle).unwrap());
        model.place(&robot, &[-0.5], &mut p).unwrap();
        assert!(model.obstacle_collision(&p, &obstacle).unwrap());
        assert_eq!(
            model.obstacle_contacts(&p, &obstacle).unwrap(),
            vec![false, true]
        );
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn random_box_pairs_agree_with_a_brute_force_separating_axis_test() {
        // Property loop: parry's verdict equals an independent 15-axis SAT on the vertices.
        let mut rng = StdRng::seed_from_u64(5);
        let cuboid = |rng: &mut StdRng| {
            DVec3::new(
                rng.random_range(0.05..0.5),
                rng.random_range(0.05..0.5),
                rng.random_range(0.05..0.5),
            )
        };
        let mut agree = 0;
        for _ in 0..3000 {
            let (h1, h2) = (cuboid(&mut rng), cuboid(&mut rng));
            let q1 = DQuat::from_scaled_axis(DVec3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ));
            let q2 = DQuat::from_scaled_axis(DVec3::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ));
            let t2 = DVec3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let p1 = Pose::from_parts(DVec3::ZERO, q1);
            let p2 = Pose::from_parts(t2, q2);
            let parry = details::intersection_test_cuboid_cuboid(
                &p1.inv_mul(&p2),
                &Cuboid::new(h1),
                &Cuboid::new(h2),
            );
            let verts = |p: &Pose, h: DVec3| -> Vec<DVec3> {
                (0..8)
                    .map(|k| {
                        let s = DVec3::new(
                            if k & 1 == 0 { -1.0 } else { 1.0 },
                            if k & 2 == 0 { -1.0 } else { 1.0 },
                            if k & 4 == 0 { -1.0 } else { 1.0 },
                        );
                        *p * (s * h)
                    })
                    .collect()
            };
            let (v1, v2) = (verts(&p1, h1), verts(&p2, h2));
            let a1 = [q1 * DVec3::X, q1 * DVec3::Y, q1 * DVec3::Z];
            let a2 = [q2 * DVec3::X, q2 * DVec3::Y, q2 * DVec3::Z];
            let mut axes: Vec<DVec3> = a1.iter().chain(&a2).copied().collect();
            for x in a1 {
                for y in a2 {
                    let c = x.cross(y);
                    if c.length() > 1e-9 {
                        axes.push(c);
                    }
                }
            }
            let separated = axes.iter().any(|ax| {
                let (min1, max1) = v1.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
                    (lo.min(v.dot(*ax)), hi.max(v.dot(*ax)))
                });
                let (min2, max2) = v2.iter().fold((f64::MAX, f64::MIN), |(lo, hi), v| {
                    (lo.min(v.dot(*ax)), hi.max(v.dot(*ax)))
                });
                max1 < min2 || max2 < min1
            });
            assert_eq!(parry, !separated);
            agree += 1;
        }
        assert_eq!(agree, 3000);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn meshes_are_refused() {
        let urdf = r#"<robot name="t">
          <link name="base_link"><collision name="m"><geometry><mesh filename="x.stl"/></geometry></collision></link>
          <link name="l1"/>
          <joint name="j" type="revolute"><parent link="base_link"/><child link="l1"/><axis xyz="0 0 1"/>
            <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
        </robot>"#;
        let robot = Robot::from_urdf_str(urdf).unwrap();
        assert!(matches!(
            CollisionModel::new(&robot, &[]),
            Err(CollisionError::UnsupportedGeometry { kind: "mesh", .. })
        ));
        assert!(matches!(
            CollisionModel::new(&robot, &[(0, 3)]),
            Err(CollisionError::UnsupportedGeometry { .. })
        ));
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn too_few_frames_is_an_error_not_a_panic() {
        let (robot, model) = two_boxes();
        let mut p = Placement::default();
        let frames = robot.forward_kinematics(&[0.0]).unwrap();
        assert!(matches!(
            model.place_frames(&frames.base, &[], &mut p),
            Err(CollisionError::TooFewFrames { needed: 1, got: 0 })
        ));
        assert!(p.is_empty());
        // An empty placement is then refused by every query, not read out of range.
        assert!(matches!(
            model.self_collision(&p),
            Err(CollisionError::PlacementMismatch { .. })
        ));
        assert!(matches!(
            model.place(&robot, &[0.0, 1.0], &mut p),
            Err(CollisionError::Kinematics(_))
        ));
        model
            .place_frames(&frames.base, &frames.joints, &mut p)
            .unwrap();
        assert_eq!(p.len(), 2);
    }
}
