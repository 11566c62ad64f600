//! Strict task hierarchy: Siciliano's recursion (eq. 21-27), generic over the stack.
//!
//! dq_k = dq_{k-1} + (J_k P_{k-1})^+ (e_k - J_k dq_{k-1}),
//! P_k  = P_{k-1} - (J_k P_{k-1})^+ (J_k P_{k-1}).
//! The solution uses a damped pseudo-inverse (bounded at straight knees); the
//! projector a rank-truncated one, so a lower task never moves a higher one.
//! P is kept as P_0 - Q Q^T with Q the orthonormal directions the levels so
//! far have taken: cheaper than the n x n matrix, and exactly a projector.
//! Everything runs on the joints P_0 frees, gathered once per resolution, in
//! rows of whole blocks of four (zero-padded) so the kernels have no remainder.
//! A level's rows, and so the directions it takes, are zero outside a span of
//! blocks (a foot's task outside its legs' joints): each kernel runs on the
//! blocks where its operands are not both zero, which for finite rows skips
//! exact zeros only and leaves every sum the same bits.

use nalgebra::allocator::Allocator;
use nalgebra::{
    DMatrix, DMatrixView, DVector, DefaultAllocator, DimName, Matrix6, OMatrix, OVector, Vector6,
    U3, U6,
};

use crate::lanes::{axpy, axpy_dot, blocks, dot, in_lanes, Block, InLanes, Lanes};
use crate::stage_timing::{self, Stage};
use crate::task::MAX_TASK_DIM;

/// Blocks `[lo, hi)` of a row or direction outside which it is zero.
type Span = (usize, usize);

/// `$body` with `$len` the width of `$span` (blocks `[$a, $a + $len)`), a
/// constant when it is 1 to 8 blocks (read at run time beyond): with the
/// kernels' lengths constants, each is unrolled whole, where its loop cost
/// more than its arithmetic. One `match` per pass.
macro_rules! spanned {
    ($span:expr, $a:ident, $len:ident => $body:expr) => {{
        let ($a, hi): (usize, usize) = $span;
        let width = hi - $a;
        spanned!(@arms width, $len, $body, 1 2 3 4 5 6 7 8)
    }};
    (@arms $width:ident, $len:ident, $body:expr, $($n:literal)*) => {
        match $width {
            $($n => {
                #[allow(non_upper_case_globals)]
                const $len: usize = $n;
                $body
            })*
            _ => {
                let $len = $width;
                $body
            }
        }
    };
}

/// What one level of the stack did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LevelReport {
    /// Directions of the level's projected Jacobian kept in the projector.
    pub rank: usize,
    /// Smallest pivot of the projected Jacobian's row space (a singular-value estimate).
    pub min_singular_value: f64,
    /// The level was skipped: its damped normal matrix could not be
    /// factorised, or its Jacobian is narrower than the robot.
    pub skipped: bool,
}

/// Workspace of the recursion for one robot; no allocation after [`Hierarchy::new`].
///
/// The recursion runs on the joints the stack may move only (P_0's support):
/// a locked or uncontrolled joint is a column it never reads, not a zero it
/// multiplies.
#[derive(Debug, Clone)]
pub struct Hierarchy {
    /// Damping lambda of the damped pseudo-inverse J^T (J J^T + lambda^2 I)^-1.
    pub damping: f64,
    /// Squared singular values below this leave the projector (rank truncation).
    pub rank_tolerance: f64,
    /// The joints P_0 frees, in order; the first `free` are used.
    cols: Vec<usize>,
    free: usize,
    /// Each free joint's column offset in the levels' Jacobians, for the
    /// column stride `offsets_stride` (`None` until computed).
    offsets: Vec<usize>,
    offsets_stride: Option<usize>,
    /// Blocks of four per row: `free` entries, then zeros.
    width: usize,
    /// Orthonormal directions taken by the levels so far, `width` blocks
    /// each, one after the other; the first `rank` are used.
    q: Vec<Block>,
    rank: usize,
    /// Per direction: the blocks outside which it is zero, `[lo, hi)`.
    spans: Vec<Span>,
    /// dq on the free joints (`width` blocks), and scattered over all of
    /// them when read (`scattered`: whether `dq` is up to date).
    dq_free: Vec<Block>,
    dq: DVector<f64>,
    scattered: bool,
    /// Whether any level has moved dq since the reset (else it is zero).
    moved: bool,
    /// Rows of J P on the free joints, `width` blocks each, one after the other.
    jp: Vec<Block>,
    tmp: Vec<Block>,
    p: DMatrix<f64>,
}

