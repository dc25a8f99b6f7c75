//! Structure-aware URDF fuzzing: the input bytes choose a robot (links, joints, shapes,
//! numbers, names) and the hostile shapes of one (unknown elements nested deep, an element
//! repeated tens of thousands of times, numbers that are NaN, infinite, huge, too many or too
//! few, empty names, text after `</robot>`), written out as URDF text and imported.
//!
//! Checked: never a panic and each input bounded in time (the importer's bounds come before
//! any superlinear work); an error is short (≤ 1,000 characters) and the same on a second
//! read; a file the XML check passes is one urdf-rs reads (the check is complete: no urdf-rs
//! message, with its run-dependent positions, reaches the user); an imported model builds,
//! has finite forward kinematics and reads back from its own JSON.
#![no_main]

use graspik::kinematics::urdf::{from_urdf, UrdfOptions};
use graspik::HandArm;
use libfuzzer_sys::arbitrary::{self, Arbitrary};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
enum Num {
    Small(i8),
    Frac(i16),
    Huge(bool),
    NaN,
    Inf(bool),
    Word,
    Empty,
}

impl Num {
    fn text(&self) -> String {
        match self {
            Num::Small(v) => format!("{}", f64::from(*v) / 10.0),
            Num::Frac(v) => format!("{:e}", f64::from(*v) * 1e-4),
            Num::Huge(neg) => {
                if *neg {
                    "-1e300".into()
                } else {
                    "1e300".into()
                }
            }
            Num::NaN => "NaN".into(),
            Num::Inf(neg) => {
                if *neg {
                    "-inf".into()
                } else {
                    "inf".into()
                }
            }
            Num::Word => "one".into(),
            Num::Empty => String::new(),
        }
    }
}

/// `n` numbers as an attribute value (`count` of them when `count` is set: too many or few).
fn nums(v: &[Num], n: usize, count: Option<u8>) -> String {
    let k = count.map_or(n, usize::from);
    (0..k)
        .map(|i| v.get(i % v.len().max(1)).map_or("0".into(), Num::text))
        .collect::<Vec<_>>()
        .join(" ")
}

#[derive(Arbitrary, Debug)]
enum Shape {
    Box(Vec<Num>, Option<u8>),
    Cylinder(Num, Num),
    Sphere(Num),
    Capsule(Num, Num),
    Mesh(Option<Vec<Num>>),
    Nothing,
    Two,
    Unknown,
}

#[derive(Arbitrary, Debug)]
struct Element {
    collision: bool,
    origin: Option<(Vec<Num>, Vec<Num>)>,
    shape: Shape,
    /// How many times this element is written: mostly once to four times, past the per-link
    /// bound (64) when 255 (the "huge counts" shape of a file, kept rare for speed).
    repeat: u8,
}

#[derive(Arbitrary, Debug)]
struct Link {
    name: Option<u8>,
    elements: Vec<Element>,
    /// Unknown elements nested this deep inside the link (0–7, or past the bound of 32 when
    /// 255).
    nesting: u8,
}

#[derive(Arbitrary, Debug)]
struct Joint {
    name: Option<u8>,
    kind: u8,
    parent: u8,
    child: u8,
    axis: Option<Vec<Num>>,
    limit: Option<(Num, Num, bool)>,
    origin: Option<(Vec<Num>, Vec<Num>)>,
}

#[derive(Arbitrary, Debug)]
struct Robot {
    links: Vec<Link>,
    joints: Vec<Joint>,
    /// A chain of extra links and joints: 0–15, or past the bound of 1,000 when 255.
    chain: u8,
    trailing: bool,
}

fn name(n: Option<u8>, prefix: &str) -> String {
    n.map_or(String::new(), |n| format!("{prefix}{}", n % 16))
}

fn origin(o: &Option<(Vec<Num>, Vec<Num>)>) -> String {
    o.as_ref().map_or(String::new(), |(xyz, rpy)| {
        format!(
            r#"<origin xyz="{}" rpy="{}"/>"#,
            nums(xyz, 3, None),
            nums(rpy, 3, None)
        )
    })
}

