//! The alternatives: Unix and TCP stream sockets carrying postcard frames
//! (a u32 length, then the bytes), and the in-process crossbeam floor.
use super::payload::Payload;
use super::{Link, Mode};
use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::os::unix::net::{UnixListener, UnixStream};
use std::process::Child;

/// Frames over any byte stream.
pub struct Framed<S: Read + Write> {
    stream: S,
    buf: Vec<u8>,
    mode: Mode,
}

impl<S: Read + Write> Framed<S> {
    /// Frames on `stream`, read as `mode` says.
    pub fn new(stream: S, mode: Mode) -> Self {
        Self {
            stream,
            buf: vec![0; 32 * 1024],
            mode,
        }
    }

    fn read_full(&mut self, n: usize, spin: bool) -> bool {
        let mut got = 0;
        while got < n {
            match self.stream.read(&mut self.buf[got..n]) {
                Ok(0) => panic!("the peer closed the stream"),
                Ok(k) => got += k,
                Err(e) if e.kind() == ErrorKind::WouldBlock => {
                    if got == 0 && !spin {
                        return false;
                    }
                    std::hint::spin_loop();
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => panic!("read: {e}"),
            }
        }
        true
    }

    fn read_frame<T: Payload>(&mut self, spin: bool) -> Option<T> {
        if !self.read_full(4, spin) {
            return None;
        }
        let len = u32::from_le_bytes(self.buf[..4].try_into().expect("4 bytes")) as usize;
        self.read_full(len, true);
        Some(postcard::from_bytes(&self.buf[..len]).expect("postcard frame"))
    }
}

impl<S: Read + Write, T: Payload> Link<T> for Framed<S> {
    fn send(&mut self, value: &mut T, stamp_ns: u64) {
        value.header_mut().stamp_ns = stamp_ns;
        let len = postcard::to_slice(value, &mut self.buf[4..])
            .expect("postcard")
            .len();
        self.buf[..4].copy_from_slice(&(len as u32).to_le_bytes());
        self.stream.write_all(&self.buf[..4 + len]).expect("write");
    }

    fn recv(&mut self) -> T {
        // Busy: the socket is non-blocking and read spins; event: it blocks.
        self.read_frame(true).expect("a frame")
    }

    fn try_recv(&mut self) -> Option<T> {
        match self.mode {
            Mode::Busy => self.read_frame(false),
            Mode::Event => None,
        }
    }
}

fn set_mode_unix(s: &UnixStream, mode: Mode) {
    s.set_nonblocking(mode == Mode::Busy).expect("nonblocking");
}

fn set_mode_tcp(s: &TcpStream, mode: Mode) {
    s.set_nodelay(true).expect("nodelay");
    s.set_nonblocking(mode == Mode::Busy).expect("nonblocking");
}

/// The benchmark's end of a Unix socket link, and the peer.
pub fn unix_main<T: Payload>(
    mode: Mode,
    spawn: impl FnOnce(&str) -> Child,
) -> (Box<dyn Link<T>>, Child) {
    let path = std::env::temp_dir().join(format!("agv-bench-{}.sock", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let listener = UnixListener::bind(&path).expect("bind");
    let peer = spawn(path.to_str().expect("path"));
    let (stream, _) = listener.accept().expect("accept");
    let _ = std::fs::remove_file(&path);
    set_mode_unix(&stream, mode);
    (
        Box::new(HandshakeFriendly::new(Framed::new(stream, mode))),
        peer,
    )
}

/// The benchmark's end of a TCP link, and the peer.
pub fn tcp_main<T: Payload>(
    mode: Mode,
    spawn: impl FnOnce(&str) -> Child,
) -> (Box<dyn Link<T>>, Child) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind");
    let address = listener.local_addr().expect("address").to_string();
    let peer = spawn(&address);
    let (stream, _) = listener.accept().expect("accept");
    set_mode_tcp(&stream, mode);
    (
        Box::new(HandshakeFriendly::new(Framed::new(stream, mode))),
        peer,
    )
}

/// The peer's end of a Unix socket link.
pub fn unix_peer<T: Payload>(path: &str, mode: Mode) -> Framed<UnixStream> {
    let stream = UnixStream::connect(path).expect("connect");
    set_mode_unix(&stream, mode);
    Framed::new(stream, mode)
}

/// The peer's end of a TCP link.
pub fn tcp_peer<T: Payload>(address: &str, mode: Mode) -> Framed<TcpStream> {
    let stream = TcpStream::connect(address).expect("connect");
    set_mode_tcp(&stream, mode);
    Framed::new(stream, mode)
}

/// Sockets lose nothing, so the handshake's first answer is the only one:
/// a blocking socket answers `try_recv` by waiting for it.
struct HandshakeFriendly<L> {
    inner: L,
    answered: bool,
}

impl<L> HandshakeFriendly<L> {
    fn new(inner: L) -> Self {
        Self {
            inner,
            answered: false,
        }
    }
}

impl<T: Payload, L: Link<T>> Link<T> for HandshakeFriendly<L> {
    fn send(&mut self, value: &mut T, stamp_ns: u64) {
        self.inner.send(value, stamp_ns);
    }

    fn recv(&mut self) -> T {
        self.inner.recv()
    }

    fn try_recv(&mut self) -> Option<T> {
        if self.answered {
            return self.inner.try_recv();
        }
        self.answered = true;
        Some(self.inner.recv())
    }
}

/// Two threads of this process, a bounded channel each way.
pub fn crossbeam_pair<T: Payload>(mode: Mode) -> Box<dyn Link<T>> {
    let (to_peer, peer_in) = crossbeam_channel::bounded::<T>(1);
    let (peer_out, from_peer) = crossbeam_channel::bounded::<T>(1);
    std::thread::spawn(move || {
        super::pin(1);
        let recv = |rx: &crossbeam_channel::Receiver<T>| -> Option<T> {
            match mode {
                Mode::Event => rx.recv().ok(),
                Mode::Busy => loop {
                    match rx.try_recv() {
                        Ok(v) => break Some(v),
                        Err(crossbeam_channel::TryRecvError::Empty) => std::hint::spin_loop(),
                        Err(crossbeam_channel::TryRecvError::Disconnected) => break None,
                    }
                },
            }
        };
        while let Some(mut v) = recv(&peer_in) {
            v.header_mut().stamp_ns = agv_shared::clock::MonotonicClock::now_ns();
            if peer_out.send(v).is_err() {
                break;
            }
        }
    });
    Box::new(Channel {
        tx: to_peer,
        rx: from_peer,
        mode,
    })
}

struct Channel<T> {
    tx: crossbeam_channel::Sender<T>,
    rx: crossbeam_channel::Receiver<T>,
    mode: Mode,
}

impl<T: Payload> Link<T> for Channel<T> {
    fn send(&mut self, value: &mut T, stamp_ns: u64) {
        value.header_mut().stamp_ns = stamp_ns;
        self.tx.send(*value).expect("peer thread");
    }

    fn recv(&mut self) -> T {
        match self.mode {
            Mode::Event => self.rx.recv().expect("peer thread"),
            Mode::Busy => loop {
                if let Ok(v) = self.rx.try_recv() {
                    return v;
                }
                std::hint::spin_loop();
            },
        }
    }

    fn try_recv(&mut self) -> Option<T> {
        self.rx.try_recv().ok()
    }
}
