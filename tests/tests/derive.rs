//! Issue 13: a reach spec derived from a URDF alone. For the paper's six robots the derived spec
//! is sane beside the hand-written one; our own test robots (`tests/robots/`: a Franka Panda with
//! its hand, a mesh-only UR5e-like arm, a planar 3-dof arm) derive and pass the same checks; the
//! bad files of `tests/bad_robots/` are refused with errors that name their problem, quickly.
//!
//! `cargo test -p reachlab-tests --test derive -- --nocapture` prints each robot's derivation
//! time, pairs kept and dropped and IK reachability (figures for docs/benchmarks.md).

// Test helpers outside `#[test]` functions may fail loudly too.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use collision::{CollisionModel, Placement};
use kinematics::glam::{DAffine3, DVec3};
use kinematics::{IkConfig, RobotError, ik};
use robots::RobotPackage;
use robots::derive::{DeriveError, DeriveOptions, Derived, MeshError, derive};
use wasm_bindgen_test::wasm_bindgen_test;

/// The test robots' files, embedded so that the tests run in wasm too.
const PANDA: &str = include_str!("../robots/panda/panda.urdf");
const MESH_ARM: &str = include_str!("../robots/mesh_arm/mesh_arm.urdf");
const PLANAR: &str = include_str!("../robots/planar3/planar3.urdf");
/// The mesh arm's meshes (binary and ASCII STL, OBJ), shared with the fuzzer.
const MESHES: &[(&str, &[u8])] = reachlab_tests::MESH_ARM_MESHES;

/// A mesh lookup by file name (what a folder or a drop gives).
fn meshes(files: &'static [(&'static str, &'static [u8])]) -> impl FnMut(&str) -> Option<Vec<u8>> {
    move |name: &str| {
        let base = name.rsplit('/').next().unwrap_or(name);
        files
            .iter()
            .find(|(f, _)| *f == base)
            .map(|(_, b)| b.to_vec())
    }
}

fn no_meshes(_: &str) -> Option<Vec<u8>> {
    None
}

fn timed_derive(
    label: &str,
    urdf: &str,
    mesh: &mut dyn FnMut(&str) -> Option<Vec<u8>>,
    options: &DeriveOptions,
) -> Derived {
    let start = web_time_now();
    let d = derive(urdf, mesh, options).unwrap_or_else(|e| panic!("{label}: {e}"));
    let ms = web_time_now() - start;
    let r = &d.report;
    println!(
        "{label}: derived in {ms:.0} ms; pairs kept {}, dropped {} (adjacent {}, always {}, never {}); target box {:.1} % reachable",
        r.pairs_kept.len(),
        r.dropped_adjacent.len() + r.dropped_always.len() + r.dropped_never.len(),
        r.dropped_adjacent.len(),
        r.dropped_always.len(),
        r.dropped_never.len(),
        100.0 * r.reachable
    );
    d
}

/// Milliseconds on a clock (none in wasm: timings are native figures).
fn web_time_now() -> f64 {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::OnceLock;
        static START: OnceLock<std::time::Instant> = OnceLock::new();
        START
            .get_or_init(std::time::Instant::now)
            .elapsed()
            .as_secs_f64()
            * 1e3
    }
    #[cfg(target_arch = "wasm32")]
    {
        0.0
    }
}

