//! A scenario's say in the vehicle's parameters: its cruise and top speed,
//! goal tolerance and planning range. One function, used by `agv sim`,
//! `agv launch` (which hands every service the result) and `agv replay`,
//! so the simulation and the launched vehicle are tuned alike.
use crate::scenario::Scenario;
use agv_shared::params::Params;

/// `params` with the scenario's settings applied.
pub fn params_for(scenario: &Scenario, params: &Params) -> Params {
    let mut tuned = *params;
    tuned.planner.cruise_mps = scenario.cruise_speed;
    tuned.planner.max_speed_mps = scenario.max_speed;
    tuned.planner.goal_tolerance_m = scenario.goal_tolerance;
    tuned.planner.range_m = scenario.sensors.lms_max_range_m;
    tuned.lms151.range_max_m = scenario.sensors.lms_max_range_m;
    tuned
}
