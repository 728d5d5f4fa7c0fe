//! The [`Scene`] of one frame, built from the playground's state.
//!
//! | object | drawn as | colour |
//! |---|---|---|
//! | robot (procedural: joint housings, links, base; see [`crate::look`]) | lit meshes placed by FK | the maker's colours |
//! | search box (where the tool may go) | wire box | yellow, as in the paper's Figure 5 |
//! | target box (where the paper draws targets) | wire box | green, as in Figure 5 |
//! | target | sphere with three axis arrows, drawn on top (overlays: grabbable inside the robot) | magenta; orange when unreachable |
//! | requested target, when clamped | translucent sphere and a line to the clamped point | magenta |
//! | tool | a small x/y/z triad and a line to the target | red/green/blue, white |
//! | colliders (on demand) | wire boxes of the OBBs, placed by FK | cyan |
//! | E2 / E3 obstacle (when the environment has one) | sphere, its test box and three axis arrows | red, as in Figure 5 |
//! | E3's obstacle region (where training drew the obstacle's centre) | wire box | dim red |
//! | planned tool path (Policy mode) | a line through every step's tool position, a dot per step; dim where already played | cyan when it reaches the target, red otherwise |
//! | RRT-Connect's tool path (Compare) | a line through the tool's positions along the path, a dot per waypoint; dim where already played | violet |
//! | success map (on demand) | a tile per planned target of the slice | by outcome and steps ([`MapPoint::color`](crate::map::MapPoint::color)) |
//!
//! Conversions from the `f64` kinematics happen here and nowhere else ([`affine_to_mat4`]).

use std::sync::Arc;

use eval::Outcome;
use glam::{DAffine3, DMat4, DVec3, Mat4, Quat, Vec3};
use kinematics::{Frames, Geometry, Robot, Visual};
use render::mesh::MeshData;
use render::{CameraMatrices, Color, Grid, Line, MeshId, MeshInstance, Scene, Shape, WireBox};
use robots::{Aabb, EnvSpec};

use crate::drag::{AXES, Handle, Handles, Part};
use crate::follow::FollowVerdict;
use crate::map::SuccessMap;

/// Background: a dark slate, so the yellow and green wireframes stand out.
pub const BACKGROUND: Color = [0.12, 0.13, 0.15, 1.0];
/// Ground grid.
pub const GRID: Color = [0.30, 0.32, 0.35, 1.0];
/// The search box (the paper's yellow wireframe).
pub const SEARCH_BOX: Color = [1.0, 0.84, 0.0, 1.0];
/// The target box (the paper's green wireframe).
pub const TARGET_BOX: Color = [0.15, 0.85, 0.25, 1.0];
/// The target sphere (not red: red is the paper's obstacle).
pub const TARGET: Color = [0.93, 0.22, 0.78, 1.0];
/// The target sphere when the verdict is unreachable.
pub const TARGET_UNREACHABLE: Color = [1.0, 0.45, 0.08, 1.0];
/// The requested (unclamped) target, when it lies outside the search box.
pub const REQUESTED: Color = [0.93, 0.22, 0.78, 0.35];
/// Collider boxes.
pub const COLLIDER: Color = [0.2, 0.85, 1.0, 1.0];
/// The E2 obstacle (the paper's red sphere).
pub const OBSTACLE: Color = [0.9, 0.12, 0.12, 1.0];
/// The region E3 draws the obstacle's centre from (where its policies have seen it).
pub const OBSTACLE_REGION: Color = [0.9, 0.12, 0.12, 0.35];
/// The x, y and z arrows and triad lines.
pub const AXIS_COLORS: [Color; 3] = [
    [0.92, 0.25, 0.22, 1.0],
    [0.35, 0.85, 0.3, 1.0],
    [0.3, 0.5, 1.0, 1.0],
];
/// A hovered or grabbed handle.
pub const HIGHLIGHT: Color = [1.0, 0.97, 0.55, 1.0];
/// The line from the tool to the target.
pub const TOOL_TO_TARGET: Color = [0.92, 0.92, 0.92, 0.8];
/// Visuals without a URDF material.
pub const DEFAULT_VISUAL: Color = [0.7, 0.72, 0.75, 1.0];
/// A planned path that reaches the target.
pub const PATH_REACHED: Color = [0.25, 0.9, 1.0, 1.0];
/// A planned path that ends otherwise (collision, leaving the box, out of steps).
pub const PATH_FAILED: Color = [1.0, 0.32, 0.28, 1.0];
/// RRT-Connect's path (Compare): neither the policy's cyan nor any region's colour.
pub const PATH_PLANNER: Color = [0.68, 0.45, 1.0, 1.0];
/// How much of a path's colour its played part keeps.
const PLAYED_ALPHA: f32 = 0.35;

