//! Every message we send is checked against the official VDA 5050 2.1.0
//! JSON schemas (vendored unchanged in `schemas/vda5050-2.1.0`), and every
//! message we receive is shown to parse when schema-valid and to fail when a
//! required field is missing.
//!
//! `jsonschema` ignores unknown keywords such as the schemas' `subtopic`.
//! `"format": "date-time"` is only an annotation in draft 2020-12, so the
//! validator is built with format checking switched on: timestamps are
//! checked too (see `bad_timestamp_fails_format_check`).
// Test helpers outside #[test] fns panic on purpose, as the tests do.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use agv_fleet::vda::{
    ActionScope, ActionState, ActionStatus, AgvClass, AgvError, AgvKinematic, AgvPosition,
    BatteryState, BlockingType, Connection, ConnectionState, EStop, EdgeState, ErrorLevel,
    ErrorReference, Factsheet, Header, InfoLevel, InfoReference, Information, InstantActions, Load,
    LoadDimensions, LocalizationType, Map, MapStatus, NavigationType, NodePosition, NodeState,
    OperatingMode, Order, SafetyState, State, Support, ValueDataType, Velocity, Visualization,
    WheelType, time,
};
use serde::Serialize;
use serde_json::{Value, json};

const SCHEMA_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/schemas/vda5050-2.1.0");

fn load_schema(schema_file: &str) -> Result<Value, String> {
    let path = format!("{SCHEMA_DIR}/{schema_file}");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))
}

/// Validates `json` against `schema_file` (e.g. "state.schema"), returning
/// every error, one per line, as `instance path: message`.
fn validate(schema_file: &str, json: &Value) -> Result<(), String> {
    let schema = load_schema(schema_file)?;
    let validator = jsonschema::options()
        .should_validate_formats(true)
        .build(&schema)
        .map_err(|e| format!("{schema_file} does not compile: {e}"))?;
    let errors: Vec<String> = validator
        .iter_errors(json)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect();
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("\n"))
    }
}

fn to_value(message: &impl Serialize) -> Value {
    serde_json::to_value(message).unwrap()
}

#[track_caller]
fn assert_valid(schema_file: &str, message: &impl Serialize) {
    let json = to_value(message);
    if let Err(errors) = validate(schema_file, &json) {
        panic!("{schema_file} rejects\n{json:#}\n{errors}");
    }
}

/// 2026-12-13T12:34:56.789Z, fixed so failures are reproducible.
fn header(header_id: u64) -> Header {
    let ns = 1_797_165_296_789_000_000;
    Header::new(header_id, time::iso8601_utc(ns), "Acme", "AGV-1")
}

fn position() -> AgvPosition {
    AgvPosition {
        x: 12.5,
        y: -3.25,
        theta: 1.25,
        map_id: "hall-1".into(),
        map_description: Some("ground floor".into()),
        position_initialized: true,
        localization_score: Some(0.93),
        deviation_range: Some(0.02),
    }
}

fn velocity() -> Velocity {
    Velocity {
        vx: Some(0.8),
        vy: Some(0.0),
        omega: Some(-0.1),
    }
}

