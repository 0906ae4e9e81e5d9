//! 4. Properties: deterministic random inputs into the pure parsers.
#![allow(unused_imports)]
use super::cli::*;
use super::launch_file::*;
use super::scenario::*;
use super::toml_edit::*;
use super::*;

/// xorshift64*, fixed seed: the same inputs every run.
pub(super) struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }

    fn pick<'a>(&mut self, items: &[&'a str]) -> &'a str {
        items[self.below(items.len())]
    }

    /// Any float: random bits (NaN and infinities included), subnormals,
    /// huge and tiny exponents, ordinary values, special ones.
    fn float(&mut self) -> f64 {
        match self.below(6) {
            0 => f64::from_bits(self.next()),
            1 => f64::from_bits(self.next() & 0x000F_FFFF_FFFF_FFFF),
            2 => {
                10f64.powi(self.below(620) as i32 - 310)
                    * if self.below(2) == 0 { 1.0 } else { -1.0 }
            }
            3 => (self.next() as f64 / u64::MAX as f64 - 0.5) * 200.0,
            4 => [
                0.0,
                -0.0,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::MIN_POSITIVE,
                f64::MAX,
                f64::MIN,
                f64::EPSILON,
                5e-324,
            ][self.below(10)],
            _ => self.below(2000) as f64 - 1000.0,
        }
    }

    /// A float as text, in one of the ways people and programs write them.
    fn float_text(&mut self) -> String {
        let v = self.float();
        match self.below(4) {
            0 => format!("{v}"),
            1 => format!("{v:e}"),
            2 => format!("{v:?}"),
            _ => format!("{v:.3}"),
        }
    }

    /// Random unicode: ASCII, Latin-1, controls, CJK, emoji, combining
    /// marks, bidi overrides, zero-width characters.
    fn unicode(&mut self, max_len: usize) -> String {
        let n = self.below(max_len + 1);
        (0..n)
            .map(|_| {
                let c = match self.below(8) {
                    0 | 1 => 0x20 + self.below(0x5f) as u32,
                    2 => self.below(0x20) as u32,
                    3 => 0xa0 + self.below(0x160) as u32,
                    4 => 0x4e00 + self.below(0x5000) as u32,
                    5 => 0x1f300 + self.below(0x300) as u32,
                    6 => [0x202e, 0x200b, 0xfeff, 0x0301, 0xfffd, 0x10ffff][self.below(6)],
                    _ => self.below(0x11_0000) as u32,
                };
                char::from_u32(c).unwrap_or('\u{fffd}')
            })
            .collect()
    }

    /// Random bytes, read as UTF-8 with replacement.
    fn bytes(&mut self, max_len: usize) -> String {
        let n = self.below(max_len + 1);
        let raw: Vec<u8> = (0..n).map(|_| self.next() as u8).collect();
        String::from_utf8_lossy(&raw).into_owned()
    }

    /// A string for a number or duration parser.
    fn cli_value(&mut self) -> String {
        let unit = self.pick(&["", "", "s", "ms", "m", "h", "us", " s"]);
        match self.below(8) {
            0..=2 => format!("{}{unit}", self.float_text()),
            3 => format!("{}{unit}", self.next() as i64),
            4 => self.unicode(12),
            5 => self.bytes(12),
            6 => format!(
                "{}{}{}",
                self.pick(&["", " ", "+", "-", "--", "0x", "1_0", "\t"]),
                self.pick(&[
                    "nan",
                    "NaN",
                    "inf",
                    "infinity",
                    "1e309",
                    "1e-400",
                    "9".repeat(400).as_str(),
                    "0",
                    ".",
                    "e5",
                    "1e",
                    "-0"
                ]),
                unit
            ),
            _ => {
                let parts = self.below(5);
                (0..parts)
                    .map(|_| self.float_text())
                    .collect::<Vec<_>>()
                    .join(self.pick(&[",", ";", ", ", ",,"]))
            }
        }
    }

    /// A value for a TOML document where a number was.
    fn toml_value(&mut self) -> String {
        match self.below(9) {
            0..=2 => {
                let t = self.float_text();
                // Rust's "NaN" is not TOML; keep some, fix the rest.
                if self.below(2) == 0 {
                    t
                } else {
                    t.replace("NaN", "nan")
                }
            }
            3 => format!("{}", self.next() as i64),
            4 => self
                .pick(&[
                    "nan",
                    "+nan",
                    "-nan",
                    "inf",
                    "+inf",
                    "-inf",
                    "-0.0",
                    "1e-320",
                    "1e309",
                    "99999999999999999999",
                    "-9223372036854775808",
                    "0x10",
                    "0o7",
                    "0b1",
                    "1_000",
                    "[]",
                    "true",
                    "\"x\"",
                    "{}",
                    "[1.0, 2.0, 3.0]",
                    "[nan, nan]",
                ])
                .to_owned(),
            5 => format!("\"{}\"", toml_escape(&self.unicode(8))),
            6 => format!(
                "[{}, {}]",
                self.float_text().replace("NaN", "nan"),
                self.float_text().replace("NaN", "nan")
            ),
            7 => self.unicode(4),
            _ => format!("{}", self.below(4000)),
        }
    }
}

