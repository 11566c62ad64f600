//! The active-set solver: the strict hierarchy (eq. 21-27) over the stack's
//! levels, with the joints whose solution leaves their [`Limits`] locked
//! there one at a time, so a clamp never silently breaks the hierarchy.
//!
//! Warm start: a joint held at its limit (locked, moving less than 1e-6 in
//! the period) starts the next period locked, since the locked joints rarely
//! change from one millisecond to the next; every `refresh` periods the set
//! starts empty again, which is when a joint the stack no longer pushes out
//! is released.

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
    /// Per joint: the bound it is locked at (-1 lower, 1 upper).
    side: Vec<i8>,
    /// The joints the hierarchy may move: controlled and not locked.
    free: Vec<bool>,
    /// The locked joints in order, and each joint's interval this step.
    locked_list: Vec<usize>,
    range: Vec<(f64, f64)>,
    dq_locked: Vec<f64>,
    dq: Vec<f64>,
    /// Periods between cold starts, and periods since the last one.
    refresh: u32,
    since_cold: u32,
}

/// Largest locked displacement per period (rad or m) that counts as holding
/// a joint: 1 mrad/s at 1 kHz, so a lock carried over moves a joint by
/// microradians at most before the next cold start releases it.
const HELD: f64 = 1e-6;

