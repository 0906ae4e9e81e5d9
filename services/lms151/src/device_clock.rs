//! The LMS-151's own microsecond clock mapped onto the host's, so a scan is
//! stamped when its first beam was measured rather than when its telegram
//! happened to arrive. Each telegram says, on the device's clock, when its
//! first beam was measured and when it was sent; receipt is sent plus a
//! delay that varies (the network, the host's scheduling, the driver's
//! reading). The least delayed telegram shows the offset between the
//! clocks best, so the offset is the smallest (receipt - sent) seen,
//! allowed to creep up by a drift bound (crystals differ by tens of ppm)
//! and taken up afresh when the device clock restarts. Pure: the driver
//! process and the reference simulation both use it.
use crate::scandata::ScanData;

/// How fast the offset may grow, ns per second of device time (100 ppm:
/// above a crystal's drift, far below a delivery's jitter).
const DRIFT_NS_PER_S: i128 = 100_000;
/// Telegrams this much later than the offset says ...
const LATE_NS: i128 = 100_000_000;
/// ... this many times in a row (1 s of scans): not a delay any more, the
/// mapping is wrong (a device that restarted within its first seconds, a
/// device swapped at the same address), so it is taken up afresh.
const LATE_STREAK: u32 = 25;
/// A device clock that jumps back, or ahead by more than this, restarted
/// (a power cycle, or the u32 microseconds wrapping after ~71 minutes
/// while the driver was away), us.
const JUMP_US: u64 = 10_000_000;

/// The mapping of one device's clock.
#[derive(Debug, Clone, Default)]
pub struct DeviceClock {
    /// Device time of the last telegram, unwrapped, us.
    last_us: Option<u64>,
    /// The raw u32 of the last telegram's transmission time.
    last_raw: u32,
    /// host ns - device ns.
    offset_ns: Option<i128>,
    /// Telegrams in a row later than [`LATE_NS`].
    late: u32,
}

impl DeviceClock {
    /// When `scan`'s first beam was measured, on the clock `received_ns`
    /// is on.
    pub fn first_beam_ns(&mut self, scan: &ScanData, received_ns: u64) -> u64 {
        let sent_us = self.unwrap(scan.time_of_transmission_us);
        let age_us = u64::from(
            scan.time_of_transmission_us
                .wrapping_sub(scan.time_since_start_us),
        );
        let seen = i128::from(received_ns) - i128::from(sent_us) * 1000;
        let offset = match (self.offset_ns, self.last_us) {
            (Some(offset), Some(last_us)) => {
                let since_us = i128::from(sent_us.saturating_sub(last_us));
                let allowed = offset + DRIFT_NS_PER_S * since_us / 1_000_000;
                self.late = if seen > allowed + LATE_NS {
                    self.late + 1
                } else {
                    0
                };
                if self.late >= LATE_STREAK {
                    self.late = 0;
                    seen
                } else {
                    allowed.min(seen)
                }
            }
            _ => seen,
        };
        self.offset_ns = Some(offset);
        self.last_us = Some(sent_us);
        let first_beam_ns = i128::from(sent_us.saturating_sub(age_us)) * 1000 + offset;
        // Never after receipt: a clock that ran fast is bounded by it.
        first_beam_ns.clamp(0, i128::from(received_ns)) as u64
    }

    /// The device's u32 microseconds as a running count; a restart (a jump
    /// back, or far ahead) drops the offset.
    fn unwrap(&mut self, raw: u32) -> u64 {
        let Some(last) = self.last_us else {
            self.last_raw = raw;
            return u64::from(raw);
        };
        let step = u64::from(raw.wrapping_sub(self.last_raw));
        self.last_raw = raw;
        if step > JUMP_US {
            self.offset_ns = None;
            self.last_us = None;
            return u64::from(raw);
        }
        last + step
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn telegram(first_us: u32, sent_us: u32) -> ScanData {
        let mut device = crate::emulator::Device::default();
        let source = &mut crate::emulator::UniformSource(1000);
        let mut scan = device.scan_data(source, true, std::time::Duration::ZERO);
        scan.time_since_start_us = first_us;
        scan.time_of_transmission_us = sent_us;
        scan
    }

    #[test]
    fn a_late_telegram_is_stamped_by_the_device_not_by_its_arrival() {
        let mut clock = DeviceClock::default();
        // Device time 1 s = host 5 s; the first telegram arrives on time.
        let host = |device_us: u64, delay_us: u64| 4_000_000_000 + (device_us + delay_us) * 1000;
        assert_eq!(
            clock.first_beam_ns(&telegram(970_000, 1_000_000), host(1_000_000, 0)),
            host(970_000, 0)
        );
        // The next one 8 ms late: stamped as measured (give or take the
        // drift bound, 4 us over 40 ms), not 8 ms late.
        let stamp = clock.first_beam_ns(&telegram(1_010_000, 1_040_000), host(1_040_000, 8_000));
        assert!(stamp.abs_diff(host(1_010_000, 0)) <= 4_000, "{stamp}");
    }

    #[test]
    fn an_early_arrival_shows_a_smaller_offset_and_is_taken_up() {
        let mut clock = DeviceClock::default();
        let _ = clock.first_beam_ns(&telegram(0, 30_000), 1_000_000_000);
        let stamp = clock.first_beam_ns(&telegram(40_000, 70_000), 1_030_000_000);
        // 10 ms less delay than the first: the clocks are 10 ms closer.
        assert_eq!(stamp, 1_000_000_000);
    }

    #[test]
    fn a_restarted_device_clock_is_taken_up_afresh() {
        let mut clock = DeviceClock::default();
        let _ = clock.first_beam_ns(&telegram(4_000_000_000, 4_000_030_000), 1_000_000_000);
        // Power cycle: the device counts from 0 again.
        let stamp = clock.first_beam_ns(&telegram(0, 30_000), 2_000_000_000);
        assert_eq!(stamp, 2_000_000_000 - 30_000_000);
    }

    #[test]
    fn a_device_restarted_within_its_first_seconds_is_taken_up_after_a_second_of_scans() {
        let mut clock = DeviceClock::default();
        // Device at 5 s of its clock; host at 100 s.
        let _ = clock.first_beam_ns(&telegram(4_970_000, 5_000_000), 100_000_000_000);
        // Power cycle: 20 s later (host) it is back, its clock at 8 s, a
        // step of 3 s the unwrap takes for time passing.
        let mut stamps = Vec::new();
        for k in 0..30u32 {
            let sent = 8_000_000 + k * 40_000;
            let host = 120_000_000_000 + u64::from(k) * 40_000_000;
            stamps.push((
                host,
                clock.first_beam_ns(&telegram(sent - 30_000, sent), host),
            ));
        }
        // At first stamped seconds early, then taken up: on time again.
        assert!(stamps[0].1 + 1_000_000_000 < stamps[0].0);
        let (host, stamp) = stamps[29];
        assert!(
            host - stamp <= 31_000_000,
            "{} ms early",
            (host - stamp) / 1_000_000
        );
    }

    #[test]
    fn the_stamp_is_never_after_the_receipt() {
        let mut clock = DeviceClock::default();
        let stamp = clock.first_beam_ns(&telegram(0, 30_000), 10_000_000);
        assert!(stamp <= 10_000_000);
    }
}
