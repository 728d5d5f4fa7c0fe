//! The paper's evaluation recipe (its `display_train_comparison.py` and
//! `display_prediction_results.py`, re-derived in `shared/reference/seed-implementation.md` §6).
//!
//! - From a training log (a row every 10 episodes, means over the last 100): with the threshold
//!   0.98 (E1) / 0.80 (E2), the *percentage of successful targets* is the share of rows whose
//!   success rate reaches it; mean reward and episode length are averaged from the first such row
//!   on (Tables 1–4).
//! - From N episodes with seeded random targets: success rate; reward, length and absolute
//!   position error are **summed over the successful episodes and divided by N** (Tables 5–6).

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// One row of a training log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRow {
    /// Environment steps so far.
    pub timesteps: u64,
    /// Success rate over the last 100 episodes.
    pub success_rate: f64,
    /// Mean return over the last 100 episodes.
    pub ep_rew_mean: f64,
    /// Mean length over the last 100 episodes.
    pub ep_len_mean: f64,
}

/// Why a training log could not be read.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum LogError {
    /// The log has no header line.
    #[error("the log is empty")]
    Empty,
    /// A column the recipe needs is missing.
    #[error("no column {wanted:?} in the header {header:?}")]
    MissingColumn {
        /// The names accepted for it.
        wanted: Vec<String>,
        /// The header found.
        header: Vec<String>,
    },
    /// A cell is missing or not a number.
    #[error("row {row}: {reason}")]
    BadRow {
        /// Data row index (0 = the first after the header).
        row: usize,
        /// What is wrong.
        reason: String,
    },
    /// The log has a header and no rows.
    #[error("the log has no rows")]
    NoRows,
}

/// Parses a training log: reachlab's `progress.csv` (SB3's column names) or the paper's converted
/// curves (`timesteps, success_rate, ep_rew_mean, ep_len_mean`).
///
/// # Errors
/// [`LogError`] naming the missing column or the bad row.
pub fn parse_log(text: &str) -> Result<Vec<LogRow>, LogError> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .ok_or(LogError::Empty)?
        .split(',')
        .map(str::trim)
        .collect();
    let column = |names: &[&str]| -> Result<usize, LogError> {
        header
            .iter()
            .position(|h| names.contains(h))
            .ok_or_else(|| LogError::MissingColumn {
                wanted: names.iter().map(|n| (*n).to_owned()).collect(),
                header: header.iter().map(|h| (*h).to_owned()).collect(),
            })
    };
    let t = column(&["timesteps", "time/total_timesteps"])?;
    let s = column(&["success_rate", "rollout/success_rate"])?;
    let r = column(&["ep_rew_mean", "rollout/ep_rew_mean"])?;
    let l = column(&["ep_len_mean", "rollout/ep_len_mean"])?;
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize| -> Result<f64, LogError> {
            let cell = cells.get(i).ok_or_else(|| LogError::BadRow {
                row: n,
                reason: "too few cells".into(),
            })?;
            cell.parse::<f64>().map_err(|_| LogError::BadRow {
                row: n,
                reason: format!("`{cell}` is not a number"),
            })
        };
        rows.push(LogRow {
            timesteps: get(t)? as u64,
            success_rate: get(s)?,
            ep_rew_mean: get(r)?,
            ep_len_mean: get(l)?,
        });
    }
    if rows.is_empty() {
        return Err(LogError::NoRows);
    }
    Ok(rows)
}

/// The paper's success threshold of a log: 0.98 in E1, 0.80 in an environment with an obstacle.
pub fn threshold(env: &str) -> f64 {
    if env.eq_ignore_ascii_case("e2") || env.eq_ignore_ascii_case("e3") {
        0.80
    } else {
        0.98
    }
}

