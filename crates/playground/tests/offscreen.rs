//! The playground's scene rendered natively offscreen (Mesa's lavapipe on a machine without a
//! GPU): the UR3 at home, checked pixel by pixel.
//!
//! Without any adapter the test prints `SKIPPED` and passes, unless `REACHLAB_REQUIRE_ADAPTER=1`
//! (`cargo xtask test` sets it after installing lavapipe).
#![cfg(not(target_arch = "wasm32"))]
#![allow(
    clippy::unwrap_used,
    reason = "test helpers: a failed unwrap is a failed test"
)]

mod common;

use render::headless::Headless;

#[test]
fn ur3_at_home_renders_offscreen() {
    let mut gpu = match Headless::new() {
        Ok(gpu) => gpu,
        Err(e) if std::env::var("REACHLAB_REQUIRE_ADAPTER").as_deref() == Ok("1") => {
            panic!("REACHLAB_REQUIRE_ADAPTER=1 but no adapter: {e}")
        }
        Err(e) => {
            println!("SKIPPED ur3_at_home_renders_offscreen: no graphics adapter ({e})");
            return;
        }
    };
    let info = gpu.adapter_info();
    println!(
        "adapter {:?} ({:?}), {} samples",
        info.name,
        info.backend,
        gpu.renderer.sample_count()
    );
    let mut playground = common::ur3_at_home();
    let (with, without) = common::scenes(&mut playground);
    let image = gpu.render(&with, common::SIZE, common::SIZE).unwrap();
    let bare = gpu.render(&without, common::SIZE, common::SIZE).unwrap();
    common::assert_ur3_scene(&image, &bare);
}
