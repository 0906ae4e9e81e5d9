//! One service's phase under supervision, as a pure function of (phase,
//! what was seen this tick) -> what to do: start it, keep it, kill it as
//! hung, or handle its exit. The launcher owns the processes and does what
//! this says; the restart decision after a stop is [`super::policy`]'s.
//! Generic over the process handle, so it is tested without processes.
use super::policy::Stopped;
use std::time::{Duration, Instant};

/// Where a service is.
#[derive(Debug, PartialEq, Eq)]
pub enum Phase<C> {
    /// Waiting for its dependencies or a back-off to pass.
    Waiting {
        /// Not before this.
        not_before: Instant,
    },
    /// Running, not yet heard from.
    Starting {
        /// The process.
        child: C,
        /// Started at.
        since: Instant,
    },
    /// Running and beating.
    Up {
        /// The process.
        child: C,
        /// Started at.
        since: Instant,
        /// Its last heartbeat.
        last_beat: Instant,
    },
    /// Stopped for good (its policy said so).
    Done,
}

/// What the launcher saw of one service in one tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Seen {
    /// The tick's time.
    pub now: Instant,
    /// A heartbeat of it arrived.
    pub heard: bool,
    /// Its process exited: successfully or not.
    pub exited: Option<bool>,
    /// Its dependencies are up (see [`dependencies_met`]).
    pub dependencies_met: bool,
}

/// What to do.
#[derive(Debug, PartialEq, Eq)]
pub enum Step<C> {
    /// Stay (or move without a process action) in this phase.
    Stay(Phase<C>),
    /// Start its process now.
    Start,
    /// Silent too long (or never came up): kill this process, then handle
    /// the stop as [`Stopped::Hung`].
    KillHung(C),
    /// Its process exited: handle the stop.
    Exited(Stopped),
}

/// How long a service may be silent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Deadlines {
    /// Between heartbeats once up.
    pub heartbeat: Duration,
    /// From start to its first heartbeat.
    pub first_beat: Duration,
    /// Up this long counts as healthy again (the back-off resets).
    pub healthy_after: Duration,
}

impl Deadlines {
    /// A first heartbeat may take 20 heartbeat deadlines (start-up loads,
    /// servo designs, connections).
    pub fn for_heartbeat(heartbeat: Duration, healthy_after: Duration) -> Self {
        Self {
            heartbeat,
            first_beat: heartbeat * 20,
            healthy_after,
        }
    }
}

/// The next step of a service in `phase`; and whether it has now been up
/// long enough to count as healthy.
pub fn step<C>(phase: Phase<C>, seen: &Seen, limits: &Deadlines) -> (Step<C>, bool) {
    let now = seen.now;
    if let (Some(success), Phase::Starting { .. } | Phase::Up { .. }) = (seen.exited, &phase) {
        let how = if success {
            Stopped::Clean
        } else {
            Stopped::Failed
        };
        return (Step::Exited(how), false);
    }
    match phase {
        Phase::Waiting { not_before } if now >= not_before && seen.dependencies_met => {
            (Step::Start, false)
        }
        Phase::Starting { child, since } if seen.heard => (
            Step::Stay(Phase::Up {
                child,
                since,
                last_beat: now,
            }),
            false,
        ),
        Phase::Starting { child, since } if now.duration_since(since) > limits.first_beat => {
            (Step::KillHung(child), false)
        }
        Phase::Up {
            child,
            since,
            last_beat,
        } => {
            let last_beat = if seen.heard { now } else { last_beat };
            let healthy = now.duration_since(since) > limits.healthy_after;
            if now.duration_since(last_beat) > limits.heartbeat {
                return (Step::KillHung(child), false);
            }
            let up = Phase::Up {
                child,
                since,
                last_beat,
            };
            (Step::Stay(up), healthy)
        }
        other => (Step::Stay(other), false),
    }
}

/// Whether a service may start: every service it runs after is up. A
/// restart does not wait for one that stopped for good (a recorder that
/// died must not keep the planner down); a first start does (the launcher
/// reports it stranded).
pub fn dependencies_met(after: &[String], up: &[String], done: &[String], restarted: bool) -> bool {
    after
        .iter()
        .all(|d| up.contains(d) || (restarted && done.contains(d)))
}

#[cfg(test)]
mod tests {
    use super::*;

    const BEAT: Duration = Duration::from_millis(500);

    fn limits() -> Deadlines {
        Deadlines::for_heartbeat(BEAT, Duration::from_secs(10))
    }

