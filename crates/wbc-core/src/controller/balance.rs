//! The stabilizer stage (section 2.2): the desired ZMP of each foot, the
//! foot damping, the stabilizer's correction (eq. 11-20), the stability
//! margins; and the tasks' targets that follow from them.

use nalgebra::{Isometry3, UnitQuaternion, Vector2, Vector3};

use super::reference_state::Samples;
use crate::config::{ConfigError, ControllerConfig};
use crate::margins::MarginTracker;
use crate::reference::ReferenceSample;
use crate::stabilizer::{
    cart_table_zmp, planned_left_share, ContactEstimate, DesiredZmp, FootDamping, FootLoad,
    FootZmp, ForceDifference, Stabilizer, StabilizerOutput,
};
use crate::support_margin::{robot_zmp, SupportMargin};
use crate::task::Targets;
use crate::telemetry::Telemetry;

/// The stabilizer, the foot damping and the margins, with their settings.
#[derive(Debug, Clone)]
pub(crate) struct Balance {
    pub(crate) stabilizer: Stabilizer,
    foot_damping: FootDamping,
    force_difference: ForceDifference,
    margins: MarginTracker,
    /// The margins with stance from `feet.zmp_min_force`; `None` when that is
    /// the stabilizer's threshold, as the same samples then give `margins`.
    robot_margins: Option<MarginTracker>,
    support: SupportMargin,
    desired_zmp: DesiredZmp,
    zmp_margin: f64,
    dt: f64,
}

impl Balance {
    pub(crate) fn new(config: &ControllerConfig) -> Result<Self, ConfigError> {
        let s = &config.stabilizer;
        let stabilizer = Stabilizer::new(s.clone()).map_err(|e| ConfigError::Invalid {
            field: format!("stabilizer.{}", e.field),
            reason: e.reason.into(),
        })?;
        let foot_damping =
            FootDamping::new(s.foot_damping.clone()).map_err(|e| ConfigError::Invalid {
                field: format!("stabilizer.foot_damping.{}", e.field),
                reason: e.reason.into(),
            })?;
        let force_difference =
            ForceDifference::new(s.force_difference.clone()).map_err(|e| ConfigError::Invalid {
                field: format!("stabilizer.force_difference.{}", e.field),
                reason: e.reason.into(),
            })?;
        Ok(Balance {
            stabilizer,
            foot_damping,
            force_difference,
            margins: MarginTracker::new(
                config.feet.sole_length,
                config.feet.sole_width,
                s.min_force,
            ),
            robot_margins: (config.feet.zmp_min_force != s.min_force).then(|| {
                MarginTracker::new(
                    config.feet.sole_length,
                    config.feet.sole_width,
                    config.feet.zmp_min_force,
                )
            }),
            support: SupportMargin::default(),
            desired_zmp: s.desired_zmp,
            zmp_margin: s.zmp_margin,
            dt: config.dt,
        })
    }

    /// One period: the ZMP errors about the desired ZMPs (in the right-foot
    /// frame), the foot damping and the stabilizer, the margins.
    pub(crate) fn update(
        &mut self,
        contact: &ContactEstimate,
        samples: &Samples,
        h_com: f64,
        tel: &mut Telemetry,
    ) -> StabilizerOutput {
        let [zl, zr] = &contact.feet;
        let [pl, pr] = contact.in_right;
        // The reference's cart-table ZMP with each foot as the support: the
        // desired ZMPs and the force difference control's plan.
        let s = [&samples.prev, &samples.now, &samples.next];
        let plan = |left: bool| cart_table_zmp(s, self.dt, left).unwrap_or(samples.now.com.xy());
        let plans = [plan(true), plan(false)];
        let (zd_left, zd_right) = match self.desired_zmp {
            DesiredZmp::FootCentre => (contact.left_centre.xy(), Vector2::zeros()),
            DesiredZmp::Reference => {
                let support = contact.support_polygon(self.zmp_margin);
                (support.project(&plans[0]), support.project(&plans[1]))
            }
        };
        let dz_left = zd_left - pl.xy();
        let dz_right = zd_right - pr.xy();
        // The foot damping counts a foot from `foot_damping.min_force`.
        let load = |z: &FootZmp, pads| FootLoad {
            cop: z.zmp,
            loaded: z.in_contact,
            pads,
        };
        let [yl, yr] = &contact.yielding;
        let loads = [load(yl, contact.pads[0]), load(yr, contact.pads[1])];
        self.foot_damping
            .update(loads, self.stabilizer.enabled(), self.dt);
        // The plan about the foot that carries more: the support foot in
        // single support, either one in double support.
        let plan = plans[usize::from(zl.normal_force <= zr.normal_force)];
        let share = planned_left_share(plan, contact.left_centre.xy());
        self.force_difference.update(
            [zl.normal_force, zr.normal_force],
            [zl.in_contact, zr.in_contact],
            share,
            self.stabilizer.enabled(),
            self.dt,
        );
        let out = self.stabilizer.update(
            dz_left,
            dz_right,
            zl.normal_force,
            zr.normal_force,
            h_com,
            self.dt,
        );
        self.margins
            .update(&contact.in_sole[0], &contact.in_sole[1]);
        if let Some(robot) = &mut self.robot_margins {
            robot.update(&contact.in_sole[0], &contact.in_sole[1]);
        }
        tel.zmp_desired = [[zd_left.x, zd_left.y], [zd_right.x, zd_right.y]];
        tel.zmp_measured = [[pl.x, pl.y], [pr.x, pr.y]];
        tel.normal_force = [zl.normal_force, zr.normal_force];
        tel.in_contact = [zl.in_contact, zr.in_contact];
        let zmp = robot_zmp(&contact.feet, &contact.in_right);
        self.support.update(&contact.support_polygon(0.0), zmp);
        tel.zmp = zmp.map_or([f64::NAN; 2], |z| [z.x, z.y]);
        out
    }

