//! The 1 kHz entry point: the stack of section 2.3 (the paper's four levels
//! by default, any declared in `[[stack]]`) with the stabilizer of section
//! 2.2, in one allocation-free step made of stages, each owning its workspace.

mod balance;
pub(crate) mod command;
mod placed_links;
mod reference_state;
mod step_error;

use std::sync::Arc;

use nalgebra::Vector3;

use crate::active_set::{controlled_joints, ActiveSet};
use crate::config::{ConfigError, ControllerConfig};
use crate::data::Data;
use crate::kinematics::forward_kinematics_of;
use crate::limit::{check_ranges, Limits};
use crate::model::Model;
pub use crate::reference::request::ReferenceRequest;
use crate::reference::ReferenceSample;
use crate::stabilizer::{ContactEstimator, DesiredZmp, FootFrames, StabilizerOutput};
use crate::stack::{LevelBuffers, Stack, TaskHandle};
use crate::stage_timing::{self, Stage};
use crate::task::{Task, TaskContext, TaskRegistry};
use crate::telemetry::Telemetry;

pub use crate::active_set::LIMIT_PASSES;
use balance::Balance;
use command::CommandShaper;
use placed_links::PlacedLinks;
use reference_state::ReferenceState;
use step_error::blame_task;
pub(crate) use step_error::{check_configuration, check_inputs};
pub use step_error::{StepError, MAX_ABS_FORCE, MAX_ABS_Q, MAX_ABS_TIME};

/// The stages of a step and the state between steps; the model is shared.
pub struct Controller {
    model: Arc<Model>,
    config: ControllerConfig,
    data: Data,
    placed: PlacedLinks,
    reference: ReferenceState,
    contact: ContactEstimator,
    balance: Balance,
    stack: Stack,
    levels: LevelBuffers,
    limits: Limits,
    solver: ActiveSet,
    command: CommandShaper,
    telemetry: Telemetry,
    /// The time of the last step accepted (-inf before the first).
    last_time: f64,
}

impl Controller {
    /// The stack `config` declares (the paper's four levels by default) for
    /// `model`, with the built-in task kinds; every name in `config` is checked.
    pub fn new(
        model: impl Into<Arc<Model>>,
        config: ControllerConfig,
    ) -> Result<Self, ConfigError> {
        Self::with_registry(model, config, &TaskRegistry::builtin())
    }

