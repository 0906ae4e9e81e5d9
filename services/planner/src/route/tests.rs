use super::*;

const S: u64 = 1_000_000_000;

fn node(seq: u32, x: f64, y: f64) -> RouteNode {
    RouteNode {
        x_m: x,
        y_m: y,
        allowed_deviation_m: 0.3,
        sequence_id: seq,
        ..RouteNode::default()
    }
}

fn route(id: u64, tag: u64, passed: u32, nodes: &[RouteNode]) -> Route {
    let mut r = Route {
        route_id: id,
        order_tag: tag,
        passed_sequence_id: passed,
        node_count: nodes.len() as u32,
        ..Route::default()
    };
    r.nodes[..nodes.len()].copy_from_slice(nodes);
    r
}

fn target(f: Follow) -> (f64, f64, bool) {
    match f {
        Follow::Drive(g, leg) => (g.x_m, g.y_m, leg.pass_through),
        other => panic!("expected a leg, got {other:?}"),
    }
}

#[test]
fn without_a_route_the_goal_decides() {
    let mut f = RouteFollower::default();
    assert_eq!(f.follow(Some([0.0, 0.0]), S), Follow::NoRoute);
    assert!(!f.engaged());
}

#[test]
fn passes_nodes_within_their_deviation_and_stops_at_the_last() {
    let mut f = RouteFollower::default();
    let nodes = [node(0, 0.0, 0.0), node(2, 5.0, 0.0), node(4, 5.0, 5.0)];
    f.on_route(&route(1, 7, 0, &nodes)).expect("valid");
    // The first node is where the vehicle stood: the next is driven to,
    // passed through.
    assert_eq!(target(f.follow(Some([0.0, 0.0]), S)), (5.0, 0.0, true));
    // Within 0.3 m of it: passed, on to the last, which is stopped at.
    assert_eq!(target(f.follow(Some([4.8, 0.1]), S)), (5.0, 5.0, false));
    assert_eq!(f.progress(S).passed_sequence_id, 2);
    // Near the last node but not yet arrived (the planner says so).
    assert_eq!(target(f.follow(Some([5.0, 4.9]), S)), (5.0, 5.0, false));
    f.after(MissionState::Driving, S);
    assert_eq!(f.progress(S).status(), Ok(RouteStatus::Driving));
    f.after(MissionState::Arrived, S);
    assert_eq!(
        f.follow(Some([5.0, 4.9]), S),
        Follow::Stop(RouteStatus::Done)
    );
    let p = f.progress(S);
    assert_eq!(
        (p.passed_sequence_id, p.status()),
        (4, Ok(RouteStatus::Done))
    );
}

#[test]
fn an_update_of_the_same_order_keeps_what_was_passed() {
    let mut f = RouteFollower::default();
    f.on_route(&route(1, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]))
        .expect("valid");
    let _ = f.follow(Some([0.0, 0.0]), S);
    f.after(MissionState::Arrived, S);
    assert_eq!(f.follow(None, S), Follow::Stop(RouteStatus::Done));
    // The update resends the stitching node and adds two; the fleet
    // service's view of what was passed is older (0): the planner's holds.
    let update = route(
        2,
        7,
        0,
        &[node(2, 5.0, 0.0), node(4, 9.0, 0.0), node(6, 9.0, 3.0)],
    );
    f.on_route(&update).expect("valid");
    assert_eq!(target(f.follow(Some([5.0, 0.0]), S)), (9.0, 0.0, true));
}

#[test]
fn a_new_order_starts_after_its_first_node() {
    let mut f = RouteFollower::default();
    f.on_route(&route(1, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]))
        .expect("valid");
    let _ = f.follow(Some([0.0, 0.0]), S);
    f.after(MissionState::Arrived, S);
    // Another order reusing sequence ids from 0: its own first node is
    // passed, whatever the old order reached.
    f.on_route(&route(2, 8, 0, &[node(0, 5.0, 0.0), node(2, 5.0, 4.0)]))
        .expect("valid");
    assert_eq!(target(f.follow(Some([5.0, 0.0]), S)), (5.0, 4.0, false));
}

