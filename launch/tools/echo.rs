//! `agv echo TOPIC`: print samples as they arrive.
use super::{follow, unknown_topic};
use crate::args::{Common, EchoArgs};
use crate::context::Context;
use crate::exit::{self, Outcome, is_broken_pipe};
use agv_shared::clock::{Clock, MonotonicClock, Stamp};
use agv_shared::msg::Sample;
use agv_shared::topics::{self, Topic, TopicVisitor};
use agv_shared::transport::Subscriber;
use core::ops::ControlFlow;
use core::time::Duration;
use serde::Serialize;
use std::io::Write;

/// Arrays longer than this are shortened in the human-readable form.
const HUMAN_ARRAY_ITEMS: usize = 8;

/// Prints samples of `args.topic` until `--count`, `--timeout` or a signal.
pub fn run(common: &Common, args: &EchoArgs) -> Outcome {
    let ctx = Context::open_tool(common, "agv-echo")?;
    topics::visit(&args.topic, Echo { ctx: &ctx, args })
        .unwrap_or_else(|| Err(unknown_topic(&args.topic)))
}

struct Echo<'a> {
    ctx: &'a Context,
    args: &'a EchoArgs,
}

impl TopicVisitor for Echo<'_> {
    type Output = Outcome;

    fn visit<T: Sample + Serialize>(self, topic: &'static Topic<T>) -> Outcome {
        let Echo { ctx, args } = self;
        let sub = Subscriber::new(&ctx.node, topic).map_err(exit::runtime)?;
        let mut printed = 0u64;
        // Both callbacks record into these, hence cells.
        let failure = core::cell::RefCell::new(None);
        let last_sample_wall = core::cell::Cell::new(MonotonicClock.now());
        let tick = Duration::from_millis(100);
        let out = std::io::stdout();
        follow(
            ctx,
            &sub,
            tick,
            |sample| {
                last_sample_wall.set(MonotonicClock.now());
                let mut out = out.lock();
                let written = if args.json {
                    serde_json::to_writer(&mut out, sample)
                        .map_err(std::io::Error::from)
                        .and_then(|()| writeln!(out))
                } else {
                    write_human(&mut out, sample, ctx.clock.now())
                };
                match written {
                    Ok(()) => {}
                    Err(e) if is_broken_pipe(&e) => return ControlFlow::Break(()),
                    Err(e) => {
                        *failure.borrow_mut() = Some(exit::runtime(e));
                        return ControlFlow::Break(());
                    }
                }
                printed += 1;
                if args.count.is_some_and(|n| printed >= n) {
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            },
            || match args.timeout {
                Some(t) if MonotonicClock.now().since(last_sample_wall.get()) > t => {
                    *failure.borrow_mut() = Some(exit::runtime(anyhow::anyhow!(
                        "no sample on {} for {t:?}",
                        topic.name
                    )));
                    ControlFlow::Break(())
                }
                _ => ControlFlow::Continue(()),
            },
        )
        .map_err(exit::runtime)?;
        failure.into_inner().map_or(Ok(()), Err)
    }
}

fn write_human<T: Sample + Serialize>(
    out: &mut impl Write,
    sample: &T,
    now: Stamp,
) -> std::io::Result<()> {
    let header = sample.header();
    let age_ms = now.since(Stamp(header.stamp_ns)).as_secs_f64() * 1e3;
    writeln!(
        out,
        "--- {} seq {} stamp {:.6} s age {age_ms:.1} ms",
        T::TYPE_NAME,
        header.seq,
        header.stamp_ns as f64 * 1e-9
    )?;
    let mut value = serde_json::to_value(sample).map_err(std::io::Error::from)?;
    shorten_arrays(&mut value);
    serde_json::to_writer_pretty(&mut *out, &value).map_err(std::io::Error::from)?;
    writeln!(out)
}

/// Replaces long arrays by their first items and a count, for reading.
fn shorten_arrays(value: &mut serde_json::Value) {
    match value {
        serde_json::Value::Array(items) => {
            if items.len() > HUMAN_ARRAY_ITEMS {
                let total = items.len();
                items.truncate(HUMAN_ARRAY_ITEMS);
                items.push(serde_json::Value::String(format!(
                    "... {} more ({total} in all; --json for every value)",
                    total - HUMAN_ARRAY_ITEMS
                )));
            }
            items.iter_mut().for_each(shorten_arrays);
        }
        serde_json::Value::Object(map) => map.values_mut().for_each(shorten_arrays),
        _ => {}
    }
}
