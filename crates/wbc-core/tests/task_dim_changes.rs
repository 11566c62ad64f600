//! A task kind from outside the crate whose row count changes behind the
//! stack's back (shared state, not `Stack::task_mut`): each step is refused
//! with the level that no longer fits, or runs with a command inside the
//! limits; none indexes out of bounds.

mod common;

use std::sync::atomic::{AtomicUsize, Ordering};

use nalgebra::DMatrixViewMut;
use wbc_core::task::{BuildContext, Task, TaskContext, TaskRegistry};
use wbc_core::{ConfigError, Controller, ControllerConfig, StepError};

/// The rows every `Shifty` reports (one test in this file sets it).
static ROWS: AtomicUsize = AtomicUsize::new(1);

/// Rows read from `ROWS`: zero errors, zero Jacobian rows.
#[derive(Debug)]
struct Shifty;

impl Task for Shifty {
    fn dim(&self) -> usize {
        ROWS.load(Ordering::Relaxed)
    }

    fn compute(&mut self, _: &TaskContext, error: &mut [f64], jacobian: &mut DMatrixViewMut<f64>) {
        error.fill(0.0);
        jacobian.fill(0.0);
    }
}

/// The rows of every `ShiftyJoints`, a joint-space task (0: nq).
static JOINT_ROWS: AtomicUsize = AtomicUsize::new(0);

/// A joint-space task beside the joint limits in the closing level.
#[derive(Debug)]
struct ShiftyJoints(usize);

impl Task for ShiftyJoints {
    fn dim(&self) -> usize {
        match JOINT_ROWS.load(Ordering::Relaxed) {
            0 => self.0,
            n => n,
        }
    }

    fn is_joint_space(&self) -> bool {
        true
    }

    fn compute(&mut self, _: &TaskContext, error: &mut [f64], _: &mut DMatrixViewMut<f64>) {
        error.fill(0.0);
    }
}

fn shifty_joints(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&[])?;
    Ok(Box::new(ShiftyJoints(c.model.nq())))
}

fn shifty(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&[])?;
    Ok(Box::new(Shifty))
}

fn config() -> ControllerConfig {
    let text = std::fs::read_to_string(common::hoap3_path().with_extension("toml")).unwrap();
    let level = "tasks = [{ kind = \"orientation\", frame = \"WAIST\" }]";
    assert!(
        text.contains(level),
        "models/hoap3.toml declares the body level"
    );
    let line = "tasks = [{ kind = \"orientation\", frame = \"WAIST\" }, \
                { kind = \"shifty\", name = \"shifty\", gain = 0.01 }]";
    let closing = "tasks = [{ kind = \"joint_limits\" }]";
    assert!(
        text.contains(closing),
        "models/hoap3.toml closes with the joint limits"
    );
    let closing_line = "tasks = [{ kind = \"joint_limits\" }, \
                        { kind = \"shifty_joints\", name = \"shifty_joints\", gain = 0.01 }]";
    let text = text.replace(level, line).replace(closing, closing_line);
    ControllerConfig::from_toml_str(&text, "hoap3 + shifty").unwrap()
}

#[test]
fn rows_changed_behind_the_stack_are_refused_not_read_past() {
    let (model, _) = common::hoap3();
    let mut registry = TaskRegistry::builtin();
    registry.register("shifty", shifty);
    registry.register("shifty_joints", shifty_joints);
    let mut ctrl = Controller::with_registry(model.clone(), config(), &registry).unwrap();
    let mut q = common::rest(&model);
    let mut t = 0.0;
    let mut step = |ctrl: &mut Controller, q: &mut Vec<f64>| {
        t += 1e-3;
        let r = ctrl
            .step(q, &common::STANDING_FORCES, t)
            .map(|c| c.to_vec());
        if let Ok(c) = &r {
            assert!(common::inside_limits(&model, c));
            q.copy_from_slice(c);
        }
        r
    };
    step(&mut ctrl, &mut q).expect("one row fits");
    // The body level holds the orientation's 3 rows: up to 3 more fit.
    for (n, fits) in [
        (3, true),
        (4, false),
        (40, false),
        (usize::MAX, false),
        (0, true),
    ] {
        ROWS.store(n, Ordering::Relaxed);
        let held = q.clone();
        match step(&mut ctrl, &mut q) {
            Ok(_) => assert!(fits, "{n} rows accepted"),
            Err(StepError::InvalidStack { at, reason }) => {
                assert!(!fits, "{n} rows refused: {reason}");
                assert_eq!(at, "stack level 2 ('body_orientation')");
                assert!(
                    reason.contains("an operational level has 1 to 6 rows"),
                    "{reason}"
                );
                assert_eq!(q, held);
            }
            Err(e) => panic!("{n} rows: {e}"),
        }
    }
    ROWS.store(1, Ordering::Relaxed);
    step(&mut ctrl, &mut q).expect("one row fits again");
    // The closing level sums its joint-space tasks, nq rows each.
    let nq = model.nq();
    for n in [nq + 1, nq - 1, 3] {
        JOINT_ROWS.store(n, Ordering::Relaxed);
        let held = q.clone();
        match step(&mut ctrl, &mut q) {
            Err(StepError::InvalidStack { at, reason }) => {
                assert_eq!(at, "stack level 3 ('joint_limits')");
                assert!(
                    reason.contains(&format!("a joint-space task has {nq} rows")),
                    "{reason}"
                );
                assert_eq!(q, held);
            }
            other => panic!("{n} joint-space rows: {other:?}"),
        }
    }
    JOINT_ROWS.store(0, Ordering::Relaxed);
    step(&mut ctrl, &mut q).expect("nq rows fit again");
}
