//! A reach spec derived from a URDF alone: the chain, the tool at the tip, colliders fitted to
//! each link's geometry, the self-collision pairs found the way MoveIt's Setup Assistant finds
//! them, a home, the boxes and an E2 obstacle — written as a `reach.toml` a user can read and
//! edit, with a [`DeriveReport`] of what was chosen. Target-agnostic: the URDF comes as text,
//! its meshes through a lookup closure (see [`from_urdf_file`] natively); seeded, so the same
//! inputs give the same file.
//!
//! ```text
//! chain     root → tip (the deepest leaf, or the named tip); mimic joints held, continuous
//!           joints bounded to [-π, π] (reported)
//! colliders one oriented box per link around its <collision> shapes (box, cylinder, sphere,
//!           capsule, STL/OBJ mesh vertices), else its <visual> shapes, else none (reported)
//! pairs     every pair of boxes, less adjacent links, pairs in collision in ≥ 95 % of N random
//!           configurations, pairs never in collision in them
//! home      zero where it is collision-free and well-conditioned, else the best-conditioned
//!           collision-free sample
//! boxes     the target box: the largest cube near the home tool that IK from home (holding the
//!           home orientation, as the env does) reaches all but one of 48 seeded points of;
//!           the search box: the target box and the home tool, padded
//! e2        a sphere between the home tool and the target box centre, clear of both
//! ```

mod mesh;
mod obb;

use std::fmt::{self, Write as _};

use collision::{CollisionModel, Placement};
use geometry::{Aabb, Obstacle};
use kinematics::glam::{DAffine3, DMat3, DVec3, EulerRot};
use kinematics::{ChainOptions, ChainReport, Geometry, IkConfig, JointKind, Robot, Tip, ik};
use thiserror::Error;

pub use mesh::{MAX_MESH_VERTICES, MeshError, binary_stl, mesh_triangles, mesh_vertices};
pub use obb::{Obb, fit as fit_box};

use crate::{RobotPackage, SpecError};

/// Why a spec could not be derived.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DeriveError {
    /// The URDF is bad (or over the size limits).
    #[error(transparent)]
    Robot(#[from] kinematics::RobotError),
    /// A mesh the URDF names was not found.
    #[error("link `{link}` names mesh `{file}`, which was not found")]
    MissingMesh {
        /// The link.
        link: String,
        /// The file as the URDF names it.
        file: String,
    },
    /// A mesh could not be read.
    #[error("link `{link}`: {source}")]
    Mesh {
        /// The link.
        link: String,
        /// What is wrong with the mesh.
        source: MeshError,
    },
    /// No link has geometry: there is nothing to collide.
    #[error("no link has collision or visual geometry")]
    NoColliders,
    /// No home was found.
    #[error("no collision-free, well-conditioned home was found in {samples} samples")]
    NoHome {
        /// Configurations tried.
        samples: usize,
    },
    /// IK from home reaches no box of targets.
    #[error("IK from the home reaches no box of targets around the home tool position")]
    NoTargetBox,
    /// The written spec does not load (a bug: the derivation writes what it checks).
    #[error("the derived spec does not load: {0}")]
    Spec(#[from] SpecError),
    /// A kinematics or collision call failed (a bug).
    #[error("internal: {0}")]
    Internal(String),
}

fn internal(e: impl fmt::Display) -> DeriveError {
    DeriveError::Internal(e.to_string())
}

/// Settings of a derivation.
#[derive(Debug, Clone, PartialEq)]
pub struct DeriveOptions {
    /// The tip link (the deepest leaf when `None`).
    pub tip: Option<String>,
    /// Seed of every random sample.
    pub seed: u64,
    /// Random configurations for the pair matrix (MoveIt's default: 10 000).
    pub pair_samples: usize,
    /// The spec's `id` (default: the URDF's robot name).
    pub id: Option<String>,
    /// The spec's `name` (default: the id).
    pub name: Option<String>,
    /// The URDF's file name, written as the spec's `urdf`.
    pub urdf_file: String,
}

impl Default for DeriveOptions {
    fn default() -> Self {
        Self {
            tip: None,
            seed: 0,
            pair_samples: 10_000,
            id: None,
            name: None,
            urdf_file: "robot.urdf".into(),
        }
    }
}

/// The paper's thresholds and episode length (the same for its six robots).
pub const DISTANCE_THRESHOLD: f64 = 0.01;
/// The paper's episode length.
pub const MAX_EPISODE_STEPS: u32 = 100;
/// A pair in collision in at least this fraction of samples is "always" in collision.
pub const ALWAYS_FRACTION: f64 = 0.95;
/// The range given to a `continuous` joint.
pub const CONTINUOUS_RANGE: [f64; 2] = [-core::f64::consts::PI, core::f64::consts::PI];

/// Where a link's box came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColliderSource {
    /// Its `<collision>` shapes.
    Collision,
    /// Its `<visual>` shapes (it has no `<collision>`).
    Visual,
    /// Neither: the link has no collider.
    None,
}

