//! `wbc bench-scale`: the cost of the kinematics and of the whole step against
//! the robot's size, on the synthetic chains, trees and humanoids of
//! `wbc_core::synthetic` and on real robots' URDF files, as listed in a
//! manifest (default `benches/scale/models.toml`).
//!
//! The kinematics are the work `benches/pinocchio/fk_bench.cpp` times:
//! forward kinematics, the world-aligned Jacobians of the two foot frames and
//! of the body frame, and the CoM Jacobian relative to the right foot. Their
//! median is over batches of calls (the mean of each; up to 100 calls, fewer
//! for the larger models, so that a batch lasts about 20 us and is seldom cut
//! by the scheduler on a loaded machine), their p99 over calls timed one by
//! one (each with one clock read, `clock_ns`). The step
//! (walking reference, stabilizer on, ideal servos) is timed call by call,
//! after 2 s of walking. Not hard-timed: see `wbc bench` for that.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use wbc_core::com::com_jacobian;
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::forward_kinematics;
use wbc_core::synthetic::{self, Family};
use wbc_core::{ControllerConfig, Data, FrameId, Model};

use crate::control;
use crate::exit::CliError;
use crate::inputs;
use crate::reference::{Reference, ReferenceKind};

/// The manifest of the repository, looked up as `wbc bench`'s model is.
pub const DEFAULT_MANIFEST: &str = "benches/scale/models.toml";

#[derive(Debug, Args)]
pub struct ScaleArgs {
    /// Models to time (TOML); the default is looked up from the current
    /// folder, then in the repository the binary was built from.
    #[arg(long, value_name = "TOML", default_value = DEFAULT_MANIFEST)]
    pub manifest: PathBuf,
    /// Only these models, by name (repeat the option or separate with commas).
    #[arg(long, value_name = "NAME", value_delimiter = ',')]
    pub only: Vec<String>,
    /// Kinematics calls timed for the median, and again for the p99.
    #[arg(long, default_value = "20000", value_name = "N",
          value_parser = clap::value_parser!(u64).range(100..))]
    pub iterations: u64,
    /// Steps timed, each on its own (after 2 s of walking, untimed).
    #[arg(long, default_value = "5000", value_name = "N",
          value_parser = clap::value_parser!(u64).range(1..))]
    pub steps: u64,
    /// Print the models as CSV (name, family, joints, URDF file, foot and
    /// body frames) and time nothing.
    #[arg(long)]
    pub list: bool,
    /// Write the synthetic models' URDF files into this folder (created if
    /// needed), so that other programs read the same models.
    #[arg(long, value_name = "DIR")]
    pub urdf_dir: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// `benches/scale/models.toml`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Manifest {
    #[serde(default)]
    synthetic: SyntheticSizes,
    #[serde(default)]
    robot: Vec<RobotEntry>,
}

/// Joint counts of each synthetic family.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SyntheticSizes {
    #[serde(default)]
    chain: Vec<usize>,
    #[serde(default)]
    tree: Vec<usize>,
    #[serde(default)]
    humanoid: Vec<usize>,
}

/// A real robot's URDF file, with its controller configuration or the frames
/// and sole of a generic one.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotEntry {
    name: String,
    /// Relative to the manifest's folder; `$NAME/...` starts from the
    /// environment variable NAME.
    urdf: String,
    /// Its own controller configuration, whose frames are then used.
    config: Option<String>,
    frames: Option<FramesEntry>,
    /// Sole length and width (m) of the generic configuration; without it
    /// (and without `config`) only the kinematics are timed.
    sole: Option<[f64; 2]>,
    /// Joint positions of the posture (and of the generic configuration's
    /// comfort posture); other joints at 0, clamped into their limits.
    #[serde(default)]
    posture: BTreeMap<String, f64>,
    /// Drop the file's `<mimic>` tags, so that the joints that mimic another
    /// move on their own (as Pinocchio's URDF parser makes them by default);
    /// without it such a file is refused.
    #[serde(default)]
    independent_mimic: bool,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FramesEntry {
    left_foot: String,
    right_foot: String,
    body: String,
    /// The force sensors' frames; the feet's when absent.
    left_sensors: Option<String>,
    right_sensors: Option<String>,
    /// The generic configuration's body frame: `body` turned by these
    /// angles (roll, pitch, yaw about the fixed axes, rad), a frame of its
    /// own (`[[frames.extra]]`), for a robot whose body frame faces another
    /// way than its soles (the walk holds the body as the soles); the
    /// kinematics time `body` itself.
    body_rpy: Option<[f64; 3]>,
}

