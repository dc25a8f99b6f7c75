//! A URDF's text checked as XML before urdf-rs reads it.
//!
//! urdf-rs parses a file twice (RustyXML, recursively, then serde-xml-rs on a re-serialised
//! copy), so a hostile file could overflow the stack, and its errors point into the copy, at
//! positions that change from run to run. Here roxmltree reads the text once, iteratively,
//! with a bound on its nodes; then the elements graspik reads are walked with their bounds:
//! nesting depth, links, joints and shapes; names present and non-empty; every number finite,
//! in range and as many as the attribute takes; one `<geometry>` shape. A file that passes is
//! one urdf-rs reads as written. Errors give the element's owner (`joint "elbow"`), the element
//! and the reader's own line and column, and echo at most a few dozen characters of a value.

use roxmltree::{Document, Node, ParsingOptions};

use super::read::MM;
use crate::error::{echo, shown, Error, Result};
use crate::kinematics::limits::{MAX_ANGLE_DEG, MAX_LENGTH_MM};
use crate::kinematics::spec::MAX_SHAPE_MM;

/// The deepest an element may be nested (`<robot>` is depth 1, a `<mesh>` in a link's visual
/// depth 5); deeper elements, even unknown ones, are refused before anything recurses.
pub const MAX_URDF_DEPTH: usize = 32;
/// The most XML nodes (elements, texts, comments) a URDF may have: the reader stops there.
pub const MAX_URDF_NODES: u32 = 200_000;
/// The most `<link>` elements a URDF may have.
pub const MAX_URDF_LINKS: usize = 1_000;
/// The most `<joint>` elements a URDF may have.
pub const MAX_URDF_JOINTS: usize = 1_000;
/// The most `<visual>` (and, separately, `<collision>`) elements one link may have.
pub const MAX_SHAPES_PER_LINK: usize = 64;
/// The most `<visual>` and `<collision>` elements a URDF may have in all.
pub const MAX_URDF_SHAPES: usize = 10_000;

const JOINT_TYPES: [&str; 7] = [
    "revolute",
    "continuous",
    "prismatic",
    "fixed",
    "floating",
    "planar",
    "spherical",
];
const SHAPES: [&str; 5] = ["box", "cylinder", "sphere", "capsule", "mesh"];

/// What a number must be besides finite.
#[derive(Clone, Copy)]
enum Rule {
    /// |v| ≤ the bound (in the unit named).
    Within(f64, &'static str),
    /// 0 < v ≤ the bound (in the unit named).
    Positive(f64, &'static str),
    /// v ≠ 0, |v| ≤ the bound.
    NonZero(f64),
    /// 0 ≤ v ≤ 1.
    Unit,
    /// Any finite number.
    Finite,
}

/// Checks `text` as a URDF (see the module).
pub(super) fn check(text: &str) -> Result<()> {
    let options = ParsingOptions {
        allow_dtd: false,
        nodes_limit: MAX_URDF_NODES,
        ..ParsingOptions::default()
    };
    let doc = Document::parse_with_options(text, options).map_err(|e| match e {
        roxmltree::Error::NodesLimitReached => Error::urdf(
            "robot",
            format!("more than {MAX_URDF_NODES} XML nodes (elements, texts and comments)"),
        ),
        e => {
            let p = e.pos();
            Error::urdf(
                format!("line {} column {}", p.row, p.col),
                format!("not well-formed XML: {e}"),
            )
        }
    })?;
    depth(&doc)?;
    Checker { doc: &doc }.robot(doc.root_element())
}

/// Refuses elements nested deeper than [`MAX_URDF_DEPTH`] (one pass, no recursion).
fn depth(doc: &Document) -> Result<()> {
    let mut depth = vec![0usize; doc.descendants().count() + 1];
    for n in doc.descendants() {
        let d = n.parent().map_or(0, |p| depth[p.id().get() as usize] + 1);
        depth[n.id().get() as usize] = d;
        if n.is_element() && d > MAX_URDF_DEPTH {
            let p = doc.text_pos_at(n.range().start);
            return Err(Error::urdf(
                format!("line {} column {}", p.row, p.col),
                format!(
                    "<{}> is nested {d} elements deep; a URDF may nest at most {MAX_URDF_DEPTH}",
                    echo(n.tag_name().name())
                ),
            ));
        }
    }
    Ok(())
}

struct Checker<'a, 'input> {
    doc: &'a Document<'input>,
}

impl<'input> Checker<'_, 'input> {
    /// The error at element `n`, owned by `owner` (`joint "elbow"`).
    fn err(&self, owner: &str, n: Node, what: impl std::fmt::Display) -> Error {
        let p = self.doc.text_pos_at(n.range().start);
        Error::urdf(
            owner,
            format!(
                "<{}> at line {} column {}: {what}",
                n.tag_name().name(),
                p.row,
                p.col
            ),
        )
    }

    fn children<'b>(
        &self,
        n: Node<'b, 'input>,
        tag: &'b str,
    ) -> impl Iterator<Item = Node<'b, 'input>> {
        n.children()
            .filter(move |c| c.is_element() && c.tag_name().name() == tag)
    }

