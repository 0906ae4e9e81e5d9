//! `agv view` (cargo feature `live`): the recorder's Foxglove views served
//! live over the Foxglove WebSocket protocol (subprotocol
//! `foxglove.websocket.v1`), so Foxglove connects to `ws://127.0.0.1:8765`
//! and shows a running system with the same panels as a recording. The
//! domain is drained exactly as by `agv record`; a thread serves the
//! clients: it advertises each view channel as its first message appears,
//! and sends a client only what it subscribed to. A client too slow to take
//! its messages is dropped, never waited for.
use super::{Taken, open_taps, pump};
use crate::args::Common;
use crate::context::Context;
use crate::exit::{self, Outcome};
use anyhow::Context as _;
use clap::Args;
use crossbeam_channel::Receiver;
use serde_json::{Value, json};
use std::collections::HashMap;
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::time::Duration;
use tungstenite::handshake::server::{Request, Response};
use tungstenite::{Message, WebSocket};

/// The subprotocol Foxglove asks for.
pub const SUBPROTOCOL: &str = "foxglove.websocket.v1";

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

struct Client {
    socket: WebSocket<TcpStream>,
    // subscription id by channel id
    subscriptions: HashMap<u32, u32>,
}

struct Channel {
    id: u32,
    advert: Value,
}

fn accept(stream: TcpStream) -> anyhow::Result<WebSocket<TcpStream>> {
    stream.set_nodelay(true)?;
    let socket = tungstenite::accept_hdr(stream, |request: &Request, mut response: Response| {
        let offered = request
            .headers()
            .get("Sec-WebSocket-Protocol")
            .and_then(|v| v.to_str().ok())
            .is_some_and(|v| v.split(',').any(|p| p.trim() == SUBPROTOCOL));
        if offered {
            response.headers_mut().insert(
                "Sec-WebSocket-Protocol",
                tungstenite::http::HeaderValue::from_static(SUBPROTOCOL),
            );
        }
        Ok(response)
    })
    .map_err(|e| anyhow::anyhow!("WebSocket handshake: {e}"))?;
    socket.get_ref().set_nonblocking(true)?;
    Ok(socket)
}

fn text(socket: &mut WebSocket<TcpStream>, value: &Value) -> tungstenite::Result<()> {
    socket.send(Message::text(value.to_string()))
}

/// Reads what the client sent; false when it is gone.
fn serve_requests(client: &mut Client, channels: &HashMap<String, Channel>) -> bool {
    loop {
        match client.socket.read() {
            Ok(Message::Text(t)) => {
                let Ok(request) = serde_json::from_str::<Value>(t.as_str()) else {
                    continue;
                };
                match request["op"].as_str() {
                    Some("subscribe") => {
                        for s in request["subscriptions"].as_array().into_iter().flatten() {
                            if let (Some(id), Some(channel)) =
                                (s["id"].as_u64(), s["channelId"].as_u64())
                                && channels.values().any(|c| u64::from(c.id) == channel)
                            {
                                client.subscriptions.insert(channel as u32, id as u32);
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
}

fn serve(listener: TcpListener, samples: Receiver<Taken>) {
    let mut clients: Vec<Client> = Vec::new();
    let mut channels: HashMap<String, Channel> = HashMap::new();
    let mut next_id = 1u32;
    loop {
        while let Ok((stream, peer)) = listener.accept() {
            match accept(stream) {
                Ok(mut socket) => {
                    let info = json!({"op": "serverInfo", "name": "agv", "capabilities": [],
                                      "metadata": {"agv_version": env!("CARGO_PKG_VERSION")}});
                    let adverts: Vec<&Value> = channels.values().map(|c| &c.advert).collect();
                    let ok = text(&mut socket, &info).is_ok()
                        && text(
                            &mut socket,
                            &json!({"op": "advertise", "channels": adverts}),
                        )
                        .is_ok();
                    if ok {
                        tracing::info!(%peer, "viewer connected");
                        clients.push(Client {
                            socket,
                            subscriptions: HashMap::new(),
                        });
                    }
                }
                Err(e) => tracing::warn!(%peer, "viewer refused: {e}"),
            }
        }
        clients.retain_mut(|c| serve_requests(c, &channels));
        let taken = match samples.recv_timeout(Duration::from_millis(20)) {
            Ok(t) => t,
            Err(crossbeam_channel::RecvTimeoutError::Timeout) => continue,
            Err(crossbeam_channel::RecvTimeoutError::Disconnected) => return,
        };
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
                clients.retain_mut(|c| text(&mut c.socket, &message).is_ok());
                Channel { id, advert }
            });
            for c in &mut clients {
                if let Some(subscription) = c.subscriptions.get(&channel.id) {
                    let mut frame = Vec::with_capacity(13 + view.data.len());
                    frame.push(1u8);
                    frame.extend_from_slice(&subscription.to_le_bytes());
                    frame.extend_from_slice(&taken.log_ns.to_le_bytes());
                    frame.extend_from_slice(&view.data);
                    // A full socket buffer is a slow viewer: it goes.
                    if c.socket.send(Message::binary(frame)).is_err() {
                        c.subscriptions.clear();
                        let _ = c.socket.close(None);
                    }
                }
            }
        }
        clients.retain(|c| c.socket.can_write());
    }
}

/// Serves until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &ViewArgs) -> Outcome {
    let ctx = Context::open(common, "viewer")?;
    let (names, mut taps) = open_taps(&ctx.node, &args.topics)?;
    let listener = TcpListener::bind(args.listen)
        .with_context(|| format!("listening on {}", args.listen))
        .map_err(exit::runtime)?;
    listener.set_nonblocking(true).map_err(exit::runtime)?;
    // Small: a live view wants the newest, not a backlog.
    let (tx, rx) = crossbeam_channel::bounded::<Taken>(256);
    let server = std::thread::Builder::new()
        .name("foxglove-ws".into())
        .spawn(move || serve(listener, rx))
        .context("starting the server thread")
        .map_err(exit::runtime)?;
    tracing::info!(listen = %args.listen, topics = ?names, "serving the Foxglove WebSocket protocol");
    let counts = pump(&ctx, "viewer", &mut taps, &tx, None, &|| false)?;
    drop(tx);
    let _ = server.join();
    let dropped: u64 = counts.iter().map(|(_, c)| c.dropped).sum();
    tracing::info!(dropped, "viewer stopped");
    Ok(())
}
