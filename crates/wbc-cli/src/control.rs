//! Building the controller from the command line's and the scenarios' inputs:
//! the model, the typed configuration, the reference and the initial posture.

use std::path::{Path, PathBuf};

use wbc_core::plant::{settled_posture as settled_posture_of, SettleError};
use wbc_core::reference::WalkParams;
use wbc_core::robot::{self, RobotDescription};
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
        other => {
            let field = match other {
                ConfigError::Invalid { field, .. }
                | ConfigError::UnknownFrame { field, .. }
                | ConfigError::UnknownJoint { field, .. } => Some(field.as_str()),
                _ => None,
            };
            let line = field.and_then(|f| {
                let text = std::fs::read_to_string(path).ok()?;
                field_line(&text, f)
            });
            match line {
                Some(l) => format!("config {file}:{l}: {other}"),
                None => format!("config {file}: {other}"),
            }
        }
    };
    CliError::bad_input(message)
}

/// 1-based line of the statement setting a dotted `field` (a key under a
/// `[table]` header, one statement per line); none for entries of arrays of
/// tables (`stack[0]...`) or a field the file leaves to its default.
fn field_line(text: &str, field: &str) -> Option<usize> {
    let mut table = Some(String::new());
    for (i, line) in text.lines().enumerate() {
        let t = line.split('#').next().unwrap_or("").trim();
        if t.starts_with("[[") {
            table = None;
        } else if let Some(header) = t.strip_prefix('[') {
            table = header.split(']').next().map(|h| h.trim().to_string());
        } else if let (Some(table), Some((key, _))) = (&table, t.split_once('=')) {
            let key = key.trim();
            let at = if table.is_empty() {
                key == field
            } else {
                field
                    .strip_prefix(table.as_str())
                    .and_then(|f| f.strip_prefix('.'))
                    == Some(key)
            };
            if at {
                return Some(i + 1);
            }
        }
    }
    None
}

/// The initial joint positions: the start posture of the robot description
/// beside the configuration (`NAME.robot.toml` beside `NAME.toml`, see
/// [`RobotDescription::beside`]), else the configuration's comfort posture;
/// zero for the joints it does not name, everything clamped into the limits.
/// A description's posture value outside its joint's limits is refused,
/// naming the description, its table and the joint.
pub fn initial_posture(
    model: &Model,
    config: &ControllerConfig,
    config_path: &Path,
) -> Result<Vec<f64>, CliError> {
    let posture = match RobotDescription::beside(config_path) {
        Some(path) => {
            let d = RobotDescription::from_toml_file(&path).map_err(|e| config_error(&path, &e))?;
            d.check_postures(model).map_err(|e| {
                CliError::bad_input(format!("robot description {}: {e}", path.display()))
            })?;
            d.start(config)
        }
        None => robot::rest_posture(config, &robot::Posture::new()),
    };
    robot::configuration(model, &posture).map_err(|e| config_error(config_path, &e))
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
            com_sway,
            com_drop,
        } => ReferenceRequest::Walk {
            params: WalkParams {
                step_length,
                step_height,
                period,
                double_support,
                start_ramp,
                com_sway,
                com_drop,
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

/// The initial posture settled by `steps` periods of the stance reference on
/// ideal servos ([`wbc_core::plant::settled_posture`]), so that a run starts
/// without the transient of the first convergence.
pub fn settled_posture(
    model: &std::sync::Arc<Model>,
    config: &ControllerConfig,
    config_path: &Path,
    steps: u64,
) -> Result<Vec<f64>, CliError> {
    let q0 = initial_posture(model, config, config_path)?;
    settled_posture_of(model, config, &q0, steps).map_err(|e| match e {
        SettleError::Config(e) => config_error(config_path, &e),
        SettleError::Step(e) => CliError::runtime(format!("settling the initial posture: {e}")),
        e @ SettleError::TooHeavy { .. } => CliError::bad_input(e.to_string()),
    })
}

/// The benches' FSR readings at period `k`: `weight` (N) on each sensor,
/// rocked toe to heel and side to side, so that the stabilizer always works.
pub fn bench_forces(weight: f64, k: u64) -> [f64; 8] {
    let s = (k as f64 * 0.003).sin();
    [
        weight * (1.0 + 0.3 * s),
        weight,
        weight * (1.0 - 0.2 * s),
        weight,
        weight * (1.0 - 0.3 * s),
        weight,
        weight * (1.0 + 0.2 * s),
        weight,
    ]
}

#[cfg(test)]
mod field_line_tests {
    use super::field_line;

    #[test]
    fn a_field_is_found_under_its_table_and_not_elsewhere() {
        let text = "dt = 0.001\n\n[frames] # the feet\nright_foot = \"R\"\nleft_foot = \"L\"\n\n[[stack]]\nname = \"x\"\n[solver]\nlimit_margin = 0.5\n";
        assert_eq!(field_line(text, "dt"), Some(1));
        assert_eq!(field_line(text, "frames.left_foot"), Some(5));
        assert_eq!(field_line(text, "solver.limit_margin"), Some(10));
        assert_eq!(field_line(text, "name"), None);
        assert_eq!(field_line(text, "frames.body"), None);
    }
}
