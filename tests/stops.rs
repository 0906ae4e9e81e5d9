//! Stops during a launched mission (issue #14): SIGINT to the launcher
//! while a person is near stops the vehicle within its braking distance,
//! and nothing drives it again; an operator's `agv stop` latches against
//! the planner's fresh commands, survives the wheel loop's restart, and
//! `agv release` lets the mission finish.
use crate::faults::Mission;
use agv_shared::msg::{FusedPose, LATCH_OPERATOR, StopReason, WheelState};
use agv_shared::params::Params;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use std::time::{Duration, Instant};

/// Every true pose `truth` delivers now.
fn drain(truth: &Subscriber<FusedPose>, into: &mut Vec<FusedPose>) {
    truth.drain(|p| into.push(*p)).unwrap();
}

#[test]
fn sigint_with_a_person_near_stops_within_the_braking_distance_for_good() {
    let mut m = Mission::start("stop-sigint", "thesis-longitudinal", |t| {
        assert!(t.contains("time_scale = 5.0"), "sim.toml changed: adapt");
        t.replace("time_scale = 5.0", "time_scale = 4.0")
    });
    let truth = Subscriber::polling(&m.node, &topics::POSE_TRUE).unwrap();
    // The person walks head-on from x = 20 m at 0.3 m/s from t = 20 s and
    // comes within 8 m of the vehicle at about 79 s. How soon the planner
    // slows for it depends on the machine's load, so the signal goes at the
    // first true pose that is both near the person and still driving.
    let person_x = |t: f64| 20.0 - 0.3 * (t - 20.0);
    let gap_of = |p: &FusedPose| {
        let t = p.header.stamp_ns as f64 * 1e-9;
        (person_x(t) - p.x_m).hypot(p.y_m)
    };
    m.wait_for_sim_time(75.0);
    let mut before = Vec::new();
    let mut at_signal = None;
    m.until(
        "a true pose within 8 m of the person at over 0.1 m/s",
        Duration::from_secs(60),
        |_| {
            before.clear();
            drain(&truth, &mut before);
            at_signal = before
                .last()
                .filter(|p| gap_of(p) < 8.0 && p.v_mps > 0.1)
                .copied();
            at_signal.is_some()
        },
    );
    let at_signal = at_signal.expect("found");
    let t = at_signal.header.stamp_ns as f64 * 1e-9;
    let gap = gap_of(&at_signal);
    // SAFETY: kill(2) on the launcher, this test's child.
    assert_eq!(unsafe { libc::kill(m.launcher as i32, libc::SIGINT) }, 0);
    let signalled = Instant::now();
    // Follow the truth until the plant (stopped last) has gone quiet.
    let mut after = vec![at_signal];
    let mut last_new = Instant::now();
    while last_new.elapsed() < Duration::from_millis(500) {
        let n = after.len();
        drain(&truth, &mut after);
        if after.len() > n {
            last_new = Instant::now();
        }
        assert!(
            signalled.elapsed() < Duration::from_secs(30),
            "shutdown hangs"
        );
        std::thread::sleep(Duration::from_millis(1));
    }
    drop(truth);
    let (code, _) = m.finish();
    assert_eq!(code, Some(0), "SIGINT is a clean stop");

    let v0 = at_signal.v_mps;
    let decel = Params::default().vehicle.stop_decel_mps2;
    let travel: f64 = after
        .windows(2)
        .map(|w| (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m))
        .sum();
    // Braking distance, plus one wheel-loop cycle and the launcher's 5 ms
    // supervision tick (20 ms simulated at 4x) at the initial speed, plus
    // 1 cm for the servo's lag behind its ramp.
    let braking = v0 * v0 / (2.0 * decel);
    let allowed = braking + v0 * (0.001 + 0.020) + 0.01;
    eprintln!(
        "SIGINT at {t:.2} s, {v0:.3} m/s, person {gap:.2} m ahead: travelled {travel:.3} m (braking distance {braking:.3} m, allowed {allowed:.3} m), {} true poses",
        after.len()
    );
    assert!(
        travel <= allowed,
        "travelled {travel:.3} m > {allowed:.3} m"
    );
    // Never faster again than at any earlier moment after the signal.
    let mut slowest = f64::INFINITY;
    for p in &after {
        let v = p.v_mps.abs();
        assert!(
            v <= slowest + 0.003,
            "accelerated after the signal: {v:.4} m/s after {slowest:.4} m/s at {:.3} s",
            p.header.stamp_ns as f64 * 1e-9
        );
        slowest = slowest.min(v);
    }
    assert!(slowest < 0.01, "came to a stop: {slowest:.4} m/s");
}

/// The newest wheel state, waiting for one that satisfies `want`.
fn wait_for_state(
    m: &mut Mission,
    states: &Subscriber<WheelState>,
    what: &str,
    mut want: impl FnMut(&WheelState) -> bool,
) -> WheelState {
    let mut found = None;
    m.until(what, Duration::from_secs(30), |_| {
        states
            .drain(|s| {
                if want(s) {
                    found = Some(*s);
                }
            })
            .unwrap();
        found.is_some()
    });
    found.expect("found")
}

#[test]
fn an_operator_stop_latches_through_a_wheel_loop_restart_until_released() {
    let mut m = Mission::start("stop-operator", "launch-short", |t| t);
    let states = Subscriber::polling(&m.node, &topics::WHEELS_STATE).unwrap();
    m.wait_for_sim_time(8.0);
    wait_for_state(&mut m, &states, "driving", |s| s.v_mps > 0.1);

    let stop = m.domain.run(&["stop"]);
    assert!(stop.status.success(), "agv stop: {}", stop.stderr);
    assert!(stop.stdout.contains("latched"), "{}", stop.stdout);
    let latched = wait_for_state(&mut m, &states, "latched and still", |s| {
        s.latches & LATCH_OPERATOR != 0 && s.v_mps.abs() < 0.005
    });
    assert_eq!(latched.stop_reason(), Ok(StopReason::OperatorStop));

    // A jog tool cannot move it either.
    let jog = m.domain.run(&["drive", "0.3", "0", "--duration", "1s"]);
    assert!(jog.status.success(), "agv drive: {}", jog.stderr);

    // The wheel loop dies and comes back: still latched (the record).
    let old = m.pid("wheels");
    // SAFETY: kill(2) on the launcher's child.
    assert_eq!(unsafe { libc::kill(old as i32, libc::SIGKILL) }, 0);
    m.until("a new wheel loop", Duration::from_secs(30), |m| {
        m.pid("wheels") != old
    });
    let first = wait_for_state(&mut m, &states, "the new loop's state", |s| s.cycles > 0);
    let held_from = m.sim_s;
    let mut fastest = 0.0f32;
    let mut unlatched = 0;
    m.until("3 s latched", Duration::from_secs(60), |m| {
        states
            .drain(|s| {
                fastest = fastest.max(s.v_mps.abs());
                if s.latches & LATCH_OPERATOR == 0 {
                    unlatched += 1;
                }
            })
            .unwrap();
        m.sim_s > held_from + 3.0
    });
    assert!(
        first.latches & LATCH_OPERATOR != 0,
        "restarted latched: {first:?}"
    );
    assert_eq!(unlatched, 0, "the restarted loop forgot the stop");
    assert!(fastest < 0.01, "moved while latched: {fastest} m/s");

    let release = m.domain.run(&["release"]);
    assert!(release.status.success(), "agv release: {}", release.stderr);
    drop(states);
    m.finish_at_goal();
}