/// The plan to draw: its tool path, how it ends and how much of it was played.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanMarks {
    /// Tool positions from the start through every step.
    pub path: Vec<[f32; 3]>,
    /// How it ends.
    pub outcome: Outcome,
    /// Steps already played.
    pub done: usize,
}

/// The classical planner's path to draw (Compare).
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerMarks {
    /// The tool's positions along the path.
    pub path: Vec<[f32; 3]>,
    /// The tool at each waypoint.
    pub waypoints: Vec<[f32; 3]>,
    /// How far it has played (0 ..= 1), while it plays.
    pub played: Option<f64>,
}

/// What the page shows besides the scene's fixed parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ViewOptions {
    /// Draw the robot's visual geometry.
    pub robot: bool,
    /// Draw the colliders' oriented boxes.
    pub colliders: bool,
}

impl Default for ViewOptions {
    /// The robot without its colliders.
    fn default() -> Self {
        Self {
            robot: true,
            colliders: false,
        }
    }
}

/// Everything one frame is built from.
#[derive(Clone, Debug)]
pub struct SceneView<'a> {
    /// The robot.
    pub robot: &'a Robot,
    /// Its id (its maker's colours).
    pub robot_id: &'a str,
    /// Its frames at the current joints.
    pub frames: &'a Frames,
    /// The environment: search box, target box, obstacle.
    pub env: &'a EnvSpec,
    /// The target (its clamped position) and its handles.
    pub handles: Handles,
    /// The obstacle's handles (E2).
    pub obstacle_handles: Option<Handles>,
    /// The target as requested, before clamping.
    pub requested: DVec3,
    /// The IK verdict (colours the target).
    pub verdict: FollowVerdict,
    /// The handle under the pointer or being dragged.
    pub highlighted: Option<Handle>,
    /// What to show.
    pub options: ViewOptions,
    /// The ground grid.
    pub grid: Grid,
    /// The camera.
    pub camera: CameraMatrices,
    /// The plan (Policy mode).
    pub plan: Option<PlanMarks>,
    /// RRT-Connect's path (Compare).
    pub planner: Option<PlannerMarks>,
    /// The success map, as far as it is computed.
    pub map: Option<&'a SuccessMap>,
    /// A triangle mesh per URDF visual, where one was read (a dropped robot's link meshes):
    /// when any is there the robot is drawn from its URDF visuals ([`urdf_visuals`]), else
    /// with [`crate::look`]'s procedural look.
    pub visual_meshes: &'a [VisualMesh],
}

/// A URDF visual's triangle mesh, for the renderer ([`render::Shape::Custom`]); `None`: the
/// visual is a primitive, or its mesh was not read.
pub type VisualMesh = Option<(MeshId, Arc<MeshData>)>;

/// The robot drawn from its URDF visuals: primitives as [`robot_meshes`] draws them, meshes
/// from `meshes` (one per visual), the meshes' data added to the scene.
pub fn urdf_visuals(robot: &Robot, frames: &Frames, meshes: &[VisualMesh], scene: &mut Scene) {
    robot_meshes(robot, frames, &mut scene.meshes);
    for (visual, mesh) in robot.visuals().iter().zip(meshes) {
        let (Some((id, data)), Geometry::Mesh { scale, .. }) = (mesh, &visual.geometry) else {
            continue;
        };
        let Some((pose, color)) = placed(visual, frames) else {
            continue;
        };
        scene.meshes.push(MeshInstance {
            shape: Shape::Custom(*id),
            transform: affine_to_mat4(&pose) * Mat4::from_scale(scale.as_vec3()),
            color,
        });
        if !scene.custom_meshes.iter().any(|(i, _)| i == id) {
            scene.custom_meshes.push((*id, Arc::clone(data)));
        }
    }
}

