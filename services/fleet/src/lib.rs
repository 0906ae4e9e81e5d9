//! The fleet service: the vehicle's side of VDA 5050 2.1.0. A master
//! control sends orders and instant actions over MQTT; the service checks
//! them, hands the released part of an order to the planner as a route and
//! reports the vehicle's state back.
//! * [`vda`]: the messages, the protocol's version and topic layout;
//! * [`identity`], [`broker`]: who the vehicle is, where its broker is;
//! * [`check`]: an order's structure and what the vehicle can do;
//! * [`book`]: the order held, its progress, actions and errors (pure);
//! * [`report`]: the state and visualization messages (pure);
//! * [`factsheet`]: the factsheet, from the vehicle's parameters;
//! * [`link`]: the MQTT connection (last will, QoS, reconnection, TLS);
//! * [`node`]: the service as a node: inputs in, what to send when out.
pub mod book;
pub mod broker;
pub mod check;
pub mod factsheet;
pub mod identity;
pub mod link;
pub mod node;
pub mod report;
pub mod vda;
