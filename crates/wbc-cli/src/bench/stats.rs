//! The bench's figures, as JSON (`--json`) and as text.

use std::fmt;

use hdrhistogram::Histogram;
use serde::Serialize;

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
}

impl BenchReport {
    pub fn new(
        stats: &LoopStats,
        rate_hz: f64,
        workload: String,
        telemetry_dropped: u64,
        realtime: RtReport,
    ) -> Self {
        Self {
            step_ns: Percentiles::of(&stats.step_ns),
            wake_jitter_ns: Percentiles::of(&stats.wake_jitter_ns),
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
        }
    }
}

fn us(ns: u64) -> f64 {
    ns as f64 * 1e-3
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
        for (name, p) in [
            ("step", &self.step_ns),
            ("wake-up jitter", &self.wake_jitter_ns),
        ] {
            writeln!(
                f,
                "{:<16}{:>10.2}{:>10.2}{:>10.2}{:>10.2}{:>10.2}",
                name,
                us(p.p50),
                us(p.p90),
                us(p.p99),
                us(p.p999),
                us(p.max)
            )?;
        }
        writeln!(f, "deadline misses: {}", self.deadline_misses)?;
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
