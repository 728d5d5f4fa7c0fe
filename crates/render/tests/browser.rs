//! The renderer in headless Chromium on WebGL2, read back without blocking the browser.
//!
//! ```text
//! CHROMEDRIVER=/usr/bin/chromedriver \
//!     cargo test -p render --target wasm32-unknown-unknown --release --test browser
//! ```
//! Chromium's flags are in `../webdriver.json`.
#![cfg(target_arch = "wasm32")]
#![allow(
    clippy::unwrap_used,
    reason = "test helpers: a failed unwrap is a failed test"
)]

use render::glam::{Mat4, Quat, Vec3};
use render::offscreen::render_offscreen;
use render::{
    CameraMatrices, Grid, Image, MeshInstance, OFFSCREEN_FORMAT, Renderer, Scene, Shape, WireBox,
    pick_sample_count, wgpu,
};
use wasm_bindgen::JsCast as _;
use wasm_bindgen_test::{console_log, wasm_bindgen_test, wasm_bindgen_test_configure};

wasm_bindgen_test_configure!(run_in_browser);

const SIZE: u32 = 96;
const CLEAR: [f32; 4] = [0.1, 0.2, 0.3, 1.0];
/// Left of the red box as the camera sees it.
const SPHERE: Vec3 = Vec3::new(0.0, -0.6, 0.25);

fn scene(aspect: f32) -> Scene {
    let eye = Vec3::new(2.5, 0.0, 1.2);
    let target = Vec3::new(0.0, 0.0, 0.25);
    let mut scene = Scene::new(CameraMatrices::look_at(
        eye,
        target,
        Vec3::Z,
        45f32.to_radians(),
        aspect,
        0.05,
        50.0,
    ));
    scene.clear_color = CLEAR;
    scene.grid = Some(Grid::default());
    scene.meshes.push(MeshInstance {
        shape: Shape::Box,
        transform: Mat4::from_scale_rotation_translation(Vec3::splat(0.5), Quat::IDENTITY, target),
        color: [0.8, 0.1, 0.1, 1.0],
    });
    // A second mesh, drawn with a non-zero first instance (WebGL2 emulates base instance).
    scene.meshes.push(MeshInstance {
        shape: Shape::Sphere,
        transform: Mat4::from_scale_rotation_translation(Vec3::splat(0.15), Quat::IDENTITY, SPHERE),
        color: [0.1, 0.2, 0.9, 1.0],
    });
    scene.wire_boxes.push(WireBox {
        transform: Mat4::from_scale_rotation_translation(Vec3::splat(0.9), Quat::IDENTITY, target),
        color: [0.1, 0.9, 0.2, 1.0],
    });
    scene
}

fn assert_scene_pixels(image: &Image) {
    let (sphere, _) = scene(1.0)
        .camera
        .project(SPHERE, SIZE as f32, SIZE as f32)
        .unwrap();
    let [r, g, b, _] = image
        .pixel(sphere.x as u32, sphere.y as u32)
        .unwrap()
        .map(i32::from);
    assert!(
        b > 100 && b > r + 60 && b > g + 40,
        "sphere pixel is {:?}",
        [r, g, b]
    );
    let [r, g, b, a] = image.pixel(SIZE / 2, SIZE / 2).unwrap().map(i32::from);
    assert!(
        r > 100 && r > 2 * g && r > 2 * b && a == 255,
        "centre is {:?}",
        [r, g, b, a]
    );
    let corner = image.pixel(0, 0).unwrap();
    let clear = CLEAR.map(|c| (c * 255.0).round() as u8);
    assert!(
        corner.iter().zip(clear).all(|(x, y)| x.abs_diff(y) <= 1),
        "corner is {corner:?}, clear colour {clear:?}"
    );
    let green = image
        .rgba
        .chunks_exact(4)
        .filter(|p| p[1] > 80 && p[1] > p[0].saturating_add(40) && p[1] > p[2].saturating_add(40))
        .count();
    assert!(green > 20, "only {green} green (wire box) pixels");
}

