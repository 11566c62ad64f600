//! Building the controller from the command line's and the scenarios' inputs:
//! the model, the typed configuration, the reference and the initial posture.

use std::path::{Path, PathBuf};

use wbc_core::reference::WalkParams;
use wbc_core::{ConfigError, Controller, ControllerConfig, Model, ReferenceRequest};

use crate::exit::CliError;
use crate::reference::Reference;

/// The HOAP-3 files of the repository, for `wbc bench` without options.
pub const DEFAULT_MODEL: &str = "models/hoap3.urdf";
pub const DEFAULT_CONFIG: &str = "models/hoap3.toml";

/// `path` as given when it exists; a default path that does not exist from the
/// current folder is also looked up in the repository this binary was built from.
pub fn resolve_default(path: &Path, default: &str) -> PathBuf {
    if path.exists() || path != Path::new(default) {
        return path.to_path_buf();
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(default);
    if built.exists() {
        built
    } else {
        path.to_path_buf()
    }
}

/// Reads the controller configuration; the error names the file, the line or
/// the field (exit code 3).
pub fn load_config(path: &Path) -> Result<ControllerConfig, CliError> {
    ControllerConfig::from_toml_file(path).map_err(|e| config_error(path, &e))
}

/// A configuration error as `config FILE[:LINE]: ...`.
pub fn config_error(path: &Path, e: &ConfigError) -> CliError {
    let file = path.display();
    let message = match e {
        ConfigError::Parse { origin, message } => {
            let line = origin
                .rsplit_once(", line ")
                .and_then(|(_, l)| l.parse::<usize>().ok());
            match line {
                Some(l) => format!("config {file}:{l}: {message}"),
                None => format!("config {file}: {message}"),
            }
        }
        ConfigError::Unreadable { reason, .. } => {
            format!("cannot read config file {file}: {reason}")
        }
        other => format!("config {file}: {other}"),
    };
    CliError::bad_input(message)
}

/// Joints of HOAP-3's rest posture (docs/design.md, "HOAP-3 data"), with the hip yaw and
/// roll and the ankle roll at zero so that the feet are parallel, as the
/// walking pattern keeps them. Joints the model lacks are skipped.
#[allow(clippy::approx_constant)] // the posture as docs/design.md gives it
const POSTURE: [(&str, f64); 16] = [
    ("CHEST_R_SFE_joint", 0.872665),
    ("R_SFE_R_SAA_joint", -0.523599),
    ("R_SAA_R_SHR_joint", -0.523599),
    ("R_SHR_R_EB_joint", -1.047198),
    ("R_EB_R_WR_joint", -0.523599),
    ("CHEST_L_SFE_joint", 0.872665),
    ("L_SFE_L_SAA_joint", 0.523599),
    ("L_SAA_L_SHR_joint", 0.523599),
    ("L_SHR_L_EB_joint", -1.047198),
    ("L_EB_L_WR_joint", -0.523599),
    ("R_LAA_R_LFE_joint", -0.174533),
    ("R_LFE_R_KN_joint", 0.349066),
    ("R_KN_R_AFE_joint", -0.174533),
    ("L_LAA_L_LFE_joint", -0.174533),
    ("L_LFE_L_KN_joint", 0.349066),
    ("L_KN_L_AFE_joint", -0.174533),
];

/// The initial joint positions: the posture above, clamped into the limits;
/// zero for the joints it does not name.
pub fn initial_posture(model: &Model) -> Vec<f64> {
    let mut q = vec![0.0; model.nq()];
    for (name, v) in POSTURE {
        if let Some(j) = model.joint_index(name) {
            q[j] = v;
        }
    }
    for ((x, lo), hi) in q
        .iter_mut()
        .zip(model.lower_limits())
        .zip(model.upper_limits())
    {
        if lo <= hi {
            *x = x.clamp(*lo, *hi);
        }
    }
    q
}

/// The controller's reference request for a reference of the command line or
/// of a scenario. Walking takes its step width and CoM height from the stance.
pub fn request(reference: &Reference) -> ReferenceRequest {
    match *reference {
        Reference::Stance => ReferenceRequest::Stance,
        Reference::Sine {
            amplitude,
            period,
            growth,
        } => ReferenceRequest::Sine {
            a0: amplitude,
            growth,
            period,
        },
        Reference::Walk {
            step_length,
            step_height,
            period,
            double_support,
            start_ramp,
        } => ReferenceRequest::Walk {
            params: WalkParams {
                step_length,
                step_height,
                period,
                double_support,
                start_ramp,
                ..WalkParams::default()
            },
            from_stance: true,
        },
    }
}

/// Builds the controller with `reference` and the stabilizer switch.
pub fn build(
    model: impl Into<std::sync::Arc<Model>>,
    config: ControllerConfig,
    config_path: &Path,
    reference: &Reference,
    stabilizer: bool,
) -> Result<Controller, CliError> {
    let mut ctrl = Controller::new(model, config).map_err(|e| config_error(config_path, &e))?;
    ctrl.set_reference(request(reference))
        .map_err(|e| CliError::bad_input(format!("reference: {e}")))?;
    ctrl.set_stabilizer_enabled(stabilizer);
    Ok(ctrl)
}

/// The initial posture after `steps` periods of the stance reference on the
/// ideal servos (stabilizer off, the weight spread evenly): the controller's
/// stance, with the CoM at rest above the centre of the feet, so that a run
/// starts without the transient of the first convergence.
pub fn settled_posture(
    model: &std::sync::Arc<Model>,
    config: &ControllerConfig,
    config_path: &Path,
    steps: u64,
) -> Result<Vec<f64>, CliError> {
    let mut q = initial_posture(model);
    let mut ctrl = build(
        std::sync::Arc::clone(model),
        config.clone(),
        config_path,
        &Reference::Stance,
        false,
    )?;
    let forces = [model.total_mass() * 9.81 / 8.0; 8];
    let dt = config.dt;
    for k in 0..steps {
        let cmd = ctrl
            .step(&q, &forces, k as f64 * dt)
            .map_err(|e| CliError::runtime(format!("settling the initial posture: {e}")))?;
        q.copy_from_slice(cmd);
    }
    Ok(q)
}
