//! 3. Launch-file keys.
#![allow(unused_imports)]
use super::cli::*;
use super::scenario::*;
use super::toml_edit::*;
use super::*;

/// Every key of a launch file with a value that passes.
pub(super) const LAUNCH: &str = r#"[launch]
clock = "wall"
time_scale = 1.0
shutdown_timeout_ms = 3000

[[service]]
name = "scan-pattern"
run = ["scan-pattern", "--rate-hz", "25"]
restart = "on-failure"
backoff_ms = 50
backoff_max_ms = 2000
max_restarts = 5
restart_window_s = 30.0
heartbeat_timeout_ms = 500
critical = true
"#;

/// Two services, for duplicates and cycles.
pub(super) fn two_services(
    first_after: &str,
    second_name: &str,
    second_run: &str,
    second_after: &str,
) -> String {
    format!(
        "[launch]\nclock = \"wall\"\n\n[[service]]\nname = \"scan-pattern\"\nrun = [\"scan-pattern\"]\nafter = {first_after}\n\n[[service]]\nname = \"{second_name}\"\nrun = {second_run}\nafter = {second_after}\n"
    )
}

pub(super) fn launch_cases() -> Vec<KeyCase> {
    let mut cases = Vec::new();
    cases.extend(key_cases(
        "launch.clock",
        &strings(&["\"moon\"", "\"\"", "\"WALL\"", "\"sim \"", "5", "[]", "nan"]),
    ));
    cases.extend(key_cases(
        "launch.time_scale",
        &toml_values(&[
            "nan", "inf", "-inf", "0.0", "0", "-1.0", "1e300", "1e-300", "0.001", "101.0",
        ]),
    ));
    cases.extend(key_cases(
        "launch.shutdown_timeout_ms",
        &toml_values(&[
            "0",
            "99",
            "600001",
            "18446744073709551615",
            "9223372036854775807",
            "-1",
            "1.5",
            "nan",
        ]),
    ));
    cases.extend(key_cases("launch.scenario", &strings(&["5", "[]", "true"])));
    let missing = never_written("no-such-scenario.toml");
    cases.push(case(
        Edit::Set("launch.scenario", format!("{missing:?}")),
        &[missing.as_str()],
    ));
    cases.push(case(
        Edit::Rename("launch.clock", "clok"),
        &["launch.clok: "],
    ));
    cases.push(case(
        Edit::Append("[lunch]\nclock = \"wall\"".into()),
        &["lunch"],
    ));
    // service.name
    let long_name = format!("\"{}\"", "x".repeat(100));
    let name_33 = format!("\"{}\"", "x".repeat(33));
    cases.extend(key_cases(
        "service[0].name",
        &strings(&[
            "\"\"",
            "\"a b\"",
            &long_name,
            &name_33,
            "\"ä\"",
            "\"a/b\"",
            "\"scan.pattern\"",
            "5",
            "[]",
        ]),
    ));
    cases.push(case(Edit::Remove("service[0].name"), &["`name`"]));
    cases.push(case(
        Edit::Whole(two_services(
            "[]",
            "scan-pattern",
            "[\"scan-pattern\"]",
            "[]",
        )),
        &["service[1].name: ", "twice"],
    ));
    // service.run
    cases.extend(key_cases(
        "service[0].run",
        &strings(&["[]", "\"scan-pattern\"", "[5]", "[[]]", "5"]),
    ));
    cases.push(case(Edit::Remove("service[0].run"), &["`run`"]));
    let run_case = |run: &str, names: &[&str]| {
        let mut n = vec!["service \"scan-pattern\": run"];
        n.extend_from_slice(names);
        case(Edit::Set("service[0].run", run.into()), &n)
    };
    cases.push(run_case("[\"no-such-service\"]", &["no-such-service"]));
    cases.push(run_case("[\"\"]", &["unrecognized subcommand"]));
    cases.push(run_case("[\"topics\"]", &["topics"]));
    cases.push(run_case("[\"scan-pattern\", \"--typo\"]", &["--typo"]));
    // Global options after the service would override the launcher's: the
    // service would beat in another domain or on another clock.
    let escape = escape_domain();
    cases.push(run_case(
        &format!("[\"scan-pattern\", \"--domain\", \"{escape}\"]"),
        &["--domain"],
    ));
    cases.push(run_case(
        &format!("[\"scan-pattern\", \"--domain={escape}\"]"),
        &["--domain"],
    ));
    cases.push(run_case(
        "[\"scan-pattern\", \"--clock\", \"sim\"]",
        &["--clock"],
    ));
    cases.push(run_case(
        "[\"scan-pattern\", \"--clock=wall\", \"--clock=sim\"]",
        &["--clock"],
    ));
    cases.push(run_case(
        &format!("[\"scan-pattern\", \"{}\"]", "x".repeat(LONG)),
        &["unexpected argument"],
    ));
    for value in ["1e-300", "1e300", "NaN", "inf", "-1", "0", "", "abc"] {
        cases.push(run_case(
            &format!("[\"scan-pattern\", \"--rate-hz={value}\"]"),
            &["--rate-hz", &format!("'{value}'")],
        ));
    }
    cases.push(run_case(
        "[\"scan-pattern\", \"--rate-hz\", \"1e-300\"]",
        &["--rate-hz", "1e-300"],
    ));
    cases.push(run_case(
        "[\"scan-pattern\", \"--uniform-range\", \"nan\"]",
        &["--uniform-range", "nan"],
    ));
    cases.push(case(
        Edit::Set(
            "service[0].run",
            "[\"scan-pattern\", \"--rate-hz\", \"{nope}\"]".into(),
        ),
        &["service.scan-pattern.run", "{nope}"],
    ));
    cases.push(case(
        Edit::Set(
            "service[0].run",
            "[\"scan-pattern\", \"--rate-hz\", \"{time_scale\"]".into(),
        ),
        &["service.scan-pattern.run", "unclosed"],
    ));
    cases.push(case(
        Edit::Set(
            "service[0].run",
            "[\"scan-pattern\", \"--uniform-range\", \"{scenario}\"]".into(),
        ),
        &["service.scan-pattern.run", "{scenario} has no value"],
    ));
    cases.push(case(
        Edit::Whole(LAUNCH.replace(
            "name = \"scan-pattern\"\nrun = [\"scan-pattern\", \"--rate-hz\", \"25\"]",
            "name = \"lms151-emulator\"\nrun = [\"lms151-emulator\"]",
        )),
        &["service \"lms151-emulator\": run", "cannot be supervised"],
    ));
    // The name must be the heartbeat's.
    cases.push(case(
        Edit::Set("service[0].name", "\"scanner\"".into()),
        &["service \"scanner\": name", "\"scan-pattern\""],
    ));
    cases.push(case(
        Edit::Set("service[0].name", "\"tracker\"".into()),
        &["service \"tracker\": name", "\"scan-pattern\""],
    ));
    // after
    cases.extend(key_cases(
        "service[0].after",
        &strings(&["\"scan-pattern\"", "[5]", "5"]),
    ));
    cases.push(case(
        Edit::Set("service[0].after", "[\"ghost\"]".into()),
        &["service[0].after: ", "ghost"],
    ));
    cases.push(case(
        Edit::Set("service[0].after", "[\"scan-pattern\"]".into()),
        &["service[0].after: ", "itself"],
    ));
    cases.push(case(
        Edit::Whole(two_services(
            "[\"tracker\"]",
            "tracker",
            "[\"tracker\"]",
            "[\"scan-pattern\"]",
        )),
        &["service: ", "cycle"],
    ));
    // restart and its rules
    cases.extend(key_cases(
        "service[0].restart",
        &strings(&["\"sometimes\"", "\"\"", "\"ALWAYS\"", "5", "true"]),
    ));
    cases.extend(key_cases(
        "service[0].backoff_ms",
        &toml_values(&["0", "-1", "18446744073709551615", "1.5", "nan"]),
    ));
    cases.push(case(
        Edit::Set("service[0].backoff_ms", "2001".into()),
        &["service[0].backoff_max_ms: ", "backoff_ms (2001)"],
    ));
    cases.extend(key_cases(
        "service[0].backoff_max_ms",
        &toml_values(&[
            "10",
            "49",
            "0",
            "600001",
            "18446744073709551615",
            "-1",
            "nan",
        ]),
    ));
    cases.extend(key_cases(
        "service[0].max_restarts",
        &toml_values(&[
            "10001",
            "18446744073709551615",
            "9223372036854775807",
            "-1",
            "1.5",
            "nan",
        ]),
    ));
    cases.extend(key_cases(
        "service[0].restart_window_s",
        &toml_values(&[
            "nan", "inf", "-inf", "0.0", "0", "-1.0", "1e300", "1e-300", "0.5", "86401.0",
        ]),
    ));
    cases.extend(key_cases(
        "service[0].heartbeat_timeout_ms",
        &toml_values(&["0", "99", "600001", "18446744073709551615", "-1", "nan"]),
    ));
    cases.extend(key_cases(
        "service[0].critical",
        &strings(&["\"yes\"", "1", "nan"]),
    ));
    cases.extend(key_cases(
        "service[0].rt_priority",
        &toml_values(&["0", "100", "255", "1000", "-1", "nan"]),
    ));
    cases.extend(key_cases(
        "service[0].cpu",
        &toml_values(&["9999", "18446744073709551615", "-1", "nan"]),
    ));
    // Typos.
    cases.push(case(
        Edit::Rename("service[0].restart", "restrat"),
        &["service[0].restrat: "],
    ));
    cases.push(case(
        Edit::Rename("service[0].backoff_ms", "backof_ms"),
        &["service[0].backof_ms: "],
    ));
    cases.push(case(
        Edit::Append("[[services]]\nname = \"x\"".into()),
        &["services"],
    ));
    cases
}

