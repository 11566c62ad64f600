//! A task kind added from outside the crate: the kind in this one file, and
//! one line of `[[stack]]` configuration that puts it in the stack
//! (docs/design.md, "Adding a task kind").

mod common;

use nalgebra::{DMatrix, DMatrixViewMut};
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::task::{BuildContext, Targets, Task, TaskContext, TaskRegistry};
use wbc_core::{ConfigError, Controller, ControllerConfig, Data, FrameId};

/// Keeps a frame at a height above the right sole: one row.
#[derive(Debug)]
struct HeightTask {
    frame: FrameId,
    height: f64,
    scratch: DMatrix<f64>,
}

impl Task for HeightTask {
    fn dim(&self) -> usize {
        1
    }

    fn compute(
        &mut self,
        ctx: &TaskContext,
        error: &mut [f64],
        jacobian: &mut DMatrixViewMut<f64>,
    ) {
        let p = frame_placement(ctx.data, self.frame, Some(ctx.reference));
        error[0] = self.height - p.translation.z;
        if frame_jacobian(
            ctx.model,
            ctx.data,
            self.frame,
            Some(ctx.reference),
            &mut self.scratch,
        )
        .is_ok()
        {
            jacobian.copy_from(&self.scratch.rows(2, 1));
        }
    }
}

/// `{ kind = "height", frame = "...", target = [z] }`.
fn height(c: &BuildContext) -> Result<Box<dyn Task>, ConfigError> {
    c.only(&["frame", "target"])?;
    let frame = c.frame()?;
    let height = c
        .target(1)?
        .ok_or_else(|| c.invalid("target", "the height, [z]"))?[0];
    Ok(Box::new(HeightTask {
        frame,
        height,
        scratch: DMatrix::zeros(6, c.model.nq()),
    }))
}

/// HOAP-3's file with the height task as a second task of the body level.
fn config_with_height(z: f64) -> ControllerConfig {
    let text = std::fs::read_to_string(common::hoap3_path().with_extension("toml")).unwrap();
    let level = "tasks = [{ kind = \"orientation\", frame = \"WAIST\" }]";
    assert!(
        text.contains(level),
        "models/hoap3.toml declares the body level"
    );
    let line = format!(
        "tasks = [{{ kind = \"orientation\", frame = \"WAIST\" }}, \
         {{ kind = \"height\", name = \"waist_height\", frame = \"WAIST\", target = [{z}], gain = 0.02 }}]"
    );
    ControllerConfig::from_toml_str(&text.replace(level, &line), "hoap3 + height").unwrap()
}

#[test]
fn a_registered_kind_joins_the_stack_from_one_config_line() {
    let (model, _) = common::hoap3();
    let mut registry = TaskRegistry::builtin();
    registry.register("height", height);
    let q0 = common::rest(&model);
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &q0).unwrap();
    let rf = model.frame("R_FOOT").unwrap();
    let waist = model.frame("WAIST").unwrap();
    let z0 = frame_placement(&data, waist, Some(rf)).translation.z;
    let target = z0 - 0.01;

    let cfg = config_with_height(target);
    // Without the registration the kind is refused, by field, with a hint.
    let Err(e) = Controller::new(model.clone(), cfg.clone()) else {
        panic!("an unregistered kind is accepted");
    };
    let message = e.to_string();
    assert!(message.contains("stack[2].tasks[1].kind"), "{message}");
    assert!(message.contains("unknown task kind 'height'"), "{message}");

    let mut ctrl = Controller::with_registry(model.clone(), cfg, &registry).unwrap();
    let names: Vec<&str> = ctrl.stack().task_names().collect();
    assert_eq!(
        names,
        [
            "relative_feet_pose",
            "com",
            "body_orientation",
            "waist_height",
            "joint_limits"
        ]
    );
    let k = 3;
    assert!(ctrl.stack().handle::<HeightTask>("waist_height").is_some());
    let mut q = q0;
    let mut first = None;
    for step in 0..3000 {
        let c = ctrl.step(&q, &[10.0; 8], step as f64 * 1e-3).unwrap();
        q.copy_from_slice(c);
        let tel = ctrl.telemetry();
        assert_eq!((tel.task_rows[k], tel.task_levels[k]), (1, 2));
        first.get_or_insert(tel.task_errors[k][0]);
    }
    // The waist comes down towards its height, under the CoM and orientation levels.
    let last = ctrl.telemetry().task_errors[k][0];
    assert!(first.unwrap().abs() > 0.009, "{first:?}");
    assert!(
        last.abs() < 0.5 * first.unwrap().abs(),
        "{first:?} -> {last}"
    );
}

/// The new kind's Jacobian against central differences of its error.
#[test]
fn the_height_jacobian_matches_finite_differences() {
    let (model, _) = common::hoap3();
    let rf = model.frame("R_FOOT").unwrap();
    let mut task = HeightTask {
        frame: model.frame("WAIST").unwrap(),
        height: 0.2,
        scratch: DMatrix::zeros(6, model.nq()),
    };
    let targets = Targets::default();
    let mut eval = |q: &[f64]| {
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, q).unwrap();
        let ctx = TaskContext {
            model: &model,
            data: &data,
            q,
            reference: rf,
            targets: &targets,
        };
        let (mut e, mut j) = ([0.0], DMatrix::zeros(1, model.nq()));
        task.compute(&ctx, &mut e, &mut j.as_view_mut());
        (e[0], j)
    };
    let mut r = common::rng(21);
    for _ in 0..20 {
        let q = common::random_q(&mut r, model.nq());
        let (_, j) = eval(&q);
        for c in 0..model.nq() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += 1e-6;
            qm[c] -= 1e-6;
            let fd = -(eval(&qp).0 - eval(&qm).0) / 2e-6;
            assert!(
                (fd - j[(0, c)]).abs() < 1e-6,
                "col {c}: {fd} vs {}",
                j[(0, c)]
            );
        }
    }
}

/// A one-row task that claims its Jacobian is in the root's axes: the stack
/// turns errors three rows at a time, so it refuses the task.
#[derive(Debug)]
struct OneRowInRootAxes;

impl Task for OneRowInRootAxes {
    fn dim(&self) -> usize {
        1
    }

    fn compute(&mut self, _: &TaskContext, error: &mut [f64], _: &mut DMatrixViewMut<f64>) {
        error[0] = 0.0;
    }

    fn jacobian_in_root_axes(&self) -> bool {
        true
    }
}

#[test]
fn a_task_in_the_root_axes_needs_rows_in_threes() {
    // From the configuration: a registered kind in `[[stack]]`.
    let (model, _) = common::hoap3();
    let mut registry = TaskRegistry::builtin();
    registry.register("height", |_| Ok(Box::new(OneRowInRootAxes)));
    let refused = Controller::with_registry(model, config_with_height(0.2), &registry)
        .err()
        .expect("a one-row task in the root's axes, from the file");
    let msg = refused.to_string();
    assert!(
        msg.contains("waist_height") && msg.contains("3 or 6 rows"),
        "{msg}"
    );
    // Inserted at run time.
    let (model, cfg) = common::hoap3();
    let mut ctrl = Controller::new(model, cfg).expect("controller");
    let err = ctrl
        .insert_task(1, "odd", OneRowInRootAxes, 0.1)
        .expect_err("a one-row task in the root's axes");
    let msg = err.to_string();
    assert!(
        msg.contains("root's axes") && msg.contains("3 or 6 rows"),
        "{msg}"
    );
    assert_eq!(
        ctrl.stack_mut().task_names().count(),
        4,
        "the stack is as it was"
    );
}
