//! 2. Scenario keys.
#![allow(unused_imports)]
use super::cli::*;
use super::launch_file::*;
use super::toml_edit::*;
use super::*;

/// Every key of format v1, each with a value that passes (launch-short's
/// layout plus a walking person).
pub(super) const SCENARIO: &str = r#"format = 1
name = "adversarial"
description = "every key of format v1"
seed = 31
time_limit_s = 120.0

[agv]
start = [-6.0, 0.0]
goal = [6.0, 0.5]
start_heading_deg = 0.0
cruise_speed = 0.25
max_speed = 0.5
goal_tolerance = 0.25

[sensors]
lms_range_noise_m = 0.01
lms_max_range_m = 20.0
nav_position_noise_m = 0.01
nav_heading_noise_deg = 0.1
encoder_noise = 0.0

[world]
bounds = [-20.0, -12.0, 20.0, 12.0]
walls = false

[[reflectors]]
at = [-12.0, 8.0]
[[reflectors]]
at = [0.0, 8.0]
[[reflectors]]
at = [12.0, 8.0]
[[reflectors]]
at = [-12.0, -8.0]

[[obstacles]]
shape = "box"
center = [-1.0, -0.6]
size = [1.0, 2.0]
heading_deg = 0.0

[[obstacles]]
shape = "disc"
radius = 0.3
center = [3.5, -6.0]
velocity = [0.0, 0.4]
start_s = 10.0
stop_s = 60.0

[[obstacles]]
shape = "disc"
radius = 0.3
center = [8.0, 6.0]
path = [[8.0, -6.0]]
speed = 0.5
loop = true
"#;

/// Non-finite, negative, zero, huge, wrong type, overlong: a positive
/// number with `max` just above its limit.
pub(super) fn positive_toml(above_max: &str) -> Vec<String> {
    toml_values(&[
        "nan", "+nan", "-nan", "inf", "+inf", "-inf", "-1.0", "0.0", "-0.0", "0", "1e300",
        above_max,
    ])
}

/// A number from zero (noise), `above_max` just above its limit.
pub(super) fn zero_up_toml(above_max: &str) -> Vec<String> {
    toml_values(&["nan", "inf", "-inf", "-1.0", "-1e-300", "1e300", above_max])
}

/// An angle, deg.
pub(super) fn heading_toml() -> Vec<String> {
    toml_values(&["nan", "inf", "-inf", "1e300", "-1e300", "1441.0", "-1441.0"])
}

/// A `[x, y]` place.
pub(super) fn position_toml() -> Vec<String> {
    let long = format!("[{}.0, 0.0]", "9".repeat(LONG));
    let mut out = strings(&[
        "[nan, 0.0]",
        "[0.0, inf]",
        "[-inf, 0.0]",
        "[1e300, 0.0]",
        "[0.0, -10001.0]",
        "[1.0, 2.0, 3.0]",
        "[1.0]",
        "[]",
        "[\"a\", \"b\"]",
        "[[1.0, 2.0]]",
        "\"x\"",
        "5.0",
        "{ x = 1.0, y = 2.0 }",
    ]);
    out.push(long);
    out
}

