//! One way for every command to read its parameters: `--params FILE` (or
//! the thesis vehicle without one), then, where a scenario is run, the
//! scenario's settings applied by `agv_sim::tuning::params_for`.
use crate::exit::{self, Failure};
use agv_shared::params::Params;
use agv_sim::Scenario;
use std::path::Path;

/// The parameters in `file`, or the defaults.
pub fn load(file: Option<&Path>) -> Result<Params, Failure> {
    match file {
        Some(path) => Params::load(path).map_err(exit::config),
        None => Ok(Params::default()),
    }
}

/// The parameters in `file` tuned by the scenario in `scenario`, and the
/// scenario.
pub fn for_scenario(
    file: Option<&Path>,
    scenario: Option<&Path>,
) -> Result<(Params, Option<Scenario>), Failure> {
    let params = load(file)?;
    match scenario {
        Some(path) => {
            let scenario = Scenario::load(path).map_err(exit::config)?;
            Ok((
                agv_sim::tuning::params_for(&scenario, &params),
                Some(scenario),
            ))
        }
        None => Ok((params, None)),
    }
}
