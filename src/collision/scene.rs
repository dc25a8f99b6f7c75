//! Scenes (mm, degrees): the obstacles around the robot, the allowed pairs, and the grasped
//! object a grasp may carry. Read from JSON with errors that name the field.
//!
//! ```json
//! {"obstacles": [
//!    {"name": "table", "halfspace": {"normal": [0, 0, 1], "offset_mm": 0}},
//!    {"name": "shelf", "box": {"size_mm": [400, 300, 20], "xyz_mm": [500, 0, 300], "rpy_deg": [0, 0, 0]}},
//!    {"name": "post",  "sphere": {"radius_mm": 40, "xyz_mm": [300, 300, 200]}},
//!    {"name": "bar",   "capsule": {"radius_mm": 15, "from_mm": [0, 400, 0], "to_mm": [0, 400, 600]}}],
//!  "allow": [["base_link", "table"], ["shoulder_link", "table"]]}
//! ```
//!
//! A half-space is the solid side opposite its normal: `normal · x ≤ offset` is inside.

use glam::{DMat3, DVec3, Mat3, Vec3};
use serde::Serialize;
use serde_json::Value;

use super::shape::{Primitive, Solid};
use crate::error::{Error, Result};
use crate::json::{kind, parse_strict};
use crate::kinematics::{align_z, Pose};

/// The largest coordinate or size accepted in a scene (mm), as for grasps.
pub const MAX_SCENE_MM: f64 = 1.0e5;
/// The most obstacles a scene may have.
pub const MAX_OBSTACLES: usize = 10_000;

/// One obstacle (or a grasped object): a name and a placed primitive.
#[derive(Clone, Debug)]
pub struct Obstacle {
    /// Its name, as `allow` and answers' `closest` name it.
    pub name: String,
    /// Its shape, placed in the base frame.
    pub solid: Solid,
    /// The JSON it was read from (mm, degrees), for writing it back and for the page.
    pub spec: Value,
}

impl PartialEq for Obstacle {
    fn eq(&self, other: &Self) -> bool {
        self.name == other.name && self.spec == other.spec
    }
}

/// A scene: obstacles and the (link, obstacle) or (link, link) pairs never checked.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Pairs never checked: a link and an obstacle, or two links (MoveIt's allowed-collision
    /// matrix). Either order.
    pub allow: Vec<[String; 2]>,
}

/// The JSON form of a scene, for writing.
#[derive(Serialize)]
struct SceneJson<'a> {
    obstacles: Vec<&'a Value>,
    #[serde(skip_serializing_if = "<[_]>::is_empty")]
    allow: &'a [[String; 2]],
}

impl Scene {
    /// Reads a scene file; errors name the field (`obstacles[2].box.size_mm[1]`).
    pub fn from_json(text: &str) -> Result<Scene> {
        Scene::from_value(&parse_strict(text)?)
    }

    /// Reads a scene from parsed JSON. Unknown keys are ignored.
    pub fn from_value(v: &Value) -> Result<Scene> {
        if !v.is_object() {
            return Err(Error::scene(
                "",
                format!(
                    "a scene is a JSON object {{\"obstacles\": [...]}}, got {}",
                    kind(Some(v))
                ),
            ));
        }
        let list = match v.get("obstacles") {
            None => &Vec::new(),
            Some(Value::Array(a)) => a,
            other => {
                return Err(Error::scene(
                    "obstacles",
                    format!("expected an array of obstacles, got {}", kind(other)),
                ))
            }
        };
        if list.len() > MAX_OBSTACLES {
            return Err(Error::scene(
                "obstacles",
                format!("{} obstacles; at most {MAX_OBSTACLES}", list.len()),
            ));
        }
        let mut obstacles = Vec::with_capacity(list.len());
        let mut names = std::collections::HashSet::new();
        for (i, o) in list.iter().enumerate() {
            let at = format!("obstacles[{i}]");
            let ob = Obstacle::from_value(o, &at, true)?;
            if !names.insert(ob.name.clone()) {
                return Err(Error::scene(
                    format!("{at}.name"),
                    format!("obstacle name \"{}\" is given twice", ob.name),
                ));
            }
            obstacles.push(ob);
        }
        let allow = match v.get("allow") {
            None => Vec::new(),
            Some(Value::Array(a)) => a
                .iter()
                .enumerate()
                .map(|(i, p)| match p.as_array().map(Vec::as_slice) {
                    Some([Value::String(x), Value::String(y)]) => Ok([x.clone(), y.clone()]),
                    _ => Err(Error::scene(
                        format!("allow[{i}]"),
                        format!(
                            "expected a pair of names [\"link\", \"obstacle or link\"], got {}",
                            short(p)
                        ),
                    )),
                })
                .collect::<Result<Vec<_>>>()?,
            other => {
                return Err(Error::scene(
                    "allow",
                    format!("expected an array of name pairs, got {}", kind(other)),
                ))
            }
        };
        Ok(Scene { obstacles, allow })
    }

