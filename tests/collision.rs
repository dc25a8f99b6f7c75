//! The collision layer against independent computations: its signed distances (closed forms
//! for spheres, capsules, boxes and half-spaces; parry3d for the rest) against dense sampling
//! and against parry3d's GJK/EPA on random poses, covering spheres against every STL vertex, the checked pairs
//! (allowed ones skipped, only those), self-collision of crossed fingers, and found answers in
//! a scene re-judged by an independent distance check (segment sampling, not parry).
#![cfg(not(target_arch = "wasm32"))]

use std::sync::Arc;

use glam::{Mat3, Vec3};
use graspik::collision::{
    Collider, CollisionTolerances, Environment, Obstacle, Other, Primitive, Scene, Solid,
};
use graspik::kinematics::{cover_points, Pose};
use graspik::solver::sampling::SplitMix64;
use graspik::{rx90_mai, Grasp, HandArm, Method, Start};

fn rng_vec(rng: &mut SplitMix64, s: f32) -> Vec3 {
    Vec3::new(rng.range(-s, s), rng.range(-s, s), rng.range(-s, s))
}

fn rng_rot(rng: &mut SplitMix64) -> Mat3 {
    let axis = rng_vec(rng, 1.0).normalize_or(Vec3::Z);
    Mat3::from_axis_angle(axis, rng.range(-3.1, 3.1))
}

fn obstacle(json: &str) -> Obstacle {
    let v: serde_json::Value = serde_json::from_str(json).unwrap();
    Obstacle::from_value(&v, "test", true).unwrap()
}

