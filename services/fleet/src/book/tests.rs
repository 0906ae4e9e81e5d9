use super::*;
use crate::vda::{ActionParameter, BlockingType, Header as VdaHeader, NodePosition};

fn settings() -> Settings {
    Settings {
        manufacturer: "agv-rs".into(),
        serial_number: "AGV-1".into(),
        default_deviation_m: 0.25,
        map_id: "world".into(),
    }
}

fn header() -> VdaHeader {
    VdaHeader::new(1, "2026-12-15T12:00:00.00Z", "agv-rs", "AGV-1")
}

fn node(id: &str, seq: u64, x: f64, y: f64, released: bool) -> Node {
    Node {
        node_id: id.into(),
        sequence_id: seq,
        node_description: None,
        released,
        node_position: Some(NodePosition {
            x,
            y,
            theta: None,
            allowed_deviation_xy: Some(0.3),
            allowed_deviation_theta: None,
            map_id: "world".into(),
            map_description: None,
        }),
        actions: Vec::new(),
    }
}

fn edge(from: &Node, to: &Node) -> Edge {
    Edge {
        edge_id: format!("{}-{}", from.node_id, to.node_id),
        sequence_id: from.sequence_id + 1,
        edge_description: None,
        released: to.released,
        start_node_id: from.node_id.clone(),
        end_node_id: to.node_id.clone(),
        max_speed: None,
        max_height: None,
        min_height: None,
        orientation: None,
        orientation_type: None,
        direction: None,
        rotation_allowed: None,
        max_rotation_speed: None,
        length: None,
        trajectory: None,
        corridor: None,
        actions: Vec::new(),
    }
}

fn order(id: &str, update: u64, nodes: Vec<Node>) -> Order {
    let edges = nodes.windows(2).map(|w| edge(&w[0], &w[1])).collect();
    Order {
        header: header(),
        order_id: id.into(),
        order_update_id: update,
        zone_set_id: None,
        nodes,
        edges,
    }
}

/// a(0,0) - b(5,0) - c(5,5) released, d(0,5) horizon.
fn with_horizon() -> Order {
    order(
        "o1",
        0,
        vec![
            node("a", 0, 0.0, 0.0, true),
            node("b", 2, 5.0, 0.0, true),
            node("c", 4, 5.0, 5.0, true),
            node("d", 6, 0.0, 5.0, false),
        ],
    )
}

const AT_A: Vehicle = Vehicle {
    position: Some([0.1, 0.0]),
    standing: true,
};

fn progress(book: &Book, passed: u32, target: u32, status: RouteStatus) -> RouteProgress {
    RouteProgress {
        route_id: book.route_id(),
        order_tag: book.route(0).order_tag,
        passed_sequence_id: passed,
        target_sequence_id: target,
        status: status.into(),
        ..RouteProgress::default()
    }
}

fn error_types(book: &Book) -> Vec<String> {
    book.errors().into_iter().map(|e| e.error_type).collect()
}

#[test]
fn an_order_is_driven_as_its_base_and_never_into_the_horizon() {
    let mut book = Book::new(settings(), 1);
    let fx = book.on_order(with_horizon(), &AT_A);
    assert!(fx.route && fx.state, "{fx:?}");
    assert!(book.errors().is_empty(), "{:?}", book.errors());
    let route = book.route(7);
    let seqs: Vec<u32> = route.nodes().iter().map(|n| n.sequence_id).collect();
    assert_eq!(seqs, [2, 4], "the base after the first node, no horizon");
    assert_eq!((route.passed_sequence_id, route.route_id), (0, 1));
    assert_eq!(book.last_node(), ("a", 0));
    let states: Vec<(String, bool)> = book
        .node_states()
        .into_iter()
        .map(|n| (n.node_id, n.released))
        .collect();
    assert_eq!(
        states,
        [("b".into(), true), ("c".into(), true), ("d".into(), false)]
    );
    assert_eq!(book.edge_states().len(), 3);
    // The planner passes b, then stops at c, the base end.
    assert!(book.on_progress(&progress(&book, 2, 4, RouteStatus::Driving)));
    assert_eq!(book.last_node(), ("b", 2));
    assert!(book.on_progress(&progress(&book, 4, 4, RouteStatus::Done)));
    assert_eq!(book.last_node(), ("c", 4));
    assert_eq!(
        book.node_states().len(),
        1,
        "the horizon node is still announced"
    );
    assert!(book.executing(), "waiting for the horizon's release");
}