/// The domain a run vector tries to move its service to.
pub(super) fn escape_domain() -> String {
    format!("esc{}", std::process::id())
}

/// The base launch file is valid, its run vector included.
#[test]
fn the_adversarial_launch_base_is_valid() {
    let path = Path::new("base.toml");
    let spec = LaunchSpec::from_toml(LAUNCH, path).unwrap_or_else(|e| panic!("{e}"));
    agv::supervisor::launchcheck::check(&spec, path, "adv").unwrap_or_else(|e| panic!("{e}"));
    for c in launch_cases() {
        assert_ne!(edit(LAUNCH, &c.edit), LAUNCH, "{:?}", c.names);
    }
}

/// Every launch-file key, every bad value: `agv launch FILE` exits 1 naming
/// the key, fast, having started nothing and left nothing behind.
#[test]
fn bad_launch_file_keys_are_refused_by_name() {
    let scratch = Scratch::new("launch-keys");
    let report = scratch.report();
    let mut cases: Vec<Case> = launch_cases()
        .iter()
        .map(|c| {
            let file = scratch.file(edit(LAUNCH, &c.edit));
            let names: Vec<&str> = c.names.iter().map(String::as_str).collect();
            Case::new(strings(&["launch", &file, "--report", &report]), &names).about(&c.edit)
        })
        .collect();
    assert!(cases.len() > 150, "{} cases", cases.len());
    // The same checks with a recorder added (`--record`) and on the
    // simulated clock.
    let mcap = never_written("launch.mcap");
    for (e, named) in [
        (
            Edit::Set("service[0].backoff_ms", "0".into()),
            "service[0].backoff_ms: ",
        ),
        (
            Edit::Set("service[0].name", "\"scanner\"".into()),
            "service \"scanner\": name",
        ),
        (
            Edit::Set(
                "service[0].run",
                "[\"scan-pattern\", \"--rate-hz\", \"1e-300\"]".into(),
            ),
            "--rate-hz",
        ),
    ] {
        let file = scratch.file(edit(LAUNCH, &e));
        cases.push(
            Case::new(
                strings(&["launch", &file, "--report", &report, "--record", &mcap]),
                &[named],
            )
            .about(&e),
        );
        cases.push(
            Case::new(
                strings(&["--clock", "sim", "launch", &file, "--report", &report]),
                &[named],
            )
            .about(&e),
        );
    }
    all_refused("launch-keys", &cases);
    assert!(!Path::new(&mcap).exists(), "no recording: nothing ran");
    let escaped = agv_shared::domain::Domain::new(&escape_domain()).expect("domain");
    let left = escaped.leftovers();
    let _ = escaped.clean(true);
    assert!(left.is_empty(), "a service ran in another domain: {left:?}");
}