/// Tables 1–4 metrics of a training log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogMetrics {
    /// Rows in the log.
    pub rows: usize,
    /// The threshold used.
    pub threshold: f64,
    /// Share of rows at or above the threshold, in percent.
    pub percentage_successful_targets: f64,
    /// Mean of `ep_rew_mean` from the first row at the threshold on.
    pub mean_reward: Option<f64>,
    /// Mean of `ep_len_mean` from the first row at the threshold on.
    pub mean_episode_length: Option<f64>,
    /// Timesteps of the first row at the threshold.
    pub first_timestep_at_threshold: Option<u64>,
    /// The highest success rate logged.
    pub max_success_rate: f64,
}

/// Computes Tables 1–4 metrics.
pub fn log_metrics(rows: &[LogRow], threshold: f64) -> LogMetrics {
    let first = rows.iter().position(|r| r.success_rate >= threshold);
    let hits = rows.iter().filter(|r| r.success_rate >= threshold).count();
    let mean = |f: fn(&LogRow) -> f64| -> Option<f64> {
        first.map(|i| {
            let tail = &rows[i..];
            tail.iter().map(f).sum::<f64>() / tail.len() as f64
        })
    };
    LogMetrics {
        rows: rows.len(),
        threshold,
        percentage_successful_targets: 100.0 * hits as f64 / rows.len().max(1) as f64,
        mean_reward: mean(|r| r.ep_rew_mean),
        mean_episode_length: mean(|r| r.ep_len_mean),
        first_timestep_at_threshold: first.map(|i| rows[i].timesteps),
        max_success_rate: rows.iter().map(|r| r.success_rate).fold(f64::NAN, f64::max),
    }
}

/// One evaluation episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvalEpisode {
    /// The episode's seed.
    pub seed: u64,
    /// It ended at the target.
    pub success: bool,
    /// Sum of rewards.
    pub reward: f64,
    /// Steps.
    pub length: u32,
    /// Final distance to the target (m).
    pub position_error: f64,
}

/// Tables 5–6 metrics over evaluation episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyMetrics {
    /// Episodes.
    pub episodes: usize,
    /// Share that succeeded.
    pub success_rate: f64,
    /// Σ reward over successful episodes / episodes.
    pub mean_reward: f64,
    /// Σ length over successful episodes / episodes.
    pub mean_episode_length: f64,
    /// Σ final distance over successful episodes / episodes (m).
    pub mean_abs_position_error: f64,
}

/// Computes Tables 5–6 metrics with the paper's denominators.
pub fn policy_metrics(episodes: &[EvalEpisode]) -> PolicyMetrics {
    let n = episodes.len().max(1) as f64;
    let ok = episodes.iter().filter(|e| e.success);
    // (Folded from +0.0: `Sum for f64` of nothing is −0.0.)
    let total = |f: &dyn Fn(&EvalEpisode) -> f64| ok.clone().fold(0.0, |acc, e| acc + f(e));
    PolicyMetrics {
        episodes: episodes.len(),
        success_rate: episodes.iter().filter(|e| e.success).count() as f64 / n,
        mean_reward: total(&|e| e.reward) / n,
        mean_episode_length: total(&|e| f64::from(e.length)) / n,
        mean_abs_position_error: total(&|e| e.position_error) / n,
    }
}

/// 95 % intervals of the Tables 5–6 metrics: Wilson's score interval for the success rate, and
/// `mean ± 1.96 s/√n` of the per-episode terms (reward, length and error counted only for
/// successful episodes, as the metrics count them) for the others.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intervals95 {
    /// Success rate.
    pub success_rate: [f64; 2],
    /// Mean reward.
    pub mean_reward: [f64; 2],
    /// Mean episode length.
    pub mean_episode_length: [f64; 2],
    /// Mean absolute position error (m).
    pub mean_abs_position_error: [f64; 2],
}

