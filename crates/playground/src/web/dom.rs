//! The page's elements: looked up by id, the robot picker and joint sliders built, and the
//! controls and status line kept in step with the playground.

use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::JsValue;
use web_sys::{
    Document, HtmlCanvasElement, HtmlElement, HtmlInputElement, HtmlOptionElement,
    HtmlSelectElement, Window,
};

use super::gpu::Backend;
use crate::Playground;

/// The element ids `web/index.html` provides.
pub mod ids {
    /// The `<canvas>` the scene is drawn into.
    pub const CANVAS: &str = "playground-canvas";
    /// The robot `<select>`.
    pub const ROBOT: &str = "robot";
    /// The container the joint sliders are created in.
    pub const JOINTS: &str = "joints";
    /// The "show colliders" checkbox.
    pub const SHOW_COLLIDERS: &str = "show-colliders";
    /// The "show robot" checkbox.
    pub const SHOW_ROBOT: &str = "show-robot";
    /// The "reset" button.
    pub const RESET: &str = "reset";
    /// The status line.
    pub const STATUS: &str = "status";
    /// The message box over the canvas (warnings and errors).
    pub const MESSAGE: &str = "message";
    /// The button under it that reloads the page, shown once the page has stopped.
    pub const RELOAD: &str = "reload";
}

/// One joint's slider and the text beside it.
pub(super) struct Slider {
    pub(super) input: HtmlInputElement,
    value: HtmlElement,
    prismatic: bool,
}

/// The page's elements.
pub(super) struct Dom {
    pub(super) window: Window,
    pub(super) document: Document,
    pub(super) canvas: HtmlCanvasElement,
    pub(super) robot: HtmlSelectElement,
    pub(super) joints: HtmlElement,
    pub(super) sliders: Vec<Slider>,
    pub(super) show_colliders: HtmlInputElement,
    pub(super) show_robot: HtmlInputElement,
    pub(super) reset: HtmlElement,
    status: HtmlElement,
}

/// The id of the robot picker's entry for a dropped robot.
const DROPPED_OPTION: &str = "robot-dropped";

/// The element `#id` of `document`, of type `T`.
pub(super) fn element<T: wasm_bindgen::JsCast>(document: &Document, id: &str) -> Result<T, String> {
    document
        .get_element_by_id(id)
        .ok_or_else(|| format!("the page has no element #{id}"))?
        .dyn_into::<T>()
        .map_err(|_| format!("#{id} is not the expected kind of element"))
}

impl Dom {
    pub(super) fn find(window: Window) -> Result<Self, String> {
        let document = window.document().ok_or("no document")?;
        Ok(Self {
            canvas: element(&document, ids::CANVAS)?,
            robot: element(&document, ids::ROBOT)?,
            joints: element(&document, ids::JOINTS)?,
            sliders: Vec::new(),
            show_colliders: element(&document, ids::SHOW_COLLIDERS)?,
            show_robot: element(&document, ids::SHOW_ROBOT)?,
            reset: element(&document, ids::RESET)?,
            status: element(&document, ids::STATUS)?,
            document,
            window,
        })
    }

    pub(super) fn query(&self, name: &str) -> Option<String> {
        let search = self.window.location().search().ok()?;
        web_sys::UrlSearchParams::new_with_str(&search)
            .ok()?
            .get(name)
    }

    /// Every parameter name of the URL's query, in order, repeats included.
    pub(super) fn query_names(&self) -> Vec<String> {
        let Some(params) = self
            .window
            .location()
            .search()
            .ok()
            .and_then(|search| web_sys::UrlSearchParams::new_with_str(&search).ok())
        else {
            return Vec::new();
        };
        let Ok(Some(keys)) = js_sys::try_iter(&params.keys()) else {
            return Vec::new();
        };
        keys.filter_map(|key| key.ok()?.as_string()).collect()
    }

    /// Sets URL parameter `name` (without reloading or adding a history entry).
    pub(super) fn set_query(&self, name: &str, value: &str) -> Result<(), JsValue> {
        let params = web_sys::UrlSearchParams::new_with_str(&self.window.location().search()?)?;
        params.set(name, value);
        let query = format!("?{}", String::from(params.to_string()));
        self.window
            .history()?
            .replace_state_with_url(&JsValue::NULL, "", Some(&query))
    }

