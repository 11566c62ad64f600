//! Command shaping: q + dq scaled to the speed bound and kept inside the
//! limits; the last safe command is replaced only by a finite one.

use crate::active_set::ActiveSet;
use crate::limit::Limits;
use crate::model::Model;
use crate::telemetry::Telemetry;
use crate::vectorised::vectorised;

use super::StepError;

/// The last safe command; a step builds the next one in place once the
/// solution is known finite.
#[derive(Debug, Clone)]
pub(crate) struct CommandShaper {
    command: Vec<f64>,
    has_command: bool,
}

impl CommandShaper {
    pub(crate) fn new(nq: usize) -> Self {
        CommandShaper {
            command: vec![0.0; nq],
            has_command: false,
        }
    }

    /// The last safe command (empty before the first one).
    pub(crate) fn command(&self) -> &[f64] {
        if self.has_command {
            &self.command
        } else {
            &[]
        }
    }

    /// q + dq (the solver's), the whole dq scaled to the speed bound, each
    /// joint clamped to its interval (the solver's [`Limits::range`] of this
    /// step); the joints it locked count as clamped.
    pub(crate) fn shape(
        &mut self,
        model: &Model,
        q: &[f64],
        solution: &ActiveSet,
        limits: &Limits,
        tel: &mut Telemetry,
    ) -> Result<&[f64], StepError> {
        let (dq, locked, ranges) = (solution.dq(), solution.locked(), solution.ranges());
        // Whole-slice tests without an early exit, so that they vectorise;
        // the first non-finite entry is looked for only when there is one.
        let finite = dq.iter().fold(true, |ok, x| ok & x.is_finite());
        if !finite {
            if let Some(index) = dq.iter().position(|x| !x.is_finite()) {
                return Err(StepError::NonFiniteSolution {
                    index,
                    joint: model.joint_names()[index].clone(),
                });
            }
        }
        let scale = limits.speed.scale(dq);
        let lower_upper = (model.lower_limits(), model.upper_limits());
        let command = &mut self.command;
        let (moved, outside) =
            vectorised(|| clamp_in_lanes(q, dq, scale, ranges, lower_upper, command));
        let clamped = scale < 1.0 || locked.iter().fold(false, |any, &l| any | l) || moved;
        let max_joint_step = largest_step(&self.command, q);
        self.has_command = true;
        tel.clamped = clamped;
        tel.q_outside_limits = outside;
        tel.max_joint_step = max_joint_step;
        Ok(&self.command)
    }
}

/// q + dq scaled, clamped to each joint's interval, into `command`; whether
/// a joint was clamped, and how many were measured outside their limits.
/// One pass without a branch, which the compiler runs in vector lanes.
#[inline(always)]
fn clamp_in_lanes(
    q: &[f64],
    dq: &[f64],
    scale: f64,
    ranges: &[(f64, f64)],
    (lower, upper): (&[f64], &[f64]),
    command: &mut [f64],
) -> (bool, usize) {
    let mut clamped = false;
    let mut outside = 0;
    // Every slice has nq entries (check_inputs checked q's length).
    let joints = q.iter().zip(dq).zip(ranges).zip(lower.iter().zip(upper));
    for ((((&qi, &dqi), &(lo, hi)), (&lower, &upper)), out) in joints.zip(command.iter_mut()) {
        let want = qi + dqi * scale;
        // lo <= hi, both inside the limits: Controller::new checked the ranges.
        let c = want.max(lo).min(hi);
        clamped |= c != want;
        outside += usize::from(!(lower..=upper).contains(&qi));
        *out = c;
    }
    (clamped, outside)
}

/// The largest |command - q|, in four running maxima: a maximum of
/// non-negative numbers is the same in any order.
fn largest_step(command: &[f64], q: &[f64]) -> f64 {
    let (c4, q4) = (command.chunks_exact(4), q.chunks_exact(4));
    let rest = c4.remainder().iter().zip(q4.remainder());
    let mut lanes = [0.0f64; 4];
    for (c, q) in c4.zip(q4) {
        for k in 0..4 {
            lanes[k] = lanes[k].max((c[k] - q[k]).abs());
        }
    }
    let mut largest = lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]));
    for (c, q) in rest {
        largest = largest.max((c - q).abs());
    }
    largest
}
