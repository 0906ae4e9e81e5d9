//! The order book: the order the vehicle holds, what of it is left, its
//! actions' states and the errors to report. Pure: messages, the planner's
//! progress and the vehicle's view come in; the route for the planner and
//! the state's order part come out. The process persists it (JSON), so a
//! restarted fleet service carries on with the order the planner is still
//! driving.
//!
//! Acceptance follows VDA 5050 2.1.0 §6.6 (Figure 8): a malformed order is
//! a `validationError`, one the vehicle cannot do an `orderError`, an
//! update older than the current one an `orderUpdateError`; none of them
//! is taken over, and the warning stays until an order is accepted.
use crate::check::{self, WAIT, error};
use crate::vda::{
    Action, ActionState, ActionStatus, AgvError, Edge, EdgeState, ErrorLevel, InstantActions, Node,
    NodeState, Order,
};
use agv_shared::msg::{Header, ROUTE_CAPACITY, Route, RouteNode, RouteProgress, RouteStatus};
use serde::{Deserialize, Serialize};

/// Instant actions' finished states kept in the state, newest last.
const INSTANT_KEPT: usize = 32;
/// Warnings kept (a master control repeating bad messages must not grow
/// the state without bound): the oldest go first.
const WARNINGS_KEPT: usize = 16;

fn push_capped(list: &mut Vec<AgvError>, e: AgvError) {
    if list.contains(&e) {
        return;
    }
    if list.len() >= WARNINGS_KEPT {
        list.remove(0);
    }
    list.push(e);
}
/// Smallest `allowedDeviationXY` the vehicle can keep, m.
pub const MIN_DEVIATION_M: f64 = 0.05;

/// What the book needs to know of the vehicle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Vehicle {
    /// Fused pose x, y (m), None while the pose is unknown.
    pub position: Option<[f64; 2]>,
    /// Standing still.
    pub standing: bool,
}

/// The vehicle's own settings the book applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Manufacturer messages must be addressed to.
    pub manufacturer: String,
    /// Serial number messages must be addressed to.
    pub serial_number: String,
    /// Deviation used where a node gives none (or 0), m.
    pub default_deviation_m: f64,
    /// The map the vehicle localises in (its fused pose's frame).
    pub map_id: String,
}

/// What a message did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Effects {
    /// The route changed: publish it.
    pub route: bool,
    /// Send a state now.
    pub state: bool,
    /// Send the factsheet.
    pub factsheet: bool,
}

/// Where an action belongs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
enum Site {
    /// A node action, by the node's sequence id.
    Node(u64),
    /// An instant action.
    Instant,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Tracked {
    state: ActionState,
    site: Site,
    /// Waiting for the vehicle to stand still to finish.
    until_standing: bool,
}

/// The order book.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Book {
    settings: Settings,
    order_id: String,
    order_update_id: u64,
    /// A hash of the orderId: the planner's order tag.
    tag: u64,
    /// Nodes not yet passed: the base's, then the horizon's.
    nodes: Vec<Node>,
    /// Edges not yet left.
    edges: Vec<Edge>,
    last_node_id: String,
    last_node_sequence_id: u64,
    actions: Vec<Tracked>,
    /// Rejection warnings, kept until an order is accepted.
    rejections: Vec<AgvError>,
    /// Other warnings (no route, nothing to cancel), cleared the same way.
    warnings: Vec<AgvError>,
    route_id: u64,
    paused: bool,
    /// The route the planner reported last, and its status.
    progress: Option<(u64, u64, u32, u8)>,
    /// Route ids and order tags are at least this (a book's creation time,
    /// µs since 1970): a new book's ids are newer than any older book's,
    /// so a planner never mistakes a new order for an old one's update.
    id_floor: u64,
    /// The order was cancelled: updates of it are refused.
    cancelled: bool,
    /// Action ids seen, newest last.
    seen_ids: std::collections::VecDeque<String>,
}

/// Action ids remembered, so an action delivered again is not done again.
const IDS_KEPT: usize = 256;
/// Instant actions tracked at most (finished ones go first).
const INSTANT_TRACKED: usize = 64;

fn terminal(status: ActionStatus) -> bool {
    matches!(status, ActionStatus::Finished | ActionStatus::Failed)
}

