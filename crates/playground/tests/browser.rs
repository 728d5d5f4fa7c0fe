//! The playground's scene in headless Chromium: a wgpu device on WebGL2 renders one frame of
//! the UR3 at home into a texture, and the pixels are read back without blocking the browser.
//!
//! ```text
//! CHROMEDRIVER=/usr/bin/chromedriver \
//!     cargo test -p playground --target wasm32-unknown-unknown --release --test browser
//! ```
//! Chromium's flags are in `../webdriver.json` (WebGL2 needs none beyond SwiftShader's).
#![cfg(target_arch = "wasm32")]
#![allow(
    clippy::unwrap_used,
    reason = "test helpers: a failed unwrap is a failed test"
)]

mod common;

use render::offscreen::render_offscreen;
use render::{OFFSCREEN_FORMAT, Renderer, pick_sample_count, wgpu};
use wasm_bindgen::JsCast as _;
use wasm_bindgen_test::{console_log, wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
async fn webgl2_renders_the_ur3_scene_and_reads_it_back() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(common::SIZE);
    canvas.set_height(common::SIZE);
    document.body().unwrap().append_child(&canvas).unwrap();

    // WebGL makes adapters only for a surface: create it first, from the canvas.
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::GL,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let surface = instance
        .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
        .unwrap();
    let adapter = instance
        .request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        })
        .await
        .unwrap();
    let info = adapter.get_info();
    assert_eq!(info.backend, wgpu::Backend::Gl);
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                .using_resolution(adapter.limits()),
            ..Default::default()
        })
        .await
        .unwrap();
    let sample_count = pick_sample_count(&adapter, OFFSCREEN_FORMAT);
    console_log!(
        "adapter {:?}, backend {:?}, {} samples",
        info.name,
        info.backend,
        sample_count
    );
    let mut renderer = Renderer::new(&device, OFFSCREEN_FORMAT, sample_count).unwrap();

    let mut playground = common::ur3_at_home();
    let (with, without) = common::scenes(&mut playground);
    let mut images = Vec::new();
    for scene in [&with, &without] {
        let image = render_offscreen(
            &device,
            &queue,
            &mut renderer,
            scene,
            common::SIZE,
            common::SIZE,
        )
        .unwrap()
        .read(&device)
        .await
        .unwrap();
        images.push(image);
    }
    common::assert_ur3_scene(&images[0], &images[1]);
}
