//! Signed distances between two placed solids (mm): closed forms for spheres, capsules and
//! boxes against each other and half-spaces, parry3d for the rest, and the bounding tests of
//! the broad phase. Negative when they penetrate (minus the depth of the deepest point).

use glam::Vec3;

use super::shape::{from_parry, to_parry, Primitive, Solid};
use crate::kinematics::Pose;

/// The distance of two solids and their closest (or deepest) points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Touch {
    /// Signed distance (mm).
    pub distance: f32,
    /// The closest point on the first solid (world, mm).
    pub point: Vec3,
    /// The closest point on the second.
    pub other_point: Vec3,
    /// Unit normal from the first towards the second.
    pub normal: Vec3,
}

/// Whether a ball of radius `r` about `centre` is surely farther than `margin` from solid `b`
/// at `pb`, by `b`'s bound.
pub(super) fn far_ball(centre: Vec3, r: f32, pb: &Pose, b: &Solid, margin: f32) -> bool {
    match b.primitive {
        Primitive::Halfspace => pb.rot.z_axis.dot(centre - pb.pos) - r > margin,
        // A box's bounding sphere is loose (a flat box is mostly far from its corners): the
        // ball's centre's exact distance to it.
        Primitive::Box(h) => box_sdf(pb.inverse().transform_point(centre), h).0 - r > margin,
        _ => (centre - pb.pos).length() - r - b.primitive.bound() > margin,
    }
}

/// Whether two solids at these poses are surely farther apart than `margin` by their bounds.
pub(super) fn far(pa: &Pose, a: &Solid, pb: &Pose, b: &Solid, margin: f32) -> bool {
    match (&a.primitive, &b.primitive) {
        (Primitive::Halfspace, _) => far_ball(pb.pos, b.primitive.bound(), pa, a, margin),
        (_, Primitive::Box(h)) => match segment_of(pa, &a.primitive) {
            Some((a0, a1, r)) => {
                let inv = pb.inverse();
                slab_bound(inv.transform_point(a0), inv.transform_point(a1), *h) - r > margin
            }
            None => far_ball(pa.pos, a.primitive.bound(), pb, b, margin),
        },
        _ => far_ball(pa.pos, a.primitive.bound(), pb, b, margin),
    }
}

/// A lower bound of the distance from segment `[l0, l1]` (in a box's frame) to the box of
/// half-extents `h`: how far the whole segment lies beyond one of the box's face planes.
fn slab_bound(l0: Vec3, l1: Vec3, h: Vec3) -> f32 {
    let beyond = (l0.min(l1) - h).max(-l0.max(l1) - h);
    beyond.max_element()
}

/// The contact of two placed solids if closer than `margin`.
pub(super) fn contact(pa: &Pose, a: &Solid, pb: &Pose, b: &Solid, margin: f32) -> Option<Touch> {
    let prediction = if margin.is_finite() {
        margin.max(0.0)
    } else {
        f32::MAX
    };
    if let Some(p) = closed_form(pa, a, pb, b) {
        return (p.distance < margin).then_some(p);
    }
    // parry3d 0.31 answers (convex, half-space) as if the half-space were mirrored through
    // the convex shape's frame (tests/collision.rs found it); (half-space, convex) is right,
    // so a half-space always goes first.
    let flip = matches!(b.primitive, Primitive::Halfspace);
    let (p1, s1, p2, s2) = if flip { (pb, b, pa, a) } else { (pa, a, pb, b) };
    let c = parry3d::query::contact(
        &to_parry(p1),
        s1.shape.as_ref(),
        &to_parry(p2),
        s2.shape.as_ref(),
        prediction,
    )
    .ok()
    .flatten()?;
    if c.dist >= margin || c.dist.is_nan() {
        return None;
    }
    let (point, other_point, normal) = if flip {
        (c.point2, c.point1, c.normal2)
    } else {
        (c.point1, c.point2, c.normal1)
    };
    Some(Touch {
        distance: c.dist,
        point: from_parry(point),
        other_point: from_parry(other_point),
        normal: from_parry(normal),
    })
}
/// The signed distance (mm) between two solids placed in the world by their `local` poses:
/// negative when they penetrate (minus the depth).
#[must_use]
pub fn signed_distance(a: &Solid, b: &Solid) -> f32 {
    contact(&a.local, a, &b.local, b, f32::INFINITY).map_or(f32::INFINITY, |p| p.distance)
}

/// A sphere's or a capsule's segment in the world: its ends and radius.
fn segment_of(p: &Pose, prim: &Primitive) -> Option<(Vec3, Vec3, f32)> {
    match *prim {
        Primitive::Sphere(r) => Some((p.pos, p.pos, r)),
        Primitive::Capsule(r, h) => {
            let z = p.rot.z_axis * h;
            Some((p.pos - z, p.pos + z, r))
        }
        _ => None,
    }
}

