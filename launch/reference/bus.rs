//! The reference simulation's transport: in one process a sample is handed
//! over by reference, and the bus only numbers it per topic, as a
//! publisher does ([`agv_shared::transport::Publisher`] starts at 0), so
//! pairing by sequence number works the same. What the samples say (stamps,
//! validity, pairing) the nodes decide; and every sample goes past the tap.
use agv_shared::msg::Sample;
use agv_shared::topics::Topic;
use serde::Serialize;

/// Sees every sample the reference simulation hands over.
pub trait Tap {
    /// `sample` was published on `topic`.
    fn take<T: Sample + Serialize>(&mut self, topic: &'static Topic<T>, sample: &T);
}

/// A tap that looks at nothing.
pub struct NoTap;

impl Tap for NoTap {
    fn take<T: Sample + Serialize>(&mut self, _: &'static Topic<T>, _: &T) {}
}

/// One topic's sequence numbers.
pub struct Wire<T: Sample> {
    topic: &'static Topic<T>,
    next_seq: u64,
}

impl<T: Sample + Serialize> Wire<T> {
    /// A wire for `topic`.
    pub fn new(topic: &'static Topic<T>) -> Self {
        Self { topic, next_seq: 0 }
    }

    /// `sample` numbered and shown to `tap`, as a subscriber gets it.
    pub fn carry(&mut self, mut sample: T, tap: &mut impl Tap) -> T {
        sample.header_mut().seq = self.next_seq;
        self.next_seq += 1;
        tap.take(self.topic, &sample);
        sample
    }
}
