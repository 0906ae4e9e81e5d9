//! systemd's notify protocol (sd_notify(3)) without libsystemd: datagrams
//! to `$NOTIFY_SOCKET`. `READY=1` once every service is up, `STATUS=` lines,
//! `WATCHDOG=1` at half of `$WATCHDOG_USEC` while the launcher is healthy,
//! `STOPPING=1` when the shutdown begins. Outside systemd (no socket in the
//! environment) every call is a no-op.
use std::os::unix::net::{SocketAddr, UnixDatagram};
use std::time::{Duration, Instant};

/// A connection to the service manager, if there is one.
pub struct Notifier {
    target: Option<(UnixDatagram, SocketAddr)>,
    watchdog_every: Option<Duration>,
    next_watchdog: Instant,
    ready_sent: bool,
    failures: u64,
}

impl Notifier {
    /// From `$NOTIFY_SOCKET` and `$WATCHDOG_USEC` (honoured only when
    /// `$WATCHDOG_PID` is unset or ours).
    pub fn from_env() -> Self {
        let target = std::env::var_os("NOTIFY_SOCKET").and_then(|path| {
            let path = path.to_string_lossy().into_owned();
            let addr = if let Some(name) = path.strip_prefix('@') {
                use std::os::linux::net::SocketAddrExt;
                SocketAddr::from_abstract_name(name.as_bytes())
            } else {
                SocketAddr::from_pathname(&path)
            };
            match (UnixDatagram::unbound(), addr) {
                (Ok(socket), Ok(addr)) => Some((socket, addr)),
                (Err(e), _) | (_, Err(e)) => {
                    tracing::warn!("NOTIFY_SOCKET {path:?} unusable: {e}");
                    None
                }
            }
        });
        let ours = std::env::var("WATCHDOG_PID")
            .map_or(true, |p| p.trim() == std::process::id().to_string());
        let watchdog_every = std::env::var("WATCHDOG_USEC")
            .ok()
            .and_then(|u| u.trim().parse::<u64>().ok())
            .filter(|&u| u > 0 && ours)
            .map(|u| Duration::from_micros(u / 2));
        Self {
            target,
            watchdog_every,
            next_watchdog: Instant::now(),
            ready_sent: false,
            failures: 0,
        }
    }

    /// Whether a service manager listens.
    pub fn active(&self) -> bool {
        self.target.is_some()
    }

    fn send(&mut self, message: &str) {
        if let Some((socket, addr)) = &self.target
            && let Err(e) = socket.send_to_addr(message.as_bytes(), addr)
        {
            self.failures += 1;
            if self.failures == 1 {
                tracing::warn!("sd_notify {message:?}: {e}");
            }
        }
    }

    /// Whether `READY=1` went out already.
    pub fn ready_sent(&self) -> bool {
        self.ready_sent
    }

    /// `READY=1`, once.
    pub fn ready(&mut self, status: &str) {
        if !self.ready_sent {
            self.ready_sent = true;
            self.send(&format!("READY=1\nSTATUS={status}"));
        }
    }

    /// A `STATUS=` line.
    pub fn status(&mut self, status: &str) {
        self.send(&format!("STATUS={status}"));
    }

    /// `WATCHDOG=1` when due; call every tick while healthy.
    pub fn watchdog(&mut self) {
        let Some(every) = self.watchdog_every else {
            return;
        };
        let now = Instant::now();
        if now >= self.next_watchdog {
            self.next_watchdog = now + every;
            self.send("WATCHDOG=1");
        }
    }

    /// `STOPPING=1`.
    pub fn stopping(&mut self, status: &str) {
        self.send(&format!("STOPPING=1\nSTATUS={status}"));
    }
}
