//! `wbc run`: scenario files against the reduced plant, in parallel.
//!
//! Each run writes `<out>/<name>/summary.json` and `<out>/<name>/run.mcap`;
//! the batch writes `<out>/summary.csv`, one row per run.

mod closed_loop;
mod figures;
mod scenario;
mod sim;
mod toml_path;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::exit::{CliError, Exit};
use crate::{control, inputs, signals};
use sim::{RunSummary, Status};

/// `wbc run --help`, after the options.
pub const RUN_HELP: &str = "\
A scenario is a TOML file (docs/scenarios.md), the format wbc-sim --scenario
also reads: name, optional title, duration (s), either robot (a robot
description, which names its URDF and config) or model and config (paths
relative to the file), optional stabilizer (true/false or \"on\"/\"off\"/\"paper\",
default \"on\"), and optional [reference] (kind = \"stance\" | \"sine\" | \"walk\"
and its parameters; a walk's missing ones from the robot's [sim.walk]), [gains],
[solver] (feedforward) and [disturbances] (com_offset, payload, ground_tilt_deg
with tilt_start and tilt_ramp, sensor_noise, slope). The reduced plant refuses
slope, and a URDF inside a Python package: run those with wbc-sim --scenario.
The paper's experiments are scenarios/experiments/<robot>/*.toml. An error in a
file names its file, line and field.

Exit codes:
  0  ok
  1  a run failed or the robot fell
  2  usage error (bad command line)
  3  bad input file (scenario, model or config): unreadable, malformed, or a bad field
  4  runtime error (I/O on outputs or logs)
  130  interrupted (SIGINT or SIGTERM): the table holds every run, as far as it went";

#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario files.
    #[arg(required = true, value_name = "SCENARIO.toml")]
    pub scenarios: Vec<PathBuf>,
    /// Runs at a time (default: one per CPU).
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Output folder: one subfolder per run, and summary.csv.
    #[arg(long, short = 'o', default_value = "wbc-runs", value_name = "DIR")]
    pub out: PathBuf,
}

