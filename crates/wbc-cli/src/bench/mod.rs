//! `wbc bench`: the step in a hard-timed loop, with its latency, wake-up
//! jitter, deadline misses and allocations.

mod floor;
mod rt;
pub mod scale;
mod stats;
mod telemetry;
pub mod timed_loop;

use std::cell::RefCell;
use std::path::PathBuf;
use std::time::Duration;

use clap::Args;

use nalgebra::{Isometry3, Point3};
use wbc_core::stabilizer::centre_of_pressure;
use wbc_core::Controller;

use crate::control;
use crate::exit::CliError;
use crate::inputs;
use crate::reference::{Reference, ReferenceKind};
use crate::signals;
use stats::BenchReport;
use timed_loop::LoopConfig;
use wbc_core::plant::{Measurement, PlantDisturbances, ReducedPlant, SETTLE_STEPS};

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Robot model (URDF); the default is looked up from the current folder,
    /// then in the repository the binary was built from.
    #[arg(long, value_name = "URDF", default_value = control::DEFAULT_MODEL)]
    pub model: PathBuf,
    /// Controller configuration (TOML); default looked up as --model's.
    #[arg(long, value_name = "TOML", default_value = control::DEFAULT_CONFIG)]
    pub config: PathBuf,
    /// Run without the stabilizer.
    #[arg(long)]
    pub no_stabilizer: bool,
    /// Loop rate, Hz.
    // A negative value is one the parsers refuse by name, not an unknown flag.
    #[arg(long, default_value = "1000", value_parser = parse_rate, value_name = "HZ", allow_hyphen_values = true)]
    pub rate: f64,
    /// How long to run: 500ms, 1s, 60s, 2m...
    #[arg(long, default_value = "60s", value_parser = parse_duration, value_name = "TIME", allow_hyphen_values = true)]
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
    /// Skip the floor: the same loop, as long, with an empty workload, run
    /// after the step's so that the report separates the machine's jitter from the step.
    #[arg(long)]
    pub no_floor: bool,
}

/// What the loop's two hooks share.
struct BenchState {
    controller: Controller,
    plant: ReducedPlant,
    /// The last measurement: its forces go to the next step.
    measurement: Measurement,
    q: Vec<f64>,
    q_cmd: Vec<f64>,
    step_error: Option<String>,
    plant_error: Option<String>,
}

/// A point of the right-foot frame in the ground frame.
fn to_ground(g: &Isometry3<f64>, p: &[f64; 3]) -> [f64; 3] {
    let p = g * Point3::new(p[0], p[1], p[2]);
    [p.x, p.y, p.z]
}

fn parse_rate(s: &str) -> Result<f64, String> {
    let rate: f64 = s
        .parse()
        .map_err(|_| format!("'{s}' is not a number of Hz"))?;
    // At least 1 mHz: a period of at most 1000 s, so that the release times
    // (ns, u64) cannot overflow (1e-11 Hz wrapped them and ran at once).
    if !(rate.is_finite() && (1e-3..=100_000.0).contains(&rate)) {
        return Err(format!("{s} Hz: the rate must be 0.001 to 100000"));
    }
    Ok(rate)
}

/// Parses 500ms, 1s, 60s, 2m, 1m30s...; a bare number is seconds.
pub fn parse_duration(s: &str) -> Result<Duration, String> {
    if s.trim().starts_with('-') {
        return Err(format!("'{s}' is not a duration: it must be above zero"));
    }
    let d = match s.trim().parse::<f64>() {
        Ok(secs) if secs.is_finite() && secs >= 0.0 => Duration::from_secs_f64(secs),
        Ok(_) => return Err(format!("'{s}' is not a duration: it must be above zero")),
        Err(_) => humantime::parse_duration(s).map_err(|e| format!("'{s}': {e}"))?,
    };
    if d.is_zero() {
        return Err(format!("'{s}': the duration must be above zero"));
    }
    Ok(d)
}

