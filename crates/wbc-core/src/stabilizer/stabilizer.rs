//! The stabilizer as one object: weighted ZMP error (eq. 11-14) -> NPID
//! (eq. 15-17) -> spherical projection (eq. 18) and body tilt (eq. 20), with a
//! bumpless on/off switch.

use nalgebra::{Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::desired_zmp::DesiredZmp;
use super::foot_damping::FootDampingParams;
use super::force_difference::ForceDifferenceParams;
use super::npid::{Npid2, NpidParams};
use super::sphere::{spherical_projection, tilt_compensation};
use super::zmp::zmp_error;
use super::ParamError;

/// Configuration of the stabilizer.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct StabilizerParams {
    /// NPID of the sagittal (x) ZMP error.
    pub npid_x: NpidParams,
    /// NPID of the lateral (y) ZMP error.
    pub npid_y: NpidParams,
    /// A foot whose normal force is below this (N) does not count in eq. (14).
    pub min_force: f64,
    /// Whether the stabilizer acts at start-up.
    pub enabled: bool,
    /// Time (s) for the output to fade fully out when disabled, or in when
    /// enabled; 0 switches at once.
    pub fade_time: f64,
    /// Where the desired ZMP of eq. (11)-(12) comes from.
    pub desired_zmp: DesiredZmp,
    /// Distance (m) the desired ZMP keeps inside the support polygon (the
    /// sensor rectangles of the feet in contact): the stabilizer acts before
    /// a foot tips, not after.
    pub zmp_margin: f64,
    /// Feet that yield to an edge load (ankle damping), so they settle on
    /// uneven ground.
    pub foot_damping: FootDampingParams,
    /// The feet's relative height yielding to the planned split of the
    /// weight, so a landing foot takes its load as planned.
    pub force_difference: ForceDifferenceParams,
}

impl Default for StabilizerParams {
    fn default() -> Self {
        Self {
            npid_x: NpidParams::default(),
            npid_y: NpidParams::default(),
            // HOAP-3's own ZMP sheet ignores readings below 10 N.
            min_force: 10.0,
            enabled: true,
            fade_time: 0.5,
            desired_zmp: DesiredZmp::Reference,
            zmp_margin: 0.01,
            foot_damping: FootDampingParams::default(),
            force_difference: ForceDifferenceParams::default(),
        }
    }
}

impl StabilizerParams {
    /// The load from which the foot damping counts a foot as loaded.
    pub fn foot_damping_force(&self) -> f64 {
        self.foot_damping.min_force.unwrap_or(self.min_force)
    }

    /// Checks every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.npid_x.validate().map_err(|e| e.within("npid_x"))?;
        self.npid_y.validate().map_err(|e| e.within("npid_y"))?;
        if !(self.min_force.is_finite() && self.min_force >= 0.0) {
            return Err(ParamError::new("min_force", "must be finite and >= 0"));
        }
        if !(self.fade_time.is_finite() && self.fade_time >= 0.0) {
            return Err(ParamError::new("fade_time", "must be finite and >= 0"));
        }
        if !(self.zmp_margin.is_finite() && self.zmp_margin >= 0.0) {
            return Err(ParamError::new("zmp_margin", "must be finite and >= 0"));
        }
        self.foot_damping
            .validate()
            .map_err(|e| e.within("foot_damping"))?;
        self.force_difference
            .validate()
            .map_err(|e| e.within("force_difference"))?;
        Ok(())
    }
}

/// What the stabilizer adds to the tasks this period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilizerOutput {
    /// Weighted ZMP error `eps_Z` of eq. (13) (m).
    pub zmp_error: Vector2<f64>,
    /// Applied NPID output `u_Z` of eq. (15), after the on/off fade (m).
    pub u: Vector2<f64>,
    /// `eps_SP` of eq. (18), to add to the CoM error (eq. 19) (m).
    pub com_correction: Vector3<f64>,
    /// Rotation-vector increment (roll, pitch, 0) of eq. (20) for the body
    /// orientation error (rad).
    pub tilt: Vector3<f64>,
    /// Fade factor in [0, 1] applied to the NPID output.
    pub fade: f64,
}

impl Default for StabilizerOutput {
    fn default() -> Self {
        Self {
            zmp_error: Vector2::zeros(),
            u: Vector2::zeros(),
            com_correction: Vector3::zeros(),
            tilt: Vector3::zeros(),
            fade: 0.0,
        }
    }
}

