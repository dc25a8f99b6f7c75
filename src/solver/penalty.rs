//! The fast solver's collision residuals: a one-sided penalty for every checked pair within an
//! activation margin, as PyRoki and DexGraspNet do, with its Jacobian row from the closest
//! points (the distances themselves are the collision layer's).

use crate::collision::{Environment, Other, Proximity, RobotGeometry};
use crate::kinematics::{HandArm, TreeFrames};

/// The scale (mm) of a collision residual: a pair `d` mm apart inside the activation margin
/// `m` contributes `((m − d)/COLLISION_SCALE_MM)²`, as a fingertip `L·(m − d)/60` mm off its
/// target would. A weak push: the race meets the targets first and slides off the 1 mm
/// allowed penetration, instead of trading the targets for clearance. On the 1,000 box
/// grasps of `graspik gen --boxes --n 1000` (seed 1) solved in their scenes (with the arm
/// branches' lead of the fast solver's `BRANCH_STARTS`), 10, 20, 40, 60, 80 and 120 mm
/// found 897, 959, 977, 977, 980 and 985 of the UR5 + Allegro's collision-free (2.7, 1.5,
/// 1.2, 1.2, 1.2 and 1.1 s of solving) and 894, 900, 899, 905, 899 and 899 of the RX90 +
/// MA-I's.
pub const COLLISION_SCALE_MM: f32 = 60.0;
/// The activation margin beyond the clearance asked for (mm): pairs closer than
/// `clearance + COLLISION_BUFFER_MM` are pushed apart. 0: only pairs that touch or penetrate,
/// so that a grasp whose exact answer has a phalanx within a few mm of the object (the
/// Allegro's distal boxes, a corner beside each contact) is not pushed off its targets. On
/// 1,000 RX90 + MA-I and 300 UR5 + Allegro box grasps (`graspik gen --boxes`, then `graspik
/// solve --scene --threads 2`), 2 mm found 904 and 249 with medians of 0.38 and 2.7 ms, 0 mm
/// 899 and 264 with 0.34 and 1.8 ms.
pub const COLLISION_BUFFER_MM: f32 = 0.0;

/// The penalty of the pairs within the activation margin at `frames` (refreshing `prox`):
/// `(Σ r², the smallest distance)` with `r = (m − d)/COLLISION_SCALE_MM`, `m` the clearance
/// asked for plus [`COLLISION_BUFFER_MM`].
pub(crate) fn penalty(
    env: &Environment,
    frames: &TreeFrames,
    prox: &mut Vec<Proximity>,
) -> (f32, f32) {
    let m = env.tolerances().clearance_mm + COLLISION_BUFFER_MM;
    env.proximities(frames, m, prox);
    let mut pen = 0.0;
    let mut clear = f32::INFINITY;
    for p in prox.iter() {
        let r = (m - p.distance) / COLLISION_SCALE_MM;
        pen += r * r;
        clear = clear.min(p.distance);
    }
    (pen, clear)
}

/// The Jacobian rows (over every joint) and residuals of candidate `c`'s pairs within the
/// margin: `J = (−n·∂p/∂q + n·∂p'/∂q)/COLLISION_SCALE_MM` for the closest points `p` on the
/// body and `p'` on the other side (when it is a body too), `r = (m − d)/COLLISION_SCALE_MM`.
pub(crate) fn collision_rows(
    model: &HandArm,
    env: &Environment,
    frames: &TreeFrames,
    prox: &[Proximity],
    crow: &mut Vec<f32>,
    ce: &mut Vec<f32>,
) {
    let n = model.dof();
    let m = env.tolerances().clearance_mm + COLLISION_BUFFER_MM;
    let bodies = &env.collider().robot().bodies;
    for p in prox {
        let on = bodies[p.body].frame;
        let other = match p.other {
            Other::Body(j) => Some(bodies[j].frame),
            _ => None,
        };
        let base = crow.len();
        crow.resize(base + n, 0.0);
        for i in 0..n {
            let mut v = -p.normal.dot(RobotGeometry::point_velocity(
                model, frames, &on, i, p.point,
            ));
            if let Some(of) = &other {
                v += p.normal.dot(RobotGeometry::point_velocity(
                    model,
                    frames,
                    of,
                    i,
                    p.other_point,
                ));
            }
            crow[base + i] = v / COLLISION_SCALE_MM;
        }
        ce.push((m - p.distance) / COLLISION_SCALE_MM);
    }
}
