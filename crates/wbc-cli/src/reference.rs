//! Reference kinds (`stance`, `sine`, `walk`) and their parameters, shared by
//! `wbc bench` and the scenarios of `wbc run`.
//!
//! PLACEHOLDER: [`Reference::com`] is a stand-in CoM reference so that the
//! harness has something to drive; the references of wbc-core replace it
//! when the controller is wired in (the parameters stay).

use std::f64::consts::TAU;

use serde::Serialize;

/// An axis of the sine reference.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
}

/// The kind of reference, as `--reference` names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReferenceKind {
    Stance,
    Sine,
    Walk,
}

/// A reference with its parameters (SI units).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Reference {
    /// Keep the initial posture.
    Stance,
    /// CoM along `axis`: `(amplitude + growth * t) * sin(2 pi t / period)`
    /// (the paper's first experiment grows the amplitude until the fall).
    Sine {
        axis: Axis,
        amplitude: f64,
        period: f64,
        growth: f64,
    },
    /// Cyclic walking references (section 3.4-3.5).
    Walk {
        step_length: f64,
        step_width: f64,
        step_height: f64,
        period: f64,
        double_support: f64,
    },
}

impl Reference {
    /// The reference of this kind with its default parameters.
    pub fn default_of(kind: ReferenceKind) -> Self {
        match kind {
            ReferenceKind::Stance => Reference::Stance,
            ReferenceKind::Sine => Reference::Sine {
                axis: Axis::X,
                amplitude: 0.01,
                period: 1.5,
                growth: 0.0,
            },
            ReferenceKind::Walk => Reference::Walk {
                step_length: 0.03,
                step_width: 0.088,
                step_height: 0.02,
                period: 1.0,
                double_support: 0.2,
            },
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

    /// PLACEHOLDER: desired CoM at time `t` from the initial CoM `com0` and
    /// the centre `mid` between the feet. `walk` only sways the CoM from one
    /// foot towards the other, since the placeholder does not move the feet.
    pub fn com(&self, t: f64, com0: &[f64; 3], mid: &[f64; 2]) -> [f64; 3] {
        match *self {
            Reference::Stance => *com0,
            Reference::Sine {
                axis,
                amplitude,
                period,
                growth,
            } => {
                let a = (amplitude + growth * t) * (TAU * t / period).sin();
                let mut c = *com0;
                match axis {
                    Axis::X => c[0] += a,
                    Axis::Y => c[1] += a,
                }
                c
            }
            Reference::Walk {
                step_width, period, ..
            } => {
                // One step per period, alternating feet: sway at half the rate.
                let sway = 0.35 * step_width * (TAU * t / (2.0 * period)).sin();
                [mid[0], mid[1] + sway, com0[2]]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sine_grows_and_stance_holds() {
        let com0 = [0.0, 0.044, 0.3];
        let mid = [0.0, 0.044];
        assert_eq!(Reference::Stance.com(3.0, &com0, &mid), com0);
        let sine = Reference::Sine {
            axis: Axis::X,
            amplitude: 0.01,
            period: 1.0,
            growth: 0.01,
        };
        let c = sine.com(1.25, &com0, &mid);
        assert!((c[0] - 0.0225).abs() < 1e-12, "{c:?}");
        assert_eq!(c[1], 0.044);
    }
}