fn full_state() -> State {
    State {
        header: header(42),
        maps: Some(vec![Map {
            map_id: "hall-1".into(),
            map_version: "3".into(),
            map_description: None,
            map_status: MapStatus::Enabled,
        }]),
        order_id: "order-17".into(),
        order_update_id: 2,
        zone_set_id: Some("zones-a".into()),
        last_node_id: "n1".into(),
        last_node_sequence_id: 0,
        driving: true,
        paused: Some(false),
        new_base_request: Some(false),
        distance_since_last_node: Some(1.75),
        operating_mode: OperatingMode::Automatic,
        node_states: vec![
            NodeState {
                node_id: "n2".into(),
                sequence_id: 2,
                node_description: Some("shelf 4".into()),
                released: true,
                node_position: Some(NodePosition {
                    x: 20.0,
                    y: -3.25,
                    theta: Some(0.0),
                    allowed_deviation_xy: None,
                    allowed_deviation_theta: None,
                    map_id: "hall-1".into(),
                    map_description: None,
                }),
            },
            NodeState {
                node_id: "n3".into(),
                sequence_id: 4,
                node_description: None,
                released: false,
                node_position: None,
            },
        ],
        edge_states: vec![
            EdgeState {
                edge_id: "e1".into(),
                sequence_id: 1,
                edge_description: None,
                released: true,
                trajectory: None,
            },
            EdgeState {
                edge_id: "e2".into(),
                sequence_id: 3,
                edge_description: Some("aisle".into()),
                released: false,
                trajectory: None,
            },
        ],
        agv_position: Some(position()),
        velocity: Some(velocity()),
        loads: Some(vec![Load {
            load_id: Some("pallet-9".into()),
            load_type: Some("EUR".into()),
            load_position: Some("top".into()),
            bounding_box_reference: None,
            load_dimensions: Some(LoadDimensions {
                length: 1.2,
                width: 0.8,
                height: Some(0.15),
            }),
            weight: Some(120.0),
        }]),
        action_states: vec![
            ActionState {
                action_id: "a1".into(),
                action_type: Some("wait".into()),
                action_description: None,
                action_status: ActionStatus::Running,
                result_description: None,
            },
            ActionState {
                action_id: "a0".into(),
                action_type: Some("stateRequest".into()),
                action_description: None,
                action_status: ActionStatus::Finished,
                result_description: Some("sent".into()),
            },
        ],
        battery_state: BatteryState {
            battery_charge: 76.5,
            battery_voltage: Some(48.2),
            battery_health: Some(97),
            charging: false,
            reach: Some(5400),
        },
        errors: vec![AgvError {
            error_type: "noRouteToNode".into(),
            error_references: Some(vec![
                ErrorReference {
                    reference_key: "orderId".into(),
                    reference_value: "order-17".into(),
                },
                ErrorReference {
                    reference_key: "nodeId".into(),
                    reference_value: "n3".into(),
                },
            ]),
            error_description: Some("aisle blocked".into()),
            error_hint: Some("clear the aisle or send a new order".into()),
            error_level: ErrorLevel::Warning,
        }],
        information: Some(vec![Information {
            info_type: "trackedObstacles".into(),
            info_references: Some(vec![InfoReference {
                reference_key: "count".into(),
                reference_value: "2".into(),
            }]),
            info_description: Some("people near the path".into()),
            info_level: InfoLevel::Info,
        }]),
        safety_state: SafetyState {
            e_stop: EStop::None,
            field_violation: false,
        },
    }
}

/// The state right after start-up: no order, nothing optional.
fn idle_state() -> State {
    State {
        header: header(0),
        maps: None,
        order_id: String::new(),
        order_update_id: 0,
        zone_set_id: None,
        last_node_id: String::new(),
        last_node_sequence_id: 0,
        driving: false,
        paused: None,
        new_base_request: None,
        distance_since_last_node: None,
        operating_mode: OperatingMode::Automatic,
        node_states: vec![],
        edge_states: vec![],
        agv_position: None,
        velocity: None,
        loads: None,
        action_states: vec![],
        battery_state: BatteryState {
            battery_charge: 100.0,
            battery_voltage: None,
            battery_health: None,
            charging: false,
            reach: None,
        },
        errors: vec![],
        information: None,
        safety_state: SafetyState {
            e_stop: EStop::AutoAck,
            field_violation: true,
        },
    }
}

/// The factsheet the service sends, built from the thesis vehicle's
/// figures (the default parameters).
fn factsheet() -> Factsheet {
    let params = agv_shared::params::Params::default();
    let vehicle = agv_fleet::factsheet::Vehicle::from_params(&params.vehicle);
    agv_fleet::factsheet::factsheet(&vehicle, header(1), 30.0, 0.1)
}

