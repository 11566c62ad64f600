//! Foot force difference control (Kajita et al., IROS 2010, "Biped walking
//! stabilization based on linear inverted pendulum tracking"):
//! the left foot's height relative to the right yields so that the measured
//! split of the weight between the feet follows the planned one, so a foot
//! that meets the ground early (the support sole sinks into it, the support
//! leg yields) does not lift the robot off its other foot.
//!
//! With `f_l`, `f_r` the measured normal forces and `a` the left foot's
//! planned share of their sum, `e = (f_l - f_r) - (2 a - 1)(f_l + f_r)` and
//! the left foot's height offset `z` in the right sole frame follows
//! `z' = gain e - z / return_time`, bounded by `max_offset`: a left foot
//! loaded more than planned rises (and the right one, relatively, comes
//! down). The law acts only while both feet are in contact (each carrying
//! the stabilizer's `min_force`); with one lifted the offset is held.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::ParamError;

/// Parameters of the foot force difference control.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct ForceDifferenceParams {
    /// Whether the feet's relative height yields at all.
    pub enabled: bool,
    /// Height rate per newton of force-difference error (m / (N s)).
    pub gain: f64,
    /// Time constant (s) with which the offset returns to zero while both
    /// feet are in contact.
    pub return_time: f64,
    /// Largest offset (m).
    pub max_offset: f64,
}

impl Default for ForceDifferenceParams {
    fn default() -> Self {
        Self {
            enabled: false,
            gain: 0.001,
            return_time: 0.5,
            max_offset: 0.002,
        }
    }
}

impl ForceDifferenceParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.gain) {
            return Err(ParamError::new("gain", "must be finite and > 0"));
        }
        if !positive(self.return_time) {
            return Err(ParamError::new("return_time", "must be finite and > 0"));
        }
        if !(self.max_offset.is_finite() && (0.0..=0.05).contains(&self.max_offset)) {
            return Err(ParamError::new("max_offset", "must be in [0, 0.05] m"));
        }
        Ok(())
    }
}

/// The left foot's planned share of the weight: where the planned ZMP `zmp`
/// lies between the sole centres (`left_centre`, the right one at the
/// origin), all in the right sole frame, 0 at the right sole centre and 1 at
/// the left one, clamped to [0, 1].
pub fn planned_left_share(zmp: Vector2<f64>, left_centre: Vector2<f64>) -> f64 {
    let d2 = left_centre.norm_squared();
    let a = zmp.dot(&left_centre) / d2;
    if d2 > 0.0 && a.is_finite() {
        a.clamp(0.0, 1.0)
    } else {
        0.5
    }
}

/// State of the feet's relative height offset.
#[derive(Clone, Debug, Default)]
pub struct ForceDifference {
    params: ForceDifferenceParams,
    offset: f64,
}

