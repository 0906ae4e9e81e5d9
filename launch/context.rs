//! What every command opens first: the domain, a node in it, the run's clock.
use crate::cli::{ClockKind, Common};
use crate::exit::{self, Failure};
use agv_shared::clock::{MonotonicClock, RunClock, SimClock};
use agv_shared::domain::Domain;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use anyhow::Context as _;
use iceoryx2::prelude::*;

/// An open domain with this process's node and clock.
pub struct Context {
    /// The domain.
    pub domain: Domain,
    /// This process's iceoryx2 node.
    pub node: Node<ipc::Service>,
    /// The run's clock.
    pub clock: RunClock,
}

impl Context {
    /// Joins the domain named on the command line as node `node_name`.
    pub fn open(common: &Common, node_name: &str) -> Result<Self, Failure> {
        let domain = Domain::new(&common.domain).map_err(exit::config)?;
        let node = domain
            .node(node_name)
            .with_context(|| format!("joining domain {}", domain.name()))
            .map_err(exit::runtime)?;
        let clock = match common.clock {
            ClockKind::Wall => RunClock::Wall(MonotonicClock),
            ClockKind::Sim => RunClock::Sim(Box::new(SimClock::new(
                Subscriber::new(&node, &topics::CLOCK).map_err(exit::runtime)?,
            ))),
        };
        Ok(Self {
            domain,
            node,
            clock,
        })
    }
}
