//! The vehicle taking its work from a master control (issue #16): the
//! whole system launched with `--broker`, a real mosquitto on this test's
//! own port, and the test's master control sending VDA 5050 2.1.0 orders
//! and instant actions. Every message the vehicle sends is checked against
//! the official schema of its topic.
//!
//! The hall (`fleet-hall`): the vehicle starts at (0, 0); a box stands at
//! (5, 2), in the way of the edge from (2, 2) to (8, 2).
use crate::faults::Mission;
use crate::util::mqtt::{Broker, Master, action_status, error_types, node, order, position};
use agv_shared::msg::FusedPose;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use serde_json::{Value, json};
use std::time::{Duration, Instant};

const MAKER: &str = "agv-rs";
const SERIAL: &str = "AGV-7";
/// A node's deviation in these orders, m ...
const DEVIATION: f64 = 0.3;
/// ... and what the state may show beyond it: the pose travels from the
/// planner's decision through `route/progress` to the fleet service's
/// state, some 40 ms (0.05 m at 5x and 0.25 m/s); 0.2 m allows 160 ms of
/// a loaded machine's stalls.
const REPORT_SLACK: f64 = 0.2;

fn launch(name: &str, broker: &Broker) -> Mission {
    let url = broker.url();
    Mission::start_with(
        name,
        "fleet-hall",
        |t| t,
        &[
            "--broker",
            &url,
            "--manufacturer",
            MAKER,
            "--serial-number",
            SERIAL,
        ],
    )
}

fn dist(p: (f64, f64), x: f64, y: f64) -> f64 {
    (p.0 - x).hypot(p.1 - y)
}

fn last_node(state: &Value) -> &str {
    state["lastNodeId"].as_str().unwrap_or("")
}

/// Waits for a state showing the vehicle standing where it can be
/// ordered from.
fn ready(master: &mut Master) -> (usize, (f64, f64)) {
    let (i, s) = master.state(0, "a localised, standing vehicle", |s| {
        s["agvPosition"]["positionInitialized"] == true && s["driving"] == false
    });
    (i, position(&s).unwrap())
}

/// Sends a bad order and checks it is refused with `error_type`, the
/// vehicle standing where it was.
fn refused(
    master: &mut Master,
    at: (f64, f64),
    what: &str,
    (error_type, says): (&str, &str),
    held: &str,
    send: impl FnOnce(&mut Master),
) {
    let from = master.mark();
    send(master);
    // Earlier refusals stay in the state until an order is accepted: this
    // one is told by its description.
    let this_one = |e: &Value| {
        e["errorType"] == error_type
            && e["errorDescription"]
                .as_str()
                .is_some_and(|d| d.contains(says))
    };
    let (_, s) = master.state(from, what, |s| {
        s["errors"]
            .as_array()
            .is_some_and(|a| a.iter().any(this_one))
    });
    assert_eq!(s["orderId"], held, "{what}: not taken over: {s}");
    assert!(
        s["nodeStates"].as_array().unwrap().is_empty(),
        "{what}: {s}"
    );
    let errors = s["errors"].as_array().unwrap();
    let e = errors.iter().find(|e| this_one(e)).unwrap();
    assert_eq!(e["errorLevel"], "WARNING", "{what}: {e}");
    assert!(
        !e["errorReferences"].as_array().unwrap().is_empty(),
        "{what}: references: {e}"
    );
    eprintln!("{what}: {error_type}: {}", e["errorDescription"]);
    // The vehicle does not move.
    std::thread::sleep(Duration::from_millis(600));
    let (_, later) = master.next_visualization("a later position");
    let p = position(&later).unwrap();
    assert!(
        dist(p, at.0, at.1) < 0.05,
        "{what}: the vehicle moved: {at:?} -> {p:?}"
    );
    let speed = later["velocity"]["vx"].as_f64().unwrap();
    assert!(speed.abs() < 0.02, "{what}: moving at {speed} m/s");
}

