//! Command-line definitions. Validation that needs no system call happens
//! here (clap); names and files are checked by the commands themselves.
pub use crate::launchfile::{MAX_TIME_SCALE, MIN_TIME_SCALE};
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::time::Duration;

/// Topics, for the help texts (a test keeps this in step with the registry).
pub const TOPICS_HELP: &str = "Topics: scan/front, pose/nav, pose/fused, pose/true, tracks, goal, drive/command, \
wheels/state, motor/command, motor/feedback, heartbeat, launcher/state, safety/stop, clock";

const EXAMPLES: &str = "\
Examples:
  agv run scan-pattern --rate-hz 25 &     # a stand-in scanner in domain 'agv'
  agv topics                              # what is publishing
  agv hz scan/front                       # rate and age, once a second
  agv echo scan/front --count 1 --json    # one sample, every field
  agv --domain test1 clean                # remove domain test1's shared memory

Exit codes: 0 success or clean stop (SIGINT/SIGTERM), 1 bad configuration or
usage (nothing started), 2 runtime fault. Logs go to stderr; RUST_LOG=debug
for more.";

/// agv: autonomy stack for differential-drive AGVs, as iceoryx2 microservices.
#[derive(Debug, Parser)]
#[command(name = "agv", version, about, long_about = None, propagate_version = true, after_help = EXAMPLES)]
pub struct Cli {
    /// Options every command takes.
    #[command(flatten)]
    pub common: Common,
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// Options of every command.
#[derive(Debug, Clone, Args)]
pub struct Common {
    /// The system to talk to: its own iceoryx2 prefix and root path, so
    /// several systems (and parallel tests) on one host never see each other.
    #[arg(long, global = true, env = "AGV_DOMAIN", default_value = agv_shared::domain::DEFAULT_DOMAIN)]
    pub domain: String,
    /// The run's clock: the monotonic wall clock, or the simulator's clock
    /// published on the `clock` topic.
    #[arg(long, global = true, env = "AGV_CLOCK", value_enum, default_value_t = ClockKind::Wall)]
    pub clock: ClockKind,
}

/// Which clock stamps and ages are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ClockKind {
    /// CLOCK_MONOTONIC (on the vehicle).
    Wall,
    /// Simulated time from the `clock` topic.
    Sim,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run one service as this process.
    Run {
        /// The service.
        #[command(subcommand)]
        service: RunService,
    },
    /// List the domain's topics with their live publishers and subscribers.
    Topics(TopicsArgs),
    /// Print the samples arriving on a topic.
    Echo(EchoArgs),
    /// Print a topic's rate and the age of its newest sample, once a second.
    Hz(HzArgs),
    /// Remove the domain's shared memory and directories completely.
    Clean(CleanArgs),
    /// Every live service of the domain: pid, state, heartbeat age, counters.
    Status(StatusArgs),
    /// Run and supervise every service of a launch file.
    Launch(LaunchArgs),
    /// Run a scenario in one process (world, plant, sensors, tracker,
    /// planner, wheel controller) on simulated time, as fast as the CPU
    /// allows, and judge it. Deterministic for the scenario's seed.
    Sim(SimArgs),
    /// Check a scenario file (format v1) and summarise it.
    Scenario {
        /// The scenario file.
        file: std::path::PathBuf,
    },
    /// Send the planner a goal (world frame, m).
    Goal(GoalArgs),
    /// Publish drive commands (speed, heading) at a rate: jog the vehicle.
    Drive(DriveArgs),
    /// The operator's emergency stop: latched in the wheel loop (it holds
    /// against every drive command) until `agv release`.
    Stop(StopArgs),
    /// Release the operator's emergency stop.
    Release(StopArgs),
    /// Record the domain's topics into an MCAP file (Foxglove opens it).
    Record(crate::record::RecordArgs),
    /// Serve the domain's topics live to Foxglove (WebSocket protocol).
    #[cfg(feature = "live")]
    View(crate::record::live::ViewArgs),
    /// Draw a run's trajectory, two runs overlaid, or a controller profile
    /// (SVG).
    Plot(crate::plot::PlotArgs),
    /// Feed a recording's scans and poses through the tracker and planner
    /// again and compare their outputs with the recorded ones.
    Replay(crate::replay::ReplayArgs),
    /// Drive the thesis' 20 s speed and turn profile (Figs. 5.2-5.6) through
    /// the servo and the plant model, in process, and report the errors.
    Profile(ProfileArgs),
}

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

