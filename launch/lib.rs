//! The `agv` command line: one binary, many processes. `agv run <service>`
//! runs one service as its own process; the tools (`topics`, `echo`, `hz`,
//! `clean`) look into a running domain. `main.rs` only parses and maps the
//! outcome to an exit code ([`exit`]).
pub mod alloc_count;
pub mod args;
pub mod cli;
pub mod context;
pub mod exit;
pub mod params;
pub mod plot;
pub mod profile;
pub mod record;
pub mod reference;
pub mod replay;
pub mod rt;
pub mod services;
pub mod sim;
pub mod supervisor;
pub mod tools;
