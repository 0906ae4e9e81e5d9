//! The arguments of the services `agv run` starts.
use super::parse::{
    command_validity_cap, duration_in, number_in, online_cpu, parse_pose, parse_reflectors,
    parse_xy, scan_frequency,
};
use crate::supervisor::launchfile::{MAX_TIME_SCALE, MIN_TIME_SCALE};
use clap::Args;
use std::time::Duration;

/// `agv run planner`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "The goal is the newest on the `goal` topic (agv goal X Y), else --goal, \
else the scenario's."
)]
pub struct PlannerArgs {
    /// Goal in the world frame, X,Y (m).
    #[arg(long, value_parser = parse_xy, allow_hyphen_values = true)]
    pub goal: Option<(f64, f64)>,
    /// Take cruise speed, top speed, planning range and goal from this
    /// scenario file (simulation).
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// Vehicle parameters (TOML); default: the thesis vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// The work comes from the fleet service (VDA 5050 orders as routes):
    /// no goal of the scenario's or --goal's is driven to.
    #[arg(long, value_name = "BOOL", default_value_t = false, action = clap::ArgAction::Set, conflicts_with = "goal")]
    pub fleet: bool,
}

/// `agv run fleet`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Secrets are read from files, never from the command line: --tls-ca, --tls-cert/--tls-key, --credentials (TOML: username = \"...\", password = \"...\")."
)]
pub struct FleetArgs {
    /// The master control's broker: mqtt://HOST:PORT (plain, for a broker
    /// on the vehicle's own loopback) or mqtts://HOST:PORT (TLS).
    #[arg(long, value_name = "URL")]
    pub broker: String,
    /// The vehicle's manufacturer (the topics' third level).
    #[arg(long)]
    pub manufacturer: String,
    /// The vehicle's serial number (A-Z a-z 0-9 _ . : -).
    #[arg(long)]
    pub serial_number: String,
    /// The topics' first level.
    #[arg(long, default_value = "uagv")]
    pub interface_name: String,
    /// Vehicle parameters (TOML; geometry and speeds for the factsheet,
    /// the planner's goal tolerance for nodes without a deviation).
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// PEM file: the CA that signed the broker's certificate (mqtts://).
    #[arg(long, value_name = "FILE")]
    pub tls_ca: Option<std::path::PathBuf>,
    /// PEM file: this vehicle's client certificate (with --tls-key).
    #[arg(long, value_name = "FILE", requires = "tls_key")]
    pub tls_cert: Option<std::path::PathBuf>,
    /// PEM file: the client certificate's private key.
    #[arg(long, value_name = "FILE", requires = "tls_cert")]
    pub tls_key: Option<std::path::PathBuf>,
    /// TOML file with `username` and `password` for the broker.
    #[arg(long, value_name = "FILE")]
    pub credentials: Option<std::path::PathBuf>,
}

/// `agv run tracker`.
#[derive(Debug, Clone, Args)]
pub struct TrackerArgs {
    /// Parameters (TOML; its `[tracker]` section); default: the thesis'.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// A fused pose farther than this from a scan's stamp is not used, ms
    /// (1 to 1000: the poses kept for matching span 1 s) [default: the
    /// parameters' `tracker.pose_tolerance_ms`, 100].
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub pose_tolerance_ms: Option<u64>,
}

/// `agv run world`.
#[derive(Debug, Clone, Args)]
pub struct WorldArgs {
    /// The scenario file (format v1).
    #[arg(long)]
    pub scenario: std::path::PathBuf,
    /// Where the emulated LMS-151 listens.
    #[arg(long, default_value = "127.0.0.1:2111")]
    pub lms_listen: String,
    /// Path to link to the emulated NAV-200's serial line (a pty).
    #[arg(long, default_value = "/tmp/agv-nav200")]
    pub nav_link: std::path::PathBuf,
    /// Parameters (TOML): the footprint the run is judged with, the
    /// scanner's mount; default: the thesis vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Scanner mount on the vehicle: X,Y (m from the axle midpoint)
    /// [default: the parameters' `lms151.mount_x_m`, `mount_y_m`].
    #[arg(long, value_parser = parse_xy, allow_hyphen_values = true)]
    pub lms_mount: Option<(f64, f64)>,
    /// Write the run report (SCENARIOS.md format) here when the goal is
    /// reached, the time limit passes, or the world stops.
    #[arg(long, value_name = "FILE")]
    pub report: Option<std::path::PathBuf>,
}

