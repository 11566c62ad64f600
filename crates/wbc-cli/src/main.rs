//! `wbc`: hard-timed benches and batch scenario runs of the whole-body
//! controller.

mod alloc;
mod bench;
mod compare;
mod control;
mod exit;
mod inputs;
mod log_recover;
mod model_info;
mod reference;
mod run;
mod signals;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use exit::{Exit, EXIT_CODES_HELP};

#[global_allocator]
static GLOBAL: alloc::CountingAlloc = alloc::CountingAlloc;

/// Whole-body control of humanoid robots (Galdeano et al., IJHR 2021):
/// hard-timed benches, batch scenario runs and model inspection.
#[derive(Debug, Parser)]
#[command(name = "wbc", version, after_help = EXIT_CODES_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the controller step in a hard-timed loop and report its latency,
    /// wake-up jitter, deadline misses and heap allocations.
    #[command(after_help = EXIT_CODES_HELP)]
    Bench(bench::BenchArgs),
    /// Run scenario files against the reduced plant, in parallel; write a
    /// summary, an MCAP log per run and one CSV table.
    #[command(after_help = run::RUN_HELP)]
    Run(run::RunArgs),
    /// Print a URDF model's joints and limits, frames, total mass and the
    /// centre of mass at q = 0.
    #[command(after_help = EXIT_CODES_HELP)]
    Model(model_info::ModelArgs),
    /// Time wbc's kinematics (FK and the step's Jacobians) and its whole
    /// step, for the side-by-side run against Pinocchio (benches/pinocchio).
    #[command(name = "bench-compare", after_help = EXIT_CODES_HELP)]
    BenchCompare(compare::CompareArgs),
    /// Time the kinematics and the whole step against the robot's size: the
    /// synthetic chains, trees and humanoids and the robots of a manifest
    /// (benches/scale/models.toml).
    #[command(name = "bench-scale", after_help = EXIT_CODES_HELP)]
    BenchScale(bench::scale::ScaleArgs),
    /// Work on MCAP logs: `wbc log recover IN OUT` rewrites a log cut short
    /// (a killed run) into a complete, indexed one.
    #[command(after_help = EXIT_CODES_HELP)]
    Log(log_recover::LogArgs),
}

fn main() -> ExitCode {
    // clap exits with 2 on a usage error and 0 for --help and --version.
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Bench(args) => bench::run(args).map(|()| Exit::Ok),
        Command::Run(args) => run::run(args),
        Command::Model(args) => model_info::run(args).map(|()| Exit::Ok),
        Command::BenchCompare(args) => compare::run(args).map(|()| Exit::Ok),
        Command::BenchScale(args) => bench::scale::run(args).map(|()| Exit::Ok),
        Command::Log(args) => log_recover::run(args).map(|()| Exit::Ok),
    };
    match result {
        Ok(exit) => exit.into(),
        Err(e) => {
            eprintln!("wbc: error: {e}");
            e.exit.into()
        }
    }
}
