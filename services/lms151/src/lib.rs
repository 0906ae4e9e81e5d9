//! agv-lms151: the SICK LMS-151 on its real protocol, SOPAS CoLa-A over TCP.
//!
//! * [`framing`]: STX/ETX framing, resynchronising on garbage;
//! * [`values`]: CoLa-A numbers and strings;
//! * [`scandata`]: the LMDscandata telegram, every field, parse and format.
//!
//! Pure: no sockets, no clock. The driver and the emulator that own the
//! TCP connections build on these.
#![warn(missing_docs)]

pub mod command;
pub mod convert;
pub mod device_clock;
pub mod driver;
pub mod emulator;
pub mod error;
pub mod framing;
pub mod scandata;
pub mod values;

pub use error::ParseError;
