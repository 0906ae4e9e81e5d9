//! The arguments of the other commands (tools, launch, sim, profile).
use super::parse::{bounded_duration, duration_in, finite, number_in, parse_duration};
use crate::supervisor::launchfile::{MAX_TIME_SCALE, MIN_TIME_SCALE};
use clap::{Args, ValueEnum};
use std::time::Duration;

/// Topics, for the help texts (a test keeps this in step with the registry).
pub const TOPICS_HELP: &str = "Topics: scan/front, pose/nav, pose/fused, pose/true, tracks, goal, route, route/progress, \
drive/command, wheels/state, motor/command, motor/feedback, heartbeat, launcher/state, safety/stop, clock";

/// `agv sim`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Exit codes: 0 goal reached without collision, 1 bad scenario or \
parameters, 2 goal not reached or a collision.\n\nExample:\n  agv sim tests/scenarios/thesis-static.toml --report static.json"
)]
pub struct SimArgs {
    /// The scenario file (format v1, see docs/SCENARIOS.md).
    pub scenario: std::path::PathBuf,
    /// Write the run report (JSON) here.
    #[arg(long, value_name = "FILE")]
    pub report: Option<std::path::PathBuf>,
    /// Vehicle and motor parameters (TOML); default: the thesis vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Override the scenario's seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// No progress line, only the summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// `agv profile`.
#[derive(Debug, Clone, Args)]
pub struct ProfileArgs {
    /// Write the full report (errors, gains, 100 Hz time series) as JSON.
    #[arg(long, value_name = "FILE")]
    pub report: Option<std::path::PathBuf>,
    /// Vehicle and motor parameters (TOML); default: the thesis vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Servo weight on the integral of the speed error.
    #[arg(long, default_value_t = 100.0, value_parser = number_in(1e-6, 1e9))]
    pub q_integral: f64,
    /// Servo weight on the voltage.
    #[arg(long, default_value_t = 1.0, value_parser = number_in(1e-6, 1e9))]
    pub r_voltage: f64,
}

/// `agv goal`.
#[derive(Debug, Clone, Args)]
pub struct GoalArgs {
    /// Goal x in the world frame, m.
    #[arg(allow_hyphen_values = true, value_parser = finite)]
    pub x: f64,
    /// Goal y in the world frame, m.
    #[arg(allow_hyphen_values = true, value_parser = finite)]
    pub y: f64,
    /// Reached within this distance, m.
    #[arg(long, default_value_t = 0.25, value_parser = number_in(0.01, 100.0))]
    pub tolerance: f64,
    /// How long to wait for a planner to listen.
    #[arg(long, default_value = "5s", value_parser = duration_in(0.0, 3600.0))]
    pub wait: Duration,
}

/// `agv status`.
#[derive(Debug, Clone, Args)]
pub struct StatusArgs {
    /// One JSON object: {"launcher": {...}, "services": [...]}.
    #[arg(long)]
    pub json: bool,
}

/// `agv launch`.
#[derive(Debug, Clone, Args)]
pub struct LaunchArgs {
    /// The launch file.
    #[arg(default_value = "launch/sim.toml")]
    pub file: std::path::PathBuf,
    /// The scenario to run (fills `{scenario}` and `{start}` in the launch
    /// file; default: the file's `launch.scenario`). With a scenario on the
    /// simulated clock the launcher ends the run when the goal is reached
    /// (exit 0), found unreachable or the time limit passes (exit 2).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// Parameters for every service (TOML; default: the thesis vehicle),
    /// tuned by the scenario and handed to the services as `{params}`.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Simulated seconds per wall second (fills `{time_scale}`; default:
    /// the file's `launch.time_scale`).
    #[arg(long, value_parser = number_in(MIN_TIME_SCALE, MAX_TIME_SCALE))]
    pub time_scale: Option<f64>,
    /// Where the world writes the run report (fills `{report}`).
    #[arg(long, value_name = "FILE", default_value = "agv-report.json")]
    pub report: std::path::PathBuf,
    /// Record the run into this MCAP file (`agv record` as the first
    /// service; open it in Foxglove, or `agv replay` it).
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<std::path::PathBuf>,
    /// The master control's MQTT broker, mqtt://HOST:PORT or
    /// mqtts://HOST:PORT: adds the fleet service (VDA 5050 2.1.0), and the
    /// vehicle takes its work from the master control alone (the
    /// scenario's goal is not driven to; the run lasts until SIGINT or
    /// SIGTERM, and the report still judges it).
    #[arg(long, value_name = "URL", requires_all = ["manufacturer", "serial_number"])]
    pub broker: Option<String>,
    /// The vehicle's manufacturer, as the master control addresses it.
    #[arg(long, requires = "broker")]
    pub manufacturer: Option<String>,
    /// The vehicle's serial number (A-Z a-z 0-9 _ . : -).
    #[arg(long, requires = "broker")]
    pub serial_number: Option<String>,
    /// The topics' first level.
    #[arg(long, default_value = "uagv", requires = "broker")]
    pub interface_name: String,
}

/// `agv drive`.
#[derive(Debug, Clone, Args)]
pub struct DriveArgs {
    /// Forward speed, m/s.
    #[arg(allow_hyphen_values = true, value_parser = finite)]
    pub speed_mps: f64,
    /// Heading reference in the world frame, degrees.
    #[arg(allow_hyphen_values = true, value_parser = finite)]
    pub heading_deg: f64,
    /// Commands per second.
    #[arg(long, default_value_t = 25.0, value_parser = number_in(0.1, 1000.0))]
    pub rate_hz: f64,
    /// Each command's validity (the wheel loop stops when it passes).
    #[arg(long, default_value = "100ms", value_parser = duration_in(0.001, 10.0))]
    pub valid_for: Duration,
    /// Stop sending after this long (default: until SIGINT).
    #[arg(long, value_parser = parse_duration)]
    pub duration: Option<Duration>,
    /// The command's mode.
    #[arg(long, value_enum, default_value_t = DriveModeArg::Drive)]
    pub mode: DriveModeArg,
}

/// `agv stop`, `agv release`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Exit codes: 0 the wheel loop confirmed it, 1 bad usage, 2 no wheel loop confirmed it in time (a stop stays on record: a wheel loop starting later starts stopped)."
)]
pub struct StopArgs {
    /// How long to wait for the wheel loop's confirmation (up to 60s).
    #[arg(long, default_value = "2s", value_parser = bounded_duration::<60_000>)]
    pub wait: Duration,
}