#[test]
fn an_update_releases_the_horizon_stitched_at_the_base_end() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    book.on_progress(&progress(&book, 2, 4, RouteStatus::Driving));
    let update = order(
        "o1",
        1,
        vec![
            node("c", 4, 5.0, 5.0, true),
            node("d", 6, 0.0, 5.0, true),
            node("e", 8, 0.0, 9.0, true),
        ],
    );
    let fx = book.on_order(update, &Vehicle::default());
    assert!(fx.route, "{:?}", book.errors());
    assert_eq!(book.order_update_id(), 1);
    let seqs: Vec<u32> = book
        .route(0)
        .nodes()
        .iter()
        .map(|n| n.sequence_id)
        .collect();
    assert_eq!(seqs, [4, 6, 8]);
    // The same update again is ignored, silently.
    let again = book.clone();
    let fx = book.on_order(
        order(
            "o1",
            1,
            vec![node("c", 4, 5.0, 5.0, true), node("d", 6, 0.0, 5.0, true)],
        ),
        &Vehicle::default(),
    );
    assert_eq!(fx, Effects::default());
    assert_eq!(book, again);
}

#[test]
fn updates_that_do_not_continue_the_base_are_refused() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    let before = book.route(0);
    // Starts at b, not at the base end c.
    let wrong_start = order(
        "o1",
        1,
        vec![node("b", 2, 5.0, 0.0, true), node("x", 4, 9.0, 0.0, true)],
    );
    assert!(!book.on_order(wrong_start, &AT_A).route);
    assert_eq!(error_types(&book), ["orderUpdateError"]);
    assert_eq!(book.route(0), before, "the order goes on unchanged");
    // An update older than the current one.
    let mut book = Book::new(settings(), 1);
    book.on_order(order("o1", 5, with_horizon().nodes), &AT_A);
    assert!(
        !book
            .on_order(order("o1", 4, with_horizon().nodes), &AT_A)
            .route
    );
    assert_eq!(error_types(&book), ["orderUpdateError"]);
    assert_eq!(book.order_update_id(), 5);
}

#[test]
fn a_new_order_needs_the_vehicle_at_its_first_node() {
    let mut book = Book::new(settings(), 1);
    let far = Vehicle {
        position: Some([3.0, 0.0]),
        standing: true,
    };
    assert!(!book.on_order(with_horizon(), &far).route);
    let e = &book.errors()[0];
    assert_eq!(e.error_type, "orderError");
    assert!(
        e.error_description
            .as_deref()
            .unwrap_or("")
            .contains("3.00 m"),
        "{e:?}"
    );
    assert!(
        !book.on_order(with_horizon(), &Vehicle::default()).route,
        "no pose"
    );
    assert_eq!(book.route_id(), 0, "nothing was handed to the planner");
    // Accepting an order clears the warnings.
    assert!(book.on_order(with_horizon(), &AT_A).route);
    assert!(book.errors().is_empty());
}

#[test]
fn a_new_order_while_one_runs_must_start_at_its_base_end() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    let elsewhere = order(
        "o2",
        0,
        vec![node("a", 0, 0.0, 0.0, true), node("z", 2, 1.0, 1.0, true)],
    );
    assert!(!book.on_order(elsewhere, &AT_A).route);
    assert_eq!(error_types(&book), ["orderError"]);
    assert_eq!(book.order_id(), "o1");
    book.on_progress(&progress(&book, 4, 4, RouteStatus::Done));
    let from_end = order(
        "o2",
        0,
        vec![node("c", 0, 5.0, 5.0, true), node("z", 2, 9.0, 9.0, true)],
    );
    assert!(book.on_order(from_end, &AT_A).route);
    assert_eq!(book.order_id(), "o2");
}

