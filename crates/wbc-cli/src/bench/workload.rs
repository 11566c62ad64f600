//! PLACEHOLDER: the step that `wbc bench` times, until the controller exists.
//!
//! [`PlaceholderController`] has the signature that
//! `wbc_core::controller::Controller::step` will have,
//! `step(&mut self, q: &[f64], forces: &[f64; 8], t: f64) -> Result<&[f64], StepError>`,
//! so that wiring the controller in means replacing the type built in
//! `bench::run` (see the `PLACEHOLDER` mark there) and nothing else. What it
//! computes is not control: forward kinematics and the CoM of the model when
//! one is given, and a fixed amount of dense linear algebra standing in for
//! the hierarchy, all in buffers allocated once.

use wbc_core::{kinematics::forward_kinematics, Data, Model};

use crate::reference::Reference;

/// Rows of the stand-in stacked Jacobian (feet 6 + CoM 3 + body 3).
const TASK_ROWS: usize = 12;
/// Joints of the stand-in when no model is given (as HOAP-3).
const DEFAULT_NQ: usize = 26;

/// Why a placeholder step refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaceholderStepError {
    #[error("q has {got} entries, expected {expected}")]
    Length { expected: usize, got: usize },
    #[error("input {what}[{index}] is not finite")]
    NonFinite { what: &'static str, index: usize },
    #[error("forward kinematics: {0}")]
    Kinematics(String),
}

/// What the placeholder exposes for telemetry.
#[derive(Debug, Clone, Copy, Default)]
pub struct PlaceholderTelemetry {
    pub com_desired: [f64; 3],
    pub com: [f64; 3],
}

/// PLACEHOLDER for `wbc_core::controller::Controller`; see the module docs.
pub struct PlaceholderController {
    model: Option<(Model, Data)>,
    reference: Reference,
    names: Vec<String>,
    q_cmd: Vec<f64>,
    /// Stand-in Jacobian, TASK_ROWS x nq, row-major.
    jacobian: Vec<f64>,
    /// J J^T + damping, TASK_ROWS x TASK_ROWS.
    gram: [[f64; TASK_ROWS]; TASK_ROWS],
    rhs: [f64; TASK_ROWS],
    com0: [f64; 3],
    telemetry: PlaceholderTelemetry,
}

impl PlaceholderController {
    /// Builds the placeholder for `model` (or a 26-joint stand-in).
    pub fn new(model: Option<Model>, reference: Reference) -> Self {
        let (names, model) = match model {
            Some(m) => {
                let data = Data::new(&m);
                (m.joint_names().to_vec(), Some((m, data)))
            }
            None => (
                (0..DEFAULT_NQ).map(|i| format!("joint_{i}")).collect(),
                None,
            ),
        };
        let nq = names.len();
        let jacobian = (0..TASK_ROWS * nq)
            .map(|i| ((i * 7919) % 1000) as f64 * 1e-3 - 0.5)
            .collect();
        Self {
            model,
            reference,
            names,
            q_cmd: vec![0.0; nq],
            jacobian,
            gram: [[0.0; TASK_ROWS]; TASK_ROWS],
            rhs: [0.0; TASK_ROWS],
            com0: [0.0, 0.0, 0.3],
            telemetry: PlaceholderTelemetry::default(),
        }
    }

    /// Joint names, in the order of q.
    pub fn joint_names(&self) -> &[String] {
        &self.names
    }

    /// Number of joints.
    pub fn nq(&self) -> usize {
        self.names.len()
    }

    /// Total mass, kg (the model's, or HOAP-3's 8.8 kg for the stand-in).
    pub fn total_mass(&self) -> f64 {
        self.model.as_ref().map_or(8.8, |(m, _)| m.total_mass())
    }

    /// The last step's telemetry.
    pub fn telemetry(&self) -> &PlaceholderTelemetry {
        &self.telemetry
    }

