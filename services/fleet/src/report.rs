//! What the vehicle reports: the state (order part from the book, the
//! rest from the vehicle's own samples), the visualization and the
//! factsheet. Pure: the process gathers the [`View`].
use crate::book::Book;
use crate::vda::{
    AgvPosition, BatteryState, EStop, Header, OperatingMode, SafetyState, State, Velocity,
    Visualization,
};

/// The map every position is in: the world frame of the fused pose.
pub const MAP_ID: &str = "world";

/// The vehicle as its own samples show it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct View {
    /// Fused pose x, y (m), heading (rad); None while there is none.
    pub pose: Option<[f64; 3]>,
    /// The pose is initialised (a NAV-200 fix was fused).
    pub position_initialized: bool,
    /// 0..1, from the NAV-200's last fix (its quality, and how old it is).
    pub localization_score: Option<f64>,
    /// Forward speed, m/s, and turn rate, rad/s.
    pub velocity: Option<[f64; 2]>,
    /// Moving.
    pub driving: bool,
    /// An operator's emergency stop is latched in the wheel loop.
    pub e_stop: bool,
    /// The protective field stopped the vehicle.
    pub field_violation: bool,
}

impl View {
    fn position(&self) -> Option<AgvPosition> {
        let [x, y, theta] = self.pose?;
        Some(AgvPosition {
            x,
            y,
            theta,
            map_id: MAP_ID.into(),
            map_description: None,
            position_initialized: self.position_initialized,
            localization_score: self.localization_score,
            deviation_range: None,
        })
    }

    fn velocity(&self) -> Option<Velocity> {
        let [v, omega] = self.velocity?;
        // vx, vy in the vehicle frame: a differential drive has no vy.
        Some(Velocity {
            vx: Some(v),
            vy: Some(0.0),
            omega: Some(omega),
        })
    }
}

/// The state message.
pub fn state(book: &Book, view: &View, header: Header) -> State {
    let (last_node_id, last_node_sequence_id) = book.last_node();
    State {
        header,
        maps: None,
        order_id: book.order_id().to_owned(),
        order_update_id: book.order_update_id(),
        zone_set_id: None,
        last_node_id: last_node_id.to_owned(),
        last_node_sequence_id,
        driving: view.driving,
        paused: Some(book.paused()),
        new_base_request: None,
        distance_since_last_node: None,
        operating_mode: OperatingMode::Automatic,
        node_states: book.node_states(),
        edge_states: book.edge_states(),
        agv_position: view.position(),
        velocity: view.velocity(),
        loads: None,
        action_states: book.action_states(),
        // Simulated: this stack measures no battery (see docs/fleet.md).
        battery_state: BatteryState {
            battery_charge: 100.0,
            battery_voltage: None,
            battery_health: None,
            charging: false,
            reach: None,
        },
        errors: book.errors(),
        information: None,
        safety_state: SafetyState {
            e_stop: if view.e_stop {
                EStop::Manual
            } else {
                EStop::None
            },
            field_violation: view.field_violation,
        },
    }
}

/// The visualization message.
pub fn visualization(view: &View, header: Header) -> Visualization {
    Visualization {
        header,
        agv_position: view.position(),
        velocity: view.velocity(),
    }
}
