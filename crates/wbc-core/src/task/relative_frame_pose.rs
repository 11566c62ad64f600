//! Relative frame pose (eq. 1-4): a frame's pose seen from the right sole,
//! for the paper's feet task the left sole.

use nalgebra::{DMatrixViewMut, Isometry3};

use super::{Targets, Task, TaskContext};
use crate::jacobian::frame_jacobian_in_root_axes;
use crate::kinematics::frame_transform;
use crate::model::FrameId;
use crate::so3;

/// Tracks `Targets::left_in_right` (or `target` when set); at the highest
/// priority in the paper's stack, since a foot misplaced by a little forbids
/// double support.
#[derive(Debug, Clone)]
pub struct RelativeFramePoseTask {
    pub frame: FrameId,
    /// A fixed pose instead of the reference's (no feedforward then).
    pub target: Option<Isometry3<f64>>,
}

impl RelativeFramePoseTask {
    /// Tracks the reference's left-in-right pose.
    pub fn new(frame: FrameId) -> Self {
        RelativeFramePoseTask {
            frame,
            target: None,
        }
    }
}

impl Task for RelativeFramePoseTask {
    fn dim(&self) -> usize {
        6
    }
    fn frames(&self) -> Option<&[FrameId]> {
        Some(std::slice::from_ref(&self.frame))
    }

    /// Eq. (2) for the position; eq. (3) replaced by log(R_d R^T) in the right-foot
    /// frame, the frame of the Jacobian's angular rows (docs/design.md, "Orientation errors").
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let current = frame_transform(ctx.data, self.frame, Some(ctx.reference));
        let target = self.target.as_ref().unwrap_or(&ctx.targets.left_in_right);
        let (dp, dr) = so3::pose_error(target, &current);
        error[..3].copy_from_slice(dp.as_slice());
        error[3..6].copy_from_slice(dr.as_slice());
        // Shape fixed at construction: cannot fail.
        let _ = frame_jacobian_in_root_axes(
            ctx.model,
            ctx.data,
            self.frame,
            Some(ctx.reference),
            false,
            jacobian,
        );
    }

    /// The error in the reference frame, the Jacobian left in the root's axes.
    fn jacobian_in_root_axes(&self) -> bool {
        true
    }

    /// Same coordinates as the error: translation, then log(R_next R_now^T).
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        if self.target.is_some() {
            out.fill(0.0);
            return;
        }
        let (dp, dr) = so3::pose_error(&next.left_in_right, &so3::matrix_form(&now.left_in_right));
        out[..3].copy_from_slice(dp.as_slice());
        out[3..6].copy_from_slice(dr.as_slice());
    }
}
