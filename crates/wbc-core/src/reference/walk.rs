//! Switching-free cyclic walking (sections 3.4-3.5): the references for the
//! left foot and the CoM relative to the right foot, for one continuous
//! control law with no phase logic.
//!
//! The pattern is built from a world motion on flat ground, then expressed in
//! the right sole frame:
//!
//! * the feet alternate, left first; each swing moves the foot along x with a
//!   minimum-jerk profile and lifts it by `64 s^3 (1-s)^3 * step_height`, so
//!   position, velocity and acceleration are continuous and velocity is zero
//!   at lift-off and landing; the feet stay flat;
//! * the CoM moves forward at the mean walking speed, passing over the
//!   support foot at mid-stance and midway between the feet in the middle of
//!   double support, and sways laterally as a sine that reaches the support
//!   foot at mid-stance (for `com_sway = 1`);
//! * a start ramp first rocks the CoM laterally with a growing amplitude, feet
//!   down; then the first (left) step is a half step, which joins the cyclic
//!   gait; the CoM accelerates from rest during it with a C2 polynomial.
//!
//! Every output is C1 (in fact C2) in time; after the first step it is
//! periodic with period `period`.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::{clean_time, require, Reference, ReferenceError, ReferenceSample};

/// Walking pattern parameters. Defaults suit HOAP-3 (sole 0.108 x 0.073 m,
/// sole centres 0.088 m apart at q = 0, CoM about 0.28 m high with bent knees).
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct WalkParams {
    /// How far a landing foot ends ahead of the other one (m); each swing
    /// moves the foot by twice this, and the robot advances this much per step.
    pub step_length: f64,
    /// Lateral distance between the sole centres (m).
    pub step_width: f64,
    /// Peak lift of the swing foot (m).
    pub step_height: f64,
    /// One full cycle: a left step then a right step (s).
    pub period: f64,
    /// Share of each half-cycle with both feet down, in [0, 1).
    pub double_support: f64,
    /// CoM height above the ground at t = 0 (m).
    pub com_height: f64,
    /// How far the CoM comes down from `com_height` over the start ramp (m):
    /// with the CoM over the support foot at a standing height, the stance
    /// leg would reach its straight-knee limit, and a straight swing leg
    /// cannot lift its foot without racing its knee.
    pub com_drop: f64,
    /// Lateral CoM amplitude as a share of half the step width: 1 puts the
    /// CoM over the support foot at mid-stance.
    pub com_sway: f64,
    /// Constant (x, y) shift of the whole CoM pattern in the right sole frame
    /// (m), e.g. the measured stance CoM minus the nominal one (over the sole
    /// centres, midway between the feet), so that walking starts where the
    /// robot stands.
    pub com_offset: [f64; 2],
    /// Time (s) over which the lateral sway grows from zero, feet down,
    /// before the first step; 0 starts the sway at full amplitude.
    pub start_ramp: f64,
}

impl Default for WalkParams {
    fn default() -> Self {
        Self {
            step_length: 0.03,
            step_width: 0.088,
            step_height: 0.02,
            // A 3 s cycle with half of each step in double support: the pattern the
            // HOAP-3 model walks in simulation, stabilizer on or off.
            period: 3.0,
            double_support: 0.5,
            com_height: 0.28,
            com_drop: 0.01,
            com_sway: 1.0,
            com_offset: [0.0, 0.0],
            start_ramp: 2.0,
        }
    }
}

impl WalkParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ReferenceError> {
        let fin = |x: f64| x.is_finite();
        require(fin(self.step_length), "step_length", "must be finite")?;
        require(
            fin(self.step_width) && self.step_width > 0.0,
            "step_width",
            "must be finite and > 0",
        )?;
        require(
            fin(self.step_height) && self.step_height >= 0.0,
            "step_height",
            "must be finite and >= 0",
        )?;
        require(
            fin(self.period) && (1e-3..=1e6).contains(&self.period),
            "period",
            "must be 1 ms to 1e6 s",
        )?;
        require(
            fin(self.double_support) && (0.0..1.0).contains(&self.double_support),
            "double_support",
            "must be in [0, 1)",
        )?;
        require(
            fin(self.com_height) && self.com_height > 0.0,
            "com_height",
            "must be finite and > 0",
        )?;
        require(
            fin(self.com_drop) && self.com_drop >= 0.0 && self.com_drop < self.com_height,
            "com_drop",
            "must be finite, >= 0 and below com_height",
        )?;
        require(
            fin(self.com_sway) && self.com_sway >= 0.0,
            "com_sway",
            "must be finite and >= 0",
        )?;
        require(
            fin(self.com_offset[0]) && fin(self.com_offset[1]),
            "com_offset",
            "must be finite",
        )?;
        require(
            fin(self.start_ramp) && (0.0..=1e6).contains(&self.start_ramp),
            "start_ramp",
            "must be 0 to 1e6 s",
        )?;
        Ok(())
    }
}

