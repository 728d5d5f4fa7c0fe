//! The Policy mode's controls and readouts: environment, policy and mode pickers, playback
//! (play/pause, one step, speed), the demo loop, random targets, the success map, the link to
//! the scene, the outcome, the obstacle notice, the episode chart, the step's vectors and the
//! comparison with RRT-Connect.
//!
//! [`Panel::sync`] runs after every change and on animation frames that moved the robot: it
//! touches the DOM only where the text changes (the chart once per step).

use std::cell::RefCell;

use wasm_bindgen::prelude::JsValue;
use web_sys::{
    Document, HtmlButtonElement, HtmlElement, HtmlInputElement, HtmlOptionElement,
    HtmlSelectElement,
};

use super::dom::element;
use super::policies::{Policies, Status};
use crate::catalog::PolicyEntry;
use crate::readout::{chart_svg, step_text};
use crate::{Mode, Playground};

/// The element ids of the panel in `web/index.html`.
pub mod ids {
    /// The environment `<select>` (e1, e2).
    pub const ENV: &str = "env";
    /// The policy `<select>` (the manifest's entries for the robot and environment).
    pub const POLICY: &str = "policy";
    /// The mode `<select>` (policy, ik).
    pub const MODE: &str = "mode";
    /// What the page says about the policy (loading, loaded, none, error).
    pub const POLICY_STATUS: &str = "policy-status";
    /// Play / pause.
    pub const PLAY: &str = "play";
    /// One step.
    pub const STEP: &str = "step";
    /// The speed `<select>`.
    pub const SPEED: &str = "speed";
    /// A random target from the target box.
    pub const RANDOM: &str = "random-target";
    /// Start / stop the demo loop.
    pub const DEMO: &str = "demo";
    /// The demo loop's running figures.
    pub const DEMO_STATS: &str = "demo-stats";
    /// The plan's outcome.
    pub const OUTCOME: &str = "outcome";
    /// The notice that the policy cannot see the obstacle.
    pub const OBSTACLE_NOTE: &str = "obstacle-note";
    /// The episode chart's container.
    pub const CHART: &str = "chart";
    /// The `<details>` of the step's vectors.
    pub const VECTORS: &str = "vectors";
    /// The step's vectors (a `<pre>`).
    pub const VECTORS_TEXT: &str = "vectors-text";
    /// The "show the success map" checkbox.
    pub const SHOW_MAP: &str = "show-map";
    /// The success map's slice height (a range input).
    pub const MAP_Z: &str = "map-z";
    /// The success map's progress and figures.
    pub const MAP_STATUS: &str = "map-status";
    /// "Copy link".
    pub const COPY_LINK: &str = "copy-link";
    /// The link to the scene (a read-only input).
    pub const LINK: &str = "link";
    /// "Compare with RRT-Connect".
    pub const COMPARE: &str = "compare";
    /// The comparison's table.
    pub const COMPARE_TABLE: &str = "compare-table";
    /// Play the policy's plan again.
    pub const PLAY_POLICY: &str = "play-policy";
    /// Play RRT-Connect's path.
    pub const PLAY_PLANNER: &str = "play-planner";
}

/// What was last written, so that unchanged readouts are not written again.
#[derive(Default)]
struct Written {
    texts: Vec<(String, String)>,
    policy_options: Option<(String, String, usize)>,
    chart: Option<(usize, usize, u64, usize)>,
    vectors: Option<(usize, usize, u64, usize)>,
    map_range: Option<(u64, u64)>,
    compare: Option<String>,
}

