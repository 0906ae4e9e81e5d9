//! Samples as Foxglove's well-known message types (JSON encoding, JSON
//! Schema), so Foxglove's panels show a recording without custom work:
//!
//! | channel | schema | panel |
//! |---|---|---|
//! | `/scan` | `foxglove.LaserScan` (frame `laser`) | 3D |
//! | `/tf` | `foxglove.FrameTransform`: `world` → `base_link` (fused pose), `base_link` → `laser` (mount) | 3D |
//! | `/pose/fused`, `/pose/true`, `/pose/nav`, `/goal` | `foxglove.PoseInFrame` (frame `world`) | 3D |
//! | `/tracks` | `foxglove.SceneUpdate`: a cylinder, a velocity arrow and a label per track; the footprint on `base_link` | 3D |
//! | `/agv/<topic>` for every topic (`/agv/drive/command`, `/agv/tracks`, ...) | the sample's fields as JSON, arrays cut to the entries in use (schema named by its type, `agv::DriveCommand.v2`, listing every field) | Plot, Raw Messages |
//!
//! Foxglove picks the type by schema name. The well-known types carry
//! Foxglove's own schemas ([`schema`]), and their messages are tested
//! against them.
mod json;
mod plain;
mod scene;
pub mod schema;

pub use json::{FOOTPRINT_RADIUS_M, View};
use json::{pose, quaternion_z, time, view};

use agv_shared::msg::{FusedPose, Goal, NavPose, NavStatus, ScanFrame, TrackList};
use serde_json::{Value, json};
use std::any::Any;

fn pose_in_frame(channel: &str, stamp_ns: u64, x: f64, y: f64, yaw: f64) -> View {
    view(
        channel,
        "foxglove.PoseInFrame",
        json!({"timestamp": time(stamp_ns), "frame_id": "world", "pose": pose(x, y, yaw)}),
    )
}

fn transform(stamp_ns: u64, parent: &str, child: &str, x: f64, y: f64, yaw: f64) -> View {
    view(
        "/tf",
        "foxglove.FrameTransform",
        json!({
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
        json!({
            "timestamp": time(scan.header.stamp_ns),
            "frame_id": "laser",
            "pose": pose(0.0, 0.0, 0.0),
            "start_angle": scan.start_angle_rad,
            "end_angle": end,
            "ranges": ranges,
            // A scanner sending no remission sends zeros: not worth 1 081
            // numbers per scan.
            "intensities": if scan.intensities[..n].iter().all(|&i| i == 0) {
                &[][..]
            } else {
                &scan.intensities[..n]
            },
        }),
    )
}

/// The well-known (Foxglove) views of a sample from `topic`.
fn well_known(topic: &str, sample: &dyn Any) -> Vec<View> {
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
        return vec![scene::scene(list)];
    }
    Vec::new()
}

/// The plain view's channel for `topic`.
pub fn plain_channel(topic: &str) -> String {
    format!("{PLAIN_PREFIX}{topic}")
}

/// Where the plain views are: `/agv/drive/command`, `/agv/scan/front`, ...
pub const PLAIN_PREFIX: &str = "/agv/";

/// The fields of a scan that `/scan` (ranges) and the exact channel
/// (everything) already carry: 1 081 numbers each, kept out of the scan's
/// plain view, which would otherwise be the largest channel of a recording.
const PER_BEAM: &[&str] = &["ranges_m", "intensities", "beam_status"];

/// The sample as its plain view shows it, before trimming: `sample_json`
/// without the per-beam arrays of a scan.
fn plain_fields(sample: &dyn Any, mut sample_json: Value) -> Value {
    if sample.is::<ScanFrame>()
        && let Value::Object(fields) = &mut sample_json
    {
        fields.retain(|name, _| !PER_BEAM.contains(&name.as_str()));
    }
    sample_json
}

/// The Foxglove views of a sample from `topic`: its well-known views, if
/// any, and always its plain view (from `sample_json`, the whole sample as
/// JSON; schema `type_name`).
pub fn views(
    topic: &str,
    sample: &dyn Any,
    type_name: &'static str,
    sample_json: Value,
) -> Vec<View> {
    let mut out = well_known(topic, sample);
    out.push(view(
        &plain_channel(topic),
        type_name,
        plain::trimmed(plain_fields(sample, sample_json)),
    ));
    out
}

/// The schema text to write for a view's schema `name`: Foxglove's own for
/// a well-known type, else the one the plain view of `sample` (whose whole
/// JSON `sample_json` gives) implies.
pub fn schema_text(name: &str, sample: &dyn Any, sample_json: impl FnOnce() -> Value) -> Vec<u8> {
    match schema::official(name) {
        Some(text) => text.as_bytes().to_vec(),
        None => serde_json::to_vec(&schema::inferred(
            name,
            &plain_fields(sample, sample_json()),
        ))
        .unwrap_or_default(),
    }
}
