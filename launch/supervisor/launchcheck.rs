//! Before anything starts: every service of an expanded launch file is
//! parsed with the real command line (the same `agv run ...` the launcher
//! will exec), and its name must be the name its heartbeat carries, or the
//! launcher would wait for a beat that never comes. A typo is exit 1 with
//! the service and the argument, not five services started and the sixth
//! restarted until the restart limit.
use crate::args::ClockKind;
use crate::cli::{Cli, Command, RunService};
use crate::supervisor::launchfile::{LaunchError, LaunchSpec};
use clap::Parser;
use std::path::Path;

/// The heartbeat name of `service`, or why it cannot be supervised.
fn heartbeat_name(service: &RunService) -> Result<&'static str, &'static str> {
    Ok(match service {
        RunService::Record(_) => crate::supervisor::launchfile::RECORDER,
        RunService::ScanPattern(_) => "scan-pattern",
        RunService::SimClock(_) => "sim-clock",
        RunService::Wheels(_) => "wheels",
        RunService::Plant(_) => "plant",
        RunService::Lms151(_) => "lms151",
        RunService::Lms151Emulator(_) => {
            return Err(
                "lms151-emulator sends no heartbeat and cannot be supervised; the world serves an LMS-151 in simulation",
            );
        }
        RunService::Tracker(_) => "tracker",
        RunService::Planner(_) => "planner",
        RunService::Fleet(_) => "fleet",
        RunService::World(_) => "world",
        RunService::Nav200(_) => "nav200",
        RunService::Nav200Emulator(_) => "nav200-emulator",
    })
}

