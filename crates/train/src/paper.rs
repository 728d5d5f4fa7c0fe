//! The paper's published figures: as printed in its Tables 1–6 ([`log_row`], [`eval_row`]; the
//! paper truncates, and its own logs in `shared/reference/seed_curves/` reproduce its printed
//! Tables 1–4 to within one unit of the last digit but for two misprints, [`MISPRINTS`], which
//! `train tables --check-paper-curves` verifies), and as recomputed from its shipped logs
//! (`shared/reference/seed-implementation.md` §6: [`tables_1_4`], [`tables_5_6`]).

/// Printed figures that the paper's own logs do not give, with what they give instead:
/// `(env__algo__robot, figure, why)`.
pub const MISPRINTS: &[(&str, &str, &str)] = &[
    (
        "e2__sac_her__ur3",
        "reward",
        "printed −0.713; its own log gives −0.7114",
    ),
    (
        "e2__ddpg__abb_irb_120_linear_axis",
        "max_success_rate",
        "printed 0.8–0.98; its own log reaches 1.0",
    ),
];

/// A printed figure: its value and how many decimals the paper gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Printed {
    /// The value as printed.
    pub value: f64,
    /// Decimals printed.
    pub decimals: u32,
}

impl Printed {
    fn parse(text: &str) -> Self {
        let decimals = text.split_once('.').map_or(0, |(_, d)| d.len() as u32);
        Self {
            value: text.parse().unwrap_or(f64::NAN),
            decimals,
        }
    }

    /// One unit of the last printed digit.
    pub fn unit(&self) -> f64 {
        10f64.powi(-(self.decimals as i32))
    }

    /// Whether `x` agrees with the printed figure to within one unit of its last digit (the
    /// paper truncates, and some of its last digits differ by one from its own logs).
    pub fn agrees(&self, x: f64) -> bool {
        (x - self.value).abs() <= self.unit() * (1.0 + 1e-9)
    }

    /// The figure as printed.
    pub fn text(&self) -> String {
        format!("{:.*}", self.decimals as usize, self.value)
    }
}

/// A row of Tables 1–4 as printed: highest success rate reached (the upper end of the "Success
/// Rate" column), percentage of successful targets, mean reward, mean episode length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogRowPrinted {
    /// Upper end of the success-rate range.
    pub max_success_rate: Printed,
    /// Percentage of successful targets.
    pub percentage: Printed,
    /// Mean reward per episode from the first row at the threshold on.
    pub reward: Printed,
    /// Mean episode length from the first row at the threshold on.
    pub length: Printed,
}

/// A row of Tables 5–6 as printed: success rate, mean reward, mean episode length, mean absolute
/// position error (m), over 100 random targets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalRowPrinted {
    /// Success rate.
    pub success_rate: Printed,
    /// Mean reward.
    pub reward: Printed,
    /// Mean episode length.
    pub length: Printed,
    /// Mean absolute position error (m).
    pub position_error: Printed,
}

