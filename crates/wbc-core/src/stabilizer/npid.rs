//! Nonlinear PID of eq. (15)-(17), one axis at a time, with the safeguards a
//! real loop needs: integral clamp with conditional integration (anti-windup),
//! output saturation and a first-order low-pass on the derivative.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use super::ParamError;

/// Which way the fast terms (proportional, derivative) of eq. (15) push the CoM.
///
/// With `e = desired - measured` ZMP, `Static` moves the CoM towards the
/// desired ZMP (the printed paper: ZMP ahead, CoM back); `Dynamic` moves it
/// the other way, which accelerates it towards the ZMP excess and so brings the
/// ZMP back at once through `p = c - (h/g) c''` (the published stabilizers'
/// sign for fast feedback; see docs/stabilizer.md for the closed loop).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FastSign {
    /// `u = + (k_p(e) e + k_d(de) de) + k_i int(e)`: eq. (15) as printed.
    #[default]
    Static,
    /// `u = - (k_p(e) e + k_d(de) de) + k_i int(e)`: the integral keeps the static sign.
    Dynamic,
}

impl FastSign {
    fn factor(self) -> f64 {
        match self {
            FastSign::Static => 1.0,
            FastSign::Dynamic => -1.0,
        }
    }
}

/// Gains and limits of one NPID axis.
///
/// The error is a ZMP error in m and the output a CoM displacement in m, so
/// `kp` is dimensionless, `kd` is in s and `ki` in 1/s. Note that with
/// `alpha1 < 1` the effective proportional gain below `delta1` is
/// `kp * delta1^(alpha1 - 1)`, larger than `kp` for thresholds under 1 m.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct NpidParams {
    /// Proportional gain `k_p` of eq. (16).
    pub kp: f64,
    /// Derivative gain `k_d` of eq. (17).
    pub kd: f64,
    /// Constant integral gain `k_i` of eq. (15).
    pub ki: f64,
    /// Proportional nonlinearity exponent `alpha_1` of eq. (16) (paper: 0.5..1).
    pub alpha1: f64,
    /// Proportional activation threshold `delta_1` of eq. (16), in m (> 0).
    pub delta1: f64,
    /// Derivative nonlinearity exponent `alpha_2` of eq. (17) (paper: 1..1.5).
    pub alpha2: f64,
    /// Derivative activation threshold `delta_2` of eq. (17), in m/s (> 0).
    pub delta2: f64,
    /// Bound on the integral term `k_i * integral(e)`, in output units (m).
    pub integral_limit: f64,
    /// Bound on the output `u_Z`, in m.
    pub output_limit: f64,
    /// Cut-off of the derivative low-pass, in Hz; 0 disables the filter.
    pub derivative_filter_hz: f64,
    /// Cut-off of a low-pass on the error the proportional term sees, in Hz;
    /// 0 disables it. A fast ZMP feedback on a stiff robot must not reach the
    /// servo and contact modes.
    pub proportional_filter_hz: f64,
    /// Sign of the proportional and derivative terms.
    pub fast_sign: FastSign,
}

impl Default for NpidParams {
    fn default() -> Self {
        Self {
            kp: 0.3,
            kd: 0.005,
            ki: 1.0,
            alpha1: 0.75,
            delta1: 0.005,
            alpha2: 1.25,
            delta2: 0.05,
            integral_limit: 0.03,
            output_limit: 0.04,
            derivative_filter_hz: 20.0,
            proportional_filter_hz: 0.0,
            fast_sign: FastSign::Static,
        }
    }
}

fn check(ok: bool, field: &str, reason: &'static str) -> Result<(), ParamError> {
    if ok {
        Ok(())
    } else {
        Err(ParamError::new(field, reason))
    }
}

