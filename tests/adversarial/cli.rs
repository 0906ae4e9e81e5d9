//! 1. The command line.
#![allow(unused_imports)]
pub(super) use super::cli_values::*;
use super::launch_file::*;
use super::scenario::*;
use super::toml_edit::*;
use super::*;

/// The table covers every numeric argument clap knows, and only those.
#[test]
fn every_numeric_argument_is_in_the_table() {
    let defined = numeric_arguments();
    let covered: BTreeSet<(String, String)> = numeric_table()
        .iter()
        .map(|n| (n.path.to_owned(), n.id.clone()))
        .collect();
    let missing: Vec<_> = defined.difference(&covered).collect();
    let stale: Vec<_> = covered.difference(&defined).collect();
    assert!(
        missing.is_empty(),
        "numeric arguments without bad-value cases: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "table entries that are not numeric arguments: {stale:?}"
    );
    assert!(defined.len() >= 45, "{defined:?}");
}

/// Every numeric and duration option of every command, every bad value:
/// exit 1 naming the option, nothing started.
#[test]
fn bad_numbers_on_the_command_line_are_refused_by_name() {
    let cases: Vec<Case> = numeric_table().iter().flat_map(Numeric::cases).collect();
    assert!(cases.len() > 500, "{} cases", cases.len());
    all_refused("cli-numbers", &cases);
}

/// Unknown commands and options, missing and extra arguments, bad choices:
/// exit 1 (not clap's 2), naming what is wrong.
#[test]
fn usage_errors_are_exit_1_naming_the_input() {
    let scenario = short_scenario();
    let table: Vec<(Vec<&str>, &[&str])> = vec![
        (vec!["frobnicate"], &["frobnicate"]),
        (vec![""], &["unrecognized subcommand"]),
        (vec!["run", "frobnicate"], &["frobnicate"]),
        (vec!["run"], &["usage"]),
        (vec![], &["usage"]),
        (vec!["topics", "--frobnicate"], &["--frobnicate"]),
        (vec!["run", "scan-pattern", "--rate-hzz=5"], &["--rate-hzz"]),
        (vec!["run", "scan-pattern", "--rate-hz"], &["--rate-hz"]),
        (vec!["topics", "extra"], &["extra"]),
        (vec!["run", "world"], &["--scenario"]),
        (vec!["run", "nav200-emulator"], &["--link"]),
        (vec!["goal", "1"], &["<Y>"]),
        (vec!["drive"], &["<SPEED_MPS>"]),
        (vec!["echo"], &["<TOPIC>"]),
        (vec!["hz"], &["<TOPIC>"]),
        (vec!["scenario"], &["<FILE>"]),
        (vec!["record"], &["--output"]),
        (
            vec!["record", "-o", "never.mcap", "--keep-size", "1GB"],
            &["--max-size", "--max-duration"],
        ),
        (
            vec!["record", "--recover", "never.mcap", "--duration", "1s"],
            &["--recover", "--duration"],
        ),
        (vec!["sim"], &["<SCENARIO>"]),
        (vec!["--clock=moon", "topics"], &["--clock", "moon"]),
        (vec!["--clock=", "topics"], &["--clock"]),
        (vec!["drive", "0", "0", "--mode=moon"], &["--mode", "moon"]),
        (vec!["sim", scenario.as_str(), "--seed", "-1"], &["-1"]),
        (vec!["run", "tracker", "--pose-tolerance-ms", "-1"], &["-1"]),
        (vec!["run", "scan-pattern", "--rate-hz", "-1"], &["-1"]),
        (vec!["--domain", "other", "topics"], &["--domain"]),
    ];
    let cases: Vec<Case> = table
        .into_iter()
        .map(|(args, names)| Case::new(strings(&args), names))
        .collect();
    all_refused("cli-usage", &cases);
}

/// `echo` and `hz` on a topic that does not exist: exit 1 naming it, and
/// the domain they opened to look is removed again.
#[test]
fn unknown_topics_are_named() {
    let long = "x".repeat(LONG);
    let topics = [
        "scan/back",
        "",
        "SCAN/FRONT",
        "scan/front/",
        "../../../etc/passwd",
        "heartbeat ",
        "scan/front\u{202e}",
        long.as_str(),
    ];
    let mut cases = Vec::new();
    for cmd in ["echo", "hz"] {
        for topic in topics {
            let named = format!("unknown topic {topic:?}");
            cases.push(Case::new(strings(&[cmd, topic]), &[named.as_str()]));
        }
    }
    all_refused("cli-topics", &cases);
}