/// One link's collider in the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ColliderNote {
    /// The link (and the collider's name).
    pub link: String,
    /// Where its box came from.
    pub source: ColliderSource,
    /// Shapes fitted (`box`, `mesh foo.stl`, …).
    pub shapes: Vec<String>,
    /// The box's edge lengths (zero for none).
    pub size: DVec3,
}

/// What a derivation chose.
#[derive(Debug, Clone, PartialEq)]
pub struct DeriveReport {
    /// The chain: root, tip, dropped links, held mimic joints, continuous joints.
    pub chain: ChainReport,
    /// Joint name, kind, range used and whether the range was bounded here.
    pub joints: Vec<(String, JointKind, [f64; 2], bool)>,
    /// Per link.
    pub colliders: Vec<ColliderNote>,
    /// Pairs kept (tested for self-collision).
    pub pairs_kept: Vec<(String, String)>,
    /// Pairs dropped as adjacent links.
    pub dropped_adjacent: Vec<(String, String)>,
    /// Pairs dropped as (nearly) always in collision.
    pub dropped_always: Vec<(String, String)>,
    /// Pairs dropped as never in collision.
    pub dropped_never: Vec<(String, String)>,
    /// Random configurations sampled for the pairs.
    pub pair_samples: usize,
    /// The home joints, and whether it is the zero pose.
    pub home: Vec<f64>,
    /// The home is zero (clamped into the limits).
    pub home_is_zero: bool,
    /// The tool position at home.
    pub home_tool: DVec3,
    /// The estimated reach (largest tool distance from the base over the samples).
    pub reach: f64,
    /// A world axis (0 = x, 1 = y, 2 = z) the tool never leaves the home plane along.
    pub planar_axis: Option<usize>,
    /// The search box.
    pub search_box: Aabb,
    /// The target box.
    pub target_box: Aabb,
    /// The E2 obstacle (none found: no `[e2]`).
    pub obstacle: Option<Obstacle>,
    /// Fraction of 256 seeded targets in the target box that IK from home reaches.
    pub reachable: f64,
}

/// A derived spec: the package it loads as, its `reach.toml` text and the report.
#[derive(Debug, Clone)]
pub struct Derived {
    /// The robot and spec as [`RobotPackage::from_strs`] loads them from the URDF and `toml`.
    pub package: RobotPackage,
    /// The `reach.toml` text.
    pub toml: String,
    /// What was chosen.
    pub report: DeriveReport,
}

/// SplitMix64: a tiny seeded generator, the same numbers on every target.
#[derive(Debug, Clone)]
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

fn random_q(robot: &Robot, rng: &mut Rng, shrink: f64) -> Vec<f64> {
    robot
        .limits()
        .map(|l| {
            let mid = 0.5 * (l.lower + l.upper);
            let half = 0.5 * (l.upper - l.lower) * shrink;
            rng.range(mid - half, mid + half)
        })
        .collect()
}

/// A point uniform in `b` (with zero extent along `flat`).
fn random_in(b: &Aabb, rng: &mut Rng) -> DVec3 {
    DVec3::new(
        rng.range(b.min.x, b.max.x),
        rng.range(b.min.y, b.max.y),
        rng.range(b.min.z, b.max.z),
    )
}

