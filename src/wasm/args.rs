//! Every argument from JavaScript checked for its type before it reaches Rust.
//!
//! wasm-bindgen trusts the TypeScript types: a number where a `&str` is declared makes its glue
//! read a string of `undefined` length from wasm memory (a memory fault), a string where an
//! `f64` is declared is coerced (`"5"` → 5, `{}` → NaN), and `"yes"` for a `bool` becomes
//! `false`. So the exported functions take `JsValue` and check it here: a wrong type throws a
//! `TypeError`, a number outside its documented range a `RangeError`, each naming the function
//! and the argument (`Model.fromJson: text must be a string, got the number 5`).

use wasm_bindgen::prelude::*;

use crate::error::echo;

/// A `TypeError` with `message`.
pub(crate) fn type_error(message: &str) -> JsValue {
    js_sys::TypeError::new(message).into()
}

/// A `RangeError` with `message`.
pub(crate) fn range_error(message: &str) -> JsValue {
    js_sys::RangeError::new(message).into()
}

/// What a JS value is, for messages: `the number 5`, `a string`, `an object`, `undefined`.
pub(crate) fn what(v: &JsValue) -> String {
    if v.is_undefined() {
        "undefined".into()
    } else if v.is_null() {
        "null".into()
    } else if let Some(b) = v.as_bool() {
        format!("the boolean {b}")
    } else if let Some(x) = v.as_f64() {
        format!("the number {}", crate::error::shown(x))
    } else if let Some(s) = v.as_string() {
        format!("the string \"{}\"", echo(&s))
    } else if v.is_bigint() {
        "a BigInt".into()
    } else if v.is_symbol() {
        "a symbol".into()
    } else if v.is_function() {
        "a function".into()
    } else if js_sys::Array::is_array(v) {
        format!("an array of {}", js_sys::Array::from(v).length())
    } else {
        "an object".into()
    }
}

/// `v` as a string, or a `TypeError` naming `name` (`Model.fromJson: text`).
pub(crate) fn string(v: &JsValue, name: &str) -> Result<String, JsValue> {
    v.as_string()
        .ok_or_else(|| type_error(&format!("{name} must be a string, got {}", what(v))))
}

/// `v` as a boolean (`true` or `false` only), or a `TypeError` naming `name`.
pub(crate) fn boolean(v: &JsValue, name: &str) -> Result<bool, JsValue> {
    v.as_bool()
        .ok_or_else(|| type_error(&format!("{name} must be true or false, got {}", what(v))))
}

/// `v` as a JS number, or a `TypeError` naming `name` (range checks are the caller's).
pub(crate) fn number(v: &JsValue, name: &str) -> Result<f64, JsValue> {
    v.as_f64()
        .ok_or_else(|| type_error(&format!("{name} must be a number, got {}", what(v))))
}

/// `v` as a whole number in `[lo, hi]`: a `TypeError` if it is not a number, a `RangeError`
/// if it is not whole or outside.
pub(crate) fn whole(v: &JsValue, name: &str, lo: f64, hi: f64) -> Result<f64, JsValue> {
    let x = number(v, name)?;
    if x.fract() == 0.0 && (lo..=hi).contains(&x) {
        Ok(x)
    } else {
        Err(range_error(&format!(
            "{name} must be a whole number from {lo} to {hi}, got {}",
            crate::error::shown(x)
        )))
    }
}

/// The most floats an array argument may hold (a grasp of [`crate::kinematics::MAX_FINGERS`]
/// fingertips is 384; joints at most [`crate::kinematics::MAX_DOF`]).
const MAX_FLOATS: u32 = 1 << 20;

/// `v` as floats: a `Float32Array`, a `Float64Array` or an array of numbers. Anything else is a
/// `TypeError` naming `name`; values are checked by the caller (finite, in range).
pub(crate) fn floats(v: &JsValue, name: &str) -> Result<Vec<f32>, JsValue> {
    let too_long = |n: u32| range_error(&format!("{name} holds {n} numbers; at most {MAX_FLOATS}"));
    if let Some(a) = v.dyn_ref::<js_sys::Float32Array>() {
        if a.length() > MAX_FLOATS {
            return Err(too_long(a.length()));
        }
        return Ok(a.to_vec());
    }
    if let Some(a) = v.dyn_ref::<js_sys::Float64Array>() {
        if a.length() > MAX_FLOATS {
            return Err(too_long(a.length()));
        }
        return Ok(a.to_vec().into_iter().map(|x| x as f32).collect());
    }
    if js_sys::Array::is_array(v) {
        let a = js_sys::Array::from(v);
        if a.length() > MAX_FLOATS {
            return Err(too_long(a.length()));
        }
        return a
            .iter()
            .enumerate()
            .map(|(i, x)| {
                x.as_f64().map(|x| x as f32).ok_or_else(|| {
                    type_error(&format!("{name}[{i}] must be a number, got {}", what(&x)))
                })
            })
            .collect();
    }
    Err(type_error(&format!(
        "{name} must be a Float32Array or an array of numbers, got {}",
        what(v)
    )))
}

/// Like [`floats`], with `undefined` and `null` meaning none.
pub(crate) fn optional_floats(v: &JsValue, name: &str) -> Result<Option<Vec<f32>>, JsValue> {
    if v.is_undefined() || v.is_null() {
        Ok(None)
    } else {
        floats(v, name).map(Some)
    }
}

/// Every key of a JS object is one of `known`, or the error names the first that is not
/// (serde-wasm-bindgen reads the fields it knows and would silently skip a misspelt one).
pub(crate) fn known_keys(v: &JsValue, known: &[&str], at: &str) -> Result<(), JsError> {
    if !v.is_object() {
        return Err(JsError::new(&format!("{at}: expected an object")));
    }
    let object: &js_sys::Object = v.unchecked_ref();
    for key in js_sys::Object::keys(object).iter() {
        let key = key.as_string().unwrap_or_default();
        if !known.contains(&key.as_str()) {
            return Err(JsError::new(&format!(
                "{at}: unknown option \"{key}\" (known: {})",
                known.join(", ")
            )));
        }
    }
    Ok(())
}
