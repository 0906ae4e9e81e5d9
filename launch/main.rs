//! `agv`: parse, dispatch, map the outcome to an exit code (see `exit.rs`).
use agv::cli::{Cli, Command, RunService};
use agv::exit::Failure;
use agv::services::{drive, fleet, lms151, nav200, planner, tracker, wheels};
use agv::sim::{lms151_emulator, nav200_emulator, plant, scan_pattern, sim_clock, world};
use agv::{profile, tools};
use clap::Parser;
use std::process::ExitCode;

// Counted, so the wheel loop can publish what its cycle allocates.
#[global_allocator]
static ALLOCATOR: agv::alloc_count::CountingAllocator = agv::alloc_count::CountingAllocator;

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout and succeed; every usage error
            // is exit 1 (clap's own default is 2, which agv keeps for
            // runtime faults).
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    init_logging();
    let outcome = match cli.command {
        Command::Run { service } => match service {
            RunService::Record(args) => agv::record::run(&cli.common, &args),
            RunService::ScanPattern(args) => scan_pattern::run(&cli.common, &args),
            RunService::SimClock(args) => sim_clock::run(&cli.common, &args),
            RunService::Wheels(args) => wheels::run(&cli.common, &args),
            RunService::Plant(args) => plant::run(&cli.common, &args),
            RunService::Lms151(args) => lms151::run(&cli.common, &args),
            RunService::Lms151Emulator(args) => lms151_emulator::run(&args),
            RunService::Nav200(args) => nav200::run(&cli.common, &args),
            RunService::World(args) => world::run(&cli.common, &args),
            RunService::Tracker(args) => tracker::run(&cli.common, &args),
            RunService::Planner(args) => planner::run(&cli.common, &args),
            RunService::Fleet(args) => fleet::run(&cli.common, &args),
            RunService::Nav200Emulator(args) => nav200_emulator::run(&cli.common, &args),
        },
        Command::Topics(args) => tools::topics::run(&cli.common, &args),
        Command::Echo(args) => tools::echo::run(&cli.common, &args),
        Command::Hz(args) => tools::hz::run(&cli.common, &args),
        Command::Clean(args) => tools::clean::run(&cli.common, &args),
        Command::Profile(args) => profile::run(&args),
        Command::Drive(args) => drive::run(&cli.common, &args),
        Command::Goal(args) => tools::goal::run(&cli.common, &args),
        Command::Stop(args) => tools::stop::stop(&cli.common, &args),
        Command::Release(args) => tools::stop::release(&cli.common, &args),
        Command::Launch(args) => agv::supervisor::run(&cli.common, &args),
        Command::Status(args) => tools::status::run(&cli.common, &args),
        Command::Scenario { file } => tools::scenario::run(&file),
        Command::Sim(args) => tools::sim::run(&args),
        Command::Record(args) => agv::record::run(&cli.common, &args),
        Command::Replay(args) => agv::replay::run(&args),
        Command::Plot(args) => agv::plot::run(&args),
        #[cfg(feature = "live")]
        Command::View(args) => agv::record::live::run(&cli.common, &args),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            report(&failure);
            failure.code()
        }
    }
}

fn report(failure: &Failure) {
    let kind = match failure {
        Failure::Config(_) => "configuration error",
        Failure::Runtime(_) => "error",
    };
    eprintln!("agv: {kind}: {:#}", failure.error());
}

fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .init();
}
