//! `agv stop` and `agv release`: the operator's emergency stop, latched in
//! the wheel loop until an explicit release, whatever the planner or a jog
//! tool says.
//!
//! The request goes on `safety/stop` (its own topic, with publisher slots to
//! spare, so it gets through while the planner and the launcher are up)
//! and is kept on record in the domain's run directory, so a wheel loop
//! restarted while the stop is latched starts latched. Both commands wait
//! for the wheel loop to confirm (its `wheels/state` latch bits).
use crate::cli::{Common, StopArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::clock::Clock;
use agv_shared::domain::Domain;
use agv_shared::msg::{LATCH_OPERATOR, StopAction, StopRequest, StopSource};
use agv_shared::topics;
use agv_shared::transport::{Publisher, Subscriber};
use core::time::Duration;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// The record of a latched operator stop.
fn record_path(domain: &Domain) -> PathBuf {
    domain.run_dir().join("operator-stop")
}

/// What the record says, if an operator stop is latched in `domain`.
pub fn latched(domain: &Domain) -> Option<String> {
    std::fs::read_to_string(record_path(domain))
        .ok()
        .map(|t| t.trim().to_owned())
}

/// `agv stop`: latch, record, wait for the wheel loop to confirm.
pub fn stop(common: &Common, args: &StopArgs) -> Outcome {
    let ctx = Context::open(common, "agv-stop")?;
    // On record first: if the wheel loop restarts right now, it starts
    // latched.
    write_record(&ctx.domain).map_err(exit::runtime)?;
    request(&ctx, StopAction::Latch, args.wait)
}

/// `agv release`: remove the record, release, wait for the confirmation.
pub fn release(common: &Common, args: &StopArgs) -> Outcome {
    let ctx = Context::open(common, "agv-release")?;
    match std::fs::remove_file(record_path(&ctx.domain)) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => {
            return Err(exit::runtime(anyhow::anyhow!(
                "removing the stop record {}: {e}",
                record_path(&ctx.domain).display()
            )));
        }
    }
    request(&ctx, StopAction::Release, args.wait)
}

/// Publishes the request until the wheel loop's state shows it applied.
fn request(ctx: &Context, action: StopAction, wait: Duration) -> Outcome {
    let mut out = Publisher::new(&ctx.node, &topics::STOP_REQUEST).map_err(exit::runtime)?;
    let states = Subscriber::polling(&ctx.node, &topics::WHEELS_STATE).map_err(exit::runtime)?;
    let want_latched = action == StopAction::Latch;
    let deadline = Instant::now() + wait;
    loop {
        out.publish(
            StopRequest {
                requester_pid: std::process::id(),
                action: action.into(),
                source: StopSource::Operator.into(),
                ..StopRequest::default()
            },
            ctx.clock.now(),
        )
        .map_err(exit::runtime)?;
        let mut confirmed = false;
        states
            .drain(|s| confirmed = (s.latches & LATCH_OPERATOR != 0) == want_latched)
            .map_err(exit::runtime)?;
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
    }
}

fn write_record(domain: &Domain) -> anyhow::Result<()> {
    domain.ensure_run_dir()?;
    let path = record_path(domain);
    let tmp = path.with_extension("tmp");
    let text = format!(
        "latched by pid {} at {} s since the epoch\n",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs())
    );
    // Written whole, then renamed: a reader never sees half a record.
    std::fs::write(&tmp, text).map_err(|e| anyhow::anyhow!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, &path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    Ok(())
}
