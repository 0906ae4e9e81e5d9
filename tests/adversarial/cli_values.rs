//! The command line's numeric arguments: the bad values each kind of
//! argument must refuse, and the table of every numeric argument.
#![allow(unused_imports)]
use super::launch_file::*;
use super::scenario::*;
use super::toml_edit::*;
use super::*;

pub(super) fn long_number() -> String {
    "9".repeat(LONG)
}

pub(super) fn long_text() -> String {
    "x".repeat(LONG)
}

/// `values`, `extra` and the two overlong values.
pub(super) fn with_long(values: &[&str], extra: &[&str]) -> Vec<String> {
    let mut out = strings(values);
    out.extend(strings(extra));
    out.push(long_number());
    out.push(long_text());
    out
}

/// A number with a positive minimum (`number_in(lo > 0, hi)`).
pub(super) fn real_positive(extra: &[&str]) -> Vec<String> {
    with_long(
        &[
            "NaN", "nan", "inf", "-inf", "-1", "0", "1e300", "1e-300", "abc", "",
        ],
        extra,
    )
}

/// A number from 0 (`number_in(0, hi)`): 0 and 1e-300 are valid.
pub(super) fn real_from_zero(extra: &[&str]) -> Vec<String> {
    with_long(&["NaN", "inf", "-inf", "-1", "1e300", "abc", ""], extra)
}

/// A finite number of any size (positional X, Y, speed, heading).
pub(super) fn real_finite() -> Vec<String> {
    with_long(
        &[
            "NaN", "nan", "inf", "-inf", "+inf", "infinity", "1e400", "-1e400", "abc", "",
        ],
        &[],
    )
}

/// A duration with a positive minimum.
pub(super) fn duration_positive(extra: &[&str]) -> Vec<String> {
    with_long(
        &[
            "NaN", "inf", "-inf", "-1", "-1s", "0", "0ms", "1e300s", "1e-300", "1e-300s", "abc",
            "", "1w",
        ],
        extra,
    )
}

/// A duration from 0 up to a limit.
pub(super) fn duration_from_zero(extra: &[&str]) -> Vec<String> {
    with_long(
        &[
            "NaN", "inf", "-inf", "-1", "-1ms", "1e300s", "abc", "", "1w",
        ],
        extra,
    )
}

/// A duration of any length up to `MAX_DURATION_S` (0 is valid).
pub(super) fn duration_any() -> Vec<String> {
    with_long(
        &[
            "NaN", "inf", "-inf", "-1", "-1s", "1e300s", "1e8s", "1e7m", "200d", "abc", "", "1w",
        ],
        &[],
    )
}

/// A size in bytes (`size_at_least`); `extra` are the too-small ones.
pub(super) fn size(extra: &[&str]) -> Vec<String> {
    with_long(
        &[
            "NaN", "inf", "-inf", "-1", "-1MB", "1e300", "2PB", "abc", "", "MB", "1ZB", "0x10",
        ],
        extra,
    )
}

/// An unsigned integer; `extra` are the too-small or too-large ones.
pub(super) fn integer(extra: &[&str]) -> Vec<String> {
    with_long(
        &[
            "-1",
            "1.5",
            "NaN",
            "inf",
            "1e300",
            "abc",
            "",
            "18446744073709551616",
        ],
        extra,
    )
}

/// X,Y,HEADING_DEG.
pub(super) fn pose() -> Vec<String> {
    let mut out = with_long(
        &[
            "NaN,0,0",
            "nan,0,0",
            "0,inf,0",
            "0,0,-inf",
            "1e400,0,0",
            "1,2",
            "1,2,3,4",
            "1,,2",
            "abc",
            "",
            ",,",
        ],
        &[],
    );
    out.push("1,".repeat(LONG / 2));
    out
}

/// X,Y.
pub(super) fn xy() -> Vec<String> {
    with_long(
        &[
            "nan,0", "0,inf", "-inf,0", "1e400,0", "1", "1,2,3", "1,2;3,4", "abc", "", ";",
        ],
        &[],
    )
}

/// X,Y;X,Y;...
pub(super) fn points() -> Vec<String> {
    with_long(
        &[
            "nan,0",
            "1,inf",
            "1,2,3",
            "1,2;nan,3",
            "1,2;3",
            "abc",
            "",
            ";",
            " ; ; ",
        ],
        &[],
    )
}

/// One numeric argument of one command.
pub(super) struct Numeric {
    /// The command path, as clap names it (`run scan-pattern`).
    pub(super) path: &'static str,
    /// The argument's clap id.
    pub(super) id: String,
    /// The command line with `{}` for the value.
    pub(super) template: Vec<String>,
    /// What the error must name: the option, or a positional's value name.
    pub(super) names: String,
    /// Bad values only.
    pub(super) bad: Vec<String>,
}

