//! The frame loop: one `requestAnimationFrame` callback that advances the playground's driver,
//! draws when something changed and keeps requesting frames only while something moves. While
//! a lost GPU is replaced ([`recover`]) it advances the driver and draws nothing.

use std::cell::{Cell, OnceCell, RefCell};
use std::rc::Rc;

use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::Closure;
use web_sys::Window;

use super::WebApp;
use super::messages::{Level, show_message, stopped};
use super::recover;
use crate::PlaygroundError;

/// The `requestAnimationFrame` callback (its argument: the frame's timestamp, milliseconds).
type FrameCallback = Closure<dyn FnMut(f64)>;

/// Milliseconds of each frame the success map may plan for.
const MAP_BUDGET_MS: f64 = 6.0;

impl WebApp {
    /// Plans success-map points for up to [`MAP_BUDGET_MS`]; returns whether any were added.
    fn fill_map(&mut self) -> bool {
        if !self.playground.success_map_shown() {
            return false;
        }
        let deadline = self.now() + MAP_BUDGET_MS;
        let mut planned = 0;
        loop {
            match self.playground.fill_success_map(1) {
                Ok(0) => break,
                Ok(n) => planned += n,
                Err(e) => {
                    show_message(Level::Warning, &format!("The success map stopped: {e}"));
                    self.playground.show_success_map(false);
                    break;
                }
            }
            if self.now() >= deadline {
                break;
            }
        }
        planned > 0
    }
}

/// The state the page's callbacks share, plus the frame loop.
pub(super) struct Shared {
    window: Window,
    pub(super) app: RefCell<WebApp>,
    /// The `requestAnimationFrame` callback (set once, right after `Shared` is made: it
    /// holds a weak reference to it).
    raf: OnceCell<FrameCallback>,
    /// A frame is already requested.
    pending: Cell<bool>,
    /// The next frame must draw (input, a scripted call, a resize, a missed frame).
    dirty: Cell<bool>,
    /// Redraw every animation frame (benchmarks).
    continuous: Cell<bool>,
}

impl Shared {
    /// Shares `app` with the frame loop; no frame is requested yet.
    pub(super) fn new(app: WebApp) -> Rc<Self> {
        let shared = Rc::new(Self {
            window: app.dom.window.clone(),
            app: RefCell::new(app),
            raf: OnceCell::new(),
            pending: Cell::new(false),
            dirty: Cell::new(false),
            continuous: Cell::new(false),
        });
        let weak = Rc::downgrade(&shared);
        let callback: FrameCallback = Closure::new(move |now_ms: f64| {
            if let Some(shared) = weak.upgrade() {
                shared.on_frame(now_ms);
            }
        });
        shared.raf.set(callback).ok();
        shared
    }

    /// Asks for a frame that draws.
    pub(super) fn request_redraw(&self) {
        self.dirty.set(true);
        self.schedule();
    }

    /// Asks for a frame (at most one outstanding); it draws only if something changed.
    fn schedule(&self) {
        if self.pending.get() || stopped() {
            return;
        }
        let Some(callback) = self.raf.get() else {
            return;
        };
        if self
            .window
            .request_animation_frame(callback.as_ref().unchecked_ref())
            .is_ok()
        {
            self.pending.set(true);
        }
    }

    /// Redraw every frame (`true`) or only after changes; clears the frame statistics.
    pub(super) fn set_continuous(&self, continuous: bool) {
        self.continuous.set(continuous);
        self.app.borrow_mut().stats.clear();
        self.request_redraw();
    }

    /// The animation-frame callback: advance the driver, draw if anything changed, then keep
    /// going while something moves.
    fn on_frame(&self, now_ms: f64) {
        self.pending.set(false);
        if stopped() {
            return;
        }
        let (missed, moving) = {
            let mut app = self.app.borrow_mut();
            let start = app.now();
            let moved = app.playground.update(now_ms).unwrap_or_else(|e| {
                show_message(Level::Warning, &e.to_string());
                false
            });
            if moved && app.first_motion_ms.is_none() && app.playground.policy_active() {
                app.first_motion_ms = Some(app.now());
            }
            let mapped = app.fill_map();
            if moved || mapped {
                app.sync();
            }
            // While a lost GPU is being replaced nothing is drawn (the playground goes on);
            // the new GPU's first frame draws.
            let redraw = !recover::suspended() && (self.dirty.replace(false) || moved || mapped);
            let missed = if redraw || (self.continuous.get() && !recover::suspended()) {
                match app.draw(start) {
                    Ok(drawn) => !drawn,
                    Err(e) => {
                        let generation = app.gpu.generation;
                        drop(app);
                        recover::lost(generation, &format!("Drawing failed: {e}"));
                        return;
                    }
                }
            } else {
                false
            };
            (missed, app.playground.wants_frames())
        };
        if missed {
            // No surface texture this frame: try the next one.
            self.request_redraw();
        } else if moving || self.continuous.get() {
            self.schedule();
        }
    }

    /// Runs pointer input on the app, syncs the controls (cursor, sliders, status line) and
    /// redraws when `input` says the view changed; a drag starts the frame loop.
    pub(super) fn input(&self, input: impl FnOnce(&mut WebApp) -> bool) {
        let (redraw, moving) = {
            let mut app = self.app.borrow_mut();
            let redraw = input(&mut app);
            app.sync();
            (redraw, app.playground.wants_frames())
        };
        if redraw {
            self.request_redraw();
        } else if moving {
            self.schedule();
        }
    }

    /// Runs `change` on the app; on success syncs the controls and redraws, on error shows it.
    pub(super) fn change<T>(
        &self,
        change: impl FnOnce(&mut WebApp) -> Result<T, PlaygroundError>,
    ) -> Result<T, PlaygroundError> {
        let result = {
            let mut app = self.app.borrow_mut();
            let result = change(&mut app);
            app.sync();
            result
        };
        match &result {
            Ok(_) => self.request_redraw(),
            Err(e) => show_message(Level::Warning, &e.to_string()),
        }
        result
    }
}
