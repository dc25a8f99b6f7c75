//! Hostile URDF text (issue 16): every shape of file that crashed, hung, ate memory, changed
//! silently or gave an error without a place, each refused with the element and the reader's
//! line and column, before any superlinear work.

#![cfg(all(feature = "urdf", not(target_arch = "wasm32")))]

use graspik::kinematics::urdf::{
    from_urdf, UrdfOptions, MAX_SHAPES_PER_LINK, MAX_URDF_DEPTH, MAX_URDF_JOINTS, MAX_URDF_NODES,
};
use graspik::Error;

/// A two-link robot with one revolute joint and a tip sphere; `edit` rewrites its text.
fn robot_with(edit: impl FnOnce(String) -> String) -> String {
    let base = r#"<?xml version="1.0"?>
<robot name="r">
  <link name="a"/>
  <link name="b"><collision><geometry><sphere radius="0.01"/></geometry></collision></link>
  <joint name="j" type="revolute">
    <parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"#;
    edit(base.to_string())
}

/// The error of importing `text`: an `Error::Urdf`, its display short.
fn error(text: &str) -> Error {
    let e = from_urdf(text, &UrdfOptions::default()).expect_err("must be refused");
    assert!(matches!(e, Error::Urdf { .. }), "{e:?}");
    assert!(e.to_string().len() < 400, "a long error: {e}");
    e
}

fn assert_error(text: &str, at: &str, words: &[&str]) {
    let e = error(text);
    assert_eq!(e.at(), at, "{e}");
    for w in words {
        assert!(e.to_string().contains(w), "{e} should say {w:?}");
    }
}

#[test]
fn the_base_robot_imports() {
    assert!(from_urdf(&robot_with(|s| s), &UrdfOptions::default()).is_ok());
}

#[test]
fn deep_nesting_is_refused_before_anything_recurses() {
    // 20,000 nested unknown elements overflowed urdf-rs's recursive reader (abort, 134).
    let text = robot_with(|s| {
        s.replace(
            r#"<link name="a"/>"#,
            &format!(
                r#"<link name="a">{}{}</link>"#,
                "<a>".repeat(20_000),
                "</a>".repeat(20_000)
            ),
        )
    });
    let e = error(&text);
    assert!(e.at().starts_with("line 3 column "), "{e}");
    assert!(
        e.to_string().contains(&format!("at most {MAX_URDF_DEPTH}")),
        "{e}"
    );
    // At the bound it is read (unknown elements are ignored).
    let ok = robot_with(|s| {
        let d = MAX_URDF_DEPTH - 2; // robot and link are two levels
        s.replace(
            r#"<link name="a"/>"#,
            &format!(
                r#"<link name="a">{}{}</link>"#,
                "<a>".repeat(d),
                "</a>".repeat(d)
            ),
        )
    });
    assert!(from_urdf(&ok, &UrdfOptions::default()).is_ok());
}

