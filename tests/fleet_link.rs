//! The fleet service's link to the broker, without the rest of the system:
//! TLS to a real mosquitto with a CA and certificates the test makes (a
//! broker whose certificate another CA signed is refused), and bad broker,
//! identity and credential input refused before anything starts.
use crate::util::harness::TestDomain;
use crate::util::mqtt::{Broker, Master, TlsListener};
use rcgen::{BasicConstraints, CertificateParams, DnType, IsCa, Issuer, KeyPair, KeyUsagePurpose};
use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};
use std::time::{Duration, Instant};

/// A CA: its certificate (PEM) and what signs with it.
fn ca(name: &str) -> (String, Issuer<'static, KeyPair>) {
    let mut params = CertificateParams::new(Vec::<String>::new()).unwrap();
    params.is_ca = IsCa::Ca(BasicConstraints::Unconstrained);
    params.distinguished_name.push(DnType::CommonName, name);
    params.key_usages = vec![
        KeyUsagePurpose::KeyCertSign,
        KeyUsagePurpose::DigitalSignature,
    ];
    let key = KeyPair::generate().unwrap();
    let cert = params.self_signed(&key).unwrap();
    (cert.pem(), Issuer::new(params, key))
}

/// A certificate for `names` signed by `issuer`: (certificate, key) PEM.
fn leaf(names: &[&str], issuer: &Issuer<'static, KeyPair>) -> (String, String) {
    let params =
        CertificateParams::new(names.iter().map(|n| (*n).to_owned()).collect::<Vec<_>>()).unwrap();
    let key = KeyPair::generate().unwrap();
    let cert = params.signed_by(&key, issuer).unwrap();
    (cert.pem(), key.serialize_pem())
}

struct Pki {
    dir: PathBuf,
}

impl Pki {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("agv-pki-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Self { dir }
    }
    fn write(&self, file: &str, text: &str) -> PathBuf {
        let path = self.dir.join(file);
        std::fs::write(&path, text).unwrap();
        path
    }
}

impl Drop for Pki {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// `agv run fleet` in `domain`, its stderr into `log`.
fn fleet(domain: &TestDomain, args: &[&str], log: &Path) -> Child {
    let mut full = vec![
        "run",
        "fleet",
        "--manufacturer",
        "agv-rs",
        "--serial-number",
        "TLS-1",
    ];
    full.extend_from_slice(args);
    domain
        .command(&full)
        .env("RUST_LOG", "info")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap())
        .spawn()
        .unwrap()
}

