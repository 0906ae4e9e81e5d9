//! `agv plot`: the thesis' figures from any run, as SVG.
//!
//! * a run report (`agv sim --report`, `agv launch --report`): the
//!   trajectory over the scenario's map (start, goal, static obstacles, the
//!   moving ones' paths) and the speed over time (Figs. 5.8-5.10);
//! * two run reports: both overlaid, e.g. simulation against the launched
//!   system (Figs. 5.17, 5.19, 5.21);
//! * a controller profile (`agv profile --report`): wheel voltages, speed
//!   and heading with their references, and the errors (Figs. 5.2-5.6).
pub mod svg;

use crate::exit::{self, Outcome};
use agv_sim::Scenario;
use agv_sim::judge::Report;
use agv_sim::scenario::Shape;
use agv_wheels::profile::ProfileReport;
use anyhow::{Context as _, anyhow};
use clap::Args;
use std::path::{Path, PathBuf};
use svg::{Mark, Panel, Pen};

/// `agv plot`.
#[derive(Debug, Clone, Args)]
#[command(
    after_help = "Examples:\n  agv sim tests/scenarios/thesis-static.toml --report sim.json && agv plot sim.json -o static.svg\n  \
agv plot sim.json launch.json -o overlay.svg\n  agv profile --report profile.json && agv plot profile.json -o controller.svg"
)]
pub struct PlotArgs {
    /// A run report or a controller profile (JSON); a second run report to
    /// overlay on the first.
    #[arg(num_args = 1..=2, required = true)]
    pub inputs: Vec<PathBuf>,
    /// The SVG file to write.
    #[arg(short, long, value_name = "FILE.svg")]
    pub output: PathBuf,
    /// The scenario the runs drove, for the map [default: the report's
    /// scenario under tests/scenarios/, if there].
    #[arg(long, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
}

const RUN_PENS: [Pen; 2] = [Pen::solid("#1f5fbf"), Pen::dashed("#d62728")];

enum Input {
    Run(Box<Report>),
    Profile(Box<ProfileReport>),
}

fn read(path: &Path) -> anyhow::Result<Input> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{} is not JSON", path.display()))?;
    if value.get("trajectory").is_some() {
        let r = serde_json::from_value(value)
            .with_context(|| format!("{}: not a run report", path.display()))?;
        return Ok(Input::Run(Box::new(r)));
    }
    if value.get("samples").is_some() {
        let p = serde_json::from_value(value)
            .with_context(|| format!("{}: not a controller profile", path.display()))?;
        return Ok(Input::Profile(Box::new(p)));
    }
    Err(anyhow!(
        "{}: neither a run report (no \"trajectory\") nor a controller profile (no \"samples\")",
        path.display()
    ))
}

fn scenario_for(args: &PlotArgs, report: &Report) -> anyhow::Result<Option<Scenario>> {
    let path = match &args.scenario {
        Some(p) => p.clone(),
        None => {
            let guess = PathBuf::from(format!("tests/scenarios/{}.toml", report.scenario));
            if !guess.exists() {
                return Ok(None);
            }
            guess
        }
    };
    Ok(Some(Scenario::load(&path)?))
}

fn map_marks(s: &Scenario, until_s: f64) -> Vec<Mark> {
    let mut marks = Vec::new();
    for o in &s.obstacles {
        let fill = if o.is_moving() { "#f4c7a1" } else { "#9a9a9a" };
        match &o.shape {
            Shape::Box { size, heading_rad } => {
                let (c, sn) = (heading_rad.cos(), heading_rad.sin());
                let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]].map(|[u, v]| {
                    let (dx, dy) = (u * size[0] / 2.0, v * size[1] / 2.0);
                    [
                        o.center[0] + c * dx - sn * dy,
                        o.center[1] + sn * dx + c * dy,
                    ]
                });
                marks.push(Mark::Polygon(corners.to_vec(), fill));
            }
            Shape::Disc { radius } => marks.push(Mark::Disc(o.center, *radius, fill)),
        }
        if o.is_moving() {
            let steps = (until_s / 0.5).ceil() as usize;
            let path = (0..=steps).map(|k| o.state_at(k as f64 * 0.5).0).collect();
            marks.push(Mark::Line(path, Pen::dashed("#e07b39")));
        }
    }
    marks.push(Mark::Point(s.start, "#2ca02c", "start".into()));
    marks.push(Mark::Point(s.goal, "#111111", "goal".into()));
    marks
}

fn run_label(r: &Report) -> String {
    let outcome = match (r.reached_goal, r.collided) {
        (_, true) => "collision".to_owned(),
        (true, false) => format!("goal in {:.0} s", r.time_to_goal_s.unwrap_or(r.sim_time_s)),
        (false, false) => "goal not reached".to_owned(),
    };
    format!("{} ({outcome})", r.mode)
}

