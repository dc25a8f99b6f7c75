//! Any bytes as a model file: an error or a model, never a panic; a model read back from its
//! own JSON is the same model.
#![no_main]

use graspik::HandArm;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(model) = HandArm::from_json(text) {
        let back = HandArm::from_json(&model.to_json()).expect("a model's own JSON reads back");
        assert_eq!(back, model);
        // Its forward kinematics at mid-range is finite: the bounds on numbers hold.
        let tips = model.fingertips(&model.mid_configuration());
        assert!(tips.iter().all(|t| t.pos.is_finite() && t.rot.is_finite()));
    }
});