fn action_state(action: &Action, status: ActionStatus) -> ActionState {
    ActionState {
        action_id: action.action_id.clone(),
        action_type: Some(action.action_type.clone()),
        action_description: action.action_description.clone(),
        action_status: status,
        result_description: None,
    }
}

impl Book {
    /// An empty book: no order yet. `id_floor` (the time, µs since 1970)
    /// is where its route ids and order tags start.
    pub fn new(settings: Settings, id_floor: u64) -> Self {
        Self {
            settings,
            order_id: String::new(),
            order_update_id: 0,
            tag: 0,
            nodes: Vec::new(),
            edges: Vec::new(),
            last_node_id: String::new(),
            last_node_sequence_id: 0,
            actions: Vec::new(),
            rejections: Vec::new(),
            warnings: Vec::new(),
            route_id: 0,
            paused: false,
            progress: None,
            id_floor,
            cancelled: false,
            seen_ids: std::collections::VecDeque::new(),
        }
    }

    fn next_id(&self, current: u64) -> u64 {
        current.saturating_add(1).max(self.id_floor)
    }

    /// The vehicle's settings the book was made with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The order held (empty: none yet).
    pub fn order_id(&self) -> &str {
        &self.order_id
    }

    /// Its update.
    pub fn order_update_id(&self) -> u64 {
        self.order_update_id
    }

    /// The last node passed.
    pub fn last_node(&self) -> (&str, u64) {
        (&self.last_node_id, self.last_node_sequence_id)
    }

    /// Paused (`startPause`).
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Still executing: nodes left (base or horizon) or actions under way.
    pub fn executing(&self) -> bool {
        !self.nodes.is_empty()
            || self
                .actions
                .iter()
                .any(|a| a.site != Site::Instant && !terminal(a.state.action_status))
    }

    /// The base's last node (the decision point): the last released node
    /// left, else the last node passed.
    fn base_end(&self) -> (&str, u64) {
        self.nodes
            .iter()
            .take_while(|n| n.released)
            .last()
            .map_or((&self.last_node_id, self.last_node_sequence_id), |n| {
                (&n.node_id, n.sequence_id)
            })
    }

    fn reject(&mut self, e: AgvError) -> Effects {
        push_capped(&mut self.rejections, e);
        Effects {
            state: true,
            ..Effects::default()
        }
    }

    fn addressed_to_us(&self, manufacturer: &str, serial: &str) -> Result<(), AgvError> {
        if manufacturer == self.settings.manufacturer && serial == self.settings.serial_number {
            return Ok(());
        }
        Err(error(
            "validationError",
            ErrorLevel::Warning,
            format!(
                "addressed to {manufacturer:?}/{serial:?}, this vehicle is {:?}/{:?}",
                self.settings.manufacturer, self.settings.serial_number
            ),
            &[("manufacturer", manufacturer), ("serialNumber", serial)],
        ))
    }

    /// An `order` message as received (JSON).
    pub fn on_order_bytes(&mut self, bytes: &[u8], vehicle: &Vehicle) -> Effects {
        match serde_json::from_slice::<Order>(bytes) {
            Ok(order) => self.on_order(order, vehicle),
            Err(e) => self.reject(error(
                "validationError",
                ErrorLevel::Warning,
                format!("the order is not a valid VDA 5050 2.1.0 order: {e}"),
                &[("topic", "order")],
            )),
        }
    }

