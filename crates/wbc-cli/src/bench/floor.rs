//! The machine's own floor: the same hard-timed loop with an empty workload,
//! run in the same conditions, so that misses and latency are split between
//! the machine (wake-up jitter of the VM and the kernel) and the step.

use serde::Serialize;

use super::stats::Percentiles;
use super::timed_loop::LoopStats;

/// Percentile by percentile, the workload's latency minus the floor's, ns.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub struct Excess {
    pub p50: i64,
    pub p90: i64,
    pub p99: i64,
    pub p999: i64,
    pub max: i64,
}

impl Excess {
    fn between(workload: &Percentiles, floor: &Percentiles) -> Self {
        let d = |a: u64, b: u64| a as i64 - b as i64;
        Excess {
            p50: d(workload.p50, floor.p50),
            p90: d(workload.p90, floor.p90),
            p99: d(workload.p99, floor.p99),
            p999: d(workload.p999, floor.p999),
            max: d(workload.max, floor.max),
        }
    }
}

/// The empty loop's figures and what the workload adds beyond them.
#[derive(Debug, Clone, Serialize)]
pub struct FloorReport {
    pub steps: u64,
    pub wake_jitter_ns: Percentiles,
    /// Release to end of the (empty) step.
    pub latency_ns: Percentiles,
    pub deadline_misses: u64,
    /// Workload latency minus floor latency, per percentile.
    pub latency_beyond_floor_ns: Excess,
    /// Workload misses minus floor misses (negative: the floor missed more).
    pub misses_beyond_floor: i64,
}

impl FloorReport {
    pub fn new(floor: &LoopStats, workload: &LoopStats) -> Self {
        let latency = Percentiles::of(&floor.latency_ns);
        FloorReport {
            steps: floor.steps,
            wake_jitter_ns: Percentiles::of(&floor.wake_jitter_ns),
            latency_ns: latency,
            deadline_misses: floor.deadline_misses,
            latency_beyond_floor_ns: Excess::between(
                &Percentiles::of(&workload.latency_ns),
                &latency,
            ),
            misses_beyond_floor: workload.deadline_misses as i64 - floor.deadline_misses as i64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excess_is_signed_per_percentile() {
        let w = Percentiles {
            p50: 10,
            p90: 20,
            p99: 30,
            p999: 40,
            max: 50,
        };
        let f = Percentiles {
            p50: 4,
            p90: 25,
            p99: 30,
            p999: 1,
            max: 60,
        };
        let e = Excess::between(&w, &f);
        assert_eq!((e.p50, e.p90, e.p99, e.p999, e.max), (6, -5, 0, 39, -10));
    }
}
