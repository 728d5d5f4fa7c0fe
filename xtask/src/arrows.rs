//! `cargo xtask arrows`: the dependency arrows between our crates, checked against the
//! `arrows` block of ARCHITECTURE.md ("Allowed dependency arrows", which documents the syntax).
//!
//! The tree comes from `cargo metadata --format-version 1 --no-deps`: its packages are the
//! workspace's crates, and a dependency is one of ours when it is a path dependency on one of
//! them (a registry crate that happens to share a name is not).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::Path;
use std::process::Command;

use anyhow::{Context, Result, bail};
use serde_json::Value;

/// The rules of the `arrows` block.
#[derive(Debug, Default)]
pub struct Rules {
    /// Every crate with a line of its own.
    crates: BTreeMap<String, CrateRule>,
    /// `transitional a -> b` arrows, with their reasons.
    transitional: BTreeMap<(String, String), String>,
    /// `forbidden` lines.
    forbidden: Vec<Forbidden>,
}

#[derive(Debug, Default)]
struct CrateRule {
    leaf: bool,
    allowed: BTreeSet<String>,
}

/// Who a `forbidden` line applies to.
#[derive(Debug, Clone, PartialEq)]
enum Source {
    Crate(String),
    /// Any crate not marked `leaf`.
    Library,
    Any,
}

#[derive(Debug, Clone, PartialEq)]
enum Target {
    Crate(String),
    Any,
}

#[derive(Debug, Clone)]
struct Forbidden {
    from: Source,
    to: Target,
    why: String,
}

impl Forbidden {
    fn matches(&self, rules: &Rules, from: &str, to: &str) -> bool {
        let from_ok = match &self.from {
            Source::Crate(c) => c == from,
            Source::Library => rules.crates.get(from).is_some_and(|r| !r.leaf),
            Source::Any => true,
        };
        let to_ok = match &self.to {
            Target::Crate(c) => c == to,
            Target::Any => true,
        };
        from_ok && to_ok
    }
}

/// What kind of dependency an arrow is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Kind {
    /// `[dependencies]`.
    Normal,
    /// `[build-dependencies]`.
    Build,
    /// `[dev-dependencies]`.
    Dev,
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Kind::Normal => "dependency",
            Kind::Build => "build-dependency",
            Kind::Dev => "dev-dependency",
        })
    }
}

/// One dependency of a workspace crate on another.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub struct Arrow {
    /// The crate that depends.
    pub from: String,
    /// The crate it depends on.
    pub to: String,
    /// How.
    pub kind: Kind,
}

/// The workspace as the check sees it.
#[derive(Debug, Default)]
pub struct Workspace {
    /// Its crates (package names).
    pub crates: BTreeSet<String>,
    /// Every dependency of one of them on another, once per kind.
    pub arrows: BTreeSet<Arrow>,
}

/// What the check found besides the violations.
#[derive(Debug, Default, PartialEq)]
pub struct Report {
    /// Arrows checked.
    pub checked: usize,
    /// Notes to print: transitional arrows in use, or no longer used.
    pub notes: Vec<String>,
}

/// Splits `a, b, c` (`-` alone: none).
fn names(list: &str) -> Vec<String> {
    let list = list.trim();
    if list == "-" {
        return Vec::new();
    }
    list.split(',').map(|n| n.trim().to_owned()).collect()
}

/// `a -> b, c` into its two sides.
fn arrow_sides(line: &str) -> Option<(&str, &str)> {
    let (a, b) = line.split_once("->")?;
    Some((a.trim(), b.trim()))
}

