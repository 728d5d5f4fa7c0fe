//! A lost GPU and the page's recovery from it.
//!
//! A loss comes from the WebGPU device's lost promise, WebGL's `webglcontextlost` on the canvas,
//! or a frame that failed to draw. The page then stops drawing (the playground keeps going: an
//! episode in flight plays on, `state()` answers), says so, and gets a new GPU: a fresh canvas
//! in place of the old one (a canvas keeps the kind of context it first gave, and a lost WebGL
//! context stays lost), a new instance, adapter and device with the backends the page started
//! with, else WebGL2 alone. Then it draws again and says which backend it recovered with. After
//! [`MAX_GPU_LOSSES`] losses, or when no GPU can be had, the page stops and offers a reload.
//!
//! Every GPU the page makes carries a generation number; a loss reported for a GPU that is no
//! longer the one in use (the old device's late callback) is ignored.

use std::cell::RefCell;
use std::rc::{Rc, Weak};

use render::wgpu;
use wasm_bindgen::JsCast as _;
use web_sys::HtmlCanvasElement;

use super::frame::Shared;
use super::gpu::{Backend, Gpu};
use super::messages::{Level, show_message, stop, stopped};

/// The most GPU losses the page recovers from; the next one stops it (a GPU lost over and over
/// is better answered by a reload than by a loop of new devices).
pub(super) const MAX_GPU_LOSSES: u32 = 3;

/// What the recovery needs to know, page-wide.
struct Recovery {
    shared: Weak<Shared>,
    /// The backends the page started with (`?backend=` or both).
    backends: wgpu::Backends,
    /// The generation of the GPU in use.
    current: u64,
    /// The last generation handed out.
    last: u64,
    /// Losses so far.
    losses: u32,
    /// A new GPU is being made: draw nothing, ignore further losses.
    recovering: bool,
    /// Test hook: the next recovery goes straight to WebGL2.
    fallback: bool,
}

thread_local! {
    static RECOVERY: RefCell<Recovery> = const {
        RefCell::new(Recovery {
            shared: Weak::new(),
            backends: wgpu::Backends::empty(),
            current: 0,
            last: 0,
            losses: 0,
            recovering: false,
            fallback: false,
        })
    };
}

/// A generation number for a GPU about to be made.
pub(super) fn next_generation() -> u64 {
    RECOVERY.with_borrow_mut(|r| {
        r.last += 1;
        r.last
    })
}

/// Called once the page runs: where losses are reported to, the backends it started with, and
/// the generation of its first GPU.
pub(super) fn register(shared: &Rc<Shared>, backends: wgpu::Backends, generation: u64) {
    RECOVERY.with_borrow_mut(|r| {
        r.shared = Rc::downgrade(shared);
        r.backends = backends;
        r.current = generation;
    });
}

/// Whether drawing is off (a GPU was lost and a new one is being made).
pub(super) fn suspended() -> bool {
    RECOVERY.with_borrow(|r| r.recovering)
}

/// GPU losses so far (`state().gpuLosses`).
pub(super) fn losses() -> u32 {
    RECOVERY.with_borrow(|r| r.losses)
}

/// Test hook: the recovery from the next loss skips the backends the page started with and
/// goes straight to WebGL2, as it does when they fail.
pub(super) fn fall_back_next_time() {
    RECOVERY.with_borrow_mut(|r| r.fallback = true);
}

