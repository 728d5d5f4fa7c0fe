//! URDF document → [`Robot`].

use std::collections::HashMap;

use glam::{DAffine3, DMat3, DVec3};

use crate::robot::{Axis, Collider, FrameRef, Geometry, Joint, JointKind, Limits, Link, Visual};
use crate::{MAX_DOF, Robot, RobotError};

impl Robot {
    /// Parses a URDF document.
    ///
    /// # Errors
    /// A [`RobotError`] naming the problem: unreadable XML, a missing or repeated link, a loop, a
    /// branching chain, an unsupported joint type, a non-finite number, inverted limits, …
    pub fn from_urdf_str(text: &str) -> Result<Self, RobotError> {
        check_document_size(text)?;
        let doc = urdf_rs::read_from_string(text).map_err(|e| {
            // urdf-rs reports an unknown joint type as a serde variant error without the joint
            // name; find the offending joint so that the error names it.
            unknown_joint_type(text).unwrap_or(RobotError::Urdf {
                message: e.to_string(),
            })
        })?;
        from_document(&doc, &ChainOptions::default()).map(|(robot, _)| robot)
    }

    /// Parses a URDF document that may be a tree: the chain runs from the root to the tip that
    /// `options` names (or the deepest leaf); links off the chain are dropped, `mimic` joints on
    /// it are held fixed. Also says what it chose.
    ///
    /// # Errors
    /// As [`Robot::from_urdf_str`], plus [`RobotError::UnknownTip`] and
    /// [`RobotError::AmbiguousTip`]; a document over the size limits of [`check_document_size`]
    /// is refused before it is parsed.
    pub fn from_urdf_str_with(
        text: &str,
        options: &ChainOptions,
    ) -> Result<(Self, ChainReport), RobotError> {
        check_document_size(text)?;
        let doc = urdf_rs::read_from_string(text).map_err(|e| {
            unknown_joint_type(text).unwrap_or(RobotError::Urdf {
                message: e.to_string(),
            })
        })?;
        from_document(&doc, options)
    }

    /// Reads and parses a URDF file (native targets only).
    ///
    /// # Errors
    /// [`RobotError::Io`] when the file cannot be read, else as [`Robot::from_urdf_str`].
    #[cfg(not(target_family = "wasm"))]
    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self, RobotError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| RobotError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&text)
    }
}

/// Which link the chain ends at.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Tip {
    /// The document must be a serial chain (what [`Robot::from_urdf_str`] reads).
    #[default]
    Serial,
    /// The deepest leaf of the tree (refused when several leaves are equally deep).
    Deepest,
    /// This link.
    Named(String),
}

/// How [`Robot::from_urdf_str_with`] picks the chain of a tree.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ChainOptions {
    /// The tip link.
    pub tip: Tip,
}

/// What [`Robot::from_urdf_str_with`] chose and changed.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ChainReport {
    /// The root link.
    pub root: String,
    /// The tip link (the tool frame).
    pub tip: String,
    /// The tree branches and the tip was chosen as its deepest leaf.
    pub tip_chosen: bool,
    /// Links off the chain (dropped with their geometry).
    pub dropped_links: Vec<String>,
    /// `mimic` joints on the chain, held fixed.
    pub frozen_mimic: Vec<String>,
    /// `continuous` joints on the chain (unbounded).
    pub continuous: Vec<String>,
}

/// The largest URDF text read (bytes).
pub const MAX_URDF_BYTES: usize = 8 << 20;
/// The most `<link>` elements read.
pub const MAX_URDF_LINKS: usize = 1024;
/// The deepest element nesting read.
pub const MAX_XML_DEPTH: usize = 64;

