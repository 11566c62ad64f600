//! CoM position (eq. 5-6), with the stabilizer's correction (eq. 19).

use nalgebra::DMatrixViewMut;

use super::{Targets, Task, TaskContext};

/// Tracks `Targets::com + Targets::com_correction`, both in the right-foot frame.
#[derive(Debug, Clone, Default)]
pub struct ComTask;

impl Task for ComTask {
    fn name(&self) -> &str {
        "com"
    }

    fn dim(&self) -> usize {
        3
    }

    /// Eq. (19): e = (CoM_d - CoM) + e_SP.
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let c = crate::com::com(ctx.data, Some(ctx.reference));
        let e = ctx.targets.com - c + ctx.targets.com_correction;
        error[..3].copy_from_slice(e.as_slice());
        let _ = crate::com::com_jacobian(ctx.model, ctx.data, Some(ctx.reference), jacobian);
    }

    /// The stabilizer's correction is feedback: only the reference moves ahead.
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        out[..3].copy_from_slice((next.com - now.com).as_slice());
    }

    fn as_any_mut(&mut self) -> &mut dyn std::any::Any {
        self
    }
}
