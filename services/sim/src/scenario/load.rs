//! Reading a scenario file: parse strictly, then validate every value.
use super::defaults::{DEFAULT_BOUNDS, default_reflectors};
use super::obstacle::obstacle;
use super::raw::RawScenario;
use super::types::{Scenario, ScenarioError};
use super::validate::{
    MAX_COORD_M, MAX_ENCODER_NOISE, MAX_GOAL_TOLERANCE_M, MAX_HEADING_NOISE_DEG, MAX_NOISE_M,
    MAX_SPEED_MPS, MAX_TIME_LIMIT_S, at_most, heading, line_of, num, position, positive, quad,
    values,
};
use crate::scenario_check;
use agv_shared::params::{locate_toml_error, read_config_file};
use std::path::Path;

impl Scenario {
    /// Reads and validates `path`.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        let text = read_config_file(path).map_err(|e| ScenarioError {
            file: path.to_owned(),
            key: "<file>".into(),
            reason: e.to_string(),
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and validates `text`; `file` is for errors only.
    pub fn from_toml(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let fail = |key: &str, reason: String| ScenarioError {
            file: file.to_owned(),
            key: key.to_owned(),
            reason,
        };
        let raw: RawScenario = toml::from_str(text).map_err(|e| {
            let (key, reason) = locate_toml_error(text, &e);
            fail(&key, reason)
        })?;
        match raw.format {
            Some(1) => {}
            Some(v) => {
                return Err(fail(
                    "format",
                    format!("format {v} is not supported; this reads format 1"),
                ));
            }
            None => return Err(fail("format", "required (format = 1)".into())),
        }
        let name = raw
            .name
            .filter(|n| !n.trim().is_empty())
            .ok_or_else(|| fail("name", "required".into()))?;
        let seed = u64::try_from(raw.seed).map_err(|_| {
            fail(
                "seed",
                format!("must be zero or positive, got {}", raw.seed),
            )
        })?;
        positive(&fail, "time_limit_s", raw.time_limit_s)?;
        at_most(
            &fail,
            "time_limit_s",
            raw.time_limit_s,
            MAX_TIME_LIMIT_S,
            "s (a day)",
        )?;
        let agv = raw
            .agv
            .ok_or_else(|| fail("agv", "the [agv] table is required".into()))?;
        let start = agv
            .start
            .as_ref()
            .ok_or_else(|| fail("agv.start", "required, [x, y]".into()))?;
        let goal = agv
            .goal
            .as_ref()
            .ok_or_else(|| fail("agv.goal", "required, [x, y]".into()))?;
        let start = position(&fail, text, "agv.start", start)?;
        let goal = position(&fail, text, "agv.goal", goal)?;
        for (key, v) in [
            ("agv.cruise_speed", agv.cruise_speed),
            ("agv.max_speed", agv.max_speed),
        ] {
            positive(&fail, key, v)?;
            at_most(&fail, key, v, MAX_SPEED_MPS, "m/s")?;
        }
        positive(&fail, "agv.goal_tolerance", agv.goal_tolerance)?;
        at_most(
            &fail,
            "agv.goal_tolerance",
            agv.goal_tolerance,
            MAX_GOAL_TOLERANCE_M,
            "m",
        )?;
        if agv.cruise_speed > agv.max_speed {
            return Err(fail(
                "agv.cruise_speed",
                format!(
                    "{} m/s is above max_speed {} m/s",
                    agv.cruise_speed, agv.max_speed
                ),
            ));
        }
        let start_heading_rad = match agv.start_heading_deg {
            Some(h) => heading(&fail, "agv.start_heading_deg", h)?,
            None => (goal[1] - start[1]).atan2(goal[0] - start[0]),
        };
        let s = raw.sensors;
        for (key, v, max, unit) in [
            (
                "sensors.lms_range_noise_m",
                s.lms_range_noise_m,
                MAX_NOISE_M,
                "m",
            ),
            (
                "sensors.nav_position_noise_m",
                s.nav_position_noise_m,
                MAX_NOISE_M,
                "m",
            ),
            (
                "sensors.nav_heading_noise_deg",
                s.nav_heading_noise_deg,
                MAX_HEADING_NOISE_DEG,
                "deg",
            ),
            (
                "sensors.encoder_noise",
                s.encoder_noise,
                MAX_ENCODER_NOISE,
                "(relative: 100 %)",
            ),
        ] {
            if !v.is_finite() || v < 0.0 {
                return Err(fail(
                    key,
                    format!("must be zero or positive, got {}", num(v)),
                ));
            }
            at_most(&fail, key, v, max, unit)?;
        }
        positive(&fail, "sensors.lms_max_range_m", s.lms_max_range_m)?;
        at_most(
            &fail,
            "sensors.lms_max_range_m",
            s.lms_max_range_m,
            crate::sensors::DEVICE_RANGE_M,
            "m (the LMS-151's own range)",
        )?;
        let b = match &raw.world.bounds {
            None => DEFAULT_BOUNDS,
            Some(list) => {
                let b = match list.get_ref().as_slice() {
                    &[x0, y0, x1, y1] => [x0, y0, x1, y1],
                    other => {
                        return Err(fail(
                            "world.bounds",
                            format!(
                                "expected [xmin, ymin, xmax, ymax], got {}{}",
                                values(other.len()),
                                line_of(text, list)
                            ),
                        ));
                    }
                };
                if let Some(v) = b.iter().find(|v| v.is_finite() && v.abs() > MAX_COORD_M) {
                    return Err(fail(
                        "world.bounds",
                        format!(
                            "{} must be within +-{MAX_COORD_M} m, got {}",
                            quad(b),
                            num(*v)
                        ),
                    ));
                }
                b
            }
        };
        if !b.iter().all(|v| v.is_finite()) || b[0] >= b[2] || b[1] >= b[3] {
            return Err(fail(
                "world.bounds",
                format!("{b:?} is not [xmin, ymin, xmax, ymax] with min < max"),
            ));
        }
        let reflectors_default = raw.reflectors.is_none();
        let reflectors = match &raw.reflectors {
            None => {
                let ring = default_reflectors(b);
                scenario_check::default_ring(&fail, &ring, b)?;
                ring
            }
            Some(given) if given.is_empty() => {
                return Err(fail(
                    "reflectors",
                    "empty; omit the key for the default ring, or give at least 3".into(),
                ));
            }
            Some(given) => {
                let mut out = Vec::with_capacity(given.len());
                for (i, r) in given.iter().enumerate() {
                    out.push(position(
                        &fail,
                        text,
                        &format!("reflectors[{i}].at"),
                        &r.at,
                    )?);
                }
                scenario_check::reflector_layout(&fail, &out)?;
                out
            }
        };
        let mut obstacles = Vec::with_capacity(raw.obstacles.len());
        for (i, o) in raw.obstacles.into_iter().enumerate() {
            obstacles.push(obstacle(&fail, text, i, o)?);
        }
        let scenario = Self {
            name,
            description: raw.description,
            seed,
            time_limit_s: raw.time_limit_s,
            start,
            start_heading_rad,
            goal,
            cruise_speed: agv.cruise_speed,
            max_speed: agv.max_speed,
            goal_tolerance: agv.goal_tolerance,
            sensors: s,
            bounds: b,
            walls: raw.world.walls,
            reflectors,
            reflectors_default,
            obstacles,
        };
        scenario_check::placement(&fail, &scenario)?;
        Ok(scenario)
    }
}
