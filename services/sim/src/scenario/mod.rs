//! Scenario files, format v1 (SCENARIOS.md): read strictly (an unknown or
//! misspelt key is an error, never a silent default), then validated, so
//! every error names the file, the key and the reason. The raw serde types
//! mirror the file; the public types are what the simulators use.
//!
//! Files: `types` (what a scenario is once read), `raw` (the serde mirror
//! of the file), `load` ([`Scenario::load`]: reading and validating),
//! `validate` (the value checks and their limits, message formatting),
//! `obstacle` (an obstacle from the file), `motion` (where it is at a
//! time), `defaults` (the default bounds and reflector ring). The geometric
//! checks and warnings are `crate::scenario_check`'s.
mod defaults;
mod load;
mod motion;
mod obstacle;
mod raw;
mod types;
mod validate;

#[cfg(test)]
mod tests;

pub use defaults::default_reflectors;
pub use types::{Motion, Obstacle, RawSensors, Scenario, ScenarioError, Sensors, Shape};
pub(crate) use validate::{Fail, num, pt, quad};
