//! E3 beside E2 and IK (issue 12's table): every robot's planners judged on the same seeded
//! (target, obstacle) pairs that E3 draws, all with swept collision checks — plain IK straight
//! to the target, the paper's E2 policy (blind to the obstacle) and every shipped E3 policy.
//! `train pairs` prints one robot's rows; `train obstacles` writes every robot's into
//! `docs/e3-evaluation.md`.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use eval::{PairMetrics, Planner, evaluate_pairs, judging_env};
use robots::EnvId;

/// The goal for an E3 policy on every robot (issue 12): success at least this.
pub const GOAL_SUCCESS: f64 = 0.98;
/// The goal for an E3 policy on every robot: obstacle collisions at most this share.
pub const GOAL_COLLISIONS: f64 = 0.01;

/// What planned a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlannerKind {
    /// Inverse kinematics straight to the target.
    StraightIk,
    /// A policy of the paper's E2 (it does not observe the obstacle).
    E2Policy,
    /// A policy of E3 (it observes the obstacle).
    E3Policy,
    /// A policy of another environment.
    Other,
}

/// One planner's figures on a robot's pairs.
#[derive(Debug, Clone)]
pub struct PairRow {
    /// For people: `straight-line IK`, `E3 TD3 (pretrained/ur3/e3/td3)`.
    pub label: String,
    /// What planned.
    pub kind: PlannerKind,
    /// The policy folder, relative to the repository when under it.
    pub dir: Option<String>,
    /// Shipped in `pretrained/` (else a run trained to be measured).
    pub shipped: bool,
    /// The figures.
    pub metrics: PairMetrics,
}

impl PairRow {
    /// Whether the row meets the E3 goal ([`GOAL_SUCCESS`], [`GOAL_COLLISIONS`]).
    pub fn meets_goal(&self) -> bool {
        self.metrics.success_rate >= GOAL_SUCCESS && self.metrics.collision_rate <= GOAL_COLLISIONS
    }
}

/// The policy folders to judge for `robot` by default: every `pretrained/<robot>/e2/*` and
/// `pretrained/<robot>/e3/*` holding a `policy.json`, E2 first, each sorted by name; then the
/// E3 runs of `runs` (`<robot>__e3__<folder>__<seed>/model/`) trained to be measured, whose
/// folder ships nothing (the zoo's `role = "measure"` entries).
pub fn default_dirs(pretrained: &Path, runs: &Path, robot: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let sorted_dirs = |dir: &Path| -> Vec<PathBuf> {
        let mut here: Vec<PathBuf> = std::fs::read_dir(dir)
            .map(|entries| entries.flatten().map(|d| d.path()).collect())
            .unwrap_or_default();
        here.sort();
        here
    };
    for env in ["e2", "e3"] {
        let here = sorted_dirs(&pretrained.join(robot).join(env));
        found.extend(here.into_iter().filter(|p| p.join("policy.json").is_file()));
    }
    let prefix = format!("{robot}__e3__");
    for run in sorted_dirs(runs) {
        let Some(name) = run.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            continue;
        };
        let Some(folder) = name
            .strip_prefix(&prefix)
            .and_then(|rest| rest.rsplit_once("__"))
            .map(|(folder, _seed)| folder.to_owned())
        else {
            continue;
        };
        let model = run.join("model");
        let shipped = pretrained.join(robot).join("e3").join(&folder);
        if model.join("policy.json").is_file() && !shipped.join("policy.json").is_file() {
            found.push(model);
        }
    }
    found
}

