//! `wbc bench`: the step in a hard-timed loop, with its latency, wake-up
//! jitter, deadline misses and allocations.

mod rt;
mod stats;
mod telemetry;
pub mod timed_loop;
mod workload;

use std::cell::RefCell;
use std::path::PathBuf;
use std::time::Duration;

use clap::Args;

use crate::exit::CliError;
use crate::inputs;
use crate::reference::{Reference, ReferenceKind};
use crate::signals;
use stats::BenchReport;
use timed_loop::LoopConfig;
use workload::PlaceholderController;

/// Standard gravity, m/s^2.
const G: f64 = 9.81;

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Robot model (URDF). Without it a 26-joint stand-in workload runs.
    #[arg(long, value_name = "URDF")]
    pub model: Option<PathBuf>,
    /// Controller configuration (TOML).
    #[arg(long, value_name = "TOML")]
    pub config: Option<PathBuf>,
    /// Loop rate, Hz.
    #[arg(long, default_value = "1000", value_parser = parse_rate, value_name = "HZ")]
    pub rate: f64,
    /// How long to run: 500ms, 1s, 60s, 2m...
    #[arg(long, default_value = "60s", value_parser = parse_duration, value_name = "TIME")]
    pub duration: Duration,
    /// Reference to track, with its default parameters.
    #[arg(long, value_enum, default_value_t = ReferenceKind::Stance)]
    pub reference: ReferenceKind,
    /// Write telemetry to this MCAP file (by a writer thread, off the loop).
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Pin the loop thread to this CPU.
    #[arg(long, value_name = "N")]
    pub cpu: Option<usize>,
    /// Lock all memory (mlockall) before the loop.
    #[arg(long)]
    pub mlock: bool,
    /// Run the loop thread under SCHED_FIFO at this priority (1-99).
    #[arg(long, value_name = "PRIO", value_parser = clap::value_parser!(i32).range(1..=99))]
    pub fifo: Option<i32>,
    /// Sleep until this long before each release, then spin.
    #[arg(long, default_value = "50us", value_parser = humantime::parse_duration, value_name = "TIME")]
    pub spin: Duration,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// What the loop's two hooks share.
struct BenchState {
    controller: PlaceholderController,
    q: Vec<f64>,
    q_cmd: Vec<f64>,
    forces: [f64; 8],
    step_error: Option<String>,
}

fn parse_rate(s: &str) -> Result<f64, String> {
    let rate: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number of Hz"))?;
    if !(rate.is_finite() && rate > 0.0 && rate <= 100_000.0) {
        return Err(format!(
            "{s} Hz: the rate must be above 0 and at most 100000"
        ));
    }
    Ok(rate)
}

/// Parses 500ms, 1s, 60s, 2m, 1m30s...; a bare number is seconds.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    let d = match s.trim().parse::<f64>() {
        Ok(secs) if secs.is_finite() && secs >= 0.0 => Duration::from_secs_f64(secs),
        Ok(_) => return Err(format!("'{s}' is not a duration")),
        Err(_) => humantime::parse_duration(s).map_err(|e| format!("'{s}': {e}"))?,
    };
    if d.is_zero() {
        return Err(format!("'{s}': the duration must be above zero"));
    }
    Ok(d)
}

