//! A robot of one's own dropped onto the page: a URDF with its meshes, as loose files, a
//! folder or a zip, in one drop or several. The files are gathered in a [`RobotFiles`] set
//! (zips unpacked, paths kept), checked against the caps ([`MAX_ROBOT_FILES`],
//! [`MAX_ROBOT_BYTES`]) by name and size before they are read and again as they are
//! unpacked; then [`RobotFiles::load`] either lists the files the URDF names that are still
//! missing ([`RobotLoad::Missing`]: the user drops those and the set completes) or gives the
//! robot ([`RobotLoad::Ready`]): from the `reach.toml` beside the URDF when there is one that
//! names it (an exported policy folder's `robot/`), else derived by [`robots::derive`]. A
//! `policy.json` and the weights it names in the set come along, for the page to load.
//!
//! A mesh the URDF names (`package://pkg/meshes/a.stl`, `meshes/a.stl`) is found by
//! [`mesh_candidates`] relative to the URDF's folder, its parent and grandparent (as natively),
//! then as the end of any dropped path, then by its file name alone (loose files dropped one
//! by one carry no folders).

use std::collections::BTreeMap;
use std::io::Read as _;
use std::sync::Arc;

use glam::Vec3;
use kinematics::Geometry;
use render::mesh::MeshData;

use robots::RobotPackage;
use robots::derive::{
    DeriveError, DeriveOptions, DeriveReport, MeshError, mesh_candidates, mesh_files,
    mesh_triangles, mesh_vertices,
};

use super::DroppedFile;

/// The most files a dropped robot may gather, over all its drops, zips unpacked (a URDF, its
/// meshes, a `reach.toml` and a policy: tens of files in practice).
pub const MAX_ROBOT_FILES: usize = 512;

/// The most bytes a dropped robot may gather, over all its drops, zips unpacked (the test
/// mesh arm is 36 KB; a vendor's arm with detailed meshes a few MB).
pub const MAX_ROBOT_BYTES: u64 = 64 << 20;

/// The longest path of a dropped file (characters).
pub const MAX_PATH_CHARS: usize = 1024;

/// Why a dropped robot was refused. The robot shown stays.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RobotDropError {
    /// More files than [`MAX_ROBOT_FILES`] (zips unpacked, earlier drops counted).
    #[error("a dropped robot may have at most {max} files (zips unpacked); got {count}")]
    TooManyFiles {
        /// Files gathered.
        count: usize,
        /// [`MAX_ROBOT_FILES`].
        max: usize,
    },
    /// More bytes than [`MAX_ROBOT_BYTES`] (zips unpacked, earlier drops counted).
    #[error("a dropped robot may have at most {max} bytes ({} MiB, zips unpacked); got {bytes} or more", max >> 20)]
    TooManyBytes {
        /// Bytes gathered (at least).
        bytes: u64,
        /// [`MAX_ROBOT_BYTES`].
        max: u64,
    },
    /// A path longer than [`MAX_PATH_CHARS`], or one with nothing in it.
    #[error("`{path}` is not a usable file path (empty, or over {MAX_PATH_CHARS} characters)")]
    BadPath {
        /// The path (cut at [`MAX_PATH_CHARS`]).
        path: String,
    },
    /// A zip that cannot be read.
    #[error("`{name}` is not a zip that can be read: {reason}")]
    Zip {
        /// The zip.
        name: String,
        /// What the reader said.
        reason: String,
    },
    /// No URDF in the drop, nor one dropped before.
    #[error("no URDF (a file ending in .urdf) among the dropped files: {names}")]
    NoUrdf {
        /// The files dropped.
        names: String,
    },
    /// More than one URDF.
    #[error("drop one robot at a time: {names} are all URDFs")]
    SeveralUrdfs {
        /// The URDFs.
        names: String,
    },
    /// A text file that is not UTF-8.
    #[error("`{name}` is not UTF-8 text")]
    NotText {
        /// The file.
        name: String,
    },
    /// The URDF (or its meshes) could not be derived into a reach spec.
    #[error("`{urdf}`: {source}")]
    Derive {
        /// The URDF.
        urdf: String,
        /// Why.
        #[source]
        source: DeriveError,
    },
    /// The URDF with the `reach.toml` beside it does not load.
    #[error("`{urdf}` with `{spec}`: {source}")]
    Spec {
        /// The URDF.
        urdf: String,
        /// The spec.
        spec: String,
        /// Why.
        #[source]
        source: robots::SpecError,
    },
}