/// Builds the frame's scene.
pub fn build(view: &SceneView<'_>) -> Scene {
    let mut scene = Scene::new(view.camera);
    scene.clear_color = BACKGROUND;
    scene.grid = Some(view.grid);
    if view.options.robot {
        if view.visual_meshes.iter().any(Option::is_some) {
            urdf_visuals(view.robot, view.frames, view.visual_meshes, &mut scene);
        } else {
            crate::look::robot_meshes(view.robot, view.robot_id, view.frames, &mut scene.meshes);
        }
    }
    if view.options.colliders {
        collider_boxes(view.robot, view.frames, COLLIDER, &mut scene.wire_boxes);
    }
    scene
        .wire_boxes
        .push(region_box(&view.env.search_box, SEARCH_BOX));
    scene
        .wire_boxes
        .push(region_box(&view.env.target_box, TARGET_BOX));
    if let Some(rule) = &view.env.random_obstacle {
        scene
            .wire_boxes
            .push(region_box(&rule.region, OBSTACLE_REGION));
    }
    if let Some(obstacle) = &view.env.obstacle {
        scene.meshes.push(MeshInstance {
            shape: Shape::Sphere,
            transform: Mat4::from_scale_rotation_translation(
                Vec3::splat(obstacle.radius as f32),
                Quat::IDENTITY,
                obstacle.centre.as_vec3(),
            ),
            color: OBSTACLE,
        });
        scene
            .wire_boxes
            .push(region_box(&obstacle.aabb(), OBSTACLE));
    }
    if let Some(handles) = &view.obstacle_handles {
        arrows(view, handles, &mut scene.overlays);
    }
    if let Some(plan) = &view.plan {
        plan_marks(plan, view.handles.radius, &mut scene);
    }
    if let Some(planner) = &view.planner {
        planner_marks(planner, view.handles.radius, &mut scene);
    }
    if let Some(map) = view.map {
        map_tiles(map, &mut scene.meshes);
    }
    target_marks(view, &mut scene);
    tool_marks(view, &mut scene.lines);
    scene
}

/// The planned path: a line through the tool positions and a dot at each step, dim where
/// played; a larger dot where a failed plan ends.
fn plan_marks(plan: &PlanMarks, handle_radius: f32, scene: &mut Scene) {
    let color = if plan.outcome == Outcome::Reached {
        PATH_REACHED
    } else {
        PATH_FAILED
    };
    let dim = [color[0], color[1], color[2], PLAYED_ALPHA];
    let points: Vec<Vec3> = plan.path.iter().map(|p| Vec3::from_array(*p)).collect();
    for (k, pair) in points.windows(2).enumerate() {
        scene.lines.push(Line {
            a: pair[0],
            b: pair[1],
            color: if k < plan.done { dim } else { color },
        });
    }
    for (k, p) in points.iter().enumerate().skip(1) {
        let last = k + 1 == points.len();
        let r = if last && plan.outcome != Outcome::Reached {
            0.6 * handle_radius
        } else {
            0.35 * handle_radius
        };
        scene.meshes.push(MeshInstance {
            shape: Shape::Sphere,
            transform: Mat4::from_scale_rotation_translation(Vec3::splat(r), Quat::IDENTITY, *p),
            color: if k <= plan.done { dim } else { color },
        });
    }
}

/// The planner's path: a line through the tool's positions and a dot at each inner waypoint
/// (the ends are the robot's start and the target), dim where played.
fn planner_marks(marks: &PlannerMarks, handle_radius: f32, scene: &mut Scene) {
    let color = PATH_PLANNER;
    let dim = [color[0], color[1], color[2], PLAYED_ALPHA];
    let segments = marks.path.len().saturating_sub(1);
    let played = marks
        .played
        .map_or(0, |f| (f * segments as f64).floor() as usize);
    for (k, pair) in marks.path.windows(2).enumerate() {
        scene.lines.push(Line {
            a: Vec3::from_array(pair[0]),
            b: Vec3::from_array(pair[1]),
            color: if k < played { dim } else { color },
        });
    }
    let inner = marks.waypoints.len().saturating_sub(1);
    for p in marks.waypoints.iter().take(inner).skip(1) {
        scene.meshes.push(MeshInstance {
            shape: Shape::Sphere,
            transform: Mat4::from_scale_rotation_translation(
                Vec3::splat(0.3 * handle_radius),
                Quat::IDENTITY,
                Vec3::from_array(*p),
            ),
            color,
        });
    }
}

