//! The hierarchy's vector kernels (dot products and updates of rows of J P),
//! written once over four f64 lanes and compiled twice: portable, and for AVX
//! where the CPU has it (chosen at run time).
//!
//! Rows are stored as whole blocks of four entries, the last one padded with
//! zeros: every kernel is one loop over blocks with no remainder, and the
//! padding stays zero (0 + a * 0 = 0 for finite a) through every update.
//! Every lane does the same IEEE operations in the same order in both builds,
//! and neither fuses a multiply with an add: the results are the same bits on
//! every machine. Lane k of a dot product sums the products of entries k, k+4,
//! k+8...; the four sums are added as (s0 + s1) + (s2 + s3).

/// Four consecutive entries of a row.
pub(crate) type Block = [f64; 4];

/// Blocks holding `n` entries.
pub(crate) const fn blocks(n: usize) -> usize {
    n.div_ceil(4)
}

/// Four f64 lanes.
pub(crate) trait Lanes: Copy {
    fn zero() -> Self;
    fn splat(v: f64) -> Self;
    fn load(s: &Block) -> Self;
    fn store(self, s: &mut Block);
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    /// (l0 + l1) + (l2 + l3).
    fn sum(self) -> f64;
    /// Whether block `b` of any of `rows` (`w` blocks each) has an entry
    /// other than zero (either sign; NaN counts as one): the test of
    /// `[0.0; 4] != row[b]`, all rows at once.
    fn any_nonzero(rows: &[Block], w: usize, b: usize) -> bool;
    /// Four columns' entries `i` and `i + 1` as the two rows' blocks
    /// `[a_i, b_i, c_i, d_i]` and `[a_i+1, ...]`: a transposition, no arithmetic.
    fn transpose_pairs(cols: [&[f64; 2]; 4]) -> (Self, Self);
    /// The block `[a, b, c, d]`.
    fn from_entries(v: [f64; 4]) -> Self;
}

/// The portable lanes: four scalars the compiler may pack as it sees fit.
pub(crate) type Portable = [f64; 4];

impl Lanes for Portable {
    #[inline(always)]
    fn zero() -> Self {
        [0.0; 4]
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        [v; 4]
    }
    #[inline(always)]
    fn load(s: &Block) -> Self {
        *s
    }
    #[inline(always)]
    fn store(self, s: &mut Block) {
        *s = self;
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        std::array::from_fn(|k| self[k] + o[k])
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        std::array::from_fn(|k| self[k] - o[k])
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        std::array::from_fn(|k| self[k] * o[k])
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        (self[0] + self[1]) + (self[2] + self[3])
    }
    #[inline(always)]
    fn any_nonzero(rows: &[Block], w: usize, b: usize) -> bool {
        rows.chunks_exact(w).any(|row| row[b] != [0.0; 4])
    }
    #[inline(always)]
    fn transpose_pairs(cols: [&[f64; 2]; 4]) -> (Self, Self) {
        (cols.map(|c| c[0]), cols.map(|c| c[1]))
    }
    #[inline(always)]
    fn from_entries(v: [f64; 4]) -> Self {
        v
    }
}

/// The AVX lanes: one 256-bit register. Only made inside code compiled for
/// AVX and run after the CPU was found to have it ([`in_lanes`]).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
pub(crate) struct Avx(std::arch::x86_64::__m256d);

