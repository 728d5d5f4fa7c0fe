//! Drag handles and the pointer's drag state machine.
//!
//! A handle names its [`Subject`] (what it moves: the target today, E2's obstacle next) and its
//! [`Part`]; each subject carries the same two kinds of part ([`Handles`]):
//! - the **sphere**: grab it and the subject moves in the camera-facing plane through it (the
//!   plane's normal is the view direction at grab time), staying under the cursor;
//! - three **axis arrows** (+x red, +y green, +z blue): grab one and the subject slides along
//!   that world axis only, following the point of the axis closest to the cursor's ray.
//!
//! A primary-button press anywhere else orbits the camera, a secondary (or middle) press pans,
//! the wheel zooms — as three.js `OrbitControls` does ([`render::camera::OrbitCamera`]).
//! [`Drag`] is the state between a press and its release; the [`Playground`](crate::Playground)
//! drives it from its pointer methods and routes a handle's drag to its subject.
//!
//! Everything here is `f32` picking maths in world coordinates (the render boundary); a
//! [`Grab`] turns dragged positions back into `f64`.

use glam::{DVec3, Mat4, Quat, Vec2, Vec3};
use render::Ray;
use render::picking::{ray_axis, ray_box, ray_sphere, ray_view_plane};

/// A mouse button (DOM `MouseEvent.button`: 0 primary, 1 middle, 2 secondary).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PointerButton {
    /// Left button (or a touch): drag a handle, or orbit.
    Primary,
    /// Middle button: pan.
    Middle,
    /// Right button: pan.
    Secondary,
}

impl PointerButton {
    /// From DOM `MouseEvent.button`; `None` for the back/forward buttons.
    pub fn from_dom(button: i16) -> Option<Self> {
        match button {
            0 => Some(Self::Primary),
            1 => Some(Self::Middle),
            2 => Some(Self::Secondary),
            _ => None,
        }
    }
}

/// The pointer shape to show over the canvas.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cursor {
    /// Over empty space.
    Default,
    /// Over a handle: it can be grabbed.
    Grab,
    /// Dragging a handle.
    Grabbing,
    /// Orbiting or panning the camera.
    Move,
}

impl Cursor {
    /// The CSS `cursor` value.
    pub fn css(&self) -> &'static str {
        match self {
            Cursor::Default => "default",
            Cursor::Grab => "grab",
            Cursor::Grabbing => "grabbing",
            Cursor::Move => "move",
        }
    }
}

/// What a handle moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Subject {
    /// The target the robot reaches for.
    Target,
    /// The E2 obstacle sphere (the page shows E1, which has none: no handle has it yet).
    Obstacle,
}

/// A part of a subject's handles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// The sphere: drag in the camera-facing plane.
    Sphere,
    /// The arrow along world axis 0 (x), 1 (y) or 2 (z): drag along that axis.
    Axis(usize),
}

/// Something the pointer can grab: a part of a subject's handles.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Handle {
    /// What dragging it moves.
    pub subject: Subject,
    /// Which part: it decides how the subject moves.
    pub part: Part,
}

impl Handle {
    /// Part `part` of `subject`'s handles.
    pub const fn new(subject: Subject, part: Part) -> Self {
        Self { subject, part }
    }
}

/// The world axes the arrows point along, in [`Part::Axis`] order.
pub const AXES: [Vec3; 3] = [Vec3::X, Vec3::Y, Vec3::Z];

/// The geometry of one subject's handles, shared by drawing and picking so that what is seen is
/// what can be grabbed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Handles {
    /// Whose handles they are.
    pub subject: Subject,
    /// The subject's position.
    pub centre: Vec3,
    /// Radius of the drawn target sphere; every other size is a multiple of it.
    pub radius: f32,
}

impl Handles {
    /// The sphere picks within this multiple of its radius (easier to grab than to see).
    pub const PICK_SCALE: f32 = 1.6;
    /// Arrow length, from the centre to the tip, in radii.
    pub const ARROW_LENGTH: f32 = 4.5;
    /// Arrow shaft radius, in radii.
    pub const SHAFT_RADIUS: f32 = 0.14;
    /// Edge of the cube at the arrow tip, in radii.
    pub const TIP_SIZE: f32 = 0.7;

