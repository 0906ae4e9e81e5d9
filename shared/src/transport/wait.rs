//! Sleeping until inputs have data, miss a deadline, or a tick is due.
use super::error::TransportError;
use super::service::EVENT_PUBLISHER_DEAD;
use core::ops::ControlFlow;
use core::time::Duration;
use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;

/// Something a [`wait_loop`] can sleep on.
pub trait Input {
    /// The topic's name, for logs.
    fn topic_name(&self) -> &'static str;
    /// The event listener, if the topic notifies.
    fn listener(&self) -> Option<&Listener<ipc::Service>>;
    /// Drains what the callback left, keeping the newest as `latest`.
    fn drain_rest(&self) -> Result<usize, TransportError>;
}

/// Why the wait loop called back.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// Input `i` has new samples: drain them (what is left is drained after
    /// the callback, so the next wake-up only reports new data).
    Data(usize),
    /// Input `i`'s publisher died and was reaped.
    PublisherGone(usize),
    /// Input `i` had no sample within its deadline.
    Missed(usize),
    /// The periodic tick.
    Tick,
}

/// How a wait loop ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopExit {
    /// SIGINT or SIGTERM.
    Signal,
    /// The callback returned `ControlFlow::Break`.
    Stopped,
}

/// Sleeps until any input has data, misses its deadline, or the tick is due,
/// and calls `on_wake` for each reason. `inputs` pairs each input with an
/// optional deadline. Returns on a termination signal or when `on_wake`
/// breaks. Deadlines and the tick have millisecond resolution (epoll): fine
/// for supervision and 25 Hz work, not for the 1 kHz wheel loop.
pub fn wait_loop(
    inputs: &[(&dyn Input, Option<Duration>)],
    tick: Option<Duration>,
    mut on_wake: impl FnMut(Wake) -> ControlFlow<()>,
) -> Result<LoopExit, TransportError> {
    let wait_err = |e: &dyn core::fmt::Debug| TransportError::Wait {
        cause: format!("{e:?}"),
    };
    let waitset = WaitSetBuilder::new()
        .signal_handling_mode(SignalHandlingMode::HandleTerminationRequests)
        .create::<ipc::Service>()
        .map_err(|e| wait_err(&e))?;
    let mut guards = Vec::with_capacity(inputs.len());
    for (input, deadline) in inputs {
        let listener = input.listener().ok_or_else(|| TransportError::Wait {
            cause: format!(
                "topic {} does not notify; poll it instead",
                input.topic_name()
            ),
        })?;
        let guard = match deadline {
            Some(d) => waitset.attach_deadline(listener, *d),
            None => waitset.attach_notification(listener),
        }
        .map_err(|e| wait_err(&e))?;
        guards.push(guard);
    }
    let tick_guard = match tick {
        Some(period) => Some(waitset.attach_interval(period).map_err(|e| wait_err(&e))?),
        None => None,
    };

    let mut failure = None;
    let mut stopped = false;
    let result = waitset.wait_and_process(|id| {
        let mut wakes: [Option<Wake>; 2] = [None, None];
        if tick_guard.as_ref().is_some_and(|g| id.has_event_from(g)) {
            wakes[0] = Some(Wake::Tick);
        }
        for (i, guard) in guards.iter().enumerate() {
            let input = inputs[i].0;
            if id.has_event_from(guard) {
                let mut gone = false;
                if let Some(listener) = input.listener() {
                    let _ = listener.try_wait(|ev| {
                        if ev.id == EventId::new(EVENT_PUBLISHER_DEAD) {
                            gone = true;
                        }
                    });
                }
                wakes = [gone.then_some(Wake::PublisherGone(i)), Some(Wake::Data(i))];
            } else if id.has_missed_deadline(guard) {
                wakes[0] = Some(Wake::Missed(i));
            } else {
                continue;
            }
            break;
        }
        for wake in wakes.into_iter().flatten() {
            if on_wake(wake).is_break() {
                stopped = true;
                return CallbackProgression::Stop;
            }
            if let Wake::Data(i) = wake
                && let Err(e) = inputs[i].0.drain_rest()
            {
                failure = Some(e);
                return CallbackProgression::Stop;
            }
        }
        CallbackProgression::Continue
    });
    if let Some(e) = failure {
        return Err(e);
    }
    if stopped {
        return Ok(LoopExit::Stopped);
    }
    match result {
        Ok(_) => Ok(LoopExit::Signal),
        Err(e) => Err(wait_err(&e)),
    }
}
