//! What every command opens first: the domain, a node in it, the run's clock.
use crate::args::{ClockKind, Common};
use crate::exit::{self, Failure};
use agv_shared::clock::{MonotonicClock, RunClock, SimClock};
use agv_shared::domain::Domain;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use anyhow::Context as _;
use core::time::Duration;
use iceoryx2::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// An open domain with this process's node and clock.
pub struct Context {
    /// The domain.
    pub domain: Domain,
    /// This process's iceoryx2 node.
    pub node: Node<ipc::Service>,
    /// The run's clock.
    pub clock: RunClock,
    stopping: AtomicBool,
    /// Last field: dropped after the node and the clock's subscriber.
    _leave: Option<LeaveClean>,
}

/// A tool that found no domain leaves none behind: on drop, once its own
/// node is gone, the domain is removed again unless a live process has
/// joined it meanwhile.
struct LeaveClean(Domain);

impl Drop for LeaveClean {
    fn drop(&mut self) {
        // InUse: someone else started meanwhile; theirs now.
        let _ = self.0.clean(false);
    }
}

impl Context {
    /// Joins the domain named on the command line as node `node_name`. A
    /// simulated clock is read by polling: its owner publishes a tick every
    /// step and should not have to wake every reader.
    pub fn open(common: &Common, node_name: &str) -> Result<Self, Failure> {
        Self::join(common, node_name, false)
    }

    /// Like [`Context::open`] for a tool that only looks or asks (`status`,
    /// `topics`, `echo`, `hz`, `goal`, `drive`): if the domain did not exist,
    /// it is removed again when the tool ends (nothing left in /dev/shm).
    pub fn open_tool(common: &Common, node_name: &str) -> Result<Self, Failure> {
        let domain = Domain::new(&common.domain).map_err(exit::config)?;
        let existed = domain.root_dir().exists();
        let mut ctx = Self::join(common, node_name, false)?;
        if !existed {
            ctx._leave = Some(LeaveClean(domain));
        }
        Ok(ctx)
    }

    /// Like [`Context::open`], but a simulated clock's subscriber listens
    /// for ticks: for the one process that sleeps until the next tick (the
    /// wheel loop in lock-step with the plant).
    pub fn open_waking_on_clock(common: &Common, node_name: &str) -> Result<Self, Failure> {
        Self::join(common, node_name, true)
    }

    fn join(common: &Common, node_name: &str, wake_on_ticks: bool) -> Result<Self, Failure> {
        let domain = Domain::new(&common.domain).map_err(exit::config)?;
        // A directory another user owns or may write is bad configuration
        // (exit 1), not a fault of the run.
        domain.ensure_root().map_err(exit::config)?;
        let node = domain
            .node(node_name)
            .with_context(|| format!("joining domain {}", domain.name()))
            .map_err(exit::runtime)?;
        let clock = match common.clock {
            ClockKind::Wall => RunClock::Wall(MonotonicClock),
            ClockKind::Sim => {
                let ticks = if wake_on_ticks {
                    Subscriber::new(&node, &topics::CLOCK)
                } else {
                    Subscriber::polling(&node, &topics::CLOCK)
                };
                RunClock::Sim(Box::new(SimClock::new(ticks.map_err(exit::runtime)?)))
            }
        };
        Ok(Self {
            domain,
            node,
            clock,
            stopping: AtomicBool::new(false),
            _leave: None,
        })
    }

    /// Waits up to `timeout` for iceoryx2 events; false once SIGINT or
    /// SIGTERM arrived, and every time after: iceoryx2 reports a signal to
    /// one `Node::wait` only, and a driver deep in a retry loop asks more
    /// than once on its way out (a swallowed SIGTERM kept the NAV-200
    /// driver polling until the launcher's SIGKILL).
    pub fn keep_running(&self, timeout: Duration) -> bool {
        if self.stopping.load(Ordering::Relaxed) {
            return false;
        }
        if self.node.wait(timeout).is_err() {
            self.stopping.store(true, Ordering::Relaxed);
            return false;
        }
        true
    }
}