/// The name of the generic configuration's turned body frame (`body_rpy`),
/// followed by a number when the model has a frame of that name.
const TURNED_BODY: &str = "generic_body";

/// The first of `generic_body`, `generic_body_2`, ... that `model` lacks.
fn turned_body_name(model: &Model) -> String {
    let mut name = TURNED_BODY.to_string();
    let mut k = 2;
    while model.frame(&name).is_ok() {
        name = format!("{TURNED_BODY}_{k}");
        k += 1;
    }
    name
}

/// Which configuration the step ran with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
enum ConfigKind {
    /// The robot's own file.
    Own,
    /// `synthetic::humanoid_config`.
    Synthetic,
    /// Frames and sole from the manifest, everything else the defaults.
    Generic,
}

/// One model, ready to time.
struct Prepared {
    name: String,
    family: &'static str,
    model: Model,
    /// The URDF file: the robot's, or where the synthetic one was written.
    urdf: Option<PathBuf>,
    frames: [String; 3],
    posture: Vec<f64>,
    step: Option<(ControllerConfig, ConfigKind, PathBuf)>,
}

#[derive(Debug, Serialize)]
struct StepReport {
    config: ConfigKind,
    median_ns: f64,
    p99_ns: f64,
    /// Stack resolutions per timed step.
    resolutions_mean: f64,
    resolutions_max: usize,
}

#[derive(Debug, Serialize)]
struct ModelReport {
    name: String,
    family: &'static str,
    /// Movable joints, the length of q.
    joints: usize,
    /// Links (frames), fixed ones included.
    links: usize,
    /// Left foot, right foot, body.
    frames: [String; 3],
    /// FK + 3 frame Jacobians + CoM Jacobian: median of batch means, ns.
    kinematics_ns: f64,
    /// The same, p99 of single timed calls, ns.
    kinematics_p99_ns: f64,
    /// Calls per batch of the median.
    kinematics_batch: u64,
    /// The whole step; absent for the chains, the trees and robots without
    /// a configuration.
    step: Option<StepReport>,
}

#[derive(Debug, Serialize)]
struct ScaleReport {
    library: &'static str,
    iterations: u64,
    steps: u64,
    /// One clock read, median, ns (inside every single-call figure).
    clock_ns: f64,
    models: Vec<ModelReport>,
}

