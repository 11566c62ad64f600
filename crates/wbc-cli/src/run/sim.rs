//! One scenario run: the loop of controller, reduced plant,
//! disturbances, telemetry, fall detection and summary.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Instant;

use indicatif::ProgressBar;
use serde::Serialize;
use wbc_core::log::TelemetryLog;
use wbc_core::plant::{Noise, PlantDisturbances, ReducedError, ReducedPlant, SETTLE_STEPS};
use wbc_core::{ControllerConfig, Model};

use super::closed_loop::closed_loop;
use super::figures::Figures;
use super::scenario::Scenario;
use crate::control;
use crate::exit::CliError;
use crate::reference::Reference;

/// What a run is driven by, in its summary: the controller and the levels of
/// the stack its configuration declares, highest priority first.
pub fn controller_summary(stack: &wbc_core::Stack) -> String {
    format!(
        "wbc_core::Controller with the ZMP stabilizer, stack: {}",
        stack.levels().join(" > ")
    )
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Fell,
    Interrupted,
}

/// The fall of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Fall {
    /// s.
    pub t: f64,
    pub cause: String,
}

/// `summary.json` of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunSummary {
    pub name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
    pub scenario: PathBuf,
    pub status: Status,
    pub fall: Option<Fall>,
    /// Requested, s.
    pub duration_s: f64,
    /// Simulated, s.
    pub simulated_s: f64,
    pub steps: u64,
    pub dt_s: f64,
    pub stabilizer: bool,
    /// `on`, `off` or `paper` (the config's `[stabilizer_variants.paper]`).
    pub stabilizer_variant: &'static str,
    pub reference: Reference,
    pub disturbances: super::scenario::Disturbances,
    pub gains: super::scenario::GainOverrides,
    pub solver: super::scenario::SolverOverrides,
    /// Robot plus payload, kg.
    pub mass_kg: f64,
    /// Smallest stability margins over the run, m.
    pub min_mx: f64,
    pub min_my: f64,
    /// Largest distance between measured and desired ZMP, m.
    pub max_zmp_error: f64,
    /// RMS of the CoM tracking error, m.
    pub rms_com_error: f64,
    /// Steps where the plant could not reproduce the ZMP (clamped to the sensors).
    pub zmp_clamped_steps: u64,
    /// Sine reference: its amplitude when the run ended (at the fall, if
    /// it fell), m.
    pub sine_amplitude_m: Option<f64>,
    /// Steps with a single foot on the ground.
    pub single_support_steps: u64,
    /// The controller's own smallest margins (section 2.2.3), m.
    pub controller_mx_min: f64,
    pub controller_my_min: f64,
    /// Frame of the positions in the log and here.
    pub frame: &'static str,
    pub wall_s: f64,
    pub mcap: PathBuf,
    pub controller: String,
}

fn io_error(context: &str, e: impl std::fmt::Display) -> CliError {
    CliError::runtime(format!("{context}: {e}"))
}

/// The scenario's configuration: the file's as the reduced plant serves it, with
/// the `[gains]` and `[solver]` overrides.
fn configure(scenario: &Scenario, config: &ControllerConfig) -> ControllerConfig {
    let mut cfg = ReducedPlant::served(config);
    let g = &scenario.gains;
    let gains = &mut cfg.gains;
    for (field, v) in [
        (&mut gains.relative_feet_pose, g.relative_feet_pose),
        (&mut gains.com, g.com),
        (&mut gains.body_orientation, g.body_orientation),
        (&mut gains.joint_limits, g.joint_limits),
    ] {
        if let Some(v) = v {
            *field = v;
        }
    }
    if let Some(feedforward) = scenario.solver.feedforward {
        cfg.solver.feedforward = feedforward;
    }
    cfg
}

