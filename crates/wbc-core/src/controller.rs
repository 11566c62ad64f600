//! The 1 kHz entry point: the four-level stack of section 2.3 with the
//! stabilizer of section 2.2, in one allocation-free step.

use nalgebra::{DMatrix, Isometry3, UnitQuaternion, Vector2, Vector3};

use crate::config::{ConfigError, ControllerConfig};
use crate::data::Data;
use crate::hierarchy::Hierarchy;
use crate::joint_bounds::Bounds;
use crate::kinematics::{forward_kinematics, frame_placement};
use crate::margins::MarginTracker;
use crate::model::{FrameId, Model};
pub use crate::reference::request::ReferenceRequest;
use crate::reference::request::{build_reference, default_sample};
use crate::reference::{AnyReference, Reference, ReferenceSample};
use crate::stabilizer::{
    cart_table_zmp, foot_zmp, DesiredZmp, FootDamping, FootLoad, FootZmp, Stabilizer,
    StabilizerOutput, SupportPolygon,
};
use crate::task::{
    BodyOrientationTask, ComTask, JointLimitsTask, RelativeFeetPoseTask, Targets, Task,
    TaskContext, MAX_TASK_DIM,
};
use crate::telemetry::{Telemetry, MAX_STACK};

/// Re-solves allowed per step when joints reach their limits: bounded time.
pub const LIMIT_PASSES: usize = 6;

/// Why a step was refused; the previous command is held.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error("q has {got} entries, the model has {expected} joints")]
    ConfigurationLength { expected: usize, got: usize },
    #[error("q[{index}] ('{joint}') is not finite")]
    NonFiniteJoint { index: usize, joint: String },
    #[error("forces has {got} entries, expected 8 (left sole channels 0-3, then right 0-3)")]
    ForcesLength { got: usize },
    #[error("force channel {index} ({foot} sole, channel {channel}) is not finite")]
    NonFiniteForce {
        index: usize,
        foot: &'static str,
        channel: usize,
    },
    #[error("time t = {t} is not finite")]
    NonFiniteTime { t: f64 },
    #[error("q[{index}] ('{joint}') = {value:e} is beyond ±{MAX_ABS_Q:e}: not a joint position")]
    JointOutOfRange {
        index: usize,
        joint: String,
        value: f64,
    },
    #[error("force channel {index} ({foot} sole, channel {channel}) = {value:e} N is beyond ±{MAX_ABS_FORCE:e} N")]
    ForceOutOfRange {
        index: usize,
        foot: &'static str,
        channel: usize,
        value: f64,
    },
    #[error("time t = {t:e} s is beyond ±{MAX_ABS_TIME:e} s")]
    TimeOutOfRange { t: f64 },
    #[error("the solution for q[{index}] ('{joint}') is not finite")]
    NonFiniteSolution { index: usize, joint: String },
}

/// Largest |q| a step accepts (rad or m): beyond it, sums of squares overflow.
pub const MAX_ABS_Q: f64 = 1e6;
/// Largest |force| a step accepts, N.
pub const MAX_ABS_FORCE: f64 = 1e6;
/// Largest |t| a step accepts, s.
pub const MAX_ABS_TIME: f64 = 1e9;

/// One level of the stack: a task and its gain.
#[derive(Debug)]
pub struct Level {
    pub task: Box<dyn Task>,
    pub gain: f64,
}

struct Frames {
    right: FrameId,
    left: FrameId,
    right_sensors: FrameId,
    left_sensors: FrameId,
}

