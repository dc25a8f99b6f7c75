//! The per-joint closed form `F(θ) = a cos θ + b sin θ + c` (a prismatic joint's
//! `F(d) = a d² + b d + c`) against direct evaluation of the metric, for the RX90 + MA-I's DH
//! joints and for general joints (URDF's arbitrary axes, a prismatic rail), and the constrained
//! minimum against a brute-force scan.

#![allow(clippy::needless_range_loop)] // index loops mirror the matrix algebra

mod support;

use graspik::kinematics::{HandArm, Pose};
use graspik::rx90_mai;
use graspik::solver::metric;
use graspik::solver::sampling::SplitMix64;
use graspik::solver::{Fingertip, Harmonic, LimitMode};
use support::random_configuration;

const L: f32 = 80.0;
const INV_L2: f32 = 1.0 / (L * L);

/// Σ over the given fingers of F_k, by forward kinematics.
fn direct(model: &HandArm, q: &[f32], targets: &[Pose], fingers: &[usize]) -> f64 {
    let tips = model.fingertips(q);
    fingers
        .iter()
        .map(|&k| f64::from(metric::objective(&tips[k], &targets[k], INV_L2)))
        .sum()
}

/// The closed form of joint `i` at `q` and which fingers it moves.
fn closed_form(model: &HandArm, q: &[f32], targets: &[Pose], i: usize) -> (Harmonic, Vec<usize>) {
    let frames = model.forward(q);
    let kind = model.kind(i);
    let along = |axis: &Pose, k: usize| {
        Fingertip::new(frames.tip(k), &targets[k], INV_L2).along(axis, kind)
    };
    if i < model.arm_dof() {
        let mut h = Harmonic::default();
        for k in 0..model.finger_count() {
            h += along(&frames.arm[i], k);
        }
        (h, (0..model.finger_count()).collect())
    } else {
        let (k, j) = model.finger_joint(i);
        (along(&frames.fingers[k][j], k), vec![k])
    }
}

/// Checks every joint's closed form against direct evaluation at a few configurations: the
/// change `h.change(u)` from the current value and the absolute curve, over revolute joints'
/// ±2π and prismatic joints' ranges and beyond. Returns the worst relative error.
fn check_every_joint(model: &HandArm, seed: u64, configurations: usize) -> f64 {
    let mut rng = SplitMix64::new(seed);
    let mut worst = 0.0f64;
    for _ in 0..configurations {
        let q = random_configuration(model, &mut rng);
        // Targets from another configuration: a reachable, generic grasp.
        let targets = model.fingertips(&random_configuration(model, &mut rng));
        for i in 0..model.dof() {
            let (h, fingers) = closed_form(model, &q, &targets, i);
            let f0 = direct(model, &q, &targets, &fingers);
            let curve = h.absolute(q[i], f0 as f32);
            let (lo, hi) = model.limits(i);
            for step in 0..24 {
                let theta = match model.kind(i) {
                    graspik::kinematics::JointKind::Revolute => {
                        -std::f32::consts::PI * 2.0 + step as f32 * 0.55
                    }
                    graspik::kinematics::JointKind::Prismatic => {
                        lo - 50.0 + (hi - lo + 100.0) * step as f32 / 23.0
                    }
                };
                let mut qq = q.clone();
                qq[i] = theta;
                let want = direct(model, &qq, &targets, &fingers);
                let got_rel = f0 + f64::from(h.change(theta - q[i]));
                let got_abs = f64::from(curve.eval(theta));
                let scale = 1.0 + want.abs();
                let err = ((got_rel - want) / scale)
                    .abs()
                    .max(((got_abs - want) / scale).abs());
                worst = worst.max(err);
                assert!(
                    err < 2e-4,
                    "joint {i} ({}) at {theta}: closed form {got_rel}/{got_abs}, direct {want}",
                    model.joint_name(i)
                );
            }
        }
    }
    assert!(worst > 0.0, "the comparison must have run");
    worst
}

