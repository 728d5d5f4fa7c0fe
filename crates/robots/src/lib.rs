//! Robot packages: a [`kinematics::Robot`] from its URDF plus a [`ReachSpec`] from its
//! `reach.toml` — what URDF cannot hold: per environment (E1 without, E2 with an obstacle) the
//! home joints, the search box the tool may move in, the target box targets are drawn from, the
//! obstacle; the self-collision pair list; thresholds and episode length; optionally a verbatim
//! base matrix.
//!
//! The paper's six robots ship embedded ([`builtin`], ids in [`BUILTIN`]); any other serial-chain
//! URDF with a spec loads through [`RobotPackage::from_strs`].
//!
//! ```
//! let ur3 = robots::builtin("ur3")?;
//! assert_eq!(ur3.robot.dof(), 6);
//! let e1 = ur3.spec.env(robots::EnvId::E1)?;
//! assert!(e1.search_box.contains(e1.target_box.centre()));
//! # Ok::<(), robots::SpecError>(())
//! ```

pub mod derive;
mod spec;

pub use geometry::{Aabb, Obstacle};
pub use spec::{EnvId, EnvSpec, MAX_SPEC_BYTES, RandomObstacle, ReachSpec, SpecError};

use kinematics::Robot;

/// A robot and its reach spec, checked against each other.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPackage {
    /// The kinematic model (with the spec's base matrix applied, if it has one).
    pub robot: Robot,
    /// The reach spec.
    pub spec: ReachSpec,
}

impl RobotPackage {
    /// Builds a package from URDF text and reach-spec TOML text.
    ///
    /// # Errors
    /// [`SpecError::Robot`] for a bad URDF, another [`SpecError`] for a bad spec.
    pub fn from_strs(urdf: &str, spec_toml: &str) -> Result<Self, SpecError> {
        let robot = spec::robot_for_spec(urdf, spec_toml)?;
        let (spec, base) = ReachSpec::from_toml(spec_toml, &robot)?;
        let robot = match base {
            Some(base) => robot.with_base(base)?,
            None => robot,
        };
        Ok(Self { robot, spec })
    }
}

/// Ids of the embedded robots, in the paper's order.
pub const BUILTIN: [&str; 6] = [
    "ur3",
    "abb_irb_120",
    "abb_irb_120_linear_axis",
    "abb_irb_14000_left",
    "abb_irb_14000_right",
    "epson_ls3_b401s",
];

macro_rules! embedded {
    ($id:literal) => {
        (
            include_str!(concat!("../../../robots/", $id, "/", $id, ".urdf")),
            include_str!(concat!("../../../robots/", $id, "/reach.toml")),
        )
    };
}

/// The URDF and reach-spec texts of an embedded robot.
pub fn builtin_files(id: &str) -> Option<(&'static str, &'static str)> {
    Some(match id {
        "ur3" => embedded!("ur3"),
        "abb_irb_120" => embedded!("abb_irb_120"),
        "abb_irb_120_linear_axis" => embedded!("abb_irb_120_linear_axis"),
        "abb_irb_14000_left" => embedded!("abb_irb_14000_left"),
        "abb_irb_14000_right" => embedded!("abb_irb_14000_right"),
        "epson_ls3_b401s" => embedded!("epson_ls3_b401s"),
        _ => return None,
    })
}

/// Loads an embedded robot by id.
///
/// # Errors
/// [`SpecError::UnknownRobot`] for an id not in [`BUILTIN`].
pub fn builtin(id: &str) -> Result<RobotPackage, SpecError> {
    let (urdf, spec) =
        builtin_files(id).ok_or_else(|| SpecError::UnknownRobot { id: id.to_owned() })?;
    RobotPackage::from_strs(urdf, spec)
}