/// Tables 1–4, keyed by (env, algo with `_her`, robot).
const LOG_ROWS: &[(&str, &str, &str, [&str; 4])] = &[
    // Table 1 (E1, UR3).
    ("e1", "ddpg", "ur3", ["1.0", "95.86", "-0.388", "5.299"]),
    ("e1", "ddpg_her", "ur3", ["1.0", "89.83", "-0.387", "5.431"]),
    ("e1", "sac", "ur3", ["1.0", "96.52", "-0.408", "5.682"]),
    ("e1", "sac_her", "ur3", ["1.0", "94.85", "-0.407", "5.701"]),
    ("e1", "td3", "ur3", ["1.0", "96.61", "-0.386", "5.298"]),
    ("e1", "td3_her", "ur3", ["1.0", "78.73", "-0.395", "5.720"]),
    // Table 2 (E2, UR3).
    ("e2", "ddpg", "ur3", ["0.97", "95.01", "-0.710", "5.866"]),
    (
        "e2",
        "ddpg_her",
        "ur3",
        ["0.96", "86.72", "-0.711", "5.944"],
    ),
    ("e2", "sac", "ur3", ["0.85", "5.048", "-0.709", "5.684"]),
    ("e2", "sac_her", "ur3", ["0.88", "19.07", "-0.713", "5.844"]),
    ("e2", "td3", "ur3", ["0.96", "89.59", "-0.711", "5.901"]),
    ("e2", "td3_her", "ur3", ["0.94", "81.99", "-0.718", "6.146"]),
    // Table 3 (E1, TD3; the UR3 row is Table 1's).
    (
        "e1",
        "td3",
        "abb_irb_120",
        ["1.0", "84.32", "-0.602", "6.073"],
    ),
    (
        "e1",
        "td3",
        "abb_irb_120_linear_axis",
        ["1.0", "87.65", "-0.637", "6.647"],
    ),
    (
        "e1",
        "td3",
        "abb_irb_14000_left",
        ["1.0", "94.51", "-0.256", "4.593"],
    ),
    (
        "e1",
        "td3",
        "abb_irb_14000_right",
        ["1.0", "91.69", "-0.256", "4.608"],
    ),
    (
        "e1",
        "td3",
        "epson_ls3_b401s",
        ["1.0", "94.39", "-0.064", "2.474"],
    ),
    // Table 4 (E2, DDPG; the UR3 row is Table 2's).
    (
        "e2",
        "ddpg",
        "abb_irb_120",
        ["0.98", "95.26", "-0.874", "6.609"],
    ),
    (
        "e2",
        "ddpg",
        "abb_irb_120_linear_axis",
        ["0.98", "96.83", "-1.031", "8.041"],
    ),
    (
        "e2",
        "ddpg",
        "abb_irb_14000_left",
        ["0.97", "94.85", "-0.503", "5.356"],
    ),
    (
        "e2",
        "ddpg",
        "abb_irb_14000_right",
        ["0.96", "92.14", "-0.499", "5.227"],
    ),
    (
        "e2",
        "ddpg",
        "epson_ls3_b401s",
        ["0.99", "98.19", "-0.396", "5.040"],
    ),
];

/// Tables 5–6, keyed by (env, algo, robot).
const EVAL_ROWS: &[(&str, &str, &str, [&str; 4])] = &[
    ("e1", "td3", "ur3", ["1.0", "-0.365", "4.94", "0.0024"]),
    (
        "e1",
        "td3",
        "abb_irb_120",
        ["1.0", "-0.501", "5.26", "0.0055"],
    ),
    (
        "e1",
        "td3",
        "abb_irb_120_linear_axis",
        ["1.0", "-0.502", "5.16", "0.0061"],
    ),
    (
        "e1",
        "td3",
        "abb_irb_14000_left",
        ["1.0", "-0.233", "4.21", "0.0024"],
    ),
    (
        "e1",
        "td3",
        "abb_irb_14000_right",
        ["1.0", "-0.228", "4.13", "0.0028"],
    ),
    (
        "e1",
        "td3",
        "epson_ls3_b401s",
        ["1.0", "-0.059", "2.32", "0.0030"],
    ),
    ("e2", "ddpg", "ur3", ["1.0", "-0.711", "6.04", "0.0058"]),
    (
        "e2",
        "ddpg",
        "abb_irb_120",
        ["1.0", "-0.859", "6.45", "0.0023"],
    ),
    (
        "e2",
        "ddpg",
        "abb_irb_120_linear_axis",
        ["1.0", "-0.945", "6.98", "0.0065"],
    ),
    (
        "e2",
        "ddpg",
        "abb_irb_14000_left",
        ["1.0", "-0.471", "5.15", "0.0040"],
    ),
    (
        "e2",
        "ddpg",
        "abb_irb_14000_right",
        ["1.0", "-0.470", "5.12", "0.0032"],
    ),
    (
        "e2",
        "ddpg",
        "epson_ls3_b401s",
        ["1.0", "-0.374", "4.79", "0.0027"],
    ),
];

fn find(
    rows: &'static [(&str, &str, &str, [&str; 4])],
    env: &str,
    algo: &str,
    robot: &str,
) -> Option<[Printed; 4]> {
    rows.iter()
        .find(|(e, a, r, _)| *e == env && *a == algo && *r == robot)
        .map(|(_, _, _, v)| v.map(Printed::parse))
}

/// A row of Tables 1–4 as printed, for `(env, algo, robot)`.
pub fn log_row(env: &str, algo: &str, robot: &str) -> Option<LogRowPrinted> {
    find(LOG_ROWS, env, algo, robot).map(|[s, p, r, l]| LogRowPrinted {
        max_success_rate: s,
        percentage: p,
        reward: r,
        length: l,
    })
}

