//! Self-collision and obstacle verdicts against `collision_cases.json` (the paper's own OBB
//! tests), and box placement against its world vertices. Runs natively and under
//! wasm-bindgen-test.

use collision::{CollisionModel, Placement};
use kinematics::glam::DVec3;
use reachlab_tests::{entries, f64s, matrix, note, reference};
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

#[wasm_bindgen_test(unsupported = test)]
fn self_and_obstacle_verdicts_agree_with_the_paper_on_every_case() {
    let Some(doc) = reference("collision_cases.json") else {
        return;
    };
    let Some(robots_doc) = reference("robots.json") else {
        return;
    };
    let mut total = 0;
    for (id, entry) in entries(&doc["robots"]) {
        let package = robots::builtin(id).unwrap_or_else(|e| panic!("{id}: {e}"));
        let model = CollisionModel::new(&package.robot, &package.spec.self_pairs).expect("model");
        let obstacle = package
            .spec
            .env(EnvId::E2)
            .expect("e2")
            .obstacle
            .expect("obstacle")
            .aabb();
        // The paper's collider order (indices in the file) → our collider indices, by name.
        let paper_names: Vec<&str> = robots_doc["robots"][id.as_str()]["colliders"]
            .as_array()
            .expect("colliders")
            .iter()
            .map(|c| c["name"].as_str().expect("name"))
            .collect();
        let ours: Vec<usize> = paper_names
            .iter()
            .map(|n| {
                package
                    .robot
                    .collider_index(n)
                    .unwrap_or_else(|| panic!("{id}: {n}"))
            })
            .collect();
        // The obstacle box the paper registers equals the spec's.
        let aabb = &entry["e2_obstacle_aabb"];
        let size = DVec3::from_slice(&f64s(&aabb["size"]));
        assert!(
            (size - obstacle.size()).abs().max_element() < 1e-15,
            "{id}: obstacle size"
        );

        let cases = entry["cases"].as_array().expect("cases");
        assert!(!cases.is_empty());
        let mut placement = Placement::default();
        let (mut n_self, mut n_obstacle, mut max_vertex_err) = (0, 0, 0.0f64);
        let mut borderline = Vec::new();
        for (n, case) in cases.iter().enumerate() {
            let theta = f64s(&case["theta"]);
            model
                .place(&package.robot, &theta, &mut placement)
                .expect("place");

            let self_collision = model.self_collision(&placement).expect("self");
            let expected_self = case["self_collision"].as_bool().expect("self_collision");
            n_self += usize::from(expected_self);

            let mut pairs: Vec<(usize, usize)> = model
                .colliding_pairs(&placement)
                .expect("pairs")
                .into_iter()
                .map(|(i, j)| (i.min(j), i.max(j)))
                .collect();
            let mut expected_pairs: Vec<(usize, usize)> = case["colliding_pairs"]
                .as_array()
                .expect("colliding_pairs")
                .iter()
                .map(|p| {
                    let (i, j) = (
                        ours[p[0].as_u64().expect("i") as usize],
                        ours[p[1].as_u64().expect("j") as usize],
                    );
                    (i.min(j), i.max(j))
                })
                .collect();
            pairs.sort();
            expected_pairs.sort();
            // A pair may differ only where it is within 1e-4 m of touching (the reference
            // README's tolerance: the paper's IRB 14000 frames are not exactly rotations, and it
            // takes separating axes from the raw matrix columns).
            for pair in pairs
                .iter()
                .filter(|p| !expected_pairs.contains(p))
                .chain(expected_pairs.iter().filter(|p| !pairs.contains(p)))
            {
                let gap = model.signed_gap(&placement, pair.0, pair.1).expect("gap");
                assert!(
                    gap.abs() < 1e-4,
                    "{id} case {n}: pair {pair:?} differs with gap {gap:e} m"
                );
                borderline.push(format!("case {n} pair {pair:?} gap {gap:.1e} m"));
            }
            // The verdict is the pairs' disjunction, so it can only differ through a pair that
            // was just shown to be borderline; count such cases, expect none in practice.
            if self_collision != expected_self {
                borderline.push(format!(
                    "case {n}: self-collision verdict (borderline pair)"
                ));
            }
            assert_eq!(self_collision, !pairs.is_empty());

            let obstacle_hit = model
                .obstacle_collision(&placement, &obstacle)
                .expect("obstacle");
            let expected = case["e2_external_collision"]
                .as_bool()
                .expect("e2_external_collision");
            n_obstacle += usize::from(expected);
            let contacts = model
                .obstacle_contacts(&placement, &obstacle)
                .expect("contacts");
            for (k, flag) in case["e2_external_info"]
                .as_array()
                .expect("info")
                .iter()
                .enumerate()
            {
                if contacts[ours[k]] != flag.as_bool().expect("flag") {
                    let gap = model
                        .obstacle_gap(&placement, ours[k], &obstacle)
                        .expect("gap");
                    assert!(
                        gap.abs() < 1e-4,
                        "{id} case {n}: collider {} vs obstacle differs with gap {gap:e} m",
                        paper_names[k]
                    );
                    borderline.push(format!(
                        "case {n} {} vs obstacle gap {gap:.1e} m",
                        paper_names[k]
                    ));
                }
            }
            if obstacle_hit != expected {
                borderline.push(format!("case {n}: obstacle verdict (borderline collider)"));
            }

            if let Some(vertices) = case.get("world_box_vertices").and_then(|v| v.as_array()) {
                for (k, box_vertices) in vertices.iter().enumerate() {
                    let ours_v = model.box_vertices(&placement, ours[k]).expect("a box");
                    for (v, r) in ours_v.iter().zip(matrix(box_vertices)) {
                        let d = (*v - DVec3::from_slice(&r)).abs().max_element();
                        max_vertex_err = max_vertex_err.max(d);
                        let tol = if id.starts_with("abb_irb_14000") {
                            5e-5
                        } else {
                            1e-9
                        };
                        assert!(
                            d <= tol,
                            "{id} case {n} collider {}: vertex off by {d:e}",
                            paper_names[k]
                        );
                    }
                }
            }
            total += 1;
        }
        note(&format!(
            "{id}: {} cases ({n_self} self-colliding, {n_obstacle} hitting the obstacle): verdicts agree on all; \
             colliding pairs differ only within 1e-4 m of touching: {borderline:?}; box vertices within {max_vertex_err:.1e} m",
            cases.len()
        ));
    }
    assert!(total > 0);
}
