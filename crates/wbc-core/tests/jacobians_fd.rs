//! Every Jacobian against central finite differences at random configurations.

mod common;

use nalgebra::{DMatrix, Vector3};
use wbc_core::com::{com, com_jacobian};
use wbc_core::jacobian::{frame_angular_jacobian, frame_jacobian};
use wbc_core::kinematics::{forward_kinematics, frame_placement};
use wbc_core::so3;
use wbc_core::{Data, FrameId, Model};

const H: f64 = 1e-6;
const TOL: f64 = 1e-6;

/// Central differences: column j is `diff(at(q + h e_j), at(q - h e_j)) / 2h`.
fn central<T>(
    model: &Model,
    q: &[f64],
    rows: usize,
    at: impl Fn(&Data) -> T,
    diff: impl Fn(&T, &T) -> nalgebra::DVector<f64>,
) -> DMatrix<f64> {
    let mut data = Data::new(model);
    let mut out = DMatrix::zeros(rows, model.nq());
    for j in 0..model.nq() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[j] += H;
        qm[j] -= H;
        forward_kinematics(model, &mut data, &qp).unwrap();
        let a = at(&data);
        forward_kinematics(model, &mut data, &qm).unwrap();
        let b = at(&data);
        out.set_column(j, &(diff(&a, &b) / (2.0 * H)));
    }
    out
}

/// Finite-difference 6 x nq Jacobian of `frame` relative to `reference`.
fn fd_frame(model: &Model, q: &[f64], frame: FrameId, reference: Option<FrameId>) -> DMatrix<f64> {
    central(
        model,
        q,
        6,
        |d| frame_placement(d, frame, reference),
        |a, b| {
            let dp = a.translation.vector - b.translation.vector;
            let dw = so3::log(&(a.rotation * b.rotation.inverse()).to_rotation_matrix());
            nalgebra::DVector::from_iterator(6, dp.iter().chain(dw.iter()).copied())
        },
    )
}

fn fd_com(model: &Model, q: &[f64], reference: Option<FrameId>) -> DMatrix<f64> {
    central(
        model,
        q,
        3,
        |d| -> Vector3<f64> { com(d, reference) },
        |a, b| nalgebra::DVector::from_column_slice((a - b).as_slice()),
    )
}

fn check_model(model: &Model, seed: u64, configs: usize, pairs: &[(FrameId, Option<FrameId>)]) {
    let mut r = common::rng(seed);
    let mut data = Data::new(model);
    let mut j6 = DMatrix::zeros(6, model.nq());
    let mut j3 = DMatrix::zeros(3, model.nq());
    for _ in 0..configs {
        let q = common::random_q(&mut r, model.nq());
        forward_kinematics(model, &mut data, &q).unwrap();
        for &(f, rf) in pairs {
            frame_jacobian(model, &data, f, rf, &mut j6).unwrap();
            let err = (&j6 - fd_frame(model, &q, f, rf)).amax();
            assert!(err < TOL, "frame {f:?} ref {rf:?}: {err}");
        }
        for rf in pairs.iter().map(|p| p.1) {
            com_jacobian(model, &data, rf, &mut j3).unwrap();
            let err = (&j3 - fd_com(model, &q, rf)).amax();
            assert!(err < TOL, "com ref {rf:?}: {err}");
        }
    }
}

#[test]
fn random_trees_match_finite_differences() {
    for seed in 0..20u64 {
        let model = Model::from_urdf_str(&common::random_urdf(seed, 12)).unwrap();
        let n = model.nframes();
        let pairs = [
            (FrameId(n - 1), None),
            (FrameId(n - 1), Some(FrameId(n / 2))),
            (FrameId(n / 3), Some(FrameId(n - 2))),
        ];
        check_model(&model, 100 + seed, 5, &pairs);
    }
}

#[test]
fn hoap3_matches_finite_differences_at_100_configurations() {
    let model = Model::from_urdf_file(common::hoap3_path()).unwrap();
    let f = |n: &str| model.frame(n).unwrap();
    let rf = f("R_FOOT");
    let pairs = [
        (f("L_FOOT"), Some(rf)),
        (f("CHEST"), Some(rf)),
        (f("R_HAND"), Some(rf)),
        (f("L_FOOT"), None),
        (f("HEAD"), None),
    ];
    check_model(&model, 7, 100, &pairs);
}

#[test]
fn the_angular_jacobian_is_the_frame_jacobians_angular_rows_bit_for_bit() {
    let model = Model::from_urdf_file(common::hoap3_path()).unwrap();
    let n = model.nq();
    let frames = ["WAIST", "L_FOOT", "R_FOOT", "R_HAND", "HEAD"];
    let mut data = Data::new(&model);
    let mut r = common::rng(7);
    let (mut full, mut angular) = (DMatrix::zeros(6, n), DMatrix::zeros(3, n));
    for _ in 0..20 {
        let q = common::random_q(&mut r, n);
        forward_kinematics(&model, &mut data, &q).unwrap();
        for f in frames {
            let frame = model.frame(f).unwrap();
            for reference in [None, Some(model.frame("R_FOOT").unwrap())] {
                frame_jacobian(&model, &data, frame, reference, &mut full).unwrap();
                frame_angular_jacobian(&model, &data, frame, reference, &mut angular).unwrap();
                for (a, b) in angular.iter().zip(full.rows(3, 3).iter()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{f} in {reference:?}");
                }
            }
        }
    }
    // A wrong shape is refused, not written.
    let mut wrong = DMatrix::zeros(6, n);
    let frame = model.frame("WAIST").unwrap();
    assert!(frame_angular_jacobian(&model, &data, frame, None, &mut wrong).is_err());
}
