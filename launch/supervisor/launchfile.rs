//! Launch files (TOML, in `launch/`): which services run, with which
//! arguments, in which order, and how each is supervised. Read strictly and
//! checked whole before anything starts: a bad file is rejected naming the
//! file, the key and the reason.
use crate::supervisor::policy::{RestartPolicy, RestartRules};
use agv_shared::params::locate_toml_error;
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A launch file that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {key}: {reason}")]
pub struct LaunchError {
    /// The file.
    pub file: PathBuf,
    /// The key (`service[2].after`).
    pub key: String,
    /// What is wrong.
    pub reason: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLaunch {
    #[serde(default)]
    launch: RawSystem,
    #[serde(default)]
    service: Vec<RawService>,
}

#[derive(Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
struct RawSystem {
    clock: String,
    time_scale: f64,
    scenario: Option<String>,
    shutdown_timeout_ms: u64,
}

impl Default for RawSystem {
    fn default() -> Self {
        Self {
            clock: "wall".into(),
            time_scale: 1.0,
            scenario: None,
            shutdown_timeout_ms: 3000,
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawService {
    name: String,
    run: Vec<String>,
    #[serde(default)]
    after: Vec<String>,
    #[serde(default = "default_restart")]
    restart: RestartPolicy,
    #[serde(default = "default_backoff")]
    backoff_ms: u64,
    #[serde(default = "default_backoff_max")]
    backoff_max_ms: u64,
    #[serde(default = "default_max_restarts")]
    max_restarts: usize,
    #[serde(default = "default_window")]
    restart_window_s: f64,
    #[serde(default = "default_heartbeat")]
    heartbeat_timeout_ms: u64,
    #[serde(default = "yes")]
    critical: bool,
    rt_priority: Option<u8>,
    cpu: Option<usize>,
    #[serde(default)]
    when: When,
}

/// When a service is part of the system.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum When {
    /// Always.
    #[default]
    Always,
    /// Only with a master control's broker (`agv launch --broker`): the
    /// fleet service.
    Broker,
}

/// Simulated seconds per wall second, least and most: below, a mission
/// never ends; above, this kind of machine cannot keep the planner in step
/// with the wheel loop anyway.
pub const MIN_TIME_SCALE: f64 = 0.01;
/// See [`MIN_TIME_SCALE`].
pub const MAX_TIME_SCALE: f64 = 100.0;
/// Longest back-off, heartbeat timeout or shutdown timeout, ms (10 min).
const MAX_TIMEOUT_MS: u64 = 600_000;
/// Shortest restart window, s: a shorter one (1e-300 is 0 ns) forgets each
/// restart before the next, and the restart limit never holds.
const MIN_RESTART_WINDOW_S: f64 = 1.0;
/// Longest restart window, s (a day).
const MAX_RESTART_WINDOW_S: f64 = 86_400.0;
/// Most restarts in a window.
const MAX_RESTARTS: usize = 10_000;

/// CPUs online on this machine.
fn online_cpus() -> usize {
    // SAFETY: plain libc query.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
    usize::try_from(n).unwrap_or(1).max(1)
}

fn default_restart() -> RestartPolicy {
    RestartPolicy::OnFailure
}
fn default_backoff() -> u64 {
    50
}
fn default_backoff_max() -> u64 {
    2000
}
fn default_max_restarts() -> usize {
    5
}
fn default_window() -> f64 {
    30.0
}
fn default_heartbeat() -> u64 {
    500
}
fn yes() -> bool {
    true
}

/// One supervised service.
#[derive(Debug, Clone, PartialEq)]
pub struct ServiceSpec {
    /// Its name (also its heartbeat name).
    pub name: String,
    /// Arguments after `agv run`.
    pub run: Vec<String>,
    /// Services that must be up (first heartbeat) before it starts.
    pub after: Vec<String>,
    /// Restart settings.
    pub restart: RestartRules,
    /// No heartbeat for this long means hung.
    pub heartbeat_timeout: Duration,
    /// A critical service that gives up brings the system down.
    pub critical: bool,
    /// SCHED_FIFO priority, for the wheel loop.
    pub rt_priority: Option<u8>,
    /// CPU the launcher pins it to (the whole process, before it runs).
    pub cpu: Option<usize>,
    /// When it runs.
    pub when: When,
}

/// A whole launch file, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct LaunchSpec {
    /// `wall` or `sim`.
    pub clock: String,
    /// Simulated seconds per wall second.
    pub time_scale: f64,
    /// Scenario file, for simulation.
    pub scenario: Option<String>,
    /// How long a service gets between SIGTERM and SIGKILL.
    pub shutdown_timeout: Duration,
    /// Services in start order (dependencies first).
    pub services: Vec<ServiceSpec>,
}

impl LaunchSpec {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, LaunchError> {
        let text = agv_shared::params::read_config_file(path).map_err(|e| LaunchError {
            file: path.to_owned(),
            key: "<file>".into(),
            reason: e.to_string(),
        })?;
        Self::from_toml(&text, path)
    }

