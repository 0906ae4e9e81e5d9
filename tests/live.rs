//! `agv view` (feature `live`): a Foxglove WebSocket client, speaking the
//! protocol as Foxglove does, gets the server info, the advertised scan
//! channel with its schema, and after subscribing the scans themselves.
use crate::util::harness::{TestDomain, free_port};
use std::net::TcpStream;
use std::time::{Duration, Instant};
use tungstenite::client::IntoClientRequest;
use tungstenite::{Message, WebSocket};

const SUBPROTOCOL: &str = "foxglove.websocket.v1";

fn connect(port: u16) -> WebSocket<TcpStream> {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        if let Ok(stream) = TcpStream::connect(("127.0.0.1", port)) {
            stream
                .set_read_timeout(Some(Duration::from_secs(10)))
                .unwrap();
            let mut request = format!("ws://127.0.0.1:{port}/")
                .into_client_request()
                .unwrap();
            request
                .headers_mut()
                .insert("Sec-WebSocket-Protocol", SUBPROTOCOL.parse().unwrap());
            // A server with every handshake slot taken closes at once:
            // try again, as a viewer would.
            let Ok((socket, response)) = tungstenite::client::client(request, stream) else {
                assert!(Instant::now() < deadline, "no handshake with agv view");
                std::thread::sleep(Duration::from_millis(50));
                continue;
            };
            assert_eq!(
                response.headers()["Sec-WebSocket-Protocol"],
                SUBPROTOCOL,
                "the server selects Foxglove's subprotocol"
            );
            return socket;
        }
        assert!(Instant::now() < deadline, "agv view never listened");
        std::thread::sleep(Duration::from_millis(50));
    }
}

fn next_json(socket: &mut WebSocket<TcpStream>) -> serde_json::Value {
    loop {
        match socket.read().unwrap() {
            Message::Text(t) => return serde_json::from_str(t.as_str()).unwrap(),
            Message::Binary(_) => continue,
            _ => continue,
        }
    }
}

#[test]
fn foxglove_gets_the_live_scans_it_subscribes_to() {
    let mut d = TestDomain::new("live-view");
    let port = free_port();
    let listen = format!("127.0.0.1:{port}");
    d.spawn(&["run", "scan-pattern", "--rate-hz", "25"]);
    d.spawn(&["view", "--listen", &listen, "--topics", "scan/front"]);
    let mut socket = connect(port);

    let info = next_json(&mut socket);
    assert_eq!(info["op"], "serverInfo", "{info}");
    assert_eq!(info["name"], "agv");
    // Channels are advertised as their first message appears.
    let scan = loop {
        let m = next_json(&mut socket);
        assert_eq!(m["op"], "advertise", "{m}");
        if let Some(c) = m["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["topic"] == "/scan")
        {
            break c.clone();
        }
    };
    assert_eq!(scan["encoding"], "json");
    assert_eq!(scan["schemaName"], "foxglove.LaserScan");
    assert_eq!(scan["schemaEncoding"], "jsonschema");
    let schema: serde_json::Value = serde_json::from_str(scan["schema"].as_str().unwrap()).unwrap();
    // Foxglove's own schema, as vendored, and every scan valid against it.
    let official: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/launch/record/foxglove/schemas/foxglove.LaserScan.json"
        ))
        .unwrap(),
    )
    .unwrap();
    assert_eq!(schema, official);
    let validator = jsonschema::validator_for(&official).unwrap();

    let subscribe = serde_json::json!({"op": "subscribe",
        "subscriptions": [{"id": 7, "channelId": scan["id"]}]});
    socket.send(Message::text(subscribe.to_string())).unwrap();
    let mut scans = 0;
    let mut last_stamp = 0u64;
    while scans < 5 {
        let Message::Binary(frame) = socket.read().unwrap() else {
            continue;
        };
        assert_eq!(frame[0], 1, "message data");
        assert_eq!(u32::from_le_bytes(frame[1..5].try_into().unwrap()), 7);
        let stamp = u64::from_le_bytes(frame[5..13].try_into().unwrap());
        assert!(stamp > last_stamp, "receive times increase");
        last_stamp = stamp;
        let message: serde_json::Value = serde_json::from_slice(&frame[13..]).unwrap();
        let errors: Vec<String> = validator
            .iter_errors(&message)
            .map(|e| e.to_string())
            .collect();
        assert!(errors.is_empty(), "{errors:?}");
        assert_eq!(message["frame_id"], "laser");
        assert!(!message["ranges"].as_array().unwrap().is_empty());
        scans += 1;
    }
    let _ = socket.close(None);
}

/// Reads binary frames on channel subscription `id` for `span`; returns
/// how late each arrived: now (CLOCK_MONOTONIC) minus the frame's stamp,
/// which is the viewer's wall clock when it took the sample.
fn lateness(socket: &mut WebSocket<TcpStream>, span: Duration) -> Vec<Duration> {
    let end = Instant::now() + span;
    let mut out = Vec::new();
    while Instant::now() < end {
        let Message::Binary(frame) = socket.read().unwrap() else {
            continue;
        };
        if frame[0] != 1 {
            continue;
        }
        let stamp = u64::from_le_bytes(frame[5..13].try_into().unwrap());
        let now = agv_shared::clock::MonotonicClock::now_ns();
        out.push(Duration::from_nanos(now.saturating_sub(stamp)));
    }
    out
}