pub(super) fn scenario_cases() -> Vec<KeyCase> {
    let mut cases = Vec::new();
    // Top level.
    cases.extend(key_cases(
        "format",
        &toml_values(&["0", "2", "-1", "1.0", "nan", "99999999999999999999"]),
    ));
    cases.extend(key_cases(
        "name",
        &strings(&["\"\"", "\"   \"", "5", "[]", "nan"]),
    ));
    cases.extend(key_cases("description", &strings(&["5", "[]", "nan"])));
    cases.extend(key_cases(
        "seed",
        &toml_values(&[
            "-1",
            "1e300",
            "1.5",
            "nan",
            "inf",
            "99999999999999999999",
            "-9223372036854775808",
        ]),
    ));
    cases.extend(key_cases("time_limit_s", &positive_toml("86401.0")));
    // [agv]
    for key in ["agv.start", "agv.goal"] {
        cases.extend(key_cases(key, &position_toml()));
    }
    cases.extend(key_cases("agv.start_heading_deg", &heading_toml()));
    cases.extend(key_cases("agv.cruise_speed", &positive_toml("0.6")));
    cases.extend(key_cases("agv.max_speed", &positive_toml("10.5")));
    cases.extend(key_cases("agv.goal_tolerance", &positive_toml("10.5")));
    // [sensors]
    cases.extend(key_cases("sensors.lms_range_noise_m", &zero_up_toml("1.5")));
    cases.extend(key_cases("sensors.lms_max_range_m", &positive_toml("50.5")));
    cases.extend(key_cases(
        "sensors.nav_position_noise_m",
        &zero_up_toml("1.5"),
    ));
    cases.extend(key_cases(
        "sensors.nav_heading_noise_deg",
        &zero_up_toml("10.5"),
    ));
    cases.extend(key_cases("sensors.encoder_noise", &zero_up_toml("1.5")));
    // [world]
    cases.extend(key_cases(
        "world.bounds",
        &toml_values(&[
            "[nan, -12.0, 20.0, 12.0]",
            "[-20.0, -12.0, inf, 12.0]",
            "[-inf, -12.0, 20.0, 12.0]",
            "[-1e300, -12.0, 20.0, 12.0]",
            "[-20.0, -12.0, 20.0]",
            "[-20.0, -12.0, 20.0, 12.0, 5.0]",
            "[20.0, -12.0, -20.0, 12.0]",
            "[0.0, 0.0, 0.0, 0.0]",
        ]),
    ));
    cases.extend(key_cases(
        "world.walls",
        &strings(&["\"x\"", "1", "nan", "[]"]),
    ));
    // [[reflectors]]
    cases.extend(key_cases("reflectors[0].at", &position_toml()));
    cases.push(case(
        Edit::Set("reflectors[1].at", "[-12.0, 8.0]".into()),
        &["reflectors[1].at: ", "same place"],
    ));
    cases.push(case(
        Edit::Whole(
            SCENARIO
                .split("[[reflectors]]")
                .next()
                .map(|head| format!("reflectors = []\n{head}"))
                .unwrap_or_default(),
        ),
        &["reflectors: ", "empty"],
    ));
    let collinear = "[[reflectors]]\nat = [-12.0, 8.0]\n[[reflectors]]\nat = [0.0, 8.0]\n[[reflectors]]\nat = [12.0, 8.0]\n";
    cases.push(case(
        Edit::Whole(
            SCENARIO
                .split("[[reflectors]]")
                .next()
                .map(|head| format!("{head}{collinear}"))
                .unwrap_or_default(),
        ),
        &["reflectors: ", "collinear"],
    ));
    // [[obstacles]]: a box, a disc with a velocity, a disc with a path.
    cases.extend(key_cases(
        "obstacles[0].shape",
        &strings(&["\"moon\"", "\"\"", "\"BOX\"", "5", "[]"]),
    ));
    cases.extend(key_cases("obstacles[0].center", &position_toml()));
    cases.extend(key_cases(
        "obstacles[0].size",
        &toml_values(&[
            "[0.0, 1.0]",
            "[-1.0, 1.0]",
            "[nan, 1.0]",
            "[1.0, inf]",
            "[1e300, 1.0]",
            "[1.0]",
            "[1.0, 2.0, 3.0]",
        ]),
    ));
    cases.extend(key_cases("obstacles[0].heading_deg", &heading_toml()));
    cases.extend(key_cases("obstacles[1].radius", &positive_toml("10001.0")));
    cases.extend(key_cases(
        "obstacles[1].velocity",
        &toml_values(&[
            "[nan, 0.0]",
            "[0.0, inf]",
            "[-inf, 0.0]",
            "[1e300, 0.0]",
            "[10.5, 0.0]",
            "[1.0, 2.0, 3.0]",
            "[1.0]",
        ]),
    ));
    cases.extend(key_cases(
        "obstacles[1].start_s",
        &toml_values(&["nan", "inf", "-inf", "-1.0", "1e300"]),
    ));
    // After stop_s: either may be the mistake; the error names both.
    cases.push(case(
        Edit::Set("obstacles[1].start_s", "70.0".into()),
        &["obstacles[1].", "start_s 70 and stop_s 60"],
    ));
    cases.extend(key_cases(
        "obstacles[1].stop_s",
        &toml_values(&["nan", "inf", "-inf", "-1.0", "1e300", "5.0"]),
    ));
    cases.extend(key_cases(
        "obstacles[2].path",
        &strings(&["[]", "\"x\"", "[1.0, 2.0]", "[[1.0, 2.0], 3.0]"]),
    ));
    for path in [
        "[[nan, 0.0]]",
        "[[0.0, inf]]",
        "[[1e300, 0.0]]",
        "[[1.0, 2.0, 3.0]]",
        "[[1.0]]",
        "[[]]",
    ] {
        cases.push(case(
            Edit::Set("obstacles[2].path", path.into()),
            &["obstacles[2].path[0]: "],
        ));
    }
    cases.extend(key_cases("obstacles[2].speed", &positive_toml("10.5")));
    cases.extend(key_cases(
        "obstacles[2].loop",
        &strings(&["\"x\"", "1", "nan"]),
    ));
    // Keys that do not belong together, or are missing.
    cases.push(case(
        Edit::Set("obstacles[0].radius", "0.3".into()),
        &["obstacles[0].radius: "],
    ));
    cases.push(case(
        Edit::Set("obstacles[1].size", "[1.0, 1.0]".into()),
        &["obstacles[1].size: "],
    ));
    cases.push(case(
        Edit::Set("obstacles[1].path", "[[0.0, 0.0]]".into()),
        &["obstacles[1].path: "],
    ));
    cases.push(case(
        Edit::Set("obstacles[1].speed", "0.5".into()),
        &["obstacles[1].speed: "],
    ));
    cases.push(case(
        Edit::Remove("obstacles[2].speed"),
        &["obstacles[2].speed: "],
    ));
    cases.push(case(
        Edit::Remove("obstacles[0].size"),
        &["obstacles[0].size: "],
    ));
    cases.push(case(
        Edit::Remove("obstacles[1].radius"),
        &["obstacles[1].radius: "],
    ));
    cases.push(case(Edit::Remove("obstacles[0].shape"), &["`shape`"]));
    cases.push(case(Edit::Remove("obstacles[0].center"), &["`center`"]));
    cases.push(case(Edit::Remove("format"), &["format: "]));
    cases.push(case(Edit::Remove("name"), &["name: "]));
    cases.push(case(Edit::Remove("agv.start"), &["agv.start: "]));
    cases.push(case(Edit::Remove("agv.goal"), &["agv.goal: "]));
    cases.push(case(Edit::Remove("reflectors[0].at"), &["`at`"]));
    cases.push(case(
        Edit::Whole(
            SCENARIO
                .replace("[agv]", "[agv_]")
                .replace("start = ", "# "),
        ),
        &["agv_"],
    ));
    // Places: start in the box, goal out of the hall.
    cases.push(case(
        Edit::Set("agv.start", "[-1.0, -0.6]".into()),
        &["agv.start: ", "inside obstacles[0]"],
    ));
    cases.push(case(
        Edit::Set("agv.goal", "[30.0, 0.0]".into()),
        &["agv.goal: ", "outside world.bounds"],
    ));
    cases.push(case(
        Edit::Set("agv.cruise_speed", "0.6".into()),
        &["agv.cruise_speed: ", "above max_speed"],
    ));
    // Typos: deny_unknown_fields names them.
    for (key, typo, named) in [
        ("time_limit_s", "time_limit", "time_limit: "),
        ("agv.cruise_speed", "cruise_sped", "agv.cruise_sped: "),
        (
            "sensors.encoder_noise",
            "encoder_nois",
            "sensors.encoder_nois: ",
        ),
        ("world.walls", "wall", "world.wall: "),
        ("reflectors[0].at", "att", "reflectors[0].att: "),
        ("obstacles[0].size", "sise", "obstacles[0].sise: "),
        ("obstacles[2].loop", "looped", "obstacles[2].looped: "),
    ] {
        cases.push(case(Edit::Rename(key, typo), &[named]));
    }
    cases.push(case(
        Edit::Append("[sensor]\nlms_range_noise_m = 0.01".into()),
        &["sensor: "],
    ));
    cases.push(case(
        Edit::Append(format!("{} = 1", "k".repeat(LONG))),
        &["unknown field"],
    ));
    cases
}