/// A launch file that is missing, a directory, empty, not UTF-8 or not
/// TOML: exit 1 naming it.
#[test]
fn unreadable_launch_files_are_named() {
    let scratch = Scratch::new("launch-files");
    let report = scratch.report();
    let files = [
        scratch.missing(),
        scratch.dir(),
        scratch.file(""),
        scratch.file(b"\xff\xfe\x00\x80[launch]\n"),
        scratch.file("[[service]\nname = "),
        scratch.file("x".repeat(LONG)),
        "/dev/null".to_owned(),
    ];
    let cases: Vec<Case> = files
        .iter()
        .map(|f| Case::new(strings(&["launch", f, "--report", &report]), &[f.as_str()]))
        .collect();
    all_refused("launch-files", &cases);
}

/// Values at the edge of what is allowed parse (in process: nothing runs),
/// so the tables above refuse for the right reason.
#[test]
fn values_at_the_edges_parse() {
    let parses = |args: &[&str]| {
        let mut argv = vec!["agv"];
        argv.extend_from_slice(args);
        Cli::try_parse_from(&argv).unwrap_or_else(|e| panic!("agv {args:?}: {e}"))
    };
    // Finite however absurd: the wheel loop must refuse it, not the parser.
    parses(&["drive", "0.2", "1e41"]);
    parses(&["drive", "-0.2", "-1e300"]);
    parses(&["goal", "-1e300", "1e300"]);
    let cli = parses(&[
        "run",
        "nav200-emulator",
        "--link",
        "/nonexistent/link",
        "--reflectors=10,0;0,10;-10,0",
    ]);
    match cli.command {
        agv::cli::Command::Run {
            service: agv::cli::RunService::Nav200Emulator(a),
        } => assert_eq!(a.reflectors.map(|r| r.len()), Some(3)),
        other => panic!("{other:?}"),
    }
    for ok in ["1", "1000"] {
        parses(&["run", "tracker", "--pose-tolerance-ms", ok]);
    }
    parses(&["run", "scan-pattern", "--rate-hz=0.1", "--uniform-range=80"]);
    parses(&["run", "sim-clock", "--tick=1ms", "--time-scale=100"]);
    parses(&[
        "run",
        "wheels",
        "--rt-priority=99",
        "--max-command-validity=2s",
    ]);
    parses(&["stop", "--wait=60s"]);
    parses(&["echo", "heartbeat", "--timeout=1e7s"]);
    let path = Path::new("edge.toml");
    for (key, value) in [
        ("service[0].restart_window_s", "1.0"),
        ("service[0].restart_window_s", "86400"),
        ("service[0].backoff_ms", "2000"),
        ("service[0].heartbeat_timeout_ms", "100"),
        ("service[0].rt_priority", "99"),
    ] {
        let text = edit(LAUNCH, &Edit::Set(key, value.into()));
        LaunchSpec::from_toml(&text, path).unwrap_or_else(|e| panic!("{key} = {value}: {e}"));
    }
}
