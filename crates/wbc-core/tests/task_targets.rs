//! A task target that is not finite (set through `task_mut`, or given by a
//! custom reference) makes the step refuse naming the task, not the joint the
//! non-finite solution first shows in; the command is held. (A posture's
//! targets are checked before the step, with its shape: tests/task_fields.rs.)

mod common;

use nalgebra::Vector3;
use wbc_core::reference::{AnyReference, StanceReference};
use wbc_core::task::ComTask;
use wbc_core::{Controller, ReferenceRequest, StepError};

use common::{stepped_hoap3 as controller, STANDING_FORCES as FORCES};

/// The task the refused step names, the command held.
fn blamed(c: &mut Controller, q: &[f64]) -> String {
    let held = c.command().to_vec();
    let e = c.step(q, &FORCES, 1e-3).map(|_| ()).expect_err("refused");
    assert_eq!(c.command(), held.as_slice());
    match e {
        StepError::NonFiniteTaskError { task, .. } => task,
        other => panic!("expected the task named, got: {other}"),
    }
}

#[test]
fn a_non_finite_target_is_blamed_on_its_task() {
    for target in [f64::NAN, f64::INFINITY] {
        let (mut c, q) = controller();
        let com = ComTask {
            target: Some(Vector3::new(target, 0.0, 0.2)),
        };
        c.insert_task(0, "fixed_com", com, 0.5).expect("inserted");
        assert_eq!(blamed(&mut c, &q), "fixed_com", "target {target}");
    }
}

#[test]
fn a_custom_reference_with_a_nan_is_blamed_on_a_task_reading_it() {
    let (mut c, q) = controller();
    let mut sample = *c.stance().expect("stance");
    sample.com.x = f64::NAN;
    let custom = AnyReference::Stance(StanceReference::from_sample(sample));
    c.set_reference(ReferenceRequest::Custom(custom))
        .expect("accepted");
    let com = c.stack().tasks()[1].name().to_string();
    assert_eq!(blamed(&mut c, &q), com);
}
