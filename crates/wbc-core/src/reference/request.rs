//! What the controller is asked to track, made concrete once the stance is known.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};

use super::{
    AnyReference, ReferenceSample, SineParams, SineReference, StanceParams, StanceReference,
    WalkParams, WalkReference,
};
use crate::config::ConfigError;

/// What the controller tracks; patterns are laid on the stance captured at the first step.
#[derive(Debug, Clone)]
pub enum ReferenceRequest {
    /// Hold the captured stance (the default).
    Stance,
    /// Experiment 1: the captured stance with com.x + A(t) sin(2 pi t / period),
    /// A(t) = a0 + growth t.
    Sine { a0: f64, growth: f64, period: f64 },
    /// Cyclic walking; with `from_stance` the step width and CoM height are the
    /// captured stance's.
    Walk {
        params: WalkParams,
        from_stance: bool,
    },
    /// A reference given whole by the caller.
    Custom(AnyReference),
}

fn stance_params(s: &ReferenceSample) -> StanceParams {
    let (lr, lp, ly) = s.left_in_right.rotation.euler_angles();
    let (br, bp, by) = s.body.euler_angles();
    StanceParams {
        left_position: s.left_in_right.translation.vector.into(),
        left_rpy: [lr, lp, ly],
        com: s.com.into(),
        body_rpy: [br, bp, by],
    }
}

pub(crate) fn build_reference(
    request: &ReferenceRequest,
    stance: &ReferenceSample,
    h_com: f64,
) -> Result<AnyReference, ConfigError> {
    let bad = |e: crate::reference::ReferenceError| ConfigError::Invalid {
        field: format!("reference.{}", e.field),
        reason: e.reason.to_string(),
    };
    Ok(match request {
        ReferenceRequest::Stance => AnyReference::Stance(StanceReference::from_sample(*stance)),
        ReferenceRequest::Sine { a0, growth, period } => {
            let p = SineParams {
                base: stance_params(stance),
                a0: *a0,
                growth: *growth,
                period: *period,
            };
            AnyReference::Sine(SineReference::new(&p).map_err(bad)?)
        }
        ReferenceRequest::Walk {
            params,
            from_stance,
        } => {
            let mut p = params.clone();
            if *from_stance {
                p.step_width = stance.left_in_right.translation.vector.y;
                p.com_height = h_com;
            }
            AnyReference::Walk(WalkReference::new(&p).map_err(|e| {
                // A value the caller did not give: say where it came from.
                let taken = match e.field {
                    "step_width" => Some(p.step_width),
                    "com_height" => Some(p.com_height),
                    _ => None,
                };
                match taken.filter(|_| *from_stance) {
                    Some(v) => ConfigError::Invalid {
                        field: format!("reference.{}", e.field),
                        reason: format!("{}, and from_stance took {v} from the stance", e.reason),
                    },
                    None => bad(e),
                }
            })?)
        }
        ReferenceRequest::Custom(r) => r.clone(),
    })
}

pub(crate) fn default_sample() -> ReferenceSample {
    ReferenceSample {
        left_in_right: Isometry3::identity(),
        com: Vector3::zeros(),
        body: UnitQuaternion::identity(),
    }
}
