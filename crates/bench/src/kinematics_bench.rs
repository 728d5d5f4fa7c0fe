//! Per robot: FK and Jacobian cost, the cost of an env-step-like IK solve (a random walk of
//! 0.04 m commands at the home orientation, as the reach environment issues them), and the IK
//! verdicts on the reference cases.

use std::hint::black_box;
use std::time::Instant;

use anyhow::{Context, Result};
use kinematics::glam::{DAffine3, DVec3};
use kinematics::{IkConfig, ik};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use robots::EnvId;

use crate::{median, reference_dir};

/// Times `f` in batches; returns the median µs per call.
fn per_call_us(mut f: impl FnMut(usize), batch: usize, batches: usize) -> f64 {
    let mut times = Vec::with_capacity(batches);
    let mut i = 0;
    for _ in 0..batches {
        let t = Instant::now();
        for _ in 0..batch {
            f(i);
            i += 1;
        }
        times.push(t.elapsed().as_secs_f64() * 1e6 / batch as f64);
    }
    median(&mut times)
}

pub fn run(args: &[String]) -> Result<()> {
    let reference = reference_dir(args).join("ik_cases.json");
    let cases: Option<serde_json::Value> = std::fs::read_to_string(&reference)
        .ok()
        .map(|t| serde_json::from_str(&t))
        .transpose()
        .context("parsing ik_cases.json")?;
    let config = IkConfig::default();

    println!(
        "| robot | dof | FK µs | Jacobian µs | IK µs/solve (median) | IK µs (p90) | LM updates/solve | evaluations/solve | env-like solves converged | ik_cases verdicts equal |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for id in robots::BUILTIN {
        let package = robots::builtin(id)?;
        let robot = &package.robot;
        let env = package.spec.env(EnvId::E1)?;
        let mut rng = StdRng::seed_from_u64(1);
        let qs: Vec<Vec<f64>> = (0..256)
            .map(|_| {
                robot
                    .joints()
                    .iter()
                    .map(|j| {
                        let l = j.limits();
                        rng.random_range(l.lower.max(-3.0)..=l.upper.min(3.0))
                    })
                    .collect()
            })
            .collect();
        let mut frames = vec![DAffine3::IDENTITY; robot.dof()];
        let fk_us = per_call_us(
            |i| {
                let ee = robot.frames_into(&qs[i % qs.len()], &mut frames);
                black_box(ee.ok());
            },
            10_000,
            21,
        );
        let jac_us = per_call_us(
            |i| drop(black_box(robot.jacobian(&qs[i % qs.len()]))),
            10_000,
            21,
        );

        // Env-step-like solves: from the home, command a point up to 0.04 m away per axis at the
        // home orientation; move there when the solve converges (as the env does).
        let home_pose = robot.ee_pose(&env.home)?;
        let mut q = env.home.clone();
        let mut p = home_pose.translation;
        let mut times = Vec::new();
        let (mut updates, mut evaluations, mut converged) = (0u64, 0u64, 0usize);
        let solves = 3000;
        for _ in 0..solves {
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
            let t = Instant::now();
            let solution = ik::solve(robot, &target, &q, &config)?;
            times.push(t.elapsed().as_secs_f64() * 1e6);
            updates += u64::from(solution.iterations);
            evaluations += u64::from(solution.evaluations);
            if solution.converged {
                converged += 1;
                q = solution.theta;
                p = target_p;
            } else {
                // Start again from the home, as a new episode would.
                q = env.home.clone();
                p = home_pose.translation;
            }
        }
        let ik_median = median(&mut times);
        let ik_p90 = times[times.len() * 9 / 10];

        let verdicts = match &cases {
            Some(doc) => {
                let list = doc["robots"][id]["cases"].as_array().context("cases")?;
                let mut equal = 0;
                for case in list {
                    let start: Vec<f64> = serde_json::from_value(case["theta_start"].clone())?;
                    let m: Vec<Vec<f64>> =
                        serde_json::from_value(case["target"]["T_as_passed"].clone())?;
                    let target = DAffine3 {
                        matrix3: kinematics::glam::DMat3::from_cols(
                            DVec3::new(m[0][0], m[1][0], m[2][0]),
                            DVec3::new(m[0][1], m[1][1], m[2][1]),
                            DVec3::new(m[0][2], m[1][2], m[2][2]),
                        ),
                        translation: DVec3::new(m[0][3], m[1][3], m[2][3]),
                    };
                    let solution = ik::solve(robot, &target, &start, &config)?;
                    if Some(solution.converged) == case["converged"].as_bool() {
                        equal += 1;
                    }
                }
                format!("{equal}/{}", list.len())
            }
            None => "(no reference)".into(),
        };
        println!(
            "| {id} | {} | {fk_us:.3} | {jac_us:.3} | {ik_median:.2} | {ik_p90:.2} | {:.1} | {:.1} | {converged}/{solves} | {verdicts} |",
            robot.dof(),
            updates as f64 / solves as f64,
            evaluations as f64 / solves as f64,
        );
    }
    Ok(())
}

/// Cost of the singular-value test alone (diagnostic).
pub fn svd_cost() -> Result<()> {
    let package = robots::builtin("ur3")?;
    let q = package.spec.env(EnvId::E1)?.home.clone();
    let jac = package.robot.jacobian(&q)?;
    let us = per_call_us(
        |_| {
            drop(black_box(kinematics::singular_values(
                black_box(jac.columns()),
                6,
            )))
        },
        10_000,
        21,
    );
    println!("singular values of the UR3 home Jacobian: {us:.3} µs");
    Ok(())
}
