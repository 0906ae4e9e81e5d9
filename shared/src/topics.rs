//! Every topic of the system, with its sample type and QoS, declared once.
//! Processes never spell a topic name or a buffer size themselves: they pass
//! one of these constants to [`crate::transport`], so every process opens a
//! service with identical settings (iceoryx2 refuses mismatched ones).
use crate::msg::*;
use core::marker::PhantomData;
use serde::Serialize;

/// Per-topic quality of service.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Qos {
    /// Samples a late subscriber gets on connecting.
    pub history: usize,
    /// Samples queued per subscriber; when full the oldest is overwritten
    /// (safe overflow), so a slow subscriber never blocks a publisher.
    pub subscriber_buffer: usize,
    /// Publishers at once. One for sensor and control topics (two while a
    /// restarted process and its dead predecessor's leftovers overlap).
    pub max_publishers: usize,
    /// Subscribers at once: the consumers plus recorder and CLI tools.
    pub max_subscribers: usize,
    /// Whether each sample also wakes listeners (an event). Off where the
    /// consumer polls at its own rate, e.g. the 1 kHz loop's outputs.
    pub notify: bool,
}

/// A topic: name, sample type and QoS.
#[derive(Debug)]
pub struct Topic<T> {
    /// The iceoryx2 service name.
    pub name: &'static str,
    /// Its quality of service.
    pub qos: Qos,
    _payload: PhantomData<fn() -> T>,
}

impl<T> Topic<T> {
    /// A topic called `name` with `qos` (the registry below; benchmarks
    /// define their own).
    pub const fn new(name: &'static str, qos: Qos) -> Self {
        Self {
            name,
            qos,
            _payload: PhantomData,
        }
    }
}

/// Nodes (processes and tools) that may attach to one service.
pub const MAX_NODES: usize = 32;

const SENSOR: Qos = Qos {
    history: 1,
    subscriber_buffer: 4,
    max_publishers: 2,
    max_subscribers: 12,
    notify: true,
};

const CONTROL: Qos = Qos {
    history: 1,
    subscriber_buffer: 4,
    max_publishers: 2,
    max_subscribers: 12,
    notify: false,
};

/// LMS-151 scans, 25 Hz.
pub const SCAN_FRONT: Topic<ScanFrame> = Topic::new("scan/front", SENSOR);
/// NAV-200 fixes, 8 Hz.
pub const POSE_NAV: Topic<NavPose> = Topic::new("pose/nav", SENSOR);
/// Fused pose from the wheel loop, 100 Hz; the tracker looks up the pose
/// nearest a scan's stamp, so it keeps a few.
pub const POSE_FUSED: Topic<FusedPose> = Topic::new(
    "pose/fused",
    Qos {
        subscriber_buffer: 16,
        ..SENSOR
    },
);
/// The true pose from the simulated plant, for the world and the judge
/// (never used for control).
pub const POSE_TRUE: Topic<FusedPose> = Topic::new(
    "pose/true",
    Qos {
        notify: false,
        ..SENSOR
    },
);
/// Tracked obstacles, one list per scan.
pub const TRACKS: Topic<TrackList> = Topic::new("tracks", SENSOR);
/// Drive command from the planner, 25 Hz.
pub const DRIVE_COMMAND: Topic<DriveCommand> = Topic::new("drive/command", SENSOR);
/// Goal; history keeps the current goal for a restarted planner.
pub const GOAL: Topic<Goal> = Topic::new("goal", SENSOR);
/// The route from the fleet service (the released part of an order);
/// history keeps it for a restarted planner.
pub const ROUTE: Topic<Route> = Topic::new("route", SENSOR);
/// The planner's progress along its route, every planner cycle.
pub const ROUTE_PROGRESS: Topic<RouteProgress> = Topic::new(
    "route/progress",
    Qos {
        notify: false,
        ..SENSOR
    },
);
/// Wheel loop state, 100 Hz.
pub const WHEELS_STATE: Topic<WheelState> = Topic::new("wheels/state", CONTROL);
/// Motor voltages, 1 kHz. Notifies: the plant steps on each command.
pub const MOTOR_COMMAND: Topic<MotorCommand> = Topic::new(
    "motor/command",
    Qos {
        notify: true,
        ..CONTROL
    },
);
/// Encoder speeds, 1 kHz, polled by the wheel loop.
pub const MOTOR_FEEDBACK: Topic<MotorFeedback> = Topic::new("motor/feedback", CONTROL);
/// Every service's heartbeat, 10 Hz each, on one topic.
pub const HEARTBEAT: Topic<Heartbeat> = Topic::new(
    "heartbeat",
    Qos {
        history: 0,
        subscriber_buffer: 64,
        max_publishers: 24,
        max_subscribers: 8,
        notify: true,
    },
);
/// The launcher's supervision state (pids, phases, restarts), 10 Hz.
pub const LAUNCHER_STATE: Topic<LauncherState> = Topic::new(
    "launcher/state",
    Qos {
        notify: false,
        ..SENSOR
    },
);
/// Latched stops: the operator's emergency stop and release, the
/// launcher's shutdown. Its own topic with many publisher slots, so that an
/// operator's stop always gets through however many commanders are up; the
/// wheel loop polls it every cycle.
pub const STOP_REQUEST: Topic<StopRequest> = Topic::new(
    "safety/stop",
    Qos {
        history: 1,
        subscriber_buffer: 8,
        max_publishers: 16,
        max_subscribers: 8,
        notify: false,
    },
);
/// Simulated time.
pub const CLOCK: Topic<ClockTick> = Topic::new(
    "clock",
    Qos {
        subscriber_buffer: 2,
        ..SENSOR
    },
);

/// Something to do with a topic whose type is only known at run time (the
/// command-line tools dispatch on a name).
pub trait TopicVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the typed topic.
    fn visit<T: Sample + Serialize>(self, topic: &'static Topic<T>) -> Self::Output;
}

macro_rules! all_topics {
    ($($topic:ident),+ $(,)?) => {
        /// Every topic name, in pipeline order.
        pub const ALL: &[&str] = &[$($topic.name),+];

        /// Visit the topic called `name`; `None` if there is no such topic.
        pub fn visit<V: TopicVisitor>(name: &str, visitor: V) -> Option<V::Output> {
            $(
                if name == $topic.name {
                    // A reference to a constant is promoted to 'static.
                    return Some(visitor.visit(&$topic));
                }
            )+
            None
        }
    };
}

all_topics!(
    SCAN_FRONT,
    POSE_NAV,
    POSE_FUSED,
    POSE_TRUE,
    TRACKS,
    GOAL,
    ROUTE,
    ROUTE_PROGRESS,
    DRIVE_COMMAND,
    WHEELS_STATE,
    MOTOR_COMMAND,
    MOTOR_FEEDBACK,
    HEARTBEAT,
    LAUNCHER_STATE,
    STOP_REQUEST,
    CLOCK,
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topic_names_are_unique_and_valid_service_names() {
        let mut names = ALL.to_vec();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), ALL.len());
        for name in ALL {
            assert!(
                iceoryx2::prelude::ServiceName::new(name).is_ok(),
                "{name} is not a valid service name"
            );
        }
    }

    #[test]
    fn every_name_visits_its_own_topic() {
        struct Name;
        impl TopicVisitor for Name {
            type Output = &'static str;
            fn visit<T: Sample + Serialize>(self, topic: &'static Topic<T>) -> &'static str {
                topic.name
            }
        }
        for name in ALL {
            assert_eq!(visit(name, Name), Some(*name));
        }
        assert_eq!(visit("no/such/topic", Name), None);
    }
}
