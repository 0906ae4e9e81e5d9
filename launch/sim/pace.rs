//! The simulated plant waits for the planner: before simulated time runs
//! past a scan by more than the pipeline's allowance, the planner's answer
//! to that scan (a drive command whose `source_stamp_ns` is the scan's) must
//! have arrived, or a wall-time budget must have run out. On a loaded
//! machine the simulation then slows down instead of the planner falling
//! behind simulated time, which at a time-scale of 4 would make it decide
//! on scans four times older than on the vehicle. A planner that misses its
//! budget is taken as absent and no longer waited for (the fault tests kill
//! it, and the vehicle must meet a stale command then) until it answers a
//! scan again.
use agv_shared::msg::{DriveCommand, ScanFrame, inputs};
use agv_shared::topics;
use agv_shared::transport::{Subscriber, TransportError};
use core::time::Duration;
use iceoryx2::prelude::*;
use std::time::Instant;

/// Simulated time the scan-to-command pipeline may take: a quarter of the
/// 40 ms scan period.
const ALLOWANCE_NS: u64 = 10_000_000;

/// Pacing state.
pub struct PlannerPacing {
    scans: Subscriber<ScanFrame>,
    commands: Subscriber<DriveCommand>,
    budget: Duration,
    pending_scan_ns: Option<u64>,
    answered_ns: u64,
    absent: bool,
    /// Scans waited for.
    pub waits: u64,
    /// Budgets that ran out.
    pub timeouts: u64,
}

impl PlannerPacing {
    /// Pacing on `node`'s view of scans and drive commands.
    pub fn new(node: &Node<ipc::Service>, budget: Duration) -> Result<Self, TransportError> {
        Ok(Self {
            scans: Subscriber::polling(node, &topics::SCAN_FRONT)?,
            commands: Subscriber::polling(node, &topics::DRIVE_COMMAND)?,
            budget,
            pending_scan_ns: None,
            answered_ns: 0,
            absent: false,
            waits: 0,
            timeouts: 0,
        })
    }

    fn take_answers(&mut self) -> Result<(), TransportError> {
        let answered = &mut self.answered_ns;
        self.commands.drain(|c| {
            if c.inputs & inputs::SCAN != 0 {
                *answered = (*answered).max(c.source_stamp_ns);
            }
        })?;
        Ok(())
    }

    /// Called before simulated time moves past `now_ns`: returns once the
    /// planner answered the scans due by then, or the budget ran out.
    pub fn before_step(&mut self, now_ns: u64) -> Result<(), TransportError> {
        let pending = &mut self.pending_scan_ns;
        self.scans.drain(|s| {
            *pending = Some(pending.map_or(s.header.stamp_ns, |p| p.max(s.header.stamp_ns)));
        })?;
        let Some(scan_ns) = self.pending_scan_ns else {
            return Ok(());
        };
        if now_ns < scan_ns.saturating_add(ALLOWANCE_NS) {
            return Ok(());
        }
        self.take_answers()?;
        if self.answered_ns >= scan_ns {
            self.absent = false;
            self.pending_scan_ns = None;
            return Ok(());
        }
        if self.absent {
            self.pending_scan_ns = None;
            return Ok(());
        }
        self.waits += 1;
        let deadline = Instant::now() + self.budget;
        while Instant::now() < deadline {
            std::thread::sleep(Duration::from_micros(100));
            self.take_answers()?;
            if self.answered_ns >= scan_ns {
                self.pending_scan_ns = None;
                return Ok(());
            }
        }
        self.timeouts += 1;
        self.absent = true;
        self.pending_scan_ns = None;
        tracing::debug!(
            scan_ns,
            "planner did not answer within its budget: not waiting for it"
        );
        Ok(())
    }
}