/// Runs the bench; prints the report on stdout.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let model_path = control::resolve_default(&args.model, control::DEFAULT_MODEL);
    let config_path = control::resolve_default(&args.config, control::DEFAULT_CONFIG);
    let model = inputs::load_model(&model_path)?;
    let cfg = ReducedPlant::served(&inputs::check_config(&config_path)?);
    let period_ns = (1e9 / args.rate).round() as u64;
    let steps = (args.duration.as_secs_f64() * args.rate).round().max(1.0) as u64;
    let config = LoopConfig {
        period_ns,
        steps,
        spin_ns: args.spin.as_nanos().min(u128::from(period_ns)) as u64,
    };

    let reference = Reference::default_of(args.reference);
    let workload_name = format!(
        "wbc_core::Controller::step on {} ({} joints), reference {}, stabilizer {}; \
         plant: ideal servos, cart-table ZMP to 8 FSR forces (outside the timing)",
        model_path.display(),
        model.nq(),
        reference.kind(),
        if args.no_stabilizer { "off" } else { "on" },
    );
    let q0 = control::settled_posture(&model, &cfg, &config_path, SETTLE_STEPS)?;
    let plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default(), &q0)
        .map_err(|e| CliError::bad_input(format!("plant: {e}")))?;
    let measurement = *plant.measurement();
    let controller = control::build(model, cfg, &config_path, &reference, !args.no_stabilizer)?;
    let joint_names = controller.model().joint_names().to_vec();
    let task_names: Vec<String> = controller.stack().task_names().map(String::from).collect();
    let task_names: Vec<&str> = task_names.iter().map(String::as_str).collect();

    let mut telemetry = match &args.mcap {
        Some(path) => Some(
            telemetry::start(path, &joint_names, &task_names)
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
    let with_floor = !args.no_floor;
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
            // (q <- q_cmd) and the cart-table ZMP turned into the 8 forces,
            // both in the second hook, outside the timing. Both hooks reach
            // the state through one RefCell.
            let state = RefCell::new(BenchState {
                controller,
                plant,
                measurement,
                q_cmd: q0.clone(),
                q: q0,
                step_error: None,
                plant_error: None,
            });
            let dt = 1.0 / rate;
            let stats = timed_loop::run(
                &config,
                stop,
                |_k, t| {
                    let mut guard = state.borrow_mut();
                    let s = &mut *guard;
                    match s.controller.step(&s.q, &s.measurement.forces, t) {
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
                        let m = &s.measurement;
                        let g = &m.right_in_ground;
                        let nan2 = [f64::NAN; 2];
                        sender.send(|sample| {
                            sample.t = t;
                            sample.q.copy_from_slice(&s.q);
                            sample.q_cmd.copy_from_slice(&s.q_cmd);
                            sample.com_desired = to_ground(g, &tel.com_desired);
                            sample.com = m.com;
                            let z = to_ground(g, &[tel.zmp[0], tel.zmp[1], 0.0]);
                            sample.zmp_desired = [m.out.zmp[0], m.out.zmp[1]];
                            sample.zmp_measured = [z[0], z[1]];
                            sample.zmp_left =
                                centre_of_pressure(&m.forces[..4], &m.sensors[..4]).unwrap_or(nan2);
                            sample.zmp_right =
                                centre_of_pressure(&m.forces[4..], &m.sensors[4..]).unwrap_or(nan2);
                            sample.zmp_error = tel.zmp_error;
                            sample.stabilizer_u = tel.stabilizer_u;
                            sample.com_correction = tel.com_correction;
                            sample.tilt = tel.tilt;
                            sample.stabilizer_enabled = tel.stabilizer_enabled;
                            sample.tasks = *tel;
                            sample.margins = [tel.mx, tel.my, tel.mx_min, tel.my_min];
                            sample.support_margins = [tel.support_margin, tel.support_margin_min];
                        });
                    }
                    // Ideal servos: the next step measures this command.
                    s.q.copy_from_slice(&s.q_cmd);
                    match s.plant.measure(&s.q, [0.0; 2]) {
                        Ok(m) => s.measurement = m,
                        Err(e) => {
                            if s.plant_error.is_none() {
                                s.plant_error = Some(format!("plant at t = {} s: {e}", t + dt));
                            }
                        }
                    }
                },
            );
            // The machine's floor: the same loop, thread and settings, as many
            // steps, nothing in them (a signal that stopped the step stops it too).
            let floor = with_floor.then(|| {
                let config = LoopConfig {
                    steps: stats.steps,
                    ..config
                };
                timed_loop::run(&config, stop, |_, _| {}, |_, _| {})
            });
            let state = state.into_inner();
            let step_error = state.step_error.or(state.plant_error);
            let dropped = sender.as_ref().map_or(0, |s| s.dropped());
            drop(sender);
            (stats, floor, report, dropped, step_error)
        })
        .map_err(|e| CliError::runtime(format!("cannot start the loop thread: {e}")))?;
    let (stats, floor, rt_report, dropped, step_error) = handle
        .join()
        .map_err(|_| CliError::runtime("the loop thread panicked"))?;
    if let Some(writer) = writer {
        writer
            .join()
            .map_err(|e| CliError::runtime(format!("MCAP log: {e}")))?;
    }

    let report = BenchReport::new(
        &stats,
        rate,
        workload_name.to_string(),
        dropped,
        rt_report,
        floor.as_ref(),
    );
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
        // A period beyond 1000 s: 1e-11 Hz overflowed the release times.
        assert!(parse_rate("1e-11").is_err());
        assert_eq!(parse_rate("0.001"), Ok(0.001));
    }
}
