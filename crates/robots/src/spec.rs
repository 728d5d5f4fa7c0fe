//! The reach spec (`reach.toml`): parsed into raw serde structs, then validated against the robot
//! into [`ReachSpec`] ("parse, don't validate": a `ReachSpec` is always consistent).

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use geometry::{Aabb, Obstacle};
use kinematics::glam::{DAffine3, DMat3, DVec3};
use kinematics::{Robot, RobotError};
use serde::Deserialize;
use thiserror::Error;

/// The largest reach spec read (bytes): the six robots' are under 8 KiB, a derived one with
/// its boxes under 16 KiB.
pub const MAX_SPEC_BYTES: usize = 1 << 20;

/// Why a reach spec (or the robot package it belongs to) was refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SpecError {
    /// The URDF is bad.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// The TOML does not parse or does not have the expected shape (unknown keys included).
    #[error("reach spec is not valid TOML of the expected shape: {message}")]
    Toml {
        /// What the parser said.
        message: String,
    },
    /// The spec's text is larger than [`MAX_SPEC_BYTES`] (refused before it is parsed).
    #[error("the reach spec has {bytes} bytes; at most {max} are read")]
    TooLarge {
        /// Its size.
        bytes: usize,
        /// The limit.
        max: usize,
    },
    /// No robot with this id is embedded.
    #[error("no built-in robot `{id}` (known: {known})", known = crate::BUILTIN.join(", "))]
    UnknownRobot {
        /// The id asked for.
        id: String,
    },
    /// The spec defines no environment table.
    #[error("the reach spec defines no environment (a table such as [e1])")]
    NoEnvironment,
    /// The spec lacks the environment asked for.
    #[error("the reach spec has no environment `{env}` (it defines: {known})")]
    MissingEnv {
        /// The environment.
        env: EnvId,
        /// The environments it defines, comma-separated.
        known: String,
    },
    /// A home names a joint the robot does not have.
    #[error("{env}.home names joint `{joint}`, which the robot does not have")]
    UnknownJoint {
        /// The environment.
        env: EnvId,
        /// The unknown joint name.
        joint: String,
    },
    /// A home leaves a joint out.
    #[error("{env}.home gives no value for joint `{joint}`")]
    MissingJoint {
        /// The environment.
        env: EnvId,
        /// The joint without a value.
        joint: String,
    },
    /// A home value lies outside its joint's limits.
    #[error("{env}.home: joint `{joint}` = {value} lies outside [{lower}, {upper}]")]
    HomeOutOfLimits {
        /// The environment.
        env: EnvId,
        /// The joint.
        joint: String,
        /// Its home value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A box has no volume along an axis (`max ≤ min`).
    #[error("{env}.{which} is empty along {axis}: min {min} ≥ max {max}")]
    EmptyBox {
        /// The environment.
        env: EnvId,
        /// `search_box` or `target_box`.
        which: &'static str,
        /// `x`, `y` or `z`.
        axis: char,
        /// Its min along that axis.
        min: f64,
        /// Its max along that axis.
        max: f64,
    },
    /// The target box reaches outside the search box.
    #[error("{env}.target_box is not inside {env}.search_box")]
    TargetBoxOutsideSearchBox {
        /// The environment.
        env: EnvId,
    },
    /// A pair names a collider the robot does not have.
    #[error("collision.self_pairs names collider `{name}`, which the URDF does not define")]
    UnknownCollider {
        /// The unknown collider name.
        name: String,
    },
    /// A number is NaN or infinite.
    #[error("{field} is not finite ({value})")]
    NonFinite {
        /// Where it sits.
        field: String,
        /// The value.
        value: f64,
    },
    /// A value is out of its allowed range.
    #[error("{field}: {reason}")]
    InvalidValue {
        /// Where it sits.
        field: String,
        /// What is wrong.
        reason: &'static str,
    },
}

/// The name of an environment of a reach spec: the TOML table it is defined in (`[e1]`, `[e2]`,
/// any other). Which environment behaves how is the data of its table (boxes, home, an optional
/// obstacle), not a branch on this name, so a new environment (E3, a derived spec) is a new
/// table. A lowercase ASCII letter, then letters, digits or `_`, at most [`EnvId::MAX_LEN`]
/// bytes; stored inline so that it stays `Copy` in configs and errors.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct EnvId {
    len: u8,
    bytes: [u8; EnvId::MAX_LEN],
}

