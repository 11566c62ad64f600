//! Exit codes of `wbc` and the error type that carries one.

use std::fmt;
use std::process::ExitCode;

/// The documented exit codes (see `wbc --help`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// Everything ran, nothing fell.
    Ok = 0,
    /// A run failed: the robot fell, or a run stopped on an error of its own.
    RunFailed = 1,
    /// Bad command line (clap exits with this code itself; `usage` for
    /// what clap cannot check).
    Usage = 2,
    /// A bad input file: scenario, model or config (unreadable, malformed,
    /// wrong field).
    BadInput = 3,
    /// A runtime error: I/O on outputs or logs, a thread that died.
    Runtime = 4,
    /// `wbc run` stopped by SIGINT or SIGTERM (128 + SIGINT's 2, as shells
    /// and `wbc-sim` report it); what ran is written.
    Interrupted = 130,
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> Self {
        ExitCode::from(e as u8)
    }
}

/// The text of `wbc --help` after the options.
pub const EXIT_CODES_HELP: &str = "\
Exit codes:
  0  ok
  1  a run failed or the robot fell
  2  usage error (bad command line)
  3  bad input file (scenario, model or config): unreadable, malformed, or a bad field
  4  runtime error (I/O on outputs or logs)";

/// An error that ends the command, with its exit code.
#[derive(Debug)]
pub struct CliError {
    pub exit: Exit,
    pub message: String,
}

impl CliError {
    pub fn usage(message: impl Into<String>) -> Self {
        Self {
            exit: Exit::Usage,
            message: message.into(),
        }
    }

    pub fn bad_input(message: impl Into<String>) -> Self {
        Self {
            exit: Exit::BadInput,
            message: message.into(),
        }
    }

    pub fn runtime(message: impl Into<String>) -> Self {
        Self {
            exit: Exit::Runtime,
            message: message.into(),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for CliError {}