/// One flat tile per planned point of the success map.
fn map_tiles(map: &SuccessMap, out: &mut Vec<MeshInstance>) {
    let (sx, sy) = map.spacing();
    let size = Vec3::new(
        (0.85 * sx).max(0.002) as f32,
        (0.85 * sy).max(0.002) as f32,
        0.002,
    );
    for point in map.points() {
        out.push(MeshInstance {
            shape: Shape::Box,
            transform: Mat4::from_scale_rotation_translation(
                size,
                Quat::IDENTITY,
                point.target.as_vec3(),
            ),
            color: point.color(),
        });
    }
}

/// `f64` pose → `f32` matrix for the renderer.
pub fn affine_to_mat4(pose: &DAffine3) -> Mat4 {
    DMat4::from(*pose).as_mat4()
}

/// The renderer's unit shape for a URDF geometry and the scale that sizes it (see
/// [`render::Shape`]); `None` for meshes, which the playground does not draw.
pub fn shape_of(geometry: &Geometry) -> Option<(Shape, Vec3)> {
    match geometry {
        Geometry::Box { size } => Some((Shape::Box, size.as_vec3())),
        Geometry::Cylinder { radius, length } => Some((
            Shape::Cylinder,
            Vec3::new(*radius as f32, *radius as f32, *length as f32),
        )),
        Geometry::Sphere { radius } => Some((Shape::Sphere, Vec3::splat(*radius as f32))),
        Geometry::Capsule { radius, length } => Some((
            Shape::Capsule {
                radius: *radius as f32,
                half_length: 0.5 * *length as f32,
            },
            Vec3::ONE,
        )),
        Geometry::Mesh { .. } => None,
    }
}

/// The size of the box that bounds a geometry, centred on its origin (`None` for meshes).
pub fn bounding_size(geometry: &Geometry) -> Option<DVec3> {
    match geometry {
        Geometry::Box { size } => Some(*size),
        Geometry::Cylinder { radius, length } => {
            Some(DVec3::new(2.0 * radius, 2.0 * radius, *length))
        }
        Geometry::Sphere { radius } => Some(DVec3::splat(2.0 * radius)),
        Geometry::Capsule { radius, length } => Some(DVec3::new(
            2.0 * radius,
            2.0 * radius,
            length + 2.0 * radius,
        )),
        Geometry::Mesh { .. } => None,
    }
}

/// Where `visual` is drawn (its frame in `frames`, then its offset) and in what colour (its
/// URDF colour, clamped, else [`DEFAULT_VISUAL`]); `None` when `frames` lacks its frame.
fn placed(visual: &Visual, frames: &Frames) -> Option<(DAffine3, Color)> {
    let pose = frames.get(visual.frame)? * visual.offset;
    let color = visual
        .rgba
        .map_or(DEFAULT_VISUAL, |c| c.map(|v| v.clamp(0.0, 1.0) as f32));
    Some((pose, color))
}

/// Appends one mesh per drawable visual of `robot`'s URDF, placed by `frames` (the URDF's
/// own look; the page draws [`crate::look`]'s instead). Visuals on a frame that `frames` lacks
/// (frames of another robot) are skipped.
pub fn robot_meshes(robot: &Robot, frames: &Frames, out: &mut Vec<MeshInstance>) {
    for visual in robot.visuals() {
        let Some((shape, scale)) = shape_of(&visual.geometry) else {
            continue;
        };
        let Some((pose, color)) = placed(visual, frames) else {
            continue;
        };
        out.push(MeshInstance {
            shape,
            transform: affine_to_mat4(&pose) * Mat4::from_scale(scale),
            color,
        });
    }
}

