//! `train tables`: the paper's Tables 1–6 regenerated from the policy folders of `pretrained/`,
//! ours beside the paper's, into `docs/paper-tables.md`; and the check that the same recipe
//! reproduces the paper's printed Tables 1–4 from the paper's own training logs.

use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use anyhow::Result;
use serde_json::Value;

use crate::metrics::{self, LogMetrics};
use crate::paper::{self, LogRowPrinted, Printed};

/// The robots in the paper's order, with their table names.
pub const ROBOTS: [(&str, &str); 6] = [
    ("ur3", "Universal Robots UR3"),
    ("abb_irb_120", "ABB IRB 120"),
    ("abb_irb_120_linear_axis", "ABB IRB 120 Ext."),
    ("abb_irb_14000_left", "ABB IRB 14000 (L)"),
    ("abb_irb_14000_right", "ABB IRB 14000 (R)"),
    ("epson_ls3_b401s", "Epson LS3-B401S"),
];

/// The algorithms of Tables 1–2, with their table names.
pub const ALGOS: [(&str, &str); 6] = [
    ("ddpg", "DDPG"),
    ("ddpg_her", "DDPG + HER"),
    ("sac", "SAC"),
    ("sac_her", "SAC + HER"),
    ("td3", "TD3"),
    ("td3_her", "TD3 + HER"),
];

/// One recomputed row of the paper's own logs against its printed figures.
#[derive(Debug, Clone)]
pub struct CurveCheck {
    /// `env__algo__robot`.
    pub key: String,
    /// The recipe on the paper's log.
    pub computed: LogMetrics,
    /// What the paper printed.
    pub printed: LogRowPrinted,
    /// Every figure agrees to within one unit of its last printed digit, known misprints
    /// ([`paper::MISPRINTS`]) aside.
    pub agrees: bool,
    /// Known misprints in this row.
    pub misprints: Vec<&'static str>,
    /// Every figure equals the printed one after truncation to its digits.
    pub exact: bool,
}

fn truncates_to(x: f64, p: &Printed) -> bool {
    let scale = 10f64.powi(p.decimals as i32);
    ((x * scale).trunc() / scale - p.value).abs() < 0.5 / scale
}

/// Runs the Tables 1–4 recipe on every curve of the paper's logs in `dir` that the paper prints
/// a row for.
///
/// # Errors
/// An unreadable curve.
pub fn check_paper_curves(dir: &Path) -> Result<Vec<CurveCheck>> {
    let mut out = Vec::new();
    for (env, algo, robot) in paper::log_keys() {
        let path = dir.join(format!("{env}__{algo}__{robot}.csv"));
        if !path.is_file() {
            continue;
        }
        let rows = metrics::read_log(&path)?;
        let m = metrics::log_metrics(&rows, metrics::threshold(env));
        let Some(p) = paper::log_row(env, algo, robot) else {
            continue;
        };
        let key = format!("{env}__{algo}__{robot}");
        let misprints: Vec<&str> = paper::MISPRINTS
            .iter()
            .filter(|(k, _, _)| *k == key)
            .map(|(_, f, _)| *f)
            .collect();
        let figures = [
            ("max_success_rate", m.max_success_rate, p.max_success_rate),
            ("percentage", m.percentage_successful_targets, p.percentage),
            ("reward", m.mean_reward.unwrap_or(f64::NAN), p.reward),
            (
                "length",
                m.mean_episode_length.unwrap_or(f64::NAN),
                p.length,
            ),
        ];
        out.push(CurveCheck {
            agrees: figures
                .iter()
                .all(|(name, x, p)| misprints.contains(name) || p.agrees(*x)),
            exact: figures.iter().all(|(_, x, p)| truncates_to(*x, p)),
            misprints,
            key,
            computed: m,
            printed: p,
        });
    }
    Ok(out)
}

/// The figures of one policy folder (and the other seeds beside it).
#[derive(Debug, Clone, Default)]
struct Ours {
    log: Option<Value>,
    eval100: Option<Value>,
    eval1000: Option<Value>,
    interval: Option<Value>,
    seeds: Vec<(u64, Value)>,
    /// A run that continued another (`200k`): the share of its log rows at the threshold over
    /// its first [`BASE_STEPS`], the part the faithful recipe trains.
    base_part: Option<f64>,
}

