//! The fleet service as a node: the book, the vehicle's view from its
//! samples, and when to send what. Transport and time stay outside: the
//! process hands in MQTT messages, samples and the time, and sends what
//! [`FleetNode::poll`] returns.
//!
//! The state goes out at once when anything but the position changes, once
//! a second while driving and every 30 s standing (VDA 5050 §6.10); the
//! visualization at 10 Hz; the factsheet at every connect and on request.
use crate::book::{self, Book, Effects};
use crate::factsheet::{self, factsheet};
use crate::identity::Identity;
use crate::link::Inbound;
use crate::report::{self, View};
use crate::vda::{Connection, ConnectionState, Header, Leaf};
use agv_shared::msg::{
    FusedPose, LATCH_OPERATOR, NavPose, NavStatus, PoseStatus, Route, RouteProgress, StopReason,
    WheelState,
};

/// State while driving, s.
pub const STATE_DRIVING_S: f64 = 1.0;
/// State while standing, s.
pub const STATE_STANDING_S: f64 = 30.0;
/// Visualization, s.
pub const VISUALIZATION_S: f64 = 0.1;
/// A fused pose older than this is no position, s (wall time).
const POSE_STALE_S: f64 = 1.0;
/// A NAV-200 fix older than this gives no localization score, s.
const NAV_STALE_S: f64 = 2.0;
/// Faster than this (m/s or rad/s) is driving.
const MOVING: f64 = 0.02;

/// The book is saved at least this often, s (its `saved` stamp tells a
/// restarted service whether it is the order of a moment ago) ...
pub const SAVE_EVERY_S: f64 = 5.0;
/// ... and a saved book older than this is another run's, s.
pub const SAVED_STALE_S: f64 = 30.0;
/// A save that failed is tried again after this long, s.
pub const SAVE_RETRY_S: f64 = 1.0;

/// What the service saves: the book, and the header ids per topic (a
/// master control may drop messages whose id does not grow).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Saved {
    /// When, ms since 1970.
    pub saved_unix_ms: u64,
    /// The next header id per topic.
    pub header_ids: [u64; 6],
    /// The book.
    pub book: Book,
}

/// The book a service starts with.
#[derive(Debug, Clone)]
pub enum Loaded {
    /// What a previous process saved a moment ago.
    Saved(Box<Saved>),
    /// A new book.
    Fresh(Box<Book>),
}

/// What to send after a poll.
#[derive(Debug, Default)]
pub struct Outputs {
    /// MQTT messages, in order.
    pub mqtt: Vec<(Leaf, Vec<u8>)>,
    /// The route for the planner, when it changed (or is due again).
    pub route: Option<Box<Route>>,
    /// The book to save ([`Saved`] as JSON), when it changed or is due;
    /// confirm with [`FleetNode::saved`].
    pub book: Option<String>,
}

/// The node.
pub struct FleetNode {
    book: Book,
    identity: Identity,
    vehicle: factsheet::Vehicle,
    header_ids: [u64; 6],
    pose: Option<(FusedPose, f64)>,
    nav: Option<(NavPose, f64)>,
    wheels: Option<WheelState>,
    connected: bool,
    effects: Effects,
    route_due: bool,
    last_state: Option<(String, f64)>,
    last_visualization: f64,
    /// The book last saved, and when (wall s).
    persisted: Option<(Book, f64)>,
    /// The book handed out to be saved, not yet confirmed, and when.
    saving: Option<(Book, f64)>,
}

fn leaf_index(leaf: Leaf) -> usize {
    match leaf {
        Leaf::Order => 0,
        Leaf::InstantActions => 1,
        Leaf::State => 2,
        Leaf::Visualization => 3,
        Leaf::Connection => 4,
        Leaf::Factsheet => 5,
    }
}

impl FleetNode {
    /// A node with a new book, or the one a previous process saved.
    pub fn new(loaded: Loaded, identity: Identity, vehicle: factsheet::Vehicle) -> Self {
        let (book, header_ids) = match loaded {
            Loaded::Saved(s) => (s.book, s.header_ids),
            Loaded::Fresh(fresh) => (*fresh, [0; 6]),
        };
        Self {
            persisted: None,
            saving: None,
            // A route held is published again: the planner's history then
            // has it even if the planner restarts while this one did (an
            // older one than the planner's own is refused by the planner).
            route_due: book.route_id() != 0,
            book,
            identity,
            vehicle,
            header_ids,
            pose: None,
            nav: None,
            wheels: None,
            connected: false,
            effects: Effects::default(),
            last_state: None,
            last_visualization: f64::NEG_INFINITY,
        }
    }

    /// The book.
    pub fn book(&self) -> &Book {
        &self.book
    }

    /// Whether the broker is connected.
    pub fn connected(&self) -> bool {
        self.connected
    }

    fn header(&mut self, leaf: Leaf, timestamp: &str) -> Header {
        let id = &mut self.header_ids[leaf_index(leaf)];
        let header = Header::new(
            *id,
            timestamp,
            self.identity.manufacturer.clone(),
            self.identity.serial_number.clone(),
        );
        *id += 1;
        header
    }