/// The most calls in one batch of the kinematics' median.
const PER_BATCH: u64 = 100;
/// The time one batch aims at, ns.
const BATCH_NS: f64 = 20_000.0;
/// Walking before the timed steps: the walk's start ramp.
const WARM_STEPS: u64 = 2000;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The 99th percentile (nearest rank) of `v`, which it sorts.
fn p99(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let rank = (v.len() as f64 * 0.99).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

/// Median over batches of the mean time of `per_batch` calls, ns; about
/// `iterations` calls in all.
fn batch_median_ns(iterations: u64, per_batch: u64, mut f: impl FnMut(u64)) -> f64 {
    let batches = (iterations / per_batch).max(1);
    let mut t = Vec::with_capacity(batches as usize);
    for b in 0..batches {
        let start = Instant::now();
        for i in 0..per_batch {
            f(b * per_batch + i);
        }
        t.push(start.elapsed().as_nanos() as f64 / per_batch as f64);
    }
    median(&mut t)
}

/// Calls per batch so that a batch lasts about `BATCH_NS`, for calls of `call_ns`.
fn per_batch(call_ns: f64) -> u64 {
    ((BATCH_NS / call_ns.max(1.0)).floor() as u64).clamp(1, PER_BATCH)
}

/// Each call timed on its own, ns.
fn single_calls_ns(calls: u64, mut f: impl FnMut(u64)) -> Vec<f64> {
    let mut t = Vec::with_capacity(calls as usize);
    for i in 0..calls {
        let start = Instant::now();
        f(i);
        t.push(start.elapsed().as_nanos() as f64);
    }
    t
}

fn clock_ns() -> f64 {
    let mut t = single_calls_ns(10_000, |_| {
        black_box(Instant::now());
    });
    median(&mut t)
}

/// `text` with a leading `$NAME` or `${NAME}` replaced by the variable's value;
/// `Ok(None)` when the variable is not set.
fn expand(text: &str) -> Result<Option<String>, String> {
    let Some(rest) = text.strip_prefix('$') else {
        return Ok(Some(text.to_string()));
    };
    let (name, tail) = if let Some(braced) = rest.strip_prefix('{') {
        braced
            .split_once('}')
            .ok_or_else(|| format!("'{text}': '${{' without its '}}'"))?
    } else {
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(rest.len());
        rest.split_at(end)
    };
    if name.is_empty() {
        return Err(format!("'{text}': '$' without a variable name"));
    }
    match std::env::var(name) {
        Ok(value) if !value.is_empty() => Ok(Some(format!("{value}{tail}"))),
        _ => Ok(None),
    }
}

/// A path of the manifest: expanded, then relative to the manifest's folder.
fn manifest_path(base: &Path, text: &str) -> Result<Option<PathBuf>, String> {
    Ok(expand(text)?.map(|p| {
        let p = PathBuf::from(p);
        if p.is_absolute() {
            p
        } else {
            base.join(p)
        }
    }))
}

fn load_manifest(path: &Path) -> Result<Manifest, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::bad_input(format!("cannot read manifest {}: {e}", path.display()))
    })?;
    toml::from_str(&text).map_err(|e| {
        let at = e
            .span()
            .map(|s| format!(":{}", inputs::line_of(&text, s.start)))
            .unwrap_or_default();
        CliError::bad_input(format!(
            "manifest {}{at}: {}",
            path.display(),
            e.message().trim()
        ))
    })
}

/// `text` without its `<mimic .../>` elements.
fn strip_mimic(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find("<mimic") {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        let end = match (tail.find("/>"), tail.find("</mimic>")) {
            (Some(a), Some(b)) if b < a => b + "</mimic>".len(),
            (Some(a), _) => a + 2,
            (None, Some(b)) => b + "</mimic>".len(),
            (None, None) => tail.len(),
        };
        rest = &tail[end..];
    }
    out.push_str(rest);
    out
}

/// Loads a URDF file with its mimic tags dropped; errors name the file.
fn load_without_mimic(path: &Path) -> Result<Model, CliError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::bad_input(format!("cannot read URDF file {}: {e}", path.display()))
    })?;
    Model::from_urdf_str(&strip_mimic(&text))
        .map_err(|e| CliError::bad_input(format!("model {}: {e}", path.display())))
}

/// A TOML string literal.
fn quoted(s: &str) -> String {
    toml::Value::from(s).to_string()
}

/// The generic configuration: the manifest's frames, a sole of `sole` with a
/// force sensor 1 cm inside each corner around the sensor frame's origin, the
/// posture's joints as comfort, and the defaults for everything else.
fn generic_config(
    model: &Model,
    frames: &FramesEntry,
    [length, width]: [f64; 2],
    comfort: &BTreeMap<String, f64>,
) -> Result<ControllerConfig, wbc_core::ConfigError> {
    let (x, y) = (0.5 * length - 0.01, 0.5 * width - 0.01);
    let fsr = format!(
        "[[{x}, {}], [{x}, {y}], [{}, {}], [{}, {y}]]",
        -y, -x, -y, -x
    );
    if let Some(rpy) = frames.body_rpy.filter(|r| !r.iter().all(|v| v.is_finite())) {
        return Err(wbc_core::ConfigError::Invalid {
            field: "frames.body_rpy".into(),
            reason: format!("the angles must be finite, got {rpy:?}"),
        });
    }
    let turned = frames.body_rpy.map(|_| turned_body_name(model));
    let body = turned.as_deref().unwrap_or(&frames.body);
    let mut text = format!(
        "[frames]\nright_foot = {}\nleft_foot = {}\nright_sensors = {}\nleft_sensors = {}\n\
         body = {}\n\n",
        quoted(&frames.right_foot),
        quoted(&frames.left_foot),
        quoted(frames.right_sensors.as_ref().unwrap_or(&frames.right_foot)),
        quoted(frames.left_sensors.as_ref().unwrap_or(&frames.left_foot)),
        quoted(body),
    );
    if let (Some(rpy), Some(turned)) = (frames.body_rpy, &turned) {
        let _ = writeln!(
            text,
            "[[frames.extra]]\nname = {}\nparent = {}\nrpy = {}\n",
            quoted(turned),
            quoted(&frames.body),
            toml::Value::from(rpy.to_vec()),
        );
    }
    let _ = write!(
        text,
        "[feet]\nsole_length = {length}\nsole_width = {width}\n\
         right_fsr = {fsr}\nleft_fsr = {fsr}\n\n[joints.comfort]\n"
    );
    for (joint, v) in comfort {
        let _ = writeln!(text, "{} = {v}", quoted(joint));
    }
    ControllerConfig::from_toml_str(&text, "the generic configuration")
}

