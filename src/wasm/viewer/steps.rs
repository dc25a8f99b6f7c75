//! The pseudocode stepper's side of the boundary: the paper's Section IV listing and, for each
//! recorded iteration of the paper's run, the lines it ran with the values they used
//! ([`crate::demo::pseudocode`]).

use wasm_bindgen::prelude::*;

use super::WebDemo;

#[wasm_bindgen(js_class = Demo)]
impl WebDemo {
    /// The listing the stepper shows for the current run: the paper's algorithm, or the fast
    /// solver's outline when the fast solver ran.
    #[wasm_bindgen(js_name = pseudocodeText)]
    pub fn pseudocode_text(&self) -> Vec<String> {
        self.demo
            .pseudocode_text()
            .iter()
            .map(|l| (*l).to_string())
            .collect()
    }

    /// Which listing the stepper shows: `"paper"`, `"fast"` (the fast solver's outline) or
    /// `"none"` (DLS ran: no listing).
    #[wasm_bindgen(js_name = pseudocodeKind)]
    pub fn pseudocode_kind(&self) -> String {
        if self.demo.pseudocode_iterations() == 0 {
            "none".into()
        } else if self.demo.pseudocode_is_fast() {
            "fast".into()
        } else {
            "paper".into()
        }
    }

    /// Iterations of the current run whose lines can be shown (0 for DLS's run).
    #[wasm_bindgen(js_name = pseudocodeIterations)]
    pub fn pseudocode_iterations(&self) -> u32 {
        self.demo.pseudocode_iterations() as u32
    }

    /// The lines iteration `i` (1-based) ran: `{ line, iteration, trial, watch: [name, value][] }[]`,
    /// each line one that has just run; `undefined` for an iteration not recorded.
    #[wasm_bindgen(js_name = pseudocodeLines, unchecked_return_type = "PseudocodeLine[] | undefined")]
    pub fn pseudocode_lines(&self, i: u32) -> Result<JsValue, JsError> {
        let Some(lines) = self.demo.pseudocode_lines(i as usize) else {
            return Ok(JsValue::UNDEFINED);
        };
        let plain = serde_wasm_bindgen::Serializer::json_compatible();
        Ok(serde::Serialize::serialize(&lines, &plain)?)
    }
}

#[wasm_bindgen(typescript_custom_section)]
const PSEUDOCODE_TS: &'static str = r#"
/** One line of the listing (the paper's algorithm or the fast solver's outline) that has just run, with the values it used. */
export interface PseudocodeLine {
  /** Index into `Demo.pseudocodeText()`. */
  line: number;
  /** The iteration (1-based). */
  iteration: number;
  /** The trial (0: the first start). */
  trial: number;
  /** `[name, value]` pairs. */
  watch: [string, string][];
}
"#;
