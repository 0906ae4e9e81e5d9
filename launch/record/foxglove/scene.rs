//! A track list as a `foxglove.SceneUpdate`: per track a cylinder coloured
//! by class, a velocity arrow and a label; the footprint on `base_link`.
use super::json::{FOOTPRINT_RADIUS_M, View, pose, quaternion_z, time, view};
use agv_shared::msg::{Track, TrackClass, TrackList, TrackState};
use serde_json::{Map, Value, json};

fn colour(track: &Track) -> Value {
    let (r, g, b) = match (
        TrackState::try_from(track.state),
        TrackClass::try_from(track.class),
    ) {
        (Ok(TrackState::Tentative), _) => (0.9, 0.8, 0.1),
        (_, Ok(TrackClass::Moving)) => (0.9, 0.15, 0.1),
        (_, Ok(TrackClass::Static)) => (0.5, 0.5, 0.55),
        _ => (0.2, 0.5, 0.9),
    };
    json!({"r": r, "g": g, "b": b, "a": 0.7})
}

/// Every primitive list a `foxglove.SceneEntity` must carry, empty.
const PRIMITIVES: &[&str] = &[
    "arrows",
    "cubes",
    "spheres",
    "cylinders",
    "lines",
    "triangles",
    "texts",
    "models",
];

/// A scene entity with the primitives given in `primitives` (a JSON object
/// of lists) and every other required list empty.
fn entity(
    stamp_ns: u64,
    frame_id: &str,
    id: String,
    frame_locked: bool,
    metadata: Value,
    primitives: Value,
) -> Value {
    // Each list replaces the last; a track missing from it vanishes.
    let lifetime = time(200_000_000);
    let mut out = Map::new();
    out.insert("timestamp".into(), time(stamp_ns));
    out.insert("frame_id".into(), json!(frame_id));
    out.insert("id".into(), json!(id));
    out.insert("lifetime".into(), lifetime);
    out.insert("frame_locked".into(), json!(frame_locked));
    out.insert("metadata".into(), metadata);
    for name in PRIMITIVES {
        out.insert((*name).into(), json!([]));
    }
    if let Value::Object(given) = primitives {
        out.extend(given);
    }
    Value::Object(out)
}

fn track_entity(stamp_ns: u64, t: &Track) -> Value {
    let [x, y] = t.position_m.map(f64::from);
    let [vx, vy] = t.velocity_mps.map(f64::from);
    let diameter = (2.0 * f64::from(t.extent_m[0].max(t.extent_m[1]))).max(0.2);
    let speed = vx.hypot(vy);
    let arrows = if speed > 0.05 {
        vec![json!({
            "pose": pose(x, y, vy.atan2(vx)),
            "shaft_length": speed * 2.0, "shaft_diameter": 0.05,
            "head_length": 0.15, "head_diameter": 0.12,
            "color": {"r": 1.0, "g": 1.0, "b": 1.0, "a": 0.9},
        })]
    } else {
        Vec::new()
    };
    entity(
        stamp_ns,
        "world",
        format!("track-{}", t.id),
        false,
        json!([
            {"key": "state", "value": TrackState::try_from(t.state).map_or("?", |s| s.as_str())},
            {"key": "class", "value": TrackClass::try_from(t.class).map_or("?", |c| c.as_str())},
        ]),
        json!({
            "cylinders": [{
                "pose": pose(x, y, 0.0),
                "size": {"x": diameter, "y": diameter, "z": 1.6},
                "bottom_scale": 1.0, "top_scale": 1.0,
                "color": colour(t),
            }],
            "arrows": arrows,
            "texts": [{
                "pose": {"position": {"x": x, "y": y, "z": 1.8}, "orientation": quaternion_z(0.0)},
                "billboard": true, "font_size": 14.0, "scale_invariant": true,
                "color": {"r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0},
                "text": format!("#{} {:.2} m/s", t.id, speed),
            }],
        }),
    )
}

/// `list` as a scene update on `/tracks`.
pub fn scene(list: &TrackList) -> View {
    let stamp = list.header.stamp_ns;
    let mut entities: Vec<Value> = list
        .tracks()
        .iter()
        .map(|t| track_entity(stamp, t))
        .collect();
    entities.push(entity(
        stamp,
        "base_link",
        "footprint".to_owned(),
        true,
        json!([]),
        json!({"cylinders": [{
            "pose": pose(0.0, 0.0, 0.0),
            "size": {"x": 2.0 * FOOTPRINT_RADIUS_M, "y": 2.0 * FOOTPRINT_RADIUS_M, "z": 0.05},
            "bottom_scale": 1.0, "top_scale": 1.0,
            "color": {"r": 0.1, "g": 0.8, "b": 0.3, "a": 0.4},
        }]}),
    ));
    view(
        "/tracks",
        "foxglove.SceneUpdate",
        json!({"deletions": [], "entities": entities}),
    )
}