/// `text` escaped for a TOML basic string.
pub(super) fn toml_escape(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '"' => "\\\"".to_owned(),
            '\\' => "\\\\".to_owned(),
            c if (c as u32) < 0x20 || c == '\u{7f}' => format!("\\u{:04X}", c as u32),
            c => c.to_string(),
        })
        .collect()
}

/// Byte ranges of the bare numbers in a TOML document (outside strings and
/// comments), and of the contents of its strings.
/// Byte ranges in a text.
pub(super) type Spans = Vec<(usize, usize)>;

pub(super) fn tokens(text: &str) -> (Spans, Spans) {
    let b = text.as_bytes();
    let (mut numbers, mut strings) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'"' => {
                let start = i + 1;
                let mut j = start;
                while j < b.len() && b[j] != b'"' && b[j] != b'\n' {
                    j += 1;
                }
                strings.push((start, j));
                i = j + 1;
            }
            b'#' => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            }
            c if (c.is_ascii_digit() || c == b'-' || c == b'+')
                && (i == 0 || matches!(b[i - 1], b' ' | b'[' | b',' | b'=')) =>
            {
                let start = i;
                i += 1;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b"._+-".contains(&b[i])) {
                    i += 1;
                }
                if text[start..i].bytes().any(|c| c.is_ascii_digit()) {
                    numbers.push((start, i));
                }
            }
            _ => i += 1,
        }
    }
    (numbers, strings)
}

/// `base` with 1-3 random numbers (and, with `strings`, string contents)
/// replaced by random values.
pub(super) fn mutate(rng: &mut Rng, base: &str, with_strings: bool) -> String {
    let (numbers, strings) = tokens(base);
    let mut edits: Vec<((usize, usize), String)> = Vec::new();
    for _ in 0..1 + rng.below(3) {
        if with_strings && rng.below(3) == 0 && !strings.is_empty() {
            let span = strings[rng.below(strings.len())];
            let value = if rng.below(2) == 0 {
                rng.cli_value()
            } else {
                rng.unicode(10)
            };
            edits.push((span, toml_escape(&value)));
        } else {
            let span = numbers[rng.below(numbers.len())];
            edits.push((span, rng.toml_value()));
        }
    }
    edits.sort_by_key(|(span, _)| std::cmp::Reverse(span.0));
    edits.dedup_by_key(|(span, _)| span.0);
    let mut text = base.to_owned();
    for ((start, end), value) in edits {
        text.replace_range(start..end, &value);
    }
    text
}

