//! The hard-timed loop: absolute release times on `CLOCK_MONOTONIC`, a sleep
//! until shortly before each release, then a spin to it.
//!
//! Step `k` is released at `start + k * period` and has its deadline one
//! period later. The schedule never drifts: a late step does not move the
//! later releases; it shows as wake-up jitter of the steps after it (which
//! then start at once) and as deadline misses.

use std::sync::atomic::{AtomicBool, Ordering};

use hdrhistogram::Histogram;

use crate::alloc;

/// The loop's timing.
#[derive(Debug, Clone, Copy)]
pub struct LoopConfig {
    /// The period, in ns (1 kHz: 1 000 000).
    pub period_ns: u64,
    /// How many steps to run (unless stopped).
    pub steps: u64,
    /// Sleep until this long before each release, then spin, in ns.
    pub spin_ns: u64,
}

/// What the loop measured.
pub struct LoopStats {
    /// Step latency: from the wake-up to the end of the step, in ns.
    pub step_ns: Histogram<u64>,
    /// Wake-up jitter: from the release time to the wake-up, in ns.
    pub wake_jitter_ns: Histogram<u64>,
    /// Latency: from the release time to the end of the step, in ns (what a
    /// deadline sees: the wake-up jitter plus the step).
    pub latency_ns: Histogram<u64>,
    /// Steps that ended after their deadline (release + period).
    pub deadline_misses: u64,
    /// Heap allocations counted inside the steps.
    pub allocations: u64,
    /// Steps run.
    pub steps: u64,
    /// Wall time from the first release to the end of the last step, in ns.
    pub elapsed_ns: u64,
}

/// Largest value the histograms hold (10 s); larger ones are clamped.
const HIST_MAX_NS: u64 = 10_000_000_000;

fn histogram() -> Histogram<u64> {
    // Three significant figures from 1 ns to 10 s; the counts array is
    // allocated here, once, and recording never resizes it.
    match Histogram::new_with_bounds(1, HIST_MAX_NS, 3) {
        Ok(h) => h,
        // The bounds are constants that hdrhistogram accepts.
        Err(_) => unreachable!("constant histogram bounds are valid"),
    }
}

/// `CLOCK_MONOTONIC`, in ns.
#[inline]
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec; CLOCK_MONOTONIC always
    // exists on Linux, so this cannot fail.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until the absolute `CLOCK_MONOTONIC` time `t_ns`, retrying on
/// signals.
fn sleep_until(t_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (t_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (t_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; the remaining-time pointer may be
        // null with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        if rc != libc::EINTR {
            return;
        }
    }
}

/// Longest single sleep: a stop request (Ctrl-C, SIGTERM) is seen within it
/// even when the period is long (`--rate 1e-9` slept 31 years, deaf to both).
const MAX_SLEEP_NS: u64 = 100_000_000;

/// Waits for the absolute time `release_ns`: sleeps until `spin_ns` before it,
/// in slices of at most [`MAX_SLEEP_NS`], then spins. Returns the wake-up time,
/// or `None` when `stop` was set meanwhile.
#[inline]
fn wait_for(release_ns: u64, spin_ns: u64, stop: &AtomicBool) -> Option<u64> {
    let now = now_ns();
    if now >= release_ns {
        return Some(now);
    }
    let wake = release_ns - spin_ns.min(release_ns - now);
    loop {
        let now = now_ns();
        if now >= wake {
            break;
        }
        sleep_until(wake.min(now + MAX_SLEEP_NS));
        if stop.load(Ordering::Relaxed) {
            return None;
        }
    }
    loop {
        let now = now_ns();
        if now >= release_ns {
            return Some(now);
        }
        std::hint::spin_loop();
    }
}

