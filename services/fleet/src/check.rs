//! Checks of an order before it is taken over, each failure a VDA 5050
//! error with references naming what is wrong. Structure and values
//! (sequence ids, edges joining their nodes, released as a prefix, finite
//! positions) are `validationError`; what the vehicle cannot do (an
//! unknown action, a trajectory, a corridor) is `orderError`.
use crate::vda::{Action, AgvError, ErrorLevel, ErrorReference, InstantActions, Order};
use agv_shared::msg::ROUTE_CAPACITY;

/// Most nodes an order may carry, base and horizon (the factsheet says so).
pub const MAX_ORDER_NODES: usize = 256;
/// Largest deviation accepted, m (a factory floor, not a continent; and
/// it must survive the route's f32).
pub const MAX_DEVIATION_M: f64 = 1000.0;
/// Edge speed limits accepted, m/s: below the least, a limit would round
/// away in the route's f32 or stall the vehicle; above the most it is no
/// limit a factory sets.
pub const MIN_EDGE_SPEED_MPS: f64 = 0.01;
/// See [`MIN_EDGE_SPEED_MPS`].
pub const MAX_EDGE_SPEED_MPS: f64 = 10.0;

/// Most actions in one `instantActions` message.
pub const MAX_INSTANT_ACTIONS: usize = 32;
/// Most actions on one node.
pub const MAX_NODE_ACTIONS: usize = 8;
/// Longest `wait` a node may ask for, s.
pub const MAX_WAIT_S: f64 = 3600.0;
/// The manufacturer-defined node action this vehicle can do: stand at the
/// node for `duration` seconds.
pub const WAIT: &str = "wait";

/// An error with its references.
pub fn error(
    kind: &str,
    level: ErrorLevel,
    description: String,
    refs: &[(&str, &str)],
) -> AgvError {
    AgvError {
        error_type: kind.to_owned(),
        error_references: Some(
            refs.iter()
                .map(|(k, v)| ErrorReference {
                    reference_key: (*k).to_owned(),
                    reference_value: (*v).to_owned(),
                })
                .collect(),
        ),
        error_description: Some(description),
        error_hint: None,
        error_level: level,
    }
}

fn validation(description: String, refs: &[(&str, &str)]) -> AgvError {
    error("validationError", ErrorLevel::Warning, description, refs)
}

/// The whole order's structure and values; the first problem found.
pub fn structure(order: &Order) -> Result<(), AgvError> {
    let id = order.order_id.as_str();
    let order_ref = [("orderId", id)];
    speaks_version("order", &order.header.version)?;
    if order.order_id.is_empty() {
        return Err(validation("orderId is empty".into(), &order_ref));
    }
    let Some(first) = order.nodes.first() else {
        return Err(validation("the order has no nodes".into(), &order_ref));
    };
    if order.nodes.len() > MAX_ORDER_NODES {
        return Err(validation(
            format!("{} nodes: at most {MAX_ORDER_NODES}", order.nodes.len()),
            &order_ref,
        ));
    }
    if order.edges.len() + 1 != order.nodes.len() {
        return Err(validation(
            format!(
                "{} nodes need {} edges, the order has {}",
                order.nodes.len(),
                order.nodes.len() - 1,
                order.edges.len()
            ),
            &order_ref,
        ));
    }
    if first.sequence_id % 2 != 0 {
        return Err(validation(
            format!(
                "node sequenceIds are even, the first is {}",
                first.sequence_id
            ),
            &[("nodeId", &first.node_id)],
        ));
    }
    let released_nodes = order.nodes.iter().take_while(|n| n.released).count();
    if released_nodes == 0 {
        return Err(validation(
            "the first node is not released: there is no base".into(),
            &[("nodeId", &first.node_id)],
        ));
    }
    if released_nodes > ROUTE_CAPACITY {
        return Err(validation(
            format!("{released_nodes} released nodes: at most {ROUTE_CAPACITY}"),
            &order_ref,
        ));
    }
    for (i, node) in order.nodes.iter().enumerate() {
        let refs = [("nodeId", node.node_id.as_str())];
        let expected = first.sequence_id + 2 * i as u64;
        if node.sequence_id != expected || node.sequence_id > u64::from(u32::MAX) {
            return Err(validation(
                format!(
                    "node sequenceId {} where {expected} belongs",
                    node.sequence_id
                ),
                &refs,
            ));
        }
        if node.released != (i < released_nodes) {
            return Err(validation(
                "a released node after an unreleased one: the base is a prefix".into(),
                &refs,
            ));
        }
        if node.actions.len() > MAX_NODE_ACTIONS {
            return Err(validation(
                format!(
                    "{} actions on one node: at most {MAX_NODE_ACTIONS}",
                    node.actions.len()
                ),
                &refs,
            ));
        }
        let Some(p) = &node.node_position else {
            return Err(validation(
                "no nodePosition: this vehicle navigates freely and needs one".into(),
                &refs,
            ));
        };
        let finite_or_none = |v: Option<f64>| v.is_none_or(f64::is_finite);
        if !(p.x.is_finite() && p.y.is_finite() && finite_or_none(p.theta))
            || p.x.abs() > 1e6
            || p.y.abs() > 1e6
        {
            return Err(validation(
                format!(
                    "nodePosition ({}, {}) is not a finite position within 1000 km",
                    p.x, p.y
                ),
                &refs,
            ));
        }
        let deviation_ok = |v: Option<f64>| {
            v.is_none_or(|d| d.is_finite() && (0.0..=MAX_DEVIATION_M).contains(&d))
        };
        if !deviation_ok(p.allowed_deviation_xy) || !deviation_ok(p.allowed_deviation_theta) {
            return Err(validation(
                format!("allowedDeviationXY/Theta must be within 0 to {MAX_DEVIATION_M}"),
                &refs,
            ));
        }
    }
    for (i, edge) in order.edges.iter().enumerate() {
        let refs = [("edgeId", edge.edge_id.as_str())];
        let (from, to) = (&order.nodes[i], &order.nodes[i + 1]);
        if edge.sequence_id != from.sequence_id + 1 {
            return Err(validation(
                format!(
                    "edge sequenceId {} where {} belongs",
                    edge.sequence_id,
                    from.sequence_id + 1
                ),
                &refs,
            ));
        }
        if edge.start_node_id != from.node_id || edge.end_node_id != to.node_id {
            return Err(validation(
                format!(
                    "the edge joins {:?} to {:?}, its place joins {:?} to {:?}",
                    edge.start_node_id, edge.end_node_id, from.node_id, to.node_id
                ),
                &refs,
            ));
        }
        if edge.released != to.released {
            return Err(validation(
                "an edge is released exactly when the node it leads to is".into(),
                &refs,
            ));
        }
        if let Some(v) = edge.max_speed
            && !(v.is_finite() && (MIN_EDGE_SPEED_MPS..=MAX_EDGE_SPEED_MPS).contains(&v))
        {
            return Err(validation(
                format!(
                    "maxSpeed {v} is not within {MIN_EDGE_SPEED_MPS} to {MAX_EDGE_SPEED_MPS} m/s"
                ),
                &refs,
            ));
        }
    }
    Ok(())
}