/// `agv run nav200`.
#[derive(Debug, Clone, Args)]
pub struct Nav200Args {
    /// Parameters (TOML; its `[nav200]` section); default: the thesis'.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// The serial port (a pty path or a link to one in simulation).
    #[arg(long, default_value = "/dev/ttyUSB0")]
    pub port: std::path::PathBuf,
}

/// `agv run nav200-emulator`.
#[derive(Debug, Clone, Args)]
pub struct Nav200EmulatorArgs {
    /// Make this path a symbolic link to the pty's slave side.
    #[arg(long)]
    pub link: std::path::PathBuf,
    /// Reflector positions, X,Y;X,Y;... (m); default: 12 on a 15 m ring.
    // `std::vec::Vec`, spelt out: clap takes a plain `Option<Vec<T>>` for
    // many values of T and panics on access when the parser returns a Vec.
    #[arg(long, value_parser = parse_reflectors, allow_hyphen_values = true)]
    pub reflectors: Option<std::vec::Vec<(f64, f64)>>,
    /// 1-sigma bearing noise, degrees.
    #[arg(long, default_value_t = 0.1, value_parser = number_in(0.0, 10.0))]
    pub bearing_noise_deg: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Fault injection: junk bytes before every n-th reply.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub garbage_every: Option<u64>,
}

/// `agv run lms151`.
#[derive(Debug, Clone, Args)]
pub struct Lms151Args {
    /// The device, HOST:PORT (the LMS-151's host port is 2111).
    #[arg(long, default_value = "192.168.0.1:2111")]
    pub device: String,
    /// Parameters (TOML; its `[lms151]` section); default: the thesis'.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Scan frequency: 25 (0.25 deg, 1081 beams) or 50 (0.5 deg, 541
    /// beams) [default: the parameters' `lms151.frequency_hz`, 25].
    #[arg(long, value_parser = scan_frequency)]
    pub frequency_hz: Option<u32>,
    /// Scanner mount on the vehicle: X,Y,YAW_DEG from the axle midpoint
    /// [default: the parameters' `lms151.mount_*`, 0.45,0,0].
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub mount: Option<(f64, f64, f64)>,
    /// Returns beyond this are marked beyond-range, m [default: the
    /// parameters' `lms151.range_max_m`, 20].
    #[arg(long, value_parser = number_in(0.1, 80.0))]
    pub range_max: Option<f64>,
}

/// `agv run lms151-emulator`.
#[derive(Debug, Clone, Args)]
pub struct Lms151EmulatorArgs {
    /// Address to listen on (loopback unless you mean otherwise).
    #[arg(long, default_value = "127.0.0.1:2111")]
    pub listen: String,
    /// Every beam sees a return at this range, m.
    #[arg(long, default_value_t = 10.0, value_parser = number_in(0.01, 80.0))]
    pub uniform_range: f64,
    /// Fault injection: junk bytes and a cut-short frame before every n-th scan.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub garbage_every: Option<u64>,
}

/// `agv run sim-clock`.
#[derive(Debug, Clone, Args)]
pub struct SimClockArgs {
    /// Simulated seconds per wall second.
    #[arg(long, default_value_t = 1.0, value_parser = number_in(MIN_TIME_SCALE, MAX_TIME_SCALE))]
    pub time_scale: f64,
    /// Simulated time per tick, e.g. 1ms.
    #[arg(long, default_value = "1ms", value_parser = duration_in(1e-6, 1.0))]
    pub tick: Duration,
}