/// Whether a drop of files with these names is a robot's: it carries a URDF or a zip.
pub fn is_robot_drop<'a>(names: impl IntoIterator<Item = &'a str>) -> bool {
    names.into_iter().any(|name| {
        let lower = name.to_ascii_lowercase();
        lower.ends_with(".urdf") || lower.ends_with(".zip")
    })
}

/// `a/./b/../c` → `a/c`, backslashes as slashes, no leading slash; `None` when nothing is left
/// or it is too long.
fn normalise(path: &str) -> Option<String> {
    if path.chars().count() > MAX_PATH_CHARS {
        return None;
    }
    let mut parts: Vec<&str> = Vec::new();
    for part in path.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            part => parts.push(part),
        }
    }
    (!parts.is_empty()).then(|| parts.join("/"))
}

/// The folder of `path` (`""` at the top).
fn folder(path: &str) -> &str {
    path.rsplit_once('/').map_or("", |(dir, _)| dir)
}

/// The file name of `path`.
fn file_name(path: &str) -> &str {
    path.rsplit_once('/').map_or(path, |(_, name)| name)
}

/// `dir/rest`, normalised.
fn join(dir: &str, rest: &str) -> Option<String> {
    normalise(&format!("{dir}/{rest}"))
}

/// A list of names for messages: `` `a`, `b` `` (at most 12, then "and n more").
fn listed<'a>(names: impl IntoIterator<Item = &'a str>) -> String {
    let names: Vec<&str> = names.into_iter().collect();
    let mut out: Vec<String> = names.iter().take(12).map(|n| format!("`{n}`")).collect();
    if names.len() > 12 {
        out.push(format!("and {} more", names.len() - 12));
    }
    if out.is_empty() {
        "none".to_owned()
    } else {
        out.join(", ")
    }
}

/// The files of one dropped robot, by path (zips unpacked), within the caps.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobotFiles {
    files: BTreeMap<String, Vec<u8>>,
    bytes: u64,
}

/// What [`RobotFiles::load`] found.
#[derive(Debug, Clone)]
pub enum RobotLoad {
    /// The URDF names files that were not dropped (as it names them, in link order); drop
    /// them to complete the robot.
    Missing {
        /// The URDF's path among the dropped files.
        urdf: String,
        /// The files still needed.
        files: Vec<String>,
    },
    /// The robot, ready to show.
    Ready(Box<LoadedRobot>),
}

/// A dropped robot that loads.
#[derive(Debug, Clone)]
pub struct LoadedRobot {
    /// The robot and its spec.
    pub package: RobotPackage,
    /// The URDF's path among the dropped files.
    pub urdf: String,
    /// The spec's text: the `reach.toml` dropped beside the URDF, or the derived one.
    pub toml: String,
    /// The path of the `reach.toml` used (`None`: derived).
    pub spec_file: Option<String>,
    /// The derivation's report (`None`: the spec was dropped).
    pub report: Option<DeriveReport>,
    /// A `policy.json` among the files and the weights it names (paths), when both are there.
    pub policy: Option<(String, String)>,
    /// A triangle mesh per URDF visual of the robot, where it is a mesh that was dropped and
    /// reads ([`Playground::set_visual_meshes`](crate::Playground::set_visual_meshes)).
    pub visual_meshes: Vec<Option<Arc<MeshData>>>,
}

impl RobotFiles {
    /// No files.
    pub fn new() -> Self {
        Self::default()
    }

    /// The number of files.
    pub fn len(&self) -> usize {
        self.files.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.files.is_empty()
    }

    /// Their bytes, in all.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// Their paths, sorted.
    pub fn paths(&self) -> impl Iterator<Item = &str> {
        self.files.keys().map(String::as_str)
    }

    /// The bytes of the file at `path`.
    pub fn get(&self, path: &str) -> Option<&[u8]> {
        self.files.get(path).map(Vec::as_slice)
    }

    /// Checks files described by the browser (name, size) against the caps, counted with the
    /// files already here, before any is read (a zip counts as its own size here; its
    /// contents are checked as it is unpacked).
    ///
    /// # Errors
    /// [`RobotDropError::TooManyFiles`], [`RobotDropError::TooManyBytes`].
    pub fn check(&self, incoming: &[DroppedFile]) -> Result<(), RobotDropError> {
        let count = self.files.len().saturating_add(incoming.len());
        if count > MAX_ROBOT_FILES {
            return Err(RobotDropError::TooManyFiles {
                count,
                max: MAX_ROBOT_FILES,
            });
        }
        let bytes = incoming
            .iter()
            .fold(self.bytes, |sum, f| sum.saturating_add(f.bytes));
        if bytes > MAX_ROBOT_BYTES {
            return Err(RobotDropError::TooManyBytes {
                bytes,
                max: MAX_ROBOT_BYTES,
            });
        }
        Ok(())
    }

