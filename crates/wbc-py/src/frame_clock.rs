//! `wbc.FrameClock`: when a fixed-rate output (3D messages, a viewer's
//! redraws) is due in simulated time, shared by the Python loop and the
//! compiled one so that both emit at the same instants.

use pyo3::prelude::*;

/// Frames at k / rate (a fixed rate, not one that drifts to the next control
/// step): due at the first time t with t + 1 ns at or past the next instant.
#[pyclass(name = "FrameClock", module = "wbc")]
#[derive(Debug, Clone)]
pub struct PyFrameClock {
    rate: f64,
    next: f64,
}

/// Slack on the comparison with simulated time, which sums 1 ms steps.
const SLACK: f64 = 1e-9;

impl PyFrameClock {
    /// Whether a frame is due at `t`; when it is, the clock moves past `t`.
    pub(crate) fn due(&mut self, t: f64) -> bool {
        if !t.is_finite() || t + SLACK < self.next {
            return false;
        }
        let period = 1.0 / self.rate;
        let mut next = self.next + period;
        if next <= t + SLACK {
            // More than one period behind (a late first call, or frames faster
            // than the steps): straight to the first instant past t, not one
            // period at a time (which would take t / period additions).
            let behind = ((t + SLACK - self.next) / period).floor() + 1.0;
            next = self.next + behind * period;
            if next <= t + SLACK {
                // A period too fine to advance at this time: one period past t.
                next = t + SLACK + period;
            }
        }
        self.next = next;
        true
    }
}

#[pymethods]
impl PyFrameClock {
    /// A clock of `rate` frames per simulated second, the first due at `next` [s].
    /// Raises `ValueError` unless the rate is in (0, 1e9] (the log's
    /// nanoseconds) and `next` is finite.
    #[new]
    #[pyo3(signature = (rate, next=0.0))]
    fn new(rate: f64, next: f64) -> PyResult<Self> {
        if !(rate.is_finite() && rate > 0.0 && rate <= 1e9 && next.is_finite()) {
            return Err(crate::errors::argument_error(format!(
                "a frame clock needs a rate in (0, 1e9] per s and a finite next time, got {rate} and {next}"
            )));
        }
        Ok(Self { rate, next })
    }

    /// Frames per simulated second.
    #[getter]
    fn rate(&self) -> f64 {
        self.rate
    }

    /// When the next frame is due [s].
    #[getter]
    fn next(&self) -> f64 {
        self.next
    }

    /// Whether a frame is due at `t` [s]; if so, the clock moves to the next
    /// instant past `t`. Raises `ValueError` for a time that is not finite.
    #[pyo3(name = "due")]
    fn py_due(&mut self, t: f64) -> PyResult<bool> {
        if !t.is_finite() {
            return Err(crate::errors::argument_error(format!(
                "t must be finite, got {t}"
            )));
        }
        Ok(self.due(t))
    }
}
