//! What the recorder hands its writers (the MCAP file, the live view): a
//! taken sample that encodes itself both ways, and a topic's counters.
use super::foxglove;
use agv_shared::msg::Sample;
use serde::Serialize;

/// A sample on its way to the writer.
pub struct Taken {
    pub(super) topic: &'static str,
    pub(super) log_ns: u64,
    pub(super) sample: Box<dyn Recordable>,
}

/// A sample the writer can encode both ways.
pub(super) trait Recordable: Send {
    fn type_name(&self) -> &'static str;
    fn stamp_ns(&self) -> u64;
    fn raw(&self) -> Result<Vec<u8>, postcard::Error>;
    fn views(&self, topic: &str) -> Vec<foxglove::View>;
}

impl<T: Sample + Serialize> Recordable for T {
    fn type_name(&self) -> &'static str {
        T::TYPE_NAME
    }
    fn stamp_ns(&self) -> u64 {
        self.header().stamp_ns
    }
    fn raw(&self) -> Result<Vec<u8>, postcard::Error> {
        postcard::to_allocvec(self)
    }
    fn views(&self, topic: &str) -> Vec<foxglove::View> {
        foxglove::views(topic, self, T::TYPE_NAME, || {
            serde_json::to_value(self).unwrap_or_default()
        })
    }
}

/// Counters for one topic.
#[derive(Debug, Default, Clone, Copy)]
pub struct TopicCounts {
    /// Samples handed to the writer.
    pub recorded: u64,
    /// Samples the publisher sent that this subscriber never saw
    /// (sequence gaps; not counted on decimated topics).
    pub lost: u64,
    /// Samples dropped because the writer fell behind.
    pub dropped: u64,
}