/// Runs the batch; returns the exit code to end with.
pub fn run(args: &RunArgs) -> Result<Exit, CliError> {
    // Every input is checked before anything runs, and every bad one reported.
    let mut errors = Vec::new();
    let mut scenarios = Vec::new();
    for file in &args.scenarios {
        match scenario::load(file) {
            Ok(s) => scenarios.push(s),
            Err(e) => errors.push(e.to_string()),
        }
    }
    let mut seen: BTreeMap<&str, &scenario::Scenario> = BTreeMap::new();
    for s in &scenarios {
        if let Some(first) = seen.insert(&s.name, s) {
            errors.push(format!(
                "scenario {}:{}: field `name`: \"{}\" is also the name of {}:{}; each run needs its own output folder",
                s.file.display(),
                s.name_line,
                s.name,
                first.file.display(),
                first.name_line
            ));
        }
    }
    // What the reduced plant cannot model is refused before anything runs.
    scenarios.retain(|s| match s.check_reduced_plant() {
        Ok(()) => true,
        Err(e) => {
            errors.push(e.to_string());
            false
        }
    });
    let mut models = Vec::new();
    for s in &scenarios {
        let scenario::ModelFile::File(model_file) = &s.model else {
            continue; // refused above
        };
        let loaded = inputs::load_model(model_file).and_then(|m| {
            let config = control::load_config(&s.config)?;
            let config = match s.stabilizer {
                scenario::StabilizerChoice::Paper => config
                    .with_stabilizer_variant("paper")
                    .map_err(|e| {
                        CliError::bad_input(format!(
                            "field `stabilizer`: \"paper\" needs the config's [stabilizer_variants.paper]: {e}"
                        ))
                    })?,
                _ => config,
            };
            Ok((m, config))
        });
        match loaded {
            Ok(m) => {
                // A payload's link and the start posture are checked here, with
                // the inputs, not at run time.
                if let Err(e) = s.check_link(&m.0, model_file) {
                    errors.push(e.to_string());
                }
                if let Err(e) = control::initial_posture(&m.0, &m.1, &s.config) {
                    errors.push(format!("scenario {}: {}", s.file.display(), e.message));
                }
                // What the configuration asks of the model (its frames, joints
                // and ranges) is a bad input too, found before anything runs.
                if let Err(e) = wbc_core::Controller::new(std::sync::Arc::clone(&m.0), m.1.clone())
                {
                    let e = control::config_error(&s.config, &e);
                    errors.push(format!("scenario {}: {}", s.file.display(), e.message));
                }
                models.push(m);
            }
            Err(e) => errors.push(format!("scenario {}: {e}", s.file.display())),
        }
    }
    if !errors.is_empty() {
        for e in &errors {
            eprintln!("wbc: error: {e}");
        }
        return Ok(Exit::BadInput);
    }

    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::runtime(format!(
            "cannot create the output folder {}: {e}",
            args.out.display()
        ))
    })?;
    signals::install();
    let stop = signals::stop_flag();
    let jobs = worker_count(args.jobs, scenarios.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::runtime(format!("cannot start {jobs} worker threads: {e}")))?;

    let bars = MultiProgress::new();
    let style = ProgressStyle::with_template("{prefix:>24} [{bar:30}] {percent:>3}% {elapsed}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
    let runs: Vec<_> = scenarios
        .iter()
        .zip(&models)
        .map(|(s, m)| {
            let bar = bars.add(ProgressBar::new((s.duration / 1e-3).round() as u64));
            bar.set_style(style.clone());
            bar.set_prefix(s.name.clone());
            (s, m, bar)
        })
        .collect();
    let results: Vec<Result<RunSummary, CliError>> = pool.install(|| {
        runs.par_iter()
            .map(|(s, m, bar)| {
                let result = sim::simulate(s, &m.0, &m.1, &args.out.join(&s.name), bar, stop);
                bar.finish();
                result
            })
            .collect()
    });

    let mut csv = String::from(
        "name,status,reference,stabilizer,fall_t_s,simulated_s,steps,min_mx_m,min_my_m,max_zmp_error_m,rms_com_error_m,sine_amplitude_m,wall_s,scenario,mcap,error\n",
    );
    let mut exit = Exit::Ok;
    for ((s, _, _), result) in runs.iter().zip(&results) {
        match result {
            Ok(r) => {
                let status = match r.status {
                    Status::Ok => "ok",
                    Status::Fell => "fell",
                    Status::Interrupted => "interrupted",
                };
                exit = match (r.status, exit) {
                    (_, Exit::Runtime) | (Status::Ok, _) => exit,
                    (Status::Interrupted, _) => Exit::Interrupted,
                    (Status::Fell, Exit::Ok) => Exit::RunFailed,
                    (Status::Fell, _) => exit,
                };
                let fall_t = r.fall.as_ref().map_or(String::new(), |f| f.t.to_string());
                let _ = writeln!(
                    csv,
                    "{},{status},{},{},{fall_t},{},{},{},{},{},{},{},{:.3},{},{},",
                    csv_field(&r.name),
                    r.reference.kind(),
                    r.stabilizer,
                    r.simulated_s,
                    r.steps,
                    r.min_mx,
                    r.min_my,
                    r.max_zmp_error,
                    r.rms_com_error,
                    r.sine_amplitude_m.map_or(String::new(), |a| a.to_string()),
                    r.wall_s,
                    csv_field(&r.scenario.display().to_string()),
                    csv_field(&r.mcap.display().to_string()),
                );
                let fall = r.fall.as_ref().map_or(String::new(), |f| {
                    format!(" at t = {:.3} s: {}", f.t, f.cause)
                });
                println!("{:<24} {status}{fall}", r.name);
            }
            Err(e) => {
                exit = Exit::Runtime;
                let _ = writeln!(
                    csv,
                    "{},error,{},{},,,,,,,,,,{},,{}",
                    csv_field(&s.name),
                    s.reference.kind(),
                    s.stabilizer.enabled(),
                    csv_field(&s.file.display().to_string()),
                    csv_field(&e.message)
                );
                eprintln!("wbc: error: run {}: {e}", s.name);
            }
        }
    }
    let table = args.out.join(scenario::SUMMARY_FILE);
    std::fs::write(&table, csv)
        .map_err(|e| CliError::runtime(format!("cannot write {}: {e}", table.display())))?;
    Ok(exit)
}

/// Runs at a time: as asked, but no more than the CPUs or the runs.
fn worker_count(asked: Option<u16>, runs: usize) -> usize {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = cpus.min(runs).max(1);
    match asked.map(usize::from) {
        Some(n) if n > cap => {
            eprintln!("wbc: note: --jobs {n} capped to {cap} ({cpus} CPUs available, {runs} runs)");
            cap
        }
        Some(n) => n,
        None => cap,
    }
}

/// A CSV field, quoted when it needs to be.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
