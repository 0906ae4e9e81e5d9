//! The supervisor's decisions, pure (like copper's `CuMonitor`): given what
//! happened to a service and when, what to do. No processes here, so the
//! restart policy, the exponential back-off and the intensity limit (at
//! most N restarts in T seconds, then escalate, as OTP and systemd do) are
//! tested without spawning anything. The launcher owns the processes.
use serde::Deserialize;
use std::collections::VecDeque;
use std::time::Duration;

/// When a service that stopped is started again.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RestartPolicy {
    /// Never.
    Never,
    /// When it failed: a non-zero exit, a signal, or a missed heartbeat.
    OnFailure,
    /// Whenever it stops, unless the launcher is shutting down.
    Always,
}

/// How a service stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stopped {
    /// Exit code 0.
    Clean,
    /// A non-zero exit code or a signal.
    Failed,
    /// Its heartbeat stopped; the launcher killed it.
    Hung,
}

/// What to do about it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decision {
    /// Start it again after this delay.
    Restart {
        /// Back-off before the restart.
        after: Duration,
    },
    /// Leave it stopped (its policy says so).
    LeaveStopped,
    /// It failed too often: stop the vehicle and shut the system down.
    Escalate {
        /// Restarts within the window when it gave up.
        restarts: usize,
    },
}

/// The restart settings of one service.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestartRules {
    /// The policy.
    pub policy: RestartPolicy,
    /// First back-off; doubles per consecutive restart.
    pub backoff: Duration,
    /// Longest back-off.
    pub backoff_max: Duration,
    /// At most this many restarts ...
    pub max_restarts: usize,
    /// ... within this window, else escalate.
    pub window: Duration,
}

/// One service's restart history.
#[derive(Debug, Clone)]
pub struct RestartTracker {
    rules: RestartRules,
    recent_s: VecDeque<f64>,
    consecutive: u32,
}

impl RestartTracker {
    /// No restarts yet.
    pub fn new(rules: RestartRules) -> Self {
        Self {
            rules,
            recent_s: VecDeque::new(),
            consecutive: 0,
        }
    }

    /// The service stopped at `now_s` (seconds on the launcher's clock).
    pub fn on_stopped(&mut self, now_s: f64, how: Stopped) -> Decision {
        let wanted = match (self.rules.policy, how) {
            (RestartPolicy::Never, _) => false,
            (RestartPolicy::OnFailure, Stopped::Clean) => false,
            (RestartPolicy::OnFailure, _) | (RestartPolicy::Always, _) => true,
        };
        if !wanted {
            return Decision::LeaveStopped;
        }
        let window = self.rules.window.as_secs_f64();
        while self.recent_s.front().is_some_and(|&t| now_s - t > window) {
            self.recent_s.pop_front();
        }
        if self.recent_s.len() >= self.rules.max_restarts {
            return Decision::Escalate {
                restarts: self.recent_s.len(),
            };
        }
        self.recent_s.push_back(now_s);
        let factor = 2u32.saturating_pow(self.consecutive.min(16));
        self.consecutive += 1;
        Decision::Restart {
            after: (self.rules.backoff * factor).min(self.rules.backoff_max),
        }
    }

    /// The service has run long enough to count as healthy again: the next
    /// restart starts from the first back-off.
    pub fn on_healthy(&mut self) {
        self.consecutive = 0;
    }

    /// Restarts so far within the window.
    pub fn restarts_in_window(&self) -> usize {
        self.recent_s.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rules(policy: RestartPolicy) -> RestartRules {
        RestartRules {
            policy,
            backoff: Duration::from_millis(100),
            backoff_max: Duration::from_millis(1000),
            max_restarts: 3,
            window: Duration::from_secs(10),
        }
    }

    #[test]
    fn policies_decide_what_a_stop_means() {
        let mut never = RestartTracker::new(rules(RestartPolicy::Never));
        assert_eq!(
            never.on_stopped(0.0, Stopped::Failed),
            Decision::LeaveStopped
        );
        let mut on_failure = RestartTracker::new(rules(RestartPolicy::OnFailure));
        assert_eq!(
            on_failure.on_stopped(0.0, Stopped::Clean),
            Decision::LeaveStopped
        );
        assert!(matches!(
            on_failure.on_stopped(0.0, Stopped::Hung),
            Decision::Restart { .. }
        ));
        let mut always = RestartTracker::new(rules(RestartPolicy::Always));
        assert!(matches!(
            always.on_stopped(0.0, Stopped::Clean),
            Decision::Restart { .. }
        ));
    }

    #[test]
    fn back_off_doubles_up_to_its_cap_and_resets_when_healthy() {
        let mut sut = RestartTracker::new(RestartRules {
            max_restarts: 100,
            ..rules(RestartPolicy::Always)
        });
        let delays: Vec<u64> = (0..6)
            .map(|k| match sut.on_stopped(f64::from(k), Stopped::Failed) {
                Decision::Restart { after } => after.as_millis() as u64,
                other => panic!("{other:?}"),
            })
            .collect();
        assert_eq!(delays, vec![100, 200, 400, 800, 1000, 1000]);
        sut.on_healthy();
        assert_eq!(
            sut.on_stopped(7.0, Stopped::Failed),
            Decision::Restart {
                after: Duration::from_millis(100)
            }
        );
    }

    #[test]
    fn too_many_restarts_in_the_window_escalate_and_the_window_slides() {
        let mut sut = RestartTracker::new(rules(RestartPolicy::OnFailure));
        for t in [0.0, 1.0, 2.0] {
            assert!(matches!(
                sut.on_stopped(t, Stopped::Failed),
                Decision::Restart { .. }
            ));
        }
        assert_eq!(
            sut.on_stopped(3.0, Stopped::Failed),
            Decision::Escalate { restarts: 3 }
        );
        // 10.5 s later the first two have left the window.
        assert!(matches!(
            sut.on_stopped(11.5, Stopped::Failed),
            Decision::Restart { .. }
        ));
        assert_eq!(sut.restarts_in_window(), 2);
    }
}