    /// Parses and checks `text`.
    pub fn from_toml(text: &str, file: &Path) -> Result<Self, LaunchError> {
        let fail = |key: String, reason: String| LaunchError {
            file: file.to_owned(),
            key,
            reason,
        };
        let raw: RawLaunch = toml::from_str(text).map_err(|e| {
            let (key, reason) = locate_toml_error(text, &e);
            fail(key, reason)
        })?;
        if raw.launch.clock != "wall" && raw.launch.clock != "sim" {
            return Err(fail(
                "launch.clock".into(),
                format!("{:?} is not \"wall\" or \"sim\"", raw.launch.clock),
            ));
        }
        if !(raw.launch.time_scale.is_finite()
            && (MIN_TIME_SCALE..=MAX_TIME_SCALE).contains(&raw.launch.time_scale))
        {
            return Err(fail(
                "launch.time_scale".into(),
                format!(
                    "must be within {MIN_TIME_SCALE} to {MAX_TIME_SCALE}, got {}",
                    raw.launch.time_scale
                ),
            ));
        }
        if !(100..=MAX_TIMEOUT_MS).contains(&raw.launch.shutdown_timeout_ms) {
            return Err(fail(
                "launch.shutdown_timeout_ms".into(),
                format!(
                    "must be within 100 to {MAX_TIMEOUT_MS}, got {}",
                    raw.launch.shutdown_timeout_ms
                ),
            ));
        }
        if raw.service.is_empty() {
            return Err(fail("service".into(), "no [[service]] to run".into()));
        }
        let names: Vec<&str> = raw.service.iter().map(|s| s.name.as_str()).collect();
        let mut services = Vec::with_capacity(raw.service.len());
        for (i, s) in raw.service.iter().enumerate() {
            let key = |k: &str| format!("service[{i}].{k}");
            let valid_name = !s.name.is_empty()
                && s.name.len() <= agv_shared::msg::HEARTBEAT_NAME_CAPACITY
                && s.name
                    .bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
            if !valid_name {
                return Err(fail(
                    key("name"),
                    format!("{:?}: use letters, digits, '-', '_' (at most 32)", s.name),
                ));
            }
            if names[..i].contains(&s.name.as_str()) {
                return Err(fail(key("name"), format!("{:?} is defined twice", s.name)));
            }
            if s.run.is_empty() {
                return Err(fail(
                    key("run"),
                    "the arguments after `agv run`, e.g. [\"wheels\"]".into(),
                ));
            }
            for dep in &s.after {
                if !names.contains(&dep.as_str()) {
                    return Err(fail(
                        key("after"),
                        format!("{dep:?} is not a service in this file"),
                    ));
                }
                if dep == &s.name {
                    return Err(fail(
                        key("after"),
                        "a service cannot wait for itself".into(),
                    ));
                }
            }
            if s.backoff_ms == 0
                || s.backoff_max_ms < s.backoff_ms
                || s.backoff_max_ms > MAX_TIMEOUT_MS
            {
                return Err(fail(
                    key(if s.backoff_ms == 0 {
                        "backoff_ms"
                    } else {
                        "backoff_max_ms"
                    }),
                    format!(
                        "need 0 < backoff_ms ({}) <= backoff_max_ms ({}) <= {MAX_TIMEOUT_MS}",
                        s.backoff_ms, s.backoff_max_ms
                    ),
                ));
            }
            if !(s.restart_window_s.is_finite()
                && s.restart_window_s >= MIN_RESTART_WINDOW_S
                && s.restart_window_s <= MAX_RESTART_WINDOW_S)
            {
                return Err(fail(
                    key("restart_window_s"),
                    format!(
                        "must be within {MIN_RESTART_WINDOW_S} to {MAX_RESTART_WINDOW_S} s, got {}",
                        s.restart_window_s
                    ),
                ));
            }
            if s.max_restarts > MAX_RESTARTS {
                return Err(fail(
                    key("max_restarts"),
                    format!("must be at most {MAX_RESTARTS}, got {}", s.max_restarts),
                ));
            }
            if s.heartbeat_timeout_ms < 100 || s.heartbeat_timeout_ms > MAX_TIMEOUT_MS {
                return Err(fail(
                    key("heartbeat_timeout_ms"),
                    format!(
                        "{} ms: must be at least the 100 ms heartbeat period and at most {MAX_TIMEOUT_MS}",
                        s.heartbeat_timeout_ms
                    ),
                ));
            }
            if let Some(p) = s.rt_priority
                && !(1..=99).contains(&p)
            {
                return Err(fail(
                    key("rt_priority"),
                    format!("{p} is not a SCHED_FIFO priority (1-99)"),
                ));
            }
            if let Some(cpu) = s.cpu
                && cpu >= online_cpus()
            {
                return Err(fail(
                    key("cpu"),
                    format!(
                        "CPU {cpu} does not exist here (CPUs 0-{} are online)",
                        online_cpus() - 1
                    ),
                ));
            }
            services.push(ServiceSpec {
                name: s.name.clone(),
                run: s.run.clone(),
                after: s.after.clone(),
                restart: RestartRules {
                    policy: s.restart,
                    backoff: Duration::from_millis(s.backoff_ms),
                    backoff_max: Duration::from_millis(s.backoff_max_ms),
                    max_restarts: s.max_restarts,
                    window: Duration::from_secs_f64(s.restart_window_s),
                },
                heartbeat_timeout: Duration::from_millis(s.heartbeat_timeout_ms),
                critical: s.critical,
                rt_priority: s.rt_priority,
                cpu: s.cpu,
                when: s.when,
            });
        }
        let services = start_order(services).map_err(|cycle| {
            fail(
                "service".into(),
                format!("the `after` dependencies form a cycle through {cycle:?}"),
            )
        })?;
        Ok(Self {
            clock: raw.launch.clock,
            time_scale: raw.launch.time_scale,
            scenario: raw.launch.scenario,
            shutdown_timeout: Duration::from_millis(raw.launch.shutdown_timeout_ms),
            services,
        })
    }
}

/// Values for the `{name}` placeholders a service's `run` may contain, so
/// one launch file serves every scenario and time-scale.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Placeholders {
    /// `{scenario}`: the scenario file.
    pub scenario: Option<String>,
    /// `{time_scale}`.
    pub time_scale: Option<f64>,
    /// `{start}`: the scenario's start as X,Y,HEADING_DEG.
    pub start: Option<(f64, f64, f64)>,
    /// `{report}`: where the run report goes.
    pub report: Option<String>,
    /// `{lms_port}`: the emulated LMS-151's loopback port, chosen per run.
    pub lms_port: Option<u16>,
    /// `{nav_link}`: the emulated NAV-200's pty link, in the domain's run
    /// directory.
    pub nav_link: Option<String>,
    /// `{params}`: the run's parameter file (`agv launch --params`, tuned
    /// by the scenario), written into the domain's run directory, so every
    /// service and the reference simulation are configured alike.
    pub params: Option<String>,
    /// `{broker}`: the master control's broker (`agv launch --broker`);
    /// without one, the services with `when = "broker"` do not run.
    pub broker: Option<String>,
    /// `{manufacturer}`, `{serial_number}`, `{interface_name}`: the
    /// vehicle's VDA 5050 identity.
    pub manufacturer: Option<String>,
    /// See [`Self::manufacturer`].
    pub serial_number: Option<String>,
    /// See [`Self::manufacturer`].
    pub interface_name: Option<String>,
}

impl LaunchSpec {
    /// The spec with `agv record -o output` first and every other service
    /// after it, so the recording holds each service's first sample (`agv
    /// replay` needs the planner's whole history). Never restarted: a new
    /// recorder would overwrite the file.
    pub fn with_recorder(mut self, output: &Path, scenario: Option<&str>) -> Self {
        let mut run = vec![
            "record".to_owned(),
            "-o".to_owned(),
            output.display().to_string(),
        ];
        if let Some(s) = scenario {
            run.extend(["--scenario".to_owned(), s.to_owned()]);
        }
        for service in &mut self.services {
            service.after.push(RECORDER.to_owned());
        }
        self.services.insert(
            0,
            ServiceSpec {
                name: RECORDER.to_owned(),
                run,
                after: Vec::new(),
                restart: RestartRules {
                    policy: RestartPolicy::Never,
                    backoff: Duration::from_millis(100),
                    backoff_max: Duration::from_millis(100),
                    max_restarts: 0,
                    window: Duration::from_secs(1),
                },
                heartbeat_timeout: Duration::from_millis(default_heartbeat()),
                critical: false,
                rt_priority: None,
                cpu: None,
                when: When::Always,
            },
        );
        self
    }
}

/// The service `agv launch --record` adds.
pub const RECORDER: &str = "recorder";

impl LaunchSpec {
    /// The spec with every placeholder in the services' arguments filled
    /// in; an unknown placeholder or one without a value is an error that
    /// names the service.
    pub fn expand(&self, file: &Path, values: &Placeholders) -> Result<Self, LaunchError> {
        let mut out = self.clone();
        if values.broker.is_none() {
            out.services.retain(|s| s.when != When::Broker);
            let running: Vec<String> = out.services.iter().map(|s| s.name.clone()).collect();
            for service in &mut out.services {
                service.after.retain(|d| running.contains(d));
            }
        }
        for service in &mut out.services {
            for arg in &mut service.run {
                *arg = expand_arg(arg, values).map_err(|reason| LaunchError {
                    file: file.to_owned(),
                    key: format!("service.{}.run", service.name),
                    reason,
                })?;
            }
        }
        Ok(out)
    }
}

fn expand_arg(arg: &str, values: &Placeholders) -> Result<String, String> {
    let mut out = String::with_capacity(arg.len());
    let mut rest = arg;
    while let Some(open) = rest.find('{') {
        out.push_str(&rest[..open]);
        let close = rest[open..]
            .find('}')
            .ok_or_else(|| format!("unclosed placeholder in {arg:?}"))?;
        let name = &rest[open + 1..open + close];
        let missing =
            || format!("{{{name}}} has no value: give a scenario (--scenario or launch.scenario)");
        let no_broker = || {
            format!(
                "{{{name}}} has no value: give --broker (or mark the service `when = \"broker\"`)"
            )
        };
        let value = match name {
            "scenario" => values.scenario.clone().ok_or_else(missing)?,
            "time_scale" => values
                .time_scale
                .map(|t| t.to_string())
                .ok_or_else(missing)?,
            "start" => values
                .start
                .map(|(x, y, h)| format!("{x},{y},{h}"))
                .ok_or_else(missing)?,
            "report" => values.report.clone().ok_or_else(missing)?,
            "lms_port" => values.lms_port.map(|p| p.to_string()).ok_or_else(missing)?,
            "nav_link" => values.nav_link.clone().ok_or_else(missing)?,
            "params" => values.params.clone().ok_or_else(missing)?,
            "fleet" => values.broker.is_some().to_string(),
            "broker" => values.broker.clone().ok_or_else(no_broker)?,
            "manufacturer" => values.manufacturer.clone().ok_or_else(no_broker)?,
            "serial_number" => values.serial_number.clone().ok_or_else(no_broker)?,
            "interface_name" => values.interface_name.clone().ok_or_else(no_broker)?,
            other => {
                return Err(format!(
                    "unknown placeholder {{{other}}} (known: {{scenario}}, {{time_scale}}, {{start}}, {{report}}, {{lms_port}}, {{nav_link}}, {{params}}, {{fleet}}, {{broker}}, {{manufacturer}}, {{serial_number}}, {{interface_name}})"
                ));
            }
        };
        out.push_str(&value);
        rest = &rest[open + close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// Dependencies first, otherwise file order; the name in a cycle on error.
fn start_order(mut pending: Vec<ServiceSpec>) -> Result<Vec<ServiceSpec>, String> {
    let mut ordered: Vec<ServiceSpec> = Vec::with_capacity(pending.len());
    while !pending.is_empty() {
        let ready = pending
            .iter()
            .position(|s| s.after.iter().all(|d| ordered.iter().any(|o| &o.name == d)));
        match ready {
            Some(i) => ordered.push(pending.remove(i)),
            None => return Err(pending[0].name.clone()),
        }
    }
    Ok(ordered)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_are_filled_and_unknown_or_empty_ones_refused() {
        let values = Placeholders {
            scenario: Some("s.toml".into()),
            time_scale: Some(20.0),
            start: Some((-25.0, 0.0, 0.0)),
            report: None,
            lms_port: Some(4242),
            nav_link: None,
            params: None,
            ..Placeholders::default()
        };
        assert_eq!(
            expand_arg("--fleet={fleet}", &values).as_deref(),
            Ok("--fleet=false")
        );
        let e = expand_arg("{broker}", &values).expect_err("no broker");
        assert!(e.contains("--broker"), "{e}");
        assert_eq!(
            expand_arg("--start={start}", &values).as_deref(),
            Ok("--start=-25,0,0")
        );
        assert_eq!(expand_arg("{scenario}", &values).as_deref(), Ok("s.toml"));
        assert_eq!(expand_arg("{time_scale}x", &values).as_deref(), Ok("20x"));
        assert!(
            expand_arg("{report}", &values)
                .unwrap_err()
                .contains("no value")
        );
        assert!(
            expand_arg("{sceanrio}", &values)
                .unwrap_err()
                .contains("unknown")
        );
        assert!(
            expand_arg("{scenario", &values)
                .unwrap_err()
                .contains("unclosed")
        );
        assert_eq!(expand_arg("plain", &values).as_deref(), Ok("plain"));
    }

    fn parse(text: &str) -> Result<LaunchSpec, LaunchError> {
        LaunchSpec::from_toml(text, Path::new("l.toml"))
    }

    #[test]
    fn the_shipped_launch_files_parse() {
        for name in ["sim.toml", "vehicle.toml"] {
            let path = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("launch")
                .join(name);
            let spec = LaunchSpec::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(spec.services.iter().any(|s| s.name == "wheels"), "{name}");
            let wheels = spec.services.iter().position(|s| s.name == "wheels");
            let plant_or_none = spec.services.iter().position(|s| s.name == "plant");
            if let (Some(w), Some(p)) = (wheels, plant_or_none) {
                assert!(p < w, "plant starts before wheels");
            }
        }
    }

    #[test]
    fn dependencies_order_the_start_and_cycles_are_refused() {
        let spec = parse("[[service]]\nname = \"b\"\nrun = [\"b\"]\nafter = [\"a\"]\n[[service]]\nname = \"a\"\nrun = [\"a\"]\n").expect("ok");
        let order: Vec<&str> = spec.services.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(order, ["a", "b"]);
        let e = parse("[[service]]\nname = \"a\"\nrun = [\"a\"]\nafter = [\"b\"]\n[[service]]\nname = \"b\"\nrun = [\"b\"]\nafter = [\"a\"]\n").expect_err("cycle");
        assert!(e.reason.contains("cycle"), "{e}");
    }

    #[test]
    fn mistakes_name_the_key() {
        let e = parse("[[service]]\nname = \"a\"\nrun = [\"a\"]\nrestrat = \"always\"\n")
            .expect_err("typo");
        assert_eq!(e.key, "service[0].restrat");
        let e = parse("[[service]]\nname = \"a\"\nrun = [\"a\"]\nrestart = \"sometimes\"\n")
            .expect_err("policy");
        assert!(e.reason.contains("unknown variant"), "{e}");
        let e = parse("[[service]]\nname = \"a\"\nrun = [\"a\"]\nafter = [\"ghost\"]\n")
            .expect_err("dep");
        assert_eq!(e.key, "service[0].after");
        let e = parse(
            "[[service]]\nname = \"a\"\nrun = [\"a\"]\n[[service]]\nname = \"a\"\nrun = [\"b\"]\n",
        )
        .expect_err("twice");
        assert_eq!(e.key, "service[1].name");
        let e = parse("[launch]\nclock = \"moon\"\n[[service]]\nname = \"a\"\nrun = [\"a\"]\n")
            .expect_err("clock");
        assert_eq!(e.key, "launch.clock");
        let e = parse("[[service]]\nname = \"w\"\nrun = [\"wheels\"]\nrt_priority = 120\n")
            .expect_err("prio");
        assert_eq!(e.key, "service[0].rt_priority");
        let e =
            parse("[[service]]\nname = \"w\"\nrun = [\"wheels\"]\ncpu = 4096\n").expect_err("cpu");
        assert_eq!(e.key, "service[0].cpu");
        assert!(e.reason.contains("CPU 4096 does not exist"), "{}", e.reason);
    }
}
