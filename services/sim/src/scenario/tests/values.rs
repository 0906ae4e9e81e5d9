//! Values out of range, malformed pairs, absurd headings: each error names
//! the key and the reason.
use super::*;

#[test]
fn pairs_with_the_wrong_number_of_items_name_the_key_and_the_count() {
    let e = err(&minimal("start = [0.0, 0.0]", "start = [-6, 0, 3]", ""));
    assert_eq!(e.key, "agv.start");
    assert!(
        e.to_string()
            .starts_with("t.toml: agv.start: expected [x, y], got 3 values (line 4)"),
        "{e}"
    );
    rejects(
        &minimal("goal = [10.0, 0.0]", "goal = [10.0]", ""),
        "agv.goal",
        "expected [x, y], got 1 value (line 5)",
    );
    rejects(
        &minimal("goal = [10.0, 0.0]", "goal = []", ""),
        "agv.goal",
        "got 0 values",
    );
    rejects(
        &format!("{MINIMAL}{REFLECTORS}[[reflectors]]\nat = [5.0, 9.0, 1.0]\n"),
        "reflectors[4].at",
        "expected [x, y], got 3 values",
    );
    let disc = "[[obstacles]]\nshape = \"disc\"\nradius = 0.3\n";
    rejects(
        &format!("{MINIMAL}{disc}center = [5.0, 5.0]\n{disc}center = [5.0, 5.0, 0.0]\n"),
        "obstacles[1].center",
        "got 3 values",
    );
    rejects(
        &format!("{MINIMAL}{disc}center = [5.0, 5.0]\nvelocity = [0.1, 0.0, 0.0]\n"),
        "obstacles[0].velocity",
        "got 3 values",
    );
    rejects(
        &format!(
            "{MINIMAL}{disc}center = [5.0, 5.0]\nspeed = 1.0\npath = [[5.0, 6.0], [5.0, 7.0, 1.0]]\n"
        ),
        "obstacles[0].path[1]",
        "got 3 values",
    );
    rejects(
        &format!(
            "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 5.0]\nsize = [1.0, 1.0, 1.0]\n"
        ),
        "obstacles[0].size",
        "got 3 values",
    );
    rejects(
        &format!("{MINIMAL}[world]\nbounds = [-40.0, -25.0, 40.0, 25.0, 1.0]\n"),
        "world.bounds",
        "expected [xmin, ymin, xmax, ymax], got 5 values",
    );
    rejects(
        &format!("{MINIMAL}[world]\nbounds = [-40.0, -25.0, 40.0]\n"),
        "world.bounds",
        "got 3 values",
    );
    // The right counts still load.
    let s = parse(&format!(
        "{MINIMAL}{disc}center = [5.0, 5.0]\nspeed = 1.0\npath = [[5.0, 6.0], [5.0, 7.0]]\n[world]\nbounds = [-30.0, -20.0, 30.0, 20.0]\n"
    ))
    .expect("pairs");
    assert_eq!(s.bounds, [-30.0, -20.0, 30.0, 20.0]);
    assert_eq!(s.start, [0.0, 0.0]);
}

#[test]
fn absurd_headings_are_rejected() {
    let heading = |v: &str| {
        minimal(
            "goal = [10.0, 0.0]",
            &format!("goal = [10.0, 0.0]\nstart_heading_deg = {v}"),
            "",
        )
    };
    let reason = "must be finite and within +-1440 deg";
    rejects(&heading("1e12"), "agv.start_heading_deg", reason);
    rejects(&heading("1e12"), "agv.start_heading_deg", "got 1e12");
    rejects(&heading("inf"), "agv.start_heading_deg", reason);
    rejects(&heading("nan"), "agv.start_heading_deg", reason);
    rejects(&heading("-1440.5"), "agv.start_heading_deg", reason);
    let s = parse(&heading("-1440.0")).expect("four turns");
    assert!((s.start_heading_rad + 8.0 * core::f64::consts::PI).abs() < 1e-9);
    let obstacle = |v: &str| {
        format!(
            "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 5.0]\nsize = [1.0, 1.0]\nheading_deg = {v}\n"
        )
    };
    rejects(&obstacle("1e12"), "obstacles[0].heading_deg", reason);
    rejects(&obstacle("-inf"), "obstacles[0].heading_deg", reason);
    parse(&obstacle("1440.0")).expect("four turns");
}

