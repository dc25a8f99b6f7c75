//! Property tests of the file formats' round trips: model → JSON → model and grasp → JSON →
//! grasp give back exactly what went in.
#![cfg(not(target_arch = "wasm32"))]

use glam::{Mat3, Vec3};
use graspik::io::{parse_grasp, parse_grasp_file, GraspSpec};
use graspik::kinematics::{rx90_mai_spec, HandArmSpec};
use graspik::{Grasp, HandArm, Pose};
use proptest::prelude::*;

/// A model near the preset: every DH number and range changed, 1 to 4 fingers.
fn model() -> impl Strategy<Value = HandArmSpec> {
    let number = || -500.0f64..500.0;
    (
        proptest::collection::vec(
            (
                number(),
                number(),
                -180.0f64..180.0,
                -170.0f64..0.0,
                0.0f64..170.0,
            ),
            34,
        ),
        1usize..=4,
        -90.0f64..90.0,
    )
        .prop_map(|(rows, fingers, offset)| {
            let mut spec = rx90_mai_spec();
            let mut r = rows.into_iter();
            for j in spec.arm.iter_mut() {
                let (a, d, alpha, lo, hi) = r.next().unwrap();
                (j.a, j.d, j.alpha, j.min, j.max) = (a, d, alpha, lo, hi);
            }
            for f in spec.fingers.iter_mut() {
                f.wrist_offset = offset;
                for j in f.joints.iter_mut() {
                    let (a, d, alpha, lo, hi) = r.next().unwrap();
                    (j.a, j.d, j.alpha, j.min, j.max) = (a / 10.0, d / 10.0, alpha, lo, hi);
                }
            }
            spec.fingers.truncate(fingers);
            spec
        })
}

fn pose() -> impl Strategy<Value = Pose> {
    (
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0),
        -3.1f32..3.1,
        (-2e4f32..2e4, -2e4f32..2e4, -2e4f32..2e4),
    )
        .prop_filter_map("a rotation axis", |((x, y, z), angle, (px, py, pz))| {
            let axis = Vec3::new(x, y, z).try_normalize()?;
            Some(Pose::new(
                Mat3::from_axis_angle(axis, angle),
                Vec3::new(px, py, pz),
            ))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn model_json_model(spec in model()) {
        let m = spec.build().unwrap();
        let back = HandArm::from_json(&m.to_json()).unwrap();
        prop_assert_eq!(back.to_spec(), m.to_spec());
        prop_assert_eq!(&back, &m);
    }

    #[test]
    fn grasp_json_grasp(targets in proptest::collection::vec(pose(), 1..6)) {
        let g = Grasp::new(targets).unwrap();
        let text = serde_json::to_string(&GraspSpec::from(&g)).unwrap();
        let back = parse_grasp(&text).unwrap();
        prop_assert_eq!(&back, &g);
        let file = format!("{{\"grasps\": [{text}, {text}]}}");
        let all = parse_grasp_file(&file).unwrap();
        prop_assert_eq!(all.len(), 2);
        for b in all {
            prop_assert_eq!(&b.unwrap(), &g);
        }
    }
}