    /// One placeholder step; same signature as `Controller::step`.
    pub fn step(
        &mut self,
        q: &[f64],
        forces: &[f64; 8],
        t: f64,
    ) -> Result<&[f64], PlaceholderStepError> {
        let nq = self.names.len();
        if q.len() != nq {
            return Err(PlaceholderStepError::Length {
                expected: nq,
                got: q.len(),
            });
        }
        if let Some(index) = q.iter().position(|v| !v.is_finite()) {
            return Err(PlaceholderStepError::NonFinite { what: "q", index });
        }
        if let Some(index) = forces.iter().position(|v| !v.is_finite()) {
            return Err(PlaceholderStepError::NonFinite {
                what: "forces",
                index,
            });
        }
        let mut com = self.com0;
        if let Some((model, data)) = self.model.as_mut() {
            forward_kinematics(model, data, q)
                .map_err(|e| PlaceholderStepError::Kinematics(e.to_string()))?;
            let c = wbc_core::com::com(data, None);
            com = [c[0], c[1], c[2]];
            if t == 0.0 {
                self.com0 = com;
            }
        }
        let desired = self
            .reference
            .com(t, &self.com0, &[self.com0[0], self.com0[1]]);
        let error = [
            desired[0] - com[0],
            desired[1] - com[1],
            desired[2] - com[2],
        ];

        // Stand-in for the hierarchy: (J J^T + l I) x = e, dq = J^T x.
        let j = &self.jacobian;
        for r in 0..TASK_ROWS {
            for c in 0..=r {
                let mut s = 0.0;
                for k in 0..nq {
                    s += j[r * nq + k] * j[c * nq + k];
                }
                self.gram[r][c] = s;
                self.gram[c][r] = s;
            }
            self.gram[r][r] += 1e-2;
            self.rhs[r] = error[r % 3];
        }
        cholesky_solve(&mut self.gram, &mut self.rhs);
        for (k, (cmd, &qk)) in self.q_cmd.iter_mut().zip(q).enumerate() {
            let mut dq = 0.0;
            for r in 0..TASK_ROWS {
                dq += j[r * nq + k] * self.rhs[r];
            }
            // Keep the stand-in inert: a tiny, bounded motion.
            *cmd = qk + (1e-3 * dq).clamp(-1e-4, 1e-4);
        }
        self.telemetry = PlaceholderTelemetry {
            com_desired: desired,
            com,
        };
        Ok(&self.q_cmd)
    }
}

/// Solves `a x = b` in place for a symmetric positive definite `a`
/// (b becomes x); `a` is overwritten by its Cholesky factor.
fn cholesky_solve<const N: usize>(a: &mut [[f64; N]; N], b: &mut [f64; N]) {
    for i in 0..N {
        for j in 0..=i {
            let dot: f64 = a[i][..j].iter().zip(&a[j][..j]).map(|(x, y)| x * y).sum();
            let s = a[i][j] - dot;
            if i == j {
                a[i][i] = s.max(1e-12).sqrt();
            } else {
                a[i][j] = s / a[j][j];
            }
        }
    }
    for i in 0..N {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i][k] * b[k];
        }
        b[i] = s / a[i][i];
    }
    for i in (0..N).rev() {
        let mut s = b[i];
        for k in i + 1..N {
            s -= a[k][i] * b[k];
        }
        b[i] = s / a[i][i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves() {
        let mut a = [[4.0, 2.0], [2.0, 3.0]];
        let mut b = [2.0, 1.0];
        cholesky_solve(&mut a, &mut b);
        assert!((b[0] - 0.5).abs() < 1e-12 && b[1].abs() < 1e-12, "{b:?}");
    }

    #[test]
    fn refuses_bad_input_and_holds_shape() {
        let mut c = PlaceholderController::new(None, Reference::Stance);
        let q = vec![0.0; c.nq()];
        let forces = [10.0; 8];
        assert_eq!(c.step(&q, &forces, 0.0).map(|q| q.len()), Ok(26));
        assert!(matches!(
            c.step(&q[..3], &forces, 0.0),
            Err(PlaceholderStepError::Length { .. })
        ));
        let mut bad = q.clone();
        bad[4] = f64::NAN;
        assert!(matches!(
            c.step(&bad, &forces, 0.0),
            Err(PlaceholderStepError::NonFinite {
                what: "q",
                index: 4
            })
        ));
    }
}