/// Zero with the manifest's joints set, everything clamped into the limits.
fn posture(model: &Model, set: &BTreeMap<String, f64>, what: &str) -> Result<Vec<f64>, CliError> {
    let clamp = |v: f64, lo: f64, hi: f64| if lo <= hi { v.clamp(lo, hi) } else { v };
    let mut q: Vec<f64> = model
        .lower_limits()
        .iter()
        .zip(model.upper_limits())
        .map(|(&lo, &hi)| clamp(0.0, lo, hi))
        .collect();
    for (joint, &v) in set {
        let j = model.joint_index(joint).ok_or_else(|| {
            CliError::bad_input(format!(
                "{what}: posture: unknown joint '{joint}'{}",
                model.joint_hint(joint)
            ))
        })?;
        let (lo, hi) = (model.lower_limits()[j], model.upper_limits()[j]);
        q[j] = if lo <= hi { v.clamp(lo, hi) } else { v };
    }
    Ok(q)
}

fn check_frames(model: &Model, frames: &[String; 3], what: &str) -> Result<(), CliError> {
    for f in frames {
        model
            .frame(f)
            .map_err(|e| CliError::bad_input(format!("{what}: {e}")))?;
    }
    Ok(())
}

/// The models of the manifest, in its order (chains, trees, humanoids, then
/// the robots), kept to `only` when it names any.
fn prepare(args: &ScaleArgs, manifest_file: &Path) -> Result<Vec<Prepared>, CliError> {
    let manifest = load_manifest(manifest_file)?;
    let base = manifest_file
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    let what = format!("manifest {}", manifest_file.display());
    let wanted = |name: &str| args.only.is_empty() || args.only.iter().any(|o| o == name);
    let mut out = Vec::new();
    if let Some(dir) = &args.urdf_dir {
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::runtime(format!("cannot create folder {}: {e}", dir.display()))
        })?;
    }
    let s = &manifest.synthetic;
    for (family, sizes) in [
        (Family::Chain, &s.chain),
        (Family::Tree, &s.tree),
        (Family::Humanoid, &s.humanoid),
    ] {
        for &n in sizes {
            let m = synthetic::build(family, n)
                .map_err(|e| CliError::bad_input(format!("{what}: {e}")))?;
            if !wanted(&m.name) {
                continue;
            }
            let model = Model::from_urdf_str(&m.urdf)
                .map_err(|e| CliError::runtime(format!("{}: {e}", m.name)))?;
            let urdf = match &args.urdf_dir {
                Some(dir) => {
                    let file = dir.join(format!("{}.urdf", m.name));
                    std::fs::write(&file, &m.urdf).map_err(|e| {
                        CliError::runtime(format!("cannot write {}: {e}", file.display()))
                    })?;
                    Some(file)
                }
                None => None,
            };
            let (posture, step) = if family == Family::Humanoid {
                let cfg = synthetic::humanoid_config()
                    .map_err(|e| CliError::runtime(format!("{}: {e}", m.name)))?;
                (
                    synthetic::humanoid_posture(&model),
                    Some((cfg, ConfigKind::Synthetic, manifest_file.to_path_buf())),
                )
            } else {
                (vec![0.0; model.nq()], None)
            };
            out.push(Prepared {
                name: m.name.clone(),
                family: family.as_str(),
                model,
                urdf,
                frames: [m.left_foot, m.right_foot, m.body],
                posture,
                step,
            });
        }
    }
    for r in &manifest.robot {
        if !wanted(&r.name) {
            continue;
        }
        let robot = format!("{what}: robot '{}'", r.name);
        let Some(urdf) = manifest_path(&base, &r.urdf)
            .map_err(|e| CliError::bad_input(format!("{robot}: urdf {e}")))?
        else {
            let message = format!(
                "{robot}: urdf '{}': its variable is not set (benches/scale/run.sh sets it)",
                r.urdf
            );
            if args.only.is_empty() {
                eprintln!("wbc: warning: skipped: {message}");
                continue;
            }
            return Err(CliError::bad_input(message));
        };
        let model = if r.independent_mimic {
            load_without_mimic(&urdf)?
        } else {
            std::sync::Arc::unwrap_or_clone(inputs::load_model(&urdf)?)
        };
        let own = match &r.config {
            Some(c) => {
                let path = manifest_path(&base, c)
                    .map_err(|e| CliError::bad_input(format!("{robot}: config {e}")))?
                    .ok_or_else(|| {
                        CliError::bad_input(format!(
                            "{robot}: config '{c}': its variable is not set"
                        ))
                    })?;
                Some((control::load_config(&path)?, path))
            }
            None => None,
        };
        let frames = match (&r.frames, &own) {
            (Some(f), _) => [f.left_foot.clone(), f.right_foot.clone(), f.body.clone()],
            (None, Some((cfg, _))) => [
                cfg.frames.left_foot.clone(),
                cfg.frames.right_foot.clone(),
                cfg.frames.body.clone(),
            ],
            (None, None) => {
                return Err(CliError::bad_input(format!(
                    "{robot}: give `frames` (left_foot, right_foot, body) or a `config`"
                )))
            }
        };
        check_frames(&model, &frames, &robot)?;
        let step = match (own, &r.frames, r.sole) {
            (Some((cfg, path)), _, _) => Some((cfg, ConfigKind::Own, path)),
            (None, Some(f), Some(sole)) => {
                let cfg = generic_config(&model, f, sole, &r.posture)
                    .map_err(|e| CliError::bad_input(format!("{robot}: {e}")))?;
                Some((cfg, ConfigKind::Generic, manifest_file.to_path_buf()))
            }
            _ => None,
        };
        out.push(Prepared {
            name: r.name.clone(),
            family: "robot",
            posture: posture(&model, &r.posture, &robot)?,
            model,
            urdf: Some(urdf),
            frames,
            step,
        });
    }
    if let Some(missing) = args
        .only
        .iter()
        .find(|o| !out.iter().any(|p| &p.name == *o))
    {
        return Err(CliError::bad_input(format!(
            "{what}: no model named '{missing}'"
        )));
    }
    Ok(out)
}

