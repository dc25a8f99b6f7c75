//! "Where can it grasp this?" on the page's side of the boundary: the sweep the worker runs
//! (`reachRequest`: the grasp and the box in the map's object frame, the table as a grid, the
//! scene when collisions count) and the map it sends back painted on the table (`paintMap`).

use serde::Serialize;
use tsify::Tsify;
use wasm_bindgen::prelude::*;

use super::{js_err, WebDemo};
use crate::wasm::bindings::frames_to_flat;

/// What the worker solves: `Model.reachMap(targets, grid, options, object)`, with
/// `options.scene = scene` when it is not null.
#[derive(Clone, Debug, Serialize, Tsify)]
#[serde(rename_all = "camelCase")]
pub struct ReachRequestView {
    /// The grasp in the object frame (the box centre, the base's axes), 12 floats a finger.
    pub targets: Vec<f32>,
    /// The box in that frame.
    #[tsify(type = "ObstacleSpec")]
    pub object: serde_json::Value,
    /// The table and the obstacle, when collisions count (`null`: they do not).
    #[tsify(type = "SceneSpec | null")]
    pub scene: Option<serde_json::Value>,
    /// The table top at the box's height.
    #[tsify(type = "MapGrid")]
    pub grid: serde_json::Value,
}

#[wasm_bindgen(js_class = Demo)]
impl WebDemo {
    /// The sweep of the current grasp over the table: `n × n` cells and `yawSteps` yaws.
    #[wasm_bindgen(js_name = reachRequest, unchecked_return_type = "ReachRequestView")]
    pub fn reach_request(&mut self, n: u32, yaw_steps: u32) -> Result<JsValue, JsError> {
        let r = self
            .demo
            .reach_request(n, yaw_steps)
            .map_err(|e| js_err("reachRequest", e))?;
        let view = ReachRequestView {
            targets: frames_to_flat(&r.targets),
            object: r.object.clone(),
            scene: r.scene.clone(),
            grid: serde_json::json!({
                "x": [r.x.0, r.x.1], "y": [r.y.0, r.y.1], "z": [r.z, r.z],
                "stepMm": r.step, "yawSteps": r.yaw_steps}),
        };
        self.reach = Some(r);
        // Plain objects (not Maps) for the JSON parts: the worker and `reachMap` read them.
        let plain = serde_wasm_bindgen::Serializer::json_compatible();
        Ok(view.serialize(&plain)?)
    }

    /// Paints the map of the last `reachRequest` (the arrays of its `ReachMapRun`, cells not
    /// solved yet given status 255); it shows while the scene stays the one it was made for.
    #[wasm_bindgen(js_name = paintMap)]
    pub fn paint_map(
        &mut self,
        x: &[f32],
        y: &[f32],
        yaw_deg: &[f32],
        status: &[u8],
        joints_deg: &[f32],
    ) -> Result<(), JsError> {
        let Some(r) = self.reach.clone() else {
            return Err(js_err("paintMap", "no reachRequest to paint the map of"));
        };
        let model = self.demo.model();
        let dof = model.dof();
        let mut joints = Vec::with_capacity(joints_deg.len());
        for cell in joints_deg.chunks(dof.max(1)) {
            if cell.len() == dof && cell.iter().all(|v| v.is_finite()) {
                joints.extend(model.from_units(cell));
            } else {
                joints.extend(cell);
            }
        }
        self.demo
            .paint_map(&r, x, y, yaw_deg, status, &joints)
            .map_err(|e| js_err("paintMap", e))
    }

    /// Hides the map.
    #[wasm_bindgen(js_name = clearMap)]
    pub fn clear_map(&mut self) {
        self.demo.set_heat(None);
    }

    /// Tiles of the map shown by what they say (`[found, unreachable, not found, collides]`),
    /// `undefined` when none is shown (none painted, or the scene changed since).
    #[wasm_bindgen(js_name = mapCounts)]
    pub fn map_counts(&self) -> Option<Vec<u32>> {
        self.demo
            .heat()
            .map(|h| h.counts().iter().map(|&c| c as u32).collect())
    }

    /// The screen position (CSS pixels) of the centre of the first tile that says `kind`
    /// (0 found, 1 unreachable, 2 not found, 3 collides) and is not covered by the box, if
    /// one is on screen: where a click takes it.
    #[wasm_bindgen(js_name = mapTileScreen)]
    pub fn map_tile_screen(&self, kind: u8) -> Option<Vec<f32>> {
        self.demo.tile_screen(kind).map(|p| p.to_array().to_vec())
    }
}