    /// The scene as JSON (the obstacles as they were read).
    #[must_use]
    pub fn to_json(&self) -> String {
        crate::json::to_pretty(&SceneJson {
            obstacles: self.obstacles.iter().map(|o| &o.spec).collect(),
            allow: &self.allow,
        })
    }

    /// Whether the pair `(a, b)` is allowed (never checked), in either order.
    #[must_use]
    pub fn allows(&self, a: &str, b: &str) -> bool {
        self.allow
            .iter()
            .any(|[x, y]| (x == a && y == b) || (x == b && y == a))
    }
}

/// At most 60 characters of a JSON value, for error messages.
fn short(v: &Value) -> String {
    let t = v.to_string();
    if t.chars().count() > 60 {
        format!("{}…", t.chars().take(57).collect::<String>())
    } else {
        t
    }
}

impl Obstacle {
    /// Reads one obstacle or grasped object `{"name": .., "<shape>": {..}}` (a half-space only
    /// where `halfspace` allows it); errors under `at`.
    pub fn from_value(v: &Value, at: &str, halfspace: bool) -> Result<Obstacle> {
        let Some(map) = v.as_object() else {
            return Err(Error::scene(
                at,
                format!(
                    "expected an object {{\"name\": .., \"box\": {{..}}}}, got {}",
                    kind(Some(v))
                ),
            ));
        };
        let name = match map.get("name") {
            Some(Value::String(s)) if !s.is_empty() && s.chars().count() <= 200 => s.clone(),
            Some(Value::String(_)) => {
                return Err(Error::scene(
                    format!("{at}.name"),
                    "a name of 1 to 200 characters",
                ))
            }
            None => {
                return Err(Error::scene(
                    format!("{at}.name"),
                    "missing: every obstacle has a name",
                ))
            }
            other => {
                return Err(Error::scene(
                    format!("{at}.name"),
                    format!("expected a string, got {}", kind(other)),
                ))
            }
        };
        let kinds: Vec<&str> = ["sphere", "box", "capsule", "cylinder", "halfspace"]
            .into_iter()
            .filter(|k| map.contains_key(*k))
            .collect();
        let shape = match kinds.as_slice() {
            [one] => *one,
            [] => {
                return Err(Error::scene(
                    at,
                    "no shape: give one of \"sphere\", \"box\", \"capsule\", \"cylinder\" or \"halfspace\"",
                ))
            }
            many => {
                return Err(Error::scene(at, format!("one shape per obstacle, got {}", many.join(" and "))))
            }
        };
        let at = format!("{at}.{shape}");
        let body = map.get(shape).expect("present");
        if !body.is_object() {
            return Err(Error::scene(
                &at,
                format!("expected an object, got {}", kind(Some(body))),
            ));
        }
        let xyz = |key: &str| -> Result<DVec3> {
            Ok(match body.get(key) {
                None => DVec3::ZERO,
                Some(_) => DVec3::from(numbers3(
                    body.get(key),
                    &format!("{at}.{key}"),
                    MAX_SCENE_MM,
                )?),
            })
        };
        let rpy = || -> Result<DMat3> {
            let r = match body.get("rpy_deg") {
                None => DVec3::ZERO,
                Some(_) => DVec3::from(numbers3(
                    body.get("rpy_deg"),
                    &format!("{at}.rpy_deg"),
                    7200.0,
                )?),
            }
            .map(f64::to_radians);
            Ok(DMat3::from_rotation_z(r.z)
                * DMat3::from_rotation_y(r.y)
                * DMat3::from_rotation_x(r.x))
        };
        let size = |key: &str| -> Result<f64> { positive(body.get(key), &format!("{at}.{key}")) };
        let (primitive, rot, pos) = match shape {
            "sphere" => (
                Primitive::Sphere(size("radius_mm")? as f32),
                DMat3::IDENTITY,
                xyz("xyz_mm")?,
            ),
            "box" => {
                let s = numbers3(body.get("size_mm"), &format!("{at}.size_mm"), MAX_SCENE_MM)?;
                for (i, v) in s.iter().enumerate() {
                    if *v <= 0.0 {
                        return Err(Error::scene(
                            format!("{at}.size_mm[{i}]"),
                            format!(
                                "must be a positive number of mm, got {}",
                                crate::error::shown(*v)
                            ),
                        ));
                    }
                }
                (
                    Primitive::Box(Vec3::from(s.map(|v| 0.5 * v as f32))),
                    rpy()?,
                    xyz("xyz_mm")?,
                )
            }
            "cylinder" => {
                let r = size("radius_mm")?;
                let l = size("length_mm")?;
                (
                    Primitive::Cylinder(r as f32, 0.5 * l as f32),
                    rpy()?,
                    xyz("xyz_mm")?,
                )
            }
            "capsule" => {
                let r = size("radius_mm")?;
                let a = DVec3::from(numbers3(
                    body.get("from_mm"),
                    &format!("{at}.from_mm"),
                    MAX_SCENE_MM,
                )?);
                let b = DVec3::from(numbers3(
                    body.get("to_mm"),
                    &format!("{at}.to_mm"),
                    MAX_SCENE_MM,
                )?);
                let d = b - a;
                let len = d.length();
                let rot = if len > 1e-9 {
                    align_z(d / len)
                } else {
                    DMat3::IDENTITY
                };
                (
                    Primitive::Capsule(r as f32, 0.5 * len as f32),
                    rot,
                    0.5 * (a + b),
                )
            }
            _ => {
                if !halfspace {
                    return Err(Error::scene(
                        at,
                        "a grasped object is a sphere, box, capsule or cylinder, not a half-space",
                    ));
                }
                let n = DVec3::from(numbers3(
                    body.get("normal"),
                    &format!("{at}.normal"),
                    MAX_SCENE_MM,
                )?);
                let Some(n) = n.try_normalize().filter(|_| n.length() > 1e-9) else {
                    return Err(Error::scene(format!("{at}.normal"), "the normal is zero"));
                };
                let offset = match body.get("offset_mm") {
                    None => 0.0,
                    Some(_) => number(
                        body.get("offset_mm"),
                        &format!("{at}.offset_mm"),
                        MAX_SCENE_MM,
                    )?,
                };
                (Primitive::Halfspace, align_z(n), n * offset)
            }
        };
        let local = Pose::new(
            Mat3::from_cols(
                rot.x_axis.as_vec3(),
                rot.y_axis.as_vec3(),
                rot.z_axis.as_vec3(),
            ),
            pos.as_vec3(),
        );
        Ok(Obstacle {
            name,
            solid: Solid::new(primitive, local),
            spec: v.clone(),
        })
    }
}

