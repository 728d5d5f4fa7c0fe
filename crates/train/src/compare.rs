//! Learned vs classical (issue 17): on the same seeded (start, target, obstacle) cases that E3
//! draws, every shipped E2 and E3 policy of a robot and RRT-Connect (`planner::ReachScene`, the
//! same collision model) are asked the same questions: success, path length in joint space and
//! of the tool, the smallest clearance to the obstacle, time per episode, and for the policies
//! their steps. `train compare` writes the tables into `docs/planner-comparison.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use eval::{Planner, evaluate_pairs, judging_env};
use planner::{PlanError, ReachScene, RrtConfig, SceneError};
use robots::EnvId;
use serde::Serialize;

/// The resolution (joint space) at which a planned path's tool length and clearance are measured.
const MEASURE_RESOLUTION: f64 = 0.01;

/// One row: a planner's figures on a robot's cases.
#[derive(Debug, Clone, Serialize)]
pub struct CompareRow {
    /// `RRT-Connect`, `E3 TD3 (pretrained/ur3/e3/td3)`.
    pub label: String,
    /// Cases.
    pub episodes: usize,
    /// Share reaching the target without a collision.
    pub success_rate: f64,
    /// Share ending on an obstacle collision (the planner never returns a colliding path: 0).
    pub collision_rate: f64,
    /// Mean joint-space path length of the successes.
    pub mean_joint_path: f64,
    /// Mean tool path length of the successes (m).
    pub mean_tool_path: f64,
    /// Mean over the successes of the smallest clearance (m).
    pub mean_min_clearance: f64,
    /// Wall time per case (ms): planning, or the whole rollout (inference and the env's steps).
    pub ms_per_episode: f64,
    /// Mean steps per case (policies).
    pub mean_steps: Option<f64>,
    /// Cases the planner gave up on (no path within its samples).
    pub no_path: usize,
    /// Cases whose target IK could not reach with the home orientation, or whose goal is
    /// invalid (in the obstacle, out of the search box).
    pub unreachable: usize,
}

/// RRT-Connect on `episodes` E3 cases of `robot` from `seed`, from the home configuration.
///
/// # Errors
/// A robot without E3 or E2 scene.
pub fn rrt_row(robot: &str, episodes: usize, seed: u64, config: &RrtConfig) -> Result<CompareRow> {
    let mut pairs = env::EnvDescriptor::paper(robot, EnvId::E3)
        .build()
        .with_context(|| format!("{robot} has no E3"))?;
    let package = robots::builtin(robot)?;
    let scene = ReachScene::new(&package, EnvId::E3)?;
    let home = pairs.spec().home.clone();
    let (mut ok, mut no_path, mut unreachable) = (0usize, 0usize, 0usize);
    let (mut joint, mut tool, mut clearance) = (0.0, 0.0, 0.0);
    let mut seconds = 0.0;
    for k in 0..episodes {
        let s = seed + k as u64;
        pairs.reset(Some(s))?;
        let target = pairs.desired().map(f64::from);
        let obstacle = *pairs.obstacle().context("E3 draws an obstacle")?;
        let mut scene = scene.clone().with_obstacle(Some(obstacle));
        let start = Instant::now();
        let plan = scene.plan(&home, glam_vec(target), config, s);
        seconds += start.elapsed().as_secs_f64();
        match plan {
            Ok(plan) => {
                ok += 1;
                joint += planner::path_length(&plan.path);
                let (t, c) = scene.measure(&plan.path, MEASURE_RESOLUTION)?;
                tool += t;
                clearance += c;
            }
            Err(SceneError::Plan(PlanError::NoPath { .. })) => no_path += 1,
            Err(
                SceneError::Unreachable { .. }
                | SceneError::Plan(PlanError::InvalidGoal | PlanError::InvalidStart),
            ) => unreachable += 1,
            Err(e) => return Err(e).with_context(|| format!("{robot} case {s}")),
        }
    }
    let per = |v: f64| if ok == 0 { 0.0 } else { v / ok as f64 };
    Ok(CompareRow {
        label: "RRT-Connect (planner crate)".into(),
        episodes,
        success_rate: ok as f64 / episodes.max(1) as f64,
        collision_rate: 0.0,
        mean_joint_path: per(joint),
        mean_tool_path: per(tool),
        mean_min_clearance: per(clearance),
        ms_per_episode: 1000.0 * seconds / episodes.max(1) as f64,
        mean_steps: None,
        no_path,
        unreachable,
    })
}

fn glam_vec(v: [f64; 3]) -> kinematics::glam::DVec3 {
    kinematics::glam::DVec3::from_array(v)
}