    /// A connection message in `state` (also the last will and goodbye).
    pub fn connection(&mut self, state: ConnectionState, timestamp: &str) -> Vec<u8> {
        let message = Connection {
            header: self.header(Leaf::Connection, timestamp),
            connection_state: state,
        };
        serde_json::to_vec(&message).unwrap_or_default()
    }

    /// A fused pose arrived at wall time `wall_s`.
    pub fn on_pose(&mut self, pose: &FusedPose, wall_s: f64) {
        self.pose = Some((*pose, wall_s));
    }

    /// A NAV-200 fix arrived at `wall_s`.
    pub fn on_nav(&mut self, nav: &NavPose, wall_s: f64) {
        self.nav = Some((*nav, wall_s));
    }

    /// The wheel loop's state.
    pub fn on_wheels(&mut self, wheels: &WheelState) {
        self.wheels = Some(*wheels);
    }

    /// The planner's progress.
    pub fn on_progress(&mut self, progress: &RouteProgress) {
        if self.book.on_progress(progress) {
            self.route_due = true;
        }
    }

    fn view(&self, wall_s: f64) -> View {
        let pose = self
            .pose
            .filter(|(_, at)| wall_s - at <= POSE_STALE_S)
            .map(|(p, _)| p)
            .filter(|p| p.x_m.is_finite() && p.y_m.is_finite() && p.heading_rad.is_finite());
        let localization_score = self.nav.map(|(n, at)| {
            let fresh = wall_s - at <= NAV_STALE_S;
            match n.status == u8::from(NavStatus::Valid) && fresh {
                true => f64::from(n.quality.min(100)) / 100.0,
                false => 0.0,
            }
        });
        let velocity = pose
            .map(|p| [p.v_mps, p.omega_radps])
            .filter(|v| v.iter().all(|x| x.is_finite()));
        View {
            pose: pose.map(|p| [p.x_m, p.y_m, p.heading_rad]),
            position_initialized: pose
                .is_some_and(|p| p.status != u8::from(PoseStatus::Uninitialised)),
            localization_score,
            velocity,
            driving: velocity.is_some_and(|v| v[0].abs() > MOVING || v[1].abs() > MOVING),
            e_stop: self.wheels.is_some_and(|w| w.latches & LATCH_OPERATOR != 0),
            field_violation: self
                .wheels
                .is_some_and(|w| w.stop_reason() == Ok(StopReason::ProtectiveField)),
        }
    }

    fn vehicle(&self, wall_s: f64) -> book::Vehicle {
        let view = self.view(wall_s);
        // Unknown motion is not standing: a cancel or pause finishes only
        // once the vehicle is seen still, by the fused pose or, without
        // one, by the wheel loop's own speeds.
        let standing = match view.velocity {
            Some(_) => !view.driving,
            None => self.wheels.is_some_and(|w| {
                w.v_mps.is_finite()
                    && w.omega_radps.is_finite()
                    && f64::from(w.v_mps).abs() <= MOVING
                    && f64::from(w.omega_radps).abs() <= MOVING
            }),
        };
        book::Vehicle {
            position: view.pose.map(|[x, y, _]| [x, y]),
            standing,
        }
    }

    /// The book handed out by the last poll was saved.
    pub fn saved(&mut self, wall_s: f64) {
        if let Some((book, _)) = self.saving.take() {
            self.persisted = Some((book, wall_s));
        }
    }

    /// Something from the broker, at wall time `wall_s`.
    pub fn on_inbound(&mut self, inbound: Inbound, wall_s: f64) {
        let vehicle = self.vehicle(wall_s);
        let effects = match inbound {
            Inbound::Connected => {
                self.connected = true;
                Effects {
                    state: true,
                    factsheet: true,
                    route: false,
                }
            }
            Inbound::Lost(_) => {
                self.connected = false;
                Effects::default()
            }
            Inbound::Order(bytes) => self.book.on_order_bytes(&bytes, &vehicle),
            Inbound::InstantActions(bytes) => self.book.on_instant_bytes(&bytes, &vehicle),
        };
        self.effects.route |= effects.route;
        self.effects.state |= effects.state;
        self.effects.factsheet |= effects.factsheet;
    }

