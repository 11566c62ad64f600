//! The strict hierarchy on HOAP-3's own task Jacobians at random configurations.

mod common;

use nalgebra::{DMatrix, DVector};
use wbc_core::com::com_jacobian;
use wbc_core::hierarchy::Hierarchy;
use wbc_core::jacobian::frame_jacobian;
use wbc_core::kinematics::forward_kinematics;
use wbc_core::{Data, Model};

#[test]
fn lower_levels_never_change_the_first_order_motion_of_higher_ones() {
    let model = Model::from_urdf_file(common::hoap3_path()).unwrap();
    let n = model.nq();
    let rf = model.frame("R_FOOT").unwrap();
    let lf = model.frame("L_FOOT").unwrap();
    let waist = model.frame("WAIST").unwrap();
    let hand = model.frame("R_HAND").unwrap();
    let mut data = Data::new(&model);
    let mut r = common::rng(42);
    let mut h = Hierarchy::new(n, 0.01, 1e-10);
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        let q = common::random_q(&mut r, n);
        forward_kinematics(&model, &mut data, &q).unwrap();
        let mut rfp = DMatrix::zeros(6, n);
        let mut com = DMatrix::zeros(3, n);
        let mut body6 = DMatrix::zeros(6, n);
        let mut hand6 = DMatrix::zeros(6, n);
        frame_jacobian(&model, &data, lf, Some(rf), &mut rfp).unwrap();
        com_jacobian(&model, &data, Some(rf), &mut com).unwrap();
        frame_jacobian(&model, &data, waist, Some(rf), &mut body6).unwrap();
        frame_jacobian(&model, &data, hand, Some(rf), &mut hand6).unwrap();
        // The paper's stack with a hand-position task inserted between levels 3 and 4.
        let levels = [
            rfp,
            com,
            body6.rows(3, 3).into_owned(),
            hand6.rows(0, 3).into_owned(),
        ];
        let errors: Vec<Vec<f64>> = levels
            .iter()
            .map(|j| {
                (0..j.nrows())
                    .map(|_| common::random_q(&mut r, 1)[0] * 1e-3)
                    .collect()
            })
            .collect();
        let posture: Vec<f64> = common::random_q(&mut r, n)
            .iter()
            .map(|x| x * 1e-3)
            .collect();
        h.reset(&vec![true; n]);
        let mut partial: Vec<DVector<f64>> = Vec::new();
        for (j, e) in levels.iter().zip(&errors) {
            h.push(j.as_view(), e);
            partial.push(h.dq().clone());
        }
        h.push_joint_space(&posture);
        let full = h.dq().clone();
        for (k, j) in levels.iter().enumerate() {
            let d = (j * &full - j * &partial[k]).amax();
            worst = worst.max(d);
            assert!(d < 1e-9, "level {k}: {d}");
        }
    }
    eprintln!("largest change of a higher level's first-order motion: {worst:e}");
}
