//! Following a route: which node to drive to next, when a node counts as
//! passed, holding at a node for its action, and stopping at the route's
//! last node (a VDA 5050 base's decision point) and never beyond it.
//!
//! The follower only chooses the target; the planner drives to it exactly
//! as to a single goal (tangent bug and the moving-obstacle policy between
//! nodes). A node passed through counts once the vehicle is within its
//! deviation; a node stopped at (the last, or one with a hold) counts once
//! the planner has arrived there and stopped. A node the planner finds
//! unreachable stops the route there, reported, not driven round forever.
use crate::planner::Leg;
use agv_shared::geometry::dist;
use agv_shared::msg::{
    Goal, Header, MissionState, ROUTE_CAPACITY, Route, RouteNode, RouteProgress, RouteStatus,
};

/// What the planner should do this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Follow {
    /// No route was ever given: the goal topic (or the configured goal)
    /// decides.
    NoRoute,
    /// Stand still, for this reason (paused, holding, done, unreachable,
    /// cancelled).
    Stop(RouteStatus),
    /// Drive to this goal, so.
    Drive(Goal, Leg),
}

/// Why a route sample was refused (the current route is kept).
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum BadRoute {
    /// A node's position, deviation, speed limit or hold is not a finite,
    /// positive (or zero where allowed) number.
    #[error("route {route_id}: node {index} is not a finite, valid node")]
    Node {
        /// The route.
        route_id: u64,
        /// The node's index.
        index: usize,
    },
    /// Older than the route held (a stale republish): route ids only grow.
    #[error("route {route_id} is older than the route held ({held})")]
    Stale {
        /// The route.
        route_id: u64,
        /// The route held.
        held: u64,
    },
    /// More nodes than the route holds.
    #[error("route {route_id}: {count} nodes, at most {ROUTE_CAPACITY}")]
    Count {
        /// The route.
        route_id: u64,
        /// The count given.
        count: u32,
    },
}

/// The follower's state.
#[derive(Debug, Clone, Default)]
pub struct RouteFollower {
    route: Box<Route>,
    /// Index of the node driven to (or held at); `node_count` when done.
    next: usize,
    passed_sequence_id: u32,
    hold_until_ns: Option<u64>,
    /// Since when a hold under way is paused: a pause stops its clock.
    hold_paused_at: Option<u64>,
    unreachable: bool,
}

fn valid(node: &RouteNode) -> bool {
    node.x_m.is_finite()
        && node.y_m.is_finite()
        && node.allowed_deviation_m.is_finite()
        && node.allowed_deviation_m > 0.0
        && node.max_speed_mps.is_finite()
        && node.max_speed_mps >= 0.0
        && node.hold_s.is_finite()
        && node.hold_s >= 0.0
}

impl RouteFollower {
    /// Whether a route was ever given (from then on, routes decide).
    pub fn engaged(&self) -> bool {
        self.route.route_id != 0
    }

    /// A route sample. The same route again only changes `paused`; a new
    /// one of the same order keeps the nodes passed; a new order starts
    /// after its first node (where the fleet service found the vehicle).
    pub fn on_route(&mut self, route: &Route) -> Result<(), BadRoute> {
        if route.node_count as usize > ROUTE_CAPACITY {
            return Err(BadRoute::Count {
                route_id: route.route_id,
                count: route.node_count,
            });
        }
        if let Some(index) = route.nodes().iter().position(|n| !valid(n)) {
            return Err(BadRoute::Node {
                route_id: route.route_id,
                index,
            });
        }
        if route.route_id == self.route.route_id {
            self.route.paused = route.paused;
            return Ok(());
        }
        if route.route_id < self.route.route_id {
            return Err(BadRoute::Stale {
                route_id: route.route_id,
                held: self.route.route_id,
            });
        }
        let same_order = self.engaged() && route.order_tag == self.route.order_tag;
        let passed = match same_order {
            true => self.passed_sequence_id.max(route.passed_sequence_id),
            false => route.passed_sequence_id,
        };
        let holding_at = self
            .hold_until_ns
            .filter(|_| same_order)
            .and_then(|until| Some((self.current()?.sequence_id, until)));
        *self.route = *route;
        self.passed_sequence_id = passed;
        self.next = self
            .route
            .nodes()
            .iter()
            .position(|n| n.sequence_id > passed)
            .unwrap_or(self.route.nodes().len());
        self.unreachable = false;
        if holding_at.is_none() {
            self.hold_paused_at = None;
        }
        // A hold under way goes on when an update resends its node.
        self.hold_until_ns = holding_at.and_then(|(seq, until)| {
            let at = self
                .route
                .nodes()
                .iter()
                .position(|n| n.sequence_id == seq)?;
            self.next = at;
            Some(until)
        });
        Ok(())
    }

    fn current(&self) -> Option<&RouteNode> {
        self.route.nodes().get(self.next)
    }

