//! The project's robot files (`robots/<id>/`) against the numbers of the paper's robot model in
//! `robots.json`: limits, homes, boxes, obstacles, colliders, pair lists and base transforms.

use kinematics::FrameRef;
use kinematics::glam::DVec3;
use reachlab_tests::{affine, affine_diff, entries, f64s, note, reference};
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn robot_files_state_the_reference_numbers() {
    let Some(doc) = reference("robots.json") else {
        return;
    };
    for (id, r) in entries(&doc["robots"]) {
        let package = robots::builtin(id).unwrap_or_else(|e| panic!("{id}: {e}"));
        let robot = &package.robot;
        assert_eq!(robot.dof() as u64, r["dof"].as_u64().expect("dof"), "{id}");

        // RoLE's limits, exactly.
        for (k, (joint, limits)) in robot
            .joints()
            .iter()
            .zip(r["joint_limits"].as_array().expect("limits"))
            .enumerate()
        {
            let l = f64s(limits);
            assert_eq!(
                [joint.limits().lower, joint.limits().upper],
                [l[0], l[1]],
                "{id} joint {k}"
            );
        }

        // The base (verbatim where the paper's matrix is not orthonormal).
        let d = affine_diff(&robot.base(), &affine(&r["T_base"]));
        assert!(d <= 1e-15, "{id}: base differs by {d:e}");

        // Colliders by name: frame, centre and size.
        for c in r["colliders"].as_array().expect("colliders") {
            let name = c["name"].as_str().expect("name");
            let ours = &robot.colliders()[robot
                .collider_index(name)
                .unwrap_or_else(|| panic!("{id}: no collider {name}"))];
            let frame = match c["attached_to"].as_str().expect("attached_to") {
                "world" => FrameRef::World,
                "base" => FrameRef::Base,
                f => FrameRef::Joint(
                    f.trim_start_matches("frame_")
                        .parse::<usize>()
                        .expect("frame index")
                        - 1,
                ),
            };
            assert_eq!(ours.frame, frame, "{id} {name}: frame");
            assert_eq!(
                ours.offset.translation,
                DVec3::from_slice(&f64s(&c["centre"])),
                "{id} {name}"
            );
            assert_eq!(
                ours.offset.matrix3,
                kinematics::glam::DMat3::IDENTITY,
                "{id} {name}"
            );
            match &ours.geometry {
                kinematics::Geometry::Box { size } => {
                    assert_eq!(*size, DVec3::from_slice(&f64s(&c["size"])), "{id} {name}");
                }
                g => panic!("{id} {name}: collider is a {g:?}"),
            }
        }
        assert_eq!(
            robot.colliders().len(),
            r["colliders"].as_array().expect("colliders").len(),
            "{id}: collider count"
        );

        // The self-collision pair list, as names.
        let names: Vec<&str> = r["colliders"]
            .as_array()
            .expect("colliders")
            .iter()
            .map(|c| c["name"].as_str().expect("name"))
            .collect();
        let mut expected: Vec<(String, String)> = r["self_collision_pairs"]
            .as_array()
            .expect("pairs")
            .iter()
            .map(|p| {
                let i = p[0].as_u64().expect("i") as usize;
                let j = p[1].as_u64().expect("j") as usize;
                (names[i].to_owned(), names[j].to_owned())
            })
            .collect();
        let mut ours = package.spec.self_pair_names.clone();
        expected.sort();
        ours.sort();
        assert_eq!(ours, expected, "{id}: self-collision pairs");

        for env in [EnvId::E1, EnvId::E2] {
            let e = &r["env"][env.as_str()];
            let spec = package.spec.env(env).expect("env");
            assert_eq!(spec.home, f64s(&e["home"]), "{id} {env} home");
            for (ours, key) in [
                (&spec.search_box, "search_box"),
                (&spec.target_box, "target_box"),
            ] {
                assert_eq!(
                    ours.min,
                    DVec3::from_slice(&f64s(&e[key]["min"])),
                    "{id} {env} {key}"
                );
                assert_eq!(
                    ours.max,
                    DVec3::from_slice(&f64s(&e[key]["max"])),
                    "{id} {env} {key}"
                );
            }
            assert_eq!(
                spec.distance_threshold,
                e["distance_threshold"].as_f64().expect("threshold")
            );
            assert_eq!(
                u64::from(spec.max_episode_steps),
                e["max_episode_steps"].as_u64().expect("steps")
            );
            match (&spec.obstacle, e["obstacle"].is_null()) {
                (None, true) => {}
                (Some(o), false) => {
                    let ob = &e["obstacle"];
                    assert_eq!(o.centre, DVec3::from_slice(&f64s(&ob["centre"])));
                    assert_eq!(o.radius, ob["sphere_radius"].as_f64().expect("radius"));
                    assert_eq!(o.aabb_size, DVec3::from_slice(&f64s(&ob["aabb_size"])));
                }
                (ours, reference_null) => {
                    panic!("{id} {env}: obstacle {ours:?} vs reference null = {reference_null}")
                }
            }
            // FK of the home lands where the paper's env says.
            let p = robot.ee_pose(&spec.home).expect("fk").translation;
            let p_ref = DVec3::from_slice(&f64s(&e["fk_home"]["p"]));
            assert!(
                (p - p_ref).length() < 5e-8,
                "{id} {env}: FK(home) {p} vs {p_ref}"
            );
        }
        note(&format!("{id}: robot files agree with robots.json"));
    }
}
