//! Messages on the page (warnings, errors) and the stop switch that a panic or a lost GPU
//! throws.

use std::sync::atomic::{AtomicBool, Ordering};

use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::JsValue;
use web_sys::HtmlElement;

use super::ids;

/// Set by a panic or a lost GPU: stop drawing and handling input.
static STOPPED: AtomicBool = AtomicBool::new(false);

/// Whether the page has stopped (see [`stop`]).
pub(super) fn stopped() -> bool {
    STOPPED.load(Ordering::Relaxed)
}

/// How serious a message on the page is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Level {
    /// Something was refused or replaced; the page goes on.
    Warning,
    /// The page stopped (panic, lost GPU) or could not start.
    Error,
}

/// Shows `text` in the page's message box and logs it to the console. A warning shown while
/// another warning is on screen is added below it (several URL parameters can be wrong at
/// once); an error replaces what is there. Works from anywhere (panic hook, GPU callbacks): it
/// looks the element up afresh.
pub(super) fn show_message(level: Level, text: &str) {
    match level {
        Level::Warning => web_sys::console::warn_1(&JsValue::from_str(text)),
        Level::Error => web_sys::console::error_1(&JsValue::from_str(text)),
    }
    let Some(element) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(ids::MESSAGE))
    else {
        return;
    };
    let shown = element
        .dyn_ref::<HtmlElement>()
        .is_some_and(|e| !e.hidden())
        .then(|| element.text_content())
        .flatten()
        .filter(|_| level == Level::Warning && element.class_name() == "message warning");
    let text = match shown {
        Some(old) if old.lines().any(|line| line == text) => old,
        Some(old) => format!("{old}\n{text}"),
        None => text.to_owned(),
    };
    element.set_text_content(Some(&text));
    element.set_class_name(match level {
        Level::Warning => "message warning",
        Level::Error => "message error",
    });
    if let Some(element) = element.dyn_ref::<HtmlElement>() {
        element.set_hidden(false);
    }
}

/// Hides the page's message box.
pub(super) fn hide_message() {
    if let Some(element) = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.get_element_by_id(ids::MESSAGE))
        .and_then(|e| e.dyn_into::<HtmlElement>().ok())
    {
        element.set_hidden(true);
    }
}

/// Stops the page and says why: the message, the reload button (`web/main.js` wires it) and
/// `data-stopped` on `<html>` (the style sheet dims the controls, which no longer answer).
pub(super) fn stop(text: &str) {
    STOPPED.store(true, Ordering::Relaxed);
    show_message(Level::Error, text);
    let Some(document) = web_sys::window().and_then(|w| w.document()) else {
        return;
    };
    if let Some(root) = document.document_element() {
        root.set_attribute("data-stopped", "").ok();
    }
    if let Some(button) = document
        .get_element_by_id(ids::RELOAD)
        .and_then(|e| e.dyn_into::<HtmlElement>().ok())
    {
        button.set_hidden(false);
    }
}

/// Panics show on the page as well as in the console (with `console_error_panic_hook`'s stack),
/// and set `data-crashed` on `<html>` to the panic's message: after a panic the module has
/// aborted, and `web/main.js` then answers every `window.reachlab` call with an error naming
/// the panic instead of calling into it.
pub(super) fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        console_error_panic_hook::hook(info);
        if let Some(root) = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.document_element())
        {
            root.set_attribute("data-crashed", &info.to_string()).ok();
        }
        stop(&format!(
            "The playground crashed: {info}. Reload the page to start again."
        ));
    }));
}
