//! Serving the emulated device on a pseudo-terminal: requests in, replies
//! out, position replies on the device's ~8 Hz measurement cycle. Where the
//! device is comes from the caller (`truth`): the plant's true pose, through
//! the world.
use crate::device::Device;
use crate::frame::{Frame, Framer};
use crate::serial::{Pty, wait_readable};
use std::io::{Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The device's measurement cycle (~8 Hz).
pub const CYCLE: Duration = Duration::from_millis(125);

/// Fault injection.
#[derive(Debug, Clone, Copy, Default)]
pub struct Faults {
    /// Junk bytes before every n-th reply.
    pub garbage_every: Option<u64>,
}

/// Serves `device` on `pty` until `stop`; `truth` gives (x m, y m,
/// heading rad) when a position is measured; `clock` is the run's time
/// since start (the measurement cycle is 125 ms of it, simulated or not);
/// `on_idle` runs at least every 50 ms. Returns the number of replies sent.
pub fn serve(
    pty: &mut Pty,
    device: &mut Device,
    mut truth: impl FnMut() -> (f64, f64, f64),
    faults: Faults,
    stop: &AtomicBool,
    clock: &dyn Fn() -> Duration,
    mut on_idle: impl FnMut(u64),
) -> std::io::Result<u64> {
    let mut framer = Framer::new();
    let mut replies = 0u64;
    let mut buf = [0u8; 512];
    while !stop.load(Ordering::Relaxed) {
        on_idle(replies);
        if !wait_readable(&pty.master, Duration::from_millis(50))? {
            continue;
        }
        let n = match pty.master.read(&mut buf) {
            Ok(n) => n,
            // No slave side open right now: wait for the driver.
            Err(e) if e.raw_os_error() == Some(libc::EIO) => {
                std::thread::sleep(Duration::from_millis(20));
                continue;
            }
            Err(e) => return Err(e),
        };
        let mut requests: Vec<Frame> = Vec::new();
        framer.push(&buf[..n], |f| requests.push(f));
        for request in requests {
            if request.mode == b'P' && matches!(request.function, b'P' | b'V' | b'v' | b'w') {
                // Answer at the end of the current measurement cycle.
                let cycles = clock().as_nanos() / CYCLE.as_nanos() + 1;
                let due = CYCLE * cycles as u32;
                let give_up = Instant::now() + Duration::from_secs(2);
                while clock() < due && !stop.load(Ordering::Relaxed) && Instant::now() < give_up {
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
            let reply = device.respond(&request, truth());
            replies += 1;
            if faults
                .garbage_every
                .is_some_and(|k| k > 0 && replies.is_multiple_of(k))
            {
                pty.master.write_all(b"\x00\x02\x09junk\xff")?;
            }
            let bytes = reply
                .encode()
                .map_err(|e| std::io::Error::other(e.to_string()))?;
            pty.master.write_all(&bytes)?;
        }
    }
    Ok(replies)
}