/// The panel's elements.
pub(super) struct Panel {
    pub(super) env: HtmlSelectElement,
    pub(super) policy: HtmlSelectElement,
    pub(super) mode: HtmlSelectElement,
    policy_status: HtmlElement,
    pub(super) play: HtmlButtonElement,
    pub(super) step: HtmlButtonElement,
    pub(super) speed: HtmlSelectElement,
    pub(super) random: HtmlButtonElement,
    pub(super) demo: HtmlButtonElement,
    demo_stats: HtmlElement,
    outcome: HtmlElement,
    obstacle_note: HtmlElement,
    chart: HtmlElement,
    pub(super) vectors: HtmlElement,
    vectors_text: HtmlElement,
    pub(super) show_map: HtmlInputElement,
    pub(super) map_z: HtmlInputElement,
    map_status: HtmlElement,
    pub(super) copy_link: HtmlButtonElement,
    pub(super) link: HtmlInputElement,
    pub(super) compare: HtmlButtonElement,
    compare_table: HtmlElement,
    pub(super) play_policy: HtmlButtonElement,
    pub(super) play_planner: HtmlButtonElement,
    written: RefCell<Written>,
}

fn percent(x: f64) -> String {
    format!("{:.0} %", 100.0 * x)
}

fn kb(bytes: u64) -> String {
    format!("{:.0} KB", bytes as f64 / 1024.0)
}

impl Panel {
    pub(super) fn find(document: &Document) -> Result<Self, String> {
        Ok(Self {
            env: element(document, ids::ENV)?,
            policy: element(document, ids::POLICY)?,
            mode: element(document, ids::MODE)?,
            policy_status: element(document, ids::POLICY_STATUS)?,
            play: element(document, ids::PLAY)?,
            step: element(document, ids::STEP)?,
            speed: element(document, ids::SPEED)?,
            random: element(document, ids::RANDOM)?,
            demo: element(document, ids::DEMO)?,
            demo_stats: element(document, ids::DEMO_STATS)?,
            outcome: element(document, ids::OUTCOME)?,
            obstacle_note: element(document, ids::OBSTACLE_NOTE)?,
            chart: element(document, ids::CHART)?,
            vectors: element(document, ids::VECTORS)?,
            vectors_text: element(document, ids::VECTORS_TEXT)?,
            show_map: element(document, ids::SHOW_MAP)?,
            map_z: element(document, ids::MAP_Z)?,
            map_status: element(document, ids::MAP_STATUS)?,
            copy_link: element(document, ids::COPY_LINK)?,
            link: element(document, ids::LINK)?,
            compare: element(document, ids::COMPARE)?,
            compare_table: element(document, ids::COMPARE_TABLE)?,
            play_policy: element(document, ids::PLAY_POLICY)?,
            play_planner: element(document, ids::PLAY_PLANNER)?,
            written: RefCell::new(Written::default()),
        })
    }

    /// Sets `element`'s text (and class) unless it already has it.
    fn text(&self, key: &str, element: &HtmlElement, text: &str, class: &str) {
        let mut written = self.written.borrow_mut();
        let value = format!("{class}\u{0}{text}");
        if let Some(slot) = written.texts.iter_mut().find(|(k, _)| k == key) {
            if slot.1 == value {
                return;
            }
            slot.1 = value;
        } else {
            written.texts.push((key.to_owned(), value));
        }
        element.set_text_content(Some(text));
        element.set_class_name(class);
        element.set_hidden(text.is_empty());
    }

    /// Refills the policy picker when the scene or the manifest changed.
    fn policy_options(
        &self,
        entries: &[PolicyEntry],
        robot: &str,
        env: &str,
    ) -> Result<(), JsValue> {
        let key = (robot.to_owned(), env.to_owned(), entries.len());
        if self.written.borrow().policy_options.as_ref() == Some(&key) {
            return Ok(());
        }
        self.policy.set_inner_html("");
        if entries.is_empty() {
            let option = HtmlOptionElement::new_with_text_and_value(
                "none for this robot and environment",
                "",
            )?;
            self.policy.add_with_html_option_element(&option)?;
        }
        for entry in entries {
            let figures = entry
                .evaluation
                .as_ref()
                .map(|f| format!(" · {} of {}", percent(f.success_rate), f.episodes))
                .unwrap_or_default();
            let option = HtmlOptionElement::new_with_text_and_value(
                &format!("{}{figures}", entry.label()),
                &entry.algo,
            )?;
            self.policy.add_with_html_option_element(&option)?;
        }
        self.policy.set_disabled(entries.is_empty());
        self.written.borrow_mut().policy_options = Some(key);
        Ok(())
    }

