//! Shared helpers of the integration tests. Every test runs natively (`cargo test`) and under
//! Node.js (`wasm-pack test --node`): mark tests with [`graspik_test!`].
#![allow(dead_code)]

#[allow(unused_imports)]
pub use graspik::experiment::random_configuration;

/// Declares a test that runs natively and as a `wasm_bindgen_test` under Node.js.
#[macro_export]
macro_rules! graspik_test {
    ($(#[$meta:meta])* fn $name:ident() $body:block) => {
        $(#[$meta])*
        #[cfg_attr(not(target_arch = "wasm32"), test)]
        #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
        fn $name() $body
    };
}

/// The preset and three models around it, drawn with `seed`: lengths scaled, offsets and
/// twists changed (the fingers' twists too with `twist_fingers`), fingers dropped, so that a
/// property is not tuned to one robot.
pub fn varied_models(seed: u64, twist_fingers: bool) -> Vec<graspik::HandArm> {
    let base = graspik::kinematics::rx90_mai_spec();
    let mut out = vec![graspik::rx90_mai()];
    let mut rng = graspik::solver::sampling::SplitMix64::new(seed);
    for m in 0..3 {
        let mut spec = base.clone();
        for j in spec.arm.iter_mut() {
            j.a *= f64::from(rng.range(0.3, 1.8));
            j.d *= f64::from(rng.range(0.3, 1.8));
            j.alpha += f64::from(rng.range(-20.0, 20.0));
        }
        for f in spec.fingers.iter_mut() {
            f.wrist.a += f64::from(rng.range(-30.0, 30.0));
            f.wrist.d += f64::from(rng.range(-30.0, 30.0));
            for j in f.joints.iter_mut() {
                j.a *= f64::from(rng.range(0.5, 2.0));
                j.d *= f64::from(rng.range(0.5, 2.0));
                if twist_fingers {
                    j.alpha += f64::from(rng.range(-15.0, 15.0));
                }
            }
        }
        spec.fingers.truncate(4 - m);
        out.push(spec.build().unwrap());
    }
    out
}

/// The UR5 + Allegro from their URDF files: every joint about an arbitrary axis, contact joints
/// on the fingertip spheres.
#[cfg(feature = "urdf")]
pub fn ur5_allegro() -> graspik::HandArm {
    use graspik::kinematics::urdf::{from_urdf_mounted, Mount, UrdfOptions};
    from_urdf_mounted(
        include_str!("../../robots/ur5/ur5.urdf"),
        include_str!("../../robots/allegro_hand_right/allegro_hand_description_right.urdf"),
        &Mount {
            link: "ee_link".into(),
            xyz_mm: [0.0; 3],
            rpy_deg: [0.0, 90.0, 0.0],
        },
        &UrdfOptions::default(),
    )
    .and_then(|s| s.build())
    .expect("the UR5 + Allegro import")
}

/// The first forward-kinematics grasp of `graspik::experiment::random_grasps(model, seed, 1)`
/// given in an object frame at `at` (not turned), and the configuration it was made from:
/// a map cell that puts the object's frame at `at` is that grasp.
pub fn grasp_in_frame(
    model: &graspik::HandArm,
    seed: u64,
    at: glam::Vec3,
) -> (Vec<f32>, graspik::Grasp) {
    let (q, g) = graspik::experiment::random_grasps(model, seed, 1).remove(0);
    let inv = graspik::Pose::new(glam::Mat3::IDENTITY, at).inverse();
    let targets = g.targets().iter().map(|t| inv.mul(t)).collect();
    (q, graspik::Grasp::new(targets).unwrap())
}

/// `grasp` with fingertip `k`'s target moved by `by` (mm), its rotation kept.
pub fn moved(grasp: &graspik::Grasp, k: usize, by: glam::Vec3) -> graspik::Grasp {
    let mut t = grasp.targets().to_vec();
    t[k].pos += by;
    graspik::Grasp::new(t).unwrap()
}

/// The cells one step from cell `i` of `grid` along x, y, z or the yaw (which wraps), found by
/// their coordinates among all cells: the brute force `Grid::neighbours` is checked against.
pub fn brute_neighbours(grid: &graspik::map::Grid, i: usize) -> Vec<usize> {
    let (a, shape) = (grid.at(i), grid.shape());
    (0..grid.cells())
        .filter(|&j| {
            let b = grid.at(j);
            let steps: usize = (0..4)
                .map(|k| {
                    let d = a[k].abs_diff(b[k]);
                    if k == 3 {
                        d.min(shape[3] - d)
                    } else {
                        d
                    }
                })
                .sum();
            steps == 1
        })
        .collect()
}