    /// The one `<tag>` child of `n`, if any; two are an error.
    fn one<'b>(
        &self,
        owner: &str,
        n: Node<'b, 'input>,
        tag: &'b str,
    ) -> Result<Option<Node<'b, 'input>>> {
        let mut it = self.children(n, tag);
        let first = it.next();
        if let Some(second) = it.next() {
            return Err(self.err(
                owner,
                second,
                format!("a second <{tag}> in one <{}>", n.tag_name().name()),
            ));
        }
        Ok(first)
    }

    fn required<'b>(&self, owner: &str, n: Node<'b, 'input>, attr: &str) -> Result<&'b str> {
        n.attribute(attr)
            .ok_or_else(|| self.err(owner, n, format!("needs a {attr}=\"…\" attribute")))
    }

    /// A name attribute: present and not empty.
    fn name<'b>(&self, owner: &str, n: Node<'b, 'input>, attr: &str) -> Result<&'b str> {
        let v = self.required(owner, n, attr)?;
        if v.trim().is_empty() {
            return Err(self.err(
                owner,
                n,
                format!("{attr}=\"{}\" is empty; names must not be", echo(v)),
            ));
        }
        Ok(v)
    }

    /// Attribute `attr` of `n`, if present: `count` numbers, each finite and within `rule`.
    fn numbers(
        &self,
        owner: &str,
        n: Node,
        attr: &str,
        count: usize,
        rule: Rule,
    ) -> Result<Option<Vec<f64>>> {
        let Some(text) = n.attribute(attr) else {
            return Ok(None);
        };
        let bad = |why: String| self.err(owner, n, format!("{attr}=\"{}\" {why}", echo(text)));
        let items: Vec<&str> = text.split_whitespace().take(count + 1).collect();
        if items.len() != count {
            let what = if count == 1 {
                "one number".to_string()
            } else {
                format!("{count} numbers")
            };
            let got = if items.len() > count {
                "more".to_string()
            } else {
                items.len().to_string()
            };
            return Err(bad(format!("must be {what}, got {got}")));
        }
        let mut out = Vec::with_capacity(count);
        for item in items {
            let v: f64 = item
                .parse()
                .map_err(|_| bad(format!("holds \"{}\", which is not a number", echo(item))))?;
            if !v.is_finite() {
                return Err(bad("holds a number that is not finite".into()));
            }
            let ok = match rule {
                Rule::Within(b, _) => v.abs() <= b,
                Rule::Positive(b, _) => v > 0.0 && v <= b,
                Rule::NonZero(b) => v != 0.0 && v.abs() <= b,
                Rule::Unit => (0.0..=1.0).contains(&v),
                Rule::Finite => true,
            };
            if !ok {
                let range = match rule {
                    Rule::Within(b, unit) => format!("within ±{}{unit}", shown(b)),
                    Rule::Positive(b, unit) => format!("in (0, {}]{unit}", shown(b)),
                    Rule::NonZero(b) => format!("non-zero and within ±{}", shown(b)),
                    Rule::Unit => "in [0, 1]".into(),
                    Rule::Finite => unreachable!("finite numbers pass"),
                };
                return Err(bad(format!("holds {}; each must be {range}", shown(v))));
            }
            out.push(v);
        }
        Ok(Some(out))
    }

    fn robot(&self, root: Node) -> Result<()> {
        if root.tag_name().name() != "robot" {
            return Err(self.err("robot", root, "a URDF's root element is <robot>"));
        }
        let name = root.attribute("name").unwrap_or("");
        let owner = format!("robot \"{}\"", echo(name));
        let count = |tag: &str| self.children(root, tag).count();
        for (tag, max) in [("link", MAX_URDF_LINKS), ("joint", MAX_URDF_JOINTS)] {
            let n = count(tag);
            if n > max {
                return Err(self.err(
                    &owner,
                    root,
                    format!("has {n} <{tag}> elements; at most {max}"),
                ));
            }
        }
        let mut shapes = 0;
        for link in self.children(root, "link") {
            shapes += self.link(link)?;
            if shapes > MAX_URDF_SHAPES {
                return Err(self.err(
                    &owner,
                    link,
                    format!("more than {MAX_URDF_SHAPES} <visual> and <collision> elements in all"),
                ));
            }
        }
        // The URDF version, as urdf-rs reads it: 1.0 when absent or malformed.
        let version = root
            .attribute("version")
            .and_then(|v| {
                let (major, minor) = v.trim().split_once('.')?;
                Some((major.parse::<u32>().ok()?, minor.parse::<u32>().ok()?))
            })
            .unwrap_or((1, 0));
        for joint in self.children(root, "joint") {
            self.joint(joint, version)?;
        }
        for m in self.children(root, "material") {
            self.material(&owner, m)?;
        }
        Ok(())
    }

    /// Checks a `<link>`; returns how many shapes it has.
    fn link(&self, link: Node) -> Result<usize> {
        let name = self.name("link", link, "name")?;
        let owner = format!("link \"{}\"", echo(name));
        let mut shapes = 0;
        for tag in ["visual", "collision"] {
            let n = self.children(link, tag).count();
            if n > MAX_SHAPES_PER_LINK {
                return Err(self.err(
                    &owner,
                    link,
                    format!("has {n} <{tag}> elements; at most {MAX_SHAPES_PER_LINK}"),
                ));
            }
            shapes += n;
            for v in self.children(link, tag) {
                self.origin(&owner, v)?;
                let Some(g) = self.one(&owner, v, "geometry")? else {
                    return Err(self.err(&owner, v, "needs a <geometry>"));
                };
                self.geometry(&owner, g)?;
                if tag == "visual" {
                    if let Some(m) = self.one(&owner, v, "material")? {
                        self.material(&owner, m)?;
                    }
                }
            }
        }
        if let Some(i) = self.one(&owner, link, "inertial")? {
            self.origin(&owner, i)?;
            let Some(mass) = self.one(&owner, i, "mass")? else {
                return Err(self.err(&owner, i, "needs a <mass>"));
            };
            self.required(&owner, mass, "value")?;
            self.numbers(&owner, mass, "value", 1, Rule::Finite)?;
            let Some(inertia) = self.one(&owner, i, "inertia")? else {
                return Err(self.err(&owner, i, "needs an <inertia>"));
            };
            for a in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                self.required(&owner, inertia, a)?;
                self.numbers(&owner, inertia, a, 1, Rule::Finite)?;
            }
        }
        Ok(shapes)
    }

    /// The `<origin>` of `n`, if any: xyz within the length bound, rpy within the angle bound.
    fn origin(&self, owner: &str, n: Node) -> Result<()> {
        if let Some(o) = self.one(owner, n, "origin")? {
            self.numbers(owner, o, "xyz", 3, Rule::Within(MAX_LENGTH_MM / MM, " m"))?;
            self.numbers(
                owner,
                o,
                "rpy",
                3,
                Rule::Within(MAX_ANGLE_DEG.to_radians(), " rad"),
            )?;
            self.numbers(owner, o, "quat_xyzw", 4, Rule::Within(1.0e6, ""))?;
        }
        Ok(())
    }

    fn geometry(&self, owner: &str, g: Node) -> Result<()> {
        let shapes: Vec<Node> = g.children().filter(Node::is_element).collect();
        let [s] = shapes.as_slice() else {
            return Err(self.err(
                owner,
                g,
                format!(
                    "holds one shape (<box>, <cylinder>, <sphere>, <capsule> or <mesh>), got {}",
                    shapes.len()
                ),
            ));
        };
        let tag = s.tag_name().name();
        if !SHAPES.contains(&tag) {
            return Err(self.err(
                owner,
                *s,
                "is not a shape: <box>, <cylinder>, <sphere>, <capsule> or <mesh>",
            ));
        }
        let size = Rule::Positive(MAX_SHAPE_MM / MM, " m");
        let attrs: &[(&str, usize)] = match tag {
            "box" => &[("size", 3)],
            "cylinder" | "capsule" => &[("radius", 1), ("length", 1)],
            "sphere" => &[("radius", 1)],
            _ => {
                self.required(owner, *s, "filename")?;
                self.numbers(owner, *s, "scale", 3, Rule::NonZero(1.0e6))?;
                return Ok(());
            }
        };
        for &(a, k) in attrs {
            self.required(owner, *s, a)?;
            self.numbers(owner, *s, a, k, size)?;
        }
        Ok(())
    }

    fn material(&self, owner: &str, m: Node) -> Result<()> {
        self.required(owner, m, "name")?;
        if let Some(c) = self.one(owner, m, "color")? {
            self.required(owner, c, "rgba")?;
            self.numbers(owner, c, "rgba", 4, Rule::Unit)?;
        }
        if let Some(t) = self.one(owner, m, "texture")? {
            self.required(owner, t, "filename")?;
        }
        Ok(())
    }

    /// Checks a `<joint>` of a URDF of `version` (major, minor).
    fn joint(&self, j: Node, version: (u32, u32)) -> Result<()> {
        let name = self.name("joint", j, "name")?;
        let owner = format!("joint \"{}\"", echo(name));
        let kind = self.required(&owner, j, "type")?;
        if !JOINT_TYPES.contains(&kind) {
            return Err(self.err(
                &owner,
                j,
                format!(
                    "type=\"{}\" is not a URDF joint type ({})",
                    echo(kind),
                    JOINT_TYPES.join(", ")
                ),
            ));
        }
        self.origin(&owner, j)?;
        for tag in ["parent", "child"] {
            let Some(l) = self.one(&owner, j, tag)? else {
                return Err(self.err(&owner, j, format!("needs a <{tag} link=\"…\"/>")));
            };
            self.name(&owner, l, "link")?;
        }
        if let Some(a) = self.one(&owner, j, "axis")? {
            self.required(&owner, a, "xyz")?;
            self.numbers(&owner, a, "xyz", 3, Rule::Within(MAX_LENGTH_MM, ""))?;
        }
        if let Some(l) = self.one(&owner, j, "limit")? {
            let bound = if kind == "prismatic" {
                Rule::Within(MAX_LENGTH_MM / MM, " m")
            } else {
                Rule::Within(MAX_ANGLE_DEG.to_radians(), " rad")
            };
            for a in ["lower", "upper"] {
                self.numbers(&owner, l, a, 1, bound)?;
            }
            for a in ["effort", "velocity", "acceleration", "deceleration", "jerk"] {
                self.numbers(&owner, l, a, 1, Rule::Finite)?;
            }
            // urdf-rs's rule: before URDF 1.2 a <limit> needs its velocity.
            if version < (1, 2) {
                self.required(&owner, l, "velocity")?;
            }
        }
        if let Some(m) = self.one(&owner, j, "mimic")? {
            self.name(&owner, m, "joint")?;
            for a in ["multiplier", "offset"] {
                self.numbers(&owner, m, a, 1, Rule::Finite)?;
            }
        }
        if let Some(d) = self.one(&owner, j, "dynamics")? {
            for a in ["damping", "friction"] {
                self.numbers(&owner, d, a, 1, Rule::Finite)?;
            }
        }
        if let Some(c) = self.one(&owner, j, "calibration")? {
            for a in ["rising", "falling"] {
                self.numbers(&owner, c, a, 1, Rule::Finite)?;
            }
        }
        if let Some(s) = self.one(&owner, j, "safety_controller")? {
            self.required(&owner, s, "k_velocity")?;
            for a in [
                "soft_lower_limit",
                "soft_upper_limit",
                "k_position",
                "k_velocity",
            ] {
                self.numbers(&owner, s, a, 1, Rule::Finite)?;
            }
        }
        Ok(())
    }
}
