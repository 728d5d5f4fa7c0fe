//! Pointer input and drag handles: picking over every subject's handles, grabbing one, and
//! routing its drag to the subject it moves.

use glam::{DVec3, Vec2};
use render::Ray;

use super::{HANDLE_SIZE, Playground};
use crate::PlaygroundError;
use crate::drag::{Cursor, Drag, Grab, Handle, Handles, PointerButton, Subject};

impl Playground {
    /// The target's handles: at the target, sized to a constant fraction of the view
    /// ([`HANDLE_SIZE`] of its half height at the orbit distance), like an editor's gizmo, so
    /// they stay grabbable at any zoom and for robots of any size.
    pub fn handles(&self) -> Handles {
        let half_height = self.camera.distance * (0.5 * self.camera.fov_y).tan();
        Handles {
            subject: Subject::Target,
            centre: self.target().as_vec3(),
            radius: HANDLE_SIZE * half_height,
        }
    }

    /// The obstacle's handles (E2), the same size as the target's.
    pub fn obstacle_handles(&self) -> Option<Handles> {
        let target = self.handles();
        self.obstacle().map(|centre| Handles {
            subject: Subject::Obstacle,
            centre: centre.as_vec3(),
            ..target
        })
    }

    /// The handles of every draggable subject in the scene: the target's, and the obstacle's
    /// in E2.
    pub fn all_handles(&self) -> impl Iterator<Item = Handles> {
        std::iter::once(self.handles()).chain(self.obstacle_handles())
    }

    /// The handle `ray` hits first, with the handles it belongs to.
    fn pick(&self, ray: &Ray) -> Option<(Handle, Handles)> {
        self.all_handles()
            .filter_map(|handles| handles.pick(ray).map(|(handle, t)| (handle, handles, t)))
            .min_by(|a, b| a.2.total_cmp(&b.2))
            .map(|(handle, handles, _)| (handle, handles))
    }

    /// Where `subject` is; `None` when the scene has none.
    pub fn subject_position(&self, subject: Subject) -> Option<DVec3> {
        match subject {
            Subject::Target => Some(self.target()),
            Subject::Obstacle => self.env.obstacle.as_ref().map(|o| o.centre),
        }
    }

    /// Moves `subject` to `position`, as dragging one of its handles does; returns whether
    /// anything moved (redraw). Moving a missing obstacle (E1) moves nothing.
    ///
    /// # Errors
    /// As [`set_target`](Self::set_target) and [`set_obstacle`](Self::set_obstacle).
    pub fn move_subject(
        &mut self,
        subject: Subject,
        position: DVec3,
    ) -> Result<bool, PlaygroundError> {
        match subject {
            Subject::Target => self.set_target(position).map(|_| true),
            Subject::Obstacle if self.env.obstacle.is_none() => Ok(false),
            Subject::Obstacle => self.set_obstacle(position),
        }
    }

    /// A button went down at pixel `(x, y)` of a `viewport = (width, height)` viewport: grabs
    /// the handle under the pointer (primary button), or starts orbiting (primary elsewhere) or
    /// panning (middle, secondary). Returns whether to redraw.
    pub fn pointer_down(
        &mut self,
        button: PointerButton,
        x: f32,
        y: f32,
        viewport: (f32, f32),
    ) -> bool {
        let pointer = Vec2::new(x, y);
        self.drag = match button {
            PointerButton::Primary => {
                let ray = self.camera.ray(x, y, viewport.0, viewport.1);
                self.pick(&ray)
                    .and_then(|(handle, handles)| {
                        let start = self.subject_position(handle.subject)?;
                        Grab::new(handle.part, &ray, &handles, start, self.camera.forward())
                            .map(|grab| Drag::Handle(handle, grab))
                    })
                    .unwrap_or(Drag::Orbit(pointer))
            }
            PointerButton::Middle | PointerButton::Secondary => Drag::Pan(pointer),
        };
        self.drag.active_handle().is_some()
    }