/// The services `agv run` can start.
#[derive(Debug, Subcommand)]
pub enum RunService {
    /// The recorder (`agv record`) as a supervised service.
    Record(crate::record::RecordArgs),
    /// Publish a deterministic synthetic scan (for tests and tool checks):
    /// every field is a function of the sequence number.
    ScanPattern(ScanPatternArgs),
    /// Own simulated time: publish it on the `clock` topic, paced to wall
    /// time times a scale factor. Other processes follow with `--clock sim`.
    SimClock(SimClockArgs),
    /// The 1 kHz wheel loop: servo, pose fusion, safe stop (hard real time).
    Wheels(WheelsArgs),
    /// The simulated motor driver and vehicle (two BLDC motors, the
    /// differential drive); with `--clock sim` it owns simulated time.
    Plant(PlantArgs),
    /// The LMS-151 driver: SOPAS CoLa-A over TCP to the device (or its
    /// emulator), scans published on scan/front.
    Lms151(Lms151Args),
    /// An LMS-151 on loopback TCP, speaking CoLa-A as the device does, with
    /// a synthetic scene until the simulated world feeds it.
    Lms151Emulator(Lms151EmulatorArgs),
    /// The tracker: clusters every scan, tracks obstacles with Kalman
    /// filters, publishes the track list.
    Tracker(TrackerArgs),
    /// The planner: tangent bug round static geometry, the moving-obstacle
    /// policy for tracked people, goal and arrival; publishes drive commands.
    Planner(PlannerArgs),
    /// The simulated world of a scenario: it moves the obstacles on the
    /// run's clock and serves an LMS-151 (TCP) and a NAV-200 (pty) that see
    /// it from the plant's true pose.
    World(WorldArgs),
    /// The NAV-200 driver: binary telegrams over RS-232 (a pty in sim),
    /// fixes published on pose/nav.
    Nav200(Nav200Args),
    /// A NAV-200 on a pseudo-terminal, locating itself from reflector
    /// bearings around the simulated plant's true pose.
    Nav200Emulator(Nav200EmulatorArgs),
}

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

/// `agv run tracker`.
#[derive(Debug, Clone, Args)]
pub struct TrackerArgs {
    /// A fused pose farther than this from a scan's stamp is not used, ms
    /// (1 to 1000: the poses kept for matching span 1 s).
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=1000))]
    pub pose_tolerance_ms: u64,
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
    /// Scanner mount on the vehicle: X,Y (m from the axle midpoint).
    #[arg(long, default_value = "0.45,0", value_parser = parse_xy, allow_hyphen_values = true)]
    pub lms_mount: (f64, f64),
    /// Write the run report (SCENARIOS.md format) here when the goal is
    /// reached, the time limit passes, or the world stops.
    #[arg(long, value_name = "FILE")]
    pub report: Option<std::path::PathBuf>,
}

fn parse_xy(text: &str) -> Result<(f64, f64), String> {
    match parse_points(text)?[..] {
        [p] => Ok(p),
        _ => Err(format!("{text:?} is not X,Y")),
    }
}

/// `agv run nav200`.
#[derive(Debug, Clone, Args)]
pub struct Nav200Args {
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

/// At least one reflector: an empty list is a mistake, not "none".
fn parse_reflectors(text: &str) -> Result<Vec<(f64, f64)>, String> {
    let points = parse_points(text)?;
    if points.is_empty() {
        return Err(format!(
            "{text:?} has no X,Y: give X,Y;X,Y;... or omit the option for the default ring"
        ));
    }
    Ok(points)
}

fn parse_points(text: &str) -> Result<Vec<(f64, f64)>, String> {
    text.split(';')
        .filter(|p| !p.trim().is_empty())
        .map(|p| {
            let xy: Vec<f64> = p
                .split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| format!("{p:?} is not X,Y"))?;
            match xy[..] {
                [x, y] if x.is_finite() && y.is_finite() => Ok((x, y)),
                _ => Err(format!("{p:?} is not X,Y")),
            }
        })
        .collect()
}

/// `agv run lms151`.
#[derive(Debug, Clone, Args)]
pub struct Lms151Args {
    /// The device, HOST:PORT (the LMS-151's host port is 2111).
    #[arg(long, default_value = "192.168.0.1:2111")]
    pub device: String,
    /// Scan frequency: 25 (0.25 deg, 1081 beams) or 50 (0.5 deg, 541 beams).
    #[arg(long, default_value_t = 25, value_parser = scan_frequency)]
    pub frequency_hz: u32,
    /// Scanner mount on the vehicle: X,Y,YAW_DEG from the axle midpoint.
    #[arg(long, value_parser = parse_pose, allow_hyphen_values = true, default_value = "0.45,0,0")]
    pub mount: (f64, f64, f64),
    /// Returns beyond this are marked beyond-range, m.
    #[arg(long, default_value_t = 20.0, value_parser = number_in(0.1, 80.0))]
    pub range_max: f64,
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
    /// whatever its own valid-until says (10ms to 2s).
    #[arg(long, default_value = "500ms", value_parser = command_validity_cap)]
    pub max_command_validity: Duration,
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

fn scan_frequency(text: &str) -> Result<u32, String> {
    match text {
        "25" => Ok(25),
        "50" => Ok(50),
        _ => Err(format!("{text:?}: the LMS-151 scans at 25 or 50 Hz")),
    }
}

fn parse_pose(text: &str) -> Result<(f64, f64, f64), String> {
    let parts: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{text:?} is not X,Y,HEADING_DEG"))?;
    match parts[..] {
        [x, y, h] if parts.iter().all(|v| v.is_finite()) => Ok((x, y, h)),
        _ => Err(format!("{text:?} is not X,Y,HEADING_DEG")),
    }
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

/// Any finite number (NaN, inf and 1e400 are not).
fn finite(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(format!("{text:?} is not a finite number")),
    }
}

/// A number from `lo` to `hi` (inclusive): every rate, scale and size on the
/// command line has a range, so 1e300 or 1e-300 is an error naming the
/// input rather than an overflow later.
pub fn number_in(
    lo: f64,
    hi: f64,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text: &str| match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (lo..=hi).contains(&v) => Ok(v),
        _ => Err(format!("{text:?} is not a number from {lo} to {hi}")),
    }
}

