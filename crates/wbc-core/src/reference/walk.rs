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
//! * the CoM is the bounded periodic solution of the linear inverted pendulum
//!   `c - c''/omega^2 = p` (Kajita et al., the paper's refs. 3-5) for a ZMP
//!   plan `p` that rests at the support foot's centre in single support and
//!   moves linearly to the other foot in double support, so the reference's
//!   own cart-table ZMP stays on the feet (`sway = "lipm"`); the former
//!   pattern, a lateral sine reaching the support foot at mid-stance and a
//!   constant forward speed, stays available as `sway = "sine"`;
//! * a start ramp first rocks the CoM laterally with a growing amplitude, feet
//!   down; then the first (left) step is a half step, which joins the cyclic
//!   gait; the CoM accelerates from rest during it with a C2 polynomial,
//!   blended (C2) into the pendulum's motion by the end of that half step.
//!
//! Every output is C1 (in fact C2) in time; after the first step it is
//! periodic with period `period`.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::{clean_time, length, require, Reference, ReferenceError, ReferenceSample};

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
    /// Lateral amplitude as a share of half the step width: 1 puts the
    /// planned ZMP (`lipm`) or the CoM (`sine`) over the support foot in
    /// single support or at mid-stance.
    pub com_sway: f64,
    /// Constant (x, y) shift of the whole CoM pattern in the right sole frame
    /// (m), e.g. the measured stance CoM minus the nominal one (over the sole
    /// centres, midway between the feet), so that walking starts where the
    /// robot stands.
    pub com_offset: [f64; 2],
    /// Time (s) over which the lateral sway grows from zero, feet down,
    /// before the first step; 0 starts the sway at full amplitude.
    pub start_ramp: f64,
    /// How the CoM moves between the feet.
    pub sway: Sway,
    /// Gravity of the pendulum model (m/s^2).
    pub gravity: f64,
}

/// How the CoM moves between the feet.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Sway {
    /// From the footstep ZMP plan through the linear inverted pendulum
    /// (Kajita et al., refs. 3-5): the reference's cart-table ZMP is the plan.
    #[default]
    Lipm,
    /// The former lateral sine and constant forward speed, kept for
    /// comparison: its cart-table ZMP overshoots each foot outwards by
    /// `A Omega^2 / omega^2` (sway amplitude A, `Omega = pi / half-cycle`).
    Sine,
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
            sway: Sway::Lipm,
            gravity: 9.81,
        }
    }
}