/// The `arrows` block of ARCHITECTURE.md.
///
/// # Errors
/// No block, a line that does not parse, a crate with two lines, a crate named without a line of
/// its own, or an allowed (or transitional) arrow that a `forbidden` line forbids.
pub fn parse_rules(doc: &str) -> Result<Rules> {
    let mut lines = doc.lines().enumerate();
    lines
        .by_ref()
        .find(|(_, l)| l.trim() == "```arrows")
        .context("ARCHITECTURE.md has no ```arrows block")?;
    let mut rules = Rules::default();
    let mut closed = false;
    for (i, raw) in lines {
        let n = i + 1;
        if raw.trim() == "```" {
            closed = true;
            break;
        }
        let (line, comment) = match raw.split_once('#') {
            Some((l, c)) => (l.trim(), c.trim()),
            None => (raw.trim(), ""),
        };
        if line.is_empty() {
            continue;
        }
        let bad = || format!("ARCHITECTURE.md line {n}: cannot read `{}`", raw.trim());
        let (head, rest) = line.split_once(char::is_whitespace).unwrap_or((line, ""));
        match head {
            "forbidden" => {
                let (from, to) = arrow_sides(rest).with_context(bad)?;
                let from = match from {
                    "*" => Source::Any,
                    "library" => Source::Library,
                    c if !c.is_empty() && !c.contains(char::is_whitespace) => {
                        Source::Crate(c.to_owned())
                    }
                    _ => bail!(bad()),
                };
                for to in names(to) {
                    let to = if to == "*" {
                        Target::Any
                    } else {
                        Target::Crate(to)
                    };
                    rules.forbidden.push(Forbidden {
                        from: from.clone(),
                        to,
                        why: comment.to_owned(),
                    });
                }
            }
            "transitional" => {
                let (from, to) = arrow_sides(rest).with_context(bad)?;
                for to in names(to) {
                    rules
                        .transitional
                        .insert((from.to_owned(), to), comment.to_owned());
                }
            }
            _ => {
                let (leaf, line) = match line.strip_prefix("leaf ") {
                    Some(rest) => (true, rest),
                    None => (false, line),
                };
                let (name, allowed) = arrow_sides(line).with_context(bad)?;
                if name.is_empty() || name.contains(char::is_whitespace) {
                    bail!(bad());
                }
                let rule = CrateRule {
                    leaf,
                    allowed: names(allowed).into_iter().collect(),
                };
                if rules.crates.insert(name.to_owned(), rule).is_some() {
                    bail!("ARCHITECTURE.md line {n}: `{name}` has a second line");
                }
            }
        }
    }
    if !closed {
        bail!("ARCHITECTURE.md: the ```arrows block is not closed");
    }
    rules.validate()?;
    Ok(rules)
}

impl Rules {
    /// Every crate named has a line, and no allowed arrow is forbidden.
    fn validate(&self) -> Result<()> {
        let mut named: Vec<(&str, &str)> = Vec::new();
        for (from, rule) in &self.crates {
            named.extend(rule.allowed.iter().map(|to| (from.as_str(), to.as_str())));
        }
        named.extend(
            self.transitional
                .keys()
                .map(|(a, b)| (a.as_str(), b.as_str())),
        );
        for f in &self.forbidden {
            if let Source::Crate(c) = &f.from {
                named.push((c.as_str(), c.as_str()));
            }
            if let Target::Crate(c) = &f.to {
                named.push((c.as_str(), c.as_str()));
            }
        }
        for (a, b) in &named {
            for c in [a, b] {
                if !self.crates.contains_key(*c) {
                    bail!("ARCHITECTURE.md's arrows name `{c}`, which has no line of its own");
                }
            }
        }
        let allowed = self
            .crates
            .iter()
            .flat_map(|(from, r)| r.allowed.iter().map(move |to| (from.as_str(), to.as_str())))
            .chain(
                self.transitional
                    .keys()
                    .map(|(a, b)| (a.as_str(), b.as_str())),
            );
        for (from, to) in allowed {
            if let Some(f) = self.forbidding(from, to) {
                bail!(
                    "ARCHITECTURE.md allows `{from} -> {to}`, which it also forbids ({})",
                    f.why
                );
            }
        }
        Ok(())
    }

    fn forbidding(&self, from: &str, to: &str) -> Option<&Forbidden> {
        self.forbidden.iter().find(|f| f.matches(self, from, to))
    }
}

