//! The reduced cart-table plant, the [`Plant`] of `wbc run` (and the plant
//! `wbc bench` measures with): ideal position servos (the command is the next
//! period's measured q), the robot's kinematics at the measured q (own
//! workspace), which foot is on the ground, and the cart-table ZMP turned into
//! the 8 force readings, with the disturbances of a scenario. It falls when
//! that ZMP leaves the support polygon.
//!
//! The ground frame is the right sole frame at the first measurement. A foot
//! on the ground stays where it is; the other one is placed by the
//! kinematics. With both feet down, the one the kinematics lifts (or would
//! push into the ground) leaves; a foot touches down when its sole comes
//! within [`CONTACT_HEIGHT`] of the ground. Only positions and yaw of the
//! feet enter the ZMP model (the ground is flat; a tilt is seen as a bias).
//! The soles are rigid and the weight is split by the ZMP alone, so the
//! controller's force difference control has nothing to act through here,
//! nor a foot's light load anything to tell the foot damping
//! ([`ReducedPlant::served`]).

use std::sync::Arc;

use crate::kinematics::{forward_kinematics, frame_placement};
use crate::{ConfigError, ControllerConfig, Data, FrameId, KinematicsError, Model};
use nalgebra::{Isometry3, Point3, Vector3};

use super::disturbances::{GroundTilt, Noise, PlantDisturbances};
use super::forces::{self, Feet, FootPlacement, PlantError, PlantOutput};
use super::support::Polygon;
use super::{Fall, FallCause, Plant};

/// A sole this close to the ground (m) is on it.
pub const CONTACT_HEIGHT: f64 = 1e-3;

