//! `launch/sim.toml` for one run, with `edit` applied. The file's device
//! endpoints (`{lms_port}`, `{nav_link}`) are chosen per domain by `agv
//! launch` itself, so missions never share them. Used by the tests and,
//! included by path, by the end-to-end benchmark.
use std::path::{Path, PathBuf};

/// Writes `dir/sim.toml`: the simulation launch file, `edit` applied to
/// its text.
pub fn private_sim_launch(dir: &Path, edit: impl Fn(String) -> String) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/launch/sim.toml")).expect("launch/sim.toml");
    let file = dir.join("sim.toml");
    std::fs::write(&file, edit(text)).expect("writing the launch file");
    file
}
