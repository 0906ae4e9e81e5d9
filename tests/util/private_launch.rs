//! `launch/sim.toml` with a run's own LMS-151 port and NAV-200 pty link, so
//! a mission never shares them with another one or a running system. Used
//! by the tests and, included by path, by the end-to-end benchmark.
use std::path::{Path, PathBuf};

/// Writes `dir/sim.toml`: the simulation launch file with the LMS-151 on
/// `port` and the NAV-200 link in `dir`, `edit` applied to its text.
pub fn private_sim_launch(dir: &Path, port: u16, edit: impl Fn(String) -> String) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/launch/sim.toml"))
        .expect("launch/sim.toml")
        .replace("127.0.0.1:2111", &format!("127.0.0.1:{port}"))
        .replace(
            "/tmp/agv-nav200",
            dir.join("nav200").to_str().expect("a UTF-8 path"),
        );
    let file = dir.join("sim.toml");
    std::fs::write(&file, edit(text)).expect("writing the launch file");
    file
}