impl NpidParams {
    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        let finite_nonneg = |x: f64| x.is_finite() && x >= 0.0;
        let finite_pos = |x: f64| x.is_finite() && x > 0.0;
        check(finite_nonneg(self.kp), "kp", "must be finite and >= 0")?;
        check(finite_nonneg(self.kd), "kd", "must be finite and >= 0")?;
        check(finite_nonneg(self.ki), "ki", "must be finite and >= 0")?;
        check(finite_pos(self.alpha1), "alpha1", "must be finite and > 0")?;
        check(finite_pos(self.delta1), "delta1", "must be finite and > 0")?;
        check(finite_pos(self.alpha2), "alpha2", "must be finite and > 0")?;
        check(finite_pos(self.delta2), "delta2", "must be finite and > 0")?;
        check(
            finite_nonneg(self.integral_limit),
            "integral_limit",
            "must be finite and >= 0",
        )?;
        check(
            finite_nonneg(self.output_limit),
            "output_limit",
            "must be finite and >= 0",
        )?;
        check(
            finite_nonneg(self.derivative_filter_hz),
            "derivative_filter_hz",
            "must be finite and >= 0",
        )?;
        check(
            finite_nonneg(self.proportional_filter_hz),
            "proportional_filter_hz",
            "must be finite and >= 0",
        )?;
        Ok(())
    }
}

/// Time-varying gain of eq. (16) (and, with `k_d`, `alpha_2`, `delta_2`, of
/// eq. (17)): `k |x|^(alpha-1)` above the threshold, `k delta^(alpha-1)` at or
/// below it, so the gain is continuous at `|x| = delta` and bounded near zero.
///
/// Only in the degenerate case `x = 0`, `delta <= 0` (rejected by
/// [`NpidParams::validate`]) is the printed formula undefined; the function
/// then returns `k` for `alpha = 1` and 0 otherwise, which keeps the product
/// `gain * x` at its limit, 0, instead of producing NaN.
pub fn nonlinear_gain(k: f64, x: f64, alpha: f64, delta: f64) -> f64 {
    let base = x.abs().max(delta);
    if base > 0.0 {
        // A term switched off (k = 0, as HOAP-3's k_d) is k itself, without
        // the power's cost, where the power cannot overflow (an exponent in
        // [-1, 1] of a finite normal base): k times a finite power.
        let e = alpha - 1.0;
        if k == 0.0 && base.is_finite() && base >= f64::MIN_POSITIVE && (-1.0..=1.0).contains(&e) {
            return k;
        }
        k * base.powf(e)
    } else if alpha == 1.0 {
        k
    } else {
        0.0
    }
}

/// Share of the gap closed per period by a first-order low-pass of cut-off
/// `hz` (backward Euler of `RC = 1 / (2 pi hz)`); 1, no filter, for `hz = 0`.
fn low_pass_share(hz: f64, dt: f64) -> f64 {
    if hz > 0.0 && hz.is_finite() {
        let rc = 1.0 / (2.0 * std::f64::consts::PI * hz);
        dt / (dt + rc)
    } else {
        1.0
    }
}

/// Symmetric saturation that cannot panic (a NaN limit means no limit).
pub(crate) fn saturate(x: f64, limit: f64) -> f64 {
    let l = limit.abs();
    if x > l {
        l
    } else if x < -l {
        -l
    } else {
        x
    }
}

/// State of one NPID axis: eq. (15) with the gains of eq. (16)-(17).
#[derive(Clone, Debug)]
pub struct Npid {
    params: NpidParams,
    /// Integral term `k_i * integral(e)`, already in output units.
    integral: f64,
    previous_error: f64,
    has_previous: bool,
    filtered_derivative: f64,
    /// Low-passed error seen by the proportional term.
    filtered_error: f64,
    output: f64,
    /// The period the filters' shares (derivative, proportional) were
    /// computed for: the same period every step, so two divisions each
    /// computed once, not every step.
    filter_dt: f64,
    shares: (f64, f64),
}

impl Default for Npid {
    fn default() -> Self {
        Self::from_valid(NpidParams::default())
    }
}