/// A policy on the same cases (E3 draws them; the policy moves in its own env with that target
/// and obstacle and swept checks, as `train pairs` judges it).
///
/// # Errors
/// A policy that does not load or does not fit.
pub fn policy_row(
    robot: &str,
    dir: &Path,
    episodes: usize,
    seed: u64,
    root: &Path,
) -> Result<CompareRow> {
    let mut pairs = env::EnvDescriptor::paper(robot, EnvId::E3).build()?;
    let (policy, _, _) = crate::evaluate::load(dir)?;
    let descriptor = eval::descriptor_of(&policy)?;
    let mut env = judging_env(&descriptor)?;
    let start = Instant::now();
    let (m, cases) = evaluate_pairs(
        Planner::Policy(&policy),
        &mut env,
        &mut pairs,
        episodes,
        seed,
    )
    .with_context(|| format!("judging {}", dir.display()))?;
    let seconds = start.elapsed().as_secs_f64();
    let shown = dir.strip_prefix(root).unwrap_or(dir).display();
    let algo = algo_label(
        &dir.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
    );
    Ok(CompareRow {
        label: format!(
            "{} {algo} policy (`{shown}`)",
            descriptor.env.as_str().to_uppercase()
        ),
        episodes,
        success_rate: m.success_rate,
        collision_rate: m.collision_rate,
        mean_joint_path: m.mean_joint_path_length,
        mean_tool_path: m.mean_tool_path_length,
        mean_min_clearance: {
            let ok: Vec<f64> = cases
                .iter()
                .filter(|c| c.success)
                .map(|c| c.min_clearance)
                .collect();
            if ok.is_empty() {
                0.0
            } else {
                ok.iter().sum::<f64>() / ok.len() as f64
            }
        },
        ms_per_episode: 1000.0 * seconds / episodes.max(1) as f64,
        mean_steps: Some(m.mean_episode_length),
        no_path: 0,
        unreachable: 0,
    })
}

/// A policy folder's name for people: `td3_her-200k` → `TD3 + HER (200k)`.
pub fn algo_label(folder: &str) -> String {
    let (base, variant) = folder
        .split_once('-')
        .map_or((folder, None), |(b, v)| (b, Some(v)));
    let mut label = base.to_uppercase().replace("_HER", " + HER");
    if let Some(v) = variant {
        label.push_str(&format!(" ({v})"));
    }
    label
}

/// The policy folders compared by default: `pretrained/<robot>/e2/*` and `…/e3/*`.
pub fn policy_dirs(pretrained: &Path, robot: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for env in ["e2", "e3"] {
        let mut here: Vec<PathBuf> = std::fs::read_dir(pretrained.join(robot).join(env))
            .map(|e| e.flatten().map(|d| d.path()).collect())
            .unwrap_or_default();
        here.sort();
        out.extend(here.into_iter().filter(|d| d.join("policy.json").is_file()));
    }
    out
}

/// One robot's table.
pub fn table(robot: &str, rows: &[CompareRow]) -> String {
    let mut s = format!(
        "### {robot}\n\n| planner | success | obstacle collisions | joint path (rad) | tool path (m) | min clearance (m) | ms / case | steps |\n|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let steps = r
            .mean_steps
            .map_or_else(|| "–".into(), |v| format!("{v:.1}"));
        let _ = writeln!(
            s,
            "| {} | {:.3} | {:.3} | {:.2} | {:.3} | {:.3} | {:.2} | {steps} |",
            r.label,
            r.success_rate,
            r.collision_rate,
            r.mean_joint_path,
            r.mean_tool_path,
            r.mean_min_clearance,
            r.ms_per_episode
        );
        if r.no_path + r.unreachable > 0 {
            let _ = writeln!(
                s,
                "| ↳ of its failures | no path within the samples: {} | unreachable or invalid goal: {} | | | | | |",
                r.no_path, r.unreachable
            );
        }
    }
    s
}

/// The document: every robot's table, with how it was made.
pub fn document(tables: &[String], episodes: usize, seed: u64, config: &RrtConfig) -> String {
    let last = seed + episodes.max(1) as u64 - 1;
    let (step, samples, shortcuts) = (config.step, config.max_samples, config.shortcut_attempts);
    let mut s = format!(
        "# Learned vs classical: the policies beside RRT-Connect\n\n\
         Generated by `cargo run -p train --release -- compare` (issue 17). For every robot, \
         the same {episodes} seeded cases (seeds {seed}…{last}): E3 draws a target and an \
         obstacle sphere for each seed; every planner starts at the home configuration.\n\n\
         - **Policies** (every shipped E2 and E3 policy) move in their own environment with \
         that target and obstacle and swept collision checks (as `train pairs` judges them): \
         success is reaching the target without a collision; an E2 policy does not see the \
         obstacle.\n\
         - **RRT-Connect** (`crates/planner`: joint space, step {step} rad, at most {samples} \
         samples, {shortcuts} shortcut attempts, seeded by the case) plans to the IK solution \
         at the target (home orientation) with the same collision model: the robot's \
         self-collision pairs, the obstacle's box, the search box as a constraint on the tool. \
         Its motions are certified collision-free by conservative advancement, so a path it \
         returns never collides; it fails when IK cannot reach the target or the goal is \
         invalid, or when the trees do not meet.\n\
         - Path lengths and clearance are means over the successful cases; the planner's are \
         measured along its path at 0.01 rad, a policy's over its steps (tool: the straight \
         segments between the steps' positions; clearance: every trajectory sample). Time per \
         case is wall time on this machine (2 cores, one robot per core, a niced training \
         sweep beside): planning alone, or a policy's whole rollout (inference and the \
         environment's IK, trajectory and collision checks).\n\n"
    );
    for t in tables {
        s.push_str(t);
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_document_says_how_it_was_made() {
        let doc = document(&["### ur3\n".into()], 1000, 200_000, &RrtConfig::default());
        assert!(doc.contains("seeds 200000…200999"), "{doc}");
        assert!(
            !doc.contains("\n "),
            "no indented continuation lines: {doc}"
        );
        assert!(doc.ends_with("### ur3\n\n"));
    }

    #[test]
    fn folders_read_as_algorithms() {
        assert_eq!(algo_label("td3"), "TD3");
        assert_eq!(algo_label("ddpg_her"), "DDPG + HER");
        assert_eq!(algo_label("td3_her-200k"), "TD3 + HER (200k)");
    }
}
