//! Starting a service as its own process: the same `agv` binary with
//! `agv run ...`, in its own process group (so a signal reaches the whole
//! service), dying with the launcher (PR_SET_PDEATHSIG), with the domain
//! and clock of the system, on the CPU its launch file gives it (any
//! service: where the pipeline's processes sit decides what a wake-up
//! costs, BENCHMARKS.md "CPU placement").
use crate::launchfile::ServiceSpec;
use std::os::unix::process::CommandExt;
use std::process::{Child, Command, Stdio};

/// Starts `spec` in `domain` with `clock` (`wall` or `sim`).
pub fn spawn(spec: &ServiceSpec, domain: &str, clock: &str) -> std::io::Result<Child> {
    let exe = std::env::current_exe()?;
    let mut cmd = Command::new(exe);
    cmd.arg("--domain")
        .arg(domain)
        .arg("--clock")
        .arg(clock)
        .arg("run");
    cmd.args(&spec.run);
    if let Some(p) = spec.rt_priority {
        cmd.arg("--rt-priority").arg(p.to_string());
    }
    cmd.env_remove("AGV_DOMAIN")
        .env_remove("AGV_CLOCK")
        .stdin(Stdio::null());
    // Built before the fork: nothing between fork and exec may allocate.
    let cpus = spec.cpu.map(|cpu| {
        // SAFETY: cpu_set_t is plain data; CPU_SET bounds-checks against
        // its size (the launch file's cpu is checked against the machine).
        unsafe {
            let mut set: libc::cpu_set_t = core::mem::zeroed();
            libc::CPU_SET(cpu, &mut set);
            set
        }
    });
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            if libc::setpgid(0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if let Some(set) = &cpus
                && libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), set) != 0
            {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.spawn()
}

/// Sends `signal` to the process group of `pid`.
pub fn signal_group(pid: u32, signal: i32) {
    // SAFETY: kill(2) on a group we created; an error only means it is gone.
    unsafe {
        libc::kill(-(pid as i32), signal);
    }
}
