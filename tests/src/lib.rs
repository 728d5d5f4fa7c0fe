//! Support for reachlab's cross-crate tests: finding the oracle data computed by the paper's own
//! code, and small helpers shared by the test files in `tests/`.
//!
//! Reference files are read from `REACHLAB_REFERENCE_DIR` (default `../shared/reference` beside
//! the repository). A test whose file is missing prints why and returns early, unless
//! `REACHLAB_REQUIRE_REFERENCE=1`, when the absence is a failure. Tests read whatever cases a file
//! holds: the acceptance checks run them on a held-back set with other seeds and counts.

use serde_json::Value;

mod generated {
    // DEFAULT_DIR is read by the native loader only (wasm embeds the files at build time).
    #![cfg_attr(target_arch = "wasm32", allow(dead_code))]
    include!(concat!(env!("OUT_DIR"), "/reference_paths.rs"));
}

pub use robots;

pub mod fuzz;
pub mod soak;

/// Shipped policies' run records (`run.toml`: settings, resolved hyperparameters), embedded as
/// the fuzzer's seeds: every algorithm, HER and not, every environment.
pub const RUN_RECORDS: &[&str] = &[
    include_str!("../../pretrained/ur3/e1/td3/run.toml"),
    include_str!("../../pretrained/ur3/e1/sac_her/run.toml"),
    include_str!("../../pretrained/ur3/e2/ddpg_her/run.toml"),
    include_str!("../../pretrained/ur3/e3/td3-200k/run.toml"),
    include_str!("../../pretrained/abb_irb_120/e3/td3/run.toml"),
];

/// The zoo's sweep manifest (`pretrained/zoo.toml`), embedded as the fuzzer's seed.
pub const ZOO_MANIFEST: &str = include_str!("../../pretrained/zoo.toml");

/// The test robots of our own (`tests/robots/`, not in the page's picker): `(name, URDF, the
/// tip to name where the tree branches)`.
pub const TEST_ROBOTS: &[(&str, &str, Option<&str>)] = &[
    (
        "panda",
        include_str!("../robots/panda/panda.urdf"),
        Some("panda_hand_tcp"),
    ),
    (
        "mesh_arm",
        include_str!("../robots/mesh_arm/mesh_arm.urdf"),
        None,
    ),
    (
        "planar3",
        include_str!("../robots/planar3/planar3.urdf"),
        None,
    ),
];

/// The mesh arm's meshes (`tests/robots/mesh_arm/meshes/`): binary and ASCII STL, and OBJ.
pub const MESH_ARM_MESHES: &[(&str, &[u8])] = &[
    (
        "base_link.stl",
        include_bytes!("../robots/mesh_arm/meshes/base_link.stl"),
    ),
    (
        "shoulder_link.STL",
        include_bytes!("../robots/mesh_arm/meshes/shoulder_link.STL"),
    ),
    (
        "upper_arm_link.obj",
        include_bytes!("../robots/mesh_arm/meshes/upper_arm_link.obj"),
    ),
    (
        "forearm_link.stl",
        include_bytes!("../robots/mesh_arm/meshes/forearm_link.stl"),
    ),
    (
        "wrist_1_link.STL",
        include_bytes!("../robots/mesh_arm/meshes/wrist_1_link.STL"),
    ),
    (
        "wrist_2_link.obj",
        include_bytes!("../robots/mesh_arm/meshes/wrist_2_link.obj"),
    ),
    (
        "wrist_3_link.stl",
        include_bytes!("../robots/mesh_arm/meshes/wrist_3_link.stl"),
    ),
];