#[test]
fn orders_drive_the_base_stitch_updates_wait_pause_and_cancel() {
    let broker = Broker::start("orders");
    let m = launch("fleet-orders", &broker);
    let mut master = Master::connect(broker.port, MAKER, SERIAL);
    master.wait_for("connection", 0, "ONLINE", Duration::from_secs(60), |c| {
        c["connectionState"] == "ONLINE"
    });
    master.wait_for(
        "factsheet",
        0,
        "the factsheet at connect",
        Duration::from_secs(10),
        |_| true,
    );
    let (_, start) = ready(&mut master);
    assert!(
        dist(start, 0.0, 0.0) < 0.1,
        "starts at the scenario's start: {start:?}"
    );

    // Each rejection leaves the vehicle where it is, the reason in state.
    refused(
        &mut master,
        start,
        "another vehicle's order",
        ("validationError", "AGV-8"),
        "",
        |m| {
            let mut o = order(
                "x1",
                0,
                vec![node("a", 0, 0.0, 0.0, true), node("b", 2, 2.0, 0.0, true)],
            );
            o["serialNumber"] = json!("AGV-8");
            let header = m.header();
            for (k, v) in header.as_object().unwrap() {
                if k != "serialNumber" {
                    o[k] = v.clone();
                }
            }
            m.order_bytes(&serde_json::to_vec(&o).unwrap());
        },
    );
    refused(
        &mut master,
        start,
        "sequence ids 0, 4",
        ("validationError", "sequenceId 4 where 2"),
        "",
        |m| {
            m.order(order(
                "x2",
                0,
                vec![node("a", 0, 0.0, 0.0, true), node("b", 4, 2.0, 0.0, true)],
            ));
        },
    );
    refused(
        &mut master,
        start,
        "not JSON",
        ("validationError", "not a valid VDA 5050"),
        "",
        |m| m.order_bytes(b"{\"orderId\": "),
    );
    refused(
        &mut master,
        start,
        "a first node 4 m away",
        ("orderError", "4.00 m from the first node"),
        "",
        |m| {
            m.order(order(
                "x3",
                0,
                vec![node("a", 0, 4.0, 0.0, true), node("b", 2, 6.0, 0.0, true)],
            ));
        },
    );
    refused(
        &mut master,
        start,
        "an action it cannot do",
        ("orderError", "\"pick\" is not supported"),
        "",
        |m| {
            let mut b = node("b", 2, 2.0, 0.0, true);
            b["actions"] =
                json!([{"actionType": "pick", "actionId": "pick-1", "blockingType": "HARD"}]);
            m.order(order("x4", 0, vec![node("a", 0, 0.0, 0.0, true), b]));
        },
    );

    // An order with a horizon: driven to its base end and held there.
    let from = master.mark();
    master.order(order(
        "o1",
        0,
        vec![
            node("a", 0, 0.0, 0.0, true),
            node("b", 2, 2.0, 2.0, true),
            node("c", 4, 8.0, 2.0, true),
            node("d", 6, 8.0, -2.0, false),
        ],
    ));
    let (i, s) = master.state(from, "o1 accepted", |s| s["orderId"] == "o1");
    assert!(
        error_types(&s).is_empty(),
        "an accepted order clears the warnings: {s}"
    );
    let mut passed = Vec::new();
    let (_, s) = master.state(i, "o1's base end c reached, standing", |s| {
        if let (Some(p), id) = (position(s), last_node(s))
            && passed.last().map(|(n, _)| n != id).unwrap_or(true)
        {
            passed.push((id.to_owned(), p));
        }
        last_node(s) == "c" && s["driving"] == false
    });
    let nodes = [("a", 0.0, 0.0), ("b", 2.0, 2.0), ("c", 8.0, 2.0)];
    for (id, p) in &passed {
        let (_, x, y) = nodes.iter().find(|(n, ..)| n == id).unwrap();
        let off = dist(*p, *x, *y);
        eprintln!("passed {id} at {p:?}, {off:.3} m from it");
        assert!(
            off <= DEVIATION + REPORT_SLACK,
            "{id} passed {off:.3} m away"
        );
    }
    assert_eq!(
        passed.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        ["a", "b", "c"]
    );
    let horizon: Vec<(&str, bool)> = s["nodeStates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            (
                n["nodeId"].as_str().unwrap(),
                n["released"].as_bool().unwrap(),
            )
        })
        .collect();
    assert_eq!(horizon, [("d", false)], "the horizon stays announced: {s}");
    let held = position(&s).unwrap();
    // Held at the decision point: never into the horizon.
    std::thread::sleep(Duration::from_secs(3));
    let (i, s) = master.next_visualization("still held");
    assert!(dist(position(&s).unwrap(), held.0, held.1) < 0.05, "{s}");
    assert!(dist(held, 8.0, 2.0) <= DEVIATION, "held at c: {held:?}");

    // The update releases the rest (a wait at d), stitched at c.
    let mut d = node("d", 6, 8.0, -2.0, true);
    d["actions"] = json!([{"actionType": "wait", "actionId": "wait-d", "blockingType": "HARD",
        "actionParameters": [{"key": "duration", "value": 3.0}]}]);
    master.order(order(
        "o1",
        1,
        vec![
            node("c", 4, 8.0, 2.0, true),
            d,
            node("e", 8, 4.0, -2.0, true),
        ],
    ));
    let (_, s) = master.state(i, "the wait at d running", |s| {
        action_status(s, "wait-d").as_deref() == Some("RUNNING")
    });
    assert_eq!(last_node(&s), "d");
    assert_eq!(s["driving"], false, "waiting stands still: {s}");
    assert!(
        dist(position(&s).unwrap(), 8.0, -2.0) <= DEVIATION + REPORT_SLACK,
        "{s}"
    );
    let (_, s) = master.state(i, "o1 complete at e", |s| {
        last_node(s) == "e"
            && s["driving"] == false
            && s["nodeStates"].as_array().unwrap().is_empty()
    });
    assert_eq!(action_status(&s, "wait-d").as_deref(), Some("FINISHED"));
    assert_eq!(s["orderUpdateId"], 1);
    assert!(dist(position(&s).unwrap(), 4.0, -2.0) <= DEVIATION, "{s}");
    // An update older than the one held: refused, the vehicle stays.
    let at_e = position(&s).unwrap();
    refused(
        &mut master,
        at_e,
        "an older update",
        ("orderUpdateError", "older than the current 1"),
        "o1",
        |m| {
            m.order(order(
                "o1",
                0,
                vec![node("c", 4, 8.0, 2.0, true), node("x", 6, 0.0, 0.0, true)],
            ))
        },
    );
    let i = master.mark();

    // A new order from where the vehicle stands; paused and resumed, then
    // cancelled mid-edge.
    master.order(order(
        "o2",
        0,
        vec![
            node("e", 0, 4.0, -2.0, true),
            node("f", 2, -4.0, -2.0, true),
        ],
    ));
    let (i, _) = master.state(i, "o2 driving", |s| {
        s["orderId"] == "o2" && s["driving"] == true
    });
    std::thread::sleep(Duration::from_secs(1));
    master.instant(&[("startPause", "pause-1")]);
    let (_, s) = master.state(i, "paused, standing", |s| {
        s["paused"] == true && action_status(s, "pause-1").as_deref() == Some("FINISHED")
    });
    assert_eq!(s["driving"], false, "{s}");
    let paused_at = position(&s).unwrap();
    std::thread::sleep(Duration::from_secs(2));
    let (i, s) = master.next_visualization("still paused");
    assert!(
        dist(position(&s).unwrap(), paused_at.0, paused_at.1) < 0.05,
        "a pause holds: {s}"
    );
    master.instant(&[("stopPause", "resume-1")]);
    let (i, _) = master.state(i, "driving again", |s| {
        s["paused"] == false && s["driving"] == true
    });
    std::thread::sleep(Duration::from_secs(1));
    master.instant(&[("cancelOrder", "cancel-1")]);
    let (_, s) = master.state(i, "cancelled, standing", |s| {
        action_status(s, "cancel-1").as_deref() == Some("FINISHED")
    });
    assert_eq!(s["orderId"], "o2", "the orderId is kept: {s}");
    assert!(s["nodeStates"].as_array().unwrap().is_empty(), "{s}");
    assert!(s["edgeStates"].as_array().unwrap().is_empty(), "{s}");
    assert_eq!(s["driving"], false);
    let cancelled_at = position(&s).unwrap();
    assert!(
        cancelled_at.0 > -3.5 && cancelled_at.0 < 3.5,
        "mid-edge: {cancelled_at:?}"
    );
    std::thread::sleep(Duration::from_secs(2));
    let (i, s) = master.next_visualization("still standing");
    assert!(
        dist(position(&s).unwrap(), cancelled_at.0, cancelled_at.1) < 0.05,
        "{s}"
    );

    // Nothing left to cancel; the factsheet on request.
    master.instant(&[("cancelOrder", "cancel-2"), ("factsheetRequest", "facts-1")]);
    let (_, s) = master.state(i, "cancel-2 failed", |s| {
        action_status(s, "cancel-2").as_deref() == Some("FAILED")
    });
    assert!(
        error_types(&s).iter().any(|e| e == "noOrderToCancel"),
        "{s}"
    );
    let (_, s) = master.state(i, "factsheetRequest finished", |s| {
        action_status(s, "facts-1").as_deref() == Some("FINISHED")
    });
    drop(s);
    let at = master.mark();
    master.wait_for(
        "factsheet",
        i.min(at),
        "the factsheet on request",
        Duration::from_secs(10),
        |f| {
            f["protocolFeatures"]["agvActions"]
                .as_array()
                .is_some_and(|a| !a.is_empty())
        },
    );

    master.assert_all_valid(&["state", "visualization", "connection", "factsheet"]);
    // SAFETY: kill(2) on the launcher, this test's child.
    assert_eq!(unsafe { libc::kill(m.launcher as i32, libc::SIGINT) }, 0);
    let (code, report) = m.finish();
    assert_eq!(
        code,
        Some(0),
        "a run under a master control ends on SIGINT, cleanly"
    );
    let report = report.expect("the world's report");
    assert!(!report.collided, "{}", report.summary());
    eprintln!("{}", report.summary());
}

