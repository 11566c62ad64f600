//! Posture: chosen joints held at target values, e.g. an arm kept still at
//! some level of the stack (the joint-space attraction of eq. 9 without the
//! range scaling of eq. 10).

use nalgebra::DMatrixViewMut;

use crate::model::FrameId;

use super::{Task, TaskContext, MAX_TASK_DIM};

/// Drives joints `joints` to `target` (rad or m, in that order).
///
/// With at most [`MAX_TASK_DIM`] joints it is an operational task (its
/// Jacobian selects those joints) and may sit at any level; over every joint
/// it is joint-space and closes the stack (eq. 26).
#[derive(Debug, Clone)]
pub struct PostureTask {
    /// Model indices of the joints held.
    pub joints: Vec<usize>,
    /// Their targets, one per entry of `joints`.
    pub target: Vec<f64>,
    joint_space: bool,
}

impl PostureTask {
    /// An operational posture of at most [`MAX_TASK_DIM`] joints; `None` when
    /// the lists differ in length, are empty or too long.
    pub fn new(joints: Vec<usize>, target: Vec<f64>) -> Option<Self> {
        let ok = joints.len() == target.len() && (1..=MAX_TASK_DIM).contains(&joints.len());
        ok.then_some(PostureTask {
            joints,
            target,
            joint_space: false,
        })
    }

    /// A joint-space posture over all `target.len()` joints, in model order.
    pub fn all_joints(target: Vec<f64>) -> Self {
        PostureTask {
            joints: (0..target.len()).collect(),
            target,
            joint_space: true,
        }
    }
}

impl Task for PostureTask {
    fn dim(&self) -> usize {
        self.joints.len()
    }
    /// Reads no frame: its Jacobian is made of unit rows.
    fn frames(&self) -> Option<&[FrameId]> {
        Some(&[])
    }

    fn is_joint_space(&self) -> bool {
        self.joint_space
    }

    /// `compute` reads `q[j]` for each joint and one target per joint; a
    /// non-finite target is refused here even on a joint the stack does not
    /// move, where no step would ever see it.
    fn check(&self, nq: usize) -> Result<(), String> {
        if self.joints.len() != self.target.len() {
            return Err(format!(
                "{} joints but {} targets",
                self.joints.len(),
                self.target.len()
            ));
        }
        if let Some(j) = self.joints.iter().find(|&&j| j >= nq) {
            return Err(format!("joint index {j} is beyond the model's {nq} joints"));
        }
        match self.target.iter().position(|t| !t.is_finite()) {
            Some(r) => Err(format!(
                "target[{r}] (joint index {}) is {}: a target is a finite angle or position",
                self.joints[r], self.target[r]
            )),
            None => Ok(()),
        }
    }

    /// `e_r = target_r - q[joints_r]`; the Jacobian row r is the unit row of that joint.
    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        for (r, (&j, &t)) in self.joints.iter().zip(&self.target).enumerate() {
            error[r] = t - ctx.q[j];
        }
        if !self.joint_space {
            jacobian.fill(0.0);
            for (r, &j) in self.joints.iter().enumerate() {
                jacobian[(r, j)] = 1.0;
            }
        }
    }
}
