//! The paper's published figures (its Tables 1–6, recomputed from its shipped logs in
//! `shared/reference/seed-implementation.md` §6), for comparison in reports.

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