/// A row of Tables 5–6 as printed, for `(env, algo, robot)`.
pub fn eval_row(env: &str, algo: &str, robot: &str) -> Option<EvalRowPrinted> {
    find(EVAL_ROWS, env, algo, robot).map(|[s, r, l, e]| EvalRowPrinted {
        success_rate: s,
        reward: r,
        length: l,
        position_error: e,
    })
}

/// Tables 5–6 of the paper for `(env, algo, robot)`: success rate, mean reward, mean episode
/// length, mean absolute position error (m); 100 random targets.
pub fn tables_5_6(env: &str, algo: &str, robot: &str) -> Option<[f64; 4]> {
    Some(match (env, algo, robot) {
        ("e1", "td3", "ur3") => [1.0, -0.366, 4.94, 0.0024],
        ("e1", "td3", "abb_irb_120") => [1.0, -0.502, 5.26, 0.0056],
        ("e1", "td3", "abb_irb_120_linear_axis") => [1.0, -0.503, 5.16, 0.0062],
        ("e1", "td3", "abb_irb_14000_left") => [1.0, -0.234, 4.21, 0.0025],
        ("e1", "td3", "abb_irb_14000_right") => [1.0, -0.229, 4.13, 0.0028],
        ("e1", "td3", "epson_ls3_b401s") => [1.0, -0.060, 2.32, 0.0030],
        ("e2", "ddpg", "ur3") => [1.0, -0.712, 6.04, 0.0059],
        ("e2", "ddpg", "abb_irb_120") => [1.0, -0.859, 6.45, 0.0023],
        ("e2", "ddpg", "abb_irb_120_linear_axis") => [1.0, -0.945, 6.98, 0.0065],
        ("e2", "ddpg", "abb_irb_14000_left") => [1.0, -0.471, 5.15, 0.0041],
        ("e2", "ddpg", "abb_irb_14000_right") => [1.0, -0.471, 5.12, 0.0033],
        ("e2", "ddpg", "epson_ls3_b401s") => [1.0, -0.374, 4.79, 0.0028],
        _ => return None,
    })
}

/// Tables 1–4 of the paper for `(env, algo, robot)`: percentage of successful targets, mean
/// reward and mean episode length from the first row at the threshold on.
pub fn tables_1_4(env: &str, algo: &str, robot: &str) -> Option<[f64; 3]> {
    Some(match (env, algo, robot) {
        ("e1", "ddpg", "ur3") => [95.86, -0.387, 5.299],
        ("e1", "ddpg_her", "ur3") => [89.83, -0.386, 5.431],
        ("e1", "sac", "ur3") => [96.52, -0.409, 5.683],
        ("e1", "sac_her", "ur3") => [94.85, -0.407, 5.702],
        ("e1", "td3", "ur3") => [96.62, -0.387, 5.299],
        ("e1", "td3_her", "ur3") => [78.73, -0.396, 5.720],
        ("e2", "ddpg", "ur3") => [95.02, -0.711, 5.866],
        ("e2", "ddpg_her", "ur3") => [86.73, -0.711, 5.945],
        ("e2", "sac", "ur3") => [5.05, -0.709, 5.684],
        ("e2", "sac_her", "ur3") => [19.08, -0.711, 5.844],
        ("e2", "td3", "ur3") => [89.60, -0.712, 5.901],
        ("e2", "td3_her", "ur3") => [82.00, -0.719, 6.146],
        _ => return None,
    })
}

/// Every (env, algo, robot) of Tables 1–4.
pub fn log_keys() -> impl Iterator<Item = (&'static str, &'static str, &'static str)> {
    LOG_ROWS.iter().map(|(e, a, r, _)| (*e, *a, *r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_figures_keep_their_digits() {
        let r = log_row("e2", "sac", "ur3").unwrap();
        assert_eq!(r.percentage.decimals, 3);
        assert_eq!(r.percentage.text(), "5.048");
        assert!(r.percentage.agrees(5.04808) && !r.percentage.agrees(5.05));
        let e = eval_row("e1", "td3", "epson_ls3_b401s").unwrap();
        assert_eq!(e.position_error.text(), "0.0030");
        assert_eq!(tables_5_6("e2", "ddpg", "ur3").unwrap()[3], 0.0059);
        assert_eq!(log_keys().count(), 22);
        assert!(log_row("e1", "td3", "kuka").is_none());
    }
}
