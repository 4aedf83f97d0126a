//! The JSON of the MCAP JSON channels, as the Foxglove-family viewers read it.
//!
//! Their schema parsers (Lichtblick's and Foxglove Studio's `parseJsonSchema`) want every property
//! to have one `type` (no unions, no `null`, no `$ref`), so a value that does not exist is left out
//! of the message instead of being written as `null`, and the schema derived from the Rust type
//! ([`viewer_schema`]) types an optional value by what it is when present. The messages of the
//! replay's hot path are written straight into their buffers (`JsonObject`), byte for byte what
//! [`to_json`] gives through serde (building a `serde_json::Value` tree per message and stripping
//! its nulls was a quarter of the replay's CPU).

use schemars::JsonSchema;
use serde::Serialize;

/// The JSON Schema of `T` as the viewers read it: inlined (no `$ref`), and every optional value
/// typed by what it is when present (`["number", "null"]` → `"number"`; it is not `required`),
/// since absent values are left out of the messages ([`to_json`]).
pub fn viewer_schema<T: JsonSchema>() -> serde_json::Value {
    // The deserialize contract: an `Option` field is not `required` (it may be left out).
    let settings = schemars::generate::SchemaSettings::draft2020_12().with(|s| s.inline_subschemas = true);
    let mut schema = serde_json::Value::from(settings.into_generator().into_root_schema_for::<T>());
    drop_null_types(&mut schema);
    schema
}

/// Rewrites `type: [T, "null"]` as `type: T` and `anyOf: [S, {type: null}]` as `S`, everywhere.
fn drop_null_types(schema: &mut serde_json::Value) {
    use serde_json::Value;
    let Value::Object(map) = schema else {
        if let Value::Array(items) = schema {
            items.iter_mut().for_each(drop_null_types);
        }
        return;
    };
    if let Some(Value::Array(types)) = map.get("type") {
        let kept: Vec<Value> = types.iter().filter(|t| t.as_str() != Some("null")).cloned().collect();
        let single = if kept.len() == 1 { kept[0].clone() } else { Value::Array(kept) };
        map.insert("type".into(), single);
    }
    let is_null = |v: &Value| v.get("type").and_then(Value::as_str) == Some("null");
    for key in ["anyOf", "oneOf"] {
        if let Some(Value::Array(alternatives)) = map.get(key) {
            let kept: Vec<Value> = alternatives.iter().filter(|a| !is_null(a)).cloned().collect();
            if kept.len() == 1 && kept.len() < alternatives.len() {
                map.remove(key);
                if let Value::Object(only) = &kept[0] {
                    for (k, v) in only {
                        map.entry(k.clone()).or_insert_with(|| v.clone());
                    }
                }
            }
        }
    }
    map.values_mut().for_each(drop_null_types);
}

/// `value` without its `null` members, at any depth (array items stay where they are).
fn strip_nulls(value: &mut serde_json::Value) {
    use serde_json::Value;
    match value {
        Value::Object(map) => {
            map.retain(|_, v| !v.is_null());
            map.values_mut().for_each(strip_nulls);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_nulls),
        _ => {}
    }
}

/// Serialises `value` as JSON for a JSON channel, leaving out every `null` member (the schema
/// of [`viewer_schema`] does not allow `null`).
pub fn to_json(value: &impl Serialize) -> Result<Vec<u8>, serde_json::Error> {
    let mut value = serde_json::to_value(value)?;
    strip_nulls(&mut value);
    serde_json::to_vec(&value)
}

#[cfg(feature = "mcap")]
/// The bytes `write` appends to a buffer of `capacity` (a [`JsonObject`] message; a good guess
/// spares the copies of a growing buffer).
pub(crate) fn json_of(capacity: usize, write: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let mut out = Vec::with_capacity(capacity);
    write(&mut out);
    out
}

#[cfg(feature = "mcap")]
/// Bytes a JSON array of `n` numbers takes, as a buffer's first guess: most of ours print 17 or
/// 18 characters and a comma.
pub(crate) fn json_numbers_capacity(n: usize) -> usize {
    20 * n
}

/// A JSON object written straight into a message buffer, byte for byte what [`to_json`] gives
/// for the same members: serde_json's number and string formatting, the members in the order
/// they are written, and a member without a value (`None`, NaN, ±∞) left out. Inside arrays a NaN
/// or ±∞ is `null`, as there. Member names are written unescaped: they are Rust field names.
pub(crate) struct JsonObject<'a> {
    out: &'a mut Vec<u8>,
    first: bool,
}