/// The corpus of bad robot files (`tests/bad_robots/`), embedded: `(file name, text)`.
pub const BAD_ROBOTS: &[(&str, &str)] = &[
    (
        "branching.urdf",
        include_str!("../bad_robots/branching.urdf"),
    ),
    (
        "floating_joint.urdf",
        include_str!("../bad_robots/floating_joint.urdf"),
    ),
    ("loop.urdf", include_str!("../bad_robots/loop.urdf")),
    (
        "lower_above_upper.urdf",
        include_str!("../bad_robots/lower_above_upper.urdf"),
    ),
    (
        "missing_parent.urdf",
        include_str!("../bad_robots/missing_parent.urdf"),
    ),
    (
        "no_movable_joint.urdf",
        include_str!("../bad_robots/no_movable_joint.urdf"),
    ),
    (
        "non_finite.urdf",
        include_str!("../bad_robots/non_finite.urdf"),
    ),
    ("not_xml.urdf", include_str!("../bad_robots/not_xml.urdf")),
    (
        "spec_empty_search_box.toml",
        include_str!("../bad_robots/spec_empty_search_box.toml"),
    ),
    (
        "spec_home_out_of_limits.toml",
        include_str!("../bad_robots/spec_home_out_of_limits.toml"),
    ),
    (
        "spec_missing_joint.toml",
        include_str!("../bad_robots/spec_missing_joint.toml"),
    ),
    (
        "spec_target_outside.toml",
        include_str!("../bad_robots/spec_target_outside.toml"),
    ),
    (
        "spec_unknown_collider.toml",
        include_str!("../bad_robots/spec_unknown_collider.toml"),
    ),
    (
        "spec_unknown_joint.toml",
        include_str!("../bad_robots/spec_unknown_joint.toml"),
    ),
    (
        "spec_unknown_key.toml",
        include_str!("../bad_robots/spec_unknown_key.toml"),
    ),
    (
        "spec_negative_penalty.toml",
        include_str!("../bad_robots/spec_negative_penalty.toml"),
    ),
    (
        "two_roots.urdf",
        include_str!("../bad_robots/two_roots.urdf"),
    ),
    (
        "billion_laughs.urdf",
        include_str!("../bad_robots/billion_laughs.urdf"),
    ),
    (
        "missing_mesh.urdf",
        include_str!("../bad_robots/missing_mesh.urdf"),
    ),
    (
        "not_a_mesh.urdf",
        include_str!("../bad_robots/not_a_mesh.urdf"),
    ),
    (
        "not_stl_bytes.urdf",
        include_str!("../bad_robots/not_stl_bytes.urdf"),
    ),
    (
        "tree_without_tip.urdf",
        include_str!("../bad_robots/tree_without_tip.urdf"),
    ),
    (
        "truncated_mesh.urdf",
        include_str!("../bad_robots/truncated_mesh.urdf"),
    ),
    (
        "unknown_joint_type.urdf",
        include_str!("../bad_robots/unknown_joint_type.urdf"),
    ),
];

/// The corpus's bad meshes: a PNG named `.stl`, a binary STL cut short.
pub const BAD_MESHES: [&[u8]; 2] = [
    include_bytes!("../bad_robots/png_named.stl"),
    include_bytes!("../bad_robots/truncated.stl"),
];

/// A policy folder of `pretrained/`, embedded at build time.
#[derive(Debug, Clone, Copy)]
pub struct ShippedPolicy {
    /// `<robot>/<env>/<algo>`.
    pub dir: &'static str,
    /// `policy.json`.
    pub json: &'static str,
    /// The weights file it names.
    pub weights: &'static [u8],
}

mod pretrained_index {
    use super::ShippedPolicy;
    include!(concat!(env!("OUT_DIR"), "/pretrained_index.rs"));
}

/// Every policy folder of `pretrained/` (found at build time).
pub fn shipped_policies() -> &'static [ShippedPolicy] {
    pretrained_index::SHIPPED
}

/// Prints a line to the test output (stdout natively, the console under wasm-bindgen-test).
pub fn note(message: &str) {
    #[cfg(target_arch = "wasm32")]
    wasm_bindgen_test::console_log!("{}", message);
    #[cfg(not(target_arch = "wasm32"))]
    println!("{message}");
}

/// Whether a missing reference file must fail the test.
pub fn reference_required() -> bool {
    #[cfg(target_arch = "wasm32")]
    {
        generated::REQUIRE
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::env::var("REACHLAB_REQUIRE_REFERENCE").is_ok_and(|v| v == "1")
    }
}

/// The reference folder in use.
pub fn reference_dir() -> String {
    #[cfg(target_arch = "wasm32")]
    {
        generated::EMBEDDED_DIR.to_owned()
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::env::var("REACHLAB_REFERENCE_DIR")
            .unwrap_or_else(|_| generated::DEFAULT_DIR.to_owned())
    }
}

fn read(name: &str) -> Option<String> {
    #[cfg(target_arch = "wasm32")]
    {
        generated::FILES
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| (*text).to_owned())
    }
    #[cfg(not(target_arch = "wasm32"))]
    {
        std::fs::read_to_string(std::path::Path::new(&reference_dir()).join(name)).ok()
    }
}

