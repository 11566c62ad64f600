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
use crate::vectorised::vectorised;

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
        self.range_of(i, self.lower[i], self.upper[i], self.damper.inner()[i], qi)
    }

    /// [`Limits::range`] given joint `i`'s limits and its limits less the margin.
    #[inline(always)]
    fn range_of(&self, i: usize, lower: f64, upper: f64, inner: (f64, f64), qi: f64) -> (f64, f64) {
        let q = qi.max(lower).min(upper);
        let all = (f64::NEG_INFINITY, f64::INFINITY);
        self.damper
            .narrow_inside(inner, q, self.speed.narrow(i, q, all))
    }

    /// [`Limits::range`] of every joint at `q`, into `out`: one zipped pass
    /// without a branch, which the compiler runs in vector lanes.
    ///
    /// # Panics
    ///
    /// When `q`, `out` and the limits (the damper's among them) are not all
    /// of one length, rather than leave intervals unwritten.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn ranges(&self, q: &[f64], out: &mut [(f64, f64)]) {
        let n = self.lower.len();
        assert!(
            q.len() == n && out.len() == n && self.damper.inner().len() == n,
            "Limits::ranges: q has {}, out {} and the damper {} entries, the limits {n}",
            q.len(),
            out.len(),
            self.damper.inner().len()
        );
        vectorised(|| self.ranges_in_lanes(q, out))
    }

    /// The body of [`Limits::ranges`].
    #[inline(always)]
    fn ranges_in_lanes(&self, q: &[f64], out: &mut [(f64, f64)]) {
        let limits = self.lower.iter().zip(&self.upper).zip(self.damper.inner());
        for (i, ((r, &qi), ((&lower, &upper), &inner))) in
            out.iter_mut().zip(q).zip(limits).enumerate()
        {
            *r = self.range_of(i, lower, upper, inner, qi);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Limits;
    use crate::testing::hoap3;

    /// The joints' intervals in one pass (in AVX lanes on a CPU with it) are
    /// each joint's [`Limits::range`], bit for bit: at the limits, at the
    /// limits less the margin, beyond them, at both zeros, in between.
    #[test]
    fn the_pass_over_all_joints_gives_each_joints_interval() {
        let (model, mut cfg) = hoap3();
        let margin = cfg.solver.limit_margin;
        let nq = model.nq();
        let mut seed = 3u64;
        let mut next = || crate::testing::unit_draw(&mut seed);
        for limit_time in [1e-4, 0.05, 1e6] {
            cfg.solver.limit_time = limit_time;
            let limits = Limits::new(&model, &cfg);
            let mut out = vec![(0.0, 0.0); nq];
            for trial in 0..400 {
                let q: Vec<f64> = (0..nq)
                    .map(|i| {
                        let (lo, hi) = (model.lower_limits()[i], model.upper_limits()[i]);
                        let u = next();
                        match (trial + i) % 9 {
                            0 => lo,
                            1 => hi,
                            2 => lo + margin,
                            3 => hi - margin,
                            4 => 0.0,
                            5 => -0.0,
                            6 => lo - u,
                            7 => hi + u,
                            _ => lo + (hi - lo) * u,
                        }
                    })
                    .collect();
                limits.ranges(&q, &mut out);
                for (i, (&(lo, hi), &qi)) in out.iter().zip(&q).enumerate() {
                    let (l, h) = limits.range(i, qi);
                    assert_eq!(
                        (lo.to_bits(), hi.to_bits()),
                        (l.to_bits(), h.to_bits()),
                        "joint {i} at {qi}"
                    );
                }
            }
        }
    }

    /// A pass with fewer or more joints than the limits stops with a message
    /// naming the lengths, rather than leave intervals unwritten.
    #[test]
    #[should_panic(expected = "q has 27, out 27 and the damper 26 entries, the limits 26")]
    fn a_pass_of_another_length_is_refused() {
        let (model, cfg) = hoap3();
        let limits = Limits::new(&model, &cfg);
        let mut out = vec![(0.0, 0.0); 27];
        limits.ranges(&[0.0; 27], &mut out);
    }
}