/// Connects, waits for the /scan advert and subscribes to it as `id`.
fn subscribed_to_scans(port: u16, id: u32) -> WebSocket<TcpStream> {
    let mut socket = connect(port);
    let info = next_json(&mut socket);
    assert_eq!(info["op"], "serverInfo", "{info}");
    let scan = loop {
        let m = next_json(&mut socket);
        if let Some(c) = m["channels"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|c| c["topic"] == "/scan")
        {
            break c.clone();
        }
    };
    let subscribe = serde_json::json!({"op": "subscribe",
        "subscriptions": [{"id": id, "channelId": scan["id"]}]});
    socket.send(Message::text(subscribe.to_string())).unwrap();
    socket
}

#[test]
fn a_client_that_never_handshakes_delays_no_other_client() {
    use std::io::Write as _;
    let mut d = TestDomain::new("live-silent");
    let port = free_port();
    let listen = format!("127.0.0.1:{port}");
    d.spawn(&["run", "scan-pattern", "--rate-hz", "25"]);
    d.spawn(&["view", "--listen", &listen, "--topics", "scan/front"]);
    let mut first = subscribed_to_scans(port, 1);
    // The first viewer reads on its own thread throughout: while the
    // others connect, and while the second viewer reads.
    let reading = std::thread::spawn(move || {
        let late = lateness(&mut first, Duration::from_secs(6));
        (first, late)
    });
    // Connections that never finish their handshake: one silent, one
    // with half a request.
    let silent = TcpStream::connect(("127.0.0.1", port)).unwrap();
    let mut half = TcpStream::connect(("127.0.0.1", port)).unwrap();
    half.write_all(b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\n")
        .unwrap();
    // ... and eight that trickle a byte of their request every 0.5 s,
    // enough to hold every handshake slot if each read had its own
    // timeout instead of one deadline.
    let trickling: Vec<_> = (0..8)
        .map(|_| {
            std::thread::spawn(move || {
                let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
                let request = b"GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Pad: aaaaaaaaaaaaaaaaaaaa";
                let started = Instant::now();
                for byte in request {
                    if s.write_all(&[*byte]).is_err() {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(500));
                }
                started.elapsed()
            })
        })
        .collect();
    std::thread::sleep(Duration::from_millis(200));
    // A second real client still connects: at once past the silent
    // ones, within the deadline past the trickling ones.
    let started = Instant::now();
    let mut second = subscribed_to_scans(port, 2);
    let connected_in = started.elapsed();
    // ... and both get every scan promptly while the silent ones wait
    // (each read on its own thread, as two viewers would).
    let second_late = lateness(&mut second, Duration::from_secs(3));
    let (mut first, first_late) = reading.join().unwrap();
    let worst = first_late
        .iter()
        .chain(&second_late)
        .max()
        .copied()
        .unwrap();
    eprintln!(
        "second client connected in {connected_in:?}; {} + {} scans, the latest {worst:?} after it was taken",
        first_late.len(),
        second_late.len()
    );
    assert!(connected_in < Duration::from_secs(3), "{connected_in:?}");
    for t in trickling {
        let held = t.join().unwrap();
        // Cut off at the 2 s deadline (a write fails once the server has
        // closed; the request would take 20 s).
        assert!(
            held < Duration::from_secs(6),
            "a trickling client held on {held:?}"
        );
    }
    assert!(first_late.len() >= 120 && second_late.len() >= 60);
    assert!(worst < Duration::from_millis(100), "{worst:?}");
    drop((silent, half));
    let _ = first.close(None);
    let _ = second.close(None);
}

#[test]
fn on_simulated_time_the_view_stamps_on_it_and_offers_the_time() {
    let mut d = TestDomain::new("live-simtime");
    let port = free_port();
    let listen = format!("127.0.0.1:{port}");
    d.spawn(&["run", "sim-clock", "--time-scale", "4"]);
    d.wait_for_presence("clock", 1, 0);
    d.spawn(&["--clock", "sim", "run", "scan-pattern", "--rate-hz", "25"]);
    d.spawn(&["view", "--listen", &listen, "--topics", "scan/front"]);
    let mut socket = connect(port);
    let info = next_json(&mut socket);
    assert_eq!(info["capabilities"], serde_json::json!(["time"]), "{info}");
    // A time message (op 2) on the simulated clock: far from the host's
    // monotonic clock, which has run since boot.
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        assert!(Instant::now() < deadline, "no time message");
        let Message::Binary(frame) = socket.read().unwrap() else {
            continue;
        };
        if frame[0] == 2 {
            let time = u64::from_le_bytes(frame[1..9].try_into().unwrap());
            let monotonic = agv_shared::clock::MonotonicClock::now_ns();
            eprintln!("time {time} ns, host monotonic {monotonic} ns");
            assert!(time > 0 && time < 120_000_000_000, "{time}");
            // Not the host's clock, which ran through this test's build.
            assert!(
                time + 60_000_000_000 < monotonic,
                "{time} against {monotonic}"
            );
            break;
        }
    }
    let _ = socket.close(None);
}
