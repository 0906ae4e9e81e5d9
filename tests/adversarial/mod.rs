//! Adversarial inputs, table-driven: every numeric option of every command,
//! every scenario key and every launch-file key fed NaN, infinities,
//! negatives, zero, 1e300, 1e-300, the wrong type, nothing and 10 000
//! characters. Each must be refused with exit 1 (bad configuration: nothing
//! started), an error that names the input, no panic, no process left and
//! nothing left in /dev/shm. Where a table cannot reach, deterministic
//! random inputs go straight into the pure parsers: never a panic, and what
//! they accept is finite.
//!
//! Only bad values are fed to the commands: a good one would start a
//! service that runs until stopped (the harness' watchdog bounds a mistake).
use crate::util::*;
use agv::cli::Cli;
use agv::supervisor::launchfile::LaunchSpec;
use agv_sim::{Motion, Scenario, Shape};
use clap::{CommandFactory, Parser};
use std::any::TypeId;
use std::collections::BTreeSet;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// A refused launch or configuration takes far less than this.
const FAST: Duration = Duration::from_secs(10);
/// The overlong value, characters.
const LONG: usize = 10_000;

/// The command line: every numeric argument, usage errors, topics, domains.
mod cli;
/// The command line's numeric arguments and their bad values.
mod cli_values;
/// Launch-file keys.
mod launch_file;
/// Deterministic random inputs into the pure parsers.
mod properties;
/// Scenario keys.
mod scenario;
/// TOML documents edited key by key (scenarios and launch files).
mod toml_edit;

use properties::panic_text;
use toml_edit::{Edit, describe};

// ---------------------------------------------------------------------------
// Helpers: scratch files, running a refused command, reporting.
// ---------------------------------------------------------------------------

fn manifest(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(rel)
        .display()
        .to_string()
}

/// A valid scenario that starts a short mission.
fn short_scenario() -> String {
    manifest("tests/scenarios/launch-short.toml")
}

/// The default launch file (the simulated system).
fn sim_launch() -> String {
    manifest("launch/sim.toml")
}

/// Where a command would write if it ever got that far (it must not).
fn never_written(name: &str) -> String {
    std::env::temp_dir()
        .join(format!(
            "agv-adversarial-never-{}-{name}",
            std::process::id()
        ))
        .display()
        .to_string()
}

/// A temporary directory, removed on drop.
struct Scratch {
    dir: PathBuf,
    files: AtomicUsize,
}

