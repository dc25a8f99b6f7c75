//! Tests of the tip-axis bins ([`super::tip_bins`]) against forward kinematics of the
//! RX90 + MA-I's fingers.

use glam::DVec3;

use super::cube_map::CubeMap;
use super::dpose::DPose;
use super::finger_hull::random_joints;
use super::palm_data::FingerHull;
use super::palm_reach::tip_chain;
use super::spec::JointKind;
use super::tip_bins::{chain_frame, grid_counts, Field, FieldCache, TipBins, LEVELS};
use crate::kinematics::rx90_mai;

#[test]
fn every_configuration_is_inside_the_bin_of_its_tip_axis() {
    let model = rx90_mai();
    for f in model.fingers() {
        let root = DPose::of(&JointKind::Revolute.then(f.wrist_offset + f.mount_offset, &f.mount));
        let hull = FingerHull::of(f, root);
        let directions: Vec<DVec3> = hull.faces.iter().map(|(d, _)| *d).collect();
        let chain = tip_chain(f, root);
        let bins = TipBins::of(&chain, &directions, &mut FieldCache::default()).expect("bins");
        let mut seed = 11u64;
        for _ in 0..20_000 {
            let q = random_joints(&f.joints, &mut seed);
            let tip = chain_frame(root, &chain.joints, &q);
            let y = tip.pos + tip.rot * hull.in_tip;
            let z = tip.rot * DVec3::Z;
            let b = bins.map_index(z);
            let bin = bins.bins[b]
                .as_ref()
                .unwrap_or_else(|| panic!("empty bin {b} for {q:?}"));
            assert!(y.distance(bin.centre) <= bin.radius + 1e-6, "ball {q:?}");
            for ((d, _), top) in hull.faces.iter().zip(&bin.tops) {
                assert!(d.dot(y) <= top + 1e-6, "face {q:?}");
            }
            // And every union about a direction near the axis holds it.
            for level in LEVELS {
                let off = (z.any_orthonormal_vector() * (0.9 * level).tan() + z).normalize();
                let u = bins.union(off, level).expect("a level").expect("a union");
                assert!(y.distance(u.centre) <= u.radius + 1e-6, "union ball {q:?}");
                for ((d, _), top) in hull.faces.iter().zip(&u.tops) {
                    assert!(d.dot(y) <= top + 1e-6, "union face {q:?}");
                }
            }
        }
    }
}

#[test]
fn the_field_is_zero_on_every_direction_the_contact_joints_give() {
    // θ11, θ12 of a finger at random: the tip's z axis in the frame after θ10 is in the
    // set, so the field's lower bound there must be 0; away from it, it grows.
    let model = rx90_mai();
    let f = &model.fingers()[0];
    let chain = tip_chain(f, DPose::of(&f.mount));
    let o = &chain.joints[4..6];
    let field = Field::of(o, 0.0);
    let mut seed = 5u64;
    let mut next = || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let identity = DPose {
        rot: glam::DMat3::IDENTITY,
        pos: DVec3::ZERO,
    };
    for _ in 0..20_000 {
        let q: Vec<f64> = o.iter().map(|j| j.min + next() * (j.max - j.min)).collect();
        let g = chain_frame(identity, o, &q).rot * DVec3::Z;
        assert_eq!(field.lower(g), 0.0, "{q:?}");
    }
    // The quarter sphere's far side: more than 60° from every contact normal.
    let cells = CubeMap::new(40);
    let far = (0..cells.cells())
        .filter(|&c| field.lower(cells.centre(c)) > 1.0)
        .count();
    assert!(far > cells.cells() / 10, "{far}");
}

#[test]
fn the_grid_fits_its_budget_even_for_prismatic_joints_alone() {
    // Five 200 mm rails would need 16⁵ boxes of 10 mm: more than any budget allows, and no
    // angular width can shrink them, so each gets one box. Revolute joints share the budget.
    let rails = [JointKind::Prismatic; 5];
    assert_eq!(
        grid_counts(&[0.0; 5], &[200.0; 5], &rails, 40_000),
        vec![1; 5]
    );
    let mixed = [
        JointKind::Revolute,
        JointKind::Revolute,
        JointKind::Prismatic,
    ];
    let counts = grid_counts(&[0.0; 3], &[1.5, 1.5, 100.0], &mixed, 40_000);
    assert!(counts.iter().product::<usize>() <= 40_000, "{counts:?}");
    assert_eq!(counts[2], 10);
    assert!(counts[0] > 1 && counts[0] == counts[1], "{counts:?}");
}