    /// An order or order update.
    pub fn on_order(&mut self, order: Order, vehicle: &Vehicle) -> Effects {
        let checks = self
            .addressed_to_us(&order.header.manufacturer, &order.header.serial_number)
            .and_then(|()| check::structure(&order))
            .and_then(|()| check::capabilities(&order, &self.settings.map_id))
            .and_then(|()| self.deviations(&order));
        if let Err(e) = checks {
            return self.reject(e);
        }
        let order_refs = |o: &Order| {
            [
                ("orderId", o.order_id.clone()),
                ("orderUpdateId", o.order_update_id.to_string()),
            ]
        };
        let refs = order_refs(&order);
        let refs: Vec<(&str, &str)> = refs.iter().map(|(k, v)| (*k, v.as_str())).collect();
        let first = &order.nodes[0];
        if order.order_id == self.order_id {
            if order.order_update_id < self.order_update_id {
                return self.reject(error(
                    "orderUpdateError",
                    ErrorLevel::Warning,
                    format!(
                        "orderUpdateId {} is older than the current {}",
                        order.order_update_id, self.order_update_id
                    ),
                    &refs,
                ));
            }
            if order.order_update_id == self.order_update_id {
                // The same message again (the master resent it): ignored.
                return Effects::default();
            }
            if self.cancelled {
                return self.reject(error(
                    "orderUpdateError",
                    ErrorLevel::Warning,
                    format!("order {:?} was cancelled: send a new order", order.order_id),
                    &refs,
                ));
            }
            let (end_id, end_seq) = self.base_end();
            if first.node_id != end_id || first.sequence_id != end_seq {
                return self.reject(error(
                    "orderUpdateError",
                    ErrorLevel::Warning,
                    format!(
                        "the update starts at {:?} (sequenceId {}), the base ends at {end_id:?} ({end_seq})",
                        first.node_id, first.sequence_id
                    ),
                    &refs,
                ));
            }
            return self.stitch(order);
        }
        if self.executing() {
            let (end_id, _) = self.base_end();
            let base_left = self.nodes.iter().filter(|n| n.released).count();
            // Node actions under way (a horizon's are only waiting: they
            // go with the horizon).
            let acting = self.actions.iter().any(|a| {
                a.site != Site::Instant
                    && matches!(
                        a.state.action_status,
                        ActionStatus::Initializing | ActionStatus::Running | ActionStatus::Paused
                    )
            });
            if base_left > 0 || acting {
                return self.reject(error(
                    "orderError",
                    ErrorLevel::Warning,
                    format!(
                        "order {:?} is still driving its base ({base_left} nodes left) or acting at a node: a new order is taken at its base end",
                        self.order_id
                    ),
                    &refs,
                ));
            }
            if first.node_id != end_id {
                return self.reject(error(
                    "orderError",
                    ErrorLevel::Warning,
                    format!(
                        "order {:?} is still being executed; a new order must start at its base end {end_id:?}, this one starts at {:?}",
                        self.order_id, first.node_id
                    ),
                    &refs,
                ));
            }
        } else if let Err(e) = self.at_first_node(&order, vehicle) {
            return self.reject(e);
        }
        self.take_new(order)
    }

    /// Every node's deviation is one the vehicle can keep, and a new
    /// order's first node asks for no action (it is passed on acceptance).
    fn deviations(&self, order: &Order) -> Result<(), AgvError> {
        for node in &order.nodes {
            let d = node
                .node_position
                .as_ref()
                .and_then(|p| p.allowed_deviation_xy)
                .unwrap_or(0.0);
            if d > 0.0 && d < MIN_DEVIATION_M {
                return Err(error(
                    "orderError",
                    ErrorLevel::Warning,
                    format!(
                        "allowedDeviationXY {d} m: this vehicle keeps {MIN_DEVIATION_M} m at best"
                    ),
                    &[("nodeId", &node.node_id)],
                ));
            }
        }
        let first = &order.nodes[0];
        if order.order_id != self.order_id
            && let Some(a) = first.actions.first()
        {
            return Err(error(
                "orderError",
                ErrorLevel::Warning,
                "actions on a new order's first node are not supported (it counts as passed on acceptance)".into(),
                &[("actionId", &a.action_id), ("nodeId", &first.node_id)],
            ));
        }
        Ok(())
    }

    fn deviation_of(&self, node: &Node) -> f64 {
        node.node_position
            .as_ref()
            .and_then(|p| p.allowed_deviation_xy)
            .filter(|d| *d > 0.0)
            .unwrap_or(self.settings.default_deviation_m)
    }

    fn at_first_node(&self, order: &Order, vehicle: &Vehicle) -> Result<(), AgvError> {
        let first = &order.nodes[0];
        let refs = [("nodeId", first.node_id.as_str())];
        let Some([x, y]) = vehicle.position else {
            return Err(error(
                "orderError",
                ErrorLevel::Warning,
                "the vehicle's position is not known: cannot check it is at the first node".into(),
                &refs,
            ));
        };
        let (nx, ny) = first
            .node_position
            .as_ref()
            .map_or((f64::NAN, f64::NAN), |p| (p.x, p.y));
        let away = (nx - x).hypot(ny - y);
        let deviation = self.deviation_of(first);
        if away <= deviation {
            return Ok(());
        }
        Err(error(
            "orderError",
            ErrorLevel::Warning,
            format!(
                "the vehicle is {away:.2} m from the first node, its deviation is {deviation:.2} m"
            ),
            &refs,
        ))
    }

