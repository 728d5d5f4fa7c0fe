//! Readouts people look at: a small chart of the episode (distance to the target and reward per
//! step) as SVG markup, and the observation and action vectors of a step as text. Plain
//! strings, so the page only sets them into its elements.

use std::fmt::Write as _;

use crate::plan::Plan;

/// The chart's size in CSS pixels.
pub const CHART_SIZE: (f64, f64) = (280.0, 120.0);
/// Distance (left axis) colour.
const DISTANCE: &str = "#40e0ff";
/// Reward (right axis) colour.
const REWARD: &str = "#ffb347";
/// Margins: left, right, top, bottom.
const MARGIN: (f64, f64, f64, f64) = (34.0, 34.0, 8.0, 18.0);

/// An SVG chart of `plan`: distance to the target (mm, left axis) and reward per step (right
/// axis) against the step, with the playhead at `played` steps (fractional) as a line.
pub fn chart_svg(plan: &Plan, played: f64) -> String {
    let (w, h) = CHART_SIZE;
    let (left, right, top, bottom) = MARGIN;
    let (x0, x1, y0, y1) = (left, w - right, top, h - bottom);
    let distances: Vec<f64> = std::iter::once(plan_start_distance(plan))
        .chain(plan.distances().iter().map(|&d| 1000.0 * f64::from(d)))
        .collect();
    let rewards: Vec<f64> = plan.rewards().iter().map(|&r| f64::from(r)).collect();
    let steps = plan.len().max(1) as f64;
    let x = |k: f64| x0 + (x1 - x0) * k / steps;
    let d_max = distances.iter().copied().fold(1e-9, f64::max);
    let r_min = rewards.iter().copied().fold(-1e-9, f64::min);
    let dy = |d: f64| y1 - (y1 - y0) * d / d_max;
    // Rewards are negative: 0 at the top, the lowest at the bottom.
    let ry = |r: f64| y0 + (y1 - y0) * r / r_min;
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 {w} {h}\" width=\"{w}\" height=\"{h}\" \
         role=\"img\" aria-label=\"distance to target and reward per step\">"
    );
    write!(
        svg,
        "<rect x=\"{x0}\" y=\"{y0}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#454a53\"/>",
        x1 - x0,
        y1 - y0
    )
    .ok();
    let polyline = |points: Vec<(f64, f64)>, color: &str| {
        let mut out =
            format!("<polyline fill=\"none\" stroke=\"{color}\" stroke-width=\"1.5\" points=\"");
        for (px, py) in points {
            write!(out, "{px:.1},{py:.1} ").ok();
        }
        out.push_str("\"/>");
        out
    };
    svg.push_str(&polyline(
        distances
            .iter()
            .enumerate()
            .map(|(k, &d)| (x(k as f64), dy(d)))
            .collect(),
        DISTANCE,
    ));
    svg.push_str(&polyline(
        rewards
            .iter()
            .enumerate()
            .map(|(k, &r)| (x(k as f64 + 1.0), ry(r)))
            .collect(),
        REWARD,
    ));
    let px = x(played.clamp(0.0, steps));
    write!(
        svg,
        "<line class=\"playhead\" x1=\"{px:.1}\" y1=\"{y0}\" x2=\"{px:.1}\" y2=\"{y1}\" stroke=\"#e6e8eb\" stroke-dasharray=\"2 2\"/>"
    ).ok();
    let text = |x: f64, y: f64, anchor: &str, color: &str, s: &str| {
        format!(
            "<text x=\"{x:.1}\" y=\"{y:.1}\" text-anchor=\"{anchor}\" fill=\"{color}\" font-size=\"10\">{s}</text>"
        )
    };
    svg.push_str(&text(
        x0 - 3.0,
        y0 + 8.0,
        "end",
        DISTANCE,
        &format!("{d_max:.0}"),
    ));
    svg.push_str(&text(x0 - 3.0, y1, "end", DISTANCE, "0 mm"));
    svg.push_str(&text(x1 + 3.0, y0 + 8.0, "start", REWARD, "0"));
    svg.push_str(&text(x1 + 3.0, y1, "start", REWARD, &format!("{r_min:.2}")));
    svg.push_str(&text(
        0.5 * (x0 + x1),
        h - 4.0,
        "middle",
        "#9aa1ab",
        &format!("step (of {})", plan.len()),
    ));
    svg.push_str("</svg>");
    svg
}

