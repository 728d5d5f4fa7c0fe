//! The panel's listeners: environment, policy and mode pickers, playback, the demo loop,
//! random targets, the success map, the link, the vectors' `<details>` and Compare.

use std::rc::Rc;

use wasm_bindgen::prelude::JsValue;
use web_sys::{Event, MouseEvent};

use super::events::listen;
use super::frame::Shared;
use super::messages::stopped;
use super::{WebApp, policies};
use crate::share::parse_env;
use crate::{Mode, Side};

/// Wires the panel's controls.
pub(super) fn wire(shared: &Rc<Shared>) -> Result<(), JsValue> {
    let weak = Rc::downgrade(shared);
    let with = move |f: &dyn Fn(&Rc<Shared>)| {
        if let Some(shared) = weak.upgrade().filter(|_| !stopped()) {
            f(&shared);
        }
    };
    let app = shared.app.borrow();
    let panel = &app.panel;

    let w = with.clone();
    let select = panel.env.clone();
    listen(&panel.env, "change", true, move |_: Event| {
        let Some(env) = parse_env(&select.value()) else {
            return;
        };
        w(&|s| {
            if s.change(|app| app.set_env(env)).is_ok() {
                policies::ensure_in_background(s);
            }
        });
    })?;

    let w = with.clone();
    let select = panel.policy.clone();
    listen(&panel.policy, "change", true, move |_: Event| {
        let algo = select.value();
        w(&|s| {
            s.app.borrow_mut().policies.wanted = Some(algo.clone());
            policies::ensure_in_background(s);
        });
    })?;

    let w = with.clone();
    let select = panel.mode.clone();
    listen(&panel.mode, "change", true, move |_: Event| {
        let Ok(mode) = Mode::parse(&select.value()) else {
            return;
        };
        w(&|s| {
            if s.change(|app| app.playground.set_mode(mode)).is_ok() && mode == Mode::Policy {
                policies::ensure_in_background(s);
            }
        });
    })?;

    let w = with.clone();
    listen(&panel.play, "click", true, move |_: MouseEvent| {
        w(&|s| {
            s.change(|app| {
                let clock = app.playground.clock_mut();
                let paused = clock.is_paused();
                clock.set_paused(!paused);
                Ok(())
            })
            .ok();
        });
    })?;

    let w = with.clone();
    listen(&panel.step, "click", true, move |_: MouseEvent| {
        w(&|s| {
            s.change(|app| {
                app.playground.clock_mut().set_paused(true);
                app.playground.step_once().map(drop)
            })
            .ok();
        });
    })?;

    let w = with.clone();
    let select = panel.speed.clone();
    listen(&panel.speed, "change", true, move |_: Event| {
        let Ok(speed) = select.value().parse::<f64>() else {
            return;
        };
        w(&|s| {
            s.change(|app| app.playground.clock_mut().set_speed(speed))
                .ok();
        });
    })?;

    let w = with.clone();
    listen(&panel.random, "click", true, move |_: MouseEvent| {
        w(&|s| {
            s.change(|app| app.playground.random_target().map(drop))
                .ok();
        });
    })?;

    let w = with.clone();
    listen(&panel.demo, "click", true, move |_: MouseEvent| {
        w(&|s| {
            s.change(|app| {
                let running = app.playground.policy().is_some_and(|d| d.demo_running());
                if running {
                    app.playground.stop_demo();
                    Ok(())
                } else {
                    app.playground.start_demo()
                }
            })
            .ok();
        });
    })?;

    let w = with.clone();
    let checkbox = panel.show_map.clone();
    listen(&panel.show_map, "change", true, move |_: Event| {
        let on = checkbox.checked();
        w(&|s| {
            s.change(|app| {
                app.playground.show_success_map(on);
                Ok(())
            })
            .ok();
        });
    })?;

    let w = with.clone();
    let slider = panel.map_z.clone();
    listen(&panel.map_z, "input", true, move |_: Event| {
        let z = slider.value_as_number();
        w(&|s| {
            s.change(|app| app.playground.set_success_map_z(z)).ok();
        });
    })?;

    let w = with.clone();
    listen(&panel.compare, "click", true, move |_: MouseEvent| {
        w(&|s| {
            s.change(WebApp::compare).ok();
        });
    })?;

    for (button, side) in [
        (&panel.play_policy, Side::Policy),
        (&panel.play_planner, Side::Planner),
    ] {
        let w = with.clone();
        listen(button, "click", true, move |_: MouseEvent| {
            w(&|s| {
                s.change(|app| app.playground.play_compared(side)).ok();
            });
        })?;
    }

    let w = with.clone();
    listen(&panel.copy_link, "click", true, move |_: MouseEvent| {
        w(&|s| copy_link(s));
    })?;

    let w = with;
    listen(&panel.vectors, "toggle", true, move |_: Event| {
        w(&|s| s.app.borrow().sync());
    })?;
    Ok(())
}

/// Writes the scene's link into the link field, the address bar and (where the browser
/// allows) the clipboard.
fn copy_link(shared: &Rc<Shared>) {
    let app = shared.app.borrow();
    let link = match app.link() {
        Ok(link) => link,
        Err(e) => {
            web_sys::console::warn_2(&"no link:".into(), &e);
            return;
        }
    };
    app.panel.link.set_value(&link);
    app.panel.link.set_hidden(false);
    app.panel.link.select();
    let query = link.find('?').map_or("", |i| &link[i..]);
    if let Ok(history) = app.dom.window.history() {
        history
            .replace_state_with_url(&JsValue::NULL, "", Some(query))
            .ok();
    }
    // navigator.clipboard.writeText(link), without the web-sys clipboard bindings.
    let navigator = app.dom.window.navigator();
    let write = js_sys::Reflect::get(&navigator, &"clipboard".into())
        .ok()
        .filter(|c| !c.is_undefined())
        .and_then(|clipboard| {
            let f = js_sys::Reflect::get(&clipboard, &"writeText".into()).ok()?;
            let f: js_sys::Function = wasm_bindgen::JsCast::dyn_into(f).ok()?;
            f.call1(&clipboard, &JsValue::from_str(&link)).ok()
        });
    if let Some(promise) =
        write.and_then(|p| wasm_bindgen::JsCast::dyn_into::<js_sys::Promise>(p).ok())
    {
        // A refused clipboard (no permission, headless) is fine: the link is in the field.
        let noop = wasm_bindgen::prelude::Closure::<dyn FnMut(JsValue)>::new(|_| {});
        drop(promise.catch(&noop));
        noop.forget();
    }
}
