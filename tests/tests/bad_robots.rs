//! The corpus of bad robot files in `tests/bad_robots/`: each one gives the typed error that names
//! its problem — never a panic, never a robot. Runs natively and under wasm-bindgen-test (the
//! files are embedded at compile time).

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used)]

use kinematics::{Robot, RobotError};
use robots::{EnvId, RobotPackage, SpecError};
use wasm_bindgen_test::wasm_bindgen_test;

macro_rules! corpus {
    ($name:literal) => {
        include_str!(concat!("../bad_robots/", $name))
    };
}

fn urdf_error(text: &str) -> RobotError {
    match Robot::from_urdf_str(text) {
        Ok(robot) => panic!("a bad URDF loaded as robot `{}`", robot.name()),
        Err(e) => e,
    }
}

fn spec_error(spec: &str) -> SpecError {
    let (urdf, _) = robots::builtin_files("ur3").expect("ur3");
    match RobotPackage::from_strs(urdf, spec) {
        Ok(_) => panic!("a bad spec loaded"),
        Err(e) => e,
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn not_xml() {
    let e = urdf_error(corpus!("not_xml.urdf"));
    assert!(matches!(e, RobotError::Urdf { .. }), "{e:?}");
}

#[wasm_bindgen_test(unsupported = test)]
fn missing_parent() {
    let e = urdf_error(corpus!("missing_parent.urdf"));
    assert!(
        matches!(&e, RobotError::UnknownLink { joint, role: "parent", link } if joint == "joint_2" && link == "ghost_link"),
        "{e:?}"
    );
    assert!(e.to_string().contains("ghost_link"));
}

#[wasm_bindgen_test(unsupported = test)]
fn loop_of_joints() {
    let e = urdf_error(corpus!("loop.urdf"));
    assert!(matches!(e, RobotError::Loop { .. }), "{e:?}");
}

#[wasm_bindgen_test(unsupported = test)]
fn branching_chain() {
    let e = urdf_error(corpus!("branching.urdf"));
    assert!(
        matches!(&e, RobotError::Branching { link, joints } if link == "base_link" && joints.len() == 2),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn unknown_joint_type() {
    let e = urdf_error(corpus!("unknown_joint_type.urdf"));
    assert!(
        matches!(&e, RobotError::UnsupportedJointType { joint, kind } if joint == "wrist_ball" && kind == "ball"),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn floating_joint() {
    let e = urdf_error(corpus!("floating_joint.urdf"));
    assert!(
        matches!(&e, RobotError::UnsupportedJointType { joint, kind } if joint == "free_flyer" && kind == "floating"),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn non_finite_number() {
    let e = urdf_error(corpus!("non_finite.urdf"));
    assert!(
        matches!(&e, RobotError::NonFinite { element, value } if element.contains("joint_2") && value.is_nan()),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn lower_limit_above_upper() {
    let e = urdf_error(corpus!("lower_above_upper.urdf"));
    assert!(
        matches!(&e, RobotError::InvalidLimits { joint, lower, upper } if joint == "elbow" && *lower == 2.0 && *upper == 1.5),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn two_roots() {
    let e = urdf_error(corpus!("two_roots.urdf"));
    assert!(matches!(e, RobotError::SeveralRoots { .. }), "{e:?}");
}

#[wasm_bindgen_test(unsupported = test)]
fn no_movable_joint() {
    let e = urdf_error(corpus!("no_movable_joint.urdf"));
    assert!(matches!(e, RobotError::NoMovableJoints), "{e:?}");
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_naming_an_unknown_joint() {
    let e = spec_error(corpus!("spec_unknown_joint.toml"));
    assert!(
        matches!(&e, SpecError::UnknownJoint { env: EnvId::E1, joint } if joint == "joint_9"),
        "{e:?}"
    );
    assert!(e.to_string().contains("joint_9"));
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_missing_a_joint() {
    let e = spec_error(corpus!("spec_missing_joint.toml"));
    assert!(
        matches!(&e, SpecError::MissingJoint { env: EnvId::E1, joint } if joint == "joint_1"),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_with_an_empty_search_box() {
    let e = spec_error(corpus!("spec_empty_search_box.toml"));
    assert!(
        matches!(
            e,
            SpecError::EmptyBox {
                env: EnvId::E1,
                which: "search_box",
                axis: 'y',
                ..
            }
        ),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_home_out_of_limits() {
    let e = spec_error(corpus!("spec_home_out_of_limits.toml"));
    assert!(
        matches!(&e, SpecError::HomeOutOfLimits { joint, value, .. } if joint == "joint_1" && *value == 4.0),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_target_box_outside_search_box() {
    let e = spec_error(corpus!("spec_target_outside.toml"));
    assert!(
        matches!(e, SpecError::TargetBoxOutsideSearchBox { env: EnvId::E1 }),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_with_an_unknown_key() {
    let e = spec_error(corpus!("spec_unknown_key.toml"));
    assert!(
        matches!(&e, SpecError::Toml { message } if message.contains("serach_box")),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn a_spec_over_its_size_cap_is_refused_before_parsing() {
    // A valid spec padded with a comment past the cap: refused by its size, not parsed.
    let (_, spec) = robots::builtin_files("ur3").unwrap();
    let padded = format!("{spec}\n#{}\n", "x".repeat(robots::MAX_SPEC_BYTES));
    let e = spec_error(&padded);
    assert!(
        matches!(e, SpecError::TooLarge { bytes, max } if bytes == padded.len() && max == robots::MAX_SPEC_BYTES),
        "{e:?}"
    );
    assert!(e.to_string().contains("at most 1048576"), "{e}");
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_naming_an_unknown_collider() {
    let e = spec_error(corpus!("spec_unknown_collider.toml"));
    assert!(
        matches!(&e, SpecError::UnknownCollider { name } if name == "Joint_33"),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn the_six_robots_load_with_their_three_environments() {
    for id in robots::BUILTIN {
        let package = robots::builtin(id).unwrap_or_else(|e| panic!("{id}: {e}"));
        assert_eq!(package.spec.id, id);
        for env in [EnvId::E1, EnvId::E2, EnvId::E3] {
            let spec = package.spec.env(env).expect("env");
            assert_eq!(spec.home.len(), package.robot.dof());
            assert!(spec.search_box.contains_box(&spec.target_box));
            assert_eq!(spec.obstacle.is_some(), env == EnvId::E2);
            assert_eq!(spec.random_obstacle.is_some(), env == EnvId::E3);
        }
        // E3 is E2 with the obstacle drawn every episode.
        let (e2, e3) = (
            package.spec.env(EnvId::E2).expect("e2"),
            package.spec.env(EnvId::E3).expect("e3"),
        );
        assert_eq!(
            (e2.home.clone(), e2.search_box, e2.target_box),
            (e3.home.clone(), e3.search_box, e3.target_box)
        );
        let rule = e3.random_obstacle.expect("rule");
        assert!(
            rule.observed
                && rule
                    .region
                    .contains(e2.obstacle.expect("e2 obstacle").centre)
        );
        assert!(!package.spec.self_pairs.is_empty());
    }
    assert!(matches!(
        robots::builtin("kuka"),
        Err(SpecError::UnknownRobot { id }) if id == "kuka"
    ));
}

/// The ur3's own spec with `extra` appended.
fn ur3_spec_with(extra: &str) -> String {
    let (_, spec) = robots::builtin_files("ur3").expect("ur3");
    format!("{spec}\n{extra}")
}

/// An environment is a table of the spec, named by its key: a third one is data, not code.
#[wasm_bindgen_test(unsupported = test)]
fn a_spec_may_define_more_environments_than_the_papers_two() {
    let package = robots::builtin("ur3").expect("ur3");
    let e2 = package.spec.env(EnvId::E2).expect("e2");
    let (urdf, _) = robots::builtin_files("ur3").expect("ur3");
    let home: Vec<String> = package
        .robot
        .joints()
        .iter()
        .zip(&e2.home)
        .map(|(j, v)| format!("{} = {v:?}", j.name()))
        .collect();
    let extra = format!(
        "[e3_wide]\nmax_episode_steps = 50\ndistance_threshold = 0.02\nhome = {{ {} }}\n\
         search_box = {{ min = {:?}, max = {:?} }}\ntarget_box = {{ min = {:?}, max = {:?} }}\n\
         obstacle = {{ centre = [0.3, 0.0, 0.2], radius = 0.05, aabb_size = [0.1, 0.1, 0.1] }}\n",
        home.join(", "),
        e2.search_box.min.to_array(),
        e2.search_box.max.to_array(),
        e2.target_box.min.to_array(),
        e2.target_box.max.to_array(),
    );
    let spec = ur3_spec_with(&extra);
    let loaded = RobotPackage::from_strs(urdf, &spec).expect("a third environment loads");
    let id: EnvId = "E3_wide".parse().expect("a well-formed name");
    assert_eq!(id.as_str(), "e3_wide");
    let e3 = loaded.spec.env(id).expect("e3_wide");
    assert_eq!(e3.max_episode_steps, 50);
    assert_eq!(e3.obstacle.expect("obstacle").radius, 0.05);
    let names: Vec<&str> = loaded.spec.envs().iter().map(|e| e.id.as_str()).collect();
    assert_eq!(names, ["e1", "e2", "e3", "e3_wide"]);
    // Asking for one it lacks names the ones it has.
    let e = package
        .spec
        .env("e9".parse().expect("name"))
        .expect_err("no e9");
    assert!(
        matches!(&e, SpecError::MissingEnv { known, .. } if known == "e1, e2, e3"),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn an_environment_table_with_a_bad_name_or_shape_is_refused() {
    for bad in ["", "1e", "e-1", "e 1", "a_name_much_too_long"] {
        let e = bad.parse::<EnvId>().expect_err(bad);
        assert!(matches!(e, SpecError::InvalidValue { .. }), "{bad}: {e:?}");
    }
    let e = spec_error(&ur3_spec_with("[\"e-3\"]\nmax_episode_steps = 50\n"));
    assert!(
        matches!(&e, SpecError::InvalidValue { field, .. } if field.contains("e-3")),
        "{e:?}"
    );
    // A misspelt table is an environment with missing fields, named in the message.
    let e = spec_error(&ur3_spec_with("[colision]\nself_pairs = []\n"));
    assert!(
        matches!(&e, SpecError::Toml { message } if message.contains("[colision]")),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_bad_fixed_axis() {
    let e = spec_error(corpus!("spec_bad_fixed_axis.toml"));
    assert!(
        matches!(&e, SpecError::InvalidValue { field, .. } if field == "e1.fixed_axes"),
        "{e:?}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn spec_negative_penalty() {
    let e = spec_error(corpus!("spec_negative_penalty.toml"));
    assert!(
        matches!(&e, SpecError::InvalidValue { field, .. } if field == "e1.failure_penalty"),
        "{e:?}"
    );
}