impl Hierarchy {
    pub fn new(nq: usize, damping: f64, rank_tolerance: f64) -> Self {
        let w = blocks(nq);
        Hierarchy {
            damping,
            rank_tolerance,
            cols: (0..nq).collect(),
            free: nq,
            offsets: vec![0; nq],
            offsets_stride: None,
            width: w,
            q: vec![[0.0; 4]; nq * w],
            rank: 0,
            spans: vec![(0, w); nq],
            dq_free: vec![[0.0; 4]; w],
            dq: DVector::zeros(nq),
            scattered: true,
            moved: false,
            jp: vec![[0.0; 4]; w * MAX_TASK_DIM],
            tmp: vec![[0.0; 4]; w],
            p: DMatrix::zeros(nq, nq),
        }
    }

    /// Starts a new resolution: dq = 0 and P_0 = diag(controlled), so joints left
    /// out of the controller never move.
    pub fn reset(&mut self, controlled: &[bool]) {
        // The slice's fill (a plain loop): `Matrix::fill` iterates by strides.
        self.dq.as_mut_slice().fill(0.0);
        self.scattered = true;
        self.moved = false;
        self.rank = 0;
        let mut free = 0;
        for (i, &c) in controlled.iter().enumerate().take(self.cols.len()) {
            if c {
                self.cols[free] = i;
                free += 1;
            }
        }
        self.free = free;
        self.offsets_stride = None;
        self.width = blocks(self.free);
        self.dq_free[..self.width].fill([0.0; 4]);
    }

