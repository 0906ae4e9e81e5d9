//! The factsheet (VDA 5050 §6.15): what this vehicle is, from its
//! parameters, and what of the protocol it supports.
use crate::book::MIN_DEVIATION_M;
use crate::check::{MAX_INSTANT_ACTIONS, MAX_NODE_ACTIONS, MAX_ORDER_NODES, MAX_WAIT_S, WAIT};
use crate::identity::MAX_ID_LEN;
use crate::vda::{
    ActionScope, AgvAction, AgvActionParameter, AgvClass, AgvGeometry, AgvKinematic, Envelope2d,
    Factsheet, Header, LoadSpecification, LocalizationType, MaxArrayLens, MaxStringLens,
    NavigationType, OptionalParameter, PhysicalParameters, PolygonPoint, ProtocolFeatures,
    ProtocolLimits, Support, Timing, TypeSpecification, ValueDataType, WheelDefinition,
    WheelPosition, WheelType,
};

/// The vehicle's figures the factsheet states (from its parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    /// Footprint length and width, m.
    pub length_m: f64,
    /// See [`Self::length_m`].
    pub width_m: f64,
    /// Top speed, m/s.
    pub speed_max_mps: f64,
    /// Acceleration and deceleration limits, m/s².
    pub accel_mps2: f64,
    /// See [`Self::accel_mps2`].
    pub decel_mps2: f64,
    /// Wheel radius and track (distance between the wheels), m.
    pub wheel_radius_m: f64,
    /// See [`Self::wheel_radius_m`].
    pub track_m: f64,
}

impl Vehicle {
    /// The figures of a parameter file's `[vehicle]`.
    pub fn from_params(v: &agv_shared::params::VehicleParams) -> Self {
        Self {
            length_m: v.footprint_length_m,
            width_m: v.footprint_width_m,
            speed_max_mps: v.max_speed_mps,
            accel_mps2: v.max_accel_mps2,
            decel_mps2: v.stop_decel_mps2,
            wheel_radius_m: v.wheel_radius_m,
            track_m: 2.0 * v.half_track_m,
        }
    }
}

fn instant(action_type: &str, description: &str) -> AgvAction {
    AgvAction {
        action_type: action_type.into(),
        action_description: Some(description.into()),
        action_scopes: vec![ActionScope::Instant],
        action_parameters: None,
        result_description: None,
        // The official 2.1.0 schema cannot validate this field (its enum
        // sits on the array): left out.
        blocking_types: None,
    }
}

/// The factsheet.
pub fn factsheet(
    vehicle: &Vehicle,
    header: Header,
    state_interval_s: f64,
    visualization_interval_s: f64,
) -> Factsheet {
    let (half_l, half_w) = (0.5 * vehicle.length_m, 0.5 * vehicle.width_m);
    let wheel = |y: f64| WheelDefinition {
        wheel_type: WheelType::Drive,
        is_active_driven: true,
        is_active_steered: false,
        position: WheelPosition {
            x: 0.0,
            y,
            theta: None,
        },
        diameter: 2.0 * vehicle.wheel_radius_m,
        width: 0.05,
        center_displacement: None,
        constraints: None,
    };
    Factsheet {
        header,
        type_specification: TypeSpecification {
            series_name: "agv-rs".into(),
            series_description: Some(
                "differential drive, SICK LMS-151 scanner, SICK NAV-200 reflector positioning"
                    .into(),
            ),
            agv_kinematic: AgvKinematic::Diff,
            agv_class: AgvClass::Carrier,
            max_load_mass: 0.0,
            localization_types: vec![LocalizationType::Reflector],
            navigation_types: vec![NavigationType::Autonomous],
        },
        physical_parameters: PhysicalParameters {
            speed_min: 0.0,
            speed_max: vehicle.speed_max_mps,
            acceleration_max: vehicle.accel_mps2,
            deceleration_max: vehicle.decel_mps2,
            height_min: None,
            height_max: 0.5,
            width: vehicle.width_m,
            length: vehicle.length_m,
        },
        protocol_limits: ProtocolLimits {
            max_string_lens: MaxStringLens {
                id_len: Some(MAX_ID_LEN as u64),
                topic_serial_len: Some(MAX_ID_LEN as u64),
                ..MaxStringLens::default()
            },
            max_array_lens: MaxArrayLens {
                order_nodes: Some(MAX_ORDER_NODES as u64),
                order_edges: Some(MAX_ORDER_NODES as u64 - 1),
                node_actions: Some(MAX_NODE_ACTIONS as u64),
                edge_actions: Some(0),
                instant_actions: Some(MAX_INSTANT_ACTIONS as u64),
                ..MaxArrayLens::default()
            },
            timing: Timing {
                min_order_interval: 0.1,
                min_state_interval: 0.1,
                default_state_interval: Some(state_interval_s),
                visualization_interval: Some(visualization_interval_s),
            },
        },
        protocol_features: ProtocolFeatures {
            optional_parameters: vec![
                OptionalParameter {
                    parameter: "order.nodes.nodePosition".into(),
                    support: Support::Required,
                    description: Some("the vehicle navigates freely between node positions".into()),
                },
                OptionalParameter {
                    parameter: "order.nodes.nodePosition.allowedDeviationXY".into(),
                    support: Support::Supported,
                    description: Some(format!(
                        "at least {MIN_DEVIATION_M} m; 0 or none: the vehicle's own tolerance"
                    )),
                },
                OptionalParameter {
                    parameter: "order.edges.maxSpeed".into(),
                    support: Support::Supported,
                    description: None,
                },
            ],
            agv_actions: vec![
                instant("startPause", "stop and hold; the order is kept"),
                instant("stopPause", "go on with the order"),
                instant("cancelOrder", "stop where it is and drop the order"),
                instant("stateRequest", "send a state now"),
                instant("factsheetRequest", "send this factsheet"),
                AgvAction {
                    action_type: WAIT.into(),
                    action_description: Some("stop at the node and stand for a while".into()),
                    action_scopes: vec![ActionScope::Node],
                    action_parameters: Some(vec![AgvActionParameter {
                        key: "duration".into(),
                        value_data_type: ValueDataType::Number,
                        description: Some(format!("seconds, more than 0, at most {MAX_WAIT_S}")),
                        is_optional: Some(false),
                    }]),
                    result_description: None,
                    blocking_types: None,
                },
            ],
        },
        agv_geometry: AgvGeometry {
            wheel_definitions: Some(vec![
                wheel(0.5 * vehicle.track_m),
                wheel(-0.5 * vehicle.track_m),
            ]),
            envelopes2d: Some(vec![Envelope2d {
                set: "footprint".into(),
                polygon_points: vec![
                    PolygonPoint {
                        x: half_l,
                        y: half_w,
                    },
                    PolygonPoint {
                        x: -half_l,
                        y: half_w,
                    },
                    PolygonPoint {
                        x: -half_l,
                        y: -half_w,
                    },
                    PolygonPoint {
                        x: half_l,
                        y: -half_w,
                    },
                ],
                description: None,
            }]),
            envelopes3d: None,
        },
        load_specification: LoadSpecification::default(),
        vehicle_config: None,
    }
}
