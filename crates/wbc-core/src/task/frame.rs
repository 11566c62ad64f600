//! A generic frame task (pose, position or orientation), e.g. a hand task
//! inserted between levels as section 2.3 suggests.

use nalgebra::{DMatrix, DMatrixViewMut, Isometry3};

use super::{Task, TaskContext};
use crate::jacobian::frame_jacobian_in_root_axes;
use crate::kinematics::frame_transform;
use crate::model::FrameId;
use crate::so3;

/// Which part of the pose a [`FrameTask`] tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameTaskKind {
    Pose,
    Position,
    Orientation,
}

/// Tracks `target`, the pose of `frame` in the reference (right-foot) frame.
#[derive(Debug, Clone)]
pub struct FrameTask {
    pub frame: FrameId,
    pub kind: FrameTaskKind,
    pub target: Isometry3<f64>,
    scratch: DMatrix<f64>,
}

impl FrameTask {
    pub fn new(frame: FrameId, kind: FrameTaskKind, target: Isometry3<f64>, nq: usize) -> Self {
        FrameTask {
            frame,
            kind,
            target,
            scratch: DMatrix::zeros(6, nq),
        }
    }
}

impl Task for FrameTask {
    fn dim(&self) -> usize {
        match self.kind {
            FrameTaskKind::Pose => 6,
            _ => 3,
        }
    }
    fn frames(&self) -> Option<&[FrameId]> {
        Some(std::slice::from_ref(&self.frame))
    }

    /// Its Jacobian workspace has `FrameTask::new`'s nq columns: with another
    /// model's, `compute` would leave its rows as the level's buffer held them.
    fn check(&self, nq: usize) -> Result<(), String> {
        let made_for = self.scratch.ncols();
        if made_for != nq {
            return Err(format!(
                "made for {made_for} joints (FrameTask::new's nq), the model has {nq}"
            ));
        }
        Ok(())
    }

    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let current = frame_transform(ctx.data, self.frame, Some(ctx.reference));
        let (dp, dr) = so3::pose_error(&self.target, &current);
        if frame_jacobian_in_root_axes(
            ctx.model,
            ctx.data,
            self.frame,
            Some(ctx.reference),
            false,
            &mut self.scratch,
        )
        .is_err()
        {
            return;
        }
        match self.kind {
            FrameTaskKind::Pose => {
                error[..3].copy_from_slice(dp.as_slice());
                error[3..6].copy_from_slice(dr.as_slice());
                jacobian.copy_from(&self.scratch);
            }
            FrameTaskKind::Position => {
                error[..3].copy_from_slice(dp.as_slice());
                jacobian.copy_from(&self.scratch.rows(0, 3));
            }
            FrameTaskKind::Orientation => {
                error[..3].copy_from_slice(dr.as_slice());
                jacobian.copy_from(&self.scratch.rows(3, 3));
            }
        }
    }

    /// The error in the reference frame, the Jacobian left in the root's axes.
    fn jacobian_in_root_axes(&self) -> bool {
        true
    }
}