/// The distance to the target at the plan's start (mm).
fn plan_start_distance(plan: &Plan) -> f64 {
    let d: f32 = plan
        .start
        .achieved
        .iter()
        .zip(&plan.target)
        .map(|(a, b)| (a - b) * (a - b))
        .sum::<f32>()
        .sqrt();
    1000.0 * f64::from(d)
}

fn vector(values: &[f32]) -> String {
    let parts: Vec<String> = values.iter().map(|v| format!("{v:+.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Step `step` (0-based) of `plan` for teaching labs: the network's input (achieved goal ‖
/// desired goal ‖ observation, as the policy sees it), the action, the command, the reward and
/// the verdict.
pub fn step_text(plan: &Plan, step: usize) -> String {
    let Some(s) = plan.rollout.steps.get(step) else {
        return String::new();
    };
    let o = &s.obs;
    let mut out = format!("step {} of {}\n", step + 1, plan.len());
    writeln!(out, "achieved_goal  {}", vector(&o.achieved_goal)).ok();
    writeln!(out, "desired_goal   {}", vector(&o.desired_goal)).ok();
    writeln!(
        out,
        "observation    {}  (tool position, velocity)",
        vector(&o.observation)
    )
    .ok();
    writeln!(
        out,
        "action         {}  (× 0.04 m per axis)",
        vector(&s.action)
    )
    .ok();
    if let Some(c) = s.info.command {
        writeln!(out, "command        {}", vector(&c)).ok();
    }
    writeln!(out, "reward         {:+.5}", s.reward).ok();
    write!(
        out,
        "distance       {:.2} mm{}",
        1000.0 * f64::from(s.info.position_error),
        match s.info.cause {
            Some(cause) if !s.info.is_success => format!(" · ended: {cause}"),
            _ if s.info.is_success => " · reached".to_owned(),
            _ => String::new(),
        }
    )
    .ok();
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::StartState;
    use crate::plan::tests::ur3_e1;

    #[test]
    fn the_chart_draws_both_series_and_the_playhead() {
        let planner = ur3_e1();
        let env = planner.env();
        let start = StartState::at_rest(env.robot(), &env.spec().home).unwrap();
        let plan = planner
            .plan(&start, env.spec().target_box.max, None)
            .unwrap();
        let svg = chart_svg(&plan, 1.5);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("class=\"playhead\""));
        assert!(svg.contains(&format!("step (of {})", plan.len())));
        // One point per step for the reward, one more (the start) for the distance.
        let points = |color: &str| {
            let at = svg.find(&format!("stroke=\"{color}\"")).unwrap();
            let rest = &svg[at..];
            let list = &rest[rest.find("points=\"").unwrap() + 8..];
            list[..list.find('"').unwrap()].split_whitespace().count()
        };
        assert_eq!(points(DISTANCE), plan.len() + 1);
        assert_eq!(points(REWARD), plan.len());
        let text = step_text(&plan, 0);
        assert!(
            text.starts_with(&format!("step 1 of {}", plan.len())),
            "{text}"
        );
        for key in [
            "achieved_goal",
            "desired_goal",
            "observation",
            "action",
            "reward",
        ] {
            assert!(text.contains(key), "{text}");
        }
        assert!(step_text(&plan, plan.len() - 1).contains("reached"));
        assert_eq!(step_text(&plan, 999), "");
    }
}
