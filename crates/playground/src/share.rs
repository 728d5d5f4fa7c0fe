//! Shareable state: the page's URL parameters
//! `?robot=&env=&algo=&mode=&target=x,y,z&obstacle=x,y,z&seed=` read into a [`Scene`] (every
//! unknown or malformed value replaced by its default, with a message saying so) and written
//! back ([`Scene::query`]) for the "copy link" control. Parameters the page does not know, given
//! twice, or longer than [`MAX_PARAM_CHARS`] are ignored with a message too
//! ([`unknown_params`]).

use glam::DVec3;
use robots::EnvId;

use crate::Mode;
use crate::app::resolve_robot_id;

/// The URL parameters the page reads: the scene's, and `backend` (`webgl2` | `webgpu`).
pub const KNOWN_PARAMS: &[&str] = &[
    "robot", "env", "algo", "mode", "target", "obstacle", "seed", "backend",
];

/// The longest value a URL parameter may have (characters); a longer one is ignored with a
/// message (which quotes only its length), so a crafted link cannot flood the page's message
/// box.
pub const MAX_PARAM_CHARS: usize = 200;

/// The most messages about unknown or repeated parameter names ([`unknown_params`]); the
/// rest are counted in one more line.
pub const MAX_PARAM_NOTICES: usize = 5;

/// A scene as the URL describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Robot id (a built-in robot).
    pub robot: String,
    /// Environment.
    pub env: EnvId,
    /// The policy's algorithm folder (`td3`, `ddpg`, `td3_her`, …); `None`: the default for
    /// the robot and environment. Checked against the manifest by the page.
    pub algo: Option<String>,
    /// The mode asked for; `None`: Policy where a policy exists, else IK.
    pub mode: Option<Mode>,
    /// The target; `None`: the centre of the target box.
    pub target: Option<DVec3>,
    /// The obstacle centre (E2); `None`: where it was trained.
    pub obstacle: Option<DVec3>,
    /// The first seed of the demo loop and of random targets.
    pub seed: u64,
}

impl Default for Scene {
    fn default() -> Self {
        Self {
            robot: crate::DEFAULT_ROBOT.to_owned(),
            env: EnvId::E1,
            algo: None,
            mode: None,
            target: None,
            obstacle: None,
            seed: 0,
        }
    }
}

/// `"x,y,z"` → a point, `None` unless three finite numbers.
fn point(text: &str) -> Option<DVec3> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .ok()?;
    let [x, y, z] = values[..] else {
        return None;
    };
    let p = DVec3::new(x, y, z);
    p.is_finite().then_some(p)
}

/// A point as the URL writes it (millimetre precision and a little more).
fn format_point(p: DVec3) -> String {
    let f = |v: f64| {
        let s = format!("{v:.5}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" {
            "0".to_owned()
        } else {
            s.to_owned()
        }
    };
    format!("{},{},{}", f(p.x), f(p.y), f(p.z))
}

/// Parses an environment id (`e1`, `e2`, `e3`, case-insensitive).
pub fn parse_env(id: &str) -> Option<EnvId> {
    match id.to_ascii_lowercase().as_str() {
        "e1" => Some(EnvId::E1),
        "e2" => Some(EnvId::E2),
        "e3" => Some(EnvId::E3),
        _ => None,
    }
}

/// The messages about the URL's parameter names (`names`: every name in the query, in order,
/// repeats included): one per name the page does not read ([`KNOWN_PARAMS`]) and per known name
/// given more than once (the first value counts), at most [`MAX_PARAM_NOTICES`] and a count of
/// the rest. Names are quoted up to [`MAX_PARAM_CHARS`] characters.
pub fn unknown_params<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut seen: Vec<&str> = Vec::new();
    let mut notices: Vec<String> = Vec::new();
    let mut rest = 0usize;
    for name in names {
        let notice = if KNOWN_PARAMS.contains(&name) {
            if !seen.contains(&name) {
                seen.push(name);
                continue;
            }
            format!("`{name}` is given more than once; the first value counts")
        } else {
            let shown: String = name.chars().take(MAX_PARAM_CHARS).collect();
            let more = if shown.len() < name.len() { "…" } else { "" };
            format!(
                "unknown URL parameter `{shown}{more}` ignored (the page reads {})",
                KNOWN_PARAMS.join(", ")
            )
        };
        if notices.contains(&notice) {
            continue;
        }
        if notices.len() < MAX_PARAM_NOTICES {
            notices.push(notice);
        } else {
            rest += 1;
        }
    }
    if rest > 0 {
        notices.push(format!(
            "… and {rest} more unknown or repeated URL parameters"
        ));
    }
    notices
}

