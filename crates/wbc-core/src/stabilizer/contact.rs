//! Contact and ZMP estimation: each foot's ZMP from its force sensors
//! (eq. 11-12, [`foot_zmp`]), placed in the right-foot frame and in its own
//! sole frame, and the support polygon of the feet in contact.

use nalgebra::{IsometryMatrix3, Point3, Vector2, Vector3};

use super::{foot_zmp, FootZmp, SupportPolygon};
use crate::config::{ConfigError, FeetConfig};
use crate::data::Data;
use crate::kinematics::{frame_position, frame_transform};
use crate::model::FrameId;

/// The feet's frames: the soles (the right one is the reference of every
/// task) and the frames their sensor positions are given in.
#[derive(Debug, Clone, Copy)]
pub struct FootFrames {
    pub right: FrameId,
    pub left: FrameId,
    pub right_sensors: FrameId,
    pub left_sensors: FrameId,
}

impl FootFrames {
    /// Two feet and two sensor frames, and a `body` other than the right
    /// foot (the frame every task is expressed in, where a body task would
    /// have nothing to do); a frame named twice is refused naming the field.
    pub(crate) fn check_distinct(&self, body: FrameId) -> Result<(), ConfigError> {
        let twice = |field: &str, what: &str| ConfigError::Invalid {
            field: field.into(),
            reason: format!("names the same frame as {what}: the controller needs two feet"),
        };
        if self.left == self.right {
            return Err(twice("frames.left_foot", "frames.right_foot"));
        }
        if self.left_sensors == self.right_sensors {
            return Err(twice("frames.left_sensors", "frames.right_sensors"));
        }
        if body == self.right {
            return Err(ConfigError::Invalid {
                field: "frames.body".into(),
                reason: "names the right foot, the frame the tasks are expressed in: the body's orientation there is the foot's own, a task with nothing to do".into(),
            });
        }
        Ok(())
    }
}

/// Lower and upper corners of a foot's pad rectangle, in its sensor frame.
pub type Pads = (Vector2<f64>, Vector2<f64>);

/// What the force sensors tell this step, feet in the order [left, right].
#[derive(Debug, Clone, Copy)]
pub struct ContactEstimate {
    /// Each foot's ZMP in its sensor frame, its normal force and contact.
    pub feet: [FootZmp; 2],
    /// The same, with a foot counted in contact from the foot damping's load.
    pub yielding: [FootZmp; 2],
    /// Each foot's ZMP in the right-foot frame.
    pub in_right: [Vector3<f64>; 2],
    /// Each foot's ZMP about its own sole centre (for the margins, section 2.2.3).
    pub in_sole: [FootZmp; 2],
    /// The sensor frames in the right-foot frame.
    pub sensors_in_right: [IsometryMatrix3<f64>; 2],
    /// The left sole centre in the right-foot frame.
    pub left_centre: Vector3<f64>,
    pub pads: [Pads; 2],
}

impl ContactEstimate {
    /// The sensor rectangles of the feet in contact, shrunk by `margin`, and
    /// their convex hull in the right-foot frame: where the measured ZMP can
    /// be, less the margin kept from tipping.
    pub fn support_polygon(&self, margin: f64) -> SupportPolygon {
        let mut corners = [Vector2::zeros(); 8];
        let mut n = 0;
        for ((foot, (lo, hi)), placement) in
            self.feet.iter().zip(self.pads).zip(&self.sensors_in_right)
        {
            if !foot.in_contact {
                continue;
            }
            let centre = (lo + hi) * 0.5;
            let half = ((hi - lo) * 0.5).map(|h| (h - margin).max(0.0));
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let c = centre + Vector2::new(sx * half.x, sy * half.y);
                corners[n] = placement
                    .transform_point(&Point3::new(c.x, c.y, 0.0))
                    .coords
                    .xy();
                n += 1;
            }
        }
        SupportPolygon::from_points(&corners[..n])
    }
}

/// The sensor layout of both feet; its workspace is its output.
#[derive(Debug, Clone)]
pub struct ContactEstimator {
    frames: FootFrames,
    /// Sensor positions in each foot's sensor frame: [left, right].
    fsr: [[Vector2<f64>; 4]; 2],
    pads: [Pads; 2],
    min_force: f64,
    yield_force: f64,
}

impl ContactEstimator {
    pub fn new(frames: FootFrames, feet: &FeetConfig, min_force: f64, yield_force: f64) -> Self {
        let v2 = |p: &[f64; 2]| Vector2::new(p[0], p[1]);
        let fsr = [
            feet.left_fsr.each_ref().map(v2),
            feet.right_fsr.each_ref().map(v2),
        ];
        ContactEstimator {
            frames,
            pads: [pad_box(&fsr[0]), pad_box(&fsr[1])],
            fsr,
            min_force,
            yield_force,
        }
    }

    pub fn frames(&self) -> &FootFrames {
        &self.frames
    }

    /// `forces`: the 8 normal forces, left sole channels 0-3, then right 0-3.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn estimate(&self, data: &Data, forces: &[f64; 8]) -> ContactEstimate {
        let f = &self.frames;
        let fl = [forces[0], forces[1], forces[2], forces[3]];
        let fr = [forces[4], forces[5], forces[6], forces[7]];
        // Each foot read once, from the lower of the two thresholds.
        let least = self.min_force.min(self.yield_force);
        let read = [
            foot_zmp(&fl, &self.fsr[0], least),
            foot_zmp(&fr, &self.fsr[1], least),
        ];
        let [zl, zr] = read.map(|z| z.counted_from(self.min_force));
        let yielding = read.map(|z| z.counted_from(self.yield_force));
        let r = f.right;
        let sensors_in_right = [
            frame_transform(data, f.left_sensors, Some(r)),
            frame_transform(data, f.right_sensors, Some(r)),
        ];
        // Sensor-frame ZMP -> point in the right-foot frame.
        let in_right = |placement: &IsometryMatrix3<f64>, z: Vector2<f64>| {
            placement
                .transform_point(&Point3::new(z.x, z.y, 0.0))
                .coords
        };
        let left_centre = frame_position(data, f.left, Some(r));
        let pl = in_right(&sensors_in_right[0], zl.zmp);
        let pr = in_right(&sensors_in_right[1], zr.zmp);
        // Margins (section 2.2.3) are deviations from each sole centre, along
        // that sole's axes; the right sole is the reference, so its sensors'
        // placement in it is the one above.
        let in_foot = |sensors_in_foot: &IsometryMatrix3<f64>, z: &FootZmp| {
            let p = sensors_in_foot.transform_point(&Point3::new(z.zmp.x, z.zmp.y, 0.0));
            FootZmp {
                zmp: p.coords.xy(),
                ..*z
            }
        };
        let left_sensors_in_left = frame_transform(data, f.left_sensors, Some(f.left));
        ContactEstimate {
            in_sole: [
                in_foot(&left_sensors_in_left, &zl),
                in_foot(&sensors_in_right[1], &zr),
            ],
            feet: [zl, zr],
            yielding,
            in_right: [pl, pr],
            sensors_in_right,
            left_centre,
            pads: self.pads,
        }
    }
}

/// Lower and upper corners of the rectangle spanned by a foot's sensor pads.
fn pad_box(fsr: &[Vector2<f64>; 4]) -> Pads {
    fsr.iter().fold(
        (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
}