/// A `what` message of protocol `version`: the vehicle's major version.
fn speaks_version(what: &str, version: &str) -> Result<(), AgvError> {
    if crate::vda::same_major(version) {
        return Ok(());
    }
    Err(validation(
        format!(
            "{what} of protocol version {version:?}: this vehicle speaks {}",
            crate::vda::VERSION
        ),
        &[("version", version)],
    ))
}

/// An `instantActions` message's protocol version and size.
pub fn instant_actions(message: &InstantActions) -> Result<(), AgvError> {
    speaks_version("instantActions", &message.header.version)?;
    if message.actions.len() > MAX_INSTANT_ACTIONS {
        return Err(validation(
            format!(
                "{} instant actions in one message: at most {MAX_INSTANT_ACTIONS}",
                message.actions.len()
            ),
            &[("topic", "instantActions")],
        ));
    }
    Ok(())
}

/// What the vehicle cannot do: fields it cannot use, a map it does not
/// localise in, and actions it does not know (`orderError`, with the
/// offending field or action).
pub fn capabilities(order: &Order, map_id: &str) -> Result<(), AgvError> {
    for node in &order.nodes {
        if let Some(p) = &node.node_position
            && p.map_id != map_id
        {
            return Err(error(
                "orderError",
                ErrorLevel::Warning,
                format!(
                    "mapId {:?}: this vehicle localises in map {map_id:?}",
                    p.map_id
                ),
                &[("nodeId", &node.node_id), ("mapId", &p.map_id)],
            ));
        }
    }
    for edge in &order.edges {
        let refs = [("edgeId", edge.edge_id.as_str())];
        for (field, given) in [
            ("trajectory", edge.trajectory.is_some()),
            ("corridor", edge.corridor.is_some()),
        ] {
            if given {
                return Err(error(
                    "orderError",
                    ErrorLevel::Warning,
                    format!("{field}: this vehicle plans its own path between nodes"),
                    &refs,
                ));
            }
        }
        if let Some(a) = edge.actions.first() {
            return Err(unsupported(a, "no edge actions are supported"));
        }
    }
    for node in &order.nodes {
        for action in &node.actions {
            if action.action_type != WAIT {
                return Err(unsupported(
                    action,
                    "the node actions supported are: wait (parameter duration, s)",
                ));
            }
            wait_duration(action)?;
        }
    }
    Ok(())
}

/// A `wait` action's duration, s.
pub fn wait_duration(action: &Action) -> Result<f64, AgvError> {
    match action
        .parameter("duration")
        .and_then(serde_json::Value::as_f64)
    {
        Some(d) if d.is_finite() && d > 0.0 && d <= MAX_WAIT_S => Ok(d),
        other => Err(error(
            "orderError",
            ErrorLevel::Warning,
            format!("wait: duration {other:?} is not a number of seconds in (0, {MAX_WAIT_S}]"),
            &[
                ("actionId", &action.action_id),
                ("actionType", &action.action_type),
            ],
        )),
    }
}

fn unsupported(action: &Action, why: &str) -> AgvError {
    error(
        "orderError",
        ErrorLevel::Warning,
        format!("action {:?} is not supported: {why}", action.action_type),
        &[
            ("actionId", &action.action_id),
            ("actionType", &action.action_type),
        ],
    )
}