#[test]
fn a_hold_stops_at_its_node_for_its_time_then_goes_on() {
    let mut f = RouteFollower::default();
    let mut wait = node(2, 5.0, 0.0);
    wait.hold_s = 2.0;
    f.on_route(&route(
        1,
        7,
        0,
        &[node(0, 0.0, 0.0), wait, node(4, 9.0, 0.0)],
    ))
    .expect("valid");
    // A held node is stopped at even when within its deviation.
    assert_eq!(target(f.follow(Some([4.9, 0.0]), S)), (5.0, 0.0, false));
    f.after(MissionState::Arrived, S);
    assert_eq!(
        f.follow(Some([5.0, 0.0]), S),
        Follow::Stop(RouteStatus::Holding)
    );
    let p = f.progress(S + S / 2);
    assert_eq!((p.passed_sequence_id, p.target_sequence_id), (2, 2));
    assert!((p.hold_left_s - 1.5).abs() < 1e-6, "{}", p.hold_left_s);
    assert_eq!(target(f.follow(Some([5.0, 0.0]), 3 * S)), (9.0, 0.0, false));
}

#[test]
fn pause_stops_and_resume_goes_on_with_the_same_route() {
    let mut f = RouteFollower::default();
    let mut r = route(1, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]);
    f.on_route(&r).expect("valid");
    r.paused = 1;
    f.on_route(&r).expect("valid");
    assert_eq!(
        f.follow(Some([1.0, 0.0]), S),
        Follow::Stop(RouteStatus::Paused)
    );
    r.paused = 0;
    f.on_route(&r).expect("valid");
    assert_eq!(target(f.follow(Some([1.0, 0.0]), S)), (5.0, 0.0, false));
}

#[test]
fn an_empty_route_cancels_and_stays_stopped() {
    let mut f = RouteFollower::default();
    f.on_route(&route(1, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]))
        .expect("valid");
    f.on_route(&route(2, 7, 0, &[])).expect("valid");
    assert_eq!(
        f.follow(Some([1.0, 0.0]), S),
        Follow::Stop(RouteStatus::Idle)
    );
    assert!(f.engaged(), "a cancelled route does not give the goal back");
}

#[test]
fn an_unreachable_node_ends_the_route_there() {
    let mut f = RouteFollower::default();
    f.on_route(&route(1, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]))
        .expect("valid");
    let _ = f.follow(Some([0.0, 0.0]), S);
    f.after(MissionState::Unreachable, S);
    assert_eq!(
        f.follow(Some([1.0, 0.0]), S),
        Follow::Stop(RouteStatus::Unreachable)
    );
    let p = f.progress(S);
    assert_eq!((p.target_sequence_id, p.passed_sequence_id), (2, 0));
}

#[test]
fn bad_routes_are_refused_and_the_current_kept() {
    let mut f = RouteFollower::default();
    let good = route(1, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]);
    f.on_route(&good).expect("valid");
    for bad in [
        node(2, f64::NAN, 0.0),
        node(2, 1e300 * 1e10, 0.0),
        RouteNode {
            allowed_deviation_m: 0.0,
            ..node(2, 1.0, 0.0)
        },
        RouteNode {
            max_speed_mps: -1.0,
            ..node(2, 1.0, 0.0)
        },
        RouteNode {
            hold_s: f32::INFINITY,
            ..node(2, 1.0, 0.0)
        },
    ] {
        let r = route(2, 7, 0, &[node(0, 0.0, 0.0), bad]);
        assert_eq!(
            f.on_route(&r),
            Err(BadRoute::Node {
                route_id: 2,
                index: 1
            })
        );
    }
    let mut r = route(3, 7, 0, &[]);
    r.node_count = 1000;
    assert!(matches!(
        f.on_route(&r),
        Err(BadRoute::Count { count: 1000, .. })
    ));
    assert_eq!(target(f.follow(Some([0.0, 0.0]), S)), (5.0, 0.0, false));
}

