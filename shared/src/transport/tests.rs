use super::*;
use crate::clock::Stamp;
use crate::domain::Domain;
use crate::msg::NavPose;
use crate::topics::POSE_NAV;
use core::ops::ControlFlow;
use core::time::Duration;

/// A domain private to one test, cleaned on drop.
struct TestDomain(Domain);
impl TestDomain {
    fn new(test: &str) -> Self {
        Self(Domain::new(&format!("u{}-{test}", std::process::id())).expect("name"))
    }
}
impl Drop for TestDomain {
    fn drop(&mut self) {
        let _ = self.0.clean(true);
    }
}

#[test]
fn wait_loop_wakes_on_data_then_reports_a_missed_deadline() {
    let domain = TestDomain::new("waitloop");
    let node = domain.0.node("sut").expect("node");
    let mut publisher = Publisher::new(&node, &POSE_NAV).expect("publisher");
    let sut = Subscriber::new(&node, &POSE_NAV).expect("subscriber");
    for i in 0..3 {
        let pose = NavPose {
            x_m: f64::from(i),
            ..NavPose::default()
        };
        assert_eq!(publisher.publish(pose, Stamp(100 + i as u64)), Ok(i as u64));
    }
    let mut seen = Vec::new();
    let mut wakes = Vec::new();
    let exit = wait_loop(
        &[(&sut as &dyn Input, Some(Duration::from_millis(20)))],
        None,
        |wake| {
            wakes.push(wake);
            match wake {
                Wake::Data(0) => {
                    sut.drain(|p| seen.push((p.header.seq, p.header.stamp_ns, p.x_m)))
                        .expect("drain");
                    ControlFlow::Continue(())
                }
                Wake::Missed(0) => ControlFlow::Break(()),
                _ => ControlFlow::Continue(()),
            }
        },
    )
    .expect("wait loop");
    assert_eq!(exit, LoopExit::Stopped);
    assert_eq!(seen, vec![(0, 100, 0.0), (1, 101, 1.0), (2, 102, 2.0)]);
    assert_eq!(wakes.first(), Some(&Wake::Data(0)));
    assert_eq!(wakes.last(), Some(&Wake::Missed(0)));
    assert_eq!(sut.stats().received, 3);
    assert_eq!(sut.stats().lost, 0);
    assert_eq!(sut.latest().map(|p| p.x_m), Some(2.0));
}

#[test]
fn overflowing_subscriber_loses_oldest_and_counts_the_gap() {
    let domain = TestDomain::new("overflow");
    let node = domain.0.node("sut").expect("node");
    let mut publisher = Publisher::new(&node, &POSE_NAV).expect("publisher");
    let sut = Subscriber::new(&node, &POSE_NAV).expect("subscriber");
    let sent = POSE_NAV.qos.subscriber_buffer as u64 + 3;
    for i in 0..sent {
        publisher
            .publish(NavPose::default(), Stamp(i))
            .expect("publish never blocks");
    }
    let mut seqs = Vec::new();
    sut.drain(|p| seqs.push(p.header.seq)).expect("drain");
    assert_eq!(seqs.len(), POSE_NAV.qos.subscriber_buffer);
    assert_eq!(seqs.last(), Some(&(sent - 1)), "newest kept");
    // The first sample received sets the baseline; from then on every
    // overwritten sample shows as a gap in the sequence.
    assert_eq!(sut.stats().lost, 0);
    let more = POSE_NAV.qos.subscriber_buffer as u64 + 2;
    for i in 0..more {
        publisher
            .publish(NavPose::default(), Stamp(100 + i))
            .expect("publish");
    }
    sut.drain(|_| {}).expect("drain");
    assert_eq!(sut.stats().lost, 2);
    assert_eq!(sut.stats().last_seq, Some(sent + more - 1));
}

#[test]
fn two_publishers_interleaving_are_no_loss() {
    let domain = TestDomain::new("twopub");
    let node = domain.0.node("sut").expect("node");
    let mut planner = Publisher::new(&node, &POSE_NAV).expect("publisher");
    let mut launcher = Publisher::new(&node, &POSE_NAV).expect("second publisher");
    let sut = Subscriber::recording(&node, &POSE_NAV).expect("subscriber");
    for i in 0..10 {
        planner
            .publish(NavPose::default(), Stamp(i))
            .expect("publish");
        if i % 3 == 0 {
            launcher
                .publish(NavPose::default(), Stamp(i))
                .expect("publish");
        }
    }
    assert_eq!(sut.drain(|_| {}).expect("drain"), 14);
    assert_eq!(sut.stats().lost, 0, "{:?}", sut.stats());
    assert_eq!(sut.stats().publisher_restarts, 1, "one more publisher");
    // A real gap in one publisher's sequence still counts.
    planner
        .publish(NavPose::default(), Stamp(20))
        .expect("publish");
    sut.drain(|_| {}).expect("drain");
    for i in 0..(RECORDER_BUFFER as u64 + 3) {
        planner
            .publish(NavPose::default(), Stamp(30 + i))
            .expect("publish");
    }
    sut.drain(|_| {}).expect("drain");
    assert_eq!(sut.stats().lost, 3, "{:?}", sut.stats());
}

#[test]
fn a_polling_subscriber_gets_samples_without_a_listener() {
    let domain = TestDomain::new("polling");
    let node = domain.0.node("sut").expect("node");
    let mut publisher = Publisher::new(&node, &POSE_NAV).expect("publisher");
    let sut = Subscriber::polling(&node, &POSE_NAV).expect("subscriber");
    assert!(sut.listener().is_none());
    publisher
        .publish(NavPose::default(), Stamp(7))
        .expect("publish");
    let latest = sut.poll_latest().expect("poll");
    assert_eq!(latest.map(|p| p.header.stamp_ns), Some(7));
}

#[test]
fn polling_a_topic_without_events_is_refused_by_the_wait_loop() {
    let domain = TestDomain::new("noevents");
    let node = domain.0.node("sut").expect("node");
    let sut = Subscriber::new(&node, &crate::topics::WHEELS_STATE).expect("subscriber");
    let result = wait_loop(&[(&sut as &dyn Input, None)], None, |_| {
        ControlFlow::Break(())
    });
    assert!(
        matches!(result, Err(TransportError::Wait { .. })),
        "{result:?}"
    );
}