/// Which foot carries the robot at some instant (for plots and telemetry;
/// the controller itself never switches on it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// Both feet on the ground.
    Double,
    /// Only the left foot on the ground (the right one swings).
    Left,
    /// Only the right foot on the ground (the left one swings).
    Right,
}

/// Minimum-jerk blend 0 -> 1 with zero velocity and acceleration at both ends.
fn smooth(x: f64) -> f64 {
    x * x * x * (10.0 + x * (-15.0 + 6.0 * x))
}

/// Swing lift profile, 0 at both ends with zero velocity and acceleration, 1 at 0.5.
fn lift(x: f64) -> f64 {
    let a = x * (1.0 - x);
    64.0 * a * a * a
}

/// CoM start-up profile `s^3 - s^4 / 2`: from rest (0, zero velocity and
/// acceleration) to 1/2 with unit slope and zero acceleration at 1, so the
/// CoM meets the cyclic gait after the first half step.
fn launch(x: f64) -> f64 {
    x * x * x * (1.0 - 0.5 * x)
}

/// Where in the gait an instant falls.
#[derive(Clone, Copy, Debug)]
struct Phase {
    /// Half-cycle index since the first step; `None` during the start ramp.
    step: Option<u64>,
    /// Fraction of the half-cycle elapsed, in [0, 1).
    tau: f64,
    /// Fraction of the swing elapsed, clamped to [0, 1].
    swing: f64,
}

/// The walking reference.
#[derive(Clone, Debug)]
pub struct WalkReference {
    params: WalkParams,
}