/// A random document: garbage, the base cut short, a character inserted.
pub(super) fn garbage(rng: &mut Rng, base: &str) -> String {
    match rng.below(4) {
        0 => rng.unicode(200),
        1 => rng.bytes(200),
        2 => {
            let cut = rng.below(base.len());
            let cut = (0..=cut)
                .rev()
                .find(|&c| base.is_char_boundary(c))
                .unwrap_or(0);
            base[..cut].to_owned()
        }
        _ => {
            let at = rng.below(base.len());
            let at = (0..=at)
                .rev()
                .find(|&c| base.is_char_boundary(c))
                .unwrap_or(0);
            let mut text = base.to_owned();
            let insert = rng.unicode(3);
            text.insert_str(at, &insert);
            text
        }
    }
}

/// What a panic said.
/// A refusal that does not name the file and a key, as a failure.
pub(super) fn unnamed(key: &str, shown: &str, debug: &str, text: &str) -> Option<String> {
    (key.is_empty() || !shown.starts_with("fuzz.toml: "))
        .then(|| format!("unnamed error {debug}\n---\n{text}"))
}

/// A panic while parsing `text`, as a failure.
pub(super) fn panicked(payload: &(dyn std::any::Any + Send), text: &str) -> String {
    format!("panicked: {}\n---\n{}", panic_text(payload), clip(text))
}

pub(super) fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
        .unwrap_or_else(|| "a panic".to_owned())
}

