//! The reduced plant as a whole, shared by `wbc run` and `wbc bench`: ideal
//! position servos (the caller applies q <- q_cmd), the robot's kinematics at
//! the measured q (own workspace), which foot is on the ground, and the
//! cart-table ZMP turned into the 8 force readings, with the disturbances of
//! a scenario.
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

use nalgebra::{Isometry3, Point3, Vector3};
use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::{ControllerConfig, Data, FrameId, KinematicsError, Model};

use super::plant::{self, Feet, FootPlacement, PlantError, PlantOutput};
use super::support::Polygon;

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
}

/// A small deterministic normal generator (SplitMix64 and Box-Muller), so
/// that a seed gives the same noise everywhere.
pub struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // In (0, 1]: never 0, for the logarithm.
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let a = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

/// The disturbances the plant applies (see the scenario schema).
#[derive(Default)]
pub struct PlantDisturbances {
    /// Added to the model's CoM, ground frame, m.
    pub com_offset: [f64; 3],
    /// Extra mass (kg), its link (`None`: the right sole frame) and its
    /// position in that frame (m).
    pub payload: Option<(f64, Option<String>, [f64; 3])>,
    /// Force-sensor noise: generator and standard deviation (N).
    pub noise: Option<(Noise, f64)>,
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
    dt: f64,
    /// Sole frames in the ground frame, once measured.
    ground: Option<(Isometry3<f64>, Isometry3<f64>)>,
    contact: [bool; 2],
    /// The last three CoM positions, ground frame, and how many are valid.
    history: [[f64; 3]; 3],
    filled: usize,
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

    /// The plant of `model` with the frames and sensors of `config`.
    pub fn new(
        model: &Arc<Model>,
        config: &ControllerConfig,
        disturbances: PlantDisturbances,
    ) -> Result<Self, ReducedError> {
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
        Ok(Self {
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
            dt: config.dt,
            ground: None,
            contact: [true, true],
            history: [[0.0; 3]; 3],
            filled: 0,
        })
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
        let c_robot =
            to_ground * Point3::from(wbc_core::com::com(&self.data, None)) + self.com_offset;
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
        let out = plant::fsr_forces(&c, &com_acc, &feet, self.mass(), &bias, self.contact)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_seeded_and_standard() {
        let mut a = Noise::new(7);
        let mut b = Noise::new(7);
        let xs: Vec<f64> = (0..20_000).map(|_| a.normal()).collect();
        assert!(xs
            .iter()
            .zip((0..20_000).map(|_| b.normal()))
            .all(|(x, y)| *x == y));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    fn hoap3() -> (Arc<Model>, ControllerConfig) {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        let model = Arc::new(Model::from_urdf_file(dir.join("hoap3.urdf")).expect("model"));
        let cfg = ControllerConfig::from_toml_file(dir.join("hoap3.toml")).expect("config");
        (model, cfg)
    }

    #[test]
    fn the_served_configuration_differs_in_the_two_sole_settings_alone() {
        let (_, cfg) = hoap3();
        assert!(cfg.stabilizer.force_difference.enabled);
        assert_eq!(cfg.stabilizer.foot_damping.min_force, Some(1.0));
        let served = ReducedPlant::served(&cfg);
        assert!(!served.stabilizer.force_difference.enabled);
        assert_eq!(
            served.stabilizer.foot_damping_force(),
            cfg.stabilizer.min_force
        );
        let mut back = served.clone();
        back.stabilizer.force_difference.enabled = true;
        back.stabilizer.foot_damping.min_force = Some(1.0);
        assert_eq!(back, cfg);
    }

    /// HOAP-3's start posture (models/hoap3.robot.toml).
    fn hoap3_start(model: &Model, cfg: &ControllerConfig) -> Vec<f64> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
        crate::control::initial_posture(model, cfg, &dir.join("hoap3.toml")).expect("posture")
    }

    #[test]
    fn standing_still_puts_the_weight_on_both_feet() -> Result<(), ReducedError> {
        let (model, cfg) = hoap3();
        let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default())?;
        let q = hoap3_start(&model, &cfg);
        let mut m = plant.measure(&q, [0.0; 2])?;
        for _ in 0..3 {
            m = plant.measure(&q, [0.0; 2])?;
        }
        assert_eq!(m.contact, [true, true]);
        let sum: f64 = m.forces.iter().sum();
        assert!((sum - model.total_mass() * plant::G).abs() < 1e-9, "{sum}");
        assert!(m.support.contains(&m.out.zmp), "{:?}", m.out.zmp);
        Ok(())
    }

