//! Foot damping: each foot yields, like a compliant ankle, when its centre of
//! pressure reaches the edge of its pads, so a stiff foot that lands on an
//! edge of uneven or sloped ground settles flat on it (after the foot damping
//! of Kajita et al. 2010, the paper's ref. 5, in the centre-of-pressure form
//! of Caron et al. 2019's ankle admittance).
//!
//! Per foot, with `d` the centre of pressure's excess beyond the pad
//! rectangle shrunk by `edge_margin` and `theta` the foot's compliance
//! rotation (roll, pitch) in its sole frame:
//! `theta' = admittance (d_y, -d_x) - theta / return_time`. `(d_y, -d_x)` is
//! the direction of the ground's moment about the shrunk rectangle, so the
//! foot turns the way a free ankle would, and as fast on a light touchdown as
//! under the whole weight; the return term makes a foot held on a slope rest
//! with its centre of pressure `theta / (return_time admittance)` past the
//! band's inner edge, and a lifted foot come back.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::ParamError;

/// Parameters of the foot damping.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct FootDampingParams {
    /// Whether the feet yield at all.
    pub enabled: bool,
    /// Rotation rate per metre of centre-of-pressure excess (rad / (s m)).
    pub admittance: f64,
    /// Time constant (s) with which a foot returns to its nominal orientation.
    pub return_time: f64,
    /// Depth (m) of the band along the pads' edges that drives the yield:
    /// a centre of pressure further inside leaves the foot as it is.
    pub edge_margin: f64,
    /// Largest compliance rotation per axis (rad).
    pub max_angle: f64,
    /// Load (N) from which a foot yields; the stabilizer's `min_force` when
    /// absent.
    pub min_force: Option<f64>,
}

impl Default for FootDampingParams {
    fn default() -> Self {
        Self {
            enabled: false,
            admittance: 100.0,
            return_time: 0.5,
            edge_margin: 0.005,
            max_angle: 0.2,
            min_force: None,
        }
    }
}

