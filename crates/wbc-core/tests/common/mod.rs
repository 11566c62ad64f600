//! Shared by the integration tests: random URDF trees and random configurations.
#![allow(dead_code)]

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

pub fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

fn v3(r: &mut StdRng, s: f64) -> String {
    format!(
        "{} {} {}",
        r.random_range(-s..s),
        r.random_range(-s..s),
        r.random_range(-s..s)
    )
}

/// A random tree of `n` links with revolute, continuous, prismatic and fixed joints,
/// random axes, offsets and rotations, and random positive-definite inertias.
pub fn random_urdf(seed: u64, n: usize) -> String {
    let mut r = rng(seed);
    let mut s = String::from("<?xml version=\"1.0\"?>\n<robot name=\"random\">\n");
    for i in 0..n {
        let (a, b, c) = (
            r.random_range(0.01..0.1),
            r.random_range(0.01..0.1),
            r.random_range(0.01..0.1),
        );
        s += &format!(
            "<link name=\"l{i}\"><inertial><origin xyz=\"{}\" rpy=\"{}\"/><mass value=\"{}\"/>\
             <inertia ixx=\"{}\" iyy=\"{}\" izz=\"{}\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>\n",
            v3(&mut r, 0.1),
            v3(&mut r, 3.0),
            r.random_range(0.05..2.0),
            b + c,
            a + c,
            a + b
        );
    }
    for i in 1..n {
        let parent = r.random_range(0..i);
        let kind = ["revolute", "continuous", "prismatic", "fixed"][r.random_range(0..4)];
        s += &format!(
            "<joint name=\"j{i}\" type=\"{kind}\"><parent link=\"l{parent}\"/><child link=\"l{i}\"/>\
             <origin xyz=\"{}\" rpy=\"{}\"/><axis xyz=\"{}\"/>\
             <limit lower=\"-2\" upper=\"2\" effort=\"1\" velocity=\"1\"/></joint>\n",
            v3(&mut r, 0.3),
            v3(&mut r, 3.0),
            v3(&mut r, 1.0)
        );
    }
    s + "</robot>\n"
}

pub fn random_q(r: &mut StdRng, nq: usize) -> Vec<f64> {
    (0..nq).map(|_| r.random_range(-1.5..1.5)).collect()
}

pub fn hoap3_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/hoap3.urdf")
}

/// HOAP-3's model and controller configuration from `models/`.
pub fn hoap3() -> (wbc_core::Model, wbc_core::ControllerConfig) {
    let model = wbc_core::Model::from_urdf_file(hoap3_path()).expect("model");
    let cfg = wbc_core::ControllerConfig::from_toml_file(hoap3_path().with_extension("toml"))
        .expect("config");
    (model, cfg)
}

#[allow(clippy::approx_constant)] // the rest posture as docs/design.md gives it
/// The rest posture of docs/design.md ("HOAP-3 data"), in the model's joint order.
pub fn rest(model: &wbc_core::Model) -> Vec<f64> {
    let table = [
        ("CHEST_R_SFE_joint", 0.872665),
        ("R_SFE_R_SAA_joint", -0.523599),
        ("R_SAA_R_SHR_joint", -0.523599),
        ("R_SHR_R_EB_joint", -1.047198),
        ("R_EB_R_WR_joint", -0.523599),
        ("CHEST_L_SFE_joint", 0.872665),
        ("L_SFE_L_SAA_joint", 0.523599),
        ("L_SAA_L_SHR_joint", 0.523599),
        ("L_SHR_L_EB_joint", -1.047198),
        ("L_EB_L_WR_joint", -0.523599),
        ("WAIST_R_LR_joint", -0.174533),
        ("R_LR_R_LAA_joint", -0.087266),
        ("R_LAA_R_LFE_joint", -0.174533),
        ("R_LFE_R_KN_joint", 0.349066),
        ("R_KN_R_AFE_joint", -0.174533),
        ("R_AFE_R_AAA_joint", 0.104720),
        ("WAIST_L_LR_joint", 0.174533),
        ("L_LR_L_LAA_joint", 0.087266),
        ("L_LAA_L_LFE_joint", -0.174533),
        ("L_LFE_L_KN_joint", 0.349066),
        ("L_KN_L_AFE_joint", -0.174533),
        ("L_AFE_L_AAA_joint", -0.104720),
    ];
    let mut q = vec![0.0; model.nq()];
    for (n, v) in table {
        q[model.joint_index(n).expect("joint")] = v;
    }
    q
}