impl Numeric {
    pub(super) fn cases(&self) -> Vec<Case> {
        self.bad
            .iter()
            .map(|v| Case::new(self.with_value(v), &[self.names.as_str()]))
            .collect()
    }

    pub(super) fn with_value(&self, value: &str) -> Vec<String> {
        self.template
            .iter()
            .map(|a| a.replace("{}", value))
            .collect()
    }
}

/// `--long=VALUE` of `path` (its clap id: `long` with `_` for `-`).
pub(super) fn option(path: &'static str, long: &str, bad: Vec<String>) -> Numeric {
    option_after(path, &[], long, bad)
}

/// [`option`] after the arguments `path` requires.
pub(super) fn option_after(
    path: &'static str,
    before: &[&str],
    long: &str,
    bad: Vec<String>,
) -> Numeric {
    let mut template: Vec<String> = path.split(' ').map(str::to_owned).collect();
    template.extend(strings(before));
    template.push(format!("--{long}={{}}"));
    Numeric {
        path,
        id: long.replace('-', "_"),
        template,
        names: format!("--{long}"),
        bad,
    }
}

/// A positional of `path`: `args` with `{}` where it goes.
pub(super) fn positional(
    path: &'static str,
    id: &'static str,
    args: &[&str],
    value_name: &str,
    bad: Vec<String>,
) -> Numeric {
    Numeric {
        path,
        id: id.to_owned(),
        template: strings(args),
        names: value_name.to_owned(),
        bad,
    }
}

/// Every numeric and duration argument of every command, with its bad
/// values. `every_numeric_argument_is_in_the_table` keeps it complete.
pub(super) fn numeric_table() -> Vec<Numeric> {
    let scenario = short_scenario();
    let link = never_written("nav-link");
    let mcap = never_written("x.mcap");
    let report = never_written("report.json");
    let launch = sim_launch();
    let launch_before = [
        launch.as_str(),
        "--scenario",
        scenario.as_str(),
        "--report",
        report.as_str(),
    ];
    let nav = ["--link", link.as_str()];
    let mcap_out = ["-o", mcap.as_str()];
    let mcap_split = ["-o", mcap.as_str(), "--max-size", "1MB"];
    let (speed, heading) = (real_finite(), real_finite());
    vec![
        option("run scan-pattern", "rate-hz", real_positive(&["1001"])),
        option("run scan-pattern", "uniform-range", real_positive(&["81"])),
        option("run scan-pattern", "count", integer(&[])),
        option("run scan-pattern", "serial", integer(&["4294967296"])),
        option("run sim-clock", "time-scale", real_positive(&["101"])),
        option("run sim-clock", "tick", duration_positive(&["2s", "1e-7"])),
        option("run plant", "time-scale", real_positive(&["0.001"])),
        option("run plant", "start", pose()),
        option("run plant", "lockstep-budget", duration_from_zero(&["2s"])),
        option("run plant", "pace-planner", duration_from_zero(&["11s"])),
        option("run wheels", "rt-priority", integer(&["0", "100", "1000"])),
        option("run wheels", "cpu", integer(&[])),
        option("run wheels", "cpu-dma-latency-us", integer(&["4294967296"])),
        option(
            "run wheels",
            "max-command-validity",
            duration_positive(&["3s", "9ms"]),
        ),
        option("run wheels", "start", pose()),
        option(
            "run lms151",
            "frequency-hz",
            integer(&["0", "24", "100", "25.0"]),
        ),
        option("run lms151", "mount", pose()),
        option("run lms151", "range-max", real_positive(&["81"])),
        option(
            "run lms151-emulator",
            "uniform-range",
            real_positive(&["81"]),
        ),
        option("run lms151-emulator", "garbage-every", integer(&["0"])),
        option_after("run nav200-emulator", &nav, "reflectors", points()),
        option_after(
            "run nav200-emulator",
            &nav,
            "bearing-noise-deg",
            real_from_zero(&["10.5"]),
        ),
        option_after("run nav200-emulator", &nav, "seed", integer(&[])),
        option_after(
            "run nav200-emulator",
            &nav,
            "garbage-every",
            integer(&["0"]),
        ),
        option(
            "run tracker",
            "pose-tolerance-ms",
            integer(&["0", "1001", "18446744073709551615"]),
        ),
        option("run planner", "goal", xy()),
        option_after(
            "run world",
            &["--scenario", scenario.as_str()],
            "lms-mount",
            xy(),
        ),
        option_after("run record", &mcap_out, "duration", duration_any()),
        option_after("record", &mcap_out, "duration", duration_any()),
        option_after(
            "record",
            &mcap_out,
            "max-size",
            size(&["0", "99999", "99kB"]),
        ),
        option_after("run record", &mcap_out, "max-size", size(&["0", "99999"])),
        option_after(
            "record",
            &mcap_out,
            "max-duration",
            duration_positive(&["0.5s", "1e8s"]),
        ),
        option_after(
            "run record",
            &mcap_out,
            "max-duration",
            duration_positive(&["0.5s", "1e8s"]),
        ),
        option_after("record", &mcap_split, "keep-size", size(&["0"])),
        option_after("run record", &mcap_split, "keep-size", size(&["0"])),
        option_after("record", &mcap_split, "keep-age", duration_any()),
        option_after("run record", &mcap_split, "keep-age", duration_any()),
        positional(
            "drive",
            "speed_mps",
            &["drive", "{}", "0"],
            "<SPEED_MPS>",
            speed,
        ),
        positional(
            "drive",
            "heading_deg",
            &["drive", "0", "{}"],
            "<HEADING_DEG>",
            heading,
        ),
        option_after("drive", &["0", "0"], "rate-hz", real_positive(&["1001"])),
        option_after(
            "drive",
            &["0", "0"],
            "valid-for",
            duration_positive(&["3600s", "11s"]),
        ),
        option_after("drive", &["0", "0"], "duration", duration_any()),
        positional("goal", "x", &["goal", "{}", "0"], "<X>", real_finite()),
        positional("goal", "y", &["goal", "0", "{}"], "<Y>", real_finite()),
        option_after("goal", &["1", "2"], "tolerance", real_positive(&["101"])),
        option_after(
            "goal",
            &["1", "2"],
            "wait",
            duration_from_zero(&["3601s", "2h"]),
        ),
        option_after(
            "launch",
            &launch_before,
            "time-scale",
            real_positive(&["101"]),
        ),
        option_after("echo", &["heartbeat"], "count", integer(&["0"])),
        option_after("echo", &["heartbeat"], "timeout", duration_any()),
        option_after("hz", &["heartbeat"], "window", integer(&["0", "1"])),
        option_after("hz", &["heartbeat"], "duration", duration_any()),
        option("stop", "wait", duration_from_zero(&["61s"])),
        option("release", "wait", duration_from_zero(&["61s"])),
        option("profile", "q-integral", real_positive(&["1e10"])),
        option("profile", "r-voltage", real_positive(&["1e10"])),
        option_after("sim", &[scenario.as_str()], "seed", integer(&[])),
        option_after("replay", &[mcap.as_str()], "goal", xy()),
        option_after("replay", &[mcap.as_str()], "show", integer(&[])),
    ]
}