    /// The set after a drop of `files` (path, bytes; zips unpacked under their own folder):
    /// the drop's files alone when they carry a URDF (a new robot), else these files added to
    /// `previous` (files completing a robot dropped before). `previous` is not changed.
    ///
    /// # Errors
    /// A cap exceeded, a bad path, an unreadable zip, a drop without a URDF and no `previous`.
    pub fn after_drop(
        previous: Option<&RobotFiles>,
        files: Vec<(String, Vec<u8>)>,
    ) -> Result<RobotFiles, RobotDropError> {
        let mut fresh = RobotFiles::new();
        for (name, bytes) in files {
            fresh.add(&name, bytes)?;
        }
        if fresh.urdf_paths().next().is_some() {
            return Ok(fresh);
        }
        let Some(previous) = previous else {
            return Err(RobotDropError::NoUrdf {
                names: listed(fresh.paths()),
            });
        };
        let mut merged = previous.clone();
        for (path, bytes) in fresh.files {
            merged.insert(path, bytes)?;
        }
        Ok(merged)
    }

    /// Adds one file (a zip is unpacked: its entries as it names them, in the zip's folder).
    ///
    /// # Errors
    /// A cap exceeded, a bad path, an unreadable zip.
    pub fn add(&mut self, name: &str, bytes: Vec<u8>) -> Result<(), RobotDropError> {
        let path = normalise(name).ok_or_else(|| RobotDropError::BadPath {
            path: name.chars().take(MAX_PATH_CHARS).collect(),
        })?;
        if path.to_ascii_lowercase().ends_with(".zip") {
            self.unzip(&path, &bytes)
        } else {
            self.insert(path, bytes)
        }
    }

    /// Inserts (or replaces) a file within the caps.
    fn insert(&mut self, path: String, bytes: Vec<u8>) -> Result<(), RobotDropError> {
        let replaced = self.files.get(&path).map_or(0, |b| b.len() as u64);
        let total = (self.bytes - replaced).saturating_add(bytes.len() as u64);
        if total > MAX_ROBOT_BYTES {
            return Err(RobotDropError::TooManyBytes {
                bytes: total,
                max: MAX_ROBOT_BYTES,
            });
        }
        if replaced == 0 && !self.files.contains_key(&path) && self.files.len() >= MAX_ROBOT_FILES {
            return Err(RobotDropError::TooManyFiles {
                count: self.files.len() + 1,
                max: MAX_ROBOT_FILES,
            });
        }
        self.bytes = total;
        self.files.insert(path, bytes);
        Ok(())
    }

    /// Unpacks the zip at `path` (its entries as it names them, in the zip's folder), reading
    /// no entry past the byte cap.
    fn unzip(&mut self, path: &str, bytes: &[u8]) -> Result<(), RobotDropError> {
        let bad = |reason: String| RobotDropError::Zip {
            name: path.to_owned(),
            reason,
        };
        let mut archive =
            zip::ZipArchive::new(std::io::Cursor::new(bytes)).map_err(|e| bad(e.to_string()))?;
        let count = self.files.len().saturating_add(archive.len());
        if count > MAX_ROBOT_FILES {
            return Err(RobotDropError::TooManyFiles {
                count,
                max: MAX_ROBOT_FILES,
            });
        }
        let base = folder(path).to_owned();
        for index in 0..archive.len() {
            let mut entry = archive.by_index(index).map_err(|e| bad(e.to_string()))?;
            if entry.is_dir() {
                continue;
            }
            let name = entry
                .name()
                .map_err(|e| bad(format!("entry {index}: {e}")))?
                .into_owned();
            let inner = join(&base, &name).ok_or_else(|| RobotDropError::BadPath {
                path: name.chars().take(MAX_PATH_CHARS).collect(),
            })?;
            // The header's size may lie: read at most one byte past what the cap leaves.
            let room = MAX_ROBOT_BYTES.saturating_sub(self.bytes);
            if entry.size() > room {
                return Err(RobotDropError::TooManyBytes {
                    bytes: self.bytes.saturating_add(entry.size()),
                    max: MAX_ROBOT_BYTES,
                });
            }
            let mut content = Vec::new();
            (&mut entry)
                .take(room.saturating_add(1))
                .read_to_end(&mut content)
                .map_err(|e| bad(format!("`{name}`: {e}")))?;
            self.insert(inner, content)?;
        }
        Ok(())
    }

