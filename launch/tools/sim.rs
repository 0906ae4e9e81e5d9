//! `agv sim SCENARIO`: the reference simulation ([`crate::reference`]) with
//! a progress line on a terminal, the one-line summary and the report.
use crate::args::SimArgs;
use crate::exit::{self, Outcome};
use crate::reference::{self, Progress};
use agv_shared::params::Params;
use agv_sim::Scenario;
use anyhow::Context as _;
use std::io::{IsTerminal, Write};

/// Runs the scenario; exit 2 when the goal is not reached or it collided.
pub fn run(args: &SimArgs) -> Outcome {
    let mut scenario = Scenario::load(&args.scenario).map_err(exit::config)?;
    if let Some(seed) = args.seed {
        scenario.seed = seed;
    }
    let params = match &args.params {
        Some(path) => Params::load(path).map_err(exit::config)?,
        None => Params::default(),
    };
    let show = !args.quiet && std::io::stderr().is_terminal();
    let (report, mission) = reference::run(&scenario, &params, |p| {
        if show {
            draw(p);
        }
    })
    .map_err(|e| exit::config(anyhow::anyhow!("servo design refused: {e:?}")))?;
    if show {
        eprintln!();
    }
    let _ = writeln!(
        std::io::stdout(),
        "{} [planner: {}]",
        report.summary(),
        mission
    );
    if let Some(path) = &args.report {
        let text = serde_json::to_string(&report).map_err(exit::runtime)?;
        std::fs::write(path, text)
            .with_context(|| format!("writing {}", path.display()))
            .map_err(exit::runtime)?;
    }
    if report.reached_goal && !report.collided {
        Ok(())
    } else {
        Err(exit::runtime(anyhow::anyhow!(
            "{}: {}",
            report.scenario,
            if report.collided {
                "collided"
            } else {
                "goal not reached"
            }
        )))
    }
}

fn draw(p: &Progress) {
    const WIDTH: usize = 30;
    let filled = ((p.t_s / p.limit_s).clamp(0.0, 1.0) * WIDTH as f64) as usize;
    let mut err = std::io::stderr().lock();
    let _ = write!(
        err,
        "\r[{}{}] t {:6.1} s  at ({:6.2}, {:6.2})  v {:4.2} m/s  goal {:5.1} m  tracks {:2}  {:<11}",
        "#".repeat(filled),
        " ".repeat(WIDTH - filled),
        p.t_s,
        p.x,
        p.y,
        p.v,
        p.to_goal_m,
        p.tracks,
        p.mission.as_str()
    );
    let _ = err.flush();
}
