//! The value checks of a scenario file and their limits, and how numbers
//! appear in messages.
use super::raw::RawList;
use super::types::ScenarioError;
use toml::Spanned;

/// Largest coordinate anywhere (positions, bounds, reflectors), m: 10 km
/// either way from the origin is no hall an AGV drives in.
pub(super) const MAX_COORD_M: f64 = 10_000.0;
/// Largest obstacle size or radius, m (10 km).
pub(super) const MAX_SIZE_M: f64 = 10_000.0;
/// Longest time limit, s: a day.
pub(super) const MAX_TIME_LIMIT_S: f64 = 86_400.0;
/// Fastest anything moves, vehicle or obstacle, m/s: an AGV's 0.5 m/s, a
/// walking person's 1.5, a forklift's 5 all fit; 1e300 does not.
pub(super) const MAX_SPEED_MPS: f64 = 10.0;
/// Largest goal tolerance, m.
pub(super) const MAX_GOAL_TOLERANCE_M: f64 = 10.0;
/// Largest heading either way, deg: four turns.
const MAX_HEADING_DEG: f64 = 1440.0;
/// Latest obstacle start_s/stop_s, s: the default stop_s, "never".
pub(super) const MAX_OBSTACLE_TIME_S: f64 = 1e9;
/// Largest 1-sigma range or position noise (LMS-151, NAV-200), m: both
/// devices are good to a few cm; a metre is already a broken sensor.
pub(super) const MAX_NOISE_M: f64 = 1.0;
/// Largest 1-sigma NAV-200 heading noise, deg.
pub(super) const MAX_HEADING_NOISE_DEG: f64 = 10.0;
/// Largest relative 1-sigma encoder noise: 100 %.
pub(super) const MAX_ENCODER_NOISE: f64 = 1.0;

/// How errors are made: key and reason; the file is the caller's.
pub(crate) type Fail<'a> = dyn Fn(&str, String) -> ScenarioError + 'a;

pub(super) fn positive(fail: &Fail<'_>, key: &str, v: f64) -> Result<(), ScenarioError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(fail(
            key,
            format!("must be a positive number, got {}", num(v)),
        ))
    }
}

/// `v <= max`, `unit` said after the limit.
pub(super) fn at_most(
    fail: &Fail<'_>,
    key: &str,
    v: f64,
    max: f64,
    unit: &str,
) -> Result<(), ScenarioError> {
    if v <= max {
        Ok(())
    } else {
        Err(fail(
            key,
            format!("must be at most {} {unit}, got {}", num(max), num(v)),
        ))
    }
}

/// An angle in degrees, to radians: finite and at most four turns either
/// way (1e12 deg is a typo, not a heading).
pub(super) fn heading(fail: &Fail<'_>, key: &str, deg: f64) -> Result<f64, ScenarioError> {
    if deg.is_finite() && deg.abs() <= MAX_HEADING_DEG {
        Ok(deg.to_radians())
    } else {
        Err(fail(
            key,
            format!(
                "must be finite and within +-{MAX_HEADING_DEG} deg, got {}",
                num(deg)
            ),
        ))
    }
}

/// A `[x, y]` of finite numbers: exactly two, not a third dropped.
pub(super) fn pair(
    fail: &Fail<'_>,
    text: &str,
    key: &str,
    list: &RawList,
) -> Result<[f64; 2], ScenarioError> {
    let p = match list.get_ref().as_slice() {
        &[x, y] => [x, y],
        other => {
            return Err(fail(
                key,
                format!(
                    "expected [x, y], got {}{}",
                    values(other.len()),
                    line_of(text, list)
                ),
            ));
        }
    };
    finite2(fail, key, p)?;
    Ok(p)
}

/// A `pair` that is a place: within +-`MAX_COORD_M`.
pub(super) fn position(
    fail: &Fail<'_>,
    text: &str,
    key: &str,
    list: &RawList,
) -> Result<[f64; 2], ScenarioError> {
    let p = pair(fail, text, key, list)?;
    if p.iter().all(|c| c.abs() <= MAX_COORD_M) {
        Ok(p)
    } else {
        Err(fail(
            key,
            format!("{} must be within +-{MAX_COORD_M} m", pt(p)),
        ))
    }
}

fn finite2(fail: &Fail<'_>, key: &str, v: [f64; 2]) -> Result<(), ScenarioError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(fail(key, format!("{v:?} has a non-finite coordinate")))
    }
}

/// "1 value", "3 values".
pub(super) fn values(n: usize) -> String {
    if n == 1 {
        "1 value".to_owned()
    } else {
        format!("{n} values")
    }
}

/// " (line N)" of a value in the file, as `locate_toml_error` says it.
pub(super) fn line_of<T>(text: &str, v: &Spanned<T>) -> String {
    let before = text.get(..v.span().start).unwrap_or(text);
    format!(" (line {})", before.matches('\n').count() + 1)
}

/// A number for a message: as written when it is ordinary, in exponent
/// form when huge or tiny (1e300, not 301 digits).
pub(crate) fn num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e9).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// `[x, y]` for a message.
pub(crate) fn pt(p: [f64; 2]) -> String {
    format!("[{}, {}]", num(p[0]), num(p[1]))
}

/// `[xmin, ymin, xmax, ymax]` for a message.
pub(crate) fn quad(b: [f64; 4]) -> String {
    format!(
        "[{}, {}, {}, {}]",
        num(b[0]),
        num(b[1]),
        num(b[2]),
        num(b[3])
    )
}