/// Loads and parses a reference file, or returns `None` after saying why the test is skipped.
///
/// # Panics
/// When the file is missing and `REACHLAB_REQUIRE_REFERENCE=1`, or when it is not JSON.
pub fn reference(name: &str) -> Option<Value> {
    match read(name) {
        Some(text) => match serde_json::from_str(&text) {
            Ok(v) => Some(v),
            Err(e) => panic!("reference file {name} is not valid JSON: {e}"),
        },
        None => {
            let message = format!(
                "reference file {name} not found in {} (set REACHLAB_REFERENCE_DIR)",
                reference_dir()
            );
            if reference_required() {
                panic!("{message}, and REACHLAB_REQUIRE_REFERENCE=1");
            }
            note(&format!("SKIPPED: {message}"));
            None
        }
    }
}

/// A JSON number array as `Vec<f64>`.
///
/// # Panics
/// When the value is not an array of numbers (a malformed reference file).
pub fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("expected an array, got {v}"))
        .iter()
        .map(|x| {
            x.as_f64()
                .unwrap_or_else(|| panic!("expected a number, got {x}"))
        })
        .collect()
}

/// A JSON matrix (rows of numbers) as `Vec<Vec<f64>>`.
pub fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap_or_else(|| panic!("expected a matrix, got {v}"))
        .iter()
        .map(f64s)
        .collect()
}

/// A row-major 4 × 4 homogeneous matrix as a [`kinematics::glam::DAffine3`].
pub fn affine(v: &Value) -> kinematics::glam::DAffine3 {
    use kinematics::glam::{DAffine3, DMat3, DVec3};
    let m = matrix(v);
    DAffine3 {
        matrix3: DMat3::from_cols(
            DVec3::new(m[0][0], m[1][0], m[2][0]),
            DVec3::new(m[0][1], m[1][1], m[2][1]),
            DVec3::new(m[0][2], m[1][2], m[2][2]),
        ),
        translation: DVec3::new(m[0][3], m[1][3], m[2][3]),
    }
}

/// Largest absolute entry-wise difference between two affine transforms (3 × 4 part).
pub fn affine_diff(a: &kinematics::glam::DAffine3, b: &kinematics::glam::DAffine3) -> f64 {
    let ma = a.matrix3.to_cols_array();
    let mb = b.matrix3.to_cols_array();
    let rot = ma
        .iter()
        .zip(&mb)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    rot.max((a.translation - b.translation).abs().max_element())
}

/// The entries of a JSON object in document order (`serde_json` keeps insertion order only with
/// `preserve_order`; the reference files list robots in the paper's order, but tests must not
/// depend on it, so this sorts by key for determinism).
pub fn entries(v: &Value) -> Vec<(&String, &Value)> {
    let mut e: Vec<_> = v
        .as_object()
        .unwrap_or_else(|| panic!("expected an object, got a {v}"))
        .iter()
        .collect();
    e.sort_by(|a, b| a.0.cmp(b.0));
    e
}

/// A built-in robot from its URDF alone, without the spec's verbatim base matrix. The paper's
/// IRB 14000 mounts are rounded to four decimals (not exactly a rotation); property tests that
/// compare orientations use the URDF's proper rotation instead.
///
/// # Panics
/// For an unknown id or a bad embedded URDF (a defect of the repository).
pub fn urdf_robot(id: &str) -> kinematics::Robot {
    let (urdf, _) = robots::builtin_files(id).unwrap_or_else(|| panic!("no robot {id}"));
    kinematics::Robot::from_urdf_str(urdf).unwrap_or_else(|e| panic!("{id}: {e}"))
}

/// FNV-1a over the bits of a sequence of `f64`: a fingerprint of a trajectory that must be
/// identical on every target.
#[derive(Debug, Clone, Copy)]
pub struct Fingerprint(pub u64);

impl Default for Fingerprint {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fingerprint {
    /// Mixes in one value.
    pub fn add(&mut self, v: f64) {
        for byte in v.to_bits().to_le_bytes() {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Mixes in many values.
    pub fn extend(&mut self, values: &[f64]) {
        for &v in values {
            self.add(v);
        }
    }
}
