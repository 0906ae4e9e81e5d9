//! Starting a service as its own process: the same `agv` binary with
//! `agv run ...`, in its own process group (so a signal reaches the whole
//! service), dying with the launcher (PR_SET_PDEATHSIG), with the domain
//! and clock of the system, on the CPU its launch file gives it (any
//! service: where the pipeline's processes sit decides what a wake-up
//! costs, BENCHMARKS.md "CPU placement").
use crate::supervisor::launchfile::ServiceSpec;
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
    let cpus = spec.cpu.map(crate::rt::cpu_set);
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        cmd.pre_exec(move || {
            if libc::setpgid(0, 0) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            match &cpus {
                Some(set) => crate::rt::set_affinity(set),
                None => Ok(()),
            }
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