impl EnvId {
    /// The longest name, in bytes.
    pub const MAX_LEN: usize = 15;
    /// The paper's E1: no obstacle (the original mode "Default").
    pub const E1: EnvId = EnvId::from_valid("e1");
    /// The paper's E2: one static obstacle (the original mode "Collision-Free").
    pub const E2: EnvId = EnvId::from_valid("e2");
    /// E3, beyond the paper: an obstacle drawn every episode and observed.
    pub const E3: EnvId = EnvId::from_valid("e3");

    /// `name` as an id, for names known to be valid (the constants above).
    const fn from_valid(name: &str) -> EnvId {
        let src = name.as_bytes();
        let mut bytes = [0u8; EnvId::MAX_LEN];
        let mut i = 0;
        while i < src.len() && i < EnvId::MAX_LEN {
            bytes[i] = src[i];
            i += 1;
        }
        EnvId {
            len: i as u8,
            bytes,
        }
    }

    /// Checks and stores `name` (case-insensitive: stored in lowercase).
    ///
    /// # Errors
    /// [`SpecError::InvalidValue`] for an empty, too long or badly formed name.
    pub fn new(name: &str) -> Result<EnvId, SpecError> {
        let lower = name.to_ascii_lowercase();
        let b = lower.as_bytes();
        let well_formed = !b.is_empty()
            && b.len() <= EnvId::MAX_LEN
            && b[0].is_ascii_lowercase()
            && b.iter()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || *c == b'_');
        if !well_formed {
            return Err(SpecError::InvalidValue {
                field: format!("environment `{name}`"),
                reason: "an environment is named by a letter, then letters, digits or `_` \
                         (at most 15), e.g. e1 or e2",
            });
        }
        Ok(EnvId::from_valid(&lower))
    }

    /// The name: `"e1"`, `"e2"`, ….
    pub fn as_str(&self) -> &str {
        // Always ASCII (checked on construction); the fallback is unreachable.
        core::str::from_utf8(&self.bytes[..usize::from(self.len)]).unwrap_or("")
    }
}

impl PartialOrd for EnvId {
    fn partial_cmp(&self, other: &Self) -> Option<core::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for EnvId {
    fn cmp(&self, other: &Self) -> core::cmp::Ordering {
        self.as_str().cmp(other.as_str())
    }
}

impl fmt::Debug for EnvId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "EnvId({:?})", self.as_str())
    }
}

impl fmt::Display for EnvId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl serde::Serialize for EnvId {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

impl<'de> Deserialize<'de> for EnvId {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

impl FromStr for EnvId {
    type Err = SpecError;
    fn from_str(s: &str) -> Result<Self, SpecError> {
        EnvId::new(s)
    }
}

/// One environment of a robot.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvSpec {
    /// Which one.
    pub id: EnvId,
    /// Joint values at reset, in the robot's joint order.
    pub home: Vec<f64>,
    /// Commanded tool positions outside this box end the episode (no motion).
    pub search_box: Aabb,
    /// Targets are drawn uniformly from this box.
    pub target_box: Aabb,
    /// The obstacle (E2): the same every episode.
    pub obstacle: Option<Obstacle>,
    /// An obstacle drawn every episode (E3); never together with `obstacle`.
    pub random_obstacle: Option<RandomObstacle>,
    /// Success when the tool is closer than this to the target (strict).
    pub distance_threshold: f64,
    /// Episode length limit.
    pub max_episode_steps: u32,
    /// Subtracted from the reward of a step that fails (a collision, an IK failure, a command
    /// outside the search box): 0 in the paper's E1 and E2, whose failures cost nothing (they
    /// are truncations, bootstrapped through, so a policy is never taught to avoid them); E3
    /// sets it so that its policies learn to keep clear of the obstacle they see.
    pub failure_penalty: f64,
    /// Tool axes (x, y, z) a command does not move along: the action's component on a fixed
    /// axis is ignored and IK holds the home tool's coordinate there. A planar
    /// arm's plane normal is fixed (derivation writes it), since its tool cannot leave the
    /// plane; the paper's robots fix none.
    pub fixed_axes: [bool; 3],
}

/// Where an episode's random obstacle comes from (E3): a sphere whose centre is uniform in
/// `region` and radius uniform in `radius`; the env redraws it while it overlaps the target or
/// the robot at home.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RandomObstacle {
    /// Where centres are drawn (inside the search box).
    pub region: Aabb,
    /// The radius range `[min, max]` (m), `0 < min ≤ max`.
    pub radius: [f64; 2],
    /// The policy observes the obstacle (its observation gains centre and radius).
    pub observed: bool,
}

