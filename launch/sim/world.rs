//! `agv run world --scenario FILE`: the factory around the vehicle. The
//! main thread follows the plant's true pose (iceoryx2 ports stay on it);
//! two threads serve the device emulators from a shared snapshot of that
//! pose and the run's time: the LMS-151 on TCP (ranges ray-cast from the
//! scanner's mount) and the NAV-200 on a pty (bearings to the scenario's
//! reflectors). It judges the run on the true pose (collision, clearance,
//! goal, time limit) and writes the report with `--report`.
use crate::args::{ClockKind, Common, WorldArgs};
use crate::context::Context;
use crate::exit::{self, Outcome};
use agv_lms151::emulator::{Device as LmsDevice, Faults as LmsFaults, ScanSource};
use agv_nav200::device::Device as NavDevice;
use agv_nav200::emulator::Faults as NavFaults;
use agv_nav200::serial::Pty;
use agv_shared::clock::Clock;
use agv_shared::heartbeat::HeartbeatSender;
use agv_shared::msg::ServiceState;
use agv_shared::noise::Noise;
use agv_shared::topics;
use agv_shared::transport::Subscriber;
use agv_sim::Scenario;
use agv_sim::judge::{Judge, Report};
use agv_sim::sensors::{ScannerMount, scan_ranges_mm};
use agv_sim::tracking::TrackingScore;
use anyhow::Context as _;
use core::time::Duration;
use std::io::Write as _;
use std::net::TcpListener;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// The true pose and the scenario time, shared with the emulator threads.
#[derive(Debug, Clone, Copy, Default)]
struct Snapshot {
    pose: (f64, f64, f64),
    t_s: f64,
}

type Shared = Arc<Mutex<Snapshot>>;

fn read(shared: &Shared) -> Snapshot {
    // A poisoned lock only means a thread panicked mid-copy of plain data.
    *shared.lock().unwrap_or_else(|e| e.into_inner())
}

/// The true poses of the last moments, so a scan the emulator sends late
/// (caught up after a late poll) is cast where the vehicle was when it was
/// measured, not where it is now: otherwise a poll 3 periods late gave 3
/// identical sweeps a period apart.
#[derive(Debug, Default)]
struct PoseHistory {
    /// (scenario time s, pose), oldest first.
    poses: std::collections::VecDeque<(f64, (f64, f64, f64))>,
}

/// Poses kept: the 1 ms loop's last half second of wall time, more than
/// the emulator's 4-period catch-up (160 ms of scenario time) at any
/// time-scale from 1x.
const HISTORY_LEN: usize = 512;

impl PoseHistory {
    fn push(&mut self, t_s: f64, pose: (f64, f64, f64)) {
        if self.poses.len() == HISTORY_LEN {
            self.poses.pop_front();
        }
        self.poses.push_back((t_s, pose));
    }

    /// The pose that held at `t_s`: the newest one from no later than it;
    /// the oldest kept when `t_s` is older still; None when empty.
    fn at(&self, t_s: f64) -> Option<(f64, f64, f64)> {
        let after = self.poses.partition_point(|(t, _)| *t <= t_s);
        match after {
            0 => self.poses.front(),
            k => self.poses.get(k - 1),
        }
        .map(|(_, pose)| *pose)
    }
}

type History = Arc<Mutex<PoseHistory>>;

struct WorldScan {
    scenario: Arc<Scenario>,
    mount: ScannerMount,
    shared: Shared,
    history: History,
    noise: Noise,
}

impl ScanSource for WorldScan {
    fn fill(
        &mut self,
        _: u64,
        measured: Duration,
        first_deg: f64,
        step_deg: f64,
        ranges_mm: &mut [u16],
    ) {
        let t_s = measured.as_secs_f64();
        // One lock at a time (the main loop takes them one after the other).
        let kept = self
            .history
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .at(t_s);
        let pose = kept.unwrap_or_else(|| read(&self.shared).pose);
        scan_ranges_mm(
            &self.scenario,
            self.mount,
            pose,
            t_s,
            first_deg,
            step_deg,
            &mut self.noise,
            ranges_mm,
        );
    }
}

/// When the verdict was last put on record, and what it said.
#[derive(Debug)]
struct VerdictSaved {
    at_s: f64,
    collided: bool,
    stops: u32,
    min_clearance_m: f64,
    reached_goal: bool,
}

impl Default for VerdictSaved {
    fn default() -> Self {
        Self {
            at_s: 0.0,
            collided: false,
            stops: 0,
            min_clearance_m: f64::MAX,
            reached_goal: false,
        }
    }
}

