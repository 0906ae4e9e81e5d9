//! The heartbeat every service sends at 10 Hz, so the launcher and
//! `agv status` can tell a live service from a hung one.
use crate::clock::{MonotonicClock, Stamp};
use crate::msg::{Heartbeat, ServiceState};
use crate::topics::HEARTBEAT;
use crate::transport::{Publisher, TransportError};
use core::time::Duration;
use iceoryx2::prelude::*;

/// Time between heartbeats.
pub const HEARTBEAT_PERIOD: Duration = Duration::from_millis(100);

/// Sends a heartbeat when one is due; call it from the service's loop.
pub struct HeartbeatSender {
    publisher: Publisher<Heartbeat>,
    template: Heartbeat,
    next_due_ns: u64,
}

impl HeartbeatSender {
    /// A sender for the service called `service`.
    pub fn new(node: &Node<ipc::Service>, service: &str) -> Result<Self, TransportError> {
        Ok(Self {
            publisher: Publisher::new(node, &HEARTBEAT)?,
            template: Heartbeat::new(service, std::process::id()),
            next_due_ns: 0,
        })
    }

    /// Sends one if the period has passed (judged on wall time, so it keeps
    /// beating while simulated time is paused). `stamp` is the run's clock.
    pub fn beat(
        &mut self,
        stamp: Stamp,
        state: ServiceState,
        cycles: u64,
        errors: u64,
    ) -> Result<bool, TransportError> {
        let wall = MonotonicClock::now_ns();
        if wall < self.next_due_ns {
            return Ok(false);
        }
        self.next_due_ns = wall + HEARTBEAT_PERIOD.as_nanos() as u64;
        let beat = Heartbeat {
            wall_ns: wall,
            cycles,
            errors,
            state: state.into(),
            ..self.template
        };
        self.publisher.publish(beat, stamp)?;
        Ok(true)
    }
}
