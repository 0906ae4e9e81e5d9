//! Latched stops (pure): the operator's emergency stop and the launcher's
//! shutdown. A latch holds the vehicle stopped whatever any drive command
//! says; only the operator's own latch can be released, by an explicit
//! release request. The shutdown latch holds until the wheel loop exits,
//! so nothing (a planner still running, a jog tool) can drive the vehicle
//! again once the launcher has decided to stop.
use agv_shared::msg::{LATCH_OPERATOR, LATCH_SHUTDOWN, StopAction, StopRequest, StopSource};

/// Which stops are latched.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StopLatch {
    operator: bool,
    shutdown: bool,
    /// When the newest operator latch was decided (its `issued_ns`).
    latched_at_ns: u64,
}

impl StopLatch {
    /// Latched from the start (a restarted wheel loop that finds the
    /// operator's latch, decided at `issued_ns`, still on record).
    pub fn operator_latched(issued_ns: u64) -> Self {
        Self {
            operator: true,
            shutdown: false,
            latched_at_ns: issued_ns,
        }
    }

    /// Applies one request. Unknown bytes read as a shutdown latch (see
    /// [`StopRequest::action`] and [`StopRequest::source`]).
    pub fn apply(&mut self, request: &StopRequest) {
        match (request.source(), request.action()) {
            (StopSource::Operator, StopAction::Latch) => {
                self.operator = true;
                self.latched_at_ns = self.latched_at_ns.max(request.issued_ns);
            }
            // Only a release decided after the newest latch: requests reach
            // a subscriber in no particular order across publishers (and
            // history replays each live publisher's last one on connect).
            (StopSource::Operator, StopAction::Release) => {
                if request.issued_ns > self.latched_at_ns {
                    self.operator = false;
                }
            }
            (StopSource::Shutdown, StopAction::Latch) => self.shutdown = true,
            // A shutdown is not undone: the launch is ending.
            (StopSource::Shutdown, StopAction::Release) => {}
        }
    }

    /// The operator's emergency stop is latched.
    pub fn operator(&self) -> bool {
        self.operator
    }

    /// The launcher's shutdown stop is latched.
    pub fn shutdown(&self) -> bool {
        self.shutdown
    }

    /// As [`agv_shared::msg::WheelState::latches`] bits.
    pub fn bits(&self) -> u8 {
        (if self.operator { LATCH_OPERATOR } else { 0 })
            | (if self.shutdown { LATCH_SHUTDOWN } else { 0 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(source: StopSource, action: StopAction) -> StopRequest {
        StopRequest {
            source: source.into(),
            action: action.into(),
            ..StopRequest::default()
        }
    }

    #[test]
    fn operator_latch_holds_until_released_and_shutdown_holds_for_good() {
        let mut latch = StopLatch::default();
        latch.apply(&request(StopSource::Operator, StopAction::Latch));
        assert!(latch.operator());
        latch.apply(&StopRequest {
            issued_ns: 1,
            ..request(StopSource::Operator, StopAction::Release)
        });
        assert!(!latch.operator());
        latch.apply(&request(StopSource::Shutdown, StopAction::Latch));
        latch.apply(&request(StopSource::Shutdown, StopAction::Release));
        latch.apply(&request(StopSource::Operator, StopAction::Release));
        assert!(latch.shutdown(), "a shutdown latch is never released");
        assert_eq!(latch.bits(), LATCH_SHUTDOWN);
    }

    #[test]
    fn a_release_decided_before_the_newest_latch_is_ignored() {
        let at = |source, action, issued_ns| StopRequest {
            issued_ns,
            ..request(source, action)
        };
        let mut latch = StopLatch::default();
        latch.apply(&at(StopSource::Operator, StopAction::Latch, 200));
        latch.apply(&at(StopSource::Operator, StopAction::Release, 100));
        assert!(latch.operator(), "an older release does not undo it");
        latch.apply(&at(StopSource::Operator, StopAction::Release, 300));
        assert!(!latch.operator());
        let mut restarted = StopLatch::operator_latched(500);
        restarted.apply(&at(StopSource::Operator, StopAction::Release, 400));
        assert!(restarted.operator(), "the record's latch is newer");
    }

    #[test]
    fn a_zeroed_or_garbled_request_latches() {
        let mut latch = StopLatch::default();
        latch.apply(&StopRequest::default());
        assert!(latch.operator(), "zero is an operator latch");
        let mut latch = StopLatch::default();
        latch.apply(&StopRequest {
            action: 200,
            source: 200,
            ..StopRequest::default()
        });
        assert!(latch.shutdown(), "unknown bytes latch for good");
    }
}
