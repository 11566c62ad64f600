//! Where each joint's command may go this step: inside the limits, with a
//! velocity damper so a joint slows down before a limit instead of stopping on it.

use crate::config::ControllerConfig;
use crate::model::Model;

/// Bounds of the joint commands for one step.
pub(crate) struct Bounds<'a> {
    lower: &'a [f64],
    upper: &'a [f64],
    margin: f64,
    max_step: f64,
    /// Share of the distance to a limit a joint may cover in one step (dt / limit_time).
    damper: f64,
}

impl<'a> Bounds<'a> {
    pub(crate) fn new(model: &'a Model, config: &ControllerConfig) -> Self {
        let s = &config.solver;
        Bounds {
            lower: model.lower_limits(),
            upper: model.upper_limits(),
            margin: s.limit_margin,
            max_step: s.max_joint_velocity * config.dt,
            damper: (config.dt / s.limit_time).min(1.0),
        }
    }

    /// The interval of joint `i`'s command at `qi`, never empty and inside the
    /// limits. Towards a limit (plus margin) it covers at most `damper` of the
    /// distance left, so the joint's speed falls to zero smoothly; a joint within
    /// the margin leaves it at the speed bound; one measured beyond its limits
    /// is taken from the limit.
    pub(crate) fn range(&self, i: usize, qi: f64) -> (f64, f64) {
        let (lower, upper) = (self.lower[i], self.upper[i]);
        let (l, h) = (lower + self.margin, upper - self.margin);
        let q = qi.max(lower).min(upper);
        let mut lo = if q <= l {
            l.min(q + self.max_step)
        } else {
            q - ((q - l) * self.damper).min(self.max_step)
        };
        let mut hi = if q >= h {
            h.max(q - self.max_step)
        } else {
            q + ((h - q) * self.damper).min(self.max_step)
        };
        // Leaving the margin at the speed bound may outrun a slow damper.
        if q < l {
            hi = hi.max(lo);
        }
        if q > h {
            lo = lo.min(hi);
        }
        if lo > hi {
            // A range narrower than twice the margin (Controller::new refuses it).
            let mid = 0.5 * (lo + hi);
            return (mid, mid);
        }
        (lo, hi)
    }

    /// Lowest command for joint `i` at `qi` (see [`Bounds::range`]).
    pub(crate) fn lo(&self, i: usize, qi: f64) -> f64 {
        self.range(i, qi).0
    }

    /// Highest command for joint `i` at `qi` (see [`Bounds::range`]).
    pub(crate) fn hi(&self, i: usize, qi: f64) -> f64 {
        self.range(i, qi).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="r"><link name="a"/><link name="b"/>
        <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="1" velocity="1"/></joint></robot>"#;

    fn config() -> ControllerConfig {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/hoap3.toml"
        ))
        .expect("models/hoap3.toml");
        ControllerConfig::from_toml_str(&text, "hoap3.toml").expect("valid")
    }

    #[test]
    fn a_joint_slows_down_before_its_limit() {
        let model = Model::from_urdf_str(URDF).expect("model");
        let cfg = config();
        let b = Bounds::new(&model, &cfg);
        let limit = -1.0 + cfg.solver.limit_margin;
        let max_step = cfg.solver.max_joint_velocity * cfg.dt;
        let ratio = 1.0 - cfg.dt / cfg.solver.limit_time;
        let mut q = 0.5;
        let mut last_step = max_step;
        for _ in 0..2000 {
            let next = b.lo(0, q);
            let step = q - next;
            assert!(next >= limit && step <= max_step + 1e-15);
            // Far away: the speed bound; close: a geometric approach, never a sudden stop.
            if step < max_step - 1e-12 {
                assert!((step - (q - limit) * (1.0 - ratio)).abs() < 1e-15);
                assert!(
                    step >= last_step * ratio - 1e-15,
                    "{step} after {last_step}"
                );
            }
            last_step = step;
            q = next;
        }
        assert!(q - limit < 1e-6);
        // Beyond the limits: from the limit, at the speed bound; upper side mirrored.
        assert_eq!(b.lo(0, -1.1), -1.0 + max_step);
        assert_eq!(b.hi(0, 100.0), 1.0 - max_step);
        assert_eq!(b.hi(0, 0.5), 0.5 + max_step);
        assert!(
            (b.hi(0, 0.99) - (0.99 + (1.0 - cfg.solver.limit_margin - 0.99) * (1.0 - ratio))).abs()
                < 1e-15
        );
    }

    #[test]
    fn the_interval_is_never_empty_and_never_leaves_the_limits() {
        let model = Model::from_urdf_str(URDF).expect("model");
        let mut cfg = config();
        for limit_time in [1e-4, 0.05, 10.0, 1e6] {
            cfg.solver.limit_time = limit_time;
            let b = Bounds::new(&model, &cfg);
            for k in -3000..=3000 {
                let q = f64::from(k) * 1e-3;
                let (lo, hi) = b.range(0, q);
                assert!(-1.0 <= lo && lo <= hi && hi <= 1.0, "{q}: [{lo}, {hi}]");
            }
        }
    }
}
