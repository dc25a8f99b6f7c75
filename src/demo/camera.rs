//! An orbit camera about a target point, z up (the robot's base frame), millimetres.
//!
//! Screen coordinates are CSS-style pixels: origin top-left, y down, `width × height`.

use glam::{Mat4, Vec2, Vec3, Vec4, Vec4Swizzles};

use super::scene::Ray;

/// Orbit camera: looks at `target` from `distance` mm, at azimuth `yaw` and elevation `pitch`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point orbited about (mm, base frame).
    pub target: Vec3,
    /// Distance from the target (mm).
    pub distance: f32,
    /// Azimuth about the z axis (radians); 0 looks along −x.
    pub yaw: f32,
    /// Elevation above the xy plane (radians), kept inside ±89°.
    pub pitch: f32,
    /// Vertical field of view (radians).
    pub fov_y: f32,
    /// Viewport size in pixels.
    pub viewport: Vec2,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        OrbitCamera {
            target: Vec3::new(250.0, 0.0, 0.0),
            distance: 2200.0,
            yaw: 0.75,
            pitch: 0.38,
            fov_y: 40f32.to_radians(),
            viewport: Vec2::new(800.0, 600.0),
        }
    }
}

const MAX_PITCH: f32 = 1.55;

impl OrbitCamera {
    /// The opening view of a scene whose object is at `object` above a floor at `floor_z`
    /// (mm): the default orientation, aimed between the base and the object, far enough to
    /// see both.
    #[must_use]
    pub fn opening(object: Vec3, floor_z: f32) -> OrbitCamera {
        let mut camera = OrbitCamera::default();
        let mid = 0.6 * object;
        camera.target = Vec3::new(mid.x, mid.y, (floor_z * 0.3 + object.z) * 0.5);
        camera.distance = (object.length() * 2.2).max(-floor_z * 4.0);
        camera
    }

    /// The camera's position (mm).
    #[must_use]
    pub fn eye(&self) -> Vec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * Vec3::new(cp * cy, cp * sy, sp)
    }

    /// World → view matrix (right-handed, z up).
    #[must_use]
    pub fn view(&self) -> Mat4 {
        look_at_rh(self.eye(), self.target, Vec3::Z)
    }

    /// View → clip matrix (depth 0..1, as wgpu wants). Near and far follow the distance.
    #[must_use]
    pub fn projection(&self) -> Mat4 {
        let aspect = (self.viewport.x / self.viewport.y.max(1.0)).max(1e-3);
        let near = (self.distance * 0.02).max(1.0);
        let far = self.distance * 20.0 + 10_000.0;
        perspective_rh(self.fov_y, aspect, near, far)
    }

    /// World → clip.
    #[must_use]
    pub fn view_projection(&self) -> Mat4 {
        self.projection() * self.view()
    }

    /// Projects a world point to screen pixels; `None` behind the camera.
    #[must_use]
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        let c = self.view_projection() * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let ndc = c.xyz() / c.w;
        Some(Vec2::new(
            (ndc.x * 0.5 + 0.5) * self.viewport.x,
            (0.5 - ndc.y * 0.5) * self.viewport.y,
        ))
    }

    /// The ray through screen pixel `px`.
    #[must_use]
    pub fn ray(&self, px: Vec2) -> Ray {
        let ndc = Vec2::new(
            px.x / self.viewport.x.max(1.0) * 2.0 - 1.0,
            1.0 - px.y / self.viewport.y.max(1.0) * 2.0,
        );
        let inv = self.view_projection().inverse();
        let near = inv * ndc.extend(0.0).extend(1.0);
        let far = inv * ndc.extend(1.0).extend(1.0);
        let a = near.xyz() / near.w;
        let b = far.xyz() / far.w;
        Ray {
            origin: a,
            dir: (b - a).normalize(),
        }
    }

    /// Turns the camera by a mouse drag of `delta` pixels.
    pub fn orbit(&mut self, delta: Vec2) {
        self.yaw -= delta.x * 0.008;
        self.pitch = (self.pitch + delta.y * 0.008).clamp(-MAX_PITCH, MAX_PITCH);
    }

    /// Moves the target in the view plane so the scene follows a drag of `delta` pixels.
    pub fn pan(&mut self, delta: Vec2) {
        let mm_per_px = 2.0 * self.distance * (self.fov_y * 0.5).tan() / self.viewport.y.max(1.0);
        let view = self.view();
        let right = view.row(0).xyz();
        let up = view.row(1).xyz();
        self.target += (-right * delta.x + up * delta.y) * mm_per_px;
    }

    /// Zooms by `factor` (> 1 moves away), keeping the distance in a sane range.
    pub fn zoom(&mut self, factor: f32) {
        if factor.is_finite() && factor > 0.0 {
            self.distance = (self.distance * factor).clamp(100.0, 50_000.0);
        }
    }

    /// Frames a sphere of `radius` mm about `center`.
    pub fn frame(&mut self, center: Vec3, radius: f32) {
        self.target = center;
        self.distance = (radius / (self.fov_y * 0.5).sin()).max(100.0) * 1.05;
    }
}

/// Right-handed view matrix looking from `eye` at `center`. (glam 0.34.3, as the registry serves
/// it here, has no `Mat4::look_at_rh`: `cargo tree` shows the version; swap when it does.)
#[must_use]
pub fn look_at_rh(eye: Vec3, center: Vec3, up: Vec3) -> Mat4 {
    let f = (center - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// Right-handed perspective projection with depth in `[0, 1]` (wgpu's clip space).
#[must_use]
pub fn perspective_rh(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let h = 1.0 / (0.5 * fov_y).tan();
    let w = h / aspect;
    let r = far / (near - far);
    Mat4::from_cols(
        Vec4::new(w, 0.0, 0.0, 0.0),
        Vec4::new(0.0, h, 0.0, 0.0),
        Vec4::new(0.0, 0.0, r, -1.0),
        Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

/// The plane through `point` facing the camera, where a drag moves things: returns where the
/// ray through `px` meets it.
#[must_use]
pub fn drag_on_view_plane(camera: &OrbitCamera, point: Vec3, px: Vec2) -> Option<Vec3> {
    let ray = camera.ray(px);
    let n = (camera.eye() - camera.target).normalize();
    let denom = ray.dir.dot(n);
    if denom.abs() < 1e-6 {
        return None;
    }
    let t = (point - ray.origin).dot(n) / denom;
    (t > 0.0).then(|| ray.at(t))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_through_a_projected_point_passes_through_it() {
        let cam = OrbitCamera::default();
        let p = Vec3::new(300.0, -120.0, 200.0);
        let px = cam.project(p).expect("in front");
        let ray = cam.ray(px);
        let closest = ray.at((p - ray.origin).dot(ray.dir));
        assert!((closest - p).length() < 0.5, "{closest} vs {p}");
    }
}