#[cfg(target_arch = "x86_64")]
impl Lanes for Avx {
    // SAFETY (every method): AVX is the only feature these intrinsics need, and
    // an `Avx` value exists only where the CPU has it (see the type); loads
    // and stores go through blocks of four entries.
    #[inline(always)]
    fn zero() -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_setzero_pd() })
    }
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_set1_pd(v) })
    }
    #[inline(always)]
    fn load(s: &Block) -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_loadu_pd(s.as_ptr()) })
    }
    #[inline(always)]
    fn store(self, s: &mut Block) {
        unsafe { std::arch::x86_64::_mm256_storeu_pd(s.as_mut_ptr(), self.0) }
    }
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_add_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_sub_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_mul_pd(self.0, o.0) })
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        let mut out = [0.0; 4];
        self.store(&mut out);
        (out[0] + out[1]) + (out[2] + out[3])
    }
    #[inline(always)]
    fn any_nonzero(rows: &[Block], w: usize, b: usize) -> bool {
        use std::arch::x86_64::{
            _mm256_cmp_pd, _mm256_movemask_pd, _mm256_or_pd, _mm256_setzero_pd, _CMP_NEQ_UQ,
        };
        // One comparison per row, the masks or-ed, one test: no branch per row.
        unsafe {
            let zero = _mm256_setzero_pd();
            let mut any = zero;
            for row in rows.chunks_exact(w) {
                let v = Self::load(&row[b]).0;
                any = _mm256_or_pd(any, _mm256_cmp_pd::<_CMP_NEQ_UQ>(v, zero));
            }
            _mm256_movemask_pd(any) != 0
        }
    }
    #[inline(always)]
    fn transpose_pairs(cols: [&[f64; 2]; 4]) -> (Self, Self) {
        use std::arch::x86_64::{
            _mm256_castpd128_pd256, _mm256_insertf128_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd,
            _mm_loadu_pd,
        };
        // [a0 a1 c0 c1] and [b0 b1 d0 d1], interleaved by lanes.
        unsafe {
            let half = |c: &[f64; 2]| _mm_loadu_pd(c.as_ptr());
            let ac =
                _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(half(cols[0])), half(cols[2]));
            let bd =
                _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(half(cols[1])), half(cols[3]));
            (
                Avx(_mm256_unpacklo_pd(ac, bd)),
                Avx(_mm256_unpackhi_pd(ac, bd)),
            )
        }
    }
    #[inline(always)]
    fn from_entries(v: [f64; 4]) -> Self {
        Avx(unsafe { std::arch::x86_64::_mm256_set_pd(v[3], v[2], v[1], v[0]) })
    }
}

/// Work written once over [`Lanes`], for [`in_lanes`] to run.
pub(crate) trait InLanes {
    type Output;
    /// The work in lanes `L`; inlined into each compilation (`#[inline(always)]`).
    fn run<L: Lanes>(self) -> Self::Output;
}

/// `work` in AVX's lanes where the CPU has them, in the portable ones
/// elsewhere: the same operations on each lane, so the same bits.
#[inline(always)]
pub(crate) fn in_lanes<W: InLanes>(work: W) -> W::Output {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: `in_avx` needs AVX only, which this CPU has (just checked).
        return unsafe { in_avx(work) };
    }
    work.run::<Portable>()
}

/// `work` in AVX's lanes, its body compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn in_avx<W: InLanes>(work: W) -> W::Output {
    work.run::<Avx>()
}

/// a . b, four independent sums so that the products pipeline.
#[inline(always)]
pub(crate) fn dot<L: Lanes>(a: &[Block], b: &[Block]) -> f64 {
    let mut acc = L::zero();
    for (x, y) in a.iter().zip(b) {
        acc = acc.add(L::load(x).mul(L::load(y)));
    }
    acc.sum()
}

/// y += alpha x.
#[inline(always)]
pub(crate) fn axpy<L: Lanes>(alpha: f64, x: &[Block], y: &mut [Block]) {
    let a = L::splat(alpha);
    for (yc, xc) in y.iter_mut().zip(x) {
        L::load(yc).add(a.mul(L::load(xc))).store(yc);
    }
}

