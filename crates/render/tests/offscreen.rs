//! Renders small scenes offscreen on whatever adapter exists (Mesa's lavapipe on a machine
//! without a GPU) and checks pixels.
//!
//! Without any adapter the tests print `SKIPPED` and pass, unless `REACHLAB_REQUIRE_ADAPTER=1`.
#![cfg(not(target_arch = "wasm32"))]
#![allow(
    clippy::unwrap_used,
    reason = "test helpers: a failed unwrap is a failed test"
)]

use render::glam::{Mat4, Vec3};
use render::headless::Headless;
use render::wgpu;
use render::{CameraMatrices, Grid, Image, MeshInstance, Scene, Shape, WireBox};

const SIZE: u32 = 256;
const CLEAR: [f32; 4] = [0.1, 0.2, 0.3, 1.0];
const RED: [f32; 4] = [0.8, 0.1, 0.1, 1.0];
const BLUE: [f32; 4] = [0.1, 0.2, 0.9, 1.0];
const GREEN: [f32; 4] = [0.1, 0.9, 0.2, 1.0];
const EYE: Vec3 = Vec3::new(2.5, 0.0, 1.2);
const TARGET: Vec3 = Vec3::new(0.0, 0.0, 0.25);

fn gpu(test: &str) -> Option<Headless> {
    match Headless::new() {
        Ok(gpu) => {
            let info = gpu.adapter_info();
            println!(
                "{test}: adapter {:?} ({:?}, {:?}, driver {:?}), {} samples",
                info.name,
                info.backend,
                info.device_type,
                info.driver_info,
                gpu.renderer.sample_count()
            );
            Some(gpu)
        }
        Err(e) if std::env::var("REACHLAB_REQUIRE_ADAPTER").as_deref() == Ok("1") => {
            panic!("{test}: REACHLAB_REQUIRE_ADAPTER=1 but no adapter: {e}")
        }
        Err(e) => {
            println!("SKIPPED {test}: no graphics adapter ({e})");
            None
        }
    }
}

fn scene() -> Scene {
    let camera = CameraMatrices::look_at(EYE, TARGET, Vec3::Z, 45f32.to_radians(), 1.0, 0.05, 50.0);
    let mut scene = Scene::new(camera);
    scene.clear_color = CLEAR;
    scene
}

fn cube(center: Vec3, size: f32, color: [f32; 4]) -> MeshInstance {
    MeshInstance {
        shape: Shape::Box,
        transform: Mat4::from_scale_rotation_translation(
            Vec3::splat(size),
            Default::default(),
            center,
        ),
        color,
    }
}

fn centre(image: &Image) -> [u8; 4] {
    image.pixel(SIZE / 2, SIZE / 2).unwrap()
}

fn close(a: [u8; 4], b: [u8; 4], tolerance: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tolerance)
}

fn srgb_bytes(c: [f32; 4]) -> [u8; 4] {
    c.map(|x| (x * 255.0).round() as u8)
}

fn reddish(p: [u8; 4]) -> bool {
    let [r, g, b, _] = p.map(i32::from);
    r > 100 && r > 2 * g && r > 2 * b
}

fn bluish(p: [u8; 4]) -> bool {
    let [r, g, b, _] = p.map(i32::from);
    b > 100 && b > r + 60 && b > g + 40
}

fn greenish(p: [u8; 4]) -> bool {
    let [r, g, b, _] = p.map(i32::from);
    g > 80 && g > r + 40 && g > b + 40
}

/// Pixel where the world point lands (rounded down to the pixel that contains it).
fn pixel_of(scene: &Scene, world: Vec3) -> (u32, u32) {
    let (p, _) = scene
        .camera
        .project(world, SIZE as f32, SIZE as f32)
        .unwrap();
    (p.x as u32, p.y as u32)
}

