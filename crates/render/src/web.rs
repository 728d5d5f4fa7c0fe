//! Browser helpers (wasm32 only).

use wasm_bindgen::JsValue;
use wasm_bindgen::prelude::wasm_bindgen;

#[wasm_bindgen]
extern "C" {
    /// The global `setTimeout` (present in windows and workers alike).
    #[wasm_bindgen(js_name = setTimeout)]
    fn set_timeout(handler: &js_sys::Function, timeout_ms: i32) -> JsValue;
}

/// Yields to the browser's event loop for about `ms` milliseconds (a `setTimeout` promise), so
/// that pending callbacks (buffer maps, WebGPU work) get to run.
pub async fn sleep_ms(ms: i32) {
    let promise = js_sys::Promise::new(&mut |resolve, _reject| {
        set_timeout(&resolve, ms);
    });
    // The promise resolves with `undefined` and is never rejected.
    wasm_bindgen_futures::JsFuture::from(promise).await.ok();
}
