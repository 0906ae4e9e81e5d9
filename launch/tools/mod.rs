//! Tools that look into a running domain.
pub mod clean;
pub mod echo;
pub mod goal;
pub mod hz;
pub mod scenario;
pub mod sim;
pub mod status;
pub mod stop;
pub mod topics;

use crate::exit::{self, Failure};
use agv_shared::topics as registry;

/// The error for a topic name that does not exist.
pub(crate) fn unknown_topic(name: &str) -> Failure {
    exit::config(anyhow::anyhow!(
        "unknown topic {name:?}; topics are: {}",
        registry::ALL.join(", ")
    ))
}

use crate::context::Context;
use agv_shared::msg::Sample;
use agv_shared::transport::{Input, Subscriber, TransportError, Wake, wait_loop};
use core::ops::ControlFlow;
use core::time::Duration;

/// Follows `sub`: `on_sample` for every sample, `on_tick` every `tick`,
/// until SIGINT/SIGTERM or a callback breaks. Sleeps on events where the
/// topic notifies and polls every millisecond where it does not.
pub(crate) fn follow<T: Sample>(
    ctx: &Context,
    sub: &Subscriber<T>,
    tick: Duration,
    mut on_sample: impl FnMut(&T) -> ControlFlow<()>,
    mut on_tick: impl FnMut() -> ControlFlow<()>,
) -> Result<(), TransportError> {
    let mut drain = |sub: &Subscriber<T>| -> Result<ControlFlow<()>, TransportError> {
        let mut flow = ControlFlow::Continue(());
        sub.drain(|s| {
            if flow.is_continue() {
                flow = on_sample(s);
            }
        })?;
        Ok(flow)
    };
    // A sample that was already there (history) arrives before any event.
    if drain(sub)?.is_break() {
        return Ok(());
    }
    if sub.listener().is_some() {
        let mut failure = None;
        wait_loop(
            &[(sub as &dyn Input, None)],
            Some(tick),
            |wake| match wake {
                Wake::Data(_) => match drain(sub) {
                    Ok(flow) => flow,
                    Err(e) => {
                        failure = Some(e);
                        ControlFlow::Break(())
                    }
                },
                Wake::Tick => on_tick(),
                Wake::PublisherGone(_) | Wake::Missed(_) => ControlFlow::Continue(()),
            },
        )?;
        return failure.map_or(Ok(()), Err);
    }
    let mut next_tick = std::time::Instant::now() + tick;
    while ctx.keep_running(Duration::from_millis(1)) {
        if drain(sub)?.is_break() {
            return Ok(());
        }
        if std::time::Instant::now() >= next_tick {
            next_tick += tick;
            if on_tick().is_break() {
                return Ok(());
            }
        }
    }
    Ok(())
}