    /// Puts the panel in line with the playground and the policies.
    pub(super) fn sync(&self, p: &Playground, policies: &Policies) {
        let robot = p.robot_id();
        let env = p.env_id();
        let entries = policies.for_scene(robot, env);
        if let Err(e) = self.policy_options(&entries, robot, env.as_str()) {
            web_sys::console::warn_2(&"refilling the policy picker failed:".into(), &e);
        }
        self.env.set_value(env.as_str());
        self.mode.set_value(p.mode().as_str());
        if let Some(id) = p.policy().map(|d| d.planner().id().to_owned())
            && let Some(entry) = entries.iter().find(|e| e.id == id)
        {
            self.policy.set_value(&entry.algo);
        }
        let (status, class) = self.status_text(p, policies, &entries);
        self.text(ids::POLICY_STATUS, &self.policy_status, &status, class);

        let active = p.policy_active();
        let clock = p.clock();
        for button in [&self.play, &self.step, &self.demo] {
            button.set_disabled(!active);
        }
        let play_text = if clock.is_paused() { "Play" } else { "Pause" };
        if self.play.text_content().as_deref() != Some(play_text) {
            self.play.set_text_content(Some(play_text));
        }
        let demo = p.policy();
        let demo_text = if demo.is_some_and(|d| d.demo_running()) {
            "Stop the demo"
        } else {
            "Demo: random targets"
        };
        if self.demo.text_content().as_deref() != Some(demo_text) {
            self.demo.set_text_content(Some(demo_text));
        }
        self.speed.set_value(&format!("{}", clock.speed()));

        let demo_stats = match demo.and_then(|d| d.demo_metrics()) {
            Some(m) => format!(
                "Demo: {} episodes · success {} · mean abs. position error {:.1} mm (the paper's: over successes ÷ episodes)",
                m.episodes,
                percent(m.success_rate),
                1000.0 * m.mean_abs_position_error
            ),
            None => String::new(),
        };
        self.text(ids::DEMO_STATS, &self.demo_stats, &demo_stats, "readout");

        let plan = p.plan();
        let outcome = plan.map(|plan| {
            let class = if plan.outcome() == eval::Outcome::Reached {
                "outcome reached"
            } else {
                "outcome failed"
            };
            let clearance = plan.min_clearance().map_or(String::new(), |c| {
                format!(" · clearance to the obstacle {:.1} cm", 100.0 * c)
            });
            (
                format!(
                    "Plan: {} · reward {:.3}{clearance}",
                    plan.summary(),
                    plan.reward()
                ),
                class,
            )
        });
        let (text, class) = outcome.unwrap_or_default();
        self.text(ids::OUTCOME, &self.outcome, &text, class);

        let note = if p.policy_blind_to_obstacle() {
            let trained = p.trained_obstacle().unwrap_or_default();
            format!(
                "This policy cannot see the obstacle: its observation has no obstacle in it. It was trained with the obstacle at ({:.3}, {:.3}, {:.3}) m and plans as if it were still there; the plan shows what happens.",
                trained.x, trained.y, trained.z
            )
        } else {
            String::new()
        };
        self.text(ids::OBSTACLE_NOTE, &self.obstacle_note, &note, "note");

        self.readouts(p);
        self.map(p);
        self.comparison(p);
    }

