//! Samples as Foxglove's well-known message types (JSON encoding, JSON
//! Schema), so Foxglove's panels show a recording without custom work:
//!
//! | channel | schema | panel |
//! |---|---|---|
//! | `/scan` | `foxglove.LaserScan` (frame `laser`) | 3D |
//! | `/tf` | `foxglove.FrameTransform`: `world` → `base_link` (fused pose), `base_link` → `laser` (mount) | 3D |
//! | `/pose/fused`, `/pose/true`, `/pose/nav`, `/goal` | `foxglove.PoseInFrame` (frame `world`) | 3D |
//! | `/tracks` | `foxglove.SceneUpdate`: a cylinder, a velocity arrow and a label per track; the footprint on `base_link` | 3D |
//! | `/drive/command`, `/wheels/state`, ... | the sample itself as JSON (schema named by its type, `agv::DriveCommand.v2`) | Plot, Raw Messages |
//!
//! Foxglove picks the type by schema name; the schemas here describe the
//! fields this module writes.
use agv_shared::msg::{
    FusedPose, Goal, NavPose, NavStatus, ScanFrame, Track, TrackClass, TrackList, TrackState,
};
use serde_json::{Value, json};
use std::any::Any;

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

fn time(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn quaternion_z(yaw: f64) -> Value {
    json!({"x": 0.0, "y": 0.0, "z": (yaw / 2.0).sin(), "w": (yaw / 2.0).cos()})
}

fn pose(x: f64, y: f64, yaw: f64) -> Value {
    json!({"position": {"x": x, "y": y, "z": 0.0}, "orientation": quaternion_z(yaw)})
}

fn view(channel: &str, schema: &'static str, message: &Value) -> View {
    View {
        channel: channel.to_owned(),
        schema,
        data: serde_json::to_vec(message).unwrap_or_default(),
    }
}

fn pose_in_frame(channel: &str, stamp_ns: u64, x: f64, y: f64, yaw: f64) -> View {
    view(
        channel,
        "foxglove.PoseInFrame",
        &json!({"timestamp": time(stamp_ns), "frame_id": "world", "pose": pose(x, y, yaw)}),
    )
}

fn transform(stamp_ns: u64, parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> View {
    view(
        "/tf",
        "foxglove.FrameTransform",
        &json!({
            "timestamp": time(stamp_ns),
            "parent_frame_id": parent,
            "child_frame_id": child,
            "translation": {"x": x, "y": y, "z": 0.0},
            "rotation": quaternion_z(yaw),
        }),
    )
}

fn laser_scan(scan: &ScanFrame) -> View {
    let n = scan.len();
    // JSON has no NaN: a beam without a valid return is 0 m, which Foxglove
    // draws at the scanner itself, out of the way.
    let ranges: Vec<f32> = (0..n)
        .map(|i| scan.valid_range_m(i).unwrap_or(0.0))
        .collect();
    let end = scan.start_angle_rad + scan.angle_step_rad * n.saturating_sub(1) as f32;
    view(
        "/scan",
        "foxglove.LaserScan",
        &json!({
            "timestamp": time(scan.header.stamp_ns),
            "frame_id": "laser",
            "pose": pose(0.0, 0.0, 0.0),
            "start_angle": scan.start_angle_rad,
            "end_angle": end,
            "ranges": ranges,
            "intensities": &scan.intensities[..n],
        }),
    )
}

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

fn scene(list: &TrackList) -> View {
    let stamp = list.header.stamp_ns;
    // Each list replaces the last; a track missing from it vanishes.
    let lifetime = time(200_000_000);
    let mut entities: Vec<Value> = list
        .tracks()
        .iter()
        .map(|t| {
            let [x, y] = t.position_m.map(f64::from);
            let [vx, vy] = t.velocity_mps.map(f64::from);
            let diameter = (2.0 * f64::from(t.extent_m[0].max(t.extent_m[1]))).max(0.2);
            let speed = vx.hypot(vy);
            json!({
                "timestamp": time(stamp),
                "frame_id": "world",
                "id": format!("track-{}", t.id),
                "lifetime": lifetime,
                "frame_locked": false,
                "metadata": [
                    {"key": "state", "value": TrackState::try_from(t.state).map_or("?", |s| s.as_str())},
                    {"key": "class", "value": TrackClass::try_from(t.class).map_or("?", |c| c.as_str())},
                ],
                "cylinders": [{
                    "pose": pose(x, y, 0.0),
                    "size": {"x": diameter, "y": diameter, "z": 1.6},
                    "bottom_scale": 1.0, "top_scale": 1.0,
                    "color": colour(t),
                }],
                "arrows": if speed > 0.05 { vec![json!({
                    "pose": pose(x, y, vy.atan2(vx)),
                    "shaft_length": speed * 2.0, "shaft_diameter": 0.05,
                    "head_length": 0.15, "head_diameter": 0.12,
                    "color": {"r": 1.0, "g": 1.0, "b": 1.0, "a": 0.9},
                })] } else { vec![] },
                "texts": [{
                    "pose": {"position": {"x": x, "y": y, "z": 1.8}, "orientation": quaternion_z(0.0)},
                    "billboard": true, "font_size": 14.0, "scale_invariant": true,
                    "color": {"r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0},
                    "text": format!("#{} {:.2} m/s", t.id, speed),
                }],
            })
        })
        .collect();
    entities.push(json!({
        "timestamp": time(stamp),
        "frame_id": "base_link",
        "id": "footprint",
        "lifetime": lifetime,
        "frame_locked": true,
        "metadata": [],
        "cylinders": [{
            "pose": pose(0.0, 0.0, 0.0),
            "size": {"x": 2.0 * FOOTPRINT_RADIUS_M, "y": 2.0 * FOOTPRINT_RADIUS_M, "z": 0.05},
            "bottom_scale": 1.0, "top_scale": 1.0,
            "color": {"r": 0.1, "g": 0.8, "b": 0.3, "a": 0.4},
        }],
    }));
    view(
        "/tracks",
        "foxglove.SceneUpdate",
        &json!({"deletions": [], "entities": entities}),
    )
}

/// The Foxglove views of a sample from `topic`; `plain` gives the sample as
/// JSON (schema `type_name`) for the topics without a well-known type.
pub fn views(
    topic: &str,
    sample: &dyn Any,
    type_name: &'static str,
    plain: impl FnOnce() -> Value,
) -> Vec<View> {
    if let Some(scan) = sample.downcast_ref::<ScanFrame>() {
        return vec![
            laser_scan(scan),
            transform(
                scan.header.stamp_ns,
                "base_link",
                "laser",
                f64::from(scan.mount_x_m),
                f64::from(scan.mount_y_m),
                0.0,
            ),
        ];
    }
    if let Some(p) = sample.downcast_ref::<FusedPose>() {
        let mut out = vec![pose_in_frame(
            &format!("/{topic}"),
            p.header.stamp_ns,
            p.x_m,
            p.y_m,
            p.heading_rad,
        )];
        if topic == agv_shared::topics::POSE_FUSED.name {
            out.push(transform(
                p.header.stamp_ns,
                "world",
                "base_link",
                p.x_m,
                p.y_m,
                p.heading_rad,
            ));
        }
        return out;
    }
    if let Some(p) = sample.downcast_ref::<NavPose>() {
        if p.status != u8::from(NavStatus::Valid) {
            return Vec::new();
        }
        return vec![pose_in_frame(
            "/pose/nav",
            p.header.stamp_ns,
            p.x_m,
            p.y_m,
            p.heading_rad,
        )];
    }
    if let Some(g) = sample.downcast_ref::<Goal>() {
        let yaw = if g.has_heading != 0 {
            f64::from(g.heading_rad)
        } else {
            0.0
        };
        return vec![pose_in_frame("/goal", g.header.stamp_ns, g.x_m, g.y_m, yaw)];
    }
    if let Some(list) = sample.downcast_ref::<TrackList>() {
        return vec![scene(list)];
    }
    vec![view(&format!("/{topic}"), type_name, &plain())]
}

fn object(title: &str, properties: Value) -> Value {
    json!({"title": title, "type": "object", "properties": properties})
}

/// The JSON Schema for `name` (a Foxglove type, or an agv type name for a
/// plain sample).
pub fn schema(name: &str) -> Value {
    let time = object(
        "time",
        json!({"sec": {"type": "integer"}, "nsec": {"type": "integer"}}),
    );
    let vector = object(
        "foxglove.Vector3",
        json!({"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}),
    );
    let quaternion = object(
        "foxglove.Quaternion",
        json!({"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}),
    );
    let pose = object(
        "foxglove.Pose",
        json!({"position": vector, "orientation": quaternion}),
    );
    let colour = object(
        "foxglove.Color",
        json!({"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}),
    );
    let numbers = json!({"type": "array", "items": {"type": "number"}});
    let string = json!({"type": "string"});
    match name {
        "foxglove.LaserScan" => object(
            name,
            json!({
                "timestamp": time, "frame_id": string, "pose": pose,
                "start_angle": {"type": "number"}, "end_angle": {"type": "number"},
                "ranges": numbers, "intensities": numbers,
            }),
        ),
        "foxglove.FrameTransform" => object(
            name,
            json!({
                "timestamp": time, "parent_frame_id": string, "child_frame_id": string,
                "translation": vector, "rotation": quaternion,
            }),
        ),
        "foxglove.PoseInFrame" => object(
            name,
            json!({"timestamp": time, "frame_id": string, "pose": pose}),
        ),
        "foxglove.SceneUpdate" => {
            let cylinder = object(
                "foxglove.CylinderPrimitive",
                json!({"pose": pose, "size": vector, "bottom_scale": {"type": "number"},
                       "top_scale": {"type": "number"}, "color": colour}),
            );
            let arrow = object(
                "foxglove.ArrowPrimitive",
                json!({"pose": pose, "shaft_length": {"type": "number"}, "shaft_diameter": {"type": "number"},
                       "head_length": {"type": "number"}, "head_diameter": {"type": "number"}, "color": colour}),
            );
            let text = object(
                "foxglove.TextPrimitive",
                json!({"pose": pose, "billboard": {"type": "boolean"}, "font_size": {"type": "number"},
                       "scale_invariant": {"type": "boolean"}, "color": colour, "text": string}),
            );
            let key_value = object(
                "foxglove.KeyValuePair",
                json!({"key": string, "value": string}),
            );
            let entity = object(
                "foxglove.SceneEntity",
                json!({
                    "timestamp": time, "frame_id": string, "id": string, "lifetime": time,
                    "frame_locked": {"type": "boolean"},
                    "metadata": {"type": "array", "items": key_value},
                    "cylinders": {"type": "array", "items": cylinder},
                    "arrows": {"type": "array", "items": arrow},
                    "texts": {"type": "array", "items": text},
                }),
            );
            let deletion = object(
                "foxglove.SceneEntityDeletion",
                json!({"timestamp": time, "type": {"type": "integer"}, "id": string}),
            );
            object(
                name,
                json!({"deletions": {"type": "array", "items": deletion},
                       "entities": {"type": "array", "items": entity}}),
            )
        }
        _ => json!({"title": name, "type": "object"}),
    }
}
