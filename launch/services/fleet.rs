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
use agv_fleet::node::FleetNode;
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
    };
    let vehicle = agv_fleet::factsheet::Vehicle {
        length_m: params.vehicle.footprint_length_m,
        width_m: params.vehicle.footprint_width_m,
        speed_max_mps: params.vehicle.max_speed_mps,
        accel_mps2: params.vehicle.max_accel_mps2,
        decel_mps2: params.vehicle.stop_decel_mps2,
        wheel_radius_m: params.vehicle.wheel_radius_m,
        track_m: 2.0 * params.vehicle.half_track_m,
    };
    let ctx = Context::open(common, "fleet")?;
    let book_path = ctx.domain.run_dir().join(BOOK_FILE);
    let book = load_book(&book_path, &settings);
    let mut node = FleetNode::new(book, identity.clone(), vehicle);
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
        let drained = [
            poses.drain(|p| node.on_pose(p, wall_s)),
            navs.drain(|n| node.on_nav(n, wall_s)),
            wheels.drain(|w| node.on_wheels(w)),
            progress.drain(|p| node.on_progress(p)),
        ];
        errors += drained.iter().filter(|r| r.is_err()).count() as u64;
        let now = ctx.clock.now();
        let out = node.poll(wall_s, &stamp, now.ns());
        if let Some(route) = out.route
            && routes.publish(*route, now).is_err()
        {
            errors += 1;
        }
        if let Some(text) = out.book
            && let Err(e) = persist(&book_path, &text)
        {
            tracing::warn!(file = %book_path.display(), error = %e, "persisting the order book");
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

/// The book a previous process left, if it is this vehicle's and reads;
/// otherwise a new one (and why, logged).
fn load_book(path: &Path, settings: &Settings) -> Book {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Book::new(settings.clone());
    };
    match serde_json::from_str::<Book>(&text) {
        Ok(book) if book.settings() == settings => {
            tracing::info!(
                order = book.order_id(),
                "carrying on with the persisted order"
            );
            book
        }
        Ok(_) => {
            tracing::warn!(file = %path.display(), "persisted order book is another vehicle's: not used");
            Book::new(settings.clone())
        }
        Err(e) => {
            tracing::warn!(file = %path.display(), error = %e, "persisted order book unreadable: not used");
            Book::new(settings.clone())
        }
    }
}

/// Writes the book whole, then renames it over the old one: a process
/// killed mid-write leaves the previous book, never half of one.
fn persist(path: &Path, text: &str) -> std::io::Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, text)?;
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
