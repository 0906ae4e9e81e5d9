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
            let (socket, response) = tungstenite::client::client(request, stream).unwrap();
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
    assert_eq!(schema["title"], "foxglove.LaserScan");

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
        assert_eq!(message["frame_id"], "laser");
        assert!(!message["ranges"].as_array().unwrap().is_empty());
        scans += 1;
    }
    let _ = socket.close(None);
}