    fn track_node_actions(&mut self, nodes: &[Node]) {
        for node in nodes {
            for action in &node.actions {
                self.actions.push(Tracked {
                    state: action_state(action, ActionStatus::Waiting),
                    site: Site::Node(node.sequence_id),
                    until_standing: false,
                });
            }
        }
    }

    fn accepted(&mut self) -> Effects {
        self.rejections.clear();
        self.warnings.clear();
        self.route_id = self.next_id(self.route_id);
        Effects {
            route: true,
            state: true,
            factsheet: false,
        }
    }

    fn take_new(&mut self, order: Order) -> Effects {
        let mut nodes = order.nodes;
        let first = nodes.remove(0);
        self.order_id = order.order_id;
        self.order_update_id = order.order_update_id;
        self.tag = self.next_id(self.tag);
        self.cancelled = false;
        self.last_node_id = first.node_id;
        self.last_node_sequence_id = first.sequence_id;
        self.actions.retain(|a| a.site == Site::Instant);
        self.track_node_actions(&nodes);
        self.nodes = nodes;
        self.edges = order.edges;
        self.accepted()
    }

    /// An update: the base so far stays, the horizon is replaced by the
    /// update's nodes after the stitching node (whose own content the
    /// first order decided).
    fn stitch(&mut self, order: Order) -> Effects {
        let base_nodes = self.nodes.iter().take_while(|n| n.released).count();
        let base_edges = self.edges.iter().take_while(|e| e.released).count();
        let new_base = order
            .nodes
            .iter()
            .skip(1)
            .take_while(|n| n.released)
            .count();
        if base_nodes + new_base > ROUTE_CAPACITY {
            return self.reject(error(
                "validationError",
                ErrorLevel::Warning,
                format!(
                    "{} released nodes ahead with this update: at most {ROUTE_CAPACITY}",
                    base_nodes + new_base
                ),
                &[("orderId", &order.order_id)],
            ));
        }
        let horizon: Vec<u64> = self.nodes[base_nodes..]
            .iter()
            .map(|n| n.sequence_id)
            .collect();
        self.actions
            .retain(|a| !matches!(a.site, Site::Node(seq) if horizon.contains(&seq)));
        self.nodes.truncate(base_nodes);
        self.edges.truncate(base_edges);
        let added: Vec<Node> = order.nodes.into_iter().skip(1).collect();
        self.track_node_actions(&added);
        self.nodes.extend(added);
        self.edges.extend(order.edges);
        self.order_update_id = order.order_update_id;
        self.accepted()
    }

    /// An `instantActions` message as received (JSON).
    pub fn on_instant_bytes(&mut self, bytes: &[u8], vehicle: &Vehicle) -> Effects {
        match serde_json::from_slice::<InstantActions>(bytes) {
            Ok(message) => self.on_instant(message, vehicle),
            Err(e) => {
                push_capped(
                    &mut self.warnings,
                    error(
                        "validationError",
                        ErrorLevel::Warning,
                        format!("instantActions is not valid VDA 5050 2.1.0: {e}"),
                        &[("topic", "instantActions")],
                    ),
                );
                Effects {
                    state: true,
                    ..Effects::default()
                }
            }
        }
    }

    /// Instant actions, in the order given.
    pub fn on_instant(&mut self, message: InstantActions, vehicle: &Vehicle) -> Effects {
        let mut effects = Effects {
            state: true,
            ..Effects::default()
        };
        let checks = self
            .addressed_to_us(&message.header.manufacturer, &message.header.serial_number)
            .and_then(|()| check::instant_actions(&message));
        if let Err(e) = checks {
            push_capped(&mut self.warnings, e);
            return effects;
        }
        for action in message.actions {
            if self.seen_ids.contains(&action.action_id) {
                continue; // seen already: actions are idempotent by id
            }
            if self.seen_ids.len() >= IDS_KEPT {
                self.seen_ids.pop_front();
            }
            self.seen_ids.push_back(action.action_id.clone());
            let (status, until_standing) = match action.action_type.as_str() {
                "startPause" => {
                    effects.route |= !self.paused;
                    self.paused = true;
                    (ActionStatus::Running, true)
                }
                "stopPause" => {
                    effects.route |= self.paused;
                    self.paused = false;
                    (ActionStatus::Finished, false)
                }
                "cancelOrder" => match self.cancel(&action) {
                    true => {
                        effects.route = true;
                        (ActionStatus::Running, true)
                    }
                    false => (ActionStatus::Failed, false),
                },
                "stateRequest" => (ActionStatus::Finished, false),
                "factsheetRequest" => {
                    effects.factsheet = true;
                    (ActionStatus::Finished, false)
                }
                other => {
                    push_capped(
                        &mut self.warnings,
                        error(
                            "instantActionError",
                            ErrorLevel::Warning,
                            format!(
                                "instant action {other:?} is not supported (supported: startPause, stopPause, cancelOrder, stateRequest, factsheetRequest)"
                            ),
                            &[
                                ("actionId", &action.action_id),
                                ("actionType", &action.action_type),
                            ],
                        ),
                    );
                    (ActionStatus::Failed, false)
                }
            };
            self.actions.push(Tracked {
                state: action_state(&action, status),
                site: Site::Instant,
                until_standing,
            });
        }
        self.settle(vehicle);
        self.trim_instant();
        effects
    }

