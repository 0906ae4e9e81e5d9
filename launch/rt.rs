//! Real-time plumbing for the wheel loop: an absolute periodic timer on
//! CLOCK_MONOTONIC (clock_nanosleep with TIMER_ABSTIME, so lateness does not
//! accumulate; a WaitSet timeout has 1 ms resolution and would), SCHED_FIFO,
//! CPU affinity, mlockall and a pre-faulted stack. Each call reports failure
//! instead of aborting: on a development machine without privileges the
//! loop still runs, and says what it could not get.
use agv_shared::msg::{JITTER_BUCKET_BOUNDS_NS, JITTER_BUCKETS};

fn timespec(ns: u64) -> libc::timespec {
    libc::timespec {
        tv_sec: (ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (ns % 1_000_000_000) as libc::c_long,
    }
}

/// A periodic deadline schedule with jitter and overrun accounting.
#[derive(Debug)]
pub struct PeriodicTimer {
    period_ns: u64,
    next_ns: u64,
    /// Wake-ups per lateness bucket.
    pub histogram: [u64; JITTER_BUCKETS],
    /// Largest lateness, ns.
    pub max_late_ns: u64,
    /// Periods skipped because a cycle ran a full period late or more.
    pub overruns: u64,
}

impl PeriodicTimer {
    /// First deadline one period after `start_ns`.
    pub fn new(period_ns: u64, start_ns: u64) -> Self {
        Self {
            period_ns,
            next_ns: start_ns + period_ns,
            histogram: [0; JITTER_BUCKETS],
            max_late_ns: 0,
            overruns: 0,
        }
    }

    /// Sleeps until the next deadline; returns it (the cycle's nominal
    /// time) after recording how late the wake-up was.
    pub fn wait(&mut self) -> u64 {
        let deadline = timespec(self.next_ns);
        // SAFETY: a valid timespec; EINTR is retried below by re-checking.
        loop {
            let rc = unsafe {
                libc::clock_nanosleep(
                    libc::CLOCK_MONOTONIC,
                    libc::TIMER_ABSTIME,
                    &deadline,
                    core::ptr::null_mut(),
                )
            };
            if rc != libc::EINTR {
                break;
            }
            if agv_shared::clock::MonotonicClock::now_ns() >= self.next_ns {
                break;
            }
        }
        let now = agv_shared::clock::MonotonicClock::now_ns();
        let nominal = self.next_ns;
        self.record(now.saturating_sub(nominal));
        self.next_ns += self.period_ns;
        if now >= self.next_ns {
            // A full period late: skip the missed deadlines rather than
            // running a burst of catch-up cycles.
            let missed = (now - self.next_ns) / self.period_ns + 1;
            self.overruns += missed;
            self.next_ns += missed * self.period_ns;
        }
        nominal
    }

    /// Adds one lateness observation.
    pub fn record(&mut self, late_ns: u64) {
        let bucket = JITTER_BUCKET_BOUNDS_NS
            .iter()
            .position(|&bound| late_ns <= bound)
            .unwrap_or(JITTER_BUCKETS - 1);
        self.histogram[bucket] += 1;
        self.max_late_ns = self.max_late_ns.max(late_ns);
    }
}

/// What the process could set up.
#[derive(Debug, Default, Clone)]
pub struct RtSetup {
    /// Problems, for the log.
    pub warnings: Vec<String>,
}

/// Locks current and future memory so a page fault cannot stall a cycle.
pub fn lock_memory(setup: &mut RtSetup) {
    // SAFETY: plain syscall.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
        setup
            .warnings
            .push(format!("mlockall: {}", std::io::Error::last_os_error()));
    }
}

/// Touches `bytes` of stack now, so the cycle never faults a stack page.
pub fn prefault_stack(bytes: usize) {
    const CHUNK: usize = 4096;
    fn touch(depth: usize) {
        let mut page = [0u8; CHUNK];
        // Keep the page from being optimised away.
        std::hint::black_box(&mut page);
        if depth > 1 {
            touch(depth - 1);
        }
    }
    touch(bytes / CHUNK);
}

/// Switches this thread to SCHED_FIFO at `priority` (1-99).
pub fn set_fifo(priority: i32, setup: &mut RtSetup) {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: plain syscall on the calling thread.
    if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
        setup.warnings.push(format!(
            "SCHED_FIFO {priority}: {}",
            std::io::Error::last_os_error()
        ));
    }
}

/// Asks the kernel's PM QoS for wake-up latencies of at most `us` while
/// the returned file is open: with 0, idle CPUs poll instead of halting.
/// On this VM an idle vCPU's wake-up from a halt put the SCHED_FIFO loop's
/// p99 lateness at <= 1 ms against cyclictest's 56 us (which holds 0 by
/// default); held, the loop's p99 was <= 50 us (BENCHMARKS.md).
pub fn hold_cpu_dma_latency(us: u32, setup: &mut RtSetup) -> Option<std::fs::File> {
    use std::io::Write;
    let request = i32::try_from(us).unwrap_or(i32::MAX).to_ne_bytes();
    match std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/cpu_dma_latency")
        .and_then(|mut f| f.write_all(&request).map(|()| f))
    {
        Ok(f) => Some(f),
        Err(e) => {
            setup
                .warnings
                .push(format!("/dev/cpu_dma_latency {us} us: {e}"));
            None
        }
    }
}

/// The CPU set holding only `cpu` (the launcher builds it before a fork,
/// where nothing may allocate).
pub fn cpu_set(cpu: usize) -> libc::cpu_set_t {
    // SAFETY: cpu_set_t is plain data; CPU_SET bounds-checks against its size.
    unsafe {
        let mut set: libc::cpu_set_t = core::mem::zeroed();
        // A CPU beyond the set's bits stays an empty set (the kernel
        // refuses it, EINVAL) instead of indexing out of bounds.
        if cpu < 8 * core::mem::size_of::<libc::cpu_set_t>() {
            libc::CPU_SET(cpu, &mut set);
        }
        set
    }
}

/// Pins the calling thread (0) or process to `set`; the OS error if not.
pub fn set_affinity(set: &libc::cpu_set_t) -> std::io::Result<()> {
    // SAFETY: plain syscall with a valid set of its declared size; only
    // async-signal-safe calls, so usable between fork and exec.
    if unsafe { libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), set) } != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// Pins this thread to `cpu`.
pub fn pin_cpu(cpu: usize, setup: &mut RtSetup) {
    if let Err(e) = set_affinity(&cpu_set(cpu)) {
        setup.warnings.push(format!("affinity cpu {cpu}: {e}"));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lateness_lands_in_its_bucket() {
        let mut t = PeriodicTimer::new(1_000_000, 0);
        t.record(5_000);
        t.record(15_000);
        t.record(15_000);
        t.record(3_000_000_000);
        assert_eq!(t.histogram[0], 1);
        assert_eq!(t.histogram[1], 0);
        assert_eq!(t.histogram[2], 2);
        assert_eq!(t.histogram[JITTER_BUCKETS - 1], 1);
        assert_eq!(t.max_late_ns, 3_000_000_000);
    }

    #[test]
    fn timer_keeps_an_absolute_schedule() {
        let start = agv_shared::clock::MonotonicClock::now_ns();
        let mut t = PeriodicTimer::new(1_000_000, start);
        let mut previous = start;
        for _ in 0..20 {
            let nominal = t.wait();
            // Deadlines are whole periods apart whatever the lateness.
            assert_eq!((nominal - start) % 1_000_000, 0);
            assert!(nominal > previous);
            previous = nominal;
        }
        assert!(agv_shared::clock::MonotonicClock::now_ns() >= previous);
    }
}