#[test]
fn absurd_numbers_are_rejected_with_their_range() {
    let top = |line: &str| MINIMAL.replace("[agv]\n", &format!("{line}\n[agv]\n"));
    let agv = |line: &str| format!("{MINIMAL}{line}\n");
    let sensors = |line: &str| format!("{MINIMAL}[sensors]\n{line}\n");
    let obstacle = |lines: &str| {
        format!(
            "{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [5.0, 5.0]\nradius = 0.3\n{lines}\n"
        )
    };
    let cases: Vec<(String, &str, &str)> = vec![
        (
            top("time_limit_s = 1e300"),
            "time_limit_s",
            "at most 86400 s (a day), got 1e300",
        ),
        (top("time_limit_s = nan"), "time_limit_s", "positive"),
        (top("seed = -1"), "seed", "zero or positive, got -1"),
        (
            agv("cruise_speed = 1e300\nmax_speed = 1e300"),
            "agv.cruise_speed",
            "at most 10 m/s",
        ),
        (
            agv("max_speed = 11.0"),
            "agv.max_speed",
            "at most 10 m/s, got 11",
        ),
        (
            agv("goal_tolerance = 1e300"),
            "agv.goal_tolerance",
            "at most 10 m",
        ),
        (
            minimal("start = [0.0, 0.0]", "start = [1e300, 0.0]", ""),
            "agv.start",
            "within +-10000 m",
        ),
        (
            minimal("goal = [10.0, 0.0]", "goal = [10.0, nan]", ""),
            "agv.goal",
            "non-finite",
        ),
        (
            sensors("lms_range_noise_m = 1e300"),
            "sensors.lms_range_noise_m",
            "at most 1 m",
        ),
        (
            sensors("nav_position_noise_m = 2.0"),
            "sensors.nav_position_noise_m",
            "at most 1 m",
        ),
        (
            sensors("nav_heading_noise_deg = 1e300"),
            "sensors.nav_heading_noise_deg",
            "at most 10 deg",
        ),
        (
            sensors("encoder_noise = 1e300"),
            "sensors.encoder_noise",
            "at most 1",
        ),
        (
            sensors("lms_range_noise_m = -0.1"),
            "sensors.lms_range_noise_m",
            "zero or positive",
        ),
        (
            sensors("lms_max_range_m = 1e300"),
            "sensors.lms_max_range_m",
            "at most 50 m (the LMS-151's own range)",
        ),
        (
            format!("{MINIMAL}[world]\nbounds = [-1e300, -25.0, 40.0, 25.0]\n"),
            "world.bounds",
            "within +-10000 m",
        ),
        (
            format!("{MINIMAL}{REFLECTORS}[[reflectors]]\nat = [1e300, 0.0]\n"),
            "reflectors[4].at",
            "within +-10000 m",
        ),
        (
            format!(
                "{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [5.0, 5.0]\nradius = 1e300\n"
            ),
            "obstacles[0].radius",
            "at most 10000 m",
        ),
        (
            format!(
                "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 5.0]\nsize = [1e300, 1.0]\n"
            ),
            "obstacles[0].size",
            "at most 10000 m",
        ),
        (
            format!(
                "{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [5e300, 5.0]\nradius = 0.3\n"
            ),
            "obstacles[0].center",
            "within +-10000 m",
        ),
        (
            obstacle("velocity = [1e300, 0.0]"),
            "obstacles[0].velocity",
            "at most 10 m/s",
        ),
        (
            obstacle("path = [[5.0, 6.0]]\nspeed = 1e300"),
            "obstacles[0].speed",
            "at most 10 m/s",
        ),
        (
            obstacle("path = [[5.0, 1e300]]\nspeed = 1.0"),
            "obstacles[0].path[0]",
            "within +-10000 m",
        ),
        (
            obstacle("velocity = [0.0, 1.0]\nstop_s = 1e300"),
            "obstacles[0].stop_s",
            "at most 1e9 s",
        ),
        (
            obstacle("velocity = [0.0, 1.0]\nstart_s = 1e300"),
            "obstacles[0].start_s",
            "at most 1e9 s",
        ),
    ];
    for (text, key, reason) in &cases {
        rejects(text, key, reason);
    }
    // The limits themselves are legal.
    parse(&format!(
        "{}[sensors]\nlms_range_noise_m = 1.0\nnav_heading_noise_deg = 10.0\nencoder_noise = 1.0\nlms_max_range_m = 50.0\n",
        MINIMAL.replace("[agv]\n", "time_limit_s = 86400.0\nseed = 9223372036854775807\n[agv]\n")
            .replace("goal = [10.0, 0.0]\n", "goal = [10.0, 0.0]\nmax_speed = 10.0\ncruise_speed = 10.0\n")
    ))
    .expect("at the limits");
}