    /// Cancels the order; false (and a warning) when there is none.
    fn cancel(&mut self, action: &Action) -> bool {
        if !self.executing() {
            push_capped(
                &mut self.warnings,
                error(
                    "noOrderToCancel",
                    ErrorLevel::Warning,
                    "there is no order to cancel".into(),
                    &[("actionId", &action.action_id)],
                ),
            );
            return false;
        }
        self.nodes.clear();
        self.edges.clear();
        for a in &mut self.actions {
            if a.site != Site::Instant && !terminal(a.state.action_status) {
                a.state.action_status = ActionStatus::Failed;
                a.state.result_description = Some("order cancelled".into());
            }
        }
        self.route_id = self.next_id(self.route_id);
        self.cancelled = true;
        true
    }

    fn trim_instant(&mut self) {
        let done = |a: &Tracked| a.site == Site::Instant && terminal(a.state.action_status);
        let mut excess = self
            .actions
            .iter()
            .filter(|a| done(a))
            .count()
            .saturating_sub(INSTANT_KEPT);
        self.actions.retain(|a| {
            if excess > 0 && done(a) {
                excess -= 1;
                return false;
            }
            true
        });
        // Still running ones too, past a hard cap (a vehicle never seen
        // standing must not grow the state without bound).
        let instant = |a: &Tracked| a.site == Site::Instant;
        let tracked = self.actions.iter().filter(|a| instant(a)).count();
        let mut excess = tracked.saturating_sub(INSTANT_TRACKED);
        self.actions.retain(|a| {
            if excess > 0 && instant(a) {
                excess -= 1;
                return false;
            }
            true
        });
    }

    /// Finishes what waited for the vehicle to stand (a pause, a cancel);
    /// true when something changed.
    pub fn settle(&mut self, vehicle: &Vehicle) -> bool {
        let mut changed = false;
        if vehicle.standing {
            for a in &mut self.actions {
                if a.until_standing && a.state.action_status == ActionStatus::Running {
                    a.state.action_status = ActionStatus::Finished;
                    a.until_standing = false;
                    changed = true;
                }
            }
        }
        changed
    }

    /// The planner's progress; true when the state changed (a node passed,
    /// an action's status, a route found blocked).
    pub fn on_progress(&mut self, p: &RouteProgress) -> bool {
        if p.route_id > self.route_id {
            return self.lost(p.route_id);
        }
        if p.route_id != self.route_id || p.order_tag != self.tag || self.route_id == 0 {
            return false; // an older route's, or another order's
        }
        let key = (p.route_id, p.order_tag, p.passed_sequence_id, p.status);
        if self.progress == Some(key) {
            return false;
        }
        self.progress = Some(key);
        let passed = u64::from(p.passed_sequence_id);
        let status = p.status().unwrap_or(RouteStatus::Idle);
        while let Some(node) = self.nodes.first().filter(|n| n.sequence_id <= passed) {
            self.last_node_id = node.node_id.clone();
            self.last_node_sequence_id = node.sequence_id;
            self.nodes.remove(0);
        }
        self.edges.retain(|e| e.sequence_id > passed);
        // A hold paused keeps its action running.
        let holding = status == RouteStatus::Holding
            || (status == RouteStatus::Paused && p.hold_left_s > 0.0);
        let holding_at = holding.then_some(u64::from(p.target_sequence_id));
        for a in &mut self.actions {
            let Site::Node(seq) = a.site else { continue };
            if seq > passed || terminal(a.state.action_status) {
                continue;
            }
            a.state.action_status = match holding_at == Some(seq) {
                true => ActionStatus::Running,
                false => ActionStatus::Finished,
            };
        }
        if status == RouteStatus::Unreachable {
            let target = self
                .nodes
                .iter()
                .find(|n| n.sequence_id == u64::from(p.target_sequence_id))
                .map_or(String::new(), |n| n.node_id.clone());
            let e = error(
                "noRouteError",
                ErrorLevel::Warning,
                format!("node {target:?} cannot be reached: the vehicle stopped"),
                &[("nodeId", &target)],
            );
            push_capped(&mut self.warnings, e);
        }
        true
    }