    /// The tasks' targets now and one period ahead: the reference with the
    /// stabilizer's correction and tilt, turned by the feet's compliance.
    pub(crate) fn targets(&self, samples: &Samples, out: &StabilizerOutput) -> (Targets, Targets) {
        let targets = |s: &ReferenceSample| Targets {
            left_in_right: s.left_in_right,
            com: s.com,
            body: s.body,
            com_correction: out.com_correction,
            tilt: out.tilt,
        };
        let angles = self.foot_damping.angles();
        let dz = self.force_difference.offset();
        let raise = |mut t: Targets| {
            t.left_in_right.translation.vector.z += dz;
            t
        };
        (
            comply(raise(targets(&samples.now)), angles),
            comply(raise(targets(&samples.ahead)), angles),
        )
    }

    /// The stabilizer's and the margins' part of the step's telemetry.
    pub(crate) fn record(&self, out: &StabilizerOutput, tel: &mut Telemetry) {
        tel.stabilizer_enabled = self.stabilizer.enabled();
        tel.zmp_error = out.zmp_error.into();
        tel.stabilizer_u = out.u.into();
        tel.com_correction = out.com_correction.into();
        tel.tilt = out.tilt.into();
        tel.stabilizer_fade = out.fade;
        tel.foot_compliance = self.foot_damping.angles().map(|a| [a.x, a.y]);
        tel.foot_height_offset = self.force_difference.offset();
        let nan = f64::NAN;
        tel.mx = self.margins.mx().unwrap_or(nan);
        tel.my = self.margins.my().unwrap_or(nan);
        tel.mx_min = self.margins.mx_min().unwrap_or(nan);
        tel.my_min = self.margins.my_min().unwrap_or(nan);
        let robot = self.robot_margins.as_ref().unwrap_or(&self.margins);
        tel.mx_min_robot = robot.mx_min().unwrap_or(nan);
        tel.my_min_robot = robot.my_min().unwrap_or(nan);
        tel.support_margin = self.support.current().unwrap_or(nan);
        tel.support_margin_min = self.support.min().unwrap_or(nan);
    }
}

/// The targets with each foot turned by its compliance rotation (foot
/// damping): the references are designed in the right sole's nominal frame,
/// which the right foot's rotation turns, so every target seen from the
/// actual right sole turns back by it, and the left foot's turns on top.
fn comply(mut t: Targets, angles: [Vector2<f64>; 2]) -> Targets {
    if angles[0] == Vector2::zeros() && angles[1] == Vector2::zeros() {
        return t;
    }
    let rot = |a: Vector2<f64>| UnitQuaternion::from_scaled_axis(Vector3::new(a.x, a.y, 0.0));
    let (left, right) = (rot(angles[0]), rot(angles[1]));
    let back = right.inverse();
    t.left_in_right = Isometry3::from_parts(
        (back * t.left_in_right.translation.vector).into(),
        back * t.left_in_right.rotation * left,
    );
    t.com = back * t.com;
    t.com_correction = back * t.com_correction;
    t.body = back * t.body;
    t.tilt = back * t.tilt;
    t
}
