//! `agv view` (cargo feature `live`): the recorder's Foxglove views served
//! live over the Foxglove WebSocket protocol (subprotocol
//! `foxglove.websocket.v1`), so Foxglove connects to `ws://127.0.0.1:8765`
//! and shows a running system with the same panels as a recording. The
//! domain is drained exactly as by `agv record`; handshakes run on threads
//! of their own ([`accept`]); one thread serves the connected viewers: it
//! advertises each view channel as its first message appears, and queues
//! for a viewer only what it subscribed to ([`client`]: a slow viewer loses
//! its oldest messages, and never stalls another).
//!
//! Messages are stamped on the run's clock: simulated time when the domain
//! runs on it (a `clock` publisher is there) unless `--clock` says
//! otherwise, and the server then offers Foxglove's `time` capability.
mod accept;
mod client;

pub use accept::{HANDSHAKE_TIMEOUT, SUBPROTOCOL};
pub use client::QUEUE_BYTES;

use super::{Taken, open_taps, pump};
use crate::args::Common;
use crate::context::Context;
use crate::exit::{self, Outcome};
use accept::Conn;
use anyhow::Context as _;
use clap::Args;
use client::Client;
use crossbeam_channel::Receiver;
use serde_json::{Value, json};
use std::collections::HashMap;
use std::net::{SocketAddr, TcpListener};
use std::time::{Duration, Instant};
use tungstenite::{Message, WebSocket};

/// `agv view`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Open Foxglove, \"Open connection\", Foxglove WebSocket, ws://127.0.0.1:8765."
)]
pub struct ViewArgs {
    /// Where to listen (loopback by default: the data is not
    /// authenticated).
    #[arg(long, default_value = "127.0.0.1:8765")]
    pub listen: SocketAddr,
    /// Topics to serve, comma-separated [default: as `agv record`].
    #[arg(long, value_delimiter = ',', value_name = "TOPIC,...")]
    pub topics: Vec<String>,
}

struct Channel {
    id: u32,
    advert: Value,
}

/// Reads what the client sent; false when it is gone.
fn serve_requests(client: &mut Client, channels: &HashMap<String, Channel>) -> bool {
    for _ in 0..REQUESTS_PER_TURN {
        match client.socket.read() {
            Ok(Message::Text(t)) => {
                let Ok(request) = serde_json::from_str::<Value>(t.as_str()) else {
                    continue;
                };
                match request["op"].as_str() {
                    Some("subscribe") => {
                        for s in request["subscriptions"].as_array().into_iter().flatten() {
                            // Ids are u32 in the protocol: larger ones are
                            // refused, not wrapped onto another's.
                            let id = s["id"].as_u64().and_then(|i| u32::try_from(i).ok());
                            let channel =
                                s["channelId"].as_u64().and_then(|c| u32::try_from(c).ok());
                            if let (Some(id), Some(channel)) = (id, channel)
                                && channels.values().any(|c| c.id == channel)
                            {
                                client.subscriptions.insert(channel, id);
                            }
                        }
                    }
                    Some("unsubscribe") => {
                        let gone: Vec<u64> = request["subscriptionIds"]
                            .as_array()
                            .into_iter()
                            .flatten()
                            .filter_map(Value::as_u64)
                            .collect();
                        client
                            .subscriptions
                            .retain(|_, s| !gone.contains(&u64::from(*s)));
                    }
                    _ => {}
                }
            }
            Ok(Message::Close(_)) => return false,
            Ok(_) => {}
            Err(tungstenite::Error::Io(e)) if e.kind() == std::io::ErrorKind::WouldBlock => {
                return true;
            }
            Err(_) => return false,
        }
    }
    // More waiting: read on the next turn.
    true
}

/// How often a server on simulated time tells viewers the time.
const TIME_EVERY: Duration = Duration::from_millis(100);

fn server_info(sim_time: bool) -> Value {
    // Only what is implemented: no client publishing, no parameters, no
    // services; the time only where it is not the viewer's own.
    let capabilities: Vec<&str> = if sim_time { vec!["time"] } else { Vec::new() };
    json!({"op": "serverInfo", "name": "agv", "capabilities": capabilities,
           "metadata": {"agv_version": env!("CARGO_PKG_VERSION")}})
}

/// Viewers served at once; more are turned away after their handshake.
pub const MAX_VIEWERS: usize = 16;

/// Requests read from one viewer per turn: a client sending without pause
/// must not keep the server from everyone else (or from stopping).
const REQUESTS_PER_TURN: usize = 16;