    /// The Compare control: enabled with a plan; the table and the play buttons while the
    /// comparison is of the scene shown.
    fn comparison(&self, p: &Playground) {
        self.compare
            .set_disabled(!(p.policy_active() && p.plan().is_some()));
        let comparison = p.comparison();
        self.play_policy.set_disabled(comparison.is_none());
        self.play_planner
            .set_disabled(comparison.and_then(|c| c.planner_path()).is_none());
        let html = comparison
            .map(crate::compare::table_html)
            .unwrap_or_default();
        let mut written = self.written.borrow_mut();
        if written.compare.as_deref() != Some(html.as_str()) {
            self.compare_table.set_inner_html(&html);
            self.compare_table.set_hidden(html.is_empty());
            written.compare = Some(html);
        }
    }

    /// What to say about the scene's policy.
    fn status_text(
        &self,
        p: &Playground,
        policies: &Policies,
        entries: &[PolicyEntry],
    ) -> (String, &'static str) {
        let scene = format!(
            "{} in {}",
            p.robot_name(),
            p.env_id().as_str().to_uppercase()
        );
        match &policies.status {
            Status::Starting => ("Reading the policy manifest…".into(), "status loading"),
            Status::NoManifest(text) | Status::Failed(_, text) => (text.clone(), "status error"),
            Status::NoneForScene => (
                format!(
                    "No trained policy for the {scene} yet: IK mode (the robot follows by inverse kinematics)."
                ),
                "status none",
            ),
            Status::Loading(id) => {
                let size = entries
                    .iter()
                    .find(|e| &e.id == id)
                    .map(|e| format!(" ({} gzip)", kb(e.transfer_size().1)))
                    .unwrap_or_default();
                (format!("Loading the policy {id}{size}…"), "status loading")
            }
            Status::Ready(id) => {
                let what = if p.mode() == Mode::Policy {
                    "plans every target"
                } else {
                    "loaded; IK mode follows by inverse kinematics"
                };
                (format!("Policy {id} {what}."), "status ready")
            }
        }
    }

    /// The chart (once per step) and, when open, the step's vectors.
    fn readouts(&self, p: &Playground) {
        let (Some(plan), Some(driver)) = (p.plan(), p.policy()) else {
            let mut written = self.written.borrow_mut();
            if written.chart.take().is_some() {
                self.chart.set_inner_html("");
                self.vectors_text.set_text_content(Some(""));
                written.vectors = None;
            }
            return;
        };
        let head = driver.playhead();
        let key = (
            plan.len(),
            plan.rollout.steps.as_ptr() as usize,
            plan.reward().to_bits(),
            head.done,
        );
        if self.written.borrow().chart != Some(key) {
            self.chart
                .set_inner_html(&chart_svg(plan, head.done as f64));
            self.written.borrow_mut().chart = Some(key);
        }
        let open = self.vectors.has_attribute("open");
        if open && self.written.borrow().vectors != Some(key) {
            let step = head.done.min(plan.len().saturating_sub(1));
            self.vectors_text
                .set_text_content(Some(&step_text(plan, step)));
            self.written.borrow_mut().vectors = Some(key);
        }
    }

    /// The success map's slider range and progress.
    fn map(&self, p: &Playground) {
        let b = p.env().target_box;
        let range = (b.min.z.to_bits(), b.max.z.to_bits());
        if self.written.borrow().map_range != Some(range) {
            self.map_z.set_min(&b.min.z.to_string());
            self.map_z.set_max(&b.max.z.to_string());
            self.map_z.set_step("0.0025");
            self.written.borrow_mut().map_range = Some(range);
        }
        self.map_z.set_value_as_number(p.success_map_z());
        self.show_map.set_checked(p.success_map_shown());
        let status = match (p.success_map_shown(), p.success_map(), p.policy_active()) {
            (false, _, _) => String::new(),
            (true, _, false) => "The success map needs a policy (Policy mode).".into(),
            (true, None, true) => "Planning…".into(),
            (true, Some(map), true) => format!(
                "z = {:.3} m: {} of {} planned, {} reached",
                p.success_map_z(),
                map.points().len(),
                map.total(),
                map.reached()
            ),
        };
        self.text(ids::MAP_STATUS, &self.map_status, &status, "readout");
    }
}
