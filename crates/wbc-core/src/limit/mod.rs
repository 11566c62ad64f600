//! Limits: where each joint's command may go this step, beside the tasks
//! (as mink's `Limit` beside its `Task`). The active-set solver
//! (crate::active_set) locks a joint whose solution leaves its interval, and
//! the command shaping (crate::controller::command) clamps to it.

mod speed_bound;
mod velocity_damper;

pub use speed_bound::SpeedBound;
pub(crate) use velocity_damper::check_ranges;
pub use velocity_damper::VelocityDamper;

use crate::config::ControllerConfig;
use crate::model::Model;

/// A bound on each joint's command for one step.
pub trait Limit: Send + std::fmt::Debug {
    /// Narrows joint `i`'s interval `(lo, hi)` for its command, the limits
    /// before this one having given `interval`; `q` is the joint's position
    /// kept inside its range (a joint measured beyond it is taken from it).
    fn narrow(&self, i: usize, q: f64, interval: (f64, f64)) -> (f64, f64);
}

/// The controller's limits, applied in order: the speed bound, then the
/// velocity damper of the joint limits (which leaves a margin at the speed
/// the bound before it allows).
#[derive(Debug, Clone)]
pub struct Limits {
    lower: Vec<f64>,
    upper: Vec<f64>,
    pub speed: SpeedBound,
    pub damper: VelocityDamper,
}

impl Limits {
    pub fn new(model: &Model, config: &ControllerConfig) -> Self {
        Limits {
            lower: model.lower_limits().to_vec(),
            upper: model.upper_limits().to_vec(),
            speed: SpeedBound::new(config),
            damper: VelocityDamper::new(model, config),
        }
    }

    /// The interval of joint `i`'s command at `qi`: never empty, inside the limits.
    #[inline]
    pub fn range(&self, i: usize, qi: f64) -> (f64, f64) {
        let q = qi.max(self.lower[i]).min(self.upper[i]);
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        self.damper.narrow(i, q, self.speed.narrow(i, q, all))
    }

    /// [`Limits::range`] of every joint at `q`, into `out`.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn ranges(&self, q: &[f64], out: &mut [(f64, f64)]) {
        for (i, (r, &qi)) in out.iter_mut().zip(q).enumerate() {
            *r = self.range(i, qi);
        }
    }
}