/// Runs one scenario; writes `run.mcap` and `summary.json` into `dir`.
pub fn simulate(
    scenario: &Scenario,
    model: &Arc<Model>,
    config: &ControllerConfig,
    dir: &Path,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<RunSummary, CliError> {
    let wall = Instant::now();
    std::fs::create_dir_all(dir)
        .map_err(|e| io_error(&format!("cannot create {}", dir.display()), e))?;
    let cfg = configure(scenario, config);
    let dt = cfg.dt;
    let d = &scenario.disturbances;
    let disturbances = PlantDisturbances {
        com_offset: d.com_offset.unwrap_or([0.0; 3]),
        payload: d
            .payload
            .as_ref()
            .map(|p| (p.mass, p.link.clone(), p.position)),
        noise: d
            .sensor_noise
            .as_ref()
            .map(|n| (Noise::new(n.seed), n.std_n)),
        tilt: d.ground_tilt(),
    };
    let q0 = control::settled_posture(model, &cfg, &scenario.config, SETTLE_STEPS)?;
    let bad =
        |e: ReducedError| CliError::bad_input(format!("scenario {}: {e}", scenario.file.display()));
    let mut plant = ReducedPlant::new(model, &cfg, disturbances, &q0).map_err(bad)?;
    let mut ctrl = control::build(
        model.clone(),
        cfg,
        &scenario.config,
        &scenario.reference,
        scenario.stabilizer.enabled(),
    )?;

    let mcap = dir.join("run.mcap");
    let joints: Vec<&str> = model.joint_names().iter().map(String::as_str).collect();
    let tasks: Vec<&str> = ctrl.stack().task_names().collect();
    let mut log = TelemetryLog::create(&mcap, &joints, &tasks)
        .map_err(|e| io_error("cannot create the MCAP log", e))?;
    // Log times are the wall clock at the start plus the simulated time.
    log.set_time_origin_ns(wbc_core::log::unix_now_ns());

    let steps = (scenario.duration / dt).round() as u64;
    let mut figures = Figures::new(dt);
    let end = closed_loop(&mut plant, &mut ctrl, steps, stop, |plant, ctrl, k| {
        figures.record(plant, ctrl, k, &mut log)?;
        if k % 100 == 0 {
            progress.set_position(k);
        }
        Ok(())
    })?;
    let (status, fall, done) = (end.status, end.fall, end.done);
    let Figures {
        min_mx,
        min_my,
        max_zmp_error,
        com_sq,
        clamped_steps,
        single_steps,
        ..
    } = figures;
    log.finish().map_err(|e| io_error("MCAP log", e))?;
    progress.set_position(done);

    let simulated = done as f64 * dt;
    let sine_amplitude_m = match scenario.reference {
        Reference::Sine {
            amplitude, growth, ..
        } => Some(amplitude + growth * simulated),
        _ => None,
    };
    let tel = ctrl.telemetry();
    let summary = RunSummary {
        name: scenario.name.clone(),
        title: scenario.title.clone(),
        scenario: scenario.file.clone(),
        status,
        fall,
        duration_s: scenario.duration,
        simulated_s: simulated,
        steps: done,
        dt_s: dt,
        stabilizer: scenario.stabilizer.enabled(),
        stabilizer_variant: scenario.stabilizer.name(),
        reference: scenario.reference.clone(),
        disturbances: scenario.disturbances.clone(),
        gains: scenario.gains.clone(),
        solver: scenario.solver.clone(),
        mass_kg: plant.mass(),
        min_mx: if done > 0 { min_mx } else { f64::NAN },
        min_my: if done > 0 { min_my } else { f64::NAN },
        max_zmp_error,
        rms_com_error: if done > 0 {
            (com_sq / done as f64).sqrt()
        } else {
            0.0
        },
        zmp_clamped_steps: clamped_steps,
        sine_amplitude_m,
        single_support_steps: single_steps,
        controller_mx_min: tel.mx_min,
        controller_my_min: tel.my_min,
        frame: "ground: the right sole frame at t = 0",
        wall_s: wall.elapsed().as_secs_f64(),
        mcap,
        controller: controller_summary(ctrl.stack()),
    };
    let json = serde_json::to_string_pretty(&summary)
        .map_err(|e| io_error("cannot encode summary.json", e))?;
    let path = dir.join("summary.json");
    std::fs::write(&path, json + "\n")
        .map_err(|e| io_error(&format!("cannot write {}", path.display()), e))?;
    Ok(summary)
}
