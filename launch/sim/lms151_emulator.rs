//! `agv run lms151-emulator`: an LMS-151 on TCP for the driver to talk to.
use crate::args::Lms151EmulatorArgs;
use crate::exit::{self, Outcome};
use agv_lms151::emulator::{Device, Faults, UniformSource, serve};
use anyhow::Context as _;
use std::net::TcpListener;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// Serves until SIGINT/SIGTERM.
pub fn run(args: &Lms151EmulatorArgs) -> Outcome {
    let listener = TcpListener::bind(&args.listen)
        .with_context(|| format!("listening on {}", args.listen))
        .map_err(exit::config)?;
    let stop = Arc::new(AtomicBool::new(false));
    // No iceoryx2 node here (the emulator is a device, not a service), so
    // SIGINT/SIGTERM are caught with a flag of its own.
    for signal in [libc::SIGINT, libc::SIGTERM] {
        signal_flag(signal, Arc::clone(&stop));
    }
    let range_mm = (args.uniform_range * 1000.0).round().clamp(16.0, 65_535.0) as u16;
    tracing::info!(listen = %args.listen, range_mm, "LMS-151 emulator listening");
    let mut device = Device::default();
    let started = std::time::Instant::now();
    let clock = move || started.elapsed();
    serve(
        &listener,
        &mut device,
        &mut UniformSource(range_mm),
        Faults {
            garbage_every: args.garbage_every,
        },
        &stop,
        &clock,
    )
    .map_err(exit::runtime)
}

static STOP_FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();

extern "C" fn on_signal(_: libc::c_int) {
    if let Some(flag) = STOP_FLAG.get() {
        flag.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

fn signal_flag(signal: libc::c_int, flag: Arc<AtomicBool>) {
    let _ = STOP_FLAG.set(flag);
    // SAFETY: the handler only stores to an atomic, which is
    // async-signal-safe.
    unsafe {
        libc::signal(signal, on_signal as *const () as libc::sighandler_t);
    }
}
