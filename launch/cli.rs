//! The command line: the command enums. Each command's arguments, the
//! options of every command and the value parsers are in [`crate::args`],
//! re-exported here.
pub use crate::args::{
    CleanArgs, ClockKind, Common, DriveArgs, DriveModeArg, EchoArgs, FleetArgs, GoalArgs, HzArgs,
    LaunchArgs, Lms151Args, Lms151EmulatorArgs, MAX_DURATION_S, Nav200Args, Nav200EmulatorArgs,
    PlannerArgs, PlantArgs, ProfileArgs, ScanPatternArgs, SimArgs, SimClockArgs, StatusArgs,
    StopArgs, TOPICS_HELP, TopicsArgs, TrackerArgs, WheelsArgs, WorldArgs, bounded_duration,
    duration_in, number_in, parse_duration,
};
pub use crate::supervisor::launchfile::{MAX_TIME_SCALE, MIN_TIME_SCALE};
use clap::{Parser, Subcommand};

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
    /// The fleet service: VDA 5050 2.1.0 over MQTT to a master control;
    /// orders become the planner's routes, the vehicle's state goes back.
    Fleet(FleetArgs),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cli_definition_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
