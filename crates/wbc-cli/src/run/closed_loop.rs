//! The closed loop of `wbc run`, on any [`Plant`].

use std::sync::atomic::{AtomicBool, Ordering};

use wbc_core::plant::Plant;
use wbc_core::Controller;

use super::sim::{Fall, Status};
use crate::exit::CliError;

/// How a loop ended, and after how many periods.
pub struct LoopEnd {
    pub status: Status,
    pub fall: Option<Fall>,
    /// Periods the controller stepped.
    pub done: u64,
}

/// Runs `steps` periods: each one the controller steps on the plant's
/// measurement, the plant takes the command, `record` sees the period (the
/// plant, the controller, the period's index), then the plant advances. Stops
/// at the plant's first fall, at a step the controller refuses (a fall too),
/// or when `stop` is set (interrupted).
pub fn closed_loop<P: Plant>(
    plant: &mut P,
    ctrl: &mut Controller,
    steps: u64,
    stop: &AtomicBool,
    mut record: impl FnMut(&P, &Controller, u64) -> Result<(), CliError>,
) -> Result<LoopEnd, CliError> {
    let mut end = LoopEnd {
        status: Status::Ok,
        fall: None,
        done: 0,
    };
    for k in 0..steps {
        if stop.load(Ordering::Relaxed) {
            end.status = Status::Interrupted;
            break;
        }
        let t = plant.time();
        match ctrl.step(plant.measured_q(), plant.forces(), t) {
            Ok(cmd) => plant
                .apply(cmd)
                .map_err(|e| CliError::runtime(format!("plant at t = {t} s: {e}")))?,
            Err(e) => {
                end.status = Status::Fell;
                end.fall = Some(Fall {
                    t,
                    cause: format!("the controller refused the step: {e}"),
                });
                break;
            }
        }
        record(plant, ctrl, k)?;
        end.done = k + 1;
        plant
            .advance()
            .map_err(|e| CliError::runtime(format!("plant at t = {} s: {e}", t + plant.dt())))?;
        if let Some(f) = plant.fall() {
            end.status = Status::Fell;
            end.fall = Some(Fall {
                t: f.t,
                cause: f.cause.to_string(),
            });
            break;
        }
    }
    Ok(end)
}