#[test]
fn malformed_orders_are_validation_errors_naming_the_fault() {
    let cases: Vec<(Order, &str)> = vec![
        (order("o", 0, vec![]), "no nodes"),
        (
            order(
                "o",
                0,
                vec![node("a", 0, 0.0, 0.0, true), node("b", 4, 1.0, 0.0, true)],
            ),
            "sequenceId 4 where 2",
        ),
        (
            order(
                "o",
                0,
                vec![node("a", 1, 0.0, 0.0, true), node("b", 3, 1.0, 0.0, true)],
            ),
            "even",
        ),
        (
            order(
                "o",
                0,
                vec![
                    node("a", 0, 0.0, 0.0, true),
                    node("b", 2, 1.0, 0.0, false),
                    node("c", 4, 2.0, 0.0, true),
                ],
            ),
            "prefix",
        ),
        (
            order(
                "o",
                0,
                vec![
                    node("a", 0, 0.0, 0.0, true),
                    node("b", 2, f64::NAN, 0.0, true),
                ],
            ),
            "finite",
        ),
        (
            order(
                "o",
                0,
                vec![node("a", 0, 0.0, 0.0, true), node("b", 2, 1e300, 0.0, true)],
            ),
            "finite",
        ),
        (
            order("", 0, vec![node("a", 0, 0.0, 0.0, true)]),
            "orderId is empty",
        ),
    ];
    for (o, needle) in cases {
        let mut book = Book::new(settings(), 1);
        assert!(!book.on_order(o, &AT_A).route, "{needle}");
        let e = &book.errors()[0];
        assert_eq!(e.error_type, "validationError", "{needle}: {e:?}");
        let text = e.error_description.clone().unwrap_or_default();
        assert!(text.contains(needle), "{needle}: {text}");
    }
    let mut o = with_horizon();
    o.edges[1].start_node_id = "a".into();
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    assert_eq!(error_types(&book), ["validationError"]);
    let mut book = Book::new(settings(), 1);
    book.on_order_bytes(br#"{"orderId": "o"}"#, &AT_A);
    book.on_order_bytes(b"\xff not json", &AT_A);
    assert_eq!(error_types(&book), ["validationError", "validationError"]);
    assert_eq!(book.route_id(), 0);
}

#[test]
fn orders_for_another_vehicle_are_refused() {
    let mut book = Book::new(settings(), 1);
    let mut o = with_horizon();
    o.header.serial_number = "AGV-2".into();
    assert!(!book.on_order(o, &AT_A).route);
    let e = &book.errors()[0];
    assert_eq!(e.error_type, "validationError");
    assert!(format!("{e:?}").contains("AGV-2"), "{e:?}");
}

fn wait(id: &str, duration: serde_json::Value) -> Action {
    Action {
        action_type: "wait".into(),
        action_id: id.into(),
        action_description: None,
        blocking_type: BlockingType::Hard,
        action_parameters: Some(vec![ActionParameter {
            key: "duration".into(),
            value: duration,
        }]),
    }
}

#[test]
fn unsupported_actions_and_fields_are_order_errors() {
    let mut o = with_horizon();
    o.nodes[1].actions.push(Action {
        action_type: "pick".into(),
        ..wait("p1", 1.into())
    });
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    let e = &book.errors()[0];
    assert_eq!(e.error_type, "orderError");
    assert!(
        format!("{e:?}").contains("p1"),
        "the action is referenced: {e:?}"
    );
    for bad in [
        serde_json::json!(-1),
        serde_json::json!("x"),
        serde_json::json!(1e9),
    ] {
        let mut o = with_horizon();
        o.nodes[1].actions.push(wait("w", bad));
        let mut book = Book::new(settings(), 1);
        assert!(!book.on_order(o, &AT_A).route);
        assert_eq!(error_types(&book), ["orderError"]);
    }
    let mut o = with_horizon();
    o.edges[0].trajectory = Some(serde_json::json!({"degree": 1}));
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    assert_eq!(error_types(&book), ["orderError"]);
    let mut o = with_horizon();
    o.edges[0].actions.push(wait("w", 1.into()));
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    assert_eq!(error_types(&book), ["orderError"]);
}

#[test]
fn a_wait_holds_at_its_node_and_finishes_after() {
    let mut o = with_horizon();
    o.nodes[1].actions.push(wait("w1", 2.5.into()));
    o.edges[0].max_speed = Some(0.2);
    let mut book = Book::new(settings(), 1);
    assert!(book.on_order(o, &AT_A).route, "{:?}", book.errors());
    let route = book.route(0);
    assert_eq!(route.nodes()[0].hold_s, 2.5);
    assert_eq!(route.nodes()[0].max_speed_mps, 0.2);
    assert_eq!(route.nodes()[1].max_speed_mps, 0.0, "no limit on b-c");
    let status = |b: &Book| b.action_states()[0].action_status;
    assert_eq!(status(&book), ActionStatus::Waiting);
    book.on_progress(&progress(&book, 2, 2, RouteStatus::Holding));
    assert_eq!(status(&book), ActionStatus::Running);
    book.on_progress(&progress(&book, 2, 4, RouteStatus::Driving));
    assert_eq!(status(&book), ActionStatus::Finished);
}

#[test]
fn an_unreachable_node_is_a_no_route_error() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    book.on_progress(&progress(&book, 0, 2, RouteStatus::Unreachable));
    let e = &book.errors()[0];
    assert_eq!(e.error_type, "noRouteError");
    assert!(format!("{e:?}").contains("\"b\""), "{e:?}");
    // Progress of another route is not this one's.
    let mut stale = progress(&book, 4, 4, RouteStatus::Done);
    stale.order_tag += 5;
    assert!(!book.on_progress(&stale));
    assert_eq!(book.last_node(), ("a", 0));
}