/// Runs the bench; prints the report on stdout.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let model = args.model.as_deref().map(inputs::load_model).transpose()?;
    if let Some(config) = &args.config {
        // The controller's typed configuration is read here once it exists;
        // until then the file is only checked to be readable TOML.
        inputs::check_config(config)?;
    }
    let period_ns = (1e9 / args.rate).round() as u64;
    let steps = (args.duration.as_secs_f64() * args.rate).round().max(1.0) as u64;
    let config = LoopConfig {
        period_ns,
        steps,
        spin_ns: args.spin.as_nanos().min(u128::from(period_ns)) as u64,
    };

    // PLACEHOLDER: replace with
    // `wbc_core::controller::Controller::new(model, config)?` and keep the
    // loop below as it is: its `step` has the same signature.
    let workload_name = if model.is_some() {
        "placeholder: forward kinematics + CoM of the model + 12-row damped solve"
    } else {
        "placeholder: 26-joint stand-in, 12-row damped solve (no --model)"
    };
    let controller = PlaceholderController::new(model, Reference::default_of(args.reference));

    let nq = controller.nq();
    let mut telemetry = match &args.mcap {
        Some(path) => Some(
            telemetry::start(path, controller.joint_names())
                .map_err(|e| CliError::runtime(format!("cannot start the MCAP log: {e}")))?,
        ),
        None => None,
    };
    let (mut sender, writer) = match telemetry.take() {
        Some((s, w)) => (Some(s), Some(w)),
        None => (None, None),
    };

    signals::install();
    let cpu = args.cpu;
    let mlock = args.mlock;
    let fifo = args.fifo;
    let rate = args.rate;
    let stop = signals::stop_flag();

    let handle = std::thread::Builder::new()
        .name("wbc-rt".into())
        .spawn(move || {
            let mut report = rt::RtReport::default();
            rt::tighten_timer_slack(&mut report);
            if let Some(cpu) = cpu {
                rt::pin_to_cpu(cpu, &mut report);
            }
            if mlock {
                rt::lock_memory(&mut report);
            }
            if let Some(priority) = fifo {
                rt::set_fifo(priority, &mut report);
            }
            for w in &report.warnings {
                eprintln!("wbc: warning: {w}");
            }

            // The reduced plant of the bench: ideal position servos
            // (q <- q_cmd) and the weight spread evenly over the 8 sensors.
            // Both hooks of the loop reach the state through one RefCell.
            let state = RefCell::new(BenchState {
                forces: [controller.total_mass() * G / 8.0; 8],
                controller,
                q: vec![0.0; nq],
                q_cmd: vec![0.0; nq],
                step_error: None,
            });
            let stats = timed_loop::run(
                &config,
                stop,
                |_k, t| {
                    let mut guard = state.borrow_mut();
                    let s = &mut *guard;
                    match s.controller.step(&s.q, &s.forces, t) {
                        Ok(q_cmd) => s.q_cmd.copy_from_slice(q_cmd),
                        Err(e) => {
                            if s.step_error.is_none() {
                                s.step_error = Some(format!("step at t = {t} s: {e}"));
                            }
                        }
                    }
                },
                |_k, t| {
                    let mut guard = state.borrow_mut();
                    let s = &mut *guard;
                    if let Some(sender) = sender.as_mut() {
                        let tel = s.controller.telemetry();
                        sender.send(|sample| {
                            sample.t = t;
                            sample.q.copy_from_slice(&s.q);
                            sample.q_cmd.copy_from_slice(&s.q_cmd);
                            sample.com_desired = tel.com_desired;
                            sample.com = tel.com;
                        });
                    }
                    // Ideal servos: the next step measures this command.
                    s.q.copy_from_slice(&s.q_cmd);
                },
            );
            let step_error = state.into_inner().step_error;
            let dropped = sender.as_ref().map_or(0, |s| s.dropped());
            drop(sender);
            (stats, report, dropped, step_error)
        })
        .map_err(|e| CliError::runtime(format!("cannot start the loop thread: {e}")))?;
    let (stats, rt_report, dropped, step_error) = handle
        .join()
        .map_err(|_| CliError::runtime("the loop thread panicked"))?;
    if let Some(writer) = writer {
        writer
            .join()
            .map_err(|e| CliError::runtime(format!("MCAP log: {e}")))?;
    }

    let report = BenchReport::new(&stats, rate, workload_name.to_string(), dropped, rt_report);
    if args.json {
        let json = serde_json::to_string(&report)
            .map_err(|e| CliError::runtime(format!("cannot encode the report: {e}")))?;
        println!("{json}");
    } else {
        println!("{report}");
    }
    if stats.steps < config.steps {
        eprintln!(
            "wbc: stopped by a signal after {} of {} steps",
            stats.steps, config.steps
        );
    }
    if let Some(e) = step_error {
        return Err(CliError {
            exit: crate::exit::Exit::RunFailed,
            message: e,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_parse() {
        assert_eq!(parse_duration("500ms"), Ok(Duration::from_millis(500)));
        assert_eq!(parse_duration("1s"), Ok(Duration::from_secs(1)));
        assert_eq!(parse_duration("60s"), Ok(Duration::from_secs(60)));
        assert_eq!(parse_duration("2m"), Ok(Duration::from_secs(120)));
        assert_eq!(parse_duration("1.5"), Ok(Duration::from_millis(1500)));
        assert!(parse_duration("0s").is_err());
        assert!(parse_duration("soon").is_err());
        assert!(parse_duration("-1").is_err());
    }

    #[test]
    fn rates_parse() {
        assert_eq!(parse_rate("1000"), Ok(1000.0));
        assert!(parse_rate("0").is_err());
        assert!(parse_rate("fast").is_err());
    }
}
