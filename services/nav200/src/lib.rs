//! agv-nav200: the SICK NAV-200's binary telegrams (RS-232, 19200 8E1),
//! pure: frames with their BCC, a resynchronising framer, and the requests
//! and replies the driver and the emulator exchange. No serial port here.
#![warn(missing_docs)]

pub mod convert;
pub mod device;
pub mod driver;
pub mod emulator;
pub mod frame;
pub mod locate;
pub mod message;
pub mod serial;

pub use frame::{Frame, FrameError, Framer, FramerStats};
pub use message::{Position, Reply, Request};
