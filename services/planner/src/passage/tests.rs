use super::*;
use core::f64::consts::PI;

fn config() -> PassageConfig {
    PassageConfig::new(0.3, 0.5, 0.35, 0.8)
}

/// A wall 0.4 m thick at x = `x` across y in [-8, 8] with a door of `width`
/// centred at y = `door_y`: its faces sampled every 5 cm.
fn wall_with_door(x: f64, door_y: f64, width: f64) -> Vec<[f64; 2]> {
    let mut points = Vec::new();
    let (low, high) = (door_y - width / 2.0, door_y + width / 2.0);
    for i in 0..=320 {
        let y = -8.0 + f64::from(i) * 0.05;
        if y <= low || y >= high {
            points.push([x, y]);
            points.push([x + 0.4, y]);
        }
    }
    for i in 0..=8 {
        let along = x + f64::from(i) * 0.05;
        points.push([along, low]);
        points.push([along, high]);
    }
    points
}

fn seen_from(pos: [f64; 2], points: &[[f64; 2]]) -> (FreeSpace, FreeSpace) {
    let mut wide = FreeSpace::new(360);
    wide.compute(pos, points, 0.8, 20.0, (-PI, PI));
    let mut narrow = FreeSpace::new(360);
    narrow.compute_swept(pos, points, 0.3, 0.5, 20.0, (-PI, PI));
    (wide, narrow)
}

fn find_from(pos: [f64; 2], goal: [f64; 2], points: &[[f64; 2]]) -> Option<Gap> {
    let (wide, narrow) = seen_from(pos, points);
    find(
        pos,
        goal,
        f64::INFINITY,
        &wide,
        &narrow,
        points,
        &config(),
        |_| false,
    )
}

#[test]
fn a_door_just_wider_than_the_vehicle_and_its_clearance_is_found_centred() {
    let points = wall_with_door(5.0, 0.3, 1.4);
    let gap = find_from([0.0, 0.0], [10.0, 0.0], &points).expect("the door");
    assert!((gap.width - 1.4).abs() < 0.01, "{gap:?}");
    assert!(dist(gap.centre, [5.0, 0.3]) < 0.3, "{gap:?}");
    assert!(
        (gap.frame([5.0, 0.3]).1).abs() < 0.01,
        "on the axis: {gap:?}"
    );
    assert!(
        gap.axis.abs() < 0.01,
        "at right angles to the wall: {gap:?}"
    );
}

#[test]
fn doors_too_narrow_for_the_clearance_or_wide_enough_for_the_disc_are_not_passages() {
    let narrow_door = wall_with_door(5.0, 0.0, 1.2);
    assert!(find_from([0.0, 0.0], [10.0, 0.0], &wall_with_door(5.0, 0.0, 1.3)).is_some());
    assert_eq!(find_from([0.0, 0.0], [10.0, 0.0], &narrow_door), None);
    // 1.7 m and 2 m: the planner's own disc fits; tangent bug drives it
    // as before.
    assert_eq!(
        find_from([0.0, 0.0], [10.0, 0.0], &wall_with_door(5.0, 0.0, 1.7)),
        None
    );
    let wide_door = wall_with_door(5.0, 0.0, 2.0);
    assert_eq!(find_from([0.0, 0.0], [10.0, 0.0], &wide_door), None);
}

#[test]
fn a_door_seen_obliquely_is_measured_across_its_jambs_not_along_the_view() {
    let points = wall_with_door(5.0, 0.0, 1.4);
    let gap = find_from([0.0, 2.5], [10.0, -2.0], &points).expect("the door");
    assert!((gap.width - 1.4).abs() < 0.02, "{gap:?}");
    assert!(
        gap.axis.abs() < 0.05,
        "the wall's normal, not the view: {gap:?}"
    );
    assert!(gap.centre[1].abs() < 0.05, "{gap:?}");
}

#[test]
fn a_door_leading_away_from_the_goal_or_dearer_than_the_bug_is_not_taken() {
    let points = wall_with_door(5.0, 0.0, 1.4);
    assert_eq!(find_from([0.0, 0.0], [-5.0, 0.0], &points), None);
    let (wide, narrow) = seen_from([0.0, 0.0], &points);
    let found = |bug_cost: f64, skip: &dyn Fn(&Gap) -> bool| {
        let cfg = config();
        find(
            [0.0, 0.0],
            [10.0, 0.0],
            bug_cost,
            &wide,
            &narrow,
            &points,
            &cfg,
            skip,
        )
    };
    // Entry 3 m, through 4 m, on to the goal 3 m: no shorter than 10 m.
    assert_eq!(
        found(10.0, &|_| false),
        None,
        "tangent bug knows a way as short"
    );
    assert!(found(12.0, &|_| false).is_some());
    let only_gap = |gap: &Gap| dist(gap.centre, [5.0, 0.0]) < 1.0;
    assert_eq!(found(12.0, &only_gap), None, "the only gap was given up on");
}