/// [`axpy`], then [`dot`] of `z` with the updated `y` (of `y` with itself
/// when `NORM`, `z` unused) in the same pass: the same bits as the two calls.
#[inline(always)]
pub(crate) fn axpy_dot<L: Lanes, const NORM: bool>(
    alpha: f64,
    x: &[Block],
    y: &mut [Block],
    z: &[Block],
) -> f64 {
    let a = L::splat(alpha);
    let mut acc = L::zero();
    for ((yc, xc), zc) in y.iter_mut().zip(x).zip(z) {
        let v = L::load(yc).add(a.mul(L::load(xc)));
        v.store(yc);
        acc = acc.add(if NORM { v.mul(v) } else { L::load(zc).mul(v) });
    }
    acc.sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` pseudo-random entries in whole blocks, the padding zero.
    fn values(n: usize, seed: u64) -> Vec<Block> {
        let mut s = seed;
        let mut out = vec![[0.0; 4]; blocks(n)];
        for v in out.as_flattened_mut().iter_mut().take(n) {
            *v = crate::testing::signed_draw(&mut s);
        }
        out
    }

    /// The kernels against their definitions, written out with a running sum
    /// per lane; the padding stays zero.
    #[test]
    fn kernels_are_their_definitions_bit_for_bit() {
        for n in 0..27 {
            let (a, b, z) = (values(n, 1), values(n, 2), values(n, 3));
            let lanes = |x: &[Block], y: &[Block]| {
                let mut lane = [0.0; 4];
                for (i, (p, q)) in x.as_flattened().iter().zip(y.as_flattened()).enumerate() {
                    lane[i % 4] += p * q;
                }
                (lane[0] + lane[1]) + (lane[2] + lane[3])
            };
            assert_eq!(dot::<Portable>(&a, &b).to_bits(), lanes(&a, &b).to_bits());
            let mut y = b.clone();
            let mut y2 = b.clone();
            axpy::<Portable>(-0.3, &a, &mut y);
            for (y, x) in y2.as_flattened_mut().iter_mut().zip(a.as_flattened()) {
                *y += -0.3 * x;
            }
            assert_eq!(y, y2);
            assert!(y.as_flattened()[n..].iter().all(|v| v.to_bits() == 0));
            for norm in [false, true] {
                let mut y3 = b.clone();
                let got = if norm {
                    axpy_dot::<Portable, true>(-0.3, &a, &mut y3, &z)
                } else {
                    axpy_dot::<Portable, false>(-0.3, &a, &mut y3, &z)
                };
                assert_eq!(y3, y2);
                let other = if norm { &y2 } else { &z };
                assert_eq!(got.to_bits(), lanes(other, &y2).to_bits());
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx_build_gives_the_portable_bits() {
        if !std::arch::is_x86_feature_detected!("avx") {
            return;
        }
        for n in 0..27 {
            let (a, b, z) = (values(n, 4), values(n, 5), values(n, 6));
            let (mut ya, mut yp) = (b.clone(), b.clone());
            assert_eq!(
                dot::<Avx>(&a, &b).to_bits(),
                dot::<Portable>(&a, &b).to_bits()
            );
            axpy::<Avx>(0.7, &a, &mut ya);
            axpy::<Portable>(0.7, &a, &mut yp);
            assert_eq!(ya, yp);
            let got = axpy_dot::<Avx, false>(-1.1, &z, &mut ya, &a);
            let want = axpy_dot::<Portable, false>(-1.1, &z, &mut yp, &a);
            assert_eq!((ya, got.to_bits()), (yp, want.to_bits()));
        }
        let cols: Vec<[f64; 2]> = values(8, 7)
            .as_flattened()
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect();
        let four = [&cols[0], &cols[1], &cols[2], &cols[3]];
        let bits = |(x, y): (Avx, Avx)| {
            let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
            x.store(&mut a);
            y.store(&mut b);
            (a, b)
        };
        assert_eq!(
            bits(Avx::transpose_pairs(four)),
            Portable::transpose_pairs(four)
        );
        let mut block = [0.0; 4];
        Avx::from_entries([1.0, -0.0, 3.0, f64::NAN]).store(&mut block);
        let want = Portable::from_entries([1.0, -0.0, 3.0, f64::NAN]);
        assert_eq!(block.map(f64::to_bits), want.map(f64::to_bits));
    }

    /// A block is zero when every entry is +0 or -0 in every row; any other
    /// value, NaN and subnormals included, makes it nonzero, in both builds.
    #[test]
    fn a_block_is_zero_in_both_builds_alike() {
        let specials = [0.0, -0.0, f64::NAN, 5e-324, -1.0, f64::INFINITY];
        let (w, rows) = (3, 2);
        for pick in 0..specials.len().pow(3) {
            let mut m = vec![[0.0; 4]; w * rows];
            // Three entries set, in different rows, blocks and lanes.
            let at = [(0, 1, 2), (1, 1, 0), (1, 2, 3)];
            for (n, &(r, b, k)) in at.iter().enumerate() {
                m[r * w + b][k] = specials[pick / specials.len().pow(n as u32) % specials.len()];
            }
            for b in 0..w {
                let want = m.chunks_exact(w).any(|row| row[b] != [0.0; 4]);
                assert_eq!(Portable::any_nonzero(&m, w, b), want, "{m:?} block {b}");
                #[cfg(target_arch = "x86_64")]
                if std::arch::is_x86_feature_detected!("avx") {
                    // SAFETY: the CPU has AVX (just checked).
                    let avx = unsafe { avx_any_nonzero(&m, w, b) };
                    assert_eq!(avx, want, "{m:?} block {b}");
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn avx_any_nonzero(rows: &[Block], w: usize, b: usize) -> bool {
        Avx::any_nonzero(rows, w, b)
    }
}
