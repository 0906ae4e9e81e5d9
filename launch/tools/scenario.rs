//! `agv scenario FILE`: check a scenario and say what is in it.
use crate::exit::{self, Outcome};
use agv_sim::Scenario;
use std::path::Path;

/// Validates `file`; exit 1 with file, key and reason when it is wrong.
/// After the ok line, whether the reflectors are the default ring, and on
/// stderr each of [`Scenario::warnings`] as `warning: ...`.
pub fn run(file: &Path) -> Outcome {
    let s = Scenario::load(file).map_err(exit::config)?;
    let moving = s.obstacles.iter().filter(|o| o.is_moving()).count();
    println!(
        "{}: ok: {:?} from ({}, {}) to ({}, {}), {} obstacle(s) ({} moving), {} reflector(s), time limit {} s, seed {}",
        file.display(),
        s.name,
        s.start[0],
        s.start[1],
        s.goal[0],
        s.goal[1],
        s.obstacles.len(),
        moving,
        s.reflectors.len(),
        s.time_limit_s,
        s.seed
    );
    if s.reflectors_default {
        println!(
            "{}: reflectors: none in the file, so the default ring: {} every 12 m, 2 m inside world.bounds",
            file.display(),
            s.reflectors.len()
        );
    }
    // Legal but likely to fail a run: said, and still exit 0.
    for warning in s.warnings() {
        eprintln!("warning: {warning}");
    }
    Ok(())
}