impl Scene {
    /// Reads a scene from URL parameters (`param(name)` gives a parameter's value). Returns the
    /// scene and one message per value that was unknown or malformed and replaced by its
    /// default.
    pub fn parse(param: impl Fn(&str) -> Option<String>) -> (Self, Vec<String>) {
        let mut scene = Self::default();
        let mut messages = Vec::new();
        let mut long = Vec::new();
        let mut get = |name: &str| {
            let value = param(name).filter(|v| !v.is_empty())?;
            let chars = value.chars().count();
            if chars > MAX_PARAM_CHARS {
                long.push(format!(
                    "`{name}=` is {chars} characters long (at most {MAX_PARAM_CHARS}); ignored"
                ));
                return None;
            }
            Some(value)
        };
        let (robot, unknown) = resolve_robot_id(get("robot").as_deref());
        scene.robot = robot.to_owned();
        if let Some(error) = unknown {
            let name = crate::robot_display_name(robot).unwrap_or_else(|| robot.to_owned());
            messages.push(format!("{error}. Showing the {name} instead."));
        }
        if let Some(env) = get("env") {
            match parse_env(&env) {
                Some(id) => scene.env = id,
                None => messages.push(format!(
                    "unknown environment `{env}` (use e1 or e2); showing e1"
                )),
            }
        }
        scene.algo = get("algo");
        if let Some(mode) = get("mode") {
            match Mode::parse(&mode) {
                Ok(m) => scene.mode = Some(m),
                Err(e) => messages.push(format!("{e}; using the default")),
            }
        }
        for (name, slot) in [
            ("target", &mut scene.target),
            ("obstacle", &mut scene.obstacle),
        ] {
            if let Some(text) = get(name) {
                match point(&text) {
                    Some(p) => *slot = Some(p),
                    None => messages.push(format!(
                        "`{name}={text}` is not three numbers x,y,z in metres; ignored"
                    )),
                }
            }
        }
        if let Some(seed) = get("seed") {
            match seed.parse::<u64>() {
                Ok(s) => scene.seed = s,
                Err(_) => messages.push(format!(
                    "`seed={seed}` is not a whole number from 0; using 0"
                )),
            }
        }
        messages.append(&mut long);
        (scene, messages)
    }

