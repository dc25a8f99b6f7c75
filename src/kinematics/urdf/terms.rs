//! Errors in the URDF's own terms: a model error of the imported form (`fingers[3].joints[1]
//! .max`) named by the URDF joint or link it came from, and lists of names kept short.

use super::read::{joint_at, link_at};
use crate::error::Error;
use crate::kinematics::spec::TreeSpec;

/// At most ten names, quoted, then how many more.
pub(super) fn names_listed(names: &[&str]) -> String {
    let shown: Vec<String> = names
        .iter()
        .take(10)
        .map(|n| format!("{:?}", crate::error::echo(n)))
        .collect();
    match names.len() {
        n if n > 10 => format!("[{}, and {} more]", shown.join(", "), n - 10),
        _ => format!("[{}]", shown.join(", ")),
    }
}

/// A model error of the imported form (`fingers[3].joints[1].max`) in the URDF's terms:
/// `joint "slide": max: …`, `link "tip": …`.
pub(super) fn in_urdf_terms(spec: &TreeSpec, e: Error) -> Error {
    let Error::Model { at, reason } = &e else {
        return e;
    };
    let index = |s: &str| -> Option<(usize, String)> {
        let (i, rest) = s.strip_prefix('[')?.split_once(']')?;
        Some((i.parse().ok()?, rest.trim_start_matches('.').to_string()))
    };
    let named = |owner: String, field: String| {
        let field = if field.is_empty() {
            String::new()
        } else {
            format!("{field}: ")
        };
        Error::urdf(owner, format!("{field}{reason}"))
    };
    if let Some((i, field)) = at.strip_prefix("arm").and_then(index) {
        if let Some(j) = spec.arm.get(i) {
            return named(joint_at(&j.name), field);
        }
    }
    if let Some((k, rest)) = at.strip_prefix("fingers").and_then(index) {
        if let Some(f) = spec.fingers.get(k) {
            if let Some((i, field)) = rest.strip_prefix("joints").and_then(index) {
                if let Some(j) = f.joints.get(i) {
                    return named(joint_at(&j.name), field);
                }
            }
            return named(link_at(&f.tip), rest);
        }
    }
    e
}
