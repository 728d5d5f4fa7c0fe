//! A fixed workload for instruction counting (`valgrind --tool=callgrind`): 500 env-like IK
//! solves on the UR3. Wall time on a shared 2-core VM varies by ±25 %; instruction counts do not.
use kinematics::glam::{DAffine3, DVec3};
use kinematics::{IkConfig, ik};
use rand::{RngExt, SeedableRng};

fn main() -> anyhow::Result<()> {
    let package = robots::builtin("ur3")?;
    let env = package.spec.env(robots::EnvId::E1)?;
    let home = package.robot.ee_pose(&env.home)?;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
    let (mut q, mut p) = (env.home.clone(), home.translation);
    let mut sum = 0.0;
    for _ in 0..500 {
        let step = DVec3::new(
            rng.random_range(-0.04..0.04),
            rng.random_range(-0.04..0.04),
            rng.random_range(-0.04..0.04),
        );
        let t = env.search_box.clamp(p + step);
        let s = ik::solve(
            &package.robot,
            &DAffine3 {
                matrix3: home.matrix3,
                translation: t,
            },
            &q,
            &IkConfig::default(),
        )?;
        sum += s.theta[0];
        if s.converged {
            q = s.theta;
            p = t;
        }
    }
    println!("{sum}");
    Ok(())
}
