//! Exit codes, decided here and nowhere else.
//!
//! | code | meaning |
//! |---|---|
//! | 0 | success, or a clean stop on SIGINT/SIGTERM |
//! | 1 | bad configuration or usage: nothing was started |
//! | 2 | a runtime fault: something started and then failed |
use std::process::ExitCode;

/// How a command failed.
#[derive(Debug)]
pub enum Failure {
    /// Bad arguments, files or names; nothing ran.
    Config(anyhow::Error),
    /// Something failed while running.
    Runtime(anyhow::Error),
}

impl Failure {
    /// The exit code for this failure.
    pub fn code(&self) -> ExitCode {
        match self {
            Failure::Config(_) => ExitCode::from(1),
            Failure::Runtime(_) => ExitCode::from(2),
        }
    }

    /// The same failure with `context` in front of its error.
    pub fn context(self, context: String) -> Self {
        match self {
            Failure::Config(e) => Failure::Config(e.context(context)),
            Failure::Runtime(e) => Failure::Runtime(e.context(context)),
        }
    }

    /// The error with its cause chain.
    pub fn error(&self) -> &anyhow::Error {
        match self {
            Failure::Config(e) | Failure::Runtime(e) => e,
        }
    }
}

/// Result of a command.
pub type Outcome = Result<(), Failure>;

/// Marks an error as a configuration error.
pub fn config(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Config(e.into())
}

/// Marks an error as a runtime fault.
pub fn runtime(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Runtime(e.into())
}

/// True when writing to stdout failed because the reader went away
/// (`agv echo ... | head`): that is a normal end, not a fault.
pub fn is_broken_pipe(e: &std::io::Error) -> bool {
    e.kind() == std::io::ErrorKind::BrokenPipe
}
