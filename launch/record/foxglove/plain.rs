//! The plain view of a sample: its fields as JSON, for Foxglove's Plot and
//! Raw Messages panels, shortened where the fixed-size sample is mostly
//! empty. The exact sample stays on its postcard channel.
use serde_json::{Map, Value};

/// Count fields that say how many entries of the sample's arrays are in
/// use (`TrackList::count`, `ScanFrame::count`, `Route::node_count`, ...).
const COUNT_FIELDS: &[&str] = &["count", "node_count"];

/// An array at least this long whose entries are all zero is written empty
/// (a scanner without remission data: 1 081 zeros per scan).
const ZERO_ARRAY_MIN: usize = 16;

/// `sample` (the whole sample as JSON) as its plain view: padding
/// (`_reserved`) left out, arrays cut to the entries in use, long all-zero
/// arrays empty.
pub fn trimmed(sample: Value) -> Value {
    let Value::Object(fields) = sample else {
        return sample;
    };
    let in_use = COUNT_FIELDS
        .iter()
        .find_map(|name| fields.get(*name).and_then(Value::as_u64))
        .and_then(|n| usize::try_from(n).ok());
    let out: Map<String, Value> = fields
        .into_iter()
        .filter(|(name, _)| !name.starts_with("_reserved"))
        .map(|(name, value)| {
            let value = match value {
                Value::Array(mut items) => {
                    if let Some(n) = in_use {
                        items.truncate(n);
                    }
                    if items.len() >= ZERO_ARRAY_MIN && items.iter().all(is_zero) {
                        items.clear();
                    }
                    Value::Array(items.into_iter().map(strip_padding).collect())
                }
                other => strip_padding(other),
            };
            (name, value)
        })
        .collect();
    Value::Object(out)
}

/// Padding left out of nested structs too (a track's, a route node's).
fn strip_padding(value: Value) -> Value {
    match value {
        Value::Object(fields) => Value::Object(
            fields
                .into_iter()
                .filter(|(name, _)| !name.starts_with("_reserved"))
                .map(|(name, v)| (name, strip_padding(v)))
                .collect(),
        ),
        other => other,
    }
}

fn is_zero(value: &Value) -> bool {
    value.as_f64() == Some(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn arrays_are_cut_to_the_count_and_padding_is_dropped() {
        let sample = json!({
            "count": 2, "_reserved": [0, 0],
            "tracks": [{"id": 1, "_reserved": [0]}, {"id": 2}, {"id": 0}, {"id": 0}],
        });
        assert_eq!(
            trimmed(sample),
            json!({"count": 2, "tracks": [{"id": 1}, {"id": 2}]})
        );
    }

    #[test]
    fn long_all_zero_arrays_are_empty_short_ones_kept() {
        let sample = json!({"intensities": vec![0; 1081], "wheel_radps": [0.0, 0.0],
                            "ranges": vec![1.5; 20]});
        let out = trimmed(sample);
        assert_eq!(out["intensities"], json!([]));
        assert_eq!(out["wheel_radps"], json!([0.0, 0.0]));
        assert_eq!(out["ranges"].as_array().unwrap().len(), 20);
    }
}