fn frame(model: &Model, name: &str) -> Result<FrameId, CliError> {
    model
        .frame(name)
        .map_err(|e| CliError::bad_input(format!("model: {e}")))
}

/// FK + the 3 frame Jacobians + the CoM Jacobian: (batch median, single-call
/// p99, calls per batch), ns.
fn time_kinematics(p: &Prepared, iterations: u64) -> Result<(f64, f64, u64), CliError> {
    let model = &p.model;
    let nq = model.nq();
    let (lf, rf, body) = (
        frame(model, &p.frames[0])?,
        frame(model, &p.frames[1])?,
        frame(model, &p.frames[2])?,
    );
    let mut data = Data::new(model);
    let mut jl = DMatrix::zeros(6, nq);
    let mut jr = DMatrix::zeros(6, nq);
    let mut jb = DMatrix::zeros(6, nq);
    let mut jc = DMatrix::zeros(3, nq);
    let q = &p.posture;
    let mut qi = q.clone();
    let mut failed = None;
    // Tiny changes of q so that nothing can be hoisted out of the loop.
    let mut kinematics = |i: u64| {
        if nq > 0 {
            qi[0] = q[0] + 1e-9 * (i & 7) as f64;
        }
        let r = forward_kinematics(model, &mut data, black_box(&qi))
            .and_then(|()| frame_jacobian(model, &data, lf, None, &mut jl))
            .and_then(|()| frame_jacobian(model, &data, rf, None, &mut jr))
            .and_then(|()| frame_jacobian(model, &data, body, None, &mut jb))
            .and_then(|()| com_jacobian(model, &data, Some(rf), &mut jc));
        if let Err(e) = r {
            failed = Some(e);
        }
        black_box((&jl, &jr, &jb, &jc));
    };
    let batch = per_batch(median(&mut single_calls_ns(
        iterations.min(10_000),
        &mut kinematics,
    )));
    let median_ns = batch_median_ns(iterations, batch, &mut kinematics);
    let p99_ns = p99(&mut single_calls_ns(iterations, &mut kinematics));
    if let Some(e) = failed {
        return Err(CliError::runtime(format!("{}: kinematics: {e}", p.name)));
    }
    Ok((median_ns, p99_ns, batch))
}