/// The newest true x, y.
fn true_xy(truth: &Subscriber<FusedPose>, last: &mut Option<(f64, f64)>) -> Option<(f64, f64)> {
    truth.drain(|p| *last = Some((p.x_m, p.y_m))).unwrap();
    *last
}

/// How far the vehicle truly drives within `wall` from now.
fn travel_within(m: &mut Mission, truth: &Subscriber<FusedPose>, wall: Duration) -> f64 {
    let mut last = None;
    let mut total = 0.0;
    let mut prev: Option<(f64, f64)> = None;
    let end = Instant::now() + wall;
    while Instant::now() < end {
        m.poll();
        if let Some(p) = true_xy(truth, &mut last) {
            if let Some(q) = prev {
                total += dist(p, q.0, q.1);
            }
            prev = Some(p);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    total
}

#[test]
fn the_order_outlives_the_fleet_service_and_the_broker() {
    let mut broker = Broker::start("faults");
    let mut m = launch("fleet-faults", &broker);
    let truth = Subscriber::polling(&m.node, &topics::POSE_TRUE).unwrap();
    let mut master = Master::connect(broker.port, MAKER, SERIAL);
    ready(&mut master);
    let long = |id: &str| {
        order(
            id,
            0,
            vec![
                node("a", 0, 0.0, 0.0, true),
                node("b", 2, 0.0, 5.0, true),
                node("c", 4, -6.0, 5.0, true),
                node("d", 6, -6.0, -5.0, true),
                node("e", 8, 0.0, -5.0, true),
            ],
        )
    };
    master.order(long("k1"));
    let (i, _) = master.state(0, "k1 driving", |s| {
        s["orderId"] == "k1" && s["driving"] == true
    });

    // SIGKILL: the broker says CONNECTIONBROKEN (the last will); the
    // vehicle drives on; the restarted service says ONLINE and reports
    // the same order, further along.
    let pid = m.pid("fleet");
    let killed = Instant::now();
    // SAFETY: kill(2) on the launcher's child, which the launcher reaps.
    assert_eq!(unsafe { libc::kill(pid as i32, libc::SIGKILL) }, 0);
    let (j, _) = master.wait_for(
        "connection",
        i,
        "CONNECTIONBROKEN",
        Duration::from_secs(15),
        |c| c["connectionState"] == "CONNECTIONBROKEN",
    );
    eprintln!("CONNECTIONBROKEN {:?} after the SIGKILL", killed.elapsed());
    let (_, s) = master.state(j, "the restarted service's state", |_| true);
    master.wait_for(
        "connection",
        j,
        "ONLINE again",
        Duration::from_secs(30),
        |c| c["connectionState"] == "ONLINE",
    );
    eprintln!("ONLINE again {:?} after the SIGKILL", killed.elapsed());
    assert_eq!(s["orderId"], "k1", "the order survives the service: {s}");
    let (j, s) = master.state(j, "k1 goes on", |s| {
        s["driving"] == true || last_node(s) == "e"
    });
    assert_eq!(s["orderId"], "k1");
    let moved = travel_within(&mut m, &truth, Duration::from_secs(2));
    assert!(
        moved > 0.5 || last_node(&s) == "e",
        "still driving the base: {moved:.2} m in 2 s"
    );

    // The broker killed mid-order: the vehicle drives on; the broker back
    // on its port: state flows again, the order further along.
    let (j, before) = master.state(j, "a state before the broker dies", |_| true);
    broker.kill();
    let moved = travel_within(&mut m, &truth, Duration::from_secs(3));
    eprintln!("drove {moved:.2} m while the broker was away");
    assert!(
        moved > 0.5 || last_node(&before) == "e",
        "the vehicle drives its base without a broker"
    );
    broker.restart();
    let restarted = master.mark();
    let (j, after) = master.state(j, "state again after the broker's restart", |s| {
        s["headerId"].as_u64() > before["headerId"].as_u64()
    });
    assert_eq!(after["orderId"], "k1", "{after}");
    // The vehicle listens again, not only reports: a pause and a resume
    // sent after the broker's restart are done. (Sent once it says ONLINE:
    // it subscribes before it says so, and a QoS 0 message to a topic
    // nobody subscribes yet is lost, by MQTT's design.)
    master.wait_for(
        "connection",
        restarted,
        "ONLINE after the broker's restart",
        Duration::from_secs(30),
        |c| c["connectionState"] == "ONLINE",
    );
    master.instant(&[("startPause", "pause-after-restart")]);
    let (j, _) = master.state(j, "paused after the broker's restart", |s| {
        s["paused"] == true
            && action_status(s, "pause-after-restart").as_deref() == Some("FINISHED")
    });
    master.instant(&[("stopPause", "resume-after-restart")]);
    let (j, _) = master.state(j, "resumed", |s| s["paused"] == false);
    let (j, done) = master.state(j, "k1 completed", |s| {
        last_node(s) == "e" && s["driving"] == false
    });
    assert!(done["nodeStates"].as_array().unwrap().is_empty(), "{done}");
    assert!(
        dist(position(&done).unwrap(), 0.0, -5.0) <= DEVIATION,
        "{done}"
    );

    // SIGTERM: OFFLINE, said by the service itself before it disconnects.
    m.poll();
    let pid = m.pid("fleet");
    // SAFETY: as above.
    assert_eq!(unsafe { libc::kill(pid as i32, libc::SIGTERM) }, 0);
    master.wait_for("connection", j, "OFFLINE", Duration::from_secs(15), |c| {
        c["connectionState"] == "OFFLINE"
    });

    master.assert_all_valid(&["state", "visualization", "connection"]);
    drop(truth);
    // SAFETY: kill(2) on the launcher, this test's child.
    assert_eq!(unsafe { libc::kill(m.launcher as i32, libc::SIGINT) }, 0);
    let (code, report) = m.finish();
    assert_eq!(code, Some(0));
    assert!(!report.expect("report").collided);
}