fn instant(actions: &[(&str, &str)]) -> InstantActions {
    InstantActions {
        header: header(),
        actions: actions
            .iter()
            .map(|(kind, id)| Action {
                action_type: (*kind).into(),
                action_id: (*id).into(),
                action_description: None,
                blocking_type: BlockingType::Hard,
                action_parameters: None,
            })
            .collect(),
    }
}

fn status_of(book: &Book, id: &str) -> Option<ActionStatus> {
    book.action_states()
        .into_iter()
        .find(|a| a.action_id == id)
        .map(|a| a.action_status)
}

#[test]
fn pause_holds_the_route_and_finishes_once_standing() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    let driving = Vehicle {
        position: Some([1.0, 0.0]),
        standing: false,
    };
    let id = book.route_id();
    let fx = book.on_instant(instant(&[("startPause", "p1")]), &driving);
    assert!(fx.route && book.paused());
    assert_eq!(book.route(0).paused, 1);
    assert_eq!(
        book.route_id(),
        id,
        "the planner keeps its place on the route"
    );
    assert_eq!(status_of(&book, "p1"), Some(ActionStatus::Running));
    assert!(book.settle(&AT_A));
    assert_eq!(status_of(&book, "p1"), Some(ActionStatus::Finished));
    book.on_instant(instant(&[("stopPause", "p2")]), &AT_A);
    assert!(!book.paused());
    assert_eq!(status_of(&book, "p2"), Some(ActionStatus::Finished));
    // An action id seen before is not done twice.
    let fx = book.on_instant(instant(&[("startPause", "p1")]), &AT_A);
    assert!(!fx.route && !book.paused());
}