/// Every (command path, argument id) whose value is a number, a duration or
/// a list of numbers, as clap defines them.
pub(super) fn numeric_arguments() -> BTreeSet<(String, String)> {
    let numeric = [
        TypeId::of::<f64>(),
        TypeId::of::<f32>(),
        TypeId::of::<u8>(),
        TypeId::of::<u16>(),
        TypeId::of::<u32>(),
        TypeId::of::<u64>(),
        TypeId::of::<usize>(),
        TypeId::of::<i8>(),
        TypeId::of::<i16>(),
        TypeId::of::<i32>(),
        TypeId::of::<i64>(),
        TypeId::of::<isize>(),
        TypeId::of::<Duration>(),
        TypeId::of::<(f64, f64)>(),
        TypeId::of::<(f64, f64, f64)>(),
        TypeId::of::<Vec<(f64, f64)>>(),
    ];
    fn walk(
        cmd: &clap::Command,
        path: &mut Vec<String>,
        numeric: &[TypeId],
        out: &mut BTreeSet<(String, String)>,
    ) {
        for arg in cmd.get_arguments() {
            let id = arg.get_value_parser().type_id();
            if arg.get_action().takes_values() && numeric.iter().any(|t| id == *t) {
                out.insert((path.join(" "), arg.get_id().to_string()));
            }
        }
        for sub in cmd.get_subcommands() {
            path.push(sub.get_name().to_owned());
            walk(sub, path, numeric, out);
            path.pop();
        }
    }
    let mut out = BTreeSet::new();
    walk(&Cli::command(), &mut Vec::new(), &numeric, &mut out);
    out
}

/// Every command path (`run`, `run wheels`, `topics`, ...).
pub(super) fn command_paths() -> Vec<Vec<String>> {
    fn walk(cmd: &clap::Command, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
        for sub in cmd.get_subcommands() {
            path.push(sub.get_name().to_owned());
            out.push(path.clone());
            walk(sub, path, out);
            path.pop();
        }
    }
    let mut out = Vec::new();
    walk(&Cli::command(), &mut Vec::new(), &mut out);
    out
}