impl WalkReference {
    /// A walking reference from checked parameters.
    pub fn new(params: &WalkParams) -> Result<Self, ReferenceError> {
        params.validate()?;
        Ok(Self {
            params: params.clone(),
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &WalkParams {
        &self.params
    }

    /// Time of the first lift-off's half-cycle start (s): the end of the ramp.
    pub fn walk_start(&self) -> f64 {
        self.params.start_ramp
    }

    /// Time after which the pattern repeats with period `period` (s): the end
    /// of the first (half) step's half-cycle.
    pub fn periodic_from(&self) -> f64 {
        self.params.start_ramp + 0.5 * self.params.period
    }

    fn phase(&self, t: f64) -> Phase {
        let p = &self.params;
        let half = 0.5 * p.period;
        let rel = (t - p.start_ramp) / half;
        if rel < 0.0 {
            return Phase {
                step: None,
                tau: 0.0,
                swing: 0.0,
            };
        }
        let n = rel.floor();
        let tau = (rel - n).clamp(0.0, 1.0);
        let d = p.double_support;
        let swing = ((tau - 0.5 * d) / (1.0 - d)).clamp(0.0, 1.0);
        Phase {
            // Saturating float-to-int conversion; u64 covers any real run.
            step: Some(n as u64),
            tau,
            swing,
        }
    }

    /// Which foot supports the robot at `t`.
    pub fn support(&self, t: f64) -> Support {
        let ph = self.phase(clean_time(t));
        match ph.step {
            Some(n) if ph.swing > 0.0 && ph.swing < 1.0 => {
                if n % 2 == 0 {
                    Support::Right
                } else {
                    Support::Left
                }
            }
            _ => Support::Double,
        }
    }

    /// Progress of the start ramp at `t`: 0 -> 1 with minimum jerk (1 without a ramp).
    fn ramp(&self, t: f64) -> f64 {
        let r = self.params.start_ramp;
        if r > 0.0 {
            smooth((t / r).clamp(0.0, 1.0))
        } else {
            1.0
        }
    }

    /// CoM height above the ground: lowered by `com_drop` over the start ramp.
    fn height(&self, t: f64) -> f64 {
        self.params.com_height - self.params.com_drop * self.ramp(t)
    }

    /// Lateral CoM offset from the mid-line between the feet, towards +y (m).
    fn sway(&self, t: f64, ph: &Phase) -> f64 {
        let p = &self.params;
        let amplitude = p.com_sway * 0.5 * p.step_width;
        match ph.step {
            // Phase-exact form after the start, so the pattern is exactly
            // periodic: sin(pi (n + tau)) = (-1)^n sin(pi tau).
            Some(n) => {
                let s = (PI * ph.tau).sin();
                if n % 2 == 0 {
                    -amplitude * s
                } else {
                    amplitude * s
                }
            }
            None => {
                let half = 0.5 * p.period;
                -amplitude * self.ramp(t) * (PI * (t - p.start_ramp) / half).sin()
            }
        }
    }
}

impl Reference for WalkReference {
    fn sample(&self, t: f64) -> ReferenceSample {
        let t = clean_time(t);
        let p = &self.params;
        let (s, h, w) = (p.step_length, p.step_height, p.step_width);
        let ph = self.phase(t);
        let blend = smooth(ph.swing);
        let up = h * lift(ph.swing);

        // Left foot relative to the right one, and CoM relative to the right
        // foot, along x and z; the right foot is the origin of the frame.
        let (rel_x, rel_z, com_x, com_dz) = match ph.step {
            None => (0.0, 0.0, 0.0, 0.0),
            // First step: the left foot goes from beside the right one to s
            // ahead; the CoM starts from rest and reaches s / 2 at speed s / half.
            Some(0) => (s * blend, up, s * launch(ph.tau), 0.0),
            // Left swing: from s behind to s ahead; the CoM moves at constant
            // speed from s / 2 behind the (support) right foot to s / 2 ahead.
            Some(n) if n % 2 == 0 => (-s + 2.0 * s * blend, up, s * ph.tau - 0.5 * s, 0.0),
            // Right swing: the right foot goes from s behind the left one to
            // s ahead (and is lifted, which lowers everything seen from it).
            Some(_) => (
                s - 2.0 * s * blend,
                -up,
                s * ph.tau + 0.5 * s - 2.0 * s * blend,
                -up,
            ),
        };
        let com_x = com_x + p.com_offset[0];
        let com_y = 0.5 * w + self.sway(t, &ph) + p.com_offset[1];

        ReferenceSample {
            left_in_right: Isometry3::from_parts(
                Translation3::new(rel_x, w, rel_z),
                UnitQuaternion::identity(),
            ),
            com: Vector3::new(com_x, com_y, self.height(t) + com_dz),
            body: UnitQuaternion::identity(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pattern the hand-computed values below assume: a 2 s cycle, 30 %
    /// double support.
    fn params() -> WalkParams {
        WalkParams {
            period: 2.0,
            double_support: 0.3,
            ..WalkParams::default()
        }
    }

    fn walk() -> WalkReference {
        WalkReference::new(&params()).expect("valid")
    }

    /// Position part of a sample as one 6-vector (left foot, CoM).
    fn flat(s: &ReferenceSample) -> [f64; 6] {
        let l = s.left_in_right.translation.vector;
        [l.x, l.y, l.z, s.com.x, s.com.y, s.com.z]
    }

    #[test]
    fn profiles_have_the_stated_end_values() {
        assert_eq!(smooth(0.0), 0.0);
        assert!((smooth(1.0) - 1.0).abs() < 1e-15);
        assert!((smooth(0.5) - 0.5).abs() < 1e-15);
        assert_eq!(lift(0.0), 0.0);
        assert_eq!(lift(1.0), 0.0);
        assert!((lift(0.5) - 1.0).abs() < 1e-15);
        assert!((launch(1.0) - 0.5).abs() < 1e-15);
        // launch'(1) = 3 - 2 = 1, checked by a central difference.
        let e = 1e-6;
        assert!(((launch(1.0 + e) - launch(1.0 - e)) / (2.0 * e) - 1.0).abs() < 1e-9);
    }

    #[test]
    fn starts_from_the_rest_stance() {
        let p = params();
        let s = walk().sample(0.0);
        assert!(
            (s.left_in_right.translation.vector - Vector3::new(0.0, p.step_width, 0.0)).norm()
                < 1e-15
        );
        assert!((s.com - Vector3::new(0.0, p.step_width / 2.0, p.com_height)).norm() < 1e-15);
        assert_eq!(s.left_in_right.rotation, UnitQuaternion::identity());
        assert_eq!(s.body, UnitQuaternion::identity());
        assert_eq!(walk().sample(-1.0), s);
        assert_eq!(walk().sample(f64::NAN), s);
    }

    #[test]
    fn com_comes_down_over_the_start_ramp() {
        let r = walk();
        let p = params();
        let z = |t: f64| r.sample(t).com.z;
        assert_eq!(z(0.0), p.com_height);
        assert!((z(0.5 * p.start_ramp) - (p.com_height - 0.5 * p.com_drop)).abs() < 1e-15);
        assert_eq!(z(p.start_ramp), p.com_height - p.com_drop);
        // Minimum jerk: leaves and arrives at rest (central differences).
        let e = 1e-4;
        for t in [e, p.start_ramp - e, p.start_ramp + e] {
            assert!(((z(t + e) - z(t - e)) / (2.0 * e)).abs() < 1e-6, "t = {t}");
        }
        let bad = WalkParams {
            com_drop: p.com_height,
            ..p.clone()
        };
        assert_eq!(
            WalkReference::new(&bad).err().map(|e| e.field),
            Some("com_drop")
        );
    }

    #[test]
    fn continuous_and_c1_at_1khz() {
        // Max speed of any output is below 0.3 m/s (swing x: 2 s * 15/8 / 0.7 s
        // = 0.16 m/s) and max acceleration below 2 m/s^2; a jump in position or
        // in velocity would break one of these bounds at dt = 1 ms.
        let r = walk();
        let dt = 1e-3;
        let mut prev2 = flat(&r.sample(0.0));
        let mut prev = flat(&r.sample(dt));
        let (mut max_d1, mut max_d2) = (0.0f64, 0.0f64);
        for k in 2..=20_000 {
            let cur = flat(&r.sample(k as f64 * dt));
            for i in 0..6 {
                max_d1 = max_d1.max((cur[i] - prev[i]).abs());
                max_d2 = max_d2.max((cur[i] - 2.0 * prev[i] + prev2[i]).abs());
            }
            prev2 = prev;
            prev = cur;
        }
        assert!(max_d1 < 0.3 * dt, "max step {max_d1}");
        assert!(max_d2 < 2.0 * dt * dt, "max second difference {max_d2}");
        assert!(max_d1 > 0.0);
    }

    #[test]
    fn periodic_after_the_first_step() {
        let r = walk();
        let p = params();
        let t0 = r.periodic_from();
        for k in 0..400 {
            let t = t0 + k as f64 * 0.0137;
            let a = flat(&r.sample(t));
            let b = flat(&r.sample(t + p.period));
            let c = flat(&r.sample(t + 10.0 * p.period));
            for i in 0..6 {
                assert!((a[i] - b[i]).abs() < 1e-12, "t = {t}, i = {i}");
                assert!((a[i] - c[i]).abs() < 1e-12, "t = {t}, i = {i}");
            }
        }
    }

    #[test]
    fn swing_foot_is_down_in_double_support() {
        let r = walk();
        let mut double = 0;
        let mut lifted = 0;
        for k in 0..12_000 {
            let t = k as f64 * 1e-3;
            let s = r.sample(t);
            let z = s.left_in_right.translation.vector.z;
            match r.support(t) {
                Support::Double => {
                    double += 1;
                    assert_eq!(z, 0.0, "t = {t}");
                    let p = params();
                    if t >= p.start_ramp {
                        assert_eq!(s.com.z, p.com_height - p.com_drop, "t = {t}");
                    } else {
                        assert!(s.com.z <= p.com_height && s.com.z >= p.com_height - p.com_drop);
                    }
                }
                Support::Right => {
                    lifted += 1;
                    assert!(z > 0.0, "t = {t}");
                }
                Support::Left => {
                    lifted += 1;
                    assert!(z < 0.0, "t = {t}");
                }
            }
        }
        // 2 s of ramp then 30 % of every half-cycle in double support.
        assert!((double as f64 - (2000.0 + 0.3 * 10_000.0)).abs() <= 12.0);
        assert!(lifted > 6900);
    }

    #[test]
    fn lift_and_landing_at_the_stated_times() {
        let r = walk();
        let p = params();
        let half = p.period / 2.0;
        // Steady left swing (half-cycle 2): lift at 15 %, peak at 50 %.
        let start = p.start_ramp + 2.0 * half;
        assert_eq!(r.support(start + 0.1 * half), Support::Double);
        assert_eq!(r.support(start + 0.2 * half), Support::Right);
        let peak = r.sample(start + 0.5 * half);
        assert!((peak.left_in_right.translation.vector.z - p.step_height).abs() < 1e-15);
        assert!(peak.left_in_right.translation.vector.x.abs() < 1e-15);
        let landed = r.sample(start + 0.9 * half);
        assert!((landed.left_in_right.translation.vector.x - p.step_length).abs() < 1e-15);
        // Right swing peak: the left foot appears below and level with it in x.
        let peak = r.sample(start + 1.5 * half);
        assert!((peak.left_in_right.translation.vector.z + p.step_height).abs() < 1e-15);
        assert!((peak.com.z - (p.com_height - p.com_drop - p.step_height)).abs() < 1e-15);
    }

    #[test]
    fn com_is_over_the_support_foot_at_mid_stance() {
        let r = walk();
        let p = params();
        let half = p.period / 2.0;
        for n in 1..8u32 {
            let t = p.start_ramp + (n as f64 + 0.5) * half;
            let s = r.sample(t);
            let left = s.left_in_right.translation.vector;
            if n % 2 == 0 {
                // Left swings: over the right foot, the frame origin.
                assert_eq!(r.support(t), Support::Right);
                assert!(s.com.x.abs() < 1e-15 && s.com.y.abs() < 1e-15, "n = {n}");
            } else {
                assert_eq!(r.support(t), Support::Left);
                assert!((s.com.x - left.x).abs() < 1e-15, "n = {n}");
                assert!((s.com.y - left.y).abs() < 1e-15, "n = {n}");
            }
        }
    }

    #[test]
    fn feet_do_not_slide_in_double_support() {
        let r = walk();
        let p = params();
        let half = p.period / 2.0;
        for n in 0..6 {
            // The two double-support windows around each half-cycle boundary.
            let b = p.start_ramp + n as f64 * half;
            let a = r.sample(b - 0.14 * half).left_in_right.translation.vector;
            let c = r.sample(b + 0.14 * half).left_in_right.translation.vector;
            if n > 0 {
                assert!((a - c).norm() < 1e-15, "n = {n}");
            }
        }
        // During the ramp the feet stay put while the CoM rocks.
        let a = r.sample(0.3);
        let b = r.sample(1.7);
        assert_eq!(a.left_in_right, b.left_in_right);
        assert!(a.com.y != b.com.y);
    }

    #[test]
    fn mean_speed_is_one_step_per_half_cycle() {
        // Over one cycle the CoM, seen from the right foot, returns to the
        // same place while the right foot advanced 2 s in the world: the
        // world CoM moved 2 step lengths per period.
        let r = walk();
        let p = params();
        let t = r.periodic_from() + 0.25;
        let a = r.sample(t);
        let b = r.sample(t + p.period);
        assert!((a.com - b.com).norm() < 1e-12);
        // Within a left step the CoM moves at the mean speed s per half-cycle
        // relative to the (still) right foot: s / 2 from its start to mid-swing.
        let half = p.period / 2.0;
        let t2 = p.start_ramp + 2.0 * half;
        let c0 = r.sample(t2).com.x;
        let c1 = r.sample(t2 + 0.5 * half).com.x;
        assert!((c1 - c0 - 0.5 * p.step_length).abs() < 1e-15);
    }

    #[test]
    fn com_offset_shifts_the_whole_pattern() {
        let base = walk();
        let shifted = WalkReference::new(&WalkParams {
            com_offset: [0.01, -0.005],
            ..params()
        })
        .expect("valid");
        for k in 0..50 {
            let t = k as f64 * 0.173;
            let (a, b) = (base.sample(t), shifted.sample(t));
            assert!((b.com - a.com - Vector3::new(0.01, -0.005, 0.0)).norm() < 1e-15);
            assert_eq!(a.left_in_right, b.left_in_right);
        }
    }

    #[test]
    fn sway_ramps_up_from_zero() {
        let r = walk();
        let p = params();
        let early = (r.sample(0.05).com.y - p.step_width / 2.0).abs();
        let late = (r.sample(p.start_ramp + 0.5).com.y - p.step_width / 2.0).abs();
        assert!(early < 1e-5);
        assert!((late - p.com_sway * p.step_width / 2.0).abs() < 1e-15);
    }

    #[test]
    fn invalid_params_are_named() {
        let p = WalkParams {
            double_support: 1.0,
            ..params()
        };
        assert_eq!(
            WalkReference::new(&p).expect_err("invalid").field,
            "double_support"
        );
        let p = WalkParams {
            period: -2.0,
            ..params()
        };
        assert_eq!(WalkReference::new(&p).expect_err("invalid").field, "period");
    }
}
