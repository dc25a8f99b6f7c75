//! `Model.fromUrdf` (features `wasm` and `urdf`, both in the default package): the URDF import
//! of the command line, with typed options. Without the `urdf` feature the package is about
//! half the size (`wasm-pack build -- --no-default-features --features wasm`).

use tsify::{Ts, Tsify};
use wasm_bindgen::prelude::*;

use super::args::known_keys;
use super::bindings::{js, Model};
use crate::kinematics::urdf::{from_urdf, from_urdf_mounted, Mount, UrdfOptions};
use crate::kinematics::HandArm;
use crate::Error;

/// What `Model.fromUrdf` reads: every field optional.
#[derive(Clone, Debug, Default, serde::Deserialize, Tsify)]
#[serde(rename_all = "camelCase", deny_unknown_fields, default)]
pub struct UrdfImportOptions {
    /// The fingertip links, in finger order (default: the leaf links with a joint of their
    /// own).
    #[tsify(optional)]
    pub tips: Vec<String>,
    /// The link the model starts at (default: the URDF's root).
    #[tsify(optional)]
    pub root: Option<String>,
    /// Range of continuous joints, `[−R, +R]` degrees (default 180).
    #[tsify(optional)]
    pub continuous_range_deg: Option<f64>,
    /// Whether collision spheres on fingertip links make contact frames (default true).
    #[tsify(optional)]
    pub contact_spheres: Option<bool>,
    /// A hand to mount on the robot.
    #[tsify(optional)]
    pub attach: Option<AttachOptions>,
}

/// A hand mounted on a link of the arm.
#[derive(Clone, Debug, serde::Deserialize, Tsify)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct AttachOptions {
    /// The hand's URDF text.
    pub urdf: String,
    /// The arm link it is mounted on.
    pub at: String,
    /// The hand root's pose in that link's frame: `[x, y, z]` mm then roll, pitch, yaw
    /// degrees (URDF's convention); identity when absent.
    #[tsify(optional)]
    #[serde(default)]
    pub mount: Option<[f64; 6]>,
}

impl UrdfImportOptions {
    /// Reads the options object of `fromUrdf` / `loadUrdf` (`what` names the call in errors).
    pub(crate) fn from_js(
        options: Option<Ts<UrdfImportOptions>>,
        what: &str,
    ) -> Result<UrdfImportOptions, JsError> {
        let Some(o) = options else {
            return Ok(UrdfImportOptions::default());
        };
        let at = format!("{what} options");
        let v = o.js_value();
        if v.is_undefined() || v.is_null() {
            return Ok(UrdfImportOptions::default());
        }
        known_keys(
            &v,
            &[
                "tips",
                "root",
                "continuousRangeDeg",
                "contactSpheres",
                "attach",
            ],
            &at,
        )?;
        let attach = js_sys::Reflect::get(&v, &JsValue::from_str("attach")).unwrap_or_default();
        if !attach.is_undefined() && !attach.is_null() {
            known_keys(&attach, &["urdf", "at", "mount"], &format!("{at}.attach"))?;
            let mount =
                js_sys::Reflect::get(&attach, &JsValue::from_str("mount")).unwrap_or_default();
            if !mount.is_undefined() && !mount.is_null() {
                let ok = js_sys::Array::is_array(&mount)
                    && js_sys::Array::from(&mount).length() == 6
                    && js_sys::Array::from(&mount)
                        .iter()
                        .all(|x| x.as_f64().is_some_and(f64::is_finite));
                if !ok {
                    return Err(JsError::new(&format!(
                        "{at}.attach.mount: expected 6 finite numbers [x, y, z] mm then roll, pitch, yaw degrees"
                    )));
                }
            }
        }
        o.to_rust().map_err(|e| JsError::new(&format!("{at}: {e}")))
    }

    pub(crate) fn import(&self, text: &str) -> Result<HandArm, Error> {
        let options = UrdfOptions {
            tips: self.tips.clone(),
            root: self.root.clone(),
            continuous_range_deg: self.continuous_range_deg.unwrap_or(180.0),
            contact_spheres: self.contact_spheres.unwrap_or(true),
            ..UrdfOptions::default()
        };
        let spec = match &self.attach {
            None => from_urdf(text, &options)?,
            Some(a) => {
                let m = a.mount.unwrap_or([0.0; 6]);
                let mount = Mount {
                    link: a.at.clone(),
                    xyz_mm: [m[0], m[1], m[2]],
                    rpy_deg: [m[3], m[4], m[5]],
                };
                from_urdf_mounted(text, &a.urdf, &mount, &options)?
            }
        };
        spec.build()
    }
}

#[wasm_bindgen]
impl Model {
    /// Imports a URDF robot (`text`): an arm, a whole hand-arm robot or a hand, with a hand
    /// mounted on it when `options.attach` is given. Metres become mm, continuous joints get
    /// `±options.continuousRangeDeg` (180), the fingertips are `options.tips` or the leaf links
    /// with a joint of their own, and a fingertip link's collision sphere makes its target a
    /// contact frame on the sphere (three virtual joints). Errors name the element
    /// (`joint "elbow"`, `link "tool0"`).
    #[wasm_bindgen(js_name = fromUrdf)]
    pub fn from_urdf(
        #[wasm_bindgen(unchecked_param_type = "string")] text: JsValue,
        options: Option<Ts<UrdfImportOptions>>,
    ) -> Result<Model, JsValue> {
        let text = super::args::string(&text, "Model.fromUrdf: text")?;
        let options = UrdfImportOptions::from_js(options, "fromUrdf")?;
        Ok(Model::wrap(options.import(&text).map_err(js)?))
    }
}