/// Straight-line IK and every policy of `dirs` on `episodes` E3 pairs of `robot` from seed
/// `seed`; `root` shortens the folders' names.
///
/// # Errors
/// A robot without E3, a policy that does not load or does not fit its environment.
pub fn judge(
    robot: &str,
    dirs: &[PathBuf],
    episodes: usize,
    seed: u64,
    root: &Path,
) -> Result<Vec<PairRow>> {
    let pairs_descriptor = env::EnvDescriptor::paper(robot, EnvId::E3);
    let mut pair_env = pairs_descriptor
        .build()
        .with_context(|| format!("{robot} has no E3"))?;
    let mut ik_env = judging_env(&pairs_descriptor)?;
    let (metrics, _) = evaluate_pairs(
        Planner::StraightIk,
        &mut ik_env,
        &mut pair_env,
        episodes,
        seed,
    )?;
    let mut rows = vec![PairRow {
        label: "straight-line IK".into(),
        kind: PlannerKind::StraightIk,
        dir: None,
        shipped: false,
        metrics,
    }];
    for dir in dirs {
        let (policy, _, _) = crate::evaluate::load(dir)?;
        let descriptor = eval::descriptor_of(&policy)?;
        let mut env = judging_env(&descriptor)?;
        let (metrics, _) = evaluate_pairs(
            Planner::Policy(&policy),
            &mut env,
            &mut pair_env,
            episodes,
            seed,
        )
        .with_context(|| format!("judging {}", dir.display()))?;
        let kind = if descriptor.env == EnvId::E2 {
            PlannerKind::E2Policy
        } else if descriptor.env == EnvId::E3 {
            PlannerKind::E3Policy
        } else {
            PlannerKind::Other
        };
        let shown = dir.strip_prefix(root).unwrap_or(dir).display().to_string();
        // Shipped: a policy folder of `pretrained/`; else a run (its directory or its model).
        let shipped = dir.join("policy.json").is_file()
            && dir.components().any(|c| c.as_os_str() == "pretrained");
        // A policy folder is named `<algo>[_her][-variant]`, a run by `<robot>__<env>__<folder>__<seed>`.
        let named = if dir.ends_with("model") {
            dir.parent()
        } else {
            Some(dir.as_path())
        };
        let folder = named
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned())
            .map(|n| match n.split("__").nth(2) {
                Some(folder) => folder.to_owned(),
                None => n,
            })
            .map_or_else(String::new, |n| n.to_uppercase());
        // `TD3_HER-200K` → `TD3 + HER (200k)`.
        let (base, variant) = folder
            .split_once('-')
            .map_or((folder.as_str(), None), |(b, v)| {
                (b, Some(v.to_lowercase()))
            });
        let mut name = base.replace("_HER", " + HER");
        if let Some(v) = variant {
            name.push_str(&format!(" ({v})"));
        }
        rows.push(PairRow {
            label: format!("{} {name}", descriptor.env.as_str().to_uppercase()),
            kind,
            dir: Some(shown),
            shipped,
            metrics,
        });
    }
    Ok(rows)
}

/// The shipped E3 policy of `rows` that measured best: the highest success, then the fewest
/// collisions, then the smallest position error.
pub fn best_e3(rows: &[PairRow]) -> Option<&PairRow> {
    rows.iter()
        .filter(|r| r.kind == PlannerKind::E3Policy && r.shipped)
        .min_by(|a, b| {
            let (a, b) = (&a.metrics, &b.metrics);
            b.success_rate
                .total_cmp(&a.success_rate)
                .then(a.collision_rate.total_cmp(&b.collision_rate))
                .then(
                    a.mean_abs_position_error
                        .total_cmp(&b.mean_abs_position_error),
                )
        })
}

/// The header and separator of a robot's table.
pub const TABLE_HEAD: &str = "| planner | success | obstacle collisions | self-collisions | mean length | mean abs. position error, mm | mean min clearance, mm | min clearance, mm |\n|---|---|---|---|---|---|---|---|\n";

/// One row of a robot's table; `mark` follows the label (`★` for the best E3 policy, `▼` for
/// an E3 policy short of the goal).
pub fn table_row(row: &PairRow, mark: &str) -> String {
    let m = &row.metrics;
    let label = match &row.dir {
        Some(dir) => format!("{}{mark} (`{dir}`)", row.label),
        None => format!("{}{mark}", row.label),
    };
    format!(
        "| {label} | {:.3} | {:.3} | {:.3} | {:.2} | {:.1} | {:.1} | {:.1} |\n",
        m.success_rate,
        m.collision_rate,
        m.self_collision_rate,
        m.mean_episode_length,
        1e3 * m.mean_abs_position_error,
        1e3 * m.mean_min_clearance,
        1e3 * m.min_clearance
    )
}

/// A robot's table: its rows, the best E3 policy starred, E3 policies short of the goal marked.
pub fn robot_table(rows: &[PairRow]) -> String {
    let best = best_e3(rows).map(|b| b.label.clone());
    let mut out = String::from(TABLE_HEAD);
    for row in rows {
        let mut mark = String::new();
        if best.as_deref() == Some(row.label.as_str()) && row.kind == PlannerKind::E3Policy {
            mark.push_str(" ★");
        }
        if row.kind == PlannerKind::E3Policy && !row.meets_goal() {
            mark.push_str(" ▼");
        }
        if !row.shipped && row.kind != PlannerKind::StraightIk {
            mark.push_str(" (measured, not shipped)");
        }
        out.push_str(&table_row(row, &mark));
    }
    out
}