/// `--mode` of `agv drive`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DriveModeArg {
    /// Track speed and heading.
    Drive,
    /// Controlled stop.
    Stop,
    /// Emergency stop: the operator's latched stop, as `agv stop`.
    Emergency,
}

/// `agv topics`.
#[derive(Debug, Clone, Args)]
pub struct TopicsArgs {
    /// Also list topics that exist without a live publisher.
    #[arg(long, short)]
    pub all: bool,
    /// One JSON object per topic per line.
    #[arg(long)]
    pub json: bool,
}

/// `agv echo`.
#[derive(Debug, Clone, Args)]
#[command(after_help = TOPICS_HELP)]
pub struct EchoArgs {
    /// Topic name (see `agv topics`), e.g. scan/front.
    pub topic: String,
    /// Exit after this many samples.
    #[arg(long, short = 'n', value_parser = clap::value_parser!(u64).range(1..))]
    pub count: Option<u64>,
    /// One JSON object per sample per line, every field, full arrays.
    #[arg(long)]
    pub json: bool,
    /// Give up (exit 2) when no sample arrives for this long, e.g. 5s.
    #[arg(long, value_parser = parse_duration)]
    pub timeout: Option<Duration>,
}

/// `agv hz`.
#[derive(Debug, Clone, Args)]
#[command(after_help = TOPICS_HELP)]
pub struct HzArgs {
    /// Topic name, e.g. scan/front.
    pub topic: String,
    /// Samples in the rate window.
    #[arg(long, short, default_value_t = 100, value_parser = clap::value_parser!(u64).range(2..))]
    pub window: u64,
    /// Stop after this long, e.g. 10s (default: until SIGINT).
    #[arg(long, value_parser = parse_duration)]
    pub duration: Option<Duration>,
    /// Print each report as one JSON object per line.
    #[arg(long)]
    pub json: bool,
}

/// `agv clean`.
#[derive(Debug, Clone, Args)]
pub struct CleanArgs {
    /// Remove even while live processes still use the domain.
    #[arg(long)]
    pub force: bool,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topics_help_names_every_topic() {
        let listed = TOPICS_HELP.trim_start_matches("Topics: ");
        let listed: Vec<&str> = listed.split(", ").collect();
        assert_eq!(listed, agv_shared::topics::ALL);
    }
}
