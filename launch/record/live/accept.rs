//! Accepting viewers: each connection's WebSocket handshake runs on a
//! thread of its own, with a deadline, so a client that connects and never
//! speaks (or speaks slowly) delays nobody; at most [`MAX_HANDSHAKES`] run at
//! once, and connections beyond that are closed at once.
use crossbeam_channel::Sender;
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;
use tungstenite::WebSocket;
use tungstenite::handshake::server::{Request, Response};
use tungstenite::protocol::WebSocketConfig;

/// The subprotocol Foxglove asks for.
pub const SUBPROTOCOL: &str = "foxglove.websocket.v1";

/// How long a client has to complete its handshake.
pub const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(2);

/// Handshakes in progress at most.
pub const MAX_HANDSHAKES: usize = 8;

/// Bytes tungstenite may hold for a client whose socket is full; beyond
/// that, messages wait in the client's own queue (which drops the oldest).
pub const SOCKET_BUFFER_BYTES: usize = 1 << 20;

/// Accepts connections on `listener`, handing each completed WebSocket to
/// `viewers`. Runs for the life of the process (blocked in `accept`).
pub fn accept_forever(listener: TcpListener, viewers: Sender<WebSocket<TcpStream>>) {
    let pending = Arc::new(AtomicUsize::new(0));
    for stream in listener.incoming() {
        let Ok(stream) = stream else { continue };
        let peer = stream
            .peer_addr()
            .map(|p| p.to_string())
            .unwrap_or_default();
        if pending.load(Ordering::Relaxed) >= MAX_HANDSHAKES {
            tracing::warn!(%peer, "viewer refused: {MAX_HANDSHAKES} handshakes already waiting");
            continue;
        }
        pending.fetch_add(1, Ordering::Relaxed);
        let (viewers, waiting) = (viewers.clone(), pending.clone());
        let spawned = std::thread::Builder::new()
            .name("ws-handshake".into())
            .spawn(move || {
                let result = handshake(stream);
                waiting.fetch_sub(1, Ordering::Relaxed);
                match result {
                    Ok(socket) => {
                        let _ = viewers.send(socket);
                    }
                    Err(e) => tracing::warn!(%peer, "viewer refused: {e}"),
                }
            });
        if spawned.is_err() {
            pending.fetch_sub(1, Ordering::Relaxed);
        }
    }
}

fn handshake(stream: TcpStream) -> anyhow::Result<WebSocket<TcpStream>> {
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(HANDSHAKE_TIMEOUT))?;
    stream.set_write_timeout(Some(HANDSHAKE_TIMEOUT))?;
    let config = WebSocketConfig::default().max_write_buffer_size(SOCKET_BUFFER_BYTES);
    let socket = tungstenite::accept_hdr_with_config(
        stream,
        |request: &Request, mut response: Response| {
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
        },
        Some(config),
    )
    .map_err(|e| match e {
        tungstenite::HandshakeError::Interrupted(_) => anyhow::anyhow!(
            "no WebSocket handshake within {} s",
            HANDSHAKE_TIMEOUT.as_secs_f64()
        ),
        tungstenite::HandshakeError::Failure(e) => anyhow::anyhow!("WebSocket handshake: {e}"),
    })?;
    // From now on the server thread polls it.
    socket.get_ref().set_nonblocking(true)?;
    socket.get_ref().set_read_timeout(None)?;
    socket.get_ref().set_write_timeout(None)?;
    Ok(socket)
}