/// Owns the model, the workspace, the stack, the stabilizer and the configuration.
pub struct Controller {
    model: Model,
    config: ControllerConfig,
    data: Data,
    frames: Frames,
    levels: Vec<Level>,
    hierarchy: Hierarchy,
    controlled: Vec<bool>,
    stabilizer: Stabilizer,
    foot_damping: FootDamping,
    margins: MarginTracker,
    request: ReferenceRequest,
    /// The request made concrete once the stance is known.
    reference: Option<AnyReference>,
    /// Stance captured at the first step: reference of every pattern.
    stance: Option<ReferenceSample>,
    h_com: f64,
    t0: Option<f64>,
    targets: Targets,
    /// The targets one period later, for the feedforward.
    targets_next: Targets,
    /// Per level: its error (scaled by its gain) and its Jacobian.
    errors: Vec<Vec<f64>>,
    jacobians: Vec<DMatrix<f64>>,
    /// Per level: the error with the locked joints' motion taken out.
    residual: Vec<f64>,
    feedforward: [f64; MAX_TASK_DIM],
    /// Joints held at a limit this step, and their displacement.
    locked: Vec<bool>,
    free: Vec<bool>,
    dq_locked: Vec<f64>,
    dq: Vec<f64>,
    /// The command being built; copied to `command` once known finite.
    candidate: Vec<f64>,
    command: Vec<f64>,
    has_command: bool,
    telemetry: Telemetry,
    right_fsr: [Vector2<f64>; 4],
    left_fsr: [Vector2<f64>; 4],
    /// Lower and upper corners of each foot's pad rectangle (left, right),
    /// in its sensor frame: fixed by the configuration.
    pads: [(Vector2<f64>, Vector2<f64>); 2],
}

impl Controller {
    /// Builds the paper's four-level stack for `model`; every name in `config` is checked.
    pub fn new(model: Model, config: ControllerConfig) -> Result<Controller, ConfigError> {
        config.validate()?;
        let model = model.with_extra_frames(&config.frames.extra)?;
        let frame = |field: &str, name: &str| {
            model.frame(name).map_err(|e| ConfigError::UnknownFrame {
                field: field.to_string(),
                frame: name.to_string(),
                hint: e.hint,
            })
        };
        let f = &config.frames;
        let frames = Frames {
            right: frame("frames.right_foot", &f.right_foot)?,
            left: frame("frames.left_foot", &f.left_foot)?,
            right_sensors: frame("frames.right_sensors", &f.right_sensors)?,
            left_sensors: frame("frames.left_sensors", &f.left_sensors)?,
        };
        let body = frame("frames.body", &f.body)?;
        let nq = model.nq();
        check_ranges(&model, &config)?;
        let controlled = match &config.joints.controlled {
            None => vec![true; nq],
            Some(names) => {
                let mut mask = vec![false; nq];
                for n in names {
                    let j = model
                        .joint_index(n)
                        .ok_or_else(|| ConfigError::UnknownJoint {
                            field: "joints.controlled".into(),
                            joint: n.clone(),
                            hint: model.joint_hint(n),
                        })?;
                    mask[j] = true;
                }
                mask
            }
        };
        let mut limits = JointLimitsTask::new(model.lower_limits(), model.upper_limits());
        for (name, &v) in &config.joints.comfort {
            let j = model
                .joint_index(name)
                .ok_or_else(|| ConfigError::UnknownJoint {
                    field: "joints.comfort".into(),
                    joint: name.clone(),
                    hint: model.joint_hint(name),
                })?;
            let (lo, hi) = (model.lower_limits()[j], model.upper_limits()[j]);
            let (lo, hi) = (lo.max(-MAX_ABS_Q), hi.min(MAX_ABS_Q));
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(ConfigError::Invalid {
                    field: format!("joints.comfort.{name}"),
                    reason: format!("{v} is outside the joint's range [{lo}, {hi}]"),
                });
            }
            limits.comfort[j] = v;
        }
        let g = &config.gains;
        let levels = vec![
            Level {
                task: Box::new(RelativeFeetPoseTask {
                    left_foot: frames.left,
                }),
                gain: g.relative_feet_pose,
            },
            Level {
                task: Box::new(ComTask),
                gain: g.com,
            },
            Level {
                task: Box::new(BodyOrientationTask::new(body, nq)),
                gain: g.body_orientation,
            },
            Level {
                task: Box::new(limits),
                gain: g.joint_limits,
            },
        ];
        let stabilizer =
            Stabilizer::new(config.stabilizer.clone()).map_err(|e| ConfigError::Invalid {
                field: format!("stabilizer.{}", e.field),
                reason: e.reason.into(),
            })?;
        let foot_damping =
            FootDamping::new(config.stabilizer.foot_damping.clone()).map_err(|e| {
                ConfigError::Invalid {
                    field: format!("stabilizer.foot_damping.{}", e.field),
                    reason: e.reason.into(),
                }
            })?;
        let v2 = |p: &[f64; 2]| Vector2::new(p[0], p[1]);
        let right_fsr = config.feet.right_fsr.each_ref().map(v2);
        let left_fsr = config.feet.left_fsr.each_ref().map(v2);
        Ok(Controller {
            data: Data::new(&model),
            hierarchy: Hierarchy::new(nq, config.solver.damping, config.solver.rank_tolerance),
            margins: MarginTracker::new(
                config.feet.sole_length,
                config.feet.sole_width,
                config.stabilizer.min_force,
            ),
            errors: (0..MAX_STACK)
                .map(|_| vec![0.0; nq.max(MAX_TASK_DIM)])
                .collect(),
            jacobians: (0..MAX_STACK)
                .map(|_| DMatrix::zeros(MAX_TASK_DIM, nq))
                .collect(),
            residual: vec![0.0; nq.max(MAX_TASK_DIM)],
            locked: vec![false; nq],
            free: vec![false; nq],
            dq_locked: vec![0.0; nq],
            dq: vec![0.0; nq],
            candidate: vec![0.0; nq],
            command: vec![0.0; nq],
            has_command: false,
            telemetry: Telemetry::default(),
            request: ReferenceRequest::Stance,
            reference: None,
            stance: None,
            h_com: 0.0,
            t0: None,
            targets: Targets::default(),
            targets_next: Targets::default(),
            feedforward: [0.0; MAX_TASK_DIM],
            frames,
            levels,
            controlled,
            stabilizer,
            foot_damping,
            pads: [pad_box(&left_fsr), pad_box(&right_fsr)],
            right_fsr,
            left_fsr,
            model,
            config,
        })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The last safe command (empty before the first accepted step).
    pub fn command(&self) -> &[f64] {
        if self.has_command {
            &self.command
        } else {
            &[]
        }
    }