/// Derives a reach spec for the robot of `urdf`. `mesh` returns the bytes of a mesh file as the
/// URDF names it (`package://…`, a relative path), or `None` when it has no such file.
///
/// # Errors
/// A [`DeriveError`] naming the problem (a bad URDF, a missing or unreadable mesh, no home, no
/// reachable target box).
pub fn derive(
    urdf: &str,
    mesh: &mut dyn FnMut(&str) -> Option<Vec<u8>>,
    options: &DeriveOptions,
) -> Result<Derived, DeriveError> {
    let tip = match &options.tip {
        Some(name) => Tip::Named(name.clone()),
        None => Tip::Deepest,
    };
    let (mut robot, chain) = Robot::from_urdf_str_with(urdf, &ChainOptions { tip })?;

    // Joint ranges: continuous joints get a bounded one.
    let mut joints = Vec::new();
    for i in 0..robot.dof() {
        let joint = &robot.joints()[i];
        let (name, kind, limits) = (joint.name().to_owned(), joint.kind(), joint.limits());
        let bounded = !(limits.lower.is_finite() && limits.upper.is_finite());
        let range = if bounded {
            CONTINUOUS_RANGE
        } else {
            [limits.lower, limits.upper]
        };
        if bounded {
            robot = robot.with_limits(
                i,
                kinematics::Limits {
                    lower: range[0],
                    upper: range[1],
                },
            )?;
        }
        joints.push((name, kind, range, bounded));
    }

    // Colliders: one box per link.
    let (boxes, notes) = link_boxes(&robot, mesh)?;
    if boxes.is_empty() {
        return Err(DeriveError::NoColliders);
    }
    let colliders: Vec<kinematics::Collider> = boxes
        .iter()
        .map(|(link, local)| {
            let place = robot
                .links()
                .iter()
                .find(|l| &l.name == link)
                .map_or((kinematics::FrameRef::World, DAffine3::IDENTITY), |l| {
                    (l.frame, l.offset)
                });
            kinematics::Collider {
                name: link.clone(),
                link: link.clone(),
                frame: place.0,
                offset: place.1 * local.pose,
                geometry: Geometry::Box { size: local.size },
            }
        })
        .collect();
    let robot = robot.with_colliders(colliders);
    let link_position = |name: &str| robot.links().iter().position(|l| l.name == name);

    // The pair matrix.
    let n = robot.colliders().len();
    let all_pairs: Vec<(usize, usize)> = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .collect();
    let model = CollisionModel::new(&robot, &all_pairs).map_err(internal)?;
    let mut counts = vec![0usize; all_pairs.len()];
    let mut rng = Rng(options.seed ^ 0x5EED_0001);
    let mut placement = Placement::default();
    let samples = options.pair_samples.max(1);
    for _ in 0..samples {
        let q = random_q(&robot, &mut rng, 1.0);
        model.place(&robot, &q, &mut placement).map_err(internal)?;
        for pair in model.colliding_pairs(&placement).map_err(internal)? {
            if let Some(k) = all_pairs.iter().position(|&p| p == pair) {
                counts[k] += 1;
            }
        }
    }
    let name_of = |i: usize| robot.colliders()[i].name.clone();
    let (mut kept, mut adjacent, mut always, mut never) = (vec![], vec![], vec![], vec![]);
    let mut kept_idx = Vec::new();
    for (k, &(i, j)) in all_pairs.iter().enumerate() {
        let names = (name_of(i), name_of(j));
        let (li, lj) = (
            link_position(&robot.colliders()[i].link),
            link_position(&robot.colliders()[j].link),
        );
        let is_adjacent = matches!((li, lj), (Some(a), Some(b)) if a.abs_diff(b) == 1);
        if is_adjacent {
            adjacent.push(names);
        } else if counts[k] as f64 >= ALWAYS_FRACTION * samples as f64 {
            always.push(names);
        } else if counts[k] == 0 {
            never.push(names);
        } else {
            kept.push(names);
            kept_idx.push((i, j));
        }
    }
    let kept_model = CollisionModel::new(&robot, &kept_idx).map_err(internal)?;

    // Reach, and a plane the tool never leaves.
    let mut rng = Rng(options.seed ^ 0x5EED_0002);
    let base = robot.base().translation;
    let mut reach: f64 = 0.0;
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut candidates = Vec::new();
    for _ in 0..2000 {
        let q = random_q(&robot, &mut rng, 0.8);
        let p = robot.ee_pose(&q).map_err(internal)?.translation;
        reach = reach.max((p - base).length());
        lo = lo.min(p);
        hi = hi.max(p);
        candidates.push(q);
    }
    let reach = reach.max(1e-3);
    let planar_axis = (0..3).find(|&a| hi[a] - lo[a] < 1e-6 * reach);

    // Home.
    let conditioning = |q: &[f64]| -> Result<f64, DeriveError> {
        let j = robot.jacobian(q).map_err(internal)?;
        let scaled: Vec<[f64; 6]> = j
            .columns()
            .iter()
            .map(|c| [c[0] / reach, c[1] / reach, c[2] / reach, c[3], c[4], c[5]])
            .collect();
        Ok(kinematics::singular_values(&scaled, 6)
            .last()
            .copied()
            .unwrap_or(0.0))
    };
    let collision_free = |q: &[f64], placement: &mut Placement| -> Result<bool, DeriveError> {
        kept_model.place(&robot, q, placement).map_err(internal)?;
        Ok(!kept_model.self_collision(placement).map_err(internal)?)
    };
    let zero: Vec<f64> = robot
        .limits()
        .map(|l| {
            if l.contains(0.0) {
                0.0
            } else {
                0.5 * (l.lower + l.upper)
            }
        })
        .collect();
    const WELL_CONDITIONED: f64 = 0.05;
    let zero_ok = zero_qualifies(&robot, &zero)
        && collision_free(&zero, &mut placement)?
        && conditioning(&zero)? >= WELL_CONDITIONED;
    let home = if zero_ok {
        zero.clone()
    } else {
        let mut best: Option<(f64, &Vec<f64>)> = None;
        for q in &candidates {
            let c = conditioning(q)?;
            if c >= best.map_or(WELL_CONDITIONED, |b| b.0) && collision_free(q, &mut placement)? {
                best = Some((c, q));
            }
        }
        best.map(|b| b.1.clone()).ok_or(DeriveError::NoHome {
            samples: candidates.len() + 1,
        })?
    };
    let home_pose = robot.ee_pose(&home).map_err(internal)?;
    let home_tool = home_pose.translation;

    // Reachability as the env judges a command: IK from home to the point, holding the home
    // orientation, converged, not near-singular, and free of self-collision.
    let ik_config = IkConfig::default();
    let reaches = |p: DVec3, placement: &mut Placement| -> Result<bool, DeriveError> {
        let target = DAffine3 {
            matrix3: home_pose.matrix3,
            translation: p,
        };
        let s = ik::solve(&robot, &target, &home, &ik_config).map_err(internal)?;
        Ok(s.converged && !s.near_singular && collision_free(&s.theta, placement)?)
    };
    let flat = |mut b: Aabb| {
        if let Some(a) = planar_axis {
            // The tool stays in the home plane: the box is a thin slab around it.
            b.min[a] = home_tool[a] - 0.2 * DISTANCE_THRESHOLD;
            b.max[a] = home_tool[a] + 0.2 * DISTANCE_THRESHOLD;
        }
        b
    };
    let project = |mut p: DVec3| {
        if let Some(a) = planar_axis {
            p[a] = home_tool[a];
        }
        p
    };
    // Candidate boxes grow from near the home tool in six directions, their near face a gap
    // away from it (room for the E2 obstacle).
    let gap = 0.12 * reach;
    let mut boxes_found: Vec<Aabb> = Vec::new();
    for dir in [
        DVec3::NEG_Z,
        DVec3::X,
        DVec3::NEG_X,
        DVec3::Y,
        DVec3::NEG_Y,
        DVec3::Z,
    ] {
        if planar_axis.is_some_and(|a| dir[a] != 0.0) {
            continue;
        }
        let mut h = 0.02 * reach;
        let mut passed: Option<Aabb> = None;
        while h <= 0.15 * reach {
            let centre = home_tool + dir * (h + gap);
            let b = flat(Aabb::from_centre_size(centre, DVec3::splat(2.0 * h)));
            let mut rng = Rng(options.seed ^ 0x5EED_0003);
            let mut misses = 0;
            for _ in 0..64 {
                if !reaches(project(random_in(&b, &mut rng)), &mut placement)? {
                    misses += 1;
                    if misses > 1 {
                        break;
                    }
                }
            }
            if misses > 1 {
                break;
            }
            passed = Some(b);
            h *= 1.25;
        }
        boxes_found.extend(passed);
    }
    let volume = |b: &Aabb| {
        let s = b.size();
        (0..3)
            .filter(|&a| Some(a) != planar_axis)
            .map(|a| s[a])
            .product::<f64>()
    };
    // Largest first (a stable sort: ties keep the direction order).
    boxes_found.sort_by(|a, b| volume(b).total_cmp(&volume(a)));
    let largest = boxes_found.first().map_or(0.0, &volume);
    // The largest boxes (at least a third of the largest's volume) in turn, until one leaves
    // room for the E2 obstacle between it and the home tool.
    let mut chosen: Option<(Aabb, Aabb, Option<Obstacle>, f64)> = None;
    for candidate in boxes_found
        .iter()
        .copied()
        .filter(|b| volume(b) >= largest / 3.0)
    {
        let reaches_at = &reaches;
        let mut target_box = candidate;
        // Checked on more targets; shrunk about its centre while IK misses more than 3 %.
        const CHECKS: usize = 256;
        let mut reachable = 0.0;
        for _ in 0..8 {
            let mut rng = Rng(options.seed ^ 0x5EED_0004);
            let mut hits = 0;
            for _ in 0..CHECKS {
                if reaches_at(project(random_in(&target_box, &mut rng)), &mut placement)? {
                    hits += 1;
                }
            }
            reachable = hits as f64 / CHECKS as f64;
            if reachable >= 0.97 {
                break;
            }
            target_box = flat(Aabb::from_centre_size(
                target_box.centre(),
                target_box.size() * 0.85,
            ));
        }
        let pad = (target_box.size() * 0.3).max(DVec3::splat(0.02 * reach));
        let mut search_box = Aabb {
            min: target_box.min.min(home_tool - 0.05 * reach) - pad,
            max: target_box.max.max(home_tool + 0.05 * reach) + pad,
        };
        if let Some(a) = planar_axis {
            search_box.min[a] = home_tool[a] - DISTANCE_THRESHOLD;
            search_box.max[a] = home_tool[a] + DISTANCE_THRESHOLD;
        }

        // The E2 obstacle: between the home tool and the target box centre, clear of both.
        // On the straight line first; where the arm at home fills the line (a wrist that
        // points along it), beside the line, up and down before left and right (in the plane
        // for a planar arm), a growing distance off it.
        let mut obstacle = None;
        let entry = target_box.clamp(home_tool);
        let span = (entry - home_tool).length();
        let along = (entry - home_tool).normalize_or_zero();
        let (u, v) = match planar_axis {
            Some(a) => {
                let normal = DVec3::from_array(core::array::from_fn(|i| f64::from(i == a)));
                (along.cross(normal).normalize_or_zero(), DVec3::ZERO)
            }
            None => {
                let up = DVec3::Z - along * along.z;
                let u = if up.length() > 1e-6 {
                    up.normalize()
                } else {
                    along.any_orthonormal_vector()
                };
                (u, along.cross(u))
            }
        };
        let mut offsets = vec![DVec3::ZERO];
        for k in [0.3, 0.6, 0.9] {
            for side in [u, -u, v, -v] {
                if side != DVec3::ZERO {
                    offsets.push(side * (k * span));
                }
            }
        }
        'search: for (offset, t) in offsets
            .iter()
            .flat_map(|&o| [0.5, 0.6, 0.7, 0.4, 0.8].map(|t| (o, t)))
        {
            let mut radius = (0.25 * span).clamp(0.005, 0.05);
            for _ in 0..4 {
                let centre = home_tool + (entry - home_tool) * t + offset;
                // The paper's code tests the sphere as its box plus a 2 mm margin per side.
                let sphere = Obstacle {
                    centre,
                    radius,
                    aabb_size: DVec3::splat(2.0 * radius + 0.004),
                };
                let aabb = sphere.aabb();
                kept_model
                    .place(&robot, &home, &mut placement)
                    .map_err(internal)?;
                let hits_robot = kept_model
                    .obstacle_collision(&placement, &aabb)
                    .map_err(internal)?;
                if !hits_robot
                    && !aabb.intersects(&target_box)
                    && !aabb.contains(home_tool)
                    && search_box.contains_box(&aabb)
                {
                    obstacle = Some(sphere);
                    break 'search;
                }
                radius *= 0.7;
            }
        }

        let found = obstacle.is_some();
        if chosen.is_none() || found {
            chosen = Some((target_box, search_box, obstacle, reachable));
        }
        if found {
            break;
        }
    }
    let (target_box, search_box, obstacle, reachable) = chosen.ok_or(DeriveError::NoTargetBox)?;

    // The file.
    let id = options
        .id
        .clone()
        .unwrap_or_else(|| sanitize_id(robot.name()));
    let name = options.name.clone().unwrap_or_else(|| id.clone());
    let report = DeriveReport {
        chain,
        joints,
        colliders: notes,
        pairs_kept: kept,
        dropped_adjacent: adjacent,
        dropped_always: always,
        dropped_never: never,
        pair_samples: samples,
        home: home.clone(),
        home_is_zero: zero_ok,
        home_tool,
        reach,
        planar_axis,
        search_box,
        target_box,
        obstacle,
        reachable,
    };
    let toml = write_toml(&id, &name, &options.urdf_file, &robot, &boxes, &report);
    let package = RobotPackage::from_strs(urdf, &toml)?;
    Ok(Derived {
        package,
        toml,
        report,
    })
}