/// The 95 % intervals of [`policy_metrics`] over `episodes`.
pub fn intervals95(episodes: &[EvalEpisode]) -> Intervals95 {
    const Z: f64 = 1.959_963_984_540_054;
    let n = episodes.len().max(1) as f64;
    let k = episodes.iter().filter(|e| e.success).count() as f64;
    let p = k / n;
    let centre = (p + Z * Z / (2.0 * n)) / (1.0 + Z * Z / n);
    let half = Z / (1.0 + Z * Z / n) * (p * (1.0 - p) / n + Z * Z / (4.0 * n * n)).sqrt();
    let normal = |f: &dyn Fn(&EvalEpisode) -> f64| {
        let xs: Vec<f64> = episodes
            .iter()
            .map(|e| if e.success { f(e) } else { 0.0 })
            .collect();
        let mean = xs.iter().sum::<f64>() / n;
        let var = if xs.len() > 1 {
            xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (xs.len() - 1) as f64
        } else {
            0.0
        };
        let h = Z * (var / n).sqrt();
        [mean - h, mean + h]
    };
    Intervals95 {
        success_rate: [(centre - half).max(0.0), (centre + half).min(1.0)],
        mean_reward: normal(&|e| e.reward),
        mean_episode_length: normal(&|e| f64::from(e.length)),
        mean_abs_position_error: normal(&|e| e.position_error),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn log_metrics_follow_the_recipe() {
        let row = |t, s, r, l| LogRow {
            timesteps: t,
            success_rate: s,
            ep_rew_mean: r,
            ep_len_mean: l,
        };
        let rows = [
            row(10, 0.5, -2.0, 9.0),
            row(20, 0.99, -1.0, 6.0),
            row(30, 0.97, -0.5, 5.0),
            row(40, 1.0, -0.5, 4.0),
        ];
        let m = log_metrics(&rows, 0.98);
        assert_eq!(m.percentage_successful_targets, 50.0);
        assert_eq!(m.first_timestep_at_threshold, Some(20));
        assert!((m.mean_reward.unwrap() - (-2.0 / 3.0)).abs() < 1e-12);
        assert_eq!(m.mean_episode_length, Some(5.0));
        let none = log_metrics(&rows[..1], 0.98);
        assert_eq!(
            (none.mean_reward, none.percentage_successful_targets),
            (None, 0.0)
        );
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn policy_metrics_divide_successes_by_all_episodes() {
        let e = |success, reward, length, error| EvalEpisode {
            seed: 0,
            success,
            reward,
            length,
            position_error: error,
        };
        let m = policy_metrics(&[e(true, -1.0, 4, 0.004), e(false, -9.0, 100, 0.2)]);
        assert_eq!(
            (m.success_rate, m.mean_reward, m.mean_episode_length),
            (0.5, -0.5, 2.0)
        );
        assert!((m.mean_abs_position_error - 0.002).abs() < 1e-12);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn both_log_formats_parse() {
        let ours = "time/total_timesteps,time/episodes,rollout/success_rate,rollout/ep_rew_mean,rollout/ep_len_mean\n100,10,0.5,-1.0,7.0\n";
        let paper = "timesteps,success_rate,ep_rew_mean,ep_len_mean\n79,0.0,-1.6,7.9\n";
        assert_eq!(parse_log(ours).unwrap()[0].timesteps, 100);
        assert_eq!(parse_log(paper).unwrap()[0].ep_len_mean, 7.9);
        assert!(parse_log("a,b\n1,2\n").is_err());
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn intervals_hold_the_estimate() {
        let e = |success, error| EvalEpisode {
            seed: 0,
            success,
            reward: -1.0,
            length: 5,
            position_error: error,
        };
        let all: Vec<_> = (0..100).map(|i| e(i % 10 != 0, 0.003)).collect();
        let m = policy_metrics(&all);
        let ci = intervals95(&all);
        assert!(ci.success_rate[0] < m.success_rate && m.success_rate < ci.success_rate[1]);
        // Wilson's interval for 90/100: [0.826, 0.945].
        assert!((ci.success_rate[0] - 0.8256).abs() < 1e-3, "{ci:?}");
        assert!((ci.success_rate[1] - 0.9448).abs() < 1e-3, "{ci:?}");
        let perfect = intervals95(&vec![e(true, 0.002); 100]);
        assert!(perfect.success_rate[1] == 1.0 && perfect.success_rate[0] > 0.96);
        for v in perfect.mean_abs_position_error {
            assert!((v - 0.002).abs() < 1e-15, "{perfect:?}");
        }
    }
}
