//! One controller step on every standard channel: the single place that maps
//! the controller's telemetry onto the log, for the CLI and the bindings alike.

use super::{LogError, TelemetryLog};
use crate::telemetry::{Telemetry, MAX_STACK};

impl TelemetryLog {
    /// Writes step `tel` at time `t`, with the joint positions it was given and
    /// its command. Task errors are whole vectors for the paper's three
    /// operational tasks and the error norm for every other level, in the order
    /// of the task names this log was opened with (the controller's stack).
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
        self.stabilizer(
            t,
            &tel.zmp_error,
            &tel.stabilizer_u,
            &tel.com_correction,
            &tel.tilt,
            tel.stabilizer_enabled,
        )?;
        let n = self.names().tasks.len().min(MAX_STACK);
        let mut norms = [[0.0f64; 1]; MAX_STACK];
        for (k, norm) in norms.iter_mut().enumerate().take(n.min(tel.stack_len)) {
            norm[0] = tel.task_error_norms[k];
        }
        let mut errors: [&[f64]; MAX_STACK] = [&[]; MAX_STACK];
        for (k, slot) in errors.iter_mut().enumerate().take(n) {
            *slot = match self.names().tasks[k].as_str() {
                "relative_feet_pose" => &tel.relative_feet_pose_error,
                "com" => &tel.com_error,
                "body_orientation" => &tel.body_orientation_error,
                _ => &norms[k],
            };
        }
        self.task_errors(t, &errors[..n])?;
        self.margins(t, tel.mx, tel.my, tel.mx_min, tel.my_min)
    }
}
