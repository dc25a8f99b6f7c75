//! The one error type of the crate.
//!
//! Every variant names *what* was wrong and *where* (`at`: a path into the input such as
//! `fingers[1].joints[3].min` or `grasps[4].fingertips[2].rotation`), so that a message can be
//! shown to the person who wrote the input without a stack trace.

use std::fmt;

/// Everything that can go wrong when reading a model, a grasp, a joint vector or parameters.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// Text that is not valid JSON, or JSON of the wrong shape.
    Json {
        /// Where in the input (a path, or `line L column C`).
        at: String,
        /// What the parser said.
        reason: String,
    },
    /// A kinematic model that cannot be used (empty chain, NaN, min > max, ...).
    Model {
        /// Path into the model, e.g. `fingers[2].joints[0].max`.
        at: String,
        /// What is wrong there.
        reason: String,
    },
    /// A grasp that cannot be used (wrong fingertip count, NaN, non-rotation matrix, ...).
    Grasp {
        /// Path into the grasp, e.g. `fingertips[1].rotation`.
        at: String,
        /// What is wrong there.
        reason: String,
    },
    /// A joint vector of the wrong length or with values that are not finite or out of range.
    Joints {
        /// Path, e.g. `joints[12]`.
        at: String,
        /// What is wrong there.
        reason: String,
    },
    /// A URDF robot description that cannot be imported (a missing link, a zero axis, a loop,
    /// an unsupported joint type, ...).
    Urdf {
        /// The element, e.g. `joint "elbow_joint"` or `link "tool0"`.
        at: String,
        /// What is wrong there.
        reason: String,
    },
    /// A visual mesh file that cannot be read (not STL, truncated, not finite).
    Mesh {
        /// The file's name.
        at: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A scene or a grasped object that cannot be used (a zero normal, a negative radius, an
    /// unknown shape, ...).
    Scene {
        /// Path into the scene, e.g. `obstacles[2].box.size_mm[1]`.
        at: String,
        /// What is wrong there.
        reason: String,
    },
    /// Solver parameters out of their domain (L ≤ 0, ε ≤ 0, ...).
    Params {
        /// The parameter's name.
        at: String,
        /// What is wrong with it.
        reason: String,
    },
}

impl Error {
    pub(crate) fn model(at: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Model {
            at: at.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn grasp(at: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Grasp {
            at: at.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn joints(at: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Joints {
            at: at.into(),
            reason: reason.into(),
        }
    }
    #[cfg_attr(not(feature = "urdf"), allow(dead_code))]
    pub(crate) fn urdf(at: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Urdf {
            at: at.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn scene(at: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Scene {
            at: at.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn params(at: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Params {
            at: at.into(),
            reason: reason.into(),
        }
    }
    pub(crate) fn json(err: &serde_json::Error) -> Self {
        Error::Json {
            at: format!("line {} column {}", err.line(), err.column()),
            reason: err.to_string(),
        }
    }

    /// The path into the input where the problem is.
    #[must_use]
    pub fn at(&self) -> &str {
        match self {
            Error::Json { at, .. }
            | Error::Model { at, .. }
            | Error::Grasp { at, .. }
            | Error::Joints { at, .. }
            | Error::Urdf { at, .. }
            | Error::Mesh { at, .. }
            | Error::Scene { at, .. }
            | Error::Params { at, .. } => at,
        }
    }

    /// Prefixes the location with `outer` (`fingertips[1]` becomes `grasps[3].fingertips[1]`).
    #[must_use]
    pub fn within(self, outer: &str) -> Self {
        let join = |at: String| {
            if at.is_empty() {
                outer.to_string()
            } else {
                format!("{outer}.{at}")
            }
        };
        match self {
            Error::Json { at, reason } => Error::Json {
                at: join(at),
                reason,
            },
            Error::Model { at, reason } => Error::Model {
                at: join(at),
                reason,
            },
            Error::Grasp { at, reason } => Error::Grasp {
                at: join(at),
                reason,
            },
            Error::Joints { at, reason } => Error::Joints {
                at: join(at),
                reason,
            },
            Error::Urdf { at, reason } => Error::Urdf {
                at: join(at),
                reason,
            },
            Error::Mesh { at, reason } => Error::Mesh {
                at: join(at),
                reason,
            },
            Error::Scene { at, reason } => Error::Scene {
                at: join(at),
                reason,
            },
            Error::Params { at, reason } => Error::Params {
                at: join(at),
                reason,
            },
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (kind, at, reason) = match self {
            Error::Json { at, reason } => ("invalid JSON", at, reason),
            Error::Model { at, reason } => ("invalid model", at, reason),
            Error::Grasp { at, reason } => ("invalid grasp", at, reason),
            Error::Joints { at, reason } => ("invalid joints", at, reason),
            Error::Urdf { at, reason } => ("invalid URDF", at, reason),
            Error::Mesh { at, reason } => ("invalid mesh", at, reason),
            Error::Scene { at, reason } => ("invalid scene", at, reason),
            Error::Params { at, reason } => ("invalid parameter", at, reason),
        };
        if at.is_empty() {
            write!(f, "{kind}: {reason}")
        } else {
            write!(f, "{kind} at {at}: {reason}")
        }
    }
}

impl std::error::Error for Error {}

/// The most characters of a value an error message repeats.
pub(crate) const ECHO_CHARS: usize = 40;

/// `text` as an error message repeats it: at most [`ECHO_CHARS`] characters, then how long
/// it was.
pub(crate) fn echo(text: &str) -> String {
    match text.char_indices().nth(ECHO_CHARS) {
        None => text.to_string(),
        Some((end, _)) => format!("{}… ({} characters)", &text[..end], text.chars().count()),
    }
}

/// `message` with every quoted part (between backticks or double quotes) longer than
/// [`ECHO_CHARS`] cut as [`echo`] cuts it: a parser's message repeats what it read.
pub(crate) fn echo_quoted(message: &str) -> String {
    let mut out = String::with_capacity(message.len().min(1000));
    let mut rest = message;
    while let Some(open) = rest.find(['`', '"']) {
        let quote = rest[open..].chars().next().unwrap_or('"');
        out.push_str(&rest[..=open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find(quote) else {
            out.push_str(&echo(after));
            return out;
        };
        out.push_str(&echo(&after[..close]));
        out.push(quote);
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    out
}

/// A number as an error message shows it: plain when short (`12.5`, `-0.001`), else in
/// exponent form (`1e300`, `1.2345678901234567e-9`), never hundreds of digits.
pub(crate) fn shown(v: f64) -> String {
    let plain = v.to_string();
    if plain.len() <= 24 {
        plain
    } else {
        format!("{v:e}")
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_values_are_echoed_short() {
        assert_eq!(shown(12.5), "12.5");
        assert_eq!(shown(1e300), "1e300");
        assert_eq!(shown(-1.0e-300), "-1e-300");
        assert!(shown(f64::MIN_POSITIVE).len() < 30);
        assert_eq!(echo("short"), "short");
        let quoted = echo_quoted(&format!(
            "unknown variant `{}`, expected `a`",
            "x".repeat(500)
        ));
        assert_eq!(
            quoted,
            format!(
                "unknown variant `{}… (500 characters)`, expected `a`",
                "x".repeat(40)
            )
        );
        assert_eq!(echo_quoted("a \"b\" c"), "a \"b\" c");
        let long = "1 ".repeat(1_000_000);
        let e = echo(&long);
        assert!(e.len() < 80 && e.ends_with("(2000000 characters)"), "{e}");
        assert_eq!(
            echo(&"é".repeat(41)),
            format!("{}… (41 characters)", "é".repeat(40))
        );
    }
}