    /// The canvas's CSS size and its size in device pixels (device pixel ratio capped at 2).
    pub(super) fn canvas_size(&self) -> ((f32, f32), (u32, u32)) {
        let css = (
            self.canvas.client_width().max(1) as f32,
            self.canvas.client_height().max(1) as f32,
        );
        let ratio = self.window.device_pixel_ratio().clamp(1.0, 2.0) as f32;
        let device = (
            (css.0 * ratio).round() as u32,
            (css.1 * ratio).round() as u32,
        );
        (css, device)
    }

    pub(super) fn fill_robots(&self, names: &[(&'static str, String)]) -> Result<(), JsValue> {
        for (id, name) in names {
            let option = HtmlOptionElement::new_with_text_and_value(name, id)?;
            self.robot.add_with_html_option_element(&option)?;
        }
        Ok(())
    }

    /// Lists a dropped robot in the picker (`<name> (dropped)`, one entry: a later dropped
    /// robot replaces it).
    pub(super) fn show_dropped_robot(&self, id: &str, name: &str) -> Result<(), JsValue> {
        if let Some(old) = self.document.get_element_by_id(DROPPED_OPTION) {
            old.remove();
        }
        if robots::BUILTIN.contains(&id) {
            return Ok(());
        }
        let option = HtmlOptionElement::new_with_text_and_value(&format!("{name} (dropped)"), id)?;
        option.set_id(DROPPED_OPTION);
        self.robot.add_with_html_option_element(&option)
    }

    /// One slider per joint of the playground's robot.
    pub(super) fn build_sliders(&mut self, playground: &Playground) -> Result<(), JsValue> {
        self.joints.set_inner_html("");
        self.sliders.clear();
        for joint in playground.robot().joints() {
            let prismatic = joint.kind() == kinematics::JointKind::Prismatic;
            let limits = joint.limits();
            let span = if prismatic {
                1.0
            } else {
                std::f64::consts::TAU
            };
            let (lower, upper) = (
                if limits.lower.is_finite() {
                    limits.lower
                } else {
                    -span
                },
                if limits.upper.is_finite() {
                    limits.upper
                } else {
                    span
                },
            );
            let row: HtmlElement = self.document.create_element("label")?.dyn_into()?;
            row.set_class_name("joint");
            let name = self.document.create_element("span")?;
            name.set_class_name("joint-name");
            name.set_text_content(Some(joint.name()));
            let input: HtmlInputElement = self.document.create_element("input")?.dyn_into()?;
            input.set_type("range");
            input.set_min(&lower.to_string());
            input.set_max(&upper.to_string());
            input.set_step(if prismatic { "0.0005" } else { "0.001" });
            input.set_name(joint.name());
            let value: HtmlElement = self.document.create_element("output")?.dyn_into()?;
            value.set_class_name("joint-value");
            row.append_child(&name)?;
            row.append_child(&input)?;
            row.append_child(&value)?;
            self.joints.append_child(&row)?;
            self.sliders.push(Slider {
                input,
                value,
                prismatic,
            });
        }
        Ok(())
    }

    /// Puts the controls and the status line in line with `playground`.
    pub(super) fn sync(&self, playground: &Playground, backend: Backend) {
        self.robot.set_value(playground.robot_id());
        for (slider, &q) in self.sliders.iter().zip(playground.joints()) {
            slider.input.set_value_as_number(q);
            let text = if slider.prismatic {
                format!("{q:.3} m")
            } else {
                format!("{:.1}°", q.to_degrees())
            };
            slider.value.set_text_content(Some(&text));
        }
        let options = playground.options();
        self.show_colliders.set_checked(options.colliders);
        self.show_robot.set_checked(options.robot);
        self.status
            .set_text_content(Some(&playground.status_line(backend.label())));
        self.canvas
            .style()
            .set_property("cursor", playground.cursor().css())
            .ok();
    }
}