impl Scratch {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("agv-adversarial-{}-{n}-{tag}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch dir");
        Self {
            dir,
            files: AtomicUsize::new(0),
        }
    }

    /// A new file holding `contents`.
    fn file(&self, contents: impl AsRef<[u8]>) -> String {
        let n = self.files.fetch_add(1, Ordering::Relaxed);
        let path = self.dir.join(format!("case-{n}.toml"));
        std::fs::write(&path, contents).expect("write scratch file");
        path.display().to_string()
    }

    /// A path in the directory that does not exist.
    fn missing(&self) -> String {
        self.dir.join("missing.toml").display().to_string()
    }

    fn dir(&self) -> String {
        self.dir.display().to_string()
    }

    fn report(&self) -> String {
        self.dir.join("report.json").display().to_string()
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// Arguments for a failure message: long ones shortened.
fn show(args: &[String]) -> String {
    args.iter()
        .map(|a| {
            let n = a.chars().count();
            if n > 80 {
                let head: String = a.chars().take(40).collect();
                format!("{head:?}...({n} chars)")
            } else {
                format!("{a:?}")
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// At most 1000 characters of `text`.
fn clip(text: &str) -> String {
    if text.chars().count() <= 1000 {
        text.trim_end().to_owned()
    } else {
        let head: String = text.chars().take(1000).collect();
        format!("{head}... ({} chars)", text.len())
    }
}

/// Live processes whose command line carries `--domain NAME`.
fn processes_in(domain: &str) -> Vec<u32> {
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let own = format!("--domain={domain}");
    entries
        .flatten()
        .filter_map(|e| e.file_name().to_str()?.parse::<u32>().ok())
        .filter(|pid| {
            let Ok(raw) = std::fs::read(format!("/proc/{pid}/cmdline")) else {
                return false;
            };
            let args: Vec<&[u8]> = raw.split(|b| *b == 0).collect();
            args.windows(2)
                .any(|w| w[0] == b"--domain" && w[1] == domain.as_bytes())
                || args.contains(&own.as_bytes())
        })
        .collect()
}

/// SIGKILLs `pids`: processes this test started (their command lines
/// carry its private domain).
fn kill_all(pids: &[u32]) {
    for pid in pids {
        // SAFETY: kill(2) on a pid; at worst it is gone (ESRCH).
        unsafe { libc::kill(*pid as i32, libc::SIGKILL) };
    }
}

/// One input that must be refused: the command line and what the error
/// must name (each, case-insensitively).
struct Case {
    args: Vec<String>,
    names: Vec<String>,
    /// What the input is, when the arguments do not show it (the edit a
    /// file holds).
    about: String,
}

impl Case {
    fn new(args: Vec<String>, names: &[&str]) -> Self {
        Self {
            args,
            names: names.iter().map(|n| (*n).to_owned()).collect(),
            about: String::new(),
        }
    }

    fn about(mut self, edit: &Edit) -> Self {
        self.about = describe(edit);
        self
    }

    /// The command line and what it is about, for a failure message.
    fn what(&self) -> String {
        if self.about.is_empty() {
            format!("agv {}", show(&self.args))
        } else {
            format!("agv {} [{}]", show(&self.args), self.about)
        }
    }
}

/// Runs `case` in `sut`; what is wrong with it as a refusal, if anything:
/// (a) exit 1, (b) the error names the input, (c) no panic, (d) fast, no
/// process of the domain alive and nothing of it in /dev/shm afterwards.
fn misbehaviour(sut: &TestDomain, case: &Case) -> Option<String> {
    let argv: Vec<&str> = case.args.iter().map(String::as_str).collect();
    let started = Instant::now();
    // A command that started something runs into the harness' watchdog:
    // that is this case's failure, not the end of the table.
    let done = match catch_unwind(AssertUnwindSafe(|| sut.run(&argv))) {
        Ok(done) => done,
        Err(p) => {
            kill_all(&processes_in(&sut.name));
            let _ = sut.domain.clean(true);
            return Some(format!("{}\n    -> {}", case.what(), panic_text(&*p)));
        }
    };
    let took = started.elapsed();
    let mut wrong = Vec::new();
    if done.status.code() != Some(1) {
        wrong.push(format!("{}, not exit 1", done.status));
    }
    if done.stderr.contains("panicked") || done.status.code() == Some(101) {
        wrong.push("panicked".to_owned());
    }
    let said = done.stderr.to_lowercase();
    for name in &case.names {
        if !said.contains(&name.to_lowercase()) {
            wrong.push(format!("the error does not name {:?}", clip(name)));
        }
    }
    if took > FAST {
        wrong.push(format!("took {took:?}"));
    }
    let live = processes_in(&sut.name);
    if !live.is_empty() {
        wrong.push(format!("processes still alive: {live:?}"));
        kill_all(&live);
    }
    let left = sut.leftovers();
    if !left.is_empty() {
        wrong.push(format!("left behind {left:?}"));
        let _ = sut.domain.clean(true);
    }
    (!wrong.is_empty()).then(|| {
        format!(
            "{}\n    -> {}\n    stderr: {}",
            case.what(),
            wrong.join("; "),
            clip(&done.stderr)
        )
    })
}

/// Runs every case of `table` in a fresh domain; panics listing every case
/// that misbehaved.
fn all_refused(table: &str, cases: &[Case]) {
    let sut = TestDomain::new(table);
    assert!(sut.leftovers().is_empty(), "a fresh domain");
    eprintln!("{table}: {} cases", cases.len());
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|case| misbehaviour(&sut, case))
        .collect();
    assert!(
        failures.is_empty(),
        "{table}: {} of {} cases misbehaved:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

fn strings(values: &[&str]) -> Vec<String> {
    values.iter().map(|v| (*v).to_owned()).collect()
}