/// A realistic order: two released nodes joined by a released edge, then a
/// horizon edge and node; actions with parameters on node and edge.
fn order_json() -> Value {
    json!({
        "headerId": 7,
        "timestamp": "2026-12-13T12:34:56.789Z",
        "version": "2.1.0",
        "manufacturer": "Acme",
        "serialNumber": "AGV-1",
        "orderId": "order-17",
        "orderUpdateId": 0,
        "zoneSetId": "zones-a",
        "nodes": [
            {
                "nodeId": "n1",
                "sequenceId": 0,
                "released": true,
                "nodePosition": {"x": 12.5, "y": -3.25, "theta": 0.0, "allowedDeviationXY": 0.5,
                                 "allowedDeviationTheta": 0.2, "mapId": "hall-1"},
                "actions": []
            },
            {
                "nodeId": "n2",
                "sequenceId": 2,
                "nodeDescription": "shelf 4",
                "released": true,
                "nodePosition": {"x": 20.0, "y": -3.25, "theta": 1.25, "mapId": "hall-1"},
                "actions": [{
                    "actionType": "wait",
                    "actionId": "a1",
                    "blockingType": "HARD",
                    "actionParameters": [{"key": "duration", "value": 5.0}]
                }]
            },
            {
                "nodeId": "n3",
                "sequenceId": 4,
                "released": false,
                "nodePosition": {"x": 20.0, "y": 10.0, "mapId": "hall-1"},
                "actions": []
            }
        ],
        "edges": [
            {
                "edgeId": "e1",
                "sequenceId": 1,
                "released": true,
                "startNodeId": "n1",
                "endNodeId": "n2",
                "maxSpeed": 1.0,
                "orientationType": "TANGENTIAL",
                "rotationAllowed": false,
                "actions": [{
                    "actionType": "beep",
                    "actionId": "a0",
                    "actionDescription": "warn people",
                    "blockingType": "NONE",
                    "actionParameters": [{"key": "pattern", "value": [1, 0, 1]},
                                         {"key": "loud", "value": true}]
                }]
            },
            {
                "edgeId": "e2",
                "sequenceId": 3,
                "released": false,
                "startNodeId": "n2",
                "endNodeId": "n3",
                "actions": []
            }
        ]
    })
}

fn parse_order(json: &Value) -> Result<Order, serde_json::Error> {
    serde_json::from_slice(&serde_json::to_vec(json).unwrap())
}

#[test]
fn all_schemas_compile_despite_custom_keywords() {
    for file in [
        "order.schema",
        "instantActions.schema",
        "state.schema",
        "visualization.schema",
        "connection.schema",
        "factsheet.schema",
    ] {
        let schema = load_schema(file).unwrap();
        assert!(schema.get("subtopic").is_some(), "{file} has its subtopic");
        // An empty object is invalid for every schema but visualization:
        // shows the validator really compiled and runs.
        let empty = validate(file, &json!({}));
        assert_eq!(
            empty.is_ok(),
            file == "visualization.schema",
            "{file}: {empty:?}"
        );
    }
}

#[test]
fn state_is_schema_valid() {
    assert_valid("state.schema", &full_state());
    assert_valid("state.schema", &idle_state());
}

#[test]
fn every_state_enum_value_but_paused_is_schema_valid() {
    let mut state = full_state();
    for status in [
        ActionStatus::Waiting,
        ActionStatus::Initializing,
        ActionStatus::Running,
        ActionStatus::Finished,
        ActionStatus::Failed,
    ] {
        state.action_states[0].action_status = status;
        assert_valid("state.schema", &state);
    }
    for mode in [
        OperatingMode::Automatic,
        OperatingMode::SemiAutomatic,
        OperatingMode::Manual,
        OperatingMode::Service,
        OperatingMode::TeachIn,
    ] {
        state.operating_mode = mode;
        assert_valid("state.schema", &state);
    }
    for e_stop in [EStop::AutoAck, EStop::Manual, EStop::Remote, EStop::None] {
        state.safety_state.e_stop = e_stop;
        assert_valid("state.schema", &state);
    }
    state.errors[0].error_level = ErrorLevel::Fatal;
    if let Some(info) = state.information.as_mut() {
        info[0].info_level = InfoLevel::Debug;
    }
    if let Some(maps) = state.maps.as_mut() {
        maps[0].map_status = MapStatus::Disabled;
    }
    assert_valid("state.schema", &state);

    // The spec (6.11) has PAUSED, the official schema's enum lacks it.
    state.action_states[0].action_status = ActionStatus::Paused;
    let errors = validate("state.schema", &to_value(&state)).unwrap_err();
    assert!(errors.contains("/actionStates/0/actionStatus"), "{errors}");
}

#[test]
fn broken_state_fails_validation() {
    let mut json = to_value(&full_state());
    json.as_object_mut().unwrap().remove("safetyState");
    json["batteryState"]["batteryHealth"] = json!(101);
    let errors = validate("state.schema", &json).unwrap_err();
    assert!(errors.contains("safetyState"), "{errors}");
    assert!(errors.contains("/batteryState/batteryHealth"), "{errors}");
    assert_eq!(errors.lines().count(), 2, "all errors listed:\n{errors}");
}

