//! `agv scenario FILE`: check a scenario and say what is in it.
use crate::exit::{self, Outcome};
use agv_sim::Scenario;
use std::path::Path;

/// Validates `file`; exit 1 with file, key and reason when it is wrong.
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
    Ok(())
}
