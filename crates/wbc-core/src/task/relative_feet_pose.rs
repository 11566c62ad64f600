//! Relative feet pose (eq. 1-4): the left sole's pose seen from the right sole.

use nalgebra::DMatrixViewMut;

use super::{Targets, Task, TaskContext};
use crate::jacobian::frame_jacobian;
use crate::kinematics::frame_placement;
use crate::model::FrameId;
use crate::so3;

/// Tracks `Targets::left_in_right`; the highest priority, since a foot
/// misplaced by a little forbids double support.
#[derive(Debug, Clone)]
pub struct RelativeFeetPoseTask {
    pub left_foot: FrameId,
}

impl Task for RelativeFeetPoseTask {
    fn name(&self) -> &str {
        "relative_feet_pose"
    }

    fn dim(&self) -> usize {
        6
    }

    /// Eq. (2) for the position; eq. (3) replaced by log(R_d R^T) in the right-foot
    /// frame, the frame of the Jacobian's angular rows (docs/design.md, "Orientation errors").
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let current = frame_placement(ctx.data, self.left_foot, Some(ctx.reference));
        let (dp, dr) = so3::pose_error(&ctx.targets.left_in_right, &current);
        error[..3].copy_from_slice(dp.as_slice());
        error[3..6].copy_from_slice(dr.as_slice());
        // Shape fixed at construction: cannot fail.
        let _ = frame_jacobian(
            ctx.model,
            ctx.data,
            self.left_foot,
            Some(ctx.reference),
            jacobian,
        );
    }

    /// Same coordinates as the error: translation, then log(R_next R_now^T).
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        let (dp, dr) = so3::pose_error(&next.left_in_right, &now.left_in_right);
        out[..3].copy_from_slice(dp.as_slice());
        out[3..6].copy_from_slice(dr.as_slice());
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }
}
