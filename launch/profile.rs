//! `agv profile`: the thesis' controller test, in process.
use crate::args::ProfileArgs;
use crate::exit::{self, Outcome};
use agv_shared::params::Params;
use agv_wheels::profile;
use agv_wheels::servo::ServoWeights;
use anyhow::Context as _;

/// Runs the profile, prints a summary, writes the report if asked.
pub fn run(args: &ProfileArgs) -> Outcome {
    let params = match &args.params {
        Some(path) => Params::load(path).map_err(exit::config)?,
        None => Params::default(),
    };
    let weights = ServoWeights {
        q_integral: args.q_integral,
        r_voltage: args.r_voltage,
    };
    let report = profile::run(&params, &weights).map_err(exit::config)?;
    println!(
        "profile: max speed error {:.3e} m/s, max heading error {:.3e} rad, peak {:.3} V, rise {}; servo kx [{:.6}, {:.4e}] ki {:.5} (|z|max {:.6})",
        report.max_speed_error_mps,
        report.max_heading_error_rad,
        report.peak_voltage_v,
        report
            .rise_time_s
            .map_or("-".to_owned(), |r| format!("{r:.3} s")),
        report.gains.kx[0],
        report.gains.kx[1],
        report.gains.ki,
        report.gains.spectral_radius,
    );
    if let Some(path) = &args.report {
        let text = serde_json::to_string(&report).map_err(exit::runtime)?;
        std::fs::write(path, text)
            .with_context(|| format!("writing {}", path.display()))
            .map_err(exit::runtime)?;
    }
    Ok(())
}