impl WalkParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ReferenceError> {
        let fin = |x: f64| x.is_finite();
        require(
            length(self.step_length),
            "step_length",
            "must be finite, within ±1e6 m",
        )?;
        require(
            length(self.step_width) && self.step_width > 0.0,
            "step_width",
            "must be finite, > 0 and at most 1e6 m",
        )?;
        require(
            length(self.step_height) && self.step_height >= 0.0,
            "step_height",
            "must be finite, >= 0 and at most 1e6 m",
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
            length(self.com_height) && self.com_height > 0.0,
            "com_height",
            "must be finite, > 0 and at most 1e6 m",
        )?;
        require(
            fin(self.com_drop) && self.com_drop >= 0.0 && self.com_drop < self.com_height,
            "com_drop",
            "must be finite, >= 0 and below com_height",
        )?;
        require(
            length(self.com_sway) && self.com_sway >= 0.0,
            "com_sway",
            "must be finite, >= 0 and at most 1e6",
        )?;
        require(
            length(self.com_offset[0]) && length(self.com_offset[1]),
            "com_offset",
            "must be finite, within ±1e6 m",
        )?;
        require(
            fin(self.start_ramp) && (0.0..=1e6).contains(&self.start_ramp),
            "start_ramp",
            "must be 0 to 1e6 s",
        )?;
        require(
            fin(self.gravity) && self.gravity > 0.0,
            "gravity",
            "must be finite and > 0",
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

/// First and second derivatives of [`smooth`], for the cart-table ZMP.
fn smooth_d(x: f64) -> (f64, f64) {
    let a = x * (1.0 - x);
    (30.0 * a * a, 60.0 * a * (1.0 - 2.0 * x))
}

/// Second derivative of [`launch`].
fn launch_dd(x: f64) -> f64 {
    6.0 * x * (1.0 - x)
}

/// The linear inverted pendulum over the footstep ZMP plan: the bounded
/// solution of `c - c''/omega^2 = p` for ZMP moves between the feet that are
/// linear over each double support, in closed form (no truncation, no loop).
#[derive(Clone, Copy, Debug)]
struct Pendulum {
    /// `sqrt(g / h)` at the walking height (1/s).
    omega: f64,
    /// Half-cycle (s).
    half: f64,
    /// Duration of one double support, centred on a half-cycle boundary (s).
    dwell: f64,
    /// `1 - e^(-omega half)` and `1 + e^(-omega half)`: the geometric sums of
    /// the other boundaries' tails, for ZMP moves of one sign or alternating.
    same: f64,
    alternating: f64,
    /// `(1 - e^(-omega D)) / (2 omega D)`, 1/2 without double support: the
    /// tail's scale, see [`Self::tail`].
    spread: f64,
}

impl Pendulum {
    fn new(p: &WalkParams) -> Self {
        let omega = (p.gravity / (p.com_height - p.com_drop)).sqrt();
        let half = 0.5 * p.period;
        let rho = (-omega * half).exp();
        let dwell = p.double_support * half;
        let wd = omega * dwell;
        Self {
            omega,
            half,
            dwell,
            same: -(-omega * half).exp_m1(),
            alternating: 1.0 + rho,
            spread: if wd > 0.0 {
                -(-wd).exp_m1() / (2.0 * wd)
            } else {
                0.5
            },
        }
    }

    /// Tail `e^(-x) sinh(omega D / 2) / (omega D)` of one unit ZMP move's
    /// response (`x >= omega D / 2`), in a form that cannot overflow.
    fn tail(&self, x: f64) -> f64 {
        self.spread * (0.5 * self.omega * self.dwell - x).exp()
    }

    /// A unit ZMP move centred on `tau = 0` (s), over one double support:
    /// `[plan, CoM, CoM velocity]` of its bounded response.
    fn step(&self, tau: f64) -> [f64; 3] {
        let (w, d) = (self.omega, self.dwell);
        if tau >= 0.5 * d {
            let e = self.tail(w * tau);
            [1.0, 1.0 - e, w * e]
        } else if tau <= -0.5 * d {
            let e = self.tail(-w * tau);
            [0.0, e, w * e]
        } else {
            let up = (w * (tau - 0.5 * d)).exp();
            let down = (-w * (tau + 0.5 * d)).exp();
            let ramp = 0.5 + tau / d;
            [
                ramp,
                ramp - (up - down) / (2.0 * w * d),
                (1.0 - 0.5 * (up + down)) / d,
            ]
        }
    }

    /// The response at share `tau` (in [0, 1)) of a half-cycle to the ZMP
    /// moves at every half-cycle boundary, per unit of the nearest one's.
    fn at(&self, tau: f64) -> Response {
        let (next, t0) = if tau < 0.5 {
            (false, tau * self.half)
        } else {
            (true, (tau - 1.0) * self.half)
        };
        let w = self.omega;
        Response {
            next,
            own: self.step(t0),
            // Tails of the boundaries after and before the nearest one, for
            // ZMP moves that repeat (forward) or alternate in sign (lateral).
            ahead: self.tail(w * (self.half - t0)),
            behind: self.tail(w * (self.half + t0)),
            omega: w,
            same: self.same,
            alternating: self.alternating,
        }
    }
}

/// [`Pendulum::at`]: one instant's share of every ZMP move.
struct Response {
    /// Whether the nearest boundary ends the current half-cycle.
    next: bool,
    /// `[plan, CoM, CoM velocity]` of the nearest move.
    own: [f64; 3],
    ahead: f64,
    behind: f64,
    omega: f64,
    same: f64,
    alternating: f64,
}

impl Response {
    /// `[plan, CoM, CoM velocity]` of all the moves, per unit of the
    /// nearest one's, relative to the plan before it.
    fn total(&self, alternate: bool) -> [f64; 3] {
        let (sign, sum) = if alternate {
            (-1.0, self.alternating)
        } else {
            (1.0, self.same)
        };
        let [plan, c, v] = self.own;
        [
            plan,
            c + sign * (self.ahead - self.behind) / sum,
            v + sign * self.omega * (self.ahead + self.behind) / sum,
        ]
    }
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
    pendulum: Pendulum,
}

impl WalkReference {
    /// A walking reference from checked parameters.
    pub fn new(params: &WalkParams) -> Result<Self, ReferenceError> {
        params.validate()?;
        Ok(Self {
            params: params.clone(),
            pendulum: Pendulum::new(params),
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

    /// Start-ramp profile and its first two time derivatives at `t`.
    fn ramp_d(&self, t: f64) -> [f64; 3] {
        let r = self.params.start_ramp;
        if r > 0.0 && t < r {
            let x = (t / r).clamp(0.0, 1.0);
            let (d1, d2) = smooth_d(x);
            [smooth(x), d1 / r, d2 / (r * r)]
        } else {
            [1.0, 0.0, 0.0]
        }
    }

    /// Lateral `[plan, CoM, CoM velocity]` of the periodic pendulum relative
    /// to the mid-line, in a half-cycle on the right foot (`right`) or on the
    /// left one.
    fn lateral(&self, right: bool, at: &Response) -> [f64; 3] {
        let p = &self.params;
        // A half-cycle on the right foot starts with the move onto it.
        let amp = p.com_sway * p.step_width;
        let delta = if right != at.next { -amp } else { amp };
        let [plan, c, v] = at.total(true);
        [delta * (plan - 0.5), delta * (c - 0.5), delta * v]
    }

    /// Forward `[plan, CoM, CoM velocity]` of the periodic pendulum relative
    /// to the current support foot.
    fn forward(&self, at: &Response) -> [f64; 3] {
        let s = self.params.step_length;
        // The plan before the nearest boundary: the previous support foot, or this one.
        let before = if at.next { 0.0 } else { -s };
        let [plan, c, v] = at.total(false);
        [before + s * plan, before + s * c, s * v]
    }

    /// CoM (x, y) and its cart-table ZMP `c - c''/omega^2` (x, y) at the
    /// walking height, both in the right sole frame.
    fn planar(&self, t: f64, ph: &Phase) -> [Vector2<f64>; 2] {
        let p = &self.params;
        let (s, half) = (p.step_length, 0.5 * p.period);
        let w2 = self.pendulum.omega * self.pendulum.omega;
        // Forward motion is computed from the current support foot, which
        // stays put over the half-cycle, so its second derivative is the
        // CoM's acceleration; the right sole frame moves with the right swing.
        let ([cx, zx], [cy, zy]) = match (p.sway, ph.step) {
            (sway, None) => {
                let [r, r1, r2] = self.ramp_d(t);
                let theta = t - p.start_ramp;
                let y = match sway {
                    Sway::Lipm => {
                        // The periodic pattern, continued back in time, scaled by the ramp.
                        let rel = theta / half;
                        let n = rel.floor();
                        let at = self.pendulum.at(rel - n);
                        let [plan, c, v] = self.lateral(n.rem_euclid(2.0) == 0.0, &at);
                        [r * c, r * plan - (r2 * c + 2.0 * r1 * v) / w2]
                    }
                    Sway::Sine => {
                        let amplitude = p.com_sway * 0.5 * p.step_width;
                        let big = PI / half;
                        let (sn, cs) = (PI * theta / half).sin_cos();
                        let c = -amplitude * r * sn;
                        let acc = -amplitude * (r2 * sn + 2.0 * r1 * big * cs - r * big * big * sn);
                        [c, c - acc / w2]
                    }
                };
                ([0.0, 0.0], y)
            }
            (Sway::Sine, Some(n)) => {
                let x = if n == 0 {
                    let c = s * launch(ph.tau);
                    [c, c - s * launch_dd(ph.tau) / (half * half * w2)]
                } else {
                    let c = s * ph.tau - 0.5 * s;
                    [c, c]
                };
                // Phase-exact form, so the pattern is exactly periodic:
                // sin(pi (n + tau)) = (-1)^n sin(pi tau).
                let amplitude = p.com_sway * 0.5 * p.step_width;
                let sn = (PI * ph.tau).sin();
                let c = if n % 2 == 0 {
                    -amplitude * sn
                } else {
                    amplitude * sn
                };
                let big = PI / half;
                (x, [c, c * (1.0 + big * big / w2)])
            }
            (Sway::Lipm, Some(n)) => {
                let at = self.pendulum.at(ph.tau);
                let [plan, c, v] = self.forward(&at);
                let x = if n == 0 {
                    // From rest along the former start polynomial, handing
                    // over to the pendulum with a C2 blend by the end of the
                    // half step.
                    let lin = s * ph.tau - 0.5 * s;
                    let (dev, dev1, dev2) = (c - lin, v - s / half, w2 * (c - plan));
                    let b = smooth(ph.tau);
                    let (b1, b2) = smooth_d(ph.tau);
                    let (b1, b2) = (b1 / half, b2 / (half * half));
                    let c = s * launch(ph.tau) + b * dev;
                    let acc = s * launch_dd(ph.tau) / (half * half)
                        + b2 * dev
                        + 2.0 * b1 * dev1
                        + b * dev2;
                    [c, c - acc / w2]
                } else {
                    [c, plan]
                };
                let [plan, c, _] = self.lateral(n % 2 == 0, &at);
                (x, [c, plan])
            }
        };
        // Right foot ahead of the current support foot (it moves only when it swings).
        let right_x = match ph.step {
            Some(n) if n % 2 == 1 => 2.0 * s * smooth(ph.swing) - s,
            _ => 0.0,
        };
        let mid = 0.5 * p.step_width;
        let [ox, oy] = p.com_offset;
        [
            Vector2::new(cx - right_x + ox, mid + cy + oy),
            Vector2::new(zx - right_x + ox, mid + zy + oy),
        ]
    }

    /// Cart-table ZMP of the CoM reference at `t` (walking height, right sole
    /// frame, `com_offset` included), so that a stabilizer taking it as the
    /// desired ZMP does nothing on a perfectly tracked reference; with `lipm`
    /// it is the footstep plan from [`Self::periodic_from`] on.
    pub fn zmp(&self, t: f64) -> Vector2<f64> {
        let t = clean_time(t);
        self.planar(t, &self.phase(t))[1]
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

        // Left foot relative to the right one along x and z, and the CoM's
        // drop seen from a lifted right foot; the right foot is the origin.
        let (rel_x, rel_z, com_dz) = match ph.step {
            None => (0.0, 0.0, 0.0),
            // First step: the left foot goes from beside the right one to s ahead.
            Some(0) => (s * blend, up, 0.0),
            // Left swing: from s behind to s ahead.
            Some(n) if n % 2 == 0 => (-s + 2.0 * s * blend, up, 0.0),
            // Right swing: the right foot goes from s behind the left one to
            // s ahead (and is lifted, which lowers everything seen from it).
            Some(_) => (s - 2.0 * s * blend, -up, -up),
        };
        let com = self.planar(t, &ph)[0];

        ReferenceSample {
            left_in_right: Isometry3::from_parts(
                Translation3::new(rel_x, w, rel_z),
                UnitQuaternion::identity(),
            ),
            com: Vector3::new(com.x, com.y, self.height(t) + com_dz),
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

    fn with(sway: Sway) -> WalkReference {
        WalkReference::new(&WalkParams { sway, ..params() }).expect("valid")
    }

    const SWAYS: [Sway; 2] = [Sway::Lipm, Sway::Sine];

    /// HOAP-3's sole, half its length and width (m).
    const SOLE: [f64; 2] = [0.054, 0.0365];

    /// Cart-table ZMP of the sampled CoM by central differences at 1 kHz,
    /// differenced in the frame of the foot that stays put over the
    /// half-cycle (the right sole frame moves with the right swing), then
    /// expressed in the right sole frame.
    fn cart_table_zmp(r: &WalkReference, t: f64) -> Vector2<f64> {
        let p = r.params();
        let rel = (t - p.start_ramp) / (0.5 * p.period);
        let left = rel >= 0.0 && rel.floor() % 2.0 == 1.0;
        let origin = |t: f64| {
            if left {
                r.sample(t).left_in_right.translation.vector.xy()
            } else {
                Vector2::zeros()
            }
        };
        let at = |t: f64| r.sample(t).com.xy() - origin(t);
        let dt = 1e-3;
        let acc = (at(t - dt) - 2.0 * at(t) + at(t + dt)) / (dt * dt);
        let h = p.com_height - p.com_drop;
        at(t) - acc * (h / p.gravity) + origin(t)
    }

    /// Centre of the support foot's sole in single support, in the right sole frame.
    fn support_centre(r: &WalkReference, t: f64) -> Option<Vector2<f64>> {
        match r.support(t) {
            Support::Right => Some(Vector2::zeros()),
            Support::Left => Some(r.sample(t).left_in_right.translation.vector.xy()),
            Support::Double => None,
        }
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
        for sway in SWAYS {
            starts_from_the_rest_stance_with(sway);
        }
    }

    fn starts_from_the_rest_stance_with(sway: Sway) {
        let p = params();
        let walk = || with(sway);
        assert_eq!(walk().zmp(0.0), Vector2::new(0.0, p.step_width / 2.0));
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
        for sway in SWAYS {
            continuous_and_c1_at_1khz_with(sway);
        }
    }

    fn continuous_and_c1_at_1khz_with(sway: Sway) {
        // Max speed of any output is below 0.3 m/s (swing x: 2 s * 15/8 / 0.7 s
        // = 0.16 m/s) and max acceleration below 2 m/s^2; a jump in position or
        // in velocity would break one of these bounds at dt = 1 ms.
        let r = with(sway);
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
        for sway in SWAYS {
            let r = with(sway);
            let p = params();
            let t0 = r.periodic_from();
            for k in 0..400 {
                let t = t0 + k as f64 * 0.0137;
                let a = flat(&r.sample(t));
                let b = flat(&r.sample(t + p.period));
                let c = flat(&r.sample(t + 10.0 * p.period));
                for i in 0..6 {
                    assert!((a[i] - b[i]).abs() < 1e-12, "{sway:?} t = {t}, i = {i}");
                    assert!((a[i] - c[i]).abs() < 1e-12, "{sway:?} t = {t}, i = {i}");
                }
                assert!((r.zmp(t) - r.zmp(t + p.period)).norm() < 1e-12, "t = {t}");
                assert!((r.zmp(t) - r.zmp(t + 10.0 * p.period)).norm() < 1e-12);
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
        // The sine reaches the support foot; the pendulum passes over it
        // forward, and laterally turns back short of it.
        let r = with(Sway::Sine);
        let p = params();
        let half = p.period / 2.0;
        let lipm = walk();
        let mut sway = Vec::new();
        for n in 1..8u32 {
            let t = p.start_ramp + (n as f64 + 0.5) * half;
            let s = lipm.sample(t);
            let left = s.left_in_right.translation.vector;
            let (foot_x, foot_y) = if n % 2 == 0 {
                (0.0, 0.0)
            } else {
                (left.x, left.y)
            };
            assert!((s.com.x - foot_x).abs() < 1e-15, "n = {n}");
            sway.push((s.com.y - p.step_width / 2.0) * (foot_y - p.step_width / 2.0).signum());
        }
        for a in &sway {
            assert!((a - sway[0]).abs() < 1e-15 && *a > 0.0 && *a < p.step_width / 2.0);
        }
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
        for sway in SWAYS {
            mean_speed_is_one_step_per_half_cycle_with(sway);
        }
    }

    fn mean_speed_is_one_step_per_half_cycle_with(sway: Sway) {
        // Over one cycle the CoM, seen from the right foot, returns to the
        // same place while the right foot advanced 2 s in the world: the
        // world CoM moved 2 step lengths per period.
        let r = with(sway);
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
            assert!((b.com.xy() - shifted.zmp(t) - a.com.xy() + base.zmp(t)).norm() < 1e-15);
            assert_eq!(a.left_in_right, b.left_in_right);
        }
    }

    #[test]
    fn sway_ramps_up_from_zero() {
        let p = params();
        let mid = p.step_width / 2.0;
        for sway in SWAYS {
            let r = with(sway);
            let early = (r.sample(0.05).com.y - mid).abs();
            let late = (r.sample(p.start_ramp + 0.5).com.y - mid).abs();
            assert!(early < 1e-5);
            // Full amplitude from the first mid-stance on: the sine's, or
            // the pendulum's steady one.
            let full = match sway {
                Sway::Sine => p.com_sway * mid,
                Sway::Lipm => (r.sample(p.start_ramp + 2.75 * p.period).com.y - mid).abs(),
            };
            assert!((late - full).abs() < 1e-15, "{sway:?}: {late} vs {full}");
        }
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
        let p = WalkParams {
            gravity: 0.0,
            ..params()
        };
        assert_eq!(
            WalkReference::new(&p).expect_err("invalid").field,
            "gravity"
        );
    }

    #[test]
    fn sway_parses_by_name() {
        let p: WalkParams = toml::from_str("sway = \"sine\"\n").expect("parses");
        assert_eq!(p.sway, Sway::Sine);
        assert_eq!(WalkParams::default().sway, Sway::Lipm);
        assert!(toml::from_str::<WalkParams>("sway = \"cosine\"\n").is_err());
    }

    #[test]
    fn zmp_is_the_cart_table_zmp_of_the_reference() {
        // Over the whole run, start included, for both patterns: the
        // closed-form ZMP against central differences of `sample()`; the
        // difference is the 1 ms truncation, largest where the plan bends.
        for sway in SWAYS {
            let r = with(sway);
            let mut worst = 0.0f64;
            for k in 1..16_000 {
                let t = k as f64 * 1e-3;
                worst = worst.max((r.zmp(t) - cart_table_zmp(&r, t)).norm());
            }
            assert!(worst < 1e-4, "{sway:?}: {worst}");
        }
    }

    #[test]
    fn plan_rests_on_the_support_foot_and_moves_linearly() {
        let r = walk();
        let p = params();
        let half = p.period / 2.0;
        let dwell = p.double_support * half;
        for k in 0..6_000 {
            let t = r.periodic_from() + k as f64 * 1e-3;
            if let Some(c) = support_centre(&r, t) {
                assert!((r.zmp(t) - c).norm() < 1e-12, "t = {t}");
            }
        }
        // Across each double support, from one foot centre to the other at
        // constant speed: at the quarter points a quarter of the way.
        for n in 2..6 {
            let b = p.start_ramp + n as f64 * half;
            let from = r.zmp(b - 0.5 * dwell);
            let to = r.zmp(b + 0.5 * dwell);
            assert!(((to - from).y.abs() - p.step_width).abs() < 1e-12);
            for q in [0.25, 0.5, 0.75] {
                let expect = from + q * (to - from);
                assert!(
                    (r.zmp(b + (q - 0.5) * dwell) - expect).norm() < 1e-12,
                    "n = {n}"
                );
            }
        }
    }

    #[test]
    fn pendulum_zmp_stays_on_the_sole_where_the_sine_overshoots() {
        // Steady gait of the 2 s test pattern (h = 0.27 m, omega = 6.03/s,
        // Omega = pi/s), outward ZMP overshoot beyond the support foot's centre
        // in single support, by central differences of `sample()`:
        // sine 11.9 mm (= 0.044 Omega^2 / omega^2), pendulum 0.
        let p = params();
        let mut out = [0.0f64; 2];
        for (i, sway) in SWAYS.into_iter().enumerate() {
            let r = with(sway);
            for k in 0..(2.0 * p.period * 1e3) as usize {
                let t = r.periodic_from() + k as f64 * 1e-3;
                if let Some(c) = support_centre(&r, t) {
                    let d = cart_table_zmp(&r, t) - c;
                    let outward = if c.y > 0.5 * p.step_width { d.y } else { -d.y };
                    out[i] = out[i].max(outward);
                    if sway == Sway::Lipm {
                        assert!(d.x.abs() < SOLE[0] && d.y.abs() < SOLE[1], "t = {t}");
                    }
                }
            }
        }
        assert!(out[0] < 1e-5, "pendulum overshoot {}", out[0]);
        assert!(out[1] > 0.01, "sine overshoot {}", out[1]);
        let h = p.com_height - p.com_drop;
        let theory = 0.5 * p.step_width * (PI / (0.5 * p.period)).powi(2) * h / p.gravity;
        assert!((out[1] - theory).abs() < 1e-4, "{} vs {theory}", out[1]);
    }

    #[test]
    fn start_keeps_the_zmp_on_the_feet() {
        // Ramp (both feet down, side by side) and first half step: the
        // pendulum pattern's cart-table ZMP stays within the soles, with
        // their support foot's sole in single support.
        let r = walk();
        let p = params();
        for k in 1..(r.periodic_from() * 1e3) as usize {
            let t = k as f64 * 1e-3;
            let z = cart_table_zmp(&r, t);
            match support_centre(&r, t) {
                Some(c) => {
                    let d = z - c;
                    assert!(d.x.abs() < SOLE[0] && d.y.abs() < SOLE[1], "t = {t}: {d}");
                }
                None => {
                    let left = r.sample(t).left_in_right.translation.vector;
                    assert!(z.x > -SOLE[0] && z.x < left.x.max(0.0) + SOLE[0], "t = {t}");
                    assert!(z.y > -SOLE[1] && z.y < p.step_width + SOLE[1], "t = {t}");
                }
            }
        }
    }
}
