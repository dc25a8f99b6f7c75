//! The demo's opening scene for the RX90 + MA-I: a box standing on a table that the paper's
//! method grasps from scratch without collisions. `turns_of_the_flat_box` (ignored: a minute)
//! is how `scene::DEFAULT_SCENE` was chosen: the earlier scene (a box lying flat, the thumb
//! underneath, which no table allows) turned onto its sides; the tests beside it check it.

use glam::{Mat3, Vec2, Vec3};
use graspik::demo::scene::{GraspPoint, GraspScene};
use graspik::demo::Demo;

fn clock() -> f64 {
    0.0
}

#[test]
#[ignore = "a minute; prints how each turn of the flat box fares"]
fn turns_of_the_flat_box() {
    let model = graspik::rx90_mai();
    let mut base = GraspScene::rx90_mai_default();
    // Back to the flat box (the opening scene is it turned by −90° about its long axis).
    base.object.rot *= Mat3::from_rotation_x(90f32.to_radians());
    for roll in [90.0f32, -90.0] {
        for dyaw in [0.0f32, 15.0, -15.0, 30.0, -30.0, 180.0] {
            for dz in [0.0f32, -60.0, 60.0] {
                let mut s = base.clone();
                s.object.rot = Mat3::from_rotation_z(dyaw.to_radians())
                    * base.object.rot
                    * Mat3::from_rotation_x(roll.to_radians());
                s.object.center.z += dz;
                let d = Demo::open(model.clone(), s.clone(), &clock).unwrap();
                let p = d.run().solution.clone().unwrap();
                println!(
                    "roll {roll} dyaw {dyaw} dz {dz}: found {} {:?} it {} clear {:?} {:?}",
                    p.found, p.ended, p.iterations, p.clearance_mm, p.closest
                );
            }
        }
    }
}

#[test]
fn the_opening_grasp_is_taken_without_collisions() {
    let d = Demo::preset(&clock);
    let sol = d.run().solution.clone().expect("solved before it is shown");
    assert_eq!(d.run().method, graspik::Method::Paper);
    assert!(
        sol.found,
        "{:?} after {} iterations",
        sol.ended, sol.iterations
    );
    // Forward kinematics of the answer meets the targets.
    let tips = d.model().fingertips(&sol.joints);
    for (t, g) in tips.iter().zip(d.scene.targets()) {
        assert!((t.pos - g.pos).length() < 1.0, "{} vs {}", t.pos, g.pos);
    }
    // The box stands on the table: the table's top is the box's lowest point.
    let o = d.scene.object;
    let lowest = (0..8)
        .map(|c| {
            let s = Vec3::new(
                if c & 1 == 0 { -1.0 } else { 1.0 },
                if c & 2 == 0 { -1.0 } else { 1.0 },
                if c & 4 == 0 { -1.0 } else { 1.0 },
            );
            (o.center + o.rot * (s * o.half)).z
        })
        .fold(f32::INFINITY, f32::min);
    let t = d.world.table;
    assert!(
        (t.center.z + t.half.z - lowest).abs() < 0.01,
        "table top {} vs box bottom {lowest}",
        t.center.z + t.half.z
    );
    // Every fingertip target is on a vertical face (none under the box, in the table).
    for p in &d.scene.targets() {
        assert!(p.z_axis().z.abs() < 1e-3, "target normal {}", p.z_axis());
    }
    // Clear of the table, the obstacle, the box and itself, by the solver's judge and by an
    // independent check of the arm: every arm frame above the table where it is over it.
    assert!(
        sol.clearance_mm.is_some_and(|c| c >= 0.0),
        "clearance {:?} ({:?})",
        sol.clearance_mm,
        sol.closest
    );
    let frames = d.model().forward(&sol.joints);
    let top = t.center.z + t.half.z;
    for f in frames.arm.iter().chain(frames.fingers.iter().flatten()) {
        let over =
            (f.pos.x - t.center.x).abs() < t.half.x && (f.pos.y - t.center.y).abs() < t.half.y;
        assert!(
            !over || f.pos.z > top,
            "a frame at {} is inside the table",
            f.pos
        );
    }
}

#[test]
#[ignore = "a scan for the drags whose kinematic answer collides"]
fn scan_drags() {
    use glam::Vec2;
    let base = Demo::preset(&clock);
    for k in 0..4 {
        for face in 0..6u8 {
            for (du, dv) in [(0.0, 0.0), (0.5, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.0, -0.5)] {
                let h = base.scene.object.face_half(face);
                let p = graspik::demo::scene::GraspPoint {
                    face,
                    uv: Vec2::new(du * h.x, dv * h.y),
                };
                let mut r = Vec::new();
                for on in [false, true] {
                    let mut d = Demo::preset(&clock);
                    d.budget_ms = f64::INFINITY;
                    d.world.collisions = on;
                    d.set_point(k, p, 0.0).unwrap();
                    d.tick(16.0, &clock);
                    d.seek(f64::MAX);
                    let mut list = graspik::demo::draw::DrawList::default();
                    d.build(&mut list);
                    let sol = d.run().solution.clone().unwrap();
                    r.push((sol.found, d.contacts().colliding_links.len()));
                }
                if r[0].0 && r[0].1 > 0 && r[1].0 {
                    println!(
                        "finger {k} face {face} uv {:?}: off {:?} on {:?}",
                        p.uv, r[0], r[1]
                    );
                }
            }
        }
    }
}