    /// Adds an operational level (at most [`MAX_TASK_DIM`] rows) with error `e`
    /// already scaled by its gain: eq. (21), (22) and (24).
    ///
    /// On an x86-64 CPU with AVX the kernels run in its 256-bit registers
    /// (`lanes.rs`): the same operations in the same order, without fused
    /// multiply-adds, so the same bits on every machine.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn push(&mut self, j: DMatrixView<f64>, e: &[f64]) -> LevelReport {
        struct Push<'a, 'j> {
            hierarchy: &'a mut Hierarchy,
            j: DMatrixView<'j, f64>,
            e: &'a [f64],
        }
        impl InLanes for Push<'_, '_> {
            type Output = LevelReport;
            #[inline(always)]
            fn run<L: Lanes>(self) -> LevelReport {
                self.hierarchy.push_level::<L, true>(self.j, self.e)
            }
        }
        in_lanes(Push {
            hierarchy: self,
            j,
            e,
        })
    }

    /// The body of [`Hierarchy::push`], inlined into each of its
    /// compilations. `SPARSE`: the kernels skip the blocks where the level's
    /// rows and the directions are zero (always, but in the test that
    /// compares the two).
    #[inline(always)]
    fn push_level<L: Lanes, const SPARSE: bool>(
        &mut self,
        j: DMatrixView<f64>,
        e: &[f64],
    ) -> LevelReport {
        let n = self.free;
        let w = self.width;
        let m = j.nrows().min(MAX_TASK_DIM).min(e.len());
        let first = self.rank;
        let moved = self.moved;
        let mut report = LevelReport {
            min_singular_value: f64::INFINITY,
            ..Default::default()
        };
        // Every gathered column must exist (`reset` keeps `cols` below the
        // hierarchy's joint count): a narrower J is refused, not read past.
        if j.ncols() < self.cols.len() {
            report.skipped = true;
            return report;
        }
        // With no joint free, the rows have no block: the level takes
        // nothing and moves nothing.
        if w == 0 {
            return report;
        }
        let clock = stage_timing::now();
        let cols = &self.cols[..n];
        // The free columns' offsets, once per resolution (every level of a
        // stack has the same stride): the gather below adds, not multiplies.
        let (_, col_stride) = j.strides();
        if self.offsets_stride != Some(col_stride) {
            for (o, &c) in self.offsets.iter_mut().zip(cols) {
                *o = c * col_stride;
            }
            self.offsets_stride = Some(col_stride);
        }
        let offsets = &self.offsets[..n];
        let (qs, rows, dq, spans) = (
            self.q.as_mut_slice(),
            self.jp.as_mut_slice(),
            &mut self.dq_free[..w],
            &mut self.spans,
        );
        // Each row of J P = J P_0 - (J Q) Q^T, kept contiguous: J's free
        // columns gathered, then the directions taken removed. J is stored by
        // columns, so a block of four columns is read two rows at a time and
        // transposed in registers: two entries a load instead of one.
        let (full, rest) = (n / 4, n % 4);
        let base = j.as_ptr();
        // Entries `i` and `i + 1` of the column at offset `o`.
        let pair = |o: usize, i: usize| {
            // SAFETY: every call below has i + 1 < m <= j.nrows(), and o an
            // offset c * col_stride with c < self.cols.len() <= j.ncols()
            // (checked above); a `DMatrixView`'s rows are one entry apart:
            // entries (i, c) and (i + 1, c) of the view, both inside it.
            unsafe { &*base.add(o + i).cast::<[f64; 2]>() }
        };
        // SAFETY: as above, every call with i < m: entry (i, c) of the view.
        let entry = |o: usize, i: usize| unsafe { *base.add(o + i) };
        let mut pairs = rows[..m * w].chunks_exact_mut(2 * w);
        for (p, two) in pairs.by_ref().enumerate() {
            let i = 2 * p;
            let (r0, r1) = two.split_at_mut(w);
            for ((b0, b1), o) in r0
                .iter_mut()
                .zip(r1.iter_mut())
                .zip(offsets.chunks_exact(4))
            {
                let (x, y) = L::transpose_pairs([
                    pair(o[0], i),
                    pair(o[1], i),
                    pair(o[2], i),
                    pair(o[3], i),
                ]);
                x.store(b0);
                y.store(b1);
            }
        }
        if m % 2 == 1 {
            let i = m - 1;
            let last = pairs.into_remainder();
            for (b, o) in last.iter_mut().zip(offsets.chunks_exact(4)) {
                L::from_entries([
                    entry(o[0], i),
                    entry(o[1], i),
                    entry(o[2], i),
                    entry(o[3], i),
                ])
                .store(b);
            }
        }
        // The free columns after the last whole block, then zeros.
        for (i, row) in rows[..m * w].chunks_exact_mut(w).enumerate() {
            let tail = &mut row[full..];
            tail.fill([0.0; 4]);
            if let Some(b) = tail.first_mut() {
                for (x, &o) in b.iter_mut().zip(&offsets[4 * full..]).take(rest) {
                    *x = entry(o, i);
                }
            }
        }
        // The blocks the level's rows touch (a foot's task: its leg's
        // joints). Every kernel below runs on the blocks where its operands
        // are not both zero: it skips exact zeros only, so its sums are the
        // same bits, for a fraction of the work.
        let mut span = if SPARSE {
            support::<L>(&rows[..m * w], w)
        } else {
            (0, w)
        };
        let clock = stage_timing::lap(Stage::Gather, clock);
        // Residual e - J dq_{k-1}; while no level has moved dq, it is zero
        // and so is J dq.
        let mut res = Vector6::zeros();
        res.as_mut_slice()[..m].copy_from_slice(&e[..m]);
        if moved {
            spanned!(span, a, len => {
                for (i, row) in rows[..m * w].chunks_exact(w).enumerate() {
                    res[i] = e[i] - dot::<L>(&row[a..a + len], &dq[a..a + len]);
                }
            });
        }
        // Direction by direction across the rows: each row sees the directions in
        // the same order, but the rows' dependency chains interleave. Each pass
        // removes one direction and takes the next one's product (or, after the
        // last, the row's squared norm) with the updated row, in the same sums
        // as separate passes would: one pass over the row instead of two.
        let mut norms = [0.0; MAX_TASK_DIM];
        let mut d = [0.0; MAX_TASK_DIM];
        if first > 0 {
            spanned!(spans[0], a, len => {
                for (i, row) in rows[..m * w].chunks_exact(w).enumerate() {
                    d[i] = dot::<L>(&qs[a..a + len], &row[a..a + len]);
                }
            });
        }
        let mut t = 0;
        while t < first {
            // Removing direction t spreads the rows over its blocks; the pass
            // covers them and the next direction's (after the last, the
            // rows'). The directions of one level share their blocks, so
            // consecutive passes over the same blocks run in one dispatch.
            span = hull(span, spans[t]);
            let pass = if t + 1 < first {
                hull(spans[t], spans[t + 1])
            } else {
                span
            };
            let mut end = t + 1;
            while end < first {
                let spread = hull(span, spans[end]);
                let next = if end + 1 < first {
                    hull(spans[end], spans[end + 1])
                } else {
                    spread
                };
                if next != pass {
                    break;
                }
                span = spread;
                end += 1;
            }
            spanned!(pass, a, len => {
                for u in t..end {
                    let qt = &qs[u * w + a..u * w + a + len];
                    let next = (u + 1 < first).then(|| &qs[(u + 1) * w + a..(u + 1) * w + a + len]);
                    for (i, row) in rows[..m * w].chunks_exact_mut(w).enumerate() {
                        let row = &mut row[a..a + len];
                        match next {
                            Some(qn) => d[i] = axpy_dot::<L, false>(-d[i], qt, row, qn),
                            None => norms[i] = axpy_dot::<L, true>(-d[i], qt, row, qt),
                        }
                    }
                }
            });
            t = end;
        }
        let clock = stage_timing::lap(Stage::Projection, clock);
        // Row space of JP by modified Gram-Schmidt with pivoting: JP = R Q_new^T.
        // A remainder below the tolerance is a rank-deficient direction. The
        // remainders' squared norms are downdated to choose each pivot, and the
        // pivot's own taken afresh (in the pass that last changed it); a row
        // taken is done with (its remainder is 0). The new directions are
        // zero outside the rows' span.
        let mut coef = Matrix6::zeros();
        spanned!(span, a, len => {
            let mut used = [false; MAX_TASK_DIM];
            if first == 0 {
                for (i, nn) in norms.iter_mut().enumerate().take(m) {
                    let row = &rows[i * w + a..i * w + a + len];
                    *nn = dot::<L>(row, row);
                }
            }
            let mut fresh_norms = norms;
            for k in 0..m {
                let mut best = (usize::MAX, 0.0);
                // A row taken has a norm of -inf: never a pivot again.
                for (i, &nn) in norms.iter().enumerate().take(m) {
                    if nn > best.1 {
                        best = (i, nn);
                    }
                }
                let pivot = best.0;
                let col = first + k;
                if pivot == usize::MAX || col >= n {
                    break;
                }
                let row = &rows[pivot * w + a..pivot * w + a + len];
                let nn = fresh_norms[pivot];
                if nn <= self.rank_tolerance {
                    break;
                }
                used[pivot] = true;
                norms[pivot] = f64::NEG_INFINITY;
                let norm = nn.sqrt();
                let inv = 1.0 / norm;
                let (_, fresh) = qs.split_at_mut(col * w);
                let qc = &mut fresh[..w];
                qc[..a].fill([0.0; 4]);
                qc[a + len..].fill([0.0; 4]);
                let qc = &mut qc[a..a + len];
                let inv = L::splat(inv);
                for (q, r) in qc.iter_mut().zip(row) {
                    L::load(r).mul(inv).store(q);
                }
                spans[col] = span;
                coef[(pivot, k)] = norm;
                for l in 0..m {
                    if used[l] {
                        continue;
                    }
                    let row = &mut rows[l * w + a..l * w + a + len];
                    let d = dot::<L>(qc, row);
                    coef[(l, k)] = d;
                    fresh_norms[l] = axpy_dot::<L, true>(-d, qc, row, qc);
                    norms[l] -= d * d;
                }
                report.min_singular_value = report.min_singular_value.min(norm);
                report.rank += 1;
            }
        });
        let clock = stage_timing::lap(Stage::GramSchmidt, clock);
        let k = report.rank;
        self.rank += k;
        if k == 0 {
            return report;
        }
        let lambda2 = self.damping * self.damping;
        // A full-rank level of three or six rows (the usual ones) with its
        // sizes as constants, so its sums are unrolled.
        let solved = match (m, k) {
            (3, 3) => damped_least_squares::<U3, 3, 3>(&coef, &res, m, k, lambda2),
            (6, 6) => damped_least_squares::<U6, 6, 6>(&coef, &res, m, k, lambda2),
            _ if k <= 3 => damped_least_squares::<U3, 0, 0>(&coef, &res, m, k, lambda2),
            _ => damped_least_squares::<U6, 0, 0>(&coef, &res, m, k, lambda2),
        };
        let Some(c) = solved else {
            stage_timing::lap(Stage::DampedSolve, clock);
            report.skipped = true;
            return report;
        };
        spanned!(span, a, len => {
            for (t, &ct) in c.iter().enumerate().take(k) {
                let qt = &qs[(first + t) * w + a..(first + t) * w + a + len];
                axpy::<L>(ct, qt, &mut dq[a..a + len]);
            }
        });
        self.scattered = false;
        self.moved = true;
        stage_timing::lap(Stage::DampedSolve, clock);
        report
    }

    /// Closes the stack with a joint-space level, eq. (26): P^+ = P for a projector.
    // A stage of its own in the instruction profile (benches/callgrind_step.sh).
    #[inline(never)]
    pub fn push_joint_space(&mut self, e: &[f64]) {
        struct JointSpace<'a> {
            hierarchy: &'a mut Hierarchy,
            e: &'a [f64],
        }
        impl InLanes for JointSpace<'_> {
            type Output = ();
            #[inline(always)]
            fn run<L: Lanes>(self) {
                self.hierarchy.push_joint_space_level::<L>(self.e)
            }
        }
        in_lanes(JointSpace { hierarchy: self, e })
    }

    /// The body of [`Hierarchy::push_joint_space`]: dq += P (e - dq), each
    /// direction's product on its span.
    #[inline(always)]
    fn push_joint_space_level<L: Lanes>(&mut self, e: &[f64]) {
        let clock = stage_timing::now();
        let n = self.free;
        let w = self.width;
        let (tmp, dq) = (&mut self.tmp[..w], &mut self.dq_free[..w]);
        let (flat, dq_flat) = (tmp.as_flattened_mut(), dq.as_flattened());
        for ((t, &c), d) in flat.iter_mut().zip(&self.cols[..n]).zip(dq_flat) {
            *t = e.get(c).copied().unwrap_or(0.0) - d;
        }
        flat[n..].fill(0.0);
        for t in 0..self.rank {
            let q = &self.q[t * w..(t + 1) * w];
            spanned!(self.spans[t], a, len => {
                let qt = &q[a..a + len];
                let d = dot::<L>(qt, &tmp[a..a + len]);
                axpy::<L>(-d, qt, &mut dq[a..a + len]);
            });
        }
        spanned!((0, w), a, len => axpy::<L>(1.0, &tmp[a..a + len], &mut dq[a..a + len]));
        self.scattered = false;
        self.moved = true;
        stage_timing::lap(Stage::JointSpace, clock);
    }

    /// The joint displacement of the stack so far: dq on the free joints
    /// copied into the full-length one once per read, not once per level.
    pub fn dq(&mut self) -> &DVector<f64> {
        if !self.scattered {
            let dq = self.dq_free.as_flattened();
            for (&c, &d) in self.cols[..self.free].iter().zip(dq) {
                self.dq[c] = d;
            }
            self.scattered = true;
        }
        &self.dq
    }

    /// The free joints and their displacement so far, without the scatter of [`Hierarchy::dq`].
    pub(crate) fn free_displacement(&self) -> (&[usize], &[f64]) {
        let n = self.free;
        (&self.cols[..n], &self.dq_free.as_flattened()[..n])
    }

    /// Directions taken so far (the rank of the stack).
    pub fn rank(&self) -> usize {
        self.rank
    }

    /// The projector onto what the levels so far leave free, P_0 - Q Q^T.
    pub fn projector(&mut self) -> &DMatrix<f64> {
        let (n, w) = (self.free, self.width);
        let q = self.q.as_flattened();
        self.p.fill(0.0);
        for b in 0..n {
            for a in 0..n {
                let mut v = if a == b { 1.0 } else { 0.0 };
                for t in 0..self.rank {
                    v -= q[t * 4 * w + a] * q[t * 4 * w + b];
                }
                self.p[(self.cols[a], self.cols[b])] = v;
            }
        }
        &self.p
    }
}