/// Runs `agv` without the harness' `--domain`, bounded.
pub(super) fn run_raw(args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut cmd = Command::new(agv_bin());
    cmd.args(args)
        .env_remove("AGV_DOMAIN")
        .env("RUST_LOG", "warn")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd.spawn().expect("spawn agv");
    let stderr = child.stderr.take().expect("stderr");
    let err = std::thread::spawn(move || std::io::read_to_string(stderr).unwrap_or_default());
    let deadline = Instant::now() + WATCHDOG;
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("agv {args:?} did not exit within {WATCHDOG:?}");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    (status.code(), err.join().unwrap_or_default())
}

/// Entries of /dev/shm a domain called `name` would have made.
pub(super) fn shm_entries_for(name: &str) -> Vec<String> {
    let stem: String = name
        .split('/')
        .next()
        .unwrap_or("")
        .chars()
        .take(24)
        .collect();
    if stem.is_empty() {
        return Vec::new();
    }
    let (exact, prefix) = (format!("agv.{stem}"), format!("agv.{stem}."));
    std::fs::read_dir("/dev/shm")
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|f| *f == exact || f.starts_with(&prefix))
        .collect()
}

/// Bad domain names, on the command line and in AGV_DOMAIN: exit 1 naming
/// the name, for tools, services and the launcher, and nothing created.
#[test]
fn bad_domain_names_are_refused_before_anything_is_created() {
    let scratch = Scratch::new("domains");
    let scenario = short_scenario();
    let launch = sim_launch();
    let report = scratch.report();
    let long = "x".repeat(100);
    let names = [
        "",
        "a/b",
        long.as_str(),
        "../etc",
        "a b",
        ".",
        "..",
        "ä",
        "a\u{0}b",
    ];
    let commands: Vec<Vec<&str>> = vec![
        vec!["topics"],
        vec!["status"],
        vec!["echo", "heartbeat", "--count", "1"],
        vec!["clean"],
        vec!["run", "scan-pattern"],
        vec!["drive", "0", "0", "--duration", "0s"],
        vec![
            "launch",
            &launch,
            "--scenario",
            &scenario,
            "--report",
            &report,
        ],
    ];
    let mut failures = Vec::new();
    let mut total = 0;
    for name in names {
        if name.contains('\u{0}') {
            // No process gets a NUL in its arguments; AGV_DOMAIN cannot
            // carry one either. The name is only for the pure check below.
            assert!(agv_shared::domain::Domain::new(name).is_err());
            continue;
        }
        for command in &commands {
            let domain = format!("--domain={name}");
            let mut args = vec![domain.as_str()];
            args.extend(command.iter().copied());
            for (args, env) in [
                (args.clone(), vec![]),
                (command.clone(), vec![("AGV_DOMAIN", name)]),
            ] {
                total += 1;
                let (code, stderr) = run_raw(&args, &env);
                let named = format!("invalid domain name {name:?}");
                let left = shm_entries_for(name);
                if code != Some(1)
                    || !stderr.contains(&named)
                    || stderr.contains("panicked")
                    || !left.is_empty()
                {
                    failures.push(format!(
                        "agv {args:?} with {env:?}: exit {code:?}, left {left:?}\n    stderr: {}",
                        clip(&stderr)
                    ));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {total} cases misbehaved:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// `--help` and `--version` of every command succeed, print and start
/// nothing.
#[test]
fn help_and_version_exit_0() {
    let sut = TestDomain::new("help");
    let mut runs: Vec<Vec<String>> = vec![
        strings(&["--help"]),
        strings(&["-h"]),
        strings(&["--version"]),
        strings(&["-V"]),
        strings(&["help"]),
        strings(&["help", "run", "wheels"]),
    ];
    for path in command_paths() {
        let mut args = path.clone();
        args.push("--help".to_owned());
        runs.push(args);
    }
    assert!(runs.len() > 30, "{} commands", runs.len());
    let mut failures = Vec::new();
    for args in &runs {
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let done = sut.run(&argv);
        if !done.status.success()
            || done.stdout.trim().is_empty()
            || done.stderr.contains("panicked")
        {
            failures.push(format!(
                "agv {}: {}, stdout {:?}, stderr {}",
                show(args),
                done.status,
                clip(&done.stdout),
                clip(&done.stderr)
            ));
        }
        if !sut.leftovers().is_empty() {
            failures.push(format!("agv {}: left {:?}", show(args), sut.leftovers()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    let version = sut.run(&["--version"]);
    assert!(
        version.stdout.contains(env!("CARGO_PKG_VERSION")),
        "{}",
        version.stdout
    );
}