    /// The URDFs' paths.
    fn urdf_paths(&self) -> impl Iterator<Item = &str> {
        self.paths()
            .filter(|p| p.to_ascii_lowercase().ends_with(".urdf"))
    }

    /// The URDF's path and text.
    ///
    /// # Errors
    /// [`RobotDropError::NoUrdf`], [`RobotDropError::SeveralUrdfs`],
    /// [`RobotDropError::NotText`].
    pub fn urdf(&self) -> Result<(&str, &str), RobotDropError> {
        let urdfs: Vec<&str> = self.urdf_paths().collect();
        let path = match urdfs[..] {
            [one] => one,
            [] => {
                return Err(RobotDropError::NoUrdf {
                    names: listed(self.paths()),
                });
            }
            _ => {
                return Err(RobotDropError::SeveralUrdfs {
                    names: listed(urdfs),
                });
            }
        };
        Ok((path, self.text(path)?))
    }

    /// The text of the file at `path`.
    fn text(&self, path: &str) -> Result<&str, RobotDropError> {
        let bytes = self.get(path).unwrap_or_default();
        std::str::from_utf8(bytes).map_err(|_| RobotDropError::NotText {
            name: path.to_owned(),
        })
    }

    /// The file a URDF at `urdf` means by `name` (see the [module docs](self)).
    pub fn find(&self, urdf: &str, name: &str) -> Option<&[u8]> {
        let dir = folder(urdf);
        let roots = [dir, folder(dir), folder(folder(dir))];
        let candidates: Vec<String> = mesh_candidates(name)
            .iter()
            .filter_map(|c| normalise(c))
            .collect();
        for candidate in &candidates {
            for root in roots {
                if let Some(bytes) = join(root, candidate).and_then(|p| self.get(&p)) {
                    return Some(bytes);
                }
            }
        }
        for candidate in &candidates {
            let suffix = format!("/{candidate}");
            if let Some((_, bytes)) = self.files.iter().find(|(p, _)| p.ends_with(&suffix)) {
                return Some(bytes);
            }
        }
        let wanted = file_name(candidates.first()?);
        let mut same_name = self.files.iter().filter(|(p, _)| file_name(p) == wanted);
        match (same_name.next(), same_name.next()) {
            (Some((_, bytes)), None) => Some(bytes),
            _ => None,
        }
    }

    /// The drawable mesh of each of `robot`'s visuals (see [`LoadedRobot::visual_meshes`]).
    fn visual_meshes(&self, urdf: &str, robot: &kinematics::Robot) -> Vec<Option<Arc<MeshData>>> {
        robot
            .visuals()
            .iter()
            .map(|visual| {
                let Geometry::Mesh { filename, .. } = &visual.geometry else {
                    return None;
                };
                let triangles = mesh_triangles(filename, self.find(urdf, filename)?).ok()?;
                let triangles: Vec<[Vec3; 3]> =
                    triangles.iter().map(|t| t.map(|p| p.as_vec3())).collect();
                Some(Arc::new(MeshData::from_triangles(&triangles)))
            })
            .collect()
    }

    /// The `reach.toml` beside the URDF that names it, if any: (path, text).
    fn spec_beside(&self, urdf: &str) -> Option<(String, &str)> {
        let path = join(folder(urdf), "reach.toml")?;
        let text = self.text(&path).ok()?;
        let table: toml::Table = toml::from_str(text).ok()?;
        let names = table.get("urdf")?.as_str()?;
        (file_name(names) == file_name(urdf)).then_some((path, text))
    }

    /// A `policy.json` and the weights it names, both in the set.
    fn policy(&self) -> Option<(String, String)> {
        self.paths()
            .filter(|p| file_name(p) == "policy.json")
            .find_map(|json| {
                let value: serde_json::Value = serde_json::from_str(self.text(json).ok()?).ok()?;
                let weights = join(folder(json), value.get("weights")?.as_str()?)?;
                self.files
                    .contains_key(&weights)
                    .then(|| (json.to_owned(), weights))
            })
    }

