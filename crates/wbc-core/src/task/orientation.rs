//! Frame orientation (eq. 7-8), for the paper's body task tilted by the
//! stabilizer (eq. 20).

use nalgebra::{DMatrixViewMut, UnitQuaternion};

use super::{Targets, Task, TaskContext};
use crate::jacobian::frame_jacobian_in_root_axes;
use crate::kinematics::frame_transform;
use crate::model::FrameId;
use crate::so3;

/// Keeps `frame` at `Targets::body` plus the tilt (or at `target` when set)
/// in the right-foot frame.
#[derive(Debug, Clone)]
pub struct OrientationTask {
    pub frame: FrameId,
    /// A fixed orientation instead of the reference's, without the tilt.
    pub target: Option<UnitQuaternion<f64>>,
}

impl OrientationTask {
    pub fn new(frame: FrameId) -> Self {
        OrientationTask {
            frame,
            target: None,
        }
    }
}

impl Task for OrientationTask {
    fn dim(&self) -> usize {
        3
    }
    fn frames(&self) -> Option<&[FrameId]> {
        Some(std::slice::from_ref(&self.frame))
    }

    /// Eq. (7) as log(R_d R^T) in the right-foot frame (docs/design.md, "Orientation errors"),
    /// plus the tilt of eq. (20) so the body follows the sphere's radius.
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let current = frame_transform(ctx.data, self.frame, Some(ctx.reference)).rotation;
        let e = match &self.target {
            Some(t) => so3::orientation_error(&t.to_rotation_matrix(), &current),
            None => {
                so3::orientation_error(&ctx.targets.body.to_rotation_matrix(), &current)
                    + ctx.targets.tilt
            }
        };
        error[..3].copy_from_slice(e.as_slice());
        // Shape fixed at construction: cannot fail.
        let _ = frame_jacobian_in_root_axes(
            ctx.model,
            ctx.data,
            self.frame,
            Some(ctx.reference),
            true,
            jacobian,
        );
    }

    /// The error in the reference frame, the Jacobian left in the root's axes.
    fn jacobian_in_root_axes(&self) -> bool {
        true
    }

    /// The tilt of eq. (20) is feedback: only the reference moves ahead.
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        if self.target.is_some() {
            out.fill(0.0);
            return;
        }
        let e = so3::orientation_error(
            &next.body.to_rotation_matrix(),
            &now.body.to_rotation_matrix(),
        );
        out[..3].copy_from_slice(e.as_slice());
    }
}
