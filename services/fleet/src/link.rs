//! The MQTT side: one connection to the master control's broker, with the
//! last will (`CONNECTIONBROKEN`, retained, QoS 1) set at every connect,
//! the vehicle's two topics subscribed at every connect, reconnection with
//! back-off, and QoS and retain per topic as VDA 5050 2.1.0 §6.2 and §6.14
//! say. The event loop runs on its own thread; the service's loop never
//! blocks on the network: a publish that finds the queue full is dropped
//! (and counted), and the next state carries everything anyway.
use crate::broker::Broker;
use crate::identity::Identity;
use crate::vda::Leaf;
use rumqttc::{
    Client, ConnectionError, Event, LastWill, MqttOptions, Outgoing, Packet, QoS, TlsConfiguration,
    Transport,
};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Requests queued towards the broker (while it is away, too).
const QUEUE: usize = 64;
/// Back-off between connection attempts: first, most.
const BACKOFF_MIN: Duration = Duration::from_millis(200);
const BACKOFF_MAX: Duration = Duration::from_secs(5);
/// The broker's heartbeat: a vanished vehicle is `CONNECTIONBROKEN` within
/// 1.5 keep-alives (the spec suggests about 15 s; shorter suits a factory
/// floor where a vehicle's silence matters sooner).
const KEEP_ALIVE: Duration = Duration::from_secs(5);
/// Largest message accepted or sent (an order of 256 nodes fits easily).
const MAX_PACKET: usize = 1 << 20;

/// What arrives from the broker.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Inbound {
    /// Connected (again): announce `ONLINE`, subscribe.
    Connected,
    /// The connection failed or broke; it is retried.
    Lost(String),
    /// An `order` message.
    Order(Vec<u8>),
    /// An `instantActions` message.
    InstantActions(Vec<u8>),
}

/// TLS and authentication, read from files (never from the command line).
#[derive(Debug, Clone, Default)]
pub struct Security {
    /// PEM: the CA that signs the broker's certificate.
    pub ca_pem: Option<Vec<u8>>,
    /// PEM: the client's certificate chain and private key.
    pub client_auth: Option<(Vec<u8>, Vec<u8>)>,
    /// Username and password.
    pub credentials: Option<(String, String)>,
}

/// A problem with the link's set-up (not the network's).
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// `mqtts://` needs a CA.
    #[error("{0}: TLS needs the CA that signed the broker's certificate (--tls-ca FILE)")]
    NoCa(String),
    /// A CA or certificate or key that does not load.
    #[error("{what}: {reason}")]
    Pem {
        /// Which file.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// A client certificate without TLS, or TLS settings on plain MQTT.
    #[error("{0}")]
    Mismatch(String),
}

/// The connection.
pub struct Link {
    client: Client,
    inbox: Receiver<Inbound>,
    thread: Option<JoinHandle<()>>,
    identity: Identity,
    dropped: u64,
    /// Subscriptions still to be queued (retried until they are).
    to_subscribe: Vec<Leaf>,
}

