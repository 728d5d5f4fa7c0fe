//! Event wiring: the canvas's pointer and wheel events, the controls, the window and dropped
//! files, each routed to the playground through the frame loop's [`Shared`].

use std::rc::Rc;

use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::{Closure, JsValue};
use web_sys::{
    AddEventListenerOptions, Event, HtmlCanvasElement, HtmlInputElement, MouseEvent, PointerEvent,
    WheelEvent,
};

use super::frame::Shared;
use super::messages::{Level, show_message, stopped};
use super::recover;
use crate::PointerButton;

/// Adds a listener that lives as long as the page.
pub(super) fn listen<E: wasm_bindgen::convert::FromWasmAbi + 'static>(
    target: &web_sys::EventTarget,
    event: &str,
    passive: bool,
    handler: impl FnMut(E) + 'static,
) -> Result<(), JsValue> {
    let closure = Closure::<dyn FnMut(E)>::new(handler);
    let options = AddEventListenerOptions::new();
    options.set_passive(passive);
    target.add_event_listener_with_callback_and_add_event_listener_options(
        event,
        closure.as_ref().unchecked_ref(),
        &options,
    )?;
    // The page never removes its listeners.
    closure.forget();
    Ok(())
}

/// Wires the canvas's pointer, wheel and context-loss events: at start and for each fresh
/// canvas after a GPU loss (`generation`: the GPU that draws into it).
pub(super) fn wire_canvas(
    shared: &Rc<Shared>,
    canvas: &HtmlCanvasElement,
    generation: u64,
) -> Result<(), JsValue> {
    let weak = Rc::downgrade(shared);
    let with = move |f: &dyn Fn(&Rc<Shared>)| {
        if let Some(shared) = weak.upgrade().filter(|_| !stopped()) {
            f(&shared);
        }
    };

    let w = with.clone();
    let target = canvas.clone();
    listen(canvas, "pointerdown", false, move |e: PointerEvent| {
        let Some(button) = PointerButton::from_dom(e.button()) else {
            return;
        };
        e.prevent_default();
        target.set_pointer_capture(e.pointer_id()).ok();
        let (x, y) = (e.offset_x() as f32, e.offset_y() as f32);
        w(&|s| {
            s.input(|app| {
                let viewport = app.viewport();
                app.playground.pointer_down(button, x, y, viewport)
            });
        });
    })?;

    let w = with.clone();
    listen(canvas, "pointermove", true, move |e: PointerEvent| {
        let (x, y) = (e.offset_x() as f32, e.offset_y() as f32);
        w(&|s| {
            s.input(|app| {
                let viewport = app.viewport();
                app.playground
                    .pointer_move(x, y, viewport)
                    .unwrap_or_else(|e| {
                        show_message(Level::Warning, &e.to_string());
                        false
                    })
            });
        });
    })?;

    for event in ["pointerup", "pointercancel", "lostpointercapture"] {
        let w = with.clone();
        listen(canvas, event, true, move |_: PointerEvent| {
            w(&|s| s.input(|app| app.playground.pointer_up()));
        })?;
    }

    let w = with;
    listen(canvas, "wheel", false, move |e: WheelEvent| {
        e.prevent_default();
        // deltaMode: 0 pixels, 1 lines, 2 pages.
        let scale = match e.delta_mode() {
            1 => 16.0,
            2 => 400.0,
            _ => 1.0,
        };
        let delta = (e.delta_y() * scale) as f32;
        w(&|s| s.input(|app| app.playground.wheel(delta)));
    })?;

    listen(canvas, "contextmenu", false, |e: MouseEvent| {
        e.prevent_default()
    })?;

    // A lost WebGL context: draw again with a new one (`recover`) rather than leave a frozen
    // canvas.
    listen(canvas, "webglcontextlost", false, move |e: Event| {
        e.prevent_default();
        recover::lost(
            generation,
            "The WebGL context was lost (the GPU was reset or is busy elsewhere)",
        );
    })
}

/// Wires the canvas, the controls, the window and dropped files.
pub(super) fn wire(shared: &Rc<Shared>) -> Result<(), JsValue> {
    let weak = Rc::downgrade(shared);
    let with = move |f: &dyn Fn(&Rc<Shared>)| {
        if let Some(shared) = weak.upgrade().filter(|_| !stopped()) {
            f(&shared);
        }
    };
    let (canvas, generation, window, robot, show_colliders, show_robot, reset) = {
        let app = shared.app.borrow();
        let dom = &app.dom;
        (
            dom.canvas.clone(),
            app.gpu.generation,
            dom.window.clone(),
            dom.robot.clone(),
            dom.show_colliders.clone(),
            dom.show_robot.clone(),
            dom.reset.clone(),
        )
    };
    wire_canvas(shared, &canvas, generation)?;
    super::dropped::wire(&window)?;

    let w = with.clone();
    let select = robot.clone();
    listen(&robot, "change", true, move |_: Event| {
        let id = select.value();
        w(&|s| {
            if s.change(|app| app.set_robot(&id)).is_ok() {
                super::policies::ensure_in_background(s);
            }
        });
    })?;

    for (checkbox, is_colliders) in [(show_colliders, true), (show_robot, false)] {
        let w = with.clone();
        let input = checkbox.clone();
        listen(&checkbox, "change", true, move |_: Event| {
            let checked = input.checked();
            w(&|s| {
                s.change(|app| {
                    let mut options = app.playground.options();
                    if is_colliders {
                        options.colliders = checked;
                    } else {
                        options.robot = checked;
                    }
                    app.playground.set_options(options);
                    Ok(())
                })
                .ok();
            });
        })?;
    }

    let w = with.clone();
    listen(&reset, "click", true, move |_: Event| {
        w(&|s| {
            s.change(|app| app.playground.reset().map(drop)).ok();
        });
    })?;

    // Sliders are rebuilt per robot: listen on their container.
    let w = with.clone();
    let joints = shared.app.borrow().dom.joints.clone();
    listen(&joints, "input", true, move |e: Event| {
        let Some(input) = e
            .target()
            .and_then(|t| t.dyn_into::<HtmlInputElement>().ok())
        else {
            return;
        };
        let value = input.value_as_number();
        w(&|s| {
            s.change(|app| {
                let index = app
                    .dom
                    .sliders
                    .iter()
                    .position(|slider| slider.input == input);
                match index {
                    Some(index) => app.playground.set_joint(index, value),
                    None => Ok(()),
                }
            })
            .ok();
        });
    })?;

    let w = with;
    listen(&window, "resize", true, move |_: Event| {
        w(&|s| s.request_redraw());
    })?;
    super::controls::wire(shared)
}
