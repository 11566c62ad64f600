//! The bench's figures, as JSON (`--json`) and as text.

use std::fmt;

use hdrhistogram::Histogram;
use serde::Serialize;

use super::floor::FloorReport;
use super::rt::RtReport;
use super::timed_loop::LoopStats;

/// Percentiles of a histogram, in ns.
#[derive(Debug, Clone, Copy, Serialize, PartialEq, Eq)]
pub struct Percentiles {
    pub p50: u64,
    pub p90: u64,
    pub p99: u64,
    pub p999: u64,
    pub max: u64,
}

impl Percentiles {
    pub fn of(h: &Histogram<u64>) -> Self {
        if h.is_empty() {
            return Self {
                p50: 0,
                p90: 0,
                p99: 0,
                p999: 0,
                max: 0,
            };
        }
        Self {
            p50: h.value_at_quantile(0.50),
            p90: h.value_at_quantile(0.90),
            p99: h.value_at_quantile(0.99),
            p999: h.value_at_quantile(0.999),
            max: h.max(),
        }
    }
}

/// Everything `wbc bench` reports.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub step_ns: Percentiles,
    pub wake_jitter_ns: Percentiles,
    /// Release to end of step: the wake-up jitter plus the step.
    pub latency_ns: Percentiles,
    pub deadline_misses: u64,
    pub allocations_per_step: f64,
    /// Heap allocations counted inside all the steps.
    pub allocations: u64,
    pub steps: u64,
    pub rate_hz: f64,
    pub duration_s: f64,
    /// What ran in the step.
    pub workload: String,
    /// Telemetry samples dropped because the log writer fell behind.
    pub telemetry_dropped: u64,
    pub realtime: RtReport,
    /// The same loop with an empty workload, run just after (absent with `--no-floor`).
    pub floor: Option<FloorReport>,
}

impl BenchReport {
    pub fn new(
        stats: &LoopStats,
        rate_hz: f64,
        workload: String,
        telemetry_dropped: u64,
        realtime: RtReport,
        floor: Option<&LoopStats>,
    ) -> Self {
        Self {
            step_ns: Percentiles::of(&stats.step_ns),
            wake_jitter_ns: Percentiles::of(&stats.wake_jitter_ns),
            latency_ns: Percentiles::of(&stats.latency_ns),
            deadline_misses: stats.deadline_misses,
            allocations_per_step: if stats.steps == 0 {
                0.0
            } else {
                stats.allocations as f64 / stats.steps as f64
            },
            allocations: stats.allocations,
            steps: stats.steps,
            rate_hz,
            duration_s: stats.elapsed_ns as f64 * 1e-9,
            workload,
            telemetry_dropped,
            realtime,
            floor: floor.map(|f| FloorReport::new(f, stats)),
        }
    }
}

/// One line of the table: a name and five figures in ns, printed in us.
fn row(f: &mut fmt::Formatter<'_>, name: &str, ns: [f64; 5]) -> fmt::Result {
    write!(f, "{name:<16}")?;
    for v in ns {
        write!(f, "{:>10.2}", v * 1e-3)?;
    }
    writeln!(f)
}

/// The misses the step added beyond the floor's, a signed difference of two
/// runs: where the empty loop missed more, the step added none.
fn misses_beyond(n: i64) -> String {
    match n {
        n if n > 0 => n.to_string(),
        0 => "none".to_string(),
        n => format!("none (the empty loop missed {} more)", n.unsigned_abs()),
    }
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} steps at {} Hz in {:.3} s, workload: {}",
            self.steps, self.rate_hz, self.duration_s, self.workload
        )?;
        writeln!(
            f,
            "{:<16}{:>10}{:>10}{:>10}{:>10}{:>10}",
            "[us]", "p50", "p90", "p99", "p99.9", "max"
        )?;
        let mut rows = vec![
            ("step", &self.step_ns),
            ("wake-up jitter", &self.wake_jitter_ns),
            ("latency", &self.latency_ns),
        ];
        if let Some(floor) = &self.floor {
            rows.push(("floor jitter", &floor.wake_jitter_ns));
            rows.push(("floor latency", &floor.latency_ns));
        }
        for (name, p) in rows {
            row(
                f,
                name,
                [p.p50, p.p90, p.p99, p.p999, p.max].map(|v| v as f64),
            )?;
        }
        if let Some(floor) = &self.floor {
            let e = &floor.latency_beyond_floor_ns;
            // Each percentile less the floor's: a signed difference of two
            // runs, negative where the floor's tail was the longer.
            row(
                f,
                "latency - floor",
                [e.p50, e.p90, e.p99, e.p999, e.max].map(|v| v as f64),
            )?;
            let beyond = misses_beyond(floor.misses_beyond_floor);
            writeln!(
                f,
                "deadline misses: {} (floor, empty loop of {} steps: {}; beyond the floor: {beyond})",
                self.deadline_misses, floor.steps, floor.deadline_misses
            )?;
        } else {
            writeln!(f, "deadline misses: {}", self.deadline_misses)?;
        }
        writeln!(
            f,
            "heap allocations per step: {}",
            self.allocations_per_step
        )?;
        if self.telemetry_dropped > 0 {
            writeln!(
                f,
                "telemetry samples dropped (log writer behind): {}",
                self.telemetry_dropped
            )?;
        }
        let rt = &self.realtime;
        write!(
            f,
            "real time: cpu {}, mlock {}, fifo {}",
            rt.cpu.map_or("not pinned".to_string(), |c| c.to_string()),
            if rt.mlock { "yes" } else { "no" },
            rt.fifo.map_or("no".to_string(), |p| p.to_string())
        )
    }
}

#[cfg(test)]
mod tests {
    use super::misses_beyond;

    #[test]
    fn misses_beyond_the_floor_read_as_counts() {
        assert_eq!(misses_beyond(137), "137");
        assert_eq!(misses_beyond(0), "none");
        assert_eq!(misses_beyond(-22), "none (the empty loop missed 22 more)");
        assert_eq!(
            misses_beyond(i64::MIN),
            "none (the empty loop missed 9223372036854775808 more)"
        );
    }
}
