//! What the panel and the view change in the scene and the world: the object's pose (the camera
//! follows it out of view), a grasp point, back to the opening scene, collision-aware solving,
//! the collision geometry drawn, the post. Each change solves the grasp again where it must.

use glam::Vec3;

use super::camera::OrbitCamera;
use super::scene::{euler_zyx, GraspPoint, GraspScene, ObjectPose};
use super::world::{self, World};
use super::{Demo, RunKind};
use crate::{Error, Result, Start};

impl Demo {
    /// The object's pose as the panel shows it.
    #[must_use]
    pub fn object_pose(&self) -> ObjectPose {
        self.pose
    }

    /// Sets the object's pose (centre mm, Z–Y–X angles degrees) and re-solves warm.
    pub fn set_object_pose(&mut self, pose: ObjectPose, now: f64) -> Result<()> {
        let finite = pose.center.iter().all(|v| v.is_finite())
            && pose.yaw.is_finite()
            && pose.pitch.is_finite()
            && pose.roll.is_finite();
        if !finite {
            return Err(Error::grasp(
                "object",
                "the object's pose needs finite numbers",
            ));
        }
        self.pose = pose;
        self.scene.object.center = Vec3::from(pose.center);
        self.scene.object.rot = pose.rotation();
        // A box typed (or sent) out of the picture brings the camera along.
        if !self.object_in_view() {
            self.focus(false);
        }
        self.solve(RunKind::Warm, now)
    }

    /// Whether every corner of the box projects inside the viewport.
    #[must_use]
    pub fn object_in_view(&self) -> bool {
        let o = &self.scene.object;
        let size = self.camera.viewport;
        (0..8).all(|i| {
            let c = Vec3::new(
                if i & 1 == 0 { -1.0 } else { 1.0 },
                if i & 2 == 0 { -1.0 } else { 1.0 },
                if i & 4 == 0 { -1.0 } else { 1.0 },
            );
            self.camera
                .project(o.center + o.rot * (c * o.half))
                .is_some_and(|p| p.x >= 0.0 && p.y >= 0.0 && p.x <= size.x && p.y <= size.y)
        })
    }

    /// Puts grasp point `k` on `face` at `uv` (clamped inside the face) and re-solves warm.
    pub fn set_point(&mut self, k: usize, point: GraspPoint, now: f64) -> Result<()> {
        if k >= self.scene.points.len() || point.face > 5 || !point.uv.is_finite() {
            return Err(Error::grasp(
                format!("points[{k}]"),
                format!(
                    "no such grasp point or face (fingers: {}, faces 0–5)",
                    self.scene.points.len()
                ),
            ));
        }
        self.scene.points[k] = self.scene.object.clamp_point(point, self.margin());
        self.solve(RunKind::Warm, now)
    }

    /// Restores the opening scene (the preset's, or the one made for an imported robot) and
    /// solves it: from scratch with the paper's method for the preset, warm from the
    /// configuration the box was placed around otherwise.
    pub fn reset_scene(&mut self, now: f64) -> Result<()> {
        let preset = self.model.to_spec() == crate::rx90_mai().to_spec();
        let start = if preset {
            self.scene = GraspScene::rx90_mai_default();
            self.opening_note = None;
            None
        } else {
            let opening = world::opening_scene(&self.model, self.style.floor_z);
            self.scene = opening.scene;
            self.opening_note = opening.note;
            Some(opening.start)
        };
        let (yaw, pitch, roll) = euler_zyx(self.scene.object.rot);
        self.pose = ObjectPose {
            center: self.scene.object.center.to_array(),
            yaw,
            pitch,
            roll,
        };
        let mut world = World::around(&self.model, &self.scene, self.style.floor_z)?;
        world.collisions = self.world.collisions;
        world.show_geometry = self.world.show_geometry;
        self.world = world;
        // The opening view of this scene (another robot's camera framed another scene).
        let viewport = self.camera.viewport;
        self.camera = OrbitCamera::opening(self.scene.object.center, self.style.floor_z);
        self.camera.viewport = viewport;
        match start {
            None => self.solve(RunKind::Scratch, now),
            Some(q) => self.restart(self.drag_method, Start::From(q), RunKind::Warm, now),
        }
    }

    /// Turns collision-aware solving on or off and solves the grasp shown again, warm.
    pub fn set_collisions(&mut self, on: bool, now: f64) -> Result<()> {
        self.world.collisions = on;
        self.solve(RunKind::Warm, now)
    }

    /// Draws the collision geometry instead of the robot's links, or not.
    pub fn set_show_geometry(&mut self, on: bool) {
        self.world.show_geometry = on;
        self.dirty = true;
    }

    /// Moves the obstacle to `(x, y)` on the table (mm); with collisions on, solves again.
    pub fn move_obstacle(&mut self, x: f32, y: f32, now: f64) -> Result<()> {
        self.world.move_obstacle(x, y)?;
        self.dirty = true;
        if self.world.collisions {
            self.solve(RunKind::Warm, now)?;
        }
        Ok(())
    }
}