/// SplitMix64, for the checks' own samples (not the derivation's).
struct Rng(u64);
impl Rng {
    fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The sanity checks of a derived spec: the home is within limits and collision-free, an E2
/// obstacle is derived clear of the robot at home and of the targets, and IK from home (holding
/// the home orientation, as the env commands it) reaches ≥ 95 % of random targets in the target
/// box. Returns the reachable fraction.
fn check_sane(label: &str, d: &Derived) -> f64 {
    let package = &d.package;
    let robot = &package.robot;
    let e1 = package.spec.env(robots::EnvId::E1).unwrap();
    assert!(robot.within_limits(&e1.home), "{label}: home out of limits");
    let model = CollisionModel::new(robot, &package.spec.self_pairs).unwrap();
    let mut placement = Placement::default();
    model.place(robot, &e1.home, &mut placement).unwrap();
    assert!(
        !model.self_collision(&placement).unwrap(),
        "{label}: home in self-collision"
    );
    {
        // Every robot here gets an E2 (an obstacle fits beside the line if not on it).
        let e2 = package
            .spec
            .env(robots::EnvId::E2)
            .unwrap_or_else(|e| panic!("{label}: no E2 derived ({e})"));
        let obstacle = e2.obstacle.expect("e2 has an obstacle").aabb();
        assert!(
            !model.obstacle_collision(&placement, &obstacle).unwrap(),
            "{label}: obstacle on the robot at home"
        );
        assert!(
            !obstacle.intersects(&e2.target_box),
            "{label}: obstacle on the targets"
        );
    }
    let home = robot.ee_pose(&e1.home).unwrap();
    let planar = d.report.planar_axis;
    let mut rng = Rng(0xC0FFEE);
    let n = 200;
    let mut hits = 0;
    for _ in 0..n {
        let b = &e1.target_box;
        let mut p = DVec3::new(
            b.min.x + (b.max.x - b.min.x) * rng.unit(),
            b.min.y + (b.max.y - b.min.y) * rng.unit(),
            b.min.z + (b.max.z - b.min.z) * rng.unit(),
        );
        if let Some(a) = planar {
            // A planar arm's targets are within the success threshold of its plane: IK is asked
            // for the point in the plane.
            p[a] = home.translation[a];
        }
        let target = DAffine3 {
            matrix3: home.matrix3,
            translation: p,
        };
        let s = ik::solve(robot, &target, &e1.home, &IkConfig::default()).unwrap();
        if s.converged && !s.near_singular {
            model.place(robot, &s.theta, &mut placement).unwrap();
            if !model.self_collision(&placement).unwrap() {
                hits += 1;
            }
        }
    }
    let fraction = f64::from(hits) / f64::from(n);
    assert!(
        fraction >= 0.95,
        "{label}: only {:.1} % of targets reachable",
        100.0 * fraction
    );
    fraction
}

#[wasm_bindgen_test(unsupported = test)]
fn the_six_robots_derive_specs_as_sane_as_their_own() {
    for id in robots::BUILTIN {
        let (urdf, _) = robots::builtin_files(id).unwrap();
        let d = timed_derive(id, urdf, &mut no_meshes, &DeriveOptions::default());
        let fraction = check_sane(id, &d);
        println!(
            "  {id}: {:.1} % of 200 fresh targets reachable by IK",
            100.0 * fraction
        );
        // Every hand-written pair that ever collides in sampling is among the derived pairs
        // (by link: a derived box is named after its link).
        let own = robots::builtin(id).unwrap();
        let model = CollisionModel::new(&own.robot, &own.spec.self_pairs).unwrap();
        let mut placement = Placement::default();
        let mut rng = Rng(7);
        let mut ever = vec![false; own.spec.self_pairs.len()];
        for _ in 0..5000 {
            let q: Vec<f64> = own
                .robot
                .limits()
                .map(|l| l.lower + (l.upper - l.lower) * rng.unit())
                .collect();
            model.place(&own.robot, &q, &mut placement).unwrap();
            for pair in model.colliding_pairs(&placement).unwrap() {
                if let Some(k) = own.spec.self_pairs.iter().position(|&p| p == pair) {
                    ever[k] = true;
                }
            }
        }
        let colliders = own.robot.colliders();
        let derived: Vec<(String, String)> = d.report.pairs_kept.clone();
        for (k, &(i, j)) in own.spec.self_pairs.iter().enumerate() {
            let (a, b) = (&colliders[i].link, &colliders[j].link);
            if !ever[k] || a == b {
                continue;
            }
            let found = derived
                .iter()
                .any(|(x, y)| (x == a && y == b) || (x == b && y == a));
            assert!(
                found,
                "{id}: hand-written pair {a}–{b} collides in sampling but was not derived"
            );
        }
    }
}

#[wasm_bindgen_test(unsupported = test)]
fn the_test_robots_derive() {
    let panda = DeriveOptions {
        tip: Some("panda_hand_tcp".into()),
        ..DeriveOptions::default()
    };
    let d = timed_derive("panda", PANDA, &mut no_meshes, &panda);
    assert_eq!(d.package.robot.dof(), 7);
    assert_eq!(d.report.chain.tip, "panda_hand_tcp");
    assert!(
        d.report
            .chain
            .dropped_links
            .contains(&"panda_leftfinger".to_owned())
    );
    check_sane("panda", &d);
    println!("{}", d.report);

    let d = timed_derive(
        "mesh_arm",
        MESH_ARM,
        &mut meshes(MESHES),
        &DeriveOptions::default(),
    );
    assert_eq!(d.package.robot.dof(), 6);
    assert!(
        d.report
            .colliders
            .iter()
            .filter(|c| c.shapes.iter().any(|s| s.starts_with("mesh")))
            .count()
            == 7
    );
    check_sane("mesh_arm", &d);
    println!("{}", d.report);

    let d = timed_derive("planar3", PLANAR, &mut no_meshes, &DeriveOptions::default());
    assert_eq!(d.report.planar_axis, Some(2));
    // Its plane's normal is fixed in every environment: commands stay in the plane.
    for env in d.package.spec.envs() {
        assert_eq!(env.fixed_axes, [false, false, true], "{}", env.id);
    }
    assert!(
        d.report.joints.iter().any(|j| j.0 == "joint_3" && j.3),
        "the continuous joint is bounded"
    );
    check_sane("planar3", &d);
    println!("{}", d.report);
}

#[wasm_bindgen_test(unsupported = test)]
fn derivation_is_deterministic_and_its_file_loads() {
    let a = derive(MESH_ARM, &mut meshes(MESHES), &DeriveOptions::default()).unwrap();
    let b = derive(MESH_ARM, &mut meshes(MESHES), &DeriveOptions::default()).unwrap();
    assert_eq!(a.toml, b.toml);
    let again = RobotPackage::from_strs(MESH_ARM, &a.toml).unwrap();
    assert_eq!(again.spec, a.package.spec);
    let other = derive(
        MESH_ARM,
        &mut meshes(MESHES),
        &DeriveOptions {
            seed: 1,
            ..DeriveOptions::default()
        },
    )
    .unwrap();
    assert_ne!(a.toml, other.toml, "the seed is used");
}

macro_rules! corpus {
    ($name:literal) => {
        include_str!(concat!("../bad_robots/", $name))
    };
}

fn derive_error(urdf: &str, mesh: &mut dyn FnMut(&str) -> Option<Vec<u8>>) -> DeriveError {
    match derive(urdf, mesh, &DeriveOptions::default()) {
        Ok(_) => panic!("a bad robot derived"),
        Err(e) => e,
    }
}

const BAD_MESHES: [(&str, &[u8]); 2] = [
    (
        "truncated.stl",
        include_bytes!("../bad_robots/truncated.stl"),
    ),
    (
        "png_named.stl",
        include_bytes!("../bad_robots/png_named.stl"),
    ),
];

#[wasm_bindgen_test(unsupported = test)]
fn bad_robots_are_refused_with_errors_that_name_the_problem() {
    let e = derive_error(corpus!("tree_without_tip.urdf"), &mut no_meshes);
    assert!(
        matches!(&e, DeriveError::Robot(RobotError::AmbiguousTip { candidates }) if candidates.len() == 2),
        "{e}"
    );
    let e = derive_error(PANDA, &mut no_meshes);
    assert!(
        matches!(&e, DeriveError::Robot(RobotError::AmbiguousTip { .. })),
        "{e}"
    );

    let e = derive_error(corpus!("missing_mesh.urdf"), &mut meshes(&BAD_MESHES));
    assert!(matches!(&e, DeriveError::MissingMesh { .. }), "{e}");
    assert!(
        e.to_string()
            .contains("package://bad/meshes/ghost_link.stl"),
        "{e}"
    );

    let e = derive_error(corpus!("truncated_mesh.urdf"), &mut meshes(&BAD_MESHES));
    assert!(
        matches!(
            &e,
            DeriveError::Mesh {
                source: MeshError::Truncated { .. },
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("truncated.stl"), "{e}");
    let e = derive_error(corpus!("not_stl_bytes.urdf"), &mut meshes(&BAD_MESHES));
    assert!(matches!(&e, DeriveError::Mesh { .. }), "{e}");
    let e = derive_error(corpus!("not_a_mesh.urdf"), &mut |_| {
        Some(b"<COLLADA/>".to_vec())
    });
    assert!(
        matches!(
            &e,
            DeriveError::Mesh {
                source: MeshError::UnsupportedFormat { .. },
                ..
            }
        ),
        "{e}"
    );

    let e = derive_error(corpus!("no_movable_joint.urdf"), &mut no_meshes);
    assert!(
        matches!(&e, DeriveError::Robot(RobotError::NoMovableJoints)),
        "{e}"
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn hostile_documents_are_refused_before_parsing() {
    let start = web_time_now();
    let e = derive_error(corpus!("billion_laughs.urdf"), &mut no_meshes);
    assert!(
        matches!(&e, DeriveError::Robot(RobotError::Refused { .. })),
        "{e}"
    );

    // 10^5 links.
    let mut many = String::from("<robot name=\"many\">\n<link name=\"l0\"/>\n");
    for i in 1..100_000 {
        many.push_str(&format!(
            "<link name=\"l{i}\"/><joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{}\"/><child link=\"l{i}\"/><limit lower=\"-1\" upper=\"1\"/></joint>\n",
            i - 1
        ));
    }
    many.push_str("</robot>\n");
    let e = derive_error(&many, &mut no_meshes);
    assert!(
        matches!(&e, DeriveError::Robot(RobotError::TooLarge { .. })),
        "{e}"
    );
    let e = kinematics::Robot::from_urdf_str(&many).unwrap_err();
    assert!(matches!(e, RobotError::TooLarge { .. }), "{e}");

    // 10^5 nested elements.
    let deep = format!(
        "<robot name=\"deep\"><link name=\"a\">{}{}</link></robot>",
        "<visual>".repeat(100_000),
        "</visual>".repeat(100_000)
    );
    let e = derive_error(&deep, &mut no_meshes);
    assert!(
        matches!(
            &e,
            DeriveError::Robot(RobotError::TooLarge {
                what: "element nesting levels",
                ..
            })
        ),
        "{e}"
    );
    let ms = web_time_now() - start;
    assert!(ms < 2000.0, "refusing took {ms:.0} ms");
}

/// Success rate and mean final distance to the target of the trainer's current actor,
/// deterministic, over `episodes` seeded targets.
#[cfg(not(target_arch = "wasm32"))]
fn success_of(trainer: &rl::Trainer<env::ReachEnv>, episodes: u64) -> (f64, f64) {
    use gym::StepInfo as _;
    use rand::SeedableRng as _;
    let mut env = trainer.env().clone();
    let mut rng = rand::rngs::StdRng::seed_from_u64(0);
    let mut successes = 0;
    let mut distance = 0.0;
    for k in 0..episodes {
        let (mut obs, _) = env.reset(Some(50_000 + k)).unwrap();
        loop {
            let mut flat = Vec::new();
            trainer.layout().write(&obs, &mut flat);
            let action = trainer.agent().act(&flat, true, &mut rng).unwrap();
            let step = env.step(&action).unwrap();
            if step.done() {
                let gap: f32 = (0..3)
                    .map(|i| (step.obs.achieved_goal[i] - step.obs.desired_goal[i]).powi(2))
                    .sum();
                distance += f64::from(gap.sqrt());
                if step.info.is_success() {
                    successes += 1;
                }
                break;
            }
            obs = step.obs;
        }
    }
    (
        successes as f64 / episodes as f64,
        distance / episodes as f64,
    )
}

/// A short E1 run (30,000 steps of small networks, ≈ 25 s; 10,000 for the planar arm) on each
/// test robot reaches half its targets or more, from few or none untrained (native only). The planar arm trains because its derived
/// spec fixes the plane's normal (`fixed_axes`): the policy's 3-D moves are commanded in the
/// plane, where its tool can go while holding the home orientation.
#[cfg(not(target_arch = "wasm32"))]
#[test]
fn a_short_e1_run_improves_on_the_untrained_policy() {
    use toml::{Table, Value};
    let panda = DeriveOptions {
        tip: Some("panda_hand_tcp".into()),
        ..DeriveOptions::default()
    };
    let robots = [
        (
            "mesh_arm",
            30_000,
            derive(MESH_ARM, &mut meshes(MESHES), &DeriveOptions::default()).unwrap(),
        ),
        (
            "panda",
            30_000,
            derive(PANDA, &mut no_meshes, &panda).unwrap(),
        ),
        (
            "planar3",
            10_000,
            derive(PLANAR, &mut no_meshes, &DeriveOptions::default()).unwrap(),
        ),
    ];
    for (label, steps, d) in robots {
        let env =
            env::ReachEnv::new(d.package, env::ReachConfig::paper(robots::EnvId::E1)).unwrap();
        let mut o = Table::new();
        o.insert(
            "net_arch".into(),
            Value::Array(vec![Value::Integer(64), Value::Integer(64)]),
        );
        o.insert("batch_size".into(), Value::Integer(64));
        o.insert("learning_starts".into(), Value::Integer(300));
        o.insert("total_timesteps".into(), Value::Integer(steps as i64));
        let config =
            rl::AlgoConfig::resolve(rl::config::PAPER_CODE, rl::Algo::Td3, true, &o).unwrap();
        let device = burn::tensor::Device::flex().autodiff();
        let mut trainer = rl::Trainer::new(env, config, 1, &device).unwrap();
        let before = success_of(&trainer, 40);
        let start = web_time_now();
        trainer.learn(steps, |_, _| true).unwrap();
        let after = success_of(&trainer, 40);
        println!(
            "{label}: E1 success {:.3} untrained -> {:.3}, final distance {:.3} -> {:.3} m after {steps} TD3+HER steps ({:.0} s)",
            before.0,
            after.0,
            before.1,
            after.1,
            (web_time_now() - start) / 1e3
        );
        // (3,000 steps moved 1 or 2 of 40 targets into reach, and which ones changed with the
        // float kernels burn was built with; at 30,000 the mesh arm reached 36 of 40, the Panda
        // 37 of 40; the planar arm 35 of 40 at 10,000, from 2 untrained.)
        assert!(
            after.0 > before.0 && after.0 >= 0.5,
            "{label}: success {before:?} -> {after:?}"
        );
        assert!(
            after.1 < before.1,
            "{label}: distance {before:?} -> {after:?}"
        );
    }
}