fn stop(mut child: Child) {
    // SAFETY: kill(2) on this test's own child, not yet reaped.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let deadline = Instant::now() + Duration::from_secs(10);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > deadline {
            let _ = child.kill();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn tls_with_a_client_certificate_connects_and_a_foreign_ca_is_refused() {
    let pki = Pki::new("tls");
    let (ca_pem, issuer) = ca("agv test CA");
    let (server, server_key) = leaf(&["localhost", "127.0.0.1"], &issuer);
    let (client, client_key) = leaf(&["vehicle-cert-7"], &issuer);
    let (other_ca, _) = ca("someone else's CA");
    let ca_file = pki.write("ca.pem", &ca_pem);
    let broker = Broker::start_with(
        "tls",
        Some(TlsListener {
            ca: &ca_file,
            cert: &pki.write("server.pem", &server),
            key: &pki.write("server.key", &server_key),
        }),
        None,
    );
    let url = format!("mqtts://localhost:{}", broker.tls_port.unwrap());
    let client_file = pki.write("client.pem", &client);
    let key_file = pki.write("client.key", &client_key);
    let other_file = pki.write("other-ca.pem", &other_ca);
    let domain = TestDomain::new("fleet-tls");
    let mut master = Master::connect(broker.port, "agv-rs", "TLS-1");

    // The right CA and a client certificate: ONLINE over TLS.
    let log = pki.dir.join("good.log");
    let good = fleet(
        &domain,
        &[
            "--broker",
            &url,
            "--tls-ca",
            ca_file.to_str().unwrap(),
            "--tls-cert",
            client_file.to_str().unwrap(),
            "--tls-key",
            key_file.to_str().unwrap(),
        ],
        &log,
    );
    master.wait_for(
        "connection",
        0,
        "ONLINE over TLS",
        Duration::from_secs(20),
        |c| c["connectionState"] == "ONLINE",
    );
    master.state(0, "a state over TLS", |_| true);
    assert!(
        broker.log().contains("TLS-1"),
        "the broker saw the client certificate's name: {}",
        broker.log()
    );
    let at = master.mark();
    stop(good);
    master.wait_for("connection", at, "OFFLINE", Duration::from_secs(10), |c| {
        c["connectionState"] == "OFFLINE"
    });

    // A CA that did not sign the broker's certificate: refused, said why,
    // never ONLINE.
    let log = pki.dir.join("refused.log");
    let at = master.mark();
    let refused = fleet(
        &domain,
        &[
            "--broker",
            &url,
            "--tls-ca",
            other_file.to_str().unwrap(),
            "--tls-cert",
            client_file.to_str().unwrap(),
            "--tls-key",
            key_file.to_str().unwrap(),
        ],
        &log,
    );
    let deadline = Instant::now() + Duration::from_secs(20);
    let text = loop {
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        if text.contains("certificate") || Instant::now() > deadline {
            break text;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(
        text.contains("UnknownIssuer") || text.contains("certificate"),
        "the refusal names the certificate: {text}"
    );
    std::thread::sleep(Duration::from_secs(1));
    master.poll();
    let online = master.seen[at..]
        .iter()
        .any(|r| r.leaf == "connection" && r.json["connectionState"] == "ONLINE");
    assert!(!online, "no connection with a foreign CA");
    stop(refused);
    eprintln!(
        "refused: {}",
        text.lines()
            .find(|l| l.contains("certificate"))
            .unwrap_or("")
    );
    master.assert_all_valid(&["connection", "state"]);
    let clean = domain.run(&["clean"]);
    assert!(clean.status.success(), "{}", clean.stderr);
    assert!(domain.leftovers().is_empty(), "{:?}", domain.leftovers());
}

/// `agv <argv>` exits 1, its error names `needle` and never says `never`.
fn exit_1_naming(domain: &TestDomain, argv: &[&str], needle: &str, never: &str) {
    let out = domain.run(argv);
    assert_eq!(out.status.code(), Some(1), "{argv:?}: {}", out.stderr);
    assert!(
        out.stderr.contains(needle),
        "{argv:?} names {needle}: {}",
        out.stderr
    );
    assert!(
        !out.stderr.contains(never),
        "{argv:?} says {never:?}: {}",
        out.stderr
    );
}

#[test]
fn a_fleet_launch_refuses_bad_broker_input_and_starts_nothing() {
    let domain = TestDomain::new("fleet-bad-input");
    for (args, needle) in [
        (
            vec![
                "--broker",
                "tcp://127.0.0.1:1883",
                "--manufacturer",
                "m",
                "--serial-number",
                "s",
            ],
            "mqtt://",
        ),
        (
            vec![
                "--broker",
                "mqtt://127.0.0.1:0",
                "--manufacturer",
                "m",
                "--serial-number",
                "s",
            ],
            "port",
        ),
        (
            vec![
                "--broker",
                "mqtt://127.0.0.1:1883",
                "--manufacturer",
                "m/x",
                "--serial-number",
                "s",
            ],
            "--manufacturer",
        ),
        (
            vec![
                "--broker",
                "mqtt://127.0.0.1:1883",
                "--manufacturer",
                "m",
                "--serial-number",
                "a b",
            ],
            "--serial-number",
        ),
        (vec!["--broker", "mqtt://127.0.0.1:1883"], "--manufacturer"),
        (vec!["--manufacturer", "m"], "--broker"),
        // The simulation's launch file names no TLS files.
        (
            vec![
                "--broker",
                "mqtts://127.0.0.1:8883",
                "--manufacturer",
                "m",
                "--serial-number",
                "s",
            ],
            "--tls-ca",
        ),
    ] {
        let root = env!("CARGO_MANIFEST_DIR");
        let (file, scenario) = (
            format!("{root}/launch/sim.toml"),
            format!("{root}/tests/scenarios/fleet-hall.toml"),
        );
        let mut full = vec!["launch", &file, "--scenario", &scenario];
        full.extend(args.iter());
        exit_1_naming(&domain, &full, needle, "panicked");
    }
    assert!(domain.leftovers().is_empty(), "{:?}", domain.leftovers());
}

#[test]
fn bad_credentials_and_tls_files_are_refused_without_quoting_them() {
    let pki = Pki::new("bad-files");
    let domain = TestDomain::new("fleet-bad-files");
    let secret = pki.write(
        "creds.toml",
        "username = \"vehicle\"\npasswort = \"hunter2-secret\"\n",
    );
    let empty_ca = pki.write("empty.pem", "");
    let good_creds = pki.write(
        "good.toml",
        "username = \"v\"\npassword = \"hunter2-too\"\n",
    );
    let missing = pki.dir.join("missing.pem");
    for (args, needle) in [
        (
            vec![
                "--broker",
                "mqtt://127.0.0.1:1",
                "--credentials",
                secret.to_str().unwrap(),
            ],
            "--credentials",
        ),
        (vec!["--broker", "mqtts://127.0.0.1:1"], "--tls-ca"),
        (
            vec![
                "--broker",
                "mqtts://127.0.0.1:1",
                "--tls-ca",
                empty_ca.to_str().unwrap(),
            ],
            "CA file",
        ),
        (
            vec![
                "--broker",
                "mqtts://127.0.0.1:1",
                "--tls-ca",
                missing.to_str().unwrap(),
            ],
            "missing.pem",
        ),
        (
            vec![
                "--broker",
                "mqtt://127.0.0.1:1",
                "--tls-ca",
                empty_ca.to_str().unwrap(),
            ],
            "mqtts://",
        ),
        // A password never crosses a network in clear (refused before any
        // connection is tried).
        (
            vec![
                "--broker",
                "mqtt://broker.factory:1883",
                "--credentials",
                good_creds.to_str().unwrap(),
            ],
            "in clear",
        ),
    ] {
        let mut full = vec![
            "run",
            "fleet",
            "--manufacturer",
            "m",
            "--serial-number",
            "s",
        ];
        full.extend(args.iter());
        exit_1_naming(&domain, &full, needle, "hunter2");
    }
    assert!(domain.leftovers().is_empty(), "{:?}", domain.leftovers());
}

/// The README's order, pasted as a user would: valid against the official
/// schema, and taken by a vehicle at the start of `fleet-hall`.
#[test]
fn the_readme_order_is_a_valid_order_the_vehicle_takes() {
    let root = env!("CARGO_MANIFEST_DIR");
    for doc in ["README.md", "docs/fleet.md"] {
        let text = std::fs::read_to_string(format!("{root}/{doc}")).unwrap();
        let line = text
            .lines()
            .find(|l| l.starts_with("mosquitto_pub -t uagv/v2/agv-rs/AGV-1/order -m '"))
            .unwrap_or_else(|| panic!("{doc}: the order example"));
        let json = line
            .split_once("-m '")
            .and_then(|(_, rest)| rest.strip_suffix('\''))
            .unwrap();
        let order: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(
            crate::util::mqtt::schema_errors("order", &order),
            Vec::<String>::new(),
            "{doc}"
        );
        let settings = agv_fleet::book::Settings {
            manufacturer: "agv-rs".into(),
            serial_number: "AGV-1".into(),
            default_deviation_m: 0.25,
            map_id: agv_fleet::report::MAP_ID.into(),
        };
        let mut book = agv_fleet::book::Book::new(settings, 1);
        let at_start = agv_fleet::book::Vehicle {
            position: Some([0.0, 0.0]),
            standing: true,
        };
        let effects = book.on_order_bytes(json.as_bytes(), &at_start);
        assert!(effects.route, "{doc}: refused: {:?}", book.errors());
        let route = book.route(0);
        let nodes: Vec<(f64, f64, f32, f32)> = route
            .nodes()
            .iter()
            .map(|n| (n.x_m, n.y_m, n.max_speed_mps, n.hold_s))
            .collect();
        assert_eq!(nodes, [(3.0, 0.0, 0.3, 0.0), (3.0, 3.0, 0.0, 5.0)], "{doc}");
    }
}

#[test]
fn a_user_name_and_password_from_a_file_connect_and_a_wrong_one_is_refused() {
    let pki = Pki::new("password");
    let broker = Broker::start_with("password", None, Some(("vehicle-7", "s3cret-pw")));
    let url = format!("mqtt://127.0.0.1:{}", broker.password_port.unwrap());
    let good = pki.write(
        "good.toml",
        "username = \"vehicle-7\"\npassword = \"s3cret-pw\"\n",
    );
    let bad = pki.write(
        "bad.toml",
        "username = \"vehicle-7\"\npassword = \"wrong-pw\"\n",
    );
    let domain = TestDomain::new("fleet-password");
    let mut master = Master::connect(broker.port, "agv-rs", "TLS-1");

    let log = pki.dir.join("good.log");
    let child = fleet(
        &domain,
        &["--broker", &url, "--credentials", good.to_str().unwrap()],
        &log,
    );
    master.wait_for(
        "connection",
        0,
        "ONLINE with the password",
        Duration::from_secs(20),
        |c| c["connectionState"] == "ONLINE",
    );
    stop(child);
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        !text.contains("s3cret"),
        "the password reached the log: {text}"
    );

    let log = pki.dir.join("bad.log");
    let at = master.mark();
    let child = fleet(
        &domain,
        &["--broker", &url, "--credentials", bad.to_str().unwrap()],
        &log,
    );
    let deadline = Instant::now() + Duration::from_secs(20);
    let text = loop {
        let text = std::fs::read_to_string(&log).unwrap_or_default();
        if text.contains("broker connection") || Instant::now() > deadline {
            break text;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(
        text.contains("broker connection"),
        "the refusal is logged: {text}"
    );
    assert!(
        !text.contains("wrong-pw"),
        "the password reached the log: {text}"
    );
    std::thread::sleep(Duration::from_secs(1));
    master.poll();
    let online = master.seen[at..]
        .iter()
        .any(|r| r.leaf == "connection" && r.json["connectionState"] == "ONLINE");
    assert!(!online, "no connection with a wrong password");
    stop(child);
    eprintln!(
        "refused: {}",
        text.lines()
            .find(|l| l.contains("broker connection"))
            .unwrap_or("")
    );
    let clean = domain.run(&["clean"]);
    assert!(clean.status.success(), "{}", clean.stderr);
    assert!(domain.leftovers().is_empty(), "{:?}", domain.leftovers());
}
