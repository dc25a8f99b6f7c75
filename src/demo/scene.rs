//! The demo's scene: a box object in the workspace with one grasp point per finger on its faces.
//!
//! A grasp point is a face of the box and a position on it (mm from the face's centre along the
//! face's two tangents), so dragging it across faces keeps it on the surface and its contact
//! normal follows the face. The target frame of a grasp point follows `shared/paper/NOTES.md`:
//! its z axis points *into* the object (opposite the face's outward normal), its x axis is the
//! face's first tangent (any perpendicular would do: θ13 turns freely about z).
//!
//! Everything here is plain geometry (no GPU): the renderer draws it, the viewer edits it.

use glam::{Mat3, Vec2, Vec3};
use serde::Serialize;

use crate::kinematics::orthonormalize;
use crate::{Grasp, HandArm, Pose, Result};

/// A box: centre (mm), rotation (columns = the box's local axes in the base frame), half sizes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxObject {
    /// Centre in the base frame (mm).
    pub center: Vec3,
    /// Orientation: columns are the box's local x, y, z axes in the base frame.
    pub rot: Mat3,
    /// Half extents along the local axes (mm), all positive.
    pub half: Vec3,
}

/// One grasp point: face `face` (0 = +x, 1 = −x, 2 = +y, 3 = −y, 4 = +z, 5 = −z, local axes)
/// and the offset `uv` (mm) from that face's centre along [`face_tangents`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GraspPoint {
    /// Face index 0..6.
    pub face: u8,
    /// Offset from the face centre along its tangents u, v (mm).
    pub uv: Vec2,
}

/// The local outward normal of face `face` (0..6).
#[must_use]
pub fn face_normal(face: u8) -> Vec3 {
    let axis = usize::from(face / 2) % 3;
    let sign = if face % 2 == 0 { 1.0 } else { -1.0 };
    let mut n = Vec3::ZERO;
    n[axis] = sign;
    n
}

/// The face's tangents `(u, v)` in local coordinates: the next two axes after its normal's, so
/// that `u × v` is ± the normal.
#[must_use]
pub fn face_tangents(face: u8) -> (Vec3, Vec3) {
    let axis = usize::from(face / 2) % 3;
    let mut u = Vec3::ZERO;
    let mut v = Vec3::ZERO;
    u[(axis + 1) % 3] = 1.0;
    v[(axis + 2) % 3] = 1.0;
    (u, v)
}

/// A ray in the base frame: `origin + t·dir`, `dir` a unit vector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point (mm).
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// The point at distance `t` (mm).
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// Where a ray enters a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxHit {
    /// Distance along the ray (mm).
    pub t: f32,
    /// The face entered, with the hit's offset on it.
    pub point: GraspPoint,
}

impl BoxObject {
    /// Half extents of face `face` along its tangents (u, v).
    #[must_use]
    pub fn face_half(&self, face: u8) -> Vec2 {
        let (u, v) = face_tangents(face);
        Vec2::new(u.dot(self.half), v.dot(self.half))
    }

    /// The point of a grasp point in the box's local frame (mm).
    #[must_use]
    pub fn local_point(&self, p: &GraspPoint) -> Vec3 {
        let n = face_normal(p.face);
        let (u, v) = face_tangents(p.face);
        n * n.abs().dot(self.half) + u * p.uv.x + v * p.uv.y
    }

    /// The grasp point in the base frame (mm).
    #[must_use]
    pub fn world_point(&self, p: &GraspPoint) -> Vec3 {
        self.center + self.rot * self.local_point(p)
    }

    /// The outward surface normal at the grasp point, base frame.
    #[must_use]
    pub fn world_normal(&self, p: &GraspPoint) -> Vec3 {
        self.rot * face_normal(p.face)
    }

    /// The target fingertip frame of a grasp point: origin on the face, z into the object,
    /// x along the face's first tangent.
    #[must_use]
    pub fn target_frame(&self, p: &GraspPoint) -> Pose {
        let (u, _) = face_tangents(p.face);
        let z = -self.world_normal(p);
        let x = self.rot * u;
        let y = z.cross(x);
        Pose::new(Mat3::from_cols(x, y, z), self.world_point(p))
    }

    /// Keeps a grasp point `margin` mm inside its face's edges (never past the centre).
    #[must_use]
    pub fn clamp_point(&self, p: GraspPoint, margin: f32) -> GraspPoint {
        let h = self.face_half(p.face);
        let m = Vec2::splat(margin).min(h);
        GraspPoint {
            face: p.face,
            uv: p.uv.clamp(-(h - m), h - m),
        }
    }

