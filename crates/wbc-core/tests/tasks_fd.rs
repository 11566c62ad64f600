//! Each task's Jacobian against central finite differences of its own error:
//! at the target, d(error)/dq = -J (the error is desired minus current).

mod common;

use nalgebra::DMatrix;
use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::task::{
    ComTask, FrameTask, FrameTaskKind, JointLimitsTask, OrientationTask, PostureTask,
    RelativeFramePoseTask, Targets, Task, TaskContext,
};
use wbc_core::{Data, Model};

const H: f64 = 1e-6;

fn model() -> Model {
    Model::from_urdf_file(common::hoap3_path()).unwrap()
}

/// Targets equal to the current state at `q`, so every error is zero there.
fn targets_at(model: &Model, q: &[f64]) -> Targets {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    let rf = model.frame("R_FOOT").unwrap();
    let waist = frame_placement(&data, model.frame("WAIST").unwrap(), Some(rf));
    Targets {
        left_in_right: frame_placement(&data, model.frame("L_FOOT").unwrap(), Some(rf)),
        com: wbc_core::com::com(&data, Some(rf)),
        body: waist.rotation,
        ..Targets::default()
    }
}

/// The task's error and Jacobian at `q`, the Jacobian in the error's axes
/// (turned back from the root's when the task leaves it there).
fn evaluate(
    task: &mut dyn Task,
    model: &Model,
    q: &[f64],
    targets: &Targets,
) -> (Vec<f64>, DMatrix<f64>) {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    let ctx = TaskContext {
        model,
        data: &data,
        q,
        reference: model.frame("R_FOOT").unwrap(),
        targets,
    };
    let mut e = vec![0.0; task.dim()];
    let mut j = DMatrix::zeros(
        if task.is_joint_space() { 0 } else { task.dim() },
        model.nq(),
    );
    task.compute(&ctx, &mut e, &mut j.as_view_mut());
    if task.jacobian_in_root_axes() {
        let back = data.placements()[ctx.reference.0].rotation.inverse();
        for r in (0..j.nrows()).step_by(3) {
            let rows = back.matrix() * j.rows(r, 3);
            j.rows_mut(r, 3).copy_from(&rows);
        }
    }
    (e, j)
}

/// Checks -de/dq == J at 100 random configurations, the targets set at each one.
fn check(name: &str, make: &dyn Fn(&Model) -> Box<dyn Task>, seed: u64) {
    let model = model();
    let mut r = common::rng(seed);
    for _ in 0..100 {
        let q = common::random_q(&mut r, model.nq());
        let targets = targets_at(&model, &q);
        let mut task = make(&model);
        if let Some(f) = task.as_mut().as_any_mut().downcast_mut::<FrameTask>() {
            let mut data = Data::new(&model);
            forward_kinematics(&model, &mut data, &q).unwrap();
            f.target = frame_placement(&data, f.frame, Some(model.frame("R_FOOT").unwrap()));
        }
        let (_, j) = evaluate(task.as_mut(), &model, &q, &targets);
        for c in 0..model.nq() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[c] += H;
            qm[c] -= H;
            let (ep, _) = evaluate(task.as_mut(), &model, &qp, &targets);
            let (em, _) = evaluate(task.as_mut(), &model, &qm, &targets);
            for row in 0..task.dim() {
                let fd = -(ep[row] - em[row]) / (2.0 * H);
                assert!(
                    (fd - j[(row, c)]).abs() < 1e-6,
                    "{name} row {row} col {c}: {fd} vs {}",
                    j[(row, c)]
                );
            }
        }
    }
}

#[test]
fn relative_feet_pose() {
    check(
        "relative_frame_pose",
        &|m| Box::new(RelativeFramePoseTask::new(m.frame("L_FOOT").unwrap())),
        1,
    );
}

#[test]
fn com() {
    check("com", &|_| Box::new(ComTask::default()), 2);
}

#[test]
fn body_orientation() {
    check(
        "orientation",
        &|m| Box::new(OrientationTask::new(m.frame("WAIST").unwrap())),
        3,
    );
}

#[test]
fn frame_tasks_of_every_kind() {
    for (k, kind) in [
        FrameTaskKind::Pose,
        FrameTaskKind::Position,
        FrameTaskKind::Orientation,
    ]
    .into_iter()
    .enumerate()
    {
        // `check` sets the target to the current hand pose, so the error is zero at q.
        check(
            "frame",
            &move |m: &Model| {
                let hand = m.frame("R_HAND").unwrap();
                Box::new(FrameTask::new(
                    hand,
                    kind,
                    nalgebra::Isometry3::identity(),
                    m.nq(),
                ))
            },
            10 + k as u64,
        );
    }
}