#[test]
fn bad_timestamp_fails_format_check() {
    let mut connection = Connection {
        header: header(3),
        connection_state: ConnectionState::Online,
    };
    connection.header.timestamp = "yesterday".into();
    let errors = validate("connection.schema", &to_value(&connection)).unwrap_err();
    assert!(errors.contains("/timestamp"), "{errors}");
}

#[test]
fn visualization_is_schema_valid() {
    assert_valid(
        "visualization.schema",
        &Visualization {
            header: header(900),
            agv_position: Some(position()),
            velocity: Some(velocity()),
        },
    );
    assert_valid(
        "visualization.schema",
        &Visualization {
            header: header(901),
            agv_position: None,
            velocity: None,
        },
    );
}

#[test]
fn connection_is_schema_valid_in_each_state() {
    for (id, (state, spelled)) in [
        (ConnectionState::Online, "ONLINE"),
        (ConnectionState::Offline, "OFFLINE"),
        (ConnectionState::ConnectionBroken, "CONNECTIONBROKEN"),
    ]
    .into_iter()
    .enumerate()
    {
        let connection = Connection {
            header: header(id as u64),
            connection_state: state,
        };
        assert_valid("connection.schema", &connection);
        assert_eq!(to_value(&connection)["connectionState"], spelled);
    }
}

#[test]
fn factsheet_is_schema_valid() {
    let factsheet = factsheet();
    assert_valid("factsheet.schema", &factsheet);
    let json = to_value(&factsheet);
    let types: Vec<&str> = json["protocolFeatures"]["agvActions"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|a| a["actionType"].as_str())
        .collect();
    assert_eq!(
        types,
        [
            "startPause",
            "stopPause",
            "cancelOrder",
            "stateRequest",
            "factsheetRequest",
            "wait"
        ]
    );
    assert_eq!(json["protocolLimits"]["maxArrayLens"]["order.nodes"], 256);
    assert_eq!(json["protocolLimits"]["maxArrayLens"]["node.actions"], 8);
    let back: Factsheet = serde_json::from_value(json).unwrap();
    assert_eq!(back, factsheet);
}

#[test]
fn factsheet_blocking_types_trip_the_schema_bug() {
    // The schema puts `enum` on the array, not its items: any array fails.
    let mut factsheet = factsheet();
    factsheet.protocol_features.agv_actions[5].blocking_types = Some(vec![BlockingType::Hard]);
    let errors = validate("factsheet.schema", &to_value(&factsheet)).unwrap_err();
    assert!(
        errors.contains("/protocolFeatures/agvActions/5/blockingTypes"),
        "{errors}"
    );
}

