//! Strict task hierarchy: Siciliano's recursion (eq. 21-27), generic over the stack.
//!
//! dq_k = dq_{k-1} + (J_k P_{k-1})^+ (e_k - J_k dq_{k-1}),
//! P_k  = P_{k-1} - (J_k P_{k-1})^+ (J_k P_{k-1}).
//! The solution uses a damped pseudo-inverse (bounded at straight knees); the
//! projector a rank-truncated one, so a lower task never moves a higher one.

use nalgebra::{DMatrix, DMatrixView, DVector, Matrix6, SymmetricEigen, Vector6};

use crate::task::MAX_TASK_DIM;

/// What one level of the stack did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LevelReport {
    /// Directions of the level's projected Jacobian kept in the projector.
    pub rank: usize,
    /// Smallest singular value of the projected Jacobian.
    pub min_singular_value: f64,
    /// The eigen-decomposition did not converge within its cap; the level was skipped.
    pub skipped: bool,
}

/// Workspace of the recursion for one robot; no allocation after [`Hierarchy::new`].
#[derive(Debug, Clone)]
pub struct Hierarchy {
    /// Damping lambda of the damped pseudo-inverse J^T (J J^T + lambda^2 I)^-1.
    pub damping: f64,
    /// Squared singular values below this leave the projector (rank truncation).
    pub rank_tolerance: f64,
    p: DMatrix<f64>,
    dq: DVector<f64>,
    jp: DMatrix<f64>,
    b: DMatrix<f64>,
    tmp: DVector<f64>,
}

/// Iteration cap of the 6x6 eigen-decomposition: bounded time whatever the data.
const EIGEN_MAX_ITERATIONS: usize = 64;

impl Hierarchy {
    pub fn new(nq: usize, damping: f64, rank_tolerance: f64) -> Self {
        Hierarchy {
            damping,
            rank_tolerance,
            p: DMatrix::identity(nq, nq),
            dq: DVector::zeros(nq),
            jp: DMatrix::zeros(MAX_TASK_DIM, nq),
            b: DMatrix::zeros(MAX_TASK_DIM, nq),
            tmp: DVector::zeros(nq),
        }
    }

    /// Starts a new resolution: dq = 0 and P_0 = diag(controlled), so joints left
    /// out of the controller never move.
    pub fn reset(&mut self, controlled: &[bool]) {
        self.dq.fill(0.0);
        self.p.fill(0.0);
        for (i, &c) in controlled.iter().enumerate().take(self.p.nrows()) {
            if c {
                self.p[(i, i)] = 1.0;
            }
        }
    }

    /// Adds an operational level (at most [`MAX_TASK_DIM`] rows) with error `e`
    /// already scaled by its gain: eq. (21), (22) and (24).
    pub fn push(&mut self, j: DMatrixView<f64>, e: &[f64]) -> LevelReport {
        let m = j.nrows().min(MAX_TASK_DIM).min(e.len());
        let j = j.rows(0, m);
        // Small products by hand: nalgebra's gemm packs (and allocates) above a size.
        let n = self.p.ncols();
        for c in 0..n {
            let pc = self.p.column(c);
            for i in 0..m {
                self.jp[(i, c)] = pc.tr_dot(&j.row(i));
            }
        }
        let jp = self.jp.rows(0, m);
        // r = e - J dq_{k-1}
        let mut r = Vector6::zeros();
        for i in 0..m {
            r[i] = e[i] - self.dq.tr_dot(&j.row(i));
        }
        let mut a = Matrix6::zeros();
        for i in 0..m {
            for k in i..m {
                let v = jp.row(i).dot(&jp.row(k));
                a[(i, k)] = v;
                a[(k, i)] = v;
            }
        }
        let Some(eig) = SymmetricEigen::try_new(a, 1e-15, EIGEN_MAX_ITERATIONS) else {
            return LevelReport {
                skipped: true,
                ..Default::default()
            };
        };
        let lambda2 = self.damping * self.damping;
        let mut damped = Vector6::zeros();
        let mut truncated = Vector6::zeros();
        let mut rank = 0;
        let mut smin = f64::INFINITY;
        let order = sorted_desc(&eig.eigenvalues);
        for (n, &i) in order.iter().enumerate() {
            let s = eig.eigenvalues[i].max(0.0);
            if n < m {
                smin = smin.min(s.sqrt());
            }
            damped[i] = 1.0 / (s + lambda2);
            if s > self.rank_tolerance {
                truncated[i] = 1.0 / s;
                rank += 1;
            }
        }
        let u = &eig.eigenvectors;
        // dq += (JP)^T U diag(1/(s+l^2)) U^T r
        let w = u * damped.component_mul(&(u.transpose() * r));
        let jp = self.jp.rows(0, m);
        self.dq.gemv_tr(1.0, &jp, &w.rows(0, m), 1.0);
        // P -= (JP)^T Y (JP) with Y = U diag(1/s) U^T over the kept directions.
        let y = u * Matrix6::from_diagonal(&truncated) * u.transpose();
        for c in 0..n {
            for i in 0..m {
                self.b[(i, c)] = (0..m).map(|k| y[(i, k)] * self.jp[(k, c)]).sum();
            }
        }
        for c in 0..n {
            for a in 0..n {
                let d: f64 = (0..m).map(|i| self.jp[(i, a)] * self.b[(i, c)]).sum();
                self.p[(a, c)] -= d;
            }
        }
        LevelReport {
            rank,
            min_singular_value: smin,
            skipped: false,
        }
    }

