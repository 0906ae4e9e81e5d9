//! A real mosquitto per test (its own loopback port and directory, stopped
//! and removed after), and a small master control: a real MQTT client that
//! sends orders and instant actions and checks every message the vehicle
//! sends against the official VDA 5050 2.1.0 schema of its topic.
// Two test binaries share this file; each uses part of it.
#![allow(dead_code)]
use serde_json::{Value, json};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{Receiver, channel};
use std::time::{Duration, Instant};

/// The broker binary (Debian's `mosquitto` package puts it in /usr/sbin).
fn mosquitto_bin() -> &'static str {
    for candidate in ["/usr/sbin/mosquitto", "/usr/bin/mosquitto"] {
        if Path::new(candidate).exists() {
            return candidate;
        }
    }
    panic!("mosquitto is not installed: `apt-get install mosquitto` (.ci/run does it)");
}

/// A running mosquitto.
pub struct Broker {
    child: Option<Child>,
    /// Its plain loopback port.
    pub port: u16,
    /// Its TLS port, when it has one.
    pub tls_port: Option<u16>,
    /// Its port that wants a user name and password, when it has one.
    pub password_port: Option<u16>,
    dir: PathBuf,
    config: PathBuf,
}

/// A broker's TLS listener: its certificate and key, the CA clients must
/// present certificates from.
pub struct TlsListener<'a> {
    /// PEM files.
    pub ca: &'a Path,
    pub cert: &'a Path,
    pub key: &'a Path,
}

impl Broker {
    /// A plain broker on a free loopback port.
    pub fn start(name: &str) -> Self {
        Self::start_with(name, None, None)
    }