/// Runs `step(k, t)` at `t = k * period` for `config.steps` steps, or until
/// `stop` is set, timing each step. `after(k, t)` runs after each step,
/// outside its timing and its allocation count (telemetry hand-off).
pub fn run<S, A>(config: &LoopConfig, stop: &AtomicBool, mut step: S, mut after: A) -> LoopStats
where
    S: FnMut(u64, f64),
    A: FnMut(u64, f64),
{
    let mut step_ns = histogram();
    let mut wake_jitter_ns = histogram();
    let mut latency_ns = histogram();
    let mut deadline_misses = 0;
    let mut steps = 0;
    let period_s = config.period_ns as f64 * 1e-9;
    let alloc_before = alloc::count();

    // First release one period from now: room to fall asleep once.
    let start = now_ns() + config.period_ns;
    for k in 0..config.steps {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let release = start + k * config.period_ns;
        let deadline = release + config.period_ns;
        let Some(woke) = wait_for(release, config.spin_ns, stop) else {
            break;
        };
        let t = k as f64 * period_s;

        alloc::start_counting();
        step(k, t);
        alloc::stop_counting();
        let end = now_ns();

        step_ns.saturating_record((end - woke).max(1));
        wake_jitter_ns.saturating_record((woke - release).max(1));
        latency_ns.saturating_record((end - release).max(1));
        if end > deadline {
            deadline_misses += 1;
        }
        steps += 1;
        after(k, t);
    }
    LoopStats {
        step_ns,
        wake_jitter_ns,
        latency_ns,
        deadline_misses,
        allocations: alloc::count() - alloc_before,
        steps,
        elapsed_ns: now_ns().saturating_sub(start),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_every_step_on_schedule() {
        let config = LoopConfig {
            period_ns: 1_000_000,
            steps: 50,
            spin_ns: 50_000,
        };
        let stop = AtomicBool::new(false);
        let mut seen = Vec::with_capacity(50);
        let stats = run(&config, &stop, |k, t| seen.push((k, t)), |_, _| {});
        assert_eq!(stats.steps, 50);
        assert_eq!(seen.len(), 50);
        assert_eq!(seen[10], (10, 10.0 * 1e-3));
        assert_eq!(stats.step_ns.len(), 50);
        assert_eq!(stats.latency_ns.len(), 50);
        assert!(stats.latency_ns.max() >= stats.step_ns.min());
        // 50 periods of 1 ms: the loop cannot finish early.
        assert!(stats.elapsed_ns >= 49_000_000, "{}", stats.elapsed_ns);
        assert_eq!(stats.allocations, 0, "capacity was reserved");
    }

    #[test]
    fn a_stop_ends_a_long_period_within_a_sleep_slice() {
        // `wbc bench --rate 1e-9` waited 1e9 s for its first release, and Ctrl-C
        // or SIGTERM did not end it: sleep_until retries on EINTR.
        let config = LoopConfig {
            period_ns: 1_000_000_000_000_000_000,
            steps: 1,
            spin_ns: 50_000,
        };
        let stop = AtomicBool::new(false);
        let began = std::time::Instant::now();
        let stats = std::thread::scope(|s| {
            s.spawn(|| {
                std::thread::sleep(std::time::Duration::from_millis(50));
                stop.store(true, Ordering::Relaxed);
            });
            run(&config, &stop, |_, _| {}, |_, _| {})
        });
        assert_eq!(stats.steps, 0);
        assert!(began.elapsed() < std::time::Duration::from_secs(2));
    }

    #[test]
    fn counts_allocations_and_misses() {
        let config = LoopConfig {
            period_ns: 200_000,
            steps: 5,
            spin_ns: 50_000,
        };
        let stop = AtomicBool::new(false);
        let stats = run(
            &config,
            &stop,
            |_, _| {
                let v = std::hint::black_box(vec![0u8; 8]);
                drop(v);
                std::thread::sleep(std::time::Duration::from_micros(400));
            },
            |_, _| {},
        );
        assert_eq!(stats.allocations, 5);
        assert_eq!(stats.deadline_misses, 5);
    }

    #[test]
    fn stops_when_asked() {
        let config = LoopConfig {
            period_ns: 100_000,
            steps: 1_000_000,
            spin_ns: 50_000,
        };
        let stop = AtomicBool::new(false);
        let stats = run(
            &config,
            &stop,
            |k, _| {
                if k == 9 {
                    stop.store(true, Ordering::Relaxed);
                }
            },
            |_, _| {},
        );
        assert_eq!(stats.steps, 10);
    }
}
