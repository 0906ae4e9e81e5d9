//! The value parsers of the command line: every number, duration and
//! point is checked here, so a bad value is an error naming the input
//! rather than an overflow or a panic later.
use std::time::Duration;

pub(super) fn parse_xy(text: &str) -> Result<(f64, f64), String> {
    match parse_points(text)?[..] {
        [p] => Ok(p),
        _ => Err(format!("{text:?} is not X,Y")),
    }
}

/// At least one reflector: an empty list is a mistake, not "none".
pub(super) fn parse_reflectors(text: &str) -> Result<Vec<(f64, f64)>, String> {
    let points = parse_points(text)?;
    if points.is_empty() {
        return Err(format!(
            "{text:?} has no X,Y: give X,Y;X,Y;... or omit the option for the default ring"
        ));
    }
    Ok(points)
}

pub(super) fn parse_points(text: &str) -> Result<Vec<(f64, f64)>, String> {
    text.split(';')
        .filter(|p| !p.trim().is_empty())
        .map(|p| {
            let xy: Vec<f64> = p
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("{p:?} is not X,Y"))?;
            match xy[..] {
                [x, y] if x.is_finite() && y.is_finite() => Ok((x, y)),
                _ => Err(format!("{p:?} is not X,Y")),
            }
        })
        .collect()
}

pub(super) fn scan_frequency(text: &str) -> Result<u32, String> {
    match text {
        "25" => Ok(25),
        "50" => Ok(50),
        _ => Err(format!("{text:?}: the LMS-151 scans at 25 or 50 Hz")),
    }
}

pub(super) fn parse_pose(text: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{text:?} is not X,Y,HEADING_DEG"))?;
    match parts[..] {
        [x, y, h] if parts.iter().all(|v| v.is_finite()) => Ok((x, y, h)),
        _ => Err(format!("{text:?} is not X,Y,HEADING_DEG")),
    }
}

/// Any finite number (NaN, inf and 1e400 are not).
pub(super) fn finite(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{text:?} is not a finite number")),
    }
}

/// A number from `lo` to `hi` (inclusive): every rate, scale and size on the
/// command line has a range, so 1e300 or 1e-300 is an error naming the
/// input rather than an overflow later.
pub fn number_in(
    lo: f64,
    hi: f64,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text: &str| match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("{text:?} is not a number from {lo} to {hi}")),
    }
}

/// A duration (as [`parse_duration`]) from `lo_s` to `hi_s` seconds.
pub fn duration_in(
    lo_s: f64,
    hi_s: f64,
) -> impl Fn(&str) -> Result<Duration, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let d = parse_duration(text)?;
        if (lo_s..=hi_s).contains(&d.as_secs_f64()) {
            Ok(d)
        } else {
            Err(format!(
                "{text:?} is not a duration from {lo_s} s to {hi_s} s"
            ))
        }
    }
}

/// A duration (as [`parse_duration`]) of at most `MAX_MS` milliseconds.
pub fn bounded_duration<const MAX_MS: u64>(text: &str) -> Result<Duration, String> {
    duration_in(0.0, MAX_MS as f64 / 1000.0)(text)
}

/// A CPU this process may run on (online, and in its affinity mask: a
/// CPU set or cgroup may leave gaps).
pub(super) fn online_cpu(text: &str) -> Result<usize, String> {
    // SAFETY: cpu_set_t is plain data; sched_getaffinity fills it for this
    // process; CPU_ISSET is only asked for indices inside the set.
    let allowed: Vec<usize> = unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        if libc::sched_getaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Err(format!("{text:?}: cannot read this process's CPU set"));
        }
        (0..8 * core::mem::size_of::<libc::cpu_set_t>())
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    };
    match text.trim().parse::<usize>() {
        Ok(cpu) if allowed.contains(&cpu) => Ok(cpu),
        _ => Err(format!(
            "{text:?} is not a CPU this process may run on (allowed: {allowed:?})"
        )),
    }
}

