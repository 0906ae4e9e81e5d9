//! One connected viewer: its subscriptions and a bounded queue of what is
//! still to be sent. The server never blocks on a viewer: what its socket
//! does not take waits in the queue, and a queue over its budget loses its
//! oldest data messages (counted), never the server's memory. Control
//! messages (server info, adverts) are never dropped.
use super::accept::Conn;
use serde_json::Value;
use std::collections::{HashMap, VecDeque};
use std::io::ErrorKind;
use tungstenite::{Message, WebSocket};

/// Bytes of data messages a viewer's queue holds at most.
pub const QUEUE_BYTES: usize = 4 << 20;

pub struct Client {
    pub socket: WebSocket<Conn>,
    /// Subscription id by channel id.
    pub subscriptions: HashMap<u32, u32>,
    queue: VecDeque<Message>,
    queued_bytes: usize,
    /// Data messages dropped because the viewer was too slow.
    pub dropped: u64,
}

impl Client {
    pub fn new(socket: WebSocket<Conn>) -> Self {
        Self {
            socket,
            subscriptions: HashMap::new(),
            queue: VecDeque::new(),
            queued_bytes: 0,
            dropped: 0,
        }
    }

    /// Queues a control message.
    pub fn text(&mut self, value: &Value) {
        self.queue.push_back(Message::text(value.to_string()));
    }

    /// Queues a data message, dropping the oldest data over the budget.
    pub fn data(&mut self, frame: Vec<u8>) {
        self.queued_bytes += frame.len();
        self.queue.push_back(Message::binary(frame));
        while self.queued_bytes > QUEUE_BYTES {
            let Some(oldest) = self.queue.iter().position(Message::is_binary) else {
                break;
            };
            if let Some(gone) = self.queue.remove(oldest) {
                self.queued_bytes -= gone.len();
                self.dropped += 1;
            }
        }
    }

    /// Hands the socket what it takes without blocking; false once the
    /// viewer is gone.
    pub fn flush(&mut self) -> bool {
        while let Some(message) = self.queue.pop_front() {
            let bytes = if message.is_binary() {
                message.len()
            } else {
                0
            };
            match self.socket.write(message) {
                Ok(()) => self.queued_bytes -= bytes,
                // Taken into the socket's buffer; it goes out on a later
                // flush.
                Err(tungstenite::Error::Io(e)) if e.kind() == ErrorKind::WouldBlock => {
                    self.queued_bytes -= bytes;
                    break;
                }
                Err(tungstenite::Error::WriteBufferFull(message)) => {
                    self.queue.push_front(*message);
                    break;
                }
                Err(_) => return false,
            }
        }
        match self.socket.flush() {
            Ok(()) => true,
            Err(tungstenite::Error::Io(e)) if e.kind() == ErrorKind::WouldBlock => true,
            Err(_) => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::{TcpListener, TcpStream};
    use tungstenite::protocol::Role;

    #[test]
    fn a_viewer_that_reads_nothing_costs_a_bounded_queue_and_loses_the_oldest() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        // The peer connects and never reads.
        let _peer = TcpStream::connect(listener.local_addr().unwrap()).unwrap();
        let (stream, _) = listener.accept().unwrap();
        stream.set_nonblocking(true).unwrap();
        let config = super::super::accept::config();
        let socket = WebSocket::from_raw_socket(Conn::open(stream), Role::Server, Some(config));
        let mut client = Client::new(socket);
        client.text(&serde_json::json!({"op": "serverInfo"}));
        // 64 MB offered: far more than the kernel's and tungstenite's
        // buffers and the queue together.
        for i in 0..1024u32 {
            let mut frame = vec![1u8; 64 * 1024];
            frame[..4].copy_from_slice(&i.to_le_bytes());
            client.data(frame);
            assert!(client.flush(), "the peer is still there");
            assert!(client.queued_bytes <= QUEUE_BYTES + 64 * 1024);
        }
        assert!(client.dropped > 0);
        // What is left is the newest.
        let Some(Message::Binary(last)) = client.queue.back() else {
            panic!("nothing queued")
        };
        assert_eq!(u32::from_le_bytes(last[..4].try_into().unwrap()), 1023);
    }
}