fn number(v: Option<&Value>, at: &str, limit: f64) -> Result<f64> {
    let x = v.and_then(Value::as_f64).ok_or_else(|| {
        Error::scene(
            at,
            format!(
                "expected a number, got {}",
                v.map_or("nothing".into(), short)
            ),
        )
    })?;
    if !x.is_finite() || x.abs() > limit {
        return Err(Error::scene(
            at,
            format!("{x} is beyond the accepted range ±{limit:.0e}"),
        ));
    }
    Ok(x)
}

fn positive(v: Option<&Value>, at: &str) -> Result<f64> {
    let x = number(v, at, MAX_SCENE_MM)?;
    if x <= 0.0 {
        return Err(Error::scene(
            at,
            format!(
                "must be a positive number of mm, got {}",
                crate::error::shown(x)
            ),
        ));
    }
    Ok(x)
}

fn numbers3(v: Option<&Value>, at: &str, limit: f64) -> Result<[f64; 3]> {
    let a = v
        .and_then(Value::as_array)
        .filter(|a| a.len() == 3)
        .ok_or_else(|| {
            Error::scene(
                at,
                format!(
                    "expected an array of 3 numbers, got {}",
                    v.map_or("nothing".into(), short)
                ),
            )
        })?;
    let mut out = [0.0; 3];
    for (i, x) in a.iter().enumerate() {
        out[i] = number(Some(x), &format!("{at}[{i}]"), limit)?;
    }
    Ok(out)
}