/// Checks every service of `spec` (placeholders already filled in).
pub fn check(spec: &LaunchSpec, file: &Path, domain: &str) -> Result<(), LaunchError> {
    for service in &spec.services {
        let fail = |key: &str, reason: String| LaunchError {
            file: file.to_owned(),
            key: format!("service {:?}: {key}", service.name),
            reason,
        };
        let mut argv: Vec<String> = ["agv", "--domain", domain, "--clock", &spec.clock, "run"]
            .iter()
            .map(|s| (*s).to_owned())
            .collect();
        argv.extend(service.run.iter().cloned());
        if let Some(p) = service.rt_priority {
            argv.extend(["--rt-priority".to_owned(), p.to_string()]);
        }
        let cli = Cli::try_parse_from(&argv).map_err(|e| {
            // clap's first line names the argument; the rest is usage.
            let text = e.to_string();
            let first = text
                .lines()
                .next()
                .unwrap_or("")
                .trim_start_matches("error: ");
            fail("run", format!("{first} (in {:?})", service.run))
        })?;
        // `--domain` or `--clock` after the service would override the
        // launcher's (clap: the last one wins): the service would beat in
        // another domain or on another clock, never heard.
        let clock = match cli.common.clock {
            ClockKind::Wall => "wall",
            ClockKind::Sim => "sim",
        };
        if cli.common.domain != domain || clock != spec.clock {
            return Err(fail(
                "run",
                format!(
                    "sets --domain or --clock (in {:?}): the launcher gives every service its own",
                    service.run
                ),
            ));
        }
        let Command::Run { service: run } = cli.command else {
            return Err(fail("run", "not a service".to_owned()));
        };
        let beats_as = heartbeat_name(&run).map_err(|why| fail("run", why.to_owned()))?;
        if let RunService::Fleet(f) = &run {
            // The broker and identity now, not when the service starts.
            let broker = agv_fleet::broker::Broker::parse(&f.broker)
                .map_err(|e| fail("run", e.to_string()))?;
            // TLS files go with mqtts:// only (their content is read when
            // the service starts).
            if broker.tls != f.tls_ca.is_some() || (!broker.tls && f.tls_cert.is_some()) {
                return Err(fail(
                    "run",
                    format!(
                        "{broker}: mqtts:// needs --tls-ca, and mqtt:// takes no --tls-ca/--tls-cert (in {:?})",
                        service.run
                    ),
                ));
            }
            agv_fleet::identity::Identity::new(
                &f.interface_name,
                &f.manufacturer,
                &f.serial_number,
            )
            .map_err(|e| fail("run", e.to_string()))?;
        }
        if beats_as != service.name {
            return Err(fail(
                "name",
                format!(
                    "it runs {:?}, whose heartbeat says {beats_as:?}: the launcher would never hear it; name the service {beats_as:?}",
                    service.run.first().map_or("", String::as_str)
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `text` checked as a launch file, from a directory of its own that
    /// is removed again (tests run in parallel: none shares one).
    fn spec(text: &str) -> Result<(), LaunchError> {
        static CALLS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("agv-launchcheck-{}-{call}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let file = dir.join("launch.toml");
        std::fs::write(&file, text).expect("write");
        let loaded = LaunchSpec::load(&file);
        let _ = std::fs::remove_dir_all(&dir);
        check(&loaded?, Path::new("t.toml"), "t")
    }

    #[test]
    fn a_typo_in_a_run_vector_names_service_and_argument() {
        let err = spec("[[service]]\nname = \"tracker\"\nrun = [\"tracker\", \"--pose-tolerance-mz\", \"5\"]\n")
            .unwrap_err();
        assert!(err.key.contains("tracker"), "{err}");
        assert!(err.reason.contains("--pose-tolerance-mz"), "{err}");
        let err =
            spec("[[service]]\nname = \"wheels\"\nrun = [\"wheels\", \"--start\", \"1,2\"]\n")
                .unwrap_err();
        assert!(err.reason.contains("1,2"), "{err}");
    }

    #[test]
    fn a_name_that_is_not_the_heartbeat_name_is_refused() {
        let err = spec("[[service]]\nname = \"track\"\nrun = [\"tracker\"]\n").unwrap_err();
        assert!(err.key.contains("name"), "{err}");
        assert!(err.reason.contains("\"tracker\""), "{err}");
        assert!(spec("[[service]]\nname = \"tracker\"\nrun = [\"tracker\"]\n").is_ok());
    }

    #[test]
    fn the_shipped_launch_files_pass() {
        use crate::supervisor::launchfile::Placeholders;
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let values = Placeholders {
            scenario: Some("tests/scenarios/launch-short.toml".into()),
            time_scale: Some(5.0),
            start: Some((-6.0, 0.0, 0.0)),
            report: Some("r.json".into()),
            lms_port: Some(2111),
            nav_link: Some("/dev/shm/agv.t/run/nav200".into()),
            params: Some("/dev/shm/agv.t/run/params.toml".into()),
            ..Placeholders::default()
        };
        let with_broker = |url: &str| Placeholders {
            broker: Some(url.into()),
            manufacturer: Some("agv-rs".into()),
            serial_number: Some("AGV-1".into()),
            interface_name: Some("uagv".into()),
            ..values.clone()
        };
        // The simulation's fleet service speaks plain MQTT to a local
        // broker; the vehicle's names its TLS files.
        for (name, url) in [
            ("launch/sim.toml", "mqtt://127.0.0.1:1883"),
            ("launch/vehicle.toml", "mqtts://broker.factory:8883"),
        ] {
            let file = root.join(name);
            for (values, fleet) in [(values.clone(), false), (with_broker(url), true)] {
                let values = &values;
                let spec = LaunchSpec::load(&file)
                    .and_then(|s| s.expand(&file, values))
                    .unwrap_or_else(|e| panic!("{e}"));
                check(&spec, &file, "t").unwrap_or_else(|e| panic!("{e}"));
                let has_fleet = spec.services.iter().any(|s| s.name == "fleet");
                assert_eq!(has_fleet, fleet, "{name}");
                let planner = spec.services.iter().find(|s| s.name == "planner");
                let planner = planner.unwrap_or_else(|| panic!("{name}: a planner"));
                assert!(planner.run.contains(&format!("--fleet={fleet}")), "{name}");
            }
        }
    }
}
