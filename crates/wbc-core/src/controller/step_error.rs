//! What a step refuses, and the checks of its inputs.

use crate::model::Model;

/// Why a step was refused; the previous command is held. New reasons may
/// be added: a match needs a wildcard arm.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StepError {
    /// `input`: the argument, `q` or `measured`.
    #[error("{input} has {got} entries, the model has {expected} joints")]
    ConfigurationLength {
        input: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{input}[{index}] ('{joint}') is not finite")]
    NonFiniteJoint {
        input: &'static str,
        index: usize,
        joint: String,
    },
    #[error("forces has {got} entries, expected 8 (left sole channels 0-3, then right 0-3)")]
    ForcesLength { got: usize },
    #[error("force channel {index} ({foot} sole, channel {channel}) is not finite")]
    NonFiniteForce {
        index: usize,
        foot: &'static str,
        channel: usize,
    },
    #[error("time t = {t} is not finite")]
    NonFiniteTime { t: f64 },
    #[error(
        "{input}[{index}] ('{joint}') = {value:e} is beyond ±{MAX_ABS_Q:e}: not a joint position"
    )]
    JointOutOfRange {
        input: &'static str,
        index: usize,
        joint: String,
        value: f64,
    },
    #[error("force channel {index} ({foot} sole, channel {channel}) = {value:e} N is beyond ±{MAX_ABS_FORCE:e} N")]
    ForceOutOfRange {
        index: usize,
        foot: &'static str,
        channel: usize,
        value: f64,
    },
    #[error("time t = {t:e} s is beyond ±{MAX_ABS_TIME:e} s")]
    TimeOutOfRange { t: f64 },
    /// Time ran backwards: the reference is a function of it, so a step
    /// earlier than the last one accepted would jump the targets back.
    #[error("time t = {t} s is before the last step's t = {last} s: time may not run backwards")]
    TimeWentBack { t: f64, last: f64 },
    #[error("the solution for q[{index}] ('{joint}') is not finite")]
    NonFiniteSolution { index: usize, joint: String },
    /// A task's error is not finite, or too large for its squares (a target
    /// set through `task_mut`, a custom reference): the solution is not finite.
    #[error("the error of task '{task}' is not finite or too large (norm {norm}): the solution is not finite")]
    NonFiniteTaskError { task: String, norm: f64 },
    /// A task of the stack reads a frame the model lacks (set through
    /// `task_mut`).
    #[error("task '{task}' reads frame {frame}, the model has {frames} frames")]
    UnknownFrame {
        task: String,
        frame: usize,
        frames: usize,
    },
    /// The reference set before the first step does not fit the stance
    /// captured at it (a walk `from_stance` whose step width, the left
    /// sole's y in the right sole's frame, is not positive): the stance is
    /// held from the next step on.
    #[error("the reference set before the first step does not fit the stance: {0}; the stance is held instead")]
    ReferenceRefused(crate::config::ConfigError),
    /// The stack breaks its shape rules (`at`: the task or the level): a
    /// task's fields changed through `task_mut` (a posture's joints or
    /// targets, a comfort posture of another length).
    #[error("{at}: {reason}")]
    InvalidStack { at: String, reason: String },
    /// The stack was built for another model than the controller's
    /// (swapped in through `stack_mut`): another tree (the links' names,
    /// parents, joint kinds and indices in q are compared, not the
    /// geometry, masses or limits), or the same URDF with other frames
    /// added (a stack built from the model given to `Controller::new`
    /// rather than from `Controller::model`, which has the configuration's
    /// `frames.extra`).
    #[error("the stack was built for another model ('{stack_model}', {stack_frames} frames) than the controller's ('{model}', {frames} frames): build it from the controller's model (Controller::model), which has the configuration's extra frames")]
    StackOfAnotherModel {
        stack_model: String,
        stack_frames: usize,
        model: String,
        frames: usize,
    },
}

