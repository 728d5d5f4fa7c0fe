//! Success-rate curves as SVG, like the paper's Figures 6–7 (success rate over timesteps), with
//! the paper's own curve overlaid when it is available.

use std::fmt::Write as _;

use crate::metrics::LogRow;

/// One curve.
#[derive(Debug, Clone)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// Points.
    pub rows: Vec<LogRow>,
    /// Stroke colour (CSS).
    pub color: String,
    /// Dashed.
    pub dashed: bool,
}

/// An SVG plot of success rate against timesteps.
pub fn success_svg(title: &str, curves: &[Curve]) -> String {
    let (w, h) = (720.0, 420.0);
    let (left, right, top, bottom) = (70.0, 20.0, 40.0, 60.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let max_t = curves
        .iter()
        .flat_map(|c| c.rows.iter().map(|r| r.timesteps))
        .max()
        .unwrap_or(1)
        .max(1) as f64;
    let x = |t: f64| left + pw * t / max_t;
    let y = |s: f64| top + ph * (1.0 - s.clamp(0.0, 1.0));
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="15">{}</text>"#,
        w / 2.0,
        escape(title)
    );
    for i in 0..=5 {
        let s = i as f64 / 5.0;
        let _ = writeln!(
            svg,
            r##"<line x1="{left}" y1="{0}" x2="{1}" y2="{0}" stroke="#ddd"/><text x="{2}" y="{3}" text-anchor="end">{s:.1}</text>"##,
            y(s),
            left + pw,
            left - 6.0,
            y(s) + 4.0
        );
    }
    for i in 0..=5 {
        let t = max_t * i as f64 / 5.0;
        let _ = writeln!(
            svg,
            r##"<line x1="{0}" y1="{top}" x2="{0}" y2="{1}" stroke="#eee"/><text x="{0}" y="{2}" text-anchor="middle">{3}</text>"##,
            x(t),
            top + ph,
            top + ph + 18.0,
            format_steps(t)
        );
    }
    let _ = writeln!(
        svg,
        r##"<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="#444"/>"##
    );
    let _ = writeln!(
        svg,
        r#"<text x="{}" y="{}" text-anchor="middle">timesteps</text>"#,
        left + pw / 2.0,
        h - 18.0
    );
    let _ = writeln!(
        svg,
        r#"<text transform="translate(18 {}) rotate(-90)" text-anchor="middle">success rate (last 100 episodes)</text>"#,
        top + ph / 2.0
    );
    for (i, c) in curves.iter().enumerate() {
        let mut points = String::new();
        for r in &c.rows {
            let _ = write!(
                points,
                "{:.1},{:.1} ",
                x(r.timesteps as f64),
                y(r.success_rate)
            );
        }
        let dash = if c.dashed {
            r#" stroke-dasharray="6 4""#
        } else {
            ""
        };
        let _ = writeln!(
            svg,
            r#"<polyline fill="none" stroke="{}" stroke-width="1.6"{dash} points="{}"/>"#,
            c.color,
            points.trim_end()
        );
        let ly = top + 16.0 + 18.0 * i as f64;
        let _ = writeln!(
            svg,
            r#"<line x1="{0}" y1="{ly}" x2="{1}" y2="{ly}" stroke="{2}" stroke-width="2"{dash}/><text x="{3}" y="{4}">{5}</text>"#,
            left + pw - 210.0,
            left + pw - 180.0,
            c.color,
            left + pw - 174.0,
            ly + 4.0,
            escape(&c.label)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

fn format_steps(t: f64) -> String {
    if t >= 1000.0 {
        format!("{:.0}k", t / 1000.0)
    } else {
        format!("{t:.0}")
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
