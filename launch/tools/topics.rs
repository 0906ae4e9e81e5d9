//! `agv topics`: which topics have live publishers in the domain.
use crate::args::{Common, TopicsArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_shared::msg::Sample;
use agv_shared::topics::{self, Topic, TopicVisitor};
use agv_shared::transport::{Presence, TransportError, presence};
use iceoryx2::prelude::*;
use serde::Serialize;

#[derive(Debug, Serialize)]
struct TopicLine {
    topic: &'static str,
    r#type: &'static str,
    publishers: usize,
    subscribers: usize,
}

struct Probe<'a>(&'a Node<ipc::Service>);

impl TopicVisitor for Probe<'_> {
    type Output = Result<Option<(Presence, &'static str)>, TransportError>;
    fn visit<T: Sample + Serialize>(self, topic: &'static Topic<T>) -> Self::Output {
        Ok(presence(self.0, topic)?.map(|p| (p, T::TYPE_NAME)))
    }
}

/// Lists the topics; with `--all` also those without a live publisher.
pub fn run(common: &Common, args: &TopicsArgs) -> Outcome {
    // Creating the node sweeps dead nodes first, so a crashed publisher is
    // not listed as live.
    let ctx = Context::open_tool(common, "agv-topics")?;
    let mut lines = Vec::new();
    for name in topics::ALL {
        let Some(found) = topics::visit(name, Probe(&ctx.node)) else {
            continue;
        };
        if let Some((p, type_name)) = found.map_err(exit::runtime)?
            && (p.publishers > 0 || args.all)
        {
            lines.push(TopicLine {
                topic: name,
                r#type: type_name,
                publishers: p.publishers,
                subscribers: p.subscribers,
            });
        }
    }
    if args.json {
        for line in &lines {
            println!("{}", serde_json::to_string(line).map_err(exit::runtime)?);
        }
    } else if lines.is_empty() {
        println!(
            "no topics with live publishers in domain {}",
            ctx.domain.name()
        );
    } else {
        println!("{:<16} {:<24} {:>4} {:>4}", "TOPIC", "TYPE", "PUB", "SUB");
        for l in &lines {
            println!(
                "{:<16} {:<24} {:>4} {:>4}",
                l.topic, l.r#type, l.publishers, l.subscribers
            );
        }
    }
    Ok(())
}