    /// The pointer moved to `(x, y)`: orbits, pans or drags a handle's subject (the target: the
    /// robot follows), or, with no button held, updates which handle is highlighted. Returns
    /// whether to redraw.
    ///
    /// # Errors
    /// As [`move_subject`](Self::move_subject), while dragging a handle (a bug if it fails).
    pub fn pointer_move(
        &mut self,
        x: f32,
        y: f32,
        viewport: (f32, f32),
    ) -> Result<bool, PlaygroundError> {
        let pointer = Vec2::new(x, y);
        let ray = self.camera.ray(x, y, viewport.0, viewport.1);
        match self.drag {
            Drag::Idle => {
                let hovered = self.pick(&ray).map(|(handle, _)| handle);
                let changed = hovered != self.hovered;
                self.hovered = hovered;
                Ok(changed)
            }
            Drag::Orbit(last) => {
                let delta = pointer - last;
                self.camera.rotate(delta.x, delta.y, viewport.1);
                self.drag = Drag::Orbit(pointer);
                Ok(delta != Vec2::ZERO)
            }
            Drag::Pan(last) => {
                let delta = pointer - last;
                self.camera.pan(delta.x, delta.y, viewport);
                self.drag = Drag::Pan(pointer);
                Ok(delta != Vec2::ZERO)
            }
            Drag::Handle(handle, grab) => match grab.position(&ray) {
                Some(position) => self.move_subject(handle.subject, position),
                None => Ok(false),
            },
        }
    }

    /// The button was released (or the pointer lost): ends any drag. Returns whether to redraw.
    pub fn pointer_up(&mut self) -> bool {
        let was_dragging_a_handle = self.drag.active_handle().is_some();
        self.drag = Drag::Idle;
        was_dragging_a_handle
    }

    /// A wheel turned by `delta_y` pixels (DOM `WheelEvent.deltaY`: positive zooms out).
    /// Returns whether to redraw.
    pub fn wheel(&mut self, delta_y: f32) -> bool {
        let before = self.camera.distance;
        self.camera.zoom(delta_y);
        self.camera.distance != before
    }

    /// The pointer shape for the current state.
    pub fn cursor(&self) -> Cursor {
        self.drag.cursor(self.hovered)
    }