    /// Radius within which the sphere is picked.
    pub fn pick_radius(&self) -> f32 {
        Self::PICK_SCALE * self.radius
    }

    /// Where arrow `axis` ends (the centre of its tip cube).
    pub fn tip(&self, axis: usize) -> Vec3 {
        self.centre + AXES[axis % 3] * (Self::ARROW_LENGTH * self.radius)
    }

    /// The unit cylinder's transform for arrow `axis`'s shaft: from the sphere's surface to the
    /// tip.
    pub fn shaft_transform(&self, axis: usize) -> Mat4 {
        let dir = AXES[axis % 3];
        let start = self.centre + dir * self.radius;
        let end = self.tip(axis);
        let r = Self::SHAFT_RADIUS * self.radius;
        Mat4::from_scale_rotation_translation(
            Vec3::new(r, r, start.distance(end)),
            Quat::from_rotation_arc(Vec3::Z, dir),
            0.5 * (start + end),
        )
    }

    /// The unit cube's transform for arrow `axis`'s tip.
    pub fn tip_transform(&self, axis: usize) -> Mat4 {
        Mat4::from_scale_rotation_translation(
            Vec3::splat(Self::TIP_SIZE * self.radius),
            Quat::IDENTITY,
            self.tip(axis),
        )
    }

    /// The box that picks arrow `axis`: the shaft and tip, fattened to the tip's width.
    pub fn arrow_pick_box(&self, axis: usize) -> Mat4 {
        let dir = AXES[axis % 3];
        let start = self.centre + dir * self.radius;
        let end = self.tip(axis) + dir * (0.5 * Self::TIP_SIZE * self.radius);
        let width = 1.2 * Self::TIP_SIZE * self.radius;
        let mut size = Vec3::splat(width);
        size[axis % 3] = start.distance(end);
        Mat4::from_scale_rotation_translation(size, Quat::IDENTITY, 0.5 * (start + end))
    }

    /// Part `part` of these handles.
    pub fn handle(&self, part: Part) -> Handle {
        Handle::new(self.subject, part)
    }

    /// The handle `ray` hits first, with its distance along the ray.
    pub fn pick(&self, ray: &Ray) -> Option<(Handle, f32)> {
        let sphere = ray_sphere(ray, self.centre, self.pick_radius()).map(|t| (Part::Sphere, t));
        (0..3)
            .filter_map(|k| ray_box(ray, &self.arrow_pick_box(k)).map(|t| (Part::Axis(k), t)))
            .chain(sphere)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(part, t)| (self.handle(part), t))
    }
}

/// Dragging a point in the camera-facing plane through it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneDrag {
    point: Vec3,
    normal: Vec3,
    /// Hit point minus the grabbed point at grab time, so the point does not jump to the cursor.
    offset: Vec3,
}

impl PlaneDrag {
    /// Grabs `point` with `ray`, in the plane through `point` facing the camera (`view_forward`:
    /// the camera's viewing direction). `None` when the ray misses the plane.
    pub fn grab(ray: &Ray, point: Vec3, view_forward: Vec3) -> Option<Self> {
        let hit = ray_view_plane(ray, point, view_forward)?;
        Some(Self {
            point,
            normal: view_forward,
            offset: hit - point,
        })
    }

    /// Where the grabbed point is with the cursor on `ray`; `None` when the ray misses the plane
    /// (pointing away from it): keep the last position then.
    pub fn position(&self, ray: &Ray) -> Option<Vec3> {
        ray_view_plane(ray, self.point, self.normal).map(|hit| hit - self.offset)
    }
}

/// Dragging a point along a line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AxisDrag {
    origin: Vec3,
    dir: Vec3,
    grab_s: f32,
}

impl AxisDrag {
    /// Grabs the line `origin + s · dir` with `ray`. `None` when the ray is parallel to it.
    pub fn grab(ray: &Ray, origin: Vec3, dir: Vec3) -> Option<Self> {
        let (grab_s, _) = ray_axis(ray, origin, dir)?;
        Some(Self {
            origin,
            dir,
            grab_s,
        })
    }

    /// How far along `dir` (in units of `dir`) the point has moved since the grab, with the
    /// cursor on `ray`; `None` when the ray is parallel to the line.
    pub fn offset(&self, ray: &Ray) -> Option<f32> {
        ray_axis(ray, self.origin, self.dir).map(|(s, _)| s - self.grab_s)
    }