#[test]
fn red_box_in_front_of_grid_with_green_wire_box() {
    let Some(mut gpu) = gpu("red_box_in_front_of_grid_with_green_wire_box") else {
        return;
    };
    let mut scene = scene();
    scene.grid = Some(Grid {
        half_size: 2.0,
        spacing: 0.25,
        color: [0.9, 0.9, 0.9, 1.0],
    });
    scene.meshes.push(cube(TARGET, 0.5, RED));
    scene.wire_boxes.push(WireBox {
        transform: Mat4::from_scale_rotation_translation(
            Vec3::new(1.2, 1.2, 0.9),
            Default::default(),
            Vec3::new(0.0, 0.0, 0.45),
        ),
        color: GREEN,
    });
    let image = gpu.render(&scene, SIZE, SIZE).unwrap();
    assert_eq!(
        (image.width, image.height, image.rgba.len()),
        (SIZE, SIZE, (SIZE * SIZE * 4) as usize)
    );

    // The centre ray hits the box's +x face.
    let side = centre(&image);
    assert!(reddish(side), "centre pixel {side:?} is not red");
    // Lit: the top face (facing the light more) is brighter than the side, both are red, and
    // neither is the flat colour.
    let (x, y) = pixel_of(
        &scene,
        TARGET + Vec3::new(0.0, 0.0, 0.25) + Vec3::new(0.05, 0.0, 0.0),
    );
    let top = image.pixel(x, y).unwrap();
    assert!(reddish(top), "top face pixel {top:?} is not red");
    assert!(
        i32::from(top[0]) > i32::from(side[0]) + 10,
        "top {top:?} should be brighter than side {side:?}"
    );
    assert_ne!(side, srgb_bytes(RED));

    // The top corners see the sky: exactly the clear colour.
    for (x, y) in [(0, 0), (SIZE - 1, 0)] {
        let p = image.pixel(x, y).unwrap();
        assert!(
            close(p, srgb_bytes(CLEAR), 1),
            "corner {x},{y} is {p:?}, not the clear colour"
        );
    }

    // The wire box's edges are green somewhere.
    let green = image
        .rgba
        .chunks_exact(4)
        .filter(|p| greenish([p[0], p[1], p[2], p[3]]))
        .count();
    assert!(green > 100, "only {green} green pixels");

    // The grid shows below the horizon, away from the box: some light-grey pixels.
    let grey = image
        .rgba
        .chunks_exact(4)
        .filter(|p| p[0] > 120 && p[0].abs_diff(p[1]) < 12 && p[1].abs_diff(p[2]) < 12)
        .count();
    assert!(grey > 100, "only {grey} grid pixels");
}

#[test]
fn depth_test_nearer_object_occludes_farther_one_in_any_order() {
    let Some(mut gpu) = gpu("depth_test_nearer_object_occludes_farther_one_in_any_order") else {
        return;
    };
    // A small blue cube halfway between the eye and the red box, on the centre ray.
    let near = cube(EYE.lerp(TARGET, 0.5), 0.12, BLUE);
    let far = cube(TARGET, 0.5, RED);
    for (order, meshes) in [
        ("near first", vec![near, far]),
        ("far first", vec![far, near]),
    ] {
        let mut scene = scene();
        scene.meshes = meshes;
        let image = gpu.render(&scene, SIZE, SIZE).unwrap();
        let p = centre(&image);
        assert!(
            bluish(p),
            "{order}: centre pixel {p:?} is not the nearer, blue cube"
        );
        // Beside the small cube the red box still shows.
        let (x, y) = pixel_of(&scene, TARGET + Vec3::new(0.25, 0.21, 0.0));
        let beside = image.pixel(x, y).unwrap();
        assert!(
            reddish(beside),
            "{order}: pixel beside the blue cube {beside:?} is not red"
        );
    }
}

#[test]
fn overlays_show_through_the_scene_and_hide_each_other() {
    let Some(mut gpu) = gpu("overlays_show_through_the_scene_and_hide_each_other") else {
        return;
    };
    // A green cube hidden inside the red box, and a blue one behind the box: as overlays both
    // show through the box, and the nearer (green) one hides the farther one.
    let inside = cube(TARGET, 0.2, GREEN);
    let behind = cube(TARGET - (EYE - TARGET).normalize() * 0.6, 0.35, BLUE);
    let mut scene = scene();
    scene.meshes.push(cube(TARGET, 0.5, RED));
    scene.meshes.push(inside);
    assert!(reddish(centre(&gpu.render(&scene, SIZE, SIZE).unwrap())));
    scene.meshes.pop();
    for overlays in [vec![inside, behind], vec![behind, inside]] {
        scene.overlays = overlays;
        let image = gpu.render(&scene, SIZE, SIZE).unwrap();
        let p = centre(&image);
        assert!(greenish(p), "centre {p:?} is not the green overlay");
        // Beside the green cube, the blue one (larger on screen) shows through the red box.
        let (x, y) = pixel_of(&scene, TARGET + Vec3::new(0.0, 0.14, 0.0));
        let beside = image.pixel(x, y).unwrap();
        assert!(
            bluish(beside),
            "beside the green cube {beside:?} is not blue"
        );
    }
    scene.clear_objects();
    assert!(scene.overlays.is_empty());
}

