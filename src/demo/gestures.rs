//! What pointer gestures do to the demo: pick and drag a grasp point across the box's faces,
//! move or turn the box, orbit, pan and zoom the camera.

use glam::{Vec2, Vec3};

use super::camera::drag_on_view_plane;
use super::scene::GraspPoint;
use super::{Demo, RunKind};

/// Pixels within which a click picks a grasp point.
pub const PICK_RADIUS_PX: f32 = 18.0;

/// What a pointer drag is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Gesture {
    None,
    Orbit,
    Pan,
    /// Dragging grasp point k.
    Point(usize),
    /// Moving the object: the grabbed point's offset from the centre.
    Move(Vec3),
    /// Turning the object.
    Turn,
    /// Moving the obstacle on the table: the grabbed point's offset from its centre.
    Obstacle(Vec3),
    /// Pressed on tile k of the map shown, at this pixel: a click takes it, a drag orbits.
    Tile(usize, Vec2),
}

impl Demo {
    /// Screen position of grasp point `k` moved by `duv` mm on its face (for tests and hints).
    #[must_use]
    pub fn point_screen(&self, k: usize, duv: Vec2) -> Option<Vec2> {
        let p = *self.scene.points.get(k)?;
        let q = GraspPoint {
            face: p.face,
            uv: p.uv + duv,
        };
        self.camera.project(self.scene.object.world_point(&q))
    }

    pub(super) fn pick_point(&self, px: Vec2) -> Option<usize> {
        let ray = self.camera.ray(px);
        let box_t = self
            .scene
            .object
            .intersect(&ray)
            .map_or(f32::INFINITY, |h| h.t);
        let mut best: Option<(usize, f32)> = None;
        for (k, p) in self.scene.points.iter().enumerate() {
            let w = self.scene.object.world_point(p);
            let Some(s) = self.camera.project(w) else {
                continue;
            };
            let d = (s - px).length();
            // A point behind the box (seen through it) can't be picked.
            let t = (w - ray.origin).dot(ray.dir);
            if d < PICK_RADIUS_PX && t <= box_t + 2.0 && best.is_none_or(|b| d < b.1) {
                best = Some((k, d));
            }
        }
        best.map(|b| b.0)
    }

    /// A pointer press at `px` (CSS pixels). `button` 0 = main, 1 = middle, 2 = secondary;
    /// `shift` turns an object drag into a rotation and an empty-space drag into a pan.
    pub fn pointer_down(&mut self, px: Vec2, button: i32, shift: bool) {
        self.last_px = px;
        self.drag_dirty = false;
        self.gesture = if button == 1 || button == 2 {
            Gesture::Pan
        } else if let Some(k) = self.pick_point(px) {
            Gesture::Point(k)
        } else if let Some(offset) = self.pick_obstacle(px) {
            Gesture::Obstacle(offset)
        } else if let Some(hit) = self.scene.object.intersect(&self.camera.ray(px)) {
            if shift {
                Gesture::Turn
            } else {
                let ray = self.camera.ray(px);
                Gesture::Move(ray.at(hit.t) - self.scene.object.center)
            }
        } else if shift {
            Gesture::Pan
        } else if let Some(i) = self.pick_tile(px) {
            Gesture::Tile(i, px)
        } else {
            Gesture::Orbit
        };
        self.dirty = true;
    }