#[test]
fn enum_spellings_match_the_schemas() {
    fn spelled<T: Serialize>(values: &[T]) -> Vec<Value> {
        values.iter().map(to_value).collect()
    }
    fn schema_enum(file: &str, pointer: &str) -> Vec<Value> {
        let schema = load_schema(file).unwrap();
        let found = schema.pointer(pointer).and_then(Value::as_array);
        found.unwrap_or_else(|| panic!("{file}{pointer}")).clone()
    }
    let fs = "factsheet.schema";
    let tf = "/properties/typeSpecification/properties";
    let pf = "/properties/protocolFeatures/properties";
    let cases: Vec<(&str, String, Vec<Value>)> = vec![
        (
            "connection.schema",
            "/properties/connectionState/enum".into(),
            spelled(&[
                ConnectionState::Online,
                ConnectionState::Offline,
                ConnectionState::ConnectionBroken,
            ]),
        ),
        (
            "order.schema",
            "/definitions/action/properties/blockingType/enum".into(),
            spelled(&[BlockingType::None, BlockingType::Soft, BlockingType::Hard]),
        ),
        (
            "instantActions.schema",
            "/properties/actions/items/properties/blockingType/enum".into(),
            spelled(&[BlockingType::None, BlockingType::Soft, BlockingType::Hard]),
        ),
        (
            "state.schema",
            "/properties/operatingMode/enum".into(),
            spelled(&[
                OperatingMode::Automatic,
                OperatingMode::SemiAutomatic,
                OperatingMode::Manual,
                OperatingMode::Service,
                OperatingMode::TeachIn,
            ]),
        ),
        (
            "state.schema",
            "/properties/actionStates/items/properties/actionStatus/enum".into(),
            // PAUSED left out: see every_state_enum_value_but_paused_is_schema_valid.
            spelled(&[
                ActionStatus::Waiting,
                ActionStatus::Initializing,
                ActionStatus::Running,
                ActionStatus::Finished,
                ActionStatus::Failed,
            ]),
        ),
        (
            "state.schema",
            "/properties/errors/items/properties/errorLevel/enum".into(),
            spelled(&[ErrorLevel::Warning, ErrorLevel::Fatal]),
        ),
        (
            "state.schema",
            "/properties/information/items/properties/infoLevel/enum".into(),
            spelled(&[InfoLevel::Info, InfoLevel::Debug]),
        ),
        (
            "state.schema",
            "/properties/safetyState/properties/eStop/enum".into(),
            spelled(&[EStop::AutoAck, EStop::Manual, EStop::Remote, EStop::None]),
        ),
        (
            "state.schema",
            "/properties/maps/items/properties/mapStatus/enum".into(),
            spelled(&[MapStatus::Enabled, MapStatus::Disabled]),
        ),
        (
            fs,
            format!("{tf}/agvKinematic/enum"),
            spelled(&[
                AgvKinematic::Diff,
                AgvKinematic::Omni,
                AgvKinematic::ThreeWheel,
            ]),
        ),
        (
            fs,
            format!("{tf}/agvClass/enum"),
            spelled(&[
                AgvClass::Forklift,
                AgvClass::Conveyor,
                AgvClass::Tugger,
                AgvClass::Carrier,
            ]),
        ),
        (
            fs,
            format!("{tf}/localizationTypes/items/enum"),
            spelled(&[
                LocalizationType::Natural,
                LocalizationType::Reflector,
                LocalizationType::Rfid,
                LocalizationType::Dmc,
                LocalizationType::Spot,
                LocalizationType::Grid,
            ]),
        ),
        (
            fs,
            format!("{tf}/navigationTypes/items/enum"),
            spelled(&[
                NavigationType::PhysicalLineGuided,
                NavigationType::VirtualLineGuided,
                NavigationType::Autonomous,
            ]),
        ),
        (
            fs,
            format!("{pf}/optionalParameters/items/properties/support/enum"),
            spelled(&[Support::Supported, Support::Required]),
        ),
        (
            fs,
            format!("{pf}/agvActions/items/properties/actionScopes/items/enum"),
            spelled(&[ActionScope::Instant, ActionScope::Node, ActionScope::Edge]),
        ),
        (
            fs,
            format!(
                "{pf}/agvActions/items/properties/actionParameters/items/properties/valueDataType/enum"
            ),
            spelled(&[
                ValueDataType::Bool,
                ValueDataType::Number,
                ValueDataType::Integer,
                ValueDataType::Float,
                ValueDataType::String,
                ValueDataType::Object,
                ValueDataType::Array,
            ]),
        ),
        (
            fs,
            "/properties/agvGeometry/properties/wheelDefinitions/items/properties/type/enum".into(),
            spelled(&[
                WheelType::Drive,
                WheelType::Caster,
                WheelType::Fixed,
                WheelType::Mecanum,
            ]),
        ),
    ];
    for (file, pointer, ours) in cases {
        assert_eq!(ours, schema_enum(file, &pointer), "{file}{pointer}");
    }
}

#[test]
fn valid_order_parses_and_round_trips() {
    let json = order_json();
    validate("order.schema", &json).unwrap();
    let order = parse_order(&json).unwrap();
    assert_eq!(order.header.version, "2.1.0");
    assert_eq!(order.order_update_id, 0);
    assert_eq!(order.nodes.len(), 3);
    assert_eq!(order.edges.len(), 2);
    let horizon: Vec<&str> = order
        .nodes
        .iter()
        .filter(|n| !n.released)
        .map(|n| n.node_id.as_str())
        .collect();
    assert_eq!(horizon, ["n3"]);
    let wait = &order.nodes[1].actions[0];
    assert_eq!(wait.blocking_type, BlockingType::Hard);
    assert_eq!(wait.parameter("duration"), Some(&json!(5.0)));
    assert_eq!(
        order.edges[0].actions[0].parameter("pattern"),
        Some(&json!([1, 0, 1]))
    );
    let deviation = order.nodes[0]
        .node_position
        .as_ref()
        .and_then(|p| p.allowed_deviation_xy);
    assert_eq!(deviation, Some(0.5));
    assert!(
        order
            .edges
            .iter()
            .all(|e| e.trajectory.is_none() && e.corridor.is_none())
    );
    // What we parsed is exactly what was sent.
    assert_eq!(to_value(&order), json);
}

