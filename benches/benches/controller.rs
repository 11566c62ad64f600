//! The 1 kHz step of HOAP-3 and its parts: hierarchy alone, stabilizer alone, whole step.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, Vector2};
use wbc_benches::{forces, frames, hoap3, hoap3_config, standing};
use wbc_core::com::com_jacobian;
use wbc_core::hierarchy::Hierarchy;
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::forward_kinematics;
use wbc_core::reference::WalkParams;
use wbc_core::stabilizer::Stabilizer;
use wbc_core::task::OrientationTask;
use wbc_core::{Controller, Data, ReferenceRequest};

fn hierarchy(c: &mut Criterion) {
    let model = hoap3();
    let mut data = Data::new(&model);
    let q = standing(&model);
    forward_kinematics(&model, &mut data, &q).expect("fk");
    let n = model.nq();
    let frames = frames(&model);
    let rf = frames.right_foot;
    let mut j1 = DMatrix::zeros(6, n);
    let mut j2 = DMatrix::zeros(3, n);
    let mut jb = DMatrix::zeros(6, n);
    frame_jacobian(&model, &data, frames.left_foot, Some(rf), &mut j1).expect("j");
    com_jacobian(&model, &data, Some(rf), &mut j2).expect("j");
    frame_jacobian(&model, &data, frames.body, Some(rf), &mut jb).expect("j");
    let j3 = jb.rows(3, 3).into_owned();
    let mut h = Hierarchy::new(n, 0.01, 1e-10);
    let controlled = vec![true; n];
    let e6 = [1e-4; 6];
    let en = vec![1e-4; n];
    c.bench_function("hierarchy 6+3+3+nq", |b| {
        b.iter(|| {
            h.reset(&controlled);
            h.push(j1.as_view(), black_box(&e6));
            h.push(j2.as_view(), black_box(&e6[..3]));
            h.push(j3.as_view(), black_box(&e6[..3]));
            h.push_joint_space(black_box(&en));
            h.dq()[0]
        })
    });
}

fn stabilizer(c: &mut Criterion) {
    let mut s = Stabilizer::new(hoap3_config().stabilizer).expect("stabilizer");
    let mut k = 0u64;
    c.bench_function("stabilizer", |b| {
        b.iter(|| {
            k += 1;
            let x = (k as f64 * 1e-3).sin() * 0.01;
            s.update(
                black_box(Vector2::new(x, -x)),
                Vector2::new(0.5 * x, x),
                40.0,
                45.0,
                0.3,
                1e-3,
            )
        })
    });
}

/// HOAP-3's controller after its first step, walking from its stance, and
/// the configuration it stands at.
fn walking() -> (Controller, Vec<f64>) {
    let model = hoap3();
    let q = standing(&model);
    let mut ctrl = Controller::new(model, hoap3_config()).expect("controller");
    ctrl.step(&q, &forces(0), 0.0).expect("step");
    ctrl.set_reference(ReferenceRequest::Walk {
        params: WalkParams::default(),
        from_stance: true,
    })
    .expect("walk");
    (ctrl, q)
}

fn step(c: &mut Criterion) {
    let (mut ctrl, mut q) = walking();
    let mut k = 1u64;
    c.bench_function("controller step (walk, stabilizer on)", |b| {
        b.iter(|| {
            let cmd = ctrl
                .step(black_box(&q), &forces(k), k as f64 * 1e-3)
                .expect("step");
            q.copy_from_slice(cmd);
            k += 1;
        })
    });
}

/// The step when a task is handed out every period (as a Python loop that
/// sets a target each step does): the stack's bookkeeping of what it reads.
fn step_with_task_mut(c: &mut Criterion) {
    let (mut ctrl, mut q) = walking();
    let body = ctrl
        .stack()
        .handle::<OrientationTask>("body_orientation")
        .expect("body orientation task");
    let mut k = 1u64;
    c.bench_function("controller step, a task handed out every period", |b| {
        b.iter(|| {
            if let Some(task) = ctrl.task_mut(body) {
                task.target = black_box(None);
            }
            let cmd = ctrl
                .step(black_box(&q), &forces(k), k as f64 * 1e-3)
                .expect("step");
            q.copy_from_slice(cmd);
            k += 1;
        })
    });
}

criterion_group!(benches, hierarchy, stabilizer, step, step_with_task_mut);
criterion_main!(benches);
