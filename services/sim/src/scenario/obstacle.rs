//! One `[[obstacles]]` entry, read and validated.
use super::raw::RawObstacle;
use super::types::{Motion, Obstacle, ScenarioError, Shape};
use super::validate::{
    Fail, MAX_OBSTACLE_TIME_S, MAX_SIZE_M, MAX_SPEED_MPS, at_most, heading, num, pair, position,
    positive, pt,
};

pub(super) fn obstacle(
    fail: &Fail<'_>,
    text: &str,
    i: usize,
    o: RawObstacle,
) -> Result<Obstacle, ScenarioError> {
    let key = |k: &str| format!("obstacles[{i}].{k}");
    let center = position(fail, text, &key("center"), &o.center)?;
    let heading_rad = heading(fail, &key("heading_deg"), o.heading_deg)?;
    let shape = match o.shape.as_str() {
        "box" => {
            if o.radius.is_some() {
                return Err(fail(
                    &key("radius"),
                    "a box has a size, not a radius".into(),
                ));
            }
            let size = o
                .size
                .as_ref()
                .ok_or_else(|| fail(&key("size"), "a box needs size = [x, y]".into()))?;
            let size = pair(fail, text, &key("size"), size)?;
            if !size.iter().all(|s| s.is_finite() && *s > 0.0) {
                return Err(fail(&key("size"), format!("{size:?} must be positive")));
            }
            if size.iter().any(|s| *s > MAX_SIZE_M) {
                return Err(fail(
                    &key("size"),
                    format!("{} must be at most {MAX_SIZE_M} m", pt(size)),
                ));
            }
            Shape::Box { size, heading_rad }
        }
        "disc" => {
            if o.size.is_some() {
                return Err(fail(&key("size"), "a disc has a radius, not a size".into()));
            }
            let radius = o
                .radius
                .ok_or_else(|| fail(&key("radius"), "a disc needs a radius".into()))?;
            positive(fail, &key("radius"), radius)?;
            at_most(fail, &key("radius"), radius, MAX_SIZE_M, "m")?;
            Shape::Disc { radius }
        }
        other => {
            return Err(fail(
                &key("shape"),
                format!("{other:?} is not \"box\" or \"disc\""),
            ));
        }
    };
    for (k, v) in [("start_s", o.start_s), ("stop_s", o.stop_s)] {
        if v.is_finite() && v > MAX_OBSTACLE_TIME_S {
            return Err(fail(
                &key(k),
                format!(
                    "must be at most {} s (the default stop_s: never), got {}",
                    num(MAX_OBSTACLE_TIME_S),
                    num(v)
                ),
            ));
        }
    }
    if !(o.start_s.is_finite() && o.stop_s.is_finite() && o.start_s >= 0.0 && o.start_s <= o.stop_s)
    {
        // The one that is wrong by itself, else the later one.
        let wrong = if o.start_s.is_finite() && o.start_s >= 0.0 {
            "stop_s"
        } else {
            "start_s"
        };
        return Err(fail(
            &key(wrong),
            format!(
                "start_s {} and stop_s {} must satisfy 0 <= start <= stop",
                o.start_s, o.stop_s
            ),
        ));
    }
    let motion = match (&o.velocity, &o.path) {
        (Some(_), Some(_)) => {
            return Err(fail(&key("path"), "give velocity or path, not both".into()));
        }
        (Some(v), None) => {
            if o.speed.is_some() {
                return Err(fail(&key("speed"), "speed only goes with a path".into()));
            }
            let v = pair(fail, text, &key("velocity"), v)?;
            let speed = v[0].hypot(v[1]);
            if speed > MAX_SPEED_MPS {
                return Err(fail(
                    &key("velocity"),
                    format!(
                        "{} is {} m/s; must be at most {MAX_SPEED_MPS} m/s",
                        pt(v),
                        num(speed)
                    ),
                ));
            }
            Motion::Velocity {
                velocity: v,
                start_s: o.start_s,
                stop_s: o.stop_s,
            }
        }
        (None, Some(raw_points)) => {
            if raw_points.is_empty() {
                return Err(fail(&key("path"), "needs at least one waypoint".into()));
            }
            let mut points = Vec::with_capacity(raw_points.len());
            for (j, p) in raw_points.iter().enumerate() {
                points.push(position(
                    fail,
                    text,
                    &format!("obstacles[{i}].path[{j}]"),
                    p,
                )?);
            }
            let speed = o
                .speed
                .ok_or_else(|| fail(&key("speed"), "a path needs a speed".into()))?;
            positive(fail, &key("speed"), speed)?;
            at_most(fail, &key("speed"), speed, MAX_SPEED_MPS, "m/s")?;
            Motion::Path {
                points,
                speed,
                looped: o.looped,
                start_s: o.start_s,
                stop_s: o.stop_s,
            }
        }
        (None, None) => {
            if o.speed.is_some() {
                return Err(fail(&key("speed"), "speed only goes with a path".into()));
            }
            Motion::Static
        }
    };
    Ok(Obstacle {
        center,
        shape,
        motion,
    })
}