/// ZMP stabilizer state: the two NPID axes and the on/off fade.
///
/// Switching is bumpless: the NPID output is multiplied by a fade factor that
/// moves linearly towards 1 when active and towards 0 when not, at the rate
/// `1 / fade_time`. While inactive the integrals are frozen, but the
/// proportional and derivative parts keep tracking the error so that no
/// derivative kick appears when it resumes. The stabilizer is inactive when
/// disabled and also when neither foot carries `min_force` (no contact: the
/// stabilizer then contributes nothing, after the fade). At a switch the
/// applied output `u` changes per step by at most
/// `dt / fade_time * output_limit` plus the change of the raw NPID output.
#[derive(Clone, Debug)]
pub struct Stabilizer {
    params: StabilizerParams,
    npid: Npid2,
    enabled: bool,
    fade: f64,
    output: StabilizerOutput,
}

impl Default for Stabilizer {
    fn default() -> Self {
        let params = StabilizerParams::default();
        let on = params.enabled;
        Self {
            params,
            npid: Npid2::default(),
            enabled: on,
            fade: 0.0,
            output: StabilizerOutput::default(),
        }
    }
}

impl Stabilizer {
    /// A stabilizer at rest. Enabled or not, its output starts at zero and fades
    /// in over `fade_time` once on and in contact: a controller taking over a
    /// standing robot does not kick it.
    pub fn new(params: StabilizerParams) -> Result<Self, ParamError> {
        params.validate()?;
        let on = params.enabled;
        Ok(Self {
            npid: Npid2::new(params.npid_x.clone(), params.npid_y.clone())?,
            params,
            enabled: on,
            fade: 0.0,
            output: StabilizerOutput::default(),
        })
    }

    /// The parameters in use (`enabled` there is the start-up value).
    pub fn params(&self) -> &StabilizerParams {
        &self.params
    }

    /// Replaces the parameters while running. The NPID state is kept and the
    /// `enabled` flag is applied through the fade, so nothing jumps.
    pub fn set_params(&mut self, params: StabilizerParams) -> Result<(), ParamError> {
        // Checked whole first, so a bad field changes nothing.
        params.validate()?;
        self.npid
            .x
            .set_params(params.npid_x.clone())
            .map_err(|e| e.within("npid_x"))?;
        self.npid
            .y
            .set_params(params.npid_y.clone())
            .map_err(|e| e.within("npid_y"))?;
        self.enabled = params.enabled;
        self.params = params;
        Ok(())
    }

    /// Switches the stabilizer on or off; the output fades over `fade_time`.
    pub fn set_enabled(&mut self, enabled: bool) {
        self.enabled = enabled;
    }

    /// Whether the stabilizer is switched on (it may still be fading).
    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// Current fade factor in [0, 1].
    pub fn fade(&self) -> f64 {
        self.fade
    }

    /// The NPID axes (integral, filtered derivative...).
    pub fn npid(&self) -> &Npid2 {
        &self.npid
    }

    /// The output of the last update.
    pub fn output(&self) -> &StabilizerOutput {
        &self.output
    }

    /// Back to rest: NPID state cleared, fade at its on/off end value.
    pub fn reset(&mut self) {
        self.npid.reset();
        self.fade = if self.enabled { 1.0 } else { 0.0 };
        self.output = StabilizerOutput {
            fade: self.fade,
            ..StabilizerOutput::default()
        };
    }