/// Why the reduced plant could not produce a measurement.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReducedError {
    #[error("{0}")]
    Plant(#[from] PlantError),
    #[error("kinematics: {0}")]
    Kinematics(#[from] KinematicsError),
    #[error("config field '{field}': unknown frame '{frame}'{hint}")]
    UnknownFrame {
        field: &'static str,
        frame: String,
        hint: String,
    },
    #[error("disturbances.payload.link: the model has no link '{0}'{1}")]
    UnknownPayloadLink(String, String),
    #[error("joint positions: {what} (the model has {nq} joints)")]
    BadJoints { what: &'static str, nq: usize },
    #[error("disturbances.{field}: {reason}")]
    BadDisturbance { field: &'static str, reason: String },
    /// A `[[frames.extra]]` entry the model cannot take.
    #[error("{0}")]
    Frames(#[from] ConfigError),
}

/// One measurement.
#[derive(Debug, Clone, Copy)]
pub struct Measurement {
    /// The 8 readings (left 0-3, right 0-3), noise included, N.
    pub forces: [f64; 8],
    /// The cart-table plant's output (before the noise), ground frame.
    pub out: PlantOutput,
    /// Feet on the ground, `[left, right]`.
    pub contact: [bool; 2],
    /// Convex hull of the soles of the feet on the ground.
    pub support: Polygon,
    /// Sensor positions, ground frame (left 0-3, right 0-3).
    pub sensors: [[f64; 2]; 8],
    /// Robot (and payload) CoM, ground frame.
    pub com: [f64; 3],
    /// The right sole frame in the ground frame: maps the controller's
    /// quantities (right-foot frame) to the ground.
    pub right_in_ground: Isometry3<f64>,
}

impl Measurement {
    /// A placeholder until the first measurement.
    fn none() -> Self {
        let out = PlantOutput {
            forces: [0.0; 8],
            zmp: [0.0; 2],
            zmp_reproduced: [0.0; 2],
            cop: [[f64::NAN; 2]; 2],
            left_share: 0.5,
            clamped: false,
        };
        Self {
            forces: [0.0; 8],
            out,
            contact: [true, true],
            support: Polygon::hull(&[[0.0; 2]; 8]),
            sensors: [[0.0; 2]; 8],
            com: [0.0; 3],
            right_in_ground: Isometry3::identity(),
        }
    }
}

/// Joint positions of the model's length, every one finite.
fn check_joints(q: &[f64], nq: usize) -> Result<(), ReducedError> {
    if q.len() != nq {
        return Err(ReducedError::BadJoints {
            what: "wrong length",
            nq,
        });
    }
    if q.iter().any(|v| !v.is_finite()) {
        return Err(ReducedError::BadJoints {
            what: "not finite",
            nq,
        });
    }
    Ok(())
}

/// The reduced plant's state.
pub struct ReducedPlant {
    model: Arc<Model>,
    data: Data,
    right: FrameId,
    left: FrameId,
    right_sensors: FrameId,
    left_sensors: FrameId,
    right_fsr: [[f64; 2]; 4],
    left_fsr: [[f64; 2]; 4],
    /// Half length and half width of the sole rectangle (m).
    sole_half: [f64; 2],
    payload_link: Option<FrameId>,
    payload_mass: f64,
    payload_pos: Vector3<f64>,
    com_offset: Vector3<f64>,
    noise: Option<(Noise, f64)>,
    tilt: GroundTilt,
    dt: f64,
    /// Sole frames in the ground frame, once measured.
    ground: Option<(Isometry3<f64>, Isometry3<f64>)>,
    contact: [bool; 2],
    /// The last three CoM positions, ground frame, and how many are valid.
    history: [[f64; 3]; 3],
    filled: usize,
    /// The closed loop's state ([`Plant`]): the period's index, the measured
    /// joint positions and their measurement, the command, the fall.
    period: u64,
    q: Vec<f64>,
    q_cmd: Vec<f64>,
    measurement: Measurement,
    fall: Option<Fall>,
}

fn yaw(iso: &Isometry3<f64>) -> f64 {
    iso.rotation.euler_angles().2
}

impl ReducedPlant {
    /// `config` as this plant can serve it. Its soles do not sink and the
    /// feet's loads follow the ZMP, whatever their heights, so the force
    /// difference control (which acts through the soles' sinking) would only
    /// drive a foot off the ground: it is turned off. For the same reason a
    /// foot's light load says nothing of how it touches down or lifts off, so
    /// the foot damping counts a foot from the stabilizer's load. Both apply
    /// with and without the stabilizer alike.
    pub fn served(config: &ControllerConfig) -> ControllerConfig {
        let mut cfg = config.clone();
        cfg.stabilizer.force_difference.enabled = false;
        cfg.stabilizer.foot_damping.min_force = None;
        cfg
    }

    /// The plant of `model` with the frames and sensors of `config`, standing
    /// at joint positions `q0` at time 0 (its first measurement; the right sole
    /// there is the ground frame).
    pub fn new(
        model: &Arc<Model>,
        config: &ControllerConfig,
        disturbances: PlantDisturbances,
        q0: &[f64],
    ) -> Result<Self, ReducedError> {
        check_joints(q0, model.nq())?;
        // The frames the configuration declares, as the controller adds them
        // (a model that has them already, identically, is kept as it is).
        let model = &if config.frames.extra.is_empty() {
            Arc::clone(model)
        } else {
            Arc::new(Model::clone(model).with_extra_frames(&config.frames.extra)?)
        };
        disturbances
            .check()
            .map_err(|(field, reason)| ReducedError::BadDisturbance { field, reason })?;
        let frame = |field: &'static str, name: &str| {
            model.frame(name).map_err(|e| ReducedError::UnknownFrame {
                field,
                frame: name.to_string(),
                hint: e.hint,
            })
        };
        let f = &config.frames;
        let (payload_mass, payload_link, payload_pos) = match disturbances.payload {
            None => (0.0, None, [0.0; 3]),
            Some((m, link, p)) => {
                let link = match link {
                    None => None,
                    Some(name) => Some(
                        model
                            .frame(&name)
                            .map_err(|e| ReducedError::UnknownPayloadLink(name.clone(), e.hint))?,
                    ),
                };
                (m, link, p)
            }
        };
        // Checked once here, so that every later split is of a rectangle.
        let probe = |fsr| FootPlacement {
            origin: [0.0; 2],
            yaw: 0.0,
            fsr,
        };
        Feet::new(probe(config.feet.left_fsr), probe(config.feet.right_fsr))?;
        let mut plant = Self {
            data: Data::new(model),
            model: Arc::clone(model),
            right: frame("frames.right_foot", &f.right_foot)?,
            left: frame("frames.left_foot", &f.left_foot)?,
            right_sensors: frame("frames.right_sensors", &f.right_sensors)?,
            left_sensors: frame("frames.left_sensors", &f.left_sensors)?,
            right_fsr: config.feet.right_fsr,
            left_fsr: config.feet.left_fsr,
            sole_half: [0.5 * config.feet.sole_length, 0.5 * config.feet.sole_width],
            payload_link,
            payload_mass,
            payload_pos: Vector3::from(payload_pos),
            com_offset: Vector3::from(disturbances.com_offset),
            noise: disturbances.noise,
            tilt: disturbances.tilt,
            dt: config.dt,
            ground: None,
            contact: [true, true],
            history: [[0.0; 3]; 3],
            filled: 0,
            period: 0,
            q: q0.to_vec(),
            q_cmd: q0.to_vec(),
            measurement: Measurement::none(),
            fall: None,
        };
        plant.measurement = plant.measure(q0, plant.tilt.at(0.0))?;
        Ok(plant)
    }

    /// This period's measurement, in the ground frame.
    pub fn measurement(&self) -> &Measurement {
        &self.measurement
    }

    /// The command applied this period (the last one given to
    /// [`Plant::apply`]; at first, the start posture).
    pub fn command(&self) -> &[f64] {
        &self.q_cmd
    }

    /// The robot's CoM and the left sole's origin in the right sole frame
    /// of this period, m.
    pub fn in_right_foot(&self) -> ([f64; 3], [f64; 3]) {
        let m = &self.measurement;
        let to_right = m.right_in_ground.inverse();
        let c = to_right * Point3::from(m.com);
        let l = to_right * Point3::from(self.ground_feet()[0].translation.vector);
        ([c.x, c.y, c.z], [l.x, l.y, l.z])
    }

    /// The sole frames in the ground frame, `[left, right]`.
    fn ground_feet(&self) -> [Isometry3<f64>; 2] {
        let identity = Isometry3::identity();
        let (right, left) = self.ground.unwrap_or((identity, identity));
        [left, right]
    }

    /// Robot plus payload, kg.
    pub fn mass(&self) -> f64 {
        self.model.total_mass() + self.payload_mass
    }

    /// The readings at joint positions `q` (one call per control period), on
    /// a ground seen tilted by `tilt` (roll, pitch, rad).
    pub fn measure(&mut self, q: &[f64], tilt: [f64; 2]) -> Result<Measurement, ReducedError> {
        forward_kinematics(&self.model, &mut self.data, q)?;
        let root_right = frame_placement(&self.data, self.right, None);
        let right_left = frame_placement(&self.data, self.left, Some(self.right));

        let (g_right, g_left) = match self.ground {
            None => (Isometry3::identity(), right_left),
            Some((g_right, g_left)) => {
                // Right kept, left placed; or left kept, right placed.
                let a = (g_right, g_right * right_left);
                let b = (g_left * right_left.inverse(), g_left);
                let keep_right = match self.contact {
                    [true, true] => a.1.translation.z >= b.0.translation.z,
                    [false, true] => true,
                    [true, false] => false,
                    [false, false] => true,
                };
                if keep_right {
                    a
                } else {
                    b
                }
            }
        };
        self.contact = [
            g_left.translation.z < CONTACT_HEIGHT,
            g_right.translation.z < CONTACT_HEIGHT,
        ];
        if self.contact == [false, false] {
            // Cannot be: the lower foot carries the robot.
            if g_left.translation.z < g_right.translation.z {
                self.contact[0] = true;
            } else {
                self.contact[1] = true;
            }
        }
        self.ground = Some((g_right, g_left));

        // The sensor frames in the ground frame.
        let to_ground = g_right * root_right.inverse();
        let rs = to_ground * frame_placement(&self.data, self.right_sensors, None);
        let ls = to_ground * frame_placement(&self.data, self.left_sensors, None);
        let placement = |iso: &Isometry3<f64>, fsr| FootPlacement {
            origin: [iso.translation.x, iso.translation.y],
            yaw: yaw(iso),
            fsr,
        };
        let feet = Feet::new(
            placement(&ls, self.left_fsr),
            placement(&rs, self.right_fsr),
        )?;
        let sensors = feet.sensors();
        // The support polygon: the sole rectangles of the feet on the ground.
        let [hx, hy] = self.sole_half;
        let mut hull_points = [[0.0; 2]; 8];
        for (k, sole) in [&g_left, &g_right].into_iter().enumerate() {
            for (c, (sx, sy)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
                .into_iter()
                .enumerate()
            {
                let p = sole * Point3::new(sx * hx, sy * hy, 0.0);
                hull_points[4 * k + c] = [p.x, p.y];
            }
        }
        match self.contact {
            [true, false] => hull_points.copy_within(0..4, 4),
            [false, true] => hull_points.copy_within(4..8, 0),
            _ => {}
        }
        let support = Polygon::hull(&hull_points);

        // CoM of the robot as it is (offset) and of its payload.
        let robot_mass = self.model.total_mass();
        let c_robot = to_ground * Point3::from(crate::com::com(&self.data, None)) + self.com_offset;
        let c = if self.payload_mass > 0.0 {
            let p = match self.payload_link {
                Some(link) => {
                    to_ground
                        * frame_placement(&self.data, link, None)
                        * Point3::from(self.payload_pos)
                }
                None => g_right * Point3::from(self.payload_pos),
            };
            (c_robot.coords * robot_mass + p.coords * self.payload_mass)
                / (robot_mass + self.payload_mass)
        } else {
            c_robot.coords
        };
        let c = [c.x, c.y, c.z];
        self.history = [self.history[1], self.history[2], c];
        self.filled = (self.filled + 1).min(3);
        let mut com_acc = [0.0; 3];
        if self.filled == 3 {
            let h = &self.history;
            for (i, a) in com_acc.iter_mut().enumerate() {
                *a = (h[2][i] - 2.0 * h[1][i] + h[0][i]) / (self.dt * self.dt);
            }
        }

        // A tilted ground under a CoM kept vertical: a ZMP bias h tan(angle).
        let [roll, pitch] = tilt;
        let bias = [c[2] * pitch.tan(), -c[2] * roll.tan()];
        let out = forces::fsr_forces(&c, &com_acc, &feet, self.mass(), &bias, self.contact)?;
        let mut forces = out.forces;
        if let Some((rng, std_n)) = self.noise.as_mut() {
            for f in &mut forces {
                *f = (*f + *std_n * rng.normal()).max(0.0);
            }
        }
        Ok(Measurement {
            forces,
            out,
            contact: self.contact,
            support,
            sensors,
            com: c,
            right_in_ground: g_right,
        })
    }
}

impl Plant for ReducedPlant {
    type Error = ReducedError;

    fn dt(&self) -> f64 {
        self.dt
    }

    fn time(&self) -> f64 {
        self.period as f64 * self.dt
    }

    fn measured_q(&self) -> &[f64] {
        &self.q
    }

    fn forces(&self) -> &[f64; 8] {
        &self.measurement.forces
    }

    fn apply(&mut self, q_cmd: &[f64]) -> Result<(), ReducedError> {
        check_joints(q_cmd, self.q.len())?;
        self.q_cmd.copy_from_slice(q_cmd);
        Ok(())
    }

    /// The cart-table tips once its ZMP leaves the support polygon: then the
    /// fall is latched at this period's time, the period ends with no new
    /// measurement, and the plant stays there. Otherwise, ideal servos: the
    /// next period measures this period's command.
    fn advance(&mut self) -> Result<(), ReducedError> {
        if self.fall.is_some() {
            return Ok(());
        }
        let m = &self.measurement;
        if !m.support.contains(&m.out.zmp) {
            self.fall = Some(Fall {
                t: self.time(),
                cause: FallCause::ZmpLeftSupport {
                    zmp: m.out.zmp,
                    contact: m.contact,
                },
            });
            self.period += 1;
            return Ok(());
        }
        let next = self.period + 1;
        let t = next as f64 * self.dt;
        // On a refused measurement the period does not move on.
        let q_cmd = std::mem::take(&mut self.q_cmd);
        let measured = self.measure(&q_cmd, self.tilt.at(t));
        self.q_cmd = q_cmd;
        self.measurement = measured?;
        self.q.copy_from_slice(&self.q_cmd);
        self.period = next;
        Ok(())
    }

    fn fall(&self) -> Option<&Fall> {
        self.fall.as_ref()
    }
}
