//! The `agv` command line: one binary, many processes. `agv run <service>`
//! runs one service as its own process; the tools (`topics`, `echo`, `hz`,
//! `clean`) look into a running domain. `main.rs` only parses and maps the
//! outcome to an exit code ([`exit`]).
pub mod alloc_count;
pub mod args;
pub mod cli;
pub mod context;
pub mod exit;
pub mod launchcheck;
pub mod launcher;
pub mod launchfile;
pub mod launchlock;
pub mod mission;
pub mod params;
pub mod plot;
pub mod profile;
pub mod record;
pub mod reference;
pub mod replay;
pub mod rt;
pub mod sd_notify;
pub mod services;
pub mod spawn;
pub mod supervise;
pub mod tools;