/// The whole step, walking with the stabilizer on, each call timed.
fn time_step(
    p: &Prepared,
    cfg: &ControllerConfig,
    kind: ConfigKind,
    config_path: &Path,
    steps: u64,
) -> Result<StepReport, CliError> {
    let mut ctrl = control::build(
        p.model.clone(),
        cfg.clone(),
        config_path,
        &Reference::default_of(ReferenceKind::Walk),
        true,
    )
    .map_err(|e| CliError {
        exit: e.exit,
        message: format!("{}: {}", p.name, e.message),
    })?;
    let mut q = p.posture.clone();
    let weight = p.model.total_mass() * 9.81 / 8.0;
    let dt = cfg.dt;
    let mut error = None;
    let mut resolutions = Vec::with_capacity(steps as usize);
    let mut step = |k: u64| {
        let forces = control::bench_forces(weight, k);
        match ctrl.step(&q, &forces, k as f64 * dt) {
            Ok(cmd) => q.copy_from_slice(cmd),
            Err(e) => error = Some(e),
        }
        ctrl.telemetry().resolutions
    };
    for k in 0..WARM_STEPS {
        step(k);
    }
    let mut t = single_calls_ns(steps, |k| {
        resolutions.push(step(WARM_STEPS + k));
    });
    if let Some(e) = error {
        return Err(CliError::runtime(format!("{}: step: {e}", p.name)));
    }
    Ok(StepReport {
        config: kind,
        median_ns: median(&mut t),
        p99_ns: p99(&mut t),
        resolutions_mean: resolutions.iter().sum::<usize>() as f64 / resolutions.len() as f64,
        resolutions_max: resolutions.iter().copied().max().unwrap_or(0),
    })
}

fn list(models: &[Prepared]) {
    println!("name,family,joints,urdf,left_foot,right_foot,body,step");
    for p in models {
        let urdf = p
            .urdf
            .as_ref()
            .map(|u| u.display().to_string())
            .unwrap_or_default();
        let step = p.step.as_ref().map_or("none", |(_, k, _)| match k {
            ConfigKind::Own => "own",
            ConfigKind::Synthetic => "synthetic",
            ConfigKind::Generic => "generic",
        });
        println!(
            "{},{},{},{},{},{},{},{step}",
            p.name,
            p.family,
            p.model.nq(),
            urdf,
            p.frames[0],
            p.frames[1],
            p.frames[2]
        );
    }
}

fn us(ns: f64) -> String {
    format!("{:.2} us", ns * 1e-3)
}

fn print_table(r: &ScaleReport) {
    println!(
        "{:<14} {:>6} {:>6} {:>11} {:>11} {:>11} {:>11} {:>6}  config",
        "model", "joints", "links", "kinematics", "p99", "step", "p99", "solves"
    );
    for m in &r.models {
        let (step, step99, solves, config) = match &m.step {
            Some(s) => (
                us(s.median_ns),
                us(s.p99_ns),
                format!("{:.2}", s.resolutions_mean),
                serde_json::to_value(s.config)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default(),
            ),
            None => ("-".into(), "-".into(), "-".into(), "-".into()),
        };
        println!(
            "{:<14} {:>6} {:>6} {:>11} {:>11} {:>11} {:>11} {:>6}  {config}",
            m.name,
            m.joints,
            m.links,
            us(m.kinematics_ns),
            us(m.kinematics_p99_ns),
            step,
            step99,
            solves
        );
    }
    println!(
        "kinematics: FK + 3 frame Jacobians + CoM Jacobian, median of batch means (batches of \
         about {:.0} us, at most {PER_BATCH} calls); p99 of single calls (one clock read: {:.0} ns); \
         step: walking, stabilizer on, {} single calls",
        BATCH_NS * 1e-3,
        r.clock_ns,
        r.steps
    );
}

