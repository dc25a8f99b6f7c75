//! The bounds every model is checked against, and the checked conversion of a JSON number.

use crate::error::{shown, Error, Result};

/// The most joints a model may have in all, and per chain: bounds on the work of one
/// iteration (DLS solves a dof × dof system).
pub const MAX_DOF: usize = 256;
/// See [`MAX_DOF`].
pub const MAX_FINGERS: usize = 32;
/// See [`MAX_DOF`].
pub const MAX_CHAIN_JOINTS: usize = 64;

/// The largest length a model may give (mm), as for grasps ([`crate::grasp::MAX_POSITION_MM`]).
pub(crate) const MAX_LENGTH_MM: f64 = 1.0e5;
pub(crate) const MAX_ANGLE_DEG: f64 = 7200.0;

pub(crate) fn num(v: f64, at: &str, limit: f64) -> Result<f32> {
    if !v.is_finite() {
        return Err(Error::model(at, format!("{v} is not a finite number")));
    }
    if v.abs() > limit {
        return Err(Error::model(
            at,
            format!(
                "{} is out of the accepted range ±{}",
                shown(v),
                shown(limit)
            ),
        ));
    }
    Ok(v as f32)
}

pub(crate) fn range(min: f64, max: f64, at: &str) -> Result<(f32, f32)> {
    let lo = num(min, &format!("{at}.min"), MAX_ANGLE_DEG)?;
    let hi = num(max, &format!("{at}.max"), MAX_ANGLE_DEG)?;
    if min > max {
        return Err(Error::model(
            format!("{at}.min"),
            format!("min {}° is greater than max {}°", shown(min), shown(max)),
        ));
    }
    Ok((lo.to_radians(), hi.to_radians()))
}

/// The bounds on a model's size: at least one finger and at most [`MAX_FINGERS`], at most
/// [`MAX_CHAIN_JOINTS`] arm joints (θA included) and joints a finger, at most [`MAX_DOF`] in all.
pub(crate) fn check_sizes(arm_dof: usize, finger_joints: &[usize]) -> Result<()> {
    if finger_joints.is_empty() {
        return Err(Error::model("fingers", "a hand needs at least one finger"));
    }
    if finger_joints.len() > MAX_FINGERS {
        return Err(Error::model(
            "fingers",
            format!("at most {MAX_FINGERS} fingers, got {}", finger_joints.len()),
        ));
    }
    if arm_dof > MAX_CHAIN_JOINTS {
        return Err(Error::model(
            "arm",
            format!("at most {MAX_CHAIN_JOINTS} arm joints (θA included), got {arm_dof}"),
        ));
    }
    if let Some(k) = finger_joints.iter().position(|&n| n > MAX_CHAIN_JOINTS) {
        return Err(Error::model(
            format!("fingers[{k}].joints"),
            format!(
                "at most {MAX_CHAIN_JOINTS} joints a finger, got {}",
                finger_joints[k]
            ),
        ));
    }
    let dof = arm_dof + finger_joints.iter().sum::<usize>();
    if dof > MAX_DOF {
        return Err(Error::model(
            "fingers",
            format!("at most {MAX_DOF} joints in all, got {dof}"),
        ));
    }
    Ok(())
}
