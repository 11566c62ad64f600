//! The speed bound: no joint moves more than `solver.max_joint_velocity * dt`
//! in one step.

use super::Limit;
use crate::config::ControllerConfig;

/// |q_cmd - q| <= `max_step` for every joint.
#[derive(Debug, Clone, Copy)]
pub struct SpeedBound {
    /// Largest displacement per step, rad (or m).
    pub max_step: f64,
}

impl SpeedBound {
    pub fn new(config: &ControllerConfig) -> Self {
        SpeedBound {
            max_step: config.solver.max_joint_velocity * config.dt,
        }
    }

    /// The factor that brings the largest entry of `dq` to the bound (1 when
    /// within it): the whole displacement is scaled, so its direction, and
    /// the priorities it meets, are kept.
    pub fn scale(&self, dq: &[f64]) -> f64 {
        // Four running maxima rather than one chain of them: a maximum of
        // magnitudes is the same in any order.
        let chunks = dq.chunks_exact(4);
        let rest = chunks
            .remainder()
            .iter()
            .fold(0.0f64, |a, x| a.max(x.abs()));
        let mut lanes = [0.0f64; 4];
        for c in chunks {
            for k in 0..4 {
                lanes[k] = lanes[k].max(c[k].abs());
            }
        }
        let largest = lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3])).max(rest);
        if largest > self.max_step {
            self.max_step / largest
        } else {
            1.0
        }
    }
}

impl Limit for SpeedBound {
    fn narrow(&self, _i: usize, q: f64, (lo, hi): (f64, f64)) -> (f64, f64) {
        (lo.max(q - self.max_step), hi.min(q + self.max_step))
    }
}