    /// Closes the stack with a joint-space level, eq. (26): P^+ = P for a projector.
    pub fn push_joint_space(&mut self, e: &[f64]) {
        for (i, t) in self.tmp.iter_mut().enumerate() {
            *t = e.get(i).copied().unwrap_or(0.0) - self.dq[i];
        }
        self.dq.gemv(1.0, &self.p, &self.tmp, 1.0);
    }

    /// The joint displacement of the stack so far.
    pub fn dq(&self) -> &DVector<f64> {
        &self.dq
    }

    /// The projector onto what the levels so far leave free.
    pub fn projector(&self) -> &DMatrix<f64> {
        &self.p
    }
}

fn sorted_desc(v: &Vector6<f64>) -> [usize; 6] {
    let mut idx = [0, 1, 2, 3, 4, 5];
    idx.sort_unstable_by(|&a, &b| v[b].total_cmp(&v[a]));
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    fn random(rows: usize, cols: usize, seed: &mut u64) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| lcg(seed))
    }

    #[test]
    fn lower_levels_never_disturb_higher_ones() {
        let n = 26;
        let mut s = 11u64;
        for _ in 0..50 {
            let js: Vec<DMatrix<f64>> =
                [6, 3, 3, 6].iter().map(|&m| random(m, n, &mut s)).collect();
            let es: Vec<Vec<f64>> = [6, 3, 3, 6]
                .iter()
                .map(|&m| (0..m).map(|_| lcg(&mut s)).collect())
                .collect();
            let ej: Vec<f64> = (0..n).map(|_| lcg(&mut s)).collect();
            let mut h = Hierarchy::new(n, 1e-3, 1e-10);
            let mut partial = Vec::new();
            h.reset(&[true; 26]);
            for (j, e) in js.iter().zip(&es) {
                h.push(j.as_view(), e);
                partial.push(h.dq().clone());
            }
            h.push_joint_space(&ej);
            let full = h.dq().clone();
            for (k, j) in js.iter().enumerate() {
                let diff = (j * &full - j * &partial[k]).amax();
                assert!(diff < 1e-9, "level {k}: {diff}");
            }
        }
    }

    #[test]
    fn the_higher_task_wins_a_conflict() {
        // Level 1 wants x0 + x1 = 1, level 2 wants x0 + x1 = -1 and x0 - x1 = 0.5.
        let j1 = DMatrix::from_row_slice(1, 3, &[1.0, 1.0, 0.0]);
        let j2 = DMatrix::from_row_slice(2, 3, &[1.0, 1.0, 0.0, 1.0, -1.0, 0.0]);
        let mut h = Hierarchy::new(3, 1e-6, 1e-12);
        h.reset(&[true; 3]);
        h.push(j1.as_view(), &[1.0]);
        h.push(j2.as_view(), &[-1.0, 0.5]);
        let dq = h.dq();
        assert!((dq[0] + dq[1] - 1.0).abs() < 1e-9, "{dq}");
        assert!((dq[0] - dq[1] - 0.5).abs() < 1e-9, "{dq}");
        assert!(dq[2].abs() < 1e-12);
    }

    #[test]
    fn uncontrolled_joints_do_not_move_and_joint_space_closes() {
        let mut s = 5u64;
        let j = random(3, 4, &mut s);
        let mut h = Hierarchy::new(4, 1e-6, 1e-12);
        h.reset(&[true, false, true, true]);
        h.push(j.as_view(), &[0.1, -0.2, 0.3]);
        h.push_joint_space(&[1.0, 1.0, 1.0, 1.0]);
        assert_eq!(h.dq()[1], 0.0);
        // Three controlled joints and three rows: the joint level has no freedom left.
        let e = &j * h.dq();
        assert!((e - nalgebra::Vector3::new(0.1, -0.2, 0.3)).amax() < 1e-5);
    }

    #[test]
    fn damping_bounds_the_step_at_a_singularity() {
        // Two identical rows: rank 1; the inconsistent part must not blow up.
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 1.0, 1e-9]);
        let mut h = Hierarchy::new(2, 1e-2, 1e-10);
        h.reset(&[true; 2]);
        let r = h.push(j.as_view(), &[0.0, 1e-3]);
        assert_eq!(r.rank, 1);
        assert!(h.dq().amax() < 1e-3 / (2.0 * 1e-2) + 1e-12, "{}", h.dq());
    }
}
