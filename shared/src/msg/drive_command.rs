//! What the planner asks the wheel loop to do.
use super::header::Header;
use super::sample::{sample, wire_enum};
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

wire_enum! {
    /// The command's intent. Zero is `Stop`, so a zeroed sample is safe.
    DriveMode {
        /// Controlled stop at the configured deceleration.
        Stop = 0 => "stop",
        /// Track the speed and heading references.
        Drive = 1 => "drive",
        /// Stop as hard as the drive allows.
        Emergency = 2 => "emergency",
    }
}

wire_enum! {
    /// Where the planner is with its mission. Zero is `Idle`.
    MissionState {
        /// No goal.
        Idle = 0 => "idle",
        /// Driving towards the goal.
        Driving = 1 => "driving",
        /// Deviating from the direct way: around static geometry or a
        /// moving obstacle, or at a changed speed because of one.
        Avoiding = 2 => "avoiding",
        /// Stopped for a moving obstacle or a missing input.
        Waiting = 3 => "waiting",
        /// At the goal, stopped.
        Arrived = 4 => "arrived",
        /// The goal cannot be reached (tangent bug went once round the
        /// blocking obstacle).
        Unreachable = 5 => "unreachable",
    }
}

wire_enum! {
    /// Who sent a command. Zero is `Unknown`.
    CommandOrigin {
        /// Not said.
        Unknown = 0 => "unknown",
        /// A planner decision (`agv replay` recomputes these).
        Planner = 1 => "planner",
        /// An explicit stop: a planner leaving (the launcher latches its
        /// shutdown on `safety/stop` instead).
        Stop = 2 => "stop",
        /// An operator jogging the vehicle (`agv drive`).
        Operator = 3 => "operator",
    }
}

/// Which inputs a decision had: bits of [`DriveCommand::inputs`].
pub mod inputs {
    /// A scan ([`super::DriveCommand::source_stamp_ns`]).
    pub const SCAN: u8 = 1;
    /// A fused pose ([`super::DriveCommand::pose_stamp_ns`]).
    pub const POSE: u8 = 2;
    /// A track list ([`super::DriveCommand::tracks_stamp_ns`]).
    pub const TRACKS: u8 = 4;
    /// A goal from the `goal` topic ([`super::DriveCommand::goal_stamp_ns`]);
    /// without it, the planner's configured goal if any.
    pub const GOAL: u8 = 8;
}

/// Speed and heading reference, as in the thesis (Ch. 3). It names the
/// samples its decision was based on, so a recorded run can be replayed
/// decision by decision (`agv replay`) and latency measured end to end.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::DriveCommand.v2")]
pub struct DriveCommand {
    /// Sequence number and when the command was decided.
    pub header: Header,
    /// After this the wheel loop treats the command as missing and stops, ns.
    pub valid_until_ns: u64,
    /// Stamp of the scan the decision was based on, ns (the command's own
    /// stamp without one); for end-to-end latency.
    pub source_stamp_ns: u64,
    /// Stamp of the fused pose it used, ns.
    pub pose_stamp_ns: u64,
    /// Stamp of the track list it used (that of its scan), ns.
    pub tracks_stamp_ns: u64,
    /// Stamp of the goal sample it used, ns.
    pub goal_stamp_ns: u64,
    /// Forward speed reference, m/s.
    pub speed_mps: f32,
    /// Heading reference in the world frame, rad.
    pub heading_rad: f32,
    /// [`DriveMode`] as `u8`.
    pub mode: u8,
    /// [`MissionState`] as `u8`.
    pub mission: u8,
    /// Which of the stamps above name an input: [`inputs`] bits.
    pub inputs: u8,
    /// [`CommandOrigin`] as `u8`.
    pub origin: u8,
    /// Explicit padding.
    pub _reserved: [u8; 4],
}
sample!(DriveCommand, "agv::DriveCommand.v2", size = 72, align = 8);

impl DriveCommand {
    /// The mode; an unknown byte reads as an emergency stop.
    pub fn mode(&self) -> DriveMode {
        DriveMode::try_from(self.mode).unwrap_or(DriveMode::Emergency)
    }

    /// Who sent it; an unknown byte reads as `Unknown`.
    pub fn origin(&self) -> CommandOrigin {
        CommandOrigin::try_from(self.origin).unwrap_or(CommandOrigin::Unknown)
    }

    /// The mission state; an unknown byte reads as `Idle`.
    pub fn mission(&self) -> MissionState {
        MissionState::try_from(self.mission).unwrap_or(MissionState::Idle)
    }
}