impl VerdictSaved {
    /// Once a simulated second; at once on a collision or the goal; within
    /// 0.1 s on a stop or a clearance 1 cm smaller (a close approach would
    /// otherwise save the whole trajectory every few milliseconds).
    fn save_if_due(&mut self, path: &std::path::Path, judge: &Judge, t_s: f64) {
        let r = judge.so_far();
        let decisive = r.collided != self.collided || r.reached_goal != self.reached_goal;
        let changed = r.stops != self.stops || r.min_clearance_m < self.min_clearance_m - 0.01;
        let due = decisive || (changed && t_s >= self.at_s + 0.1) || t_s >= self.at_s + 1.0;
        if !due {
            return;
        }
        *self = Self {
            at_s: t_s,
            collided: r.collided,
            stops: r.stops,
            min_clearance_m: r.min_clearance_m,
            reached_goal: r.reached_goal,
        };
        let tmp = path.with_extension("tmp");
        let written = serde_json::to_vec(&judge.state())
            .map_err(std::io::Error::from)
            .and_then(|bytes| std::fs::write(&tmp, bytes))
            .and_then(|()| std::fs::rename(&tmp, path));
        if let Err(e) = written {
            tracing::warn!(
                "cannot put the verdict on record at {}: {e}",
                path.display()
            );
        }
    }
}

fn read_verdict(path: &std::path::Path) -> Option<agv_sim::judge::JudgeState> {
    let text = std::fs::read(path).ok()?;
    serde_json::from_slice(&text)
        .inspect_err(|e| {
            tracing::warn!(
                "the verdict on record {} is unreadable: {e}",
                path.display()
            )
        })
        .ok()
}

/// Runs until SIGINT/SIGTERM.
pub fn run(common: &Common, args: &WorldArgs) -> Outcome {
    let scenario = Arc::new(Scenario::load(&args.scenario).map_err(exit::config)?);
    let params = crate::params::load(args.params.as_deref())?;
    let listener = TcpListener::bind(&args.lms_listen)
        .with_context(|| format!("listening on {}", args.lms_listen))
        .map_err(exit::config)?;
    let mut pty = Pty::open()
        .context("opening a pseudo-terminal")
        .map_err(exit::runtime)?;
    let link =
        super::pty_link::PtyLink::create(&args.nav_link, &pty.slave_path).map_err(exit::config)?;
    let ctx = Context::open(common, "world")?;
    let truth = Subscriber::new(&ctx.node, &topics::POSE_TRUE).map_err(exit::runtime)?;
    let tracks = Subscriber::polling(&ctx.node, &topics::TRACKS).map_err(exit::runtime)?;
    let mut score = TrackingScore::default();
    let mut tracks_seen = false;
    let mut heartbeat = HeartbeatSender::new(&ctx.node, "world").map_err(exit::runtime)?;
    let start = Snapshot {
        pose: (
            scenario.start[0],
            scenario.start[1],
            scenario.start_heading_rad,
        ),
        t_s: 0.0,
    };
    let shared: Shared = Arc::new(Mutex::new(start));
    let history: History = Arc::default();
    let stop = Arc::new(AtomicBool::new(false));
    println!(
        "world {:?}: LMS-151 on {}, NAV-200 on {} (linked from {})",
        scenario.name,
        args.lms_listen,
        pty.slave_path.display(),
        args.nav_link.display()
    );

    let lms = {
        let mut source = WorldScan {
            scenario: Arc::clone(&scenario),
            mount: match args.lms_mount {
                Some((x_m, y_m)) => ScannerMount { x_m, y_m },
                None => ScannerMount::from_params(&params.lms151),
            },
            shared: Arc::clone(&shared),
            history: Arc::clone(&history),
            noise: Noise::new(scenario.seed),
        };
        let stop = Arc::clone(&stop);
        let time = Arc::clone(&shared);
        std::thread::spawn(move || {
            let mut device = LmsDevice::default();
            // The device runs on the scenario's time: 25 Hz of simulated
            // time at any time-scale.
            let clock = move || Duration::from_secs_f64(read(&time).t_s.max(0.0));
            agv_lms151::emulator::serve(
                &listener,
                &mut device,
                &mut source,
                LmsFaults::default(),
                &stop,
                &clock,
            )
        })
    };
    let nav = {
        let reflectors: Vec<(f64, f64)> =
            scenario.reflectors.iter().map(|r| (r[0], r[1])).collect();
        let bearing_sigma = agv_sim::sensors::nav_bearing_sigma(&scenario);
        let seed = scenario.seed.wrapping_add(1);
        let shared = Arc::clone(&shared);
        let stop = Arc::clone(&stop);
        std::thread::spawn(move || {
            let mut device = NavDevice::new(&reflectors, bearing_sigma, seed);
            let clock = || Duration::from_secs_f64(read(&shared).t_s.max(0.0));
            agv_nav200::emulator::serve(
                &mut pty,
                &mut device,
                || read(&shared).pose,
                NavFaults::default(),
                &stop,
                &clock,
                |_| {},
            )
        })
    };

    let vehicle = params.vehicle;
    let mut judge = Judge::new(
        &scenario,
        vehicle.footprint_length_m,
        vehicle.footprint_width_m,
        "launch",
    );
    // A restarted world takes up its predecessor's verdict: a collision or
    // a close pass before the restart stays in the report.
    let verdict_path = ctx.domain.run_dir().join("verdict.json");
    ctx.domain.ensure_run_dir().map_err(exit::runtime)?;
    if let Some(state) = read_verdict(&verdict_path) {
        match judge.resume(state) {
            Ok(()) => tracing::warn!("taking up the verdict on record (a restart)"),
            Err(why) => tracing::warn!("not taking up the verdict on record: {why}"),
        }
    }
    let mut saved = VerdictSaved::default();
    let mut written = false;
    let wall_start = std::time::Instant::now();
    let t0 = ctx.clock.now();
    let mut updates = 0u64;
    // 1 ms: the emulators pace on this time, so its step is their jitter.
    while ctx.keep_running(Duration::from_millis(1)) {
        let now = ctx.clock.now();
        let t_s = match common.clock {
            ClockKind::Sim => now.secs_f64(),
            ClockKind::Wall => now.since(t0).as_secs_f64(),
        };
        let pose = truth.poll_latest().map_err(exit::runtime)?;
        let snap = {
            let mut snap = shared.lock().unwrap_or_else(|e| e.into_inner());
            snap.t_s = t_s;
            if let Some(p) = pose {
                snap.pose = (p.x_m, p.y_m, p.heading_rad);
            }
            *snap
        };
        history
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(snap.t_s, snap.pose);
        if let Some(p) = pose {
            judge.observe(t_s, p.x_m, p.y_m, p.heading_rad, p.v_mps, p.omega_radps);
            saved.save_if_due(&verdict_path, &judge, t_s);
        }
        tracks
            .drain(|list| {
                tracks_seen = true;
                let at = match common.clock {
                    ClockKind::Sim => list.header.stamp_ns as f64 * 1e-9,
                    ClockKind::Wall => agv_shared::clock::Stamp(list.header.stamp_ns)
                        .since(t0)
                        .as_secs_f64(),
                };
                score.observe(&scenario.obstacles, list, at);
            })
            .map_err(exit::runtime)?;
        if tracks_seen {
            judge.set_tracking(score.report());
        }
        if judge.finished() && !written {
            written = true;
            let r = judge.report(wall_start.elapsed().as_secs_f64());
            tracing::info!("{}", r.summary());
            write_report(args, &r)?;
        }
        updates += 1;
        let _ = heartbeat.beat(now, ServiceState::Running, updates, 0);
        if lms.is_finished() || nav.is_finished() {
            break;
        }
    }
    stop.store(true, Ordering::Relaxed);
    // An orderly end: the verdict goes into the report, not to a successor.
    let _ = std::fs::remove_file(&verdict_path);
    let r = judge.report(wall_start.elapsed().as_secs_f64());
    let _ = writeln!(std::io::stdout(), "{}", r.summary());
    write_report(args, &r)?;
    let lms_result = lms.join();
    let nav_result = nav.join();
    drop(link);
    for (name, result) in [
        ("LMS-151", lms_result.map(|r| r.map(|_| ()))),
        ("NAV-200", nav_result.map(|r| r.map(|_| ()))),
    ] {
        match result {
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                return Err(exit::runtime(anyhow::anyhow!(
                    "{name} emulator failed: {e}"
                )));
            }
            Err(_) => {
                return Err(exit::runtime(anyhow::anyhow!(
                    "{name} emulator thread panicked"
                )));
            }
        }
    }
    Ok(())
}