fn tls_config(security: &Security) -> Result<TlsConfiguration, LinkError> {
    let pem = |what: &'static str, reason: String| LinkError::Pem { what, reason };
    let ca = security
        .ca_pem
        .as_deref()
        .ok_or_else(|| LinkError::NoCa("mqtts://".into()))?;
    let mut roots = rustls::RootCertStore::empty();
    let mut found = 0;
    for cert in rustls_pemfile::certs(&mut &*ca) {
        let cert = cert.map_err(|e| pem("the CA file", e.to_string()))?;
        roots
            .add(cert)
            .map_err(|e| pem("the CA file", e.to_string()))?;
        found += 1;
    }
    if found == 0 {
        return Err(pem("the CA file", "no PEM certificate in it".into()));
    }
    // ring, not aws-lc-rs: no C++/cmake build. rustls marks it deprecated
    // for lacking post-quantum key exchange; factory brokers (mosquitto
    // with OpenSSL) negotiate classical ECDHE with it.
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let builder = rustls::ClientConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| pem("TLS", e.to_string()))?
        .with_root_certificates(roots);
    let config = match &security.client_auth {
        Some((cert, key)) => {
            let chain = rustls_pemfile::certs(&mut &cert[..])
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| pem("the client certificate", e.to_string()))?;
            if chain.is_empty() {
                return Err(pem(
                    "the client certificate",
                    "no PEM certificate in it".into(),
                ));
            }
            let key = rustls_pemfile::private_key(&mut &key[..])
                .map_err(|e| pem("the client key", e.to_string()))?
                .ok_or_else(|| pem("the client key", "no PEM private key in it".into()))?;
            builder
                .with_client_auth_cert(chain, key)
                .map_err(|e| pem("the client certificate and key", e.to_string()))?
        }
        None => builder.with_no_client_auth(),
    };
    Ok(TlsConfiguration::Rustls(Arc::new(config)))
}

fn qos_and_retain(leaf: Leaf) -> (QoS, bool) {
    match leaf {
        // §6.14: QoS 1, retained.
        Leaf::Connection => (QoS::AtLeastOnce, true),
        // §6.15: retained.
        Leaf::Factsheet => (QoS::AtMostOnce, true),
        // §6.2: QoS 0 for the rest.
        _ => (QoS::AtMostOnce, false),
    }
}

/// The transport `broker` and `security` make: TLS settings that load,
/// and none for a plain broker. Checked before anything starts.
pub fn transport(broker: &Broker, security: &Security) -> Result<Transport, LinkError> {
    match broker.tls {
        true => Ok(Transport::tls_with_config(tls_config(security)?)),
        false if security.ca_pem.is_some() || security.client_auth.is_some() => {
            Err(LinkError::Mismatch(format!(
                "{broker}: a CA or client certificate was given for a plain mqtt:// broker (use mqtts://)"
            )))
        }
        false if security.credentials.is_some() && !loopback(&broker.host) => {
            Err(LinkError::Mismatch(format!(
                "{broker}: a password would cross the network in clear: use mqtts:// (plain mqtt:// only to the vehicle's own loopback)"
            )))
        }
        false => Ok(Transport::Tcp),
    }
}