#[test]
fn cancel_stops_clears_the_order_and_keeps_its_id() {
    let mut o = with_horizon();
    o.nodes[2].actions.push(wait("w", 1.into()));
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    let driving = Vehicle {
        position: Some([1.0, 0.0]),
        standing: false,
    };
    let fx = book.on_instant(instant(&[("cancelOrder", "c1")]), &driving);
    assert!(fx.route);
    assert_eq!(book.route(0).node_count, 0, "an empty route: stop");
    assert!(book.node_states().is_empty() && book.edge_states().is_empty());
    assert_eq!((book.order_id(), book.order_update_id()), ("o1", 0));
    assert_eq!(status_of(&book, "w"), Some(ActionStatus::Failed));
    assert_eq!(status_of(&book, "c1"), Some(ActionStatus::Running));
    book.settle(&AT_A);
    assert_eq!(status_of(&book, "c1"), Some(ActionStatus::Finished));
    // Nothing left to cancel.
    book.on_instant(instant(&[("cancelOrder", "c2")]), &AT_A);
    assert_eq!(status_of(&book, "c2"), Some(ActionStatus::Failed));
    assert_eq!(error_types(&book), ["noOrderToCancel"]);
}

#[test]
fn unknown_instant_actions_fail_with_an_error() {
    let mut book = Book::new(settings(), 1);
    let fx = book.on_instant(
        instant(&[
            ("liftForks", "l1"),
            ("stateRequest", "s1"),
            ("factsheetRequest", "f1"),
        ]),
        &AT_A,
    );
    assert!(fx.factsheet && fx.state);
    assert_eq!(status_of(&book, "l1"), Some(ActionStatus::Failed));
    assert_eq!(status_of(&book, "s1"), Some(ActionStatus::Finished));
    assert_eq!(status_of(&book, "f1"), Some(ActionStatus::Finished));
    assert_eq!(error_types(&book), ["instantActionError"]);
}

#[test]
fn the_book_survives_a_round_trip_through_json() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    book.on_progress(&progress(&book, 2, 4, RouteStatus::Driving));
    let text = serde_json::to_string(&book).expect("serialise");
    let back: Book = serde_json::from_str(&text).expect("parse");
    assert_eq!(back, book);
}

#[test]
fn a_flood_of_bad_messages_keeps_the_state_bounded() {
    let mut book = Book::new(settings(), 1);
    for i in 0..200 {
        book.on_instant_bytes(format!("{{\"bad\": {i}}}").as_bytes(), &AT_A);
        book.on_order_bytes(format!("[{i}]").as_bytes(), &AT_A);
        book.on_instant(instant(&[("liftForks", &format!("l{i}"))]), &AT_A);
    }
    assert!(book.errors().len() <= 32, "{}", book.errors().len());
    assert!(
        book.action_states().len() <= 32,
        "{}",
        book.action_states().len()
    );
    let many: Vec<(&str, String)> = (0..40).map(|i| ("stateRequest", format!("s{i}"))).collect();
    let many: Vec<(&str, &str)> = many.iter().map(|(k, v)| (*k, v.as_str())).collect();
    book.on_instant(instant(&many), &AT_A);
    assert!(
        book.action_states()
            .iter()
            .all(|a| !a.action_id.starts_with('s')),
        "refused whole"
    );
}

#[test]
fn another_map_another_major_version_and_unkeepable_numbers_are_refused() {
    let mut o = with_horizon();
    o.nodes[2].node_position.as_mut().expect("position").map_id = "hall-2".into();
    let mut book = Book::new(settings(), 1);
    assert!(!book.on_order(o, &AT_A).route);
    assert_eq!(error_types(&book), ["orderError"]);
    let mut o = with_horizon();
    o.header.version = "3.0.0".into();
    let mut book = Book::new(settings(), 1);
    assert!(!book.on_order(o, &AT_A).route);
    assert_eq!(error_types(&book), ["validationError"]);
    for speed in [1e-46, 0.0, -1.0, 1e39, f64::NAN] {
        let mut o = with_horizon();
        o.edges[0].max_speed = Some(speed);
        let mut book = Book::new(settings(), 1);
        assert!(!book.on_order(o, &AT_A).route, "maxSpeed {speed}");
        assert_eq!(error_types(&book), ["validationError"], "maxSpeed {speed}");
    }
    let mut o = with_horizon();
    o.nodes[1]
        .node_position
        .as_mut()
        .expect("position")
        .allowed_deviation_xy = Some(1e39);
    let mut book = Book::new(settings(), 1);
    assert!(!book.on_order(o, &AT_A).route);
}

