//! Same inputs, same bits — natively and under wasm-bindgen-test. The golden fingerprints below
//! were computed natively; a wasm run must reproduce them exactly (reachlab uses the pure-Rust
//! libm for every transcendental function so that the targets agree). If a deliberate change
//! alters the numbers, update the constants from the failure message.

use kinematics::glam::{DAffine3, DVec3};
use kinematics::{IkConfig, ik};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use reachlab_tests::Fingerprint;
use robots::EnvId;
use wasm_bindgen_test::wasm_bindgen_test;

/// A seeded walk of env-like IK solves on every robot, fingerprinted.
fn ik_walk() -> u64 {
    let mut print = Fingerprint::default();
    let config = IkConfig::default();
    for id in robots::BUILTIN {
        let package = robots::builtin(id).expect("builtin");
        let env = package.spec.env(EnvId::E1).expect("e1");
        let home_pose = package.robot.ee_pose(&env.home).expect("fk");
        let mut rng = StdRng::seed_from_u64(99);
        let mut q = env.home.clone();
        let mut p = home_pose.translation;
        for _ in 0..200 {
            let step = DVec3::new(
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
            );
            let target_p = env.search_box.clamp(p + step);
            let target = DAffine3 {
                matrix3: home_pose.matrix3,
                translation: target_p,
            };
            let s = ik::solve(&package.robot, &target, &q, &config).expect("solve");
            print.extend(&s.theta);
            print.add(f64::from(s.iterations));
            if s.converged {
                q = s.theta;
                p = target_p;
            }
        }
    }
    print.0
}

const IK_WALK: u64 = 0x2c72_ed83_7726_6c85;

#[wasm_bindgen_test(unsupported = test)]
fn ik_walk_is_bit_identical_across_runs_and_targets() {
    let first = ik_walk();
    assert_eq!(first, ik_walk(), "two runs in one process differ");
    assert_eq!(first, IK_WALK, "IK walk fingerprint {first:#018x} differs from the golden value");
}
