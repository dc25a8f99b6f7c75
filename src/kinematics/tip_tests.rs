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

#[test]
fn every_configuration_is_in_its_cell_with_its_tip_axis_bin() {
    // Forward kinematics of random configurations of each MA-I finger: the finest cell holding
    // the tracked point has the bin of the tip's z axis, so does each coarser level's cell and
    // the dilated table's cell of any point within each radius of it; and the table is not
    // everything (most cells of its grid are empty, most bins unset in the cells it has).
    use super::tip_voxels::{TipVoxels, LEVELS};
    let model = rx90_mai();
    let pivot = DVec3::new(3.0, -2.0, 40.0);
    for f in model.fingers() {
        let root = DPose::of(&JointKind::Revolute.then(f.wrist_offset + f.mount_offset, &f.mount));
        let hull = FingerHull::of(f, root);
        let chain = tip_chain(f, root);
        let started = std::time::Instant::now();
        let vox = TipVoxels::of(&chain, pivot, &mut FieldCache::default()).expect("a table");
        eprintln!(
            "table: {:.0} ms, {:.1} MB, edge {:.2} mm",
            started.elapsed().as_secs_f64() * 1e3,
            vox.bytes() as f64 / 1e6,
            vox.edge(0)
        );
        let mut seed = 17u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut joints_seed = 29u64;
        for _ in 0..20_000 {
            let q = random_joints(&f.joints, &mut joints_seed);
            let tip = chain_frame(root, &chain.joints, &q);
            let y = tip.pos + tip.rot * hull.in_tip - pivot;
            let bit = 1u128 << vox.bin(tip.rot * DVec3::Z);
            assert_ne!(vox.at(y) & bit, 0, "cell {q:?}");
            for level in 1..LEVELS {
                let e = vox.edge(level);
                let held = vox
                    .cells(level)
                    .any(|(_, c, m)| ((y - c).abs().max_element() <= 0.5 * e) && m & bit != 0);
                assert!(held, "level {level} {q:?}");
            }
            let off = DVec3::new(next(), next(), next()).normalize_or(DVec3::X);
            for rho in [0.5, 1.0, 3.0, 5.5, 8.0] {
                let rho = rho * vox.edge(0);
                let x = y + off * rho * (0.2 + next().abs() * 1.6).min(1.0);
                let m = vox.near(x, rho).expect("a radius kept");
                assert_ne!(m & bit, 0, "near {rho} {q:?}");
            }
            assert_eq!(vox.near(y, 100.0 * vox.edge(0)), None);
        }
        let cells = vox.cells(0).count();
        let bins: u32 = vox.cells(0).map(|(_, _, m)| m.count_ones()).sum();
        eprintln!(
            "{cells} cells, {:.1} bins a cell",
            f64::from(bins) / cells as f64
        );
        assert!(bins < 80 * cells as u32, "{bins} bins in {cells} cells");
        assert_eq!(vox.near(DVec3::splat(1e4), vox.edge(0)), Some(0));
    }
}

#[test]
fn the_box_bound_holds_every_configuration_of_its_box() {
    // Boxes of each MA-I finger's P joints, three a joint: the point of random configurations
    // in a box is within the box's bound τ of its point at the centre, and the bound is not
    // loose beyond reason (at most 4× the farthest sample).
    use super::tip_voxels::box_bounds;
    let model = rx90_mai();
    let mut seed = 41u64;
    let mut next = || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for f in model.fingers() {
        let root = DPose::of(&JointKind::Revolute.then(f.wrist_offset + f.mount_offset, &f.mount));
        let chain = tip_chain(f, root);
        let p = chain.p_end().expect("a joint moves the point");
        let joints = &chain.joints[..p];
        let lo: Vec<f64> = joints.iter().map(|j| j.min).collect();
        let half: Vec<f64> = joints.iter().map(|j| (j.max - j.min) / 6.0).collect();
        let boxes = box_bounds(root, joints, &lo, &half, &vec![3; p]);
        assert_eq!(boxes.len(), 3usize.pow(p as u32));
        for (centre_q, centre, tau) in boxes {
            let mut far: f64 = 0.0;
            for _ in 0..200 {
                let q: Vec<f64> = centre_q
                    .iter()
                    .zip(&half)
                    .map(|(c, w)| c + (2.0 * next() - 1.0) * w)
                    .collect();
                let y = chain_frame(root, joints, &q).pos;
                far = far.max(y.distance(centre));
                assert!(
                    y.distance(centre) <= tau,
                    "{q:?}: {} > {tau}",
                    y.distance(centre)
                );
            }
            assert!(tau <= 4.0 * far + 0.01, "τ {tau} against {far}");
        }
    }
}
