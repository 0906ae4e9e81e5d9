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
    /// The whole sample as JSON (the plain view before trimming, and what
    /// its schema is inferred from).
    fn json(&self) -> serde_json::Value;
    fn views(&self, topic: &str) -> Vec<foxglove::View>;
    /// The schema text for a view of this sample with schema `name`.
    fn schema_text(&self, name: &str) -> Vec<u8>;
}

impl<T: Sample + Serialize> Recordable for T {
    fn type_name(&self) -> &'static str {
        T::TYPE_NAME
    }
    fn stamp_ns(&self) -> u64 {
        self.header().stamp_ns
    }
    fn raw(&self) -> Result<Vec<u8>, postcard::Error> {
        let mut bytes = postcard::to_allocvec(self)?;
        // A fixed-capacity sample ends in unused, zeroed entries (a track
        // list of 2 tracks is 8 kB, 7.7 of them zeros): they are left out,
        // and `file::decode` puts them back.
        let used = bytes.iter().rposition(|&b| b != 0).map_or(0, |i| i + 1);
        bytes.truncate(used);
        Ok(bytes)
    }
    fn json(&self) -> serde_json::Value {
        serde_json::to_value(self).unwrap_or_default()
    }
    fn views(&self, topic: &str) -> Vec<foxglove::View> {
        foxglove::views(topic, self, T::TYPE_NAME, self.json())
    }
    fn schema_text(&self, name: &str) -> Vec<u8> {
        foxglove::schema_text(name, self, || self.json())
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
