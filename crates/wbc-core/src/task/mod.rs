//! Tasks: each knows its error and its Jacobian, written into workspace buffers
//! (as in mink and pink). Every error is expressed in the reference
//! (right-foot) frame; a Jacobian in it too, or in the root's axes
//! ([`Task::jacobian_in_root_axes`]).
//!
//! A task has no name, gain or place in the stack: the configuration's
//! `[[stack]]` gives those (crate::stack), so one kind serves at any level.

mod com;
mod frame;
mod joint_limits;
mod orientation;
mod posture;
mod registry;
mod relative_frame_pose;

pub use com::ComTask;
pub use frame::{FrameTask, FrameTaskKind};
pub use joint_limits::JointLimitsTask;
pub use orientation::OrientationTask;
pub use posture::PostureTask;
pub use registry::{BuildContext, TaskBuilder, TaskRegistry};
pub use relative_frame_pose::RelativeFramePoseTask;

use std::any::Any;

use nalgebra::{DMatrixViewMut, Isometry3, UnitQuaternion, Vector3};

use crate::data::Data;
use crate::model::{FrameId, Model};

/// Largest row count of an operational task; joint-space tasks have nq rows.
pub const MAX_TASK_DIM: usize = 6;

/// What the reference and the stabilizer ask this step, in the reference frame.
#[derive(Debug, Clone, Copy)]
pub struct Targets {
    /// Desired pose of the left sole frame in the right sole frame (eq. 1-3).
    pub left_in_right: Isometry3<f64>,
    /// Desired CoM (eq. 5).
    pub com: Vector3<f64>,
    /// Desired body orientation (eq. 7).
    pub body: UnitQuaternion<f64>,
    /// Stabilizer's spherical correction added to the CoM error (eq. 19).
    pub com_correction: Vector3<f64>,
    /// Stabilizer's body tilt added to the orientation error (eq. 20).
    pub tilt: Vector3<f64>,
}

impl Default for Targets {
    fn default() -> Self {
        Targets {
            left_in_right: Isometry3::identity(),
            com: Vector3::zeros(),
            body: UnitQuaternion::identity(),
            com_correction: Vector3::zeros(),
            tilt: Vector3::zeros(),
        }
    }
}

/// Everything a task may read: kinematics of this step and its targets.
pub struct TaskContext<'a> {
    pub model: &'a Model,
    /// This step's kinematics: the placements of the frames the stack's
    /// tasks declare ([`Task::frames`]), the feet's, and the links with
    /// mass; every frame when a task declares none.
    pub data: &'a Data,
    pub q: &'a [f64],
    /// The frame every task is expressed in (the right sole).
    pub reference: FrameId,
    pub targets: &'a Targets,
}

/// Lets the stack hand a task back as its own type through a typed handle
/// (crate::stack::TaskHandle); every `'static` type has it, so a task kind
/// implements nothing for it.
pub trait AsAny: Any {
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

impl<T: Any> AsAny for T {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// One objective of the stack: an error to drive to zero and its Jacobian.
pub trait Task: AsAny + Send + std::fmt::Debug {
    /// Rows of the error (at most [`MAX_TASK_DIM`], or nq for a joint-space task).
    fn dim(&self) -> usize;
    /// A joint-space task has the identity as Jacobian and closes the stack (eq. 26).
    fn is_joint_space(&self) -> bool {
        false
    }
    /// The frames whose placement or Jacobian `compute` reads, besides the
    /// reference frame and the mass distribution (the CoM's): the controller
    /// places only those, the feet's and the links with mass (and their
    /// ancestors), as Pinocchio places only the frames asked for. `None`, the
    /// default, for a task that may read any frame: every frame is placed.
    ///
    /// The controller reads them again after the stack changes (a task
    /// inserted or removed, a task handed out by `task_mut`, another stack
    /// swapped in), not at every step: a task whose frames change otherwise
    /// (in `compute`, through shared state) must answer `None`.
    fn frames(&self) -> Option<&[FrameId]> {
        None
    }
    /// Why this task cannot run on a model of `nq` joints (a joint index
    /// beyond it, lists of different lengths, a workspace made for another
    /// model): checked when it joins the stack, and after `task_mut` handed
    /// it out, before a step reads it, so that its public fields cannot make
    /// `compute` index out of bounds.
    fn check(&self, nq: usize) -> Result<(), String> {
        let _ = nq;
        Ok(())
    }
    /// Writes the error (desired minus current, so that J dq = e closes it) and,
    /// for an operational task, the `dim x nq` Jacobian: the error and the
    /// Jacobian share the frame placements, so one call computes both.
    fn compute(&mut self, ctx: &TaskContext, error: &mut [f64], jacobian: &mut DMatrixViewMut<f64>);
    /// Whether `compute` leaves the Jacobian's rows in the root's axes while
    /// the error is in the reference frame's, three rows at a time (`dim` a
    /// multiple of 3). The stack then turns each three rows of the error
    /// (after its gain and feedforward) by the reference's rotation R, and
    /// the level's solution is the same: (R J P)^+ R e = (J P)^+ e for a
    /// rotation, damped or not, for a level of full rank (one within the
    /// rank tolerance of singular may keep another number of directions).
    /// Three products per row of error instead of per column of the Jacobian.
    /// The stack reads it once, when the task joins it.
    fn jacobian_in_root_axes(&self) -> bool {
        false
    }
    /// The target's own displacement from `now` to `next` (one period later), in
    /// the error's coordinates: the feedforward of closed-loop IK, added to the
    /// gain-scaled error so that a moving reference is tracked without lag.
    /// Zero for a task whose target does not come from [`Targets`].
    fn feedforward(&self, now: &Targets, next: &Targets, out: &mut [f64]) {
        let _ = (now, next);
        out.fill(0.0);
    }
}
