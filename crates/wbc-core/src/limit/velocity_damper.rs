//! The velocity damper of the joint limits (eq. 9 keeps joints away from
//! their limits softly; this bound makes it hard): a joint slows down before
//! a limit, plus a margin, instead of stopping on it.

use super::Limit;
use crate::config::{ConfigError, ControllerConfig};
use crate::model::Model;

/// Keeps each command `margin` inside the limits, approached geometrically.
#[derive(Debug, Clone)]
pub struct VelocityDamper {
    /// Per joint, the limits less the margin: `(lower + margin, upper - margin)`.
    inner: Vec<(f64, f64)>,
    /// Share of the distance to a limit a joint may cover in one step (dt / limit_time).
    damper: f64,
}

impl VelocityDamper {
    pub fn new(model: &Model, config: &ControllerConfig) -> Self {
        let s = &config.solver;
        let margin = s.limit_margin;
        VelocityDamper {
            inner: model
                .lower_limits()
                .iter()
                .zip(model.upper_limits())
                .map(|(&lo, &hi)| (lo + margin, hi - margin))
                .collect(),
            damper: (config.dt / s.limit_time).min(1.0),
        }
    }

    /// Each joint's limits less the margin, in joint order.
    pub(crate) fn inner(&self) -> &[(f64, f64)] {
        &self.inner
    }

    /// [`Limit::narrow`] between `(l, h)`, the joint's limits less the
    /// margin. Both sides of every choice are computed and one is selected,
    /// without a branch, so that a loop over the joints runs in vector lanes.
    #[inline(always)]
    pub(crate) fn narrow_inside(
        &self,
        (l, h): (f64, f64),
        q: f64,
        (lo0, hi0): (f64, f64),
    ) -> (f64, f64) {
        let d = self.damper;
        let lo = select(q <= l, l.min(hi0), (q - (q - l) * d).max(lo0));
        let hi = select(q >= h, h.max(lo0), (q + (h - q) * d).min(hi0));
        // Leaving the margin at the speed bound may outrun a slow damper.
        let hi = select(q < l, hi.max(lo), hi);
        let lo = select(q > h, lo.min(hi), lo);
        // A range narrower than twice the margin (Controller::new refuses it).
        let mid = 0.5 * (lo + hi);
        let empty = lo > hi;
        (select(empty, mid, lo), select(empty, mid, hi))
    }
}

/// `a` when `c`, else `b`.
#[inline(always)]
fn select(c: bool, a: f64, b: f64) -> f64 {
    if c {
        a
    } else {
        b
    }
}

impl Limit for VelocityDamper {
    /// Towards a limit (plus margin) the command covers at most `damper` of
    /// the distance left, so the joint's speed falls to zero smoothly; a joint
    /// within the margin leaves it as fast as `interval` (the speed bound)
    /// allows. The result is never empty.
    fn narrow(&self, i: usize, q: f64, interval: (f64, f64)) -> (f64, f64) {
        self.narrow_inside(self.inner[i], q, interval)
    }
}

/// Every movable joint's range must hold the margin on both sides, or the
/// command's interval would be empty.
pub(crate) fn check_ranges(model: &Model, config: &ControllerConfig) -> Result<(), ConfigError> {
    let margin = config.solver.limit_margin;
    let names = model.joint_names();
    for (i, (lo, hi)) in model
        .lower_limits()
        .iter()
        .zip(model.upper_limits())
        .enumerate()
    {
        // The model has no NaN limit (urdf.rs refuses them).
        if hi - lo <= 2.0 * margin {
            return Err(ConfigError::Invalid {
                field: "solver.limit_margin".into(),
                reason: format!(
                    "{margin} leaves no room in joint '{}', whose range [{lo}, {hi}] must be wider than twice the margin",
                    names[i]
                ),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::Limits;
    use crate::config::ControllerConfig;
    use crate::model::Model;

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
        let b = Limits::new(&model, &cfg);
        let limit = -1.0 + cfg.solver.limit_margin;
        let max_step = cfg.solver.max_joint_velocity * cfg.dt;
        let ratio = 1.0 - cfg.dt / cfg.solver.limit_time;
        let mut q = 0.5;
        let mut last_step = max_step;
        for _ in 0..2000 {
            let next = b.range(0, q).0;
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
        assert_eq!(b.range(0, -1.1).0, -1.0 + max_step);
        assert_eq!(b.range(0, 100.0).1, 1.0 - max_step);
        assert_eq!(b.range(0, 0.5).1, 0.5 + max_step);
        assert!(
            (b.range(0, 0.99).1 - (0.99 + (1.0 - cfg.solver.limit_margin - 0.99) * (1.0 - ratio)))
                .abs()
                < 1e-15
        );
    }

    #[test]
    fn the_interval_is_never_empty_and_never_leaves_the_limits() {
        let model = Model::from_urdf_str(URDF).expect("model");
        let mut cfg = config();
        for limit_time in [1e-4, 0.05, 10.0, 1e6] {
            cfg.solver.limit_time = limit_time;
            let b = Limits::new(&model, &cfg);
            for k in -3000..=3000 {
                let q = f64::from(k) * 1e-3;
                let (lo, hi) = b.range(0, q);
                assert!(-1.0 <= lo && lo <= hi && hi <= 1.0, "{q}: [{lo}, {hi}]");
            }
        }
    }
}