fn serve(viewers: Receiver<WebSocket<Conn>>, samples: Receiver<Taken>, sim_time: bool) {
    let mut clients: Vec<Client> = Vec::new();
    let mut channels: HashMap<String, Channel> = HashMap::new();
    let mut next_id = 1u32;
    let mut last_log_ns = 0u64;
    let mut time_sent = Instant::now();
    loop {
        while let Ok(mut socket) = viewers.try_recv() {
            let peer = socket
                .get_ref()
                .stream
                .peer_addr()
                .map(|p| p.to_string())
                .unwrap_or_default();
            if clients.len() >= MAX_VIEWERS {
                tracing::warn!(%peer, "viewer refused: {MAX_VIEWERS} already connected");
                let _ = socket.close(None);
                let _ = socket.flush();
                continue;
            }
            let mut client = Client::new(socket);
            client.text(&server_info(sim_time));
            let adverts: Vec<&Value> = channels.values().map(|c| &c.advert).collect();
            if !adverts.is_empty() {
                client.text(&json!({"op": "advertise", "channels": adverts}));
            }
            tracing::info!(%peer, "viewer connected");
            clients.push(client);
        }
        clients.retain_mut(|c| serve_requests(c, &channels));
        match samples.recv_timeout(Duration::from_millis(5)) {
            Ok(taken) => {
                last_log_ns = taken.log_ns;
                for view in taken.sample.views(taken.topic) {
                    let channel = channels.entry(view.channel.clone()).or_insert_with(|| {
                        let id = next_id;
                        next_id += 1;
                        let advert = json!({
                            "id": id, "topic": view.channel, "encoding": "json",
                            "schemaName": view.schema, "schemaEncoding": "jsonschema",
                            "schema": String::from_utf8_lossy(&taken.sample.schema_text(view.schema)),
                        });
                        let message = json!({"op": "advertise", "channels": [advert]});
                        for c in &mut clients {
                            c.text(&message);
                        }
                        Channel { id, advert }
                    });
                    for c in &mut clients {
                        if let Some(subscription) = c.subscriptions.get(&channel.id) {
                            let mut frame = Vec::with_capacity(13 + view.data.len());
                            frame.push(1u8);
                            frame.extend_from_slice(&subscription.to_le_bytes());
                            frame.extend_from_slice(&taken.log_ns.to_le_bytes());
                            frame.extend_from_slice(&view.data);
                            c.data(frame);
                        }
                    }
                }
            }
            Err(crossbeam_channel::RecvTimeoutError::Timeout) => {}
            Err(crossbeam_channel::RecvTimeoutError::Disconnected) => return,
        }
        if sim_time && last_log_ns > 0 && time_sent.elapsed() >= TIME_EVERY {
            time_sent = Instant::now();
            let mut frame = vec![2u8];
            frame.extend_from_slice(&last_log_ns.to_le_bytes());
            for c in &mut clients {
                c.data(frame.clone());
            }
        }
        clients.retain_mut(|c| {
            let alive = c.flush();
            if !alive {
                tracing::info!(dropped = c.dropped, "viewer gone");
            }
            alive
        });
    }
}

/// Serves until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &ViewArgs) -> Outcome {
    let common = super::the_runs_clock(common)?;
    let sim_time = common.clock == crate::args::ClockKind::Sim;
    let ctx = Context::open(&common, "viewer")?;
    let (names, mut taps) = open_taps(&ctx.node, &args.topics)?;
    let listener = TcpListener::bind(args.listen)
        .with_context(|| format!("listening on {}", args.listen))
        .map_err(exit::runtime)?;
    let (viewers_tx, viewers_rx) = crossbeam_channel::bounded(accept::MAX_HANDSHAKES);
    std::thread::Builder::new()
        .name("ws-accept".into())
        .spawn(move || accept::accept_forever(listener, viewers_tx))
        .context("starting the accepting thread")
        .map_err(exit::runtime)?;
    // Small: a live view wants the newest, not a backlog.
    let (tx, rx) = crossbeam_channel::bounded::<Taken>(256);
    let server = std::thread::Builder::new()
        .name("foxglove-ws".into())
        .spawn(move || serve(viewers_rx, rx, sim_time))
        .context("starting the server thread")
        .map_err(exit::runtime)?;
    tracing::info!(listen = %args.listen, topics = ?names, sim_time, "serving the Foxglove WebSocket protocol");
    let counts = pump(&ctx, "viewer", &mut taps, &tx, None, &|| false)?;
    drop(tx);
    let _ = server.join();
    let dropped: u64 = counts.iter().map(|(_, c)| c.dropped).sum();
    tracing::info!(dropped, "viewer stopped");
    Ok(())
}
