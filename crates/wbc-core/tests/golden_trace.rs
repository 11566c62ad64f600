//! The HOAP-3 default controller over 3 s of the walk reference on a
//! kinematic plant (the command is the next step's q, the forces a fixed
//! moving pattern), hashed bit for bit: a refactoring of the controller must
//! leave every command, locked joint and task error exactly as it was.
//!
//! Re-record `GOLDEN` only for a change meant to alter the results, and say
//! so in the commit.

mod common;

use wbc_core::reference::WalkParams;
use wbc_core::{Controller, ReferenceRequest};

/// FNV-1a over the bits of every command and of the telemetry's task errors.
const GOLDEN: u64 = 0x037d_7b8b_2368_8f7a;

/// The same with the active set started cold every period
/// (`solver.active_set_refresh = 1`): the trace before the warm start, which
/// must not change it.
const GOLDEN_COLD: u64 = 0x38b6_b412_10f1_d880;

struct Fnv(u64);

impl Fnv {
    fn add(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// Uneven forces that move with the step, so the stabilizer, the foot
/// damping and the force difference control work throughout.
fn forces(k: usize) -> [f64; 8] {
    let s = (k as f64 * 0.003).sin();
    let c = (k as f64 * 0.0021).cos();
    [
        12.0 + 8.0 * s,
        10.0 + 3.0 * c,
        11.0,
        9.0 - 5.0 * s,
        10.0 - 2.0 * c,
        12.0 - 6.0 * s,
        9.0,
        11.0 + 4.0 * s,
    ]
}

pub fn trace(ctrl: &mut Controller, mut q: Vec<f64>) -> u64 {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    ctrl.step(&q, &forces(0), 0.0).expect("first step");
    ctrl.set_reference(ReferenceRequest::Walk {
        params: WalkParams::default(),
        from_stance: true,
    })
    .expect("walk");
    for k in 1..=3000 {
        // Every third step the plant lags the command a little: the measured path.
        let measured: Vec<f64> = if k % 3 == 0 {
            q.iter().map(|x| x - 1e-4).collect()
        } else {
            q.clone()
        };
        let cmd = ctrl
            .step_with_measured(&q, &measured, &forces(k), k as f64 * 1e-3)
            .expect("step")
            .to_vec();
        cmd.iter().for_each(|&x| h.add(x));
        let tel = ctrl.telemetry();
        for e in tel
            .relative_feet_pose_error
            .iter()
            .chain(&tel.com_error)
            .chain(&tel.body_orientation_error)
            .chain(&tel.task_error_norms[..tel.stack_len])
        {
            h.add(*e);
        }
        h.add(tel.resolutions as f64);
        q = cmd;
    }
    h.0
}

#[test]
fn the_default_controller_is_bit_for_bit_unchanged() {
    let (model, cfg) = common::hoap3();
    let q = common::rest(&model);
    let mut ctrl = Controller::new(model, cfg).expect("controller");
    let hash = trace(&mut ctrl, q);
    assert_eq!(hash, GOLDEN, "golden trace: got {hash:#018x}");
}

#[test]
fn the_cold_active_set_is_the_one_before_the_warm_start() {
    let (model, mut cfg) = common::hoap3();
    assert!(cfg.solver.active_set_refresh > 1);
    cfg.solver.active_set_refresh = 1;
    let q = common::rest(&model);
    let mut ctrl = Controller::new(model, cfg).expect("controller");
    let hash = trace(&mut ctrl, q);
    assert_eq!(hash, GOLDEN_COLD, "cold trace: got {hash:#018x}");
}

/// `models/hoap3.toml` writes the paper's stack out; without `[[stack]]` the
/// same stack is the default, with the same results.
#[test]
fn the_default_stack_is_the_one_the_file_writes_out() {
    let (model, mut cfg) = common::hoap3();
    assert_eq!(cfg.stack, wbc_core::config::stack::paper_stack(&cfg));
    cfg.stack.clear();
    let q = common::rest(&model);
    let mut ctrl = Controller::new(model, cfg).expect("controller");
    assert_eq!(trace(&mut ctrl, q), GOLDEN);
}
