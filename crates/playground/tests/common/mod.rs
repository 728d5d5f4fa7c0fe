//! Pixel checks shared by the native offscreen test and the browser test.
#![allow(dead_code, reason = "each test file uses part of it")]

use playground::{Playground, ViewOptions};
use render::{Image, Scene};

/// Side of the square test images.
pub const SIZE: u32 = 256;

/// The UR3 at its E1 home joints, with the target at the centre of its target box.
pub fn ur3_at_home() -> Playground {
    let mut playground = Playground::new("ur3").unwrap();
    let home = playground.env().home.clone();
    playground.set_joints(&home).unwrap();
    playground
}

/// The playground's scene with and without the robot's visuals.
pub fn scenes(playground: &mut Playground) -> (Scene, Scene) {
    let options = playground.options();
    let with = playground.scene(1.0);
    playground.set_options(ViewOptions {
        robot: false,
        ..options
    });
    let without = playground.scene(1.0);
    playground.set_options(options);
    (with, without)
}

fn count(image: &Image, predicate: impl Fn([i32; 4]) -> bool) -> usize {
    image
        .rgba
        .chunks_exact(4)
        .filter(|p| predicate([p[0], p[1], p[2], p[3]].map(i32::from)))
        .count()
}

/// The UR3's joint housings are blue (`0.20 0.45 0.70` in its URDF).
fn bluish([r, g, b, _]: [i32; 4]) -> bool {
    b > 90 && b > r + 50 && b > g + 15
}

/// The search box's yellow.
fn yellowish([r, g, b, _]: [i32; 4]) -> bool {
    r > 150 && g > 120 && b < 90
}

/// The target box's green.
fn greenish([r, g, b, _]: [i32; 4]) -> bool {
    g > 120 && g > r + 50 && g > b + 40
}

/// Checks a render of the UR3 scene against the same scene without the robot: the background
/// in the corner, the robot covering a good part of the image (with its blue joint housings),
/// the yellow search box and the green target box.
pub fn assert_ur3_scene(with: &Image, without: &Image) {
    assert_eq!((with.width, with.height), (SIZE, SIZE));
    let clear = playground::scene::BACKGROUND.map(|c| (c * 255.0).round() as u8);
    let corner = with.pixel(0, 0).unwrap();
    assert!(
        corner.iter().zip(clear).all(|(a, b)| a.abs_diff(b) <= 2),
        "corner {corner:?}, background {clear:?}"
    );
    let changed = with
        .rgba
        .chunks_exact(4)
        .zip(without.rgba.chunks_exact(4))
        .filter(|(a, b)| a.iter().zip(b.iter()).any(|(x, y)| x.abs_diff(*y) > 24))
        .count();
    let total = (SIZE * SIZE) as usize;
    assert!(
        changed > total / 50,
        "the robot covers only {changed} of {total} pixels"
    );
    let blue = count(with, bluish) - count(without, bluish).min(count(with, bluish));
    assert!(blue > 100, "only {blue} blue joint-housing pixels");
    let yellow = count(with, yellowish);
    let green = count(with, greenish);
    assert!(yellow > 50, "only {yellow} yellow (search box) pixels");
    assert!(green > 30, "only {green} green (target box) pixels");
    eprintln!(
        "robot covers {changed} px ({blue} blue), search box {yellow} px, target box {green} px"
    );
}