impl Npid {
    /// A controller at rest with checked parameters.
    pub fn new(params: NpidParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self::from_valid(params))
    }

    fn from_valid(params: NpidParams) -> Self {
        Self {
            params,
            integral: 0.0,
            previous_error: 0.0,
            has_previous: false,
            filtered_derivative: 0.0,
            filtered_error: 0.0,
            output: 0.0,
            filter_dt: f64::NAN,
            shares: (1.0, 1.0),
        }
    }

    /// The parameters in use.
    pub fn params(&self) -> &NpidParams {
        &self.params
    }

    /// Replaces the gains while running; the state is kept, and the integral
    /// term is re-clamped to the new limit so the output stays bounded.
    pub fn set_params(&mut self, params: NpidParams) -> Result<(), ParamError> {
        params.validate()?;
        self.integral = saturate(self.integral, params.integral_limit);
        self.params = params;
        // The filters' shares follow the new cut-offs from the next step.
        self.filter_dt = f64::NAN;
        Ok(())
    }

    /// Back to rest: no integral, no derivative history, zero output.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.previous_error = 0.0;
        self.has_previous = false;
        self.filtered_derivative = 0.0;
        self.filtered_error = 0.0;
        self.output = 0.0;
    }

    /// Integral term `k_i * integral(e)` (m).
    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// Low-pass filtered error derivative (m/s).
    pub fn filtered_derivative(&self) -> f64 {
        self.filtered_derivative
    }

    /// Last output (m).
    pub fn output(&self) -> f64 {
        self.output
    }

    /// One control period of eq. (15): `u = k_p(e) e + k_d(de) de + k_i int(e)`.
    ///
    /// A non-finite error or a non-positive/non-finite `dt` leaves the state
    /// untouched and returns the previous output.
    pub fn update(&mut self, error: f64, dt: f64) -> f64 {
        self.step(error, dt, true)
    }

    /// Same as [`Npid::update`] but with the integral held: the proportional
    /// and derivative parts keep tracking the error so that resuming later
    /// causes no derivative kick.
    pub fn update_frozen(&mut self, error: f64, dt: f64) -> f64 {
        self.step(error, dt, false)
    }

    fn step(&mut self, error: f64, dt: f64, integrate: bool) -> f64 {
        if !(error.is_finite() && dt.is_finite() && dt > 0.0) {
            return self.output;
        }
        let p = &self.params;
        // The first sample has no history: a zero derivative avoids a kick.
        let raw_derivative = if self.has_previous {
            (error - self.previous_error) / dt
        } else {
            0.0
        };
        if dt.to_bits() != self.filter_dt.to_bits() {
            self.filter_dt = dt;
            self.shares = (
                low_pass_share(p.derivative_filter_hz, dt),
                low_pass_share(p.proportional_filter_hz, dt),
            );
        }
        let (a, b) = self.shares;
        let d_filt = self.filtered_derivative + a * (raw_derivative - self.filtered_derivative);
        let e_filt = self.filtered_error + b * (error - self.filtered_error);

        let sign = p.fast_sign.factor();
        let prop = sign * nonlinear_gain(p.kp, e_filt, p.alpha1, p.delta1) * e_filt;
        let deriv = sign * nonlinear_gain(p.kd, d_filt, p.alpha2, p.delta2) * d_filt;

        let mut integral = self.integral;
        if integrate {
            let increment = p.ki * error * dt;
            let candidate = saturate(integral + increment, p.integral_limit);
            let unsaturated = prop + deriv + candidate;
            // Conditional integration: never wind further into a saturated output.
            let winding = unsaturated.abs() > p.output_limit && increment * unsaturated > 0.0;
            if !winding {
                integral = candidate;
            }
        }

        let out = saturate(prop + deriv + integral, p.output_limit);
        if !(out.is_finite() && d_filt.is_finite() && e_filt.is_finite()) {
            return self.output;
        }
        self.integral = integral;
        self.filtered_derivative = d_filt;
        self.filtered_error = e_filt;
        self.previous_error = error;
        self.has_previous = true;
        self.output = out;
        out
    }
}

/// Two independent NPID axes for the x and y components of the ZMP error.
#[derive(Clone, Debug, Default)]
pub struct Npid2 {
    /// Sagittal axis.
    pub x: Npid,
    /// Lateral axis.
    pub y: Npid,
}