    /// Joints held at a limit by the last step.
    pub fn locked_joints(&self) -> impl Iterator<Item = &str> {
        self.locked
            .iter()
            .zip(self.model.joint_names())
            .filter(|(l, _)| **l)
            .map(|(_, n)| n.as_str())
    }

    pub fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }

    pub fn stabilizer_enabled(&self) -> bool {
        self.stabilizer.enabled()
    }

    /// Switches the stabilizer; its output fades in or out, so the command does not jump.
    pub fn set_stabilizer_enabled(&mut self, on: bool) {
        self.stabilizer.set_enabled(on);
    }

    /// The stance captured at the first step, once there is one.
    pub fn stance(&self) -> Option<&ReferenceSample> {
        self.stance.as_ref()
    }

    /// Chooses what the tasks track from the next step on; its time starts then.
    /// Parameters are checked when the pattern is built, here if the stance is known.
    pub fn set_reference(&mut self, request: ReferenceRequest) -> Result<(), ConfigError> {
        let built = match &self.stance {
            Some(st) => Some(build_reference(&request, st, self.h_com)?),
            None => {
                // Check the parameters as given; the stance fills in the rest later.
                let as_given = match &request {
                    ReferenceRequest::Walk { params, .. } => ReferenceRequest::Walk {
                        params: params.clone(),
                        from_stance: false,
                    },
                    other => other.clone(),
                };
                build_reference(&as_given, &default_sample(), 0.3)?;
                None
            }
        };
        self.request = request;
        self.reference = built;
        self.t0 = None;
        Ok(())
    }

    pub fn reference_request(&self) -> &ReferenceRequest {
        &self.request
    }

    /// The stack, highest priority first.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// Inserts a task at `index` (0 = highest priority; the joint-space level stays last).
    pub fn insert_task(
        &mut self,
        index: usize,
        task: Box<dyn Task>,
        gain: f64,
    ) -> Result<(), ConfigError> {
        let bad = |reason: &str| {
            Err(ConfigError::Invalid {
                field: format!("task '{}'", task.name()),
                reason: reason.into(),
            })
        };
        if task.is_joint_space() || task.dim() > MAX_TASK_DIM || task.dim() == 0 {
            return bad("an inserted task must have 1 to 6 rows and not be joint-space");
        }
        if !(gain.is_finite() && (0.0..=1.0).contains(&gain)) {
            return bad("gain must be in [0, 1]");
        }
        if self.levels.len() >= MAX_STACK {
            return bad("the stack is full");
        }
        let index = index.min(self.levels.len() - 1);
        self.levels.insert(index, Level { task, gain });
        Ok(())
    }

    /// Mutable access to a level's task by name (to change a target or a gain).
    pub fn level_mut(&mut self, name: &str) -> Option<&mut Level> {
        self.levels.iter_mut().find(|l| l.task.name() == name)
    }

    /// One control period: `q` joint positions (model order), `forces` the 8 FSR
    /// normal forces (left sole channels 0-3, then right 0-3), `t` the time.
    /// Returns the joint command, inside the joint limits.
    pub fn step(&mut self, q: &[f64], forces: &[f64], t: f64) -> Result<&[f64], StepError> {
        self.step_with_measured(q, q, forces, t)
    }

    /// [`Self::step`] with the task errors and Jacobians taken at the
    /// `measured` joint positions while the command still integrates from
    /// `q` (the previous command): the servos' deflection under load (a
    /// drooping hip, a swing foot tilted by its leg's compliance) then shows in
    /// the errors and is corrected, as an integral action through the servos.
    pub fn step_with_measured(
        &mut self,
        q: &[f64],
        measured: &[f64],
        forces: &[f64],
        t: f64,
    ) -> Result<&[f64], StepError> {
        self.check_inputs(q, forces, t)?;
        if !std::ptr::eq(q, measured) {
            self.check_inputs(measured, forces, t)?;
        }
        // Inputs checked above: forward kinematics cannot fail.
        let _ = forward_kinematics(&self.model, &mut self.data, measured);
        if self.stance.is_none() {
            self.capture_stance();
        }
        let t0 = *self.t0.get_or_insert(t);
        let stance = self.stance.unwrap_or_else(default_sample);
        if self.reference.is_none() {
            // Checked by set_reference; a stance never fails.
            self.reference = build_reference(&self.request, &stance, self.h_com).ok();
        }
        let dt = self.config.dt;
        let from_reference = self.config.stabilizer.desired_zmp == DesiredZmp::Reference;
        // The period before only for the desired ZMP's acceleration; the one
        // after for it and for the feedforward.
        let ahead = self.config.solver.feedforward || from_reference;
        let (prev, sample, next) = match &self.reference {
            Some(r) => {
                let s = r.sample(t - t0);
                let prev = if from_reference {
                    r.sample(t - t0 - dt)
                } else {
                    s
                };
                let next = if ahead { r.sample(t - t0 + dt) } else { s };
                (prev, s, next)
            }
            None => (stance, stance, stance),
        };
        let out = self.stabilize(forces, [&prev, &sample, &next]);
        let next = if self.config.solver.feedforward {
            next
        } else {
            sample
        };

        let targets = |s: &ReferenceSample| Targets {
            left_in_right: s.left_in_right,
            com: s.com,
            body: s.body,
            com_correction: out.com_correction,
            tilt: out.tilt,
        };
        let angles = self.foot_damping.angles();
        self.targets = comply(targets(&sample), angles);
        self.targets_next = comply(targets(&next), angles);
        self.solve(q);
        self.write_command(q)?;
        self.record(t, &sample, &out);
        Ok(&self.command)
    }

    fn check_inputs(&self, q: &[f64], forces: &[f64], t: f64) -> Result<(), StepError> {
        let nq = self.model.nq();
        if q.len() != nq {
            return Err(StepError::ConfigurationLength {
                expected: nq,
                got: q.len(),
            });
        }
        if let Some(index) = q.iter().position(|x| !x.is_finite()) {
            return Err(StepError::NonFiniteJoint {
                index,
                joint: self.model.joint_names()[index].clone(),
            });
        }
        if let Some(index) = q.iter().position(|x| x.abs() > MAX_ABS_Q) {
            return Err(StepError::JointOutOfRange {
                index,
                joint: self.model.joint_names()[index].clone(),
                value: q[index],
            });
        }
        if forces.len() != 8 {
            return Err(StepError::ForcesLength { got: forces.len() });
        }
        if let Some(index) = forces.iter().position(|x| !x.is_finite()) {
            let foot = if index < 4 { "left" } else { "right" };
            return Err(StepError::NonFiniteForce {
                index,
                foot,
                channel: index % 4,
            });
        }
        if let Some(index) = forces.iter().position(|x| x.abs() > MAX_ABS_FORCE) {
            let foot = if index < 4 { "left" } else { "right" };
            return Err(StepError::ForceOutOfRange {
                index,
                foot,
                channel: index % 4,
                value: forces[index],
            });
        }
        if !t.is_finite() {
            return Err(StepError::NonFiniteTime { t });
        }
        if t.abs() > MAX_ABS_TIME {
            return Err(StepError::TimeOutOfRange { t });
        }
        Ok(())
    }

    /// Section 2.1 defaults: the feet where they are, the CoM above the centre of
    /// the support polygon at its current height, the body upright.
    fn capture_stance(&mut self) {
        let left = frame_placement(&self.data, self.frames.left, Some(self.frames.right));
        let com = crate::com::com(&self.data, Some(self.frames.right));
        let centre = left.translation.vector * 0.5;
        let (_, _, yaw) = left.rotation.euler_angles();
        self.stance = Some(ReferenceSample {
            left_in_right: left,
            com: Vector3::new(centre.x, centre.y, com.z),
            body: UnitQuaternion::from_euler_angles(0.0, 0.0, 0.5 * yaw),
        });
        self.h_com = (com.z - centre.z).max(1e-3);
    }

    /// ZMP per foot from its FSRs, expressed about its sole centre and in the
    /// right-foot frame; then the stabilizer (eq. 11-20).
    fn stabilize(&mut self, forces: &[f64], samples: [&ReferenceSample; 3]) -> StabilizerOutput {
        let min_force = self.config.stabilizer.min_force;
        let fl = [forces[0], forces[1], forces[2], forces[3]];
        let fr = [forces[4], forces[5], forces[6], forces[7]];
        let zl = foot_zmp(&fl, &self.left_fsr, min_force);
        let zr = foot_zmp(&fr, &self.right_fsr, min_force);
        let r = self.frames.right;
        let sensors_in_right = [
            frame_placement(&self.data, self.frames.left_sensors, Some(r)),
            frame_placement(&self.data, self.frames.right_sensors, Some(r)),
        ];
        // Sensor-frame ZMP -> point in the right-foot frame.
        let in_right = |placement: &Isometry3<f64>, z: Vector2<f64>| {
            placement
                .transform_point(&nalgebra::Point3::new(z.x, z.y, 0.0))
                .coords
        };
        let left_centre = frame_placement(&self.data, self.frames.left, Some(r))
            .translation
            .vector;
        let pl = in_right(&sensors_in_right[0], zl.zmp);
        let pr = in_right(&sensors_in_right[1], zr.zmp);
        let (zd_left, zd_right) = match self.config.stabilizer.desired_zmp {
            DesiredZmp::FootCentre => (left_centre.xy(), Vector2::zeros()),
            DesiredZmp::Reference => {
                let support = self.support_polygon(zl.in_contact, zr.in_contact, &sensors_in_right);
                let dt = self.config.dt;
                let desired = |left: bool| {
                    let z = cart_table_zmp(samples, dt, left).unwrap_or(samples[1].com.xy());
                    support.project(&z)
                };
                (desired(true), desired(false))
            }
        };
        let dz_left = zd_left - pl.xy();
        let dz_right = zd_right - pr.xy();
        let load = |z: &FootZmp, pads: (Vector2<f64>, Vector2<f64>)| FootLoad {
            cop: z.zmp,
            loaded: z.in_contact,
            pads,
        };
        let loads = [load(&zl, self.pads[0]), load(&zr, self.pads[1])];
        self.foot_damping
            .update(loads, self.stabilizer.enabled(), self.config.dt);
        let out = self.stabilizer.update(
            dz_left,
            dz_right,
            zl.normal_force,
            zr.normal_force,
            self.h_com,
            self.config.dt,
        );
        // Margins (section 2.2.3) are deviations from each sole centre, along that sole's axes.
        let in_foot = |foot: FrameId, sensors: FrameId, z: &FootZmp, data: &Data| {
            let p = frame_placement(data, sensors, Some(foot))
                .transform_point(&nalgebra::Point3::new(z.zmp.x, z.zmp.y, 0.0));
            FootZmp {
                zmp: p.coords.xy(),
                ..*z
            }
        };
        let ml = in_foot(self.frames.left, self.frames.left_sensors, &zl, &self.data);
        let mr = in_foot(
            self.frames.right,
            self.frames.right_sensors,
            &zr,
            &self.data,
        );
        self.margins.update(&ml, &mr);
        let t = &mut self.telemetry;
        t.zmp_desired = [[zd_left.x, zd_left.y], [zd_right.x, zd_right.y]];
        t.zmp_measured = [[pl.x, pl.y], [pr.x, pr.y]];
        t.normal_force = [zl.normal_force, zr.normal_force];
        t.in_contact = [zl.in_contact, zr.in_contact];
        let total = zl.normal_force + zr.normal_force;
        t.zmp = if total > 0.0 {
            let z = (pl * zl.normal_force + pr * zr.normal_force) / total;
            [z.x, z.y]
        } else {
            [f64::NAN, f64::NAN]
        };
        out
    }

    /// The sensor rectangles of the feet in contact, shrunk by
    /// `stabilizer.zmp_margin`, and their convex hull in the right-foot frame:
    /// where the measured ZMP can be, less the margin kept from tipping.
    fn support_polygon(
        &self,
        left: bool,
        right: bool,
        sensors_in_right: &[Isometry3<f64>; 2],
    ) -> SupportPolygon {
        let margin = self.config.stabilizer.zmp_margin;
        let mut corners = [Vector2::zeros(); 8];
        let mut n = 0;
        for (on, (lo, hi), placement) in [
            (left, self.pads[0], &sensors_in_right[0]),
            (right, self.pads[1], &sensors_in_right[1]),
        ] {
            if !on {
                continue;
            }
            let centre = (lo + hi) * 0.5;
            let half = ((hi - lo) * 0.5).map(|h| (h - margin).max(0.0));
            for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let c = centre + Vector2::new(sx * half.x, sy * half.y);
                corners[n] = placement
                    .transform_point(&nalgebra::Point3::new(c.x, c.y, 0.0))
                    .coords
                    .xy();
                n += 1;
            }
        }
        SupportPolygon::from_points(&corners[..n])
    }

    /// Eq. (21)-(27) over the stack. Each level's error is its gain times the
    /// tracking error, plus (with `solver.feedforward`) the reference's own
    /// displacement over the period, so low gains filter without lagging. The
    /// joint the solution pushes furthest through its bound is locked there and
    /// the stack solved again without it (at most [`LIMIT_PASSES`] times), so a
    /// clamp never silently breaks the hierarchy.
    fn solve(&mut self, q: &[f64]) {
        let ctx = TaskContext {
            model: &self.model,
            data: &self.data,
            q,
            reference: self.frames.right,
            targets: &self.targets,
        };
        let nq = self.model.nq();
        for (k, level) in self.levels.iter_mut().enumerate() {
            let m = level.task.dim();
            let e = &mut self.errors[k][..m];
            let rows = if level.task.is_joint_space() { 0 } else { m };
            let mut j = self.jacobians[k].view_mut((0, 0), (rows, nq));
            level.task.compute(&ctx, e, &mut j);
            match level.task.name() {
                "relative_feet_pose" => self
                    .telemetry
                    .relative_feet_pose_error
                    .copy_from_slice(&e[..6]),
                "com" => self.telemetry.com_error.copy_from_slice(&e[..3]),
                "body_orientation" => self
                    .telemetry
                    .body_orientation_error
                    .copy_from_slice(&e[..3]),
                _ => {}
            }
            self.telemetry.task_error_norms[k] = norm(e);
            e.iter_mut().for_each(|x| *x *= level.gain);
            if self.config.solver.feedforward && !level.task.is_joint_space() {
                let ff = &mut self.feedforward[..m];
                level
                    .task
                    .feedforward(&self.targets, &self.targets_next, ff);
                e.iter_mut().zip(ff.iter()).for_each(|(x, f)| *x += f);
            }
        }
        self.telemetry.stack_len = self.levels.len();

        let bounds = Bounds::new(&self.model, &self.config);
        let (lo, hi) = (|i, qi| bounds.lo(i, qi), |i, qi| bounds.hi(i, qi));
        self.locked.fill(false);
        self.dq_locked.fill(0.0);
        self.telemetry.resolutions = 0;
        for _ in 0..LIMIT_PASSES {
            self.telemetry.resolutions += 1;
            for i in 0..nq {
                self.free[i] = self.controlled[i] && !self.locked[i];
            }
            self.hierarchy.reset(&self.free);
            for (k, level) in self.levels.iter().enumerate() {
                let m = level.task.dim();
                if level.task.is_joint_space() {
                    for i in 0..m {
                        self.residual[i] = self.errors[k][i];
                    }
                    self.hierarchy.push_joint_space(&self.residual[..m]);
                } else {
                    let j = self.jacobians[k].view((0, 0), (m, nq));
                    for r in 0..m {
                        let moved: f64 = (0..nq)
                            .filter(|&i| self.locked[i])
                            .map(|i| j[(r, i)] * self.dq_locked[i])
                            .sum();
                        self.residual[r] = self.errors[k][r] - moved;
                    }
                    self.hierarchy.push(j, &self.residual[..m]);
                }
            }
            // Only the joint furthest beyond its bound is locked per pass: the
            // others' excess may be the first one's doing (an active-set step).
            let mut worst: Option<(usize, f64)> = None;
            let dq = self.hierarchy.dq();
            for i in 0..nq {
                if self.locked[i] {
                    self.dq[i] = self.dq_locked[i];
                    continue;
                }
                self.dq[i] = dq[i];
                let want = q[i] + dq[i];
                let excess = (lo(i, q[i]) - want).max(want - hi(i, q[i]));
                if self.controlled[i] && excess > 0.0 && worst.is_none_or(|(_, w)| excess > w) {
                    worst = Some((i, excess));
                }
            }
            let Some((i, _)) = worst else {
                break;
            };
            self.locked[i] = true;
            // max/min, not clamp: an empty interval must not panic.
            self.dq_locked[i] = (q[i] + self.dq[i]).max(lo(i, q[i])).min(hi(i, q[i])) - q[i];
            self.dq[i] = self.dq_locked[i];
        }
    }

    /// q + dq, scaled to the speed bound and kept inside the limits; the last safe
    /// command is replaced only by a finite one.
    fn write_command(&mut self, q: &[f64]) -> Result<(), StepError> {
        if let Some(index) = self.dq.iter().position(|x| !x.is_finite()) {
            return Err(StepError::NonFiniteSolution {
                index,
                joint: self.model.joint_names()[index].clone(),
            });
        }
        let max_step = self.config.solver.max_joint_velocity * self.config.dt;
        let largest = self.dq.iter().fold(0.0f64, |a, x| a.max(x.abs()));
        let scale = if largest > max_step {
            max_step / largest
        } else {
            1.0
        };
        let mut clamped = scale < 1.0 || self.locked.iter().any(|&l| l);
        let mut max_joint_step: f64 = 0.0;
        let mut outside = 0;
        let bounds = Bounds::new(&self.model, &self.config);
        let (lower, upper) = (self.model.lower_limits(), self.model.upper_limits());
        for (i, &qi) in q.iter().enumerate() {
            let want = qi + self.dq[i] * scale;
            // lo <= hi, both inside the limits: Controller::new checked the ranges.
            let c = want.max(bounds.lo(i, qi)).min(bounds.hi(i, qi));
            clamped |= c != want;
            outside += usize::from(!(lower[i]..=upper[i]).contains(&qi));
            max_joint_step = max_joint_step.max((c - qi).abs());
            self.candidate[i] = c;
        }
        self.command.copy_from_slice(&self.candidate);
        self.has_command = true;
        self.telemetry.clamped = clamped;
        self.telemetry.q_outside_limits = outside;
        self.telemetry.max_joint_step = max_joint_step;
        Ok(())
    }

    fn record(&mut self, t: f64, sample: &ReferenceSample, out: &StabilizerOutput) {
        let r = self.frames.right;
        let com = crate::com::com(&self.data, Some(r));
        let left = frame_placement(&self.data, self.frames.left, Some(r))
            .translation
            .vector;
        let tel = &mut self.telemetry;
        tel.t = t;
        tel.steps += 1;
        tel.com_desired = sample.com.into();
        tel.com = com.into();
        tel.left_foot_desired = sample.left_in_right.translation.vector.into();
        tel.left_foot = left.into();
        tel.stabilizer_enabled = self.stabilizer.enabled();
        tel.zmp_error = out.zmp_error.into();
        tel.stabilizer_u = out.u.into();
        tel.com_correction = out.com_correction.into();
        tel.tilt = out.tilt.into();
        tel.stabilizer_fade = out.fade;
        let nan = f64::NAN;
        tel.mx = self.margins.mx().unwrap_or(nan);
        tel.my = self.margins.my().unwrap_or(nan);
        tel.mx_min = self.margins.mx_min().unwrap_or(nan);
        tel.my_min = self.margins.my_min().unwrap_or(nan);
    }
}

/// Lower and upper corners of the rectangle spanned by a foot's sensor pads.
fn pad_box(fsr: &[Vector2<f64>; 4]) -> (Vector2<f64>, Vector2<f64>) {
    fsr.iter().fold(
        (
            Vector2::repeat(f64::INFINITY),
            Vector2::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    )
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

/// Every movable joint's range must hold the margin on both sides, or the
/// command's interval would be empty.
fn check_ranges(model: &Model, config: &ControllerConfig) -> Result<(), ConfigError> {
    let margin = config.solver.limit_margin;
    let names = model.joint_names();
    for (i, (lo, hi)) in model
        .lower_limits()
        .iter()
        .zip(model.upper_limits())
        .enumerate()
    {
        // The model has no NaN limit (urdf.rs refuses them).
        if hi - lo <= 2.0 * margin {
            return Err(ConfigError::Invalid {
                field: "solver.limit_margin".into(),
                reason: format!(
                    "{margin} leaves no room in joint '{}', whose range [{lo}, {hi}] must be wider than twice the margin",
                    names[i]
                ),
            });
        }
    }
    Ok(())
}

fn norm(e: &[f64]) -> f64 {
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}
