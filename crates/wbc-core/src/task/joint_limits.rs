//! Joint-limit avoidance (eq. 9-10): attraction towards a comfort posture.

use nalgebra::DMatrixViewMut;

use crate::model::FrameId;

use super::{Task, TaskContext};

/// Pulls each joint towards its comfort value, scaled by its range (eq. 10).
#[derive(Debug, Clone)]
pub struct JointLimitsTask {
    /// Comfort posture; mid-range by default, as in the paper.
    pub comfort: Vec<f64>,
    /// 2 / |q_max - q_min| per joint (1 where the range is unbounded).
    scale: Vec<f64>,
}

impl JointLimitsTask {
    /// Mid-range comfort posture.
    pub fn new(lower: &[f64], upper: &[f64]) -> Self {
        let comfort = lower
            .iter()
            .zip(upper)
            .map(|(l, u)| {
                if l.is_finite() && u.is_finite() {
                    0.5 * (l + u)
                } else {
                    0.0
                }
            })
            .collect();
        let scale = lower
            .iter()
            .zip(upper)
            .map(|(l, u)| {
                let r = (u - l).abs();
                if r.is_finite() && r > 0.0 {
                    2.0 / r
                } else {
                    1.0
                }
            })
            .collect();
        JointLimitsTask { comfort, scale }
    }
}

impl Task for JointLimitsTask {
    fn dim(&self) -> usize {
        self.comfort.len()
    }
    /// Reads no frame: its Jacobian is made of unit rows.
    fn frames(&self) -> Option<&[FrameId]> {
        Some(&[])
    }

    fn is_joint_space(&self) -> bool {
        true
    }

    /// Eq. (10) with the sign that attracts: e_i = 2 (q_comfort,i - q_i) / |range_i|;
    /// the printed q_i - q_med pushes away from the comfort value.
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        _jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let per_joint = self.scale.iter().zip(&self.comfort).zip(ctx.q);
        for (e, ((s, c), q)) in error.iter_mut().zip(per_joint) {
            *e = s * (c - q);
        }
    }
}