/// A duration (as [`parse_duration`]) from `lo_s` to `hi_s` seconds.
pub fn duration_in(
    lo_s: f64,
    hi_s: f64,
) -> impl Fn(&str) -> Result<Duration, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        let d = parse_duration(text)?;
        if (lo_s..=hi_s).contains(&d.as_secs_f64()) {
            Ok(d)
        } else {
            Err(format!(
                "{text:?} is not a duration from {lo_s} s to {hi_s} s"
            ))
        }
    }
}

/// A duration (as [`parse_duration`]) of at most `MAX_MS` milliseconds.
pub fn bounded_duration<const MAX_MS: u64>(text: &str) -> Result<Duration, String> {
    duration_in(0.0, MAX_MS as f64 / 1000.0)(text)
}

/// A CPU this process may run on (online, and in its affinity mask: a
/// CPU set or cgroup may leave gaps).
fn online_cpu(text: &str) -> Result<usize, String> {
    // SAFETY: cpu_set_t is plain data; sched_getaffinity fills it for this
    // process; CPU_ISSET is only asked for indices inside the set.
    let allowed: Vec<usize> = unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        if libc::sched_getaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return Err(format!("{text:?}: cannot read this process's CPU set"));
        }
        (0..8 * core::mem::size_of::<libc::cpu_set_t>())
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    };
    match text.trim().parse::<usize>() {
        Ok(cpu) if allowed.contains(&cpu) => Ok(cpu),
        _ => Err(format!(
            "{text:?} is not a CPU this process may run on (allowed: {allowed:?})"
        )),
    }
}

/// The range of `--max-command-validity`.
fn command_validity_cap(text: &str) -> Result<Duration, String> {
    duration_in(0.01, 2.0)(text)
}

/// Longest duration anything takes on the command line, s (about 115
/// days): longer ones are typos, and would overflow the clock arithmetic.
pub const MAX_DURATION_S: f64 = 1e7;

/// Parses `250ms`, `5s`, `2m` or plain seconds (`1.5`), at most
/// [`MAX_DURATION_S`].
pub fn parse_duration(text: &str) -> Result<Duration, String> {
    let (number, scale) = if let Some(n) = text.strip_suffix("ms") {
        (n, 1e-3)
    } else if let Some(n) = text.strip_suffix('s') {
        (n, 1.0)
    } else if let Some(n) = text.strip_suffix('m') {
        (n, 60.0)
    } else {
        (text, 1.0)
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 && v * scale <= MAX_DURATION_S => {
            Ok(Duration::from_secs_f64(v * scale))
        }
        _ => Err(format!(
            "{text:?} is not a duration from 0 to {MAX_DURATION_S} s (e.g. 250ms, 5s, 2m)"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_parse_with_units() {
        assert_eq!(parse_duration("250ms"), Ok(Duration::from_millis(250)));
        assert_eq!(parse_duration("5s"), Ok(Duration::from_secs(5)));
        assert_eq!(parse_duration("2m"), Ok(Duration::from_secs(120)));
        assert_eq!(parse_duration("1.5"), Ok(Duration::from_millis(1500)));
        assert!(parse_duration("-1s").is_err());
        assert!(parse_duration("soon").is_err());
        assert!(parse_duration("1e300s").is_err(), "no overflow panic");
        assert!(duration_in(0.001, 10.0)("3600s").is_err());
        assert!(number_in(0.1, 1000.0)("1e-300").is_err());
        assert!(number_in(0.1, 1000.0)("NaN").is_err());
    }

    #[test]
    fn topics_help_names_every_topic() {
        let listed = TOPICS_HELP.trim_start_matches("Topics: ");
        let listed: Vec<&str> = listed.split(", ").collect();
        assert_eq!(listed, agv_shared::topics::ALL);
    }

    #[test]
    fn cli_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