/// The faithful recipe's length: a continued run's log is also measured over its first this many
/// steps.
const BASE_STEPS: u64 = 100_000;

/// The Tables 1–4 share over the first [`BASE_STEPS`] of a continued run's log.
fn base_part(dir: &Path, meta: &Value) -> Option<f64> {
    meta["recipe"]["sweep"]["continues"].as_str()?;
    let env = meta["env"]["env"].as_str()?;
    let rows = metrics::read_log(&dir.join("progress.csv")).ok()?;
    let first: Vec<_> = rows
        .into_iter()
        .filter(|r| r.timesteps <= BASE_STEPS)
        .collect();
    Some(metrics::log_metrics(&first, metrics::threshold(env)).percentage_successful_targets)
}

fn read_ours(dir: &Path) -> Option<Ours> {
    let meta: Value =
        serde_json::from_str(&fs::read_to_string(dir.join("policy.json")).ok()?).ok()?;
    let ev = &meta["evaluation"];
    let mut seeds = Vec::new();
    if let Ok(entries) = fs::read_dir(dir.join("seeds")) {
        for e in entries.flatten() {
            if let Some(v) = fs::read_to_string(e.path())
                .ok()
                .and_then(|t| serde_json::from_str::<Value>(&t).ok())
                && let Some(s) = v["seed"].as_u64()
            {
                seeds.push((s, v));
            }
        }
    }
    seeds.sort_by_key(|(s, _)| *s);
    let some = |v: &Value| (!v.is_null()).then(|| v.clone());
    Some(Ours {
        log: some(&ev["training_log"]["metrics"]),
        eval100: some(&ev["random_targets"]["metrics"]),
        eval1000: some(&ev["random_targets_wide"]["metrics"]),
        interval: some(&ev["random_targets"]["interval95"]),
        seeds,
        base_part: base_part(dir, &meta),
    })
}

fn num(v: &Value, key: &str) -> Option<f64> {
    v.get(key)?.as_f64()
}

fn fmt(x: Option<f64>, d: usize) -> String {
    x.map_or_else(|| "–".into(), |v| format!("{v:.d$}"))
}

