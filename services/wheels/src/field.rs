//! The protective field: a rectangle ahead of the vehicle whose length is
//! the stopping distance at the current speed plus a margin. Any valid
//! return inside it stops the vehicle, whatever the planner says (defence
//! in depth: a dead or wrong planner cannot drive into something).
use agv_shared::msg::ScanFrame;

/// Field geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldConfig {
    /// Distance from the axle to the front of the footprint, m.
    pub front_m: f64,
    /// Half the footprint width, m.
    pub half_width_m: f64,
    /// Added ahead of the stopping distance, m.
    pub margin_m: f64,
    /// Added on each side, m.
    pub side_margin_m: f64,
    /// Deceleration assumed for the stopping distance, m/s^2.
    pub decel_mps2: f64,
    /// Returns needed inside the field before it triggers (one noisy
    /// return must not stop the vehicle).
    pub min_points: usize,
}

/// The field's length ahead of the front at `speed`, m.
pub fn field_length(config: &FieldConfig, speed: f64) -> f64 {
    let v = speed.max(0.0);
    v * v / (2.0 * config.decel_mps2) + config.margin_m
}

/// Counts the valid returns of `scan` inside the field at `speed`.
pub fn intrusions(config: &FieldConfig, scan: &ScanFrame, speed: f64) -> usize {
    let x_max = config.front_m + field_length(config, speed);
    let y_max = config.half_width_m + config.side_margin_m;
    let (mx, my) = (f64::from(scan.mount_x_m), f64::from(scan.mount_y_m));
    let mut inside = 0;
    for i in 0..scan.len() {
        let Some(range) = scan.valid_range_m(i) else {
            continue;
        };
        let angle = f64::from(scan.angle_rad(i));
        let x = mx + f64::from(range) * angle.cos();
        let y = my + f64::from(range) * angle.sin();
        // Points inside the footprint itself are the vehicle (or a
        // mounting artefact): the field starts at the front.
        if x >= config.front_m && x <= x_max && y.abs() <= y_max {
            inside += 1;
        }
    }
    inside
}

/// True when the field is violated.
pub fn triggered(config: &FieldConfig, scan: &ScanFrame, speed: f64) -> bool {
    intrusions(config, scan, speed) >= config.min_points
}

#[cfg(test)]
mod tests {
    use super::*;
    use agv_shared::msg::BeamStatus;

    fn config() -> FieldConfig {
        FieldConfig {
            front_m: 0.5,
            half_width_m: 0.3,
            margin_m: 0.3,
            side_margin_m: 0.1,
            decel_mps2: 0.5,
            min_points: 2,
        }
    }

    /// A scan from a scanner at the front seeing a wall across the path at
    /// `x_wall` (vehicle frame); beams that miss it have no echo.
    fn wall_at(x_wall: f32) -> ScanFrame {
        let mut scan = ScanFrame {
            start_angle_rad: -135f32.to_radians(),
            angle_step_rad: 0.5f32.to_radians(),
            count: 541,
            mount_x_m: 0.45,
            ..ScanFrame::default()
        };
        for i in 0..541 {
            let cos = scan.angle_rad(i).cos();
            if cos > 0.05 {
                scan.ranges_m[i] = (x_wall - scan.mount_x_m) / cos;
                scan.beam_status[i] = BeamStatus::Valid.into();
            } else {
                scan.beam_status[i] = BeamStatus::NoEcho.into();
            }
        }
        scan
    }

    #[test]
    fn field_grows_with_the_stopping_distance() {
        let c = config();
        assert_eq!(field_length(&c, 0.0), 0.3);
        assert!((field_length(&c, 0.5) - 0.55).abs() < 1e-12);
        // A wall 0.45 m ahead of the front: inside at 0.5 m/s, outside at rest.
        let scan = wall_at(0.95);
        assert!(triggered(&c, &scan, 0.5));
        assert!(!triggered(&c, &scan, 0.0));
    }

    #[test]
    fn far_or_invalid_returns_do_not_trigger() {
        let c = config();
        assert!(!triggered(&c, &wall_at(5.0), 0.5));
        // Beside the footprint is not ahead of it.
        assert!(!triggered(&c, &wall_at(0.3), 0.5));
        let mut blind = wall_at(0.9);
        blind.beam_status = [BeamStatus::NoEcho.into(); agv_shared::msg::SCAN_CAPACITY];
        assert!(!triggered(&c, &blind, 0.5));
    }
}