impl Npid2 {
    /// Both axes at rest.
    pub fn new(x: NpidParams, y: NpidParams) -> Result<Self, ParamError> {
        Ok(Self {
            x: Npid::new(x).map_err(|e| e.within("npid_x"))?,
            y: Npid::new(y).map_err(|e| e.within("npid_y"))?,
        })
    }

    /// Eq. (15) on each axis.
    pub fn update(&mut self, error: Vector2<f64>, dt: f64) -> Vector2<f64> {
        Vector2::new(self.x.update(error.x, dt), self.y.update(error.y, dt))
    }

    /// Eq. (15) on each axis with the integrals held.
    pub fn update_frozen(&mut self, error: Vector2<f64>, dt: f64) -> Vector2<f64> {
        Vector2::new(
            self.x.update_frozen(error.x, dt),
            self.y.update_frozen(error.y, dt),
        )
    }

    /// Both axes back to rest.
    pub fn reset(&mut self) {
        self.x.reset();
        self.y.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(kp: f64, kd: f64, ki: f64) -> NpidParams {
        NpidParams {
            kp,
            kd,
            ki,
            alpha1: 1.0,
            delta1: 1.0,
            alpha2: 1.0,
            delta2: 1.0,
            integral_limit: 1e3,
            output_limit: 1e3,
            derivative_filter_hz: 0.0,
            ..NpidParams::default()
        }
    }

    #[test]
    fn proportional_gain_around_its_threshold() {
        // alpha1 = 0.75, delta1 = 0.01: below and at the threshold the gain is
        // kp * 0.01^-0.25 = 2 * 3.16227766... ; above it 2 * 0.04^-0.25 = 2 * 2.2360679...
        let below = nonlinear_gain(2.0, 0.005, 0.75, 0.01);
        let at = nonlinear_gain(2.0, 0.01, 0.75, 0.01);
        let above = nonlinear_gain(2.0, -0.04, 0.75, 0.01);
        assert!((below - 2.0 * 10f64.sqrt()).abs() < 1e-12);
        assert!((at - 2.0 * 10f64.sqrt()).abs() < 1e-12);
        assert!((above - 2.0 * 5f64.sqrt()).abs() < 1e-12);
        assert!((nonlinear_gain(2.0, 0.0, 0.75, 0.01) - below).abs() < 1e-15);
    }

    #[test]
    fn derivative_gain_around_its_threshold() {
        // alpha2 = 1.5, delta2 = 0.04: 3 * 0.04^0.5 = 0.6 at and below, 3 * 0.09^0.5 = 0.9 above.
        assert!((nonlinear_gain(3.0, 0.01, 1.5, 0.04) - 0.6).abs() < 1e-12);
        assert!((nonlinear_gain(3.0, -0.04, 1.5, 0.04) - 0.6).abs() < 1e-12);
        assert!((nonlinear_gain(3.0, 0.09, 1.5, 0.04) - 0.9).abs() < 1e-12);
        // Just above the threshold the gain is continuous.
        assert!((nonlinear_gain(3.0, 0.04 + 1e-12, 1.5, 0.04) - 0.6).abs() < 1e-10);
    }

    #[test]
    fn degenerate_gain_is_finite() {
        assert_eq!(nonlinear_gain(2.0, 0.0, 0.75, 0.0), 0.0);
        assert_eq!(nonlinear_gain(2.0, 0.0, 1.0, 0.0), 2.0);
        assert!(nonlinear_gain(2.0, f64::NAN, 0.75, 0.01).is_finite());
    }

    #[test]
    fn linear_pid_on_a_known_sequence() {
        // kp = 2, kd = 0.1, ki = 10, dt = 0.01, errors 1, 2, 2, 0.
        let mut c = Npid::new(linear(2.0, 0.1, 10.0)).expect("valid");
        let dt = 0.01;
        // k=1: P 2, D 0 (no history), I 0.1 -> 2.1
        assert!((c.update(1.0, dt) - 2.1).abs() < 1e-12);
        // k=2: P 4, D 0.1 * 100 = 10, I 0.3 -> 14.3
        assert!((c.update(2.0, dt) - 14.3).abs() < 1e-12);
        // k=3: P 4, D 0, I 0.5 -> 4.5
        assert!((c.update(2.0, dt) - 4.5).abs() < 1e-12);
        // k=4: P 0, D 0.1 * -200 = -20, I 0.5 -> -19.5
        assert!((c.update(0.0, dt) - (-19.5)).abs() < 1e-12);
        assert!((c.integral() - 0.5).abs() < 1e-12);
    }

    #[test]
    fn nonlinear_pid_output() {
        let params = NpidParams {
            kp: 1.0,
            kd: 0.0,
            ki: 0.0,
            alpha1: 0.5,
            delta1: 0.01,
            ..linear(0.0, 0.0, 0.0)
        };
        let mut c = Npid::new(params).expect("valid");
        // |e| = 0.04 > delta1: u = 0.04^0.5 = 0.2.
        assert!((c.update(0.04, 0.001) - 0.2).abs() < 1e-12);
        // |e| = 0.0025 < delta1: u = 0.01^-0.5 * 0.0025 = 0.025.
        assert!((c.update(-0.0025, 0.001) + 0.025).abs() < 1e-12);
    }

    #[test]
    fn integral_is_clamped() {
        let mut params = linear(0.0, 0.0, 10.0);
        params.integral_limit = 0.05;
        let mut c = Npid::new(params).expect("valid");
        for _ in 0..100 {
            c.update(1.0, 0.001);
        }
        // 100 steps of 0.01 would give 1.0; the clamp stops at 0.05.
        assert!((c.integral() - 0.05).abs() < 1e-15);
        assert!((c.output() - 0.05).abs() < 1e-15);
        // Unwinds immediately when the error reverses.
        c.update(-1.0, 0.001);
        assert!((c.integral() - 0.04).abs() < 1e-12);
    }

    #[test]
    fn output_saturates_and_stops_integrating() {
        let mut params = linear(1.0, 0.0, 10.0);
        params.output_limit = 0.31;
        let mut c = Npid::new(params).expect("valid");
        // P = 0.2 and the integral grows by 0.02 per step while P + I stays
        // within 0.31: 0.02, ..., 0.10; the step to 0.12 would pass the limit.
        let mut outs = [0.0; 10];
        for o in outs.iter_mut() {
            *o = c.update(0.2, 0.01);
        }
        assert!((outs[0] - 0.22).abs() < 1e-12);
        assert!((outs[4] - 0.30).abs() < 1e-12);
        assert!(outs.iter().all(|&o| o <= 0.31));
        assert!((c.integral() - 0.1).abs() < 1e-12);
        // A large error saturates the output and does not wind the integral.
        assert!((c.update(5.0, 0.01) - 0.31).abs() < 1e-15);
        assert!((c.integral() - 0.1).abs() < 1e-12);
        // Integrating away from saturation is allowed.
        c.update(-0.1, 0.01);
        assert!((c.integral() - 0.09).abs() < 1e-12);
        assert!((c.update(-100.0, 0.01) + 0.31).abs() < 1e-15);
    }

    #[test]
    fn derivative_is_low_pass_filtered() {
        // Error ramps at 1 m/s; f_c = 10 Hz, dt = 0.01: a = 0.01 / (0.01 + 1/(20 pi)).
        let mut params = linear(0.0, 1.0, 0.0);
        params.derivative_filter_hz = 10.0;
        let mut c = Npid::new(params).expect("valid");
        let dt = 0.01;
        let a = dt / (dt + 1.0 / (20.0 * std::f64::consts::PI));
        c.update(0.0, dt);
        assert_eq!(c.filtered_derivative(), 0.0);
        let mut expected = 0.0;
        for k in 1..=20 {
            c.update(k as f64 * dt, dt);
            expected += a * (1.0 - expected);
            assert!((c.filtered_derivative() - expected).abs() < 1e-12);
        }
        // Closed form of the same recursion: 1 - (1 - a)^20.
        assert!((c.filtered_derivative() - (1.0 - (1.0 - a).powi(20))).abs() < 1e-12);
        assert!((c.output() - c.filtered_derivative()).abs() < 1e-15);
    }

    #[test]
    fn the_filters_follow_a_new_period_and_new_cut_offs() {
        // The shares are kept between steps of the same period: a change of
        // period or of the cut-off (set_params) must still be seen at once.
        let mut params = linear(0.0, 1.0, 0.0);
        params.derivative_filter_hz = 10.0;
        let share = |hz: f64, dt: f64| dt / (dt + 1.0 / (2.0 * std::f64::consts::PI * hz));
        let mut c = Npid::new(params.clone()).expect("valid");
        c.update(0.0, 0.01);
        c.update(0.01, 0.01);
        assert_eq!(c.filtered_derivative(), share(10.0, 0.01));
        // Another period: the ramp's derivative is 1 again (to rounding), the share another.
        let before = c.filtered_derivative();
        c.update(0.03, 0.02);
        let a = share(10.0, 0.02);
        let ramp = (0.03 - 0.01) / 0.02;
        assert_eq!(c.filtered_derivative(), before + a * (ramp - before));
        // New cut-off, same period.
        params.derivative_filter_hz = 2.0;
        c.set_params(params).expect("valid");
        let before = c.filtered_derivative();
        c.update(0.05, 0.02);
        let b = share(2.0, 0.02);
        let ramp = (0.05 - 0.03) / 0.02;
        assert_eq!(c.filtered_derivative(), before + b * (ramp - before));
        // The proportional share likewise (linear P: the output is the
        // low-passed error).
        let mut params = linear(1.0, 0.0, 0.0);
        params.proportional_filter_hz = 5.0;
        let mut c = Npid::new(params.clone()).expect("valid");
        c.update(0.01, 0.01);
        let first = share(5.0, 0.01) * 0.01;
        assert_eq!(c.output(), first);
        params.proportional_filter_hz = 1.0;
        c.set_params(params).expect("valid");
        c.update(0.01, 0.01);
        assert_eq!(c.output(), first + share(1.0, 0.01) * (0.01 - first));
    }

    #[test]
    fn a_zero_gain_is_its_product_bit_for_bit() {
        // The shortcut for k = 0 must give what k * base^(alpha - 1) gives,
        // signed zeros and overflows (0 * inf = NaN) included.
        let product = |k: f64, x: f64, alpha: f64, delta: f64| {
            let base = x.abs().max(delta);
            if base > 0.0 {
                k * base.powf(alpha - 1.0)
            } else if alpha == 1.0 {
                k
            } else {
                0.0
            }
        };
        let xs = [
            0.0,
            1e-9,
            0.003,
            0.2,
            7.0,
            1e10,
            1e300,
            f64::INFINITY,
            f64::NAN,
        ];
        let shapes = [
            (0.75, 0.005),
            (1.25, 0.05),
            (1.0, 0.0),
            (2.0, 1e-3),
            (0.01, 5e-324),
            (40.0, 0.05),
        ];
        for k in [0.0, -0.0, 0.13] {
            for (alpha, delta) in shapes {
                for x in xs {
                    let (got, want) = (
                        nonlinear_gain(k, x, alpha, delta),
                        product(k, x, alpha, delta),
                    );
                    assert_eq!(
                        got.to_bits(),
                        want.to_bits(),
                        "k {k} x {x} alpha {alpha} delta {delta}"
                    );
                }
            }
        }
        // The overflowing cases are there: 0 * inf.
        assert!(nonlinear_gain(0.0, 1e10, 40.0, 0.05).is_nan());
        assert!(nonlinear_gain(0.0, 0.0, 0.01, 5e-324).is_nan());
    }

    #[test]
    fn frozen_update_holds_the_integral() {
        let mut c = Npid::new(linear(1.0, 0.0, 1.0)).expect("valid");
        c.update(0.1, 0.1);
        let i = c.integral();
        let u = c.update_frozen(0.2, 0.1);
        assert_eq!(c.integral(), i);
        assert!((u - (0.2 + i)).abs() < 1e-15);
    }

    #[test]
    fn bad_inputs_hold_the_output() {
        let mut c = Npid::new(linear(1.0, 0.0, 0.0)).expect("valid");
        c.update(0.1, 0.001);
        assert_eq!(c.update(f64::NAN, 0.001), 0.1);
        assert_eq!(c.update(0.3, 0.0), 0.1);
        assert_eq!(c.update(0.3, f64::INFINITY), 0.1);
        c.reset();
        assert_eq!(c.output(), 0.0);
        assert_eq!(c.integral(), 0.0);
    }

    #[test]
    fn invalid_parameters_are_named() {
        let p = NpidParams {
            delta1: 0.0,
            ..NpidParams::default()
        };
        let e = Npid::new(p).expect_err("delta1 = 0 is invalid");
        assert_eq!(e.field, "delta1");
        let e = Npid2::new(
            NpidParams::default(),
            NpidParams {
                kp: -1.0,
                ..NpidParams::default()
            },
        )
        .expect_err("kp < 0 is invalid");
        assert_eq!(e.field, "npid_y.kp");
    }

    #[test]
    fn two_axes_are_independent() {
        let mut c = Npid2::new(linear(1.0, 0.0, 0.0), linear(2.0, 0.0, 0.0)).expect("valid");
        let u = c.update(Vector2::new(0.1, 0.1), 0.001);
        assert!((u - Vector2::new(0.1, 0.2)).norm() < 1e-15);
    }

    #[test]
    fn dynamic_sign_flips_the_fast_terms_only() {
        // kp = 1, kd = 0.1, ki = 2, error ramp 0.01 then 0.02: derivative 10 m/s.
        let run = |sign: FastSign| {
            let mut c = Npid::new(NpidParams {
                fast_sign: sign,
                ..linear(1.0, 0.1, 2.0)
            })
            .expect("valid");
            c.update(0.01, 0.001);
            (c.update(0.02, 0.001), c.integral())
        };
        let (u_static, i_static) = run(FastSign::Static);
        let (u_dynamic, i_dynamic) = run(FastSign::Dynamic);
        // Integral 2 * (0.01 + 0.02) * 1 ms = 6e-5 in both; fast part 0.02 + 0.1 * 10 = 1.02.
        assert!((i_static - 6e-5).abs() < 1e-15 && i_static == i_dynamic);
        assert!((u_static - (1.02 + 6e-5)).abs() < 1e-12, "{u_static}");
        assert!((u_dynamic - (-1.02 + 6e-5)).abs() < 1e-12, "{u_dynamic}");
    }

    #[test]
    fn proportional_low_pass_reaches_63_percent_after_one_time_constant() {
        let hz = 2.0;
        let mut c = Npid::new(NpidParams {
            proportional_filter_hz: hz,
            ..linear(1.0, 0.0, 0.0)
        })
        .expect("valid");
        let rc = 1.0 / (2.0 * std::f64::consts::PI * hz);
        let n = (rc / 1e-4).round() as usize;
        let mut u = 0.0;
        for _ in 0..n {
            u = c.update(1.0, 1e-4);
        }
        // Backward Euler at dt = RC / 796: within 0.1 % of 1 - 1/e.
        assert!((u - (1.0 - (-1.0f64).exp())).abs() < 1e-3, "{u}");
    }

    #[test]
    fn params_parse_from_toml_with_defaults() {
        let p: NpidParams = toml::from_str("kp = 2.0").expect("parses");
        assert_eq!(p.kp, 2.0);
        assert_eq!(p.ki, NpidParams::default().ki);
        assert!(toml::from_str::<NpidParams>("kq = 2.0").is_err());
        let p: NpidParams = toml::from_str("fast_sign = \"dynamic\"").expect("parses");
        assert_eq!(p.fast_sign, FastSign::Dynamic);
        assert!(toml::from_str::<NpidParams>("fast_sign = \"fast\"").is_err());
    }
}
