//! The geometric checks (`crate::scenario_check`): reflector layout, start
//! and goal placement, and the warnings.
use super::*;

#[test]
fn too_few_duplicate_or_collinear_reflectors_are_rejected() {
    let at = |points: &[[f64; 2]]| -> String {
        points
            .iter()
            .map(|p| format!("[[reflectors]]\nat = [{:?}, {:?}]\n", p[0], p[1]))
            .collect()
    };
    rejects(
        &format!("{MINIMAL}{}", at(&[[0.0, 8.0], [10.0, 8.0]])),
        "reflectors",
        "2 reflectors; the NAV-200 needs at least 3",
    );
    rejects(
        &format!(
            "{MINIMAL}{}",
            at(&[[0.0, 8.0], [10.0, 8.0], [0.0, -8.0], [0.0, -8.0]])
        ),
        "reflectors[3].at",
        "same place as reflectors[2]",
    );
    rejects(
        &format!(
            "{MINIMAL}{}",
            at(&[[0.0, 8.0], [10.0, 8.0], [0.0, -8.0], [0.01, -8.0]])
        ),
        "reflectors[3].at",
        "same place as reflectors[2]",
    );
    rejects(
        &format!(
            "{MINIMAL}{}",
            at(&[[-10.0, 8.0], [0.0, 8.0], [10.0, 8.0], [20.0, 8.001]])
        ),
        "reflectors",
        "collinear",
    );
    rejects(
        &format!(
            "{MINIMAL}{}",
            at(&[[0.0, -5.0], [1.0, -3.0], [2.0, -1.0], [5.0, 5.0]])
        ),
        "reflectors",
        "collinear",
    );
    // The default ring of a hall too small for it: 2 reflectors.
    rejects(
        "format = 1\nname = \"m\"\n[agv]\nstart = [0.0, -1.0]\ngoal = [0.0, 1.0]\n[world]\nbounds = [-3.0, -5.0, 3.0, 5.0]\n",
        "reflectors",
        "absent, and the default ring for world.bounds [-3, -5, 3, 5] will not do: 2 reflectors; the NAV-200 needs at least 3; give [[reflectors]]",
    );
    // Off a line by more than the criterion: accepted.
    parse(&format!(
        "{MINIMAL}{}",
        at(&[[-10.0, 8.0], [0.0, 8.0], [10.0, 8.0], [20.0, 8.5]])
    ))
    .expect("not collinear");
    parse(&format!(
        "{MINIMAL}{}",
        at(&[[0.0, 8.0], [10.0, 8.0], [0.0, -8.0], [0.1, -8.0]])
    ))
    .expect("10 cm apart");
}

#[test]
fn a_start_or_goal_in_an_obstacle_or_outside_the_hall_is_rejected() {
    let disc = |c: [f64; 2], r: f64| {
        format!(
            "[[obstacles]]\nshape = \"disc\"\ncenter = [{:?}, {:?}]\nradius = {r:?}\n",
            c[0], c[1]
        )
    };
    let boxed = |c: [f64; 2], size: [f64; 2]| {
        format!(
            "[[obstacles]]\nshape = \"box\"\ncenter = [{:?}, {:?}]\nsize = [{:?}, {:?}]\n",
            c[0], c[1], size[0], size[1]
        )
    };
    let far = disc([-20.0, -20.0], 0.5);
    let e = err(&format!("{MINIMAL}{far}{}", boxed([10.0, 0.5], [2.0, 2.0])));
    assert_eq!(
        e.to_string(),
        "t.toml: agv.goal: [10, 0] is inside obstacles[1] (box 2 x 2 m at [10, 0.5])"
    );
    rejects(
        &format!("{MINIMAL}{}", disc([0.2, 0.0], 0.3)),
        "agv.start",
        "[0, 0] is inside obstacles[0] (disc r 0.3 m at [0.2, 0])",
    );
    // Moving: where it is at t = 0.
    rejects(
        &format!(
            "{MINIMAL}{}velocity = [0.0, 1.0]\nstart_s = 5.0\n",
            disc([0.0, 0.1], 0.3)
        ),
        "agv.start",
        "is inside obstacles[0] (disc r 0.3 m at [0, 0.1], moving; there at t = 0)",
    );
    // 0.4 m beside a box: the footprint (0.3 m half width) clears it,
    // but not by half its length.
    rejects(
        &format!("{MINIMAL}{}", boxed([0.0, 1.0], [2.0, 1.2])),
        "agv.start",
        "is 0.40 m from obstacles[0] (box 2 x 1.2 m at [0, 1]), closer than 0.5 m",
    );
    // 0.55 m from the point, but over the footprint's front left corner.
    rejects(
        &format!("{MINIMAL}{}", disc([0.6, 0.36], 0.15)),
        "agv.start",
        "the 1 x 0.6 m footprint at heading 0 deg touches obstacles[0]",
    );
    // Rotated boxes as the judge turns them.
    let e = err(&format!(
        "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [10.0, 2.0]\nsize = [6.0, 0.2]\nheading_deg = 90.0\n"
    ));
    assert_eq!(e.key, "agv.goal", "{e}");
    assert!(
        e.reason
            .contains("inside obstacles[0] (box 6 x 0.2 m at [10, 2], heading 90 deg)"),
        "{e}"
    );
    parse(&format!(
        "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [10.0, 2.0]\nsize = [6.0, 0.2]\n"
    ))
    .expect("unturned it lies 1.9 m beside the goal");
    rejects(
        &minimal("start = [0.0, 0.0]", "start = [-50.0, 0.0]", ""),
        "agv.start",
        "[-50, 0] is outside world.bounds [-40, -25, 40, 25]",
    );
    let walls = "[world]\nbounds = [-5.0, -10.0, 9.0, 10.0]\nwalls = true\n";
    rejects(
        &format!("{MINIMAL}{REFLECTORS}{walls}"),
        "agv.goal",
        "[10, 0] is outside world.bounds [-5, -10, 9, 10] (walls)",
    );
    let walls = "[world]\nbounds = [-0.3, -10.0, 20.0, 10.0]\nwalls = true\n";
    rejects(
        &format!("{MINIMAL}{REFLECTORS}{walls}"),
        "agv.start",
        "is 0.30 m from the walls",
    );
    // The goal 2 cm from a box: the axle cannot come within the 0.25 m
    // tolerance with the footprint's 0.3 m half width.
    rejects(
        &format!("{MINIMAL}{}", boxed([10.0, 0.52], [2.0, 1.0])),
        "agv.goal",
        "is 0.02 m from obstacles[0] (box 2 x 1 m at [10, 0.52])",
    );
    // Close but free: loads.
    parse(&format!(
        "{MINIMAL}{}{}",
        boxed([0.0, 1.2], [2.0, 1.2]),
        boxed([10.0, 0.6], [2.0, 1.0])
    ))
    .expect("0.6 m and 0.1 m clear");
    // A moving obstacle over the goal at t = 0 is no reason.
    parse(&format!(
        "{MINIMAL}{}velocity = [0.0, 1.0]\n",
        disc([10.0, 0.0], 0.3)
    ))
    .expect("it moves away");
}