/// The range of `--max-command-validity`.
pub(super) fn command_validity_cap(text: &str) -> Result<Duration, String> {
    duration_in(0.01, 2.0)(text)
}

/// Longest duration anything takes on the command line, s (about 115
/// days): longer ones are typos, and would overflow the clock arithmetic.
pub const MAX_DURATION_S: f64 = 1e7;

/// Parses `250ms`, `5s`, `2m` or plain seconds (`1.5`), at most
/// [`MAX_DURATION_S`].
pub fn parse_duration(text: &str) -> Result<Duration, String> {
    let (number, scale) = if let Some(n) = text.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = text.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = text.strip_suffix('m') {
        (n, 60.0)
    } else if let Some(n) = text.strip_suffix('h') {
        (n, 3600.0)
    } else if let Some(n) = text.strip_suffix('d') {
        (n, 86400.0)
    } else {
        (text, 1.0)
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 && v * scale <= MAX_DURATION_S => {
            Ok(Duration::from_secs_f64(v * scale))
        }
        _ => Err(format!(
            "{text:?} is not a duration from 0 to {MAX_DURATION_S} s (e.g. 250ms, 5s, 2m, 1h, 7d)"
        )),
    }
}

/// Largest size on the command line, bytes (a petabyte): larger ones are
/// typos.
pub const MAX_SIZE_BYTES: f64 = 1e15;

/// Parses a size in bytes: `4096`, `500kB`, `100MB`, `2GB`, `1TB` (powers
/// of 1000) or `64KiB`, `512MiB`, `1GiB` (powers of 1024), at least
/// `min` bytes.
pub fn size_at_least(min: u64) -> impl Fn(&str) -> Result<u64, String> + Clone {
    move |text: &str| {
        let units: [(&str, f64); 8] = [
            ("KiB", 1024.0),
            ("MiB", 1024.0 * 1024.0),
            ("GiB", 1024.0 * 1024.0 * 1024.0),
            ("kB", 1e3),
            ("MB", 1e6),
            ("GB", 1e9),
            ("TB", 1e12),
            ("B", 1.0),
        ];
        let (number, scale) = units
            .iter()
            .find_map(|(unit, scale)| text.strip_suffix(unit).map(|n| (n, *scale)))
            .unwrap_or((text, 1.0));
        match number.trim().parse::<f64>() {
            Ok(v) if v.is_finite() && v * scale >= min as f64 && v * scale <= MAX_SIZE_BYTES => {
                Ok((v * scale) as u64)
            }
            _ => Err(format!(
                "{text:?} is not a size from {min} bytes to 1 PB (e.g. 100MB, 2GB, 512MiB)"
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units_and_bounds() {
        let parse = size_at_least(1000);
        assert_eq!(parse("4096"), Ok(4096));
        assert_eq!(parse("100MB"), Ok(100_000_000));
        assert_eq!(parse("1.5GB"), Ok(1_500_000_000));
        assert_eq!(parse("64KiB"), Ok(65536));
        for bad in [
            "",
            "MB",
            "-5MB",
            "NaN",
            "inf",
            "1e300",
            "999",
            "12 parsecs",
            "0x10",
        ] {
            let e = parse(bad).unwrap_err();
            assert!(e.contains(&format!("{bad:?}")), "{e}");
        }
    }

    #[test]
    fn durations_parse_with_units() {
        assert_eq!(parse_duration("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("5s"), Ok(Duration::from_secs(5)));
        assert_eq!(parse_duration("2m"), Ok(Duration::from_secs(120)));
        assert_eq!(parse_duration("1.5"), Ok(Duration::from_millis(1500)));
        assert!(parse_duration("-1s").is_err());
        assert!(parse_duration("soon").is_err());
        assert!(parse_duration("1e300s").is_err(), "no overflow panic");
        assert!(duration_in(0.001, 10.0)("3600s").is_err());
        assert!(number_in(0.1, 1000.0)("1e-300").is_err());
        assert!(number_in(0.1, 1000.0)("NaN").is_err());
    }
}