    fn seen(now: Instant) -> Seen {
        Seen {
            now,
            heard: false,
            exited: None,
            dependencies_met: true,
        }
    }

    fn ms(t0: Instant, ms: u64) -> Instant {
        t0 + Duration::from_millis(ms)
    }

    #[test]
    fn a_waiting_service_starts_once_its_back_off_passed_and_its_dependencies_are_up() {
        let t0 = Instant::now();
        let waiting = || Phase::<u32>::Waiting {
            not_before: ms(t0, 100),
        };
        assert_eq!(
            step(waiting(), &seen(ms(t0, 50)), &limits()).0,
            Step::Stay(waiting())
        );
        let blocked = Seen {
            dependencies_met: false,
            ..seen(ms(t0, 200))
        };
        assert_eq!(
            step(waiting(), &blocked, &limits()).0,
            Step::Stay(waiting())
        );
        assert_eq!(
            step(waiting(), &seen(ms(t0, 200)), &limits()).0,
            Step::Start
        );
    }

    #[test]
    fn a_first_heartbeat_makes_a_starting_service_up() {
        let t0 = Instant::now();
        let heard = Seen {
            heard: true,
            ..seen(ms(t0, 30))
        };
        let (next, _) = step(
            Phase::Starting {
                child: 7,
                since: t0,
            },
            &heard,
            &limits(),
        );
        assert_eq!(
            next,
            Step::Stay(Phase::Up {
                child: 7,
                since: t0,
                last_beat: ms(t0, 30)
            })
        );
    }

    #[test]
    fn a_service_that_never_beats_is_killed_as_hung_after_twenty_deadlines() {
        let t0 = Instant::now();
        let starting = || Phase::Starting {
            child: 7,
            since: t0,
        };
        let (next, _) = step(starting(), &seen(ms(t0, 9_000)), &limits());
        assert_eq!(next, Step::Stay(starting()));
        let (next, _) = step(starting(), &seen(ms(t0, 10_001)), &limits());
        assert_eq!(next, Step::KillHung(7));
    }

    #[test]
    fn a_silent_service_is_killed_as_hung() {
        let t0 = Instant::now();
        let up = Phase::Up {
            child: 7,
            since: t0,
            last_beat: ms(t0, 100),
        };
        let (next, _) = step(up, &seen(ms(t0, 601)), &limits());
        assert_eq!(next, Step::KillHung(7));
    }

    #[test]
    fn heartbeats_keep_a_service_up_and_ten_seconds_up_is_healthy() {
        let t0 = Instant::now();
        let up = Phase::Up {
            child: 7,
            since: t0,
            last_beat: ms(t0, 10_000),
        };
        let heard = Seen {
            heard: true,
            ..seen(ms(t0, 10_400))
        };
        let (next, healthy) = step(up, &heard, &limits());
        assert!(healthy);
        assert_eq!(
            next,
            Step::Stay(Phase::Up {
                child: 7,
                since: t0,
                last_beat: ms(t0, 10_400)
            })
        );
    }

    #[test]
    fn an_exit_is_handled_whatever_the_heartbeats_say() {
        let t0 = Instant::now();
        let exited = |success| Seen {
            heard: true,
            exited: Some(success),
            ..seen(ms(t0, 10))
        };
        let up = || Phase::Up {
            child: 7,
            since: t0,
            last_beat: t0,
        };
        assert_eq!(
            step(up(), &exited(true), &limits()).0,
            Step::Exited(Stopped::Clean)
        );
        assert_eq!(
            step(up(), &exited(false), &limits()).0,
            Step::Exited(Stopped::Failed)
        );
        let starting = Phase::Starting {
            child: 7,
            since: t0,
        };
        assert_eq!(
            step(starting, &exited(false), &limits()).0,
            Step::Exited(Stopped::Failed)
        );
    }

    #[test]
    fn a_service_done_stays_done() {
        let (next, _) = step(Phase::<u32>::Done, &seen(Instant::now()), &limits());
        assert_eq!(next, Step::Stay(Phase::Done));
    }

    #[test]
    fn a_restart_does_not_wait_for_a_dependency_gone_for_good() {
        let names = |v: &[&str]| v.iter().map(|s| (*s).to_owned()).collect::<Vec<_>>();
        let after = names(&["recorder", "tracker"]);
        let up = names(&["tracker"]);
        let done = names(&["recorder"]);
        assert!(!dependencies_met(&after, &up, &done, false));
        assert!(dependencies_met(&after, &up, &done, true));
        assert!(!dependencies_met(&after, &[], &done, true));
    }
}