#[test]
fn a_door_blocked_beyond_is_not_a_way_through() {
    let mut points = wall_with_door(5.0, 0.0, 1.4);
    // A pallet 1.2 m past the door, in the strip the footprint sweeps.
    points.extend((0..10).map(|i| [6.6, -0.2 + f64::from(i) * 0.05]));
    assert_eq!(find_from([0.0, 0.0], [10.0, 0.0], &points), None);
}

#[test]
fn the_way_through_goes_to_the_entry_then_straight_along_the_centre_line() {
    let cfg = config();
    let mut gap = Gap::new([5.0, 0.0], 0.0, 1.4);
    let door = wall_with_door(5.0, 0.0, 1.4);
    // Off to the side: to the entry point 2 m before the door.
    let pos = [1.0, 2.0];
    assert_eq!(gap.phase(pos, Phase::Approach, &[], &cfg), Phase::Approach);
    let to_entry = gap.heading(pos, Phase::Approach, &cfg);
    assert!((to_entry - (-2.0f64).atan2(2.0)).abs() < 1e-9);
    // At the entry: through, and steered back onto the line.
    assert_eq!(
        gap.phase([3.1, 0.05], Phase::Approach, &door, &cfg),
        Phase::Through
    );
    let left_of_line = gap.heading([4.0, 0.2], Phase::Through, &cfg);
    assert!(left_of_line < 0.0 && left_of_line > -0.3, "{left_of_line}");
    let right_of_line = gap.heading([4.0, -0.2], Phase::Through, &cfg);
    assert!((right_of_line + left_of_line).abs() < 1e-12);
    // Through stays through, even off the line, until past the exit.
    assert_eq!(
        gap.phase([5.0, 0.2], Phase::Through, &door, &cfg),
        Phase::Through
    );
    assert_eq!(
        gap.phase([7.1, 0.0], Phase::Through, &door, &cfg),
        Phase::Done
    );
    // The jambs' depth as seen on the way in (the far face at x = 5.4),
    // not what stands beyond in the middle (a pallet at x = 7.3).
    let mut seen = door.clone();
    seen.extend((0..5).map(|i| [7.3, -0.1 + f64::from(i) * 0.05]));
    gap.remember_jambs([4.0, 0.0], &seen, &cfg);
    assert!(
        (gap.far - 0.0).abs() < 1e-9,
        "not yet beyond the front: {gap:?}"
    );
    gap.remember_jambs([5.0, 0.0], &seen, &cfg);
    assert!((gap.far - 0.4).abs() < 1e-9, "{gap:?}");
    gap.remember_jambs([6.5, 0.0], &seen, &cfg);
    assert!((gap.far - 0.4).abs() < 1e-9, "{gap:?}");
    // Sooner than the exit once free to turn: the rear past the far face
    // and nothing within the 0.8 m disc, or someone standing beyond could
    // never be steered round.
    assert_eq!(
        gap.phase([5.6, 0.0], Phase::Through, &door, &cfg),
        Phase::Through
    );
    assert_eq!(
        gap.phase([5.85, 0.0], Phase::Through, &door, &cfg),
        Phase::Through,
        "the disc is clear, the rear is not out"
    );
    assert_eq!(
        gap.phase([5.95, 0.0], Phase::Through, &[], &cfg),
        Phase::Through,
        "the jambs out of the scanner's sight behind: as remembered"
    );
    assert_eq!(
        gap.phase([6.3, 0.0], Phase::Through, &door, &cfg),
        Phase::Done
    );
    // Before the gap the disc is free too, but it is not yet through.
    assert_eq!(
        gap.phase([3.0, 0.0], Phase::Through, &door, &cfg),
        Phase::Through
    );
}

#[test]
fn the_strip_through_is_clear_of_the_jambs_only_when_wide_enough() {
    let cfg = config();
    let gap = |width: f64| Gap::new([5.0, 0.0], 0.0, width);
    assert!(gap(1.4).clear(&wall_with_door(5.0, 0.0, 1.4), &cfg));
    assert!(gap(1.3).clear(&wall_with_door(5.0, 0.0, 1.3), &cfg));
    assert!(
        gap(1.25).clear(&wall_with_door(5.0, 0.0, 1.25), &cfg),
        "measured within 5 cm"
    );
    assert!(!gap(1.15).clear(&wall_with_door(5.0, 0.0, 1.15), &cfg));
}