    /// The mesh files the URDF names that are not in the set (as it names them).
    ///
    /// # Errors
    /// No URDF or several; a bad URDF; a mesh of a format that cannot be read (not STL or
    /// OBJ), whether it was dropped or not.
    pub fn missing(&self, tip: Option<&str>) -> Result<Vec<String>, RobotDropError> {
        let (path, urdf) = self.urdf()?;
        let files = mesh_files(urdf, tip).map_err(|source| RobotDropError::Derive {
            urdf: path.to_owned(),
            source,
        })?;
        let mut missing = Vec::new();
        for (link, file) in files {
            if self.find(path, &file).is_some() {
                continue;
            }
            // A format the derivation cannot read is an error now, not a file to ask for.
            if let Err(source @ MeshError::UnsupportedFormat { .. }) = mesh_vertices(&file, &[]) {
                return Err(RobotDropError::Derive {
                    urdf: path.to_owned(),
                    source: DeriveError::Mesh { link, source },
                });
            }
            missing.push(file);
        }
        Ok(missing)
    }

    /// The robot, or the files it still needs (see [`RobotLoad`]). `tip`: the tip link to
    /// derive for (`None`: the deepest).
    ///
    /// # Errors
    /// No URDF or several; a bad URDF or mesh; a `reach.toml` that does not load; a
    /// derivation that fails.
    pub fn load(&self, tip: Option<&str>) -> Result<RobotLoad, RobotDropError> {
        let (path, urdf) = self.urdf()?;
        let policy = self.policy();
        if let Some((spec_file, toml)) = self.spec_beside(path) {
            let package =
                RobotPackage::from_strs(urdf, toml).map_err(|source| RobotDropError::Spec {
                    urdf: path.to_owned(),
                    spec: spec_file.clone(),
                    source,
                })?;
            let visual_meshes = self.visual_meshes(path, &package.robot);
            return Ok(RobotLoad::Ready(Box::new(LoadedRobot {
                package,
                urdf: path.to_owned(),
                toml: toml.to_owned(),
                spec_file: Some(spec_file),
                report: None,
                policy,
                visual_meshes,
            })));
        }
        let missing = self.missing(tip)?;
        if !missing.is_empty() {
            return Ok(RobotLoad::Missing {
                urdf: path.to_owned(),
                files: missing,
            });
        }
        let options = DeriveOptions {
            tip: tip.map(str::to_owned),
            urdf_file: file_name(path).to_owned(),
            ..DeriveOptions::default()
        };
        let mut lookup = |name: &str| self.find(path, name).map(<[u8]>::to_vec);
        let derived = robots::derive::derive(urdf, &mut lookup, &options).map_err(|source| {
            RobotDropError::Derive {
                urdf: path.to_owned(),
                source,
            }
        })?;
        let visual_meshes = self.visual_meshes(path, &derived.package.robot);
        Ok(RobotLoad::Ready(Box::new(LoadedRobot {
            visual_meshes,
            package: derived.package,
            urdf: path.to_owned(),
            toml: derived.toml,
            spec_file: None,
            report: Some(derived.report),
            policy,
        })))
    }
}

#[cfg(test)]
mod tests {
    use std::io::Write as _;

    use wasm_bindgen_test::wasm_bindgen_test;

    use super::*;
    use crate::{Mode, Playground};

    const MESH_ARM: &str = include_str!("../../../../tests/robots/mesh_arm/mesh_arm.urdf");

    /// The mesh arm's folder as a folder drop gives it (paths under `mesh_arm/`).
    fn mesh_arm_folder() -> Vec<(String, Vec<u8>)> {
        let mut files = vec![("mesh_arm/mesh_arm.urdf".to_owned(), MESH_ARM.into())];
        files.extend(mesh_arm_meshes("mesh_arm/meshes/"));
        files
    }

    fn mesh_arm_meshes(prefix: &str) -> Vec<(String, Vec<u8>)> {
        macro_rules! mesh {
            ($name:literal) => {
                (
                    format!("{prefix}{}", $name),
                    include_bytes!(concat!("../../../../tests/robots/mesh_arm/meshes/", $name))
                        .to_vec(),
                )
            };
        }
        vec![
            mesh!("base_link.stl"),
            mesh!("shoulder_link.STL"),
            mesh!("upper_arm_link.obj"),
            mesh!("forearm_link.stl"),
            mesh!("wrist_1_link.STL"),
            mesh!("wrist_2_link.obj"),
            mesh!("wrist_3_link.stl"),
        ]
    }