/// Zero qualifies as a home only away from every joint limit (a prismatic joint at its stop
/// would leave the tool no room).
fn zero_qualifies(robot: &Robot, q: &[f64]) -> bool {
    robot.limits().zip(q).all(|(l, &v)| {
        let margin = 0.05 * (l.upper - l.lower);
        v >= l.lower + margin && v <= l.upper - margin
    })
}

fn sanitize_id(name: &str) -> String {
    let id: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    if id.is_empty() { "robot".into() } else { id }
}

/// The bounding points of a primitive placed by `pose` in the link frame.
fn primitive_box(geometry: &Geometry) -> Option<DVec3> {
    Some(match geometry {
        Geometry::Box { size } => *size,
        Geometry::Cylinder { radius, length } => DVec3::new(2.0 * radius, 2.0 * radius, *length),
        Geometry::Capsule { radius, length } => {
            DVec3::new(2.0 * radius, 2.0 * radius, length + 2.0 * radius)
        }
        Geometry::Sphere { radius } => DVec3::splat(2.0 * radius),
        Geometry::Mesh { .. } => return None,
    })
}

/// The mesh files [`derive`] asks its lookup for, as the URDF names them, with their links, in
/// link order: per link, the meshes of its `<collision>` shapes, else of its `<visual>` shapes
/// (a link with one primitive shape needs none). A page that gathers a robot's files from a
/// drop lists what it still lacks with this before deriving.
///
/// # Errors
/// [`DeriveError::Robot`] for a bad URDF or a tip it lacks.
pub fn mesh_files(urdf: &str, tip: Option<&str>) -> Result<Vec<(String, String)>, DeriveError> {
    let tip = match tip {
        Some(name) => Tip::Named(name.to_owned()),
        None => Tip::Deepest,
    };
    let (robot, _) = Robot::from_urdf_str_with(urdf, &ChainOptions { tip })?;
    let mut out = Vec::new();
    for link in robot.links() {
        let collision: Vec<&Geometry> = robot
            .colliders()
            .iter()
            .filter(|c| c.link == link.name)
            .map(|c| &c.geometry)
            .collect();
        let shapes = if collision.is_empty() {
            robot
                .visuals()
                .iter()
                .filter(|v| v.link == link.name)
                .map(|v| &v.geometry)
                .collect()
        } else {
            collision
        };
        for geometry in shapes {
            if let Geometry::Mesh { filename, .. } = geometry
                && !out.iter().any(|(_, f): &(String, String)| f == filename)
            {
                out.push((link.name.clone(), filename.clone()));
            }
        }
    }
    Ok(out)
}