/// A validated reach spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ReachSpec {
    /// Robot id.
    pub id: String,
    /// Display name.
    pub name: String,
    /// URDF file name, beside the spec.
    pub urdf: String,
    /// Self-collision pairs as indices into [`Robot::colliders`].
    pub self_pairs: Vec<(usize, usize)>,
    /// The same pairs by collider name.
    pub self_pair_names: Vec<(String, String)>,
    envs: Vec<EnvSpec>,
}

impl ReachSpec {
    /// The environment `id`.
    ///
    /// # Errors
    /// [`SpecError::MissingEnv`] when the spec does not define it.
    pub fn env(&self, id: EnvId) -> Result<&EnvSpec, SpecError> {
        self.envs
            .iter()
            .find(|e| e.id == id)
            .ok_or_else(|| SpecError::MissingEnv {
                env: id,
                known: self
                    .envs
                    .iter()
                    .map(|e| e.id.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Every environment defined.
    pub fn envs(&self) -> &[EnvSpec] {
        &self.envs
    }

    /// Parses and validates a spec against `robot`. Returns the spec and, if the spec carries a
    /// verbatim base matrix, that matrix (to apply with [`Robot::with_base`]).
    ///
    /// # Errors
    /// A [`SpecError`] naming the problem.
    pub fn from_toml(text: &str, robot: &Robot) -> Result<(Self, Option<DAffine3>), SpecError> {
        let toml_error = |e: toml::de::Error| SpecError::Toml {
            message: e.to_string(),
        };
        if text.len() > MAX_SPEC_BYTES {
            return Err(SpecError::TooLarge {
                bytes: text.len(),
                max: MAX_SPEC_BYTES,
            });
        }
        let mut table: toml::Table = toml::from_str(text).map_err(toml_error)?;
        // Every top-level table but `[collision]` is an environment, named by its key.
        let env_keys: Vec<String> = table
            .iter()
            .filter(|(k, v)| v.is_table() && !NON_ENV_TABLES.contains(&k.as_str()))
            .map(|(k, _)| k.clone())
            .collect();
        let mut raw_envs = Vec::with_capacity(env_keys.len());
        for key in env_keys {
            let id = EnvId::new(&key)?;
            let Some(value) = table.remove(&key) else {
                continue;
            };
            let raw_env: RawEnv =
                value
                    .try_into()
                    .map_err(|e: toml::de::Error| SpecError::Toml {
                        message: format!("[{key}]: {e}"),
                    })?;
            raw_envs.push((id, raw_env));
        }
        raw_envs.sort_by_key(|(id, _)| *id);
        let raw: RawSpec = toml::Value::Table(table).try_into().map_err(toml_error)?;
        let base = raw
            .base_transform
            .as_ref()
            .map(|m| base_matrix(m))
            .transpose()?;
        let mut self_pairs = Vec::new();
        let mut self_pair_names = Vec::new();
        for [a, b] in &raw.collision.self_pairs {
            let index = |name: &String| {
                robot
                    .collider_index(name)
                    .ok_or_else(|| SpecError::UnknownCollider { name: name.clone() })
            };
            let (i, j) = (index(a)?, index(b)?);
            if i == j {
                return Err(SpecError::InvalidValue {
                    field: format!("collision.self_pairs [{a}, {b}]"),
                    reason: "a collider cannot collide with itself",
                });
            }
            self_pairs.push((i, j));
            self_pair_names.push((a.clone(), b.clone()));
        }
        let mut envs = Vec::new();
        for (id, raw_env) in &raw_envs {
            envs.push(env_spec(*id, raw_env, robot)?);
        }
        if envs.is_empty() {
            return Err(SpecError::NoEnvironment);
        }
        Ok((
            Self {
                id: raw.id,
                name: raw.name,
                urdf: raw.urdf,
                self_pairs,
                self_pair_names,
                envs,
            },
            base,
        ))
    }
}

/// Top-level tables that are not environments.
const NON_ENV_TABLES: [&str; 2] = ["collision", "chain"];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    id: String,
    name: String,
    urdf: String,
    #[serde(default)]
    base_transform: Option<Vec<Vec<f64>>>,
    #[serde(default)]
    collision: RawCollision,
    #[serde(default)]
    #[expect(
        dead_code,
        reason = "read by `robot_for_spec`; declared so that unknown keys are refused"
    )]
    chain: Option<RawChain>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCollision {
    #[serde(default)]
    self_pairs: Vec<[String; 2]>,
    #[serde(default)]
    #[expect(
        dead_code,
        reason = "read by `robot_for_spec`; declared so that unknown keys are refused"
    )]
    boxes: Option<Vec<RawBoxCollider>>,
}

