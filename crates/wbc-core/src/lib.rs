//! wbc-core: the hybrid kinematic/dynamic whole-body controller of
//! Galdeano, Chemori, Krut and Fraisse (IJHR 2021).
//!
//! Pinocchio's split: an immutable [`Model`] (from URDF), a preallocated
//! [`Data`] workspace, and algorithms that write into it without allocating.

pub mod active_set;
pub mod com;
pub mod config;
pub mod controller;
pub mod data;
pub mod error;
pub mod exact_array;
mod extra_frames;
pub mod hierarchy;
pub mod jacobian;
pub mod kinematics;
mod lanes;
pub mod limit;
pub mod log;
pub mod margins;
pub mod model;
pub mod names;
pub mod plant;
pub mod reference;
pub mod robot;
pub mod so3;
pub mod stabilizer;
pub mod stack;
pub mod stage_timing;
pub mod support_margin;
pub mod synthetic;
pub mod task;
pub mod telemetry;
#[cfg(test)]
mod testing;
pub mod urdf;
pub mod urdf_prescan;
mod vectorised;

pub use config::{ConfigError, ControllerConfig, ExtraFrame};
pub use controller::{Controller, ReferenceRequest, StepError};
pub use data::Data;
pub use error::{ModelError, UnknownFrame};
pub use kinematics::KinematicsError;
pub use model::{FrameId, JointKind, Link, Model};
pub use robot::RobotDescription;
pub use stack::{Stack, TaskHandle, TaskId};
pub use telemetry::Telemetry;
