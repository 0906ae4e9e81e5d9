//! VDA 5050 2.1.0 messages as serde types, and the protocol's identity.
//!
//! Field names follow the official JSON schemas (vendored in
//! `schemas/vda5050-2.1.0`, checked by `tests/schemas.rs`). Incoming
//! messages ([`Order`], [`InstantActions`]) ignore unknown fields and accept
//! missing optional ones, but a missing required field, a negative or
//! fractional id or an unknown enum value fails `serde_json::from_slice`:
//! that failure is the service's `validationError` path.
//!
//! The protocol version and the MQTT topic layout live only in this file, so
//! moving to VDA 5050 3.0 starts here.

mod connection;
mod factsheet;
mod header;
mod instant_actions;
mod order;
mod protocol;
mod state;
pub mod time;
mod visualization;

pub use connection::{Connection, ConnectionState};
pub use factsheet::{
    ActionScope, AgvAction, AgvActionParameter, AgvClass, AgvGeometry, AgvKinematic, Envelope2d,
    Envelope3d, Factsheet, LoadSet, LoadSpecification, LocalizationType, MaxArrayLens,
    MaxStringLens, NavigationType, Network, OptionalParameter, PhysicalParameters, PolygonPoint,
    ProtocolFeatures, ProtocolLimits, Support, Timing, TypeSpecification, ValueDataType,
    VehicleConfig, VersionInfo, WheelDefinition, WheelPosition, WheelType,
};
pub use header::Header;
pub use instant_actions::InstantActions;
pub use order::{Action, ActionParameter, BlockingType, Edge, Node, NodePosition, Order};
pub use state::{
    ActionState, ActionStatus, AgvError, AgvPosition, BatteryState, BoundingBoxReference, EStop,
    EdgeState, ErrorLevel, ErrorReference, InfoLevel, InfoReference, Information, Load,
    LoadDimensions, Map, MapStatus, NodeState, OperatingMode, SafetyState, State, Velocity,
};
pub use visualization::Visualization;

pub use protocol::{Leaf, MAJOR, VERSION, same_major, topic};