type LinkBoxes = (Vec<(String, Obb)>, Vec<ColliderNote>);

/// One box per link (in the link's frame) and a note per link.
fn link_boxes(
    robot: &Robot,
    mesh: &mut dyn FnMut(&str) -> Option<Vec<u8>>,
) -> Result<LinkBoxes, DeriveError> {
    let mut boxes = Vec::new();
    let mut notes = Vec::new();
    for link in robot.links() {
        let to_link = link.offset.inverse();
        let collision: Vec<(DAffine3, &Geometry)> = robot
            .colliders()
            .iter()
            .filter(|c| c.link == link.name)
            .map(|c| (to_link * c.offset, &c.geometry))
            .collect();
        let visual: Vec<(DAffine3, &Geometry)> = robot
            .visuals()
            .iter()
            .filter(|v| v.link == link.name)
            .map(|v| (to_link * v.offset, &v.geometry))
            .collect();
        let (source, shapes) = if !collision.is_empty() {
            (ColliderSource::Collision, collision)
        } else if !visual.is_empty() {
            (ColliderSource::Visual, visual)
        } else {
            notes.push(ColliderNote {
                link: link.name.clone(),
                source: ColliderSource::None,
                shapes: vec![],
                size: DVec3::ZERO,
            });
            continue;
        };
        let mut labels = Vec::new();
        let single = if let [(pose, geometry)] = shapes.as_slice() {
            primitive_box(geometry).map(|size| Obb { pose: *pose, size })
        } else {
            None
        };
        let fitted = match single {
            Some(b) => {
                labels.push(shape_label(shapes[0].1));
                b
            }
            None => {
                let mut points = Vec::new();
                for (pose, geometry) in &shapes {
                    labels.push(shape_label(geometry));
                    match geometry {
                        Geometry::Mesh { filename, scale } => {
                            let bytes = mesh(filename).ok_or_else(|| DeriveError::MissingMesh {
                                link: link.name.clone(),
                                file: filename.clone(),
                            })?;
                            let vertices = mesh_vertices(filename, &bytes).map_err(|source| {
                                DeriveError::Mesh {
                                    link: link.name.clone(),
                                    source,
                                }
                            })?;
                            points.extend(
                                vertices.iter().map(|v| pose.transform_point3(*v * *scale)),
                            );
                        }
                        other => {
                            if let Some(size) = primitive_box(other) {
                                points.extend(obb::corners(pose, size));
                            }
                        }
                    }
                }
                fit_box(&points)
            }
        };
        notes.push(ColliderNote {
            link: link.name.clone(),
            source,
            shapes: labels,
            size: fitted.size,
        });
        boxes.push((link.name.clone(), fitted));
    }
    Ok((boxes, notes))
}