impl FootDampingParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.admittance) {
            return Err(ParamError::new("admittance", "must be finite and > 0"));
        }
        if !positive(self.return_time) {
            return Err(ParamError::new("return_time", "must be finite and > 0"));
        }
        if !(self.edge_margin.is_finite() && self.edge_margin >= 0.0) {
            return Err(ParamError::new("edge_margin", "must be finite and >= 0"));
        }
        if !(self.max_angle.is_finite() && (0.0..=0.5).contains(&self.max_angle)) {
            return Err(ParamError::new("max_angle", "must be in [0, 0.5] rad"));
        }
        if let Some(f) = self.min_force {
            if !(f.is_finite() && f > 0.0) {
                return Err(ParamError::new("min_force", "must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// What one foot's sensors say this period, in that foot's sensor frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootLoad {
    /// Measured centre of pressure (m).
    pub cop: Vector2<f64>,
    /// Whether the foot counts as loaded.
    pub loaded: bool,
    /// Lower and upper corners of the pad rectangle (m).
    pub pads: (Vector2<f64>, Vector2<f64>),
}

/// Excess of `p` beyond the rectangle `[lo + m, hi - m]` (zero inside).
fn edge_excess(p: Vector2<f64>, lo: Vector2<f64>, hi: Vector2<f64>, m: f64) -> Vector2<f64> {
    let inner_lo = (lo + Vector2::repeat(m)).inf(&((lo + hi) * 0.5));
    let inner_hi = (hi - Vector2::repeat(m)).sup(&((lo + hi) * 0.5));
    p - p.sup(&inner_lo).inf(&inner_hi)
}

/// State of the two feet's compliance rotations.
#[derive(Clone, Debug, Default)]
pub struct FootDamping {
    params: FootDampingParams,
    /// Roll and pitch of the left, then the right foot (rad).
    angles: [Vector2<f64>; 2],
}

impl FootDamping {
    /// Both feet at their nominal orientation.
    pub fn new(params: FootDampingParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params,
            angles: [Vector2::zeros(); 2],
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &FootDampingParams {
        &self.params
    }

    /// Roll and pitch (rad) of the left (0) and right (1) foot's compliance.
    pub fn angles(&self) -> [Vector2<f64>; 2] {
        self.angles
    }

    /// Back to nominal.
    pub fn reset(&mut self) {
        self.angles = [Vector2::zeros(); 2];
    }

    /// One period; `active` false (stabilizer off, or disabled) returns both
    /// feet to nominal. Non-finite readings leave a foot as it is.
    pub fn update(&mut self, loads: [FootLoad; 2], active: bool, dt: f64) -> [Vector2<f64>; 2] {
        if !(dt.is_finite() && dt > 0.0) {
            return self.angles;
        }
        let p = &self.params;
        for (theta, load) in self.angles.iter_mut().zip(loads.iter()) {
            let leak = -*theta * (dt / p.return_time).min(1.0);
            let drive = if active && p.enabled && load.loaded {
                let d = edge_excess(load.cop, load.pads.0, load.pads.1, p.edge_margin);
                Vector2::new(d.y, -d.x) * (p.admittance * dt)
            } else {
                Vector2::zeros()
            };
            let next = (*theta + drive + leak).map(|a| a.clamp(-p.max_angle, p.max_angle));
            if next.iter().all(|a| a.is_finite()) {
                *theta = next;
            }
        }
        self.angles
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pads() -> (Vector2<f64>, Vector2<f64>) {
        (Vector2::new(-0.0275, -0.0285), Vector2::new(0.0555, 0.0185))
    }

    fn load(x: f64, y: f64, force: f64) -> FootLoad {
        FootLoad {
            cop: Vector2::new(x, y),
            loaded: force >= 5.0,
            pads: pads(),
        }
    }

    fn damping() -> FootDamping {
        FootDamping::new(FootDampingParams {
            enabled: true,
            ..FootDampingParams::default()
        })
        .expect("valid")
    }

    #[test]
    fn a_toe_loaded_foot_turns_toe_up_and_a_left_edge_rolls_it_left_up() {
        let mut fd = damping();
        // Left foot on its toe band (x 1 mm past 0.0505), right foot on its left edge.
        let a = fd.update(
            [load(0.0515, 0.0, 40.0), load(0.0, 0.0175, 40.0)],
            true,
            1e-3,
        );
        // Pitch < 0 lifts the toe (rotation about +y sends +x down for > 0).
        assert!((a[0].y - (-0.001 * 100.0 * 1e-3)).abs() < 1e-12, "{}", a[0]);
        assert_eq!(a[0].x, 0.0);
        // CoP 4 mm past the inner band's left edge (0.0135): roll > 0 lifts the +y edge.
        assert!((a[1].x - 0.004 * 100.0 * 1e-3).abs() < 1e-12, "{}", a[1]);
        assert_eq!(a[1].y, 0.0);
    }

    #[test]
    fn inside_the_band_nothing_moves_and_unloaded_feet_return() {
        let mut fd = damping();
        for _ in 0..500 {
            fd.update([load(0.06, 0.0, 40.0), load(0.01, -0.01, 40.0)], true, 1e-3);
        }
        let [l, r] = fd.angles();
        assert!(l.y < -0.01 && r == Vector2::zeros());
        // Unloaded: back with the return time constant (e^-1 after 0.5 s, to 1 %).
        for _ in 0..500 {
            fd.update([load(0.06, 0.0, 1.0), load(0.01, -0.01, 40.0)], true, 1e-3);
        }
        let back = fd.angles()[0].y / l.y;
        assert!((back - (-1.0f64).exp()).abs() < 0.01, "{back}");
    }

    #[test]
    fn a_held_edge_load_settles_where_the_return_balances_it() {
        let mut fd = damping();
        // 2 mm past the toe band: theta = -0.002 m * 100 /(s m) * 0.5 s = -0.1 rad.
        for _ in 0..10_000 {
            fd.update([load(0.0525, 0.0, 40.0), load(0.0, 0.0, 40.0)], true, 1e-3);
        }
        assert!((fd.angles()[0].y + 0.1).abs() < 1e-3, "{}", fd.angles()[0]);
    }

    #[test]
    fn clamped_and_off_when_inactive() {
        let mut fd = damping();
        for _ in 0..20_000 {
            fd.update([load(0.1, 0.0, 80.0), load(0.0, 0.0, 0.0)], true, 1e-3);
        }
        assert_eq!(fd.angles()[0].y, -0.2);
        for _ in 0..10_000 {
            fd.update([load(0.1, 0.0, 80.0), load(0.0, 0.0, 0.0)], false, 1e-3);
        }
        assert!(fd.angles()[0].y.abs() < 1e-6);
        assert!(FootDamping::new(FootDampingParams {
            admittance: 0.0,
            ..FootDampingParams::default()
        })
        .is_err());
    }
}