/// The workspace's crates and the arrows between them, from the JSON of
/// `cargo metadata --format-version 1 --no-deps`.
///
/// # Errors
/// JSON that is not cargo's metadata.
pub fn parse_metadata(json: &str) -> Result<Workspace> {
    let v: Value = serde_json::from_str(json).context("cargo metadata is not JSON")?;
    let packages = v["packages"]
        .as_array()
        .context("cargo metadata has no packages")?;
    let mut ws = Workspace::default();
    for p in packages {
        ws.crates.insert(
            p["name"]
                .as_str()
                .context("a package without a name")?
                .to_owned(),
        );
    }
    for p in packages {
        let from = p["name"].as_str().unwrap_or_default();
        for d in p["dependencies"].as_array().into_iter().flatten() {
            let to = d["name"].as_str().context("a dependency without a name")?;
            // Ours: a path dependency (no registry or git source) on a workspace crate.
            if !ws.crates.contains(to) || !d["source"].is_null() {
                continue;
            }
            let kind = match d["kind"].as_str() {
                None => Kind::Normal,
                Some("build") => Kind::Build,
                Some("dev") => Kind::Dev,
                Some(other) => bail!("{from} -> {to}: unknown dependency kind `{other}`"),
            };
            ws.arrows.insert(Arrow {
                from: from.to_owned(),
                to: to.to_owned(),
                kind,
            });
        }
    }
    Ok(ws)
}

/// Checks every arrow of `ws` against `rules`.
///
/// # Errors
/// Every arrow that is not allowed (each named, with the line that forbids it or the list that
/// leaves it out), and every workspace crate without a line.
pub fn check(rules: &Rules, ws: &Workspace) -> Result<Report> {
    let mut problems = Vec::new();
    for c in &ws.crates {
        if !rules.crates.contains_key(c) {
            problems.push(format!(
                "crate `{c}` has no line in ARCHITECTURE.md's arrows: add the crates of ours it \
                 may depend on"
            ));
        }
    }
    let mut report = Report::default();
    let mut used_transitional = BTreeSet::new();
    for a in &ws.arrows {
        let Some(rule) = rules.crates.get(&a.from) else {
            continue; // reported above
        };
        if a.kind == Kind::Dev && rule.leaf {
            continue; // the dev-dependencies of leaves are free
        }
        report.checked += 1;
        let (from, to) = (a.from.as_str(), a.to.as_str());
        if let Some(f) = rules.forbidding(from, to) {
            problems.push(format!(
                "forbidden arrow `{from} -> {to}` ({}): {}",
                a.kind, f.why
            ));
            continue;
        }
        let key = (from.to_owned(), to.to_owned());
        if rules.transitional.contains_key(&key) {
            used_transitional.insert(key);
            continue;
        }
        if !rule.allowed.contains(to) {
            let may: Vec<&str> = rule.allowed.iter().map(String::as_str).collect();
            problems.push(format!(
                "arrow `{from} -> {to}` ({}) is not allowed: ARCHITECTURE.md lets `{from}` depend \
                 on {}",
                a.kind,
                if may.is_empty() {
                    "no crate of ours".to_owned()
                } else {
                    may.join(", ")
                }
            ));
        }
    }
    for ((from, to), why) in &rules.transitional {
        if used_transitional.contains(&(from.clone(), to.clone())) {
            report.notes.push(format!(
                "transitional arrow `{from} -> {to}` still in use ({why})"
            ));
        } else if ws.crates.contains(from) {
            report.notes.push(format!(
                "transitional arrow `{from} -> {to}` is no longer used: delete its line from \
                 ARCHITECTURE.md"
            ));
        }
    }
    if !problems.is_empty() {
        bail!(
            "dependency arrows that ARCHITECTURE.md does not allow:\n  {}",
            problems.join("\n  ")
        );
    }
    Ok(report)
}