    /// The planner follows a route newer than this book knows (the book
    /// was lost or is stale): nobody tracks that route, so it is stopped
    /// with a newer, empty one, and the fault reported.
    fn lost(&mut self, planner_route: u64) -> bool {
        self.nodes.clear();
        self.edges.clear();
        for a in &mut self.actions {
            if !terminal(a.state.action_status) {
                a.state.action_status = ActionStatus::Failed;
            }
        }
        self.route_id = planner_route.saturating_add(1).max(self.id_floor);
        self.cancelled = true;
        push_capped(
            &mut self.warnings,
            error(
                "orderStateLost",
                ErrorLevel::Fatal,
                format!(
                    "the planner drove route {planner_route}, which this service's order book does not know (its book was lost): the vehicle is stopped; send a new order"
                ),
                &[("orderId", &self.order_id.clone())],
            ),
        );
        true
    }

    /// The route for the planner: the released nodes left.
    pub fn route(&self, now_ns: u64) -> Route {
        let mut route = Route {
            header: Header {
                seq: 0,
                stamp_ns: now_ns,
            },
            route_id: self.route_id,
            order_tag: self.tag,
            passed_sequence_id: self.last_node_sequence_id as u32,
            paused: u8::from(self.paused),
            ..Route::default()
        };
        let base = self
            .nodes
            .iter()
            .take_while(|n| n.released)
            .take(ROUTE_CAPACITY);
        let mut count = 0;
        for (slot, node) in route.nodes.iter_mut().zip(base) {
            let Some(p) = &node.node_position else {
                continue;
            };
            let edge_in = self
                .edges
                .iter()
                .find(|e| e.sequence_id + 1 == node.sequence_id);
            let hold_s: f64 = node
                .actions
                .iter()
                .filter(|a| a.action_type == WAIT)
                .filter_map(|a| check::wait_duration(a).ok())
                .sum();
            *slot = RouteNode {
                x_m: p.x,
                y_m: p.y,
                allowed_deviation_m: self.deviation_of(node) as f32,
                max_speed_mps: edge_in.and_then(|e| e.max_speed).unwrap_or(0.0) as f32,
                hold_s: hold_s as f32,
                sequence_id: node.sequence_id as u32,
            };
            count += 1;
        }
        route.node_count = count;
        route
    }

    /// The route's id (changes with every accepted order, update, cancel).
    pub fn route_id(&self) -> u64 {
        self.route_id
    }

    /// The state's node states (base and horizon left).
    pub fn node_states(&self) -> Vec<NodeState> {
        self.nodes
            .iter()
            .map(|n| NodeState {
                node_id: n.node_id.clone(),
                sequence_id: n.sequence_id,
                node_description: n.node_description.clone(),
                released: n.released,
                node_position: n.node_position.clone(),
            })
            .collect()
    }

    /// The state's edge states.
    pub fn edge_states(&self) -> Vec<EdgeState> {
        self.edges
            .iter()
            .map(|e| EdgeState {
                edge_id: e.edge_id.clone(),
                sequence_id: e.sequence_id,
                edge_description: e.edge_description.clone(),
                released: e.released,
                trajectory: None,
            })
            .collect()
    }

    /// The state's action states.
    pub fn action_states(&self) -> Vec<ActionState> {
        self.actions.iter().map(|a| a.state.clone()).collect()
    }

    /// The errors to report.
    pub fn errors(&self) -> Vec<AgvError> {
        self.rejections
            .iter()
            .chain(&self.warnings)
            .cloned()
            .collect()
    }
}

#[cfg(test)]
mod tests;