#[test]
fn translucent_mesh_blends_over_opaque_one() {
    let Some(mut gpu) = gpu("translucent_mesh_blends_over_opaque_one") else {
        return;
    };
    let mut scene = scene();
    scene.meshes.push(cube(TARGET, 0.5, RED));
    let opaque = centre(&gpu.render(&scene, SIZE, SIZE).unwrap());
    // A translucent sphere in front, listed first: still drawn after the opaque box.
    scene.meshes.insert(
        0,
        MeshInstance {
            shape: Shape::Sphere,
            transform: Mat4::from_scale_rotation_translation(
                Vec3::splat(0.15),
                Default::default(),
                EYE.lerp(TARGET, 0.5),
            ),
            color: [0.1, 0.2, 1.0, 0.5],
        },
    );
    let blended = centre(&gpu.render(&scene, SIZE, SIZE).unwrap());
    assert!(
        i32::from(blended[2]) > i32::from(opaque[2]) + 40,
        "{blended:?} vs {opaque:?}: no blue mixed in"
    );
    assert!(
        blended[0] > 40,
        "{blended:?}: the red box does not show through"
    );
}

#[test]
fn resizing_and_capsules() {
    let Some(mut gpu) = gpu("resizing_and_capsules") else {
        return;
    };
    let mut scene = scene();
    scene.meshes.push(MeshInstance {
        shape: Shape::Capsule {
            radius: 0.2,
            half_length: 0.2,
        },
        transform: Mat4::from_translation(TARGET),
        color: GREEN,
    });
    for (w, h) in [(64, 48), (130, 77), (64, 48)] {
        let aspect = w as f32 / h as f32;
        scene.camera = CameraMatrices::look_at(EYE, TARGET, Vec3::Z, 0.8, aspect, 0.05, 50.0);
        let image = gpu.render(&scene, w, h).unwrap();
        assert_eq!((image.width, image.height), (w, h));
        let p = image.pixel(w / 2, h / 2).unwrap();
        assert!(
            greenish(p),
            "{w}x{h}: centre {p:?} is not the green capsule"
        );
        assert!(close(image.pixel(0, 0).unwrap(), srgb_bytes(CLEAR), 1));
    }
    assert_eq!(gpu.renderer.target_size(), Some((64, 48)));
    assert_eq!(gpu.renderer.cached_mesh_count(), 1);
}

#[test]
fn non_srgb_targets_match_srgb_ones() {
    let Some(mut gpu) = gpu("non_srgb_targets_match_srgb_ones") else {
        return;
    };
    let mut scene = scene();
    scene.meshes.push(cube(TARGET, 0.5, RED));
    let reference = gpu.render(&scene, SIZE, SIZE).unwrap();
    for format in [
        wgpu::TextureFormat::Rgba8Unorm,
        wgpu::TextureFormat::Bgra8Unorm,
        wgpu::TextureFormat::Bgra8UnormSrgb,
    ] {
        let samples = render::pick_sample_count(&gpu.adapter, format);
        let mut renderer = render::Renderer::new(&gpu.device, format, samples).unwrap();
        let image = render::offscreen::render_offscreen(
            &gpu.device,
            &gpu.queue,
            &mut renderer,
            &scene,
            SIZE,
            SIZE,
        )
        .unwrap()
        .wait(&gpu.device)
        .unwrap();
        for (x, y) in [(SIZE / 2, SIZE / 2), (0, 0), (SIZE / 2, SIZE - 1)] {
            let (a, b) = (reference.pixel(x, y).unwrap(), image.pixel(x, y).unwrap());
            assert!(
                close(a, b, 2),
                "{format:?} at {x},{y}: {b:?}, sRGB target gave {a:?}"
            );
        }
    }
}

#[test]
fn misuse_is_reported_not_panicked() {
    let Some(gpu) = gpu("misuse_is_reported_not_panicked") else {
        return;
    };
    use render::{RenderError, Renderer, wgpu};
    let format = render::OFFSCREEN_FORMAT;
    assert!(matches!(
        Renderer::new(&gpu.device, format, 3),
        Err(RenderError::InvalidSampleCount(3))
    ));
    assert!(matches!(
        Renderer::new(&gpu.device, wgpu::TextureFormat::Depth32Float, 1),
        Err(RenderError::UnsupportedTargetFormat(_))
    ));
    let mut renderer = Renderer::new(&gpu.device, format, 1).unwrap();
    let target = render::offscreen::OffscreenTarget::new(&gpu.device, format, 32, 32);
    let mut encoder = gpu.device.create_command_encoder(&Default::default());
    assert!(matches!(
        renderer.render(&mut encoder, &target.view),
        Err(RenderError::NotPrepared)
    ));
    renderer.prepare(&gpu.device, &gpu.queue, &scene(), (16, 16));
    assert!(matches!(
        renderer.render(&mut encoder, &target.view),
        Err(RenderError::TargetSizeMismatch {
            prepared: (16, 16),
            target: (32, 32)
        })
    ));
    let mut float = Renderer::new(&gpu.device, wgpu::TextureFormat::Rgba16Float, 1).unwrap();
    assert!(matches!(
        render::offscreen::render_offscreen(&gpu.device, &gpu.queue, &mut float, &scene(), 8, 8),
        Err(RenderError::UnreadableFormat(_))
    ));
}