/// Blocks `[lo, hi)` of the free joints outside which all `rows` (`w` blocks
/// each) are zero; `(w, w)` when they are all zero.
#[inline(always)]
fn support<L: Lanes>(rows: &[Block], w: usize) -> Span {
    let zero = |b: usize| !L::any_nonzero(rows, w, b);
    let mut lo = 0;
    while lo < w && zero(lo) {
        lo += 1;
    }
    let mut hi = w;
    while hi > lo && zero(hi - 1) {
        hi -= 1;
    }
    (lo, hi)
}

/// The smallest span holding both.
fn hull(a: Span, b: Span) -> Span {
    (a.0.min(b.0), a.1.max(b.1))
}

/// Damped least squares in a level's row space, eq. (22) on its k directions:
/// c = (R^T R + lambda^2 I)^-1 R^T res, factorised at size `D` >= k with the
/// identity beyond k (a three-row level's is 3 x 3, not 6 x 6; the padding
/// changes no value). `M` and `K`, when not 0, are m and k as constants.
/// `None` if the damped normal matrix is not positive.
#[inline(always)]
fn damped_least_squares<D: DimName, const M: usize, const K: usize>(
    coef: &Matrix6<f64>,
    res: &Vector6<f64>,
    m: usize,
    k: usize,
    lambda2: f64,
) -> Option<Vector6<f64>>
where
    DefaultAllocator: Allocator<D, D> + Allocator<D>,
{
    let (m, k) = if M == 0 { (m, k) } else { (M, K) };
    let mut normal = OMatrix::<f64, D, D>::identity();
    let mut rhs = OVector::<f64, D>::zeros();
    // Symmetric (each product is the same either way round): one triangle.
    for a in 0..k {
        for b in a..k {
            let v: f64 = (0..m).map(|l| coef[(l, a)] * coef[(l, b)]).sum();
            let v = v + if a == b { lambda2 } else { 0.0 };
            normal[(a, b)] = v;
            normal[(b, a)] = v;
        }
        rhs[a] = (0..m).map(|l| coef[(l, a)] * res[l]).sum();
    }
    let c = normal.cholesky()?.solve(&rhs);
    let mut out = Vector6::zeros();
    for (o, &v) in out.iter_mut().zip(c.iter()).take(k) {
        *o = v;
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::Portable;

    use crate::testing::signed_draw as lcg;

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

    /// The recursion written out on dense matrices: each level's projected
    /// Jacobian by its SVD, the damped pseudo-inverse on its row space, the
    /// projector updated with the right singular vectors.
    fn dense_recursion(
        js: &[DMatrix<f64>],
        es: &[Vec<f64>],
        ej: &[f64],
        damping: f64,
    ) -> DVector<f64> {
        let n = ej.len();
        let mut p = DMatrix::<f64>::identity(n, n);
        let mut dq = DVector::zeros(n);
        for (j, e) in js.iter().zip(es) {
            let a = j * &p;
            let res = DVector::from_column_slice(e) - j * &dq;
            let svd = a.clone().svd(true, true);
            let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
            for (k, &sv) in svd.singular_values.iter().enumerate() {
                if sv * sv <= 1e-10 {
                    continue;
                }
                let v = vt.row(k).transpose();
                dq += &v * (sv / (sv * sv + damping * damping) * u.column(k).dot(&res));
                p -= &v * v.transpose();
            }
        }
        let ej = DVector::from_column_slice(ej);
        &dq + &p * (ej - &dq)
    }

    #[test]
    fn the_recursion_is_the_dense_one() {
        let n = 21;
        let mut s = 17u64;
        for _ in 0..30 {
            let js: Vec<DMatrix<f64>> = [6, 3, 3].iter().map(|&m| random(m, n, &mut s)).collect();
            let es: Vec<Vec<f64>> = [6, 3, 3]
                .iter()
                .map(|&m| (0..m).map(|_| lcg(&mut s)).collect())
                .collect();
            let ej: Vec<f64> = (0..n).map(|_| lcg(&mut s)).collect();
            let mut h = Hierarchy::new(n, 0.05, 1e-10);
            h.reset(&[true; 21]);
            for (j, e) in js.iter().zip(&es) {
                assert_eq!(h.push(j.as_view(), e).rank, j.nrows());
            }
            h.push_joint_space(&ej);
            let want = dense_recursion(&js, &es, &ej, 0.05);
            let diff = (h.dq() - &want).amax();
            assert!(diff < 1e-10, "{diff}");
        }
    }

    #[test]
    fn the_dispatched_sparse_and_dense_builds_give_the_same_bits() {
        // `push` runs the AVX build where the CPU has it, on the blocks the
        // rows and directions touch; `push_level::<Portable, false>` is the
        // portable build on every block, `c` the portable one on the blocks
        // touched. Each level's Jacobian is zero outside a random range of
        // joints (a leg's task), different from level to level, and some
        // levels are all zero: skipping exact zeros must leave every bit, at
        // every width (1 to 10 blocks).
        let mut s = 3u64;
        for n in [2, 5, 9, 13, 20, 21, 26, 30, 37] {
            for _ in 0..10 {
                let mut a = Hierarchy::new(n, 1e-3, 1e-10);
                let (mut b, mut c) = (a.clone(), a.clone());
                let mut controlled = vec![true; n];
                controlled[(lcg(&mut s).abs() * (n - 1) as f64) as usize] = false;
                for h in [&mut a, &mut b, &mut c] {
                    h.reset(&controlled);
                }
                for m in [6, 3, 3, 6] {
                    let mut j = random(m, n, &mut s);
                    let pick = |s: &mut u64| (lcg(s).abs() * n as f64) as usize;
                    let (x, y) = (pick(&mut s), pick(&mut s));
                    let (lo, hi) = (x.min(y), x.max(y));
                    for col in (0..lo).chain(hi..n) {
                        j.column_mut(col).fill(0.0);
                    }
                    let e: Vec<f64> = (0..m).map(|_| lcg(&mut s)).collect();
                    let (ra, rb, rc) = (
                        a.push(j.as_view(), &e),
                        b.push_level::<Portable, false>(j.as_view(), &e),
                        c.push_level::<Portable, true>(j.as_view(), &e),
                    );
                    assert_eq!((ra.rank, rc.rank), (rb.rank, rb.rank));
                    for r in [ra, rc] {
                        assert_eq!(
                            r.min_singular_value.to_bits(),
                            rb.min_singular_value.to_bits()
                        );
                    }
                    let bits =
                        |h: &mut Hierarchy| h.dq().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(&mut a), bits(&mut b), "{n} joints, level of {m}");
                    assert_eq!(bits(&mut c), bits(&mut b), "{n} joints, level of {m}");
                }
                let ej: Vec<f64> = (0..n).map(|_| lcg(&mut s)).collect();
                a.push_joint_space(&ej);
                b.push_joint_space_level::<Portable>(&ej);
                c.push_joint_space_level::<Portable>(&ej);
                let bits =
                    |h: &mut Hierarchy| h.dq().iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&mut a), bits(&mut b), "{n} joints");
                assert_eq!(bits(&mut c), bits(&mut b), "{n} joints");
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

    /// What `Task::jacobian_in_root_axes` relies on: a level's rows and error
    /// turned by a rotation (three rows at a time) give the same solution.
    #[test]
    fn turning_a_levels_rows_leaves_the_solution() {
        let n = 21;
        let mut s = 23u64;
        for _ in 0..30 {
            let (j1, j2) = (random(6, n, &mut s), random(3, n, &mut s));
            let e1: Vec<f64> = (0..6).map(|_| lcg(&mut s)).collect();
            let e2: Vec<f64> = (0..3).map(|_| lcg(&mut s)).collect();
            let axis = nalgebra::Vector3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s));
            let r = *nalgebra::Rotation3::from_scaled_axis(axis * 2.0).matrix();
            let (mut t1, mut f1) = (j1.clone(), e1.clone());
            for b in [0, 3] {
                let rows = r * j1.rows(b, 3);
                t1.rows_mut(b, 3).copy_from(&rows);
                let v = r * nalgebra::Vector3::from_column_slice(&e1[b..b + 3]);
                f1[b..b + 3].copy_from_slice(v.as_slice());
            }
            let t2 = DMatrix::from_fn(3, n, |i, c| (r * j2.column(c))[i]);
            let f2 = r * nalgebra::Vector3::from_column_slice(&e2);
            let solve = |ja: &DMatrix<f64>, ea: &[f64], jb: &DMatrix<f64>, eb: &[f64]| {
                let mut h = Hierarchy::new(n, 0.05, 1e-10);
                h.reset(&[true; 21]);
                h.push(ja.as_view(), ea);
                h.push(jb.as_view(), eb);
                h.dq().clone()
            };
            let plain = solve(&j1, &e1, &j2, &e2);
            let turned = solve(&t1, &f1, &t2, f2.as_slice());
            let diff = (plain - turned).amax();
            assert!(diff < 1e-12, "{diff}");
        }
    }

    #[test]
    fn a_level_after_the_joint_space_level_sees_its_displacement() {
        // Not the controller's order (the joint-space level closes the
        // stack), but the hierarchy's public one: without damping a
        // full-rank level then meets its error exactly, whatever dq was.
        let mut s = 7u64;
        let j = random(3, 5, &mut s);
        let mut h = Hierarchy::new(5, 0.0, 1e-12);
        h.reset(&[true; 5]);
        h.push_joint_space(&[0.3, -0.1, 0.2, 0.05, -0.4]);
        assert!(h.dq().amax() > 0.1);
        let e = [0.1, -0.2, 0.05];
        assert_eq!(h.push(j.as_view(), &e).rank, 3);
        let reached = &j * h.dq();
        for (r, want) in reached.iter().zip(e) {
            assert!((r - want).abs() < 1e-12, "{reached}");
        }
    }

    #[test]
    fn no_free_joint_takes_no_direction_in_any_order() {
        // Every joint locked or left out: the levels take nothing and move
        // nothing, a joint-space level pushed first included.
        let mut s = 9u64;
        let j = random(3, 4, &mut s);
        let mut h = Hierarchy::new(4, 1e-3, 1e-12);
        h.reset(&[false; 4]);
        h.push_joint_space(&[0.3, -0.1, 0.2, 0.05]);
        let r = h.push(j.as_view(), &[0.1, -0.2, 0.05]);
        assert_eq!((r.rank, r.skipped, h.rank()), (0, false, 0));
        h.push_joint_space(&[0.3, -0.1, 0.2, 0.05]);
        assert!(h.dq().iter().all(|&x| x == 0.0), "{}", h.dq());
    }

    #[test]
    fn a_jacobian_narrower_than_the_robot_is_refused() {
        let mut h = Hierarchy::new(4, 1e-6, 1e-12);
        h.reset(&[true; 4]);
        let j = DMatrix::from_element(2, 3, 1.0);
        let r = h.push(j.as_view(), &[0.1, 0.2]);
        assert!(r.skipped);
        assert_eq!((r.rank, h.rank()), (0, 0));
        assert!(h.dq().iter().all(|&x| x == 0.0));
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

    /// A level read through a view of a larger matrix (its columns apart by
    /// the larger one's height), between levels of other strides, with
    /// joints left out: the same bits as its compact copy.
    #[test]
    fn a_level_given_as_a_view_is_the_level_itself() {
        let n = 11;
        let mut s = 5u64;
        let big = random(12, n, &mut s);
        let first = random(6, n, &mut s);
        let controlled: Vec<bool> = (0..n).map(|i| i % 4 != 1).collect();
        // Rows 4 to 6 of the larger matrix: column stride 12.
        let view = big.rows(4, 3);
        let copy = view.clone_owned();
        let solve = |level: DMatrixView<f64>| {
            let mut h = Hierarchy::new(n, 1e-3, 1e-10);
            h.reset(&controlled);
            h.push(first.as_view(), &[0.1, -0.2, 0.3, 0.0, 0.05, -0.1]);
            h.push(level, &[0.2, 0.1, -0.3]);
            h.push(first.rows(0, 3), &[0.01, 0.02, 0.03]);
            h.push_joint_space(&[0.01; 11]);
            h.dq().iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(solve(view), solve(copy.as_view()));
    }

    /// A robot with no joint (or none free) takes levels of zero columns,
    /// also as views of another matrix, and moves nothing.
    #[test]
    fn levels_without_columns_move_nothing() {
        let mut h = Hierarchy::new(0, 1e-3, 1e-10);
        h.reset(&[]);
        let empty = DMatrix::<f64>::zeros(3, 0);
        let big = DMatrix::<f64>::from_element(3, 4, 1.0);
        for j in [empty.as_view(), big.columns(4, 0)] {
            let r = h.push(j, &[1.0, 2.0, 3.0]);
            assert_eq!((r.rank, r.skipped), (0, false));
        }
        h.push_joint_space(&[]);
        assert_eq!(h.dq().len(), 0);
    }
}
