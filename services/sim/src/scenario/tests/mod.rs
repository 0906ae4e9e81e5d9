//! The scenario format's tests: reading (here), the value checks
//! (`values`), the geometric checks and warnings of `crate::scenario_check`
//! (`checks`).
use super::*;
use std::path::{Path, PathBuf};

mod checks;
mod values;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/scenarios")
}

fn parse(text: &str) -> Result<Scenario, ScenarioError> {
    Scenario::from_toml(text, Path::new("t.toml"))
}

const MINIMAL: &str = "format = 1\nname = \"m\"\n[agv]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n";

#[test]
fn every_thesis_scenario_parses_unchanged() {
    for name in ["thesis-static", "thesis-transversal", "thesis-longitudinal"] {
        let s = Scenario::load(&scenarios_dir().join(format!("{name}.toml"))).expect(name);
        assert_eq!(s.name, name);
        assert_eq!(s.reflectors.len(), 12);
    }
    let t = Scenario::load(&scenarios_dir().join("thesis-transversal.toml")).expect("load");
    let person = t
        .obstacles
        .iter()
        .find(|o| o.is_moving())
        .expect("a person");
    assert_eq!(person.shape, Shape::Disc { radius: 0.3 });
    // Still until 78 s, then 0.3 m/s along +y.
    assert_eq!(person.state_at(50.0), ([0.0, -6.0], [0.0, 0.0]));
    let (p, v) = person.state_at(88.0);
    assert!((p[1] - -3.0).abs() < 1e-9 && v == [0.0, 0.3], "{p:?} {v:?}");
}

#[test]
fn typos_and_bad_values_name_the_key() {
    let e = parse(&format!("{MINIMAL}cruise_sped = 0.3\n")).expect_err("typo");
    assert_eq!(e.key, "agv.cruise_sped");
    assert!(
        e.to_string()
            .starts_with("t.toml: agv.cruise_sped: unknown field"),
        "{e}"
    );
    let e = parse(&format!("{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [1.0, 1.0]\nradius = 0.3\n[[obstacles]]\nshape = \"disc\"\ncenter = [1.0, 1.0]\nradus = 0.3\n")).expect_err("typo");
    assert_eq!(e.key, "obstacles[1].radus");
    let e = parse(&format!(
        "{MINIMAL}[[obstacles]]\nshape = \"cone\"\ncenter = [1.0, 1.0]\n"
    ))
    .expect_err("shape");
    assert_eq!(e.key, "obstacles[0].shape");
    let e = parse(&format!(
        "{MINIMAL}[[obstacles]]\nshape = \"box\"\ncenter = [1.0, 1.0]\n"
    ))
    .expect_err("size");
    assert_eq!(e.key, "obstacles[0].size");
    let e = parse("format = 2\nname = \"m\"\n").expect_err("format");
    assert_eq!(e.key, "format");
    let e = parse(&MINIMAL.replace("goal = [10.0, 0.0]\n", "")).expect_err("goal");
    assert_eq!(e.key, "agv.goal");
    let e = parse(&format!("{MINIMAL}max_speed = 0.1\n")).expect_err("cruise above max");
    assert_eq!(e.key, "agv.cruise_speed");
}

#[test]
fn defaults_and_paths() {
    let s = parse(MINIMAL).expect("minimal");
    assert_eq!(s.time_limit_s, 600.0);
    assert_eq!(s.start_heading_rad, 0.0);
    assert!(!s.reflectors.is_empty(), "a default ring");
    let s = parse(&format!("{MINIMAL}[[obstacles]]\nshape = \"disc\"\ncenter = [0.0, -6.0]\nradius = 0.3\npath = [[0.0, 6.0]]\nspeed = 1.0\nloop = true\n")).expect("path");
    let o = &s.obstacles[0];
    assert_eq!(o.state_at(6.0).0, [0.0, 0.0]);
    assert_eq!(o.state_at(12.0).0, [0.0, 6.0]);
    let (p, v) = o.state_at(18.0);
    assert_eq!(p, [0.0, 0.0]);
    assert_eq!(v, [0.0, -1.0]);
}

/// Four reflectors around the MINIMAL route (0, 0) -> (10, 0), 8 m off it.
const REFLECTORS: &str = "[[reflectors]]\nat = [0.0, 8.0]\n[[reflectors]]\nat = [10.0, 8.0]\n[[reflectors]]\nat = [0.0, -8.0]\n[[reflectors]]\nat = [10.0, -8.0]\n";

/// MINIMAL with its [agv] lines changed and `rest` after it.
fn minimal(agv_from: &str, agv_to: &str, rest: &str) -> String {
    format!("{}{rest}", MINIMAL.replace(agv_from, agv_to))
}

fn err(text: &str) -> ScenarioError {
    match parse(text) {
        Ok(s) => panic!("accepted: {s:?}\n---\n{text}"),
        Err(e) => e,
    }
}

/// `err` and check the key and a part of the reason.
fn rejects(text: &str, key: &str, reason: &str) {
    let e = err(text);
    assert_eq!(e.key, key, "{e}\n---\n{text}");
    assert!(
        e.reason.contains(reason),
        "{e:?} lacks {reason:?}\n---\n{text}"
    );
}

#[test]
fn explicitly_empty_reflectors_are_rejected_and_absent_ones_are_the_default_ring() {
    rejects(
        "format = 1\nname = \"m\"\nreflectors = []\n[agv]\nstart = [0.0, 0.0]\ngoal = [10.0, 0.0]\n",
        "reflectors",
        "empty; omit the key for the default ring, or give at least 3",
    );
    let s = parse(MINIMAL).expect("absent");
    assert!(s.reflectors_default);
    assert_eq!(s.reflectors, default_reflectors(s.bounds));
    let s = parse(&format!("{MINIMAL}{REFLECTORS}")).expect("given");
    assert!(!s.reflectors_default);
    assert_eq!(s.reflectors.len(), 4);
}

/// Every scenario of the repo loads; the thesis ones without a warning.
#[test]
fn every_repo_scenario_loads() {
    let mut seen = 0;
    for entry in std::fs::read_dir(scenarios_dir())
        .expect("tests/scenarios")
        .flatten()
    {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let warnings = s.warnings();
            for w in &warnings {
                eprintln!("{}: warning: {w}", path.display());
            }
            if s.name.starts_with("thesis-") {
                assert!(warnings.is_empty(), "{}: {warnings:?}", s.name);
            }
            seen += 1;
        }
    }
    assert!(seen >= 3, "{seen}");
}