#[test]
fn an_edge_speed_limit_reaches_the_planner() {
    let mut f = RouteFollower::default();
    let mut slow = node(2, 5.0, 0.0);
    slow.max_speed_mps = 0.1;
    f.on_route(&route(1, 7, 0, &[node(0, 0.0, 0.0), slow]))
        .expect("valid");
    match f.follow(Some([0.0, 0.0]), S) {
        Follow::Drive(_, leg) => assert_eq!(leg.max_speed_mps, Some(f64::from(0.1f32))),
        other => panic!("{other:?}"),
    }
}

#[test]
fn an_older_route_never_replaces_a_newer_one() {
    let mut f = RouteFollower::default();
    f.on_route(&route(5, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]))
        .expect("valid");
    // A cancel (empty, newer) ...
    f.on_route(&route(6, 7, 0, &[])).expect("valid");
    // ... is not undone by the old route sent again.
    let stale = route(5, 7, 0, &[node(0, 0.0, 0.0), node(2, 5.0, 0.0)]);
    assert_eq!(
        f.on_route(&stale),
        Err(BadRoute::Stale {
            route_id: 5,
            held: 6
        })
    );
    assert_eq!(
        f.follow(Some([0.0, 0.0]), S),
        Follow::Stop(RouteStatus::Idle)
    );
}

#[test]
fn braking_counts_the_way_to_the_next_stop() {
    let mut f = RouteFollower::default();
    let mut held = node(4, 5.0, 1.0);
    held.hold_s = 1.0;
    let nodes = [
        node(0, 0.0, 0.0),
        node(2, 5.0, 0.0),
        held,
        node(6, 9.0, 1.0),
    ];
    f.on_route(&route(1, 7, 0, &nodes)).expect("valid");
    match f.follow(Some([0.0, 0.0]), S) {
        // Passing (5, 0), then 1 m on to the held node: brake for that.
        Follow::Drive(_, leg) => assert!((leg.beyond_m - 1.0).abs() < 1e-9, "{leg:?}"),
        other => panic!("{other:?}"),
    }
    let _ = f.follow(Some([4.9, 0.0]), S);
    match f.follow(Some([4.9, 0.0]), S) {
        Follow::Drive(g, leg) => assert_eq!((g.x_m, leg.beyond_m), (5.0, 0.0), "stopped at"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_pause_stops_the_clock_of_a_hold() {
    let mut f = RouteFollower::default();
    let mut wait = node(2, 5.0, 0.0);
    wait.hold_s = 2.0;
    let mut r = route(1, 7, 0, &[node(0, 0.0, 0.0), wait, node(4, 9.0, 0.0)]);
    f.on_route(&r).expect("valid");
    let _ = f.follow(Some([4.9, 0.0]), S);
    f.after(MissionState::Arrived, S);
    // Paused 1 s into the 2 s hold, for 10 s.
    r.paused = 1;
    f.on_route(&r).expect("valid");
    assert_eq!(
        f.follow(Some([5.0, 0.0]), 2 * S),
        Follow::Stop(RouteStatus::Paused)
    );
    let p = f.progress(11 * S);
    assert!(
        (p.hold_left_s - 1.0).abs() < 1e-6,
        "the hold's clock stood: {}",
        p.hold_left_s
    );
    r.paused = 0;
    f.on_route(&r).expect("valid");
    // Resumed at 12 s: 1 s of the hold is left.
    assert_eq!(
        f.follow(Some([5.0, 0.0]), 12 * S),
        Follow::Stop(RouteStatus::Holding)
    );
    assert_eq!(
        f.follow(Some([5.0, 0.0]), 12 * S + S / 2),
        Follow::Stop(RouteStatus::Holding)
    );
    assert!(matches!(
        f.follow(Some([5.0, 0.0]), 13 * S + 1),
        Follow::Drive(..)
    ));
}