/// `cargo xtask arrows`: checks the workspace at `root` against its ARCHITECTURE.md.
///
/// # Errors
/// As [`parse_rules`] and [`check`], or when `cargo metadata` fails.
pub fn run(root: &Path) -> Result<()> {
    let doc = std::fs::read_to_string(root.join("ARCHITECTURE.md"))
        .context("cannot read ARCHITECTURE.md")?;
    let rules = parse_rules(&doc)?;
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(&cargo)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(root)
        .output()
        .with_context(|| format!("cannot run {cargo} metadata"))?;
    if !out.status.success() {
        bail!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let ws = parse_metadata(&String::from_utf8_lossy(&out.stdout))?;
    let report = check(&rules, &ws)?;
    for note in &report.notes {
        eprintln!("note: {note}");
    }
    eprintln!(
        "dependency arrows: {} checked across {} crates, all allowed by ARCHITECTURE.md",
        report.checked,
        ws.crates.len()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULES: &str = "\
# Arrows

```arrows
kinematics  -> -
geometry    -> -           # not in the workspace yet
robots      -> kinematics, geometry
gym         -> -
env         -> gym, kinematics, robots
policy      -> gym
rl          -> gym, policy
render      -> -
leaf train  -> rl, env
transitional robots -> gym  # on its way out
forbidden rl -> env         # the learner knows gym only
forbidden render -> *
forbidden library -> train  # no library depends on a leaf
```
";

    /// A package's dependencies: `(name, kind, source)`.
    type Deps = &'static [(&'static str, Option<&'static str>, Option<&'static str>)];

    /// Cargo's metadata for packages `(name, dependencies)`.
    fn metadata(packages: &[(&str, Deps)]) -> String {
        let packages: Vec<Value> = packages
            .iter()
            .map(|(name, deps)| {
                let deps: Vec<Value> = deps
                    .iter()
                    .map(|(d, kind, source)| {
                        serde_json::json!({
                            "name": d, "kind": kind, "source": source, "req": "*",
                            "optional": false, "uses_default_features": true, "features": [],
                            "target": null, "rename": null, "registry": null,
                        })
                    })
                    .collect();
                serde_json::json!({"name": name, "version": "0.1.0", "dependencies": deps})
            })
            .collect();
        serde_json::json!({"packages": packages, "version": 1}).to_string()
    }

    fn base() -> Vec<(&'static str, Deps)> {
        vec![
            ("kinematics", &[]),
            ("robots", &[("kinematics", None, None)]),
            ("gym", &[]),
            ("env", &[("gym", None, None), ("robots", None, None)]),
            ("policy", &[("gym", None, None)]),
            ("rl", &[("gym", None, None), ("policy", Some("dev"), None)]),
            ("render", &[]),
            // A leaf's dev-dependencies are free.
            (
                "train",
                &[("rl", None, None), ("policy", Some("dev"), None)],
            ),
        ]
    }

    fn check_packages(packages: &[(&str, Deps)]) -> Result<Report> {
        let rules = parse_rules(RULES)?;
        check(&rules, &parse_metadata(&metadata(packages))?)
    }

    #[test]
    fn allowed_arrows_pass_and_missing_listed_crates_are_skipped() {
        let report = check_packages(&base()).unwrap();
        // train's dev-dependency is not counted; rl's (a library's) is.
        assert_eq!(report.checked, 7);
        assert_eq!(
            report.notes,
            [
                "transitional arrow `robots -> gym` is no longer used: delete its line from \
              ARCHITECTURE.md"
            ]
        );
    }

    #[test]
    fn a_forbidden_arrow_is_caught_and_named() {
        let mut packages = base();
        packages[5] = ("rl", &[("gym", None, None), ("env", None, None)]);
        let err = check_packages(&packages).unwrap_err().to_string();
        assert!(
            err.contains("forbidden arrow `rl -> env` (dependency): the learner knows gym only"),
            "{err}"
        );
        // Also as a build- or dev-dependency of a library.
        packages[5] = ("rl", &[("gym", None, None), ("env", Some("dev"), None)]);
        let err = check_packages(&packages).unwrap_err().to_string();
        assert!(err.contains("`rl -> env` (dev-dependency)"), "{err}");
        packages[6] = ("render", &[("kinematics", Some("build"), None)]);
        let err = check_packages(&packages).unwrap_err().to_string();
        assert!(
            err.contains("`render -> kinematics` (build-dependency)"),
            "{err}"
        );
    }

    #[test]
    fn a_library_depending_on_a_leaf_is_caught() {
        let mut packages = base();
        packages[4] = ("policy", &[("gym", None, None), ("train", None, None)]);
        let err = check_packages(&packages).unwrap_err().to_string();
        assert!(
            err.contains(
                "forbidden arrow `policy -> train` (dependency): no library depends on a leaf"
            ),
            "{err}"
        );
    }

    #[test]
    fn an_arrow_left_out_of_the_list_is_caught() {
        let mut packages = base();
        packages[2] = ("gym", &[("kinematics", None, None)]);
        let err = check_packages(&packages).unwrap_err().to_string();
        assert!(
            err.contains(
                "arrow `gym -> kinematics` (dependency) is not allowed: ARCHITECTURE.md lets \
                 `gym` depend on no crate of ours"
            ),
            "{err}"
        );
    }

    #[test]
    fn a_transitional_arrow_is_allowed_and_noted() {
        let mut packages = base();
        packages[1] = ("robots", &[("kinematics", None, None), ("gym", None, None)]);
        let report = check_packages(&packages).unwrap();
        assert_eq!(
            report.notes,
            ["transitional arrow `robots -> gym` still in use (on its way out)"]
        );
    }

    #[test]
    fn registry_crates_and_unlisted_workspace_crates() {
        // A crates.io crate that shares a name with one of ours is not ours.
        let mut packages = base();
        packages[2] = (
            "gym",
            &[(
                "env",
                None,
                Some("registry+https://github.com/rust-lang/crates.io-index"),
            )],
        );
        check_packages(&packages).unwrap();
        // A workspace crate without a line is an error.
        packages.push(("newcomer", &[]));
        let err = check_packages(&packages).unwrap_err().to_string();
        assert!(err.contains("crate `newcomer` has no line"), "{err}");
    }

    #[test]
    fn rules_that_contradict_themselves_or_name_unknown_crates_are_refused() {
        let forbidden_allowed = RULES.replace("rl          -> gym, policy", "rl -> gym, env");
        let err = parse_rules(&forbidden_allowed).unwrap_err().to_string();
        assert!(
            err.contains("allows `rl -> env`, which it also forbids"),
            "{err}"
        );
        let typo = RULES.replace("rl          -> gym, policy", "rl -> gym, polcy");
        let err = parse_rules(&typo).unwrap_err().to_string();
        assert!(err.contains("`polcy`, which has no line"), "{err}");
        assert!(parse_rules("no block here").is_err());
        assert!(
            parse_rules("```arrows\nkinematics -> -\n").is_err(),
            "unclosed"
        );
        assert!(
            parse_rules("```arrows\nkinematics\n```\n").is_err(),
            "no arrow"
        );
    }

    #[test]
    fn the_architecture_document_parses() {
        let rules = parse_rules(include_str!("../../ARCHITECTURE.md")).unwrap();
        for c in [
            "kinematics",
            "geometry",
            "eval",
            "reachlab-tests",
            "xtask",
            "playground",
        ] {
            assert!(rules.crates.contains_key(c), "{c}");
        }
        assert!(rules.forbidding("rl", "env").is_some());
        assert!(rules.forbidding("policy", "env").is_some());
        assert!(rules.forbidding("render", "kinematics").is_some());
        assert!(rules.forbidding("gym", "reachlab-tests").is_some());
        assert!(rules.forbidding("env", "playground").is_some());
        assert!(rules.forbidding("train", "rl").is_none());
    }
}