graspik_test! {
    fn closed_form_of_every_joint_matches_direct_evaluation() {
        check_every_joint(&rx90_mai(), 11, 12);
    }
}

#[cfg(feature = "urdf")]
use support::ur5_allegro;

#[cfg(feature = "urdf")]
graspik_test! {
    fn closed_form_holds_for_urdf_joints_about_any_axis() {
        check_every_joint(&ur5_allegro(), 12, 6);
    }
}

/// A general model with a prismatic rail under a three-joint arm with tilted axes, two fingers.
fn rail() -> HandArm {
    let j = |name: &str,
             kind: &str,
             xyz: [f64; 3],
             rpy: [f64; 3],
             axis: [f64; 3],
             lo: f64,
             hi: f64| {
        format!(
            r#"{{"name": "{name}", "type": "{kind}", "origin": {{"xyz": {xyz:?}, "rpy": {rpy:?}}}, "axis": {axis:?}, "min": {lo}, "max": {hi}}}"#
        )
    };
    let arm = [
        j(
            "rail",
            "prismatic",
            [0.0, 0.0, 100.0],
            [0.0, 0.0, 20.0],
            [1.0, 0.2, 0.0],
            -400.0,
            400.0,
        ),
        j(
            "a1",
            "revolute",
            [50.0, 0.0, 80.0],
            [10.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            -170.0,
            170.0,
        ),
        j(
            "a2",
            "revolute",
            [0.0, 40.0, 300.0],
            [0.0, 30.0, 0.0],
            [0.0, 1.0, 0.3],
            -120.0,
            120.0,
        ),
        j(
            "a3",
            "revolute",
            [0.0, 0.0, 250.0],
            [0.0, 0.0, 0.0],
            [0.2, 1.0, 0.0],
            -150.0,
            150.0,
        ),
    ];
    let finger = |k: i32| {
        format!(
            r#"{{"name": "f{k}", "mount": {{"xyz": [0, {y}, 60], "rpy": [0, 0, 0]}}, "joints": [{a}, {b}], "end": {{"xyz": [0, 0, 40], "rpy": [0, 0, 0]}}}}"#,
            y = 30 * k,
            a = j(
                &format!("f{k}a"),
                "revolute",
                [0.0, 0.0, 0.0],
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                -90.0,
                90.0
            ),
            b = j(
                &format!("f{k}b"),
                "prismatic",
                [0.0, 0.0, 30.0],
                [0.0, 0.0, 0.0],
                [0.0, 0.3, 1.0],
                0.0,
                25.0
            ),
        )
    };
    let json = format!(
        r#"{{"name": "rail arm", "arm": [{}], "fingers": [{}, {}]}}"#,
        arm.join(", "),
        finger(-1),
        finger(1)
    );
    HandArm::from_json(&json).expect("the rail model")
}

graspik_test! {
    fn closed_form_holds_for_prismatic_joints() {
        let model = rail();
        assert_eq!(model.kind(0), graspik::kinematics::JointKind::Prismatic);
        check_every_joint(&model, 13, 8);
    }
}

graspik_test! {
    fn a_prismatic_joints_minimum_is_exact_and_inside_its_range() {
        // The quadratic's constrained minimum against a scan of direct evaluations.
        let model = rail();
        let mut rng = SplitMix64::new(21);
        for _ in 0..20 {
            let q = random_configuration(&model, &mut rng);
            let targets = model.fingertips(&random_configuration(&model, &mut rng));
            for i in [0, model.finger_start(0) + 1, model.finger_start(1) + 1] {
                let (h, fingers) = closed_form(&model, &q, &targets, i);
                let (lo, hi) = model.limits(i);
                let (to, _) = graspik::solver::move_joint(&h, q[i], lo, hi, LimitMode::Exact);
                assert!((lo..=hi).contains(&to), "joint {i} moved out of [{lo}, {hi}]");
                let at = |v: f32| {
                    let mut qq = q.clone();
                    qq[i] = v;
                    direct(&model, &qq, &targets, &fingers)
                };
                let best = at(to);
                let scanned = (0..=2000)
                    .map(|s| at(lo + (hi - lo) * s as f32 / 2000.0))
                    .fold(f64::INFINITY, f64::min);
                assert!(best <= scanned + 1e-5 * (1.0 + scanned), "joint {i}: {best} vs scan {scanned}");
            }
        }
    }
}

graspik_test! {
    fn last_arm_joint_is_eq_17_the_fingers_rotated_by_their_offsets() {
        // Eq. (17): F_A(θ6) = Σ_k α_k cos(θ6 + δk) + β_k sin(θ6 + δk) + γ_k, where (α_k, β_k)
        // are finger k's coefficients in its own angle θ6 + δk.
        let model = rx90_mai();
        let mut rng = SplitMix64::new(5);
        let q = random_configuration(&model, &mut rng);
        let targets = model.fingertips(&random_configuration(&model, &mut rng));
        let frames = model.forward(&q);
        let tips = model.fingertips(&q);
        let a = model.arm_dof() - 1;
        let (summed, _) = closed_form(&model, &q, &targets, a);
        let f0: f32 = (0..4).map(|k| metric::objective(&tips[k], &targets[k], INV_L2)).sum();
        let total = summed.absolute(q[a], f0);
        let (mut ca, mut cb) = (0.0f32, 0.0f32);
        for k in 0..4 {
            let delta = model.fingers()[k].wrist_offset;
            let h = Harmonic::of_joint(&frames.arm[a], frames.tip(k), &targets[k], INV_L2);
            // Finger k's curve in its own variable φ = θ6 + δk ...
            let own = h.absolute(q[a] + delta, 0.0);
            // ... rewritten in θ6: α cos(θ6 + δ) + β sin(θ6 + δ).
            ca += own.a * delta.cos() + own.b * delta.sin();
            cb += -own.a * delta.sin() + own.b * delta.cos();
        }
        assert!((ca - total.a).abs() < 1e-3 * (1.0 + total.a.abs()), "{ca} vs {}", total.a);
        assert!((cb - total.b).abs() < 1e-3 * (1.0 + total.b.abs()), "{cb} vs {}", total.b);
        assert!(model.fingers()[3].wrist_offset != 0.0, "the test needs a non-zero δ");
    }
}

/// Brute-force minimum of `a cos θ + b sin θ` over [lo, hi] on a fine grid plus the ends.
fn scan(h: &Harmonic, q: f32, lo: f32, hi: f32) -> f64 {
    let f = |t: f64| f64::from(h.a) * t.cos() + f64::from(h.b) * t.sin();
    let n = 20_000;
    let (lo, hi) = (f64::from(lo - q), f64::from(hi - q));
    (0..=n)
        .map(|i| f(lo + (hi - lo) * i as f64 / n as f64))
        .fold(f64::INFINITY, f64::min)
}

graspik_test! {
    fn constrained_minimum_matches_brute_force_on_every_kind_of_range() {
        let mut rng = SplitMix64::new(3);
        let mut paper_worse = 0;
        let f = |h: &Harmonic, u: f32| f64::from(h.a) * f64::from(u).cos() + f64::from(h.b) * f64::from(u).sin();
        for case in 0..600 {
            let h = Harmonic { a: rng.range(-5.0, 5.0), b: rng.range(-5.0, 5.0), quadratic: false };
            // Narrow ranges, ranges around a full turn, and ranges wider than 360° (θ6: 540°).
            let width = match case % 3 {
                0 => rng.range(0.01, 2.0),
                1 => rng.range(5.5, 7.0),
                _ => rng.range(7.0, 12.0),
            };
            let lo = rng.range(-7.0, 3.0);
            let hi = lo + width;
            let q = rng.range(lo, hi);
            let u = h.minimize(q, lo, hi, LimitMode::Exact);
            // The change reported with the step (−√(a² + b²) − a at a free minimum) is the
            // change of the function there.
            let (u2, change) = h.best_step(q, lo, hi, LimitMode::Exact);
            assert_eq!(u, u2);
            assert!((change - h.change(u)).abs() < 1e-4, "case {case}: {change} vs {}", h.change(u));
            assert!(q + u >= lo - 1e-5 && q + u <= hi + 1e-5, "case {case}: {} outside [{lo}, {hi}]", q + u);
            let best = scan(&h, q, lo, hi);
            assert!(f(&h, u) <= best + 1e-4, "case {case}: exact {} > scan {best}", f(&h, u));
            // The change is never an increase.
            assert!(h.change(u) <= 1e-5, "case {case}: change {}", h.change(u));

            // The paper's literal clamp: principal value clamped, computed independently here.
            let absolute = h.absolute(q, 0.0);
            let principal = (-absolute.b).atan2(-absolute.a);
            let want = principal.clamp(lo, hi);
            let up = h.minimize(q, lo, hi, LimitMode::Paper);
            assert!((q + up - want).abs() < 1e-4, "case {case}: paper {} vs {want}", q + up);
            assert!(f(&h, up) >= best - 1e-4);
            if f(&h, up) > best + 1e-3 {
                paper_worse += 1;
            }
        }
        // Wide ranges and copies at ±360° make the clamp miss the minimum in many cases.
        assert!(paper_worse > 50, "the clamp differed in only {paper_worse} cases");
    }
}

graspik_test! {
    fn minimum_beyond_a_full_turn_is_found() {
        // Range [−180°, 360°] (θ6), joint at 300°, free minimum at 330° − 360° = −30°:
        // the exact minimum is the copy at 330°, the clamp of the principal value gives −30°.
        let (lo, hi) = ((-180.0f32).to_radians(), 360.0f32.to_radians());
        let q = 300.0f32.to_radians();
        let target = 330.0f32.to_radians();
        // a cos u + b sin u has its minimum at u* with (a, b) = −(cos u*, sin u*).
        let u_star = target - q;
        let h = Harmonic { a: -u_star.cos(), b: -u_star.sin(), quadratic: false };
        let u = h.minimize(q, lo, hi, LimitMode::Exact);
        assert!(((q + u).to_degrees() - 330.0).abs() < 1e-3, "{}", (q + u).to_degrees());
        let up = h.minimize(q, lo, hi, LimitMode::Paper);
        assert!(((q + up).to_degrees() + 30.0).abs() < 1e-3, "{}", (q + up).to_degrees());
    }
}

graspik_test! {
    fn metric_matches_its_definitions() {
        let mut rng = SplitMix64::new(9);
        let model = rx90_mai();
        for _ in 0..20 {
            let a = model.fingertips(&random_configuration(&model, &mut rng))[0];
            let b = model.fingertips(&random_configuration(&model, &mut rng))[0];
            // Eq. (8) directly, in f64.
            let tr: f64 = (0..3).map(|i| f64::from(b.rot.col(i).dot(a.rot.col(i)))).sum();
            let phi = ((tr - 1.0) / 2.0).clamp(-1.0, 1.0).acos();
            assert!((f64::from(metric::angle(&a, &b)) - phi).abs() < 1e-3);
            // Eq. (9) + Δ²/L².
            let d2 = f64::from((a.pos - b.pos).length_squared());
            let want = std::f64::consts::PI.powi(2) / 4.0 * (3.0 - tr) + d2 / f64::from(L * L);
            let got = f64::from(metric::objective(&a, &b, INV_L2));
            assert!((got - want).abs() < 1e-4 * (1.0 + want), "{got} vs {want}");
            // Eq. (2).
            let dist = (phi * phi + d2 / f64::from(L * L)).sqrt();
            assert!((f64::from(metric::distance(&a, &b, L)) - dist).abs() < 1e-3 * (1.0 + dist));
        }
    }
}
