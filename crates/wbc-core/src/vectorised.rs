//! Loops over the joints compiled twice, portable and for AVX, the AVX one
//! chosen at run time where the CPU has it: a baseline x86-64 build packs
//! two f64 per register, AVX four, for the same operations on each lane
//! (the compiler never fuses a multiply with an add unasked), so the same
//! bits either way.

/// `f()`, compiled for AVX and run so where the CPU has it.
#[inline(always)]
pub(crate) fn vectorised<R, F: FnOnce() -> R>(f: F) -> R {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: `with_avx` needs AVX only, which this CPU has (just checked).
        return unsafe { with_avx(f) };
    }
    f()
}

/// `f` inlined into a function compiled for AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn with_avx<R, F: FnOnce() -> R>(f: F) -> R {
    f()
}