#[test]
fn huge_counts_are_refused_while_reading() {
    // A 10,000-joint chain took 38 s before the size check; now it is counted first.
    let n = MAX_URDF_JOINTS + 1;
    let links: String = (0..=n).map(|i| format!(r#"<link name="l{i}"/>"#)).collect();
    let joints: String = (0..n)
        .map(|i| {
            format!(
                r#"<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#,
                i + 1
            )
        })
        .collect();
    let chain = format!(r#"<robot name="c">{links}{joints}</robot>"#);
    assert_error(&chain, r#"robot "c""#, &["<link> elements; at most 1000"]);
    // One link's <visual> repeated: 65 of them, and 339,000 (a 20 MB file that took 2 GB).
    let visual = r#"<visual><geometry><box size="1 1 1"/></geometry></visual>"#;
    let many = |k: usize| {
        robot_with(|s| {
            s.replace(
                r#"<link name="a"/>"#,
                &format!(r#"<link name="a">{}</link>"#, visual.repeat(k)),
            )
        })
    };
    assert_error(
        &many(MAX_SHAPES_PER_LINK + 1),
        r#"link "a""#,
        &["65 <visual> elements; at most 64"],
    );
    assert!(from_urdf(&many(MAX_SHAPES_PER_LINK), &UrdfOptions::default()).is_ok());
    assert_error(
        &many(339_000),
        "robot",
        &[&format!("more than {MAX_URDF_NODES} XML nodes")],
    );
}

#[test]
fn xml_errors_have_the_readers_own_line_and_column_every_time() {
    // Reported at "1:56" or "1:65", changing from run to run (positions in urdf-rs's copy).
    let text = robot_with(|s| {
        s.replace(
            r#"<link name="a"/>"#,
            "\n\n\n\n\n\n<link name=\"c\" i<x=\"1\"/>",
        )
    });
    let first = error(&text).to_string();
    assert!(first.contains("at line 9 column 17"), "{first}");
    for _ in 0..20 {
        assert_eq!(error(&text).to_string(), first);
    }
    assert_error(
        &robot_with(|s| s + "trailing text"),
        "line 10 column 1",
        &["not well-formed XML"],
    );
    assert_error(
        "not xml at all",
        "line 1 column 1",
        &["not well-formed XML"],
    );
    assert_error(
        r#"<model name="m"/>"#,
        "robot",
        &["root element is <robot>"],
    );
}

#[test]
fn silent_changes_are_refused_by_name() {
    let cases: [(&str, &str, &str, &str); 9] = [
        // An infinite limit was read as ±180°.
        (
            r#"lower="-1""#,
            r#"lower="inf""#,
            r#"joint "j""#,
            r#"<limit> at line 7 column 5: lower="inf" holds a number that is not finite"#,
        ),
        // A NaN scale was imported and printed as null.
        (
            r#"<sphere radius="0.01"/>"#,
            r#"<mesh filename="m.stl" scale="NaN NaN NaN"/>"#,
            r#"link "b""#,
            "not finite",
        ),
        // A zero, negative or NaN sphere radius dropped the sphere without a word.
        (
            r#"radius="0.01""#,
            r#"radius="0""#,
            r#"link "b""#,
            "must be in (0, 100] m",
        ),
        (
            r#"radius="0.01""#,
            r#"radius="-0.01""#,
            r#"link "b""#,
            "must be in (0, 100] m",
        ),
        (
            r#"radius="0.01""#,
            r#"radius="NaN""#,
            r#"link "b""#,
            "not finite",
        ),
        // An empty joint name appeared as "θ2".
        (r#"name="j""#, r#"name="""#, "joint", r#"name="" is empty"#),
        (
            r#"<link name="a"/>"#,
            r#"<link name=" "/>"#,
            "link",
            "is empty",
        ),
        (
            r#"<parent link="a"/>"#,
            r#"<parent link=""/>"#,
            r#"joint "j""#,
            "is empty",
        ),
        (
            r#"xyz="0 0 1""#,
            r#"xyz="0 0""#,
            r#"joint "j""#,
            "must be 3 numbers, got 2",
        ),
    ];
    for (from, to, at, words) in cases {
        assert_error(&robot_with(|s| s.replacen(from, to, 1)), at, &[words]);
    }
}

#[test]
fn errors_say_where_in_urdf_terms_and_echo_little() {
    // An empty <geometry/> gave a two-line parser-debug message.
    assert_error(
        &robot_with(|s| {
            s.replace(
                r#"<geometry><sphere radius="0.01"/></geometry>"#,
                "<geometry/>",
            )
        }),
        r#"link "b""#,
        &["<geometry> at line 4 column 29: holds one shape", "got 0"],
    );
    // A <limit> without velocity named no joint.
    assert_error(
        &robot_with(|s| s.replace(r#" velocity="1""#, "")),
        r#"joint "j""#,
        &["needs a velocity"],
    );
    // A prismatic upper="1e6" was reported at fingers[3].joints[1].max.
    assert_error(
        &robot_with(|s| {
            s.replace("revolute", "prismatic")
                .replace(r#"upper="1""#, r#"upper="1e6""#)
        }),
        r#"joint "j""#,
        &["upper=\"1e6\" holds 1000000; each must be within ±100 m"],
    );
    // A radius of 1e300 printed 300 digits.
    let e = error(&robot_with(|s| {
        s.replace(r#"radius="0.01""#, r#"radius="1e300""#)
    }));
    assert!(e.to_string().contains("holds 1e300;"), "{e}");
    // An attribute of a million numbers echoed 2 MB.
    let e = error(&robot_with(|s| {
        s.replace(
            r#"xyz="0 0 1""#,
            &format!(r#"xyz="{}""#, "1 ".repeat(1_000_000)),
        )
    }));
    assert!(
        e.to_string()
            .contains("(2000000 characters)\" must be 3 numbers, got more"),
        "{e}"
    );
    // An unknown joint type and a missing child, by name.
    assert_error(
        &robot_with(|s| s.replace("revolute", "screw")),
        r#"joint "j""#,
        &["type=\"screw\" is not a URDF joint type"],
    );
    assert_error(
        &robot_with(|s| s.replace(r#"<child link="b"/>"#, "")),
        r#"joint "j""#,
        &["needs a <child"],
    );
}

#[test]
fn a_model_error_after_import_names_the_joint() {
    // Fixed joints fold into the next joint's origin: eleven of 10 m each put the revolute
    // joint 110 m out, past the model's ±10⁵ mm. The error names that joint, not `arm[0]`.
    let links: String = (0..=12)
        .map(|i| format!(r#"<link name="l{i}"/>"#))
        .collect();
    let fixed: String = (0..11)
        .map(|i| {
            format!(
                r#"<joint name="f{i}" type="fixed"><parent link="l{i}"/><child link="l{}"/><origin xyz="10 0 0"/></joint>"#,
                i + 1
            )
        })
        .collect();
    let text = format!(
        r#"<robot name="far">{links}{fixed}<joint name="swing" type="revolute"><parent link="l11"/><child link="l12"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
    );
    let e = error(&text);
    assert_eq!(e.at(), r#"joint "swing""#, "{e}");
    assert!(
        e.to_string()
            .contains("origin.xyz[0]: 110000 is out of the accepted range ±100000"),
        "{e}"
    );
}