/// Appends one wire box per collider of `robot`, placed by `frames`: the oriented box itself
/// for box colliders, the bounding box for other shapes (colliders on a frame that `frames`
/// lacks are skipped).
pub fn collider_boxes(robot: &Robot, frames: &Frames, color: Color, out: &mut Vec<WireBox>) {
    for collider in robot.colliders() {
        let Some(size) = bounding_size(&collider.geometry) else {
            continue;
        };
        let Some(frame) = frames.get(collider.frame) else {
            continue;
        };
        let pose = frame * collider.offset;
        out.push(WireBox {
            transform: affine_to_mat4(&pose) * Mat4::from_scale(size.as_vec3()),
            color,
        });
    }
}

/// An axis-aligned box as a wire box.
pub fn region_box(aabb: &Aabb, color: Color) -> WireBox {
    WireBox {
        transform: Mat4::from_scale_rotation_translation(
            aabb.size().as_vec3(),
            Quat::IDENTITY,
            aabb.centre().as_vec3(),
        ),
        color,
    }
}

/// The world-space bounds of the robot's drawable visuals at `frames` (the corners of each
/// visual's bounding box), `None` when it has none.
pub fn robot_bounds(robot: &Robot, frames: &Frames) -> Option<Aabb> {
    let mut bounds: Option<Aabb> = None;
    for visual in robot.visuals() {
        let Some(size) = bounding_size(&visual.geometry) else {
            continue;
        };
        let Some(frame) = frames.get(visual.frame) else {
            continue;
        };
        let pose = frame * visual.offset;
        for i in 0..8 {
            let sign = DVec3::new(
                if i & 1 == 0 { -0.5 } else { 0.5 },
                if i & 2 == 0 { -0.5 } else { 0.5 },
                if i & 4 == 0 { -0.5 } else { 0.5 },
            );
            let p = pose.transform_point3(sign * size);
            bounds = Some(match bounds {
                Some(b) => Aabb {
                    min: b.min.min(p),
                    max: b.max.max(p),
                },
                None => Aabb { min: p, max: p },
            });
        }
    }
    bounds
}

fn handle_color(view: &SceneView<'_>, handles: &Handles, part: Part, normal: Color) -> Color {
    if view.highlighted == Some(handles.handle(part)) {
        HIGHLIGHT
    } else {
        normal
    }
}

/// The three axis arrows of `handles`, on top of everything.
fn arrows(view: &SceneView<'_>, handles: &Handles, overlays: &mut Vec<MeshInstance>) {
    for (axis, &axis_color) in AXIS_COLORS.iter().enumerate() {
        let color = handle_color(view, handles, Part::Axis(axis), axis_color);
        overlays.push(MeshInstance {
            shape: Shape::Cylinder,
            transform: handles.shaft_transform(axis),
            color,
        });
        overlays.push(MeshInstance {
            shape: Shape::Box,
            transform: handles.tip_transform(axis),
            color,
        });
    }
}

/// The target sphere, its arrows, and the requested point when it was clamped.
fn target_marks(view: &SceneView<'_>, scene: &mut Scene) {
    let handles = &view.handles;
    let sphere = if view.verdict == FollowVerdict::Unreachable {
        TARGET_UNREACHABLE
    } else {
        TARGET
    };
    // On top of everything: a reached target sits inside the tool's geometry.
    scene.overlays.push(MeshInstance {
        shape: Shape::Sphere,
        transform: Mat4::from_scale_rotation_translation(
            Vec3::splat(handles.radius),
            Quat::IDENTITY,
            handles.centre,
        ),
        color: handle_color(view, handles, Part::Sphere, sphere),
    });
    arrows(view, handles, &mut scene.overlays);
    let requested = view.requested.as_vec3();
    if requested.distance(handles.centre) > 1e-6 {
        scene.meshes.push(MeshInstance {
            shape: Shape::Sphere,
            transform: Mat4::from_scale_rotation_translation(
                Vec3::splat(handles.radius),
                Quat::IDENTITY,
                requested,
            ),
            color: REQUESTED,
        });
        scene.lines.push(Line {
            a: requested,
            b: handles.centre,
            color: TARGET_UNREACHABLE,
        });
    }
}