/// Refuses, before any XML parser sees it, a document that is too large, has too many links,
/// nests too deeply or declares a DTD (entity expansion): a URDF needs none of these, and the
/// parsers below would spend memory on them.
///
/// # Errors
/// [`RobotError::TooLarge`] or [`RobotError::Refused`].
pub fn check_document_size(text: &str) -> Result<(), RobotError> {
    if text.len() > MAX_URDF_BYTES {
        return Err(RobotError::TooLarge {
            what: "bytes",
            found: text.len(),
            max: MAX_URDF_BYTES,
        });
    }
    if text.contains("<!DOCTYPE") || text.contains("<!ENTITY") {
        return Err(RobotError::Refused {
            reason: "the document declares a DTD or entities (<!DOCTYPE / <!ENTITY>), which URDF does not use",
        });
    }
    let links = text.matches("<link").count();
    if links > MAX_URDF_LINKS {
        return Err(RobotError::TooLarge {
            what: "links",
            found: links,
            max: MAX_URDF_LINKS,
        });
    }
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0usize;
    while let Some(at) = bytes[i..].iter().position(|&b| b == b'<') {
        let start = i + at;
        let rest = &text[start..];
        if rest.starts_with("<!--") {
            i = rest.find("-->").map_or(bytes.len(), |e| start + e + 3);
            continue;
        }
        let Some(end) = rest.find('>') else { break };
        let tag = &rest[..=end];
        if tag.starts_with("</") {
            depth = depth.saturating_sub(1);
        } else if !tag.starts_with("<?") && !tag.starts_with("<!") && !tag.ends_with("/>") {
            depth += 1;
            if depth > MAX_XML_DEPTH {
                return Err(RobotError::TooLarge {
                    what: "element nesting levels",
                    found: depth,
                    max: MAX_XML_DEPTH,
                });
            }
        }
        i = start + end + 1;
    }
    Ok(())
}

const KNOWN_JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];

/// Finds `<joint name="…" type="…">` with a type outside the URDF vocabulary.
fn unknown_joint_type(text: &str) -> Option<RobotError> {
    let mut rest = text;
    while let Some(at) = rest.find("<joint") {
        rest = &rest[at + "<joint".len()..];
        let tag_end = rest.find('>')?;
        let tag = &rest[..tag_end];
        let kind = attribute(tag, "type")?;
        if !KNOWN_JOINT_TYPES.contains(&kind) {
            return Some(RobotError::UnsupportedJointType {
                joint: attribute(tag, "name").unwrap_or("?").to_owned(),
                kind: kind.to_owned(),
            });
        }
    }
    None
}

fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut search = tag;
    loop {
        let at = search.find(name)?;
        let before_ok = at == 0
            || search[..at]
                .chars()
                .last()
                .is_some_and(|c| c.is_whitespace());
        let after = search[at + name.len()..].trim_start();
        if before_ok && let Some(after_eq) = after.strip_prefix('=') {
            let after_eq = after_eq.trim_start();
            let quote = after_eq.chars().next()?;
            if quote == '"' || quote == '\'' {
                let value = &after_eq[1..];
                return value.find(quote).map(|end| &value[..end]);
            }
        }
        search = &search[at + name.len()..];
    }
}

fn check_finite(element: impl FnOnce() -> String, values: &[f64]) -> Result<(), RobotError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(RobotError::NonFinite {
            element: element(),
            value,
        }),
        None => Ok(()),
    }
}

/// URDF `rpy`: R = Rz(yaw) · Ry(pitch) · Rx(roll).
pub(crate) fn rotation_from_rpy(rpy: [f64; 3]) -> DMat3 {
    let (sr, cr) = crate::math::sin_cos(rpy[0]);
    let (sp, cp) = crate::math::sin_cos(rpy[1]);
    let (sy, cy) = crate::math::sin_cos(rpy[2]);
    DMat3::from_cols(
        DVec3::new(cy * cp, sy * cp, -sp),
        DVec3::new(cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr),
        DVec3::new(cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr),
    )
}

