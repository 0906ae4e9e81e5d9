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
}

impl StopLatch {
    /// Latched from the start (a restarted wheel loop that finds the
    /// operator's latch still on record).
    pub fn operator_latched() -> Self {
        Self {
            operator: true,
            shutdown: false,
        }
    }

    /// Applies one request. Unknown bytes read as a shutdown latch (see
    /// [`StopRequest::action`] and [`StopRequest::source`]).
    pub fn apply(&mut self, request: &StopRequest) {
        match (request.source(), request.action()) {
            (StopSource::Operator, StopAction::Latch) => self.operator = true,
            (StopSource::Operator, StopAction::Release) => self.operator = false,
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
        latch.apply(&request(StopSource::Operator, StopAction::Release));
        assert!(!latch.operator());
        latch.apply(&request(StopSource::Shutdown, StopAction::Latch));
        latch.apply(&request(StopSource::Shutdown, StopAction::Release));
        latch.apply(&request(StopSource::Operator, StopAction::Release));
        assert!(latch.shutdown(), "a shutdown latch is never released");
        assert_eq!(latch.bits(), LATCH_SHUTDOWN);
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