    /// The axis direction.
    pub fn dir(&self) -> Vec3 {
        self.dir
    }
}

/// A grabbed handle: how the cursor's ray moves its subject.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Grab {
    /// The sphere: in a camera-facing plane.
    Plane(PlaneDrag),
    /// An arrow: along its axis, from the subject's exact position at grab time.
    Axis {
        /// The axis line.
        drag: AxisDrag,
        /// The subject's `f64` position at grab time (the line's `f32` origin rounds it).
        start: DVec3,
    },
}

impl Grab {
    /// Grabs `part` of `handles` with `ray`; `start` is the subject's exact position and
    /// `view_forward` the camera's viewing direction. `None` when the ray misses the sphere's
    /// plane or runs parallel to the arrow.
    pub fn new(
        part: Part,
        ray: &Ray,
        handles: &Handles,
        start: DVec3,
        view_forward: Vec3,
    ) -> Option<Self> {
        match part {
            Part::Sphere => PlaneDrag::grab(ray, handles.centre, view_forward).map(Self::Plane),
            Part::Axis(axis) => AxisDrag::grab(ray, handles.centre, AXES[axis % 3])
                .map(|drag| Self::Axis { drag, start }),
        }
    }

    /// Where the subject is with the cursor on `ray`; `None`: keep the last position.
    pub fn position(&self, ray: &Ray) -> Option<DVec3> {
        match self {
            Self::Plane(drag) => drag.position(ray).map(Vec3::as_dvec3),
            Self::Axis { drag, start } => drag
                .offset(ray)
                .map(|s| *start + drag.dir().as_dvec3() * f64::from(s)),
        }
    }
}

/// What the pointer is doing between a press and its release.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Drag {
    /// No button held.
    #[default]
    Idle,
    /// Orbiting the camera; the last pointer position.
    Orbit(Vec2),
    /// Panning the camera; the last pointer position.
    Pan(Vec2),
    /// Dragging a handle: its subject moves.
    Handle(Handle, Grab),
}

impl Drag {
    /// The cursor for this state (`hovered`: the handle under an idle pointer).
    pub fn cursor(&self, hovered: Option<Handle>) -> Cursor {
        match self {
            Drag::Idle if hovered.is_some() => Cursor::Grab,
            Drag::Idle => Cursor::Default,
            Drag::Orbit(_) | Drag::Pan(_) => Cursor::Move,
            Drag::Handle(..) => Cursor::Grabbing,
        }
    }