    /// [`Controller::new`] with the task kinds of `registry`.
    pub fn with_registry(
        model: impl Into<Arc<Model>>,
        config: ControllerConfig,
        registry: &TaskRegistry,
    ) -> Result<Self, ConfigError> {
        let model: Arc<Model> = model.into();
        config.validate()?;
        // Declared frames make a model of their own; without any, the caller's is shared.
        let model = if config.frames.extra.is_empty() {
            model
        } else {
            Arc::new(Arc::unwrap_or_clone(model).with_extra_frames(&config.frames.extra)?)
        };
        let frame = |field: &str, name: &str| {
            model.frame(name).map_err(|e| ConfigError::UnknownFrame {
                field: field.to_string(),
                frame: name.to_string(),
                hint: e.hint,
            })
        };
        let f = &config.frames;
        let frames = FootFrames {
            right: frame("frames.right_foot", &f.right_foot)?,
            left: frame("frames.left_foot", &f.left_foot)?,
            right_sensors: frame("frames.right_sensors", &f.right_sensors)?,
            left_sensors: frame("frames.left_sensors", &f.left_sensors)?,
        };
        frames.check_distinct(frame("frames.body", &f.body)?)?;
        if model.total_mass().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(ConfigError::Invalid {
                field: "model".into(),
                reason: "no link of the URDF has a mass: the CoM, which the stack and the stabilizer steer, is undefined".into(),
            });
        }
        check_ranges(&model, &config)?;
        let controlled = controlled_joints(&model, &config)?;
        let stack = Stack::build(&model, &config, registry)?;
        let s = &config.solver;
        Ok(Controller {
            data: Data::new(&model),
            placed: PlacedLinks::new(&model),
            reference: ReferenceState::new(),
            contact: ContactEstimator::new(
                frames,
                &config.feet,
                config.stabilizer.min_force,
                config.stabilizer.foot_damping_force(),
            ),
            balance: Balance::new(&config)?,
            stack,
            levels: LevelBuffers::new(model.nq()),
            limits: Limits::new(&model, &config),
            solver: ActiveSet::new(
                controlled,
                s.damping,
                s.rank_tolerance,
                s.active_set_refresh,
            ),
            command: CommandShaper::new(model.nq()),
            telemetry: Telemetry::default(),
            last_time: f64::NEG_INFINITY,
            model,
            config,
        })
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
        let clock = stage_timing::now();
        let forces = check_inputs(&self.model, q, forces, t)?;
        if t < self.last_time {
            return Err(StepError::TimeWentBack {
                t,
                last: self.last_time,
            });
        }
        if !std::ptr::eq(q, measured) {
            check_configuration(&self.model, "measured", measured)?;
        }
        let cfg = &self.config;
        // Kinematics at the measured joints (inputs checked: it cannot fail),
        // of the links the step reads.
        let placed = self
            .placed
            .update(&self.model, self.contact.frames(), &self.stack)?;
        let clock = stage_timing::lap(Stage::Checks, clock);
        let _ = forward_kinematics_of(&self.model, &mut self.data, measured, placed);
        let clock = stage_timing::lap(Stage::Kinematics, clock);
        // The reference this period, and the ones before and after.
        let from_reference = cfg.stabilizer.desired_zmp == DesiredZmp::Reference;
        let ff = cfg.solver.feedforward;
        let frames = *self.contact.frames();
        let samples = self
            .reference
            .samples(t, cfg.dt, &self.data, &frames, from_reference, ff)
            .map_err(StepError::ReferenceRefused)?;
        // Contact and ZMP from the force sensors, then the stabilizer (eq. 11-20).
        let clock = stage_timing::lap(Stage::Reference, clock);
        let contact = self.contact.estimate(&self.data, forces);
        let clock = stage_timing::lap(Stage::Contact, clock);
        let h_com = self.reference.h_com;
        let out = self
            .balance
            .update(&contact, &samples, h_com, &mut self.telemetry);
        let (targets, ahead) = self.balance.targets(&samples, &out);
        let clock = stage_timing::lap(Stage::Balance, clock);
        // Every task's error and Jacobian, level by level (eq. 4-10).
        let ctx = TaskContext {
            model: &self.model,
            data: &self.data,
            q,
            reference: frames.right,
            targets: &targets,
        };
        let tel = &mut self.telemetry;
        self.stack
            .evaluate(&ctx, &ahead, ff, &mut self.levels, tel)
            .map_err(|(at, reason)| StepError::InvalidStack { at, reason })?;
        // The strict hierarchy within the limits (eq. 21-27), then the command.
        let clock = stage_timing::lap(Stage::Tasks, clock);
        self.solver.solve(q, &self.levels, &self.limits, tel);
        let clock = stage_timing::lap(Stage::Solve, clock);
        // Only a refused step looks for the task at fault.
        let stack = &self.stack;
        self.command
            .shape(&self.model, q, &self.solver, &self.limits, tel)
            .map_err(|e| blame_task(e, stack.task_names(), &tel.task_error_norms))?;
        let clock = stage_timing::lap(Stage::Command, clock);
        self.record(t, &samples.now, &out, contact.left_centre);
        stage_timing::lap(Stage::Telemetry, clock);
        self.last_time = t;
        Ok(self.command.command())
    }

    /// The step's telemetry; `left` the left sole's position in the right
    /// sole's frame, as the contact estimate placed it.
    fn record(
        &mut self,
        t: f64,
        sample: &ReferenceSample,
        out: &StabilizerOutput,
        left: Vector3<f64>,
    ) {
        let r = self.contact.frames().right;
        let com = crate::com::com(&self.data, Some(r));
        let tel = &mut self.telemetry;
        tel.t = t;
        tel.steps += 1;
        tel.com_desired = sample.com.into();
        tel.com = com.into();
        tel.left_foot_desired = sample.left_in_right.translation.vector.into();
        tel.left_foot = left.into();
        self.balance.record(out, tel);
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The model, to share with other controllers or with the caller.
    pub fn shared_model(&self) -> &Arc<Model> {
        &self.model
    }

    pub fn config(&self) -> &ControllerConfig {
        &self.config
    }

    /// The last safe command (empty before the first accepted step).
    pub fn command(&self) -> &[f64] {
        self.command.command()
    }

    /// Joints held at a limit by the last step.
    pub fn locked_joints(&self) -> impl Iterator<Item = &str> {
        self.solver
            .locked()
            .iter()
            .zip(self.model.joint_names())
            .filter(|(l, _)| **l)
            .map(|(_, n)| n.as_str())
    }

    pub fn telemetry(&self) -> &Telemetry {
        &self.telemetry
    }

    pub fn stabilizer_enabled(&self) -> bool {
        self.balance.stabilizer.enabled()
    }

    /// Switches the stabilizer; its output fades in or out, so the command does not jump.
    pub fn set_stabilizer_enabled(&mut self, on: bool) {
        self.balance.stabilizer.set_enabled(on);
    }

    /// The stance captured at the first step, once there is one.
    pub fn stance(&self) -> Option<&ReferenceSample> {
        self.reference.stance.as_ref()
    }

    /// Chooses what the tasks track from the next step on; its time starts then.
    /// Parameters are checked when the pattern is built, here if the stance is known.
    pub fn set_reference(&mut self, request: ReferenceRequest) -> Result<(), ConfigError> {
        self.reference.set(request)
    }

    pub fn reference_request(&self) -> &ReferenceRequest {
        &self.reference.request
    }

    /// The stack: levels and tasks, highest priority first.
    pub fn stack(&self) -> &Stack {
        &self.stack
    }

    /// Inserts `task` as a new level at `level` (0 = highest priority; a
    /// joint-space task joins the closing level): see [`Stack::insert`].
    pub fn insert_task<T: Task>(
        &mut self,
        level: usize,
        name: &str,
        task: T,
        gain: f64,
    ) -> Result<TaskHandle<T>, ConfigError> {
        self.stack.insert(level, name, task, gain, 1.0)
    }

    /// The stack, to insert tasks of a run-time kind or with a weight.
    pub fn stack_mut(&mut self) -> &mut Stack {
        &mut self.stack
    }

    /// The task of `handle` (to change its target).
    pub fn task_mut<T: Task>(&mut self, handle: TaskHandle<T>) -> Option<&mut T> {
        self.stack.task_mut(handle)
    }
}