fn runs_figure(args: &PlotArgs, runs: &[Report]) -> anyhow::Result<String> {
    let first = &runs[0];
    let scenario = scenario_for(args, first)?;
    let until = runs.iter().map(|r| r.sim_time_s).fold(0.0, f64::max);
    let mut map = Panel {
        title: "Trajectory".into(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        equal_aspect: true,
        ..Panel::default()
    };
    if let Some(s) = &scenario {
        map.marks = map_marks(s, until);
        if s.obstacles.iter().any(|o| o.is_moving()) {
            map.legend
                .push((Pen::dashed("#e07b39"), "moving obstacle's path".into()));
        }
    }
    let mut speed = Panel {
        title: "Speed".into(),
        x_label: "time (s)".into(),
        y_label: "speed (m/s)".into(),
        ..Panel::default()
    };
    for (r, pen) in runs.iter().zip(RUN_PENS) {
        map.marks.push(Mark::Line(
            r.trajectory.iter().map(|p| [p[1], p[2]]).collect(),
            pen,
        ));
        map.legend.push((pen, run_label(r)));
        speed.marks.push(Mark::Line(
            r.trajectory.iter().map(|p| [p[0], p[4]]).collect(),
            pen,
        ));
        speed.legend.push((pen, r.mode.clone()));
    }
    let title = match runs {
        [one] => format!("{}: {}", one.scenario, run_label(one)),
        _ => format!(
            "{}: {} versus {}",
            first.scenario,
            first.mode,
            runs[1..]
                .iter()
                .map(|r| r.mode.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    Ok(svg::figure(&title, &[map, speed], 1, 420.0))
}

fn profile_figure(p: &ProfileReport) -> String {
    let series = |f: fn(&agv_wheels::profile::ProfileSample) -> f64| -> Vec<[f64; 2]> {
        p.samples.iter().map(|s| [s.t, f(s)]).collect()
    };
    let panel = |title: &str, y_label: &str, lines: Vec<(Vec<[f64; 2]>, Pen, &str)>| {
        let mut panel = Panel {
            title: title.into(),
            x_label: "time (s)".into(),
            y_label: y_label.into(),
            ..Panel::default()
        };
        for (points, pen, name) in lines {
            panel.marks.push(Mark::Line(points, pen));
            panel.legend.push((pen, name.into()));
        }
        panel
    };
    let (blue, red) = (Pen::solid("#1f5fbf"), Pen::dashed("#d62728"));
    let panels = [
        panel(
            "Wheel voltages",
            "voltage (V)",
            vec![
                (series(|s| s.left_v), blue, "left"),
                (series(|s| s.right_v), red, "right"),
            ],
        ),
        panel(
            "Speed",
            "speed (m/s)",
            vec![
                (series(|s| s.v_ref), red, "reference"),
                (series(|s| s.v), blue, "vehicle"),
            ],
        ),
        panel(
            "Heading",
            "heading (deg)",
            vec![
                (series(|s| s.heading_ref.to_degrees()), red, "reference"),
                (series(|s| s.heading.to_degrees()), blue, "vehicle"),
            ],
        ),
        panel(
            "Errors",
            "speed error (mm/s), heading error (mrad)",
            vec![
                (series(|s| (s.v_ref - s.v) * 1e3), blue, "speed (mm/s)"),
                (
                    series(|s| (s.heading_ref - s.heading) * 1e3),
                    red,
                    "heading (mrad)",
                ),
            ],
        ),
    ];
    svg::figure(
        &format!(
            "Speed and heading servo (LQR with integral action): max errors {:.2e} m/s, {:.2e} rad; peak {:.2} V",
            p.max_speed_error_mps, p.max_heading_error_rad, p.peak_voltage_v
        ),
        &panels,
        2,
        330.0,
    )
}

/// `agv plot`.
pub fn run(args: &PlotArgs) -> Outcome {
    if args.output.extension().and_then(|e| e.to_str()) != Some("svg") {
        return Err(exit::config(anyhow!(
            "{}: agv plot writes SVG only (name the file .svg; `rsvg-convert -o x.png x.svg` makes a PNG)",
            args.output.display()
        )));
    }
    let inputs: Vec<Input> = args
        .inputs
        .iter()
        .map(|p| read(p))
        .collect::<anyhow::Result<_>>()
        .map_err(exit::config)?;
    let text = match inputs.as_slice() {
        [Input::Profile(p)] => profile_figure(p),
        [Input::Run(_)] | [Input::Run(_), Input::Run(_)] => {
            let runs: Vec<Report> = inputs
                .into_iter()
                .filter_map(|i| match i {
                    Input::Run(r) => Some(*r),
                    Input::Profile(_) => None,
                })
                .collect();
            runs_figure(args, &runs).map_err(exit::config)?
        }
        _ => {
            return Err(exit::config(anyhow!(
                "overlay two run reports, or plot one controller profile alone"
            )));
        }
    };
    std::fs::write(&args.output, text)
        .with_context(|| format!("writing {}", args.output.display()))
        .map_err(exit::runtime)?;
    println!("wrote {}", args.output.display());
    Ok(())
}
