//! Any bytes as a grasp file: an error, or one grasp or error per entry, never a panic; every
//! grasp read back from its own JSON is the same grasp; errors name a place.
#![no_main]

use graspik::io::{parse_grasp, parse_grasp_file, GraspSpec};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match parse_grasp_file(text) {
        Err(e) => assert!(!e.to_string().is_empty()),
        Ok(grasps) => {
            for (i, g) in grasps.into_iter().enumerate() {
                match g {
                    Ok(g) => {
                        let json = serde_json::to_string(&GraspSpec::from(&g)).unwrap();
                        assert_eq!(parse_grasp(&json).expect("its own JSON reads back"), g);
                    }
                    Err(e) => assert!(e.at().starts_with(&format!("grasps[{i}]")), "{e}"),
                }
            }
        }
    }
});