    /// A broker with a plain listener (for the test's master control) and,
    /// with `tls`, a TLS listener that requires a client certificate.
    /// With `password` (user, password): a listener that admits that user
    /// alone (mosquitto's own password file, made with `mosquitto_passwd`).
    pub fn start_with(
        name: &str,
        tls: Option<TlsListener<'_>>,
        password: Option<(&str, &str)>,
    ) -> Self {
        let dir = std::env::temp_dir().join(format!("agv-mqtt-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let port = super::harness::free_port();
        let mut text = format!(
            "per_listener_settings true\npersistence false\nlog_dest stderr\n\
             listener {port} 127.0.0.1\nallow_anonymous true\n"
        );
        let tls_port = tls.map(|t| {
            let p = super::harness::free_port();
            text.push_str(&format!(
                "listener {p} 127.0.0.1\nallow_anonymous true\ncafile {}\ncertfile {}\nkeyfile {}\n\
                 require_certificate true\nuse_identity_as_username true\n",
                t.ca.display(),
                t.cert.display(),
                t.key.display()
            ));
            p
        });
        let password_port = password.map(|(user, secret)| {
            let file = dir.join("passwords");
            let made = Command::new("mosquitto_passwd")
                .arg("-c")
                .arg("-b")
                .arg(&file)
                .arg(user)
                .arg(secret)
                .status()
                .expect("mosquitto_passwd (Debian's mosquitto package)");
            assert!(made.success(), "mosquitto_passwd failed");
            let p = super::harness::free_port();
            text.push_str(&format!(
                "listener {p} 127.0.0.1\nallow_anonymous false\npassword_file {}\n",
                file.display()
            ));
            p
        });
        let config = dir.join("mosquitto.conf");
        std::fs::write(&config, text).unwrap();
        let mut broker = Self {
            child: None,
            port,
            tls_port,
            password_port,
            dir,
            config,
        };
        broker.restart();
        broker
    }

    /// Starts the broker (again, on the same ports) and waits until it
    /// accepts connections.
    pub fn restart(&mut self) {
        assert!(self.child.is_none(), "the broker runs already");
        let log = std::fs::File::create(self.dir.join("mosquitto.log")).unwrap();
        let child = Command::new(mosquitto_bin())
            .arg("-c")
            .arg(&self.config)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .expect("starting mosquitto");
        self.child = Some(child);
        let deadline = Instant::now() + Duration::from_secs(10);
        while std::net::TcpStream::connect(("127.0.0.1", self.port)).is_err() {
            assert!(
                Instant::now() < deadline,
                "mosquitto did not listen: {}",
                self.log()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// SIGKILLs the broker (no goodbye to anyone).
    pub fn kill(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }

    /// The broker's log so far.
    pub fn log(&self) -> String {
        std::fs::read_to_string(self.dir.join("mosquitto.log")).unwrap_or_default()
    }

    /// `mqtt://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        format!("mqtt://127.0.0.1:{}", self.port)
    }
}

impl Drop for Broker {
    fn drop(&mut self) {
        self.kill();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// A message the master received.
#[derive(Debug, Clone)]
pub struct Received {
    /// The topic's last level (`state`, `connection`, ...).
    pub leaf: String,
    /// The JSON.
    pub json: Value,
}

/// The official schema of a topic's messages.
fn schema_for(leaf: &str) -> &'static jsonschema::Validator {
    use std::sync::OnceLock;
    static CACHE: OnceLock<Vec<(&'static str, jsonschema::Validator)>> = OnceLock::new();
    let all = CACHE.get_or_init(|| {
        let root = env!("CARGO_MANIFEST_DIR");
        [
            "state",
            "visualization",
            "connection",
            "factsheet",
            "order",
            "instantActions",
        ]
        .into_iter()
        .map(|leaf| {
            let path = format!("{root}/services/fleet/schemas/vda5050-2.1.0/{leaf}.schema");
            let schema: Value =
                serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
            let validator = jsonschema::options()
                .should_validate_formats(true)
                .build(&schema)
                .unwrap_or_else(|e| panic!("{path}: {e}"));
            (leaf, validator)
        })
        .collect()
    });
    all.iter()
        .find(|(l, _)| *l == leaf)
        .map(|(_, v)| v)
        .unwrap_or_else(|| panic!("no schema for {leaf}"))
}

/// Every error of `json` against the official schema of `leaf`.
pub fn schema_errors(leaf: &str, json: &Value) -> Vec<String> {
    schema_for(leaf)
        .iter_errors(json)
        .map(|e| format!("{}: {e}", e.instance_path()))
        .collect()
}

/// The test's master control.
pub struct Master {
    client: rumqttc::Client,
    rx: Receiver<Received>,
    _thread: std::thread::JoinHandle<()>,
    prefix: String,
    manufacturer: String,
    serial: String,
    header_id: u64,
    /// Everything received, in order.
    pub seen: Vec<Received>,
    /// Messages that failed their schema.
    pub invalid: Vec<String>,
    /// Messages that passed theirs, per topic.
    pub valid: std::collections::BTreeMap<String, usize>,
}

impl Master {
    /// Connects to the plain listener on `port` and subscribes to every
    /// topic of the vehicle `manufacturer`/`serial` (QoS 1).
    pub fn connect(port: u16, manufacturer: &str, serial: &str) -> Self {
        let id = format!("master-{}-{port}", std::process::id());
        let mut options = rumqttc::MqttOptions::new(id, "127.0.0.1", port);
        options.set_keep_alive(Duration::from_secs(5));
        options.set_max_packet_size(1 << 20, 1 << 20);
        let (client, mut connection) = rumqttc::Client::new(options, 64);
        let prefix = format!("uagv/v2/{manufacturer}/{serial}");
        let (tx, rx) = channel();
        let resubscribe = (client.clone(), format!("{prefix}/#"));
        let thread = std::thread::spawn(move || {
            for event in connection.iter() {
                match event {
                    // A clean session forgets subscriptions: again at
                    // every connect (the broker may be restarted).
                    Ok(rumqttc::Event::Incoming(rumqttc::Packet::ConnAck(_))) => {
                        let (client, topic) = &resubscribe;
                        let _ = client.try_subscribe(topic.clone(), rumqttc::QoS::AtLeastOnce);
                    }
                    Ok(rumqttc::Event::Incoming(rumqttc::Packet::Publish(p))) => {
                        let leaf = p.topic.rsplit('/').next().unwrap_or("").to_owned();
                        let json = serde_json::from_slice(&p.payload).unwrap_or(Value::Null);
                        if tx.send(Received { leaf, json }).is_err() {
                            return;
                        }
                    }
                    Ok(rumqttc::Event::Outgoing(rumqttc::Outgoing::Disconnect)) => return,
                    Ok(_) => {}
                    // The broker away (a test kills it): retry, bounded by
                    // the test's own deadlines.
                    Err(_) => std::thread::sleep(Duration::from_millis(100)),
                }
            }
        });
        Self {
            client,
            rx,
            _thread: thread,
            prefix,
            manufacturer: manufacturer.into(),
            serial: serial.into(),
            header_id: 0,
            seen: Vec::new(),
            invalid: Vec::new(),
            valid: Default::default(),
        }
    }

    /// A header for a message to the vehicle.
    pub fn header(&mut self) -> Value {
        self.header_id += 1;
        json!({
            "headerId": self.header_id,
            "timestamp": "2026-12-15T12:00:00.00Z",
            "version": "2.1.0",
            "manufacturer": self.manufacturer,
            "serialNumber": self.serial,
        })
    }

    fn send(&mut self, leaf: &str, message: &Value) {
        assert_eq!(
            schema_errors(leaf, message),
            Vec::<String>::new(),
            "the test's own {leaf}"
        );
        self.client
            .publish(
                format!("{}/{leaf}", self.prefix),
                rumqttc::QoS::AtMostOnce,
                false,
                serde_json::to_vec(message).unwrap(),
            )
            .unwrap();
    }

    /// Sends `order` (without a header: it is added).
    pub fn order(&mut self, mut order: Value) {
        let header = self.header();
        merge(&mut order, header);
        self.send("order", &order);
    }

    /// Sends raw bytes on the order topic (malformed orders).
    pub fn order_bytes(&mut self, bytes: &[u8]) {
        self.client
            .publish(
                format!("{}/order", self.prefix),
                rumqttc::QoS::AtMostOnce,
                false,
                bytes.to_vec(),
            )
            .unwrap();
    }

    /// Sends instant actions: (actionType, actionId).
    pub fn instant(&mut self, actions: &[(&str, &str)]) {
        let mut message = json!({
            "actions": actions.iter().map(|(kind, id)| json!({
                "actionType": kind,
                "actionId": id,
                "blockingType": "HARD",
            })).collect::<Vec<_>>(),
        });
        let header = self.header();
        merge(&mut message, header);
        self.send("instantActions", &message);
    }

    /// Takes in what arrived, each checked against its schema.
    pub fn poll(&mut self) {
        while let Ok(r) = self.rx.try_recv() {
            if r.leaf == "order" || r.leaf == "instantActions" {
                continue; // the test's own messages, back from the broker
            }
            let errors = schema_errors(&r.leaf, &r.json);
            if errors.is_empty() {
                *self.valid.entry(r.leaf.clone()).or_default() += 1;
            } else {
                self.invalid
                    .push(format!("{}: {errors:?} in {}", r.leaf, r.json));
            }
            self.seen.push(r);
        }
    }

    /// The first message on `leaf` after index `from` of [`Self::seen`]
    /// that `want` accepts, waiting up to `limit`; its index and JSON.
    pub fn wait_for(
        &mut self,
        leaf: &str,
        from: usize,
        what: &str,
        limit: Duration,
        mut want: impl FnMut(&Value) -> bool,
    ) -> (usize, Value) {
        let deadline = Instant::now() + limit;
        let mut checked = from;
        loop {
            self.poll();
            while checked < self.seen.len() {
                let r = &self.seen[checked];
                if r.leaf == leaf && want(&r.json) {
                    return (checked, r.json.clone());
                }
                checked += 1;
            }
            if Instant::now() >= deadline {
                let last = self.seen.iter().rev().find(|r| r.leaf == leaf);
                panic!(
                    "{what}: not within {limit:?}; last {leaf}: {:?}",
                    last.map(|r| &r.json)
                );
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// The next state after `from` satisfying `want`.
    pub fn state(
        &mut self,
        from: usize,
        what: &str,
        want: impl FnMut(&Value) -> bool,
    ) -> (usize, Value) {
        self.wait_for("state", from, what, Duration::from_secs(90), want)
    }

    /// The next state from now on.
    pub fn next_state(&mut self, what: &str) -> (usize, Value) {
        let from = self.mark();
        self.state(from, what, |_| true)
    }

    /// The next visualization (10 Hz) from now on: where the vehicle is
    /// without waiting for a state, which comes every 30 s standing.
    pub fn next_visualization(&mut self, what: &str) -> (usize, Value) {
        let from = self.mark();
        self.wait_for("visualization", from, what, Duration::from_secs(10), |v| {
            v["agvPosition"].is_object()
        })
    }

    /// Where the next message will be in [`Self::seen`].
    pub fn mark(&mut self) -> usize {
        self.poll();
        self.seen.len()
    }

    /// No message failed its schema, and some of each of `leaves` passed.
    pub fn assert_all_valid(&mut self, leaves: &[&str]) {
        self.poll();
        assert!(
            self.invalid.is_empty(),
            "messages failing the official schema: {:#?}",
            self.invalid
        );
        for leaf in leaves {
            assert!(
                self.valid.get(*leaf).copied().unwrap_or(0) > 0,
                "no {leaf} was seen: {:?}",
                self.valid
            );
        }
        eprintln!(
            "validated against the official VDA 5050 2.1.0 schemas: {:?}",
            self.valid
        );
    }
}

fn merge(into: &mut Value, from: Value) {
    if let (Value::Object(into), Value::Object(from)) = (into, from) {
        into.extend(from);
    }
}

/// A node for an order: id, sequence id, x, y, released, deviation.
pub fn node(id: &str, seq: u64, x: f64, y: f64, released: bool) -> Value {
    json!({
        "nodeId": id,
        "sequenceId": seq,
        "released": released,
        "nodePosition": {"x": x, "y": y, "allowedDeviationXY": 0.3, "mapId": "world"},
        "actions": [],
    })
}

/// An order over `nodes` (edges joining them in turn, released with the
/// node they lead to).
pub fn order(id: &str, update: u64, nodes: Vec<Value>) -> Value {
    let edges: Vec<Value> = nodes
        .windows(2)
        .map(|w| {
            json!({
                "edgeId": format!("{}-{}", w[0]["nodeId"].as_str().unwrap(), w[1]["nodeId"].as_str().unwrap()),
                "sequenceId": w[0]["sequenceId"].as_u64().unwrap() + 1,
                "released": w[1]["released"],
                "startNodeId": w[0]["nodeId"],
                "endNodeId": w[1]["nodeId"],
                "actions": [],
            })
        })
        .collect();
    json!({"orderId": id, "orderUpdateId": update, "nodes": nodes, "edges": edges})
}

/// The state's error types.
pub fn error_types(state: &Value) -> Vec<String> {
    state["errors"]
        .as_array()
        .map(|a| {
            a.iter()
                .filter_map(|e| e["errorType"].as_str().map(str::to_owned))
                .collect()
        })
        .unwrap_or_default()
}

/// The state's position (x, y).
pub fn position(state: &Value) -> Option<(f64, f64)> {
    let p = &state["agvPosition"];
    Some((p["x"].as_f64()?, p["y"].as_f64()?))
}

/// The status of action `id` in a state.
pub fn action_status(state: &Value, id: &str) -> Option<String> {
    state["actionStates"]
        .as_array()?
        .iter()
        .find(|a| a["actionId"] == id)
        .and_then(|a| a["actionStatus"].as_str().map(str::to_owned))
}