/// `[chain]`: how a URDF tree becomes the chain (a derived spec writes it).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawChain {
    /// The tip link (the deepest leaf when absent).
    #[serde(default)]
    tip: Option<String>,
    /// Ranges replacing the URDF's (bounded ranges for `continuous` joints).
    #[serde(default)]
    limits: BTreeMap<String, [f64; 2]>,
}

/// `[[collision.boxes]]`: a box collider in a link's frame, replacing the URDF's geometry.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBoxCollider {
    name: String,
    link: String,
    centre: [f64; 3],
    rpy: [f64; 3],
    size: [f64; 3],
}

/// Builds the robot a spec describes from its URDF: a spec with a `[chain]` table reads the
/// URDF as a tree (the chain to its tip) and bounds the joints it lists; one with
/// `[[collision.boxes]]` replaces the URDF's colliders by those boxes. A spec with neither
/// reads the URDF as [`Robot::from_urdf_str`] does.
pub(crate) fn robot_for_spec(urdf: &str, text: &str) -> Result<Robot, SpecError> {
    if text.len() > MAX_SPEC_BYTES {
        return Err(SpecError::TooLarge {
            bytes: text.len(),
            max: MAX_SPEC_BYTES,
        });
    }
    let table: toml::Table = toml::from_str(text).map_err(|e| SpecError::Toml {
        message: e.to_string(),
    })?;
    let chain: Option<RawChain> = match table.get("chain") {
        None => None,
        Some(v) => Some(
            v.clone()
                .try_into()
                .map_err(|e: toml::de::Error| SpecError::Toml {
                    message: format!("[chain]: {e}"),
                })?,
        ),
    };
    let boxes: Option<Vec<RawBoxCollider>> = match table
        .get("collision")
        .and_then(|c| c.get("boxes"))
    {
        None => None,
        Some(v) => Some(
            v.clone()
                .try_into()
                .map_err(|e: toml::de::Error| SpecError::Toml {
                    message: format!("[[collision.boxes]]: {e}"),
                })?,
        ),
    };
    let mut robot = match &chain {
        None => Robot::from_urdf_str(urdf)?,
        Some(chain) => {
            let tip = match &chain.tip {
                Some(name) => kinematics::Tip::Named(name.clone()),
                None => kinematics::Tip::Deepest,
            };
            Robot::from_urdf_str_with(urdf, &kinematics::ChainOptions { tip })?.0
        }
    };
    if let Some(chain) = &chain {
        for (joint, [lower, upper]) in &chain.limits {
            let index = robot
                .joint_index(joint)
                .ok_or_else(|| SpecError::InvalidValue {
                    field: format!("chain.limits.{joint}"),
                    reason: "names a joint the chain does not have",
                })?;
            robot = robot.with_limits(
                index,
                kinematics::Limits {
                    lower: *lower,
                    upper: *upper,
                },
            )?;
        }
    }
    if let Some(boxes) = boxes {
        let mut colliders = Vec::with_capacity(boxes.len());
        for b in &boxes {
            let field = || format!("collision.boxes `{}`", b.name);
            finite(field, &b.centre)?;
            finite(field, &b.rpy)?;
            finite(field, &b.size)?;
            if b.size.iter().any(|&s| s <= 0.0) {
                return Err(SpecError::InvalidValue {
                    field: field(),
                    reason: "size must be positive",
                });
            }
            if colliders
                .iter()
                .any(|c: &kinematics::Collider| c.name == b.name)
            {
                return Err(SpecError::InvalidValue {
                    field: field(),
                    reason: "two boxes share a name",
                });
            }
            let link = robot
                .links()
                .iter()
                .find(|l| l.name == b.link)
                .ok_or_else(|| SpecError::InvalidValue {
                    field: field(),
                    reason: "names a link the chain does not have",
                })?;
            let local = DAffine3 {
                matrix3: rotation_from_rpy(b.rpy),
                translation: DVec3::from_array(b.centre),
            };
            colliders.push(kinematics::Collider {
                name: b.name.clone(),
                link: b.link.clone(),
                frame: link.frame,
                offset: link.offset * local,
                geometry: kinematics::Geometry::Box {
                    size: DVec3::from_array(b.size),
                },
            });
        }
        robot = robot.with_colliders(colliders);
    }
    Ok(robot)
}