pub fn run(args: &ScaleArgs) -> Result<(), CliError> {
    let manifest = control::resolve_default(&args.manifest, DEFAULT_MANIFEST);
    let models = prepare(args, &manifest)?;
    if args.list {
        list(&models);
        return Ok(());
    }
    let mut report = ScaleReport {
        library: "wbc-core",
        iterations: args.iterations,
        steps: args.steps,
        clock_ns: clock_ns(),
        models: Vec::with_capacity(models.len()),
    };
    for p in &models {
        let (kinematics_ns, kinematics_p99_ns, kinematics_batch) =
            time_kinematics(p, args.iterations)?;
        let step = match &p.step {
            Some((cfg, kind, path)) => Some(time_step(p, cfg, *kind, path, args.steps)?),
            None => None,
        };
        report.models.push(ModelReport {
            name: p.name.clone(),
            family: p.family,
            joints: p.model.nq(),
            links: p.model.nframes(),
            frames: p.frames.clone(),
            kinematics_ns,
            kinematics_p99_ns,
            kinematics_batch,
            step,
        });
    }
    if args.json {
        let json = serde_json::to_string(&report)
            .map_err(|e| CliError::runtime(format!("cannot encode the report: {e}")))?;
        println!("{json}");
    } else {
        print_table(&report);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batches_last_about_20_us() {
        assert_eq!(per_batch(150.0), 100);
        assert_eq!(per_batch(1_000.0), 20);
        assert_eq!(per_batch(15_000.0), 1);
        assert_eq!(per_batch(0.0), 100);
    }

    #[test]
    fn percentiles_by_nearest_rank() {
        let mut v: Vec<f64> = (1..=200).rev().map(f64::from).collect();
        assert_eq!(p99(&mut v), 198.0);
        assert_eq!(median(&mut v), 101.0);
        assert_eq!(p99(&mut [5.0]), 5.0);
    }

    #[test]
    fn manifest_paths_expand_a_leading_variable() {
        std::env::set_var("WBC_SCALE_TEST_DIR", "/opt/robots");
        let base = Path::new("/repo/benches/scale");
        assert_eq!(
            manifest_path(base, "$WBC_SCALE_TEST_DIR/g1.urdf").unwrap(),
            Some(PathBuf::from("/opt/robots/g1.urdf"))
        );
        assert_eq!(
            manifest_path(base, "${WBC_SCALE_TEST_DIR}x/g1.urdf").unwrap(),
            Some(PathBuf::from("/opt/robotsx/g1.urdf"))
        );
        assert_eq!(
            manifest_path(base, "../../models/hoap3.urdf").unwrap(),
            Some(PathBuf::from("/repo/benches/scale/../../models/hoap3.urdf"))
        );
        assert_eq!(
            manifest_path(base, "$WBC_SCALE_UNSET_VARIABLE/a").unwrap(),
            None
        );
        assert!(manifest_path(base, "${WBC_SCALE_TEST_DIR/a").is_err());
        assert!(manifest_path(base, "$/a").is_err());
    }

    #[test]
    fn mimic_tags_are_dropped_and_nothing_else() {
        let text = "<joint name=\"a\"><mimic joint=\"b\" multiplier=\"1\"/></joint>\n\
                    <joint name=\"c\"><mimic joint=\"b\"></mimic><axis xyz=\"1 0 0\"/></joint>";
        assert_eq!(
            strip_mimic(text),
            "<joint name=\"a\"></joint>\n<joint name=\"c\"><axis xyz=\"1 0 0\"/></joint>"
        );
        assert_eq!(strip_mimic("<robot/>"), "<robot/>");
    }

    #[test]
    fn the_generic_config_puts_a_sensor_inside_each_corner() {
        let frames = FramesEntry {
            left_foot: "l\"foot".into(),
            right_foot: "r_foot".into(),
            body: "base".into(),
            left_sensors: None,
            right_sensors: Some("r_ft".into()),
            body_rpy: None,
        };
        let comfort = BTreeMap::from([("knee".to_string(), 0.5)]);
        let cfg = generic_config(&two_links(), &frames, [0.2, 0.1], &comfort).unwrap();
        assert_eq!(cfg.frames.left_foot, "l\"foot");
        assert_eq!(cfg.frames.left_sensors, "l\"foot");
        assert_eq!(cfg.frames.right_sensors, "r_ft");
        assert_eq!(cfg.feet.sole_length, 0.2);
        let near = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-12;
        assert!(near(cfg.feet.right_fsr[0], [0.09, -0.04]));
        assert!(near(cfg.feet.right_fsr[1], [0.09, 0.04]));
        assert!(near(cfg.feet.right_fsr[2], [-0.09, -0.04]));
        assert!(near(cfg.feet.right_fsr[3], [-0.09, 0.04]));
        assert_eq!(cfg.joints.comfort.get("knee"), Some(&0.5));
        assert!(cfg.stabilizer.enabled);
        assert_eq!(cfg.frames.body, "base");
        assert!(cfg.frames.extra.is_empty());
    }

    #[test]
    fn a_turned_body_is_a_frame_of_the_generic_config() {
        let frames = FramesEntry {
            left_foot: "l_sole".into(),
            right_foot: "r_sole".into(),
            body: "root\"link".into(),
            left_sensors: None,
            right_sensors: None,
            body_rpy: Some([0.0, 0.1, std::f64::consts::PI]),
        };
        let cfg = generic_config(&two_links(), &frames, [0.12, 0.06], &BTreeMap::new()).unwrap();
        assert_eq!(cfg.frames.body, TURNED_BODY);
        let [extra] = cfg.frames.extra.as_slice() else {
            panic!("one extra frame: {:?}", cfg.frames.extra);
        };
        assert_eq!(
            (extra.name.as_str(), extra.parent.as_str()),
            (TURNED_BODY, "root\"link")
        );
        assert_eq!(extra.rpy, [0.0, 0.1, std::f64::consts::PI]);
        assert_eq!(extra.xyz, [0.0; 3]);
        assert_eq!(cfg.feet.sole_length, 0.12);
    }

    /// A two-link model, its second link named `second`.
    fn model_with(second: &str) -> Model {
        let urdf = format!(
            r#"<robot name="r"><link name="base"/><link name="{second}"/>
            <joint name="j" type="revolute"><parent link="base"/><child link="{second}"/>
            <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#
        );
        Model::from_urdf_str(&urdf).expect("model")
    }

    fn two_links() -> Model {
        model_with("tip")
    }

    /// Feet and body on the base link, the body turned by `rpy`.
    fn on_base(rpy: [f64; 3]) -> FramesEntry {
        FramesEntry {
            left_foot: "base".into(),
            right_foot: "base".into(),
            body: "base".into(),
            left_sensors: None,
            right_sensors: None,
            body_rpy: Some(rpy),
        }
    }

    #[test]
    fn a_turned_body_takes_a_name_the_model_lacks() {
        let frames = on_base([0.0, 0.0, 1.0]);
        let model = model_with(TURNED_BODY);
        let cfg = generic_config(&model, &frames, [0.12, 0.06], &BTreeMap::new()).unwrap();
        let want = format!("{TURNED_BODY}_2");
        assert_eq!(cfg.frames.body, want);
        assert_eq!(cfg.frames.extra[0].name, want);
        // The configuration's frames are added to the model without a clash.
        let extended = model.with_extra_frames(&cfg.frames.extra).expect("added");
        assert!(extended.frame(&want).is_ok());
    }

    #[test]
    fn a_body_rpy_not_finite_is_refused_by_its_field() {
        let frames = on_base([0.0, f64::NAN, 0.0]);
        let err = generic_config(&two_links(), &frames, [0.12, 0.06], &BTreeMap::new())
            .expect_err("a NaN angle");
        let text = err.to_string();
        assert!(text.contains("frames.body_rpy"), "{text}");
        assert!(text.contains("finite"), "{text}");
    }
}
