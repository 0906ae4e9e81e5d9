//! Restarts of the simulated environment during a launched mission (issue
//! #14): a world restarted after a collision still reports it, and a plant
//! restarted mid-run goes on from where the vehicle was at the time it had
//! reached, instead of rewinding to the start.
use crate::faults::Mission;
use agv_shared::msg::FusedPose;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use std::time::Duration;

/// SIGKILLs `service` and waits for its successor's first heartbeat.
fn kill_and_wait_for_restart(m: &mut Mission, service: &str) {
    let old = m.pid(service);
    // SAFETY: kill(2) on the launcher's child.
    assert_eq!(unsafe { libc::kill(old as i32, libc::SIGKILL) }, 0);
    m.until(
        &format!("{service} restarted"),
        Duration::from_secs(30),
        |m| m.pid(service) != old,
    );
}

#[test]
fn a_world_restarted_after_a_collision_still_reports_it() {
    let mut m = Mission::start("restart-world", "rear-collision", |t| t);
    // The person runs into the vehicle's back at about 6-7 s.
    m.wait_for_sim_time(10.0);
    let killed_at = m.sim_s;
    kill_and_wait_for_restart(&mut m, "world");
    let (code, report) = m.finish();
    let report = report.expect("the restarted world wrote its report");
    eprintln!("{}", report.summary());
    assert!(
        report.collided,
        "the collision was forgotten: {}",
        report.summary()
    );
    let first = report.first_collision_s.expect("when");
    assert!(
        first < killed_at,
        "collision at {first} s, world killed at {killed_at} s"
    );
    assert_eq!(code, Some(2), "a mission with a collision is not a success");
    let start = report.trajectory.first().expect("trajectory")[0];
    assert!(
        start < 1.0,
        "the report starts at {start} s, not at the run's start"
    );
}

#[test]
fn a_restarted_plant_goes_on_from_where_the_vehicle_was() {
    let mut m = Mission::start("restart-plant", "launch-short", |t| t);
    let truth = Subscriber::polling(&m.node, &topics::POSE_TRUE).unwrap();
    m.wait_for_sim_time(10.0);
    let mut before: Option<FusedPose> = None;
    truth.drain(|p| before = Some(*p)).unwrap();
    let old = m.pid("plant");
    // SAFETY: kill(2) on the launcher's child.
    assert_eq!(unsafe { libc::kill(old as i32, libc::SIGKILL) }, 0);
    // Whatever was still queued from the old plant, then the new one's.
    let mut last_old: Option<FusedPose> = before;
    let mut first_new: Option<FusedPose> = None;
    m.until("the new plant's truth", Duration::from_secs(30), |m| {
        let new_pid = m.pid("plant") != old;
        truth
            .drain(|p| {
                if !new_pid {
                    last_old = Some(*p);
                } else if first_new.is_none() {
                    first_new = Some(*p);
                }
            })
            .unwrap();
        first_new.is_some()
    });
    drop(truth);
    let (last_old, first_new) = (last_old.expect("poses"), first_new.expect("poses"));
    let jump = (first_new.x_m - last_old.x_m).hypot(first_new.y_m - last_old.y_m);
    let (t_old, t_new) = (
        last_old.header.stamp_ns as f64 * 1e-9,
        first_new.header.stamp_ns as f64 * 1e-9,
    );
    eprintln!(
        "plant restart: last pose ({:.3}, {:.3}) at {t_old:.3} s, first after ({:.3}, {:.3}) at {t_new:.3} s",
        last_old.x_m, last_old.y_m, first_new.x_m, first_new.y_m
    );
    assert!(t_old > 9.0, "driving for a while: {t_old}");
    assert!(
        t_new >= t_old - 0.002,
        "time went back from {t_old} to {t_new} s"
    );
    assert!(jump < 0.05, "the vehicle jumped {jump:.3} m");
    m.finish_at_goal();
}