fn shape_label(geometry: &Geometry) -> String {
    match geometry {
        Geometry::Box { .. } => "box".into(),
        Geometry::Cylinder { .. } => "cylinder".into(),
        Geometry::Capsule { .. } => "capsule".into(),
        Geometry::Sphere { .. } => "sphere".into(),
        Geometry::Mesh { filename, .. } => format!("mesh {filename}"),
    }
}

fn v3(v: DVec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

fn rpy_of(m: &DMat3) -> DVec3 {
    let (yaw, pitch, roll) = m.to_euler(EulerRot::ZYX);
    DVec3::new(roll, pitch, yaw)
}

fn quote(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn write_toml(
    id: &str,
    name: &str,
    urdf_file: &str,
    robot: &Robot,
    boxes: &[(String, Obb)],
    r: &DeriveReport,
) -> String {
    let mut t = String::new();
    let w = &mut t;
    // `write!` into a String cannot fail.
    macro_rules! line {
        ($($arg:tt)*) => { { let _ = writeln!(w, $($arg)*); } };
    }
    line!(
        "# Reach spec of {name}, derived from its URDF by `cargo xtask robots --derive` (seeded:"
    );
    line!(
        "# the same URDF gives the same file). Edit freely: it loads as the six robots' specs do."
    );
    line!("id = {}", quote(id));
    line!("name = {}", quote(name));
    line!("urdf = {}", quote(urdf_file));
    line!();
    line!("[chain]");
    line!(
        "# The chain runs from `{}` to this link; the tool frame is its frame.",
        r.chain.root
    );
    line!("tip = {}", quote(&r.chain.tip));
    let bounded: Vec<_> = r.joints.iter().filter(|j| j.3).collect();
    if !bounded.is_empty() {
        line!();
        line!("# Continuous joints, given a bounded range.");
        line!("[chain.limits]");
        for (joint, _, range, _) in bounded {
            line!("{} = [{:?}, {:?}]", quote(joint), range[0], range[1]);
        }
    }
    line!();
    line!("[collision]");
    line!(
        "# Pairs tested for self-collision: every pair of link boxes less adjacent links, pairs in"
    );
    line!(
        "# collision in >= 95 % of {} random configurations and pairs never in collision in them.",
        r.pair_samples
    );
    line!("self_pairs = [");
    for (a, b) in &r.pairs_kept {
        line!("  [{}, {}],", quote(a), quote(b));
    }
    line!("]");
    for (link, b) in boxes {
        line!();
        line!("# The oriented box around link `{link}`'s geometry, in the link's frame.");
        line!("[[collision.boxes]]");
        line!("name = {}", quote(link));
        line!("link = {}", quote(link));
        line!("centre = {}", v3(b.pose.translation));
        line!("rpy = {}", v3(rpy_of(&b.pose.matrix3)));
        line!("size = {}", v3(b.size));
    }
    let home = |w: &mut String, env: &str| {
        let _ = writeln!(w, "\n[{env}.home]");
        for (joint, q) in robot.joints().iter().zip(&r.home) {
            let _ = writeln!(w, "{} = {:?}", quote(joint.name()), q);
        }
    };
    let boxes_of = |w: &mut String, env: &str| {
        let _ = writeln!(
            w,
            "\n[{env}.search_box]\nmin = {}\nmax = {}",
            v3(r.search_box.min),
            v3(r.search_box.max)
        );
        let _ = writeln!(
            w,
            "\n[{env}.target_box]\nmin = {}\nmax = {}",
            v3(r.target_box.min),
            v3(r.target_box.max)
        );
    };
    // A planar arm's tool cannot leave its plane: commands do not move it along the normal.
    let fixed = |w: &mut String| {
        if let Some(a) = r.planar_axis {
            let _ = writeln!(
                w,
                "# The tool stays in its plane: actions do not move it along {}.\nfixed_axes = [\"{}\"]",
                ['x', 'y', 'z'][a],
                ['x', 'y', 'z'][a]
            );
        }
    };
    line!();
    line!("[e1]");
    line!("# E1: reach a random target, no obstacle (the paper's threshold and episode length).");
    line!("max_episode_steps = {MAX_EPISODE_STEPS}");
    line!("distance_threshold = {DISTANCE_THRESHOLD:?}");
    fixed(w);
    home(w, "e1");
    boxes_of(w, "e1");
    if let Some(o) = &r.obstacle {
        line!();
        line!("[e2]");
        line!(
            "# E2: past a static sphere between the home tool position and the target box centre."
        );
        line!("max_episode_steps = {MAX_EPISODE_STEPS}");
        line!("distance_threshold = {DISTANCE_THRESHOLD:?}");
        fixed(w);
        home(w, "e2");
        boxes_of(w, "e2");
        line!();
        line!("[e2.obstacle]");
        line!("centre = {}", v3(o.centre));
        line!("radius = {:?}", o.radius);
        line!("aabb_size = {}", v3(o.aabb_size));
        let region = Aabb {
            min: o.aabb().min.min(r.target_box.min),
            max: o.aabb().max.max(r.target_box.max),
        };
        line!();
        line!("[e3]");
        line!(
            "# E3: an observed sphere drawn every episode between E2's obstacle and the targets."
        );
        line!("max_episode_steps = {MAX_EPISODE_STEPS}");
        line!("distance_threshold = {DISTANCE_THRESHOLD:?}");
        line!("failure_penalty = 1.0");
        fixed(w);
        home(w, "e3");
        boxes_of(w, "e3");
        line!();
        line!("[e3.random_obstacle]");
        line!(
            "region = {{ min = {}, max = {} }}",
            v3(region.min),
            v3(region.max)
        );
        line!("radius = [{:?}, {:?}]", o.radius, 2.0 * o.radius);
        line!("observed = true");
    }
    t
}

impl fmt::Display for DeriveReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let c = &self.chain;
        writeln!(
            f,
            "chain: {} -> {} ({} joints){}",
            c.root,
            c.tip,
            self.joints.len(),
            if c.tip_chosen {
                " — the tree branches: the tip is its deepest leaf (name another with --tip)"
            } else {
                ""
            }
        )?;
        if !c.dropped_links.is_empty() {
            writeln!(
                f,
                "  links off the chain, dropped: {}",
                c.dropped_links.join(", ")
            )?;
        }
        if !c.frozen_mimic.is_empty() {
            writeln!(
                f,
                "  mimic joints held at their offset: {}",
                c.frozen_mimic.join(", ")
            )?;
        }
        writeln!(f, "joints:")?;
        for (name, kind, range, bounded) in &self.joints {
            writeln!(
                f,
                "  {name:<20} {:<9} [{:+.4}, {:+.4}]{}",
                format!("{kind:?}").to_lowercase(),
                range[0],
                range[1],
                if *bounded {
                    "  (continuous: bounded here)"
                } else {
                    ""
                }
            )?;
        }
        writeln!(f, "colliders (one box per link):")?;
        for n in &self.colliders {
            match n.source {
                ColliderSource::None => {
                    writeln!(f, "  {:<20} none: no collision or visual geometry", n.link)?
                }
                s => writeln!(
                    f,
                    "  {:<20} {:.3} x {:.3} x {:.3} m from {} ({})",
                    n.link,
                    n.size.x,
                    n.size.y,
                    n.size.z,
                    if s == ColliderSource::Collision {
                        "collision"
                    } else {
                        "visual"
                    },
                    n.shapes.join(", ")
                )?,
            }
        }
        let list = |v: &[(String, String)]| {
            v.iter()
                .map(|(a, b)| format!("{a}–{b}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            f,
            "self-collision pairs ({} samples): {} kept, {} dropped ({} adjacent, {} always, {} never)",
            self.pair_samples,
            self.pairs_kept.len(),
            self.dropped_adjacent.len() + self.dropped_always.len() + self.dropped_never.len(),
            self.dropped_adjacent.len(),
            self.dropped_always.len(),
            self.dropped_never.len()
        )?;
        writeln!(f, "  kept: {}", list(&self.pairs_kept))?;
        if !self.dropped_always.is_empty() {
            writeln!(f, "  always in collision: {}", list(&self.dropped_always))?;
        }
        writeln!(
            f,
            "home: {} ({}), tool at {}",
            self.home
                .iter()
                .map(|q| format!("{q:.4}"))
                .collect::<Vec<_>>()
                .join(", "),
            if self.home_is_zero {
                "zero"
            } else {
                "best-conditioned sample"
            },
            v3r(self.home_tool)
        )?;
        if let Some(a) = self.planar_axis {
            writeln!(
                f,
                "  the tool never leaves the plane {} = {:.4}: the boxes are thin slabs, and commands hold {} (fixed_axes)",
                ['x', 'y', 'z'][a],
                self.home_tool[a],
                ['x', 'y', 'z'][a]
            )?;
        }
        writeln!(f, "reach ≈ {:.3} m", self.reach)?;
        writeln!(
            f,
            "search box: {} .. {}",
            v3r(self.search_box.min),
            v3r(self.search_box.max)
        )?;
        writeln!(
            f,
            "target box: {} .. {} ({:.1} % of 256 seeded targets reached by IK from home)",
            v3r(self.target_box.min),
            v3r(self.target_box.max),
            100.0 * self.reachable
        )?;
        match &self.obstacle {
            Some(o) => writeln!(
                f,
                "e2 obstacle: sphere r = {:.4} m at {}",
                o.radius,
                v3r(o.centre)
            ),
            None => writeln!(
                f,
                "e2 obstacle: none fits between the home tool and the targets (no [e2], [e3])"
            ),
        }
    }
}

fn v3r(v: DVec3) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", v.x, v.y, v.z)
}

/// The relative paths to try for a mesh the URDF names, most specific first: `package://pkg/a/b`
/// gives `a/b` then `pkg/a/b` (the URDF's folder is often the package's or its parent); a
/// `file://` path gives the path; anything else is itself.
pub fn mesh_candidates(filename: &str) -> Vec<String> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let mut out = Vec::new();
        if let Some((_, inner)) = rest.split_once('/') {
            out.push(inner.to_owned());
        }
        out.push(rest.to_owned());
        out
    } else if let Some(rest) = filename.strip_prefix("file://") {
        vec![rest.to_owned()]
    } else {
        vec![filename.to_owned()]
    }
}