fn pose(element: impl Fn() -> String, p: &urdf_rs::Pose) -> Result<DAffine3, RobotError> {
    check_finite(|| format!("{} origin xyz", element()), &p.xyz.0)?;
    check_finite(|| format!("{} origin rpy", element()), &p.rpy.0)?;
    Ok(DAffine3 {
        matrix3: rotation_from_rpy(p.rpy.0),
        translation: DVec3::from_array(p.xyz.0),
    })
}

fn geometry(element: impl Fn() -> String, g: &urdf_rs::Geometry) -> Result<Geometry, RobotError> {
    let positive = |values: &[f64]| -> Result<(), RobotError> {
        check_finite(&element, values)?;
        if values.iter().all(|&v| v > 0.0) {
            Ok(())
        } else {
            Err(RobotError::InvalidGeometry { element: element() })
        }
    };
    Ok(match g {
        urdf_rs::Geometry::Box { size } => {
            positive(&size.0)?;
            Geometry::Box {
                size: DVec3::from_array(size.0),
            }
        }
        urdf_rs::Geometry::Cylinder { radius, length } => {
            positive(&[*radius, *length])?;
            Geometry::Cylinder {
                radius: *radius,
                length: *length,
            }
        }
        urdf_rs::Geometry::Capsule { radius, length } => {
            positive(&[*radius])?;
            check_finite(&element, &[*length])?;
            Geometry::Capsule {
                radius: *radius,
                length: length.max(0.0),
            }
        }
        urdf_rs::Geometry::Sphere { radius } => {
            positive(&[*radius])?;
            Geometry::Sphere { radius: *radius }
        }
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let scale = scale.map_or([1.0; 3], |s| s.0);
            check_finite(&element, &scale)?;
            Geometry::Mesh {
                filename: filename.clone(),
                scale: DVec3::from_array(scale),
            }
        }
    })
}

