//! Any bytes as a URDF (UTF-8 text), imported with the default options: an error or a model
//! spec; a spec builds to a model or an error; a model's forward kinematics at mid-range is
//! finite, and its JSON reads back as the same model (what `graspik model --urdf` prints and
//! `solve --model` loads). Never a panic.
#![no_main]

use graspik::kinematics::urdf::{from_urdf, UrdfOptions};
use graspik::HandArm;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spec) = from_urdf(text, &UrdfOptions::default()) else {
        return;
    };
    let Ok(model) = spec.build() else {
        return;
    };
    assert_eq!(model.joint_names().len(), model.dof());
    let tips = model.fingertips(&model.mid_configuration());
    assert_eq!(tips.len(), model.finger_count());
    assert!(tips.iter().all(|t| t.pos.is_finite() && t.rot.is_finite()));
    let back = HandArm::from_json(&model.to_json()).expect("an imported model's JSON reads back");
    assert_eq!(back, model);
});