/// `docs/e3-evaluation.md`: every robot's table and a summary line per robot.
pub fn document(tables: &[(String, String, Vec<PairRow>)], episodes: usize, seed: u64) -> String {
    let mut out = format!(
        "# E3 beside E2 and IK: planning around an obstacle the policy sees\n\n\
         Regenerated by `cargo run -p train --release -- obstacles` (`crates/train/src/obstacles.rs`).\n\
         For every robot, {episodes} seeded (target, obstacle) pairs (seeds {seed}–{}) drawn as E3 draws them: \
         the target in the target box, the obstacle's centre in E3's region (between the home tool \
         position and the target box) and its radius between E2's and twice E2's, never overlapping \
         the target or the robot at home. Every planner moves with **swept** collision checks (every \
         trajectory sample of every move): plain IK straight to the target (the largest step toward \
         it each time), the paper's E2 policy (it does not observe the obstacle: it was trained with \
         the obstacle in one place), and each shipped E3 policy (it observes the obstacle's centre and \
         radius). Success: the tool within the threshold with no collision. Clearance: the smallest \
         distance between the robot's colliders and the obstacle's test box over the episode's moves \
         (0 in a collision).\n\n\
         ★ marks the E3 policy the page offers first for the robot (the best shipped one, measured \
         here); *measured, not shipped* a run trained for the comparison (the zoo's \
         `role = \"measure\"`, from `runs/zoo/`); ▼ an E3 policy short of the goal (success ≥ {GOAL_SUCCESS}, obstacle collisions ≤ {GOAL_COLLISIONS}).\n\n",
        seed + episodes as u64 - 1
    );
    out.push_str("## Summary\n\n| robot | straight-line IK success | E2 policy success | best E3 policy | its success | its collisions | goal met |\n|---|---|---|---|---|---|---|\n");
    for (_, name, rows) in tables {
        let ik = rows.iter().find(|r| r.kind == PlannerKind::StraightIk);
        let e2 = rows.iter().find(|r| r.kind == PlannerKind::E2Policy);
        let best = best_e3(rows);
        let rate = |r: Option<&PairRow>| {
            r.map_or("–".into(), |r| format!("{:.3}", r.metrics.success_rate))
        };
        out.push_str(&format!(
            "| {name} | {} | {} | {} | {} | {} | {} |\n",
            rate(ik),
            rate(e2),
            best.map_or("none yet".into(), |b| b.label.clone()),
            rate(best),
            best.map_or("–".into(), |b| format!("{:.3}", b.metrics.collision_rate)),
            match best {
                Some(b) if b.meets_goal() => "yes",
                Some(_) => "no ▼",
                None => "–",
            }
        ));
    }
    for (id, name, rows) in tables {
        out.push_str(&format!("\n## {name} (`{id}`)\n\n"));
        out.push_str(&robot_table(rows));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(label: &str, kind: PlannerKind, success: f64, collisions: f64) -> PairRow {
        PairRow {
            label: label.into(),
            kind,
            dir: None,
            shipped: true,
            metrics: PairMetrics {
                episodes: 100,
                success_rate: success,
                collision_rate: collisions,
                self_collision_rate: 0.0,
                mean_episode_length: 6.0,
                mean_abs_position_error: 0.004,
                mean_min_clearance: 0.03,
                min_clearance: 0.0,
                mean_joint_path_length: 1.5,
                mean_tool_path_length: 0.3,
            },
        }
    }

    #[test]
    fn the_best_e3_policy_is_starred_and_a_short_one_marked() {
        let rows = vec![
            row("straight-line IK", PlannerKind::StraightIk, 0.99, 0.0),
            row("E2 DDPG", PlannerKind::E2Policy, 0.5, 0.5),
            row("E3 DDPG", PlannerKind::E3Policy, 0.95, 0.03),
            row("E3 TD3", PlannerKind::E3Policy, 0.99, 0.005),
        ];
        assert_eq!(best_e3(&rows).unwrap().label, "E3 TD3");
        let table = robot_table(&rows);
        assert!(table.contains("| E3 TD3 ★ |"), "{table}");
        assert!(table.contains("| E3 DDPG ▼ |"), "{table}");
        assert!(
            table.contains("| straight-line IK |"),
            "IK is not an E3 policy: {table}"
        );
        let doc = document(&[("ur3".into(), "UR3".into(), rows)], 100, 5);
        assert!(
            doc.contains("| UR3 | 0.990 | 0.500 | E3 TD3 | 0.990 | 0.005 | yes |"),
            "{doc}"
        );
        assert!(doc.contains("seeds 5–104"), "{doc}");
    }

    #[test]
    fn real_planners_are_judged_on_the_same_pairs() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let dirs = vec![root.join("pretrained/ur3/e2/ddpg")];
        let rows = judge("ur3", &dirs, 20, 200_000, &root).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[0].kind, PlannerKind::StraightIk);
        assert_eq!(rows[1].kind, PlannerKind::E2Policy);
        assert_eq!(rows[1].dir.as_deref(), Some("pretrained/ur3/e2/ddpg"));
        for r in &rows {
            assert_eq!(r.metrics.episodes, 20);
            let m = &r.metrics;
            assert!(m.success_rate + m.collision_rate <= 1.0 + 1e-12, "{r:?}");
        }
        assert!(best_e3(&rows).is_none());
    }
}
