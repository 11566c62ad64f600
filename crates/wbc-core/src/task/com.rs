//! CoM position (eq. 5-6), with the stabilizer's correction (eq. 19).

use nalgebra::{DMatrixViewMut, Vector3};

use crate::model::FrameId;

use super::{Targets, Task, TaskContext};

/// Tracks `Targets::com + Targets::com_correction` (or `target` when set),
/// in the right-foot frame.
#[derive(Debug, Clone, Default)]
pub struct ComTask {
    /// A fixed CoM instead of the reference's, without the stabilizer's correction.
    pub target: Option<Vector3<f64>>,
}

impl Task for ComTask {
    fn dim(&self) -> usize {
        3
    }
    /// Reads the reference frame and the mass distribution only.
    fn frames(&self) -> Option<&[FrameId]> {
        Some(&[])
    }

    /// Eq. (19): e = (CoM_d - CoM) + e_SP.
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let c = crate::com::com(ctx.data, Some(ctx.reference));
        let e = match self.target {
            Some(t) => t - c,
            None => ctx.targets.com - c + ctx.targets.com_correction,
        };
        error[..3].copy_from_slice(e.as_slice());
        let _ = crate::com::com_jacobian_in_root_axes(
            ctx.model,
            ctx.data,
            Some(ctx.reference),
            jacobian,
        );
    }

    /// The error in the reference frame, the Jacobian left in the root's axes.
    fn jacobian_in_root_axes(&self) -> bool {
        true
    }

    /// The stabilizer's correction is feedback: only the reference moves ahead.
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        if self.target.is_some() {
            out.fill(0.0);
            return;
        }
        out[..3].copy_from_slice((next.com - now.com).as_slice());
    }
}