/// The GPU of generation `generation` was lost (`what` says how): stop drawing and make a new
/// one, unless it is not the one in use, a recovery is under way, or the page has stopped.
pub(super) fn lost(generation: u64, what: &str) {
    if stopped() {
        return;
    }
    let decision = RECOVERY.with_borrow_mut(|r| {
        let Some(shared) = r.shared.upgrade() else {
            // Not registered yet: the page is still starting.
            return Some((None, 0));
        };
        if generation != r.current || r.recovering {
            return None;
        }
        r.losses += 1;
        r.recovering = true;
        Some((Some(shared), r.losses))
    });
    let Some((shared, losses)) = decision else {
        return;
    };
    let Some(shared) = shared else {
        // Lost while the page was starting: nothing to recover yet.
        stop(&format!("{what}. Reload the page."));
        return;
    };
    if losses > MAX_GPU_LOSSES {
        stop(&format!(
            "{what}. The GPU was lost {losses} times (the page recovers from {MAX_GPU_LOSSES}); reload the page."
        ));
        return;
    }
    show_message(
        Level::Warning,
        &format!("{what}; getting a new GPU device (the episode goes on)…"),
    );
    let what = what.to_owned();
    wasm_bindgen_futures::spawn_local(async move {
        recover(&shared, &what).await;
    });
}

/// Replaces the page's canvas by a fresh copy of it (same id, attributes and place; its events
/// are wired once a GPU draws into it); returns it.
fn fresh_canvas(shared: &Rc<Shared>) -> Result<HtmlCanvasElement, String> {
    let old = shared.app.borrow().dom.canvas.clone();
    let fresh: HtmlCanvasElement = old
        .clone_node()
        .map_err(super::js_error)?
        .dyn_into()
        .map_err(|_| "the canvas's copy is not a canvas".to_owned())?;
    old.replace_with_with_node_1(&fresh)
        .map_err(super::js_error)?;
    {
        let mut app = shared.app.borrow_mut();
        app.playground.pointer_up();
        app.dom.canvas = fresh.clone();
    }
    Ok(fresh)
}

/// Makes a new GPU on a fresh canvas (the page's backends, else WebGL2), installs it and says
/// so; stops the page when none can be had.
async fn recover(shared: &Rc<Shared>, what: &str) {
    let (backends, fallback) =
        RECOVERY.with_borrow_mut(|r| (r.backends, std::mem::take(&mut r.fallback)));
    let mut attempts = Vec::new();
    if !fallback {
        attempts.push(backends);
    }
    if backends.contains(wgpu::Backends::GL) && !attempts.contains(&wgpu::Backends::GL) {
        attempts.push(wgpu::Backends::GL);
    }
    let mut failures = Vec::new();
    for backends in attempts {
        let canvas = match fresh_canvas(shared) {
            Ok(canvas) => canvas,
            Err(e) => {
                failures.push(e);
                break;
            }
        };
        let generation = next_generation();
        match Gpu::new(&canvas, backends, generation).await {
            Ok(gpu) => {
                install(shared, gpu, &canvas, generation, what);
                return;
            }
            Err(e) => failures.push(e),
        }
    }
    stop(&format!(
        "{what}, and no new GPU device could be had ({}). Reload the page.",
        failures.join("; ")
    ));
}

/// Puts `gpu` (drawing into `canvas`) in place of the lost one and draws again.
fn install(shared: &Rc<Shared>, gpu: Gpu, canvas: &HtmlCanvasElement, generation: u64, what: &str) {
    let backend = gpu.backend;
    let before = {
        let mut app = shared.app.borrow_mut();
        let before = app.gpu.backend;
        RECOVERY.with_borrow_mut(|r| r.current = generation);
        app.gpu = gpu;
        app.sync();
        before
    };
    if let Err(e) = super::events::wire_canvas(shared, canvas, generation) {
        stop(&format!(
            "{what}; a new GPU device is ready but the canvas's input could not be wired ({}). Reload the page.",
            super::js_error(e)
        ));
        return;
    }
    RECOVERY.with_borrow_mut(|r| r.recovering = false);
    let how = if backend == before {
        format!("the page recovered with a new {} device", backend.label())
    } else if backend == Backend::WebGl2 {
        format!("the page fell back from {} to WebGL2", before.label())
    } else {
        format!("the page recovered with {}", backend.label())
    };
    show_message(Level::Warning, &format!("{what}; {how}."));
    shared.request_redraw();
}