/// `agv run scan-pattern`.
#[derive(Debug, Clone, Args)]
pub struct ScanPatternArgs {
    /// Scans per second.
    #[arg(long, default_value_t = 25.0, value_parser = number_in(0.1, 1000.0))]
    pub rate_hz: f64,
    /// Stop after this many scans (default: until SIGINT/SIGTERM).
    #[arg(long)]
    pub count: Option<u64>,
    /// Device serial number written into every scan, to tell publishers apart.
    #[arg(long, default_value_t = 0x0089_A27F)]
    pub serial: u32,
    /// Instead of the pattern, every beam a valid return at this range, m
    /// (an object that close all around; for protective-field checks).
    #[arg(long, value_parser = number_in(0.01, 80.0))]
    pub uniform_range: Option<f64>,
}

/// `agv run wheels`.
#[derive(Debug, Clone, Args)]
pub struct WheelsArgs {
    /// Vehicle and motor parameters (TOML); default: the thesis vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// Run the loop thread as SCHED_FIFO at this priority (1-99; needs
    /// CAP_SYS_NICE or root).
    #[arg(long, value_parser = clap::value_parser!(i32).range(1..=99))]
    pub rt_priority: Option<i32>,
    /// Pin the loop to this CPU (one of this machine's online CPUs).
    #[arg(long, value_parser = online_cpu)]
    pub cpu: Option<usize>,
    /// Hold /dev/cpu_dma_latency at this many microseconds while running
    /// (as cyclictest does, at 0): the CPUs stay out of deep idle states,
    /// so the loop's wake-up does not wait for a halted vCPU. Default: 0
    /// with --rt-priority, not held without. Costs idle power.
    #[arg(long, value_name = "US")]
    pub cpu_dma_latency_us: Option<u32>,
    /// Do not mlockall (by default memory is locked; a failure is logged).
    #[arg(long)]
    pub no_mlock: bool,
    /// Do not watch the raw scan (bench tests without a scanner only).
    #[arg(long)]
    pub no_protective_field: bool,
    /// A drive command stays valid at most this long after it arrived,
    /// whatever its own valid-until says (10ms to 2s) [default: the
    /// parameters' `wheels.max_command_validity_ms`, 500].
    #[arg(long, value_parser = command_validity_cap)]
    pub max_command_validity: Option<Duration>,
    /// Run even when SCHED_FIFO, mlockall, the CPU pinning or the
    /// cpu_dma_latency hold cannot be had (simulation, development); by
    /// default that is an error (exit 2).
    #[arg(long)]
    pub allow_degraded_rt: bool,
    /// Initial pose before the first NAV fix: X,Y,HEADING_DEG.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true)]
    pub start: Option<(f64, f64, f64)>,
}

/// `agv run plant`.
#[derive(Debug, Clone, Args)]
pub struct PlantArgs {
    /// Vehicle and motor parameters (TOML); default: the thesis vehicle.
    #[arg(long, value_name = "FILE")]
    pub params: Option<std::path::PathBuf>,
    /// The scenario whose encoder noise (and seed) the motor driver's
    /// speeds carry; default: exact speeds.
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<std::path::PathBuf>,
    /// With `--clock sim`: simulated seconds per wall second (the plant
    /// owns simulated time and steps in lock-step with the wheel loop).
    #[arg(long, default_value_t = 1.0, value_parser = number_in(MIN_TIME_SCALE, MAX_TIME_SCALE))]
    pub time_scale: f64,
    /// Start pose: X,Y,HEADING_DEG.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true, default_value = "0,0,0")]
    pub start: (f64, f64, f64),
    /// With `--clock sim`: how long (wall) a step waits for the wheel
    /// loop's command before applying 0 V and moving on.
    #[arg(long, default_value = "5ms", value_parser = duration_in(0.0, 1.0))]
    pub lockstep_budget: Duration,
    /// With `--clock sim`: before simulated time runs 10 ms past a scan,
    /// wait up to this long (wall) for the planner's drive command answering
    /// it, so a loaded machine slows the simulation down rather than the
    /// planner falling behind it; 0 = do not wait.
    #[arg(long, default_value = "0ms", value_parser = duration_in(0.0, 10.0))]
    pub pace_planner: Duration,
}
