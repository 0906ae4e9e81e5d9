//! `[nav200]`: the NAV-200 driver's link.
use super::check::Check;
use serde::{Deserialize, Serialize};

/// The NAV-200 driver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Nav200Params {
    /// Sliding mean the device averages its fixes over (`PN`).
    pub sliding_mean: u8,
    /// Waiting for one reply, ms (the device answers once per ~125 ms
    /// cycle).
    pub reply_timeout_ms: u64,
    /// Consecutive timeouts before the set-up is run again.
    pub timeouts_before_reinit: u32,
    /// First wait before reopening a port that failed, ms; doubles ...
    pub backoff_min_ms: u64,
    /// ... up to this, ms.
    pub backoff_max_ms: u64,
}

impl Default for Nav200Params {
    fn default() -> Self {
        Self {
            sliding_mean: 4,
            reply_timeout_ms: 500,
            timeouts_before_reinit: 3,
            backoff_min_ms: 100,
            backoff_max_ms: 2000,
        }
    }
}

impl Nav200Params {
    /// A checked range per key.
    pub(super) fn ranges(&self) -> Vec<Check> {
        vec![
            (
                "nav200.sliding_mean",
                f64::from(self.sliding_mean),
                1.0,
                255.0,
            ),
            (
                "nav200.reply_timeout_ms",
                self.reply_timeout_ms as f64,
                10.0,
                10_000.0,
            ),
            (
                "nav200.timeouts_before_reinit",
                f64::from(self.timeouts_before_reinit),
                1.0,
                1000.0,
            ),
            (
                "nav200.backoff_min_ms",
                self.backoff_min_ms as f64,
                1.0,
                60_000.0,
            ),
            (
                "nav200.backoff_max_ms",
                self.backoff_max_ms as f64,
                self.backoff_min_ms as f64,
                60_000.0,
            ),
        ]
    }
}
