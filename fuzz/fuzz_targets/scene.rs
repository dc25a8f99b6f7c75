//! Any bytes as a scene file, then the RX90 + MA-I checked in it at a few configurations: an
//! error naming a place, or a scene whose clearance is a number (never NaN) and whose
//! proximities lie within the margin asked; never a panic.
#![no_main]

use std::sync::Arc;

use graspik::collision::{Collider, CollisionTolerances, Environment, Scene};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let scene = match Scene::from_json(text) {
        Err(e) => {
            assert!(!e.to_string().is_empty());
            return;
        }
        Ok(s) => s,
    };
    // Its JSON reads back as the same scene.
    assert_eq!(
        Scene::from_json(&scene.to_json()).expect("its own JSON reads back"),
        scene
    );
    let model = graspik::rx90_mai();
    let collider = match Collider::new(&model, scene, CollisionTolerances::default()) {
        Err(e) => {
            assert!(e.at().starts_with("allow["), "{e}");
            return;
        }
        Ok(c) => Arc::new(c),
    };
    let env = Environment::new(collider, None);
    let mut q = model.mid_configuration();
    for step in 0..3 {
        q[0] += 0.7 * step as f32;
        let frames = model.forward(&q);
        let c = env.clearance(&frames);
        assert!(!c.min_mm.is_nan());
        let mut prox = Vec::new();
        env.proximities(&frames, 5.0, &mut prox);
        assert!(prox
            .iter()
            .all(|p| p.distance < 5.0 && p.normal.is_finite()));
    }
});
