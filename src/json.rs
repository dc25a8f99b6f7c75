//! Strict JSON reading for every file graspik reads: a duplicated key is an error (serde_json
//! alone keeps the last one silently), and the error says where (line and column).

use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

use crate::error::{Error, Result};

/// Parses `text` into a JSON value, refusing duplicated keys.
pub fn parse_strict(text: &str) -> Result<Value> {
    let mut de = serde_json::Deserializer::from_str(text);
    let v = Strict::deserialize(&mut de).map_err(|e| Error::json(&e))?;
    de.end().map_err(|e| Error::json(&e))?;
    Ok(v.0)
}

/// `value` as pretty JSON (two-space indent), with every array of plain numbers on one line
/// (`"xyz": [0.0, 135.85, 0.0]`), which is how people read positions and axes.
pub fn to_pretty<T: serde::Serialize>(value: &T) -> String {
    let text = serde_json::to_string_pretty(value).expect("plain data serialises");
    let lines: Vec<&str> = text.lines().collect();
    let number = |l: &str| {
        let t = l.trim().trim_end_matches(',');
        !t.is_empty() && t.parse::<f64>().is_ok()
    };
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.ends_with('[') {
            // The numbers up to the closing bracket, if that is all there is.
            let end = (i + 1..lines.len()).find(|&j| !number(lines[j]));
            if let Some(j) = end.filter(|&j| j > i + 1 && lines[j].trim_start().starts_with(']')) {
                let items: Vec<&str> = lines[i + 1..j]
                    .iter()
                    .map(|l| l.trim().trim_end_matches(','))
                    .collect();
                out.push_str(line);
                out.push_str(&items.join(", "));
                out.push_str(lines[j].trim_start());
                out.push('\n');
                i = j + 1;
                continue;
            }
        }
        out.push_str(line);
        out.push('\n');
        i += 1;
    }
    out.pop();
    out
}

/// `v` is an object or absent, or the model error at `at` says what it is instead.
pub(crate) fn expect_object(v: Option<&Value>, at: &str) -> Result<()> {
    match v {
        Some(Value::Object(_)) | None => Ok(()),
        other => Err(Error::model(
            at,
            format!("expected an object, got {}", kind(other)),
        )),
    }
}

/// `v` is an array of objects or absent (then empty): its items, or the model error at `at`
/// (or `at[i]`) says what is there instead.
pub(crate) fn expect_objects<'a>(v: Option<&'a Value>, at: &str) -> Result<&'a [Value]> {
    match v {
        Some(Value::Array(items)) => {
            for (i, x) in items.iter().enumerate() {
                expect_object(Some(x), &format!("{at}[{i}]"))?;
            }
            Ok(items)
        }
        None => Ok(&[]),
        other => Err(Error::model(
            at,
            format!("expected an array, got {}", kind(other)),
        )),
    }
}

/// What a value is, for error messages: `an object`, `an array of 3`, `"text"`, `12`.
#[must_use]
pub fn kind(v: Option<&Value>) -> String {
    match v {
        None => "nothing".into(),
        Some(Value::Array(a)) => format!("an array of {}", a.len()),
        Some(Value::Object(_)) => "an object".into(),
        Some(other) => crate::error::echo(&other.to_string()),
    }
}

struct Strict(Value);

impl<'de> Deserialize<'de> for Strict {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(StrictVisitor).map(Strict)
    }
}

struct StrictVisitor;

impl<'de> Visitor<'de> for StrictVisitor {
    type Value = Value;

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("any JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> std::result::Result<Value, E> {
        Ok(Value::Bool(v))
    }
    fn visit_i64<E>(self, v: i64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_u64<E>(self, v: u64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_f64<E>(self, v: f64) -> std::result::Result<Value, E> {
        Ok(Value::from(v))
    }
    fn visit_str<E>(self, v: &str) -> std::result::Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }
    fn visit_string<E>(self, v: String) -> std::result::Result<Value, E> {
        Ok(Value::String(v))
    }
    fn visit_unit<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_none<E>(self) -> std::result::Result<Value, E> {
        Ok(Value::Null)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Value, A::Error> {
        let mut out = Vec::new();
        while let Some(Strict(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(Value::Array(out))
    }
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<Value, A::Error> {
        let mut out = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(de::Error::custom(format!(
                    "duplicate key `{}`",
                    crate::error::echo(&key)
                )));
            }
            let Strict(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(Value::Object(out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_arrays_go_on_one_line_and_the_json_reads_back() {
        let v = serde_json::json!({"a": [1.5, -2, 3e-9], "b": [{"c": [0, 1]}, "x"], "e": [], "n": [[1, 2], [3]]});
        let text = to_pretty(&v);
        assert!(text.contains("\"a\": [1.5, -2, 3e-9]"), "{text}");
        assert!(text.contains("\"c\": [0, 1]"), "{text}");
        assert!(text.contains("[1, 2]") && text.contains("[3]"), "{text}");
        assert_eq!(parse_strict(&text).unwrap(), v);
    }

    #[test]
    fn duplicated_keys_are_refused_with_their_place() {
        let e = parse_strict("{\"a\": 1,\n \"b\": {\"c\": 2, \"c\": 3}}").unwrap_err();
        assert!(e.to_string().contains("duplicate key `c`"), "{e}");
        assert!(e.at().starts_with("line 2"), "{e}");
        assert_eq!(
            parse_strict("{\"a\": [1, {\"b\": null}]}").unwrap(),
            serde_json::json!({"a": [1, {"b": null}]})
        );
        assert!(parse_strict("{} x").is_err());
    }
}
