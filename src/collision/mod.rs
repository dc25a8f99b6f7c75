//! Collision layer: the robot's collision bodies (from the model's links), scenes and grasped
//! objects, and signed distances between them with parry3d (f32). The solvers use it; the
//! kinematics does not know it.
//!
//! * [`RobotGeometry`]: each link with geometry on the frame of the forward kinematics it
//!   rides on; the pairs checked for self-collision (links of different fingers, the hand
//!   against the arm) derived as MoveIt's setup assistant does (no adjacent links, no pairs
//!   already touching at the mid configuration).
//! * [`Scene`]: obstacles (half-space, box, sphere, capsule, cylinder) and allowed pairs;
//!   [`Obstacle`] is also the grasped object a grasp may carry, which only the fingertip
//!   links may touch.
//! * [`Collider`] (model + scene + [`CollisionTolerances`], built once) and [`Environment`]
//!   (a collider with one grasp's object): the checked pairs within a margin with their
//!   closest points and normals ([`Proximity`]), and the exact [`Clearance`].

mod distance;
mod query;
mod robot;
mod scene;
mod shape;

pub(crate) use distance::box_sdf;
pub use distance::signed_distance;
pub use query::{
    Clearance, Collider, CollisionTolerances, Environment, Other, Proximity, MAX_COLLISION_MM,
};
pub use robot::{Body, RobotGeometry};
pub use scene::{Obstacle, Scene, MAX_OBSTACLES, MAX_SCENE_MM};
pub use shape::{Primitive, Solid};