#[test]
fn warns_when_no_nav_fix_is_possible_on_the_straight_route() {
    assert_eq!(
        parse(&format!("{MINIMAL}{REFLECTORS}"))
            .expect("ok")
            .warnings(),
        Vec::<String>::new()
    );
    assert_eq!(parse(MINIMAL).expect("ok").warnings(), Vec::<String>::new());
    // All 40 m or more from the route: out of the NAV-200's 28.5 m.
    let far = "[[reflectors]]\nat = [0.0, 40.0]\n[[reflectors]]\nat = [10.0, 40.0]\n[[reflectors]]\nat = [0.0, -40.0]\n";
    let w = parse(&format!("{MINIMAL}{far}")).expect("legal").warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].starts_with("reflectors: no NAV-200 fix anywhere on the straight route"),
        "{w:?}"
    );
    // In range, but a long rack hides the two on its far side.
    let rack = "[[obstacles]]\nshape = \"box\"\ncenter = [5.0, 4.0]\nsize = [50.0, 0.4]\n";
    let w = parse(&format!("{MINIMAL}{REFLECTORS}{rack}"))
        .expect("legal")
        .warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("no NAV-200 fix anywhere") && w[0].contains("line of sight"),
        "{w:?}"
    );
    // Three near the start only: the last 15 m of a 36 m route have
    // none, but a gap is dead-reckoned through: no warning.
    let near = "[[reflectors]]\nat = [-5.0, 5.0]\n[[reflectors]]\nat = [-5.0, -5.0]\n[[reflectors]]\nat = [-8.0, 0.0]\n";
    let text = format!(
        "{}{near}",
        MINIMAL.replace("goal = [10.0, 0.0]", "goal = [36.0, 0.0]")
    );
    assert_eq!(
        parse(&text).expect("legal").warnings(),
        Vec::<String>::new()
    );
    // Moved on so that the start is out of their range too: none anywhere.
    let text = format!(
        "{}{near}",
        MINIMAL
            .replace("start = [0.0, 0.0]", "start = [21.0, 0.0]")
            .replace("goal = [10.0, 0.0]", "goal = [36.0, 0.0]")
    );
    let w = parse(&text).expect("legal").warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains(
            "(15.0 m): at every point of it fewer than 3 of the 3 reflectors are within 1.2-28.5 m"
        ),
        "{w:?}"
    );
}

#[test]
fn warns_when_the_goal_is_farther_than_the_time_limit_allows() {
    // 10 m less the 0.25 m tolerance at 0.25 m/s: 39 s.
    let text = |t: &str| MINIMAL.replace("[agv]\n", &format!("time_limit_s = {t}\n[agv]\n"));
    let w = parse(&text("30.0")).expect("legal").warnings();
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].starts_with("time_limit_s: 30 s is too short"), "{w:?}");
    assert!(w[0].contains("39.0 s at cruise_speed 0.25 m/s"), "{w:?}");
    assert!(parse(&text("40.0")).expect("legal").warnings().is_empty());
}
