//! Kinematics of HOAP-3: forward kinematics and the Jacobians the step needs.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;
use wbc_benches::{frames, hoap3, standing};
use wbc_core::com::com_jacobian;
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::forward_kinematics;
use wbc_core::Data;

fn kinematics(c: &mut Criterion) {
    let model = hoap3();
    let mut data = Data::new(&model);
    let q = standing(&model);
    let frames = frames(&model);
    let (rf, lf) = (frames.right_foot, frames.left_foot);
    let mut j6 = DMatrix::zeros(6, model.nq());
    let mut j3 = DMatrix::zeros(3, model.nq());
    forward_kinematics(&model, &mut data, &q).expect("fk");

    c.bench_function("forward_kinematics", |b| {
        b.iter(|| forward_kinematics(&model, &mut data, black_box(&q)).expect("fk"))
    });
    c.bench_function("frame_jacobian L_FOOT", |b| {
        b.iter(|| frame_jacobian(&model, &data, black_box(lf), None, &mut j6).expect("jacobian"))
    });
    c.bench_function("frame_jacobian L_FOOT in R_FOOT", |b| {
        b.iter(|| {
            frame_jacobian(&model, &data, black_box(lf), Some(rf), &mut j6).expect("jacobian")
        })
    });
    c.bench_function("com_jacobian in R_FOOT", |b| {
        b.iter(|| com_jacobian(&model, &data, black_box(Some(rf)), &mut j3).expect("jacobian"))
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