/// The floats of a Debug text that are not finite (`NaN`, `inf`).
pub(super) fn non_finite_in(debug: &str) -> Vec<String> {
    debug
        .split(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+'))
        .filter(|w| matches!(*w, "NaN" | "inf" | "-inf" | "+inf"))
        .map(str::to_owned)
        .collect()
}

/// The number and duration parsers never panic, and what they accept is
/// finite and in their range; the whole command line likewise.
#[test]
fn number_and_duration_parsers_keep_their_ranges_on_random_input() {
    use agv::cli::{
        MAX_DURATION_S, MAX_TIME_SCALE, MIN_TIME_SCALE, bounded_duration, duration_in, number_in,
        parse_duration,
    };
    let started = Instant::now();
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let numbers = [
        (0.1, 1000.0),
        (0.01, 80.0),
        (1e-6, 1e9),
        (MIN_TIME_SCALE, MAX_TIME_SCALE),
        (0.0, 10.0),
    ];
    let durations = [(1e-6, 1.0), (0.001, 10.0), (0.0, 3600.0), (0.01, 2.0)];
    let mut failures = Vec::new();
    let mut accepted = 0;
    for _ in 0..2000 {
        let text = rng.cli_value();
        let outcome = catch_unwind(|| {
            let mut wrong = Vec::new();
            if let Ok(d) = parse_duration(&text)
                && d.as_secs_f64() > MAX_DURATION_S * (1.0 + 1e-12)
            {
                wrong.push(format!("parse_duration -> {d:?}"));
            }
            for (lo, hi) in numbers {
                if let Ok(v) = number_in(lo, hi)(&text)
                    && !(v.is_finite() && lo <= v && v <= hi)
                {
                    wrong.push(format!("number_in({lo}, {hi}) -> {v}"));
                }
            }
            for (lo, hi) in durations {
                if let Ok(d) = duration_in(lo, hi)(&text)
                    && !(lo..=hi).contains(&d.as_secs_f64())
                {
                    wrong.push(format!("duration_in({lo}, {hi}) -> {d:?}"));
                }
            }
            if let Ok(d) = bounded_duration::<60_000>(&text)
                && d > Duration::from_secs(60)
            {
                wrong.push(format!("bounded_duration::<60000> -> {d:?}"));
            }
            wrong
        });
        match outcome {
            Ok(wrong) if wrong.is_empty() => {}
            Ok(wrong) => failures.push(format!("{text:?}: {}", wrong.join(", "))),
            Err(p) => failures.push(format!("{text:?}: panicked: {}", panic_text(&*p))),
        }
    }
    // The whole command line: every numeric argument, random values.
    for numeric in numeric_table() {
        for _ in 0..20 {
            let value = rng.cli_value();
            let mut argv = vec!["agv".to_owned()];
            argv.extend(numeric.with_value(&value));
            match catch_unwind(|| Cli::try_parse_from(&argv).map(|cli| format!("{cli:?}"))) {
                Ok(Ok(debug)) => {
                    accepted += 1;
                    let bad = non_finite_in(&debug);
                    if !bad.is_empty() {
                        failures.push(format!("agv {}: accepted {bad:?}", show(&argv[1..])));
                    }
                }
                Ok(Err(_)) => {}
                Err(p) => failures.push(format!(
                    "agv {}: panicked: {}",
                    show(&argv[1..]),
                    panic_text(&*p)
                )),
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(accepted > 10, "some random values are valid ({accepted})");
    eprintln!("cli properties: {:?}", started.elapsed());
}

/// Every float a scenario holds is finite, and so is every place its
/// obstacles move through.
pub(super) fn scenario_non_finite(s: &Scenario) -> Vec<String> {
    let mut values: Vec<(&str, f64)> = vec![
        ("time_limit_s", s.time_limit_s),
        ("start.x", s.start[0]),
        ("start.y", s.start[1]),
        ("start_heading", s.start_heading_rad),
        ("goal.x", s.goal[0]),
        ("goal.y", s.goal[1]),
        ("cruise_speed", s.cruise_speed),
        ("max_speed", s.max_speed),
        ("goal_tolerance", s.goal_tolerance),
        ("lms_range_noise_m", s.sensors.lms_range_noise_m),
        ("lms_max_range_m", s.sensors.lms_max_range_m),
        ("nav_position_noise_m", s.sensors.nav_position_noise_m),
        ("nav_heading_noise_deg", s.sensors.nav_heading_noise_deg),
        ("encoder_noise", s.sensors.encoder_noise),
    ];
    values.extend(s.bounds.iter().map(|b| ("bounds", *b)));
    values.extend(s.reflectors.iter().flatten().map(|r| ("reflector", *r)));
    let mut owned: Vec<(String, f64)> = Vec::new();
    for (i, o) in s.obstacles.iter().enumerate() {
        owned.extend(
            o.center
                .iter()
                .map(|c| (format!("obstacles[{i}].center"), *c)),
        );
        match o.shape {
            Shape::Box { size, heading_rad } => {
                owned.extend(size.iter().map(|v| (format!("obstacles[{i}].size"), *v)));
                owned.push((format!("obstacles[{i}].heading"), heading_rad));
            }
            Shape::Disc { radius } => owned.push((format!("obstacles[{i}].radius"), radius)),
        }
        for t in [0.0, s.time_limit_s / 2.0, s.time_limit_s, 1e9] {
            let (p, v) = o.state_at(t);
            owned.extend(
                p.iter()
                    .chain(v.iter())
                    .map(|x| (format!("obstacles[{i}] at {t} s"), *x)),
            );
        }
    }
    values
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .chain(owned)
        .filter(|(_, v)| !v.is_finite())
        .map(|(k, v)| format!("{k} = {v}"))
        .collect()
}

/// Mutated and random scenario texts: never a panic (parse, warnings);
/// what parses is finite; what does not names the file and a key.
#[test]
fn scenario_parser_survives_random_mutations() {
    let started = Instant::now();
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    let file = Path::new("fuzz.toml");
    let mut failures = Vec::new();
    let mut accepted = 0;
    for n in 0..2000 {
        let text = if n % 5 == 4 {
            garbage(&mut rng, SCENARIO)
        } else {
            mutate(&mut rng, SCENARIO, false)
        };
        match catch_unwind(AssertUnwindSafe(|| {
            Scenario::from_toml(&text, file).map(|s| {
                let warnings = s.warnings();
                (s, warnings)
            })
        })) {
            Ok(Ok((s, _))) => {
                accepted += 1;
                let bad = scenario_non_finite(&s);
                if !bad.is_empty() {
                    failures.push(format!("accepted {bad:?}\n---\n{text}"));
                }
            }
            Ok(Err(e)) => {
                failures.extend(unnamed(&e.key, &e.to_string(), &format!("{e:?}"), &text))
            }
            Err(p) => failures.push(panicked(&*p, &text)),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n===\n"));
    assert!(accepted > 20, "some mutations are valid ({accepted})");
    eprintln!("scenario properties: {:?}", started.elapsed());
}

/// Mutated and random launch files: never a panic (parse, the run vectors'
/// check); what parses keeps every limit; errors name the file and a key.
#[test]
fn launch_parser_survives_random_mutations() {
    let base = r#"[launch]
clock = "wall"
time_scale = 5.0
shutdown_timeout_ms = 3000

[[service]]
name = "scan-pattern"
run = ["scan-pattern", "--rate-hz", "25", "--uniform-range", "10", "--count", "5"]
backoff_ms = 50
backoff_max_ms = 2000
max_restarts = 5
restart_window_s = 30.0
heartbeat_timeout_ms = 500
cpu = 0

[[service]]
name = "tracker"
run = ["tracker", "--pose-tolerance-ms", "100"]
after = ["scan-pattern"]
restart_window_s = 60
heartbeat_timeout_ms = 1000
"#;
    let started = Instant::now();
    let mut rng = Rng(0x94D0_49BB_1331_11EB);
    let file = Path::new("fuzz.toml");
    let mut failures = Vec::new();
    let (mut parsed, mut checked) = (0, 0);
    for n in 0..2000 {
        let text = if n % 5 == 4 {
            garbage(&mut rng, base)
        } else {
            mutate(&mut rng, base, true)
        };
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            LaunchSpec::from_toml(&text, file).map(|spec| {
                let check = agv::supervisor::launchcheck::check(&spec, file, "fuzz");
                (spec, check)
            })
        }));
        match outcome {
            Ok(Ok((spec, check))) => {
                parsed += 1;
                checked += usize::from(check.is_ok());
                let mut wrong = Vec::new();
                if !(spec.time_scale.is_finite() && (0.01..=100.0).contains(&spec.time_scale)) {
                    wrong.push(format!("time_scale {}", spec.time_scale));
                }
                let (lo, hi) = (Duration::from_millis(100), Duration::from_secs(600));
                if !(lo..=hi).contains(&spec.shutdown_timeout) {
                    wrong.push(format!("shutdown_timeout {:?}", spec.shutdown_timeout));
                }
                for s in &spec.services {
                    let r = &s.restart;
                    if r.backoff.is_zero() || r.backoff > r.backoff_max || r.backoff_max > hi {
                        wrong.push(format!(
                            "{}: backoff {:?}..{:?}",
                            s.name, r.backoff, r.backoff_max
                        ));
                    }
                    if r.window < Duration::from_secs(1)
                        || r.window > Duration::from_secs(86_400)
                        || r.max_restarts > 10_000
                    {
                        wrong.push(format!(
                            "{}: window {:?}, {} restarts",
                            s.name, r.window, r.max_restarts
                        ));
                    }
                    if !(lo..=hi).contains(&s.heartbeat_timeout) {
                        wrong.push(format!("{}: heartbeat {:?}", s.name, s.heartbeat_timeout));
                    }
                    if s.rt_priority.is_some_and(|p| !(1..=99).contains(&p)) {
                        wrong.push(format!("{}: rt_priority {:?}", s.name, s.rt_priority));
                    }
                }
                if !wrong.is_empty() {
                    failures.push(format!("accepted {wrong:?}\n---\n{text}"));
                }
            }
            Ok(Err(e)) => {
                failures.extend(unnamed(&e.key, &e.to_string(), &format!("{e:?}"), &text))
            }
            Err(p) => failures.push(panicked(&*p, &text)),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n===\n"));
    assert!(
        parsed > 20 && checked > 10,
        "some mutations are valid ({parsed} parsed, {checked} checked)"
    );
    eprintln!("launch properties: {:?}", started.elapsed());
}
