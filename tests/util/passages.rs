//! What the narrow-passage scenarios must show, in `agv sim` and in
//! `agv launch` alike (issue #17): the run reports' trajectories
//! (`[t, x, y, heading, v, omega]` at 10 Hz) against the scenario's known
//! obstacle motion.
// Two test binaries share this file; each uses part of it.
#![allow(dead_code)]
use agv_shared::geometry::wrap_angle;
use agv_sim::judge::Report;

/// `aisle-slow-cart`: inside the aisle all along the racks, never nearer
/// than 0.8 m behind the cart, close behind it (within 2.5 m) for over
/// 50 s at its speed, and well under the 2.5x of driving round the racks.
pub fn assert_followed_the_cart(r: &Report) {
    // Inside the aisle (|y| < 1.5 between the racks) all along them.
    for p in r.trajectory.iter().filter(|p| p[1].abs() < 12.0) {
        assert!(p[2].abs() < 1.2, "left the aisle at {p:?}: {}", r.summary());
    }
    // The cart: 1 m long, from x = -9 m at 0.18 m/s until x = 13.5 m.
    let cart_x = |t: f64| (-9.0 + 0.18 * t).min(13.5);
    let mut followed = Vec::new();
    for p in r.trajectory.iter().filter(|p| cart_x(p[0]) < 13.5) {
        let gap = cart_x(p[0]) - 0.5 - (p[1] + 0.5);
        assert!(gap > 0.8, "{gap:.2} m behind the cart at {p:?}");
        if gap < 2.5 {
            followed.push(p[4]);
        }
    }
    assert!(
        followed.len() > 500,
        "{} samples close behind: {}",
        followed.len(),
        r.summary()
    );
    let mean = followed.iter().sum::<f64>() / followed.len() as f64;
    assert!(
        (mean - 0.18).abs() < 0.02,
        "{mean:.3} m/s behind a 0.18 m/s cart"
    );
    let ratio = r.time_ratio.expect("reached");
    assert!(ratio < 1.4, "{}", r.summary());
}

/// The half extent across the corridor (y) of the footprint (1.0 x 0.6 m)
/// at `heading`: its extent as oriented, not a disc.
fn half_extent_across(heading: f64) -> f64 {
    0.5 * heading.sin().abs() + 0.3 * heading.cos().abs()
}

/// `corridor-head-on`: wherever the vehicle stands (neither driving nor
/// turning) with the person coming (up to 8 m ahead, until 1 m past),
/// it is parallel to the walls (within 20 deg) and its footprint, as
/// oriented, more than 0.2 m beside the person's path; it did stand, and
/// lost well under half the straight line's time.
pub fn assert_stood_aside_parallel(r: &Report) {
    // The person: r = 0.3 m on y = 0.3, from x = 13 m at 0.4 m/s from 10 s.
    let person_x = |t: f64| 13.0 - 0.4 * (t - 10.0).clamp(0.0, 80.0);
    let mut stood = 0;
    for p in &r.trajectory {
        let (t, x, y, heading, v) = (p[0], p[1], p[2], p[3], p[4]);
        let ahead = person_x(t) - x;
        let turning = p[5].abs() > 0.05;
        if v.abs() > 0.02 || turning || !(-1.0..8.0).contains(&ahead) || x.abs() > 14.0 {
            continue;
        }
        stood += 1;
        assert!(
            wrap_angle(heading).abs() < 20f64.to_radians(),
            "stood turned {:.0} deg at {p:?}: {}",
            heading.to_degrees(),
            r.summary()
        );
        let beside = (y - 0.3).abs() - half_extent_across(heading) - 0.3;
        assert!(
            beside > 0.2,
            "stood {beside:.2} m beside the person's path at {p:?}: {}",
            r.summary()
        );
    }
    assert!(
        stood > 10,
        "it stood aside ({stood} samples): {}",
        r.summary()
    );
    assert!(r.waiting_s > 1.0, "{}", r.summary());
    assert!(r.time_ratio.expect("reached") < 1.4, "{}", r.summary());
}

/// Wherever the vehicle stands (neither driving nor turning) with a person
/// on the line y = `path_y` up to 8 m ahead (x at time t: `person_x`),
/// its footprint, as oriented, is more than 0.2 m beside the person's
/// path (r = 0.3 m): it never parks in their way.
pub fn assert_never_stood_in_the_path(r: &Report, path_y: f64, person_x: impl Fn(f64) -> f64) {
    for p in &r.trajectory {
        let (t, x, y, heading, v) = (p[0], p[1], p[2], p[3], p[4]);
        let ahead = person_x(t) - x;
        if v.abs() > 0.02 || p[5].abs() > 0.05 || !(-1.0..8.0).contains(&ahead) {
            continue;
        }
        let beside = (y - path_y).abs() - half_extent_across(heading) - 0.3;
        assert!(
            beside > 0.2,
            "stood {beside:.2} m beside the person's path at {p:?}: {}",
            r.summary()
        );
    }
}

/// `door-narrow`: through the 1.4 m door in the wall at x = 0 (0.4 m
/// thick) round y = 1.5, centred within 8 cm and aligned within 8 deg
/// wherever the footprint is in the door (its 1 m length overlapping the
/// wall), at least 0.3 m from everything, and near the straight line's
/// time (the door is 2.75 m off it: the detour is 0.7 m).
pub fn assert_through_the_narrow_door(r: &Report) {
    assert!(r.min_clearance_m >= 0.3, "{}", r.summary());
    let mut in_door = 0;
    for p in r.trajectory.iter().filter(|p| p[1].abs() < 0.7) {
        in_door += 1;
        assert!((p[2] - 1.5).abs() < 0.08, "off the door's centre at {p:?}");
        assert!(
            wrap_angle(p[3]).abs() < 8f64.to_radians(),
            "askew in the door at {p:?}"
        );
    }
    // 1.4 m at 0.25 m/s, sampled at 10 Hz.
    assert!(in_door > 40, "drove through the door: {}", r.summary());
    assert!(r.time_ratio.expect("reached") < 1.2, "{}", r.summary());
}

/// `corridor-two-way`: the cart ahead (1 m long, from x = -12 m at
/// 0.2 m/s until x = 16 m) is never come nearer than 0.8 m, bumper to
/// bumper, and is followed close (within 2.5 m) at its speed for over 20 s;
/// neither person walking the other way (y = 1.0 from 15 s, y = 1.1 from
/// 25 s, 0.5 m/s from x = 13 m) finds the vehicle standing in their path.
pub fn assert_two_way_traffic_handled(r: &Report) {
    assert!(r.min_clearance_m >= 0.3, "{}", r.summary());
    for (path_y, from) in [(1.0, 15.0), (1.1, 25.0)] {
        assert_never_stood_in_the_path(r, path_y, move |t| {
            13.0 - 0.5 * (t - from).clamp(0.0, 55.0)
        });
    }
    let cart_x = |t: f64| (-12.0 + 0.2 * t).min(16.0);
    let mut close_behind = 0;
    for p in r.trajectory.iter().filter(|p| cart_x(p[0]) < 16.0) {
        let gap = cart_x(p[0]) - p[1] - 1.0;
        assert!(gap > 0.8, "{gap:.2} m behind the cart at {p:?}");
        if gap < 2.5 && (p[4] - 0.2).abs() < 0.02 {
            close_behind += 1;
        }
    }
    assert!(
        close_behind > 200,
        "followed {close_behind} samples: {}",
        r.summary()
    );
    assert!(r.time_ratio.expect("reached") < 1.4, "{}", r.summary());
}
