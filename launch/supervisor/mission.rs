//! What the launcher watches of a simulated mission: the planner's mission
//! state (arrived, unreachable), the scenario's time limit, and a progress
//! line (time, position, speed, distance to goal, tracks, mission state).
use agv_shared::msg::{DriveCommand, FusedPose, MissionState, TrackList};
use agv_shared::topics;
use agv_shared::transport::{Subscriber, TransportError};
use iceoryx2::prelude::*;
use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};

/// How a mission ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The planner says arrived.
    Arrived,
    /// The planner gave up.
    Unreachable,
    /// Simulated time passed the scenario's limit.
    TimeLimit,
}

/// The launcher's view of the mission.
pub struct MissionWatch {
    commands: Subscriber<DriveCommand>,
    poses: Subscriber<FusedPose>,
    tracks: Subscriber<TrackList>,
    goal: [f64; 2],
    time_limit_s: f64,
    mission: MissionState,
    pose: Option<FusedPose>,
    track_count: u32,
    next_print: Instant,
    terminal: bool,
}

impl MissionWatch {
    /// Watches the domain of `node` for a mission to `goal`.
    pub fn new(
        node: &Node<ipc::Service>,
        goal: [f64; 2],
        time_limit_s: f64,
    ) -> Result<Self, TransportError> {
        Ok(Self {
            commands: Subscriber::polling(node, &topics::DRIVE_COMMAND)?,
            poses: Subscriber::polling(node, &topics::POSE_FUSED)?,
            tracks: Subscriber::polling(node, &topics::TRACKS)?,
            goal,
            time_limit_s,
            mission: MissionState::Idle,
            pose: None,
            track_count: 0,
            next_print: Instant::now(),
            terminal: std::io::stderr().is_terminal(),
        })
    }

    /// Takes in what arrived; the end of the mission once there is one.
    pub fn poll(&mut self) -> Result<Option<End>, TransportError> {
        let mut arrived = false;
        let mut unreachable = false;
        self.commands.drain(|c| {
            self.mission = c.mission();
            arrived |= self.mission == MissionState::Arrived;
            unreachable |= self.mission == MissionState::Unreachable;
        })?;
        if let Some(p) = self.poses.poll_latest()? {
            self.pose = Some(p);
        }
        if let Some(t) = self.tracks.poll_latest()? {
            self.track_count = t.count;
        }
        if Instant::now() >= self.next_print {
            self.print();
            self.next_print += if self.terminal {
                Duration::from_millis(500)
            } else {
                Duration::from_secs(10)
            };
        }
        Ok(if arrived {
            Some(End::Arrived)
        } else if unreachable {
            Some(End::Unreachable)
        } else if self.sim_time_s() > self.time_limit_s {
            Some(End::TimeLimit)
        } else {
            None
        })
    }

    fn sim_time_s(&self) -> f64 {
        self.pose.map_or(0.0, |p| p.header.stamp_ns as f64 * 1e-9)
    }

    fn print(&self) {
        let line = match self.pose {
            Some(p) => format!(
                "t {:6.1} s  at ({:6.2}, {:6.2})  v {:4.2} m/s  goal {:5.1} m  tracks {:2}  {}",
                self.sim_time_s(),
                p.x_m,
                p.y_m,
                p.v_mps,
                (self.goal[0] - p.x_m).hypot(self.goal[1] - p.y_m),
                self.track_count,
                self.mission
            ),
            None => "waiting for the first pose ...".to_owned(),
        };
        let mut err = std::io::stderr().lock();
        let _ = if self.terminal {
            write!(err, "\r{line:<90}")
        } else {
            writeln!(err, "progress: {line}")
        };
        let _ = err.flush();
    }

    /// Ends the progress line.
    pub fn finish(&self) {
        if self.terminal {
            self.print();
            eprintln!();
        }
    }
}