fn from_document(
    doc: &urdf_rs::Robot,
    options: &ChainOptions,
) -> Result<(Robot, ChainReport), RobotError> {
    if doc.links.is_empty() {
        return Err(RobotError::NoLinks);
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, link) in doc.links.iter().enumerate() {
        if link_index.insert(link.name.as_str(), i).is_some() {
            return Err(RobotError::DuplicateName {
                what: "link",
                name: link.name.clone(),
            });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::new();
    for joint in &doc.joints {
        if joint_names.insert(joint.name.as_str(), ()).is_some() {
            return Err(RobotError::DuplicateName {
                what: "joint",
                name: joint.name.clone(),
            });
        }
    }

    // Parent joint of every link, child joints of every link.
    let mut parent_joint: Vec<Option<usize>> = vec![None; doc.links.len()];
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); doc.links.len()];
    for (j, joint) in doc.joints.iter().enumerate() {
        let parent =
            *link_index
                .get(joint.parent.link.as_str())
                .ok_or_else(|| RobotError::UnknownLink {
                    joint: joint.name.clone(),
                    role: "parent",
                    link: joint.parent.link.clone(),
                })?;
        let child =
            *link_index
                .get(joint.child.link.as_str())
                .ok_or_else(|| RobotError::UnknownLink {
                    joint: joint.name.clone(),
                    role: "child",
                    link: joint.child.link.clone(),
                })?;
        if let Some(first) = parent_joint[child] {
            return Err(RobotError::MultipleParents {
                link: joint.child.link.clone(),
                first: doc.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_joint[child] = Some(j);
        child_joints[parent].push(j);
    }

    let roots: Vec<usize> = (0..doc.links.len())
        .filter(|&l| parent_joint[l].is_none())
        .collect();
    let root = match roots.as_slice() {
        [] => {
            return Err(RobotError::Loop {
                link: doc.links[0].name.clone(),
            });
        }
        [root] => *root,
        [first, second, ..] => {
            return Err(RobotError::SeveralRoots {
                first: doc.links[*first].name.clone(),
                second: doc.links[*second].name.clone(),
            });
        }
    };

    let (chain_links, chain_joints, report) = match &options.tip {
        Tip::Serial => {
            let (links, joints) = serial_chain(doc, &link_index, &child_joints, root)?;
            let tip = doc.links[links[links.len() - 1]].name.clone();
            (
                links,
                joints,
                ChainReport {
                    root: doc.links[root].name.clone(),
                    tip,
                    ..ChainReport::default()
                },
            )
        }
        tip => tree_chain(doc, &link_index, &parent_joint, &child_joints, root, tip)?,
    };
    let mut report = report;

    // Materials by name, for visual colours.
    let materials: HashMap<&str, [f64; 4]> = doc
        .materials
        .iter()
        .filter_map(|m| m.color.as_ref().map(|c| (m.name.as_str(), c.rgba.0)))
        .collect();

    // Place links: frames World / Joint(k), offsets accumulated over fixed joints.
    let mut joints: Vec<Joint> = Vec::new();
    let mut link_places: Vec<(FrameRef, DAffine3)> = vec![(FrameRef::World, DAffine3::IDENTITY)];
    let mut frame = FrameRef::World;
    let mut acc = DAffine3::IDENTITY;
    let mut base_link_position: Option<usize> = None;
    for (position, &j) in chain_joints.iter().enumerate() {
        let joint = &doc.joints[j];
        let origin = pose(|| format!("joint {}", joint.name), &joint.origin)?;
        let frozen = options.tip != Tip::Serial && joint.mimic.is_some();
        let kind = match joint.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
                if frozen =>
            {
                None
            }
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                Some(JointKind::Revolute)
            }
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
            ref other => {
                return Err(RobotError::UnsupportedJointType {
                    joint: joint.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        };
        match kind {
            None if frozen => {
                // A mimic joint follows another joint; it is held at its value for the other
                // joint at zero (its offset, clamped into its limits).
                let offset = joint.mimic.as_ref().and_then(|m| m.offset).unwrap_or(0.0);
                let value = if joint.joint_type == urdf_rs::JointType::Continuous {
                    offset
                } else {
                    offset.clamp(joint.limit.lower.min(joint.limit.upper), joint.limit.upper)
                };
                check_finite(|| format!("joint {} mimic", joint.name), &[value])?;
                let axis = DVec3::from_array(joint.axis.xyz.0);
                let motion = if axis.length() == 0.0 || !axis.is_finite() {
                    DAffine3::IDENTITY
                } else if joint.joint_type == urdf_rs::JointType::Prismatic {
                    DAffine3::from_translation(axis.normalize() * value)
                } else {
                    DAffine3::from_axis_angle(axis.normalize(), value)
                };
                acc = acc * origin * motion;
                report.frozen_mimic.push(joint.name.clone());
            }
            None => {
                acc *= origin;
            }
            Some(kind) => {
                check_finite(|| format!("joint {} axis", joint.name), &joint.axis.xyz.0)?;
                let axis = DVec3::from_array(joint.axis.xyz.0);
                if axis.length() == 0.0 {
                    return Err(RobotError::ZeroAxis {
                        joint: joint.name.clone(),
                    });
                }
                let axis = if (axis.length() - 1.0).abs() < 1e-15 {
                    axis
                } else {
                    axis.normalize()
                };
                let limits = if joint.joint_type == urdf_rs::JointType::Continuous {
                    report.continuous.push(joint.name.clone());
                    Limits {
                        lower: f64::NEG_INFINITY,
                        upper: f64::INFINITY,
                    }
                } else {
                    let l = &joint.limit;
                    check_finite(
                        || format!("joint {} limit", joint.name),
                        &[l.lower, l.upper],
                    )?;
                    if l.lower > l.upper {
                        return Err(RobotError::InvalidLimits {
                            joint: joint.name.clone(),
                            lower: l.lower,
                            upper: l.upper,
                        });
                    }
                    Limits {
                        lower: l.lower,
                        upper: l.upper,
                    }
                };
                if joints.is_empty() {
                    // The parent link of the first movable joint is the base.
                    base_link_position = Some(position);
                }
                joints.push(Joint {
                    name: joint.name.clone(),
                    kind,
                    origin: if joints.is_empty() {
                        origin
                    } else {
                        acc * origin
                    },
                    axis: Axis::from_unit(axis),
                    limits,
                    max_velocity: joint.limit.velocity,
                    effort: joint.limit.effort,
                    child_link: joint.child.link.clone(),
                });
                frame = FrameRef::Joint(joints.len() - 1);
                acc = DAffine3::IDENTITY;
            }
        }
        link_places.push((frame, acc));
    }
    let Some(base_position) = base_link_position else {
        return Err(RobotError::NoMovableJoints);
    };
    if joints.len() > MAX_DOF {
        return Err(RobotError::TooManyJoints {
            dof: joints.len(),
            max: MAX_DOF,
        });
    }
    let base = link_places[base_position].1;
    link_places[base_position] = (FrameRef::Base, DAffine3::IDENTITY);
    let tool = acc;

    let mut links = Vec::with_capacity(chain_links.len());
    let mut colliders = Vec::new();
    let mut visuals = Vec::new();
    for (&l, &(frame, offset)) in chain_links.iter().zip(&link_places) {
        let link = &doc.links[l];
        links.push(Link {
            name: link.name.clone(),
            frame,
            offset,
        });
        for (i, c) in link.collision.iter().enumerate() {
            let name = c
                .name
                .clone()
                .unwrap_or_else(|| format!("{}_{i}", link.name));
            let element = || format!("link {} collision {name}", link.name);
            colliders.push(Collider {
                offset: offset * pose(element, &c.origin)?,
                geometry: geometry(element, &c.geometry)?,
                name: name.clone(),
                link: link.name.clone(),
                frame,
            });
        }
        for (i, v) in link.visual.iter().enumerate() {
            let element = || format!("link {} visual {i}", link.name);
            let rgba = v.material.as_ref().and_then(|m| {
                m.color
                    .as_ref()
                    .map(|c| c.rgba.0)
                    .or_else(|| materials.get(m.name.as_str()).copied())
            });
            if let Some(rgba) = rgba {
                check_finite(element, &rgba)?;
            }
            visuals.push(Visual {
                name: v.name.clone(),
                link: link.name.clone(),
                frame,
                offset: offset * pose(element, &v.origin)?,
                geometry: geometry(element, &v.geometry)?,
                rgba,
            });
        }
    }

    Ok((
        Robot {
            name: doc.name.clone(),
            joints,
            base,
            tool,
            links,
            colliders,
            visuals,
        },
        report,
    ))
}

/// The chain of a document that must be serial: every link has at most one child joint.
fn serial_chain(
    doc: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    child_joints: &[Vec<usize>],
    root: usize,
) -> Result<(Vec<usize>, Vec<usize>), RobotError> {
    let mut chain_links = vec![root];
    let mut chain_joints = Vec::new();
    let mut current = root;
    loop {
        match child_joints[current].as_slice() {
            [] => break,
            [j] => {
                let child = link_index[doc.joints[*j].child.link.as_str()];
                chain_joints.push(*j);
                chain_links.push(child);
                current = child;
            }
            many => {
                return Err(RobotError::Branching {
                    link: doc.links[current].name.clone(),
                    joints: many.iter().map(|&j| doc.joints[j].name.clone()).collect(),
                });
            }
        }
    }
    if chain_links.len() != doc.links.len() {
        // Every link has at most one parent and exactly one root exists, so the links the walk
        // did not reach hang on a cycle of their own.
        let unreached = (0..doc.links.len())
            .find(|l| !chain_links.contains(l))
            .unwrap_or(0);
        return Err(RobotError::Loop {
            link: doc.links[unreached].name.clone(),
        });
    }
    Ok((chain_links, chain_joints))
}

/// The chain from the root to a tip link of a tree: the named one, or the deepest leaf.
fn tree_chain(
    doc: &urdf_rs::Robot,
    link_index: &HashMap<&str, usize>,
    parent_joint: &[Option<usize>],
    child_joints: &[Vec<usize>],
    root: usize,
    tip: &Tip,
) -> Result<(Vec<usize>, Vec<usize>, ChainReport), RobotError> {
    // Depth of every link reachable from the root (iteratively: no recursion on input depth).
    let n = doc.links.len();
    let mut depth: Vec<Option<usize>> = vec![None; n];
    depth[root] = Some(0);
    let mut stack = vec![root];
    let mut reached = 1usize;
    while let Some(l) = stack.pop() {
        let d = depth[l].unwrap_or(0);
        for &j in &child_joints[l] {
            let child = link_index[doc.joints[j].child.link.as_str()];
            if depth[child].is_none() {
                depth[child] = Some(d + 1);
                reached += 1;
                stack.push(child);
            }
        }
    }
    if reached != n {
        let unreached = depth.iter().position(Option::is_none).unwrap_or(0);
        return Err(RobotError::Loop {
            link: doc.links[unreached].name.clone(),
        });
    }
    let leaves: Vec<usize> = (0..n).filter(|&l| child_joints[l].is_empty()).collect();
    let branching = leaves.len() > 1;
    let (tip_link, chosen) = match tip {
        Tip::Named(name) => {
            let &l = link_index
                .get(name.as_str())
                .ok_or_else(|| RobotError::UnknownTip { link: name.clone() })?;
            (l, false)
        }
        _ => {
            let max = leaves
                .iter()
                .map(|&l| depth[l].unwrap_or(0))
                .max()
                .unwrap_or(0);
            let deepest: Vec<usize> = leaves
                .iter()
                .copied()
                .filter(|&l| depth[l] == Some(max))
                .collect();
            match deepest.as_slice() {
                [one] => (*one, branching),
                many => {
                    return Err(RobotError::AmbiguousTip {
                        candidates: many.iter().map(|&l| doc.links[l].name.clone()).collect(),
                    });
                }
            }
        }
    };
    let mut chain_links = vec![tip_link];
    let mut chain_joints = Vec::new();
    let mut current = tip_link;
    while let Some(j) = parent_joint[current] {
        chain_joints.push(j);
        current = link_index[doc.joints[j].parent.link.as_str()];
        chain_links.push(current);
    }
    chain_links.reverse();
    chain_joints.reverse();
    let mut dropped: Vec<String> = (0..n)
        .filter(|l| !chain_links.contains(l))
        .map(|l| doc.links[l].name.clone())
        .collect();
    dropped.sort();
    Ok((
        chain_links,
        chain_joints,
        ChainReport {
            root: doc.links[root].name.clone(),
            tip: doc.links[tip_link].name.clone(),
            tip_chosen: chosen,
            dropped_links: dropped,
            ..ChainReport::default()
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn rpy_matches_the_urdf_convention() {
        // Rz(y) Ry(p) Rx(r) applied to x̂ for a pure yaw of 90°: x̂ → ŷ.
        let r = rotation_from_rpy([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let v = r * DVec3::X;
        assert!((v - DVec3::Y).length() < 1e-15);
        // A pure roll of 90°: ŷ → ẑ.
        let r = rotation_from_rpy([std::f64::consts::FRAC_PI_2, 0.0, 0.0]);
        assert!((r * DVec3::Y - DVec3::Z).length() < 1e-15);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn attribute_reader_handles_quotes_and_prefixes() {
        let tag = r#" name='j1' subtype="x" type="ball""#;
        assert_eq!(attribute(tag, "type"), Some("ball"));
        assert_eq!(attribute(tag, "name"), Some("j1"));
        assert_eq!(attribute(tag, "axis"), None);
    }
}