    fn ready(load: RobotLoad) -> LoadedRobot {
        match load {
            RobotLoad::Ready(robot) => *robot,
            RobotLoad::Missing { files, .. } => panic!("still missing {files:?}"),
        }
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_dropped_folder_derives_the_robot_and_the_playground_shows_it() {
        let files = RobotFiles::after_drop(None, mesh_arm_folder()).unwrap();
        assert_eq!(files.len(), 8);
        assert!(files.missing(None).unwrap().is_empty());
        let robot = ready(files.load(None).unwrap());
        assert_eq!(robot.urdf, "mesh_arm/mesh_arm.urdf");
        let report = robot.report.as_ref().unwrap();
        let boxes = report
            .colliders
            .iter()
            .filter(|c| c.source != robots::derive::ColliderSource::None)
            .count();
        assert_eq!(boxes, 7, "{report}");
        assert!(robot.toml.contains("urdf = \"mesh_arm.urdf\""));
        assert_eq!(robot.policy, None);
        // Its seven link meshes are read for drawing.
        let meshes = robot.visual_meshes.iter().flatten().count();
        assert_eq!(meshes, 7);
        assert!(
            robot
                .visual_meshes
                .iter()
                .flatten()
                .all(|m| m.triangle_count() >= 12)
        );

        let mut p = Playground::new("ur3").unwrap();
        p.set_mode(Mode::Ik).unwrap();
        p.set_package(robot.package.clone()).unwrap();
        p.set_visual_meshes(robot.visual_meshes.clone());
        assert!(p.is_dropped_robot() && p.draws_meshes());
        let scene = p.scene(1.0);
        assert_eq!(scene.custom_meshes.len(), 7, "the link meshes are drawn");
        assert!(
            scene
                .meshes
                .iter()
                .filter(|m| matches!(m.shape, render::Shape::Custom(_)))
                .count()
                == 7
        );
        assert_eq!(p.robot_id(), robot.package.spec.id);
        assert_eq!(p.robot().colliders().len(), 7);
        // IK follows a target inside the derived target box.
        let b = p.env().target_box;
        let target = b.min + 0.3 * (b.max - b.min);
        assert!(p.set_target(target).unwrap().converged);
        assert!(p.distance_to_target() < 1e-3);
        // Another environment keeps the dropped robot; the picker's robots replace it.
        if p.package().spec.env(robots::EnvId::E2).is_ok() {
            p.set_env(robots::EnvId::E2).unwrap();
            assert!(p.is_dropped_robot() && p.draws_meshes(), "meshes kept");
            assert_eq!(p.robot_id(), robot.package.spec.id);
        }
        p.set_robot("ur3").unwrap();
        assert!(!p.is_dropped_robot() && !p.draws_meshes());
        assert!(p.scene(1.0).custom_meshes.is_empty());
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn missing_meshes_are_listed_and_a_later_drop_completes_the_robot() {
        let urdf_only = vec![("mesh_arm.urdf".to_owned(), MESH_ARM.as_bytes().to_vec())];
        let files = RobotFiles::after_drop(None, urdf_only).unwrap();
        let RobotLoad::Missing {
            urdf,
            files: needed,
        } = files.load(None).unwrap()
        else {
            panic!("nothing was missing");
        };
        assert_eq!(urdf, "mesh_arm.urdf");
        assert_eq!(needed.len(), 7, "{needed:?}");
        assert_eq!(needed[0], "package://mesh_arm/meshes/base_link.stl");
        assert!(needed.contains(&"meshes/shoulder_link.STL".to_owned()));

        // Loose files, no folders: found by name. Six of seven: one is still listed.
        let mut meshes = mesh_arm_meshes("");
        let last = meshes.pop().unwrap();
        let partial = RobotFiles::after_drop(Some(&files), meshes).unwrap();
        assert_eq!(files.len(), 1, "the earlier set is unchanged");
        let RobotLoad::Missing { files: needed, .. } = partial.load(None).unwrap() else {
            panic!("nothing was missing");
        };
        assert_eq!(needed, ["package://mesh_arm/meshes/wrist_3_link.stl"]);
        let complete = RobotFiles::after_drop(Some(&partial), vec![last]).unwrap();
        ready(complete.load(None).unwrap());

        // A drop without a URDF and nothing dropped before is not a robot.
        let error = RobotFiles::after_drop(None, mesh_arm_meshes("")).unwrap_err();
        assert!(matches!(error, RobotDropError::NoUrdf { .. }), "{error}");
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn an_exported_policy_folder_brings_its_robot_and_plans_for_it() {
        // A policy folder as `train export` writes one for a custom robot: the policy, its
        // weights and `robot/{urdf, reach.toml}` (here the UR3's, under another folder name).
        let folder = |path: &str, bytes: &[u8]| (format!("my_run/{path}"), bytes.to_vec());
        let files = vec![
            folder(
                "policy.json",
                include_bytes!("../../../../pretrained/ur3/e1/td3/policy.json"),
            ),
            folder(
                "actor.bpk",
                include_bytes!("../../../../pretrained/ur3/e1/td3/actor.bpk"),
            ),
            folder(
                "robot/ur3.urdf",
                include_bytes!("../../../../robots/ur3/ur3.urdf"),
            ),
            folder(
                "robot/reach.toml",
                include_bytes!("../../../../robots/ur3/reach.toml"),
            ),
        ];
        let set = RobotFiles::after_drop(None, files).unwrap();
        let robot = ready(set.load(None).unwrap());
        assert_eq!(robot.spec_file.as_deref(), Some("my_run/robot/reach.toml"));
        assert!(
            robot.report.is_none(),
            "the dropped spec, not a derived one"
        );
        let (json, weights) = robot.policy.clone().unwrap();
        assert_eq!(
            (json.as_str(), weights.as_str()),
            ("my_run/policy.json", "my_run/actor.bpk")
        );
        let planner = crate::Planner::from_bytes_for(
            "dropped",
            std::str::from_utf8(set.get(&json).unwrap()).unwrap(),
            set.get(&weights).unwrap(),
            &burn::tensor::Device::flex(),
            Some(robot.package.clone()),
        )
        .unwrap();
        let mut p = Playground::new("abb_irb_120").unwrap();
        p.set_package(robot.package).unwrap();
        p.set_policy(planner).unwrap();
        p.set_mode(Mode::Policy).unwrap();
        let b = p.env().target_box;
        p.set_target(b.min + 0.6 * (b.max - b.min)).unwrap();
        assert!(p.plan().is_some(), "the policy plans for the dropped robot");
    }

    /// A zip of `files` (deflated).
    fn zip_of(files: &[(String, Vec<u8>)]) -> Vec<u8> {
        let mut writer = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        let options = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        for (name, bytes) in files {
            writer.start_file(name.as_str(), options).unwrap();
            writer.write_all(bytes).unwrap();
        }
        writer.finish().unwrap().into_inner()
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_zipped_robot_is_unpacked_and_derives_as_the_folder_does() {
        let zipped = zip_of(&mesh_arm_folder());
        let files =
            RobotFiles::after_drop(None, vec![("mesh_arm.zip".to_owned(), zipped)]).unwrap();
        assert_eq!(files.len(), 8);
        assert!(files.get("mesh_arm/meshes/wrist_2_link.obj").is_some());
        let from_zip = ready(files.load(None).unwrap());
        let folder = ready(
            RobotFiles::after_drop(None, mesh_arm_folder())
                .unwrap()
                .load(None)
                .unwrap(),
        );
        assert_eq!(from_zip.toml, folder.toml);
        let error = RobotFiles::after_drop(None, vec![("x.zip".to_owned(), b"PK no".to_vec())])
            .unwrap_err();
        assert!(matches!(error, RobotDropError::Zip { .. }), "{error}");
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn drops_over_the_caps_are_refused_before_and_while_reading() {
        let empty = RobotFiles::new();
        let file = |bytes| DroppedFile {
            name: "a.stl".into(),
            bytes,
        };
        assert_eq!(empty.check(&[file(MAX_ROBOT_BYTES)]), Ok(()));
        assert!(matches!(
            empty.check(&[file(MAX_ROBOT_BYTES), file(1)]),
            Err(RobotDropError::TooManyBytes { .. })
        ));
        assert!(matches!(
            empty.check(&[file(u64::MAX), file(u64::MAX)]),
            Err(RobotDropError::TooManyBytes { .. })
        ));
        let many: Vec<DroppedFile> = (0..=MAX_ROBOT_FILES).map(|_| file(1)).collect();
        let error = empty.check(&many).unwrap_err();
        assert!(
            matches!(error, RobotDropError::TooManyFiles { count, max: MAX_ROBOT_FILES } if count == MAX_ROBOT_FILES + 1),
            "{error}"
        );
        // Counted with the files dropped before.
        let mut some = RobotFiles::new();
        some.add("r.urdf", b"<robot/>".to_vec()).unwrap();
        assert!(some.check(&many[1..]).is_err());
        assert!(some.check(&many[2..]).is_ok());
        // While reading: a zip of more entries than the cap, and one that unpacks past the
        // byte cap, are refused; the set they were added to is unchanged.
        let names: Vec<(String, Vec<u8>)> = (0..=MAX_ROBOT_FILES)
            .map(|k| (format!("f{k}.txt"), vec![]))
            .collect();
        let error =
            RobotFiles::after_drop(None, vec![("many.zip".into(), zip_of(&names))]).unwrap_err();
        assert!(
            matches!(error, RobotDropError::TooManyFiles { .. }),
            "{error}"
        );
        let bomb = zip_of(&[
            ("r.urdf".into(), vec![b' '; 1 << 20]),
            ("big.stl".into(), vec![0; MAX_ROBOT_BYTES as usize]),
        ]);
        assert!(bomb.len() < (1 << 20), "deflate packs zeros");
        let error =
            RobotFiles::after_drop(Some(&some), vec![("bomb.zip".into(), bomb)]).unwrap_err();
        assert!(
            matches!(error, RobotDropError::TooManyBytes { .. }),
            "{error}"
        );
        assert!(
            error.to_string().contains("at most 67108864 bytes (64 MiB"),
            "{error}"
        );
        assert_eq!(some.len(), 1);
        // Paths: `..` cannot climb out, an empty path is refused.
        assert!(matches!(
            RobotFiles::new().add("/", vec![]),
            Err(RobotDropError::BadPath { .. })
        ));
        let mut files = RobotFiles::new();
        files.add("../../etc/x.urdf", vec![]).unwrap();
        assert_eq!(files.paths().collect::<Vec<_>>(), ["etc/x.urdf"]);
        // Two URDFs: one robot at a time.
        files.add("y.urdf", vec![]).unwrap();
        assert!(matches!(
            files.load(None),
            Err(RobotDropError::SeveralUrdfs { .. })
        ));
    }

    /// Every bad URDF of `tests/bad_robots/`, with the corpus's other files beside it.
    #[wasm_bindgen_test(unsupported = test)]
    fn bad_robots_give_an_error_and_leave_the_robot_shown() {
        macro_rules! bad {
            ($($name:literal),*) => {
                [$(($name, include_bytes!(concat!("../../../../tests/bad_robots/", $name)).to_vec())),*]
            };
        }
        let urdfs = bad!(
            "billion_laughs.urdf",
            "floating_joint.urdf",
            "loop.urdf",
            "lower_above_upper.urdf",
            "missing_parent.urdf",
            "no_movable_joint.urdf",
            "non_finite.urdf",
            "not_a_mesh.urdf",
            "not_stl_bytes.urdf",
            "not_xml.urdf",
            "tree_without_tip.urdf",
            "truncated_mesh.urdf",
            "two_roots.urdf",
            "unknown_joint_type.urdf"
        );
        let beside = bad!("png_named.stl", "truncated.stl");
        let mut p = Playground::new("ur3").unwrap();
        let before = (p.joints().to_vec(), p.target());
        for (name, bytes) in urdfs {
            let mut drop = vec![(format!("bad/{name}"), bytes)];
            drop.extend(
                beside
                    .iter()
                    .map(|(n, b)| (format!("bad/meshes/{n}"), b.clone())),
            );
            let outcome = RobotFiles::after_drop(None, drop).and_then(|f| f.load(None));
            match outcome {
                Err(e) => {
                    let text = e.to_string();
                    assert!(text.contains(name), "{name}: {text}");
                }
                Ok(RobotLoad::Ready(robot)) => {
                    // Whatever loads must still show (the playground refuses the rest).
                    panic!("{name} loaded as {}", robot.package.spec.id)
                }
                Ok(RobotLoad::Missing { files, .. }) => panic!("{name}: missing {files:?}"),
            }
            assert_eq!(p.robot_id(), "ur3");
        }
        // A missing mesh is a list of what to drop, not an error.
        let missing = bad!("missing_mesh.urdf");
        let [(name, bytes)] = missing;
        let files = RobotFiles::after_drop(None, vec![(name.into(), bytes)]).unwrap();
        let RobotLoad::Missing { files: needed, .. } = files.load(None).unwrap() else {
            panic!("the ghost mesh was found");
        };
        assert_eq!(needed, ["package://bad/meshes/ghost_link.stl"]);
        assert_eq!((p.joints().to_vec(), p.target()), before);
        p.set_robot("ur3").unwrap();
    }
}