/// The vehicle's own loopback: `localhost`, 127.0.0.0/8, ::1.
fn loopback(host: &str) -> bool {
    host == "localhost"
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

impl Link {
    /// Starts connecting to `broker` as `identity`, with `last_will` (the
    /// `CONNECTIONBROKEN` connection message) left with the broker at
    /// every connect. Returns at once; [`Inbound::Connected`] follows.
    pub fn start(
        broker: &Broker,
        identity: &Identity,
        security: &Security,
        last_will: Vec<u8>,
    ) -> Result<Self, LinkError> {
        let client_id = format!(
            "{}-{}-{}",
            identity.interface_name, identity.manufacturer, identity.serial_number
        )
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .take(64)
        .collect::<String>();
        let mut options = MqttOptions::new(client_id, broker.host.clone(), broker.port);
        options
            .set_keep_alive(KEEP_ALIVE)
            .set_clean_session(true)
            .set_max_packet_size(MAX_PACKET, MAX_PACKET)
            .set_last_will(LastWill::new(
                identity.topic(Leaf::Connection),
                last_will,
                QoS::AtLeastOnce,
                true,
            ));
        if let Some((user, password)) = &security.credentials {
            options.set_credentials(user.clone(), password.clone());
        }
        options.set_transport(transport(broker, security)?);
        let (client, mut connection) = Client::new(options, QUEUE);
        let (tx, inbox) = channel();
        let order = identity.topic(Leaf::Order);
        let instant = identity.topic(Leaf::InstantActions);
        let thread = std::thread::Builder::new()
            .name("mqtt".into())
            .spawn(move || {
                let mut backoff = BACKOFF_MIN;
                for event in connection.iter() {
                    if !forward(event, &tx, &order, &instant, &mut backoff) {
                        break;
                    }
                }
            })
            .map_err(|e| LinkError::Mismatch(format!("starting the MQTT thread: {e}")))?;
        Ok(Self {
            client,
            inbox,
            thread: Some(thread),
            identity: identity.clone(),
            dropped: 0,
            to_subscribe: Vec::new(),
        })
    }

    /// What arrived since the last call.
    pub fn drain(&self) -> impl Iterator<Item = Inbound> + '_ {
        self.inbox.try_iter()
    }

    /// Subscribes the vehicle's two inbound topics (after every connect:
    /// the session is clean). A subscription the full queue refuses is
    /// tried again at every [`Self::retry`]: a vehicle that reports but
    /// does not listen would miss a cancel.
    pub fn subscribe(&mut self) {
        self.to_subscribe = vec![Leaf::Order, Leaf::InstantActions];
        self.retry();
    }

    /// Queues the subscriptions still missing.
    pub fn retry(&mut self) {
        let (client, identity) = (&self.client, &self.identity);
        self.to_subscribe.retain(|leaf| {
            client
                .try_subscribe(identity.topic(*leaf), QoS::AtMostOnce)
                .is_err()
        });
    }

    /// Queues `payload` on the vehicle's `leaf` topic; false (and counted)
    /// when the queue is full.
    pub fn publish(&mut self, leaf: Leaf, payload: Vec<u8>) -> bool {
        let (qos, retain) = qos_and_retain(leaf);
        let ok = self
            .client
            .try_publish(self.identity.topic(leaf), qos, retain, payload)
            .is_ok();
        self.dropped += u64::from(!ok);
        ok
    }

    /// Messages dropped because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// A graceful goodbye: `offline` (the `OFFLINE` connection message),
    /// then an MQTT disconnect, so the broker does not send the last will.
    /// Waits at most `timeout` for the event loop to send both.
    pub fn close(mut self, offline: Vec<u8>, timeout: Duration) {
        let _ = self.publish(Leaf::Connection, offline);
        let _ = self.client.try_disconnect();
        let Some(thread) = self.thread.take() else {
            return;
        };
        let deadline = Instant::now() + timeout;
        while !thread.is_finished() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        if thread.is_finished() {
            let _ = thread.join();
        }
    }
}

/// Hands one event on; false when the loop should end (disconnected on
/// request, or nobody listens any more).
fn forward(
    event: Result<Event, ConnectionError>,
    tx: &Sender<Inbound>,
    order: &str,
    instant: &str,
    backoff: &mut Duration,
) -> bool {
    let inbound = match event {
        Ok(Event::Incoming(Packet::ConnAck(_))) => {
            *backoff = BACKOFF_MIN;
            Inbound::Connected
        }
        Ok(Event::Incoming(Packet::Publish(p))) if p.topic == order => {
            Inbound::Order(p.payload.to_vec())
        }
        Ok(Event::Incoming(Packet::Publish(p))) if p.topic == instant => {
            Inbound::InstantActions(p.payload.to_vec())
        }
        Ok(Event::Outgoing(Outgoing::Disconnect)) => return false,
        Ok(_) => return true,
        Err(e) => {
            let lost = Inbound::Lost(describe(&e));
            if tx.send(lost).is_err() {
                return false;
            }
            std::thread::sleep(*backoff);
            *backoff = (*backoff * 2).min(BACKOFF_MAX);
            return true;
        }
    };
    tx.send(inbound).is_ok()
}

/// The error and its causes on one line (a certificate problem is deep in
/// the chain).
fn describe(e: &ConnectionError) -> String {
    let mut text = e.to_string();
    let mut source = std::error::Error::source(e);
    while let Some(s) = source {
        text.push_str(": ");
        text.push_str(&s.to_string());
        source = s.source();
    }
    text
}
