//! `wbc log recover IN OUT`: a log cut short (a killed run) rewritten into a
//! complete, indexed MCAP file that every reader opens.

use std::path::PathBuf;

use clap::{Args, Subcommand};
use wbc_core::log::{recover, LogError};

use crate::exit::CliError;

#[derive(Debug, Args)]
pub struct LogArgs {
    #[command(subcommand)]
    pub command: LogCommand,
}

#[derive(Debug, Subcommand)]
pub enum LogCommand {
    /// Copy every message of the complete chunks of IN (a log whose writer
    /// was killed) into OUT, a finished MCAP file with summary and indexes.
    Recover {
        #[arg(value_name = "IN.mcap")]
        input: PathBuf,
        #[arg(value_name = "OUT.mcap")]
        output: PathBuf,
    },
}

pub fn run(args: &LogArgs) -> Result<(), CliError> {
    let LogCommand::Recover { input, output } = &args.command;
    if input == output {
        return Err(CliError::bad_input(format!(
            "{}: IN and OUT must differ (the input is read while the output is written)",
            input.display()
        )));
    }
    let found = recover(input, output).map_err(|e| match e {
        LogError::Io { ref path, .. } | LogError::Mcap { ref path, .. } if path == output => {
            CliError::runtime(e.to_string())
        }
        e => CliError::bad_input(e.to_string()),
    })?;
    let cut = found.cut.map_or_else(
        || "the input was complete".to_owned(),
        |c| format!("the input ends early ({c})"),
    );
    println!(
        "{}: {} messages, {} attachments and {} metadata records recovered from {}; {cut}",
        output.display(),
        found.messages,
        found.attachments,
        found.metadata,
        input.display()
    );
    Ok(())
}
