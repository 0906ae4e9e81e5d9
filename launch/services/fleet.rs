//! `agv run fleet`: the bridge between the master control (VDA 5050 2.1.0
//! over MQTT) and the vehicle's topics, around the fleet node
//! (`agv_fleet::node`). Orders become the planner's `route`; the planner's
//! `route/progress`, the fused pose, the NAV-200 fix and the wheel loop's
//! state become the `state` and `visualization` messages.
//!
//! The order lives in the vehicle: the planner keeps driving its route
//! while this process restarts or the broker is away, and the book (the
//! order's ids, node and action states) is persisted in the domain's run
//! directory, written whole and renamed, so a restarted service carries on
//! with it.
use crate::args::{Common, FleetArgs};
use crate::context::Context;
use crate::exit::{self, Failure, Outcome};
use agv_fleet::book::{Book, Settings};
use agv_fleet::broker::Broker;
use agv_fleet::identity::Identity;
use agv_fleet::link::{Inbound, Link, Security};
use agv_fleet::node::{FleetNode, Loaded, SAVED_STALE_S, Saved};
use agv_fleet::vda::{ConnectionState, time};
use agv_shared::clock::{Clock, Stamp};
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::ServiceState;
use agv_shared::topics;
use agv_shared::transport::{Publisher, Subscriber, wait_loop};
use core::ops::ControlFlow;
use core::time::Duration;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The loop's period: the visualization's 10 Hz and then some.
const TICK: Duration = Duration::from_millis(20);
/// The book's file in the domain's run directory.
pub const BOOK_FILE: &str = "fleet-book.json";

/// Runs until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &FleetArgs) -> Outcome {
    let broker = Broker::parse(&args.broker).map_err(exit::config)?;
    let identity = Identity::new(
        &args.interface_name,
        &args.manufacturer,
        &args.serial_number,
    )
    .map_err(exit::config)?;
    let security = security(args)?;
    agv_fleet::link::transport(&broker, &security).map_err(exit::config)?;
    let params = crate::params::load(args.params.as_deref())?;
    let settings = Settings {
        manufacturer: identity.manufacturer.clone(),
        serial_number: identity.serial_number.clone(),
        default_deviation_m: params.planner.goal_tolerance_m,
        map_id: agv_fleet::report::MAP_ID.into(),
    };
    let vehicle = agv_fleet::factsheet::Vehicle::from_params(&params.vehicle);
    let ctx = Context::open(common, "fleet")?;
    let book_path = ctx.domain.run_dir().join(BOOK_FILE);
    let saved = load_book(&book_path, &settings);
    let mut node = FleetNode::new(saved, identity.clone(), vehicle);
    let poses = Subscriber::polling(&ctx.node, &topics::POSE_FUSED).map_err(exit::runtime)?;
    let navs = Subscriber::polling(&ctx.node, &topics::POSE_NAV).map_err(exit::runtime)?;
    let wheels = Subscriber::polling(&ctx.node, &topics::WHEELS_STATE).map_err(exit::runtime)?;
    let progress =
        Subscriber::polling(&ctx.node, &topics::ROUTE_PROGRESS).map_err(exit::runtime)?;
    let mut routes = Publisher::new(&ctx.node, &topics::ROUTE).map_err(exit::runtime)?;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "fleet").map_err(exit::runtime)?;
    let last_will = node.connection(ConnectionState::ConnectionBroken, &time::now_iso8601());
    let mut link = Link::start(&broker, &identity, &security, last_will).map_err(exit::config)?;
    let started = Instant::now();
    let (mut cycles, mut errors) = (0u64, 0u64);
    tracing::info!(%broker, order = node.book().order_id(), "fleet service running");

    wait_loop(&[], Some(TICK), |_| {
        let wall_s = started.elapsed().as_secs_f64();
        let stamp = time::now_iso8601();
        let inbound: Vec<Inbound> = link.drain().collect();
        for message in inbound {
            match &message {
                Inbound::Connected => {
                    tracing::info!(%broker, "connected");
                    let online = node.connection(ConnectionState::Online, &stamp);
                    link.subscribe();
                    link.publish(agv_fleet::vda::Leaf::Connection, online);
                }
                Inbound::Lost(why) => tracing::warn!(%broker, error = %why, "broker connection"),
                Inbound::Order(_) | Inbound::InstantActions(_) => {}
            }
            node.on_inbound(message, wall_s);
        }
        link.retry();
        let drained = [
            poses.drain(|p| node.on_pose(p, wall_s)),
            navs.drain(|n| node.on_nav(n, wall_s)),
            wheels.drain(|w| node.on_wheels(w)),
            progress.drain(|p| node.on_progress(p)),
        ];
        errors += drained.iter().filter(|r| r.is_err()).count() as u64;
        let now = ctx.clock.now();
        let out = node.poll(wall_s, &stamp, unix_ms(), now.ns());
        // Saved before the route goes out: a service killed in between
        // comes back with the book that matches the planner's route.
        if let Some(text) = out.book {
            match persist(&book_path, &text) {
                Ok(()) => node.saved(wall_s),
                Err(e) => {
                    // Tried once a second (the node's retry), so this says
                    // so once a second at most.
                    tracing::warn!(file = %book_path.display(), error = %e, "saving the order book");
                    // No book is better than an old one.
                    let _ = std::fs::remove_file(&book_path);
                    errors += 1;
                }
            }
        }
        if let Some(route) = out.route
            && routes.publish(*route, now).is_err()
        {
            errors += 1;
        }
        for (leaf, payload) in out.mqtt {
            if !link.publish(leaf, payload) {
                errors += 1;
            }
        }
        cycles += 1;
        let state = match node.connected() {
            true => ServiceState::Running,
            false => ServiceState::Degraded,
        };
        let _ = heartbeat.beat(now, state, cycles, errors);
        ControlFlow::Continue(())
    })
    .map_err(exit::runtime)?;
    let offline = node.connection(ConnectionState::Offline, &time::now_iso8601());
    link.close(offline, Duration::from_secs(1));
    let _ = heartbeat.beat(
        Stamp(ctx.clock.now().ns()),
        ServiceState::Stopping,
        cycles,
        errors,
    );
    Ok(())
}