#[test]
fn instant_actions_parse() {
    let json = json!({
        "headerId": 8,
        "timestamp": "2026-12-13T12:35:00.000Z",
        "version": "2.1.0",
        "manufacturer": "Acme",
        "serialNumber": "AGV-1",
        "actions": [
            {"actionType": "startPause", "actionId": "i1", "blockingType": "HARD"},
            {"actionType": "factsheetRequest", "actionId": "i2", "blockingType": "NONE",
             "actionParameters": []}
        ]
    });
    validate("instantActions.schema", &json).unwrap();
    let actions: InstantActions = serde_json::from_value(json.clone()).unwrap();
    assert_eq!(actions.actions[0].action_type, "startPause");
    assert_eq!(actions.actions[0].parameter("anything"), None);
    assert_eq!(to_value(&actions), json);
    assert_valid("instantActions.schema", &actions);
}

#[test]
fn order_missing_order_update_id_fails() {
    let mut json = order_json();
    json.as_object_mut().unwrap().remove("orderUpdateId");
    assert!(
        validate("order.schema", &json).is_err(),
        "schema agrees it is invalid"
    );
    let err = parse_order(&json).unwrap_err();
    assert!(err.to_string().contains("orderUpdateId"), "{err}");
}

#[test]
fn order_with_wrong_required_fields_fails() {
    type Breaker = fn(&mut Value);
    let cases: [(&str, Breaker); 6] = [
        ("negative sequenceId", |j| {
            j["nodes"][0]["sequenceId"] = json!(-2)
        }),
        ("fractional headerId", |j| j["headerId"] = json!(7.5)),
        ("unknown blockingType", |j| {
            j["nodes"][1]["actions"][0]["blockingType"] = json!("MEDIUM")
        }),
        ("node without actions", |j| {
            j["nodes"][2].as_object_mut().unwrap().remove("actions");
        }),
        ("edge without endNodeId", |j| {
            j["edges"][1].as_object_mut().unwrap().remove("endNodeId");
        }),
        ("parameter without value", |j| {
            j["nodes"][1]["actions"][0]["actionParameters"][0]
                .as_object_mut()
                .unwrap()
                .remove("value");
        }),
    ];
    for (what, break_it) in cases {
        let mut json = order_json();
        break_it(&mut json);
        assert!(
            validate("order.schema", &json).is_err(),
            "schema accepts {what}"
        );
        assert!(parse_order(&json).is_err(), "we accept {what}");
    }
}

#[test]
fn order_parses_leniently() {
    let mut json = order_json();
    // Unknown fields are ignored, missing optional ones are fine.
    json["vendorExtension"] = json!({"colour": "orange"});
    json.as_object_mut().unwrap().remove("zoneSetId");
    json["nodes"][0]
        .as_object_mut()
        .unwrap()
        .remove("nodePosition");
    let order = parse_order(&json).unwrap();
    assert_eq!(order.zone_set_id, None);
    assert_eq!(order.nodes[0].node_position, None);

    // Trajectory and corridor are kept, so the service can reject them.
    json["edges"][0]["trajectory"] = json!({
        "degree": 1, "knotVector": [0.0, 0.0, 1.0, 1.0],
        "controlPoints": [{"x": 12.5, "y": -3.25}, {"x": 20.0, "y": -3.25}]
    });
    json["edges"][0]["corridor"] = json!({"leftWidth": 0.5, "rightWidth": 0.5});
    validate("order.schema", &json).unwrap();
    let order = parse_order(&json).unwrap();
    assert!(order.edges[0].trajectory.is_some());
    assert!(order.edges[0].corridor.is_some());
}