fn write_report(args: &WorldArgs, r: &Report) -> Result<(), crate::exit::Failure> {
    let Some(path) = &args.report else {
        return Ok(());
    };
    let text = serde_json::to_string(r).map_err(exit::runtime)?;
    std::fs::write(path, text)
        .with_context(|| format!("writing {}", path.display()))
        .map_err(exit::runtime)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_late_scan_is_cast_at_the_pose_of_its_own_time() {
        let mut h = PoseHistory::default();
        assert_eq!(h.at(1.0), None);
        for k in 0..10 {
            let t = f64::from(k) * 0.01;
            h.push(t, (t, 0.0, 0.0));
        }
        // Measured at 42 ms: the pose of 40 ms, not the newest (90 ms).
        assert_eq!(h.at(0.042), Some((0.04, 0.0, 0.0)));
        assert_eq!(h.at(0.09), Some((0.09, 0.0, 0.0)));
        assert_eq!(h.at(5.0), Some((0.09, 0.0, 0.0)));
        // Older than everything kept: the oldest.
        assert_eq!(h.at(-1.0), Some((0.0, 0.0, 0.0)));
        for k in 0..HISTORY_LEN {
            h.push(1.0 + k as f64, (1.0, 1.0, 1.0));
        }
        assert_eq!(h.poses.len(), HISTORY_LEN, "bounded");
    }
}
