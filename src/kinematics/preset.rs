//! The paper's appendix: the Stäubli RX90 arm and the four-finger MA-I hand, with the
//! conventions of `shared/paper/NOTES.md` (δ = (0, 0, 0, −33.7°), finger 2's a8 = 0 as printed).

use super::model::HandArm;
use super::spec::{DhCollisionSpec, DhSpec, FingerSpec, HandArmSpec, JointSpec, WristSpec};

/// Collision radii (mm) of the RX90 + MA-I's capsules along its DH rows. The lengths are the
/// appendix's (a2 = 450, d4 = 450, the MA-I's 276 mm wrist-to-finger rows and 76/56/40 mm
/// phalanges). The radii are our estimate of the outline, rounded up (conservative): the
/// RX90's upper arm and forearm castings are roughly 160 and 120 mm across, its wrist about
/// 90 mm; the MA-I's phalanges about 20 mm wide, its fingertip spheres the 15 mm of θ13's row.
/// They are not taken from a Stäubli or MA-I drawing.
fn rx90_mai_radius(link: &str) -> Option<f64> {
    Some(match link {
        "base" => 110.0,
        "θ1" => 100.0,
        "θ2" => 80.0,
        "θ3" => 70.0,
        "θ4" => 60.0,
        "θ5" => 45.0,
        "θ6" => 40.0,
        _ => return None,
    })
}

/// The RX90's base column below the shoulder (frame 0, z up): 420 mm high, our estimate of the
/// height of the RX90's shoulder axis above its mounting face (the paper's DH table puts the
/// base frame at the shoulder and gives none), as a capsule of radius 110 mm.
pub const RX90_SHOULDER_HEIGHT_MM: f64 = 420.0;

/// One appendix column: `(α°, a mm, d mm, min°, max°)`.
type Column = (f64, f64, f64, f64, f64);

/// RX90 joints θ1 … θ5 (appendix, first table).
const RX90: [Column; 5] = [
    (-90.0, 0.0, 0.0, -160.0, 160.0),
    (0.0, 450.0, 0.0, -227.5, 47.5),
    (90.0, 0.0, 0.0, -52.5, 232.5),
    (-90.0, 0.0, 450.0, -270.0, 270.0),
    (90.0, 0.0, 0.0, -105.0, 120.0),
];

/// θ6 range in finger 1's convention.
const WRIST_RANGE: (f64, f64) = (-180.0, 360.0);

/// One finger's table: θ6 row `(α, a, d)`, its δ (degrees), then θ7 … θ13.
struct FingerTable {
    wrist: (f64, f64, f64),
    offset: f64,
    joints: [Column; 7],
}

/// θ10–θ13 are the same in every finger but finger 4's link lengths (θ9, θ10).
const fn finger(
    wrist: (f64, f64, f64),
    offset: f64,
    j7: Column,
    a8: f64,
    a9: f64,
    a10: f64,
) -> FingerTable {
    FingerTable {
        wrist,
        offset,
        joints: [
            j7,
            (0.0, a8, 0.0, 0.0, 90.0),
            (0.0, a9, 0.0, 0.0, 90.0),
            (0.0, a10, 0.0, 0.0, 90.0),
            (-90.0, 0.0, 0.0, 0.0, 90.0),
            (-90.0, 0.0, 0.0, -180.0, 0.0),
            (0.0, 0.0, 15.0, -270.0, 90.0),
        ],
    }
}

const MAI: [FingerTable; 4] = [
    finger(
        (90.0, 67.0, 276.0),
        0.0,
        (90.0, 0.0, 11.0, 80.0, 100.0),
        76.0,
        56.0,
        40.0,
    ),
    finger(
        (90.0, 0.0, 276.0),
        0.0,
        (90.0, 0.0, 11.0, 80.0, 100.0),
        0.0,
        56.0,
        40.0,
    ),
    finger(
        (90.0, -67.0, 276.0),
        0.0,
        (90.0, 0.0, 11.0, 80.0, 100.0),
        76.0,
        56.0,
        40.0,
    ),
    finger(
        (0.0, 72.0, 145.0),
        -33.7,
        (90.0, 0.0, 0.0, -66.3, -46.3),
        76.0,
        66.0,
        45.0,
    ),
];

fn joint(name: String, (alpha, a, d, min, max): Column) -> JointSpec {
    JointSpec {
        name,
        alpha,
        a,
        d,
        theta: 0.0,
        min,
        max,
    }
}

/// The RX90 + MA-I as its JSON specification (mm, degrees), with its collision description
/// (capsules along the rows, [`rx90_mai_radius`]'s radii, the base column).
#[must_use]
pub fn rx90_mai_spec() -> HandArmSpec {
    let mut spec = rx90_mai_tables();
    let names = ["base", "θ1", "θ2", "θ3", "θ4", "θ5", "θ6"];
    spec.collision = Some(DhCollisionSpec {
        radius_mm: 10.0,
        radii_mm: names
            .iter()
            .filter_map(|n| Some((n.to_string(), rx90_mai_radius(n)?)))
            .collect(),
        base_height_mm: Some(RX90_SHOULDER_HEIGHT_MM),
    });
    spec
}

/// The appendix's tables alone.
fn rx90_mai_tables() -> HandArmSpec {
    HandArmSpec {
        name: "Stäubli RX90 + MA-I".into(),
        arm: RX90
            .iter()
            .enumerate()
            .map(|(j, &c)| joint(format!("θ{}", j + 1), c))
            .collect(),
        wrist: WristSpec {
            name: "θ6".into(),
            min: WRIST_RANGE.0,
            max: WRIST_RANGE.1,
        },
        fingers: MAI
            .iter()
            .enumerate()
            .map(|(k, t)| FingerSpec {
                name: format!("finger {}", k + 1),
                wrist: DhSpec {
                    alpha: t.wrist.0,
                    a: t.wrist.1,
                    d: t.wrist.2,
                    theta: 0.0,
                },
                wrist_offset: t.offset,
                joints: t
                    .joints
                    .iter()
                    .enumerate()
                    .map(|(j, &c)| joint(format!("θ{}", j + 7), c))
                    .collect(),
            })
            .collect(),
        links: Vec::new(),
        collision: None,
    }
}

/// The Stäubli RX90 arm with the MA-I hand: A = 6, K = 4, 7 joints a finger, 34 in all.
#[must_use]
pub fn rx90_mai() -> HandArm {
    rx90_mai_spec()
        .build()
        .expect("the appendix tables are a valid model")
}
