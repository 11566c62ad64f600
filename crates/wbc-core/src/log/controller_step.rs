//! One controller step on every standard channel: the single place that maps
//! the controller's telemetry onto the log, for the CLI and the bindings alike.

use super::{LogError, TelemetryLog};
use crate::telemetry::{Telemetry, MAX_STACK};

impl TelemetryLog {
    /// Writes step `tel` at time `t`, with the joint positions it was given and
    /// its command. Task errors are whole vectors for operational tasks and
    /// the error norm for joint-space ones, task by task in stack order: the
    /// log must be opened with the stack's task names (`Stack::task_names`).
    pub fn controller_step(
        &mut self,
        t: f64,
        q: &[f64],
        command: &[f64],
        tel: &Telemetry,
    ) -> Result<(), LogError> {
        self.joint_state(t, q, command)?;
        self.com(t, &tel.com_desired, &tel.com)?;
        let [fl, fr] = tel.normal_force;
        let total = fl + fr;
        // The desired ZMP of the whole robot: each sole centre weighted by its force (eq. 13-14).
        let desired = if total > 0.0 {
            let [l, r] = tel.zmp_desired;
            [
                (l[0] * fl + r[0] * fr) / total,
                (l[1] * fl + r[1] * fr) / total,
            ]
        } else {
            [f64::NAN; 2]
        };
        let [left, right] = tel.zmp_measured;
        self.zmp(t, &desired, &tel.zmp, &left, &right)?;
        self.stabilizer_of(t, tel)?;
        self.stack_errors(t, tel)?;
        self.margins(
            t,
            [tel.mx, tel.my, tel.mx_min, tel.my_min],
            [tel.support_margin, tel.support_margin_min],
            [tel.mx_min_robot, tel.my_min_robot],
        )
    }

    /// `/stabilizer` from the telemetry: the ZMP error, the stabilizer's output,
    /// the CoM correction and tilt, the switch, the feet's compliance and
    /// height offset.
    pub fn stabilizer_of(&mut self, t: f64, tel: &Telemetry) -> Result<(), LogError> {
        self.stabilizer(
            t,
            &tel.zmp_error,
            &tel.stabilizer_u,
            &tel.com_correction,
            &tel.tilt,
            tel.stabilizer_enabled,
            (&tel.foot_compliance, tel.foot_height_offset),
        )
    }

    /// `/task_errors` from the telemetry: task k of the log is task k of the
    /// stack, its error vector, or its norm alone for a joint-space task
    /// (its nq rows summarised).
    pub fn stack_errors(&mut self, t: f64, tel: &Telemetry) -> Result<(), LogError> {
        let n = self.names().tasks.len().min(MAX_STACK);
        let norms: [[f64; 1]; MAX_STACK] = std::array::from_fn(|k| [tel.task_error_norms[k]]);
        let mut errors: [&[f64]; MAX_STACK] = [&[]; MAX_STACK];
        for (k, slot) in errors.iter_mut().enumerate().take(n) {
            *slot = match tel.task_rows[k] {
                0 => &norms[k],
                rows => &tel.task_errors[k][..rows],
            };
        }
        self.task_errors(t, &errors[..n])
    }
}
