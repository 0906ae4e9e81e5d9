//! `agv hz TOPIC`: rate and age, like `ros2 topic hz`.
use super::{follow, unknown_topic};
use crate::args::{Common, HzArgs};
use crate::context::Context;
use crate::exit::{self, Outcome, is_broken_pipe};
use agv_shared::clock::{Clock, MonotonicClock, Stamp};
use agv_shared::msg::Sample;
use agv_shared::topics::{self, Topic, TopicVisitor};
use agv_shared::transport::Subscriber;
use core::ops::ControlFlow;
use core::time::Duration;
use serde::Serialize;
use std::collections::VecDeque;
use std::io::Write;

const REPORT_PERIOD: Duration = Duration::from_secs(1);

/// Prints the rate of `args.topic` once a second.
pub fn run(common: &Common, args: &HzArgs) -> Outcome {
    let ctx = Context::open_tool(common, "agv-hz")?;
    topics::visit(&args.topic, Hz { ctx: &ctx, args })
        .unwrap_or_else(|| Err(unknown_topic(&args.topic)))
}

/// One report.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RateReport {
    /// The topic.
    pub topic: &'static str,
    /// Mean rate over the window, Hz (null with fewer than 2 samples).
    pub rate_hz: Option<f64>,
    /// Shortest interval in the window, s.
    pub min_s: Option<f64>,
    /// Longest interval in the window, s.
    pub max_s: Option<f64>,
    /// Standard deviation of the intervals, s.
    pub std_dev_s: Option<f64>,
    /// Intervals in the window.
    pub window: usize,
    /// Age of the newest sample against the run's clock, ms.
    pub age_ms: Option<f64>,
    /// Samples lost between received ones (sequence gaps) so far.
    pub lost: u64,
}

/// Rate statistics over the last intervals between arrivals.
fn report(
    topic: &'static str,
    arrivals: &VecDeque<u64>,
    age_ms: Option<f64>,
    lost: u64,
) -> RateReport {
    let intervals: Vec<f64> = arrivals
        .iter()
        .zip(arrivals.iter().skip(1))
        .map(|(a, b)| b.saturating_sub(*a) as f64 * 1e-9)
        .collect();
    let n = intervals.len();
    let (rate, min, max, std) = if n == 0 {
        (None, None, None, None)
    } else {
        let mean = intervals.iter().sum::<f64>() / n as f64;
        let var = intervals.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n as f64;
        (
            (mean > 0.0).then(|| 1.0 / mean),
            intervals.iter().copied().reduce(f64::min),
            intervals.iter().copied().reduce(f64::max),
            Some(var.sqrt()),
        )
    };
    RateReport {
        topic,
        rate_hz: rate,
        min_s: min,
        max_s: max,
        std_dev_s: std,
        window: n,
        age_ms,
        lost,
    }
}

struct Hz<'a> {
    ctx: &'a Context,
    args: &'a HzArgs,
}

impl TopicVisitor for Hz<'_> {
    type Output = Outcome;

    fn visit<T: Sample + Serialize>(self, topic: &'static Topic<T>) -> Outcome {
        let Hz { ctx, args } = self;
        let sub = Subscriber::new(&ctx.node, topic).map_err(exit::runtime)?;
        let window = args.window as usize;
        let arrivals = core::cell::RefCell::new(VecDeque::<u64>::with_capacity(window + 1));
        let started = MonotonicClock.now();
        let mut next_report = started.after(REPORT_PERIOD);
        let mut failure = None;
        // The first sample may be the topic's history, sent before this
        // tool started: its arrival says nothing about the rate.
        let mut skip_history = sub.topic().qos.history > 0;
        let out = std::io::stdout();
        follow(
            ctx,
            &sub,
            Duration::from_millis(50),
            |_| {
                if std::mem::take(&mut skip_history) {
                    return ControlFlow::Continue(());
                }
                let mut arrivals = arrivals.borrow_mut();
                arrivals.push_back(MonotonicClock::now_ns());
                if arrivals.len() > window + 1 {
                    arrivals.pop_front();
                }
                ControlFlow::Continue(())
            },
            || {
                let now = MonotonicClock.now();
                if now < next_report {
                    return ControlFlow::Continue(());
                }
                next_report = next_report.after(REPORT_PERIOD);
                let age_ms = sub.latest().map(|s| {
                    ctx.clock
                        .now()
                        .since(Stamp(s.header().stamp_ns))
                        .as_secs_f64()
                        * 1e3
                });
                let r = report(topic.name, &arrivals.borrow(), age_ms, sub.stats().lost);
                let written = if args.json {
                    serde_json::to_string(&r)
                        .map_err(std::io::Error::from)
                        .and_then(|line| writeln!(out.lock(), "{line}"))
                } else {
                    writeln!(out.lock(), "{}", human(&r))
                };
                match written {
                    Ok(()) => {}
                    Err(e) if is_broken_pipe(&e) => return ControlFlow::Break(()),
                    Err(e) => {
                        failure = Some(exit::runtime(e));
                        return ControlFlow::Break(());
                    }
                }
                match args.duration {
                    Some(d) if now.since(started) >= d => ControlFlow::Break(()),
                    _ => ControlFlow::Continue(()),
                }
            },
        )
        .map_err(exit::runtime)?;
        failure.map_or(Ok(()), Err)
    }
}

fn human(r: &RateReport) -> String {
    let ms = |v: Option<f64>| v.map_or("-".to_owned(), |s| format!("{:.3}s", s));
    match r.rate_hz {
        None => format!("{}: no samples in window", r.topic),
        Some(rate) => format!(
            "{}: average rate {rate:.3} Hz  min {} max {} std dev {}  window {}  age {}  lost {}",
            r.topic,
            ms(r.min_s),
            ms(r.max_s),
            ms(r.std_dev_s),
            r.window,
            r.age_ms.map_or("-".to_owned(), |a| format!("{a:.1} ms")),
            r.lost
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_is_the_inverse_mean_interval() {
        let arrivals: VecDeque<u64> = [0, 40_000_000, 80_000_000, 120_000_000].into();
        let r = report("scan/front", &arrivals, Some(1.0), 0);
        assert_eq!(r.window, 3);
        assert!((r.rate_hz.expect("rate") - 25.0).abs() < 1e-9);
        assert!(r.std_dev_s.expect("std") < 1e-12);
        let single: VecDeque<u64> = [5].into();
        assert_eq!(report("x", &single, None, 0).rate_hz, None);
    }
}
