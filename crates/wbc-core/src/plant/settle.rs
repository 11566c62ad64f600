//! The start posture of a reduced-plant run: the controller's own stance.

use std::sync::Arc;

use super::forces::G;
use crate::controller::MAX_ABS_FORCE;
use crate::{ConfigError, Controller, ControllerConfig, Model, ReferenceRequest, StepError};

/// Periods of the stance that settle a run's start posture (1 s at 1 kHz):
/// what `wbc run`, `wbc bench` and `wbc-sim --plant reduced` start from.
pub const SETTLE_STEPS: u64 = 1000;

/// Why the start posture could not be settled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettleError {
    /// The configuration was refused (by [`Controller::new`] or the stance).
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// A step was refused (a bad `q0`).
    #[error("{0}")]
    Step(#[from] StepError),
    /// The model's weight on 8 sensors is beyond what a step takes.
    #[error("the model's mass of {mass:e} kg puts {per_sensor:e} N on each of the 8 force sensors, beyond the ±{MAX_ABS_FORCE:e} N a step takes: check the URDF's <mass> values")]
    TooHeavy { mass: f64, per_sensor: f64 },
}

/// `q0` after `steps` periods of the stance reference on ideal servos
/// (stabilizer off, the weight spread evenly over the 8 sensors): the
/// controller's stance, with the CoM at rest above the centre of the feet, so
/// that a run starts without the transient of the first convergence.
pub fn settled_posture(
    model: &Arc<Model>,
    config: &ControllerConfig,
    q0: &[f64],
    steps: u64,
) -> Result<Vec<f64>, SettleError> {
    let mut ctrl = Controller::new(Arc::clone(model), config.clone())?;
    ctrl.set_reference(ReferenceRequest::Stance)?;
    ctrl.set_stabilizer_enabled(false);
    let per_sensor = model.total_mass() * G / 8.0;
    if per_sensor > MAX_ABS_FORCE {
        return Err(SettleError::TooHeavy {
            mass: model.total_mass(),
            per_sensor,
        });
    }
    let forces = [per_sensor; 8];
    let mut q = q0.to_vec();
    for k in 0..steps {
        let cmd = ctrl.step(&q, &forces, k as f64 * config.dt)?;
        q.copy_from_slice(cmd);
    }
    Ok(q)
}
