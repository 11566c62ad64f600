//! Reference kinds (`stance`, `sine`, `walk`) and their parameters, shared by
//! `wbc bench` and the scenarios of `wbc run`; [`crate::control::request`]
//! turns them into the controller's reference requests.

use serde::Serialize;
use wbc_core::reference::WalkParams;

/// The kind of reference, as `--reference` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReferenceKind {
    Stance,
    Sine,
    Walk,
}

/// A reference with its parameters (SI units). Each is laid on the stance
/// the controller captures at its first step.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Reference {
    /// Keep the initial stance.
    Stance,
    /// CoM forward: `(amplitude + growth * t) * sin(2 pi t / period)` (the
    /// paper's first experiment grows the amplitude until the fall).
    Sine {
        amplitude: f64,
        period: f64,
        growth: f64,
    },
    /// Cyclic walking (section 3.4-3.5); the step width and the CoM height
    /// are the stance's.
    Walk {
        step_length: f64,
        step_height: f64,
        /// One cycle: a left then a right step, s.
        period: f64,
        double_support: f64,
        /// Time over which the sway grows before the first step, s.
        start_ramp: f64,
        /// Lateral sway as a share of half the step width.
        com_sway: f64,
        /// How far the CoM comes down over the start ramp, m.
        com_drop: f64,
    },
}

impl Reference {
    /// The reference of this kind with its default parameters.
    pub fn default_of(kind: ReferenceKind) -> Self {
        match kind {
            ReferenceKind::Stance => Reference::Stance,
            ReferenceKind::Sine => Reference::Sine {
                amplitude: 0.01,
                period: 1.5,
                growth: 0.0,
            },
            ReferenceKind::Walk => {
                let w = WalkParams::default();
                Reference::Walk {
                    step_length: w.step_length,
                    step_height: w.step_height,
                    period: w.period,
                    double_support: w.double_support,
                    start_ramp: w.start_ramp,
                    com_sway: w.com_sway,
                    com_drop: w.com_drop,
                }
            }
        }
    }

    /// The kind's name.
    pub fn kind(&self) -> &'static str {
        match self {
            Reference::Stance => "stance",
            Reference::Sine { .. } => "sine",
            Reference::Walk { .. } => "walk",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_the_core() {
        assert_eq!(
            Reference::default_of(ReferenceKind::Stance).kind(),
            "stance"
        );
        match Reference::default_of(ReferenceKind::Walk) {
            Reference::Walk { period, .. } => assert_eq!(period, WalkParams::default().period),
            other => panic!("{other:?}"),
        }
    }
}
