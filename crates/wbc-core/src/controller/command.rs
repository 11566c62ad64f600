//! Command shaping: q + dq scaled to the speed bound and kept inside the
//! limits; the last safe command is replaced only by a finite one.

use crate::active_set::ActiveSet;
use crate::limit::Limits;
use crate::model::Model;
use crate::telemetry::Telemetry;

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
        let mut clamped = scale < 1.0 || locked.iter().fold(false, |any, &l| any | l);
        let mut max_joint_step: f64 = 0.0;
        let mut outside = 0;
        let limits = model.lower_limits().iter().zip(model.upper_limits());
        // Every slice has nq entries (check_inputs checked q's length).
        let joints = q.iter().zip(dq).zip(ranges).zip(limits);
        for ((((&qi, &dqi), &(lo, hi)), (&lower, &upper)), out) in
            joints.zip(self.command.iter_mut())
        {
            let want = qi + dqi * scale;
            // lo <= hi, both inside the limits: Controller::new checked the ranges.
            let c = want.max(lo).min(hi);
            clamped |= c != want;
            outside += usize::from(!(lower..=upper).contains(&qi));
            max_joint_step = max_joint_step.max((c - qi).abs());
            *out = c;
        }
        self.has_command = true;
        tel.clamped = clamped;
        tel.q_outside_limits = outside;
        tel.max_joint_step = max_joint_step;
        Ok(&self.command)
    }
}
