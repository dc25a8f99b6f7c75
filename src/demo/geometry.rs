//! Drawing the collision world: the table and the obstacle as the boxes they are, the robot's
//! collision solids (the geometry toggle), and in red the solids of every link in collision.

use glam::Vec3;

use super::draw::{srgb, DrawList, Shape};
use super::world::{Contacts, World};
use crate::collision::{Body, Primitive, RobotGeometry};
use crate::kinematics::TreeFrames;

/// Colour of links in collision (sRGB hex), also the page's.
pub const COLLISION_COLOR: u32 = 0xff2d2d;
/// Colour of the collision geometry when shown and clear.
pub const GEOMETRY_COLOR: u32 = 0x7f9cc4;

fn color4(rgb: [f32; 3], glow: f32) -> [f32; 4] {
    [rgb[0], rgb[1], rgb[2], 1.0 + glow]
}

/// The table (a top and its body) and the obstacle.
pub fn add_world(list: &mut DrawList, world: &World) {
    let t = &world.table;
    let top = 12.0f32.min(t.half.z);
    // The body a little inside the top's edge, the top a lighter slab.
    list.add(
        Shape::Cube,
        t.rot,
        Vec3::new(t.half.x - 12.0, t.half.y - 12.0, t.half.z - top * 0.5).max(Vec3::ONE),
        t.center - t.rot.z_axis * (top * 0.5),
        color4(srgb(0x4a3f35), 0.0),
    );
    list.add(
        Shape::Cube,
        t.rot,
        Vec3::new(t.half.x, t.half.y, top * 0.5),
        t.center + t.rot.z_axis * (t.half.z - top * 0.5),
        color4(srgb(0x8a7560), 0.0),
    );
    let o = &world.obstacle;
    list.add(
        Shape::Cube,
        o.rot,
        o.half,
        o.center,
        color4(srgb(0x4f6d8f), 0.05),
    );
}

/// The solids of `body` at `frames`, in `color`, a hair larger than they are so that they
/// show over the links they cover.
fn add_body(list: &mut DrawList, body: &Body, frames: &TreeFrames, color: [f32; 4]) {
    let at = frames.frame(&body.frame);
    for s in &body.solids {
        let pose = at.mul(&s.local);
        let grow = 1.02;
        match s.primitive {
            Primitive::Sphere(r) => list.ball(pose.pos, r * grow, color),
            Primitive::Box(h) => list.add(Shape::Cube, pose.rot, h * grow, pose.pos, color),
            Primitive::Cylinder(r, h) => list.add(
                Shape::Cylinder,
                pose.rot,
                Vec3::new(r * grow, r * grow, 2.0 * h * grow),
                pose.pos,
                color,
            ),
            Primitive::Capsule(r, h) => {
                let z = pose.rot.z_axis * h;
                list.rod(pose.pos - z, pose.pos + z, r * grow, color);
                list.ball(pose.pos - z, r * grow, color);
                list.ball(pose.pos + z, r * grow, color);
            }
            Primitive::Halfspace => {}
        }
    }
}

/// The robot's collision solids: every body when `all` (the geometry toggle), otherwise only
/// those in collision, in red.
pub fn add_collision_geometry(
    list: &mut DrawList,
    robot: &RobotGeometry,
    frames: &TreeFrames,
    contacts: &Contacts,
    all: bool,
) {
    let red = color4(srgb(COLLISION_COLOR), 0.45);
    let clear = color4(srgb(GEOMETRY_COLOR), 0.0);
    for (i, body) in robot.bodies.iter().enumerate() {
        let hit = contacts.colliding.contains(&i);
        if hit {
            add_body(list, body, frames, red);
        } else if all {
            add_body(list, body, frames, clear);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_body_draws_finite_instances() {
        let model = crate::rx90_mai();
        let robot = RobotGeometry::of(&model);
        let frames = model.forward(&model.mid_configuration());
        let mut list = DrawList::default();
        let contacts = Contacts {
            colliding: vec![0],
            ..Contacts::default()
        };
        add_collision_geometry(&mut list, &robot, &frames, &contacts, true);
        let solids: usize = robot.bodies.iter().map(|b| b.solids.len()).sum();
        assert!(list.instance_count() >= solids);
        for inst in list.instances.iter().flatten() {
            assert!(inst.cols.iter().flatten().all(|v| v.is_finite()));
        }
        // Body 0 collides: its solids are red, the others the geometry colour.
        let red = color4(srgb(COLLISION_COLOR), 0.45);
        let n_red = list
            .instances
            .iter()
            .flatten()
            .filter(|i| i.color == red)
            .count();
        assert!(n_red >= robot.bodies[0].solids.len() && n_red < list.instance_count());
    }
}