/// The closest points of segments `[p1, q1]` and `[p2, q2]` (Ericson, *Real-Time Collision
/// Detection*, 5.1.9): `(c1, c2)`.
fn closest_on_segments(p1: Vec3, q1: Vec3, p2: Vec3, q2: Vec3) -> (Vec3, Vec3) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.dot(d1), d2.dot(d2), d2.dot(r));
    let eps = 1e-12;
    let (s, t) = if a <= eps && e <= eps {
        (0.0, 0.0)
    } else if a <= eps {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(r);
        if e <= eps {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s = if denom > eps {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    (p1 + d1 * s, p2 + d2 * t)
}

/// The contact of spheres and capsules with each other or with a half-space in closed form
/// (they are most of a robot's geometry; parry3d's general GJK is slower for them). `None`
/// for the other pairs.
fn closed_form(pa: &Pose, a: &Solid, pb: &Pose, b: &Solid) -> Option<Touch> {
    let (a0, a1, ra) = segment_of(pa, &a.primitive)?;
    let proximity = |distance: f32, point: Vec3, other_point: Vec3, normal: Vec3| Touch {
        distance,
        point,
        other_point,
        normal,
    };
    if let Primitive::Box(h) = b.primitive {
        return Some(segment_box(a0, a1, ra, pb, h, &proximity));
    }
    if let Primitive::Halfspace = b.primitive {
        let n = pb.rot.z_axis;
        let (h0, h1) = (n.dot(a0 - pb.pos), n.dot(a1 - pb.pos));
        let (x, h) = if h1 < h0 { (a1, h1) } else { (a0, h0) };
        return Some(proximity(h - ra, x - n * ra, x - n * h, -n));
    }
    let (b0, b1, rb) = segment_of(pb, &b.primitive)?;
    let (c1, c2) = closest_on_segments(a0, a1, b0, b1);
    let d = c2 - c1;
    let len = d.length();
    let normal = if len > 1e-9 {
        d / len
    } else {
        // Axes crossing: any direction across the first segment.
        (a1 - a0).any_orthonormal_vector()
    };
    Some(proximity(
        len - ra - rb,
        c1 + normal * ra,
        c2 - normal * rb,
        normal,
    ))
}

/// Signed distance from `p` to the box of half-extents `h` centred at the origin (its own
/// frame), with the closest point on its surface and the outward normal there.
pub(crate) fn box_sdf(p: Vec3, h: Vec3) -> (f32, Vec3, Vec3) {
    let q = p.abs() - h;
    if q.max_element() > 0.0 {
        let c = p.clamp(-h, h);
        let d = p - c;
        let len = d.length();
        (len, c, if len > 0.0 { d / len } else { Vec3::X })
    } else {
        let i = if q.x >= q.y && q.x >= q.z {
            0
        } else if q.y >= q.z {
            1
        } else {
            2
        };
        let mut c = p;
        let sign = if p[i] < 0.0 { -1.0 } else { 1.0 };
        c[i] = sign * h[i];
        let mut n = Vec3::ZERO;
        n[i] = sign;
        (q[i], c, n)
    }
}

/// A sphere's or capsule's segment `[a0, a1]` of radius `r` against a box (half-extents `h`)
/// at `pb`: the signed distance function of a convex box is convex along the segment, so a
/// golden-section search finds its minimum (to 10⁻⁵ of the segment's length, 28 steps).
fn segment_box(
    a0: Vec3,
    a1: Vec3,
    r: f32,
    pb: &Pose,
    h: Vec3,
    proximity: &dyn Fn(f32, Vec3, Vec3, Vec3) -> Touch,
) -> Touch {
    let inv = pb.inverse();
    let (l0, l1) = (inv.transform_point(a0), inv.transform_point(a1));
    let f = |t: f32| box_sdf(l0.lerp(l1, t), h).0;
    let (mut lo, mut hi) = (0.0f32, 1.0f32);
    if (l1 - l0).length_squared() > 0.0 {
        let g = 0.618_034_f32;
        let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..28 {
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
    }
    // The best of the bracket's middle and the two ends (the minimum may sit at an end).
    let t = [0.5 * (lo + hi), 0.0, 1.0]
        .into_iter()
        .min_by(|x, y| f(*x).total_cmp(&f(*y)))
        .expect("three candidates");
    let x = l0.lerp(l1, t);
    let (d, c, n) = box_sdf(x, h);
    let (xw, cw, nw) = (pb.transform_point(x), pb.transform_point(c), pb.rot * n);
    proximity(d - r, xw - nw * r, cw, -nw)
}