/// [`derive`] for a URDF file, its meshes read beside it (native targets only): a mesh is looked
/// for at each of [`mesh_candidates`] relative to the URDF's folder, its parent and grandparent.
///
/// # Errors
/// As [`derive`]; an unreadable URDF is [`kinematics::RobotError::Io`].
#[cfg(not(target_family = "wasm"))]
pub fn from_urdf_file(
    path: &std::path::Path,
    options: &DeriveOptions,
) -> Result<Derived, DeriveError> {
    let text = std::fs::read_to_string(path).map_err(|e| kinematics::RobotError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let dir = path.parent().unwrap_or(std::path::Path::new("."));
    let roots: Vec<&std::path::Path> = dir.ancestors().take(3).collect();
    let mut lookup = |name: &str| -> Option<Vec<u8>> {
        for candidate in mesh_candidates(name) {
            let candidate_path = std::path::Path::new(&candidate);
            if candidate_path.is_absolute() {
                if let Ok(bytes) = std::fs::read(candidate_path) {
                    return Some(bytes);
                }
                continue;
            }
            for root in &roots {
                if let Ok(bytes) = std::fs::read(root.join(candidate_path)) {
                    return Some(bytes);
                }
            }
        }
        None
    };
    let mut options = options.clone();
    if options.urdf_file == DeriveOptions::default().urdf_file
        && let Some(file) = path.file_name()
    {
        options.urdf_file = file.to_string_lossy().into_owned();
    }
    derive(&text, &mut lookup, &options)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mesh_paths_are_tried_inside_and_beside_the_package() {
        assert_eq!(
            mesh_candidates("package://arm/meshes/a.stl"),
            ["meshes/a.stl", "arm/meshes/a.stl"]
        );
        assert_eq!(mesh_candidates("file:///x/a.obj"), ["/x/a.obj"]);
        assert_eq!(mesh_candidates("a.obj"), ["a.obj"]);
    }

    #[test]
    fn the_meshes_a_derivation_asks_for_are_listed_before_it_runs() {
        let urdf = include_str!("../../../../tests/robots/mesh_arm/mesh_arm.urdf");
        let files = mesh_files(urdf, None).unwrap();
        assert_eq!(files.len(), 7, "{files:?}");
        assert_eq!(
            files[0],
            (
                "base_link".to_owned(),
                "package://mesh_arm/meshes/base_link.stl".to_owned()
            )
        );
        assert!(files.iter().any(|(_, f)| f == "meshes/shoulder_link.STL"));
        assert!(mesh_files("<robot", None).is_err());
    }
}