#[test]
fn a_new_order_is_refused_while_the_base_is_still_being_driven() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    let before = book.route(0);
    // o2 starts at the base end c, but the vehicle is still between a and b.
    let o2 = order(
        "o2",
        0,
        vec![node("c", 0, 5.0, 5.0, true), node("z", 2, 9.0, 9.0, true)],
    );
    assert!(!book.on_order(o2.clone(), &AT_A).route);
    assert_eq!(error_types(&book), ["orderError"]);
    assert_eq!(book.route(0), before, "the base is driven on, not replaced");
    // At the base end (only the horizon left): taken.
    book.on_progress(&progress(&book, 4, 4, RouteStatus::Done));
    assert!(book.on_order(o2, &AT_A).route);
}

#[test]
fn a_cancelled_order_is_not_resumed_by_an_update() {
    let mut book = Book::new(settings(), 1);
    book.on_order(with_horizon(), &AT_A);
    book.on_progress(&progress(&book, 4, 4, RouteStatus::Done));
    book.on_instant(instant(&[("cancelOrder", "c1")]), &AT_A);
    let update = order(
        "o1",
        1,
        vec![node("c", 4, 5.0, 5.0, true), node("d", 6, 0.0, 5.0, true)],
    );
    assert!(!book.on_order(update, &AT_A).route);
    assert_eq!(error_types(&book), ["orderUpdateError"]);
    assert_eq!(book.route(0).node_count, 0);
}

#[test]
fn a_route_the_book_does_not_know_is_stopped_and_reported() {
    // A new book (its file lost) while the planner drives an old route.
    let mut book = Book::new(settings(), 1_000);
    let old = RouteProgress {
        route_id: 900,
        order_tag: 900,
        status: RouteStatus::Driving.into(),
        ..RouteProgress::default()
    };
    assert!(book.on_progress(&old));
    let route = book.route(0);
    assert_eq!(route.node_count, 0, "stop");
    assert!(
        route.route_id > 900,
        "newer than the planner's: {}",
        route.route_id
    );
    assert_eq!(book.errors()[0].error_type, "orderStateLost");
    assert_eq!(book.errors()[0].error_level, ErrorLevel::Fatal);
}

#[test]
fn a_new_book_takes_ids_newer_than_an_older_books() {
    let mut old = Book::new(settings(), 1_000);
    old.on_order(with_horizon(), &AT_A);
    let mut new = Book::new(settings(), 2_000);
    new.on_order(with_horizon(), &AT_A);
    assert!(new.route(0).route_id > old.route(0).route_id);
    assert_ne!(new.route(0).order_tag, old.route(0).order_tag);
}

#[test]
fn a_horizon_wait_does_not_block_a_new_order_at_the_base_end() {
    let mut o = with_horizon();
    o.nodes[3].actions.push(wait("w-horizon", 1.into()));
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    book.on_progress(&progress(&book, 4, 4, RouteStatus::Done));
    let o2 = order(
        "o2",
        0,
        vec![node("c", 0, 5.0, 5.0, true), node("z", 2, 9.0, 9.0, true)],
    );
    assert!(book.on_order(o2, &AT_A).route, "{:?}", book.errors());
    assert!(
        status_of(&book, "w-horizon").is_none(),
        "gone with the horizon"
    );
}

#[test]
fn a_paused_hold_keeps_its_action_running() {
    let mut o = with_horizon();
    o.nodes[1].actions.push(wait("w1", 5.into()));
    let mut book = Book::new(settings(), 1);
    book.on_order(o, &AT_A);
    book.on_progress(&progress(&book, 2, 2, RouteStatus::Holding));
    let mut paused = progress(&book, 2, 2, RouteStatus::Paused);
    paused.hold_left_s = 3.0;
    book.on_progress(&paused);
    assert_eq!(status_of(&book, "w1"), Some(ActionStatus::Running));
}
