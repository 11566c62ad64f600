//! The active-set solver: the strict hierarchy (eq. 21-27) over the stack's
//! levels, with the joints whose solution leaves their [`Limits`] locked
//! there one at a time, so a clamp never silently breaks the hierarchy.

use crate::config::{ConfigError, ControllerConfig};
use crate::hierarchy::Hierarchy;
use crate::limit::Limits;
use crate::model::Model;
use crate::stack::LevelBuffers;
use crate::task::MAX_TASK_DIM;
use crate::telemetry::Telemetry;

/// Re-solves allowed per step when joints reach their limits: bounded time.
pub const LIMIT_PASSES: usize = 6;

/// The solver and its workspace; no allocation after [`ActiveSet::new`].
#[derive(Debug, Clone)]
pub struct ActiveSet {
    hierarchy: Hierarchy,
    /// Joints the configuration lets the stack move.
    controlled: Vec<bool>,
    /// Per level: the error with the locked joints' motion taken out.
    residual: Vec<f64>,
    /// Joints held at a limit this step, and their displacement.
    locked: Vec<bool>,
    free: Vec<bool>,
    dq_locked: Vec<f64>,
    dq: Vec<f64>,
}

impl ActiveSet {
    pub fn new(controlled: Vec<bool>, damping: f64, rank_tolerance: f64) -> Self {
        let nq = controlled.len();
        ActiveSet {
            hierarchy: Hierarchy::new(nq, damping, rank_tolerance),
            controlled,
            residual: vec![0.0; nq.max(MAX_TASK_DIM)],
            locked: vec![false; nq],
            free: vec![false; nq],
            dq_locked: vec![0.0; nq],
            dq: vec![0.0; nq],
        }
    }

    /// The displacement of the last solve.
    pub fn dq(&self) -> &[f64] {
        &self.dq
    }

    /// Joints held at a limit by the last solve.
    pub fn locked(&self) -> &[bool] {
        &self.locked
    }

    /// Solves the levels at `q`. The joint the solution pushes furthest
    /// through its interval is locked at its bound and the stack solved again
    /// without it (at most [`LIMIT_PASSES`] times).
    pub fn solve(
        &mut self,
        q: &[f64],
        levels: &LevelBuffers,
        limits: &Limits,
        tel: &mut Telemetry,
    ) {
        let nq = q.len();
        self.locked.fill(false);
        self.dq_locked.fill(0.0);
        tel.resolutions = 0;
        for _ in 0..LIMIT_PASSES {
            tel.resolutions += 1;
            for i in 0..nq {
                self.free[i] = self.controlled[i] && !self.locked[i];
            }
            self.hierarchy.reset(&self.free);
            for k in 0..levels.count {
                let m = levels.rows[k];
                if levels.joint_space[k] {
                    self.residual[..m].copy_from_slice(&levels.errors[k][..m]);
                    self.hierarchy.push_joint_space(&self.residual[..m]);
                } else {
                    let j = levels.jacobians[k].view((0, 0), (m, nq));
                    for r in 0..m {
                        let moved: f64 = (0..nq)
                            .filter(|&i| self.locked[i])
                            .map(|i| j[(r, i)] * self.dq_locked[i])
                            .sum();
                        self.residual[r] = levels.errors[k][r] - moved;
                    }
                    self.hierarchy.push(j, &self.residual[..m]);
                }
            }
            // Only the joint furthest beyond its bound is locked per pass: the
            // others' excess may be the first one's doing (an active-set step).
            let mut worst: Option<(usize, f64)> = None;
            let dq = self.hierarchy.dq();
            for i in 0..nq {
                if self.locked[i] {
                    self.dq[i] = self.dq_locked[i];
                    continue;
                }
                self.dq[i] = dq[i];
                let want = q[i] + dq[i];
                let (lo, hi) = limits.range(i, q[i]);
                let excess = (lo - want).max(want - hi);
                if self.controlled[i] && excess > 0.0 && worst.is_none_or(|(_, w)| excess > w) {
                    worst = Some((i, excess));
                }
            }
            let Some((i, _)) = worst else {
                break;
            };
            self.locked[i] = true;
            let (lo, hi) = limits.range(i, q[i]);
            // max/min, not clamp: an empty interval must not panic.
            self.dq_locked[i] = (q[i] + self.dq[i]).max(lo).min(hi) - q[i];
            self.dq[i] = self.dq_locked[i];
        }
    }
}

/// Joints the stack may move (`joints.controlled`, all when absent).
pub(crate) fn controlled_joints(
    model: &Model,
    config: &ControllerConfig,
) -> Result<Vec<bool>, ConfigError> {
    let Some(names) = &config.joints.controlled else {
        return Ok(vec![true; model.nq()]);
    };
    let mut mask = vec![false; model.nq()];
    for n in names {
        let j = model
            .joint_index(n)
            .ok_or_else(|| ConfigError::UnknownJoint {
                field: "joints.controlled".into(),
                joint: n.clone(),
                hint: model.joint_hint(n),
            })?;
        mask[j] = true;
    }
    Ok(mask)
}
