//! Loops over the joints compiled twice, portable and for AVX, the AVX one
//! chosen at run time where the CPU has it: a baseline x86-64 build packs
//! two f64 per register, AVX four, for the same operations on each lane
//! (the compiler never fuses a multiply with an add unasked), so the same
//! bits either way.

use crate::lanes::{in_lanes, InLanes, Lanes};

/// `f()`, compiled for AVX and run so where the CPU has it.
#[inline(always)]
pub(crate) fn vectorised<R, F: FnOnce() -> R>(f: F) -> R {
    in_lanes(Plain(f))
}

/// A closure as work in lanes: it uses none, but is compiled with them.
struct Plain<F>(F);

impl<R, F: FnOnce() -> R> InLanes for Plain<F> {
    type Output = R;
    #[inline(always)]
    fn run<L: Lanes>(self) -> R {
        (self.0)()
    }
}
