//! Robots that look like themselves: procedural visuals of reachlab's own (no vendor meshes),
//! built from the kinematic chain and sized from the colliders.
//!
//! - **Joint housings**: a cylinder along each joint's axis at its origin (the modified-DH frame
//!   of the joint lies on the axis), as wide as the joint's link collider is thin, with caps
//!   on both faces.
//! - **Links**: capsules between consecutive joint origins (base → first joint → … → tool);
//!   a link whose length changes (after a prismatic joint) is a cylinder, so the renderer's
//!   capsule cache does not churn.
//! - **Base and fixed bodies** (the IRB 14000's torso, the linear axis' track): the colliders
//!   on the world and base frames as solid boxes, the pedestal as a cylinder.
//! - **Colours** by maker: Universal Robots light grey with blue caps, ABB white and grey,
//!   Epson white with dark grey caps ([`Palette::of`]).
//!
//! The collider boxes themselves stay under "show the colliders" ([`crate::scene`]).

use glam::{DVec3, Mat4, Quat, Vec3};
use kinematics::{FrameRef, Frames, Geometry, JointKind, Robot};
use render::{Color, MeshInstance, Shape};

use crate::scene::affine_to_mat4;

/// A maker's colours.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Palette {
    /// Links.
    pub link: Color,
    /// Joint housings.
    pub housing: Color,
    /// The caps on the housings' faces.
    pub cap: Color,
    /// Base, pedestal and fixed bodies.
    pub base: Color,
}

impl Palette {
    /// Universal Robots: light grey aluminium, blue joint caps.
    pub const UR: Palette = Palette {
        link: [0.80, 0.82, 0.84, 1.0],
        housing: [0.86, 0.87, 0.89, 1.0],
        cap: [0.13, 0.42, 0.76, 1.0],
        base: [0.80, 0.82, 0.84, 1.0],
    };
    /// ABB: white casting, grey joints.
    pub const ABB: Palette = Palette {
        link: [0.94, 0.94, 0.92, 1.0],
        housing: [0.93, 0.93, 0.91, 1.0],
        cap: [0.55, 0.57, 0.60, 1.0],
        base: [0.62, 0.64, 0.67, 1.0],
    };
    /// Epson: white arms, dark grey caps and base trim.
    pub const EPSON: Palette = Palette {
        link: [0.95, 0.95, 0.94, 1.0],
        housing: [0.92, 0.92, 0.91, 1.0],
        cap: [0.28, 0.30, 0.33, 1.0],
        base: [0.90, 0.90, 0.89, 1.0],
    };
    /// Any other robot.
    pub const NEUTRAL: Palette = Palette {
        link: [0.72, 0.74, 0.77, 1.0],
        housing: [0.65, 0.67, 0.70, 1.0],
        cap: [0.35, 0.37, 0.40, 1.0],
        base: [0.45, 0.46, 0.48, 1.0],
    };

    /// The palette of robot `id` by its maker (`ur3` → [`UR`](Self::UR), `abb_…` →
    /// [`ABB`](Self::ABB), `epson_…` → [`EPSON`](Self::EPSON)).
    pub fn of(id: &str) -> Palette {
        if id.starts_with("ur") {
            Self::UR
        } else if id.starts_with("abb") {
            Self::ABB
        } else if id.starts_with("epson") {
            Self::EPSON
        } else {
            Self::NEUTRAL
        }
    }
}

/// The thinnest a housing or link is drawn (m).
const MIN_RADIUS: f64 = 0.008;
/// The thickest a housing is drawn (m).
const MAX_RADIUS: f64 = 0.09;
/// Colliders thinner than this (m) are markers, not bodies: they do not size anything.
const DEGENERATE: f64 = 0.005;

/// The half-extent of the thinnest side of the non-degenerate box colliders on `frame`.
fn collider_radius(robot: &Robot, frame: FrameRef) -> Option<f64> {
    robot
        .colliders()
        .iter()
        .filter(|c| c.frame == frame)
        .filter_map(|c| match c.geometry {
            Geometry::Box { size } => Some(size.min_element()),
            Geometry::Cylinder { radius, .. } | Geometry::Capsule { radius, .. } => {
                Some(2.0 * radius)
            }
            Geometry::Sphere { radius } => Some(2.0 * radius),
            Geometry::Mesh { .. } => None,
        })
        .filter(|&thin| thin > DEGENERATE)
        .map(|thin| 0.5 * thin)
        .reduce(f64::max)
}