/// The tool frame's triad and the line from the tool to the target.
fn tool_marks(view: &SceneView<'_>, lines: &mut Vec<Line>) {
    let tool = affine_to_mat4(&view.frames.ee);
    let origin = tool.transform_point3(Vec3::ZERO);
    let length = 3.0 * view.handles.radius;
    for (axis, color) in AXES.iter().zip(AXIS_COLORS) {
        lines.push(Line {
            a: origin,
            b: origin + tool.transform_vector3(*axis).normalize_or_zero() * length,
            color,
        });
    }
    if origin.distance(view.handles.centre) > 1e-3 {
        lines.push(Line {
            a: origin,
            b: view.handles.centre,
            color: TOOL_TO_TARGET,
        });
    }
}

#[cfg(test)]
mod tests {
    use kinematics::FrameRef;
    use robots::EnvId;

    use super::*;
    use crate::drag::Subject;

    fn view_of<'a>(
        package: &'a robots::RobotPackage,
        env: &'a EnvSpec,
        frames: &'a Frames,
        options: ViewOptions,
    ) -> SceneView<'a> {
        SceneView {
            robot: &package.robot,
            robot_id: &package.spec.id,
            frames,
            env,
            handles: Handles {
                subject: Subject::Target,
                centre: env.target_box.centre().as_vec3(),
                radius: 0.01,
            },
            obstacle_handles: None,
            requested: env.target_box.centre(),
            verdict: FollowVerdict::Reached,
            highlighted: None,
            options,
            grid: Grid::default(),
            camera: CameraMatrices::default(),
            plan: None,
            planner: None,
            map: None,
            visual_meshes: &[],
        }
    }

    #[test]
    fn the_scene_holds_every_visual_both_boxes_and_the_target() {
        let package = robots::builtin("ur3").unwrap();
        let env = package.spec.env(EnvId::E1).unwrap();
        let frames = package.robot.forward_kinematics(&env.home).unwrap();
        let scene = build(&view_of(&package, env, &frames, ViewOptions::default()));
        let mut look = Vec::new();
        crate::look::robot_meshes(&package.robot, "ur3", &frames, &mut look);
        assert_eq!(scene.meshes, look, "the procedural robot, nothing else");
        // The target sphere and its three arrows (shaft + tip each), on top.
        assert_eq!(scene.overlays.len(), 1 + 6);
        assert_eq!(scene.clear_color, BACKGROUND);
        assert!(scene.grid.is_some());
        let colours: Vec<Color> = scene.wire_boxes.iter().map(|b| b.color).collect();
        assert_eq!(colours, vec![SEARCH_BOX, TARGET_BOX]);
        // The search box wire box spans the search box.
        let search = scene.wire_boxes[0].transform;
        let corner = search.transform_point3(Vec3::splat(0.5));
        assert!(corner.abs_diff_eq(env.search_box.max.as_vec3(), 1e-6));
        assert_eq!(scene.overlays[0].color, TARGET);
        // The tool triad: three lines from the tool position.
        let ee = frames.ee.translation.as_vec3();
        assert!(
            scene
                .lines
                .iter()
                .take(3)
                .all(|l| l.a.abs_diff_eq(ee, 1e-6))
        );
    }

    #[test]
    fn visuals_are_placed_by_forward_kinematics() {
        let package = robots::builtin("ur3").unwrap();
        let robot = &package.robot;
        let env = package.spec.env(EnvId::E1).unwrap();
        let frames = robot.forward_kinematics(&env.home).unwrap();
        let mut meshes = Vec::new();
        robot_meshes(robot, &frames, &mut meshes);
        assert_eq!(meshes.len(), robot.visuals().len());
        for (mesh, visual) in meshes.iter().zip(robot.visuals()) {
            let pose = frames.get(visual.frame).unwrap() * visual.offset;
            let centre = mesh.transform.transform_point3(Vec3::ZERO);
            assert!(centre.abs_diff_eq(pose.translation.as_vec3(), 1e-5));
            if let Geometry::Box { size } = visual.geometry {
                // The +x face centre of the unit cube lands half the box's x size away.
                let face = mesh.transform.transform_point3(Vec3::new(0.5, 0.0, 0.0));
                assert!((face.distance(centre) - 0.5 * size.x as f32).abs() < 1e-5);
            }
            assert!(mesh.transform.determinant() > 0.0);
        }
        // Moving joint 1 moves what rides on it and leaves the base alone.
        let mut q = env.home.clone();
        q[0] += 0.5;
        let moved = robot.forward_kinematics(&q).unwrap();
        let mut after = Vec::new();
        robot_meshes(robot, &moved, &mut after);
        for ((a, b), visual) in meshes.iter().zip(&after).zip(robot.visuals()) {
            let same = a.transform.abs_diff_eq(b.transform, 1e-6);
            assert_eq!(
                same,
                matches!(visual.frame, FrameRef::Base | FrameRef::World)
            );
        }
    }

    #[test]
    fn colliders_are_shown_on_demand_as_their_boxes() {
        for id in robots::BUILTIN {
            let package = robots::builtin(id).unwrap();
            let env = package.spec.env(EnvId::E1).unwrap();
            let frames = package.robot.forward_kinematics(&env.home).unwrap();
            let options = ViewOptions {
                robot: false,
                colliders: true,
            };
            let scene = build(&view_of(&package, env, &frames, options));
            let colliders = scene
                .wire_boxes
                .iter()
                .filter(|b| b.color == COLLIDER)
                .count();
            assert_eq!(colliders, package.robot.colliders().len(), "{id}");
            assert!(scene.meshes.is_empty(), "{id}: no robot meshes");
            for (wire, collider) in scene.wire_boxes.iter().zip(package.robot.colliders()) {
                let pose = frames.get(collider.frame).unwrap() * collider.offset;
                let centre = wire.transform.transform_point3(Vec3::ZERO);
                assert!(centre.abs_diff_eq(pose.translation.as_vec3(), 1e-5), "{id}");
            }
        }
    }

    #[test]
    fn an_obstacle_and_a_clamped_target_are_drawn() {
        let package = robots::builtin("ur3").unwrap();
        let e2 = package.spec.env(EnvId::E2).unwrap();
        let frames = package.robot.forward_kinematics(&e2.home).unwrap();
        let mut view = view_of(&package, e2, &frames, ViewOptions::default());
        view.requested = e2.search_box.max + DVec3::splat(0.1);
        view.handles.centre = e2.search_box.max.as_vec3();
        view.verdict = FollowVerdict::Unreachable;
        view.highlighted = Some(Handle::new(Subject::Target, Part::Axis(2)));
        let scene = build(&view);
        assert!(scene.wire_boxes.iter().any(|b| b.color == OBSTACLE));
        assert!(scene.meshes.iter().any(|m| m.color == OBSTACLE));
        assert!(scene.meshes.iter().any(|m| m.color == REQUESTED));
        assert!(scene.overlays.iter().any(|m| m.color == TARGET_UNREACHABLE));
        assert_eq!(
            scene
                .overlays
                .iter()
                .filter(|m| m.color == HIGHLIGHT)
                .count(),
            2,
            "the z shaft and tip"
        );
        assert!(scene.lines.iter().any(|l| l.color == TARGET_UNREACHABLE));
    }

    #[test]
    fn e3_draws_its_obstacle_and_the_region_it_was_drawn_from() {
        let playground = crate::Playground::with_env("ur3", EnvId::E3).unwrap();
        let env = playground.env();
        let rule = env.random_obstacle.unwrap();
        let obstacle = env.obstacle.unwrap();
        assert!(rule.region.contains(obstacle.centre));
        assert_eq!(obstacle.radius, rule.radius[0]);
        let frames = playground.robot().forward_kinematics(&env.home).unwrap();
        let package = robots::builtin("ur3").unwrap();
        let scene = build(&view_of(&package, env, &frames, ViewOptions::default()));
        let region: Vec<&WireBox> = scene
            .wire_boxes
            .iter()
            .filter(|b| b.color == OBSTACLE_REGION)
            .collect();
        assert_eq!(region.len(), 1);
        let centre = region[0].transform.transform_point3(Vec3::ZERO);
        assert!(centre.abs_diff_eq(rule.region.centre().as_vec3(), 1e-6));
        assert!(scene.meshes.iter().any(|m| m.color == OBSTACLE));
        // E2 has no region: its obstacle stands where the paper put it.
        let e2 = package.spec.env(EnvId::E2).unwrap();
        let scene = build(&view_of(&package, e2, &frames, ViewOptions::default()));
        assert!(!scene.wire_boxes.iter().any(|b| b.color == OBSTACLE_REGION));
    }

    #[test]
    fn plans_obstacle_handles_and_the_success_map_are_drawn() {
        let package = robots::builtin("ur3").unwrap();
        let e2 = package.spec.env(EnvId::E2).unwrap();
        let frames = package.robot.forward_kinematics(&e2.home).unwrap();
        let mut view = view_of(&package, e2, &frames, ViewOptions::default());
        let obstacle = e2.obstacle.unwrap().centre.as_vec3();
        view.obstacle_handles = Some(Handles {
            subject: Subject::Obstacle,
            centre: obstacle,
            radius: 0.01,
        });
        view.highlighted = Some(Handle::new(Subject::Obstacle, Part::Axis(0)));
        view.plan = Some(PlanMarks {
            path: vec![[0.3, 0.0, 0.1], [0.31, 0.0, 0.1], [0.32, 0.01, 0.1]],
            outcome: Outcome::ObstacleCollision,
            done: 1,
        });
        let scene = build(&view);
        // Target and obstacle: seven overlays each, minus the obstacle's own sphere (a mesh).
        assert_eq!(scene.overlays.len(), 7 + 6);
        let highlighted = scene.overlays.iter().filter(|m| m.color == HIGHLIGHT);
        assert_eq!(highlighted.count(), 2, "the obstacle's x shaft and tip");
        let path: Vec<&Line> = scene
            .lines
            .iter()
            .filter(|l| l.color[..3] == PATH_FAILED[..3])
            .collect();
        assert_eq!(path.len(), 2);
        assert_eq!(path[0].color[3], PLAYED_ALPHA, "the first step was played");
        assert_eq!(path[1].color, PATH_FAILED);
        let dots = scene
            .meshes
            .iter()
            .filter(|m| m.color[..3] == PATH_FAILED[..3])
            .count();
        assert_eq!(dots, 2);
        assert!(
            scene
                .meshes
                .iter()
                .all(|m| m.color[..3] != PATH_REACHED[..3])
        );
    }

    #[test]
    fn bounds_enclose_every_visual_centre() {
        for id in robots::BUILTIN {
            let package = robots::builtin(id).unwrap();
            let env = package.spec.env(EnvId::E1).unwrap();
            let frames = package.robot.forward_kinematics(&env.home).unwrap();
            let bounds = robot_bounds(&package.robot, &frames).unwrap();
            for visual in package.robot.visuals() {
                let p = (frames.get(visual.frame).unwrap() * visual.offset).translation;
                assert!(bounds.contains(p), "{id}: {p} outside {bounds:?}");
            }
        }
    }

    #[test]
    fn shapes_and_sizes() {
        let cylinder = Geometry::Cylinder {
            radius: 0.1,
            length: 0.4,
        };
        assert_eq!(
            shape_of(&cylinder),
            Some((Shape::Cylinder, Vec3::new(0.1, 0.1, 0.4)))
        );
        assert_eq!(bounding_size(&cylinder), Some(DVec3::new(0.2, 0.2, 0.4)));
        let capsule = Geometry::Capsule {
            radius: 0.05,
            length: 0.2,
        };
        assert_eq!(
            shape_of(&capsule),
            Some((
                Shape::Capsule {
                    radius: 0.05,
                    half_length: 0.1
                },
                Vec3::ONE
            ))
        );
        let mesh = Geometry::Mesh {
            filename: "arm.stl".into(),
            scale: DVec3::ONE,
        };
        assert_eq!(shape_of(&mesh), None);
        assert_eq!(bounding_size(&mesh), None);
    }
}