    /// What is due at wall time `wall_s` (`timestamp`: the same as ISO
    /// 8601; `unix_ms`: the same since 1970) and run-clock time `run_ns`
    /// (the route's stamp).
    pub fn poll(&mut self, wall_s: f64, timestamp: &str, unix_ms: u64, run_ns: u64) -> Outputs {
        let mut out = Outputs::default();
        let vehicle = self.vehicle(wall_s);
        self.book.settle(&vehicle);
        if std::mem::take(&mut self.effects.route) || std::mem::take(&mut self.route_due) {
            out.route = Some(Box::new(self.book.route(run_ns)));
        }
        let due = match &self.persisted {
            Some((book, at)) => *book != self.book || wall_s - at >= SAVE_EVERY_S,
            None => true,
        };
        // A save that failed (a full disk) is tried again once a second,
        // not every cycle.
        let retry_wait = self
            .saving
            .as_ref()
            .is_some_and(|(_, at)| wall_s - at < SAVE_RETRY_S);
        if due && !retry_wait {
            let saved = Saved {
                saved_unix_ms: unix_ms,
                header_ids: self.header_ids,
                book: self.book.clone(),
            };
            out.book = serde_json::to_string(&saved).ok();
            self.saving = Some((saved.book, wall_s));
        }
        if !self.connected {
            return out;
        }
        if std::mem::take(&mut self.effects.factsheet) {
            let header = self.header(Leaf::Factsheet, timestamp);
            let sheet = factsheet(&self.vehicle, header, STATE_STANDING_S, VISUALIZATION_S);
            out.mqtt.push((
                Leaf::Factsheet,
                serde_json::to_vec(&sheet).unwrap_or_default(),
            ));
        }
        let view = self.view(wall_s);
        let unsent = Header::new(0, "", "", "");
        let mut state = report::state(&self.book, &view, unsent);
        let fingerprint = {
            let mut content = state.clone();
            content.agv_position = None;
            content.velocity = None;
            serde_json::to_string(&content).unwrap_or_default()
        };
        let since = self
            .last_state
            .as_ref()
            .map_or(f64::INFINITY, |(_, at)| wall_s - at);
        let changed = self
            .last_state
            .as_ref()
            .is_none_or(|(f, _)| *f != fingerprint);
        let period = if view.driving {
            STATE_DRIVING_S
        } else {
            STATE_STANDING_S
        };
        if std::mem::take(&mut self.effects.state) || changed || since >= period {
            state.header = self.header(Leaf::State, timestamp);
            out.mqtt
                .push((Leaf::State, serde_json::to_vec(&state).unwrap_or_default()));
            self.last_state = Some((fingerprint, wall_s));
        }
        if wall_s - self.last_visualization >= VISUALIZATION_S {
            let header = self.header(Leaf::Visualization, timestamp);
            let message = report::visualization(&view, header);
            out.mqtt.push((
                Leaf::Visualization,
                serde_json::to_vec(&message).unwrap_or_default(),
            ));
            self.last_visualization = wall_s;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::book::Settings;

    fn node() -> FleetNode {
        let settings = Settings {
            manufacturer: "m".into(),
            serial_number: "s".into(),
            default_deviation_m: 0.25,
            map_id: "world".into(),
        };
        let identity = Identity::new("uagv", "m", "s").expect("valid");
        let vehicle =
            factsheet::Vehicle::from_params(&agv_shared::params::Params::default().vehicle);
        FleetNode::new(
            Loaded::Fresh(Box::new(Book::new(settings, 1))),
            identity,
            vehicle,
        )
    }

    #[test]
    fn the_book_is_saved_when_due_and_a_failed_save_retried_once_a_second() {
        let mut n = node();
        assert!(
            n.poll(0.0, "t", 0, 0).book.is_some(),
            "a new book is saved at once"
        );
        // Not confirmed (the disk is full): not again every cycle ...
        assert!(n.poll(0.02, "t", 0, 0).book.is_none());
        assert!(n.poll(0.5, "t", 0, 0).book.is_none());
        // ... but after a second.
        assert!(n.poll(1.1, "t", 0, 0).book.is_some());
        n.saved(1.1);
        assert!(n.poll(1.2, "t", 0, 0).book.is_none(), "saved and unchanged");
        let text = n.poll(6.2, "t", 42, 0).book.expect("every 5 s");
        let saved: Saved = serde_json::from_str(&text).expect("a saved book");
        assert_eq!(saved.saved_unix_ms, 42);
    }

    /// The leaves of what a poll at `wall_s` sends.
    fn sent(n: &mut FleetNode, wall_s: f64) -> Vec<Leaf> {
        n.poll(wall_s, "t", 0, 0)
            .mqtt
            .iter()
            .map(|(l, _)| *l)
            .collect()
    }

    #[test]
    fn without_a_broker_nothing_is_sent_and_on_connect_the_state_and_factsheet_go() {
        let mut n = node();
        assert!(n.poll(0.0, "t", 0, 0).mqtt.is_empty());
        n.on_inbound(Inbound::Connected, 0.1);
        let leaves = sent(&mut n, 0.1);
        assert!(
            leaves.contains(&Leaf::Factsheet) && leaves.contains(&Leaf::State),
            "{leaves:?}"
        );
        // Standing, nothing changed: no state for 30 s, visualization at 10 Hz.
        let leaves = sent(&mut n, 0.25);
        assert_eq!(leaves, [Leaf::Visualization]);
        let leaves = sent(&mut n, 30.2);
        assert!(leaves.contains(&Leaf::State), "{leaves:?}");
        n.on_inbound(Inbound::Lost("gone".into()), 31.0);
        assert!(
            n.poll(40.0, "t", 0, 0).mqtt.is_empty(),
            "nothing queued while away"
        );
    }
}
