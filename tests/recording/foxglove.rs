//! A recording's JSON channels against Foxglove's official schemas (the
//! vendored copies of `@foxglove/schemas`, checked with a JSON Schema
//! validator) and the agv views against the schemas they carry.
use agv::record::file::Recording;
use serde_json::Value;
use std::collections::BTreeMap;

/// The official schema of a well-known type, from the vendored file.
pub fn official(name: &str) -> Option<Value> {
    let path = format!(
        "{}/launch/record/foxglove/schemas/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).ok()?;
    Some(serde_json::from_str(&text).unwrap())
}

fn validator(schema: &Value) -> jsonschema::Validator {
    jsonschema::options()
        .should_validate_formats(true)
        .build(schema)
        .unwrap_or_else(|e| panic!("{}: {e}", schema["title"]))
}

/// Every error of `message` against `schema`.
pub fn errors(schema: &Value, message: &Value) -> Vec<String> {
    validator(schema)
        .iter_errors(message)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

/// Fields of `message` its `schema` does not list (recursively).
fn unlisted(schema: &Value, message: &Value, path: &str, out: &mut Vec<String>) {
    match message {
        Value::Object(fields) => {
            for (name, value) in fields {
                match schema["properties"].get(name) {
                    Some(s) => unlisted(s, value, &format!("{path}/{name}"), out),
                    None => out.push(format!("{path}/{name}")),
                }
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                unlisted(&schema["items"], item, &format!("{path}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Every JSON channel of `recording`: messages sampled (the first, the
/// last and every `every`-th) valid against their schema. Well-known types
/// must carry Foxglove's schema unchanged and satisfy it; agv views must
/// carry a schema that lists every field they write. Returns the number of
/// messages checked per channel.
pub fn check(recording: &Recording, every: usize) -> BTreeMap<String, usize> {
    let mut schemas = BTreeMap::new();
    for c in recording.channels().unwrap() {
        if c.encoding != "json" {
            continue;
        }
        let embedded: Value = serde_json::from_slice(&c.schema_text).unwrap();
        if c.schema.starts_with("foxglove.") {
            let official =
                official(&c.schema).unwrap_or_else(|| panic!("{}: no vendored schema", c.schema));
            assert_eq!(embedded, official, "{}: not the official schema", c.topic);
        } else {
            assert_eq!(embedded["title"], c.schema.as_str(), "{}", c.topic);
            assert!(
                embedded["properties"]
                    .as_object()
                    .is_some_and(|p| !p.is_empty()),
                "{}: a schema without fields",
                c.topic
            );
        }
        schemas.insert(c.topic.clone(), (validator(&embedded), embedded));
    }
    let mut seen: BTreeMap<String, usize> = BTreeMap::new();
    let mut checked: BTreeMap<String, usize> = BTreeMap::new();
    let mut last: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    let check_one = |topic: &str, data: &[u8], checked: &mut BTreeMap<String, usize>| {
        let (validator, schema) = &schemas[topic];
        let message: Value =
            serde_json::from_slice(data).unwrap_or_else(|e| panic!("{topic}: not JSON: {e}"));
        let errors: Vec<String> = validator
            .iter_errors(&message)
            .take(5)
            .map(|e| format!("{}: {e}", e.instance_path()))
            .collect();
        assert!(errors.is_empty(), "{topic}: {errors:?}");
        let mut extra = Vec::new();
        unlisted(schema, &message, "", &mut extra);
        assert!(
            extra.is_empty(),
            "{topic}: fields not in its schema: {extra:?}"
        );
        *checked.entry(topic.to_owned()).or_default() += 1;
    };
    recording
        .for_each(|m| {
            if !schemas.contains_key(m.topic) {
                return;
            }
            let n = seen.entry(m.topic.to_owned()).or_default();
            if (*n).is_multiple_of(every) {
                check_one(m.topic, m.data, &mut checked);
            } else {
                last.insert(m.topic.to_owned(), m.data.to_vec());
            }
            *n += 1;
        })
        .unwrap();
    for (topic, data) in &last {
        check_one(topic, data, &mut checked);
    }
    checked
}
