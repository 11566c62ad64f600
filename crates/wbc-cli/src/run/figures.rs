//! What `wbc run` records of each period on the reduced plant: the MCAP log
//! and the summary's figures (margins, ZMP and CoM errors, clamped and
//! single-support periods).

use nalgebra::{Isometry3, Point3};
use wbc_core::log::TelemetryLog;
use wbc_core::plant::{cart_table_zmp, Plant, ReducedPlant};
use wbc_core::stabilizer::centre_of_pressure;
use wbc_core::Controller;

use crate::exit::CliError;

/// The summary's figures so far.
pub struct Figures {
    dt: f64,
    /// Smallest margins of the measured ZMP to the support polygon, m.
    pub min_mx: f64,
    pub min_my: f64,
    /// Largest distance between the measured ZMP and the desired CoM's
    /// cart-table ZMP, m.
    pub max_zmp_error: f64,
    /// Sum of the squared CoM tracking errors, m^2.
    pub com_sq: f64,
    /// Periods whose ZMP the plant clamped to the sensors.
    pub clamped_steps: u64,
    /// Periods with a single foot on the ground.
    pub single_steps: u64,
    /// The desired CoM in the ground frame, last three periods.
    desired_hist: [[f64; 3]; 3],
}

/// A point of the right-foot frame in the ground frame.
fn to_ground(right_in_ground: &Isometry3<f64>, p: &[f64; 3]) -> [f64; 3] {
    let g = right_in_ground * Point3::new(p[0], p[1], p[2]);
    [g.x, g.y, g.z]
}

fn log_error(e: impl std::fmt::Display) -> CliError {
    CliError::runtime(format!("MCAP log: {e}"))
}

impl Figures {
    pub fn new(dt: f64) -> Self {
        Self {
            dt,
            min_mx: f64::INFINITY,
            min_my: f64::INFINITY,
            max_zmp_error: 0.0,
            com_sq: 0.0,
            clamped_steps: 0,
            single_steps: 0,
            desired_hist: [[0.0; 3]; 3],
        }
    }

    /// Period `k`, after the controller stepped and the plant took the command.
    pub fn record(
        &mut self,
        plant: &ReducedPlant,
        ctrl: &Controller,
        k: u64,
        log: &mut TelemetryLog,
    ) -> Result<(), CliError> {
        let (t, dt, m) = (plant.time(), self.dt, plant.measurement());
        let tel = ctrl.telemetry();
        let nan2 = [f64::NAN; 2];
        let g = &m.right_in_ground;
        let com_desired = to_ground(g, &tel.com_desired);
        let h = &mut self.desired_hist;
        *h = [h[1], h[2], com_desired];
        if k == 0 {
            *h = [com_desired; 3];
        }
        let mut acc = [0.0; 3];
        for (i, a) in acc.iter_mut().enumerate() {
            *a = (h[2][i] - 2.0 * h[1][i] + h[0][i]) / (dt * dt);
        }
        let zmp_desired = cart_table_zmp(&com_desired, &acc);
        let measured = centre_of_pressure(&m.forces, &m.sensors).unwrap_or(nan2);
        let left = centre_of_pressure(&m.forces[..4], &m.sensors[..4]).unwrap_or(nan2);
        let right = centre_of_pressure(&m.forces[4..], &m.sensors[4..]).unwrap_or(nan2);
        let zmp_error = ((measured[0] - zmp_desired[0]).powi(2)
            + (measured[1] - zmp_desired[1]).powi(2))
        .sqrt();
        if zmp_error.is_finite() {
            self.max_zmp_error = self.max_zmp_error.max(zmp_error);
        }
        let [mx, my] = m.support.margins(&measured);
        self.min_mx = self.min_mx.min(mx);
        self.min_my = self.min_my.min(my);
        let com_error = [
            tel.com_desired[0] - tel.com[0],
            tel.com_desired[1] - tel.com[1],
            tel.com_desired[2] - tel.com[2],
        ];
        self.com_sq += com_error.iter().map(|e| e * e).sum::<f64>();
        if m.out.clamped {
            self.clamped_steps += 1;
        }
        if m.contact != [true, true] {
            self.single_steps += 1;
        }

        log.joint_state(t, plant.measured_q(), plant.command())
            .map_err(log_error)?;
        log.com(t, &com_desired, &m.com).map_err(log_error)?;
        log.zmp(t, &zmp_desired, &measured, &left, &right)
            .map_err(log_error)?;
        log.stabilizer_of(t, tel).map_err(log_error)?;
        log.stack_errors(t, tel).map_err(log_error)?;
        log.margins(
            t,
            [mx, my, self.min_mx, self.min_my],
            [tel.support_margin, tel.support_margin_min],
            [tel.mx_min_robot, tel.my_min_robot],
        )
        .map_err(log_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ground_mapping_keeps_positions() {
        let iso = Isometry3::translation(0.1, 0.2, 0.0);
        assert_eq!(to_ground(&iso, &[0.0, 0.0, 0.3]), [0.1, 0.2, 0.3]);
    }
}
