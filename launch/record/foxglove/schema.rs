//! The JSON Schemas written beside each view channel.
//!
//! Foxglove's well-known types carry Foxglove's own schemas, vendored
//! unchanged in `schemas/` (MIT, see `schemas/LICENSE`): the file says what
//! Foxglove checks. An agv sample's view carries a schema inferred from the
//! sample's own JSON, so Foxglove's Plot panel offers every field.
use serde_json::{Map, Value, json};

/// The official schemas this recorder writes, by name.
const OFFICIAL: &[(&str, &str)] = &[
    (
        "foxglove.LaserScan",
        include_str!("schemas/foxglove.LaserScan.json"),
    ),
    (
        "foxglove.FrameTransform",
        include_str!("schemas/foxglove.FrameTransform.json"),
    ),
    (
        "foxglove.PoseInFrame",
        include_str!("schemas/foxglove.PoseInFrame.json"),
    ),
    (
        "foxglove.SceneUpdate",
        include_str!("schemas/foxglove.SceneUpdate.json"),
    ),
];

/// Foxglove's schema text for `name`, if it is one of the well-known
/// types written here.
pub fn official(name: &str) -> Option<&'static str> {
    OFFICIAL
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| *text)
}

/// A JSON Schema for values shaped like `sample`, titled `name`: every
/// field listed with its type. `sample` should be the whole sample, arrays
/// at full capacity, so that even an array a view writes empty has its item
/// type.
pub fn inferred(name: &str, sample: &Value) -> Value {
    let mut schema = of(sample);
    if let Value::Object(map) = &mut schema {
        map.insert("title".to_owned(), json!(name));
        map.insert(
            "description".to_owned(),
            json!(
                "An agv sample as JSON. Arrays hold the entries in use; a null number is \
                 not finite (NaN or infinite)."
            ),
        );
    }
    schema
}

fn of(value: &Value) -> Value {
    match value {
        // serde_json writes a non-finite float as null.
        Value::Null => json!({"type": ["number", "null"]}),
        Value::Bool(_) => json!({"type": "boolean"}),
        Value::Number(n) if n.is_f64() => json!({"type": ["number", "null"]}),
        Value::Number(_) => json!({"type": "integer"}),
        Value::String(_) => json!({"type": "string"}),
        Value::Array(items) => match items.first() {
            Some(first) => json!({"type": "array", "items": of(first)}),
            None => json!({"type": "array"}),
        },
        Value::Object(fields) => {
            let properties: Map<String, Value> =
                fields.iter().map(|(k, v)| (k.clone(), of(v))).collect();
            json!({"type": "object", "properties": properties})
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn official_schemas_are_json_objects_named_as_looked_up() {
        for (name, text) in OFFICIAL {
            let schema: Value = serde_json::from_str(text).unwrap();
            assert_eq!(schema["title"], *name);
            assert_eq!(schema["type"], "object");
        }
        assert!(official("foxglove.Nothing").is_none());
    }

    #[test]
    fn inferred_schema_lists_every_field_with_its_type() {
        let value = json!({"a": 1, "b": 0.5, "c": [1.5, 2.0], "d": {"e": true}, "f": null});
        let schema = inferred("agv::X.v1", &value);
        assert_eq!(schema["title"], "agv::X.v1");
        assert_eq!(schema["properties"]["a"]["type"], "integer");
        assert_eq!(schema["properties"]["b"]["type"], json!(["number", "null"]));
        assert_eq!(
            schema["properties"]["c"]["items"]["type"],
            json!(["number", "null"])
        );
        assert_eq!(
            schema["properties"]["d"]["properties"]["e"]["type"],
            "boolean"
        );
        assert_eq!(schema["properties"]["f"]["type"], json!(["number", "null"]));
    }
}