/// URDF `rpy`: R = Rz(yaw) · Ry(pitch) · Rx(roll).
pub(crate) fn rotation_from_rpy(rpy: [f64; 3]) -> DMat3 {
    DMat3::from_rotation_z(rpy[2]) * DMat3::from_rotation_y(rpy[1]) * DMat3::from_rotation_x(rpy[0])
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEnv {
    max_episode_steps: u32,
    distance_threshold: f64,
    home: BTreeMap<String, f64>,
    search_box: RawBox,
    target_box: RawBox,
    #[serde(default)]
    obstacle: Option<RawObstacle>,
    #[serde(default)]
    random_obstacle: Option<RawRandomObstacle>,
    #[serde(default)]
    failure_penalty: f64,
    #[serde(default)]
    fixed_axes: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRandomObstacle {
    region: RawBox,
    radius: [f64; 2],
    #[serde(default)]
    observed: bool,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBox {
    min: [f64; 3],
    max: [f64; 3],
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObstacle {
    centre: [f64; 3],
    radius: f64,
    aabb_size: [f64; 3],
}

fn finite(field: impl FnOnce() -> String, values: &[f64]) -> Result<(), SpecError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(SpecError::NonFinite {
            field: field(),
            value,
        }),
        None => Ok(()),
    }
}

fn base_matrix(rows: &[Vec<f64>]) -> Result<DAffine3, SpecError> {
    let shape_ok = rows.len() == 4 && rows.iter().all(|r| r.len() == 4);
    if !shape_ok {
        return Err(SpecError::InvalidValue {
            field: "base_transform".into(),
            reason: "must be a 4 × 4 matrix (4 rows of 4 numbers)",
        });
    }
    for row in rows {
        finite(|| "base_transform".into(), row)?;
    }
    if rows[3] != [0.0, 0.0, 0.0, 1.0] {
        return Err(SpecError::InvalidValue {
            field: "base_transform".into(),
            reason: "the last row must be [0, 0, 0, 1]",
        });
    }
    Ok(DAffine3 {
        matrix3: DMat3::from_cols(
            DVec3::new(rows[0][0], rows[1][0], rows[2][0]),
            DVec3::new(rows[0][1], rows[1][1], rows[2][1]),
            DVec3::new(rows[0][2], rows[1][2], rows[2][2]),
        ),
        translation: DVec3::new(rows[0][3], rows[1][3], rows[2][3]),
    })
}

fn aabb(env: EnvId, which: &'static str, raw: &RawBox) -> Result<Aabb, SpecError> {
    finite(|| format!("{env}.{which}.min"), &raw.min)?;
    finite(|| format!("{env}.{which}.max"), &raw.max)?;
    for (axis, (min, max)) in ['x', 'y', 'z']
        .into_iter()
        .zip(raw.min.into_iter().zip(raw.max))
    {
        if max <= min {
            return Err(SpecError::EmptyBox {
                env,
                which,
                axis,
                min,
                max,
            });
        }
    }
    Ok(Aabb {
        min: DVec3::from_array(raw.min),
        max: DVec3::from_array(raw.max),
    })
}

fn env_spec(id: EnvId, raw: &RawEnv, robot: &Robot) -> Result<EnvSpec, SpecError> {
    for name in raw.home.keys() {
        if robot.joint_index(name).is_none() {
            return Err(SpecError::UnknownJoint {
                env: id,
                joint: name.clone(),
            });
        }
    }
    let mut home = Vec::with_capacity(robot.dof());
    for joint in robot.joints() {
        let value = *raw
            .home
            .get(joint.name())
            .ok_or_else(|| SpecError::MissingJoint {
                env: id,
                joint: joint.name().to_owned(),
            })?;
        finite(|| format!("{id}.home.{}", joint.name()), &[value])?;
        let limits = joint.limits();
        if !limits.contains(value) {
            return Err(SpecError::HomeOutOfLimits {
                env: id,
                joint: joint.name().to_owned(),
                value,
                lower: limits.lower,
                upper: limits.upper,
            });
        }
        home.push(value);
    }
    let search_box = aabb(id, "search_box", &raw.search_box)?;
    let target_box = aabb(id, "target_box", &raw.target_box)?;
    if !search_box.contains_box(&target_box) {
        return Err(SpecError::TargetBoxOutsideSearchBox { env: id });
    }
    finite(
        || format!("{id}.distance_threshold"),
        &[raw.distance_threshold],
    )?;
    if raw.distance_threshold <= 0.0 {
        return Err(SpecError::InvalidValue {
            field: format!("{id}.distance_threshold"),
            reason: "must be positive",
        });
    }
    if raw.max_episode_steps == 0 {
        return Err(SpecError::InvalidValue {
            field: format!("{id}.max_episode_steps"),
            reason: "must be at least 1",
        });
    }
    finite(|| format!("{id}.failure_penalty"), &[raw.failure_penalty])?;
    if raw.failure_penalty < 0.0 {
        return Err(SpecError::InvalidValue {
            field: format!("{id}.failure_penalty"),
            reason: "must not be negative (it is subtracted from the reward)",
        });
    }
    let mut fixed_axes = [false; 3];
    for name in &raw.fixed_axes {
        let axis = match name.as_str() {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => {
                return Err(SpecError::InvalidValue {
                    field: format!("{id}.fixed_axes"),
                    reason: "entries must be \"x\", \"y\" or \"z\"",
                });
            }
        };
        if fixed_axes[axis] {
            return Err(SpecError::InvalidValue {
                field: format!("{id}.fixed_axes"),
                reason: "an axis is listed twice",
            });
        }
        fixed_axes[axis] = true;
    }
    if fixed_axes.iter().all(|&f| f) {
        return Err(SpecError::InvalidValue {
            field: format!("{id}.fixed_axes"),
            reason: "at least one axis must stay free, or no command moves the tool",
        });
    }
    let obstacle = match &raw.obstacle {
        None => None,
        Some(o) => {
            finite(|| format!("{id}.obstacle.centre"), &o.centre)?;
            finite(|| format!("{id}.obstacle.radius"), &[o.radius])?;
            finite(|| format!("{id}.obstacle.aabb_size"), &o.aabb_size)?;
            if o.radius <= 0.0 || o.aabb_size.iter().any(|&s| s <= 0.0) {
                return Err(SpecError::InvalidValue {
                    field: format!("{id}.obstacle"),
                    reason: "radius and aabb_size must be positive",
                });
            }
            Some(Obstacle {
                centre: DVec3::from_array(o.centre),
                radius: o.radius,
                aabb_size: DVec3::from_array(o.aabb_size),
            })
        }
    };
    let random_obstacle = match &raw.random_obstacle {
        None => None,
        Some(_) if obstacle.is_some() => {
            return Err(SpecError::InvalidValue {
                field: format!("{id}.random_obstacle"),
                reason: "an environment has a fixed obstacle or a random one, not both",
            });
        }
        Some(o) => {
            let region = aabb(id, "random_obstacle.region", &o.region)?;
            finite(|| format!("{id}.random_obstacle.radius"), &o.radius)?;
            let [lo, hi] = o.radius;
            if !(lo > 0.0 && lo <= hi) {
                return Err(SpecError::InvalidValue {
                    field: format!("{id}.random_obstacle.radius"),
                    reason: "must be [min, max] with 0 < min <= max",
                });
            }
            if !search_box.contains_box(&region) {
                return Err(SpecError::InvalidValue {
                    field: format!("{id}.random_obstacle.region"),
                    reason: "must lie inside the search box",
                });
            }
            Some(RandomObstacle {
                region,
                radius: o.radius,
                observed: o.observed,
            })
        }
    };
    Ok(EnvSpec {
        id,
        home,
        search_box,
        target_box,
        obstacle,
        random_obstacle,
        distance_threshold: raw.distance_threshold,
        max_episode_steps: raw.max_episode_steps,
        failure_penalty: raw.failure_penalty,
        fixed_axes,
    })
}
