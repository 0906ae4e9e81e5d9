//! `agv stop` and `agv release`: the operator's emergency stop, latched in
//! the wheel loop until an explicit release, whatever the planner or a jog
//! tool says.
//!
//! The request goes on `safety/stop` (its own topic, with publisher slots to
//! spare, so it gets through while the planner and the launcher are up)
//! and is kept on record beside the domain's directory, so a wheel loop
//! restarted while the stop is latched starts latched, and cleaning the
//! domain keeps it. Each request carries the moment its process decided: a
//! release counts only if decided after the newest latch. Both commands
//! publish first and then wait for the wheel loop to confirm (its
//! `wheels/state` latch bits).
use crate::args::{Common, StopArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::{Clock, MonotonicClock};
use agv_shared::domain::Domain;
use agv_shared::msg::{LATCH_OPERATOR, StopAction, StopRequest, StopSource};
use agv_shared::topics;
use agv_shared::transport::{Publisher, Subscriber};
use core::time::Duration;
use std::io::Write as _;
use std::time::Instant;

/// The operator's stop on record in `domain`: when it was decided (ns,
/// CLOCK_MONOTONIC) and the record's text. An unreadable record still
/// latches (decided "now": only a later release undoes it).
pub fn latched(domain: &Domain) -> Option<(u64, String)> {
    let text = std::fs::read_to_string(domain.operator_stop_record()).ok()?;
    let issued_ns = text
        .split_whitespace()
        .find_map(|w| w.strip_prefix("issued_ns="))
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(MonotonicClock::now_ns);
    Some((issued_ns, text.trim().to_owned()))
}

/// `agv stop`: record, latch, wait for the wheel loop to confirm.
pub fn stop(common: &Common, args: &StopArgs) -> Outcome {
    let issued_ns = MonotonicClock::now_ns();
    let ctx = Context::open(common, "agv-stop")?;
    // On record first: if the wheel loop restarts right now, it starts
    // latched.
    write_record(&ctx.domain, issued_ns).map_err(exit::runtime)?;
    request(&ctx, StopAction::Latch, issued_ns, args.wait)
}

/// `agv release`: remove the record, release, wait for the confirmation.
pub fn release(common: &Common, args: &StopArgs) -> Outcome {
    let issued_ns = MonotonicClock::now_ns();
    let ctx = Context::open(common, "agv-release")?;
    let record = ctx.domain.operator_stop_record();
    match std::fs::remove_file(&record) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => {
            return Err(exit::runtime(anyhow::anyhow!(
                "removing the stop record {}: {e}",
                record.display()
            )));
        }
    }
    request(&ctx, StopAction::Release, issued_ns, args.wait)
}

/// Publishes the request until the wheel loop's state shows it applied.
fn request(ctx: &Context, action: StopAction, issued_ns: u64, wait: Duration) -> Outcome {
    let mut out = Publisher::new(&ctx.node, &topics::STOP_REQUEST).map_err(exit::runtime)?;
    let sample = StopRequest {
        issued_ns,
        requester_pid: std::process::id(),
        action: action.into(),
        source: StopSource::Operator.into(),
        ..StopRequest::default()
    };
    out.publish(sample, ctx.clock.now())
        .map_err(exit::runtime)?;
    // The request is out; the confirmation is only for the operator (a
    // full `wheels/state` must not keep the request from going out).
    let states = Subscriber::polling(&ctx.node, &topics::WHEELS_STATE)
        .inspect_err(|e| tracing::warn!("cannot watch for the confirmation: {e}"))
        .ok();
    let want_latched = action == StopAction::Latch;
    let deadline = Instant::now() + wait;
    loop {
        let mut confirmed = false;
        if let Some(states) = &states {
            states
                .drain(|s| confirmed = (s.latches & LATCH_OPERATOR != 0) == want_latched)
                .map_err(exit::runtime)?;
        }
        if confirmed {
            let _ = writeln!(
                std::io::stdout(),
                "{}",
                if want_latched {
                    "operator stop latched: the vehicle is stopping and stays stopped until `agv release`"
                } else {
                    "operator stop released: the vehicle drives again on the next valid command"
                }
            );
            return Ok(());
        }
        if Instant::now() >= deadline || !ctx.keep_running(Duration::from_millis(10)) {
            return Err(exit::runtime(anyhow::anyhow!(
                "no wheel loop in domain {} confirmed the {} within {wait:?}{}",
                ctx.domain.name(),
                if want_latched { "stop" } else { "release" },
                if want_latched {
                    "; the stop is on record and a wheel loop starting now starts stopped"
                } else {
                    "; the record is removed"
                }
            )));
        }
        out.publish(sample, ctx.clock.now())
            .map_err(exit::runtime)?;
    }
}

fn write_record(domain: &Domain, issued_ns: u64) -> anyhow::Result<()> {
    domain.ensure_root()?;
    let path = domain.operator_stop_record();
    let tmp = std::path::PathBuf::from(format!("{}.tmp", path.display()));
    let text = format!(
        "issued_ns={issued_ns} pid={} at_unix_s={}\n",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs())
    );
    // Written whole (owner-only), then renamed: a reader never sees half a
    // record.
    {
        use std::os::unix::fs::OpenOptionsExt as _;
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .mode(0o600)
            .open(&tmp)
            .map_err(|e| anyhow::anyhow!("{}: {e}", tmp.display()))?;
        file.write_all(text.as_bytes())
            .map_err(|e| anyhow::anyhow!("{}: {e}", tmp.display()))?;
    }
    std::fs::rename(&tmp, &path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(())
}
