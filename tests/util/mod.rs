pub mod harness;
pub use harness::*;
pub mod mqtt;
pub mod passages;
