//! Command-line arguments: the options of every command ([`Common`],
//! [`ClockKind`]), each command's arguments and the value parsers they are
//! validated with. Validation that needs no system call happens here
//! (clap); names and files are checked by the commands themselves. The
//! command enums are in `crate::cli`, which re-exports all of this.
mod commands;
mod parse;
mod run;

pub use commands::{
    CleanArgs, DriveArgs, DriveModeArg, EchoArgs, GoalArgs, HzArgs, LaunchArgs, ProfileArgs,
    SimArgs, StatusArgs, StopArgs, TOPICS_HELP, TopicsArgs,
};
pub use parse::{
    MAX_DURATION_S, bounded_duration, duration_in, number_in, parse_duration, size_at_least,
};
pub use run::{
    FleetArgs, Lms151Args, Lms151EmulatorArgs, Nav200Args, Nav200EmulatorArgs, PlannerArgs,
    PlantArgs, ScanPatternArgs, SimClockArgs, TrackerArgs, WheelsArgs, WorldArgs,
};

use clap::{Args, ValueEnum};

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

/// Whether the run's clock was chosen (`--clock` or `AGV_CLOCK`) rather than
/// left at its default: a tool that only looks (`agv view`, `agv record`)
/// then follows the domain instead.
pub fn clock_given() -> bool {
    std::env::var_os("AGV_CLOCK").is_some()
        || std::env::args_os().any(|a| {
            let a = a.to_string_lossy();
            a == "--clock" || a.starts_with("--clock=")
        })
}

/// Which clock stamps and ages are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ClockKind {
    /// CLOCK_MONOTONIC (on the vehicle).
    Wall,
    /// Simulated time from the `clock` topic.
    Sim,
}