/// Finger 1's grasp point moved round the corner onto the box's end face (−x, beside the
/// fingers' face): the kinematic answer puts links through the box; the collision-aware one
/// is clear. (The thumb's face itself is out of the fingers' reach round a 70 mm box.)
#[test]
fn finger_one_on_the_far_side_collides_unless_collisions_are_on() {
    for on in [false, true] {
        let mut d = Demo::preset(&clock);
        d.budget_ms = f64::INFINITY;
        let far = 1;
        assert!(d.scene.points.iter().all(|p| p.face != far));
        d.world.collisions = on;
        d.set_point(
            0,
            GraspPoint {
                face: far,
                uv: Vec2::ZERO,
            },
            0.0,
        )
        .unwrap();
        d.tick(16.0, &clock);
        d.seek(f64::MAX);
        let mut list = graspik::demo::draw::DrawList::default();
        d.build(&mut list);
        let sol = d.run().solution.clone().unwrap();
        assert!(sol.found, "collisions {on}: {:?}", sol.ended);
        let c = d.contacts();
        // Independently of the contacts: the solver's own clearance (checked with collisions
        // on, judged after the fact here when off).
        let env = d.world.environment(&d.scene).unwrap();
        let clear = env.clearance(&d.model().forward(&sol.joints)).min_mm;
        if on {
            assert!(
                c.colliding.is_empty() && clear >= -1.0,
                "clear {clear}: {:?}",
                c.colliding_links
            );
        } else {
            assert!(!c.colliding.is_empty() && clear < -1.0, "clear {clear}");
            // The red instances drawn are those links' solids.
            let red = list
                .instances
                .iter()
                .flatten()
                .filter(|i| i.color[0] > 0.9 && i.color[1] < 0.1)
                .count();
            assert!(red > 0, "no red instance drawn");
        }
    }
}

/// The demo opened on `model`: its opening grasp solved to the end, found, with no note.
fn opened(model: graspik::HandArm) -> (Demo, graspik::Solution) {
    let mut d = Demo::preset(&clock);
    d.set_model(model, 0.0).unwrap();
    d.budget_ms = f64::INFINITY;
    d.tick(16.0, &clock);
    d.seek(f64::MAX);
    assert!(d.opening_note.is_none(), "{:?}", d.opening_note);
    let sol = d.run().solution.clone().unwrap();
    assert!(
        sol.found,
        "{:?} after {} iterations",
        sol.ended, sol.iterations
    );
    (d, sol)
}

/// The UR5 + Allegro (the README's import) opens on a box made from the robot itself, solved
/// before it is shown: found, on target by forward kinematics, clear of everything.
#[test]
fn an_imported_hand_arm_opens_on_a_grasp_it_can_take() {
    use graspik::kinematics::urdf::{from_urdf_mounted, Mount, UrdfOptions};
    const UR5: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ur5/ur5.urdf"));
    const ALLEGRO: &str = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/robots/allegro_hand_right/allegro_hand_description_right.urdf"
    ));
    let mount = Mount {
        link: "ee_link".into(),
        xyz_mm: [0.0, 0.0, 95.0],
        rpy_deg: [0.0; 3],
    };
    let options = UrdfOptions {
        continuous_range_deg: 360.0,
        ..UrdfOptions::default()
    };
    let model = from_urdf_mounted(UR5, ALLEGRO, &mount, &options)
        .unwrap()
        .build()
        .unwrap();
    let (mut d, sol) = opened(model);
    let tips = d.model().fingertips(&sol.joints);
    let targets = d.scene.targets();
    for (a, t) in targets.iter().enumerate() {
        assert!((tips[a].pos - t.pos).length() < 1.0);
        for u in &targets[a + 1..] {
            assert!((t.pos - u.pos).length() >= 12.0, "grasp points apart");
        }
    }
    let env = d.world.environment(&d.scene).unwrap();
    let clear = env.clearance(&d.model().forward(&sol.joints));
    assert!(clear.min_mm >= -1.0, "{clear:?}");
    let mut list = graspik::demo::draw::DrawList::default();
    d.build(&mut list);
    assert!(d.contacts().colliding.is_empty());
}

/// A four-finger hand of our own without contact spheres (the browser test's), on the UR5 at
/// `ee_link` with mount `0,0,20,0,90,0`: it opens on a solved grasp, points apart.
#[test]
fn a_hand_without_contact_spheres_opens_on_a_solved_grasp() {
    use graspik::kinematics::urdf::{from_urdf_mounted, Mount, UrdfOptions};
    const UR5: &str = include_str!(concat!(env!("CARGO_MANIFEST_DIR"), "/robots/ur5/ur5.urdf"));
    const HAND: &str = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/browser/fixtures/four_finger_hand.urdf"
    ));
    let mount = Mount {
        link: "ee_link".into(),
        xyz_mm: [0.0, 0.0, 20.0],
        rpy_deg: [0.0, 90.0, 0.0],
    };
    let model = from_urdf_mounted(UR5, HAND, &mount, &UrdfOptions::default())
        .unwrap()
        .build()
        .unwrap();
    let (d, _) = opened(model);
    let targets = d.scene.targets();
    for (a, t) in targets.iter().enumerate() {
        for u in &targets[a + 1..] {
            assert!((t.pos - u.pos).length() >= 12.0, "grasp points apart");
        }
    }
    assert!(d.contacts().colliding.is_empty());
}
