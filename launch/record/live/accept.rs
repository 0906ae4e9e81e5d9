//! Accepting viewers: each connection's WebSocket handshake runs on a
//! thread of its own, with a deadline, so a client that connects and never
//! speaks (or speaks slowly) delays nobody; at most [`MAX_HANDSHAKES`] run at
//! once, and connections beyond that are closed at once.
use crossbeam_channel::Sender;
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};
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

/// The largest message or frame a viewer may send: Foxglove's requests
/// (subscribe, unsubscribe) are small JSON. Larger is refused, not held.
pub const MAX_REQUEST_BYTES: usize = 64 << 10;

/// A viewer's TCP stream, with a deadline while it handshakes: each read
/// and write waits at most until then, so a client trickling a byte at a
/// time cannot hold its handshake open past [`HANDSHAKE_TIMEOUT`].
pub struct Conn {
    pub stream: TcpStream,
    deadline: Option<Instant>,
}

impl Conn {
    /// A connection past its handshake: no deadline.
    #[cfg(test)]
    pub fn open(stream: TcpStream) -> Self {
        Self {
            stream,
            deadline: None,
        }
    }

    fn left(&self) -> std::io::Result<Option<Duration>> {
        match self.deadline {
            None => Ok(None),
            Some(d) => match d.checked_duration_since(Instant::now()) {
                Some(left) if !left.is_zero() => Ok(Some(left)),
                _ => Err(std::io::Error::new(
                    ErrorKind::TimedOut,
                    "handshake deadline",
                )),
            },
        }
    }
}

impl Read for Conn {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if let Some(left) = self.left()? {
            self.stream.set_read_timeout(Some(left))?;
        }
        self.stream.read(buf)
    }
}

impl Write for Conn {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if let Some(left) = self.left()? {
            self.stream.set_write_timeout(Some(left))?;
        }
        self.stream.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.stream.flush()
    }
}

/// The socket settings every viewer gets.
pub fn config() -> WebSocketConfig {
    WebSocketConfig::default()
        .max_write_buffer_size(SOCKET_BUFFER_BYTES)
        .max_message_size(Some(MAX_REQUEST_BYTES))
        .max_frame_size(Some(MAX_REQUEST_BYTES))
}

/// Accepts connections on `listener`, handing each completed WebSocket to
/// `viewers`. Runs for the life of the process (blocked in `accept`).
pub fn accept_forever(listener: TcpListener, viewers: Sender<WebSocket<Conn>>) {
    let pending = Arc::new(AtomicUsize::new(0));
    let mut warned: Option<Instant> = None;
    for stream in listener.incoming() {
        let stream = match stream {
            Ok(s) => s,
            Err(e) => {
                // Out of file descriptors (EMFILE) fails at once, every
                // time: pause instead of spinning, and say so now and then.
                if warned.is_none_or(|t| t.elapsed() > Duration::from_secs(10)) {
                    tracing::warn!("accepting a viewer: {e}");
                    warned = Some(Instant::now());
                }
                std::thread::sleep(Duration::from_millis(50));
                continue;
            }
        };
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

fn handshake(stream: TcpStream) -> anyhow::Result<WebSocket<Conn>> {
    stream.set_nodelay(true)?;
    let conn = Conn {
        stream,
        deadline: Some(Instant::now() + HANDSHAKE_TIMEOUT),
    };
    let mut socket = tungstenite::accept_hdr_with_config(
        conn,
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
        Some(config()),
    )
    .map_err(|e| match e {
        tungstenite::HandshakeError::Interrupted(_) => anyhow::anyhow!(
            "no WebSocket handshake within {} s",
            HANDSHAKE_TIMEOUT.as_secs_f64()
        ),
        tungstenite::HandshakeError::Failure(tungstenite::Error::Io(e))
            if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock =>
        {
            anyhow::anyhow!(
                "no WebSocket handshake within {} s",
                HANDSHAKE_TIMEOUT.as_secs_f64()
            )
        }
        tungstenite::HandshakeError::Failure(e) => anyhow::anyhow!("WebSocket handshake: {e}"),
    })?;
    // From now on the server thread polls it.
    let conn = socket.get_mut();
    conn.deadline = None;
    conn.stream.set_read_timeout(None)?;
    conn.stream.set_write_timeout(None)?;
    conn.stream.set_nonblocking(true)?;
    Ok(socket)
}
