//! The step's time by stage, for `wbc bench-compare --stages`: where the
//! nanoseconds go, beside `benches/callgrind_step.sh`'s instructions (the
//! hierarchy's chains of square roots and divisions take more time per
//! instruction than the kinematics' independent products).
//!
//! Compiled in with the `stage-timing` feature only; without it every call
//! here is empty and the step carries no trace of it. With it, each stage
//! reads the processor's time-stamp counter on entry and exit (about 20 ns
//! a step in all) and adds to process-wide sums: time one controller at a
//! time.

#[cfg(feature = "stage-timing")]
use std::sync::atomic::{AtomicU64, Ordering};

/// A stage of the step, in the order it runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The inputs' checks (joints, forces, time).
    Checks,
    /// Forward kinematics of the links the step reads.
    Kinematics,
    /// The reference's samples (this period, the one before and after).
    Reference,
    /// The contact estimate from the force sensors.
    Contact,
    /// The balance loop: desired ZMPs, stabilizer, margins, the tasks' targets.
    Balance,
    /// Every task's error and Jacobian, level by level.
    Tasks,
    /// The active set: the stack solved within the joint limits (the
    /// hierarchy's own stages below included).
    Solve,
    /// The command's shaping within the joint and speed limits.
    Command,
    /// The telemetry's CoM and feet.
    Telemetry,
    /// Hierarchy: a level's free columns gathered into rows.
    Gather,
    /// Hierarchy: the residual and the rows projected off the earlier levels' directions.
    Projection,
    /// Hierarchy: the pivoted Gram-Schmidt of a level's projected rows.
    GramSchmidt,
    /// Hierarchy: a level's damped least squares and its displacement.
    DampedSolve,
    /// Hierarchy: the closing joint-space level.
    JointSpace,
}

impl Stage {
    /// Every stage, in order.
    pub const ALL: [Stage; 14] = [
        Stage::Checks,
        Stage::Kinematics,
        Stage::Reference,
        Stage::Contact,
        Stage::Balance,
        Stage::Tasks,
        Stage::Solve,
        Stage::Command,
        Stage::Telemetry,
        Stage::Gather,
        Stage::Projection,
        Stage::GramSchmidt,
        Stage::DampedSolve,
        Stage::JointSpace,
    ];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Checks => "input checks",
            Stage::Kinematics => "forward kinematics",
            Stage::Reference => "reference samples",
            Stage::Contact => "contact estimate",
            Stage::Balance => "balance (stabilizer, margins, targets)",
            Stage::Tasks => "tasks' errors and Jacobians",
            Stage::Solve => "active-set solve",
            Stage::Command => "command shaping",
            Stage::Telemetry => "telemetry",
            Stage::Gather => "hierarchy: gather",
            Stage::Projection => "hierarchy: projection",
            Stage::GramSchmidt => "hierarchy: Gram-Schmidt",
            Stage::DampedSolve => "hierarchy: damped solve",
            Stage::JointSpace => "hierarchy: joint-space level",
        }
    }

    /// Whether it runs inside [`Stage::Solve`] (its time is part of that one's).
    pub fn in_solve(self) -> bool {
        matches!(
            self,
            Stage::Gather
                | Stage::Projection
                | Stage::GramSchmidt
                | Stage::DampedSolve
                | Stage::JointSpace
        )
    }
}

#[cfg(feature = "stage-timing")]
static TICKS: [AtomicU64; Stage::ALL.len()] = [const { AtomicU64::new(0) }; Stage::ALL.len()];

/// Whether this build times its stages (the `stage-timing` feature).
pub const ENABLED: bool = cfg!(feature = "stage-timing");

/// The time-stamp counter now (0 without the feature).
#[inline(always)]
pub fn now() -> u64 {
    #[cfg(all(feature = "stage-timing", target_arch = "x86_64"))]
    {
        // SAFETY: RDTSC exists on every x86-64 processor.
        unsafe { core::arch::x86_64::_rdtsc() }
    }
    #[cfg(all(feature = "stage-timing", not(target_arch = "x86_64")))]
    {
        use std::sync::OnceLock;
        use std::time::Instant;
        static EPOCH: OnceLock<Instant> = OnceLock::new();
        EPOCH.get_or_init(Instant::now).elapsed().as_nanos() as u64
    }
    #[cfg(not(feature = "stage-timing"))]
    {
        0
    }
}

/// Adds the time since `since` to `stage`; returns now, the next stage's start.
#[inline(always)]
pub fn lap(stage: Stage, since: u64) -> u64 {
    #[cfg(feature = "stage-timing")]
    {
        let t = now();
        TICKS[stage as usize].fetch_add(t.wrapping_sub(since), Ordering::Relaxed);
        t
    }
    #[cfg(not(feature = "stage-timing"))]
    {
        let _ = (stage, since);
        0
    }
}

/// Each stage's counter ticks since the last [`clear`], in [`Stage::ALL`]'s order.
pub fn ticks() -> [u64; Stage::ALL.len()] {
    #[cfg(feature = "stage-timing")]
    {
        std::array::from_fn(|i| TICKS[i].load(Ordering::Relaxed))
    }
    #[cfg(not(feature = "stage-timing"))]
    {
        [0; Stage::ALL.len()]
    }
}

/// Sets every stage's sum back to zero.
pub fn clear() {
    #[cfg(feature = "stage-timing")]
    for t in &TICKS {
        t.store(0, Ordering::Relaxed);
    }
}

#[cfg(all(test, feature = "stage-timing"))]
mod tests {
    use super::*;

    #[test]
    fn a_lap_adds_the_time_since_its_start() {
        // Other tests may step controllers meanwhile: sums only grow.
        let before = ticks()[Stage::Command as usize];
        let t0 = now();
        let mut x = 0u64;
        for i in 0..10_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        std::hint::black_box(x);
        let t1 = lap(Stage::Command, t0);
        assert!(t1 > t0);
        assert!(ticks()[Stage::Command as usize] - before >= t1 - t0);
    }
}