/// Largest |q| a step accepts (rad or m): beyond it, sums of squares overflow.
pub const MAX_ABS_Q: f64 = 1e6;
/// Largest |force| a step accepts, N.
pub const MAX_ABS_FORCE: f64 = 1e6;
/// Largest |t| a step accepts, s.
pub const MAX_ABS_TIME: f64 = 1e9;

/// `error`, a non-finite solution, blamed on the first task whose error is
/// not finite or overflows its norm (`norms`, in stack order): the task's
/// target is the input at fault, not the joint the solution shows it in.
pub(crate) fn blame_task<'a>(
    error: StepError,
    tasks: impl Iterator<Item = &'a str>,
    norms: &[f64],
) -> StepError {
    if !matches!(error, StepError::NonFiniteSolution { .. }) {
        return error;
    }
    match tasks.zip(norms).find(|(_, n)| !n.is_finite()) {
        Some((task, &norm)) => StepError::NonFiniteTaskError {
            task: task.to_string(),
            norm,
        },
        None => error,
    }
}

/// Whether every entry is within ±`max` (so finite: NaN fails the
/// comparison); without an early exit, so that the loop vectorises.
fn within(x: &[f64], max: f64) -> bool {
    x.iter().fold(true, |ok, v| ok & (v.abs() <= max))
}

/// Refuses joint positions `input` (`q` or `measured`) that are not `model`'s:
/// the wrong length, a NaN, or a value beyond [`MAX_ABS_Q`].
pub(crate) fn check_configuration(
    model: &Model,
    input: &'static str,
    q: &[f64],
) -> Result<(), StepError> {
    let nq = model.nq();
    if q.len() == nq && within(q, MAX_ABS_Q) {
        return Ok(());
    }
    if q.len() != nq {
        return Err(StepError::ConfigurationLength {
            input,
            expected: nq,
            got: q.len(),
        });
    }
    if let Some(index) = q.iter().position(|x| !x.is_finite()) {
        return Err(StepError::NonFiniteJoint {
            input,
            index,
            joint: model.joint_names()[index].clone(),
        });
    }
    let index = q.iter().position(|x| x.abs() > MAX_ABS_Q).unwrap_or(0);
    Err(StepError::JointOutOfRange {
        input,
        index,
        joint: model.joint_names()[index].clone(),
        value: q[index],
    })
}

/// Refuses a step whose inputs would make no sense, before anything changes;
/// the forces come back as the eight channels the contact estimate reads.
pub(crate) fn check_inputs<'f>(
    model: &Model,
    q: &[f64],
    forces: &'f [f64],
    t: f64,
) -> Result<&'f [f64; 8], StepError> {
    let nq = model.nq();
    // Every input fine, the usual case, in one pass; otherwise the checks
    // below, in their order, name the first input refused.
    if let Ok(eight) = <&[f64; 8]>::try_from(forces) {
        let fine = q.len() == nq
            && within(q, MAX_ABS_Q)
            && within(eight, MAX_ABS_FORCE)
            && t.abs() <= MAX_ABS_TIME;
        if fine {
            return Ok(eight);
        }
    }
    check_configuration(model, "q", q)?;
    let forces: &[f64; 8] = forces
        .try_into()
        .map_err(|_| StepError::ForcesLength { got: forces.len() })?;
    if let Some(index) = forces.iter().position(|x| !x.is_finite()) {
        let foot = if index < 4 { "left" } else { "right" };
        return Err(StepError::NonFiniteForce {
            index,
            foot,
            channel: index % 4,
        });
    }
    if let Some(index) = forces.iter().position(|x| x.abs() > MAX_ABS_FORCE) {
        let foot = if index < 4 { "left" } else { "right" };
        return Err(StepError::ForceOutOfRange {
            index,
            foot,
            channel: index % 4,
            value: forces[index],
        });
    }
    if !t.is_finite() {
        return Err(StepError::NonFiniteTime { t });
    }
    if t.abs() > MAX_ABS_TIME {
        return Err(StepError::TimeOutOfRange { t });
    }
    Ok(forces)
}