/// A radius per joint: its link collider's (clamped), else the previous joint's, slimmed.
pub fn joint_radii(robot: &Robot) -> Vec<f64> {
    let mut radii: Vec<f64> = Vec::with_capacity(robot.dof());
    let base = collider_radius(robot, FrameRef::Base).unwrap_or(0.04);
    for k in 0..robot.dof() {
        let previous = radii.last().copied().unwrap_or(base);
        let r = collider_radius(robot, FrameRef::Joint(k)).unwrap_or(0.8 * previous);
        radii.push(r.clamp(MIN_RADIUS, MAX_RADIUS));
    }
    radii
}

fn vec3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// A cylinder of `radius` from `a` to `b`.
fn cylinder(a: Vec3, b: Vec3, radius: f32, color: Color) -> Option<MeshInstance> {
    let length = a.distance(b);
    (length > 1e-5).then(|| MeshInstance {
        shape: Shape::Cylinder,
        transform: Mat4::from_scale_rotation_translation(
            Vec3::new(radius, radius, length),
            Quat::from_rotation_arc(Vec3::Z, (b - a) / length),
            0.5 * (a + b),
        ),
        color,
    })
}

/// A capsule of `radius` whose straight part runs from `a` to `b` (sizes rounded to 0.1 mm so
/// that one robot's capsules share a few meshes).
fn capsule(a: Vec3, b: Vec3, radius: f32, color: Color) -> Option<MeshInstance> {
    let length = a.distance(b);
    let round = |v: f32| (v * 1e4).round() / 1e4;
    (length > 1e-5).then(|| MeshInstance {
        shape: Shape::Capsule {
            radius: round(radius),
            half_length: round(0.5 * length),
        },
        transform: Mat4::from_rotation_translation(
            Quat::from_rotation_arc(Vec3::Z, (b - a) / length),
            0.5 * (a + b),
        ),
        color,
    })
}

/// Appends the procedural visuals of `robot` (id `robot_id`, for its maker's colours) at
/// `frames`.
pub fn robot_meshes(robot: &Robot, robot_id: &str, frames: &Frames, out: &mut Vec<MeshInstance>) {
    let palette = Palette::of(robot_id);
    let radii = joint_radii(robot);
    fixed_bodies(robot, frames, &palette, out);

    // The chain of origins: base, every joint, the tool.
    let mut origins = Vec::with_capacity(robot.dof() + 2);
    origins.push(vec3(frames.base.translation));
    for frame in &frames.joints {
        origins.push(vec3(frame.translation));
    }
    origins.push(vec3(frames.ee.translation));
    for (k, pair) in origins.windows(2).enumerate() {
        // Link k runs into joint k (k = dof: into the tool); it is rigid unless joint k slides.
        let (r_from, r_to) = (
            k.checked_sub(1)
                .map_or(radii.first().copied(), |j| radii.get(j).copied()),
            radii.get(k).copied().or(radii.last().copied()),
        );
        let radius = 0.72 * r_from.unwrap_or(0.03).min(r_to.unwrap_or(0.03));
        let slides = robot
            .joints()
            .get(k)
            .is_some_and(|j| j.kind() == JointKind::Prismatic);
        let link = if slides {
            cylinder(pair[0], pair[1], radius as f32, palette.link)
        } else {
            capsule(pair[0], pair[1], radius as f32, palette.link)
        };
        out.extend(link);
    }

    for ((joint, frame), &r) in robot.joints().iter().zip(&frames.joints).zip(&radii) {
        let axis = vec3(frame.matrix3 * joint.axis()).normalize_or_zero();
        if axis == Vec3::ZERO {
            continue;
        }
        let centre = vec3(frame.translation);
        let (r, half) = (r as f32, r as f32);
        out.extend(cylinder(
            centre - axis * half,
            centre + axis * half,
            r,
            palette.housing,
        ));
        for side in [-1.0f32, 1.0] {
            let face = centre + axis * (side * half);
            out.extend(cylinder(
                face,
                face + axis * (side * 0.14 * r),
                0.94 * r,
                palette.cap,
            ));
        }
    }

    // A flange at the tool, along the tool's z.
    let ee = affine_to_mat4(&frames.ee);
    let tool_z = ee.transform_vector3(Vec3::Z).normalize_or_zero();
    let r_tool = 0.6 * radii.last().copied().unwrap_or(0.02) as f32;
    let tip = vec3(frames.ee.translation);
    out.extend(cylinder(
        tip - tool_z * (0.25 * r_tool),
        tip,
        r_tool,
        palette.cap,
    ));
}

