use crate::util::*;
use agv_shared::msg::{StopReason, WheelState};
use std::time::Instant;

/// Plant (owning simulated time at 5x, lock-step), wheel loop, a scanner
/// seeing everything at `scan_range_m`, and one `agv echo wheels/state`
/// that stays subscribed (a subscriber joining costs the publisher a
/// connection set-up, which would spoil the allocation count).
struct Vehicle {
    sut: TestDomain,
    plant: Spawned,
    scanner: Spawned,
    states: Spawned,
}

fn vehicle(test: &str, scan_range_m: &str) -> Vehicle {
    let mut sut = TestDomain::new(test);
    let plant = sut.spawn(&["--clock", "sim", "run", "plant", "--time-scale", "5"]);
    sut.spawn(&["--clock", "sim", "run", "wheels", "--no-mlock"]);
    let scanner = sut.spawn(&[
        "--clock",
        "sim",
        "run",
        "scan-pattern",
        "--rate-hz",
        "25",
        "--uniform-range",
        scan_range_m,
    ]);
    let states = sut.spawn(&["echo", "wheels/state", "--json"]);
    Vehicle {
        sut,
        plant,
        scanner,
        states,
    }
}

/// Reads wheel states until `accept` holds; panics after the watchdog.
fn wait_for(v: &Vehicle, what: &str, accept: impl Fn(&WheelState) -> bool) -> WheelState {
    let deadline = Instant::now() + WATCHDOG;
    loop {
        let s: WheelState = serde_json::from_str(&v.states.next_line()).expect("wheel state");
        if accept(&s) {
            return s;
        }
        assert!(
            Instant::now() < deadline,
            "never saw {what}; last state {s:?}"
        );
    }
}

fn reason(s: &WheelState) -> StopReason {
    s.stop_reason().expect("valid stop reason")
}

fn at_cruise(s: &WheelState) -> bool {
    reason(s) == StopReason::None && (s.v_mps - 0.25).abs() < 0.01
}

fn stopped_because(s: &WheelState, why: StopReason) -> bool {
    reason(s) == why && s.wheel_radps.iter().all(|w| w.abs() < 0.02) && s.v_mps.abs() < 0.002
}

/// Drive commands that stop coming (the sender's --duration ends) go stale:
/// the loop stops the vehicle to zero wheel speed and reports why. Also
/// checks what the cycle allocates: only iceoryx2's one allocation per
/// published sample (about 1.2 per cycle: the motor command every cycle,
/// state and pose every tenth).
#[test]
fn stale_drive_command_stops_the_vehicle() {
    let mut v = vehicle("wheels-stale", "10");
    v.sut
        .spawn(&["--clock", "sim", "drive", "0.25", "0", "--duration", "4s"]);
    let first = wait_for(&v, "cruise speed", at_cruise);
    // Steady state: two states at least 1000 cycles apart.
    let later = wait_for(&v, "1000 more cycles", |s| s.cycles >= first.cycles + 1000);
    let per_cycle = (later.cycle_allocations - first.cycle_allocations) as f64
        / (later.cycles - first.cycles) as f64;
    assert!(per_cycle <= 1.25, "{per_cycle} allocations per cycle");
    assert!(
        per_cycle >= 1.0,
        "{per_cycle}: the count is not being taken"
    );
    assert_eq!(later.overruns, 0, "lock-step cycles are never late");
    wait_for(&v, "a stop for the stale command", |s| {
        stopped_because(s, StopReason::StaleCommand)
    });
}

/// SIGKILL the process that sends drive commands: the vehicle stops.
#[test]
fn killing_the_command_sender_stops_the_vehicle() {
    let mut v = vehicle("wheels-kill", "10");
    let driver = v.sut.spawn(&["--clock", "sim", "drive", "0.25", "0"]);
    wait_for(&v, "cruise speed", at_cruise);
    v.sut.signal_and_reap(driver.pid, libc::SIGKILL);
    wait_for(&v, "a stop after the sender died", |s| {
        stopped_because(s, StopReason::StaleCommand)
    });
}