/// The base scenario is valid, so each case fails for its one edit.
#[test]
fn the_adversarial_scenario_base_is_valid() {
    let s = Scenario::from_toml(SCENARIO, Path::new("base.toml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.obstacles.len(), 3);
    assert!(matches!(s.obstacles[2].motion, Motion::Path { .. }));
    let scratch = Scratch::new("scenario-base");
    let file = scratch.file(SCENARIO);
    let sut = TestDomain::new("scenario-base");
    let done = sut.run(&["scenario", &file]);
    assert!(done.status.success(), "{}", done.stderr);
    assert!(sut.leftovers().is_empty());
    // Every edit of the table changes the text.
    for c in scenario_cases() {
        assert_ne!(edit(SCENARIO, &c.edit), SCENARIO, "{:?}", c.names);
    }
}

/// Every scenario key, every bad value: `agv scenario FILE` exits 1 naming
/// the key.
#[test]
fn bad_scenario_keys_are_refused_by_name() {
    let scratch = Scratch::new("scenario-keys");
    let cases: Vec<Case> = scenario_cases()
        .iter()
        .map(|c| {
            let file = scratch.file(edit(SCENARIO, &c.edit));
            let names: Vec<&str> = c.names.iter().map(String::as_str).collect();
            Case::new(strings(&["scenario", &file]), &names).about(&c.edit)
        })
        .collect();
    assert!(cases.len() > 250, "{} cases", cases.len());
    all_refused("scenario-keys", &cases);
}

/// A few bad scenarios through everything that reads one: the reference
/// simulation, the launcher (before it starts any service), the world and
/// the planner services.
#[test]
fn bad_scenarios_stop_sim_launch_world_and_planner_before_anything_starts() {
    let scratch = Scratch::new("scenario-users");
    let launch = sim_launch();
    let report = scratch.report();
    let picked: Vec<(Edit, &str)> = vec![
        (Edit::Set("agv.start", "[nan, 0.0]".into()), "agv.start: "),
        (
            Edit::Set("agv.goal", "[1.0, 2.0, 3.0]".into()),
            "agv.goal: ",
        ),
        (
            Edit::Set("agv.cruise_speed", "inf".into()),
            "agv.cruise_speed: ",
        ),
        (Edit::Set("time_limit_s", "1e300".into()), "time_limit_s: "),
        (Edit::Set("time_limit_s", "\"x\"".into()), "time_limit_s: "),
        (Edit::Set("seed", "-1".into()), "seed: "),
        (
            Edit::Set("world.bounds", "[1.0, 2.0]".into()),
            "world.bounds: ",
        ),
        (
            Edit::Set("obstacles[0].size", "[1e300, 1.0]".into()),
            "obstacles[0].size: ",
        ),
        (
            Edit::Set("reflectors[0].at", "[-inf, 8.0]".into()),
            "reflectors[0].at: ",
        ),
        (
            Edit::Set("sensors.encoder_noise", "nan".into()),
            "sensors.encoder_noise: ",
        ),
        (Edit::Rename("agv.max_speed", "max_sped"), "agv.max_sped: "),
    ];
    let mut cases = Vec::new();
    for (e, named) in &picked {
        let file = scratch.file(edit(SCENARIO, e));
        let runs: Vec<Vec<&str>> = vec![
            vec!["sim", &file],
            vec!["sim", &file, "--quiet", "--seed", "7"],
            vec!["launch", &launch, "--scenario", &file, "--report", &report],
            vec![
                "--clock",
                "sim",
                "launch",
                &launch,
                "--scenario",
                &file,
                "--report",
                &report,
            ],
            vec!["run", "world", "--scenario", &file],
            vec!["run", "planner", "--scenario", &file],
        ];
        for args in runs {
            cases.push(Case::new(strings(&args), &[named, file.as_str()]).about(e));
        }
    }
    all_refused("scenario-users", &cases);
    assert!(!Path::new(&report).exists(), "no run report: nothing ran");
}

/// A scenario file that is missing, a directory, empty, not UTF-8 or not
/// TOML: exit 1 naming the path, for every command that reads one.
#[test]
fn unreadable_scenario_files_are_named() {
    let scratch = Scratch::new("scenario-files");
    let launch = sim_launch();
    let report = scratch.report();
    let files = vec![
        scratch.missing(),
        scratch.dir(),
        scratch.file(""),
        scratch.file(b"\xff\xfe\x00\x80format = 1\n"),
        scratch.file("this is = = not toml ["),
        scratch.file("format = 1\nname = \"a\"\n[agv\nstart = [0.0, 0.0]\n"),
        scratch.file("\u{feff}\u{0}\u{0}"),
        scratch.file("x".repeat(LONG)),
        "/dev/null".to_owned(),
    ];
    let mut cases = Vec::new();
    for file in &files {
        let runs: Vec<Vec<&str>> = vec![
            vec!["scenario", file],
            vec!["sim", file],
            vec!["launch", &launch, "--scenario", file, "--report", &report],
            vec!["run", "world", "--scenario", file],
            vec!["run", "planner", "--scenario", file],
        ];
        for args in runs {
            cases.push(Case::new(strings(&args), &[file.as_str()]));
        }
    }
    all_refused("scenario-files", &cases);
}