/// A finite `value` as serde_json writes it, or `null`.
fn json_number(out: &mut Vec<u8>, value: f64) {
    use serde_json::ser::Formatter;
    // A Vec takes every byte: these io::Results cannot be errors.
    let _ = if value.is_finite() {
        serde_json::ser::CompactFormatter.write_f64(out, value)
    } else {
        serde_json::ser::CompactFormatter.write_null(out)
    };
}

impl<'a> JsonObject<'a> {
    /// Opens an object at the end of `out`.
    pub(crate) fn new(out: &'a mut Vec<u8>) -> Self {
        out.push(b'{');
        Self { out, first: true }
    }

    fn key(&mut self, name: &str) {
        if !self.first {
            self.out.push(b',');
        }
        self.first = false;
        self.out.push(b'"');
        self.out.extend_from_slice(name.as_bytes());
        self.out.extend_from_slice(b"\":");
    }

    /// A number member, left out unless finite.
    pub(crate) fn number(&mut self, name: &str, value: f64) {
        if value.is_finite() {
            self.key(name);
            json_number(self.out, value);
        }
    }

    /// A number member, left out if absent or not finite.
    pub(crate) fn opt_number(&mut self, name: &str, value: Option<f64>) {
        if let Some(value) = value {
            self.number(name, value);
        }
    }

    /// An integer member.
    pub(crate) fn integer(&mut self, name: &str, value: u64) {
        use serde_json::ser::Formatter;
        self.key(name);
        // A Vec takes every byte.
        let _ = serde_json::ser::CompactFormatter.write_u64(self.out, value);
    }

    /// A boolean member.
    pub(crate) fn boolean(&mut self, name: &str, value: bool) {
        self.key(name);
        self.out.extend_from_slice(if value { b"true" } else { b"false" });
    }

    /// A string member, escaped as serde_json escapes it.
    pub(crate) fn string(&mut self, name: &str, value: &str) {
        self.key(name);
        // A Vec takes every byte, and a str always serialises.
        let _ = serde_json::to_writer(&mut *self.out, value);
    }

    /// A string member, left out if absent.
    pub(crate) fn opt_string(&mut self, name: &str, value: Option<&str>) {
        if let Some(value) = value {
            self.string(name, value);
        }
    }

    /// An array-of-numbers member (NaN and ±∞ as `null` items).
    pub(crate) fn numbers(&mut self, name: &str, values: &[f64]) {
        self.key(name);
        self.out.push(b'[');
        for (k, &value) in values.iter().enumerate() {
            if k > 0 {
                self.out.push(b',');
            }
            json_number(self.out, value);
        }
        self.out.push(b']');
    }

    #[cfg(feature = "mcap")]
    /// An array-of-strings member, each escaped as serde_json escapes it.
    pub(crate) fn strings<'s>(&mut self, name: &str, values: impl IntoIterator<Item = &'s str>) {
        self.key(name);
        self.out.push(b'[');
        for (k, value) in values.into_iter().enumerate() {
            if k > 0 {
                self.out.push(b',');
            }
            // A Vec takes every byte, and a str always serialises.
            let _ = serde_json::to_writer(&mut *self.out, value);
        }
        self.out.push(b']');
    }

    /// An object member; written until the returned object is [ended](Self::end).
    pub(crate) fn object(&mut self, name: &str) -> JsonObject<'_> {
        self.key(name);
        JsonObject::new(self.out)
    }

    /// Closes the object.
    pub(crate) fn end(self) {
        self.out.push(b'}');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viewer_schemas_have_single_types_and_json_leaves_absent_values_out() {
        #[derive(Serialize, JsonSchema)]
        struct T {
            a: Option<f64>,
            b: Option<Vec<f64>>,
            c: String,
        }
        let schema = viewer_schema::<T>();
        assert_eq!(schema["properties"]["a"]["type"], "number");
        assert_eq!(schema["properties"]["b"]["type"], "array");
        assert!(!schema.to_string().contains("null"), "{schema}");
        let json = to_json(&T { a: None, b: None, c: "x".into() }).unwrap();
        assert_eq!(std::str::from_utf8(&json).unwrap(), r#"{"c":"x"}"#);
    }
}