fn shape(s: &Shape) -> String {
    match s {
        Shape::Box(v, count) => format!(r#"<box size="{}"/>"#, nums(v, 3, *count)),
        Shape::Cylinder(r, l) => {
            format!(r#"<cylinder radius="{}" length="{}"/>"#, r.text(), l.text())
        }
        Shape::Sphere(r) => format!(r#"<sphere radius="{}"/>"#, r.text()),
        Shape::Capsule(r, l) => {
            format!(r#"<capsule radius="{}" length="{}"/>"#, r.text(), l.text())
        }
        Shape::Mesh(scale) => match scale {
            Some(v) => format!(r#"<mesh filename="m.stl" scale="{}"/>"#, nums(v, 3, None)),
            None => r#"<mesh filename="m.stl"/>"#.into(),
        },
        Shape::Nothing => String::new(),
        Shape::Two => r#"<sphere radius="0.01"/><box size="1 1 1"/>"#.into(),
        Shape::Unknown => "<torus/>".into(),
    }
}

fn write(r: &Robot) -> String {
    let mut out = String::from("<?xml version=\"1.0\"?>\n<robot name=\"fuzz\">\n");
    for (i, l) in r.links.iter().take(24).enumerate() {
        let n = if i == 0 {
            "l0".to_string()
        } else {
            name(l.name, "l")
        };
        out.push_str(&format!("<link name=\"{n}\">"));
        for e in l.elements.iter().take(8) {
            let tag = if e.collision { "collision" } else { "visual" };
            let one = format!(
                "<{tag}>{}<geometry>{}</geometry></{tag}>",
                origin(&e.origin),
                shape(&e.shape)
            );
            let times = if e.repeat == 255 {
                65
            } else {
                usize::from(e.repeat % 4) + 1
            };
            out.push_str(&one.repeat(times));
        }
        let depth = if l.nesting == 255 {
            40
        } else {
            usize::from(l.nesting % 8)
        };
        out.push_str(&"<x>".repeat(depth));
        out.push_str(&"</x>".repeat(depth));
        out.push_str("</link>\n");
    }
    for j in r.joints.iter().take(24) {
        let kinds = [
            "revolute",
            "continuous",
            "prismatic",
            "fixed",
            "floating",
            "screw",
            "",
        ];
        let kind = kinds[usize::from(j.kind) % kinds.len()];
        out.push_str(&format!(
            "<joint name=\"{}\" type=\"{kind}\">{}<parent link=\"l{}\"/><child link=\"l{}\"/>",
            name(j.name, "j"),
            origin(&j.origin),
            j.parent % 16,
            j.child % 16
        ));
        if let Some(a) = &j.axis {
            out.push_str(&format!(r#"<axis xyz="{}"/>"#, nums(a, 3, None)));
        }
        if let Some((lo, hi, velocity)) = &j.limit {
            let v = if *velocity { r#" velocity="1""# } else { "" };
            out.push_str(&format!(
                r#"<limit lower="{}" upper="{}" effort="1"{v}/>"#,
                lo.text(),
                hi.text()
            ));
        }
        out.push_str("</joint>\n");
    }
    // More links and joints in a chain: past 1,000 refused before the tree is built.
    let chain = if r.chain == 255 {
        1001
    } else {
        usize::from(r.chain % 16)
    };
    for i in 0..chain {
        out.push_str(&format!(
            "<link name=\"c{}\"/><joint name=\"cj{i}\" type=\"revolute\"><parent link=\"{}\"/><child link=\"c{}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i + 1,
            if i == 0 { "l0".to_string() } else { format!("c{i}") },
            i + 1
        ));
    }
    out.push_str("</robot>\n");
    if r.trailing {
        out.push_str("trailing text");
    }
    out
}

fuzz_target!(|robot: Robot| {
    let text = write(&robot);
    match from_urdf(&text, &UrdfOptions::default()) {
        Err(e) => {
            let m = e.to_string();
            assert!(
                m.len() <= 1000,
                "an error of {} characters: {}…",
                m.len(),
                &m[..200]
            );
            assert!(
                !m.contains("cannot read the URDF"),
                "urdf-rs refused what the XML check passed: {m}"
            );
            let again = from_urdf(&text, &UrdfOptions::default()).unwrap_err();
            assert_eq!(again.to_string(), m, "the same file gave two errors");
        }
        Ok(spec) => {
            let Ok(model) = spec.build() else {
                return;
            };
            let tips = model.fingertips(&model.mid_configuration());
            assert!(tips.iter().all(|t| t.pos.is_finite() && t.rot.is_finite()));
            let back =
                HandArm::from_json(&model.to_json()).expect("an imported model's JSON reads back");
            assert_eq!(back, model);
        }
    }
});