    /// One control period.
    ///
    /// `dz_left`, `dz_right`: ZMP errors of eq. (11)-(12) (desired minus
    /// measured, each in its sole frame); `f_left`, `f_right`: normal forces
    /// (N); `h_com`: CoM height, the sphere radius of eq. (18) (m); `dt` (s).
    /// A foot below `min_force` does not count. A non-positive or non-finite
    /// `dt` returns the previous output unchanged.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn update(
        &mut self,
        dz_left: Vector2<f64>,
        dz_right: Vector2<f64>,
        f_left: f64,
        f_right: f64,
        h_com: f64,
        dt: f64,
    ) -> StabilizerOutput {
        if !(dt.is_finite() && dt > 0.0) {
            return self.output;
        }
        let gate = |f: f64| if f >= self.params.min_force { f } else { 0.0 };
        let (fl, fr) = (gate(f_left), gate(f_right));
        let in_contact = fl > 0.0 || fr > 0.0;
        let error = zmp_error(dz_left, dz_right, fl, fr);

        let active = self.enabled && in_contact;
        let raw = if active {
            self.npid.update(error, dt)
        } else {
            self.npid.update_frozen(error, dt)
        };

        let rate = if self.params.fade_time > 0.0 {
            dt / self.params.fade_time
        } else {
            f64::INFINITY
        };
        self.fade = if active {
            (self.fade + rate).min(1.0)
        } else {
            (self.fade - rate).max(0.0)
        };

        let u = raw * self.fade;
        self.output = StabilizerOutput {
            zmp_error: error,
            u,
            com_correction: spherical_projection(u, h_com),
            tilt: tilt_compensation(u, h_com),
            fade: self.fade,
        };
        self.output
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const H: f64 = 0.28;
    const DT: f64 = 0.001;

    fn params() -> StabilizerParams {
        let axis = NpidParams {
            kp: 1.0,
            kd: 0.0,
            ki: 2.0,
            alpha1: 1.0,
            delta1: 0.01,
            alpha2: 1.0,
            delta2: 0.01,
            integral_limit: 0.02,
            output_limit: 0.04,
            derivative_filter_hz: 0.0,
            ..NpidParams::default()
        };
        StabilizerParams {
            npid_x: axis.clone(),
            npid_y: axis,
            min_force: 10.0,
            enabled: true,
            fade_time: 0.2,
            ..StabilizerParams::default()
        }
    }

    #[test]
    fn chain_matches_the_equations() {
        // No fade: the output is the equations' from the first step.
        let mut s = Stabilizer::new(StabilizerParams {
            fade_time: 0.0,
            ..params()
        })
        .expect("valid");
        // Left 30 N, right 10 N: eps = 0.75 * dl + 0.25 * dr.
        let dl = Vector2::new(0.02, -0.01);
        let dr = Vector2::new(-0.02, 0.03);
        let out = s.update(dl, dr, 30.0, 10.0, H, DT);
        let e = Vector2::new(0.01, 0.0);
        assert!((out.zmp_error - e).norm() < 1e-15);
        // kp = 1, ki = 2: u = e + 2 e dt.
        let u = e * (1.0 + 2.0 * DT);
        assert!((out.u - u).norm() < 1e-15);
        assert!((out.com_correction - spherical_projection(u, H)).norm() < 1e-15);
        assert!((out.tilt - tilt_compensation(u, H)).norm() < 1e-15);
        assert!(out.tilt.y > 0.0);
        assert_eq!(out.fade, 1.0);
    }

    #[test]
    fn forces_below_threshold_do_not_count() {
        let mut s = Stabilizer::new(params()).expect("valid");
        let dl = Vector2::new(0.02, 0.0);
        let dr = Vector2::new(0.0, 0.01);
        // Left at 5 N is below 10 N: only the right foot counts.
        let out = s.update(dl, dr, 5.0, 50.0, H, DT);
        assert!((out.zmp_error - dr).norm() < 1e-15);
    }

    #[test]
    fn disable_fades_out_within_a_bound_per_step() {
        let p = params();
        let mut s = Stabilizer::new(p.clone()).expect("valid");
        let dz = Vector2::new(0.015, -0.01);
        for _ in 0..3000 {
            s.update(dz, dz, 40.0, 40.0, H, DT);
        }
        let before = *s.output();
        assert!(before.u.x > 0.03 && before.u.y < -0.02);
        let integral = s.npid().x.integral();

        s.set_enabled(false);
        assert!(!s.enabled());
        // Per step the output may move by at most dt / fade_time * output_limit.
        let bound = DT / p.fade_time * p.npid_x.output_limit + 1e-12;
        let mut prev = before;
        let steps = (p.fade_time / DT).round() as usize + 5;
        for _ in 0..steps {
            let out = s.update(dz, dz, 40.0, 40.0, H, DT);
            assert!((out.u - prev.u).amax() <= bound);
            assert!((out.com_correction - prev.com_correction).amax() <= bound);
            prev = out;
        }
        assert_eq!(s.fade(), 0.0);
        assert_eq!(prev.u, Vector2::zeros());
        assert_eq!(prev.com_correction, Vector3::zeros());
        assert_eq!(prev.tilt, Vector3::zeros());
        // The integral was frozen while disabled.
        assert_eq!(s.npid().x.integral(), integral);

        // Back on: ramps up with the same bound and returns to the old output.
        s.set_enabled(true);
        for _ in 0..steps {
            let out = s.update(dz, dz, 40.0, 40.0, H, DT);
            assert!((out.u - prev.u).amax() <= bound);
            assert!((out.com_correction - prev.com_correction).amax() <= bound);
            prev = out;
        }
        assert_eq!(s.fade(), 1.0);
        assert!((prev.u - before.u).amax() < 1e-12);
    }

    #[test]
    fn half_way_through_the_fade_the_output_is_halved() {
        let mut s = Stabilizer::new(params()).expect("valid");
        let dz = Vector2::new(0.01, 0.0);
        for _ in 0..2000 {
            s.update(dz, dz, 40.0, 40.0, H, DT);
        }
        let full = s.output().u.x;
        s.set_enabled(false);
        for _ in 0..100 {
            s.update(dz, dz, 40.0, 40.0, H, DT);
        }
        assert!((s.fade() - 0.5).abs() < 1e-9);
        assert!((s.output().u.x - 0.5 * full).abs() < 1e-9);
    }

    #[test]
    fn zero_fade_time_switches_at_once() {
        let mut p = params();
        p.fade_time = 0.0;
        let mut s = Stabilizer::new(p).expect("valid");
        let dz = Vector2::new(0.01, 0.0);
        s.update(dz, dz, 40.0, 40.0, H, DT);
        s.set_enabled(false);
        assert_eq!(s.update(dz, dz, 40.0, 40.0, H, DT).u, Vector2::zeros());
    }

    #[test]
    fn no_contact_contributes_nothing() {
        let mut s = Stabilizer::new(params()).expect("valid");
        let dz = Vector2::new(0.01, 0.01);
        for _ in 0..500 {
            s.update(dz, dz, 40.0, 40.0, H, DT);
        }
        let i = s.npid().y.integral();
        for _ in 0..300 {
            s.update(dz, dz, 0.0, 0.0, H, DT);
        }
        let out = *s.output();
        assert_eq!(out.zmp_error, Vector2::zeros());
        assert_eq!(out.u, Vector2::zeros());
        assert_eq!(s.npid().y.integral(), i);
    }

    #[test]
    fn starting_disabled_outputs_zero() {
        let mut p = params();
        p.enabled = false;
        let mut s = Stabilizer::new(p).expect("valid");
        let out = s.update(Vector2::new(0.02, 0.0), Vector2::zeros(), 40.0, 0.0, H, DT);
        assert_eq!(out.u, Vector2::zeros());
        assert_eq!(out.com_correction, Vector3::zeros());
        // The error is still reported.
        assert!((out.zmp_error.x - 0.02).abs() < 1e-15);
    }

    #[test]
    fn bad_dt_holds_and_reset_clears() {
        let mut s = Stabilizer::new(params()).expect("valid");
        let dz = Vector2::new(0.01, 0.0);
        let a = s.update(dz, dz, 40.0, 40.0, H, DT);
        let b = s.update(dz * 3.0, dz, 40.0, 40.0, H, f64::NAN);
        assert_eq!(a, b);
        s.reset();
        assert_eq!(s.output().u, Vector2::zeros());
        assert_eq!(s.npid().x.integral(), 0.0);
    }

    #[test]
    fn invalid_params_are_rejected_by_name() {
        let mut p = params();
        p.npid_y.delta2 = -1.0;
        let e = Stabilizer::new(p).expect_err("invalid");
        assert_eq!(e.field, "npid_y.delta2");
        let mut p = params();
        p.fade_time = f64::NAN;
        assert_eq!(Stabilizer::new(p).expect_err("invalid").field, "fade_time");
    }

    #[test]
    fn params_parse_from_toml() {
        let p: StabilizerParams =
            toml::from_str("enabled = false\nfade_time = 1.0\n[npid_x]\nkp = 2.0\n")
                .expect("parses");
        assert!(!p.enabled);
        assert_eq!(p.npid_x.kp, 2.0);
        assert_eq!(p.npid_y, NpidParams::default());
        assert!(toml::from_str::<StabilizerParams>("enable = true").is_err());
    }
}