#[test]
fn posture() {
    // Any target: the Jacobian of e = target - q[joints] does not depend on it.
    check(
        "posture",
        &|m| {
            let joints = vec![0, 3, m.nq() - 1];
            Box::new(PostureTask::new(joints, vec![0.1, -0.2, 0.3]).unwrap())
        },
        4,
    );
}

#[test]
fn joint_limits_pull_towards_comfort() {
    let model = model();
    let task = JointLimitsTask::new(model.lower_limits(), model.upper_limits());
    let q = vec![0.0; model.nq()];
    let targets = Targets::default();
    let mut t: Box<dyn Task> = Box::new(task.clone());
    let (e, _) = evaluate(t.as_mut(), &model, &q, &targets);
    for i in 0..model.nq() {
        let (lo, hi) = (model.lower_limits()[i], model.upper_limits()[i]);
        let expected = 2.0 * (0.5 * (lo + hi) - q[i]) / (hi - lo);
        assert!((e[i] - expected).abs() < 1e-12);
        // The error points from q towards the comfort value.
        assert!(e[i] * (task.comfort[i] - q[i]) >= 0.0);
    }
    // d e / d q = -diag(2 / range)
    let mut qp = q.clone();
    qp[0] += H;
    let (ep, _) = evaluate(t.as_mut(), &model, &qp, &targets);
    let range = model.upper_limits()[0] - model.lower_limits()[0];
    assert!(((ep[0] - e[0]) / H + 2.0 / range).abs() < 1e-6);
}

/// The feedforward of each task is the change of its error when only the
/// target moves by one period: exact for positions; for orientations up to
/// the Baker-Campbell-Hausdorff term |e| |d| / 2 (small while tracking).
#[test]
fn feedforward_is_the_error_change_of_a_moving_target() {
    let model = model();
    let mut r = common::rng(17);
    // Each with the rows of its error that are angular.
    let mut tasks: Vec<(Box<dyn Task>, std::ops::Range<usize>)> = vec![
        (
            Box::new(RelativeFramePoseTask::new(model.frame("L_FOOT").unwrap())),
            3..6,
        ),
        (Box::new(ComTask::default()), 0..0),
        (
            Box::new(OrientationTask::new(model.frame("WAIST").unwrap())),
            0..3,
        ),
    ];
    for _ in 0..100 {
        let q = common::random_q(&mut r, model.nq());
        let now = targets_at(&model, &q);
        // A target one period later: moved by about 1 mm and 1 mrad.
        let d = common::random_q(&mut r, 6);
        let step = nalgebra::Vector3::new(d[0], d[1], d[2]) * 1e-3;
        let delta = nalgebra::Vector3::new(d[3], d[4], d[5]) * 1e-3;
        let turn = nalgebra::UnitQuaternion::from_scaled_axis(delta);
        let next = Targets {
            left_in_right: nalgebra::Isometry3::from_parts(
                (now.left_in_right.translation.vector + step).into(),
                turn * now.left_in_right.rotation,
            ),
            com: now.com + step,
            body: turn * now.body,
            ..now
        };
        // Away from the target, so the error is not zero.
        let mut q_off = q.clone();
        q_off.iter_mut().for_each(|x| *x += 0.01);
        for (k, (task, angular_rows)) in tasks.iter_mut().enumerate() {
            let (e_now, _) = evaluate(task.as_mut(), &model, &q_off, &now);
            let (e_next, _) = evaluate(task.as_mut(), &model, &q_off, &next);
            let mut ff = vec![0.0; task.dim()];
            task.feedforward(&now, &next, &mut ff);
            let e_ang = angular_rows
                .clone()
                .map(|r| e_now[r] * e_now[r])
                .sum::<f64>()
                .sqrt();
            for row in 0..task.dim() {
                let change = e_next[row] - e_now[row];
                let tol = if angular_rows.contains(&row) {
                    0.5 * e_ang * delta.norm() + delta.norm_squared()
                } else {
                    1e-15
                };
                assert!(
                    (ff[row] - change).abs() <= tol,
                    "task {k} row {row}: feedforward {} vs change {change}",
                    ff[row]
                );
            }
            assert!(ff.iter().any(|x| x.abs() > 1e-5), "task {k}");
        }
    }
    // A joint-space task's target is not in the Targets: no feedforward.
    let limits = JointLimitsTask::new(model.lower_limits(), model.upper_limits());
    let mut ff = vec![1.0; model.nq()];
    let t = Targets::default();
    limits.feedforward(&t, &t, &mut ff);
    assert!(ff.iter().all(|&x| x == 0.0));
}