impl ActiveSet {
    /// `refresh`: periods between cold starts (1: every period, no warm start).
    pub fn new(controlled: Vec<bool>, damping: f64, rank_tolerance: f64, refresh: u32) -> Self {
        let nq = controlled.len();
        ActiveSet {
            hierarchy: Hierarchy::new(nq, damping, rank_tolerance),
            residual: vec![0.0; nq.max(MAX_TASK_DIM)],
            locked: vec![false; nq],
            side: vec![0; nq],
            free: controlled.clone(),
            locked_list: Vec::with_capacity(nq),
            range: vec![(0.0, 0.0); nq],
            dq_locked: vec![0.0; nq],
            dq: vec![0.0; nq],
            controlled,
            refresh: refresh.max(1),
            since_cold: 0,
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

    /// Each joint's interval for its command in the last solve ([`Limits::range`]).
    pub fn ranges(&self) -> &[(f64, f64)] {
        &self.range
    }

    /// Solves the levels at `q`. The joint the solution pushes furthest
    /// through its interval is locked at its bound and the stack solved again
    /// without it (at most [`LIMIT_PASSES`] times). Warm, the joints held in
    /// the last period start locked at the same bound.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn solve(
        &mut self,
        q: &[f64],
        levels: &LevelBuffers,
        limits: &Limits,
        tel: &mut Telemetry,
    ) {
        let nq = q.len();
        let cold = self.since_cold == 0;
        self.since_cold = (self.since_cold + 1) % self.refresh;
        // The intervals depend on q alone: once per step, for every pass.
        limits.ranges(q, &mut self.range);
        // The joints locked by the last solve: one held there (moved less
        // than `HELD`) starts locked at the same bound unless this is a cold
        // start, the others are free again. Every other joint is already
        // unlocked and free since the last solve, so the loop runs over the
        // locked joints only, kept in order.
        let mut kept = 0;
        for l in 0..self.locked_list.len() {
            let i = self.locked_list[l];
            let held = !cold && self.dq_locked[i].abs() <= HELD;
            if let (true, Some(&(lo, hi)), Some(&qi)) = (held, self.range.get(i), q.get(i)) {
                self.dq_locked[i] = (if self.side[i] < 0 { lo } else { hi }) - qi;
                self.locked_list[kept] = i;
                kept += 1;
            } else {
                self.locked[i] = false;
                self.dq_locked[i] = 0.0;
                self.free[i] = self.controlled[i];
            }
        }
        self.locked_list.truncate(kept);
        tel.resolutions = 0;
        for _ in 0..LIMIT_PASSES {
            tel.resolutions += 1;
            self.hierarchy.reset(&self.free);
            for k in 0..levels.count {
                let m = levels.rows[k];
                if levels.joint_space[k] {
                    self.residual[..m].copy_from_slice(&levels.errors[k][..m]);
                    self.hierarchy.push_joint_space(&self.residual[..m]);
                } else {
                    let j = levels.jacobians[k].view((0, 0), (m, nq));
                    for r in 0..m {
                        let moved: f64 = self
                            .locked_list
                            .iter()
                            .map(|&i| j[(r, i)] * self.dq_locked[i])
                            .sum();
                        self.residual[r] = levels.errors[k][r] - moved;
                    }
                    self.hierarchy.push(j, &self.residual[..m]);
                }
            }
            // Only the joint furthest beyond its bound is locked per pass: the
            // others' excess may be the first one's doing (an active-set step).
            // The free joints only: a locked one keeps its displacement, one
            // left out of the controller is never locked.
            let mut worst: Option<(usize, f64, f64)> = None;
            let (cols, solved) = self.hierarchy.free_displacement();
            for (&i, &dq) in cols.iter().zip(solved) {
                let (Some(&(lo, hi)), Some(&qi)) = (self.range.get(i), q.get(i)) else {
                    continue;
                };
                let want = qi + dq;
                let (below, above) = (lo - want, want - hi);
                // `max` (NaN-aware) only past a bound: it is above 0 just
                // when one of the two is.
                if below > 0.0 || above > 0.0 {
                    let excess = below.max(above);
                    if worst.is_none_or(|(_, w, _)| excess > w) {
                        worst = Some((i, excess, dq));
                    }
                }
            }
            let Some((i, _, dq)) = worst else {
                break;
            };
            self.locked[i] = true;
            self.free[i] = false;
            // The locked joints stay in order: the residuals sum over them so.
            let at = self.locked_list.partition_point(|&l| l < i);
            self.locked_list.insert(at, i);
            let (lo, hi) = self.range[i];
            self.side[i] = if q[i] + dq < lo { -1 } else { 1 };
            // max/min, not clamp: an empty interval must not panic.
            self.dq_locked[i] = (q[i] + dq).max(lo).min(hi) - q[i];
        }
        // The last pass's solution, the locked joints at their bounds.
        let solved = self.hierarchy.dq().as_slice();
        let n = solved.len().min(self.dq.len());
        self.dq[..n].copy_from_slice(&solved[..n]);
        for &i in &self.locked_list {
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

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;

    /// One joint-space level asking joint 0 to move by `push` every period,
    /// on the kinematic plant (q <- q + dq), for `steps` periods.
    fn run(solver: &mut ActiveSet, q: &mut f64, push: f64, steps: usize) -> Vec<(bool, usize)> {
        let model = Model::from_urdf_str(URDF).expect("model");
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/hoap3.toml"
        ))
        .expect("models/hoap3.toml");
        let cfg = ControllerConfig::from_toml_str(&text, "hoap3.toml").expect("valid");
        let limits = Limits::new(&model, &cfg);
        let mut levels = LevelBuffers::new(1);
        levels.count = 1;
        levels.rows[0] = 1;
        levels.joint_space[0] = true;
        levels.errors[0][0] = push;
        let mut tel = Telemetry::default();
        (0..steps)
            .map(|_| {
                solver.solve(&[*q], &levels, &limits, &mut tel);
                *q += solver.dq()[0];
                (solver.locked()[0], tel.resolutions)
            })
            .collect()
    }

    #[test]
    fn a_held_joint_starts_locked_and_is_released_at_the_next_cold_start() {
        let (mut warm, mut cold) = (
            ActiveSet::new(vec![true], 0.0, 1e-10, 10),
            ActiveSet::new(vec![true], 0.0, 1e-10, 1),
        );
        let (mut qw, mut qc) = (-0.99, -0.99);
        // Pushed down for 1 s: both end held on the lower bound (limit + margin).
        let w = run(&mut warm, &mut qw, -0.01, 1000);
        let c = run(&mut cold, &mut qc, -0.01, 1000);
        assert_eq!(qw, qc);
        assert!((qw - (-1.0 + 0.005)).abs() < 1e-9, "{qw}");
        // Held: cold solves twice every period, warm once but at each cold start.
        let tail = |r: &[(bool, usize)]| r[500..].iter().map(|x| x.1).sum::<usize>();
        assert_eq!(tail(&c), 2 * 500);
        assert_eq!(tail(&w), 500 + 50);
        assert!(w[500..].iter().all(|x| x.0) && c[500..].iter().all(|x| x.0));
        // Pulled up: cold releases at once, warm at its next cold start.
        let w = run(&mut warm, &mut qw, 0.001, 20);
        let c = run(&mut cold, &mut qc, 0.001, 20);
        assert!(!c[0].0);
        let held = w.iter().take_while(|x| x.0).count();
        assert!(held < 10, "released after {held} periods");
        assert!(!w[held].0 && w[held].1 == 1);
        assert!(w[held..].iter().all(|x| !x.0));
    }
}