fn unix_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}

/// Header ids a restarted service skips: the messages sent after the last
/// save (at most a few seconds of them) are not numbered again.
const HEADER_ID_MARGIN: u64 = 1000;

/// The book a previous process saved a moment ago, if it is this
/// vehicle's and reads; otherwise a new one (and why, logged). A new
/// book's ids start at the time, so they are newer than any old book's.
fn load_book(path: &Path, settings: &Settings) -> Loaded {
    let now_ms = unix_ms();
    let fresh = || {
        Loaded::Fresh(Box::new(Book::new(
            settings.clone(),
            now_ms.saturating_mul(1000),
        )))
    };
    let Ok(text) = std::fs::read_to_string(path) else {
        return fresh();
    };
    let age_s = |s: &Saved| now_ms.saturating_sub(s.saved_unix_ms) as f64 * 1e-3;
    match serde_json::from_str::<Saved>(&text) {
        Ok(mut s) if s.book.settings() == settings && age_s(&s) <= SAVED_STALE_S => {
            tracing::info!(
                order = s.book.order_id(),
                "carrying on with the saved order"
            );
            for id in &mut s.header_ids {
                *id = id.saturating_add(HEADER_ID_MARGIN);
            }
            Loaded::Saved(Box::new(s))
        }
        Ok(s) if s.book.settings() == settings => {
            tracing::warn!(file = %path.display(), age_s = age_s(&s), "saved order book too old to be this run's: not used");
            fresh()
        }
        Ok(_) => {
            tracing::warn!(file = %path.display(), "saved order book is another vehicle's: not used");
            fresh()
        }
        Err(e) => {
            tracing::warn!(file = %path.display(), error = %e, "saved order book unreadable: not used");
            fresh()
        }
    }
}

/// Writes the book whole, then renames it over the old one: a process
/// killed mid-write leaves the previous book, never half of one. The
/// temporary file is created new (a link planted there is not followed).
fn persist(path: &Path, text: &str) -> std::io::Result<()> {
    use std::io::Write;
    let tmp = path.with_extension("json.tmp");
    let _ = std::fs::remove_file(&tmp);
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)?;
    file.write_all(text.as_bytes())?;
    drop(file);
    std::fs::rename(&tmp, path)
}

/// TLS and credentials, read from the files the arguments name.
fn security(args: &FleetArgs) -> Result<Security, Failure> {
    let read = |flag: &str, path: &PathBuf| {
        std::fs::read(path)
            .map_err(|e| exit::config(anyhow::anyhow!("{flag} {}: {e}", path.display())))
    };
    let ca_pem = args
        .tls_ca
        .as_ref()
        .map(|p| read("--tls-ca", p))
        .transpose()?;
    let client_auth = match (&args.tls_cert, &args.tls_key) {
        (Some(cert), Some(key)) => Some((read("--tls-cert", cert)?, read("--tls-key", key)?)),
        _ => None,
    };
    let credentials = args
        .credentials
        .as_ref()
        .map(|p| credentials(p))
        .transpose()?;
    Ok(Security {
        ca_pem,
        client_auth,
        credentials,
    })
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Credentials {
    username: String,
    password: String,
}

/// `username` and `password` from a TOML file. The error never quotes the
/// file's content (it holds a secret).
fn credentials(path: &Path) -> Result<(String, String), Failure> {
    let fail =
        |why: String| exit::config(anyhow::anyhow!("--credentials {}: {why}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| fail(e.to_string()))?;
    let c: Credentials = toml::from_str(&text).map_err(|_| {
        fail("not a TOML file with exactly `username` and `password` strings".into())
    })?;
    if c.username.is_empty() {
        return Err(fail("the username is empty".into()));
    }
    Ok((c.username, c.password))
}
