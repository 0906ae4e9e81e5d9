//! One `use agv_shared::prelude::*;` gives a service process what it needs.
pub use crate::clock::{Clock, ManualClock, MonotonicClock, RunClock, Stamp};
pub use crate::domain::Domain;
pub use crate::msg::*;
pub use crate::topics::{self, Topic};
pub use crate::transport::{
    Freshness, Publisher, Subscriber, TransportError, Wake, freshness, wait_loop,
};
