//! `wbc bench-compare`: the figures the Pinocchio comparison
//! (benches/pinocchio/run.sh) sets side by side: wbc's kinematics alone
//! (forward kinematics, the world-aligned Jacobians of L_FOOT, R_FOOT and
//! WAIST, the CoM Jacobian relative to R_FOOT) and wbc's whole step, each the
//! median over batches of calls, and the stack resolutions per step of the walk. Not hard-timed: see `wbc bench` for that.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use nalgebra::DMatrix;
use serde::Serialize;
use wbc_core::com::{com, com_jacobian};
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::forward_kinematics;
use wbc_core::stage_timing::{self, Stage};
use wbc_core::Data;

use crate::control;
use crate::exit::CliError;
use crate::inputs;
use crate::reference::Reference;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Robot model (URDF); default looked up as `wbc bench`'s.
    #[arg(long, value_name = "URDF", default_value = control::DEFAULT_MODEL)]
    pub model: PathBuf,
    /// Controller configuration (TOML).
    #[arg(long, value_name = "TOML", default_value = control::DEFAULT_CONFIG)]
    pub config: PathBuf,
    /// Calls timed per figure.
    #[arg(long, default_value = "200000", value_name = "N")]
    pub iterations: u64,
    /// Also time the step by stage (a build with the `stage-timing` feature:
    /// `cargo build --release -p wbc-cli --features stage-timing`): added to
    /// the report as `stages`, and printed as a table on stderr.
    #[arg(long)]
    pub stages: bool,
}

#[derive(Debug, Serialize)]
struct CompareReport {
    library: &'static str,
    nq: usize,
    iterations: u64,
    /// Forward kinematics alone (every link placement), ns.
    fk_ns: f64,
    /// Forward kinematics + 3 frame Jacobians + CoM Jacobian in R_FOOT, ns.
    kinematics_ns: f64,
    /// One `Controller::step` (walking reference, stabilizer on), ns.
    step_ns: f64,
    /// Stack resolutions per step over the first 10 s of the walk: mean and max.
    resolutions_mean: f64,
    resolutions_max: usize,
    /// Model mass and CoM at the posture (root frame), for a cross-check.
    mass: f64,
    com: [f64; 3],
    /// With `--stages`: each stage's mean time per step of the timed steps.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    stages: Vec<StageTime>,
}

#[derive(Debug, Serialize)]
struct StageTime {
    stage: &'static str,
    /// Mean per step, ns (the time-stamp counter scaled by the run's clock).
    ns: f64,
    /// Share of the step's time (a hierarchy stage's is within the solve's).
    share: f64,
    /// Runs inside the active-set solve.
    in_solve: bool,
}

/// Each stage's mean time per step over `steps` steps that took `elapsed_ns`
/// in all, from the time-stamp counter's sums (`total_ticks` over the same
/// steps, so that ticks become nanoseconds without knowing its rate).
fn stage_times(steps: u64, elapsed_ns: f64, total_ticks: u64) -> Vec<StageTime> {
    let ticks = stage_timing::ticks();
    let ns_per_tick = elapsed_ns / total_ticks.max(1) as f64;
    let step_ns = elapsed_ns / steps.max(1) as f64;
    Stage::ALL
        .iter()
        .zip(ticks)
        .map(|(&stage, t)| {
            let ns = t as f64 * ns_per_tick / steps.max(1) as f64;
            StageTime {
                stage: stage.name(),
                ns,
                share: ns / step_ns,
                in_solve: stage.in_solve(),
            }
        })
        .collect()
}

const PER_BATCH: u64 = 100;

/// Median over batches of the mean time of `PER_BATCH` calls, in ns.
fn median_ns(iterations: u64, mut f: impl FnMut(u64)) -> f64 {
    let batches = (iterations / PER_BATCH).max(1) as usize;
    let mut t = Vec::with_capacity(batches);
    for b in 0..batches {
        let start = Instant::now();
        for i in 0..PER_BATCH {
            f(b as u64 * PER_BATCH + i);
        }
        t.push(start.elapsed().as_nanos() as f64 / PER_BATCH as f64);
    }
    t.sort_by(f64::total_cmp);
    t[batches / 2]
}

fn frame(model: &wbc_core::Model, name: &str) -> Result<wbc_core::FrameId, CliError> {
    model
        .frame(name)
        .map_err(|e| CliError::bad_input(format!("model: {e}")))
}