impl ForceDifference {
    /// No offset.
    pub fn new(params: ForceDifferenceParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params,
            offset: 0.0,
        })
    }

    /// The left foot's height offset above the right one (m).
    pub fn offset(&self) -> f64 {
        self.offset
    }

    /// Back to zero.
    pub fn reset(&mut self) {
        self.offset = 0.0;
    }

    /// One period with the measured normal forces, whether each foot is in
    /// contact (`[left, right]`) and the left foot's planned share
    /// `left_share`; `active` false returns the offset to zero. The law acts
    /// only while both feet are in contact: with one lifted nothing measures
    /// the ground under it, so the offset is held, drive and return alike.
    /// Non-finite inputs leave the offset as it is.
    pub fn update(
        &mut self,
        forces: [f64; 2],
        contact: [bool; 2],
        left_share: f64,
        active: bool,
        dt: f64,
    ) -> f64 {
        let p = &self.params;
        if !(dt.is_finite() && dt > 0.0) {
            return self.offset;
        }
        let next = if !(active && p.enabled) {
            self.offset * (1.0 - (dt / p.return_time).min(1.0))
        } else if contact == [true, true] {
            let [fl, fr] = forces;
            if !(fl.is_finite() && fr.is_finite() && left_share.is_finite()) {
                return self.offset;
            }
            let e = (fl - fr) - (2.0 * left_share - 1.0) * (fl + fr);
            let leak = self.offset * (dt / p.return_time).min(1.0);
            self.offset + p.gain * e * dt - leak
        } else {
            self.offset
        };
        let next = next.clamp(-p.max_offset, p.max_offset);
        if next.is_finite() {
            self.offset = next;
        }
        self.offset
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BOTH: [bool; 2] = [true, true];

    fn control() -> ForceDifference {
        ForceDifference::new(ForceDifferenceParams {
            enabled: true,
            ..ForceDifferenceParams::default()
        })
        .expect("valid")
    }

    #[test]
    fn an_overloaded_left_foot_rises_and_a_planned_split_leaves_it() {
        let mut c = control();
        // Planned: all on the right; measured: 20 N on the left.
        let z = c.update([20.0, 60.0], BOTH, 0.0, true, 1e-3);
        assert!((z - 0.001 * 40.0 * 1e-3).abs() < 1e-15, "{z}");
        let mut c = control();
        // Half and half, as planned: no drive.
        assert_eq!(c.update([40.0, 40.0], BOTH, 0.5, true, 1e-3), 0.0);
        // The right foot overloaded: the left comes down relative to it.
        assert!(c.update([10.0, 70.0], BOTH, 0.5, true, 1e-3) < 0.0);
    }

    #[test]
    fn held_while_a_foot_is_lifted_and_returned_while_both_touch() {
        let mut c = control();
        for _ in 0..200 {
            c.update([40.0, 40.0], BOTH, 0.0, true, 1e-3);
        }
        let set = c.offset();
        assert!(set > 1e-3, "{set}");
        // Left lifted, a share planned on it and noise on its sensors: held.
        for _ in 0..500 {
            c.update([1.5, 80.0], [false, true], 0.1, true, 1e-3);
        }
        assert_eq!(c.offset(), set);
        // Both on the ground, split as planned: back with the return time (0.5 s).
        for _ in 0..500 {
            c.update([40.0, 40.0], BOTH, 0.5, true, 1e-3);
        }
        let back = c.offset() / set;
        assert!((back - (-1.0f64).exp()).abs() < 0.01, "{back}");
    }

    #[test]
    fn clamped_and_back_to_zero_when_inactive() {
        let mut c = control();
        for _ in 0..20_000 {
            c.update([80.0, 0.0], BOTH, 0.0, true, 1e-3);
        }
        assert_eq!(c.offset(), ForceDifferenceParams::default().max_offset);
        // Inactive: back to zero even with a foot lifted.
        for _ in 0..5_000 {
            c.update([80.0, 0.0], [true, false], 0.0, false, 1e-3);
        }
        assert!(c.offset().abs() < 1e-5, "{}", c.offset());
    }

    #[test]
    fn non_finite_inputs_leave_the_offset() {
        let mut c = control();
        c.update([30.0, 50.0], BOTH, 0.0, true, 1e-3);
        let set = c.offset();
        for (forces, share) in [
            ([f64::NAN, 80.0], 0.5),
            ([40.0, f64::INFINITY], 0.5),
            ([40.0, 40.0], f64::NAN),
        ] {
            assert_eq!(c.update(forces, BOTH, share, true, 1e-3), set);
        }
        assert_eq!(c.update([40.0, 40.0], BOTH, 0.5, true, f64::NAN), set);
    }

    #[test]
    fn the_plan_follows_the_reference() {
        let left = Vector2::new(0.0, 0.09);
        assert_eq!(planned_left_share(Vector2::zeros(), left), 0.0);
        assert_eq!(planned_left_share(left, left), 1.0);
        let mid = planned_left_share(Vector2::new(0.01, 0.0225), left);
        assert!((mid - 0.25).abs() < 1e-12, "{mid}");
        assert_eq!(planned_left_share(Vector2::new(0.0, 0.2), left), 1.0);
        assert_eq!(planned_left_share(Vector2::new(0.0, -0.1), left), 0.0);
        assert_eq!(planned_left_share(Vector2::zeros(), Vector2::zeros()), 0.5);
        assert_eq!(planned_left_share(Vector2::new(f64::NAN, 0.0), left), 0.5);
    }
}