    /// Where `ray` enters the box, if it does (slab test in the box's frame).
    #[must_use]
    pub fn intersect(&self, ray: &Ray) -> Option<BoxHit> {
        let rt = self.rot.transpose();
        let o = rt * (ray.origin - self.center);
        let d = rt * ray.dir;
        let mut t_in = f32::NEG_INFINITY;
        let mut t_out = f32::INFINITY;
        let mut face = 0u8;
        for axis in 0..3 {
            let h = self.half[axis];
            if d[axis].abs() < 1e-9 {
                if o[axis].abs() > h {
                    return None;
                }
                continue;
            }
            let t1 = (-h - o[axis]) / d[axis];
            let t2 = (h - o[axis]) / d[axis];
            let (near, far, near_face) = if t1 < t2 {
                (t1, t2, axis as u8 * 2 + 1) // enters through −axis
            } else {
                (t2, t1, axis as u8 * 2) // enters through +axis
            };
            if near > t_in {
                t_in = near;
                face = near_face;
            }
            t_out = t_out.min(far);
        }
        if t_in > t_out || t_out < 0.0 || !t_in.is_finite() {
            return None;
        }
        let t = t_in.max(0.0);
        let local = o + d * t;
        let (u, v) = face_tangents(face);
        Some(BoxHit {
            t,
            point: GraspPoint {
                face,
                uv: Vec2::new(u.dot(local), v.dot(local)),
            },
        })
    }
}

/// The box and its grasp points: what the demo edits. [`GraspScene::grasp`] is what the solver
/// is given.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspScene {
    /// The object.
    pub object: BoxObject,
    /// One grasp point per finger, in finger order.
    pub points: Vec<GraspPoint>,
    /// Per grasp point, the target's rotation relative to its face's frame ([`BoxObject::
    /// target_frame`]); missing entries are the identity. A fingertip without a contact sphere
    /// must meet its whole frame, not only a point and a normal: its scene keeps the frame the
    /// fingertip had where the box was made ([`scene_at`]), relative to its face, as the point
    /// moves.
    pub turns: Vec<Mat3>,
}

impl GraspScene {
    /// The target frames, one per grasp point.
    #[must_use]
    pub fn targets(&self) -> Vec<Pose> {
        self.points
            .iter()
            .enumerate()
            .map(|(k, p)| self.target(k, p))
            .collect()
    }

    /// The target frame of grasp point `p` as finger `k`'s.
    #[must_use]
    pub fn target(&self, k: usize, p: &GraspPoint) -> Pose {
        let f = self.object.target_frame(p);
        match self.turns.get(k) {
            Some(turn) => Pose::new(f.rot * *turn, f.pos),
            None => f,
        }
    }

    /// The grasp the solver is given.
    pub fn grasp(&self) -> Result<Grasp> {
        Grasp::new(self.targets())
    }

    /// The opening scene of the RX90 + MA-I demo: a 230 × 116 × 70 mm box standing on its long
    /// side in front of the robot, fingers 1–3 on one large face, finger 4 (the thumb) on the
    /// other. `tests/opening_scene.rs` checks that the paper's method grasps it from scratch
    /// without collisions (the table under it, the obstacle beside it).
    #[must_use]
    pub fn rx90_mai_default() -> GraspScene {
        DEFAULT_SCENE.clone_scene()
    }
}

struct SceneConst {
    center: [f32; 3],
    yaw_deg: f32,
    roll_deg: f32,
    half: [f32; 3],
    points: [(u8, [f32; 2]); 4],
}

impl SceneConst {
    fn clone_scene(&self) -> GraspScene {
        GraspScene {
            object: BoxObject {
                center: Vec3::from(self.center),
                rot: Mat3::from_rotation_z(self.yaw_deg.to_radians())
                    * Mat3::from_rotation_x(self.roll_deg.to_radians()),
                half: Vec3::from(self.half),
            },
            points: self
                .points
                .iter()
                .map(|&(face, uv)| GraspPoint {
                    face,
                    uv: Vec2::from(uv),
                })
                .collect(),
            turns: Vec::new(),
        }
    }
}

/// Found by a search over hand postures (fingers 1–3 on the top face, the thumb underneath),
/// snapped upright, then turned onto its side so that it can stand on a table (the turns tried:
/// `tests/opening_scene.rs`, ignored test).
const DEFAULT_SCENE: SceneConst = SceneConst {
    center: [660.0, 88.0, 285.0],
    yaw_deg: -75.6,
    roll_deg: -90.0,
    half: [115.0, 58.0, 35.0],
    points: [
        (4, [-86.3, 29.0]),
        (4, [-5.2, -29.0]),
        (4, [86.3, 29.0]),
        (5, [6.5, -2.9]),
    ],
};