/// Our variants of a row: folders `<algo>-<variant>` beside the faithful one.
fn variants(pretrained: &Path, robot: &str, env: &str, algo: &str) -> Vec<(String, Ours)> {
    let mut out = Vec::new();
    let Ok(entries) = fs::read_dir(pretrained.join(robot).join(env)) else {
        return out;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if let Some(v) = name.strip_prefix(&format!("{algo}-"))
            && let Some(o) = read_ours(&e.path())
        {
            out.push((v.to_owned(), o));
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// The Tables 1–4 rows of a row's recipes of our own (`blank`: the empty cells between the
/// figures and the spread column); one that beats the paper closes the row in `sum`. A continued
/// run's spread cell gives its first [`BASE_STEPS`].
fn log_variant_rows(
    md: &mut String,
    sum: &mut Summary,
    variants: Vec<(String, Ours)>,
    printed: Option<LogRowPrinted>,
    row: &str,
    label: &str,
    blank: &str,
) -> std::fmt::Result {
    for (v, vo) in variants {
        let mut short = false;
        let cells = log_cells(&vo.log, printed, &mut short);
        if vo.log.is_some() && !short {
            sum.close(row, &v);
        }
        let base = vo.base_part.map_or(String::new(), |p| {
            format!("its first {}k steps: {p:.2}", BASE_STEPS / 1000)
        });
        writeln!(
            md,
            "| {label}, *beyond the paper: `{v}`* | {cells} |{blank} {base} |"
        )?;
    }
    Ok(())
}

/// Counts of the report.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    /// Rows with a shipped policy.
    pub rows_filled: usize,
    /// Rows in all.
    pub rows: usize,
    /// Rows where ours falls short of the paper, by table and label.
    pub short: Vec<String>,
    /// Of those, the rows a recipe of our own beats, with the first that does
    /// (`Table 2 DDPG (`200k`)`).
    pub closed: Vec<String>,
}

impl Summary {
    /// The short rows that no recipe of our own closes.
    pub fn still_short(&self) -> Vec<&String> {
        self.short
            .iter()
            .filter(|s| !self.closed.iter().any(|c| c.starts_with(&format!("{s} ("))))
            .collect()
    }

    fn close(&mut self, row: &str, variant: &str) {
        if self.short.iter().any(|s| s == row)
            && !self
                .closed
                .iter()
                .any(|c| c.starts_with(&format!("{row} (")))
        {
            self.closed.push(format!("{row} (`{variant}`)"));
        }
    }

    /// The report's summary paragraph.
    fn markdown(&self) -> String {
        let list = |v: &[&String]| {
            if v.is_empty() {
                "none".to_owned()
            } else {
                v.iter().map(|s| s.as_str()).collect::<Vec<_>>().join("; ")
            }
        };
        let closed: Vec<&String> = self.closed.iter().collect();
        format!(
            "**Summary.** {} of {} rows have a policy. With the paper's recipe {} rows fall short \
             of the paper; a recipe of our own beats the paper on {} of them: {}. Still short: {}.\n",
            self.rows_filled,
            self.rows,
            self.short.len(),
            closed.len(),
            list(&closed),
            list(&self.still_short()),
        )
    }
}

fn log_cells(o: &Option<Value>, p: Option<LogRowPrinted>, short: &mut bool) -> String {
    let (pct, rew, len) = match o {
        Some(m) => (
            num(m, "percentage_successful_targets"),
            num(m, "mean_reward"),
            num(m, "mean_episode_length"),
        ),
        None => (None, None, None),
    };
    let below = match (pct, p) {
        (Some(x), Some(p)) => x + 1e-9 < p.percentage.value,
        _ => false,
    };
    *short |= below;
    let mark = if below { " ▼" } else { "" };
    let pp = |f: fn(&LogRowPrinted) -> Printed| p.map_or("–".into(), |p| f(&p).text());
    format!(
        "{}{mark} | {} | {} | {} | {} | {}",
        fmt(pct, 2),
        pp(|p| p.percentage),
        fmt(rew, 3),
        pp(|p| p.reward),
        fmt(len, 3),
        pp(|p| p.length),
    )
}

fn spread_text(seeds: &[(u64, Value)], pick: &dyn Fn(&Value) -> Option<f64>, d: usize) -> String {
    let parts: Vec<String> = seeds
        .iter()
        .filter_map(|(s, v)| pick(v).map(|x| format!("seed {s}: {x:.d$}")))
        .collect();
    parts.join(", ")
}

/// Writes the six tables as Markdown.
///
/// # Errors
/// Only on formatting failures.
pub fn render(pretrained: &Path, reference: Option<&Path>) -> Result<(String, Summary)> {
    let mut md = String::new();
    let mut sum = Summary::default();
    writeln!(
        md,
        "# The paper's Tables 1–6, reachlab beside the paper\n\n\
         Regenerated by `cargo run -p train --release -- tables` from the policy folders of\n\
         `pretrained/` (trained by `train sweep pretrained/zoo.toml`: preset `paper-code`, seed 0,\n\
         100,000 steps each). The paper's figures are as printed (it truncates). Recipes as the\n\
         paper's: Tables 1–4 from the training log (a row every 10 episodes, means over the last\n\
         100; the share of rows at or above 0.98 in E1 / 0.80 in E2, and the means from the first\n\
         such row on); Tables 5–6 over 100 seeded random targets (seeds 1000–1099; reward, length\n\
         and error summed over successful episodes and divided by 100), and also over 1,000 other\n\
         targets (seeds 100000–100999), which have a tenth of the sampling noise.\n\n\
         ▼ marks a row where ours falls short of the paper (Tables 1–4: a lower percentage of\n\
         successful targets; Tables 5–6: a lower success rate or a larger position error on the\n\
         paper's 100 targets). Where a second seed was trained, its figure follows in the\n\
         spread column. Rows labelled *beyond the paper* are recipes of our own, shipped beside the\n\
         faithful policy in `pretrained/<robot>/<env>/<algo>-<variant>/` (the recipe in the\n\
         folder's README and in `pretrained/zoo.toml`). A longer run (`200k`) continues the\n\
         paper's recipe from its 100,000th step, and its row covers the whole log: the spread\n\
         column gives the share over its first 100,000 steps. That part is the faithful run's\n\
         own where its run directory was at hand, else a re-training with the same seed: on\n\
         another build (a later commit) or machine the same seed diverges from round-off within a few hundred\n\
         steps and lands like another seed, so that figure may differ from the faithful row's.\n"
    )?;
    // Tables 1–2.
    for (table, env) in [(1, "e1"), (2, "e2")] {
        writeln!(
            md,
            "## Table {table}: UR3, every algorithm, {}\n\n\
             | algorithm | % successful targets (ours) | (paper) | mean reward (ours) | (paper) | mean length (ours) | (paper) | first step at threshold | spread (% successful targets) |\n\
             |---|---|---|---|---|---|---|---|---|",
            env.to_uppercase()
        )?;
        for (algo, label) in ALGOS {
            sum.rows += 1;
            let o = read_ours(&pretrained.join("ur3").join(env).join(algo));
            let mut short = false;
            let cells = log_cells(
                &o.as_ref().and_then(|o| o.log.clone()),
                paper::log_row(env, algo, "ur3"),
                &mut short,
            );
            let first = o
                .as_ref()
                .and_then(|o| o.log.as_ref())
                .and_then(|m| m["first_timestep_at_threshold"].as_u64())
                .map_or("–".into(), |t| t.to_string());
            let spread = o.as_ref().map_or(String::new(), |o| {
                spread_text(
                    &o.seeds,
                    &|v| {
                        num(
                            &v["training_log"]["metrics"],
                            "percentage_successful_targets",
                        )
                    },
                    2,
                )
            });
            if o.is_some() {
                sum.rows_filled += 1;
            }
            if short {
                sum.short.push(format!("Table {table} {label}"));
            }
            let name = if o.is_some() {
                label.to_owned()
            } else {
                format!("{label} (not trained yet)")
            };
            writeln!(md, "| {name} | {cells} | {first} | {spread} |")?;
            log_variant_rows(
                &mut md,
                &mut sum,
                variants(pretrained, "ur3", env, algo),
                paper::log_row(env, algo, "ur3"),
                &format!("Table {table} {label}"),
                label,
                " |",
            )?;
        }
        writeln!(md)?;
    }
    // Tables 3–4.
    for (table, env, algo) in [(3, "e1", "td3"), (4, "e2", "ddpg")] {
        writeln!(
            md,
            "## Table {table}: {} in {}, every robot (training log)\n\n\
             | robot | % successful targets (ours) | (paper) | mean reward (ours) | (paper) | mean length (ours) | (paper) | spread (% successful targets) |\n\
             |---|---|---|---|---|---|---|---|",
            algo.to_uppercase(),
            env.to_uppercase()
        )?;
        for (robot, label) in ROBOTS {
            sum.rows += 1;
            let o = read_ours(&pretrained.join(robot).join(env).join(algo));
            let mut short = false;
            let cells = log_cells(
                &o.as_ref().and_then(|o| o.log.clone()),
                paper::log_row(env, algo, robot),
                &mut short,
            );
            let spread = o.as_ref().map_or(String::new(), |o| {
                spread_text(
                    &o.seeds,
                    &|v| {
                        num(
                            &v["training_log"]["metrics"],
                            "percentage_successful_targets",
                        )
                    },
                    2,
                )
            });
            if o.is_some() {
                sum.rows_filled += 1;
            }
            if short {
                sum.short.push(format!("Table {table} {label}"));
            }
            let name = if o.is_some() {
                label.to_owned()
            } else {
                format!("{label} (not trained yet)")
            };
            writeln!(md, "| {name} | {cells} | {spread} |")?;
            log_variant_rows(
                &mut md,
                &mut sum,
                variants(pretrained, robot, env, algo),
                paper::log_row(env, algo, robot),
                &format!("Table {table} {label}"),
                label,
                "",
            )?;
        }
        writeln!(md)?;
    }
    // Tables 5–6.
    for (table, env, algo) in [(5, "e1", "td3"), (6, "e2", "ddpg")] {
        writeln!(
            md,
            "## Table {table}: {} in {}, every robot, random targets\n\n\
             | robot | success (ours, 100) | (paper) | mean reward (ours) | (paper) | mean length (ours) | (paper) | mean abs. position error, mm (ours) | (paper) | 95 % interval of the error, mm | ours on 1,000 targets: success, error mm | spread (error mm, 100 targets) |\n\
             |---|---|---|---|---|---|---|---|---|---|---|---|",
            algo.to_uppercase(),
            env.to_uppercase()
        )?;
        for (robot, label) in ROBOTS {
            sum.rows += 1;
            let p = paper::eval_row(env, algo, robot);
            let mut rows = vec![(
                label.to_owned(),
                read_ours(&pretrained.join(robot).join(env).join(algo)),
                None,
            )];
            for (v, vo) in variants(pretrained, robot, env, algo) {
                rows.push((
                    format!("{label}, *beyond the paper: `{v}`*"),
                    Some(vo),
                    Some(v),
                ));
            }
            for (name, o, variant) in rows {
                let faithful = variant.is_none();
                let m = o.as_ref().and_then(|o| o.eval100.clone());
                let get = |k: &str| m.as_ref().and_then(|m| num(m, k));
                let (sr, rew, len, ape) = (
                    get("success_rate"),
                    get("mean_reward"),
                    get("mean_episode_length"),
                    get("mean_abs_position_error"),
                );
                let short = match (sr, ape, p) {
                    (Some(s), Some(e), Some(p)) => {
                        s + 1e-9 < p.success_rate.value
                            || e > p.position_error.value + p.position_error.unit() * 0.5
                    }
                    _ => false,
                };
                if faithful {
                    if o.is_some() {
                        sum.rows_filled += 1;
                    }
                    if short {
                        sum.short.push(format!("Table {table} {label}"));
                    }
                } else if let Some(v) = &variant
                    && m.is_some()
                    && !short
                {
                    sum.close(&format!("Table {table} {label}"), v);
                }
                let wide = o.as_ref().and_then(|o| o.eval1000.clone());
                let wide_text = wide.as_ref().map_or("–".into(), |w| {
                    format!(
                        "{}, {}",
                        fmt(num(w, "success_rate"), 3),
                        fmt(num(w, "mean_abs_position_error").map(|x| x * 1e3), 2)
                    )
                });
                let ci = o
                    .as_ref()
                    .and_then(|o| o.interval.clone())
                    .and_then(|i| {
                        let a = i["mean_abs_position_error"].as_array()?.clone();
                        Some(format!(
                            "{:.2}–{:.2}",
                            a.first()?.as_f64()? * 1e3,
                            a.get(1)?.as_f64()? * 1e3
                        ))
                    })
                    .unwrap_or_else(|| "–".into());
                let spread = o.as_ref().map_or(String::new(), |o| {
                    spread_text(
                        &o.seeds,
                        &|v| {
                            num(&v["random_targets"]["metrics"], "mean_abs_position_error")
                                .map(|x| x * 1e3)
                        },
                        2,
                    )
                });
                let pt = |f: fn(&paper::EvalRowPrinted) -> Printed| {
                    p.map_or("–".into(), |p| f(&p).text())
                };
                let name = if o.is_some() {
                    name
                } else {
                    format!("{name} (not trained yet)")
                };
                writeln!(
                    md,
                    "| {name} | {}{} | {} | {} | {} | {} | {} | {} | {} | {ci} | {wide_text} | {spread} |",
                    fmt(sr, 2),
                    if short { " ▼" } else { "" },
                    pt(|p| p.success_rate),
                    fmt(rew, 3),
                    pt(|p| p.reward),
                    fmt(len, 2),
                    pt(|p| p.length),
                    fmt(ape.map(|x| x * 1e3), 2),
                    p.map_or("–".into(), |p| format!(
                        "{:.1}",
                        p.position_error.value * 1e3
                    )),
                )?;
            }
        }
        writeln!(md)?;
    }
    // The recipe, checked on the paper's own logs.
    if let Some(dir) = reference {
        let checks = check_paper_curves(dir)?;
        if !checks.is_empty() {
            let agree = checks.iter().filter(|c| c.agrees).count();
            let exact = checks.iter().filter(|c| c.exact).count();
            writeln!(
                md,
                "## The recipe on the paper's own logs\n\n\
                 The same code on the paper's 22 training curves (`shared/reference/seed_curves/`)\n\
                 gives its printed Tables 1–4: {agree} of {} rows agree with every printed figure to\n\
                 within one unit of the last digit, {exact} equal them after truncation to the printed\n\
                 digits (the paper truncates; a few of its last digits differ by one from its own\n\
                 logs). Known misprints: {misprints}.\n\n\
                 | curve | max success (computed / printed) | % successful targets | mean reward | mean length | agrees |\n\
                 |---|---|---|---|---|---|",
                checks.len(),
                misprints = paper::MISPRINTS
                    .iter()
                    .map(|(k, f, why)| format!("{k} {f} ({why})"))
                    .collect::<Vec<_>>()
                    .join("; ")
            )?;
            for c in &checks {
                writeln!(
                    md,
                    "| {} | {:.2} / {} | {:.3} / {} | {} / {} | {} / {} | {} |",
                    c.key,
                    c.computed.max_success_rate,
                    c.printed.max_success_rate.text(),
                    c.computed.percentage_successful_targets,
                    c.printed.percentage.text(),
                    fmt(c.computed.mean_reward, 4),
                    c.printed.reward.text(),
                    fmt(c.computed.mean_episode_length, 4),
                    c.printed.length.text(),
                    if c.exact {
                        "exact"
                    } else if c.agrees {
                        "±1 digit"
                    } else {
                        "NO"
                    }
                )?;
            }
            writeln!(md)?;
        }
    }
    // The summary goes after the introduction (its first paragraph break after the ▼ legend).
    let at = md.find("\n## Table 1").unwrap_or(md.len());
    md.insert_str(at, &format!("\n{}", sum.markdown()));
    Ok((md, sum))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_row_is_closed_only_by_a_variant_that_beats_the_paper() {
        let mut sum = Summary {
            short: vec!["Table 2 DDPG".into(), "Table 4 UR3".into()],
            ..Summary::default()
        };
        sum.close("Table 2 DDPG", "200k");
        sum.close("Table 2 DDPG", "lowent");
        // A row that was not short is not "closed".
        sum.close("Table 1 TD3", "200k");
        assert_eq!(sum.closed, ["Table 2 DDPG (`200k`)"]);
        assert_eq!(sum.still_short(), [&"Table 4 UR3".to_owned()]);
        let md = sum.markdown();
        assert!(md.contains("2 rows fall short"), "{md}");
        assert!(md.contains("on 1 of them: Table 2 DDPG (`200k`)"), "{md}");
        assert!(md.contains("Still short: Table 4 UR3."), "{md}");
    }

    #[test]
    fn the_recipe_reproduces_the_papers_printed_tables_from_its_own_logs() {
        let Some(reference) = crate::reference_dir() else {
            assert!(
                std::env::var("REACHLAB_REQUIRE_REFERENCE").as_deref() != Ok("1"),
                "REACHLAB_REQUIRE_REFERENCE=1 but the reference folder is missing"
            );
            println!("SKIPPED: no reference folder");
            return;
        };
        let checks = check_paper_curves(&reference.join("seed_curves")).unwrap();
        assert!(!checks.is_empty(), "no curve matched a printed row");
        for c in &checks {
            assert!(c.agrees, "{}: {:?} vs {:?}", c.key, c.computed, c.printed);
        }
    }

    #[test]
    fn tables_render_from_policy_folders() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../pretrained");
        let (md, sum) = render(&root, None).unwrap();
        assert_eq!(sum.rows, 36);
        assert!(sum.rows_filled >= 2);
        for t in 1..=6 {
            assert!(md.contains(&format!("## Table {t}:")), "table {t}");
        }
        // The shipped UR3 E1 TD3 row carries its figures.
        assert!(md.contains("| TD3 | 96.78"), "{md}");
        assert!(truncates_to(
            96.61591,
            &Printed {
                value: 96.61,
                decimals: 2
            }
        ));
        assert!(!truncates_to(
            96.6201,
            &Printed {
                value: 96.61,
                decimals: 2
            }
        ));
    }
}
