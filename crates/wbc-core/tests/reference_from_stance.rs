//! A walk set before the first step, `from_stance`, that the stance captured
//! then makes invalid (feet the wrong way round: a step width that is not
//! positive) is refused at that step naming it, then the stance is held; it
//! was dropped in silence, the robot standing, `reference_request` still
//! saying it walked.

mod common;

use wbc_core::reference::WalkParams;
use wbc_core::{Controller, ReferenceRequest, StepError};

const FORCES: [f64; 8] = [10.8; 8];

#[test]
fn a_walk_the_stance_makes_invalid_is_refused_at_the_first_step() {
    let (model, mut cfg) = common::hoap3();
    let f = &mut cfg.frames;
    std::mem::swap(&mut f.left_foot, &mut f.right_foot);
    std::mem::swap(&mut f.left_sensors, &mut f.right_sensors);
    std::mem::swap(&mut cfg.feet.left_fsr, &mut cfg.feet.right_fsr);
    let q = common::rest(&model);
    let mut c = Controller::new(model, cfg).expect("controller");
    let walk = ReferenceRequest::Walk {
        params: WalkParams::default(),
        from_stance: true,
    };
    c.set_reference(walk).expect("valid as given");
    let e = c.step(&q, &FORCES, 0.0).expect_err("refused");
    assert!(matches!(e, StepError::ReferenceRefused(_)), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("reference.step_width") && msg.contains("from the stance"),
        "{msg}"
    );
    assert!(c.command().is_empty());
    assert!(matches!(c.reference_request(), ReferenceRequest::Stance));
    c.step(&q, &FORCES, 1e-3).expect("the stance held");
}