/// A scene for any model around configuration `q`, reachable by construction as far as
/// positions go: the grasp points are the fingertips of `q`, each on the face of an
/// axis-aligned box whose outward normal is closest to that fingertip's (−z); the box's planes
/// pass through them. Only the normals differ from `q`'s, which a warm start from it then
/// fixes when the fingertips' spheres allow.
#[must_use]
pub fn scene_at(model: &HandArm, q: &[f32]) -> GraspScene {
    let tips = model.fingertips(q);
    let faces: Vec<u8> = tips
        .iter()
        .map(|t| {
            let n = -t.z_axis();
            (0..6u8)
                .max_by(|&a, &b| face_normal(a).dot(n).total_cmp(&face_normal(b).dot(n)))
                .unwrap_or(0)
        })
        .collect();
    let k = tips.len().max(1) as f32;
    let mean = tips.iter().map(|t| t.pos).sum::<Vec3>() / k;
    let spread = tips
        .iter()
        .map(|t| (t.pos - mean).abs())
        .fold(Vec3::ZERO, Vec3::max);
    let mut center = mean;
    let mut half = Vec3::ZERO;
    for axis in 0..3 {
        let on = |face: u8| {
            let v: Vec<f32> = tips
                .iter()
                .zip(&faces)
                .filter(|(_, &f)| f == face)
                .map(|(t, _)| t.pos[axis])
                .collect();
            (!v.is_empty()).then(|| v.iter().sum::<f32>() / v.len() as f32)
        };
        let default_half = (spread[axis] + 25.0).max(30.0);
        let (plus, minus) = (on(axis as u8 * 2), on(axis as u8 * 2 + 1));
        let (c, h) = match (plus, minus) {
            (Some(p), Some(m)) if p - m > 20.0 => (0.5 * (p + m), 0.5 * (p - m)),
            (Some(p), _) => (p - default_half, default_half),
            (None, Some(m)) => (m + default_half, default_half),
            (None, None) => (mean[axis], default_half),
        };
        center[axis] = c;
        half[axis] = h;
    }
    let object = BoxObject {
        center,
        rot: Mat3::IDENTITY,
        half,
    };
    let points: Vec<GraspPoint> = tips
        .iter()
        .zip(&faces)
        .map(|(t, &face)| {
            let (u, v) = face_tangents(face);
            let l = t.pos - center;
            object.clamp_point(
                GraspPoint {
                    face,
                    uv: Vec2::new(u.dot(l), v.dot(l)),
                },
                0.0,
            )
        })
        .collect();
    // A fingertip without a contact sphere keeps its frame at `q` relative to its face (the
    // face's frame alone fixes a roll about the normal it may not be able to make).
    let tip_frames = model
        .fingers()
        .iter()
        .any(|f| matches!(f.contact, crate::kinematics::Contact::TipFrame));
    let turns = if tip_frames {
        model
            .fingers()
            .iter()
            .zip(tips.iter().zip(&points))
            .map(|(f, (t, p))| match f.contact {
                crate::kinematics::Contact::TipFrame => {
                    orthonormalize(object.target_frame(p).rot.transpose() * t.rot)
                }
                crate::kinematics::Contact::Sphere { .. } => Mat3::IDENTITY,
            })
            .collect()
    } else {
        Vec::new()
    };
    GraspScene {
        object,
        points,
        turns,
    }
}

/// Object pose as the panel edits it: centre (mm) and Z–Y–X Euler angles (degrees).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ObjectPose {
    /// Centre (mm).
    pub center: [f32; 3],
    /// Yaw about z (degrees).
    pub yaw: f32,
    /// Pitch about y (degrees).
    pub pitch: f32,
    /// Roll about x (degrees).
    pub roll: f32,
}

impl ObjectPose {
    pub(super) fn rotation(&self) -> Mat3 {
        Mat3::from_rotation_z(self.yaw.to_radians())
            * Mat3::from_rotation_y(self.pitch.to_radians())
            * Mat3::from_rotation_x(self.roll.to_radians())
    }
}

/// Z–Y–X Euler angles (degrees) of a rotation: `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
#[must_use]
pub fn euler_zyx(r: Mat3) -> (f32, f32, f32) {
    let pitch = (-r.x_axis.z).clamp(-1.0, 1.0).asin();
    let yaw = r.x_axis.y.atan2(r.x_axis.x);
    let roll = r.y_axis.z.atan2(r.z_axis.z);
    (yaw.to_degrees(), pitch.to_degrees(), roll.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_enters_the_face_it_points_at() {
        let b = BoxObject {
            center: Vec3::new(10.0, 20.0, 30.0),
            rot: Mat3::from_rotation_z(0.3),
            half: Vec3::new(5.0, 6.0, 7.0),
        };
        for face in 0..6u8 {
            let p = GraspPoint {
                face,
                uv: Vec2::new(1.0, -2.0),
            };
            let w = b.world_point(&p);
            let n = b.world_normal(&p);
            let ray = Ray {
                origin: w + n * 50.0,
                dir: -n,
            };
            let hit = b.intersect(&ray).expect("hits");
            assert_eq!(hit.point.face, face);
            assert!((hit.point.uv - p.uv).length() < 1e-3);
            assert!((hit.t - 50.0).abs() < 1e-3);
            let f = b.target_frame(&p);
            assert!((f.rot.determinant() - 1.0).abs() < 1e-5);
            assert!((f.z_axis() + n).length() < 1e-6);
        }
    }
}