    #[test]
    fn a_lifted_foot_carries_nothing() -> Result<(), ReducedError> {
        let (model, cfg) = hoap3();
        let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default())?;
        let mut q = hoap3_start(&model, &cfg);
        plant.measure(&q, [0.0; 2])?;
        // Bend the left knee more: the left sole rises.
        let j = model.joint_index("L_LFE_L_KN_joint").expect("knee");
        q[j] += 0.3;
        let m = plant.measure(&q, [0.0; 2])?;
        assert_eq!(m.contact, [false, true]);
        assert!(m.forces[..4].iter().all(|&f| f == 0.0), "{:?}", m.forces);
        Ok(())
    }

    /// A foot that lifts and touches down again moves the ground frame by
    /// nothing: the CoM acceleration stays smooth across both contact
    /// changes (a jump of the reconstructed ground by 1 um would show as
    /// 1 m/s^2 at dt = 1 ms).
    #[test]
    fn lift_off_and_touchdown_keep_the_com_acceleration_smooth() -> Result<(), ReducedError> {
        let (model, cfg) = hoap3();
        let mut plant = ReducedPlant::new(&model, &cfg, PlantDisturbances::default())?;
        let q0 = hoap3_start(&model, &cfg);
        let j = model.joint_index("L_LFE_L_KN_joint").expect("knee");
        let n = 1000;
        let mut q = q0.clone();
        let mut contacts = Vec::new();
        let mut acc = Vec::new();
        for k in 0..n + 200 {
            let s = (k.min(n) as f64) / n as f64;
            // Up and back with no jump of velocity or acceleration.
            let bump = 0.5 * (1.0 - (std::f64::consts::TAU * s).cos());
            q[j] = q0[j] + 0.2 * bump * bump;
            let m = plant.measure(&q, [0.0; 2])?;
            contacts.push(m.contact);
            if k >= 2 {
                // The plant's acceleration, read back from its ZMP.
                acc.push([
                    (m.com[0] - m.out.zmp[0]) / m.com[2] * plant::G,
                    (m.com[1] - m.out.zmp[1]) / m.com[2] * plant::G,
                ]);
            }
        }
        assert!(
            contacts.contains(&[false, true]),
            "the left foot never lifted"
        );
        assert_eq!(contacts.last(), Some(&[true, true]));
        let jump = acc
            .windows(2)
            .map(|w| (w[1][0] - w[0][0]).abs().max((w[1][1] - w[0][1]).abs()))
            .fold(0.0, f64::max);
        assert!(jump < 0.01, "{jump} m/s^2 in one period");
        Ok(())
    }

    /// Closed loop on the reduced plant: the controller's command is the next
    /// measured q, the CoM carries `offset` (a load the kinematics does not
    /// see). Returns the controller's CoM offset from its reference along x
    /// after `steps`, and the last ZMP error along x.
    fn stand_with_offset(
        cfg: ControllerConfig,
        offset: f64,
        steps: usize,
    ) -> Result<(f64, f64, f64), ReducedError> {
        let (model, _) = hoap3();
        let disturbances = PlantDisturbances {
            com_offset: [offset, 0.0, 0.0],
            ..PlantDisturbances::default()
        };
        let mut plant = ReducedPlant::new(&model, &cfg, disturbances)?;
        let mut q = hoap3_start(&model, &cfg);
        let mut ctrl = wbc_core::Controller::new(model.clone(), cfg).expect("controller");
        let mut first_u = 0.0;
        for k in 0..steps {
            let m = plant.measure(&q, [0.0; 2])?;
            q = ctrl
                .step(&q, &m.forces, k as f64 * 1e-3)
                .expect("step")
                .to_vec();
            if k == 600 {
                first_u = ctrl.telemetry().stabilizer_u[0];
            }
        }
        let t = ctrl.telemetry();
        Ok((t.com[0] - t.com_desired[0], t.zmp_error[0], first_u))
    }

    /// A load 1 cm ahead of the CoM puts the ZMP 1 cm ahead: the static-sign
    /// integral moves the robot's own CoM 1 cm back, until the ZMP error is
    /// gone; the dynamic-sign proportional term first pushes forward.
    #[test]
    fn on_the_reduced_plant_the_integral_removes_a_load_and_the_fast_term_leans_into_it(
    ) -> Result<(), ReducedError> {
        let (_, cfg) = hoap3();
        assert_eq!(
            cfg.stabilizer.npid_x.fast_sign,
            wbc_core::stabilizer::FastSign::Dynamic
        );
        let (shift, error, first_u) = stand_with_offset(cfg.clone(), 0.01, 12_000)?;
        assert!((shift + 0.01).abs() < 1e-3, "CoM shift {shift}");
        assert!(error.abs() < 5e-4, "ZMP error left {error}");
        // 0.1 s after the fade-in started (0.5 s), the fast term dominates.
        let mut fast_only = cfg.clone();
        fast_only.stabilizer.npid_x.ki = 0.0;
        let (_, _, u_fast) = stand_with_offset(fast_only, 0.01, 700)?;
        assert!(u_fast > 1e-4, "fast term {u_fast}");
        assert!(first_u.is_finite());
        // Without the stabilizer the kinematic CoM stays on its reference.
        let mut off = cfg;
        off.stabilizer.enabled = false;
        let (shift, error, _) = stand_with_offset(off, 0.01, 3000)?;
        assert!(shift.abs() < 1e-3 && error < -0.009, "{shift} {error}");
        Ok(())
    }
}