/// An object 0.3 m from the scanner (inside the protective field) stops the
/// vehicle although fresh drive commands keep arriving.
#[test]
fn an_object_in_the_protective_field_stops_the_vehicle() {
    let mut v = vehicle("wheels-field", "10");
    v.sut.spawn(&["--clock", "sim", "drive", "0.25", "0"]);
    wait_for(&v, "cruise speed", at_cruise);
    let scanner = v.scanner.pid;
    v.sut.signal_and_reap(scanner, libc::SIGKILL);
    v.sut.spawn(&[
        "--clock",
        "sim",
        "run",
        "scan-pattern",
        "--rate-hz",
        "25",
        "--uniform-range",
        "0.3",
    ]);
    wait_for(&v, "a protective-field stop", |s| {
        stopped_because(s, StopReason::ProtectiveField)
    });
}

/// The motor driver (the plant, which also owns simulated time) dies: the
/// loop reports missing motor feedback and disables the motors.
#[test]
fn lost_motor_feedback_is_reported() {
    let mut v = vehicle("wheels-feedback", "10");
    v.sut.spawn(&["--clock", "sim", "drive", "0.25", "0"]);
    wait_for(&v, "cruise speed", at_cruise);
    let plant = v.plant.pid;
    v.sut.signal_and_reap(plant, libc::SIGKILL);
    let s = wait_for(&v, "a motor-feedback stop", |s| {
        reason(s) == StopReason::MotorFeedback
    });
    assert_eq!(s.motors_enabled, 0);
}

/// `agv drive 0.2 1e41`: the heading is finite as f64 and infinite as f32.
/// The wheel loop refuses the command (stops, says why), never puts a
/// non-finite voltage out, and drives normally on the next sane command:
/// nothing stayed NaN in the loop or the plant.
#[test]
fn a_command_infinite_as_f32_stops_and_leaves_nothing_nan() {
    let mut v = vehicle("wheels-inf", "10");
    let bad = v
        .sut
        .spawn(&["--clock", "sim", "drive", "0.2", "1e41", "--duration", "2s"]);
    let s = wait_for(&v, "the refusal", |s| {
        reason(s) == StopReason::InvalidCommand
    });
    assert!(
        s.voltage_v.iter().all(|u| u.is_finite() && u.abs() <= 24.0),
        "{s:?}"
    );
    for _ in 0..50 {
        let s: WheelState = serde_json::from_str(&v.states.next_line()).expect("state");
        assert!(
            s.voltage_v
                .iter()
                .chain(&s.wheel_radps)
                .all(|x| x.is_finite()),
            "{s:?}"
        );
    }
    v.sut.wait_for_exit(bad.pid);
    v.sut.spawn(&["--clock", "sim", "drive", "0.25", "0"]);
    wait_for(&v, "cruise speed after the bad command", at_cruise);
}

/// A command that claims to be valid for 10 s stops the vehicle within the
/// wheel loop's cap (0.5 s by default) once its sender has gone.
#[test]
fn a_long_validity_is_capped_after_the_sender_goes() {
    let mut v = vehicle("wheels-cap", "10");
    let commands = v.sut.spawn(&["echo", "drive/command", "--json"]);
    let sender = v.sut.spawn(&[
        "--clock",
        "sim",
        "drive",
        "0.25",
        "0",
        "--valid-for",
        "10s",
        "--duration",
        "2s",
    ]);
    wait_for(&v, "cruise speed", at_cruise);
    v.sut.wait_for_exit(sender.pid);
    let stale = wait_for(&v, "a stop for the stale command", |s| {
        reason(s) == StopReason::StaleCommand
    });
    let mut last_command_ns = 0;
    while let Ok(line) = commands.lines.try_recv() {
        let c: agv_shared::msg::DriveCommand = serde_json::from_str(&line).expect("command");
        last_command_ns = last_command_ns.max(c.header.stamp_ns);
    }
    assert!(last_command_ns > 0, "the echo saw the commands");
    let after_s = (stale.header.stamp_ns - last_command_ns) as f64 * 1e-9;
    eprintln!("stale {after_s:.3} s after the last command (validity 10 s, cap 0.5 s)");
    assert!(
        (0.45..=0.6).contains(&after_s),
        "stopped {after_s:.3} s after the last command"
    );
}

/// Reversing is refused: the front scanner's field does not cover the
/// space behind the vehicle.
#[test]
fn reversing_is_refused_without_a_rear_field() {
    let mut v = vehicle("wheels-reverse", "10");
    v.sut.spawn(&["--clock", "sim", "drive", "-0.5", "0"]);
    let s = wait_for(&v, "the refusal", |s| reason(s) == StopReason::NoRearField);
    assert!(s.v_mps.abs() < 0.002, "{s:?}");
}