    /// Path length from the current node (passed through) to the next
    /// one stopped at: one with a hold, or the last.
    fn to_next_stop(&self) -> f64 {
        let nodes = &self.route.nodes()[self.next.min(self.route.nodes().len())..];
        let mut length = 0.0;
        for pair in nodes.windows(2) {
            length += dist([pair[0].x_m, pair[0].y_m], [pair[1].x_m, pair[1].y_m]);
            if pair[1].hold_s > 0.0 {
                break;
            }
        }
        length
    }

    fn is_last(&self) -> bool {
        self.next + 1 >= self.route.nodes().len()
    }

    /// What to do at `now_ns` with the vehicle at `position` (the latest
    /// fused pose; None when there is none).
    pub fn follow(&mut self, position: Option<[f64; 2]>, now_ns: u64) -> Follow {
        if !self.engaged() {
            return Follow::NoRoute;
        }
        if self.route.node_count == 0 {
            return Follow::Stop(RouteStatus::Idle);
        }
        if self.route.paused != 0 {
            if self.hold_until_ns.is_some() && self.hold_paused_at.is_none() {
                self.hold_paused_at = Some(now_ns);
            }
            return Follow::Stop(RouteStatus::Paused);
        }
        if let (Some(until), Some(at)) = (self.hold_until_ns, self.hold_paused_at.take()) {
            // Resumed: the hold has as long left as when it was paused.
            self.hold_until_ns = Some(until.saturating_add(now_ns.saturating_sub(at)));
        }
        if let Some(until) = self.hold_until_ns {
            if now_ns < until {
                return Follow::Stop(RouteStatus::Holding);
            }
            self.hold_until_ns = None;
            self.next += 1;
        }
        if self.unreachable {
            return Follow::Stop(RouteStatus::Unreachable);
        }
        // Pass every node the vehicle is already within the deviation of
        // (one that is not stopped at).
        while let Some(node) = self.current().copied() {
            let stops = node.hold_s > 0.0 || self.is_last();
            let within = position.is_some_and(|p| {
                dist(p, [node.x_m, node.y_m]) <= f64::from(node.allowed_deviation_m)
            });
            if stops || !within {
                let goal = Goal {
                    header: Header {
                        seq: u64::from(node.sequence_id),
                        stamp_ns: self.route.header.stamp_ns,
                    },
                    x_m: node.x_m,
                    y_m: node.y_m,
                    // Aim inside the deviation when passing, so the
                    // follower moves on before the planner would brake.
                    tolerance_m: match stops {
                        true => node.allowed_deviation_m,
                        false => 0.5 * node.allowed_deviation_m,
                    },
                    ..Goal::default()
                };
                let leg = Leg {
                    pass_through: !stops,
                    max_speed_mps: (node.max_speed_mps > 0.0)
                        .then_some(f64::from(node.max_speed_mps)),
                    beyond_m: if stops { 0.0 } else { self.to_next_stop() },
                };
                return Follow::Drive(goal, leg);
            }
            self.passed_sequence_id = node.sequence_id;
            self.next += 1;
        }
        Follow::Stop(RouteStatus::Done)
    }

    /// The planner's mission after a [`Follow::Drive`] cycle: a node
    /// stopped at is passed once arrived; an unreachable one ends the
    /// route there.
    pub fn after(&mut self, mission: MissionState, now_ns: u64) {
        let Some(node) = self.current().copied() else {
            return;
        };
        match mission {
            MissionState::Arrived => {
                self.passed_sequence_id = node.sequence_id;
                if node.hold_s > 0.0 {
                    self.hold_until_ns =
                        Some(now_ns.saturating_add((f64::from(node.hold_s) * 1e9) as u64));
                } else {
                    self.next += 1;
                }
            }
            MissionState::Unreachable => self.unreachable = true,
            _ => {}
        }
    }

    /// Where the follower is, for the fleet service.
    pub fn progress(&self, now_ns: u64) -> RouteProgress {
        let status = self.status(now_ns);
        RouteProgress {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            route_id: self.route.route_id,
            order_tag: self.route.order_tag,
            passed_sequence_id: self.passed_sequence_id,
            target_sequence_id: self
                .current()
                .map_or(self.passed_sequence_id, |n| n.sequence_id),
            hold_left_s: self.hold_until_ns.map_or(0.0, |until| {
                let clock = self.hold_paused_at.unwrap_or(now_ns).min(now_ns);
                until.saturating_sub(clock) as f32 * 1e-9
            }),
            status: status.into(),
            _reserved: [0; 3],
        }
    }

    fn status(&self, now_ns: u64) -> RouteStatus {
        if !self.engaged() || self.route.node_count == 0 {
            RouteStatus::Idle
        } else if self.route.paused != 0 {
            RouteStatus::Paused
        } else if self.hold_until_ns.is_some_and(|until| now_ns < until) {
            RouteStatus::Holding
        } else if self.unreachable {
            RouteStatus::Unreachable
        } else if self.next >= self.route.nodes().len() {
            RouteStatus::Done
        } else {
            RouteStatus::Driving
        }
    }
}

#[cfg(test)]
mod tests;