pub fn run(args: &CompareArgs) -> Result<(), CliError> {
    if args.stages && !stage_timing::ENABLED {
        return Err(CliError::usage(
            "--stages needs a build with the stage-timing feature: \
             cargo build --release -p wbc-cli --features stage-timing",
        ));
    }
    let model_path = control::resolve_default(&args.model, control::DEFAULT_MODEL);
    let config_path = control::resolve_default(&args.config, control::DEFAULT_CONFIG);
    let model = inputs::load_model(&model_path)?;
    let cfg = inputs::check_config(&config_path)?;
    let model = std::sync::Arc::unwrap_or_clone(model)
        .with_extra_frames(&cfg.frames.extra)
        .map_err(|e| control::config_error(&config_path, &e))?;
    let q = control::initial_posture(&model, &cfg, &config_path)?;
    let nq = model.nq();
    let f = &cfg.frames;
    let (lf, rf, waist) = (
        frame(&model, &f.left_foot)?,
        frame(&model, &f.right_foot)?,
        frame(&model, &f.body)?,
    );
    let mut data = Data::new(&model);
    let mut jl = DMatrix::zeros(6, nq);
    let mut jr = DMatrix::zeros(6, nq);
    let mut jw = DMatrix::zeros(6, nq);
    let mut jc = DMatrix::zeros(3, nq);
    let mut qi = q.clone();
    let kin_err = |e: wbc_core::KinematicsError| CliError::runtime(format!("kinematics: {e}"));

    // Tiny changes of q so that nothing can be hoisted out of the loop.
    let mut failed = None;
    let warm = args.iterations.min(10_000);
    let fk = |i: u64, data: &mut Data, qi: &mut Vec<f64>| {
        qi[0] = q[0] + 1e-9 * (i & 7) as f64;
        forward_kinematics(&model, data, black_box(qi))
    };
    median_ns(warm, |i| {
        if let Err(e) = fk(i, &mut data, &mut qi) {
            failed = Some(e);
        }
    });
    let fk_ns = median_ns(args.iterations, |i| {
        if let Err(e) = fk(i, &mut data, &mut qi) {
            failed = Some(e);
        }
    });
    let mut kinematics = |i: u64| -> Result<(), wbc_core::KinematicsError> {
        fk(i, &mut data, &mut qi)?;
        frame_jacobian(&model, &data, lf, None, &mut jl)?;
        frame_jacobian(&model, &data, rf, None, &mut jr)?;
        frame_jacobian(&model, &data, waist, None, &mut jw)?;
        com_jacobian(&model, &data, Some(rf), &mut jc)?;
        black_box((&jl, &jr, &jw, &jc));
        Ok(())
    };
    median_ns(warm, |i| {
        if let Err(e) = kinematics(i) {
            failed = Some(e);
        }
    });
    let kinematics_ns = median_ns(args.iterations, |i| {
        if let Err(e) = kinematics(i) {
            failed = Some(e);
        }
    });
    if let Some(e) = failed {
        return Err(kin_err(e));
    }
    forward_kinematics(&model, &mut data, &q).map_err(kin_err)?;
    let c = com(&data, None);

    // The whole step on the ideal servos, walking, with varying forces.
    let mut ctrl = control::build(
        model.clone(),
        cfg,
        &config_path,
        &Reference::default_of(crate::reference::ReferenceKind::Walk),
        true,
    )?;
    let mut qs = q.clone();
    let weight = model.total_mass() * 9.81 / 8.0;
    let dt = ctrl.config().dt;
    let mut step_error = None;
    let mut step = |k: u64| {
        let forces = control::bench_forces(weight, k);
        match ctrl.step(&qs, &forces, k as f64 * dt) {
            Ok(cmd) => qs.copy_from_slice(cmd),
            Err(e) => step_error = Some(e),
        }
        ctrl.telemetry().resolutions
    };
    // The first 10 s of the walk, untimed, counting the stack's resolutions.
    let walk_steps = (10.0 / dt).round() as u64;
    let (mut total, mut most) = (0usize, 0usize);
    for k in 0..walk_steps {
        let r = step(k);
        total += r;
        most = most.max(r);
    }
    median_ns(warm, |k| {
        step(walk_steps + k);
    });
    stage_timing::clear();
    let (started, ticks0) = (Instant::now(), stage_timing::now());
    let step_ns = median_ns(args.iterations, |k| {
        step(walk_steps + warm + k);
    });
    let (elapsed, ticks) = (started.elapsed(), stage_timing::now().wrapping_sub(ticks0));
    let timed = (args.iterations / PER_BATCH).max(1) * PER_BATCH;
    let stages = if args.stages {
        stage_times(timed, elapsed.as_nanos() as f64, ticks)
    } else {
        Vec::new()
    };
    if let Some(e) = step_error {
        return Err(CliError::runtime(format!("step: {e}")));
    }

    let report = CompareReport {
        library: "wbc-core",
        nq,
        iterations: timed,
        fk_ns,
        kinematics_ns,
        step_ns,
        resolutions_mean: total as f64 / walk_steps.max(1) as f64,
        resolutions_max: most,
        mass: model.total_mass(),
        com: [c.x, c.y, c.z],
        stages,
    };
    for s in &report.stages {
        let indent = if s.in_solve { "  " } else { "" };
        eprintln!(
            "{indent}{:<40} {:>8.1} ns {:>6.1} %",
            s.stage,
            s.ns,
            100.0 * s.share
        );
    }
    let json = serde_json::to_string(&report)
        .map_err(|e| CliError::runtime(format!("cannot encode the report: {e}")))?;
    println!("{json}");
    Ok(())
}