/// The colliders on the world and base frames as solid boxes; a base collider about as wide
/// as it is deep becomes a cylindrical pedestal.
fn fixed_bodies(robot: &Robot, frames: &Frames, palette: &Palette, out: &mut Vec<MeshInstance>) {
    for collider in robot.colliders() {
        if !matches!(collider.frame, FrameRef::World | FrameRef::Base) {
            continue;
        }
        let Geometry::Box { size } = collider.geometry else {
            continue;
        };
        if size.min_element() <= DEGENERATE {
            continue;
        }
        let Some(frame) = frames.get(collider.frame) else {
            continue;
        };
        let pose = affine_to_mat4(&(frame * collider.offset));
        let (wide, deep) = (size.x.max(size.y), size.x.min(size.y));
        let round = collider.frame == FrameRef::Base && wide < 1.3 * deep;
        let (shape, scale) = if round {
            let r = (0.5 * deep) as f32;
            (Shape::Cylinder, Vec3::new(r, r, size.z as f32))
        } else {
            (Shape::Box, size.as_vec3())
        };
        out.push(MeshInstance {
            shape,
            transform: pose * Mat4::from_scale(scale),
            color: palette.base,
        });
    }
}

#[cfg(test)]
mod tests {
    use robots::EnvId;

    use super::*;

    #[test]
    fn every_robot_gets_housings_links_and_its_makers_colours() {
        for id in robots::BUILTIN {
            let package = robots::builtin(id).unwrap();
            let robot = &package.robot;
            let home = &package.spec.env(EnvId::E1).unwrap().home;
            let frames = robot.forward_kinematics(home).unwrap();
            let mut meshes = Vec::new();
            robot_meshes(robot, id, &frames, &mut meshes);
            let palette = Palette::of(id);
            let housings = meshes.iter().filter(|m| m.color == palette.housing).count();
            assert_eq!(housings, robot.dof(), "{id}: one housing per joint");
            let caps = meshes.iter().filter(|m| m.color == palette.cap).count();
            assert_eq!(
                caps,
                2 * robot.dof() + 1,
                "{id}: two caps per joint and a flange"
            );
            let links = meshes.iter().filter(|m| m.color == palette.link).count();
            assert!(links >= robot.dof() / 2, "{id}: {links} links");
            for m in &meshes {
                assert!(m.transform.is_finite(), "{id}");
                assert!(m.transform.determinant() > 0.0, "{id}");
            }
            // Each housing sits on its joint's origin and points along its axis.
            for ((joint, frame), r) in robot
                .joints()
                .iter()
                .zip(&frames.joints)
                .zip(joint_radii(robot))
            {
                assert!((MIN_RADIUS..=MAX_RADIUS).contains(&r), "{id}: {r}");
                let axis = (frame.matrix3 * joint.axis()).normalize();
                let centre = frame.translation.as_vec3();
                // (Two joints may share an origin, as the UR3's shoulder joints do.)
                let found = meshes.iter().any(|m| {
                    let along = m.transform.transform_vector3(Vec3::Z).normalize();
                    m.color == palette.housing
                        && m.transform
                            .transform_point3(Vec3::ZERO)
                            .abs_diff_eq(centre, 1e-5)
                        && along.dot(axis.as_vec3()).abs() > 0.999
                });
                assert!(
                    found,
                    "{id}: no housing along {} at its origin",
                    joint.name()
                );
            }
        }
        assert_eq!(Palette::of("ur3"), Palette::UR);
        assert_eq!(Palette::of("abb_irb_14000_left"), Palette::ABB);
        assert_eq!(Palette::of("epson_ls3_b401s"), Palette::EPSON);
        assert_eq!(Palette::of("kuka"), Palette::NEUTRAL);
    }

    #[test]
    fn rigid_links_are_capsules_and_sliding_ones_cylinders() {
        let package = robots::builtin("epson_ls3_b401s").unwrap();
        let robot = &package.robot;
        let home = &package.spec.env(EnvId::E1).unwrap().home;
        let frames = robot.forward_kinematics(home).unwrap();
        let mut meshes = Vec::new();
        robot_meshes(robot, "epson_ls3_b401s", &frames, &mut meshes);
        let links: Vec<_> = meshes
            .iter()
            .filter(|m| m.color == Palette::EPSON.link)
            .collect();
        assert!(
            links
                .iter()
                .any(|m| matches!(m.shape, Shape::Capsule { .. }))
        );
        assert!(
            links.iter().any(|m| m.shape == Shape::Cylinder),
            "the quill slides"
        );
        // The pedestal is the base collider, as a solid.
        assert!(meshes.iter().any(|m| m.color == Palette::EPSON.base));
    }
}
