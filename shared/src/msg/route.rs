//! A route to follow, and how far along it the vehicle is. The fleet
//! service turns the released part (the base) of a VDA 5050 order into a
//! [`Route`]; the planner follows it and reports [`RouteProgress`]. The
//! route lives in the planner, so the vehicle goes on driving its base
//! while the fleet service restarts or the broker is away.
use super::header::Header;
use super::sample::{sample, wire_enum};
use crate::serde_array;
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

/// Nodes a route holds (the factsheet's protocol limit for a base).
pub const ROUTE_CAPACITY: usize = 64;

/// One node to pass or stop at.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
pub struct RouteNode {
    /// World x, m.
    pub x_m: f64,
    /// World y, m.
    pub y_m: f64,
    /// The node counts as passed within this distance, m (> 0).
    pub allowed_deviation_m: f32,
    /// Speed limit on the edge leading to this node, m/s; 0 when the edge
    /// sets none (the vehicle's own cruise speed then).
    pub max_speed_mps: f32,
    /// Stop at this node and hold this long (a `wait` action), s; 0 to
    /// pass through (the route's last node is always stopped at).
    pub hold_s: f32,
    /// The order's `sequenceId` of this node.
    pub sequence_id: u32,
}

/// What the fleet service wants driven: the released nodes, in order.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::Route.v1")]
pub struct Route {
    /// Sequence number and when the route was issued.
    pub header: Header,
    /// Changes with every accepted order, order update and cancel; a
    /// route with the same id again only carries a changed `paused`.
    pub route_id: u64,
    /// The order the route belongs to (a hash of its `orderId`): an update
    /// keeps it, so the planner keeps the nodes it has passed.
    pub order_tag: u64,
    /// The last node the fleet service knows as passed (for a new order,
    /// its first node, where the vehicle stands): nodes with a sequence id
    /// up to this are not driven to again.
    pub passed_sequence_id: u32,
    /// Nodes in use; 0 is no route (idle, or cancelled: stop).
    pub node_count: u32,
    /// 1 while paused (`startPause`): stop and hold, keep the route.
    pub paused: u8,
    /// Explicit padding.
    pub _reserved: [u8; 7],
    /// The nodes, `node_count` of them.
    #[serde(with = "serde_array")]
    pub nodes: [RouteNode; ROUTE_CAPACITY],
}
sample!(Route, "agv::Route.v1", size = 2096, align = 8);

impl Default for Route {
    fn default() -> Self {
        Self {
            header: Header::default(),
            route_id: 0,
            order_tag: 0,
            passed_sequence_id: 0,
            node_count: 0,
            paused: 0,
            _reserved: [0; 7],
            nodes: [RouteNode::default(); ROUTE_CAPACITY],
        }
    }
}

impl Route {
    /// The nodes in use, with a corrupt count clamped.
    pub fn nodes(&self) -> &[RouteNode] {
        &self.nodes[..(self.node_count as usize).min(ROUTE_CAPACITY)]
    }
}

wire_enum! {
    /// Where the planner is on its route. Zero is `Idle`.
    RouteStatus {
        /// No route (none given, or cancelled).
        Idle = 0 => "idle",
        /// Driving towards the next node.
        Driving = 1 => "driving",
        /// Stopped at a node for its action (`hold_s`).
        Holding = 2 => "holding",
        /// At the route's last node, stopped: waiting for more.
        Done = 3 => "done",
        /// The next node cannot be reached (tangent bug went round the
        /// obstacle in its way): stopped.
        Unreachable = 4 => "unreachable",
        /// Paused: stopped, the route kept.
        Paused = 5 => "paused",
    }
}

/// How far along its route the planner is, at every planner cycle.
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend, Serialize, Deserialize)]
#[repr(C)]
#[type_name("agv::RouteProgress.v1")]
pub struct RouteProgress {
    /// Sequence number and stamp.
    pub header: Header,
    /// The route followed (0: none yet).
    pub route_id: u64,
    /// Its order tag.
    pub order_tag: u64,
    /// The last node passed (sequence id).
    pub passed_sequence_id: u32,
    /// The node being driven to, held at, or found unreachable.
    pub target_sequence_id: u32,
    /// Hold left at the node held at, s.
    pub hold_left_s: f32,
    /// A [`RouteStatus`].
    pub status: u8,
    /// Explicit padding.
    pub _reserved: [u8; 3],
}
sample!(RouteProgress, "agv::RouteProgress.v1", size = 48, align = 8);

impl RouteProgress {
    /// The status; an invalid byte is an error.
    pub fn status(&self) -> Result<RouteStatus, super::sample::InvalidEnum> {
        RouteStatus::try_from(self.status)
    }
}