    /// The URL query that restores this scene (`?robot=…&env=…&…`); the obstacle only where
    /// given.
    pub fn query(&self) -> String {
        let mut parts = vec![
            format!("robot={}", self.robot),
            format!("env={}", self.env.as_str()),
        ];
        if let Some(algo) = &self.algo {
            parts.push(format!("algo={algo}"));
        }
        if let Some(mode) = self.mode {
            parts.push(format!("mode={}", mode.as_str()));
        }
        if let Some(target) = self.target {
            parts.push(format!("target={}", format_point(target)));
        }
        if let Some(obstacle) = self.obstacle {
            parts.push(format!("obstacle={}", format_point(obstacle)));
        }
        parts.push(format!("seed={}", self.seed));
        format!("?{}", parts.join("&"))
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    fn parse(query: &[(&str, &str)]) -> (Scene, Vec<String>) {
        let map: HashMap<String, String> = query
            .iter()
            .map(|(k, v)| ((*k).to_owned(), (*v).to_owned()))
            .collect();
        Scene::parse(|name| map.get(name).cloned())
    }

    #[test]
    fn a_full_query_round_trips() {
        let (scene, messages) = parse(&[
            ("robot", "abb_irb_120"),
            ("env", "e2"),
            ("algo", "ddpg"),
            ("mode", "policy"),
            ("target", "0.35,0.05,0.12"),
            ("obstacle", "0.3, -0.1, 0.2"),
            ("seed", "42"),
        ]);
        assert!(messages.is_empty(), "{messages:?}");
        assert_eq!(scene.robot, "abb_irb_120");
        assert_eq!(scene.env, EnvId::E2);
        assert_eq!(scene.algo.as_deref(), Some("ddpg"));
        assert_eq!(scene.mode, Some(Mode::Policy));
        assert_eq!(scene.target, Some(DVec3::new(0.35, 0.05, 0.12)));
        assert_eq!(scene.obstacle, Some(DVec3::new(0.3, -0.1, 0.2)));
        assert_eq!(scene.seed, 42);
        let query = scene.query();
        assert_eq!(
            query,
            "?robot=abb_irb_120&env=e2&algo=ddpg&mode=policy&target=0.35,0.05,0.12&obstacle=0.3,-0.1,0.2&seed=42"
        );
        let pairs: Vec<(&str, &str)> = query[1..]
            .split('&')
            .filter_map(|kv| kv.split_once('='))
            .collect();
        assert_eq!(parse(&pairs).0, scene);
    }

    #[test]
    fn unknown_values_fall_back_with_a_message_each() {
        let (scene, messages) = parse(&[
            ("robot", "r2d2"),
            ("env", "e9"),
            ("mode", "fly"),
            ("target", "1,2"),
            ("obstacle", "a,b,c"),
            ("seed", "-3"),
        ]);
        assert_eq!(scene, Scene::default());
        assert_eq!(messages.len(), 6, "{messages:?}");
        assert!(messages[0].contains("unknown robot `r2d2`"));
        assert!(messages[1].contains("unknown environment `e9`"));
        assert!(messages[2].contains("unknown mode `fly`"));
        assert!(messages[3].contains("target=1,2"));
        assert!(messages[4].contains("obstacle=a,b,c"));
        assert!(messages[5].contains("seed=-3"));
        assert_eq!(parse(&[("target", "nan,0,0")]).1.len(), 1);
        assert_eq!(parse(&[]).0.query(), "?robot=ur3&env=e1&seed=0");
        assert_eq!(format_point(DVec3::new(-0.0, 0.1, 1.0)), "0,0.1,1");
    }

    #[test]
    fn overlong_values_are_ignored_and_quoted_by_length_only() {
        let long = "1".repeat(MAX_PARAM_CHARS + 1);
        let (scene, messages) = parse(&[("seed", long.as_str()), ("env", "e2")]);
        assert_eq!(scene.seed, 0);
        assert_eq!(scene.env, EnvId::E2, "the other parameters still apply");
        assert_eq!(messages.len(), 1, "{messages:?}");
        assert!(messages[0].contains("`seed=` is 201 characters long"));
        assert!(messages[0].len() < 100, "the value is not echoed");
        let just = "7".repeat(MAX_PARAM_CHARS);
        assert!(parse(&[("algo", just.as_str())]).1.is_empty());
    }

    #[test]
    fn unknown_and_repeated_names_get_a_notice_each_up_to_the_cap() {
        assert!(unknown_params(["robot", "env", "backend", "seed"]).is_empty());
        let notices = unknown_params(["robot", "zoom", "robot", "<b>x</b>"]);
        assert_eq!(notices.len(), 3, "{notices:?}");
        assert!(notices[0].contains("unknown URL parameter `zoom` ignored"));
        assert!(notices[1].contains("`robot` is given more than once"));
        assert!(notices[2].contains("`<b>x</b>`"));
        let many: Vec<String> = (0..40).map(|i| format!("k{i}")).collect();
        let notices = unknown_params(many.iter().map(String::as_str));
        assert_eq!(notices.len(), MAX_PARAM_NOTICES + 1);
        assert!(
            notices[MAX_PARAM_NOTICES].contains("35 more"),
            "{notices:?}"
        );
        let long = "k".repeat(10_000);
        let notices = unknown_params([long.as_str()]);
        assert!(notices[0].len() < MAX_PARAM_CHARS + 200, "the name is cut");
        assert!(notices[0].contains('…'));
    }
}