/// Closest points of two segments, by dense sampling of one and the exact projection onto
/// the other: an independent upper bound on their distance, tight to the sampling step.
fn segment_distance(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3) -> f32 {
    let mut best = f32::INFINITY;
    let n = 2000;
    for i in 0..=n {
        let p = a0.lerp(a1, i as f32 / n as f32);
        let d = b1 - b0;
        let t = if d.length_squared() > 0.0 {
            ((p - b0).dot(d) / d.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((p - (b0 + d * t)).length());
    }
    best
}

/// A capsule's segment in the world.
fn segment(pose: &Pose, half: f32) -> (Vec3, Vec3) {
    (
        pose.transform_point(Vec3::new(0.0, 0.0, -half)),
        pose.transform_point(Vec3::new(0.0, 0.0, half)),
    )
}

/// Signed distance between two placed solids, each a sphere, capsule or half-space,
/// computed without parry.
fn independent(pa: &Pose, a: &Primitive, pb: &Pose, b: &Primitive) -> f32 {
    let seg = |p: &Pose, prim: &Primitive| match *prim {
        Primitive::Sphere(r) => (p.pos, p.pos, r),
        Primitive::Capsule(r, h) => {
            let (x, y) = segment(p, h);
            (x, y, r)
        }
        _ => unreachable!("spheres and capsules"),
    };
    match (a, b) {
        (_, Primitive::Halfspace) => {
            let (x, y, r) = seg(pa, a);
            let n = pb.rot.z_axis;
            n.dot(x - pb.pos).min(n.dot(y - pb.pos)) - r
        }
        _ => {
            let (a0, a1, ra) = seg(pa, a);
            let (b0, b1, rb) = seg(pb, b);
            segment_distance(a0, a1, b0, b1) - ra - rb
        }
    }
}

#[test]
fn sphere_capsule_and_halfspace_distances_match_sampling_and_parry() {
    let mut rng = SplitMix64::new(7);
    let env_of = |o: Obstacle| o;
    for trial in 0..300 {
        let a = match trial % 2 {
            0 => Primitive::Sphere(rng.range(1.0, 60.0)),
            _ => Primitive::Capsule(rng.range(1.0, 40.0), rng.range(0.0, 120.0)),
        };
        let b = match trial % 3 {
            0 => Primitive::Sphere(rng.range(1.0, 60.0)),
            1 => Primitive::Capsule(rng.range(1.0, 40.0), rng.range(1.0, 120.0)),
            _ => Primitive::Halfspace,
        };
        let pa = Pose::new(rng_rot(&mut rng), rng_vec(&mut rng, 150.0));
        let pb = Pose::new(rng_rot(&mut rng), rng_vec(&mut rng, 150.0));
        let expected = independent(&pa, &a, &pb, &b);
        let got = graspik::collision::signed_distance(
            &Solid::new(a.clone(), pa),
            &Solid::new(b.clone(), pb),
        );
        assert!(
            (got - expected).abs() < 0.05,
            "trial {trial}: {a:?} vs {b:?}: graspik {got} mm, segment sampling {expected} mm"
        );
        let parry = parry_distance(&pa, &a, &pb, &b);
        agrees_with_parry(got, parry, &format!("trial {trial}: {a:?} vs {b:?}"));
    }
    let _ = env_of;
}

/// parry3d's signed distance of two placed primitives (a half-space first: parry 0.31
/// mirrors the other order), as a second, independent implementation.
fn parry_distance(pa: &Pose, a: &Primitive, pb: &Pose, b: &Primitive) -> f32 {
    let pose = |p: &Pose| {
        let q = glam::Quat::from_mat3(&p.rot);
        parry3d::math::Pose::from_parts(
            parry3d::math::Vector::new(p.pos.x, p.pos.y, p.pos.z),
            parry3d::math::Rot3::from_xyzw(q.x, q.y, q.z, q.w),
        )
    };
    let (p1, s1, p2, s2) = if matches!(b, Primitive::Halfspace) {
        (pb, b, pa, a)
    } else {
        (pa, a, pb, b)
    };
    parry3d::query::contact(
        &pose(p1),
        s1.shape().as_ref(),
        &pose(p2),
        s2.shape().as_ref(),
        f32::MAX,
    )
    .unwrap()
    .unwrap()
    .dist
}

/// Apart or touching, the distance is the same whoever computes it. Penetrating, graspik
/// measures the depth of the deepest point of one solid inside the other (as the grasp
/// datasets measure penetration), parry3d the translation that separates them, which is never
/// smaller: the two agree for shallow contacts and graspik's depth never exceeds parry's.
fn agrees_with_parry(got: f32, parry: f32, what: &str) {
    let tol = 0.05 + 2e-3 * parry.abs();
    if got > -0.5 {
        assert!(
            (got - parry).abs() < tol,
            "{what}: graspik {got} mm, parry {parry} mm"
        );
    } else {
        assert!(
            got > parry - tol,
            "{what}: graspik {got} mm deeper than parry's {parry} mm"
        );
    }
}

#[test]
fn box_distances_match_a_brute_force_and_parry() {
    let mut rng = SplitMix64::new(11);
    for trial in 0..200 {
        let half = Vec3::new(
            rng.range(5.0, 80.0),
            rng.range(5.0, 80.0),
            rng.range(5.0, 80.0),
        );
        let pose = Pose::new(rng_rot(&mut rng), rng_vec(&mut rng, 100.0));
        let r = rng.range(1.0, 30.0);
        let h = if trial % 2 == 0 {
            0.0
        } else {
            rng.range(1.0, 100.0)
        };
        let prim = if h == 0.0 {
            Primitive::Sphere(r)
        } else {
            Primitive::Capsule(r, h)
        };
        let at = Pose::new(rng_rot(&mut rng), rng_vec(&mut rng, 250.0));
        // Brute force: the segment sampled densely, each point's exact distance to the box
        // (outside) or minus its depth (inside).
        let (a0, a1) = segment(&at, h);
        let mut expected = f32::INFINITY;
        for i in 0..=4000 {
            let local = pose
                .inverse()
                .transform_point(a0.lerp(a1, i as f32 / 4000.0));
            let q = local.abs() - half;
            expected = expected.min(q.max(Vec3::ZERO).length() + q.max_element().min(0.0) - r);
        }
        let got = graspik::collision::signed_distance(
            &Solid::new(prim.clone(), at),
            &Solid::new(Primitive::Box(half), pose),
        );
        assert!(
            (got - expected).abs() < 0.05,
            "trial {trial}: {prim:?} vs box {half}: graspik {got}, brute force {expected}"
        );
        let parry = parry_distance(&at, &prim, &pose, &Primitive::Box(half));
        agrees_with_parry(
            got,
            parry,
            &format!("trial {trial}: {prim:?} vs box {half}"),
        );
    }
}

#[test]
fn covering_spheres_contain_every_vertex_of_the_allegro_meshes() {
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/allegro_hand_right/meshes");
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let bytes = std::fs::read(&path).unwrap();
        let mesh = graspik::demo::meshes::parse_stl(&path.display().to_string(), &bytes).unwrap();
        let points: Vec<glam::DVec3> = mesh
            .positions
            .iter()
            .map(|p| glam::DVec3::from(p.map(f64::from)) * 1000.0)
            .collect();
        let spheres = cover_points(&points, 6);
        assert!(!spheres.is_empty() && spheres.len() <= 6);
        for p in &points {
            assert!(
                spheres.iter().any(|(c, r)| (*p - *c).length() <= *r),
                "{}: vertex {p} outside every covering sphere",
                path.display()
            );
        }
        files += 1;
    }
    assert!(
        files >= 10,
        "expected the Allegro's STL files in {}",
        dir.display()
    );
}

fn table_scene(allow_base: bool) -> Scene {
    let allow = if allow_base {
        r#", "allow": [["base", "table"]]"#
    } else {
        ""
    };
    Scene::from_json(&format!(
        r#"{{"obstacles": [{{"name": "table", "halfspace": {{"normal": [0, 0, 1], "offset_mm": -420}}}}]{allow}}}"#
    ))
    .unwrap()
}

#[test]
fn allowed_pairs_are_skipped_and_only_those() {
    let model = rx90_mai();
    let with = Collider::new(&model, table_scene(true), CollisionTolerances::default()).unwrap();
    let without =
        Collider::new(&model, table_scene(false), CollisionTolerances::default()).unwrap();
    let bodies = &with.robot().bodies;
    let base = bodies.iter().position(|b| b.link == "base").unwrap();
    assert_eq!(without.obstacle_pairs().len(), bodies.len());
    assert_eq!(with.obstacle_pairs().len(), bodies.len() - 1);
    assert!(!with.obstacle_pairs().contains(&(base, 0)));
    assert!(without.obstacle_pairs().contains(&(base, 0)));
    // The base column stands on the table (its capsule ends on it): the pair is within
    // 1 mm without the allowed pair, and absent with it.
    let frames = model.forward(&model.mid_configuration());
    let near = |c: Collider| {
        let mut prox = Vec::new();
        Environment::new(Arc::new(c), None).proximities(&frames, 1.0, &mut prox);
        prox.iter()
            .any(|p| p.body == base && p.other == Other::Obstacle(0))
    };
    assert!(near(without));
    assert!(!near(with));
    // An unknown name in `allow` is an error naming it.
    let bad =
        Scene::from_json(r#"{"obstacles": [], "allow": [["no_such_link", "table"]]}"#).unwrap();
    let e = Collider::new(&model, bad, CollisionTolerances::default()).unwrap_err();
    assert_eq!(e.at(), "allow[0]");
}

#[test]
fn crossed_fingers_collide_with_each_other() {
    let model = rx90_mai();
    let collider =
        Arc::new(Collider::new(&model, Scene::default(), CollisionTolerances::default()).unwrap());
    let env = Environment::new(collider.clone(), None);
    let mid = model.mid_configuration();
    let clear = env.clearance(&model.forward(&mid));
    assert!(clear.min_mm > 0.0, "mid configuration collides: {clear:?}");
    // The thumb (finger 4) closed against the other fingers: random finger postures, arm at
    // mid-range, until the independent check sees two fingers crossing by 2 mm or more.
    let mut rng = SplitMix64::new(3);
    let mut crossed = 0;
    for _ in 0..4000 {
        let mut q = mid.clone();
        for (i, v) in q.iter_mut().enumerate().skip(model.arm_dof()) {
            let (lo, hi) = model.limits(i);
            *v = rng.range(lo, hi);
        }
        let ind = independent_clearance(&collider, &model, &q);
        if ind > -2.0 {
            continue;
        }
        crossed += 1;
        let c = env.clearance(&model.forward(&q));
        assert!(
            (c.min_mm - ind).abs() < 0.1,
            "parry {} mm, independent {ind} mm",
            c.min_mm
        );
        let [x, y] = c.closest.unwrap();
        let finger = |name: &str| {
            let b = collider
                .robot()
                .bodies
                .iter()
                .find(|b| b.link == name)
                .unwrap();
            b.frame.finger
        };
        assert!(
            finger(&x).is_some() && finger(&y).is_some() && finger(&x) != finger(&y),
            "{x} vs {y}"
        );
        if crossed >= 5 {
            break;
        }
    }
    assert!(
        crossed >= 5,
        "only {crossed} crossed postures in 4000 draws"
    );
}

/// The independent check of a configuration: every checked pair of capsules and spheres
/// (the RX90 + MA-I is made of those) by segment sampling.
fn independent_clearance(collider: &Collider, model: &HandArm, q: &[f32]) -> f32 {
    let frames = model.forward(q);
    let bodies = &collider.robot().bodies;
    let frame = |i: usize| *frames.frame(&bodies[i].frame);
    let mut best = f32::INFINITY;
    for &(b, o) in collider.obstacle_pairs() {
        let ob = &collider.scene().obstacles[o].solid;
        for s in &bodies[b].solids {
            best = best.min(independent(
                &frame(b).mul(&s.local),
                &s.primitive,
                &ob.local,
                &ob.primitive,
            ));
        }
    }
    for &(i, j) in collider.self_pairs() {
        for a in &bodies[i].solids {
            for c in &bodies[j].solids {
                best = best.min(independent(
                    &frame(i).mul(&a.local),
                    &a.primitive,
                    &frame(j).mul(&c.local),
                    &c.primitive,
                ));
            }
        }
    }
    best
}

#[test]
fn found_in_a_scene_means_on_target_and_clear_by_an_independent_check() {
    let model = rx90_mai();
    let collider =
        Arc::new(Collider::new(&model, table_scene(true), CollisionTolerances::default()).unwrap());
    let env = Environment::new(collider.clone(), None);
    // Grasps made by configurations that are themselves collision-free (so that a
    // collision-free answer exists).
    let mut rng = SplitMix64::new(5);
    let mut grasps = Vec::new();
    while grasps.len() < 12 {
        let q = graspik::experiment::random_configuration(&model, &mut rng);
        if env.clearance(&model.forward(&q)).min_mm > 5.0 {
            grasps.push(Grasp::from_configuration(&model, &q));
        }
    }
    let mut found = [0usize; 3];
    for (m, method) in [Method::Fast, Method::Dls, Method::Paper]
        .into_iter()
        .enumerate()
    {
        let mut config = method.default_config();
        if method == Method::Paper {
            config = method.config(
                graspik::Tolerances {
                    max_iterations: 6000,
                    ..Default::default()
                },
                graspik::LimitMode::Exact,
            );
        }
        for (i, g) in grasps.iter().enumerate() {
            let sol = config
                .solve_in(&model, g, Start::Sequence, Some(&collider), None)
                .unwrap();
            let plain = config.solve(&model, g, Start::Sequence).unwrap();
            if method != Method::Fast {
                // The published methods run as they are: the same joints with or without a scene.
                assert_eq!(sol.joints, plain.joints, "{} grasp {i}", method.name());
            }
            let ind = independent_clearance(&collider, &model, &sol.joints);
            let reported = sol.clearance_mm.unwrap();
            assert!(
                (ind - reported).abs() < 0.1,
                "{} grasp {i}: parry {reported}, independent {ind}",
                method.name()
            );
            if sol.found {
                found[m] += 1;
                assert!(
                    ind >= -1.0,
                    "{} grasp {i} found but penetrates {ind} mm",
                    method.name()
                );
                let err = graspik::solver::finger_errors(&model, g.targets(), &sol.joints, 80.0);
                let f = err.iter().map(|e| e.objective).sum::<f32>() / err.len() as f32;
                assert!(f < 1e-5, "{} grasp {i} found with F = {f}", method.name());
            } else if plain.found && ind < -1.0 {
                assert_eq!(sol.ended.name(), "collision");
            }
        }
    }
    assert!(
        found[0] >= 9,
        "the fast solver found {} of 12 collision-free grasps",
        found[0]
    );
}

#[test]
fn scenes_and_objects_name_what_is_wrong() {
    let cases = [
        (
            r#"{"obstacles": [{"name": "t", "halfspace": {"normal": [0, 0, 0]}}]}"#,
            "obstacles[0].halfspace.normal",
        ),
        (
            r#"{"obstacles": [{"name": "b", "box": {"size_mm": [1, -2, 3]}}]}"#,
            "obstacles[0].box.size_mm[1]",
        ),
        (
            r#"{"obstacles": [{"name": "s", "sphere": {"radius_mm": "5"}}]}"#,
            "obstacles[0].sphere.radius_mm",
        ),
        (
            r#"{"obstacles": [{"sphere": {"radius_mm": 5}}]}"#,
            "obstacles[0].name",
        ),
        (r#"{"obstacles": [{"name": "x"}]}"#, "obstacles[0]"),
        (
            r#"{"obstacles": [{"name": "x", "sphere": {"radius_mm": 1}}, {"name": "x", "sphere": {"radius_mm": 1}}]}"#,
            "obstacles[1].name",
        ),
        (r#"{"obstacles": {}}"#, "obstacles"),
        (r#"{"obstacles": [], "allow": [["a"]]}"#, "allow[0]"),
        (
            r#"{"obstacles": [{"name": "c", "capsule": {"radius_mm": 1, "from_mm": [0, 0], "to_mm": [0, 0, 1]}}]}"#,
            "obstacles[0].capsule.from_mm",
        ),
    ];
    for (text, at) in cases {
        let e = Scene::from_json(text).unwrap_err();
        assert_eq!(e.at(), at, "{text}: {e}");
    }
    let g = graspik::io::parse_grasp(
        r#"{"fingertips": [{"position": [0, 0, 0], "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]}],
            "object": {"name": "floor", "halfspace": {"normal": [0, 0, 1]}}}"#,
    )
    .unwrap_err();
    assert_eq!(g.at(), "object.halfspace");
    let _ = obstacle(
        r#"{"name": "ok", "box": {"size_mm": [1, 2, 3], "xyz_mm": [0, 0, 0], "rpy_deg": [0, 0, 90]}}"#,
    );
}

#[test]
fn without_a_scene_nothing_changes() {
    let model = rx90_mai();
    let grasps = graspik::experiment::random_grasps(&model, 3, 6);
    for method in Method::ALL {
        let config = method.default_config();
        for (_, g) in &grasps {
            let a = config.solve(&model, g, Start::Sequence).unwrap();
            let b = config
                .solve_in(&model, g, Start::Sequence, None, None)
                .unwrap();
            assert_eq!(a, b);
            assert!(a.clearance_mm.is_none() && a.closest.is_none());
        }
    }
}

#[test]
fn in_a_scene_a_colliding_answer_leads_with_other_arm_branches_and_none_without() {
    // The solver's own report of each trial: the collision-aware race's lead holds the
    // colliding kinematic answer and at most two other branches of its arm, and nothing else
    // does (the kinematic race, the later trials, a solve without a scene).
    use graspik::solver::{FastEvent, FastParams, FastSolver, IkSolver};
    let model = rx90_mai();
    let z = -(graspik::kinematics::RX90_SHOULDER_HEIGHT_MM as f32);
    let (collider, made) =
        graspik::experiment::box_test_set(&model, z, CollisionTolerances::default(), 2, 40)
            .unwrap();
    let mut lead_branches = 0;
    for (i, b) in made.iter().enumerate() {
        for scene in [true, false] {
            let env = scene.then(|| Environment::new(collider.clone(), b.grasp.object().cloned()));
            let params = FastParams::default();
            let mut s = FastSolver::new_in(&model, &b.grasp, params, Start::Sequence, env).unwrap();
            let (mut led, mut trials_in_scene) = (false, 0);
            while s.status() == graspik::Status::Running {
                s.step();
                for e in &s.last_step().events {
                    match *e {
                        FastEvent::IntoScene { led: l } => {
                            led = l;
                            trials_in_scene = 0;
                        }
                        FastEvent::Trial {
                            lead,
                            starts,
                            drawn,
                            branches,
                            ..
                        } => {
                            trials_in_scene += 1;
                            assert!(drawn + branches <= starts, "grasp {i}");
                            assert!(branches <= 2, "grasp {i}: {branches} branches");
                            if branches > 0 {
                                assert!(
                                    led && lead && trials_in_scene == 1,
                                    "grasp {i}: branches outside the scene's lead"
                                );
                                assert_eq!(
                                    starts,
                                    branches + 1,
                                    "grasp {i}: the answer and its branches"
                                );
                                lead_branches += branches;
                            }
                        }
                        _ => {}
                    }
                }
            }
            assert!(scene || !led);
        }
    }
    assert!(lead_branches > 0, "no lead with branches in 40 box grasps");
}
