//! The JSON building blocks of the views: the message type, Foxglove's
//! time, pose and quaternion shapes, and numbers written as short as their
//! precision.
use serde_json::{Value, json};

/// One channel's message, ready to write.
pub struct View {
    /// The MCAP topic.
    pub channel: String,
    /// Schema name.
    pub schema: &'static str,
    /// The message, JSON.
    pub data: Vec<u8>,
}

/// The footprint drawn round `base_link`: the planner's C-space disc.
pub const FOOTPRINT_RADIUS_M: f64 = 0.4;

pub fn time(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

pub fn quaternion_z(yaw: f64) -> Value {
    json!({"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()})
}

pub fn pose(x: f64, y: f64, yaw: f64) -> Value {
    json!({"position": {"x": x, "y": y, "z": 0.0}, "orientation": quaternion_z(yaw)})
}

pub fn view(channel: &str, schema: &'static str, mut message: Value) -> View {
    compact(&mut message);
    View {
        channel: channel.to_owned(),
        schema,
        data: serde_json::to_vec(&message).unwrap_or_default(),
    }
}

/// Numbers as short as their precision: a value that is an `f32` (a range,
/// a speed) as the `f32` prints (`3.457`, not `3.4570000171661377`), any
/// other as 9 significant digits (a position to 0.1 um). A view is for
/// looking at; the exact sample is on its postcard channel. Halves the
/// JSON, and random digits are what compression cannot shrink.
fn compact(value: &mut Value) {
    match value {
        Value::Number(n) if n.is_f64() => {
            if let Some(v) = n.as_f64() {
                let short = if f64::from(v as f32) == v {
                    (v as f32).to_string().parse::<f64>().ok()
                } else {
                    format!("{v:.8e}").parse::<f64>().ok()
                };
                if let Some(number) = short.and_then(serde_json::Number::from_f64) {
                    *n = number;
                }
            }
        }
        Value::Array(items) => items.iter_mut().for_each(compact),
        Value::Object(fields) => fields.values_mut().for_each(compact),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_written_as_short_as_their_precision() {
        let message = json!({"range": f64::from(3.457_f32), "x": 12.345_678_901_234_5,
                             "n": 7, "zero": 0.0, "tiny": 1.234_567_890_123e-9});
        let written: Value =
            serde_json::from_slice(&view("/t", "agv::T.v1", message).data).unwrap();
        assert_eq!(written["range"].to_string(), "3.457");
        assert_eq!(written["x"].to_string(), "12.3456789");
        assert_eq!(written["n"].to_string(), "7");
        assert_eq!(written["zero"].to_string(), "0.0");
        assert_eq!(written["tiny"].to_string(), "1.23456789e-9");
    }
}
