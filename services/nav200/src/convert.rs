//! From the device's answer to agv's `pose/nav` sample: millimetres and
//! binary degrees to metres and radians, and every outcome said (a fix,
//! "no position", an error, a timeout) so that no consumer mistakes a stale
//! pose for a fresh one. The driver process and the reference simulation
//! both publish what this makes.
use crate::driver::Poll;
use crate::message::bdeg_to_rad;
use agv_shared::msg::{Header, NavPose, NavStatus};

/// The pose sample for `outcome`, stamped `stamp_ns` (see
/// [`measured_at_ns`]); `driver_errors` is the driver's error count.
pub fn to_nav_pose(outcome: &Poll, stamp_ns: u64, driver_errors: u32) -> NavPose {
    let mut pose = NavPose {
        header: Header { seq: 0, stamp_ns },
        driver_errors,
        ..NavPose::default()
    };
    match outcome {
        Poll::Position(p) if p.is_valid() => {
            pose.x_m = f64::from(p.x_mm) / 1000.0;
            pose.y_m = f64::from(p.y_mm) / 1000.0;
            pose.heading_rad = bdeg_to_rad(p.orientation);
            pose.quality = p.quality;
            pose.reflectors_used = p.reflectors;
            pose.status = NavStatus::Valid.into();
        }
        Poll::Position(p) => {
            pose.reflectors_used = p.reflectors;
            pose.status = NavStatus::NoPosition.into();
        }
        Poll::Error => pose.status = NavStatus::NoPosition.into(),
        Poll::Timeout => pose.status = NavStatus::Timeout.into(),
    }
    pose
}

/// When a polled fix was measured: the device measures on its own ~8 Hz
/// cycle and answers a request at the end of the cycle it falls in, with
/// that cycle's position, so a fix is as old as its reply's transfer, not
/// half the wait (stamping the midpoint between request and reply made
/// fixes up to 62 ms too old, and the fused pose lag the vehicle).
pub fn measured_at_ns(received_ns: u64) -> u64 {
    received_ns
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::message::{Position, rad_to_bdeg};

    #[test]
    fn a_fix_becomes_metres_and_radians() {
        let fix = Poll::Position(Position {
            x_mm: 12_345,
            y_mm: -678,
            orientation: rad_to_bdeg(1.0),
            quality: 50,
            reflectors: 4,
        });
        let pose = to_nav_pose(&fix, 7, 0);
        assert_eq!((pose.x_m, pose.y_m), (12.345, -0.678));
        assert!((pose.heading_rad - 1.0).abs() < 1e-3);
        assert_eq!(pose.status, u8::from(NavStatus::Valid));
        assert_eq!(pose.header.stamp_ns, 7);
    }

    #[test]
    fn no_position_and_timeouts_are_said() {
        let none = Poll::Position(Position {
            x_mm: 0,
            y_mm: 0,
            orientation: 0,
            quality: 0xFF,
            reflectors: 1,
        });
        assert_eq!(
            to_nav_pose(&none, 0, 0).status,
            u8::from(NavStatus::NoPosition)
        );
        assert_eq!(
            to_nav_pose(&Poll::Timeout, 0, 3).status,
            u8::from(NavStatus::Timeout)
        );
        assert_eq!(measured_at_ns(300), 300);
    }
}