    /// Whether a button is held (a drag, orbit or pan is in progress).
    pub fn is_dragging(&self) -> bool {
        self.drag != Drag::Idle
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::FollowVerdict;
    use crate::scene;

    const VIEW: (f32, f32) = (800.0, 600.0);

    fn ur3() -> Playground {
        Playground::new("ur3").unwrap()
    }

    fn pixel_of(p: &Playground, world: Vec3) -> Vec2 {
        p.camera().project(world, VIEW.0, VIEW.1).unwrap()
    }

    #[test]
    fn dragging_the_sphere_moves_the_target_and_the_robot_follows() {
        let mut p = ur3();
        let start = pixel_of(&p, p.target().as_vec3());
        assert!(p.pointer_down(PointerButton::Primary, start.x, start.y, VIEW));
        assert_eq!(p.cursor(), Cursor::Grabbing);
        let ee_before = p.ee_position();
        // 20 px left: a few centimetres, well inside the search box.
        let end = start - Vec2::new(20.0, 0.0);
        assert!(p.pointer_move(end.x, end.y, VIEW).unwrap());
        assert!(p.target().distance(ee_before) > 0.005);
        assert_eq!(p.verdict(), FollowVerdict::Reached);
        assert!(p.distance_to_target() < 1e-6);
        // The target is under the cursor.
        assert!(pixel_of(&p, p.target().as_vec3()).abs_diff_eq(end, 0.05));
        assert!(p.pointer_up());
        assert!(!p.is_dragging());
    }

    #[test]
    fn dragging_an_arrow_moves_along_its_axis_only() {
        let mut p = ur3();
        let before = p.target();
        let tip = pixel_of(&p, p.handles().tip(2));
        p.pointer_down(PointerButton::Primary, tip.x, tip.y, VIEW);
        p.pointer_move(tip.x + 5.0, tip.y - 15.0, VIEW).unwrap();
        let after = p.target();
        assert!(after.z > before.z + 0.005, "{before} → {after}");
        assert_eq!((after.x, after.y), (before.x, before.y));
    }

    #[test]
    fn dragging_out_of_the_search_box_clamps_and_says_unreachable() {
        let mut p = ur3();
        let start = pixel_of(&p, p.target().as_vec3());
        p.pointer_down(PointerButton::Primary, start.x, start.y, VIEW);
        p.pointer_move(start.x - 400.0, start.y - 300.0, VIEW)
            .unwrap();
        let b = p.env().search_box;
        assert!(p.report().clamped);
        assert!(b.contains(p.target()));
        assert!(!b.contains(p.requested_target()));
        assert_eq!(p.verdict(), FollowVerdict::Unreachable);
        assert!(p.status_line("WebGL2").contains("clamped"));
        assert!(
            p.scene(1.0)
                .meshes
                .iter()
                .any(|m| m.color == scene::REQUESTED)
        );
    }

    #[test]
    fn empty_space_orbits_right_button_pans_wheel_zooms() {
        let mut p = ur3();
        let camera = *p.camera();
        p.pointer_down(PointerButton::Primary, 5.0, 5.0, VIEW);
        assert_eq!(p.cursor(), Cursor::Move);
        assert!(p.pointer_move(45.0, 5.0, VIEW).unwrap());
        p.pointer_up();
        assert_ne!(p.camera().yaw, camera.yaw);
        assert_eq!(p.camera().target, camera.target);
        let target = p.target();
        p.pointer_down(PointerButton::Secondary, 5.0, 5.0, VIEW);
        p.pointer_move(25.0, 30.0, VIEW).unwrap();
        p.pointer_up();
        assert_ne!(p.camera().target, camera.target);
        assert_eq!(p.target(), target, "panning does not move the target");
        let distance = p.camera().distance;
        assert!(p.wheel(120.0));
        assert!(p.camera().distance > distance);
    }

    #[test]
    fn handles_keep_their_size_on_screen() {
        let mut p = ur3();
        let on_screen = |p: &Playground| {
            let h = p.handles();
            pixel_of(p, h.tip(0)).distance(pixel_of(p, h.centre))
        };
        let before = on_screen(&p);
        p.wheel(-300.0);
        assert!(
            (on_screen(&p) - before).abs() < 0.05 * before,
            "{before} px"
        );
        assert!(before > 30.0, "the x arrow is {before} px long");
    }

    #[test]
    fn hovering_a_handle_highlights_it() {
        let mut p = ur3();
        let at = pixel_of(&p, p.target().as_vec3());
        assert!(p.pointer_move(at.x, at.y, VIEW).unwrap());
        assert_eq!(p.cursor(), Cursor::Grab);
        assert!(
            !p.pointer_move(at.x, at.y, VIEW).unwrap(),
            "no change, no redraw"
        );
        let highlighted = p
            .scene(1.0)
            .overlays
            .iter()
            .filter(|m| m.color == scene::HIGHLIGHT)
            .count();
        assert_eq!(highlighted, 1);
        assert!(p.pointer_move(1.0, 1.0, VIEW).unwrap());
        assert_eq!(p.cursor(), Cursor::Default);
    }

    #[test]
    fn drags_are_routed_to_their_subject() {
        let mut p = ur3();
        assert!(p.all_handles().all(|h| h.subject == Subject::Target));
        assert_eq!(p.subject_position(Subject::Obstacle), None);
        let target = p.target();
        assert!(!p.move_subject(Subject::Obstacle, DVec3::ZERO).unwrap());
        assert_eq!(
            p.target(),
            target,
            "moving a missing obstacle moves nothing"
        );
        // An environment with an obstacle: its drag moves the obstacle, not the target.
        p.set_env(robots::EnvId::E2).unwrap();
        assert_eq!(p.all_handles().count(), 2);
        let target = p.target();
        let to = DVec3::new(0.3, 0.1, 0.2);
        assert!(p.move_subject(Subject::Obstacle, to).unwrap());
        assert_eq!(p.subject_position(Subject::Obstacle), Some(to));
        assert_eq!(p.target(), target);
        let near = target + DVec3::new(0.0, 0.02, 0.0);
        assert!(p.move_subject(Subject::Target, near).unwrap());
        assert_eq!(p.target(), near);
    }
}