    /// A pointer move; returns the CSS cursor the canvas should show.
    pub fn pointer_move(&mut self, px: Vec2, now: f64) -> &'static str {
        if !px.is_finite() {
            return "default";
        }
        let delta = px - self.last_px;
        self.last_px = px;
        match self.gesture {
            Gesture::None => {
                let h = self.pick_point(px);
                if h != self.hovered {
                    self.hovered = h;
                    self.dirty = true;
                }
                return if h.is_some() {
                    "grab"
                } else if self.pick_obstacle(px).is_some()
                    || self.scene.object.intersect(&self.camera.ray(px)).is_some()
                {
                    "move"
                } else {
                    "default"
                };
            }
            Gesture::Orbit => self.camera.orbit(delta),
            Gesture::Tile(_, down) => {
                // Moved beyond a click: the press on the map was the start of an orbit.
                if (px - down).length() > 4.0 {
                    self.gesture = Gesture::Orbit;
                    self.camera.orbit(px - down);
                }
            }
            Gesture::Pan => self.camera.pan(delta),
            Gesture::Point(k) => {
                if let Some(hit) = self.scene.object.intersect(&self.camera.ray(px)) {
                    let p = self.scene.object.clamp_point(hit.point, self.margin());
                    if p != self.scene.points[k] {
                        self.scene.points[k] = p;
                        self.drag_dirty = true;
                        let _ = self.solve(RunKind::Warm, now);
                    }
                }
                return "grabbing";
            }
            Gesture::Move(offset) => {
                let anchor = self.scene.object.center + offset;
                if let Some(p) = drag_on_view_plane(&self.camera, anchor, px) {
                    let c = p - offset;
                    self.pose.center = c.to_array();
                    self.scene.object.center = c;
                    self.drag_dirty = true;
                    let _ = self.solve(RunKind::Warm, now);
                }
                return "grabbing";
            }
            Gesture::Obstacle(offset) => {
                // On the horizontal plane through the grabbed point: it slides on the table.
                let ray = self.camera.ray(px);
                let z = self.world.obstacle.center.z + offset.z;
                if ray.dir.z.abs() > 1e-4 {
                    let t = (z - ray.origin.z) / ray.dir.z;
                    if t > 0.0 {
                        let c = ray.at(t) - offset;
                        if self.world.move_obstacle(c.x, c.y).is_ok() {
                            self.drag_dirty = self.world.collisions;
                            if self.world.collisions {
                                let _ = self.solve(RunKind::Warm, now);
                            }
                        }
                    }
                }
                self.dirty = true;
                return "grabbing";
            }
            Gesture::Turn => {
                self.pose.yaw = wrap_deg(self.pose.yaw + delta.x * 0.4);
                self.pose.pitch = (self.pose.pitch + delta.y * 0.4).clamp(-89.0, 89.0);
                self.scene.object.rot = self.pose.rotation();
                self.drag_dirty = true;
                let _ = self.solve(RunKind::Warm, now);
                return "grabbing";
            }
        }
        self.dirty = true;
        "grabbing"
    }

    /// The pointer is released: the final solve of a drag is replayed at the chosen speed.
    pub fn pointer_up(&mut self, now: f64) {
        let was_edit = matches!(
            self.gesture,
            Gesture::Point(_) | Gesture::Move(_) | Gesture::Turn | Gesture::Obstacle(_)
        );
        if let Gesture::Tile(i, _) = self.gesture {
            self.gesture = Gesture::None;
            let _ = self.take_tile(i, now);
            self.dirty = true;
            return;
        }
        self.gesture = Gesture::None;
        // Released where the answer jumped: the student chose this point, take the answer.
        self.run.held = None;
        if was_edit && self.drag_dirty {
            if self.run.targets == self.scene.targets() {
                // The last solve of the drag was for where the point ended: replay it.
                self.cursor = 0.0;
                self.playing = true;
            } else {
                let _ = self.solve(RunKind::Warm, now);
            }
        }
        self.drag_dirty = false;
        self.dirty = true;
    }

    /// The obstacle under `px` when it is in front of the box: the hit's offset from its
    /// centre.
    pub(super) fn pick_obstacle(&self, px: Vec2) -> Option<Vec3> {
        let ray = self.camera.ray(px);
        let hit = self.world.obstacle.intersect(&ray)?;
        let box_t = self
            .scene
            .object
            .intersect(&ray)
            .map_or(f32::INFINITY, |h| h.t);
        (hit.t < box_t).then(|| ray.at(hit.t) - self.world.obstacle.center)
    }

    /// Whether a drag is in progress.
    #[must_use]
    pub fn dragging(&self) -> bool {
        self.gesture != Gesture::None
    }

    /// Frames the grasp (`true`: the object and the fingertips) or the whole robot (`false`).
    pub fn focus(&mut self, grasp: bool) {
        let frames = &self.frames;
        let mut pts: Vec<Vec3> = if grasp {
            frames.fingers.iter().flatten().map(|p| p.pos).collect()
        } else {
            frames
                .arm
                .iter()
                .chain(frames.fingers.iter().flatten())
                .map(|p| p.pos)
                .collect()
        };
        let o = &self.scene.object;
        pts.extend(
            [-1.0f32, 1.0]
                .iter()
                .flat_map(|&x| [-1.0f32, 1.0].map(move |y| (x, y)))
                .flat_map(|(x, y)| [-1.0f32, 1.0].map(move |z| Vec3::new(x, y, z)))
                .map(|c| o.center + o.rot * (c * o.half)),
        );
        if !grasp {
            pts.push(Vec3::new(0.0, 0.0, self.style.floor_z));
        }
        let lo = pts.iter().fold(Vec3::splat(f32::MAX), |a, b| a.min(*b));
        let hi = pts.iter().fold(Vec3::splat(f32::MIN), |a, b| a.max(*b));
        let aspect = (self.camera.viewport.x / self.camera.viewport.y.max(1.0)).clamp(0.3, 3.0);
        let radius = 0.5 * (hi - lo).length() / aspect.min(1.0);
        // The grasp view leaves room around the hand: framed tighter, the fingers fill the
        // picture and hide the points they touch.
        self.camera
            .frame(0.5 * (lo + hi), radius * if grasp { 1.25 } else { 1.0 });
        self.dirty = true;
    }

    /// Mouse wheel / pinch zoom: `factor` > 1 zooms out.
    pub fn zoom(&mut self, factor: f32) {
        self.camera.zoom(factor);
        self.dirty = true;
    }

    /// A two-finger pan by `delta` pixels.
    pub fn pan(&mut self, delta: Vec2) {
        if delta.is_finite() {
            self.camera.pan(delta);
            self.dirty = true;
        }
    }
}

pub(super) fn wrap_deg(a: f32) -> f32 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}
