//! Body orientation (eq. 7-8), tilted by the stabilizer (eq. 20).

use nalgebra::{DMatrix, DMatrixViewMut};

use super::{Targets, Task, TaskContext};
use crate::jacobian::frame_jacobian;
use crate::kinematics::frame_placement;
use crate::model::FrameId;
use crate::so3;

/// Keeps the body frame at `Targets::body` in the right-foot frame.
#[derive(Debug, Clone)]
pub struct BodyOrientationTask {
    pub body: FrameId,
    scratch: DMatrix<f64>,
}

impl BodyOrientationTask {
    pub fn new(body: FrameId, nq: usize) -> Self {
        BodyOrientationTask {
            body,
            scratch: DMatrix::zeros(6, nq),
        }
    }
}

impl Task for BodyOrientationTask {
    fn name(&self) -> &str {
        "body_orientation"
    }

    fn dim(&self) -> usize {
        3
    }

    /// Eq. (7) as log(R_d R^T) in the right-foot frame (docs/design.md, "Orientation errors"),
    /// plus the tilt of eq. (20) so the body follows the sphere's radius.
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let current = frame_placement(ctx.data, self.body, Some(ctx.reference));
        let e = so3::orientation_error(
            &ctx.targets.body.to_rotation_matrix(),
            &current.rotation.to_rotation_matrix(),
        ) + ctx.targets.tilt;
        error[..3].copy_from_slice(e.as_slice());
        if frame_jacobian(
            ctx.model,
            ctx.data,
            self.body,
            Some(ctx.reference),
            &mut self.scratch,
        )
        .is_ok()
        {
            jacobian.copy_from(&self.scratch.rows(3, 3));
        }
    }

    /// The tilt of eq. (20) is feedback: only the reference moves ahead.
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        let e = so3::orientation_error(
            &next.body.to_rotation_matrix(),
            &now.body.to_rotation_matrix(),
        );
        out[..3].copy_from_slice(e.as_slice());
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }
}