    /// The handle being dragged, if any.
    pub fn active_handle(&self) -> Option<Handle> {
        match self {
            Drag::Handle(handle, _) => Some(*handle),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use render::camera::OrbitCamera;

    use super::*;

    const W: f32 = 800.0;
    const H: f32 = 600.0;

    fn setup() -> (OrbitCamera, Handles) {
        let camera = OrbitCamera {
            target: Vec3::new(0.3, 0.0, 0.2),
            distance: 1.2,
            ..OrbitCamera::default()
        };
        let handles = Handles {
            subject: Subject::Target,
            centre: Vec3::new(0.32, 0.05, 0.15),
            radius: 0.015,
        };
        (camera, handles)
    }

    #[test]
    fn the_sphere_is_picked_under_its_projection_and_missed_beside_it() {
        let (camera, handles) = setup();
        let p = camera.project(handles.centre, W, H).unwrap();
        let ray = camera.ray(p.x, p.y, W, H);
        assert_eq!(
            handles.pick(&ray).map(|h| h.0),
            Some(Handle::new(Subject::Target, Part::Sphere))
        );
        let ray = camera.ray(p.x - 80.0, p.y, W, H);
        assert_eq!(handles.pick(&ray), None);
    }

    #[test]
    fn each_arrow_tip_picks_its_axis() {
        let (camera, handles) = setup();
        for axis in 0..3 {
            let p = camera.project(handles.tip(axis), W, H).unwrap();
            let ray = camera.ray(p.x, p.y, W, H);
            assert_eq!(
                handles.pick(&ray).map(|h| h.0),
                Some(Handle::new(Subject::Target, Part::Axis(axis))),
                "axis {axis}"
            );
        }
    }

    #[test]
    fn drawn_arrows_lie_inside_their_pick_boxes() {
        let (_, handles) = setup();
        for axis in 0..3 {
            let inverse = handles.arrow_pick_box(axis).inverse();
            // The unit cylinder (radius 1) lies inside the unit cube scaled by 2 in x and y.
            let parts = [
                (handles.shaft_transform(axis), Vec3::new(2.0, 2.0, 1.0)),
                (handles.tip_transform(axis), Vec3::ONE),
            ];
            for (transform, bounds) in parts {
                for corner in render::mesh::unit_cube_edges()
                    .iter()
                    .flat_map(|e| [e.0, e.1])
                {
                    let local = corner * bounds;
                    let p = inverse.transform_point3(transform.transform_point3(local));
                    assert!(p.abs().max_element() <= 0.5 + 1e-4, "axis {axis}: {p}");
                }
            }
        }
    }

    #[test]
    fn plane_drag_keeps_the_point_under_the_cursor_in_a_camera_facing_plane() {
        let (camera, handles) = setup();
        let p = camera.project(handles.centre, W, H).unwrap();
        // Grab slightly off centre: the point must not jump to the cursor.
        let grab_px = p + Vec2::new(3.0, -2.0);
        let grab = camera.ray(grab_px.x, grab_px.y, W, H);
        let drag = PlaneDrag::grab(&grab, handles.centre, camera.forward()).unwrap();
        assert!(
            drag.position(&grab)
                .unwrap()
                .abs_diff_eq(handles.centre, 1e-6)
        );
        let moved_px = grab_px + Vec2::new(60.0, 25.0);
        let moved = drag
            .position(&camera.ray(moved_px.x, moved_px.y, W, H))
            .unwrap();
        // In the plane through the centre facing the camera...
        assert!((moved - handles.centre).dot(camera.forward()).abs() < 1e-5);
        // ...and it appears where the cursor moved by.
        let seen = camera.project(moved, W, H).unwrap();
        assert!(seen.abs_diff_eq(p + Vec2::new(60.0, 25.0), 0.05), "{seen}");
    }

    #[test]
    fn axis_drag_moves_along_its_axis_only() {
        let (camera, handles) = setup();
        let tip = camera.project(handles.tip(0), W, H).unwrap();
        let drag =
            AxisDrag::grab(&camera.ray(tip.x, tip.y, W, H), handles.centre, Vec3::X).unwrap();
        assert!(drag.offset(&camera.ray(tip.x, tip.y, W, H)).unwrap().abs() < 1e-5);
        // Move the cursor to where the tip would be 5 cm further along +x.
        let goal = camera
            .project(handles.tip(0) + Vec3::X * 0.05, W, H)
            .unwrap();
        let s = drag.offset(&camera.ray(goal.x, goal.y, W, H)).unwrap();
        assert!((s - 0.05).abs() < 1e-4, "{s}");
        // A cursor off the axis projects onto it: the offset is still a distance along x.
        let off = drag
            .offset(&camera.ray(goal.x, goal.y + 40.0, W, H))
            .unwrap();
        assert!(off.is_finite());
    }

    #[test]
    fn cursors_follow_the_state() {
        assert_eq!(Drag::Idle.cursor(None), Cursor::Default);
        let sphere = Handle::new(Subject::Target, Part::Sphere);
        assert_eq!(Drag::Idle.cursor(Some(sphere)), Cursor::Grab);
        assert_eq!(Drag::Orbit(Vec2::ZERO).cursor(None).css(), "move");
        let ray = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z);
        let (_, handles) = setup();
        let handle = handles.handle(Part::Axis(1));
        let grab = Grab::new(handle.part, &ray, &handles, DVec3::ZERO, Vec3::NEG_Z).unwrap();
        let drag = Drag::Handle(handle, grab);
        assert_eq!(drag.cursor(None), Cursor::Grabbing);
        assert_eq!(
            drag.active_handle(),
            Some(Handle::new(Subject::Target, Part::Axis(1)))
        );
        assert_eq!(PointerButton::from_dom(2), Some(PointerButton::Secondary));
        assert_eq!(PointerButton::from_dom(3), None);
    }
}