#[wasm_bindgen_test]
async fn webgl2_renders_a_scene_and_reads_it_back() {
    let document = web_sys::window().unwrap().document().unwrap();
    let canvas: web_sys::HtmlCanvasElement = document
        .create_element("canvas")
        .unwrap()
        .dyn_into()
        .unwrap();
    canvas.set_width(SIZE);
    canvas.set_height(SIZE);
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
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                .using_resolution(adapter.limits()),
            ..Default::default()
        })
        .await
        .unwrap();

    // 1. Offscreen, read back asynchronously.
    let sample_count = pick_sample_count(&adapter, OFFSCREEN_FORMAT);
    console_log!(
        "adapter {:?}, backend {:?}, driver {:?}; {} samples",
        info.name,
        info.backend,
        info.driver,
        sample_count
    );
    assert_eq!(info.backend, wgpu::Backend::Gl);
    let mut renderer = Renderer::new(&device, OFFSCREEN_FORMAT, sample_count).unwrap();
    let image = render_offscreen(&device, &queue, &mut renderer, &scene(1.0), SIZE, SIZE)
        .unwrap()
        .read(&device)
        .await
        .unwrap();
    assert_eq!(image.rgba.len(), (SIZE * SIZE * 4) as usize);
    assert_scene_pixels(&image);

    // 2. The same scene into the canvas, through the sRGB view of the surface format.
    let mut config = surface.get_default_config(&adapter, SIZE, SIZE).unwrap();
    let view_format = config.format.add_srgb_suffix();
    console_log!(
        "canvas format {:?}, rendering through {view_format:?}",
        config.format
    );
    if view_format != config.format {
        config.view_formats.push(view_format);
    }
    surface.configure(&device, &config);
    let mut canvas_renderer = Renderer::new(
        &device,
        view_format,
        pick_sample_count(&adapter, view_format),
    )
    .unwrap();
    let frame = match surface.get_current_texture() {
        wgpu::CurrentSurfaceTexture::Success(frame)
        | wgpu::CurrentSurfaceTexture::Suboptimal(frame) => frame,
        other => panic!("no canvas texture: {other:?}"),
    };
    let view = frame.texture.create_view(&wgpu::TextureViewDescriptor {
        format: Some(view_format),
        ..Default::default()
    });
    canvas_renderer.prepare(&device, &queue, &scene(1.0), (SIZE, SIZE));
    let mut encoder = device.create_command_encoder(&Default::default());
    canvas_renderer.render(&mut encoder, &view).unwrap();
    queue.submit([encoder.finish()]);
    queue.present(frame);
}

/// WebGPU, where the browser offers it (Chromium needs `--enable-unsafe-webgpu` and SwiftShader
/// Vulkan, see `webdriver.json`); prints SKIPPED and passes where it does not, unless the test
/// was built with `REACHLAB_REQUIRE_WEBGPU=1` in the environment.
#[wasm_bindgen_test]
async fn webgpu_renders_a_scene_and_reads_it_back() {
    let require = option_env!("REACHLAB_REQUIRE_WEBGPU") == Some("1");
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::BROWSER_WEBGPU,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    let adapter = match instance.request_adapter(&Default::default()).await {
        Ok(adapter) => adapter,
        Err(e) if require => panic!("no WebGPU adapter: {e}"),
        Err(e) => {
            console_log!(
                "SKIPPED webgpu_renders_a_scene_and_reads_it_back: no WebGPU adapter ({e})"
            );
            return;
        }
    };
    let info = adapter.get_info();
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                .using_resolution(adapter.limits()),
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!(info.backend, wgpu::Backend::BrowserWebGpu);
    // Both an sRGB target and a plain one (the shader encodes): the same pixels.
    let mut images = Vec::new();
    for format in [OFFSCREEN_FORMAT, wgpu::TextureFormat::Bgra8Unorm] {
        let sample_count = pick_sample_count(&adapter, format);
        console_log!(
            "adapter {:?}, backend {:?}; {format:?}, {sample_count} samples",
            info.name,
            info.backend
        );
        let mut renderer = Renderer::new(&device, format, sample_count).unwrap();
        let image = render_offscreen(&device, &queue, &mut renderer, &scene(1.0), SIZE, SIZE)
            .unwrap()
            .read(&device)
            .await
            .unwrap();
        assert_scene_pixels(&image);
        images.push(image);
    }
    let centre = |image: &Image| image.pixel(SIZE / 2, SIZE / 2).unwrap();
    let (a, b) = (centre(&images[0]), centre(&images[1]));
    assert!(
        a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= 2),
        "{a:?} vs {b:?}"
    );
}
